"""The benchmark workloads: robot, rate, steps, warm-up, tasks, moving references and tolerances.

Every engine of a workload reads its tasks and targets from here, so that all of them see the same model,
the same references (functions of time) and the same number of steps. Conventions shared by all engines:

* the robot is kinematic: each step integrates the commanded velocity over dt = 1 / rate;
* the step from t_k = k dt to t_{k+1} aims at the references at t_{k+1} (what the robot reaches at the end
  of the step), with a dead-beat gain (the error is asked to vanish in one step: pink's and mink's default
  gain 1, the SoT's controlGain = rate);
* task errors are measured by one Pinocchio evaluator (`TaskEvaluator`) on the configuration each engine
  reaches, whatever its internal representation.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from functools import partial

import numpy as np
import pinocchio as pin

__all__ = [
    "WORKLOADS",
    "Reference",
    "TaskEvaluator",
    "TaskSpec",
    "Workload",
    "circle",
    "squat",
    "sway_y",
]

Motion = Callable[[float], np.ndarray]


def sway_y(t: float, amplitude: float, frequency: float) -> np.ndarray:
    """Sideways sinusoidal sway: offset (0, A sin(2 pi f t), 0)."""
    return np.array([0.0, amplitude * math.sin(2 * math.pi * frequency * t), 0.0])


def circle(t: float, radius: float, frequency: float, axis: int = 1, side: float = 1.0) -> np.ndarray:
    """A circle of radius r through the start point, in the plane of world axis `axis` (0 = x forward,
    1 = y left) and z, on the `side` (+1 / -1) of that axis: offset side r (1 - cos wt) along it and
    r sin wt in z.

    The issue's "5 cm circle" / "4 cm circle" are read as diameters (radius 2.5 / 2 cm), in the frontal plane
    (Talos: outwards, G1 right hand: inwards). Larger G1 circles (radius 4 cm in any plane, or 2 cm forwards)
    drive the right arm into a singularity near the end of the first period for every engine, strict or
    weighted (the smallest singular value of the hands + torso level in the null space of the levels above
    falls from 0.08 to 0.02 and the joint velocities saturate): a benchmark of that is a benchmark of
    singularity handling, not of the controllers' cost."""
    w = 2 * math.pi * frequency * t
    out = np.zeros(3)
    out[axis] = side * radius * (1.0 - math.cos(w))
    out[2] = radius * math.sin(w)
    return out


def far(t: float, offset: tuple[float, float, float]) -> np.ndarray:
    """A fixed offset from the start (a target out of reach for talos-limits)."""
    return np.array(offset, dtype=float)


def squat(t: float, depth: float, frequency: float) -> np.ndarray:
    """Down by `depth` and back up, once per period: (0, 0, -depth (1 - cos(2 pi f t)) / 2)."""
    return np.array([0.0, 0.0, -depth * (1.0 - math.cos(2 * math.pi * frequency * t)) / 2.0])


@dataclass(frozen=True)
class TaskSpec:
    """One task of a workload.

    kind: "frame6d" (pose), "position" (frame origin), "orientation" (frame rotation), "com", "posture",
    "com_polygon" (the CoM's ground projection inside the feet's support polygon, `POLYGON_MARGIN` inside: bounds).
    frame: a named frame of the robot (robots/<name>.toml: left_foot, right_hand, waist, chest, ...).
    level: strict priority (0 = highest) for the hierarchical engines; weight: cost for the weighted ones.
    motion: offset from the initial value as a function of time (None: the target is the initial value).
    tolerance: largest error accepted at the end (m for positions, rad for orientations; None: not checked).
    """

    name: str
    kind: str
    frame: str | None = None
    level: int = 0
    weight: float = 1.0
    motion: Motion | None = None
    tolerance: float | None = None
    rot_tolerance: float | None = None

    @property
    def dim(self) -> int:
        return {"frame6d": 6, "position": 3, "orientation": 3, "com": 3, "com_polygon": POLYGON_ROWS}.get(
            self.kind, -1)


