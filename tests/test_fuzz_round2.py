"""The findings of the second fuzzing round (issue 24), each as the line that found it: internal errors
(a WSOT's control with every task popped, FeaturePoint6dRelative.dotposition), failed commands that changed
the graph (a failed `compute X T`, a refused `loadPlugin`, a failed `initSdes`, a failing `OpenHRP.inc`),
and the 1 MB line."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from benchmarks import fuzz_lines as F
from sotshell import Interpreter, SotError
from sotshell.language.parser import MAX_LINE_CHARS, parse_script


@pytest.fixture
def graph(tmp_path):
    with F.in_directory(tmp_path):
        it = F.fresh()
        yield it
        F.close(it)


def judged(it: Interpreter, line: str) -> F.Result:
    res = F.Result()
    F.judge(it, line, res, hang_s=0)
    return res


@pytest.mark.parametrize("cls", ["SOT", "WSOT"])
def test_the_control_of_a_stack_with_every_task_popped_is_q0_or_zero(graph, cls):
    it = graph
    it.execute(f"new {cls} s2\nsot.pop\nsot.pop\nsot.pop\nsot.pop\nsot.pop")
    for name in ("sot", "s2"):
        res = judged(it, f"compute {name}.control")
        assert res.ok == 1 and res.internal == 0, res.examples
        u = it.value(f"{name}.control")
        assert u.shape == (38,) and not u.any()
    it.execute("set s2.q0 [38](" + ",".join(["0.5"] + ["0"] * 37) + ")")
    assert it.value("s2.control")[0] == 0.5  # (no row: the free motion itself)


def test_dotposition_of_a_relative_feature_prints_an_empty_matrix(graph):
    out = []
    it = Interpreter(robot="talos", sink=out.append)
    it.execute("new FeaturePoint6dRelative fx\nfx.dotposition\nget fx.dotpositionRef")
    assert out == ["[0,0]()", "fx.dotpositionRef = [0,0]()"]
    res = judged(graph, "new FeaturePoint6dRelative fy")
    assert res.ok == 1
    assert judged(graph, "fy.dotposition").internal == 0


def test_a_failed_compute_at_a_later_time_leaves_the_clock():
    it = Interpreter()
    it.execute("new Add<vector> a\nnew VectorConstant v\nv.resize 2")
    with pytest.raises(SotError, match="not plugged"):
        it.execute("compute a.out 5")
    assert it.pool.time == 0
    it.execute("compute v.out 7")  # (without a robot the read moves the clock: what succeeds still does)
    assert it.pool.time == 7


PLUGIN = '''
import gc
from sotshell.graph.entity import Entity
from sotshell.graph.pool import Pool


class Breaker(Entity):
    class_name = "Breaker"


def register(factory):
    factory.register("Breaker", Breaker)
    # and, as a careless plugin could, a change that breaks the running control: the command is refused
    for pool in [o for o in gc.get_objects() if isinstance(o, Pool)]:
        u = pool.entities.get("breakme")
        if u is not None:
            u.set(__import__("numpy").zeros(3))
'''


def test_a_loadplugin_refused_while_the_robot_runs_leaves_no_class(tmp_path):
    (tmp_path / "breaker.py").write_text(PLUGIN)
    it = Interpreter(robot="talos", sink=lambda t: None)
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant breakme\nbreakme.resize 38\n"
               "plug breakme.out OpenHRP.control\nOpenHRP.start")
    try:
        time.sleep(0.05)
        with pytest.raises(SotError, match="refused while OpenHRP runs"):
            it.execute(f"loadPlugin {tmp_path / 'breaker.py'}", "s.sot")
        assert not it.pool.factory.has("Breaker")
        assert str(tmp_path / "breaker.py") not in it.plugins.loaded
        assert it.value("breakme.out").shape == (38,)
        assert "Breaker" not in it.execute("factory list")
    finally:
        it.execute("OpenHRP.stop")


def test_a_failed_initsdes_leaves_the_desired_feature_plugged(graph):
    it = graph
    before = it.pool.get("featureLfDes").position.source
    res = judged(it, "featureLfDes.initSdes featureLf")  # featureLf's sdes is featureLfDes: a loop
    assert res.errors == 1 and res.changed == 0, res.examples
    assert it.pool.get("featureLfDes").position.source is before
    with pytest.raises(SotError, match="loop of desired features"):
        it.execute("set featureLfDes.sdes featureLf")


def test_a_failing_inc_leaves_the_state_and_the_clock(graph):
    it = graph
    it.execute("OpenHRP.periodicCall addSignal add.out\nunplug add.in1")
    robot = it.pool.get("OpenHRP")
    state, t, ticks = robot.state.value, it.pool.time, robot.ticks
    res = judged(it, "OpenHRP.inc")
    assert res.errors == 1 and res.changed == 0, res.examples
    assert robot.state.value is state and it.pool.time == t and robot.ticks == ticks
    with pytest.raises(SotError, match="the tick is undone"):
        it.execute("OpenHRP.inc")
    it.execute("set add.in1 [3](0,0,0)\nOpenHRP.inc")  # fixed: the tick runs
    assert it.pool.time == t + 1 and not np.array_equal(robot.previousState.value, np.zeros(0))


def test_a_megabyte_line_is_refused_at_once_with_its_place():
    it = Interpreter(sink=lambda t: None)
    line = "echo " + " ".join(["w"] * 500_000)
    t0 = time.perf_counter()
    with pytest.raises(SotError) as e:
        it.execute(f"echo first\n{line}\necho third\n", "big.sot")
    assert time.perf_counter() - t0 < 5.0  # (refused before the parser: about a millisecond; Lark took minutes)
    assert (e.value.loc.line, e.value.loc.column) == (2, MAX_LINE_CHARS + 1)
    assert "line too long" in e.value.message and f"{MAX_LINE_CHARS:,}" in e.value.message
    script = parse_script(f"echo first\n{line}\necho third\n", "big.sot")
    assert len(script.statements) == 2 and len(script.errors) == 1  # the other lines still read


def test_a_line_at_the_limit_parses():
    """(Its time, about half a second, is measured by benchmarks/long_lines.py.)"""
    words = (MAX_LINE_CHARS - 5) // 2
    line = "echo " + " ".join(["w"] * words)
    assert len(line) <= MAX_LINE_CHARS
    script = parse_script(line + "\n", "long.sot")
    assert not script.errors and len(script.statements[0].args) == words


def test_the_limit_is_documented():
    text = (Path(__file__).resolve().parents[1] / "docs" / "language.md").read_text()
    assert f"{MAX_LINE_CHARS:,} characters" in text


def test_a_computed_fallback_is_not_a_change(graph):
    """OpenHRP.zmp unplugged holds the kinematic ZMP it computed when read: a failed read that pulled it
    changed no constant of the graph (found by the second 100,000 lines: the judge counted it)."""
    it = graph
    it.execute("plug vc.out dyn.position")
    before = F.fingerprint(it)
    z0 = it.pool.get("OpenHRP").zmp.value.copy()
    it.execute("OpenHRP.zmp")  # the fallback computed: the ZMP of the posture, not the initial zeros
    assert not np.array_equal(it.pool.get("OpenHRP").zmp.value, z0)
    assert F.fingerprint(it) == before
    res = judged(it, "featureCom.errordot")
    assert res.errors == 1 and res.changed == 0, res.examples
