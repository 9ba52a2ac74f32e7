"""Robot descriptions: what `robots/<name>.toml` says about a robot, checked once at load time.

Both consumers (the Pinocchio model and the MuJoCo simulation) read the same description, so a robot is
configured in one place. Nothing here imports Pinocchio or MuJoCo.
"""

from __future__ import annotations

import difflib
import importlib.metadata
import math
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

try:  # Python >= 3.11
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # type: ignore[no-redef]

__all__ = [
    "ExtraFrame",
    "FootSpec",
    "ForceSensorSpec",
    "RobotDescription",
    "ServoGains",
    "SimulatorSettings",
    "ContactSettings",
    "available_robots",
    "example_robot_data_dir",
    "load_description",
    "robots_dir",
]

INTEGRATORS = ("euler", "implicit", "implicitfast", "discrete", "rk4")
CONES = ("pyramidal", "elliptic")


#: what a robot's `[walking]` table may give (the pattern generator's defaults)
WALKING_KEYS = ("single_support", "double_support", "step_height", "step_length", "step_width", "side_step_width",
                "max_step_length", "com_height", "velocity_start_hold")
#: what a robot's `[step_adjustment]` table may give (sotshell.walking.step_adjustment.StepAdjustmentGains)
STEP_ADJUSTMENT_KEYS = ("threshold", "forward_threshold", "gain", "max_shift", "max_width", "shortest_swing",
                        "latest", "horizon", "recovery_swing", "recovery_double_support", "crossover",
                        "max_speed", "step_timing", "shift_cost", "double_support_threshold",
                        "shortest_double_support", "hold_force", "hold_window", "hold_time", "hold_zmp_back",
                        "longest_hold", "hold_dcm")
#: what a robot's `[hip_strategy]` table may give (sotshell.walking.hip_strategy.HipStrategy)
HIP_STRATEGY_KEYS = ("joint", "gain", "threshold", "max_angle", "time_constant")


@dataclass(frozen=True)
class ExtraFrame:
    """A frame the URDF lacks (e.g. G1's soles), added to the Pinocchio model and as a MuJoCo site."""

    name: str
    parent: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]


@dataclass(frozen=True)
class ServoGains:
    """Joint position servo gains (same for every actuated joint) and the joints' armature."""

    kp: float
    kv: float
    armature: float


@dataclass(frozen=True)
class SimulatorSettings:
    """Physics stepping: `substeps` steps of `timestep` make one control `tick`."""

    tick: float
    timestep: float
    substeps: int
    integrator: str


@dataclass(frozen=True)
class ContactSettings:
    """Floor contact: MuJoCo condim, friction (sliding, torsional, rolling), which geoms touch the floor, and
    how hard the friction is: MuJoCo's friction is soft (a foot under a steady tangential load creeps, by
    millimetres a second on G1), the `elliptic` cone with an `impratio` above 1 makes it harder, `noslip`
    iterations remove the creep after the main solver, a `solimp` (the soles' and the floor's constraint
    impedance) nearer 1 makes the contact stiffer and its creep smaller (MuJoCo's defaults: pyramidal, 1, 0,
    [0.9, 0.95, 0.001, 0.5, 2])."""

    condim: int
    friction: tuple[float, float, float]
    only_soles: bool
    fall_contacts: bool
    cone: str = "pyramidal"
    impratio: float = 1.0
    noslip_iterations: int = 0
    solimp: tuple[float, float, float, float, float] | None = None  # the soles' and floor's (None: MuJoCo's)


@dataclass(frozen=True)
class FootSpec:
    """Box soles: size (x, y, z), centre of the bottom face in the sole frame, ankle height, sole frames."""

    sole_size: tuple[float, float, float]
    sole_center: tuple[float, float]
    ankle_height: float
    left: str
    right: str

    @property
    def length(self) -> float:
        return self.sole_size[0]

    @property
    def width(self) -> float:
        return self.sole_size[1]


@dataclass(frozen=True)
class ForceSensorSpec:
    """A 6-axis force/torque sensor measuring the load of `frame`'s body, placed at `offset` in `frame`."""

    name: str
    frame: str
    offset: tuple[float, float, float]


