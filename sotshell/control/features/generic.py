"""`FeatureGeneric`: s and its Jacobian come from the graph (`errorIN`, `jacobianIN`), e.g. the CoM:

    new FeatureGeneric featureCom
    plug dyn.com featureCom.errorIN
    plug dyn.Jcom featureCom.jacobianIN

`dimDefault n` (2010): the feature's dimension when no errorIN is plugged or set: s = 0 of size n (a force
task's errorIN is then plugged to an integrator's velocity); 0 (the default) asks for errorIN. With a
dimension given, the Jacobian no longer reads errorIN (as in sot-core, where the dimension was read from
errorIN only while dimDefault was 0): a force graph can then feed the task's own Jacobian back into the
integrator that makes errorIN (`plug p3.jacobian JRHact.in` in the 2010 force scripts) without a loop.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Arg, command, types
from ...graph.commands import Int
from ..row_kernel import RowKernel
from .base import Feature, FullRows

if TYPE_CHECKING:
    from ...graph.pool import Pool
    from ...graph.signal import Signal


class FeatureGeneric(Feature):
    """e(q) = errorIN − sdes.errorIN (selected rows); J(q) = jacobianIN (selected rows)."""

    class_name = "FeatureGeneric"
    doc = "e = errorIN − sdes.errorIN, J = jacobianIN (rows chosen by selec)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.errorIN = self.add_input("errorIN", types.VECTOR, doc="the current value s")
        self.jacobianIN = self.add_input("jacobianIN", types.MATRIX, doc="∂s/∂q (rows of s x nv)")
        self._diff = np.zeros(0)
        self.declare_outputs((self.errorIN,), (self.jacobianIN, self.errorIN))
        self.dim_default = 0

    @command("dimDefault", Arg("n", Int(0), default=None),
             help="The dimension when errorIN is not plugged (s = 0 of size n); 0: errorIN is needed.")
    def set_dim_default(self, n: int | None = None) -> str | None:
        if n is None:
            return str(self.dim_default)
        self.dim_default = n
        zero = np.zeros(n)
        zero.flags.writeable = False
        self.errorIN.default = zero if n else None
        if n and not self.errorIN.is_set:
            self.errorIN.set_value(zero, self.pool.time)
        self._jacobian_deps = (self.jacobianIN,) if n else (self.jacobianIN, self.errorIN)
        self._rebuild_deps()
        return None

    def desired_signals(self, des: Feature) -> tuple[Signal, ...]:
        assert isinstance(des, FeatureGeneric)
        return (des.errorIN,)

    def full_error(self, t: int, des: Feature | None) -> np.ndarray:
        s = self.errorIN.value  # inputs of the dependencies: pulled just before
        if des is None:
            return s
        assert isinstance(des, FeatureGeneric)
        sd = des.errorIN.value
        if sd.shape != s.shape:
            raise ArgError(f"{self.name}.errorIN has size {s.size} but its desired {des.name}.errorIN has "
                           f"size {sd.size}")
        buf = self._diff
        if buf.shape != s.shape:
            buf = self._diff = np.empty(s.shape)
        return np.subtract(s, sd, out=buf)

    def row_kernel(self, n: int) -> RowKernel | None:
        """The rows of selec (every row by default) as rows of a compiled stack, of the sizes errorIN and
        jacobianIN have now; None for a subclass that computes its rows otherwise."""
        if not self._copies_full_rows(FeatureGeneric):
            return None
        s, j = self.errorIN.value, self.jacobianIN.value
        if s is None or j is None or s.ndim != 1 or j.shape != (s.shape[0], n):
            return None
        return _GenericRows.of(self, s.shape[0])

    def full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        j = self.jacobianIN.value
        if self.dim_default:
            if j.shape[0] != self.dim_default:
                raise ArgError(f"{self.name}.jacobianIN has {j.shape[0]} rows but dimDefault is {self.dim_default}")
            return j
        n = self.errorIN.value.shape[0]
        if j.shape[0] != n:
            raise ArgError(f"{self.name}.jacobianIN has {j.shape[0]} rows but errorIN has size {n}")
        return j


class _GenericRows(FullRows):
    """A FeatureGeneric in a compiled stack (errorIN − sdes.errorIN, jacobianIN), for its dimDefault of then."""

    __slots__ = ("dim_default",)

    def __init__(self, f: FeatureGeneric, rows: int, full: int | None = None) -> None:
        super().__init__(f, rows, full)
        self.dim_default = f.dim_default

    def holds(self) -> bool:
        return super().holds() and self.feature.dim_default == self.dim_default  # type: ignore[attr-defined]
