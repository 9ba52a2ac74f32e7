"""Step adjustment: where the foot in the air should land when the robot's DCM has left the plan's.

Why: the ankles (the ZMP within a sole) can move the divergent component of motion ξ = c + ċ/ω only as
far as the sole's edge; past it, a linear inverted pendulum (ξ̇ = ω (ξ - p), Englsberger 2011) keeps
diverging until a foot lands where ξ will be. So when the measured ξ is off the plan's by more than a
threshold, the swing foot's target moves by the offset ξ will have at touch-down beyond what the ankles
take (the threshold: the shift grows from zero, no jump),

    shift = gain · e · (1 - threshold / |e|) · exp(ω · min(T_remaining, horizon)),   e = ξ_measured - ξ_plan,

clamped to what a step may be, in the support foot's heading frame (and to what the foot can still reach:
``max_speed`` times the time left): no closer sideways than
``min_foot_distance`` (the feet never cross), no wider than ``max_width``, no longer than
``max_step_length`` from the side-by-side placement, and ``max_shift`` at most. When the offset points to
the stance side (pushed left while standing on the left foot), the swing foot cannot go there without
crossing; the crossover-free answer is to land it early (``shortest_swing`` s from now, at most) and let the
stance foot's next step go outward by what the swing foot could not take (``carry``), quickly
(``recovery_swing``).

The landing *time* can be chosen with the place (``step_timing`` > 0, Khadiv et al. 2016: a step that cannot
reach where ξ will be lands earlier, when ξ has diverged less), and in a double support a DCM offset past
``double_support_threshold`` brings the next lift-off forward (``cut_double_support``); both are off unless a
robot's table turns them on (measured on Talos at 90 N and G1 at 30 N they rescued no push that fell).

Pure functions on plain numbers: the pattern generator entity measures ξ and applies the result
(:meth:`sotshell.walking.WalkingPatternGenerator.adjust_swing`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np

from .footsteps import Footstep
from .timeline import FOOT_INDEX, Timeline, concat, ticks, yaw_matrices

__all__ = ["StepAdjustmentGains", "StepAdjustment", "adjust_footstep", "adjusted_swing", "cut_double_support",
           "held_lift_off", "GAIN_NAMES"]


@dataclass(frozen=True)
class StepAdjustmentGains:
    """A robot's step-adjustment law (``[step_adjustment]`` of robots/*.toml; defaults sized for Talos)."""

    threshold: float = 0.05  # m: the DCM offset below which nothing changes (the unpushed walk's noise)
    # m: the same along the support sole's length, where the ankles take more (a sole is longer than it is wide:
    # a forward offset within it decays by itself); 0: the threshold. The offset counted is what lies beyond
    # the ellipse of these two half-axes, in the support foot's heading frame
    forward_threshold: float = 0.0
    gain: float = 1.0  # footstep shift per metre of predicted DCM offset
    max_shift: float = 0.15  # m: the largest shift of one footstep
    max_width: float = 0.4  # m: the widest the feet may be apart sideways (support frame)
    shortest_swing: float = 0.15  # s: a swing shortened to land early lasts at least this from now
    latest: float = 0.1  # s: no adjustment when the foot lands sooner than this (it could not follow)
    horizon: float = 0.4  # s: the prediction looks this far ahead at most (the ankles act meanwhile)
    recovery_swing: float = 0.5  # s: the stance foot's outward step after an early landing swings this long
    recovery_double_support: float = 0.1  # s: ... after a double support this long at most
    crossover: float = 0.05  # m: a shift wanted toward the stance side beyond this lands early (about half a sole)
    max_speed: float = 0.5  # m/s: a shift is at most this times the time left (the foot must get there smoothly)
    # the landing time chosen too (adjust_footstep): the cost of shortening a swing, m²/s² (0: the time is the
    # planned one), and of the shift itself (per m² of the residual DCM offset's cost)
    step_timing: float = 0.0
    shift_cost: float = 0.05
    # double support: past this DCM offset (m) the next lift-off comes early (0: off), this long from now (s)
    double_support_threshold: float = 0.0
    shortest_double_support: float = 0.02
    # a lift-off held while something pushes the robot toward the foot that would carry it (`held_lift_off`,
    # pg.externalforce plugged): past this sideways force (N; 0: off) in a double support, within `hold_window` s
    # of the lift-off, it waits `hold_time` s more (again at the lift-off while the force lasts, `longest_hold` s
    # in all), the ZMP reference going `hold_zmp_back` of the way back to the feet's middle and returning meanwhile
    hold_force: float = 0.0
    hold_window: float = 0.1
    hold_time: float = 0.3
    hold_zmp_back: float = 0.5
    longest_hold: float = 0.6
    # ... and at the lift-off while the measured DCM is this far (m; 0: off) beyond the plan's toward that foot
    # (the push over, the DCM not yet back inside the sole that will carry it alone)
    hold_dcm: float = 0.0

    @property
    def smallest_threshold(self) -> float:
        """The smallest offset that can call for a step, whatever its direction (the ellipse's short axis)."""
        tf = self.forward_threshold
        return min(tf, self.threshold) if tf > 0.0 else self.threshold


