"""JointLimitator (sot-core): a velocity command cut to zero on the joints it would take out of their limits.

    control_i = controlIN_i   if the joint is a free-flyer coordinate, or lowerJl < q + controlIN_i·dt < upperJl
              = 0             otherwise

with q read at the offset size(joint) − size(controlIN) (a control without the free-flyer drives the joints
only) and dt the robot's period (2010 hard-coded 5 ms). `widthJl` = upperJl − lowerJl.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Entity, types

if TYPE_CHECKING:
    from ..graph.pool import Pool

_FREE_FLYER = 6


class JointLimitator(Entity):
    """control = controlIN, with the joints whose next position would leave [lowerJl, upperJl] stopped."""

    class_name = "JointLimitator"
    doc = "control = controlIN, zero on each joint that one more period would take out of [lowerJl, upperJl]"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.joint = self.add_input("joint", types.VECTOR, doc="the state q")
        self.upperJl = self.add_input("upperJl", types.VECTOR, doc="upper limits (state layout)")
        self.lowerJl = self.add_input("lowerJl", types.VECTOR, doc="lower limits (state layout)")
        self.controlIN = self.add_input("controlIN", types.VECTOR, doc="the velocity command")
        self.control = self.add_output("control", types.VECTOR, self._control,
                                       (self.joint, self.upperJl, self.lowerJl, self.controlIN),
                                       doc="controlIN with the joints at their limits stopped")
        self.widthJl = self.add_output("widthJl", types.VECTOR, lambda t: self.upperJl.value - self.lowerJl.value,
                                       (self.upperJl, self.lowerJl), doc="upperJl - lowerJl")

    def _control(self, t: int) -> np.ndarray:
        q, up, lo, u = self.joint.value, self.upperJl.value, self.lowerJl.value, self.controlIN.value
        offset = q.shape[0] - u.shape[0]
        if offset < 0:
            raise ArgError(f"{self.name}: controlIN has size {u.shape[0]}, more than the state joint ({q.shape[0]})")
        if up.shape != q.shape or lo.shape != q.shape:
            raise ArgError(f"{self.name}: the limits have sizes {up.shape[0]} and {lo.shape[0]}, the state "
                           f"{q.shape[0]}")
        nxt = q[offset:] + u * self.pool.session.control_period
        keep = (nxt < up[offset:]) & (nxt > lo[offset:])
        keep[: max(0, _FREE_FLYER - offset)] = True
        return np.where(keep, u, 0.0)
