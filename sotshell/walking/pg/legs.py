"""The legs' IK of the pattern generator's articular mode (`legsref`): leg joints from the feet and CoM references.

Apart from the entity because it is a solver on the robot model (Pinocchio), not a signal or a command: the
entity calls `solve` once per tick that reads `legsref` (and once at initState, for the 2010 waist outputs).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from ...robots.model import RobotModel

__all__ = ["LegsIK"]


class LegsIK:
    """Leg joints from feet and CoM references: per-leg Newton steps, the waist moved onto the CoM.

    The upper body keeps the posture given at `reset`; the waist attitude is the generator's. Each call
    starts from the previous solution, so two CoM corrections and two Newton steps per leg and per call
    are enough at 5 ms (a reference moves a few millimetres per tick).
    """

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        m = self.model = robot.model
        self.data = m.createData()
        self.fids = [robot.joint_id("left_foot"), robot.joint_id("right_foot")]
        self.cols: list[np.ndarray] = []
        self.qidx: list[np.ndarray] = []
        for fid in self.fids:
            joints = [j for j in m.supports[m.frames[fid].parentJoint] if j > 1]
            self.cols.append(np.array([m.idx_vs[j] for j in joints]))
            self.qidx.append(np.array([m.idx_qs[j] for j in joints]))
        self.q = np.array(robot.reference_q)
        self.state = np.array(robot.reference_state)
        self.iterations = 0
        # a touch of damping keeps a stretched knee (the leg's singularity) finite
        self._damp = 1e-8 * np.eye(len(self.cols[0]))

    def reset(self, q: np.ndarray) -> None:
        self.q[:] = q

    def solve(self, left: np.ndarray, right: np.ndarray, com: np.ndarray, waist: np.ndarray,
              com_passes: int = 2, newton: int = 2) -> np.ndarray:
        m, d, q = self.model, self.data, self.q
        q[3:7] = pin.Quaternion(waist).coeffs()
        targets = (pin.SE3(left), pin.SE3(right))
        for _ in range(com_passes):
            c = pin.centerOfMass(m, d, q, False)
            q[0] += com[0] - c[0]
            q[1] += com[1] - c[1]
            q[2] += com[2] - c[2]
            for _ in range(newton):
                # one kinematics pass serves both legs: they are independent chains below the waist
                pin.computeJointJacobians(m, d, q)
                for target, fid, cols, qi in zip(targets, self.fids, self.cols, self.qidx, strict=True):
                    cur = pin.updateFramePlacement(m, d, fid)
                    err = pin.log6(cur.actInv(target)).vector
                    J = pin.getFrameJacobian(m, d, fid, pin.LOCAL)[:, cols]
                    q[qi] += np.linalg.solve(J.T @ J + self._damp, J.T @ err)
                    self.iterations += 1
        np.clip(q[7:], self.robot.lower_limits_q[7:], self.robot.upper_limits_q[7:], out=q[7:])
        return self.robot.q_to_state(q, out=self.state)
