"""Filters over time of the 2010 library: each keeps the inputs of the last times it was computed at.

    FIRFilter<Vector,double>  out(t) = Σ_i c_i · in(t_i), t_0 = t the newest (command `setCoefs c0 c1 ...`)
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
from ..graph.commands import Double

if TYPE_CHECKING:
    from ..graph.pool import Pool


class FIRFilterVectorDouble(Entity):
    """A finite impulse response filter of a vector signal with scalar coefficients."""

    class_name = "FIRFilter<Vector,double>"
    doc = "out = sum_i c_i in(t_i), the last len(c) inputs, newest first (setCoefs c0 c1 ...)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.coefs: list[float] = []
        self._data: deque[np.ndarray] = deque(maxlen=1)
        self.in_ = self.add_input("in", types.VECTOR, doc="the signal")
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in_,), always=True,
                                   doc="the filtered signal")

    def _compute(self, t: int) -> np.ndarray:
        x = np.array(self.in_.value, dtype=float)
        if self._data and self._data[0].shape != x.shape:
            self._data.clear()  # the input changed size: the old samples cannot be summed with it
        self._data.appendleft(x)
        res = np.zeros_like(x)
        for c, d in zip(self.coefs, self._data):
            res += c * d
        return res

    @command("setCoefs", Arg("coefs", Double(), rest=True, default=()),
             help="Set the coefficients c0 (newest sample) c1 ...; none: show them.")
    def set_coefs(self, coefs: list[float]) -> str | None:
        if not coefs:
            return " ".join(repr(c) for c in self.coefs)
        self.coefs = list(coefs)
        self._data = deque(maxlen=len(self.coefs))
        self.out.invalidate()
        return None

    @command("printBuffer", help="Show the samples kept, newest first.")
    def print_buffer(self) -> str:
        return "\n".join(" ".join(repr(float(v)) for v in d) for d in self._data)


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
