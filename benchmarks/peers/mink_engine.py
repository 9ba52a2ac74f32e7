"""mink: MuJoCo-based differential IK, tasks as weighted costs of one QP.

Written as mink's documentation and examples show: a `mink.Configuration` on the MuJoCo model (compiled
by sotshell from the same URDF as the Pinocchio model: `sotshell.robots.sim.mujoco_model`), `FrameTask`s on sites
at the named frames, a `ComTask`, a `PostureTask`, `mink.solve_ik(configuration, tasks, dt, solver="daqp",
limits=...)` then `configuration.integrate_inplace(v, dt)`. Joint limits: `ConfigurationLimit` and
`VelocityLimit` (the URDF's velocities) when the workload has limits, none (`limits=[]`) otherwise.
"""

from __future__ import annotations

from typing import Any

import mink
import numpy as np

from benchmarks.workloads import POLYGON_MARGIN, Reference, Workload
from sotshell.robots.sim.mujoco_model import FRAME_SITE_PREFIX, build_mujoco_model

SOLVER = "daqp"


def _se3(placement) -> mink.SE3:
    return mink.SE3.from_rotation_and_translation(
        mink.SO3.from_matrix(placement.rotation), placement.translation
    )


class PolygonLimit(mink.Limit):
    """The CoM inside the support polygon of both soles, POLYGON_MARGIN inside every edge: mink has no such
    limit, so it is written as its own `Limit` would be (n_iᵀ J_c,xy Δq <= d_i − margin − n_iᵀ c_xy)."""

    def __init__(self, robot, model) -> None:
        from sotshell.control.support_polygon import convex_hull, edges

        self._hull, self._edges = convex_hull, edges
        feet = robot.description.feet
        sx, sy = feet.sole_size[0] / 2, feet.sole_size[1] / 2
        cx, cy = feet.sole_center
        self.corners = np.array([[cx + sx, cy + sy], [cx - sx, cy + sy], [cx - sx, cy - sy], [cx + sx, cy - sy]])
        self.sites = [model.site(FRAME_SITE_PREFIX + f).id for f in ("left_foot", "right_foot")]
        self.jac = np.empty((3, model.nv))

    def compute_qp_inequalities(self, configuration: mink.Configuration, dt: float) -> mink.Constraint:
        import mujoco

        data = configuration.data
        pts = [self.corners @ data.site_xmat[i].reshape(3, 3)[:2, :2].T + data.site_xpos[i][:2] for i in self.sites]
        n, off = self._edges(self._hull(np.vstack(pts)))
        mujoco.mj_jacSubtreeCom(configuration.model, data, self.jac, 1)
        c = data.subtree_com[1]
        return mink.Constraint(G=n @ self.jac[:2], h=off - POLYGON_MARGIN - n @ c[:2])


class MinkEngine:
    """The workload's tasks, weighted (TaskSpec.weight), solved by mink on the MuJoCo model."""

    name = "mink"
    strict = False

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        self.workload, self.ref, self.dt = workload, ref, workload.dt
        self.mj = build_mujoco_model(robot)
        model = self.mj.model
        qpos = np.zeros(model.nq)
        self.mj.q_to_qpos(ref.posture(), qpos)
        self.configuration = mink.Configuration(model, qpos)
        self.tasks: list[Any] = []
        self.moving: list[tuple[str, Any]] = []
        polygon = False
        for spec in workload.tasks:
            w = spec.weight
            if spec.kind == "com_polygon":  # a limit (an inequality of the QP), not a task
                polygon = True
                continue
            if spec.kind in ("frame6d", "position", "orientation"):
                task = mink.FrameTask(
                    FRAME_SITE_PREFIX + spec.frame,
                    "site",
                    position_cost=w if spec.kind != "orientation" else 0.0,
                    orientation_cost=w if spec.kind != "position" else 0.0,
                )
                task.set_target(_se3(ref.placement(spec.name, 0.0)))
            elif spec.kind == "com":
                task = mink.ComTask(cost=w)
                task.set_target(ref.position(spec.name, 0.0))
            elif spec.kind == "posture":
                task = mink.PostureTask(model, cost=w)
                task.set_target(qpos.copy())
            else:  # pragma: no cover - workloads only use the kinds above
                raise ValueError(f"mink engine: unknown task kind {spec.kind!r}")
            self.tasks.append(task)
            if spec.motion is not None:
                self.moving.append((spec.name, task))
        self.limits: list[Any] = []
        if workload.limits:
            vmax = robot.model.velocityLimit[6:]
            velocities = {n: float(v) for n, v in zip(robot.actuated_joint_names, vmax)}
            self.limits = [mink.ConfigurationLimit(model), mink.VelocityLimit(model, velocities)]
        if polygon:
            self.limits.append(PolygonLimit(robot, model))

    def step(self, k: int) -> None:
        t = (k + 1) * self.dt
        ref = self.ref
        for name, task in self.moving:
            if isinstance(task, mink.FrameTask):
                task.set_target(_se3(ref.placement(name, t)))
            else:
                task.set_target(ref.position(name, t))
        v = mink.solve_ik(self.configuration, self.tasks, self.dt, solver=SOLVER, limits=self.limits)
        self.configuration.integrate_inplace(v, self.dt)

    def current_q(self) -> np.ndarray:
        return self.mj.qpos_to_q(self.configuration.q)

    def info(self) -> dict[str, Any]:
        return {
            "qp_solver": SOLVER,
            "timed_step": "set the moving targets, mink.solve_ik, configuration.integrate_inplace (with its "
            "mj_kinematics and mj_comPos)",
            "model": "MuJoCo (same URDF)",
            "limits": "ConfigurationLimit + VelocityLimit" if self.workload.limits else "none",
            "formulation": "weighted QP (one level)",
        }
