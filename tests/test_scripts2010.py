"""2010-style session scripts (tests/data/scripts2010) run in order on the kinematic robot, command by
command as a session would (a failing command is reported and the next one runs): the fraction of commands
that succeed is the figure of issue 16, and the test shows the failures."""

from __future__ import annotations

from pathlib import Path

import pytest

from sotshell import Interpreter, SotError
from sotshell.language.parser import parse_script

SCRIPTS = Path(__file__).parent / "data" / "scripts2010"


def run_session(paths: list[Path], variables: dict[str, str]) -> tuple[Interpreter, int, list[str]]:
    """Run each statement of each script; (the session, commands run, failures as 'file:line:col: ...')."""
    it = Interpreter(robot="talos")
    total, failures = 0, []
    for path in paths:
        text = path.read_text()
        for k, v in variables.items():
            text = text.replace("${" + k + "}", v)
        script = parse_script(text, path.name)
        it.sources[path.name] = script.lines
        assert not script.errors, script.errors[0]
        for st in script.statements:
            total += 1
            try:
                it.run_statement(st)
            except SotError as e:
                failures.append(str(e))
    for e in it.pool.entities.values():
        e.finish()
    return it, total, failures


def test_2010_session_scripts_run(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(SCRIPTS)
    paths = sorted(SCRIPTS.glob("[0-9]*.sot"))
    it, total, failures = run_session(paths, {"TRACE_REPOSITORY": str(tmp_path) + "/"})
    fraction = 1 - len(failures) / total
    print(f"\n2010 session scripts: {total - len(failures)}/{total} commands succeed ({100 * fraction:.1f} %)")
    for f in failures:
        print("  " + f)
    assert total > 200
    assert not failures, failures
    lines = (tmp_path / "jl_com.dat").read_text().splitlines()
    # resettr wrote the first 20 ticks, then opened the files anew (as 2010 did): the last 10 ticks remain
    assert [int(ln.split()[0]) for ln in lines] == list(range(23, 33))
    stack = [t.name for t in it.pool.get("sot").stack_tasks()]
    assert stack == ["taskHeadWB", "taskPosture"]  # the tool task came (tick 5), went up, and left (tick 40)
    assert it.value("taskTool.controlGain") == 2.0
    assert 0 < float(abs(it.value("taskHeadWB.error")).max()) < 0.59  # the head turned towards its target


def test_a_procedure_may_hide_a_builtin_sotshell_added() -> None:
    it = Interpreter(robot="talos")
    out = it.execute("proc show\n-> echo my show\nendproc\nshow", "p.sot")
    assert "p.sot:1:6: note: procedure 'show' hides the builtin 'show'" in out
    assert out.splitlines()[-1] == "my show"
    with pytest.raises(SotError, match="name of a builtin"):
        it.execute("proc plug\n-> echo no\nendproc")  # the language itself cannot be redefined
    from sotshell.shell.check import check_script

    errors = check_script("proc show\n-> echo x\nendproc\nshow\nproc set\n-> echo y\nendproc\n", "s.sot")[1]
    assert [e.loc.line for e in errors] == [5] and "name of a builtin" in errors[0].message


def test_check_of_several_files_resolves_them_as_one_session(tmp_path: Path,
                                                             capsys: pytest.CaptureFixture[str]) -> None:
    # a 2010 session: the robot made by a first script, used by the next (`sotshell --check simu traces`)
    (tmp_path / "robotfile").write_text("new RobotSimu OpenHRP\nproc halt\n-> OpenHRP.stop\nendproc\n")
    (tmp_path / "usefile").write_text("new Tracer tr\nOpenHRP.periodicCall addSignal tr.triger\nnosuch.cmd\n"
                                      "halt\n")
    from sotshell.shell.check import check_files

    assert check_files([str(tmp_path / "robotfile"), str(tmp_path / "usefile")]) == 1
    err = capsys.readouterr().err
    assert "usefile:3:1: error: entity 'nosuch' does not exist" in err  # the real mistake is still found
    assert "OpenHRP" not in err and "halt" not in err  # what the first file made is known to the second
    assert check_files([str(tmp_path / "usefile")]) == 1
    assert "usefile:2:" in capsys.readouterr().err  # alone, the second file names an entity nobody made


def test_an_hrp2_sized_session_runs_on_talos_and_its_hand_task_converges() -> None:
    # the shape of the 2010 unit sessions: an HRP-2 model of 36 (6 + 30 joints), a zero state for the second
    # Dynamic, the robot resized and set to HRP-2's posture, the stack sized for HRP-2, then ticks in a loop
    it = Interpreter(robot="talos")
    hrp2_posture = "[36](" + ",".join(["0"] * 8 + ["-1.0", "2.0", "-1.0"] + ["0"] * 25) + ")"
    out = it.execute(f"""new DynamicHrp2 dyn
new DynamicHrp2 dyn2
new VectorConstant zero
zero.resize 36
plug zero.out dyn2.position
plug zero.out dyn2.velocity
dyn2.createOpPoint lleg 12
dyn.createOpPoint hand 22
new FeaturePoint6d p6
new FeaturePoint6d p6d
set p6.selec 000111
plug dyn.Jhand p6.Jq
plug dyn.hand p6.position
set p6.sdes p6d
new Task task
task.add p6
set task.controlGain 2
new SOT sot
sot.nbJoints 36
sot.push task
new RobotSimu OpenHRP
OpenHRP.resize 36
OpenHRP.set {hrp2_posture}
plug sot.control OpenHRP.control
plug OpenHRP.state dyn.position
compute dyn.hand
""", "hrp2.sot")
    notes = [ln.split(":")[1] for ln in out.splitlines() if "HRP-2's" in ln]
    assert notes == ["19", "22", "23"]  # nbJoints, resize, set: each noted where it was written
    hand = it.value("dyn.hand").copy()
    hand[:3, 3] += [0.05, -0.05, 0.05]
    from sotshell.language.literals import format_matrix

    it.execute(f"set p6d.position {format_matrix(hand)}")
    e0 = float(abs(it.value("task.error")).max())
    it.execute("for i=1:200 OpenHRP.inc", "hrp2.sot")
    assert it.value("OpenHRP.state").shape == (38,)
    ratio = float(abs(it.value("task.error")).max()) / e0
    assert 0.10 < ratio < 0.17  # 1 s at gain 2: the error decays as e^-2 = 0.135
    assert "HRP-2's state" in it.execute("compute dyn2.lleg")  # the zero vector of 36: the model's zero state
