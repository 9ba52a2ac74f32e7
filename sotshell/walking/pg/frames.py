"""The frames the pattern generator's references are given in (2010's `FrameReference`, `:SetZMPFrame`).

Apart from the entity because it is plain geometry on the engine's outputs: the entity asks `Frames` for the
inverse of the chosen origin (the world: none; a foot; the waist, computed only when that frame is chosen)
and applies it to a pose or a point.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

__all__ = ["FRAMES", "ZMP_FRAMES", "Frames", "homo_dot", "inverse"]

FRAMES = ("World", "Egocentered", "LeftFootcentered", "Waistcentered")
ZMP_FRAMES = ("world", "local")


def inverse(o: np.ndarray) -> np.ndarray:
    """The inverse of a 4x4 rigid transform."""
    inv = np.eye(4)
    inv[:3, :3] = o[:3, :3].T
    inv[:3, 3] = -o[:3, :3].T @ o[:3, 3]
    return inv


def homo_dot(pose: np.ndarray, vel: np.ndarray) -> np.ndarray:
    """The 2010 dot-foot matrix: [[ω× R, v], [0 0 0 1]] (world axes; the 1 is sot-pattern-generator's)."""
    out = np.eye(4)
    out[:3, :3] = pin.skew(vel[3:]) @ pose[:3, :3]
    out[:3, 3] = vel[:3]
    return out


class Frames:
    """`FrameReference` (the frame of comref, the feet references and zmpref) and `:SetZMPFrame` (zmpref in the
    world or the waist frame)."""

    def __init__(self) -> None:
        self.reference = "World"
        self.zmp = "world"

    def origin_inverse(self, left_supports: Callable[[], bool], left: np.ndarray, right: np.ndarray,
                       waist: Callable[[], np.ndarray]) -> np.ndarray | None:
        """The inverse of the reference frame's origin (None in the world frame); ``left_supports`` and
        ``waist`` are asked only when the frame needs them."""
        f = self.reference
        if f == "World":
            return None
        if f == "Waistcentered":
            o = waist()
        elif f == "LeftFootcentered" or left_supports():
            o = left
        else:
            o = right
        return inverse(o)

    @staticmethod
    def pose(inv: np.ndarray | None, pose: np.ndarray) -> np.ndarray:
        """A pose (4x4) in the frame whose inverse is ``inv`` (a copy)."""
        return pose.copy() if inv is None else inv @ pose

    @staticmethod
    def point(inv: np.ndarray | None, p: np.ndarray) -> np.ndarray:
        """A point (3) in the frame whose inverse is ``inv`` (a copy)."""
        return p.copy() if inv is None else inv[:3, :3] @ p + inv[:3, 3]
