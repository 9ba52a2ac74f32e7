"""The capturability bound of a push: the largest push a linear inverted pendulum with the robot's feet and step
limits could absorb, at a given instant of the gait and from a given direction.

Why: a measured push limit means little alone; a fall should come only from a push that no step within the
robot's limits can absorb (Koolen, Pratt et al. 2012, "Capturability-based analysis of legged locomotion").
This module gives that limit, so that the push map shows the measured smallest falling force next to it.

The model (the LIP, ω = sqrt(g / h)): the DCM ξ = c + ċ/ω obeys ξ̇ = ω (ξ − p) + F / (m ω) under a horizontal
force F. Its offset e from the plan, in the push direction, with the ankles holding the ZMP at the sole's edge
(``a`` beyond the planned ZMP, the ankle strategy) from the push on:

    during the push (0 < t < Δ):  e(t) = (F / (m ω²) − a) (exp(ω t) − 1)
    after it:                     e(t) − a = (e(Δ) − a) exp(ω (t − Δ))

A step that lands at T_L with its ZMP ``r`` further in the push direction (and the same ankle margin there)
captures the robot if e(T_L) <= r + a, so the largest force absorbed is

    F = m ω² (a + (a + r exp(−ω (T_L − Δ))) / (exp(ω Δ) − 1))        (T_L >= Δ; r = 0: the ankles alone).

T_L is the earliest touch-down a step in that direction can have: the foot in the air landed early
(``shortest_swing`` from the push, at the soonest), or, when that foot cannot go there (toward the stance
side: it would cross), the stance foot's next step (that landing, a double support and a ``recovery_swing``);
in a double support, the next lift-off (``shortest_double_support``) and a ``recovery_swing``. Sideways in a
double support, the room ``a`` is the hull's edge on the push's side from where the plan has the ZMP then (the
plan moves it across, `GaitPhase.share`: late in a double support it is nearly on the next stance sole), and
only the foot on the push's side can step that way: toward the next stance foot that foot steps out once its
weight is on the other one (as toward a single support's stance side). The ankles alone are there the lift-off
held for as long as it takes, which leaves the plan: their room is from the plan's DCM, which leads its ZMP
across the feet, to the hull's edge (the LIP's ξ(Δ) <= edge; `_planned_dcm_share`, the pattern generator's own
plan to 0.001 of the feet's distance). (The ZMP taken in the middle of the feet, either foot free to step,
overstated it: G1 50 ms before a lift-off, pushed toward the next stance foot, 100-110 N; the room from the
plan's ZMP, stops 36-44, 58 N; from its DCM, 29 N.) So are the ankles alone sideways in a single support (the
robot caught on its stance sole, 0-step capturable: ξ(Δ) within that sole): their room is from the plan's DCM,
which leaves the sole's centre toward where the foot in the air lands, more toward the stance side than the
sole's half width (G1: 0.8 cm more at the lift-off, 3.5 cm 0.4 s before the touch-down), less toward the other
(none late in the swing, where the step decides); the same across the lift-off as in the double support's end.
(From the plan's ZMP, stops 34-44, G1's bound toward its stance foot was 22 N all through the swing; from its
DCM, 26 N at the lift-off, 32 N 0.6 s before the touch-down, 43 N 0.4 s before, pushed at the chest.) The
steps' options stay counted from the plan's (e at the landing against the shift and the new sole's room): a
DCM that leads the ZMP toward the new foot makes them conservative. The bound counts no detection delay and no
hip strategy (angular momentum): it is the LIP's, not the robot's, limit.

A push in another direction is taken axis by axis, in the heading frame: the LIP's forward and sideways motions
are independent, and the ZMP's room in a sole (a rectangle aligned with the heading) is a box, L/2 forward and
W/2 sideways. So a push F toward (cos θ, sin θ) is absorbed only if its forward part F·|cos θ| and its sideways
part F·|sin θ| each are: the bound is min(F_forward / |cos θ|, F_sideways / |sin θ|), each axis with its own
best option (the foot in the air may land early forward while the stance foot's later step takes the sideways
part: one step of each foot). The ZMP at the sole's corner does not hold the DCM's offset along the diagonal:
the offset's other component diverges (the support function |cos θ|·L/2 + |sin θ|·W/2 that a one-dimensional
model along the push would use overstates the diagonal bound up to twice on a narrow sole).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["CaptureModel", "GaitPhase", "phase_at", "capture_force"]

GRAVITY = 9.81


@dataclass(frozen=True)
class CaptureModel:
    """The robot's numbers the bound needs (mass, CoM height, sole, feet apart, step limits and timings)."""

    mass: float  # kg
    com_height: float  # m
    sole_length: float  # m
    sole_width: float  # m
    foot_spacing: float  # m, feet apart sideways standing
    max_shift: float  # m, the largest move of a footstep
    min_foot_distance: float  # m, the feet no closer sideways
    shortest_swing: float  # s, an early landing this long after the decision at the soonest
    recovery_swing: float  # s, the swing of a step taken to recover
    recovery_double_support: float  # s
    shortest_double_support: float  # s
    single_support: float = 0.8  # s, the gait's planned swing
    double_support: float = 0.2  # s, and double support
    push_height: float | None = None  # m, where the push lands (its moment about the ground); None: the CoM's

    @property
    def omega(self) -> float:
        return math.sqrt(GRAVITY / self.com_height)