@dataclass(frozen=True)
class Workload:
    """A whole-body IK benchmark: the same tasks, targets and step count for every engine."""

    name: str
    robot: str
    rate_hz: float
    steps: int
    warmup: int
    tasks: tuple[TaskSpec, ...]
    limits: bool = False
    damping: float = 1e-6
    engines: tuple[str, ...] = ("sotshell", "daqp", "pink", "mink")
    script: str | None = None
    description: str = ""
    quick_steps: int = 500
    quick_warmup: int = 100
    extra: dict[str, object] = field(default_factory=dict)

    @property
    def dt(self) -> float:
        return 1.0 / self.rate_hz

    def task(self, name: str) -> TaskSpec:
        for t in self.tasks:
            if t.name == name:
                return t
        raise KeyError(name)

    def levels(self) -> list[list[TaskSpec]]:
        """The tasks grouped by strict priority level, highest first."""
        out: dict[int, list[TaskSpec]] = {}
        for t in self.tasks:
            out.setdefault(t.level, []).append(t)
        return [out[k] for k in sorted(out)]

    def sized(self, steps: int, warmup: int) -> Workload:
        """The same workload with other step counts."""
        return replace(self, steps=steps, warmup=warmup)

    def quick(self) -> Workload:
        return self.sized(self.quick_steps, self.quick_warmup)


# Both workloads hold both feet where they are, 6-D, at the top of the stack.
FEET_HELD = (
    TaskSpec("left_foot", "frame6d", "left_foot", level=0, weight=1.0, tolerance=1e-3, rot_tolerance=2e-3),
    TaskSpec("right_foot", "frame6d", "right_foot", level=0, weight=1.0, tolerance=1e-3, rot_tolerance=2e-3),
)

TALOS_PAPER_STACK = Workload(
    name="talos-paper-stack",
    robot="talos",
    rate_hz=200.0,
    steps=2000,
    warmup=300,
    script="talos-paper-stack.sot",
    description="Talos, 200 Hz: feet 6-D > CoM (4 cm sway, 0.5 Hz) > left hand (5 cm circle, 0.8 Hz) "
    "> posture",
    tasks=(
        *FEET_HELD,
        TaskSpec(
            "com",
            "com",
            level=1,
            weight=1.0,
            motion=partial(sway_y, amplitude=0.04, frequency=0.5),
            tolerance=2e-3,
        ),
        TaskSpec(
            "left_hand",
            "position",
            "left_hand",
            level=2,
            weight=1.0,
            motion=partial(circle, radius=0.025, frequency=0.8, axis=1, side=1.0),
            tolerance=3e-3,
        ),
        TaskSpec("posture", "posture", level=3, weight=1e-3),
    ),
)

G1_8_TASKS = Workload(
    name="g1-8-tasks",
    robot="g1",
    rate_hz=500.0,
    steps=2000,
    warmup=300,
    limits=True,
    script="g1-8-tasks.sot",
    description="Unitree G1, 500 Hz, joint limits: feet > CoM (6 cm squat, 0.5 Hz) + pelvis > hands "
    "(right: 4 cm circle, 0.8 Hz) + torso > posture",
    tasks=(
        *FEET_HELD,
        TaskSpec(
            "com",
            "com",
            level=1,
            weight=1.0,
            motion=partial(squat, depth=0.06, frequency=0.5),
            tolerance=2e-3,
        ),
        TaskSpec("pelvis", "orientation", "waist", level=1, weight=1.0, rot_tolerance=5e-3),
        TaskSpec("left_hand", "position", "left_hand", level=2, weight=1.0, tolerance=3e-3),
        TaskSpec(
            "right_hand",
            "position",
            "right_hand",
            level=2,
            weight=1.0,
            motion=partial(circle, radius=0.02, frequency=0.8, axis=1, side=1.0),
            tolerance=3e-3,
        ),
        TaskSpec("torso", "orientation", "chest", level=2, weight=1.0, rot_tolerance=5e-3),
        TaskSpec("posture", "posture", level=3, weight=1e-3),
    ),
)

POLYGON_MARGIN = 0.02  # m: talos-limits keeps the CoM this far inside every edge of the support polygon
POLYGON_ROWS = 8  # the most edges of the hull of two soles (rows of a com_polygon task)

