"""Footsteps: the ``:stepseq`` convention of the JRL walking pattern generator, validation, velocity steps.

Convention (that of jrl-walkgen's ``StepStackHandler`` / ``ZMPDiscretization``, walk mode 0)
-------------------------------------------------------------------------------------------
``:stepseq x0 y0 θ0  x1 y1 θ1  x2 y2 θ2 ...``, lengths in metres, angles in **degrees**:

* The **first triple** is relative to the current stance (the frame half-way between the
  feet, heading the mean of the feet yaws). It does not move any foot: it names the
  **initial support foot**. ``y0 < 0`` means the right foot supports first (the left foot
  makes the first step), ``y0 > 0`` means the left one supports first. Scripts write
  ``0.0 -0.085 0.0`` for Talos (half the foot spacing); ``x0`` and ``θ0`` must be 0.
* Every **further triple** ``(x, y, θ)`` places the *other* foot relative to the previous
  footstep (the current support foot). ``θ`` is the yaw of the new foot relative to the support
  foot, and ``(x, y)`` is expressed in the support frame **after** rotating it by ``θ`` (the new
  foot's own heading frame), as in jrl-walkgen::

      yaw_new = yaw_sup + θ,     p_new = p_sup + Rz(yaw_sup + θ) (x, y)

  x is forward, y to the left. Feet alternate, so the sign of ``y`` says which foot moves:
  ``y > 0`` the left foot (placed left of the right support foot), ``y < 0`` the right foot.
  A sign that does not alternate would cross the feet and is refused.
* The walk ends with the last triple. Write a **closing step** yourself, as in the original
  (``0.0 ±spacing 0.0``), to end with the feet side by side.

Example (Talos, feet 0.17 m apart, 4 steps of 0.2 m, then a closing step)::

    0.0 -0.085 0.0   0.2 0.17 0.0   0.2 -0.17 0.0   0.2 0.17 0.0   0.0 -0.17 0.0

Limits checked on every step, in the new foot's heading frame: ``s*y >= min_foot_distance``
(s = +1 for a left step, -1 for a right one: no crossing, no collision), step length
``hypot(x, s*y - foot_spacing) <= max_step_length`` (the displacement from the nominal
side-by-side placement), ``|θ| <= max_step_yaw``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Footstep",
    "StepLimits",
    "planar_pose",
    "parse_triples",
    "relative_triple",
    "plan_relative",
    "plan_stepseq",
    "velocity_triples",
    "closing_triple",
]

LEFT = "left"
RIGHT = "right"


def other_foot(foot: str) -> str:
    """The foot that is not `foot` (feet alternate: the one that steps next, or that supports)."""
    return RIGHT if foot == LEFT else LEFT


def wrap_angle(a: float) -> float:
    """Angle in (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))


@dataclass(frozen=True)
class Footstep:
    """One step: ``foot`` lifts off at ``start`` (s after the plan start) and lands at (x, y, z, theta).

    The pose is in the world frame (theta = yaw in radians). ``double_support`` is the double
    support *before* the lift-off (during which the ZMP moves onto the other, supporting foot;
    the walk's initial double support replaces it for the first step), then ``single_support``
    lasts the swing.
    """

    foot: str
    x: float
    y: float
    theta: float
    z: float = 0.0
    start: float = 0.0
    single_support: float = 0.8
    double_support: float = 0.2

    @property
    def support(self) -> str:
        """The foot that stays on the ground during this step."""
        return other_foot(self.foot)

    @property
    def end(self) -> float:
        """Touch-down time (s after the plan start)."""
        return self.start + self.single_support


@dataclass(frozen=True)
class StepLimits:
    """What a step may be (defaults sized for Talos: 0.21 x 0.13 m soles, feet 0.17 m apart)."""

    max_step_length: float = 0.4
    min_foot_distance: float = 0.14
    max_step_yaw: float = math.radians(30.0)
    foot_spacing: float = 0.17