@dataclass(frozen=True)
class GaitPhase:
    """Where the gait is at an instant: single support on ``stance`` ('left'/'right'), ``left`` s to the
    touch-down; or a double support (stance 'both') with ``left`` s to the next lift-off, whose foot is
    ``next_swing``, and the planned ZMP at ``share`` of the way from that foot's sole to the other one's (the plan
    moves it across during the double support: late in one, the ZMP is nearly on the next stance sole)."""

    stance: str
    left: float
    next_swing: str
    share: float = 0.5  # in a double support: the planned ZMP's place between the soles (0: the next swing foot's
    #                     sole, 1: the other one's, 0.5: the middle)


def phase_at(t: float, start: float, single: float, double: float, first_swing: str = "left",
             steps: int | None = None, first_double: float | None = None,
             last_double: float | None = None) -> GaitPhase:
    """The phase ``t`` s after the steps were given, for a walk whose first lift-off comes at ``start`` s, steps
    of ``single`` s in the air and ``double`` s on both feet, the first swing by ``first_swing``; after the
    landing of the last of ``steps`` steps (None: a walk without end), a double support for good.

    The planned ZMP's place (`GaitPhase.share`) follows the plan's (:mod:`.timeline`): across the double
    support between two steps, from the sole of the foot about to swing to the other one; in the first one
    (``first_double`` s before the first lift-off; None: unknown, the middle), from the middle of the feet to
    the first stance sole; after the last landing, back to the middle in ``last_double`` s (None: at once)."""
    other = {"left": "right", "right": "left"}
    if t < start:
        share = 0.5
        if first_double is not None and first_double > 0.0 and start - t < first_double:
            share = 0.5 + 0.5 * (1.0 - (start - t) / first_double)
        return GaitPhase("both", start - t, first_swing, share)
    period = single + double
    k, into = divmod(t - start, period)
    if steps is not None and (k >= steps or (k == steps - 1 and into >= single)):
        last = first_swing if (steps - 1) % 2 == 0 else other[first_swing]
        since = t - (start + (steps - 1) * period + single)  # since the last landing
        share = 0.5 if not last_double else 0.5 * min(1.0, since / last_double)
        # standing: the next step, if any, by the other foot (the last stance foot, where the ZMP was)
        return GaitPhase("both", math.inf, other[last], share)
    swing = first_swing if int(k) % 2 == 0 else other[first_swing]
    if into < single:
        return GaitPhase(other[swing], single - into, swing)
    left = period - into
    return GaitPhase("both", left, other[swing], 1.0 - left / double if double > 0.0 else 1.0)


def _sole_margin(m: CaptureModel, c: float, s: float) -> float:
    """How far the ZMP can go from a sole's centre toward (c, s) (heading frame) within that one sole."""
    return abs(c) * 0.5 * m.sole_length + abs(s) * 0.5 * m.sole_width


def _toward_swing(phase: GaitPhase, s: float) -> bool:
    """In a double support, whether sideways toward the sign of ``s`` is the side of the foot about to swing."""
    return (1.0 if phase.next_swing == "left" else -1.0) * s > 0.0


def _to_soles(m: CaptureModel, phase: GaitPhase, s: float) -> tuple[float, float]:
    """In a double support, sideways toward the sign of ``s``: the distances from the planned ZMP to the centre
    of the sole on that side and to the other sole's (the feet ``foot_spacing`` apart, the ZMP at ``share``)."""
    to_swing, to_stance = phase.share * m.foot_spacing, (1.0 - phase.share) * m.foot_spacing
    return (to_swing, to_stance) if _toward_swing(phase, s) else (to_stance, to_swing)


def _ankle_margin(m: CaptureModel, phase: GaitPhase, c: float, s: float) -> float:
    """How far the ZMP can go from the planned one toward (c, s) (heading frame) within the support."""
    if phase.stance == "both":  # the ZMP between the feet: the hull of both soles, from where the plan has it
        return _sole_margin(m, c, s) + abs(s) * _to_soles(m, phase, s)[0]
    return _sole_margin(m, c, s)


