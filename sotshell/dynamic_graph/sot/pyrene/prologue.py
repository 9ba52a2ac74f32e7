"""`dynamic_graph.sot.pyrene.prologue`: what sot-talos's prologue gives a session, `makeRobot()`: the
Pyrene Talos on the device `configure` chose (the kinematic robot, or the MuJoCo one), named PYRENE as the
real robot's device."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..core._classes import cls
from .robot import Robot


def makeRobot() -> Any:
    robot = Robot(name="talos", device=cls("Device")("PYRENE"), fromRosParam=True)
    robot.dynamic.com.recompute(0)
    com = robot.dynamic.com.value
    if robot.device.hasSignal("zmp") and robot.device.zmp.isPlugged() is False and robot.device.zmp.obj.is_input:
        robot.device.zmp.value = np.array((com[0], com[1], 0.0))
    return robot
