"""`FeatureVisualPoint`: a point seen by a camera, in normalised image coordinates (x, y) = (X/Z, Y/Z) of the
point in the camera frame (z the optical axis, `Jq` the camera frame's LOCAL Jacobian, e.g. `dyn.Jhead`).

e = xy − xy* (xy* the desired feature's `xy`, else 0). For a fixed point seen by a moving camera with twist
(v, ω) in its own axes, ẋy = L·(v, ω) with the classic interaction matrix (Chaumette & Hutchinson):

    L = [[-1/Z,    0, x/Z,   x·y, -(1+x²),  y],
         [   0, -1/Z, y/Z, 1+y²,    -x·y, -x]]

so J = L·Jq, exact when `Z` is the point's true depth (default 1).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import types
from ...graph.signal import Signal
from .base import Feature

if TYPE_CHECKING:
    from ...graph.pool import Pool


class FeatureVisualPoint(Feature):
    """e(q) = xy(q) − xy*; J(q) = L(x, y, Z)·Jq."""

    class_name = "FeatureVisualPoint"
    doc = "image point (x, y) of a camera: e = xy − xy*, J = L(x, y, Z)·Jq"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.xy = self.add_input("xy", types.VECTOR, doc="the point, normalised image coordinates (X/Z, Y/Z)")
        self.Z = self.add_input("Z", types.DOUBLE, default=1.0, doc="the point's depth in the camera frame")
        self.Jq = self.add_input("Jq", types.MATRIX, doc="the camera frame's Jacobian, 6 x nv, local frame")
        self._e = np.zeros(2)
        self._L = np.zeros((2, 6))
        self._J = np.zeros((2, 0))
        self.declare_outputs((self.xy,), (self.xy, self.Z, self.Jq))

    def desired_signals(self, des: Feature) -> tuple[Signal, ...]:
        assert isinstance(des, FeatureVisualPoint)
        return (des.xy,)

    def _point(self, f: FeatureVisualPoint, t: int) -> np.ndarray:
        xy = f.xy(t)
        if xy.shape != (2,):
            raise ArgError(f"{f.name}.xy must be a vector of size 2 (x, y), got one of size {xy.size}")
        return xy

    def full_error(self, t: int, des: Feature | None) -> np.ndarray:
        xy = self._point(self, t)
        if des is None:
            return xy
        assert isinstance(des, FeatureVisualPoint)
        return np.subtract(xy, self._point(des, t), out=self._e)

    def interaction_matrix(self, t: int) -> np.ndarray:
        """L(x, y, Z), 2 x 6, for the camera twist (v, ω) in the camera frame."""
        x, y = self._point(self, t)
        z = self.Z(t)
        if not z > 0:
            raise ArgError(f"{self.name}.Z must be a positive depth, got {z}")
        L = self._L
        iz = 1.0 / z
        L[0] = (-iz, 0.0, x * iz, x * y, -(1.0 + x * x), y)
        L[1] = (0.0, -iz, y * iz, 1.0 + y * y, -x * y, -x)
        return L

    def full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        jq = self.Jq(t)
        if jq.ndim != 2 or jq.shape[0] != 6:
            raise ArgError(f"{self.name}.Jq must be a 6 x nv matrix, got {jq.shape}")
        J = self._J
        if J.shape[1] != jq.shape[1]:
            J = self._J = np.empty((2, jq.shape[1]))
        return np.matmul(self.interaction_matrix(t), jq, out=J)
