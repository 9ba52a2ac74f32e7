"""`WSOT`: the stack of tasks with the weighted pseudo-inverse at each level (paper eq. 12-14).

    new WSOT sot
    plug dyn.inertia sot.weight          # W = A(q): the force tasks then obey A q̈ = Jᵀf − B_q q̇
    sot.push taskFeet
    sot.push taskForceLH

Everything of `SOT` (signals, commands, the stacked hot path) plus the input `weight` (nv x nv, symmetric
positive definite; an (nv−6) x (nv−6) weight of the joints alone is completed by the identity on the
free-flyer). Each level is solved with J#_W = S⁻¹ pinv(J S⁻¹), S the upper Cholesky factor of W (no
explicit inverse), and the null spaces are W-orthogonal: `sotshell.control.weighted`. With W = I it is the SOT.
Unplugged, the weight is the identity.

Difference with 2010: sot-core's WSOT truncated small singular values (`damping` was a threshold); here the
damping is sotshell's, a Tikhonov damping of the singular values of J S⁻¹.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import types
from ..weighted import WeightedSolver, cholesky_of
from ..sot import SOT

if TYPE_CHECKING:
    from ...graph.pool import Pool

_NO_WEIGHT = np.zeros((0, 0))
_NO_WEIGHT.flags.writeable = False


class WSOT(SOT):
    """The SOT whose levels use the weighted pseudo-inverse J#_W (W = `weight`, e.g. `dyn.inertia`)."""

    class_name = "WSOT"
    kind = "sot"
    doc = "stack of tasks with the weighted pseudo-inverse J#_W = W⁻¹Jᵀ(JW⁻¹Jᵀ)⁻¹ (weight: dyn.inertia)"

    def __init__(self, name: str, pool: Pool) -> None:
        self.weight = None  # (SOT.__init__ rebuilds the dependencies before the input exists)
        super().__init__(name, pool)
        self.weight = self.add_input("weight", types.MATRIX, default=_NO_WEIGHT,
                                     doc="W (nv x nv, symmetric positive definite; default I): dyn.inertia")
        self._full_w = np.zeros((0, 0))
        self._rebuild()

    def _rebuild(self) -> None:
        super()._rebuild()
        if self.weight is not None:
            self.control.set_deps((*self.control.deps, self.weight))

    def solve_rows(self, J: np.ndarray, e: np.ndarray, rows: tuple[int, ...], lams: tuple[float, ...],
                   n: int) -> np.ndarray:
        """As `SOT.solve_rows`, with the weighted solver and its weight factored for this tick."""
        solver = self._solver
        if not isinstance(solver, WeightedSolver) or solver.n != n:
            solver = self._solver = WeightedSolver(n)  # type: ignore[assignment]
            self._out = np.zeros(n)
        W = self.weight.value if self.weight is not None else _NO_WEIGHT
        shared = W.shape == (n, n)  # the weight as its source computed it: its factor may be made already
        if W.size == 0:
            W = np.eye(n)
        elif W.shape == (n - 6, n - 6):
            full = self._full_w
            if full.shape != (n, n):
                full = self._full_w = np.eye(n)
            full[6:, 6:] = W
            W = full
        try:
            # (the tick's Cholesky of dyn.inertia, made once by Dynamic, shared with a MassApparent)
            solver.set_weight(W, cholesky_of(self.weight) if shared else None)
        except ValueError as err:
            raise ArgError(f"{self.name}.weight: {err}") from None
        return solver.solve_stacked(J, e, rows, lams, self._q0(n), out=self._out)  # type: ignore[return-value]