TALOS_LIMITS = Workload(
    name="talos-limits",
    robot="talos",
    rate_hz=200.0,
    steps=1000,
    warmup=100,
    limits=True,
    script="talos-limits.sot",
    # daqp-warm: DAQP started from the last solve's working set, as sotshell's HQP stack starts it; daqp-one-norm:
    # and the level it cannot meet (the hand) turned to rows of one norm, as sotshell's: the strict optimum
    engines=("sotshell", "sotshell-daqp", "daqp", "daqp-warm", "daqp-one-norm", "mink"),
    description="Talos, 200 Hz: joint position + velocity limits > feet 6-D > CoM in the support polygon "
    "(2 cm) > left hand 1.5 m ahead, 0.6 m out (out of reach) > posture",
    quick_steps=300,
    quick_warmup=50,
    tasks=(
        *FEET_HELD,
        TaskSpec("polygon", "com_polygon", level=1, weight=1.0),
        TaskSpec("left_hand", "position", "left_hand", level=2, weight=1.0,
                 motion=partial(far, offset=(1.5, 0.6, 0.0))),
        TaskSpec("posture", "posture", level=3, weight=1e-3),
    ),
)

WORKLOADS: dict[str, Workload | None] = {
    "graph-overhead": None,  # the signal graph alone (benchmarks/bench_graph.py)
    "talos-paper-stack": TALOS_PAPER_STACK,
    "g1-8-tasks": G1_8_TASKS,
    "talos-limits": TALOS_LIMITS,
    "full-tick": None,  # demos/reach.sot on MuJoCo
}
GRAPH_OVERHEAD_TICKS = {"full": 3000, "quick": 300}
FULL_TICK_TICKS = {"full": 2000, "quick": 200}
ROUNDS = 50
"""The timed steps of each engine of an IK workload are run in this many turns, interleaved with the other engines
(`python -m benchmarks`, bench_limits.py): turns of 20 steps since stop 48, not 100, for the shared machine changes its
speed 1.5-2x within seconds (talos-limits' mink / sotshell 1.76-2.45 in four runs within ten minutes in turns of 100
steps, 2.11-2.31 in turns of 20)."""
LIMIT_MARGIN = 0.01  # rad: the initial posture keeps this far from the joint limits


class Reference:
    """The targets of a workload's tasks, as functions of time, from the robot's reference posture.

    Fixed targets are the initial values; moving ones are the initial value plus `TaskSpec.motion(t)`.
    The initial configuration is the robot's reference posture with every joint at least LIMIT_MARGIN inside
    its position limits (Talos' grippers sit on a limit in half-sitting), so that no engine starts on a limit.
    """

    def __init__(self, workload: Workload, robot) -> None:
        self.workload = workload
        self.robot = robot
        model = robot.model
        data = model.createData()
        q0 = np.array(robot.reference_q, dtype=float)
        lo, hi = model.lowerPositionLimit[7:], model.upperPositionLimit[7:]
        margin = np.minimum(LIMIT_MARGIN, (hi - lo) / 2)
        q0[7:] = np.clip(q0[7:], lo + margin, hi - margin)
        self.q0 = q0
        pin.framesForwardKinematics(model, data, self.q0)
        self.com0 = pin.centerOfMass(model, data, self.q0, False).copy()
        self.frame_ids: dict[str, int] = {}
        self.initial: dict[str, object] = {}
        for t in workload.tasks:
            if t.frame is not None:
                fid = robot.joint_id(t.frame)
                self.frame_ids[t.name] = fid
                self.initial[t.name] = data.oMf[fid].copy()
            elif t.kind == "com":
                self.initial[t.name] = self.com0
            elif t.kind == "posture":
                self.initial[t.name] = self.q0

    def frame_name(self, task: str) -> str:
        """The URDF frame name of a frame task."""
        return self.robot.model.frames[self.frame_ids[task]].name

    def position(self, task: str, t: float) -> np.ndarray:
        """Target position (frame origin or CoM) of a task at time t."""
        spec = self.workload.task(task)
        init = self.initial[task]
        p0 = init.translation if isinstance(init, pin.SE3) else init
        if spec.motion is None:
            return np.array(p0, dtype=float)
        return p0 + spec.motion(t)

    def placement(self, task: str, t: float) -> pin.SE3:
        """Target pose of a frame task at time t (rotation fixed, translation moving if the task moves)."""
        init: pin.SE3 = self.initial[task]  # type: ignore[assignment]
        return pin.SE3(init.rotation, self.position(task, t))

    def rotation(self, task: str) -> np.ndarray:
        return self.initial[task].rotation.copy()  # type: ignore[union-attr]

    def posture(self) -> np.ndarray:
        return self.q0.copy()


