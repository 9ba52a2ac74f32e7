"""One tick (issue 20): one ordered after-tick list, one fault hold for both robots, play/timestep/set/resize
declared once in RobotBase."""

from __future__ import annotations

import numpy as np
import pytest

from sotshell import Interpreter
from sotshell.errors import SotError
from sotshell.robots.device import Device
from sotshell.robots.robot_simu import FAULT, NONFINITE, RobotBase, RobotSimu


def _robot(lines: list) -> Interpreter:
    it = Interpreter(robot="talos", sink=lambda text: lines.append(("say", text)))
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control")
    return it


def test_after_a_tick_periodic_calls_then_listeners_in_order_and_a_new_listener_from_the_next_tick():
    lines: list = []
    it = _robot(lines)
    it.pool.session.add_after_tick(lambda t: lines.append(("first", t)))
    it.execute('OpenHRP.periodicCall addCmd "echo periodic"')
    it.execute("OpenHRP.play 1")
    assert [x for x in lines if x[0] != "say" or x[1] == "periodic"] == [("say", "periodic"), ("first", 1)]
    it.pool.session.add_after_tick(lambda t: lines.append(("second", t)))
    lines.clear()
    it.execute("OpenHRP.play 1")
    assert lines == [("say", "periodic"), ("first", 2), ("second", 2)]


def test_one_fault_hold_with_two_kinds():
    """RobotSimu's play refuses a nan control (an error of the tick); in the background it is held, as a
    Device holds one even in play: the same FaultHold, counted per kind, one warning, one note at the end."""
    lines: list = []
    it = _robot(lines)
    robot = it.pool.entities["OpenHRP"]
    it.execute("u.[] 20 nan")
    with pytest.raises(SotError, match="OpenHRP.control contains nan or inf"):
        it.execute("OpenHRP.play 1")
    assert robot.hold_reason is None and it.pool.time == 0
    s0 = robot.state.value.copy()
    for _ in range(3):
        robot.tick(hold=True)
    np.testing.assert_array_equal(robot.state.value, s0)
    assert robot.held_ticks == robot.fault_hold.ticks[FAULT] == 3 and "nan or inf" in robot.hold_reason
    it.execute("u.[] 20 0")
    robot.tick(hold=True)
    assert robot.hold_reason is None
    assert any("computes again (3 tick(s) held so far)" in str(x[1]) for x in lines)
    assert RobotSimu.holds_nonfinite_control is False and Device.holds_nonfinite_control is True
    assert robot.fault_hold.ticks[NONFINITE] == 0


def test_play_timestep_set_resize_are_declared_once():
    for name in ("play", "timestep", "set", "resize"):
        assert Device.commands()[name] is RobotBase.commands()[name] is RobotSimu.commands()[name]
