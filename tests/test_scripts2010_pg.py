"""The 2010-style walking and estimation scripts (tests/data/scripts2010/pg_*.sot), run command by command in
order on the kinematic robot as a real session ran them: the fraction of their commands that succeed.

A failing command is reported with its location and the session goes on (as at the C++ shell's prompt).
"""

from functools import cache
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from sotshell.language.parser import parse_script

SCRIPTS = sorted((Path(__file__).parent / "data" / "scripts2010").glob("pg_*.sot"))


@cache
def run_counting(path: Path) -> tuple[int, list[str], Interpreter]:
    """(commands run, the failures' messages, the session) of one script, every command tried."""
    it = Interpreter()
    text = path.read_text()
    script = parse_script(text, str(path))
    it.sources[str(path)] = script.lines
    assert not script.errors, script.errors
    failures = []
    for st in script.statements:
        try:
            it._out.buf = []
            it.run_statement(st)
        except SotError as e:
            failures.append(str(e))
        finally:
            it._out.buf = None
    return len(script.statements), failures, it


@pytest.mark.parametrize("path", SCRIPTS, ids=lambda p: p.name)
def test_every_command_of_the_2010_walking_scripts_runs(path):
    n, failures, _ = run_counting(path)
    print(f"{path.name}: {n - len(failures)} / {n} commands succeed")
    assert n > 20
    assert failures == []


def test_the_fraction_over_all_scripts():
    total = failed = 0
    for path in SCRIPTS:
        n, failures, _ = run_counting(path)
        total += n
        failed += len(failures)
    print(f"scripts2010/pg_*.sot: {total - failed} / {total} commands succeed ({(total - failed) / total:.1%})")
    assert len(SCRIPTS) == 5 and total > 250
    assert (total - failed) / total == 1.0


def test_the_sessions_did_what_they_say():
    """The walk walked (three steps of 0.2 m, the feet side by side), the arc turned, the on-line walks
    took the steps sent while walking, the estimators saw the kinematic robot."""
    it = run_counting(SCRIPTS[[p.name for p in SCRIPTS].index("pg_walk.sot")])[2]
    assert it.value("pg.inprocess") == 0
    lf, rf = it.value("dyn.lleg"), it.value("dyn.rleg")
    for foot in (lf, rf):  # the kinematic robot walked
        assert foot[0, 3] == pytest.approx(0.6 - 0.00885, abs=2e-3)
    assert it.value("dyn.com")[0] == pytest.approx(0.6, abs=0.02)
    arc = run_counting(SCRIPTS[[p.name for p in SCRIPTS].index("pg_arc.sot")])[2]
    r = arc.value("pg.rightfootref")[:3, :3]
    assert np.degrees(np.arctan2(r[1, 0], r[0, 0])) == pytest.approx(30.0)
    online = run_counting(SCRIPTS[[p.name for p in SCRIPTS].index("pg_online.sot")])[2]
    assert any(x > 0.05 for x, _, _ in online.pool.entities["steppg"].sent)
    assert online.value("pg.leftfootref")[0, 3] > 0.05
    est = run_counting(SCRIPTS[[p.name for p in SCRIPTS].index("pg_estimation.sot")])[2]
    state = est.value("OpenHRP.state")
    np.testing.assert_allclose(est.value("waistpose.attitude"), state[3:6], atol=1e-9)
