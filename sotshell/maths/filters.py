"""Filters over time of the 2010 library: each keeps the inputs of the last times it was computed at.

    FIRFilter<Vector,double>  out(t) = Σ_i c_i · in(t_i), t_0 = t the newest (command `setCoefs c0 c1 ...`,
                              or `setAverage n`: the mean of the last n); one product of the coefficients
                              with a ring of the samples, not a loop over them
    ConvolutionTemporal       out_k(t) = Σ_j in2[k, j] · in1_k(t_j): each entry of the vector in1 filtered by
                              the row k of the matrix in2 (its columns are the taps, newest first)
    DirtyMemory               out = in (a copy kept by the output: a value that later changes in place
                              upstream does not change it)

A sample is taken once per time the output is computed at (the output is recomputed at every new time).
"""

from __future__ import annotations

from collections import deque
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Double, Int

if TYPE_CHECKING:
    from ..graph.pool import Pool


class FIRFilterVectorDouble(Entity):
    """A finite impulse response filter of a vector signal with scalar coefficients."""

    class_name = "FIRFilter<Vector,double>"
    doc = "out = sum_i c_i in(t_i), the last len(c) inputs, newest first (setCoefs c0 c1 ...)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.coefs: list[float] = []
        self._c = np.zeros(0)  # the coefficients, newest sample first
        self._ring = np.zeros((0, 0))  # the last len(c) samples, one a row; the newest at row _head
        self._head = 0
        self._count = 0  # the samples held (fewer than len(c) at the start: the sum is over those)
        self.in_ = self.add_input("in", types.VECTOR, doc="the signal")
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in_,), always=True,
                                   doc="the filtered signal")

    def _compute(self, t: int) -> np.ndarray:
        x = np.asarray(self.in_.value, dtype=float)
        n = len(self._c)
        if n == 0:
            return np.zeros_like(x)
        if self._ring.shape != (n, x.shape[0]):
            self._ring = np.zeros((n, x.shape[0]))  # new coefficients, or the input changed size: start over
            self._count = 0
        self._head = (self._head - 1) % n
        self._ring[self._head] = x
        self._count = min(self._count + 1, n)
        # the ring's rows from the newest: the coefficients rolled onto them, those beyond the samples held zero
        c = np.roll(self._c, self._head)
        if self._count < n:
            c[(self._head + np.arange(self._count, n)) % n] = 0.0
        return c @ self._ring

    @command("setCoefs", Arg("coefs", Double(), rest=True, default=()),
             help="Set the coefficients c0 (newest sample) c1 ...; none: show them.")
    def set_coefs(self, coefs: list[float]) -> str | None:
        if not coefs:
            return " ".join(repr(c) for c in self.coefs)
        self.coefs = list(coefs)
        self._c = np.asarray(self.coefs, dtype=float)
        self._ring = np.zeros((0, 0))
        self._head = 0
        self._count = 0
        self.out.invalidate()
        return None

    @command("setAverage", Arg("n", Int()),
             help="The moving average of the last n samples (n coefficients 1/n), e.g. one gait cycle's ticks.")
    def set_average(self, n: int) -> None:
        if n < 1:
            raise ArgError(f"{self.name}.setAverage: expected a number of samples >= 1, got {n}")
        self.set_coefs([1.0 / n] * n)

    @command("printBuffer", help="Show the samples kept, newest first.")
    def print_buffer(self) -> str:
        n = len(self._c)
        rows = [self._ring[(self._head + k) % n] for k in range(self._count)] if n else []
        return "\n".join(" ".join(repr(float(v)) for v in d) for d in rows)


class ConvolutionTemporal(Entity):
    """Each entry k of in1 convolved over time with the row k of in2 (columns = taps, newest first)."""

    class_name = "ConvolutionTemporal"
    doc = "out_k = sum_j in2[k, j] in1_k(t_j), the last ncols(in2) values of in1, newest first"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._memory: deque[np.ndarray] = deque()
        self.in1 = self.add_input("in1", types.VECTOR, doc="the signal (n)")
        self.in2 = self.add_input("in2", types.MATRIX, doc="the kernel (n x taps), column 0 for the newest sample")
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in1, self.in2), always=True,
                                   doc="the convolution (n)")

    def _compute(self, t: int) -> np.ndarray:
        x = np.array(self.in1.value, dtype=float)
        k = self.in2.value
        if k.shape[0] != x.shape[0]:
            raise ArgError(f"{self.name}: in1 has size {x.shape[0]} but the kernel in2 has {k.shape[0]} rows "
                           f"(one per entry)")
        mem = self._memory
        if mem and mem[0].shape != x.shape:
            mem.clear()
        mem.appendleft(x)
        while len(mem) > k.shape[1]:
            mem.pop()
        res = np.zeros_like(x)
        for j, s in enumerate(mem):
            res += k[:, j] * s
        return res


class DirtyMemory(Entity):
    """out = in, copied."""

    class_name = "DirtyMemory"
    doc = "out = a copy of in (vector)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.in_ = self.add_input("in", types.VECTOR, doc="a vector")
        self.out = self.add_output("out", types.VECTOR, lambda t: np.array(self.in_.value, dtype=float),
                                   (self.in_,), doc="a copy of in")
