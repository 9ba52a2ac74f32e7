"""GripperControl (sot-core): a gripper's position reference that backs off when it squeezes too hard.

From the current position q, the desired one q*, the joint torques τ and their limits τmax:
v = (q* − q)/dt; per joint a factor f (starting at 1) is multiplied by `offset` (0.9) while |τ| exceeds τmax
in the direction of v, and divided by it otherwise (kept in [0, 1]); reference = q + f·v·dt.

`position`, `torque` and `torqueLimit` may instead be given full size (`positionFullIN`, `torqueFullIN`,
`torqueLimitFullIN`, e.g. the robot's state and torques) with `selec` (flags) choosing the gripper's entries.
Without torques (none given, or a robot that measures none) the reference goes straight to q*.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Double
from ..graph.signal import Input
from ..language.literals import Flags

if TYPE_CHECKING:
    from ..graph.pool import Pool

OFFSET_DEFAULT = 0.9
_EMPTY = np.zeros(0)


class GripperControl(Entity):
    """reference = position + factor·(positionDes − position), the factor reduced while the torque is too high."""

    class_name = "GripperControl"
    doc = "gripper reference toward positionDes, slowed while |torque| > torqueLimit (offset, selec)"
    #: 2010 sessions' name of the full-size torque limits (the robot's `upperLimit`-style spelling)
    signal_aliases = {"upperLimitFullIN": "torqueLimitFullIN"}

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.offset = OFFSET_DEFAULT
        self.factor = np.zeros(0)
        v = types.VECTOR
        self.position = self.add_input("position", v, default=_EMPTY,
                                       doc="the gripper's joints now (else positionFullIN)")
        self.positionDes = self.add_input("positionDes", v, doc="where they should go")
        self.torque = self.add_input("torque", v, default=_EMPTY, doc="their torques (else torqueFullIN)")
        self.torqueLimit = self.add_input("torqueLimit", v, default=_EMPTY, doc="the limits (else torqueLimitFullIN)")
        self.selec = self.add_input("selec", types.FLAGS, default=Flags.all(),
                                    doc="the gripper's entries in the full-size inputs (default all)")
        self.positionFullIN = self.add_input("positionFullIN", v, default=_EMPTY, doc="full-size position")
        self.torqueFullIN = self.add_input("torqueFullIN", v, default=_EMPTY, doc="full-size torques")
        self.torqueLimitFullIN = self.add_input("torqueLimitFullIN", v, default=_EMPTY, doc="full-size limits")
        ins = (self.position, self.positionDes, self.torque, self.torqueLimit, self.selec, self.positionFullIN,
               self.torqueFullIN, self.torqueLimitFullIN)
        self.reference = self.add_output("reference", v, self._compute, ins, always=True,
                                         doc="the position reference")

    def _reduced(self, own: Input, full: Input) -> np.ndarray:
        if own.value.size:
            return own.value
        f = full.value
        if f.size == 0:
            return _EMPTY
        return f[self.selec.value.indices(f.shape[0])]

    def _compute(self, t: int) -> np.ndarray:
        q = self._reduced(self.position, self.positionFullIN)
        qd = self.positionDes.value
        if q.size == 0:
            raise ArgError(f"{self.name}: no position (set or plug position, or positionFullIN with selec)")
        if qd.shape != q.shape:
            raise ArgError(f"{self.name}: positionDes has size {qd.shape[0]} but the position has {q.shape[0]}")
        dt = self.pool.session.control_period
        vel = (qd - q) / dt
        tau = self._reduced(self.torque, self.torqueFullIN)
        lim = self._reduced(self.torqueLimit, self.torqueLimitFullIN)
        if self.factor.shape != q.shape:
            self.factor = np.ones(q.shape[0])
        if tau.size:
            if tau.shape != q.shape or lim.shape != q.shape:
                raise ArgError(f"{self.name}: torque ({tau.shape[0]}) and torqueLimit ({lim.shape[0]}) must have the "
                               f"size of the position ({q.shape[0]})")
            squeezing = ((tau > lim) & (vel > 0)) | ((tau < -lim) & (vel < 0))
            self.factor = np.clip(np.where(squeezing, self.factor * self.offset, self.factor / self.offset), 0, 1)
        return q + vel * self.factor * dt

    @command("offset", Arg("offset", Double()), help="The factor's change per tick, in (0, 1) (default 0.9).")
    def set_offset(self, value: float) -> None:
        if not 0.0 < value < 1.0:
            raise ArgError(f"{self.name}.offset: the offset must be in (0, 1), got {value:g}")
        self.offset = value
