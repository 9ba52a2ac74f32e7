"""`FeaturePosture`: the actuated joints of the state, towards a reference posture.

e = q[6:] − q*[6:] on the actuated joints (rows chosen by `selec`, row i = the i-th actuated joint in the
model's order), J = [0 | I] (those rows of the selection matrix). q* is `posture` (size nv, or the number of
actuated joints), else the desired feature's `state`, else 0.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import types
from ...graph.signal import Signal
from ..row_kernel import RowKernel
from .base import EMPTY, Feature, FullRows

if TYPE_CHECKING:
    from ...graph.pool import Pool

FREE_FLYER = 6


class FeaturePosture(Feature):
    """e(q) = q_joints − q*_joints; J = [0_{n×6} | I_n] (selected rows)."""

    class_name = "FeaturePosture"
    doc = "posture: e = q − q* on the actuated joints, J = selection"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.state = self.add_input("state", types.VECTOR, doc="the state q (size nv; free-flyer first)")
        self.posture = self.add_input("posture", types.VECTOR, default=EMPTY,
                                      doc="the reference posture q* (size nv or the number of joints)")
        self._e = np.zeros(0)
        self._J = np.zeros((0, 0))
        self.declare_outputs((self.state, self.posture), (self.state,))

    def desired_signals(self, des: Feature) -> tuple[Signal, ...]:
        assert isinstance(des, FeaturePosture)
        return (des.state,)

    def _joints(self, t: int) -> np.ndarray:
        q = self.state.value  # a dependency: pulled just before
        if q.shape[0] <= FREE_FLYER:
            raise ArgError(f"{self.name}.state must hold the free-flyer (6) and the joints, got size "
                           f"{q.size}")
        return q[FREE_FLYER:]

    def full_error(self, t: int, des: Feature | None) -> np.ndarray:
        qj = self._joints(t)
        ref = self.posture.value
        if ref.size == 0 and des is not None:
            assert isinstance(des, FeaturePosture)
            ref = des.state.value
        if ref.size == 0:
            return qj
        n = qj.shape[0]
        if ref.shape[0] == n + FREE_FLYER:
            ref = ref[FREE_FLYER:]
        elif ref.shape[0] != n:
            raise ArgError(f"{self.name}: the posture has size {ref.size}; expected {n + FREE_FLYER} "
                           f"(a state) or {n} (the joints)")
        e = self._e
        if e.shape != (n,):
            e = self._e = np.empty(n)
        return np.subtract(qj, ref, out=e)

    def full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        nv = self.state.value.shape[0]
        if self._J.shape != (nv - FREE_FLYER, nv):
            J = np.zeros((nv - FREE_FLYER, nv))
            J[:, FREE_FLYER:] = np.eye(nv - FREE_FLYER)
            self._J = J
        return self._J

    def row_kernel(self, n: int) -> RowKernel | None:
        """The joints of selec (every joint by default) as rows of a compiled stack (`FullRows`: e = q_joints −
        q*_joints and J = [0 I] copied, J each tick too: a weighted solver works in the stack's buffer); None for
        a subclass that computes its rows otherwise."""
        if not self._copies_full_rows(FeaturePosture):
            return None
        q = self.state.value
        if q is None or q.shape != (n,) or n <= FREE_FLYER:
            return None
        return FullRows.of(self, n - FREE_FLYER)
