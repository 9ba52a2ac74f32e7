"""NeckLimitation (sot-core): the tilt of a pan-tilt neck bounded by a limit that depends on the pan, so that
the head cannot hit the chest: tilt·sign ≤ a·|pan| + b (2010 defaults a = −25/42, b = 0.6981 rad = 40°).

    new NeckLimitation necklimit
    necklimit.rank 0 1                  # the pan and tilt entries of `joint` (default 14 15, HRP-2's neck)
    set necklimit.joint [2](0.5,0.9)
    necklimit.jointLimited              # the same vector, tilt clamped: (0.5, 0.6981 - 0.5*25/42)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Double, Int

if TYPE_CHECKING:
    from ..graph.pool import Pool


class NeckLimitation(Entity):
    """jointLimited = joint with the tilt clamped to a·|pan| + b (times the tilt's sign convention)."""

    class_name = "NeckLimitation"
    doc = "jointLimited = joint, the tilt clamped to coeffLinear*|pan| + coeffAffine (rank, coeff, signTilt)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.pan_rank, self.tilt_rank = 14, 15
        self.coeff_linear, self.coeff_affine = -25.0 / 42.0, 0.6981
        self.sign_tilt = 1.0
        self.joint = self.add_input("joint", types.VECTOR, doc="a vector holding pan and tilt")
        self.jointLimited = self.add_output("jointLimited", types.VECTOR, self._limit, (self.joint,),
                                            doc="joint with the tilt limited")

    def _limit(self, t: int) -> np.ndarray:
        out = np.array(self.joint.value, dtype=float)
        n = out.shape[0]
        if max(self.pan_rank, self.tilt_rank) >= n:
            raise ArgError(f"{self.name}.joint has size {n}: no pan at {self.pan_rank} and tilt at {self.tilt_rank} "
                           f"(set them with '{self.name}.rank PAN TILT')")
        pan, tilt = out[self.pan_rank], out[self.tilt_rank]
        bound = self.coeff_affine if abs(pan) < 1e-3 else abs(pan) * self.coeff_linear + self.coeff_affine
        if tilt * self.sign_tilt > bound:
            out[self.tilt_rank] = bound
        return out

    @command("rank", Arg("pan", Int(0)), Arg("tilt", Int(0)), help="The entries of `joint` that are pan and tilt.")
    def rank(self, pan: int, tilt: int) -> None:
        if pan == tilt:
            raise ArgError(f"{self.name}.rank: pan and tilt must be two different entries, got {pan} twice")
        self.pan_rank, self.tilt_rank = pan, tilt
        self.invalidate()

    @command("coeff", Arg("linear", Double()), Arg("affine", Double()),
             help="The limit tilt <= linear*|pan| + affine (rad).")
    def coeff(self, linear: float, affine: float) -> None:
        self.coeff_linear, self.coeff_affine = linear, affine
        self.invalidate()

    @command("signTilt", Arg("sign", Double()), help="+1 or -1: the tilt's direction towards the chest.")
    def sign(self, s: float) -> None:
        if s not in (1.0, -1.0):
            raise ArgError(f"{self.name}.signTilt: expected 1 or -1, got {s:g}")
        self.sign_tilt = s
        self.invalidate()

    def display(self) -> str:
        return (f"NeckLimitation {self.name}: pan {self.pan_rank}, tilt {self.tilt_rank}, tilt*{self.sign_tilt:g} <= "
                f"{self.coeff_linear:g}*|pan| + {self.coeff_affine:g}")
