"""The floor: the control of a workload's .sot script written out by hand as one flat program, no graph.

Why: issue 20 asks how fast the graph could be if it cost nothing. This engine computes, step by step, the
same control as the sotshell engine (benchmarks/engines/sotshell_engine.py running benchmarks/scripts/*.sot)
with the same Pinocchio calls, the same feature maths (sotshell.control.features: dMc = oMd⁻¹·oMc, e = [p;
log3 R], J = [R·Jv; Jlog3(R)·Jω]) and the same solver (`HierarchySolver.solve_stacked`, the one a SOT calls),
into preallocated buffers, without any entity, signal or time stamp: what a compiled plan of the graph can at
best reach while it keeps Pinocchio's Python bindings and scipy's LAPACK. Its configuration stays that of the
sotshell engine to rounding (bench_floor.py measures and reports the difference), so its time is a floor, not
another controller. The robot integrates q ⊕ v·dt with `pin.integrate`, as the peers do.

Only the two equality workloads (`talos-paper-stack`, `g1-8-tasks`) are written out.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from benchmarks.workloads import Reference, Workload
from sotshell.control.features.joint_limits import DEFAULT_THRESHOLD as JOINT_LIMIT_THRESHOLD
from sotshell.control.solver import HierarchySolver


class FlatEngine:
    """The workload's stack as one hand-written program: Pinocchio, numpy, sotshell's solver; no graph."""

    name = "flat"
    strict = True

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        if workload.name not in ("talos-paper-stack", "g1-8-tasks"):
            raise ValueError(f"the flat engine has no program for {workload.name}")
        self.w, self.ref, self.robot = workload, ref, robot
        m = self.model = robot.model
        self.data = m.createData()
        self.q = ref.posture()
        nv = self.nv = m.nv
        self.gain = -workload.rate_hz  # every task's controlGain in the scripts: the dead-beat gain
        self.fid = {n: robot.joint_id(n) for n in ("left_foot", "right_foot", "left_hand", "right_hand", "waist",
                                                   "chest")}
        pin.framesForwardKinematics(m, self.data, self.q)
        start = {n: self.data.oMf[f].copy() for n, f in self.fid.items()}
        # the desired poses, as the scripts make them (initSdes / copy of the pose at the start): their inverse
        self.dinv = {n: s.inverse().homogeneous for n, s in start.items()}
        self.dmc = np.zeros((4, 4))
        self.post = self.q[7:].copy()  # `copy OpenHRP.state featurePosture.posture`
        self.solver = HierarchySolver(nv)
        self.out = np.zeros(nv)
        self.talos = workload.name == "talos-paper-stack"
        if self.talos:  # feet 12 > CoM 3 > left hand position 3 > posture nv-6
            self.rows = (12, 3, 3, nv - 6)
        else:  # joint limits (active rows) > feet 12 > CoM 3 + pelvis orientation 3 > hands 3 + 3 + torso 3 > posture
            up, lo = m.upperPositionLimit[7:], m.lowerPositionLimit[7:]
            w = up - lo
            self.g = 2.0 / w
            self.c = self.g * lo + 1.0
            self.bound = 1.0 - 2.0 * JOINT_LIMIT_THRESHOLD
            self.nl = np.zeros(nv - 6)
            self.absn = np.zeros(nv - 6)
            self.mask = np.zeros(nv - 6, dtype=bool)
            self.limit_rows = -1  # the active joint-limit rows of the last step (where the posture rows start)
        # (G1: room for every joint-limit row above the others)
        self.J = np.zeros((12 + 3 + 3 + nv - 6, nv) if self.talos else (nv - 6 + 12 + 6 + 9 + nv - 6, nv))
        self.e = np.zeros(self.J.shape[0])
        self.lams = (workload.damping,) * (4 if self.talos else 5)
        if self.talos:
            self.J[18:, 6:] = np.eye(nv - 6)  # the posture's rows [0 I], written once

    def _pose(self, name: str, r: int, block: slice) -> None:
        """The rows of a FeaturePoint6d toward a fixed desired pose (frame `desired`): dMc = oMd⁻¹·oMc,
        e = [p; log3 R] and J = [R·Jv; Jlog3(R)·Jω], the rows of `block` (0:6, 0:3 or 3:6), at row r."""
        m, d, J, e, dmc = self.model, self.data, self.J, self.e, self.dmc
        fid = self.fid[name]
        M = pin.updateFramePlacement(m, d, fid).homogeneous
        nu = pin.getFrameJacobian(m, d, fid, pin.LOCAL)
        np.dot(self.dinv[name], M, out=dmc)
        R = dmc[:3, :3]
        k = r
        if block.start == 0:
            e[k:k + 3] = dmc[:3, 3]
            np.dot(R, nu[:3], out=J[k:k + 3])
            k += 3
        if block.stop == 6:
            e[k:k + 3] = pin.log3(R)
            np.dot(pin.Jlog3(R), nu[3:], out=J[k:k + 3])

    def _toward_point(self, name: str, r: int, t: float) -> None:
        """The 3 rows of a position task toward the workload's moving point for `name`, in the world's axes (the
        desired orientation the world's: e = p − p*, J = R·Jv), at row r."""
        m, d = self.model, self.data
        fid = self.fid[name]
        M = pin.updateFramePlacement(m, d, fid).homogeneous
        np.subtract(M[:3, 3], self.ref.position(name, t), out=self.e[r:r + 3])
        np.dot(M[:3, :3], pin.getFrameJacobian(m, d, fid, pin.LOCAL)[:3], out=self.J[r:r + 3])

    def step(self, k: int) -> None:
        t = (k + 1) * self.w.dt
        m, d, q, J, e, ref = self.model, self.data, self.q, self.J, self.e, self.ref
        pin.computeJointJacobians(m, d, q)
        if self.talos:
            self._pose("left_foot", 0, slice(0, 6))
            self._pose("right_foot", 6, slice(0, 6))
            J[12:15] = pin.jacobianCenterOfMass(m, d, False)
            np.subtract(pin.centerOfMass(m, d, pin.POSITION, False), ref.position("com", t), out=e[12:15])
            self._toward_point("left_hand", 15, t)
            np.subtract(q[7:], self.post, out=e[18:])
            np.multiply(e, self.gain, out=e)
            v = self.solver.solve_stacked(J, e, self.rows, self.lams, None, out=self.out)
        else:
            v = self._g1(t)
        self.q = pin.integrate(m, q, v * self.w.dt)

    def _g1(self, t: float) -> np.ndarray:
        m, d, q, J, e, ref = self.model, self.data, self.q, self.J, self.e, self.ref
        nv = self.nv
        # FeatureJointLimits (selec #6:): the active rows of n − clip(n, −b, b), n = g q − c
        n = np.multiply(q[7:], self.g, out=self.nl)
        n -= self.c
        act = np.greater(np.abs(n, out=self.absn), self.bound, out=self.mask).nonzero()[0]
        a = act.size
        if a:
            na = n[act]
            e[:a] = na - np.clip(na, -self.bound, self.bound)
            J[:a] = 0.0
            J[np.arange(a), act + 6] = self.g[act]
        r = a
        self._pose("left_foot", r, slice(0, 6))
        self._pose("right_foot", r + 6, slice(0, 6))
        r += 12
        J[r:r + 3] = pin.jacobianCenterOfMass(m, d, False)
        np.subtract(pin.centerOfMass(m, d, pin.POSITION, False), ref.position("com", t), out=e[r:r + 3])
        self._pose("waist", r + 3, slice(3, 6))
        r += 6
        self._pose("left_hand", r, slice(0, 3))
        self._toward_point("right_hand", r + 3, t)
        self._pose("chest", r + 6, slice(3, 6))
        r += 9
        if a != self.limit_rows:  # the posture's rows [0 I] move with the joint-limit rows above them
            J[r:r + nv - 6] = 0.0
            J[r:r + nv - 6, 6:] = np.eye(nv - 6)
            self.limit_rows = a
        np.subtract(q[7:], self.post, out=e[r:r + nv - 6])
        r += nv - 6
        np.multiply(e[:r], self.gain, out=e[:r])
        return self.solver.solve_stacked(J[:r], e[:r], (a, 12, 6, 9, nv - 6), self.lams, None, out=self.out)

    def current_q(self) -> np.ndarray:
        return self.q.copy()

    def info(self) -> dict[str, Any]:
        return {"formulation": "the script's stack, hand-written: no graph (the floor of a compiled plan)",
                "kinematics": "Pinocchio", "solver": "sotshell HierarchySolver.solve_stacked"}
