"""GripperControl (sot-core): a gripper's position reference that backs off when it squeezes too hard.

Per joint a factor f (starting at 1) is multiplied by `offset` (0.9) while the torque τ exceeds its limit τmax in
the direction the gripper closes, and divided by it otherwise (kept in [0, 1]). Two laws, as sot-core had them:

* toward a target (sot-core since 2011): with `positionDes` q*, the closing direction is that of v = (q* − q)/dt,
  and reference = q + f·v·dt;
* within the joints' range (sot-core 2010, the HRP-2 grip scripts: `upperLimit`, `lowerLimit`, no target): with
  n = −1 + 2(q − l)/(u − l) the position normalised in the range, the closing direction is the sign of n, and
  reference = l + (f·n + 1)(u − l)/2: the grip holds where it is, and opens toward the middle of the range while
  it squeezes.

`positionDes` given, the first; otherwise the limits, the second. Every input may instead be given full size
(`positionFullIN`, `upperLimitFullIN`, `lowerLimitFullIN`, `torqueFullIN`, `torqueLimitFullIN`: the robot's state,
`dyn.upperJl`, its torques) with `selec` (flags) choosing the gripper's entries; each `<name>ReducedOUT` shows that
choice. Without torques (none given, or a robot that measures none) the factor stays 1.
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
#: The inputs that may be given full size (`<name>FullIN`, reduced by `selec` into `<name>ReducedOUT`).
_REDUCED = ("position", "upperLimit", "lowerLimit", "torque", "torqueLimit")


class GripperControl(Entity):
    """reference toward positionDes (or held within the joints' range), backing off while the torque is too high."""

    class_name = "GripperControl"
    doc = "gripper reference toward positionDes (or held in the joint range), slowed while |torque| > torqueLimit"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.offset = OFFSET_DEFAULT
        self.factor = np.zeros(0)
        v = types.VECTOR
        docs = {"position": "the gripper's joints now", "upperLimit": "their upper position limits (2010's law)",
                "lowerLimit": "their lower position limits (2010's law)", "torque": "their torques",
                "torqueLimit": "the torque limits"}
        self.position = self.add_input("position", v, default=_EMPTY, doc=docs["position"] + " (else positionFullIN)")
        self.positionDes = self.add_input("positionDes", v, default=_EMPTY,
                                          doc="where they should go (none: 2010's law, held within the limits)")
        self.upperLimit = self.add_input("upperLimit", v, default=_EMPTY, doc=docs["upperLimit"])
        self.lowerLimit = self.add_input("lowerLimit", v, default=_EMPTY, doc=docs["lowerLimit"])
        self.torque = self.add_input("torque", v, default=_EMPTY, doc=docs["torque"] + " (else torqueFullIN)")
        self.torqueLimit = self.add_input("torqueLimit", v, default=_EMPTY, doc=docs["torqueLimit"])
        self.selec = self.add_input("selec", types.FLAGS, default=Flags.all(),
                                    doc="the gripper's entries in the full-size inputs (default all)")
        self._pairs: dict[str, tuple[Input, Input]] = {}
        for n in _REDUCED:
            full = self.add_input(f"{n}FullIN", v, default=_EMPTY, doc=f"full size: {docs[n]}")
            self._pairs[n] = (self.signals[n], full)  # type: ignore[assignment]
            self.add_output(f"{n}ReducedOUT", v, lambda t, full=full: self._select(full), (full, self.selec),
                            doc=f"{n}FullIN's entries chosen by selec")
        ins = [self.positionDes, self.selec] + [s for pair in self._pairs.values() for s in pair]
        self.reference = self.add_output("reference", v, self._compute, ins, always=True,
                                         doc="the position reference")

    def _select(self, full: Input) -> np.ndarray:
        f = full.value
        return _EMPTY if f.size == 0 else f[self.selec.value.indices(f.shape[0])]

    def _reduced(self, name: str) -> np.ndarray:
        own, full = self._pairs[name]
        return own.value if own.value.size else self._select(full)

    def _compute(self, t: int) -> np.ndarray:
        q = self._reduced("position")
        if q.size == 0:
            raise ArgError(f"{self.name}: no position (set or plug position, or positionFullIN with selec)")
        qd = self.positionDes.value
        if qd.size:
            if qd.shape != q.shape:
                raise ArgError(f"{self.name}: positionDes has size {qd.shape[0]} but the position has {q.shape[0]}")
            dt = self.pool.session.control_period
            vel = (qd - q) / dt
            self._update_factor(q, vel)
            return q + vel * self.factor * dt
        up, lo = self._reduced("upperLimit"), self._reduced("lowerLimit")
        if up.size == 0 or lo.size == 0:
            raise ArgError(f"{self.name}: no positionDes, and no upperLimit and lowerLimit for 2010's law (hold "
                           f"within the range): give one or the other")
        if up.shape != q.shape or lo.shape != q.shape:
            raise ArgError(f"{self.name}: upperLimit ({up.shape[0]}) and lowerLimit ({lo.shape[0]}) must have the "
                           f"size of the position ({q.shape[0]})")
        width = up - lo
        if not (width > 0).all():
            raise ArgError(f"{self.name}: every upperLimit must be above its lowerLimit")
        normed = -1.0 + 2.0 * (q - lo) / width
        self._update_factor(q, normed)
        return lo + (normed * self.factor + 1.0) * width / 2.0

    def _update_factor(self, q: np.ndarray, closing: np.ndarray) -> None:
        """f *= offset where the torque passes its limit in the direction of `closing`, f /= offset elsewhere."""
        if self.factor.shape != q.shape:
            self.factor = np.ones(q.shape[0])
        tau, lim = self._reduced("torque"), self._reduced("torqueLimit")
        if not tau.size:
            return
        if tau.shape != q.shape or lim.shape != q.shape:
            raise ArgError(f"{self.name}: torque ({tau.shape[0]}) and torqueLimit ({lim.shape[0]}) must have the "
                           f"size of the position ({q.shape[0]})")
        squeezing = ((tau > lim) & (closing > 0)) | ((tau < -lim) & (closing < 0))
        self.factor = np.clip(np.where(squeezing, self.factor * self.offset, self.factor / self.offset), 0, 1)

    @command("offset", Arg("offset", Double()), help="The factor's change per tick, in (0, 1) (default 0.9).")
    def set_offset(self, value: float) -> None:
        if not 0.0 < value < 1.0:
            raise ArgError(f"{self.name}.offset: the offset must be in (0, 1), got {value:g}")
        self.offset = value
