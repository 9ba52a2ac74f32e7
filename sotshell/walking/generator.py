"""Walking pattern generator: footsteps -> CoM, ZMP and feet references, one ``dt`` per ``step()``.

A plan (a step sequence, or steps planned on the fly from a velocity) is turned once into
arrays indexed by tick: ZMP reference (padded for the preview window), feet poses, feet
velocities, contact phase, waist attitude. ``step()`` then runs one tick of ZMP preview
control (Kajita 2003) and copies one row of each array into the outputs, so a tick costs a
few tens of microseconds and allocates almost nothing.

The plan's arrays and the timeline of a walk are :mod:`.timeline`'s (``start_hold`` is its still start);
after the final double support comes a settling time until the CoM is at rest; then ``in_process``
becomes False and every reference holds still. The parameters, their defaults and bounds are
:mod:`.parameters`' table; moving the swing under way is :mod:`.step_adjustment`'s.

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
from dataclasses import replace
from typing import Any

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
    wrap_angle,
)
from .parameters import PARAMETER_NAMES, PARAMETERS, Parameter, parameter_key, validated
from .preview import PreviewController
from .step_adjustment import adjusted_swing
from .timeline import FOOT_INDEX, Timeline, build_timeline, concat, ticks, yaw_matrices

__all__ = ["WalkingPatternGenerator", "PARAMETERS", "PARAMETER_NAMES", "Parameter"]

_DEFAULT = {name: p.default for name, p in PARAMETERS.items()}  # the table's defaults (written there once)
#: the velocity mode's feet are in place (and a zero command's walk ends) within these of the reference's
_PLACED_M = 0.005
_PLACED_RAD = math.radians(1.0)
#: a velocity-mode step catches up with its reference by at most this fraction of the longest step beyond the
#: steady step of the command (Talos: 0.04 m a step, a walk at 0.1 m/s catches up at 0.04 m/s more): a late
#: start is made up over a few steps rather than by one lunge (0.25, in a first version, made G1 fall in
#: walk-velocity.sot)
_CATCH_UP = 0.1
#: ... and only while the step stays within this fraction of the longest step (or the command's steady step
#: when that is longer): a robot already walking at the length it walks well (G1 at 0.2 m/s: 0.2 m steps of its
#: 0.3 m) does not lengthen its steps to catch up, and makes up the distance when the command slows or stops
_CATCH_UP_LENGTH = 0.5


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
    ``start_hold`` (s, default the preview time) is the still time before a walk starts;
    ``velocity_start_hold`` (s, default 0) the one before a walk from a velocity (`set_velocity`).
    """

    def __init__(
        self,
        dt: float = 0.005,
        com_height: float | None = None,
        single_support: float = _DEFAULT["single_support"],
        double_support: float = _DEFAULT["double_support"],
        step_height: float = _DEFAULT["step_height"],
        omega: float = _DEFAULT["omega"],
        walkmode: int = _DEFAULT["walkmode"],
        max_step_length: float = _DEFAULT["max_step_length"],
        max_step_yaw: float = _DEFAULT["max_step_yaw"],
        min_foot_distance: float = _DEFAULT["min_foot_distance"],
        initial_double_support: float = _DEFAULT["initial_double_support"],
        final_double_support: float = _DEFAULT["final_double_support"],
        preview_time: float = 1.6,
        qe: float = 1.0,
        r: float = 1e-6,
        gravity: float = 9.81,
        start_hold: float | None = None,
        velocity_start_hold: float = 0.0,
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
        self._start_hold = ticks(hold, self.dt)
        if not (np.isfinite(velocity_start_hold) and velocity_start_hold >= 0.0):
            raise ValueError(f"velocity_start_hold: expected a time >= 0 s, got {velocity_start_hold!r}")
        self._velocity_hold = ticks(velocity_start_hold, self.dt)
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
        self._tl: Timeline | None = None
        self._i = 0
        self._mode = "idle"
        self._velocity = (0.0, 0.0, 0.0)
        self._ref: tuple[float, float, float] | None = None  # the velocity mode's reference stance (x, y, yaw)
        self._travel = 0.0  # the direction of the last moving command (in its frame), and its forward part
        self._travel_x = 0.0
        self._settle = 0
        left = np.eye(4)
        left[1, 3] = 0.085
        right = np.eye(4)
        right[1, 3] = -0.085
        self.init_state(left, right, np.array([0.0, 0.0, 0.87 if com_height is None else com_height]))

    # ------------------------------------------------------------------ parameters
    def _validated(self, name: str, value: Any) -> Any:
        """The value converted and checked for ``name`` (the table's bounds); ValueError naming what was expected."""
        return validated(name, value, self.dt)

    @staticmethod
    def _key(name: str) -> str:
        return parameter_key(name)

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
            tilt[k] = yaw_matrices(np.array(pl[3])).T @ m[:3, :3]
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
        self._ref = None
        self.in_process = False
        self.time = 0.0
        self.left_foot[:] = lf
        self.right_foot[:] = rf
        self.left_foot_vel[:] = 0.0
        self.right_foot_vel[:] = 0.0
        self.waist_attitude[:] = yaw_matrices(np.array(math.atan2(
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
        p = feet[FOOT_INDEX[foot]]
        return float(p[0]), float(p[1]), float(p[2]), float(p[3])

    # ------------------------------------------------------------------ planning
    def _ticks_of(self, name: str) -> int:
        return ticks(self._params[name], self.dt)

    def _timeline(self, feet: np.ndarray, zmp0: np.ndarray, hold: int, first_ds: int,
                  steps: list[Footstep]) -> Timeline:
        p = self._params
        assert self._preview is not None
        return build_timeline(feet, self._tilt, zmp0, hold, first_ds, steps,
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

    def _start(self, tl: Timeline, mode: str) -> None:
        self._tl = tl
        self._i = 0
        self._mode = mode
        self._settle = 0
        self.in_process = True

    def _splice(self, cut: int, new: Timeline) -> None:
        """Keep the current plan up to row ``cut`` (>= now), then follow ``new`` (its row 0 = ``cut``)."""
        assert self._tl is not None
        self._tl = concat(self._tl.sliced(self._i, cut), new)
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
            t_new = first_ds + max(2, ticks(steps[0].single_support, self.dt)) if steps else 0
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

    def _stance(self, feet: np.ndarray) -> tuple[float, float, float]:
        """The stance frame of ``feet`` (2, 4): the middle of the soles, heading the mean of their yaws."""
        lf, rf = feet[FOOT_INDEX[LEFT]], feet[FOOT_INDEX[RIGHT]]
        yaw = math.atan2(math.sin(lf[3]) + math.sin(rf[3]), math.cos(lf[3]) + math.cos(rf[3]))
        return 0.5 * float(lf[0] + rf[0]), 0.5 * float(lf[1] + rf[1]), yaw

    @staticmethod
    def _moved(pose: tuple[float, float, float], twist: tuple[float, float, float],
               t: float) -> tuple[float, float, float]:
        """``pose`` (x, y, yaw) after ``t`` s at the constant ``twist`` (vx, vy in its own frame, omega): the
        exact arc, so that a turning command's reference goes round its circle tick after tick."""
        x, y, th = pose
        vx, vy, w = twist
        th1 = th + w * t
        if abs(w * t) < 1e-9:
            mid = th + 0.5 * w * t
            ic, js = math.cos(mid) * t, math.sin(mid) * t
        else:
            ic, js = (math.sin(th1) - math.sin(th)) / w, (math.cos(th) - math.cos(th1)) / w
        return x + vx * ic - vy * js, y + vx * js + vy * ic, th1

    def _velocity_steps(self, feet: np.ndarray, next_foot: str) -> list[Footstep]:
        """The steps that follow the velocity reference from ``feet``: each foot aims at the reference stance of
        now (the integral of the commanded velocity), offset to its side by half the spacing and by half a
        step's travel (where a foot of a steady walk at that velocity is when the stance passes the reference),
        turned "open then close" as `velocity_triples` (the foot on the side of the turn leads). The reference
        is not extrapolated: the steps committed to the preview window then trail it by about the preview time
        while the command lasts, and a command that stops leaves no committed step beyond where it went.

        Clamped to the step limits and to `_CATCH_UP` beyond the steady step: what a step cannot take (a late
        start, the committed steps of an earlier command) the next steps take. Steps never go against the
        direction of travel (a command that slows down leaves the robot ahead of its reference rather than
        stepping back). With a zero command the steps bring the feet side by side at the reference (or beside
        the leading foot, when the committed steps went past it), then none: the walk ends there."""
        p = self._params
        dt = self.dt
        n_ss, n_ds = max(2, ticks(p["single_support"], dt)), ticks(p["double_support"], dt)
        period = (n_ss + n_ds) * dt
        half = 0.5 * period
        lim = self._limits()
        v = self._velocity
        vx, vy, w = v
        still = v == (0.0, 0.0, 0.0)
        ref = self._ref if self._ref is not None else self._stance(feet)
        poses = {LEFT: self._planar(feet, LEFT), RIGHT: self._planar(feet, RIGHT)}
        # the integral is tracked along the direction of travel: across it the reference goes through the stance
        # the plan starts from (a step moved sideways by the step adjustment stays moved, the walk is not pulled
        # back onto the reference's line)
        sx, sy, _ = self._stance(feet)
        travel = ref[2] + self._travel
        ux, uy = math.cos(travel), math.sin(travel)
        across = (sx - ref[0]) * -uy + (sy - ref[1]) * ux
        ref = (ref[0] - across * uy, ref[1] + across * ux, ref[2])

        def goal(foot: str) -> tuple[float, float, float]:
            rx, ry, ryaw = ref
            side = 1.0 if foot == LEFT else -1.0
            fx, fy = vx * half, side * (0.5 * self._spacing + abs(vy) * half)
            c, s = math.cos(ryaw), math.sin(ryaw)
            return rx + c * fx - s * fy, ry + s * fx + c * fy, ryaw + side * abs(w) * half

        if still:
            # the committed steps went past the reference: the feet close beside the leading foot (no step back)
            ahead = max((poses[f][0] - goal(f)[0]) * ux + (poses[f][1] - goal(f)[1]) * uy
                        for f in (LEFT, RIGHT))
            if ahead > 0.0:
                ref = (ref[0] + ahead * ux, ref[1] + ahead * uy, ref[2])

        def placed(foot: str) -> bool:
            gx, gy, gyaw = goal(foot)
            fx, fy, _, fyaw = poses[foot]
            return math.hypot(gx - fx, gy - fy) < _PLACED_M and abs(wrap_angle(gyaw - fyaw)) < _PLACED_RAD

        if next_foot:
            first = next_foot
        elif still:  # the foot farther from its place steps first
            gl, gr = goal(LEFT), goal(RIGHT)
            dl = math.hypot(gl[0] - poses[LEFT][0], gl[1] - poses[LEFT][1])
            dr = math.hypot(gr[0] - poses[RIGHT][0], gr[1] - poses[RIGHT][1])
            first = LEFT if dl >= dr else RIGHT
        else:
            first = RIGHT if (vy < 0.0 or (vy == 0.0 and w < 0.0)) else LEFT
        spacing = lim.foot_spacing
        trip: list[tuple[float, float, float]] = []
        foot = first
        for _ in range(self._horizon_steps(p)):
            support = other_foot(foot)
            if still and placed(foot) and placed(support):
                break
            gx, gy, gyaw = goal(foot)
            sx, sy, _, syaw = poses[support]
            side = 1.0 if foot == LEFT else -1.0
            th = side * min(max(side * wrap_angle(gyaw - syaw), 0.0), lim.max_step_yaw)
            yaw = syaw + th
            c, s = math.cos(yaw), math.sin(yaw)
            dx, dy = gx - sx, gy - sy
            x, lat = c * dx + s * dy, side * (-s * dx + c * dy)
            # at most `_CATCH_UP` of the longest step away from the steady step at this command, no step back
            catch = _CATCH_UP * lim.max_step_length
            x = min(max(x, vx * period - catch), vx * period + catch)
            reach = max(_CATCH_UP_LENGTH * lim.max_step_length, abs(vx) * period)
            x = min(max(x, -reach), reach)
            x = max(x, 0.0) if self._travel_x >= 0.0 else min(x, 0.0)
            nominal = spacing + (2.0 * abs(vy) * period if vy * side > 0.0 else 0.0)
            lat = min(max(lat, nominal - catch), nominal + catch)
            lat = max(lat, lim.min_foot_distance)
            length = math.hypot(x, lat - spacing)
            if length > lim.max_step_length:
                k = lim.max_step_length / length * (1.0 - 1e-9)
                x, lat = x * k, max(spacing + (lat - spacing) * k, lim.min_foot_distance)
                room = lim.max_step_length * (1.0 - 1e-9)
                x = math.copysign(min(abs(x), math.sqrt(max(room**2 - (lat - spacing) ** 2, 0.0))), x)
            y = side * lat
            trip.append((x, y, math.degrees(th)))
            poses[foot] = (sx + c * x - s * y, sy + s * x + c * y, poses[foot][2], yaw)
            foot = support
        if not trip:
            return []
        return plan_relative(self._planar(feet, LEFT), self._planar(feet, RIGHT), other_foot(first), trip,
                             single_support=p["single_support"], double_support=p["double_support"],
                             limits=self._limits(), degrees=True)

    def set_velocity(self, vx: float, vy: float, omega: float) -> None:
        """Walk at (vx, vy) m/s in the robot frame, turning at ``omega`` rad/s, steps planned on the fly.

        The steps follow a reference stance, the integral of the commanded velocity from the stance where the
        command found the robot (see `_velocity_steps`): the robot ends where the reference went, whatever
        the delays (the start, the steps already committed to the preview window when the command changes).
        From standing, the first step lifts off ``initial_double_support`` s after the command (1 s, a step's
        time) after a still ``velocity_start_hold`` (default none: the reference already moves, and
        `_balanced_start` makes the start one the preview controller can follow). Steps already committed to
        the preview window are kept, so a change shows in the steps after about the preview time. All zero: the
        steps bring the feet side by side where the reference stopped, then the walk ends (``stop()`` ends it
        after the committed steps instead). Too fast
        for the step limits: ValueError.
        """
        v = self._velocity_tuple(vx, vy, omega, "set_velocity")
        if v == (0.0, 0.0, 0.0):
            self._velocity = v
            if self.in_process and self._mode == "velocity":
                self._replan(self._velocity_steps, restart=False)
            return
        self._check_velocity(*v, self._params)
        if not self.in_process:
            feet = self._feet_now()
            self._ref = self._stance(feet)
            self._command(v)
            n_init = self._ticks_of("initial_double_support")
            hold = self._velocity_hold
            steps = self._velocity_steps(feet, "")
            tl = self._timeline(feet, self.zmp[:2], hold, n_init, steps)
            self._balanced_start(tl, hold, n_init)
            self._start(tl, "velocity")
            return
        if self._mode != "velocity":
            self._ref = self._stance(self._feet_now())
        self._command(v)
        self._mode = "velocity"
        self._replan(self._velocity_steps, restart=True)

    def _balanced_start(self, tl: Timeline, hold: int, n: int) -> None:
        """Shape the first double support's ZMP reference (rows hold..hold+n of ``tl``, after a still ``hold``)
        so that the plan can start now.

        Why: with no still hold the preview window shows the plan's first ZMP shift under a second ahead, and
        the preview controller (nearly free jerk) answers with a jump of its model ZMP far outside the feet.
        A plan a linear inverted pendulum at rest can follow has the divergent component of motion of now
        (xi = c + c'/w, the CoM at rest) equal to the future ZMP weighted by w e^(-w t) (Englsberger's DCM):
        a bump sin^2(pi k / n) times q is added to the ZMP ramp, q solved from that condition (per axis) and
        kept within the feet (the ZMP first goes toward the foot that will swing, as a person's does). The
        rows beyond stay as planned, so the walk joins the same gait."""
        if n < 2 or not tl.steps:
            return
        assert self._preview is not None
        w = math.sqrt(self._preview.gravity / self._preview.com_height)
        # the future as the preview controller sees it: its window, then the window's last value held
        m = min(self._preview.n_preview, tl.zmp.shape[0])
        if hold + 2 > m:
            return  # the first shift is beyond the window: the preview controller sees it come
        k = np.arange(m)
        weight = (1.0 - math.exp(-w * self.dt)) * np.exp(-w * self.dt * k)
        weight[-1] = math.exp(-w * self.dt * (m - 1))
        bump = np.zeros(tl.zmp.shape[0])
        bump[hold:hold + n + 1] = np.sin(np.pi * np.arange(n + 1) / n) ** 2
        xi = self._preview.com[:2] + self._preview.com_vel[:2] / w
        q = (xi - weight @ tl.zmp[:m]) / float(weight @ bump[:m])
        feet = tl.pose[0, :, :2]
        lo, hi = feet.min(axis=0) - 0.05, feet.max(axis=0) + 0.05
        mid = hold + n // 2
        q = np.clip(tl.zmp[mid] + q, lo, hi) - tl.zmp[mid]
        tl.zmp += bump[:, None] * q[None, :]

    def track_velocity(self, vx: float, vy: float, omega: float) -> None:
        """The command a walk in the velocity mode integrates from now on, without replanning (the steps beyond
        the preview window take it at the next touch-down): for a command sampled every tick (a hand's
        admittance velocity) whose integral the walk must follow. Not walking from a velocity: nothing. Too
        fast for the step limits: ValueError, the command stays as it was."""
        v = self._velocity_tuple(vx, vy, omega, "track_velocity")
        if self.in_process and self._mode == "velocity" and v != self._velocity:
            if v != (0.0, 0.0, 0.0):
                self._check_velocity(*v, self._params)
            self._command(v)

    @staticmethod
    def _velocity_tuple(vx: float, vy: float, omega: float, what: str) -> tuple[float, float, float]:
        try:
            v = (float(vx), float(vy), float(omega))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{what}: expected three numbers vx vy omega, got {(vx, vy, omega)!r}") from exc
        if not all(math.isfinite(a) for a in v):
            raise ValueError(f"{what}: expected finite numbers, got {v!r}")
        return v

    def _command(self, v: tuple[float, float, float]) -> None:
        """Take the command ``v``; a moving one also sets the direction of travel (in the reference's frame)
        the steps keep to."""
        self._velocity = v
        if v[0] != 0.0 or v[1] != 0.0:
            self._travel = math.atan2(v[1], v[0])
            self._travel_x = v[0]

    # ------------------------------------------------------------------ tick
    def step(self) -> None:
        """Advance one ``dt``: a preview-control tick, then the references of the new instant."""
        self.time += self.dt
        tl = self._tl
        if not self.in_process or tl is None:
            return
        if self._mode == "velocity" and self._ref is not None:
            self._ref = self._moved(self._ref, self._velocity, self.dt)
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
                self._replan(self._velocity_steps, restart=self._velocity != (0.0, 0.0, 0.0))
        else:
            pc.step(tl.zmp[tl.end:tl.end + n])
            self._settle += 1
            err = abs(pc.com[0] - tl.zmp[tl.end, 0]) + abs(pc.com[1] - tl.zmp[tl.end, 1])
            speed = abs(pc.com_vel[0]) + abs(pc.com_vel[1])
            if (err < 1e-5 and speed < 1e-5) or self._settle * self.dt > 5.0:
                self._finish()
                return
        self._publish_com()

    def _publish_row(self, tl: Timeline, i: int) -> None:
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
        self._ref = None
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

    def double_support(self) -> tuple[Footstep, float] | None:
        """The double support under way between two steps: (the next step's footstep, s to its lift-off); None
        in a single support, standing, in the first double support of a walk or the last one."""
        k = self._next_lift()
        if not k:  # (None, or 0: the first double support of a walk)
            return None
        tl = self._tl
        assert tl is not None
        return tl.steps[k], (tl.lift[k] - self._i) * self.dt

    def start_next_step(self, remaining: float) -> bool:
        """Bring the next lift-off forward to ``remaining`` s from now (a double support cut short: the ZMP
        reference reaches the next support sole by then); the steps keep their footsteps and timings. Returns
        whether the plan changed (False: not in a double support between steps, or it ends sooner anyway)."""
        k = self._next_lift()
        tl = self._tl
        if not k or tl is None:
            return False
        n = max(1, ticks(float(remaining), self.dt))
        if n >= tl.lift[k] - self._i:
            return False
        self._replan_double_support(k, n)
        return True

    def _next_lift(self) -> int | None:
        """The index of the step whose lift-off comes next, when the robot is in a double support before it (the
        first one of a plan included); None in a single support, standing or in the last double support."""
        tl, i = self._tl, self._i
        if tl is None or self.contact_phase != 0:
            return None
        for k, a in enumerate(tl.lift):
            if i < a:
                return k if k == 0 or tl.touch[k - 1] <= i else None
        return None

    def coming_lift_off(self) -> tuple[Footstep, float, np.ndarray] | None:
        """In a double support with a lift-off to come (the first of a plan's included): (that step's footstep,
        s to its lift-off, the feet now: (2, 4) x, y, z, yaw of left, right); None otherwise."""
        k = self._next_lift()
        if k is None:
            return None
        tl = self._tl
        assert tl is not None
        return tl.steps[k], (tl.lift[k] - self._i) * self.dt, tl.pose[self._i]

    def hold_lift_off(self, seconds: float, zmp_back: float = 0.0) -> bool:
        """The next lift-off ``seconds`` later (the double support under way lasts that much longer); meanwhile
        the ZMP reference goes ``zmp_back`` (0..1) of the way back to the feet's middle and returns (a sin² bump
        on its ramp to the next support sole). The steps keep their footsteps and timings; the preview controller
        keeps its state. Returns whether the plan changed (False: no lift-off to come from a double support)."""
        k = self._next_lift()
        tl = self._tl
        if k is None or tl is None:
            return False
        self._replan_double_support(k, tl.lift[k] - self._i + max(1, ticks(float(seconds), self.dt)), zmp_back)
        return True

    def _replan_double_support(self, k: int, n: int, zmp_back: float = 0.0) -> None:
        """The plan from now: the double support under way lasting ``n`` ticks (the ZMP reference from where it
        is to step ``k``'s support sole, ``zmp_back`` of the way back to the feet's middle on its way), then
        steps ``k``... as planned (`start_next_step`, `hold_lift_off`)."""
        tl, i = self._tl, self._i
        assert tl is not None
        feet = tl.pose[i].copy()
        new = self._timeline(feet, tl.zmp[i], 0, n, tl.steps[k:])
        back = min(max(float(zmp_back), 0.0), 1.0)
        if back > 0.0:
            ramp = new.zmp[:n + 1]
            s = np.sin(np.pi * np.arange(n + 1) / n) ** 2 * back
            ramp += s[:, None] * (0.5 * (feet[0, :2] + feet[1, :2]) - ramp)
        self._tl = new
        self._i = 0
        self._settle = 0
        self._publish_row(new, 0)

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

        def plan(feet: np.ndarray, zmp0: np.ndarray, first_ds: int, steps: list[Footstep]) -> Timeline:
            return self._timeline(feet, zmp0, 0, first_ds, steps)

        self._tl, landed = adjusted_swing(tl, i, self.dt, self._tilt, shift, remaining, carry, next_swing,
                                          next_double_support, plan)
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
        self._start_hold = ticks(v, self.dt)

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
        self._start_hold = ticks(hold, self.dt)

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
