"""`Selec<matrix,column>` (sot-core 2010): rows imin..imax of one column of a matrix, as a vector.

    new Selec<matrix,column> c
    c.iselec 0 3        # rows 0, 1, 2 (half-open, as Selec<vector>)
    c.jselec 3          # of column 3
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Int

if TYPE_CHECKING:
    from ..graph.pool import Pool


class SelecMatrixColumn(Entity):
    """out = in[imin:imax, j]."""

    class_name = "Selec<matrix,column>"
    doc = "out = in[imin:imax, j] (iselec imin imax, jselec j)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.rows: tuple[int, int] | None = None
        self.col = 0
        self.in_ = self.add_input("in", types.MATRIX, doc="a matrix")
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in_,), doc="the column's rows")

    def _compute(self, t: int) -> np.ndarray:
        m = self.in_.value
        lo, hi = self.rows if self.rows is not None else (0, m.shape[0])
        if hi > m.shape[0] or self.col >= m.shape[1]:
            raise ArgError(f"{self.name}: rows {lo}:{hi} of column {self.col} do not fit a {m.shape[0]}x{m.shape[1]} "
                           f"matrix")
        return np.array(m[lo:hi, self.col])

    @command("iselec", Arg("min", Int(0)), Arg("max", Int(0)), help="Rows min..max-1.")
    def iselec(self, lo: int, hi: int) -> None:
        if hi < lo:
            raise ArgError(f"{self.name}.iselec: max {hi} is below min {lo}")
        self.rows = (lo, hi)
        self.invalidate()

    @command("jselec", Arg("column", Int(0)), help="The column.")
    def jselec(self, j: int) -> None:
        self.col = j
        self.invalidate()
