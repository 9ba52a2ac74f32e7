"""DAQP's hierarchical mode: strict priorities as a lexicographic QP (Arnström et al.), tasks from Pinocchio.

The hierarchical QP is what DAQP's documentation shows: no cost (H = f = None), the levels stacked in A with
`break_points` (cumulative row counts), level constraints soft (`sense` 8) so that each level is satisfied
at best in the null space left by the levels above; joint limits, when the workload has them, are hard
simple bounds on v (the first `nv` bounds, level 0). Task rows as a Pinocchio user writes them:
frame poses by log6 in the local frame with `Jlog6`, positions in the world, orientations by log3 with
`Jlog3`, the CoM by `jacobianCenterOfMass`, the posture on the joint coordinates; every row asks for the
dead-beat velocity J v = -e / dt. Then q <- q (+) v dt (`pin.integrate`).
"""

from __future__ import annotations

from typing import Any

import daqp
import numpy as np
import pinocchio as pin

from benchmarks.workloads import POLYGON_MARGIN, Reference, Workload, support_edges

SOFT = 8  # DAQP sense: soft constraint (the hierarchical levels)
HARD = 0  # DAQP sense: inequality (the joint limits)
LIMIT_GAIN = 0.95  # fraction of the distance to a position limit allowed in one step (mink's default)


class DaqpEngine:
    """The workload's priority levels (TaskSpec.level) solved by DAQP's hierarchical QP."""

    name = "daqp"
    strict = True

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        self.workload, self.ref, self.dt = workload, ref, workload.dt
        self.model = robot.model
        self.data = self.model.createData()
        self.q = ref.posture()
        nv = self.nv = self.model.nv
        self.tasks = [t for level in workload.levels() for t in level]
        rows = [t.dim if t.dim > 0 else nv - 6 for t in self.tasks]
        self.offsets = np.concatenate([[0], np.cumsum(rows)]).astype(int)
        m = int(self.offsets[-1])
        self.A = np.zeros((m, nv))
        self.b = np.zeros(m)
        nb = nv if workload.limits else 0
        self.nb = nb
        self.bu = np.empty(nb + m)
        self.bl = np.empty(nb + m)
        self.sense = np.full(nb + m, SOFT, dtype=np.int32)
        self.sense[:nb] = HARD
        ends: list[int] = [nb] if nb else []
        end = 0
        for level in workload.levels():
            end += sum(t.dim if t.dim > 0 else nv - 6 for t in level)
            ends.append(nb + end)
        self.break_points = np.array(ends, dtype=np.int32)
        if nb:
            self.bu[:6], self.bl[:6] = 1e30, -1e30
            self.vmax = self.model.velocityLimit[6:].copy()
            self.qmin = self.model.lowerPositionLimit[7:].copy()
            self.qmax = self.model.upperPositionLimit[7:].copy()
        self.fids = {t.name: ref.frame_ids[t.name] for t in self.tasks if t.frame is not None}
        self.rot = {t.name: ref.rotation(t.name) for t in self.tasks if t.kind == "orientation"}
        for task, r0 in zip(self.tasks, self.offsets[:-1]):
            if task.kind == "posture":
                self.A[r0 : r0 + nv - 6, 6:] = np.eye(nv - 6)
        self.exitflag = 1
        self.lam: np.ndarray | None = None  # the last solve's multipliers
        self.robot = robot
        self.one_sided = [(int(r0), int(r1)) for t, r0, r1 in zip(self.tasks, self.offsets[:-1], self.offsets[1:])
                          if t.kind == "com_polygon"]

    def step(self, k: int) -> None:
        t = (k + 1) * self.dt
        m, d, q, ref, A, b, inv_dt = self.model, self.data, self.q, self.ref, self.A, self.b, 1.0 / self.dt
        pin.computeJointJacobians(m, d, q)
        pin.updateFramePlacements(m, d)
        for task, r0, r1 in zip(self.tasks, self.offsets[:-1], self.offsets[1:]):
            kind = task.kind
            if kind == "frame6d":
                fid = self.fids[task.name]
                err = ref.placement(task.name, t).actInv(d.oMf[fid])
                A[r0:r1] = pin.Jlog6(err) @ pin.getFrameJacobian(m, d, fid, pin.LOCAL)
                b[r0:r1] = -inv_dt * pin.log6(err).vector
            elif kind == "position":
                fid = self.fids[task.name]
                A[r0:r1] = pin.getFrameJacobian(m, d, fid, pin.LOCAL_WORLD_ALIGNED)[:3]
                b[r0:r1] = -inv_dt * (d.oMf[fid].translation - ref.position(task.name, t))
            elif kind == "orientation":
                fid = self.fids[task.name]
                r_err = self.rot[task.name].T @ d.oMf[fid].rotation
                e = pin.log3(r_err)
                A[r0:r1] = pin.Jlog3(r_err) @ pin.getFrameJacobian(m, d, fid, pin.LOCAL)[3:]
                b[r0:r1] = -inv_dt * e
            elif kind == "com":
                A[r0:r1] = pin.jacobianCenterOfMass(m, d, False)
                b[r0:r1] = -inv_dt * (d.com[0] - ref.position(task.name, t))
            elif kind == "com_polygon":  # n_i.Jc_xy v <= (d_i - margin - n_i.c) / dt (upper bounds only)
                n, off = support_edges(self.robot, d)
                k = n.shape[0]
                c = pin.centerOfMass(m, d, q, False)
                A[r0:r1] = 0.0
                A[r0 : r0 + k] = n @ pin.jacobianCenterOfMass(m, d, False)[:2]
                b[r0:r1] = 1e30
                b[r0 : r0 + k] = inv_dt * (off - POLYGON_MARGIN - n @ c[:2])
            else:  # posture: the identity rows on the joints were written once
                b[r0:r1] = -inv_dt * (q[7:] - ref.q0[7:])
        nb = self.nb
        if nb:
            self.bu[6:nb] = np.minimum(self.vmax, LIMIT_GAIN * inv_dt * (self.qmax - q[7:]))
            self.bl[6:nb] = np.maximum(-self.vmax, LIMIT_GAIN * inv_dt * (self.qmin - q[7:]))
        self.bu[nb:] = b
        self.bl[nb:] = b
        for r0, r1 in self.one_sided:
            self.bl[nb + r0 : nb + r1] = -1e30
        v, _, self.exitflag, info = self._solve(A)
        self.lam = info["lam"]
        if self.exitflag < 0:
            raise RuntimeError(f"DAQP hierarchical solve failed (exitflag {self.exitflag}) at step {k}")
        self.q = pin.integrate(m, q, v * self.dt)

    def _solve(self, A: np.ndarray) -> tuple:
        return daqp.solve(None, None, A, self.bu, self.bl, self._sense(), self.break_points)

    def _sense(self) -> np.ndarray:
        """The senses DAQP starts from: the levels' and the hard bounds' (every solve from scratch, as in DAQP's
        documentation)."""
        return self.sense

    def current_q(self) -> np.ndarray:
        return self.q.copy()

    def info(self) -> dict[str, Any]:
        return {
            "formulation": f"hierarchical QP, {len(self.workload.levels())} task levels"
            + (" + hard joint-limit bounds" if self.nb else ""),
            "kinematics": "Pinocchio",
            "timed_step": "Pinocchio kinematics and Jacobians, the task rows, daqp.solve, pin.integrate",
        }


