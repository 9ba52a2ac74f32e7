"""Binary operators `Add<T>`, `Substract<T>`, `Multiply<T>` and `Multiply<vector,matrixHomo>`.

Signals `in1`, `in2` -> `out` (also spelled `sin1`, `sin2`, `sout`). Results are written into a buffer owned
by the output (no allocation per tick once sizes are stable): a consumer that keeps a value copies it.
"""

from __future__ import annotations

from typing import ClassVar

import numpy as np

from ..errors import ArgError
from ..graph import Entity, types

_TYPES = {"vector": types.VECTOR, "matrix": types.MATRIX, "double": types.DOUBLE, "matrixHomo": types.HOMO}


class _Binary(Entity):
    value_type: ClassVar[str] = "vector"
    symbol: ClassVar[str] = "+"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        t = _TYPES[self.value_type]
        self.in1 = self.add_input("in1", t, doc="first operand")
        self.in2 = self.add_input("in2", t, doc="second operand")
        self._buf: np.ndarray | None = None
        fn = self._elementwise() if self.value_type == "vector" else self._compute
        self.out = self.add_output("out", t, fn, (self.in1, self.in2), doc=f"in1 {self.symbol} in2")

    def _elementwise(self):
        """`_compute` for vectors, its names bound once: a chain of these is the graph's own benchmark, where
        the attribute lookups of the general method cost half as much as numpy's add itself."""
        in1, in2, ufunc, check = self.in1, self.in2, self._ufunc, self._shape_check
        # the operands last checked and the buffer of their shape: a source that writes into its own buffer
        # hands the same arrays every tick, and those need no new check
        cell: list = [None, None, np.empty(0)]

        def compute(t: int) -> np.ndarray:
            a = in1.value  # (both inputs were just pulled as dependencies of `out`: their `.value` is current)
            b = in2.value
            if a is not cell[0] or b is not cell[1]:
                shape = cell[2].shape
                if a.shape != shape or b.shape != shape:
                    check(a, b)
                    cell[2] = np.empty(a.shape)
                cell[0], cell[1] = a, b
            buf = cell[2]
            ufunc(a, b, buf)
            return buf

        return compute

    def _shape_check(self, a, b) -> None:
        if np.shape(a) != np.shape(b):
            raise ArgError(f"{self.name}: in1 has shape {np.shape(a)} but in2 has {np.shape(b)}")

    def _compute(self, t: int):
        # both inputs were just pulled as dependencies of `out`: their `.value` is current
        a = self.in1.value
        b = self.in2.value
        if self.value_type == "double":
            return self._scalar(a, b)
        buf = self._buf
        shape = a.shape
        if buf is None or buf.shape != shape or b.shape != shape:
            self._shape_check(a, b)
            buf = self._buf = np.empty(shape)
        self._ufunc(a, b, buf)
        return buf

    def _scalar(self, a: float, b: float) -> float:
        raise NotImplementedError


class _Add(_Binary):
    symbol = "+"
    _ufunc = staticmethod(np.add)

    def _scalar(self, a, b):
        return a + b


class _Sub(_Binary):
    symbol = "-"
    _ufunc = staticmethod(np.subtract)

    def _scalar(self, a, b):
        return a - b


class _Mul(_Binary):
    """Entry by entry for vectors and doubles (the common path); the matrix product for matrices."""

    symbol = "*"
    _ufunc = staticmethod(np.multiply)

    def _scalar(self, a, b):
        return a * b

    def _compute(self, t: int):
        if self.value_type == "double":  # (vectors: `_elementwise`)
            return super()._compute(t)
        a = self.in1.value  # pulled as dependencies just before
        b = self.in2.value
        if a.shape[1] != b.shape[0]:
            raise ArgError(f"{self.name}: cannot multiply a {a.shape[0]}x{a.shape[1]} matrix by a "
                           f"{b.shape[0]}x{b.shape[1]} one")
        buf = self._buf
        if buf is None or buf.shape != (a.shape[0], b.shape[1]):
            buf = self._buf = np.empty((a.shape[0], b.shape[1]))
        return np.matmul(a, b, out=buf)


def _make(base: type, op: str, tname: str) -> type:
    cls = type(f"{op}_of_{tname}", (base,), {"class_name": f"{op}<{tname}>", "value_type": tname,
                                             "doc": f"out = in1 {base.symbol} in2 ({tname})"})
    return cls


AddVector = _make(_Add, "Add", "vector")
AddMatrix = _make(_Add, "Add", "matrix")
AddDouble = _make(_Add, "Add", "double")
SubstractVector = _make(_Sub, "Substract", "vector")
SubstractMatrix = _make(_Sub, "Substract", "matrix")
SubstractDouble = _make(_Sub, "Substract", "double")
MultiplyVector = _make(_Mul, "Multiply", "vector")
MultiplyMatrix = _make(_Mul, "Multiply", "matrix")
MultiplyDouble = _make(_Mul, "Multiply", "double")
MultiplyMatrixHomo = _make(_Mul, "Multiply", "matrixHomo")


class MultiplyMatrixVector(Entity):
    """out = in1 · in2 with in1 a matrix and in2 a vector (`Multiply<matrix,vector>`)."""

    class_name = "Multiply<matrix,vector>"
    doc = "out = in1 (matrix) * in2 (vector)"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.in1 = self.add_input("in1", types.MATRIX)
        self.in2 = self.add_input("in2", types.VECTOR)
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in1, self.in2))

    def _compute(self, t):
        m, v = self.in1(t), self.in2(t)
        if m.shape[1] != v.shape[0]:
            raise ArgError(f"{self.name}: a {m.shape[0]}x{m.shape[1]} matrix cannot multiply a vector of size "
                           f"{v.shape[0]}")
        return m @ v


class MultiplyVectorMatrixHomo(Entity):
    """A 3-D point moved by a rigid transform: out = R·p + t (`Multiply<vector,matrixHomo>`)."""

    class_name = "Multiply<vector,matrixHomo>"
    doc = "out = in2 (4x4 transform) applied to the point in1 (3)"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.in1 = self.add_input("in1", types.VECTOR)
        self.in2 = self.add_input("in2", types.HOMO)
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in1, self.in2))

    def _compute(self, t):
        p, m = self.in1(t), self.in2(t)
        if p.shape != (3,):
            raise ArgError(f"{self.name}: in1 must be a 3-D point, got a vector of size {p.shape[0]}")
        return m[:3, :3] @ p + m[:3, 3]
