"""`MatrixDiagonal` (sot-core, 2010): out = diag(in), e.g. the friction B of a force integrator.

    new MatrixDiagonal frictionLH
    set frictionLH.in [6](150,150,150,0.7,0.7,0.7)
    plug frictionLH.out integratorLH.friction

`resize r c` gives an r x c result (the diagonal as far as it fits, zeros elsewhere); without it out is n x n.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..graph import Arg, Entity, command, types
from ..graph.commands import Int

if TYPE_CHECKING:
    from ..graph.pool import Pool


class MatrixDiagonal(Entity):
    """out = diag(in) (n x n, or r x c after `resize r c`)."""

    class_name = "MatrixDiagonal"
    doc = "out = the diagonal matrix of the vector in (resize r c: another shape)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.shape: tuple[int, int] | None = None
        self._buf = np.zeros((0, 0))
        self.in_ = self.add_input("in", types.VECTOR, doc="the diagonal")
        self.out = self.add_output("out", types.MATRIX, self._compute, (self.in_,), doc="diag(in)")

    @command("resize", Arg("rows", Int(0)), Arg("cols", Int(0)),
             help="The size of out (the diagonal as far as it fits, zeros elsewhere).")
    def resize(self, r: int, c: int) -> None:
        self.shape = (r, c)
        self.out.invalidate()

    def _compute(self, t: int) -> np.ndarray:
        d = self.in_.value
        shape = (d.shape[0], d.shape[0]) if self.shape is None else self.shape
        buf = self._buf
        if buf.shape != shape:
            buf = self._buf = np.zeros(shape)
        else:
            buf[:] = 0.0
        k = min(shape[0], shape[1], d.shape[0])
        idx = np.arange(k)
        buf[idx, idx] = d[:k]
        return buf

    def display(self) -> str:
        size = "n x n" if self.shape is None else f"{self.shape[0]} x {self.shape[1]}"
        return super().display() + f"\n  size {size}"
