"""Inverses: `Inverse<matrix>` (any square invertible matrix) and `Inverse<matrixHomo>` (a rigid transform).

A singular matrix is refused with a message rather than inverted into infinities that would spread through
the graph: the test is the numerical rank (smallest singular value against n·eps times the largest).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Entity, types

if TYPE_CHECKING:
    from ..graph.pool import Pool


def invert(m: np.ndarray, who: str) -> np.ndarray:
    """The inverse of a square matrix, or an ArgError saying why there is none (not square, singular)."""
    if m.ndim != 2 or m.shape[0] != m.shape[1]:
        raise ArgError(f"{who}: only a square matrix has an inverse, got a {m.shape[0]}x{m.shape[1]} one")
    n = m.shape[0]
    if n == 0:
        return np.zeros((0, 0))
    if not np.all(np.isfinite(m)):
        raise ArgError(f"{who}: the {n}x{n} matrix to invert holds nan or inf")
    s = np.linalg.svd(m, compute_uv=False)
    if s[-1] <= s[0] * n * np.finfo(float).eps:
        rank = int(np.sum(s > s[0] * n * np.finfo(float).eps))
        raise ArgError(f"{who}: the {n}x{n} matrix is singular (rank {rank}), it has no inverse")
    return np.linalg.inv(m)


class InverseMatrix(Entity):
    """out = in⁻¹ for a square matrix (`Inverse<matrix>`)."""

    class_name = "Inverse<matrix>"
    doc = "out = the inverse of the square matrix in"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.in_ = self.add_input("in", types.MATRIX, doc="a square invertible matrix")
        self.out = self.add_output("out", types.MATRIX, self._compute, (self.in_,), doc="in^-1")

    def _compute(self, t: int) -> np.ndarray:
        return invert(self.in_(t), self.name)


class InverseMatrixHomo(Entity):
    """out = M⁻¹ = (Rᵀ, −Rᵀp) for a rigid transform M = (R, p) (`Inverse<matrixHomo>`), by Pinocchio's SE3."""

    class_name = "Inverse<matrixHomo>"
    doc = "out = the inverse of the rigid transform in (4x4)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        import pinocchio

        from .frames import check_rotation

        self._pin = pinocchio
        self._check_rotation = check_rotation
        self.in_ = self.add_input("in", types.HOMO, doc="a rigid transform")
        self.out = self.add_output("out", types.HOMO, self._compute, (self.in_,), doc="in^-1")

    def _compute(self, t: int) -> np.ndarray:
        m = self.in_(t)
        if m.shape != (4, 4):
            raise ArgError(f"{self.name}: a homogeneous matrix is 4x4, got {m.shape[0]}x{m.shape[1]}")
        # values of type matrixHomo are checked when set; this guards against one that was not (a singular
        # or skewed 4x4 would otherwise be "inverted" as if it were rigid)
        self._check_rotation(m[:3, :3], f"{self.name}: the rotation block of in")
        return self._pin.SE3(m).inverse().homogeneous
