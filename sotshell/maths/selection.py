"""Parts of vectors and matrices: `Selec<vector>`, `Selec<matrix>` and `Stack<vector>`.

Ranges are half-open, `[min, max)`, as in sot-core (`selec 0 6` keeps the six entries 0..5). Until a range is
given the whole input passes through. A range that does not fit the input is reported when the output is
computed (the interpreter locates it at the command that pulled the signal). Results are copied into a
buffer owned by the entity, so a consumer never sees a view into its source's storage.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Size

if TYPE_CHECKING:
    from ..graph.pool import Pool

Range = tuple[int, int] | None


def _check_range(lo: int, hi: int, who: str) -> tuple[int, int]:
    """A range given by a command: `max` may equal `min` (empty) but not be below it."""
    if hi < lo:
        raise ArgError(f"{who}: MAX ({hi}) is below MIN ({lo}): a range [min,max) needs max >= min")
    return lo, hi


def _bounds(rng: Range, size: int, who: str, what: str) -> tuple[int, int]:
    """The range to apply to an input of `size` entries, or a clear error when it does not fit."""
    if rng is None:
        return 0, size
    lo, hi = rng
    if hi > size:
        raise ArgError(f"{who}: the selection [{lo},{hi}) does not fit {what} of size {size}")
    return rng


def _fmt(rng: Range) -> str:
    return "all" if rng is None else f"[{rng[0]},{rng[1]})"


class SelecVector(Entity):
    """out = in[min:max] (`Selec<vector>`, `Selec_of_vector`)."""

    class_name = "Selec<vector>"
    doc = "out = the entries [min,max) of in (command selec min max)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.range: Range = None
        self._buf = np.zeros(0)
        self.in_ = self.add_input("in", types.VECTOR, doc="the whole vector")
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in_,), doc="in[min:max]")

    @command("selec", Arg("min", Size()), Arg("max", Size()),
             help="Keep the entries min..max-1 (half-open range [min,max)).")
    def selec(self, lo: int, hi: int) -> None:
        self.range = _check_range(lo, hi, f"{self.name}.selec")
        self.out.invalidate()

    def _compute(self, t: int) -> np.ndarray:
        x = self.in_(t)
        lo, hi = _bounds(self.range, x.shape[0], self.name, "an input vector")
        if self._buf.shape[0] != hi - lo:
            self._buf = np.empty(hi - lo)
        np.copyto(self._buf, x[lo:hi])
        return self._buf

    def display(self) -> str:
        return super().display() + f"\n  selection {_fmt(self.range)}"


class SelecMatrix(Entity):
    """out = in[imin:imax, jmin:jmax] (`Selec<matrix>`): a block of rows and columns."""

    class_name = "Selec<matrix>"
    doc = "out = the block of rows [imin,imax) and columns [jmin,jmax) of in (iselec / jselec)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.rows: Range = None
        self.cols: Range = None
        self._buf = np.zeros((0, 0))
        self.in_ = self.add_input("in", types.MATRIX, doc="the whole matrix")
        self.out = self.add_output("out", types.MATRIX, self._compute, (self.in_,), doc="the selected block")

    @command("iselec", Arg("min", Size()), Arg("max", Size()), help="Keep the rows [min,max).")
    def iselec(self, lo: int, hi: int) -> None:
        self.rows = _check_range(lo, hi, f"{self.name}.iselec")
        self.out.invalidate()

    @command("jselec", Arg("min", Size()), Arg("max", Size()), help="Keep the columns [min,max).")
    def jselec(self, lo: int, hi: int) -> None:
        self.cols = _check_range(lo, hi, f"{self.name}.jselec")
        self.out.invalidate()

    def _compute(self, t: int) -> np.ndarray:
        m = self.in_(t)
        i0, i1 = _bounds(self.rows, m.shape[0], self.name, "the rows of an input matrix")
        j0, j1 = _bounds(self.cols, m.shape[1], self.name, "the columns of an input matrix")
        if self._buf.shape != (i1 - i0, j1 - j0):
            self._buf = np.empty((i1 - i0, j1 - j0))
        np.copyto(self._buf, m[i0:i1, j0:j1])
        return self._buf

    def display(self) -> str:
        return super().display() + f"\n  rows {_fmt(self.rows)}, columns {_fmt(self.cols)}"


class StackVector(Entity):
    """out = [in1[a1:b1]; in2[a2:b2]] (`Stack<vector>`): two vectors, or parts of them, one after another."""

    class_name = "Stack<vector>"
    doc = "out = in1[selec1] followed by in2[selec2]"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.range1: Range = None
        self.range2: Range = None
        self._buf = np.zeros(0)
        self.in1 = self.add_input("in1", types.VECTOR, doc="the first part")
        self.in2 = self.add_input("in2", types.VECTOR, doc="the second part")
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in1, self.in2),
                                   doc="the two parts stacked")

    @command("selec1", Arg("min", Size()), Arg("max", Size()), help="The entries [min,max) of in1 go first.")
    def selec1(self, lo: int, hi: int) -> None:
        self.range1 = _check_range(lo, hi, f"{self.name}.selec1")
        self.out.invalidate()

    @command("selec2", Arg("min", Size()), Arg("max", Size()), help="The entries [min,max) of in2 follow.")
    def selec2(self, lo: int, hi: int) -> None:
        self.range2 = _check_range(lo, hi, f"{self.name}.selec2")
        self.out.invalidate()

    def _compute(self, t: int) -> np.ndarray:
        a, b = self.in1(t), self.in2(t)
        a0, a1 = _bounds(self.range1, a.shape[0], self.name, "in1, a vector")
        b0, b1 = _bounds(self.range2, b.shape[0], self.name, "in2, a vector")
        n1 = a1 - a0
        n = n1 + b1 - b0
        if self._buf.shape[0] != n:
            self._buf = np.empty(n)
        self._buf[:n1] = a[a0:a1]
        self._buf[n1:] = b[b0:b1]
        return self._buf

    def display(self) -> str:
        return super().display() + f"\n  in1 {_fmt(self.range1)}, in2 {_fmt(self.range2)}"