def planar_pose(pose: np.ndarray | Sequence[float]) -> tuple[float, float, float, float]:
    """(x, y, z, yaw) from a 4x4 homogeneous matrix or an (x, y, yaw) / (x, y, z, yaw) sequence."""
    a = np.asarray(pose, dtype=float)
    if a.shape == (4, 4):
        return float(a[0, 3]), float(a[1, 3]), float(a[2, 3]), math.atan2(a[1, 0], a[0, 0])
    if a.shape == (3,):
        return float(a[0]), float(a[1]), 0.0, float(a[2])
    if a.shape == (4,):
        return float(a[0]), float(a[1]), float(a[2]), float(a[3])
    raise ValueError(f"a foot pose must be a 4x4 matrix or (x, y, yaw) / (x, y, z, yaw), got shape {a.shape}")


def parse_triples(triples: Sequence[float] | Sequence[Sequence[float]] | np.ndarray) -> np.ndarray:
    """(n, 3) float array from a flat list ``x y θ x y θ ...`` or a list of triples; checks finiteness."""
    try:
        a = np.asarray(triples, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"stepseq: expected numbers x y theta ..., got {triples!r}") from exc
    if a.ndim == 1:
        if a.size % 3 != 0:
            raise ValueError(
                f"stepseq: expected triples x y theta, got {a.size} numbers (not a multiple of 3)"
            )
        a = a.reshape(-1, 3)
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"stepseq: expected triples x y theta, got an array of shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError("stepseq: every value must be a finite number")
    return a


def relative_triple(support: Sequence[float], new: Sequence[float]) -> tuple[float, float, float]:
    """(x, y, θ[rad]) of pose ``new`` relative to ``support`` (both (x, y, yaw)), convention above."""
    theta = wrap_angle(new[2] - support[2])
    c, s = math.cos(new[2]), math.sin(new[2])
    dx, dy = new[0] - support[0], new[1] - support[1]
    return c * dx + s * dy, -s * dx + c * dy, theta


def check_step(foot: str, x: float, y: float, theta: float, limits: StepLimits, index: int) -> None:
    """Raise ValueError when a relative step (θ in radians) is outside the robot's limits."""
    side = 1.0 if foot == LEFT else -1.0
    lateral = side * y
    label = f"step {index} ({foot} foot: x={x:g} y={y:g} theta={math.degrees(theta):g} deg)"
    if lateral < limits.min_foot_distance:
        if lateral <= 0.0:
            raise ValueError(
                f"{label}: the feet would cross; the {foot} foot must go to the "
                f"{'left' if side > 0 else 'right'} of the support foot (y {'>' if side > 0 else '<'} 0)"
            )
        raise ValueError(
            f"{label}: feet too close, |y| = {lateral:g} m < min_foot_distance {limits.min_foot_distance:g} m"
        )
    length = math.hypot(x, lateral - limits.foot_spacing)
    if length > limits.max_step_length + 1e-12:
        raise ValueError(
            f"{label}: step of {length:.3f} m from the side-by-side placement, longer than "
            f"max_step_length {limits.max_step_length:g} m"
        )
    if abs(theta) > limits.max_step_yaw + 1e-12:
        raise ValueError(
            f"{label}: turn of {math.degrees(abs(theta)):.1f} deg exceeds max_step_yaw "
            f"{math.degrees(limits.max_step_yaw):.1f} deg"
        )


