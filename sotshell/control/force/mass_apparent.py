"""`MassApparent` (sot-dynamic, 2010): the apparent inertia Λ = (J A⁻¹ Jᵀ)⁻¹ of an end-effector.

    new MassApparent massLH
    plug dyn.Jlh massLH.jacobian              # the hand's Jacobian (m x n)
    plug dyn.inertia massLH.inertia           # A(q), the weight of the WSOT too
    plug massLH.massInverse integratorLH.massInverse

`inertiaInverse` is A⁻¹ as in 2010 (e.g. an Inverse<matrix> of a Selec<matrix> of `dyn.inertia`: the 2010
scripts' actuated block); unplugged, `inertia` (A) may be given instead: J A⁻¹ Jᵀ = XᵀX with X = S⁻ᵀJᵀ, S the
upper Cholesky factor of A, no inverse formed, and the factor is the one a WSOT weighted by the same signal
made this tick (`sotshell.control.weighted.cholesky_of`: one Cholesky of A per tick for both). Outputs:
`massInverse` = J A⁻¹ Jᵀ (m x m), `mass` = its inverse (Λ).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import blas

from ...errors import ArgError
from ...graph import Entity, types
from ..weighted import cholesky_of
from ...maths.unary import invert

if TYPE_CHECKING:
    from ...graph.pool import Pool

_dtrsm = blas.dtrsm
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
        try:
            S = cholesky_of(self.inertia)  # (the tick's factor of A, shared with a WSOT weighted by it)
        except ValueError as err:
            raise ArgError(f"{self.name}.inertia: {err.args[0].replace('the weight', 'the inertia')}") from None
        x = _dtrsm(1.0, S, J.T, side=0, lower=0, trans_a=1)  # X = S⁻ᵀ Jᵀ: J A⁻¹ Jᵀ = XᵀX, no inverse
        return x.T @ x

    def _mass(self, t: int) -> np.ndarray:
        return invert(self.massInverse.value, f"{self.name}.mass")