def _planned_dcm_share(m: CaptureModel, phase: GaitPhase) -> float:
    """The plan's DCM sideways as a share of the way between the feet, 1 at the sole that carries the robot next
    (a double support: the next stance foot's; a single support: the stance foot's) and 0 at the other one's (in a
    double support the next swing foot's, as `GaitPhase.share` places the plan's ZMP; in a single support where
    the foot in the air lands): the bounded solution of the LIP under the plan's ZMP, ξ(0) = ω ∫ exp(−ω s) p(s)
    ds, with p linear to the next stance sole until the lift-off (a double support) or on the stance sole until
    the touch-down (a single support), then the steps of the walk (a double support across, a swing on the other
    sole, ...; a walk without end: e^(-ω·period) of each further step). Standing (no lift-off planned): the ZMP's
    place.

    Why: the DCM leads the ZMP across the feet (50 ms before G1's lift-off the plan's ZMP is at 0.75 of the way,
    its DCM at 0.95; 0.4 s before a touch-down the DCM is 3.5 cm in from the stance sole's centre), and the ankles
    alone (the ZMP at a sole's edge while the robot stays on its feet) hold the robot while its DCM is inside that
    edge: their room is from where the DCM is, not from where the plan's ZMP is."""
    if not math.isfinite(phase.left):
        return phase.share
    w = m.omega
    total = 0.0
    s0 = 0.0

    def segment(length: float, u0: float, u1: float) -> None:
        # ω ∫ exp(−ω s) u(s) ds over [s0, s0 + length], u linear from u0 to u1
        nonlocal total, s0
        if length <= 0.0:
            return
        e0, e1 = math.exp(-w * s0), math.exp(-w * (s0 + length))
        total += u0 * (e0 - e1) + (u1 - u0) / length * e0 * (1.0 - math.exp(-w * length) * (1.0 + w * length)) / w
        s0 += length

    if phase.stance == "both":
        segment(phase.left, phase.share, 1.0)
        side = 1.0  # (on the next stance sole: its swing comes next)
    else:
        segment(phase.left, 1.0, 1.0)
        segment(m.double_support, 1.0, 0.0)
        side = 0.0
    while math.exp(-w * s0) > 1e-9 and m.single_support + m.double_support > 0.0:
        segment(m.single_support, side, side)
        segment(m.double_support, side, 1.0 - side)
        side = 1.0 - side
    return total + side * math.exp(-w * s0)


def _dcm_room(m: CaptureModel, phase: GaitPhase, c: float, s: float) -> float:
    """Sideways, how far the DCM can go from the plan's toward (c, s) before it leaves the support (the ankles
    alone, 0-step capturable: ξ(Δ) <= edge): from the plan's DCM (`_planned_dcm_share`) to the edge on the push's
    side. Toward the outside of the sole that carries the robot (next), that sole's edge; toward the other side,
    in a double support the other sole's edge (a lift-off held for as long as it takes), in a single support the
    carrying sole's inner edge (none once the DCM has left that sole, late in a swing)."""
    sole = _sole_margin(m, c, s)
    u = _planned_dcm_share(m, phase)
    past = abs(s) * m.foot_spacing * (1.0 - u)  # the DCM in from the carrying sole's centre
    if phase.stance == "both":
        if _toward_swing(phase, s):
            return sole + abs(s) * m.foot_spacing * u
        return sole + past
    outward = (1.0 if phase.stance == "right" else -1.0) * s < 0.0  # toward the stance side
    return sole + past if outward else max(sole - past, 0.0)


def _offset(segments: list[tuple[float, float]], duration: float, k: float, omega: float) -> tuple[float, float]:
    """The DCM offset at the end of ``segments`` = [(end time, ZMP margin), ...] from the push start, as
    (A, B): offset = A·F + B for a push F of ``duration`` s. In each segment ė = ω (e − d) + F/(m ω) during the
    push (``k`` = 1 / (m ω²)), the ZMP held ``d`` beyond the planned one in the push direction (negative: short
    of it, the support on the other side of the plan's)."""
    a_f, b = 0.0, 0.0
    t0 = 0.0
    cuts = sorted({t for t, _ in segments} | {duration})  # (a landing before the push ends: at its end)
    for t1 in cuts:
        if t1 <= t0:
            continue
        d = next((m for end, m in segments if end >= t1 - 1e-12), segments[-1][1])
        kk = k if t1 <= duration + 1e-12 else 0.0
        g = math.exp(omega * (t1 - t0))
        a_f = (a_f + kk) * g - kk
        b = (b - d) * g + d
        t0 = t1
    return a_f, b


AXIS_EPS = 1e-9  # a direction component below this is none (cos 90° is 6e-17, not 0)


