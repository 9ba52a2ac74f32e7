"""A robot's own inputs are checked at the command, stopped or running (issue 24): `set ROBOT.state` of the
wrong size or not finite, `set ROBOT.control` of a size that is not the state's, refused at once with a
located message, the robot as it was; the next `play` is not where the mistake shows."""

from __future__ import annotations

import numpy as np
import pytest

from sotshell import Interpreter, SotError

ZEROS38 = "[38](" + ",".join(["0"] * 38) + ")"


@pytest.fixture(params=["RobotSimu", "Device"])
def robot(request):
    it = Interpreter(robot="talos", sink=lambda t: None)
    it.execute(f"new {request.param} OpenHRP")
    yield it
    for e in list(it.pool.entities.values()):
        e.on_destroy()


@pytest.mark.parametrize("line,col,message", [
    ("set OpenHRP.state [3](1,2,3)", 19, "the state has size 38"),
    ("set OpenHRP.state [38](" + ",".join(["nan"] + ["0"] * 37) + ")", 19, "nan or inf"),
    ("set OpenHRP.control [3](1,2,3)", 21, "a vector of size 38"),
    ("set OpenHRP.control [38](" + ",".join(["inf"] + ["0"] * 37) + ")", 21, "nan or inf"),
])
def test_a_wrong_state_or_control_is_refused_at_the_command(robot, line, col, message):
    it = robot
    r = it.pool.get("OpenHRP")
    state, control_set = r.state.value.copy(), r.control.is_set
    with pytest.raises(SotError) as e:
        it.execute(line, "s.sot")
    assert (e.value.loc.filename, e.value.loc.line, e.value.loc.column) == ("s.sot", 1, col)
    assert message in e.value.message
    assert np.array_equal(r.state.value, state) and r.control.is_set == control_set


def test_a_right_state_and_control_are_taken_and_play(robot):
    it = robot
    it.execute(f"set OpenHRP.control {ZEROS38}\nOpenHRP.play 2")
    assert it.pool.time == 2
    if it.pool.get("OpenHRP").class_name == "RobotSimu":
        it.execute(f"set OpenHRP.state {ZEROS38}")
        assert not it.value("OpenHRP.state").any()


def test_the_size_is_checked_while_the_robot_runs_too():
    it = Interpreter(robot="talos", sink=lambda t: None)
    it.execute(f"new RobotSimu OpenHRP\nset OpenHRP.control {ZEROS38}\nOpenHRP.start")
    try:
        with pytest.raises(SotError, match="refused while OpenHRP runs: .*size 38"):
            it.execute("set OpenHRP.state [3](1,2,3)")
        with pytest.raises(SotError, match="size 38"):
            it.execute("set OpenHRP.control [3](1,2,3)")
    finally:
        it.execute("OpenHRP.stop")
    assert it.value("OpenHRP.state").shape == (38,)
