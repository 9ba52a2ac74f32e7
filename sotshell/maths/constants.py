"""VectorConstant and MatrixConstant: values typed once, read by many."""

from __future__ import annotations

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import MAX_SIZE, Double, Matrix, Size, Vector

#: The most entries a constant matrix may have (8 MB of doubles).
MAX_ENTRIES = 10 * MAX_SIZE


class VectorConstant(Entity):
    class_name = "VectorConstant"
    doc = "a constant vector (out)"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.out = self.add_output("out", types.VECTOR, None, doc="the constant")
        self.out.publish(np.zeros(0), pool.time)

    @command("resize", Arg("size", Size()), help="Resize, keeping the first entries (new ones are 0).")
    def resize(self, n: int) -> None:
        v = np.zeros(n)
        old = self.out.value
        k = min(n, len(old))
        v[:k] = old[:k]
        self.out.publish(v, self.pool.time)

    @command("fill", Arg("value", Double()), help="Set every entry.")
    def fill(self, x: float) -> None:
        self.out.publish(np.full(len(self.out.value), x), self.pool.time)

    @command("set", Arg("vector", Vector()), help="Set the whole vector.")
    def set(self, v: np.ndarray) -> None:
        self.out.publish(v, self.pool.time)

    @command("[]", Arg("index", Size()), Arg("value", Double()), help="Set one entry.")
    def item(self, i: int, x: float) -> None:
        v = self.out.value.copy()
        if i >= len(v):
            raise ArgError(f"{self.name}: index {i} is out of range for a vector of size {len(v)} (resize first)")
        v[i] = x
        self.out.publish(v, self.pool.time)


class MatrixConstant(Entity):
    class_name = "MatrixConstant"
    doc = "a constant matrix (out)"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.out = self.add_output("out", types.MATRIX, None, doc="the constant")
        self.out.publish(np.zeros((0, 0)), pool.time)

    @command("resize", Arg("rows", Size()), Arg("cols", Size()), help="Resize (new entries are 0).")
    def resize(self, r: int, c: int) -> None:
        if r * c > MAX_ENTRIES:
            raise ArgError(f"{self.name}.resize: {r}x{c} is more than {MAX_ENTRIES:,} entries")
        m = np.zeros((r, c))
        old = self.out.value
        rr, cc = min(r, old.shape[0]), min(c, old.shape[1])
        m[:rr, :cc] = old[:rr, :cc]
        self.out.publish(m, self.pool.time)

    @command("fill", Arg("value", Double()), help="Set every entry.")
    def fill(self, x: float) -> None:
        self.out.publish(np.full(self.out.value.shape, x), self.pool.time)

    @command("eye", help="The identity (of the current size).")
    def eye(self) -> None:
        self.out.publish(np.eye(*self.out.value.shape), self.pool.time)

    @command("set", Arg("matrix", Matrix()), help="Set the whole matrix.")
    def set(self, m: np.ndarray) -> None:
        self.out.publish(m, self.pool.time)

    @command("[]", Arg("row", Size()), Arg("col", Size()), Arg("value", Double()), help="Set one entry.")
    def item(self, i: int, j: int, x: float) -> None:
        m = self.out.value.copy()
        if i >= m.shape[0] or j >= m.shape[1]:
            raise ArgError(f"{self.name}: entry ({i},{j}) is out of range for a {m.shape[0]}x{m.shape[1]} matrix")
        m[i, j] = x
        self.out.publish(m, self.pool.time)