@dataclass(frozen=True)
class RobotDescription:
    """One robot as its toml file describes it (paths already resolved to files that exist)."""

    name: str
    source: Path
    urdf: Path
    srdf: Path | None
    mujoco_urdf: Path
    root_link: str
    fall_height: float
    srdf_state: str
    posture_joints: tuple[tuple[str, float], ...]
    extra_frames: tuple[ExtraFrame, ...]
    frames: tuple[tuple[str, str], ...]
    servo: ServoGains
    simulator: SimulatorSettings
    contact: ContactSettings
    feet: FootSpec
    ft_sensors: tuple[ForceSensorSpec, ...]
    imu_frame: str
    # `[walking]`: the pattern generator's defaults for this robot (single_support, double_support,
    # step_height, s and m); `[stabilizer]`: the Stabilizer's gains (its input names: kdcm, kfoot, ...)
    walking: tuple[tuple[str, float], ...] = ()
    stabilizer: tuple[tuple[str, float], ...] = ()
    # `[step_adjustment]`: the pattern generator's step-adjustment law (threshold, gain, max_shift, ... m and s)
    step_adjustment: tuple[tuple[str, float], ...] = ()
    # `[hip_strategy]`: the torso roll toward a sideways push (sotshell.walking.hip_strategy: joint, gain, threshold,
    # max_angle, time_constant); none: the strategy never acts
    hip_strategy: tuple[tuple[str, float | str], ...] = ()

    @property
    def frame_map(self) -> dict[str, str]:
        """Named frames (`left_foot`, ...) -> URDF frame names."""
        return dict(self.frames)

    def ft_sensor(self, name: str) -> ForceSensorSpec:
        for s in self.ft_sensors:
            if s.name == name:
                return s
        raise ValueError(_unknown("force sensor", name, [s.name for s in self.ft_sensors]))


def _unknown(what: str, name: str, known: list[str]) -> str:
    close = difflib.get_close_matches(name, known, n=3)
    hint = f" (did you mean {', '.join(repr(c) for c in close)}?)" if close else ""
    return f"unknown {what} {name!r}{hint}; known: {', '.join(sorted(known))}"


@lru_cache(maxsize=1)
def example_robot_data_dir() -> Path:
    """The `robots/` folder of the installed example-robot-data (located from the distribution's files)."""
    try:
        files = importlib.metadata.files("example-robot-data")
    except importlib.metadata.PackageNotFoundError as exc:
        raise ValueError("example-robot-data is not installed (pip install example-robot-data)") from exc
    for f in files or ():
        parts = f.parts
        if "example-robot-data" in parts:
            i = parts.index("example-robot-data")
            if i + 1 < len(parts) and parts[i + 1] == "robots":
                root = Path(f.locate()).resolve()
                for _ in range(len(parts) - i - 2):
                    root = root.parent
                if root.is_dir():
                    return root
    raise ValueError(
        "example-robot-data is installed but its share/example-robot-data/robots folder is missing"
    )


def robots_dir() -> Path:
    """The project's `robots/` folder, or the copy packaged as `sotshell/robots_data` for wheel installs."""
    here = Path(__file__).resolve()
    project = here.parents[2] / "robots"
    if project.is_dir():
        return project
    return here.parents[1] / "robots_data"


def available_robots() -> list[str]:
    """Names of the robots with a toml file in the robots folder."""
    d = robots_dir()
    return sorted(p.stem for p in d.glob("*.toml")) if d.is_dir() else []


