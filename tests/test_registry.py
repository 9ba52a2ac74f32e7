"""The command registry (`shell/registry.py`): `resolve(head)` is the one resolver (dispatch, completion, help,
--check and the remote policy call it), and what is known of a command is in its declaration."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from sotshell import Interpreter, SotError
from sotshell.graph.commands import Arg, Word
from sotshell.shell import registry as R

PKG = Path(__file__).resolve().parents[1] / "sotshell"


@pytest.fixture
def it():
    it = Interpreter(robot="talos")
    it.execute("new Task t\nproc hello\n-> echo hi\nendproc")
    return it


@pytest.mark.parametrize("head,kind", [
    ("hello", R.PROCEDURE), ("Pool.list", R.POOL), ("pool.LIST", R.POOL), ("Pool.lst", R.NO_POOL_COMMAND),
    ("t.add", R.COMMAND),
    ("t.error", R.SIGNAL), ("plug", R.BUILTIN), ("nosuch.add", R.NO_ENTITY), ("plgu", R.NO_BUILTIN),
    ("debugtrace", R.BUILTIN),
])
def test_resolve_says_what_a_head_is(it, head, kind):
    r = R.resolve(head, it.procs, it.pool.entities)
    assert r.kind == kind
    assert (r.spec is not None) == (kind in (R.POOL, R.COMMAND, R.BUILTIN))


def test_unknown_heads_get_the_closest_name(it):
    assert "did you mean 'plug'" in R.resolve("plgu", it.procs, it.pool.entities).problem
    assert "did you mean 't'" in R.resolve("tt.add", it.procs, it.pool.entities).problem
    with pytest.raises(SotError, match=r"unknown command 'plgu' \(did you mean 'plug'\?\)"):
        it.execute("plgu a b")


def test_no_other_module_looks_a_head_up():
    """The tables are read through `resolve` (and `heads` for completion) only."""
    for f in PKG.rglob("*.py"):
        if f.name == "registry.py":
            continue
        text = f.read_text()
        assert not re.search(r"(BUILTINS|POOL_COMMANDS)(\.get\(|\[)", text), f
        assert "SHADOWABLE" not in text and "UNWATCHED" not in text and "READ_ONLY" not in text, f


def test_what_a_command_is_lives_in_its_declaration():
    R.resolve("plug", (), {})
    assert R.BUILTINS["get"].reads_only and not R.is_watched(R.BUILTINS["get"])
    assert R.BUILTINS["run"].runs_commands and not R.is_watched(R.BUILTINS["run"])
    assert R.BUILTINS["new"].creates == "name" and R.BUILTINS["destroy"].destroys == "entity"
    assert R.is_watched(R.BUILTINS["plug"]) and R.is_watched(R.BUILTINS["set"])
    assert R.may_define("show") and not R.may_define("plug") and R.may_define("myproc")
    # the 2010 shell's builtins, declared with the same decorator
    assert R.BUILTINS["synchro"].fn.__module__ == "sotshell.shell.builtins_2010"
    with pytest.raises(ValueError, match="names no argument"):
        R.builtin("bad", Arg("x", Word()), creates="name")(lambda it, x: None)


def test_a_builtin_declared_here_is_dispatched_completed_helped_and_checked(it):
    """One declaration is all a builtin needs: it runs, Tab completes it, help explains it, --check knows its
    argument count, and a procedure may hide it when it says so."""
    from sotshell.shell.check import check_script

    @R.builtin("greetEntity", Arg("entity", Word()), reads_only=True, shadowable=True, help="Say hello.")
    def greet(it, name):
        return f"hello {name}"

    try:
        assert it.execute("greetEntity t") == "hello t"
        assert it.complete("greetE") == ["greetEntity"]
        assert "Say hello." in it.execute("help greetEntity")
        assert [e.message for e in check_script("greetEntity\n", "g.sot")[1]][0].startswith(
            "greetEntity takes 1 argument, got 0")
        assert "hides the builtin" in it.execute("proc greetEntity x\n-> echo mine\nendproc")
    finally:
        del R.BUILTINS["greetEntity"]


def test_run_import_and_check_find_a_script_the_same_way(tmp_path, monkeypatch):
    from sotshell.shell.check import check_script

    sub = tmp_path / "sub"
    sub.mkdir()
    (sub / "robot.sot").write_text("new RobotSimu OpenHRP\n")
    main = sub / "main.sot"
    main.write_text("run robot\nOpenHRP.timestep 0.01\n")  # next to the file, '.sot' added
    monkeypatch.chdir(tmp_path)
    assert check_script(main.read_text(), str(main))[1] == []
    it = Interpreter(robot="talos")
    it.run_file(main)
    assert it.session.control_period == 0.01
    assert R.find_script("robot", R.script_dirs(str(main), [])) == sub / "robot.sot"
    with pytest.raises(Exception, match=r"script 'nowhere' not found \(looked in"):
        R.find_script("nowhere", R.script_dirs(str(main), []))