class DaqpWarmEngine(DaqpEngine):
    """The same, each solve started from the last one's working set: the rows of nonzero multiplier marked
    active in `sense` (bit 1), those of negative multiplier at their lower bound (bit 2), as DAQP's `sense`
    documents for a warm start. What sotshell's HQP stack does with DAQP (sotshell/control/hqp.py), so that the
    two are compared with the same solver doing the same work."""

    name = "daqp-warm"

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        super().__init__(workload, robot, ref)
        self.warm = np.empty_like(self.sense)

    def _sense(self) -> np.ndarray:
        if self.lam is None:
            return self.sense
        w = self.warm
        w[...] = self.sense
        w[self.lam != 0.0] |= 1
        w[self.lam < 0.0] |= 2
        return w

    def info(self) -> dict[str, Any]:
        return dict(super().info(), warm_start="the last solve's working set, through sense")


class DaqpOneNormEngine(DaqpWarmEngine):
    """The same again, and a task level of equalities that the answer does not meet solved with its rows turned to
    rows of one norm (an orthogonal turn: the same least squares), as sotshell's HQP stack solves it: DAQP measures
    a level's least squares in rows of unit norm, so that without it the level it cannot meet is met in that
    metric, not the hierarchy's (talos-limits' hand out of reach: 2.6 % further, docs/inequalities.md). A level is
    turned from the step it is first unmet on (solved again then) and stays so."""

    name = "daqp-one-norm"

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        super().__init__(workload, robot, ref)
        self.levels = []  # the equality task levels of two rows or more: (first row, end) in A
        r = 0
        for level in workload.levels():
            m = sum(t.dim if t.dim > 0 else self.nv - 6 for t in level)
            if m > 1 and all(t.kind != "com_polygon" for t in level):
                self.levels.append((r, r + m))
            r += m
        self.turned: set[int] = set()
        self.At = np.empty_like(self.A)

    def _solve(self, A: np.ndarray) -> tuple:
        from sotshell.control.hqp import UNMET_TOL, of_one_norm

        At, nb = self.At, self.nb
        At[...] = A
        for k in self.turned:
            self._turn(k)
        out = daqp.solve(None, None, At, self.bu, self.bl, self._sense(), self.break_points)
        v = np.asarray(out[0])
        unmet = []
        for k, (a, b) in enumerate(self.levels):
            e = self.bu[nb + a:nb + b]
            if k not in self.turned and np.any(np.abs(At[a:b] @ v - e) > UNMET_TOL * (1.0 + np.abs(e))) \
                    and not of_one_norm(At[a:b]):
                unmet.append(k)
        if not unmet:
            return out
        for k in unmet:
            self.turned.add(k)
            self._turn(k)
        return daqp.solve(None, None, At, self.bu, self.bl, self.sense, self.break_points)

    def _turn(self, k: int) -> None:
        """Level k's rows (in At) and targets turned to rows of one norm (sotshell's `_equalize_rows`)."""
        from sotshell.control.hqp import _equalize_rows

        a, b = self.levels[k]
        nb = self.nb
        _equalize_rows(self.At[a:b], self.bu[nb + a:nb + b])
        self.bl[nb + a:nb + b] = self.bu[nb + a:nb + b]

    def info(self) -> dict[str, Any]:
        return dict(super().info(), unmet_levels="turned to rows of one norm, as sotshell's stack does")