_TIMING_STEP = 0.02  # s: the landing times the timing adjustment compares, this far apart

#: the keys a robot's [step_adjustment] table may give
GAIN_NAMES = tuple(StepAdjustmentGains.__dataclass_fields__)


@dataclass(frozen=True)
class StepAdjustment:
    """What the law decided: the world shift of the landing foot, its time to touch-down, the carry-over."""

    shift: tuple[float, float]  # world x, y (m) added to the planned landing position
    remaining: float  # s from now to touch-down (shortened, or the planned one)
    carry: tuple[float, float]  # world x, y (m) the next step (the stance foot's) should add
    predicted: tuple[float, float]  # the DCM offset expected at the planned touch-down (world, m)
    clamped: bool  # a limit cut the shift


def _limited(foot: str, support: Sequence[float], planned: Sequence[float], dx: float, dy: float, time_left: float,
             gains: StepAdjustmentGains, min_foot_distance: float, foot_spacing: float, max_step_length: float,
             ) -> tuple[float, float, float, float, float, float, float]:
    """The world shift (dx, dy) of a footstep clamped to what a step may be, in the new foot's heading frame
    (the frame the step limits are written in): (clamped x, lateral; wanted x, lateral; cos, sin of the heading;
    the foot's side, +1 left)."""
    yaw = float(planned[2])
    c, s = math.cos(yaw), math.sin(yaw)
    side = 1.0 if foot == "left" else -1.0
    rx = c * (planned[0] - support[0]) + s * (planned[1] - support[1])
    ry = -s * (planned[0] - support[0]) + c * (planned[1] - support[1])
    sx, sy = c * dx + s * dy, -s * dx + c * dy
    want_x, want_lat = rx + sx, side * (ry + sy)
    lat = min(max(want_lat, min_foot_distance), max(gains.max_width, side * ry))
    # the step's length from the side-by-side placement, then the shift's own size
    fx = want_x
    reach = max_step_length ** 2 - (lat - foot_spacing) ** 2
    fx_max = math.sqrt(reach) if reach > 0.0 else 0.0
    fx_max = max(fx_max, abs(rx))  # never worse than the planned step
    fx = min(max(fx, -fx_max), fx_max)
    sx2, sy2 = fx - rx, side * lat - ry
    n = math.hypot(sx2, sy2)
    largest = min(gains.max_shift, gains.max_speed * time_left)
    if n > largest:
        sx2 *= largest / n
        sy2 *= largest / n
    return sx2, sy2, sx, sy, c, s, side