class _Table:
    """A toml table that reports missing or mistyped keys with their dotted path and the file."""

    def __init__(self, data: dict[str, Any], path: str, source: Path) -> None:
        self.data, self.path, self.source = data, path, source

    def _where(self, key: str) -> str:
        return f"{self.source}: key '{self.path}{key}'"

    def sub(self, key: str, required: bool = True) -> _Table:
        v = self.data.get(key)
        if v is None:
            if required:
                raise ValueError(f"{self._where(key)} is missing (expected a table)")
            v = {}
        if not isinstance(v, dict):
            raise ValueError(f"{self._where(key)}: expected a table, got {type(v).__name__}")
        return _Table(v, f"{self.path}{key}.", self.source)

    def get(self, key: str, kind: type | tuple[type, ...], default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                raise ValueError(f"{self._where(key)} is missing")
            return default
        v = self.data[key]
        if kind is float and isinstance(v, int) and not isinstance(v, bool):
            v = float(v)
        if not isinstance(v, kind) or (kind in (int, float) and isinstance(v, bool)):
            name = kind.__name__ if isinstance(kind, type) else "/".join(k.__name__ for k in kind)
            raise ValueError(f"{self._where(key)}: expected {name}, got {v!r}")
        return v

    def number(self, key: str, default: Any = ..., positive: bool = False) -> float:
        v = float(self.get(key, float, default))
        if not math.isfinite(v) or (positive and v <= 0):
            raise ValueError(
                f"{self._where(key)}: expected a {'positive ' if positive else ''}number, got {v!r}"
            )
        return v

    def vector(self, key: str, size: int, default: Any = ...) -> tuple[float, ...]:
        v = self.get(key, list, default)
        if len(v) != size or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise ValueError(f"{self._where(key)}: expected {size} numbers, got {v!r}")
        return tuple(float(x) for x in v)


def _resolve(rel: str, toml_dir: Path, erd: Path, what: str, source: Path) -> Path:
    p = Path(rel).expanduser()
    candidates = [p] if p.is_absolute() else [erd / p, toml_dir / p]
    for c in candidates:
        if c.is_file():
            return c.resolve()
    tried = ", ".join(str(c) for c in candidates)
    raise ValueError(f"{source}: {what} {rel!r} not found (looked at {tried})")


def load_description(name_or_path: str) -> RobotDescription:
    """Load "talos", "g1" (a toml in the robots folder) or the path of a user's toml file."""
    if not isinstance(name_or_path, (str, Path)) or not str(name_or_path):
        raise ValueError(f"expected a robot name or a path to a .toml file, got {name_or_path!r}")
    text = str(name_or_path)
    if text.endswith(".toml") or "/" in text or "\\" in text:
        source = Path(text).expanduser()
        if not source.is_file():
            raise ValueError(f"robot description file {text!r} not found")
    else:
        source = robots_dir() / f"{text}.toml"
        if not source.is_file():
            raise ValueError(_unknown("robot", text, available_robots()))
    return _load_cached(source.resolve())


@lru_cache(maxsize=16)
def _load_cached(source: Path) -> RobotDescription:
    try:
        with source.open("rb") as f:
            raw = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source}: not valid TOML: {exc}") from exc
    top = _Table(raw, "", source)
    erd = example_robot_data_dir()
    here = source.parent
    urdf = _resolve(top.get("urdf", str), here, erd, "URDF", source)
    srdf_rel = top.get("srdf", str, "")
    srdf = _resolve(srdf_rel, here, erd, "SRDF", source) if srdf_rel else None
    mj_rel = top.get("mujoco_urdf", str, "")
    mujoco_urdf = _resolve(mj_rel, here, erd, "MuJoCo URDF", source) if mj_rel else urdf

    posture = top.sub("reference_posture", required=False)
    srdf_state = posture.get("srdf_state", str, "")
    if srdf_state and srdf is None:
        raise ValueError(f"{source}: reference_posture.srdf_state {srdf_state!r} needs an 'srdf' file")
    joints_t = posture.sub("joints", required=False)
    posture_joints = tuple((k, joints_t.number(k)) for k in joints_t.data)

    extra = []
    for i, e in enumerate(top.get("extra_frames", list, [])):
        if not isinstance(e, dict):
            raise ValueError(f"{source}: extra_frames[{i}]: expected a table, got {e!r}")
        t = _Table(e, f"extra_frames[{i}].", source)
        extra.append(
            ExtraFrame(
                t.get("name", str),
                t.get("parent", str),
                t.vector("xyz", 3, [0, 0, 0]),
                t.vector("rpy", 3, [0, 0, 0]),
            )
        )

    frames_t = top.sub("frames")
    frames = tuple((k, frames_t.get(k, str)) for k in frames_t.data)

    servo_t = top.sub("servo")
    servo = ServoGains(servo_t.number("kp", positive=True), servo_t.number("kv"), servo_t.number("armature"))

    sim_t = top.sub("simulator")
    integrator = sim_t.get("integrator", str, "implicitfast").lower()
    if integrator not in INTEGRATORS:
        raise ValueError(f"{source}: simulator.integrator: expected one of {INTEGRATORS}, got {integrator!r}")
    substeps = sim_t.get("substeps", int)
    if substeps < 1:
        raise ValueError(f"{source}: simulator.substeps: expected an integer >= 1, got {substeps}")
    tick = sim_t.number("tick", 0.005, positive=True)
    timestep = sim_t.number("timestep", positive=True)
    if abs(timestep * substeps - tick) > 1e-9:
        raise ValueError(
            f"{source}: simulator: substeps x timestep = {substeps * timestep} s, expected the tick {tick} s"
        )
    simulator = SimulatorSettings(tick, timestep, substeps, integrator)

    contact_t = top.sub("contact")
    condim = contact_t.get("condim", int, 6)
    if condim not in (1, 3, 4, 6):
        raise ValueError(f"{source}: contact.condim: expected 1, 3, 4 or 6, got {condim}")
    cone = contact_t.get("cone", str, "pyramidal").lower()
    if cone not in CONES:
        raise ValueError(f"{source}: contact.cone: expected one of {CONES}, got {cone!r}")
    impratio = contact_t.number("impratio", 1.0, positive=True)
    noslip = contact_t.get("noslip_iterations", int, 0)
    if noslip < 0:
        raise ValueError(f"{source}: contact.noslip_iterations: expected an integer >= 0, got {noslip}")
    solimp = contact_t.vector("solimp", 5) if "solimp" in contact_t.data else None
    if solimp is not None and not (0 < solimp[0] <= solimp[1] < 1 and solimp[2] > 0):
        raise ValueError(f"{source}: contact.solimp: expected [dmin, dmax, width, midpoint, power] with "
                         f"0 < dmin <= dmax < 1 and width > 0, got {list(solimp)}")
    contact = ContactSettings(
        condim,
        contact_t.vector("friction", 3),
        contact_t.get("only_soles", bool, True),
        contact_t.get("fall_contacts", bool, True),
        cone,
        impratio,
        noslip,
        solimp,
    )

    feet_t = top.sub("feet")
    feet = FootSpec(
        feet_t.vector("sole_size", 3),
        feet_t.vector("sole_center", 2, [0, 0]),
        feet_t.number("ankle_height", positive=True),
        feet_t.get("left", str),
        feet_t.get("right", str),
    )

    ft_t = top.sub("ft_sensors", required=False)
    sensors = []
    for k in ft_t.data:
        t = ft_t.sub(k)
        sensors.append(ForceSensorSpec(k, t.get("frame", str), t.vector("offset", 3, [0, 0, 0])))

    imu_frame = top.sub("imu", required=False).get("frame", str, top.get("root_link", str))
    walking_t = top.sub("walking", required=False)
    unknown = set(walking_t.data) - set(WALKING_KEYS)
    if unknown:
        raise ValueError(f"{source}: walking: unknown {', '.join(sorted(unknown))}; known: {', '.join(WALKING_KEYS)}")
    walking = tuple((k, walking_t.number(k, positive=True)) for k in walking_t.data)
    stab_t = top.sub("stabilizer", required=False)
    stabilizer = tuple((k, stab_t.number(k)) for k in stab_t.data)
    adjust_t = top.sub("step_adjustment", required=False)
    unknown = set(adjust_t.data) - set(STEP_ADJUSTMENT_KEYS)
    if unknown:
        raise ValueError(f"{source}: step_adjustment: unknown {', '.join(sorted(unknown))}; known: "
                         f"{', '.join(STEP_ADJUSTMENT_KEYS)}")
    step_adjustment = tuple((k, adjust_t.number(k, positive=True)) for k in adjust_t.data)
    hip_t = top.sub("hip_strategy", required=False)
    unknown = set(hip_t.data) - set(HIP_STRATEGY_KEYS)
    if unknown:
        raise ValueError(f"{source}: hip_strategy: unknown {', '.join(sorted(unknown))}; known: "
                         f"{', '.join(HIP_STRATEGY_KEYS)}")
    hip_strategy: tuple[tuple[str, float | str], ...] = tuple(
        (k, hip_t.get(k, str) if k == "joint" else hip_t.number(k, positive=k == "time_constant")) for k in hip_t.data)
    return RobotDescription(
        name=top.get("name", str),
        source=source,
        urdf=urdf,
        srdf=srdf,
        mujoco_urdf=mujoco_urdf,
        root_link=top.get("root_link", str),
        fall_height=top.number("fall_height"),
        srdf_state=srdf_state,
        posture_joints=posture_joints,
        extra_frames=tuple(extra),
        frames=frames,
        servo=servo,
        simulator=simulator,
        contact=contact,
        feet=feet,
        ft_sensors=tuple(sensors),
        imu_frame=imu_frame,
        walking=walking,
        stabilizer=stabilizer,
        step_adjustment=step_adjustment,
        hip_strategy=hip_strategy,
    )
