"""sotshell: the workload's .sot script (benchmarks/scripts/) run through the whole signal graph.

The script builds the robot (`RobotSimu OpenHRP`, kinematic), `Dynamic`, the features, one `Task` per
priority level and the `SOT`. The engine then, each step, writes the moving references into the features'
inputs (`Input.set_value`, what `set` does) and ticks the robot (`OpenHRP.tick()`, what `OpenHRP.inc` does
without parsing the line): time + 1, one pull on `sot.control` (Dynamic's kinematics, every feature, task
and the hierarchical solve), the integration of the control. All of that is timed.

Script naming convention (one place, here): for a workload task `left_hand`, the feature is
`featureLeftHand`, its desired feature `featureLeftHandDes`; references go to
`featureXDes.position` (6-D poses), `featureX.reference` (position / orientation only),
`featureXDes.errorIN` (CoM), `featureX.posture` (posture) -- except where the script has a reference entity
`refX` (a `Compose<RPY+T>` plugged into `featureX.reference`): its roll-pitch-yaw `in1` is set once (zero for a
position task: the error and its rows in the world's axes, as the peers write them) and its translation `in2`
each step, a 3-vector instead of a 4x4 matrix that `set` would check for rigidity.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from benchmarks.workloads import Reference, Workload

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"


def camel(task: str) -> str:
    """`left_hand` -> `LeftHand`, `com` -> `Com`."""
    return "".join(p.capitalize() for p in task.split("_"))


def reference_signal(kind: str, task: str) -> str:
    """The input of the script that holds a task's reference (when there is no `ref<Task>` entity)."""
    c = camel(task)
    return {
        "frame6d": f"feature{c}Des.position",
        "position": f"feature{c}.reference",
        "orientation": f"feature{c}.reference",
        "com": f"feature{c}Des.errorIN",
        "posture": f"feature{c}.posture",
    }[kind]


class SotshellEngine:
    """The workload's strict stack, from its .sot script, ticked through sotshell's signal graph."""

    name = "sotshell"
    strict = True

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        from sotshell import Interpreter

        if workload.script is None:
            raise ValueError(f"workload {workload.name} has no .sot script")
        self.workload, self.ref, self.robot = workload, ref, robot
        self.script = SCRIPTS / workload.script
        self.it = Interpreter(robot=workload.robot)
        self.it.run_file(self.script)
        pool = self.pool = self.it.pool
        self.device = pool.get("OpenHRP")
        if abs(self.device.dt - workload.dt) > 1e-12:
            raise ValueError(
                f"{self.script.name}: OpenHRP.timestep is {self.device.dt}, the workload's period "
                f"is {workload.dt}"
            )
        self.device.set_state(robot.q_to_state(ref.posture()))
        self.moving: list[tuple[str, str, Any]] = []
        for spec in workload.tasks:
            if spec.kind == "com_polygon":  # no reference: the script's TaskSupportPolygon reads the feet
                continue
            composer = pool.entities.get(f"ref{camel(spec.name)}")
            if composer is not None:  # a Compose<RPY+T>: roll-pitch-yaw once, translation each step
                # (a position task's rows are R_dᵀ·J_v, the error in the desired frame: the world's axes, R_d = I,
                # give the peers' rows, J_v in the world; DAQP takes 100 iterations for rows turned by the
                # hand's own orientation against 79 for the world's on talos-limits, at the same states)
                rpy = np.zeros(3) if spec.kind == "position" else \
                    pin.rpy.matrixToRpy(ref.placement(spec.name, 0.0).rotation)
                composer.signal("in1").set_value(rpy, pool.time)
                sig = composer.signal("in2")
                sig.set_value(ref.position(spec.name, 0.0), pool.time)
                kind = "translation"
            else:
                sig = pool.signal(reference_signal(spec.kind, spec.name))
                sig.set_value(self._reference(spec.kind, spec.name, 0.0), pool.time)
                kind = spec.kind
            if spec.motion is not None:
                self.moving.append((kind, spec.name, sig))
        self.t0 = pool.time

    def _reference(self, kind: str, task: str, t: float) -> np.ndarray:
        ref = self.ref
        if kind in ("frame6d", "position", "orientation"):
            return ref.placement(task, t).homogeneous
        if kind == "com":
            return ref.position(task, t)
        return self.robot.q_to_state(ref.posture())

    def step(self, k: int) -> None:
        t = (k + 1) * self.workload.dt
        now = self.pool.time
        ref = self.ref
        for kind, task, sig in self.moving:
            if kind in ("com", "translation"):
                sig.set_value(ref.position(task, t), now)
            else:
                sig.set_value(ref.placement(task, t).homogeneous, now)
        self.device.tick()

    def current_q(self) -> np.ndarray:
        return self.robot.state_to_q(self.device.state.value)

    def info(self) -> dict[str, Any]:
        sot = next(e for e in self.pool.entities.values() if e.class_name == "SOT")
        solver = sot.solver
        return {
            "script": f"benchmarks/scripts/{self.script.name}",
            "timed_step": "set the moving references, OpenHRP.tick(): one pull of sot.control (Dynamic "
            "kinematics, features, tasks, hierarchical solve) and the integration",
            "formulation": f"strict hierarchy (eq. 8), {len(sot.stack)} levels, "
            f"{len(sot.constraints)} constraint(s)",
            "solver_path": getattr(solver, "path", None),
        }


class SotshellGeneralEngine(SotshellEngine):
    """The same script with the stack's general path only (`sot.compile false`): each feature's outputs pulled,
    each task's rows stacked by `StackedRows`. Against `sotshell` in the same run it measures the compiled stack
    (control/stack_program.py); the two give the same configuration to the bit."""

    name = "sotshell-general"

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        from sotshell.control.sot import SOT

        super().__init__(workload, robot, ref)
        for e in self.pool.entities.values():
            if isinstance(e, SOT):  # (WSOT, SolverKine, SOTH too)
                e.set_compile(False)


class SotshellPythonSolveEngine(SotshellEngine):
    """The same script with the hierarchy solver's fast path in Python (`HierarchySolver.compiled = False`), not
    by its compiled kernel (sotshell/control/compiled): against `sotshell` in the same run it measures the
    kernel. Set at the first (warm-up) step, when the stack has made its solver."""

    name = "sotshell-python-solve"

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        super().__init__(workload, robot, ref)
        self._sot = next(e for e in self.pool.entities.values() if e.class_name == "SOT")
        self._pending = True

    def step(self, k: int) -> None:
        super().step(k)
        if self._pending and self._sot._solver is not None:
            self._sot._solver.compiled = False
            self._sot._solver.reset_plans()
            self._pending = False


class SotshellDaqpEngine(SotshellEngine):
    """The same script with the stack's HQP engine "daqp" (`control/hqp.py`: DAQP's hierarchical QP alone, the levels
    it cannot meet solved again as the hierarchy measures them) in place of the default "hybrid" (the exact engine's
    warm start, DAQP where it fails): the default until stop 47 (talos-limits)."""

    name = "sotshell-daqp"

    def __init__(self, workload: Workload, robot, ref: Reference) -> None:
        from sotshell.control.sot import SOT

        super().__init__(workload, robot, ref)
        for e in self.pool.entities.values():
            if isinstance(e, SOT):
                e.hqp_engine = "daqp"
