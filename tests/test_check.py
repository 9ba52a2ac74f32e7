"""`sotshell --check`: the resolver stage finds the definite errors (unknown builtin, argument counts, unknown
classes, entities used before `new`, run targets) and reports nothing on a script that runs."""

from pathlib import Path

import pytest

from sotshell.shell.check import check_script

ROOT = Path(__file__).resolve().parents[1]
ALL = sorted((ROOT / "demos").glob("*.sot")) + sorted((ROOT / "benchmarks" / "scripts").glob("*.sot"))
#: Pieces that other scripts `import` or `run` after their own set-up (demos/force-graph.sot needs the robot
#: of demos/force.sot): they are checked where they are used, as part of those scripts.
PIECES = {w for p in ALL for ln in p.read_text().splitlines()
          if ln.split()[:1] in (["import"], ["run"]) and len(ln.split()) > 1 for w in [Path(ln.split()[1]).name]}
SCRIPTS = [p for p in ALL if p.name not in PIECES]


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.name)
def test_no_false_error_on_any_demo_or_benchmark_script(path):
    assert [e.format() for e in check_script(path.read_text(), str(path))[1]] == []


def test_no_false_error_on_the_test_scripts():
    from tests import test_paper_snippets, test_task_sot

    scripts = [test_task_sot.ROBOT + test_task_sot.FEET + test_task_sot.COM + test_task_sot.HANDS]
    scripts += [v for k, v in vars(test_paper_snippets).items() if k.isupper() and isinstance(v, str)]
    for text in scripts:
        assert [e.format() for e in check_script(text, "<test>")[1]] == []


def errors(text, name="<t>"):
    return [f"{e.loc.line}:{e.loc.column}: {e.message}" for e in check_script(text, name)[1]]


def test_definite_errors_are_found_and_located():
    got = errors("debugtrace_all on\n"  # an unknown builtin
                 "new Task t\n"
                 "plug a.b t.controlGain\n"  # an entity never created
                 "new NoSuchClass x\n"
                 "plug t.error\n"  # too few arguments
                 "t.add\n"  # an entity command's arguments
                 "taskX.add f\n"
                 "run nowhere.sot\n")
    assert got[0].startswith("1:1: unknown command 'debugtrace_all'")
    assert got[1].startswith("3:6: entity 'a' does not exist here")
    assert got[2].startswith("4:5: unknown entity class 'NoSuchClass'")
    assert got[3].startswith("5:1: plug takes 2 arguments, got 1")
    assert got[4].startswith("6:1: t.add takes 1 argument, got 0")
    assert got[5].startswith("7:1: entity 'taskX' does not exist here")
    assert got[6].startswith("8:5: script 'nowhere.sot' does not exist")
    assert len(got) == 7


def test_sub_commands_are_checked_from_their_declarations():
    """pg.parsecmd and OpenHRP.periodicCall: an unknown sub-command (with the closest name) and a wrong
    argument count are definite errors, located at the sub-command's word; a right one passes."""
    got = errors("new RobotSimu OpenHRP\nnew PatternGenerator pg\n"
                 "pg.parsecmd :stepsq 0 -0.085 0\n"
                 "pg.parsecmd :arc 0 0.75 30\n"
                 "OpenHRP.periodicCall addSignl pg.comref\n"
                 "pg.parsecmd :SingleSupportTime 0.8\npg.parsecmd\npg.parsecmd :stepseq 0 -0.085 0 0.2 0.17 0\n"
                 "OpenHRP.periodicCall addCmd \"pg.parsecmd :stop\"\n")
    assert got[0].startswith("3:13: pg.parsecmd has no command ':stepsq' (did you mean ':stepseq'?)")
    assert got[1].startswith("4:13: pg.parsecmd :arc takes 4 arguments, got 3")
    assert got[2].startswith("5:22: OpenHRP.periodicCall has no sub-command 'addSignl' (did you mean "
                             "'addSignal'?)")
    assert len(got) == 3


