"""pink (PyPI `pin-pink`): Pinocchio-based differential IK, tasks as weighted costs of one QP.

Written as pink's documentation and examples show: a `pink.Configuration`, one `FrameTask` per frame
(position-only / orientation-only tasks by a zero cost on the other part), a `ComTask`, a `PostureTask`,
`pink.solve_ik(configuration, tasks, dt, solver="daqp")` then `configuration.integrate_inplace(v, dt)`.
Joint limits: pink's defaults (configuration and velocity limits) when the workload has limits, none
(`limits=[]`) otherwise, as for every engine of that workload.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pink
from pink.tasks import ComTask, FrameTask, PostureTask

from benchmarks.workloads import Reference, Workload

SOLVER = "daqp"


class PinkEngine:
    """The workload's tasks, weighted (TaskSpec.weight), solved by pink."""

    name = "pink"
    strict = False

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        self.workload, self.ref, self.dt = workload, ref, workload.dt
        model = robot.model.copy()  # pink adds attributes (limits, tangent space) to the model it is given
        self.configuration = pink.Configuration(model, model.createData(), ref.posture())
        self.tasks: list[Any] = []
        self.moving: list[tuple[str, Any]] = []
        for spec in workload.tasks:
            w = spec.weight
            if spec.kind in ("frame6d", "position", "orientation"):
                task = FrameTask(
                    ref.frame_name(spec.name),
                    position_cost=w if spec.kind != "orientation" else 0.0,
                    orientation_cost=w if spec.kind != "position" else 0.0,
                )
                task.set_target(ref.placement(spec.name, 0.0))
            elif spec.kind == "com":
                task = ComTask(cost=w)
                task.set_target(ref.position(spec.name, 0.0))
            elif spec.kind == "posture":
                task = PostureTask(cost=w)
                task.set_target(ref.posture())
            else:  # pragma: no cover - workloads only use the kinds above
                raise ValueError(f"pink engine: unknown task kind {spec.kind!r}")
            self.tasks.append(task)
            if spec.motion is not None:
                self.moving.append((spec.name, task))
        self.limits = None if workload.limits else []

    def step(self, k: int) -> None:
        t = (k + 1) * self.dt
        ref = self.ref
        for name, task in self.moving:
            if isinstance(task, FrameTask):
                task.set_target(ref.placement(name, t))
            else:
                task.set_target(ref.position(name, t))
        v = pink.solve_ik(self.configuration, self.tasks, self.dt, solver=SOLVER, limits=self.limits)
        self.configuration.integrate_inplace(v, self.dt)

    def current_q(self) -> np.ndarray:
        return np.array(self.configuration.q)

    def info(self) -> dict[str, Any]:
        return {
            "qp_solver": SOLVER,
            "timed_step": "set the moving targets, pink.solve_ik, configuration.integrate_inplace (with its "
            "forward kinematics and Jacobians)",
            "limits": "pink defaults (configuration, velocity)" if self.workload.limits else "none",
            "formulation": "weighted QP (one level)",
        }
