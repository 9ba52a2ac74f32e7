"""Walking pattern generator: footsteps -> CoM, ZMP and feet references, one ``dt`` per ``step()``.

A plan (a step sequence, or steps planned on the fly from a velocity) is turned once into
arrays indexed by tick: ZMP reference (padded for the preview window), feet poses, feet
velocities, contact phase, waist attitude. ``step()`` then runs one tick of ZMP preview
control (Kajita 2003) and copies one row of each array into the outputs, so a tick costs a
few tens of microseconds and allocates almost nothing.

Timeline of a walk (ticks of ``dt``): a still start (``start_hold``, by default the preview
time: the preview window fills with the still reference, as jrl-walkgen does; without it the
window appears at once and the cart-table model jerks), the initial double support (the ZMP
moves from the CoM projection onto the first support foot), then per step a single support (the swing foot
goes from its pose to the footstep: cosine in x, y, yaw, ``step_height * sin(pi tau)`` in z;
the ZMP stays on the support sole centre) and a double support before the next lift-off
(the ZMP moves linearly to the next support sole), then a final double support (the ZMP
moves to the middle of the feet) and a settling time until the CoM is at rest; then
``in_process`` becomes False and every reference holds still.

Replanning (``stop()``, velocity mode) only changes the plan beyond the preview window
(cut at the first touch-down after which the ZMP reference stays the same for the whole
window), like jrl-walkgen's on-line mode: the preview never sees its past window change.

Frames: world frame; feet references are the foot frames given to ``init_state`` (taken as
the sole frames: the ZMP is put at their origin, the ground height is the mean of their z).
``contact_phase``: 0 double support (both feet on the ground, also when standing), 1 left
support (right foot in the air), -1 right support. ``support_foot``: 'left' / 'right', the
foot that carries (or is about to carry: the ZMP moves onto it) the current single support;
'both' when closing the walk or standing. ``left_foot_vel`` / ``right_foot_vel``: 6-D
(linear velocity of the frame origin, angular velocity), both in world axes (Pinocchio's
LOCAL_WORLD_ALIGNED), the exact derivative of the references, for feed-forward.
``waist_attitude``: yaw-only rotation, the mean of the feet yaws. ``in_process`` is True
from the command (including the still start) until the CoM has settled. Output arrays are
updated in place: copy them to keep a history.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np

from .footsteps import (
    LEFT,
    RIGHT,
    Footstep,
    StepLimits,
    check_step,
    closing_triple,
    other_foot,
    parse_triples,
    plan_relative,
    plan_stepseq,
    planar_pose,
    relative_triple,
    velocity_triples,
)
from .preview import PreviewController

__all__ = ["WalkingPatternGenerator", "PARAMETERS", "PARAMETER_NAMES", "Parameter"]

_FOOT_INDEX = {LEFT: 0, RIGHT: 1}

class Parameter(NamedTuple):
    """A parameter a script sets: its ``parsecmd`` spelling (jrl-walkgen's), its unit and what it is."""

    spelling: str
    unit: str
    help: str


#: The engine's parameters by canonical name, each spelling written once: the engine accepts both names
#: (``set_parameter``), and the PatternGenerator's ``parsecmd`` sub-commands are made from this table.
PARAMETERS: dict[str, Parameter] = {
    "single_support": Parameter("singlesupporttime", "s", "duration of a single support (swing), s"),
    "double_support": Parameter("doublesupporttime", "s", "duration of a double support between steps, s"),
    "step_height": Parameter("stepheight", "m", "swing foot height, m"),
    "com_height": Parameter("comheight", "m", "CoM height above the feet for the model and the reference, m"),
    "omega": Parameter("omega", "deg", "swing foot pitch: toe down after lift-off, toe up before landing, deg"),
    "walkmode": Parameter("walkmode", "", "0 normal walking, 4 the same (upper body left to the caller)"),
    "max_step_length": Parameter("maxsteplength", "m", "longest step accepted (from side by side), m"),
    "max_step_yaw": Parameter("maxstepyaw", "deg", "largest turn per step, deg"),
    "min_foot_distance": Parameter("minfootdistance", "m", "closest the feet may be (sideways), m"),
    "initial_double_support": Parameter("initialdoublesupporttime", "s",
                                        "first double support (the ZMP moves onto the support foot), s"),
    "final_double_support": Parameter("finaldoublesupporttime", "s", "last double support (ZMP to the middle), s"),
}

#: accepted parameter names (the ``parsecmd`` spellings included, lower case) -> canonical name
PARAMETER_NAMES: dict[str, str] = {
    **{name: name for name in PARAMETERS},
    **{p.spelling.lower(): name for name, p in PARAMETERS.items()},
    "walk_mode": "walkmode",
}

_SUPPORTED_WALKMODES = {0: "normal walking", 4: "normal walking, upper body frozen by the caller"}


@dataclass
class _Timeline:
    """Per-tick arrays of one plan; row i is the state i ticks after the plan start."""

    zmp: np.ndarray  # (M + 1 + N, 2), padded with the final value
    pose: np.ndarray  # (M + 1, 2, 4): x, y, z, yaw of [left, right]
    T: np.ndarray  # (M + 1, 2, 4, 4)
    vel: np.ndarray  # (M + 1, 2, 6): linear, angular (world frame)
    waist: np.ndarray  # (M + 1, 3, 3)
    phase: np.ndarray  # (M + 1,) int8
    support: np.ndarray  # (M + 1,) int8: +1 left, -1 right, 0 both (closing / standing)
    lift: list[int]
    touch: list[int]
    steps: list[Footstep]
    end: int  # M: last row of the plan proper

    def sliced(self, start: int, stop: int) -> _Timeline:
        """Rows [start, stop) (the zmp keeps its padding only if stop is the end)."""
        keep = [k for k in range(len(self.steps)) if self.touch[k] > start and self.lift[k] < stop]
        return _Timeline(
            self.zmp[start:stop], self.pose[start:stop], self.T[start:stop], self.vel[start:stop],
            self.waist[start:stop], self.phase[start:stop], self.support[start:stop],
            [self.lift[k] - start for k in keep], [self.touch[k] - start for k in keep],
            [self.steps[k] for k in keep], stop - start,
        )


def _ticks(seconds: float, dt: float) -> int:
    return int(round(seconds / dt))


def _yaw_matrices(yaw: np.ndarray) -> np.ndarray:
    c, s = np.cos(yaw), np.sin(yaw)
    r = np.zeros(yaw.shape + (3, 3))
    r[..., 0, 0] = c
    r[..., 0, 1] = -s
    r[..., 1, 0] = s
    r[..., 1, 1] = c
    r[..., 2, 2] = 1.0
    return r


def _build_timeline(
    feet0: np.ndarray,
    tilt: np.ndarray,
    zmp0: np.ndarray,
    hold: int,
    first_ds: int,
    steps: Sequence[Footstep],
    n_final: int,
    step_height: float,
    omega: float,
    dt: float,
    n_pad: int,
) -> _Timeline:
    """Arrays of a plan from feet ``feet0`` (2, 4) and ZMP reference ``zmp0``; ``hold`` still ticks first."""
    n_ss = [max(2, _ticks(st.single_support, dt)) for st in steps]
    n_ds = ([first_ds] + [_ticks(st.double_support, dt) for st in steps[1:]])[:len(steps)]  # none: no step
    m = hold + sum(n_ss) + sum(n_ds) + n_final
    zmp = np.empty((m + 1 + n_pad, 2))
    pose = np.empty((m + 1, 2, 4))
    vel = np.zeros((m + 1, 2, 6))
    pitch = np.zeros((m + 1, 2))
    phase = np.zeros(m + 1, dtype=np.int8)
    support = np.zeros(m + 1, dtype=np.int8)
    cur = feet0.copy()
    z_now = np.asarray(zmp0, dtype=float)[:2].copy()
    zmp[:hold + 1] = z_now
    pose[:hold + 1] = cur
    if steps:
        support[:hold + 1] = 1 if steps[0].foot == RIGHT else -1
    idx = hold
    lift: list[int] = []
    touch: list[int] = []
    for st, ss, ds in zip(steps, n_ss, n_ds, strict=True):
        f = _FOOT_INDEX[st.foot]
        o = 1 - f
        sup_sign = 1 if o == 0 else -1
        target_zmp = cur[o, :2]
        a, b = idx + ds, idx + ds + ss
        # double support: ZMP linear to the support sole, feet still
        k = np.arange(ds + 1)[:, None] / max(ds, 1)
        zmp[idx:a + 1] = z_now + k * (target_zmp - z_now)
        pose[idx:a + 1] = cur
        support[idx:a + 1] = sup_sign
        # single support: ZMP on the support sole, swing foot moves
        zmp[a:b + 1] = target_zmp
        pose[a:b + 1, o] = cur[o]
        tau = np.arange(ss + 1) / ss
        s = 0.5 * (1.0 - np.cos(np.pi * tau))
        sd = (0.5 * np.pi / (ss * dt)) * np.sin(np.pi * tau)
        start = cur[f].copy()
        goal = np.array([st.x, st.y, st.z, start[3] + math.remainder(st.theta - start[3], 2 * math.pi)])
        delta = goal - start
        seg = pose[a:b + 1, f]
        seg[:] = start + s[:, None] * delta
        seg[:, 2] += step_height * np.sin(np.pi * tau)
        vseg = vel[a:b + 1, f]
        vseg[:, 0:3] = sd[:, None] * delta[:3]
        vseg[:, 2] += step_height * np.pi / (ss * dt) * np.cos(np.pi * tau)
        vseg[:, 5] = sd * delta[3]
        if omega != 0.0:
            pitch[a:b + 1, f] = omega * np.sin(2.0 * np.pi * tau)
            prate = omega * 2.0 * np.pi / (ss * dt) * np.cos(2.0 * np.pi * tau)
            vseg[:, 3] = -np.sin(seg[:, 3]) * prate
            vseg[:, 4] = np.cos(seg[:, 3]) * prate
            pitch[b, f] = 0.0
        seg[-1] = goal  # exactly on the ground at touch-down
        vseg[-1] = 0.0
        phase[a + 1:b] = sup_sign
        support[a:b + 1] = sup_sign
        cur[f] = goal
        z_now = target_zmp.copy()
        lift.append(a)
        touch.append(b)
        idx = b
    # final double support: ZMP to the middle of the feet, then held
    mid = 0.5 * (cur[0, :2] + cur[1, :2])
    k = np.arange(n_final + 1)[:, None] / max(n_final, 1)
    zmp[idx:m + 1] = z_now + k * (mid - z_now)
    zmp[m + 1:] = zmp[m]
    pose[idx:] = cur
    support[idx:] = 0
    # homogeneous transforms: Rz(yaw) Ry(pitch) tilt, tilt = the non-yaw part of the initial feet
    rot = _yaw_matrices(pose[..., 3])
    if omega != 0.0:
        cp, sp = np.cos(pitch), np.sin(pitch)
        ry = np.zeros(pitch.shape + (3, 3))
        ry[..., 0, 0] = cp
        ry[..., 0, 2] = sp
        ry[..., 1, 1] = 1.0
        ry[..., 2, 0] = -sp
        ry[..., 2, 2] = cp
        rot = rot @ ry
    rot = rot @ tilt[None]
    tr = np.zeros((m + 1, 2, 4, 4))
    tr[..., :3, :3] = rot
    tr[..., :3, 3] = pose[..., :3]
    tr[..., 3, 3] = 1.0
    yaw_mid = np.arctan2(np.sin(pose[:, 0, 3]) + np.sin(pose[:, 1, 3]),
                         np.cos(pose[:, 0, 3]) + np.cos(pose[:, 1, 3]))
    waist = _yaw_matrices(yaw_mid)
    return _Timeline(zmp, pose, tr, vel, waist, phase, support, lift, touch, list(steps), m)


def _concat(first: _Timeline, second: _Timeline) -> _Timeline:
    """``first`` (rows before the cut) followed by ``second`` (row 0 = the cut)."""
    off = first.end
    return _Timeline(
        np.concatenate((first.zmp, second.zmp)), np.concatenate((first.pose, second.pose)),
        np.concatenate((first.T, second.T)), np.concatenate((first.vel, second.vel)),
        np.concatenate((first.waist, second.waist)), np.concatenate((first.phase, second.phase)),
        np.concatenate((first.support, second.support)),
        first.lift + [x + off for x in second.lift], first.touch + [x + off for x in second.touch],
        first.steps + second.steps, off + second.end,
    )


class WalkingPatternGenerator:
    """Footsteps to walking references by ZMP preview control (cart-table model, Kajita et al. 2003).

    Use: ``init_state(left, right, com)``, then ``walk_stepseq(triples)`` (jrl-walkgen
    ``:stepseq`` convention, see :mod:`sotshell.walking.footsteps`) or ``set_velocity(vx, vy, w)``,
    and ``step()`` once per ``dt``. Every user-triggerable error raises ``ValueError`` and leaves
    the generator as it was.

    ``com_height`` None: the height measured at ``init_state`` (CoM z minus the feet's mean z)
    is used for the model and the CoM z reference; a number sets both (the CoM z reference is
    then ground + com_height). ``omega`` (degrees) pitches the swing foot by
    ``omega * sin(2 pi tau)`` (toe down after lift-off, toe up before landing, flat at both ends).
    ``start_hold`` (s, default the preview time) is the still time before a walk starts.
    """

    def __init__(
        self,
        dt: float = 0.005,
        com_height: float | None = None,
        single_support: float = 0.8,
        double_support: float = 0.2,
        step_height: float = 0.05,
        omega: float = 0.0,
        walkmode: int = 0,
        max_step_length: float = 0.4,
        max_step_yaw: float = 30.0,
        min_foot_distance: float = 0.14,
        initial_double_support: float = 1.0,
        final_double_support: float = 1.0,
        preview_time: float = 1.6,
        qe: float = 1.0,
        r: float = 1e-6,
        gravity: float = 9.81,
        start_hold: float | None = None,
    ) -> None:
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        self.dt = float(dt)
        self._preview_args = (preview_time, qe, r, gravity)
        self._params: dict[str, Any] = {}
        initial = dict(
            single_support=single_support, double_support=double_support, step_height=step_height,
            omega=omega, walkmode=walkmode, max_step_length=max_step_length, max_step_yaw=max_step_yaw,
            min_foot_distance=min_foot_distance, initial_double_support=initial_double_support,
            final_double_support=final_double_support,
        )
        for name, value in initial.items():
            self._params[name] = self._validated(name, value)
        self._params["com_height"] = None if com_height is None else self._validated("com_height", com_height)
        hold = preview_time if start_hold is None else start_hold
        if not (np.isfinite(hold) and hold >= 0.0):
            raise ValueError(f"start_hold: expected a time >= 0 s, got {start_hold!r}")
        self._start_hold = _ticks(hold, self.dt)
        # outputs (updated in place)
        self.com = np.zeros(3)
        self.com_vel = np.zeros(3)
        self.com_acc = np.zeros(3)
        self.zmp = np.zeros(3)
        self.zmp_model = np.zeros(3)
        self.left_foot = np.eye(4)
        self.right_foot = np.eye(4)
        self.left_foot_vel = np.zeros(6)
        self.right_foot_vel = np.zeros(6)
        self.waist_attitude = np.eye(3)
        self.in_process = False
        self.contact_phase = 0
        self.support_foot = "both"
        self.time = 0.0
        self._preview: PreviewController | None = None
        self._tl: _Timeline | None = None
        self._i = 0
        self._mode = "idle"
        self._velocity = (0.0, 0.0, 0.0)
        self._settle = 0
        left = np.eye(4)
        left[1, 3] = 0.085
        right = np.eye(4)
        right[1, 3] = -0.085
        self.init_state(left, right, np.array([0.0, 0.0, 0.87 if com_height is None else com_height]))

    # ------------------------------------------------------------------ parameters
    def _validated(self, name: str, value: Any) -> Any:
        """The value converted and checked for ``name``; ValueError naming what was expected."""
        if name == "walkmode":
            try:
                mode = int(value)
            except (TypeError, ValueError) as exc:
                raise ValueError(f"walkmode: expected an integer, got {value!r}") from exc
            if mode != value and not (isinstance(value, str) and value.strip() == str(mode)):
                raise ValueError(f"walkmode: expected an integer, got {value!r}")
            if mode not in _SUPPORTED_WALKMODES:
                raise ValueError(
                    f"walkmode {mode} is not supported; expected one of "
                    + ", ".join(f"{k} ({v})" for k, v in _SUPPORTED_WALKMODES.items())
                )
            return mode
        try:
            v = float(value)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name}: expected a number, got {value!r}") from exc
        if not math.isfinite(v):
            raise ValueError(f"{name}: expected a finite number, got {value!r}")
        if name == "single_support":
            if v < 2 * self.dt - 1e-12:
                raise ValueError(f"single_support: expected a time >= 2 dt = {2 * self.dt:g} s, got {v:g}")
        elif name in ("double_support", "initial_double_support", "final_double_support"):
            if v < 0.0:
                raise ValueError(f"{name}: expected a time >= 0 s, got {v:g}")
        elif name == "step_height":
            if not 0.0 <= v <= 0.5:
                raise ValueError(f"step_height: expected 0 <= h <= 0.5 m, got {v:g}")
        elif name == "com_height":
            if v <= 0.0:
                raise ValueError(f"com_height: expected a height > 0 m, got {v:g}")
        elif name == "omega":
            if abs(v) > 45.0:
                raise ValueError(f"omega: expected a foot pitch of at most 45 degrees, got {v:g}")
        elif name == "max_step_length":
            if v <= 0.0:
                raise ValueError(f"max_step_length: expected a length > 0 m, got {v:g}")
        elif name == "max_step_yaw":
            if not 0.0 < v <= 90.0:
                raise ValueError(f"max_step_yaw: expected 0 < angle <= 90 degrees, got {v:g}")
        elif name == "min_foot_distance":
            if v <= 0.0:
                raise ValueError(f"min_foot_distance: expected a distance > 0 m, got {v:g}")
        return v

    @staticmethod
    def _key(name: str) -> str:
        key = PARAMETER_NAMES.get(str(name).lstrip(":").lower())
        if key is None:
            raise ValueError(f"unknown parameter {name!r}; expected one of {sorted(PARAMETER_NAMES)}")
        return key

    def set_parameter(self, name: str, value: Any) -> None:
        """Set one parameter (canonical or ``parsecmd`` name); invalid: ValueError, nothing changes.

        Timings, step height, omega and limits apply to the steps planned afterwards;
        ``com_height`` rebuilds the preview model at once (gains cached) and is refused while walking.
        """
        key = self._key(name)
        v = self._validated(key, value)
        if key == "com_height":
            if self.in_process:
                raise ValueError("com_height cannot change while walking (in_process); stop first")
            self._params["com_height"] = v
            self._rebuild_preview(v)
            self._publish_com()
            return
        trial = dict(self._params)
        trial[key] = v
        if self._mode == "velocity" and self.in_process:
            self._check_velocity(*self._velocity, trial)
        self._params = trial

    def get_parameter(self, name: str) -> Any:
        """Current value of a parameter (``com_height``: the effective one)."""
        key = self._key(name)
        return self.com_height if key == "com_height" else self._params[key]

    @property
    def parameters(self) -> dict[str, Any]:
        """A copy of all parameters (``com_height`` effective)."""
        p = dict(self._params)
        p["com_height"] = self.com_height
        return p

    @property
    def limits(self) -> StepLimits:
        """What a step may be now (the step adjustment keeps within it)."""
        return self._limits()

    def _limits(self, params: dict[str, Any] | None = None) -> StepLimits:
        p = params or self._params
        return StepLimits(p["max_step_length"], p["min_foot_distance"], math.radians(p["max_step_yaw"]),
                          self._spacing)

    def _rebuild_preview(self, height: float) -> None:
        old = self._preview
        new = PreviewController(self.dt, height, *self._preview_args)
        if old is not None:
            new.copy_state_from(old)
        self._preview = new
        self.com_height = float(height)

    # ------------------------------------------------------------------ state
    def init_state(self, left_foot: np.ndarray, right_foot: np.ndarray, com: np.ndarray) -> None:
        """Start from the robot's feet (4x4) and CoM (3): standing, references at these values."""
        lf = np.asarray(left_foot, dtype=float)
        rf = np.asarray(right_foot, dtype=float)
        c = np.asarray(com, dtype=float).reshape(-1)
        if lf.shape != (4, 4) or rf.shape != (4, 4):
            raise ValueError(
                f"init_state: feet must be 4x4 homogeneous matrices, got {lf.shape} and {rf.shape}"
            )
        if c.shape != (3,):
            raise ValueError(f"init_state: com must have 3 components, got shape {c.shape}")
        if not (np.all(np.isfinite(lf)) and np.all(np.isfinite(rf)) and np.all(np.isfinite(c))):
            raise ValueError("init_state: feet and com must be finite")
        lp, rp = planar_pose(lf), planar_pose(rf)
        _, lateral, _ = relative_triple((rp[0], rp[1], rp[3]), (lp[0], lp[1], lp[3]))
        if lateral <= 0.0:
            raise ValueError(
                f"init_state: the left foot must be left of the right foot, got y = {lateral:g} m"
            )
        ground = 0.5 * (lp[2] + rp[2])
        height = self._params["com_height"]
        if height is None:
            height = c[2] - ground
            if height <= 0.0:
                raise ValueError(f"init_state: the CoM must be above the feet, got height {height:g} m")
        tilt = np.empty((2, 3, 3))
        for k, (m, pl) in enumerate(((lf, lp), (rf, rp))):
            tilt[k] = _yaw_matrices(np.array(pl[3])).T @ m[:3, :3]
        # commit
        self._spacing = float(lateral)
        self._ground = float(ground)
        self._tilt = tilt
        self._feet = np.array([lp, rp])
        if self._preview is None or self._preview.com_height != height:
            self._preview = None
            self._rebuild_preview(height)
        assert self._preview is not None
        self._preview.reset(c[:2])
        self._tl = None
        self._i = 0
        self._mode = "idle"
        self._velocity = (0.0, 0.0, 0.0)
        self.in_process = False
        self.time = 0.0
        self.left_foot[:] = lf
        self.right_foot[:] = rf
        self.left_foot_vel[:] = 0.0
        self.right_foot_vel[:] = 0.0
        self.waist_attitude[:] = _yaw_matrices(np.array(math.atan2(
            math.sin(lp[3]) + math.sin(rp[3]), math.cos(lp[3]) + math.cos(rp[3]))))
        self.zmp[:2] = c[:2]
        self.contact_phase = 0
        self.support_foot = "both"
        self._publish_com()

    def _feet_now(self) -> np.ndarray:
        if self._tl is None:
            return self._feet.copy()
        return self._tl.pose[min(self._i, self._tl.end)].copy()

    @staticmethod
    def _planar(feet: np.ndarray, foot: str) -> tuple[float, float, float, float]:
        p = feet[_FOOT_INDEX[foot]]
        return float(p[0]), float(p[1]), float(p[2]), float(p[3])

    # ------------------------------------------------------------------ planning
    def _ticks_of(self, name: str) -> int:
        return _ticks(self._params[name], self.dt)

    def _timeline(self, feet: np.ndarray, zmp0: np.ndarray, hold: int, first_ds: int,
                  steps: list[Footstep]) -> _Timeline:
        p = self._params
        assert self._preview is not None
        return _build_timeline(feet, self._tilt, zmp0, hold, first_ds, steps,
                               self._ticks_of("final_double_support"), p["step_height"],
                               math.radians(p["omega"]), self.dt, self._preview.n_preview)

    def walk_stepseq(
        self, triples: Sequence[float] | Sequence[Sequence[float]] | np.ndarray
    ) -> list[Footstep]:
        """Walk a jrl-walkgen ``:stepseq`` (see :mod:`.footsteps`); validated before anything changes.

        Returns the footsteps (world poses, ``start`` = lift-off time from now).
        """
        if self.in_process:
            raise ValueError("walk_stepseq: already walking; call stop() and wait until in_process is False")
        p = self._params
        feet = self._feet_now()
        steps = plan_stepseq(self._planar(feet, LEFT), self._planar(feet, RIGHT), triples,
                             single_support=p["single_support"], double_support=p["double_support"],
                             initial_double_support=p["initial_double_support"], limits=self._limits())
        tl = self._timeline(feet, self.zmp[:2], self._start_hold, self._ticks_of("initial_double_support"),
                            steps)
        self._start(tl, "stepseq")
        return [replace(st, start=a * self.dt) for st, a in zip(tl.steps, tl.lift, strict=True)]

    def _start(self, tl: _Timeline, mode: str) -> None:
        self._tl = tl
        self._i = 0
        self._mode = mode
        self._settle = 0
        self.in_process = True

    def _splice(self, cut: int, new: _Timeline) -> None:
        """Keep the current plan up to row ``cut`` (>= now), then follow ``new`` (its row 0 = ``cut``)."""
        assert self._tl is not None
        self._tl = _concat(self._tl.sliced(self._i, cut), new)
        self._i = 0
        self._settle = 0

    def _closing_steps(self, feet: np.ndarray, support: str) -> list[Footstep]:
        """A step bringing the other foot beside ``support``, or none if it is already there."""
        p = self._params
        other = other_foot(support)
        sp, op = self._planar(feet, support), self._planar(feet, other)
        x, y, th = relative_triple((sp[0], sp[1], sp[3]), (op[0], op[1], op[3]))
        side = 1.0 if other == LEFT else -1.0
        if abs(x) < 1e-6 and abs(th) < 1e-6 and abs(side * y - self._spacing) < 1e-6:
            return []
        return plan_relative(sp, sp, support, [closing_triple(other, self._spacing)], degrees=True,
                             single_support=p["single_support"], double_support=p["double_support"],
                             limits=replace(self._limits(), max_step_length=math.inf,
                                            max_step_yaw=math.pi, min_foot_distance=0.0))

    def _replan(self, make_steps: Callable[[np.ndarray, str], list[Footstep]], restart: bool) -> bool:
        """Replace the steps beyond the preview window by ``make_steps(feet, next_foot)``.

        The cut is the first touch-down ``b`` after which the new plan's ZMP reference equals
        the current one over the whole window (``b + min(T_old, T_new) >= now + N``, T = the
        duration of the step after ``b``): preview control never sees its window change.
        With no such touch-down and ``restart``, the new steps follow the end of the current
        plan after a hold (as a fresh start). Returns whether the plan changed.
        """
        tl = self._tl
        assert tl is not None and self._preview is not None
        i = self._i
        horizon = i + self._preview.n_preview
        first_ds = self._ticks_of("double_support")
        for k in range(len(tl.steps) - 1):
            b = tl.touch[k]
            t_old = tl.touch[k + 1] - b
            if b < i or b + t_old < horizon:
                continue
            feet = tl.pose[b].copy()
            landed = tl.steps[k].foot
            steps = make_steps(feet, other_foot(landed))
            t_new = first_ds + max(2, _ticks(steps[0].single_support, self.dt)) if steps else 0
            if b + min(t_old, t_new) < horizon:
                continue
            self._splice(b, self._timeline(feet, tl.zmp[b], 0, first_ds, steps))
            return True
        if not restart:
            return False
        end = tl.end
        feet = tl.pose[end].copy()
        steps = make_steps(feet, "")
        hold = max(0, horizon - end)
        self._splice(max(end, i), self._timeline(feet, tl.zmp[end], hold,
                                                 self._ticks_of("initial_double_support"), steps))
        return True

    def stop(self) -> None:
        """Finish the steps already committed to the preview window, add a closing step, stand.

        Committed: the current step, plus the next one when the current touch-down is closer
        than (preview time - step duration); then the other foot comes beside the last one.
        A plan that ends within the window anyway is left to end as planned.
        """
        if not self.in_process or self._tl is None or self._mode == "stopping":
            return
        self._mode = "stopping"

        def closing(feet: np.ndarray, next_foot: str) -> list[Footstep]:
            return self._closing_steps(feet, other_foot(next_foot)) if next_foot else []

        self._replan(closing, restart=False)

    # ------------------------------------------------------------------ velocity
    def _horizon_steps(self, params: dict[str, Any]) -> int:
        assert self._preview is not None
        period = params["single_support"] + params["double_support"]
        return int(math.ceil(self._preview.n_preview * self.dt / period)) + 2

    def _check_velocity(self, vx: float, vy: float, omega: float, params: dict[str, Any]) -> None:
        period = params["single_support"] + params["double_support"]
        lim = self._limits(params)
        for first in (LEFT, RIGHT):
            for k, (x, y, th) in enumerate(velocity_triples(vx, vy, omega, period, 2, first, self._spacing)):
                try:
                    check_step(first if k == 0 else other_foot(first), x, y,
                               math.radians(th), lim, k + 1)
                except ValueError as exc:
                    raise ValueError(
                        f"set_velocity({vx:g}, {vy:g}, {omega:g}): the robot cannot step that fast "
                        f"with a {period:g} s step: {exc}"
                    ) from exc

    def _velocity_steps(self, feet: np.ndarray, next_foot: str) -> list[Footstep]:
        p = self._params
        period = p["single_support"] + p["double_support"]
        _, vy, w = self._velocity
        first = next_foot or (RIGHT if (vy < 0.0 or (vy == 0.0 and w < 0.0)) else LEFT)
        trip = velocity_triples(*self._velocity, period, self._horizon_steps(p), first, self._spacing)
        support = other_foot(first)
        return plan_relative(self._planar(feet, LEFT), self._planar(feet, RIGHT), support, trip,
                             single_support=p["single_support"], double_support=p["double_support"],
                             limits=self._limits(), degrees=True)

    def set_velocity(self, vx: float, vy: float, omega: float) -> None:
        """Walk at (vx, vy) m/s in the robot frame, turning at ``omega`` rad/s, steps planned on the fly.

        Steps already committed to the preview window are kept, so a change shows after about
        the preview time. All zero: like ``stop()``. Too fast for the step limits: ValueError.
        """
        try:
            v = (float(vx), float(vy), float(omega))
        except (TypeError, ValueError) as exc:
            raise ValueError(
                f"set_velocity: expected three numbers vx vy omega, got {(vx, vy, omega)!r}"
            ) from exc
        if not all(math.isfinite(a) for a in v):
            raise ValueError(f"set_velocity: expected finite numbers, got {v!r}")
        if v == (0.0, 0.0, 0.0):
            self._velocity = v
            if self.in_process and self._mode == "velocity":
                self.stop()
            return
        self._check_velocity(*v, self._params)
        self._velocity = v
        if not self.in_process:
            feet = self._feet_now()
            steps = self._velocity_steps(feet, "")
            n_init = self._ticks_of("initial_double_support")
            tl = self._timeline(feet, self.zmp[:2], self._start_hold, n_init, steps)
            self._start(tl, "velocity")
            return
        self._mode = "velocity"
        self._replan(self._velocity_steps, restart=True)

    # ------------------------------------------------------------------ tick
    def step(self) -> None:
        """Advance one ``dt``: a preview-control tick, then the references of the new instant."""
        self.time += self.dt
        tl = self._tl
        if not self.in_process or tl is None:
            return
        pc = self._preview
        assert pc is not None
        n = pc.n_preview
        i = self._i
        if i < tl.end:
            pc.step(tl.zmp[i:i + n])
            i += 1
            self._i = i
            self._publish_row(tl, i)
            if self._mode == "velocity" and i in tl.touch:
                self._replan(self._velocity_steps, restart=True)
        else:
            pc.step(tl.zmp[tl.end:tl.end + n])
            self._settle += 1
            err = abs(pc.com[0] - tl.zmp[tl.end, 0]) + abs(pc.com[1] - tl.zmp[tl.end, 1])
            speed = abs(pc.com_vel[0]) + abs(pc.com_vel[1])
            if (err < 1e-5 and speed < 1e-5) or self._settle * self.dt > 5.0:
                self._finish()
                return
        self._publish_com()

    def _publish_row(self, tl: _Timeline, i: int) -> None:
        self.left_foot[:] = tl.T[i, 0]
        self.right_foot[:] = tl.T[i, 1]
        self.left_foot_vel[:] = tl.vel[i, 0]
        self.right_foot_vel[:] = tl.vel[i, 1]
        self.waist_attitude[:] = tl.waist[i]
        self.zmp[:2] = tl.zmp[i]
        self.contact_phase = int(tl.phase[i])
        s = tl.support[i]
        self.support_foot = "left" if s > 0 else ("right" if s < 0 else "both")

    def _publish_com(self) -> None:
        pc = self._preview
        assert pc is not None
        self.com[:2] = pc.com[:2]
        self.com[2] = self._ground + self.com_height
        self.com_vel[:2] = pc.com_vel[:2]
        self.com_acc[:2] = pc.com_acc[:2]
        self.zmp_model[:2] = pc.zmp[:2]
        self.zmp_model[2] = self._ground
        self.zmp[2] = self._ground

    def _finish(self) -> None:
        """End of the walk: stand still at the final references."""
        tl = self._tl
        assert tl is not None and self._preview is not None
        self._feet = tl.pose[tl.end].copy()
        self._preview.reset(self._preview.com[:2])
        self._tl = None
        self._i = 0
        self._mode = "idle"
        self.in_process = False
        self.contact_phase = 0
        self.support_foot = "both"
        self.left_foot_vel[:] = 0.0
        self.right_foot_vel[:] = 0.0
        self._publish_com()

    # ------------------------------------------------------------------ step adjustment
    def swing(self) -> tuple[Footstep, tuple[float, float, float], float, float] | None:
        """The step in the air now: (its footstep, the support foot's (x, y, yaw), s to touch-down, s since
        lift-off); None in a double support or standing."""
        tl, i = self._tl, self._i
        if tl is None or self.contact_phase == 0:
            return None
        for st, a, b in zip(tl.steps, tl.lift, tl.touch, strict=True):
            if a <= i < b:
                sp = self._planar(tl.pose[i], st.support)
                return st, (sp[0], sp[1], sp[3]), (b - i) * self.dt, (i - a) * self.dt
        return None

    def adjust_swing(self, shift: Sequence[float], remaining: float | None = None,
                     carry: Sequence[float] = (0.0, 0.0), next_swing: float | None = None,
                     next_double_support: float = math.inf) -> Footstep:
        """Move the footstep in the air by ``shift`` (world x, y), land it ``remaining`` s from now (None: as
        planned; never later), and move the next footstep by ``carry`` more (swinging ``next_swing`` s, None:
        as planned, after a double support of ``next_double_support`` s at most); the steps after follow,
        keeping their relative placement (every later footstep moves by the next footstep's shift).

        The swing goes on from the foot's present pose and velocity: the planned swing plus the shift blended
        in smoothly when it lands on time, a cubic to the new goal (at rest, on the ground) when it lands
        early. The ZMP reference stays on the support sole until the touch-down and the rest of the plan
        (double supports, swings, the final double support) is rebuilt from the new footsteps. The preview
        controller keeps its state: the CoM reference stays continuous and sees the new ZMP reference in its
        window. ValueError (nothing changed) when no foot is in the air.
        """
        tl, i = self._tl, self._i
        sw = self.swing()
        if tl is None or sw is None:
            raise ValueError("adjust_swing: no foot is in the air")
        k = next(j for j, (a, b) in enumerate(zip(tl.lift, tl.touch, strict=True)) if a <= i < b)
        st = tl.steps[k]
        dt = self.dt
        n_old = tl.touch[k] - i
        n = n_old if remaining is None else min(n_old, max(1, _ticks(float(remaining), dt)))
        f = _FOOT_INDEX[st.foot]
        o = 1 - f
        sx, sy = float(shift[0]), float(shift[1])
        cx, cy = sx + float(carry[0]), sy + float(carry[1])
        goal = tl.pose[tl.touch[k], f].copy()
        goal[0] += sx
        goal[1] += sy
        start = tl.pose[i, f].copy()
        v0 = tl.vel[i, f]
        goal[3] = start[3] + math.remainder(goal[3] - start[3], 2 * math.pi)
        tau = np.arange(n + 1) / n
        dur = n * dt
        pose = np.empty((n + 1, 2, 4))
        pose[:, o] = tl.pose[i, o]
        vel = np.zeros((n + 1, 2, 6))
        seg = pose[:, f]
        if n == n_old:
            # the planned swing, plus the shift blended in smoothly (zero rate now, complete at touch-down)
            seg[:] = tl.pose[i:i + n + 1, f]
            vel[:] = tl.vel[i:i + n + 1]
            blend, rate = 3 * tau**2 - 2 * tau**3, (6 * tau - 6 * tau**2) / dur
            seg[:, 0] += blend * sx
            seg[:, 1] += blend * sy
            vel[:, f, 0] += rate * sx
            vel[:, f, 1] += rate * sy
        else:
            # landing early: a cubic from the present pose and velocity to the goal, at rest
            h00, h10, h01 = 2 * tau**3 - 3 * tau**2 + 1, tau**3 - 2 * tau**2 + tau, -2 * tau**3 + 3 * tau**2
            d00, d10, d01 = (6 * tau**2 - 6 * tau) / dur, 3 * tau**2 - 4 * tau + 1, (-6 * tau**2 + 6 * tau) / dur
            vstart = np.array([v0[0], v0[1], v0[2], v0[5]])
            seg[:] = h00[:, None] * start + (h10 * dur)[:, None] * vstart + h01[:, None] * goal
            np.maximum(seg[:, 2], goal[2], out=seg[:, 2])
            vseg = d00[:, None] * start + d10[:, None] * vstart + d01[:, None] * goal
            vel[:, f, 0:3] = vseg[:, 0:3]
            vel[:, f, 5] = vseg[:, 3]
        vel[-1] = 0.0
        seg[-1] = goal
        sup_sign = 1 if o == 0 else -1
        phase = np.full(n + 1, sup_sign, dtype=np.int8)
        phase[0] = tl.phase[i]
        phase[-1] = 0
        support = np.full(n + 1, sup_sign, dtype=np.int8)
        zmp = np.repeat(tl.zmp[i][None], n + 1, axis=0)
        rot = _yaw_matrices(pose[..., 3]) @ self._tilt[None]
        tr = np.zeros((n + 1, 2, 4, 4))
        tr[..., :3, :3] = rot
        tr[..., :3, 3] = pose[..., :3]
        tr[..., 3, 3] = 1.0
        tr[:, o] = tl.T[i, o]
        if n == n_old:
            tr[:, f, :3, :3] = tl.T[i:i + n + 1, f, :3, :3]  # the planned swing's rotations (omega's pitch)
        tr[0] = tl.T[i]
        yaw_mid = np.arctan2(np.sin(pose[:, 0, 3]) + np.sin(pose[:, 1, 3]),
                             np.cos(pose[:, 0, 3]) + np.cos(pose[:, 1, 3]))
        landed = replace(st, x=float(goal[0]), y=float(goal[1]), single_support=(tl.touch[k] - tl.lift[k]
                                                                                   - (n_old - n)) * dt)
        swing = _Timeline(zmp[:n], pose[:n], tr[:n], vel[:n], _yaw_matrices(yaw_mid)[:n], phase[:n],
                          support[:n], [tl.lift[k] - i], [n], [landed], n)
        rest: list[Footstep] = []
        for j, later in enumerate(tl.steps[k + 1:]):
            moved = replace(later, x=later.x + cx, y=later.y + cy)
            if j == 0 and next_swing is not None:
                moved = replace(moved, single_support=max(2 * dt, float(next_swing)),
                                double_support=min(moved.double_support, float(next_double_support)))
            rest.append(moved)
        feet = pose[-1].copy()
        first_ds = _ticks(rest[0].double_support, dt) if rest else 0
        after = self._timeline(feet, tl.zmp[i], 0, first_ds, rest)
        self._tl = _concat(swing, after)
        self._i = 0
        self._settle = 0
        self._publish_row(self._tl, 0)
        return landed

    # ------------------------------------------------------------------ on-line steps and preview time (2010)
    def add_steps(self, triples: Sequence[float] | Sequence[Sequence[float]] | np.ndarray,
                  degrees: bool = True) -> list[Footstep]:
        """Append steps after the last footstep of the walk under way (the 2010 PG's ``addStep``).

        Each triple places the next foot relative to the previous footstep, as in ``:stepseq`` (the first
        relative to the last footstep planned). The steps join the plan at its last touch-down when that
        touch-down is beyond the preview window (the preview never sees its window change, as in
        ``_replan``); otherwise they follow the end of the plan after a still hold, as a new start.
        Standing, they start a walk (the side of the first step names the foot that moves). Invalid steps:
        ValueError, nothing changes.
        """
        trip = parse_triples(triples)
        if trip.shape[0] == 0:
            raise ValueError("add_steps: expected at least one step x y theta")
        if self.in_process and self._mode in ("stopping", "velocity"):
            what = "stopping" if self._mode == "stopping" else "driven by a velocity"
            raise ValueError(f"add_steps: the walk is {what}; wait until in_process is False")
        p = self._params
        kw: dict[str, Any] = dict(single_support=p["single_support"], double_support=p["double_support"],
                                  limits=self._limits(), degrees=degrees)
        first_mover_support = RIGHT if trip[0][1] > 0 else LEFT  # y > 0: the left foot moves
        n_init = self._ticks_of("initial_double_support")
        tl = self._tl
        if not self.in_process or tl is None:
            feet = self._feet_now()
            steps = plan_relative(self._planar(feet, LEFT), self._planar(feet, RIGHT), first_mover_support, trip,
                                  initial_double_support=p["initial_double_support"], **kw)
            self._start(self._timeline(feet, self.zmp[:2], self._start_hold, n_init, steps), "online")
            return steps
        assert self._preview is not None
        i = self._i
        horizon = i + self._preview.n_preview
        if tl.steps and tl.touch[-1] >= max(i, horizon):
            b = tl.touch[-1]
            feet = tl.pose[b].copy()
            first_ds = self._ticks_of("double_support")
            steps = plan_relative(self._planar(feet, LEFT), self._planar(feet, RIGHT), tl.steps[-1].foot, trip,
                                  initial_double_support=first_ds * self.dt, **kw)
            self._splice(b, self._timeline(feet, tl.zmp[b], 0, first_ds, steps))
        else:
            end = tl.end
            feet = tl.pose[end].copy()
            support = tl.steps[-1].foot if tl.steps else first_mover_support
            steps = plan_relative(self._planar(feet, LEFT), self._planar(feet, RIGHT), support, trip,
                                  initial_double_support=p["initial_double_support"], **kw)
            self._splice(max(end, i), self._timeline(feet, tl.zmp[end], max(0, horizon - end), n_init, steps))
        self._mode = "online"
        return steps

    @property
    def preview_time(self) -> float:
        """The preview window (s)."""
        return float(self._preview_args[0])

    def set_preview_time(self, seconds: float) -> None:
        """The preview window (jrl-walkgen's ``:previewcontroltime``); the still start follows it. Refused
        while walking (the window under way would change)."""
        try:
            v = float(seconds)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"preview time: expected a number of seconds, got {seconds!r}") from exc
        if not (math.isfinite(v) and v >= 2 * self.dt):
            raise ValueError(f"preview time: expected at least 2 dt = {2 * self.dt:g} s, got {v:g}")
        if self.in_process:
            raise ValueError("the preview time cannot change while walking (in_process); stop first")
        self._preview_args = (v, *self._preview_args[1:])
        self._rebuild_preview(self.com_height)
        self._start_hold = _ticks(v, self.dt)

    def set_period(self, dt: float) -> None:
        """Step at another period (s): the robot's control period changed. The preview gains are made for
        it and the still start keeps its length in seconds; refused while walking (the walk under way is
        planned in ticks of the old period)."""
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        if dt == self.dt:
            return
        if self.in_process:
            raise ValueError("the period cannot change while walking (in_process); stop first")
        hold = self._start_hold * self.dt
        self.dt = float(dt)
        self._rebuild_preview(self.com_height)
        self._start_hold = _ticks(hold, self.dt)

    # ------------------------------------------------------------------ inspection
    @property
    def velocity(self) -> tuple[float, float, float]:
        """The velocity reference (vx, vy, omega) last set."""
        return self._velocity

    @property
    def mode(self) -> str:
        """'idle', 'stepseq', 'velocity' or 'stopping'."""
        return self._mode

    def planned_footsteps(self) -> list[Footstep]:
        """Steps not landed yet, ``start`` = lift-off time from now (negative: in the air)."""
        if self._tl is None:
            return []
        tl, i = self._tl, self._i
        return [replace(st, start=(a - i) * self.dt)
                for st, a, b in zip(tl.steps, tl.lift, tl.touch, strict=True) if b > i]

    def remaining_time(self) -> float:
        """Seconds of plan left before settling (0 when standing)."""
        if self._tl is None:
            return 0.0
        return max(0, self._tl.end - self._i) * self.dt
