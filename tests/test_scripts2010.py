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
