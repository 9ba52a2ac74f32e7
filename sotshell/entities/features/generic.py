"""`FeatureGeneric`: s and its Jacobian come from the graph (`errorIN`, `jacobianIN`), e.g. the CoM:

    new FeatureGeneric featureCom
    plug dyn.com featureCom.errorIN
    plug dyn.Jcom featureCom.jacobianIN
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import types
from .base import Feature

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

    def full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        j = self.jacobianIN.value
        n = self.errorIN.value.shape[0]
        if j.shape[0] != n:
            raise ArgError(f"{self.name}.jacobianIN has {j.shape[0]} rows but errorIN has size {n}")
        return j