def adjust_footstep(
    foot: str,
    support: Sequence[float],
    planned: Sequence[float],
    dcm_offset: Sequence[float],
    remaining: float,
    omega: float,
    gains: StepAdjustmentGains,
    min_foot_distance: float,
    foot_spacing: float,
    max_step_length: float,
    plan_dcm: Sequence[float] | None = None,
) -> StepAdjustment | None:
    """The adjustment of a swing of ``foot`` ('left'/'right') from ``support`` (x, y, yaw) toward ``planned``
    (x, y, yaw), ``remaining`` s before its planned touch-down, for a measured DCM offset (world x, y).

    With ``gains.step_timing`` > 0 the touch-down time is chosen too (Khadiv et al. 2016): among the landing
    times from ``shortest_swing`` to the planned one, the one whose step (clamped to the limits) leaves the
    smallest cost ``|r|² + step_timing·ΔT² + shift_cost·|Δu|²``, r the DCM offset no step within the limits
    absorbs, ΔT the shortening, Δu the shift. Landing at T from now, the step must go where the DCM will be:
    ``Δu(T) = e·exp(ωT) + (ξ_plan − p)(exp(ωT) − exp(ωT_planned))``, the second term the plan's own DCM motion
    (``plan_dcm`` = ξ_plan − p, the plan's DCM from the stance ZMP, world; None: not counted) that an early
    landing does not wait for. Without timing the growth is counted at most ``horizon`` s ahead (the ankles act
    meanwhile); the timing counts it in full to each candidate touch-down, so that a long swing's step sees what
    the DCM will have diverged by its end (stop 45: counted to the horizon, an outward step in G1's 0.8 s swing
    kept its time while the offset grew from 6 to 20 cm).

    None when nothing should change: the offset is under the threshold, or the touch-down is too close.
    """
    ex, ey = float(dcm_offset[0]), float(dcm_offset[1])
    size = math.hypot(ex, ey)
    th = threshold_along(ex, ey, float(support[2]), gains)
    if size <= th or remaining < gains.latest:
        return None
    lim = (gains, min_foot_distance, foot_spacing, max_step_length)
    # what the ankles cannot take (the offset beyond the threshold), as it will have grown at touch-down
    beyond = 1.0 - th / size
    grow = math.exp(omega * min(remaining, gains.horizon)) * beyond
    px, py = ex * grow, ey * grow
    dx, dy = gains.gain * px, gains.gain * py
    sx2, sy2, sx, sy, c, s, side = _limited(foot, support, planned, dx, dy, remaining, *lim)
    # toward the stance side by more than the stance sole can take: no landing of the swing foot catches it
    # (short of crossing); land early, and the stance foot's next step goes outward by the rest
    crossover = -side * sy > gains.crossover
    t_new = min(remaining, max(gains.shortest_swing, gains.latest)) if crossover else remaining
    if gains.step_timing > 0.0 and not crossover:
        t_new, sx2, sy2, sx, sy = _best_timing(foot, support, planned, ex, ey, beyond, remaining, omega,
                                               plan_dcm, lim, (t_new, sx2, sy2, sx, sy))
    clamped = abs(sx2 - sx) > 1e-9 or abs(sy2 - sy) > 1e-9
    left_over = sy - sy2 if crossover else 0.0
    carry_x, carry_y = -s * left_over, c * left_over
    cn = math.hypot(carry_x, carry_y)
    if cn > gains.max_shift:
        carry_x *= gains.max_shift / cn
        carry_y *= gains.max_shift / cn
    wx, wy = c * sx2 - s * sy2, s * sx2 + c * sy2
    return StepAdjustment((wx, wy), t_new, (carry_x, carry_y), (px, py), clamped)


