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
in a double support, the next lift-off (``shortest_double_support``) and a ``recovery_swing``. The bound counts
no detection delay and no hip strategy (angular momentum): it is the LIP's, not the robot's, limit.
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

    @property
    def omega(self) -> float:
        return math.sqrt(GRAVITY / self.com_height)


@dataclass(frozen=True)
class GaitPhase:
    """Where the gait is at an instant: single support on ``stance`` ('left'/'right'), ``left`` s to the
    touch-down; or a double support (stance 'both') with ``left`` s to the next lift-off, whose foot is
    ``next_swing``."""

    stance: str
    left: float
    next_swing: str


def phase_at(t: float, start: float, single: float, double: float, first_swing: str = "left") -> GaitPhase:
    """The phase ``t`` s after the steps were given, for a walk whose first lift-off comes at ``start`` s, steps
    of ``single`` s in the air and ``double`` s on both feet, the first swing by ``first_swing``."""
    other = {"left": "right", "right": "left"}
    if t < start:
        return GaitPhase("both", start - t, first_swing)
    period = single + double
    k, into = divmod(t - start, period)
    swing = first_swing if int(k) % 2 == 0 else other[first_swing]
    if into < single:
        return GaitPhase(other[swing], single - into, swing)
    return GaitPhase("both", period - into, other[swing])


def _ankle_margin(m: CaptureModel, phase: GaitPhase, c: float, s: float) -> float:
    """How far the ZMP can go from the planned one toward (c, s) (heading frame) within the support."""
    half_l, half_w = 0.5 * m.sole_length, 0.5 * m.sole_width
    if phase.stance == "both":  # the ZMP between the feet: the hull of both soles
        return abs(c) * half_l + abs(s) * (half_w + 0.5 * m.foot_spacing)
    return abs(c) * half_l + abs(s) * half_w


def capture_force(m: CaptureModel, phase: GaitPhase, angle_deg: float, duration: float) -> float:
    """The largest push (N) of ``duration`` s toward ``angle_deg`` (from the robot's forward axis toward its left)
    that one step within the limits (or, toward the stance side, two) absorbs, starting in ``phase``."""
    w = m.omega
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    a = _ankle_margin(m, phase, c, s)
    grow = math.exp(w * duration) - 1.0
    options: list[tuple[float, float]] = []  # (touch-down from the push start, ZMP gained in the push direction)
    if phase.stance != "both":
        first = min(phase.left, m.shortest_swing)
        swing_side = 1.0 if phase.stance == "right" else -1.0  # the foot in the air is left (+y) of the stance
        inward = swing_side * s < -0.3  # toward the stance side: the swing foot would cross
        if inward:
            room = max(0.0, m.foot_spacing - m.min_foot_distance)
            options.append((first, min(m.max_shift, room / max(abs(s), 1e-9))))
            options.append((first + m.recovery_double_support + m.recovery_swing, m.max_shift))
        else:
            options.append((first, m.max_shift))
    else:
        options.append((min(phase.left, m.shortest_double_support) + m.recovery_swing, m.max_shift))
    best = m.mass * w * w * a * (1.0 + 1.0 / grow)  # the ankles alone
    for t_land, r in options:
        t_land = max(t_land, duration)
        f = m.mass * w * w * (a + (a + r * math.exp(-w * (t_land - duration))) / grow)
        best = max(best, f)
    return best
