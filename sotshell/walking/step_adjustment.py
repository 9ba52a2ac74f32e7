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

Pure functions on plain numbers: the pattern generator entity measures ξ and applies the result
(:meth:`sotshell.walking.WalkingPatternGenerator.adjust_swing`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

__all__ = ["StepAdjustmentGains", "StepAdjustment", "adjust_footstep", "GAIN_NAMES"]


@dataclass(frozen=True)
class StepAdjustmentGains:
    """A robot's step-adjustment law (``[step_adjustment]`` of robots/*.toml; defaults sized for Talos)."""

    threshold: float = 0.05  # m: the DCM offset below which nothing changes (the unpushed walk's noise)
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
) -> StepAdjustment | None:
    """The adjustment of a swing of ``foot`` ('left'/'right') from ``support`` (x, y, yaw) toward ``planned``
    (x, y, yaw), ``remaining`` s before its planned touch-down, for a measured DCM offset (world x, y).

    None when nothing should change: the offset is under the threshold, or the touch-down is too close.
    """
    ex, ey = float(dcm_offset[0]), float(dcm_offset[1])
    size = math.hypot(ex, ey)
    if size <= gains.threshold or remaining < gains.latest:
        return None
    # what the ankles cannot take (the offset beyond the threshold), as it will have grown at touch-down
    grow = math.exp(omega * min(remaining, gains.horizon)) * (1.0 - gains.threshold / size)
    px, py = ex * grow, ey * grow
    dx, dy = gains.gain * px, gains.gain * py
    # in the new foot's heading frame (the frame the step limits are written in)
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
    largest = min(gains.max_shift, gains.max_speed * remaining)
    if n > largest:
        sx2 *= largest / n
        sy2 *= largest / n
    clamped = abs(sx2 - sx) > 1e-9 or abs(sy2 - sy) > 1e-9
    # toward the stance side by more than the stance sole can take: no landing of the swing foot catches it
    # (short of crossing); land early, and the stance foot's next step goes outward by the rest
    crossover = -side * sy > gains.crossover
    t_new = min(remaining, max(gains.shortest_swing, gains.latest)) if crossover else remaining
    left_over = sy - sy2 if crossover else 0.0
    carry_x, carry_y = -s * left_over, c * left_over
    cn = math.hypot(carry_x, carry_y)
    if cn > gains.max_shift:
        carry_x *= gains.max_shift / cn
        carry_y *= gains.max_shift / cn
    wx, wy = c * sx2 - s * sy2, s * sx2 + c * sy2
    return StepAdjustment((wx, wy), t_new, (carry_x, carry_y), (px, py), clamped)
