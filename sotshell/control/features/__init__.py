"""Features: the vector s of a task, its desired value s* and the Jacobian (paper eq. 5-7).

One class per file: `generic` (any s from the graph, e.g. the CoM), `point6d` (a frame's pose),
`point6d_relative` (the pose of a frame in another one: two feet, a hand in the other hand),
`visual_point` (an image point), `joint_limits`, `posture`. The common part (sdes, selec, error, jacobian,
dim, errordot) is in `base`.
"""

from .base import Feature

__all__ = ["Feature"]
