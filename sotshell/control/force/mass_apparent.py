"""`MassApparent` (sot-dynamic, 2010): the apparent inertia Λ = (J A⁻¹ Jᵀ)⁻¹ of an end-effector.

    new MassApparent massLH
    plug JlhAct.out massLH.jacobian           # the actuated columns of the hand's Jacobian
    plug inertiaInv.out massLH.inertiaInverse # A⁻¹ of the same joints (Inverse<matrix> of Selec<matrix>)
    plug massLH.massInverse integratorLH.massInverse

`inertiaInverse` is A⁻¹ as in 2010; unplugged, `inertia` (A) may be given instead and is solved by a Cholesky
(no explicit inverse). Outputs: `massInverse` = J A⁻¹ Jᵀ (m x m), `mass` = its inverse (Λ).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import lapack

from ...errors import ArgError
from ...graph import Entity, types
from ...maths.unary import invert

if TYPE_CHECKING:
    from ...graph.pool import Pool

_NONE = np.zeros((0, 0))
_NONE.flags.writeable = False


class MassApparent(Entity):
    """massInverse = J A⁻¹ Jᵀ and mass = (J A⁻¹ Jᵀ)⁻¹, the inertia the end-effector shows (Λ)."""

    class_name = "MassApparent"
    doc = "apparent mass of an end-effector: massInverse = J A⁻¹ Jᵀ, mass = its inverse (Λ)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        m = types.MATRIX
        self.jacobian = self.add_input("jacobian", m, doc="J (m x n)")
        self.inertiaInverse = self.add_input("inertiaInverse", m, default=_NONE, doc="A⁻¹ (n x n)")
        self.inertia = self.add_input("inertia", m, default=_NONE,
                                      doc="A (n x n), used when inertiaInverse is not given")
        self.massInverse = self.add_output("massInverse", m, self._mass_inverse,
                                           (self.jacobian, self.inertiaInverse, self.inertia),
                                           doc="J A⁻¹ Jᵀ (m x m)")
        self.mass = self.add_output("mass", m, self._mass, (self.massInverse,), doc="(J A⁻¹ Jᵀ)⁻¹ (m x m)")

    def _mass_inverse(self, t: int) -> np.ndarray:
        J = self.jacobian.value
        if J.ndim != 2:
            raise ArgError(f"{self.name}.jacobian must be a matrix")
        n = J.shape[1]
        ainv = self.inertiaInverse.value
        if ainv.size:
            if ainv.shape != (n, n):
                raise ArgError(f"{self.name}.inertiaInverse is {ainv.shape[0]}x{ainv.shape[1]} but the "
                               f"jacobian has {n} columns")
            return J @ ainv @ J.T
        a = self.inertia.value
        if not a.size:
            raise ArgError(f"{self.name}: plug inertiaInverse (A⁻¹) or inertia (A)")
        if a.shape != (n, n):
            raise ArgError(f"{self.name}.inertia is {a.shape[0]}x{a.shape[1]} but the jacobian has {n} columns")
        if not np.isfinite(a).all():
            raise ArgError(f"{self.name}.inertia holds nan or inf")
        c, info = lapack.dpotrf(a, lower=0, clean=0)
        if info != 0:
            raise ArgError(f"{self.name}.inertia is not positive definite (Cholesky failed at column {info})")
        x, info = lapack.dpotrs(c, J.T, lower=0)  # A⁻¹ Jᵀ by the Cholesky factor, no inverse
        return J @ x

    def _mass(self, t: int) -> np.ndarray:
        return invert(self.massInverse.value, f"{self.name}.mass")
