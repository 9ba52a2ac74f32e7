"""Signals of the 2010 robot entities beside `state`: what `RobotSimu` (and the MuJoCo `Device`) give besides
the integrated state, and the input kind they need.

`KinematicZmp`: what `RobotSimu.zmp` reads while nothing is plugged into it (an input with a fallback,
`add_input(..., fallback=)`): `plug pg.zmpref OpenHRP.zmp` (the 2010 scripts send the ZMP reference to the
robot) passes that reference through; unplugged, it reads the ZMP of the kinematic motion.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin


if TYPE_CHECKING:
    from .model import RobotModel


class KinematicZmp:
    """The ZMP on z = 0 of a kinematic motion: the Newton-Euler wrench of (q, v, a) at the world origin,
    (−n_y, n_x) / f_z, as `Dynamic.zmp` computes it; v is the last control, a its change over one period."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.data = robot.model.createData()
        nv = robot.nv
        self.v = np.zeros(nv)
        self.v_prev = np.zeros(nv)
        self.tracking = False  # the controls are recorded once the ZMP has been read

    def record(self, u: np.ndarray) -> None:
        self.v_prev, self.v = self.v, self.v_prev
        np.copyto(self.v, u)

    def __call__(self, state: np.ndarray, dt: float) -> np.ndarray:
        self.tracking = True
        m, d = self.robot.model, self.data
        if state.shape != (self.robot.nv,):
            return np.zeros(3)
        q = self.robot.state_to_q(state)
        a = (self.v - self.v_prev) / dt
        tau = pin.rnea(m, d, q, self.v, a)
        pin.forwardKinematics(m, d, q)
        w = d.oMi[1].act(pin.Force(tau[:6]))
        f, n = w.linear, w.angular
        if abs(f[2]) > 1e-9:
            return np.array([-n[1] / f[2], n[0] / f[2], 0.0])
        c = pin.centerOfMass(m, d, q, False)
        return np.array([c[0], c[1], 0.0])