def plan_relative(
    left: np.ndarray | Sequence[float],
    right: np.ndarray | Sequence[float],
    support: str,
    triples: np.ndarray | Sequence[Sequence[float]],
    *,
    single_support: float = 0.8,
    double_support: float = 0.2,
    initial_double_support: float = 1.0,
    limits: StepLimits | None = None,
    degrees: bool = True,
    first_index: int = 1,
) -> list[Footstep]:
    """Footsteps from relative triples, the first relative to the ``support`` foot ('left' or 'right').

    Each triple moves the foot that is not the current support (feet alternate); see the
    module docstring for the frame. Everything is validated before returning.
    """
    if support not in (LEFT, RIGHT):
        raise ValueError(f"support must be 'left' or 'right', got {support!r}")
    lim = limits or StepLimits()
    trip = np.asarray(triples, dtype=float).reshape(-1, 3)
    poses = {LEFT: planar_pose(left), RIGHT: planar_pose(right)}
    sup = support
    t = initial_double_support
    steps: list[Footstep] = []
    for i, (x, y, th) in enumerate(trip):
        foot = other_foot(sup)
        theta = math.radians(th) if degrees else float(th)
        check_step(foot, float(x), float(y), theta, lim, first_index + i)
        sx, sy, sz, syaw = poses[sup]
        yaw = wrap_angle(syaw + theta)
        c, s = math.cos(yaw), math.sin(yaw)
        nx, ny = sx + c * x - s * y, sy + s * x + c * y
        if i > 0:
            t += double_support
        steps.append(Footstep(foot, nx, ny, yaw, sz, t, single_support, double_support))
        t += single_support
        poses[foot] = (nx, ny, sz, yaw)
        sup = foot
    return steps


def plan_stepseq(
    left: np.ndarray | Sequence[float],
    right: np.ndarray | Sequence[float],
    triples: Sequence[float] | Sequence[Sequence[float]] | np.ndarray,
    *,
    single_support: float = 0.8,
    double_support: float = 0.2,
    initial_double_support: float = 1.0,
    limits: StepLimits | None = None,
) -> list[Footstep]:
    """Footsteps of a jrl-walkgen ``:stepseq`` (first triple = initial support foot, degrees).

    ``left`` / ``right`` are the current foot poses (4x4 or (x, y, yaw)). Raises ValueError,
    naming the offending step, when the sequence is malformed or outside the limits.
    """
    trip = parse_triples(triples)
    if trip.shape[0] < 2:
        raise ValueError(
            "stepseq: expected the support triple (0 ±half-spacing 0) followed by at least one step, "
            f"got {trip.shape[0]} triple(s)"
        )
    x0, y0, th0 = trip[0]
    if y0 == 0.0:
        raise ValueError(
            "stepseq: the first triple names the support foot by the sign of y (y < 0: right), got y = 0"
        )
    if abs(x0) > 1e-9 or abs(th0) > 1e-9:
        raise ValueError(
            f"stepseq: the first triple only names the initial support foot (x = 0, theta = 0); "
            f"got x={x0:g}, theta={th0:g}"
        )
    support = RIGHT if y0 < 0 else LEFT
    return plan_relative(left, right, support, trip[1:], single_support=single_support,
                         double_support=double_support, initial_double_support=initial_double_support,
                         limits=limits, degrees=True, first_index=1)


def closing_triple(foot: str, spacing: float) -> tuple[float, float, float]:
    """The step (degrees) that brings ``foot`` beside the support foot, ``spacing`` apart."""
    return (0.0, spacing if foot == LEFT else -spacing, 0.0)


def velocity_triples(
    vx: float,
    vy: float,
    omega: float,
    period: float,
    n_steps: int,
    first_foot: str,
    spacing: float,
) -> list[tuple[float, float, float]]:
    """Relative triples (degrees) that walk at (vx, vy) m/s in the robot frame turning at ``omega`` rad/s.

    A step lasts ``period`` (single + double support). Forward: every step puts the new foot
    ``vx * period`` ahead of the support foot. Sideways and turning go "open then close", so the
    feet never cross: the foot on the side of the motion opens by ``2 vy period`` (resp. turns by
    ``2 omega period``), the other foot closes back to the nominal ``spacing``.
    """
    out: list[tuple[float, float, float]] = []
    foot = first_foot
    for _ in range(n_steps):
        side = 1.0 if foot == LEFT else -1.0
        lateral = spacing
        if vy * side > 0.0:
            lateral += 2.0 * abs(vy) * period
        yaw = 2.0 * omega * period if omega * side > 0.0 else 0.0
        out.append((vx * period, side * lateral, math.degrees(yaw)))
        foot = other_foot(foot)
    return out