def threshold_along(ex: float, ey: float, yaw: float, gains: StepAdjustmentGains) -> float:
    """The threshold in the direction of the offset (ex, ey) (world): ``threshold`` sideways and
    ``forward_threshold`` along a support foot heading ``yaw``, the ellipse's radius between them."""
    tf = gains.forward_threshold
    if tf <= 0.0 or tf == gains.threshold:
        return gains.threshold
    size = math.hypot(ex, ey)
    if size == 0.0:
        return gains.smallest_threshold
    c, s = math.cos(yaw), math.sin(yaw)
    f, lat = (c * ex + s * ey) / size, (-s * ex + c * ey) / size
    return 1.0 / math.sqrt((f / tf) ** 2 + (lat / gains.threshold) ** 2)


def _best_timing(foot: str, support: Sequence[float], planned: Sequence[float], ex: float, ey: float,
                 beyond: float, remaining: float, omega: float, plan_dcm: Sequence[float] | None,
                 lim: tuple[StepAdjustmentGains, float, float, float],
                 planned_answer: tuple[float, float, float, float, float]) -> tuple[float, float, float, float, float]:
    """The landing time (and its clamped and wanted shifts, heading frame) of least cost; see adjust_footstep."""
    gains = lim[0]
    earliest = min(remaining, max(gains.shortest_swing, gains.latest))
    px0, py0 = (float(plan_dcm[0]), float(plan_dcm[1])) if plan_dcm is not None else (0.0, 0.0)
    g_planned = math.exp(omega * remaining)
    best, best_cost = planned_answer, math.inf
    n = max(1, int(math.ceil((remaining - earliest) / _TIMING_STEP)))
    for k in range(n + 1):
        t = remaining - (remaining - earliest) * k / n
        g = math.exp(omega * t)
        dx = gains.gain * (ex * g * beyond + px0 * (g - g_planned))
        dy = gains.gain * (ey * g * beyond + py0 * (g - g_planned))
        sx2, sy2, sx, sy, _, _, _ = _limited(foot, support, planned, dx, dy, t, *lim)
        cost = ((sx - sx2) ** 2 + (sy - sy2) ** 2 + gains.step_timing * (remaining - t) ** 2
                + gains.shift_cost * (sx2 * sx2 + sy2 * sy2))
        if cost < best_cost - 1e-12:
            best, best_cost = (t, sx2, sy2, sx, sy), cost
    return best


def held_lift_off(force: Sequence[float] | None, toward_stance: Sequence[float], remaining: float, held: float,
                  dt: float, gains: StepAdjustmentGains, dcm_offset: Sequence[float] | None = None) -> float | None:
    """How much longer (s) the double support should last before the next lift-off, None: not at all.

    ``force``: the external force's estimate (world x, y; `ExternalForceObserver`; None: none);
    ``toward_stance``: the unit sideways vector (world) from the foot about to swing toward the one that will
    carry the robot; ``remaining``: s to the planned lift-off; ``held``: s this double support has been held
    already.

    Why: pushed toward the next stance foot, a robot that lifts the other foot is left on one sole, the push
    driving its DCM beyond that sole's outer edge, where the foot in the air cannot go (it would cross). On both
    feet the push has the whole width of the stance, so the lift-off waits while the push lasts: at the first
    sign of it within `hold_window` of the lift-off, and again at the lift-off if it still pushes,
    `longest_hold` s in all. Earlier in a double support the push is left to the ankles and seen again as the
    lift-off comes: G1 pushed 0.55 s before its first lift-off rocks on its feet, and that lift-off moved 0.3 s
    later fell; a short push at a landing (60 N for 0.1 s) is over early in the double support that follows,
    and holding it with the ZMP reference on its way back to the middle made two of them fall.

    ``dcm_offset`` (the measured DCM's offset from the plan's, world x, y): at the lift-off, past `hold_dcm`
    toward the next stance foot, the lift-off waits too (the push is over, but the DCM it drove is still beyond
    the plan's, at the sole's edge: on that sole alone the robot would tip over it; on both feet the ZMP at that
    edge brings it back)."""
    if (gains.hold_force <= 0.0 and gains.hold_dcm <= 0.0) or held >= gains.longest_hold - 1e-9:
        return None
    if gains.hold_dcm > 0.0 and dcm_offset is not None and remaining <= 1.5 * dt:
        off = float(dcm_offset[0]) * float(toward_stance[0]) + float(dcm_offset[1]) * float(toward_stance[1])
        if off > gains.hold_dcm:
            return min(gains.hold_time, gains.longest_hold - held)
    if force is None or gains.hold_force <= 0.0:
        return None
    push = float(force[0]) * float(toward_stance[0]) + float(force[1]) * float(toward_stance[1])
    if push <= gains.hold_force:
        return None
    if held > 0.0 and remaining > 1.5 * dt:  # held already: once more only at the lift-off
        return None
    if remaining > gains.hold_window + 1e-9:  # the lift-off is far yet: seen again when it comes
        return None
    return min(gains.hold_time, gains.longest_hold - held)