def support_edges(robot, data) -> tuple[np.ndarray, np.ndarray]:
    """Outward normals and offsets of the support polygon of both soles (the robot file's box soles, at the
    sole frames of `data`, whose frame placements are up to date)."""
    from sotshell.control.support_polygon import convex_hull, edges

    feet = robot.description.feet
    sx, sy = feet.sole_size[0] / 2, feet.sole_size[1] / 2
    cx, cy = feet.sole_center
    corners = np.array([[cx + sx, cy + sy], [cx - sx, cy + sy], [cx - sx, cy - sy], [cx + sx, cy - sy]])
    pts = []
    for name in ("left_foot", "right_foot"):
        M = data.oMf[robot.joint_id(name)]
        pts.append(corners @ M.rotation[:2, :2].T + M.translation[:2])
    return edges(convex_hull(np.vstack(pts)))


class TaskEvaluator:
    """Task errors of a Pinocchio configuration against the workload's references (one evaluator for all)."""

    def __init__(self, ref: Reference) -> None:
        self.ref = ref
        self.model = ref.robot.model
        self.data = self.model.createData()

    def errors(self, q: np.ndarray, t: float) -> dict[str, dict[str, float]]:
        """Per task: "pos" (m) and/or "rot" (rad) error norms at time t ("posture": joint error norm, rad)."""
        m, d, ref = self.model, self.data, self.ref
        pin.framesForwardKinematics(m, d, q)
        out: dict[str, dict[str, float]] = {}
        for spec in ref.workload.tasks:
            e: dict[str, float] = {}
            if spec.kind == "com":
                c = pin.centerOfMass(m, d, q, False)
                e["pos"] = float(np.linalg.norm(c - ref.position(spec.name, t)))
            elif spec.kind == "posture":
                e["joints"] = float(np.linalg.norm(q[7:] - ref.q0[7:]))
            elif spec.kind == "com_polygon":
                e["margin"] = self.polygon_margin(q)
            else:
                oMf = d.oMf[ref.frame_ids[spec.name]]
                if spec.kind in ("frame6d", "position"):
                    e["pos"] = float(np.linalg.norm(oMf.translation - ref.position(spec.name, t)))
                if spec.kind in ("frame6d", "orientation"):
                    e["rot"] = float(np.linalg.norm(pin.log3(ref.rotation(spec.name).T @ oMf.rotation)))
            out[spec.name] = e
        return out

    def within(self, errors: dict[str, dict[str, float]]) -> dict[str, bool]:
        """Whether each checked task is within its tolerance."""
        ok: dict[str, bool] = {}
        for spec in self.ref.workload.tasks:
            e = errors[spec.name]
            good = True
            if spec.tolerance is not None and "pos" in e:
                good &= e["pos"] <= spec.tolerance
            if spec.rot_tolerance is not None and "rot" in e:
                good &= e["rot"] <= spec.rot_tolerance
            if spec.tolerance is not None or spec.rot_tolerance is not None:
                ok[spec.name] = bool(good)
        return ok

    def polygon_margin(self, q: np.ndarray) -> float:
        """The CoM's signed distance to the boundary of the support polygon of both soles (m, inside > 0);
        the frames are those of the last `errors` call's configuration (q)."""
        m, d = self.model, self.data
        c = pin.centerOfMass(m, d, q, False)
        n, off = support_edges(self.ref.robot, d)
        return float(np.min(off - n @ c[:2]))

    def joint_limit_violation(self, q: np.ndarray) -> float:
        """Largest excursion (rad) of a joint beyond its position limits (0 when within)."""
        lo, hi = self.model.lowerPositionLimit[7:], self.model.upperPositionLimit[7:]
        return float(max(0.0, np.max(lo - q[7:]), np.max(q[7:] - hi)))
