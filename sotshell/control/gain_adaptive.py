"""`GainAdaptive`: a gain that grows as the error shrinks (fast convergence at the end, a gentle start).

    new GainAdaptive gain
    gain.set 4 1 10           # g0 = 4 at e = 0, g∞ = 1 for large errors, slope −10 at e = 0
    plug taskCom.error gain.error
    plug gain.gain taskCom.controlGain

gain(e) = a·exp(−b·‖e‖) + c with a = g0 − g∞, b = tan0 / a, c = g∞ (so gain(0) = g0, gain(∞) = g∞ and
d gain / d‖e‖ = −tan0 at 0). `setConstant g` makes it constant.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Double

if TYPE_CHECKING:
    from ..graph.pool import Pool


class GainAdaptive(Entity):
    """gain(e) = a·exp(−b‖e‖) + c."""

    class_name = "GainAdaptive"
    doc = "adaptive gain: a·exp(−b·‖error‖) + c (set g0 ginf tan0, setConstant g)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.a, self.b, self.c = 0.0, 0.0, 0.1
        self.error = self.add_input("error", types.VECTOR, doc="the error whose norm sets the gain")
        self.gain = self.add_output("gain", types.DOUBLE, self._compute, (), doc="a·exp(−b‖e‖) + c")

    def _changed(self) -> None:
        # A constant gain does not need its error plugged.
        self.gain.set_deps(() if self.a == 0.0 else (self.error,))

    def _compute(self, t: int) -> float:
        if self.a == 0.0:
            return self.c
        return self.a * math.exp(-self.b * float(np.linalg.norm(self.error(t)))) + self.c

    @command("set", Arg("g0", Double()), Arg("ginf", Double(), default=None), Arg("tan0", Double(), default=None),
             help="Gain g0 at zero error, ginf for large errors, slope −tan0 at zero; `set G` alone: a constant "
                  "gain G (2010's one-argument form).")
    def set(self, g0: float, ginf: float | None = None, tan0: float | None = None) -> None:
        if ginf is None:  # 2010: `gain.set 1`, a constant gain
            return self.set_constant(g0)
        if tan0 is None:
            raise ArgError(f"{self.name}.set: missing TAN0: give G alone (a constant gain) or G0 GINF TAN0, "
                           f"not two numbers")
        for n, v in (("g0", g0), ("ginf", ginf), ("tan0", tan0)):
            if not math.isfinite(v):
                raise ArgError(f"{self.name}.set: {n} must be finite, got {v}")
        if g0 < 0 or ginf < 0:
            raise ArgError(f"{self.name}.set: gains must be >= 0, got g0 = {g0}, ginf = {ginf}")
        a = g0 - ginf
        if a == 0.0:
            self.a, self.b, self.c = 0.0, 0.0, g0
        else:
            if tan0 == 0.0 or (tan0 / a) < 0:
                raise ArgError(f"{self.name}.set: tan0 must have the sign of g0 − ginf (= {a:g}) and not "
                               f"be 0, got {tan0}")
            self.a, self.b, self.c = a, tan0 / a, ginf
        self._changed()

    @command("setConstant", Arg("gain", Double()), help="A constant gain.")
    def set_constant(self, g: float) -> None:
        if not math.isfinite(g) or g < 0:
            raise ArgError(f"{self.name}.setConstant: expected a finite gain >= 0, got {g}")
        self.a, self.b, self.c = 0.0, 0.0, g
        self._changed()

    def display(self) -> str:
        return super().display() + f"\n  gain = {self.a:g}·exp(−{self.b:g}·‖e‖) + {self.c:g}"