def cut_double_support(dcm_offset: Sequence[float], remaining: float, gains: StepAdjustmentGains) -> float | None:
    """The double support's new remaining time when the DCM offset calls for the next step now (start it early:
    ``shortest_double_support`` s from now), None when nothing changes (``double_support_threshold`` 0: off)."""
    if gains.double_support_threshold <= 0.0:
        return None
    if math.hypot(float(dcm_offset[0]), float(dcm_offset[1])) <= gains.double_support_threshold:
        return None
    if remaining <= gains.shortest_double_support + 1e-9:
        return None
    return gains.shortest_double_support

def adjusted_swing(tl: Timeline, i: int, dt: float, tilt: np.ndarray, shift: Sequence[float],
                   remaining: float | None, carry: Sequence[float], next_swing: float | None,
                   next_double_support: float, plan: Callable[[np.ndarray, np.ndarray, int, list[Footstep]], Timeline],
                   ) -> tuple[Timeline, Footstep]:
    """The plan ``tl`` from its row ``i`` (a single support) with the footstep in the air moved by ``shift``
    (world x, y) and landing ``remaining`` s from now (None: as planned; never later), the next footstep moved by
    ``carry`` more (swinging ``next_swing`` s, None: as planned, after a double support of
    ``next_double_support`` s at most); the steps after keep their relative placement. Returns the new plan
    (row 0 = now) and the footstep as it will land.

    The swing goes on from the foot's present pose and velocity: the planned swing plus the shift blended in
    smoothly when it lands on time, a cubic to the new goal (at rest, on the ground) when it lands early. The
    ZMP reference stays on the support sole until the touch-down; ``plan(feet, zmp0, first_ds, steps)`` builds
    the rest (double supports, swings, the final double support) from the new footsteps.
    """
    k = next(j for j, (a, b) in enumerate(zip(tl.lift, tl.touch, strict=True)) if a <= i < b)
    st = tl.steps[k]
    n_old = tl.touch[k] - i
    n = n_old if remaining is None else min(n_old, max(1, ticks(float(remaining), dt)))
    f = FOOT_INDEX[st.foot]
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
    rot = yaw_matrices(pose[..., 3]) @ tilt[None]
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
    swing = Timeline(zmp[:n], pose[:n], tr[:n], vel[:n], yaw_matrices(yaw_mid)[:n], phase[:n],
                      support[:n], [tl.lift[k] - i], [n], [landed], n)
    rest: list[Footstep] = []
    for j, later in enumerate(tl.steps[k + 1:]):
        moved = replace(later, x=later.x + cx, y=later.y + cy)
        if j == 0 and next_swing is not None:
            moved = replace(moved, single_support=max(2 * dt, float(next_swing)),
                            double_support=min(moved.double_support, float(next_double_support)))
        rest.append(moved)
    feet = pose[-1].copy()
    first_ds = ticks(rest[0].double_support, dt) if rest else 0
    after = plan(feet, tl.zmp[i], first_ds, rest)
    return concat(swing, after), landed