def test_what_it_cannot_follow_gives_no_error(tmp_path):
    assert errors("proc mk N\n-> new Task N\nendproc\nmk t1\nt1.add f\n") == []  # a procedure made it
    assert errors("loadPlugin ./myplugin.py\nnew MyFeature f\n") == []  # a plugin of its own
    assert errors("loadPlugin sot-core.so\nnew NoSuch x\n")[0].startswith("2:5: unknown entity class")
    (tmp_path / "robot.sot").write_text("new RobotSimu OpenHRP\n")
    main = tmp_path / "main.sot"
    main.write_text("run robot.sot\nOpenHRP.inc\nOpenHRP.play 5 6\n")
    assert errors(main.read_text(), str(main)) == ["3:1: OpenHRP.play: too many arguments (2, at most 1); "
                                                   "usage: OpenHRP.play [TICKS]"]
    assert errors("for i=1:3 new Task t$i\nt1.add f\n") == []


SCRIPTS2010 = sorted((ROOT / "tests" / "data" / "scripts2010").glob("*.sot"))


def _check_alone(path, capsys, strict=False):
    from sotshell.shell.check import check_files

    status = check_files([str(path)], strict=strict)
    return status, capsys.readouterr().err


def test_a_fragment_of_a_session_gets_one_note_and_passes(tmp_path, capsys):
    """A file that uses entities an earlier script made (a 2010 session's `traces` after its `simu`): one
    note naming them, exit 0; `--strict`: each use is an error, as before."""
    f = tmp_path / "traces.sot"
    f.write_text("new Tracer tr\ntr.add dyn.com com\nOpenHRP.periodicCall addSignal tr.triger\n"
                 "plug dyn.Jcom tr.in\nset OpenHRP.state [1](0)\n")
    status, err = _check_alone(f, capsys)
    assert status == 0
    notes = [ln for ln in err.splitlines() if ": note: " in ln]
    assert len(notes) == 1 and "error" not in err, err
    assert notes[0].startswith(f"{f}:2:8: note: uses dyn, OpenHRP made by an earlier script"), notes
    assert "sotshell --check" in notes[0]
    status, err = _check_alone(f, capsys, strict=True)
    assert status == 1 and err.count("does not exist here") == 4  # each use of dyn and OpenHRP


def test_in_a_fragment_a_name_used_before_its_new_or_a_typo_stays_an_error(tmp_path, capsys):
    f = tmp_path / "frag.sot"
    f.write_text("featureCom.selec\n"  # used before its own `new` (line 3)
                 "taskCom.add featureCom\n"
                 "new FeatureGeneric featureCom\n"
                 "new Task taskHand\n"
                 "taskHnad.add featureCom\n"  # a typo of a name the file creates
                 "dyn.createOpPoint rh right_hand\n"  # made by an earlier script: a note
                 "new Dynamic dyn2\n"  # another entity, not dyn misspelt
                 "sot.push taskHand\n")
    status, err = _check_alone(f, capsys)
    assert status == 1
    lines = [ln for ln in err.splitlines() if ": error: " in ln or ": note: " in ln]
    assert lines[0].startswith(f"{f}:1:1: error: entity 'featureCom' is used here before its 'new' (line 3)")
    assert lines[1].startswith(f"{f}:2:1: note: uses taskCom, dyn, sot made by an earlier script")
    assert lines[2].startswith(f"{f}:5:1: error: entity 'taskHnad' does not exist here") and \
        "did you mean 'taskHand'" in lines[2]
    assert len(lines) == 3, lines


def test_the_2010_scripts_each_checked_alone_have_no_false_error(capsys):
    """The target of `--check` on session fragments: each 2010 script alone passes (with its note), where
    `--strict` reports every use of an entity an earlier script made."""
    strict = 0
    for path in SCRIPTS2010:
        status, err = _check_alone(path, capsys)
        assert status == 0 and "does not exist here" not in err, err
        strict += _check_alone(path, capsys, strict=True)[1].count("does not exist here")
    assert strict >= 30  # what a fragment's note replaces
