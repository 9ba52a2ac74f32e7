"""The 2010 binary operators of sot-core that mix types: a vector by a matrix or a double, rotations.

    Multiply<vector,matrix>   out = in2 · in1  (in1 a vector, in2 a matrix: sot-core's operand order)
    Multiply<vector,double>   out = in1 · in2  (a vector scaled by a double)
    Multiply<matrixrotation>  out = in1 · in2  (two rotation matrices)
    WeightDir                 out = in2 · ‖in1‖ / ‖in2‖  (the direction of in2 with the norm of in1)
    Nullificator              out_i = in1_i − in2_i if in1_i > in2_i, in1_i + in2_i if in1_i < −in2_i, else 0
                              (a dead band of half-width in2 around 0)

Signals `in1`, `in2` -> `out` (also spelled `sin1`, `sin2`, `sout`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Double
from ..graph.types import SignalType
from .frames import _Check, check_rotation

if TYPE_CHECKING:
    from ..graph.pool import Pool


class _Mixed(Entity):
    """in1, in2 of given types -> out, computed by `op(a, b)`."""

    in1_type: ClassVar[SignalType] = types.VECTOR
    in2_type: ClassVar[SignalType] = types.VECTOR
    out_type: ClassVar[SignalType] = types.VECTOR
    in1_doc: ClassVar[str] = ""
    in2_doc: ClassVar[str] = ""
    out_doc: ClassVar[str] = ""
    in1_check: ClassVar[str | int | None] = None  # checked when set: "rotation" or a vector size
    in2_check: ClassVar[str | int | None] = None

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        c1, c2 = self.in1_check, self.in2_check
        self.in1 = self.add_input("in1", self.in1_type, doc=self.in1_doc,
                                  validator=_Check(c1, "the value") if c1 is not None else None)
        self.in2 = self.add_input("in2", self.in2_type, doc=self.in2_doc,
                                  validator=_Check(c2, "the value") if c2 is not None else None)
        self.out = self.add_output("out", self.out_type, self._compute, (self.in1, self.in2), doc=self.out_doc)

    def _compute(self, t: int):
        return self.op(self.in1.value, self.in2.value)  # both pulled just before, as dependencies

    def op(self, a, b):
        raise NotImplementedError


class MultiplyVectorMatrix(_Mixed):
    """out = in2 · in1: the matrix in2 applied to the vector in1 (`Multiply<vector,matrix>`)."""

    class_name = "Multiply<vector,matrix>"
    doc = "out = in2 * in1 (in1 a vector, in2 a matrix; sot-core's operand order)"
    in2_type = types.MATRIX
    in1_doc = "the vector"
    in2_doc = "the matrix"
    out_doc = "in2 * in1"

    def op(self, v: np.ndarray, m: np.ndarray) -> np.ndarray:
        if m.shape[1] != v.shape[0]:
            raise ArgError(f"{self.name}: the {m.shape[0]}x{m.shape[1]} matrix in2 cannot multiply the vector in1 "
                           f"of size {v.shape[0]}")
        return m @ v


class MultiplyVectorDouble(_Mixed):
    """out = in1 · in2: a vector scaled by a double (`Multiply<vector,double>`)."""

    class_name = "Multiply<vector,double>"
    doc = "out = in1 * in2 (in1 a vector, in2 a double)"
    in2_type = types.DOUBLE
    in1_doc = "the vector"
    in2_doc = "the factor"
    out_doc = "in1 * in2"

    def op(self, v: np.ndarray, k: float) -> np.ndarray:
        return v * k


class MultiplyMatrixRotation(_Mixed):
    """out = in1 · in2, the composition of two rotations (`Multiply<matrixrotation>`)."""

    class_name = "Multiply<matrixrotation>"
    doc = "out = in1 * in2, two rotation matrices (3x3)"
    in1_type = in2_type = out_type = types.MATRIX
    in1_check = in2_check = "rotation"
    in1_doc = in2_doc = "a rotation (3x3)"
    out_doc = "in1 * in2"

    def op(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        check_rotation(a, f"{self.name}.in1")
        check_rotation(b, f"{self.name}.in2")
        return a @ b


class WeightDir(_Mixed):
    """out = in2 · ‖in1‖ / ‖in2‖: the direction of in2 given the norm of in1."""

    class_name = "WeightDir"
    doc = "out = in2 * |in1| / |in2| (the direction of in2, the norm of in1)"
    in1_doc = "gives the norm"
    in2_doc = "gives the direction"
    out_doc = "in2 |in1| / |in2|"

    def op(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        nb = float(np.linalg.norm(b))
        if nb == 0.0:
            raise ArgError(f"{self.name}: in2 is the zero vector, it has no direction")
        return b * (float(np.linalg.norm(a)) / nb)


class Nullificator(_Mixed):
    """A dead band: each entry of in1 moved towards 0 by the threshold in2, and 0 inside the band."""

    class_name = "Nullificator"
    doc = "out_i = in1_i - in2_i above in2_i, in1_i + in2_i below -in2_i, 0 between"
    in1_doc = "the signal"
    in2_doc = "the half-width of the dead band, per entry"
    out_doc = "in1 with the band [-in2, in2] removed"

    def op(self, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        if v.shape != w.shape:
            raise ArgError(f"{self.name}: in1 has size {v.shape[0]} but the thresholds in2 have size {w.shape[0]}")
        return np.where(v > w, v - w, np.where(v < -w, v + w, 0.0))


class WeightAddVector(_Mixed):
    """out = gain1·in1 + gain2·in2 (`WeightAdd<vector>`; commands `gain1 g`, `gain2 g`, default 1)."""

    class_name = "WeightAdd<vector>"
    doc = "out = gain1 * in1 + gain2 * in2 (gain1, gain2: default 1)"
    out_doc = "gain1 in1 + gain2 in2"

    def __init__(self, name: str, pool: Pool) -> None:
        self.gain1 = self.gain2 = 1.0
        super().__init__(name, pool)

    def op(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        if a.shape != b.shape:
            raise ArgError(f"{self.name}: in1 has size {a.shape[0]} but in2 has {b.shape[0]}")
        return self.gain1 * a + self.gain2 * b

    @command("gain1", Arg("gain", Double()), help="The weight of in1.")
    def set_gain1(self, g: float) -> None:
        self.gain1 = g
        self.out.invalidate()

    @command("gain2", Arg("gain", Double()), help="The weight of in2.")
    def set_gain2(self, g: float) -> None:
        self.gain2 = g
        self.out.invalidate()


class VirtualSpring(_Mixed):
    """out = k·((⟨ref, pos⟩/⟨ref, ref⟩)·ref − pos): a spring pulling pos onto the line of ref (`spring [k]`)."""

    class_name = "VirtualSpring"
    doc = "out = spring * (<ref|pos>/<ref|ref> ref - pos), in1 = pos, in2 = ref (spring [k], default 1)"
    in1_doc = "the position"
    in2_doc = "the direction of the line"
    out_doc = "the spring's force"

    def __init__(self, name: str, pool: Pool) -> None:
        self.spring = 1.0
        super().__init__(name, pool)

    def op(self, pos: np.ndarray, ref: np.ndarray) -> np.ndarray:
        rr = float(ref @ ref)
        if rr == 0.0:
            raise ArgError(f"{self.name}: in2 (the line's direction) is the zero vector")
        if pos.shape != ref.shape:
            raise ArgError(f"{self.name}: in1 has size {pos.shape[0]} but in2 has {ref.shape[0]}")
        return self.spring * ((float(ref @ pos) / rr) * ref - pos)

    @command("spring", Arg("k", Double(), default=None), help="Set the stiffness, or show it.")
    def set_spring(self, k: float | None = None) -> str | None:
        if k is None:
            return f"spring = {self.spring:g}"
        self.spring = k
        self.out.invalidate()
        return None
