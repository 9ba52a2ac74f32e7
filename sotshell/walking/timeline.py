"""The plan of a walk as per-tick arrays: ZMP reference, feet poses and velocities, contact phase, waist.

Why apart from the engine: the arrays of a plan are built once from footsteps (a pure function of numbers),
then the engine (:class:`sotshell.walking.generator.WalkingPatternGenerator`) only reads one row per tick; the
replanning (stop, velocity mode, on-line steps) and the step adjustment cut and join such plans.

Timeline of a walk (ticks of ``dt``): a still start (``hold``; the engine's ``start_hold``, by default the
preview time: the preview window fills with the still reference, as jrl-walkgen does; without it the
window appears at once and the cart-table model jerks), the initial double support (the ZMP moves from the
CoM projection onto the first support foot), then per step a single support (the swing foot goes from its
pose to the footstep: cosine in x, y, yaw, ``step_height * sin(pi tau)`` in z; the ZMP stays on the support
sole centre) and a double support before the next lift-off (the ZMP moves linearly to the next support
sole), then a final double support (the ZMP moves to the middle of the feet), padded for the preview window.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .footsteps import LEFT, RIGHT, Footstep

__all__ = ["Timeline", "FOOT_INDEX", "ticks", "yaw_matrices", "build_timeline", "concat"]

#: the row of each foot in the (2, ...) arrays: left 0, right 1
FOOT_INDEX = {LEFT: 0, RIGHT: 1}


@dataclass
class Timeline:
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

    def sliced(self, start: int, stop: int) -> Timeline:
        """Rows [start, stop) (the zmp keeps its padding only if stop is the end)."""
        keep = [k for k in range(len(self.steps)) if self.touch[k] > start and self.lift[k] < stop]
        return Timeline(
            self.zmp[start:stop], self.pose[start:stop], self.T[start:stop], self.vel[start:stop],
            self.waist[start:stop], self.phase[start:stop], self.support[start:stop],
            [self.lift[k] - start for k in keep], [self.touch[k] - start for k in keep],
            [self.steps[k] for k in keep], stop - start,
        )


def ticks(seconds: float, dt: float) -> int:
    """A duration in whole ticks of ``dt`` (rounded)."""
    return int(round(seconds / dt))


def yaw_matrices(yaw: np.ndarray) -> np.ndarray:
    """Rotations about z by ``yaw`` (any shape; a (..., 3, 3) array)."""
    c, s = np.cos(yaw), np.sin(yaw)
    r = np.zeros(yaw.shape + (3, 3))
    r[..., 0, 0] = c
    r[..., 0, 1] = -s
    r[..., 1, 0] = s
    r[..., 1, 1] = c
    r[..., 2, 2] = 1.0
    return r


def build_timeline(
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
) -> Timeline:
    """Arrays of a plan from feet ``feet0`` (2, 4) and ZMP reference ``zmp0``; ``hold`` still ticks first."""
    n_ss = [max(2, ticks(st.single_support, dt)) for st in steps]
    n_ds = ([first_ds] + [ticks(st.double_support, dt) for st in steps[1:]])[:len(steps)]  # none: no step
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
        f = FOOT_INDEX[st.foot]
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
    rot = yaw_matrices(pose[..., 3])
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
    waist = yaw_matrices(yaw_mid)
    return Timeline(zmp, pose, tr, vel, waist, phase, support, lift, touch, list(steps), m)


def concat(first: Timeline, second: Timeline) -> Timeline:
    """``first`` (rows before the cut) followed by ``second`` (row 0 = the cut)."""
    off = first.end
    return Timeline(
        np.concatenate((first.zmp, second.zmp)), np.concatenate((first.pose, second.pose)),
        np.concatenate((first.T, second.T)), np.concatenate((first.vel, second.vel)),
        np.concatenate((first.waist, second.waist)), np.concatenate((first.phase, second.phase)),
        np.concatenate((first.support, second.support)),
        first.lift + [x + off for x in second.lift], first.touch + [x + off for x in second.touch],
        first.steps + second.steps, off + second.end,
    )