def capture_force(m: CaptureModel, phase: GaitPhase, angle_deg: float, duration: float) -> float:
    """The largest push (N, at ``push_height``) of ``duration`` s toward ``angle_deg`` (from the robot's forward
    axis toward its left) that the ankles, or a step of each foot within the limits, absorb, starting in
    ``phase``: the smaller of what the forward and the sideways axes take of their part of the push (the
    module's docstring says why)."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    best = math.inf
    if abs(c) > AXIS_EPS:
        best = _axis_force(m, phase, 0.0 if c > 0 else 180.0, duration) / abs(c)
    if abs(s) > AXIS_EPS:
        best = min(best, _axis_force(m, phase, 90.0 if s > 0 else 270.0, duration) / abs(s))
    return best


def _axis_force(m: CaptureModel, phase: GaitPhase, angle_deg: float, duration: float) -> float:
    """The largest push along one axis of the heading frame (``angle_deg`` 0, 90, 180 or 270) that the ankles, or
    one step within the limits, absorb, starting in ``phase``.

    Toward the stance side the foot in the air cannot go (it would cross): it lands where it can, and the
    stance foot, the one that could step out, must first be unloaded, its weight on the other foot, short of
    the plan's ZMP by the feet's distance, which drives the DCM further out. So the stance foot's recovering
    step (an early landing, a short double support, ``recovery_swing``) counts with that ZMP during its swing,
    and its planned step (at its planned time) with the other sole's edge; for both robots' soles and steps
    these add next to nothing to the ankles' bound: a push there is taken by the stance sole or not at all."""
    w = m.omega
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    a = _ankle_margin(m, phase, c, s)
    k = 1.0 / (m.mass * w * w)
    scale = m.com_height / (m.push_height or m.com_height)  # a push above the CoM tips more (its moment)
    grow = math.exp(w * duration) - 1.0
    # the ankles alone: sideways their room is from the plan's DCM (`_dcm_room`), along the sole from its ZMP
    best = m.mass * w * w * (_dcm_room(m, phase, c, s) if abs(s) > 0.5 else a) * (1.0 + 1.0 / grow)

    def step(segments: list[tuple[float, float]], r: float, a_land: float) -> None:
        nonlocal best
        a_f, b = _offset(segments, duration, k, w)
        if a_f > 0.0:
            best = max(best, (r + a_land - b) / a_f)

    if phase.stance != "both":
        first = max(min(phase.left, m.shortest_swing), duration)
        swing_side = 1.0 if phase.stance == "right" else -1.0  # the foot in the air is left (+y) of the stance
        inward = swing_side * s < -0.3  # toward the stance side: the swing foot would cross
        if inward:
            sole = _sole_margin(m, c, s)
            # the stance foot's recovering step: its weight on the foot just landed (as close as it may come)
            # while it swings
            lift = first + m.recovery_double_support
            closest = max(m.min_foot_distance, m.foot_spacing - m.max_shift)
            across = sole - abs(s) * closest  # the ZMP on the other sole, short of the plan's
            step([(lift, a), (lift + m.recovery_swing, across)], m.max_shift, sole)
            # its planned step: after the planned landing, double support and swing, the other sole's edge
            planned = phase.left + m.double_support + m.single_support
            step([(phase.left + m.double_support, a), (planned, sole)], m.max_shift, sole)
        else:
            step([(first, a)], m.max_shift, a)
    elif abs(s) < 0.5:  # forward or backward from a double support: the next lift-off, then a recovery swing
        step([(max(min(phase.left, m.shortest_double_support), 0.0) + m.recovery_swing, a)], m.max_shift, a)
    else:
        # sideways from a double support: only the foot on the push's side can step that way (the ankles alone,
        # `best`, are the lift-off held: the ZMP at the hull's edge on that side for as long as it takes)
        sole = _sole_margin(m, c, s)
        if _toward_swing(phase, s):
            # the foot about to swing steps out: at the planned lift-off, the ZMP then on the other sole where
            # the plan has it; or sooner, that ZMP short of the plan's, which has not yet reached that sole
            if math.isfinite(phase.left):  # (standing: no lift-off planned)
                step([(phase.left, a), (phase.left + m.recovery_swing, sole)], m.max_shift, sole)
            lift = min(phase.left, m.shortest_double_support)
            short = sole - abs(s) * _to_soles(m, phase, s)[1]
            step([(lift, a), (lift + m.recovery_swing, short)], m.max_shift, sole)
        else:
            # toward the next stance foot: the foot about to swing would cross (as toward a single support's
            # stance side); the foot on the push's side steps out once its weight is on the other foot, short
            # of the plan's ZMP (bound for this foot's sole) by the feet's distance
            lift = m.shortest_double_support
            step([(lift, a), (lift + m.recovery_swing, sole - abs(s) * m.foot_spacing)], m.max_shift, sole)
    return best * scale
