"""Every class of the 2010 library answers a user's mistakes with a located message, never an internal error:
each command with no argument and with arguments of the wrong kind, each output read with its inputs unset or
set to values of the wrong size."""

from __future__ import annotations

import pytest

from sotshell import Interpreter, SotError
from sotshell.library import LIBRARY_2010

BAD_ARGS = ["", "x", "-1", "[2](1,2)", "[3,3]((1,0,0),(0,1,0),(0,0,1))", "1 2 3 4 5 6 7", "nosuch.sig"]
BAD_VALUES = ["[1](7)", "[7](1,2,3,4,5,6,7)", "[2,2]((1,2),(3,4))", "3"]


def attempt(it: Interpreter, line: str) -> None:
    try:
        it.execute(line, "f.sot")
    except SotError as e:
        assert "internal error" not in e.message, f"{line}: {e.message}"
        assert e.loc is not None, line


@pytest.mark.parametrize("cls", sorted(LIBRARY_2010))
def test_mistakes_get_located_messages(cls: str, tmp_path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)  # a tracer's `open x` makes the directory x
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew Task tk\nnew SOT sot")
    it.execute(f"new {cls} e")
    e = it.pool.get("e")
    for name in e.commands():
        if name in ("help", "print", "signals", "signalDep"):
            continue
        for args in BAD_ARGS:
            attempt(it, f"e.{name} {args}".strip())
    outputs = [s for s in e.signals.values() if not s.is_input]
    inputs = [s for s in e.signals.values() if s.is_input]
    for o in outputs:
        attempt(it, f"e.{o.name}")
    for value in BAD_VALUES:
        for i in inputs:
            attempt(it, f"set e.{i.name} {value}")
        for o in outputs:
            attempt(it, f"e.{o.name}")
    attempt(it, "OpenHRP.periodicCall addSignal e." + (outputs[0].name if outputs else "x"))
    attempt(it, "OpenHRP.play 3")
