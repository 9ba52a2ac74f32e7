r"""The weighted pseudo-inverse and the weighted hierarchy of the force control (paper eq. 12-14).

With a symmetric positive definite weight W (the robot's inertia A(q) for the admittance law),

    J#_W = W^-1 J^T (J W^-1 J^T)^-1                      (eq. 12, J of full row rank)

is the solution of J qdot = b of least W-norm qdot^T W qdot. With the Cholesky factor W = S^T S (S upper
triangular) and u = S qdot this is the plain least-norm problem (J S^-1) u = b, so

    J#_W = S^-1 (J S^-1)^+ .

A whole stack is solved the same way: every level's Jacobian is replaced by J_i S^-1, the hierarchy is
solved in u by the strict-priority solver (`sotshell.control.solver.HierarchySolver`, eq. 8-9: each level's
null-space projector is then orthogonal in u, i.e. W-orthogonal in qdot, P <- P - J#_W J P), and
qdot = S^-1 u. The damping of the solver acts on the singular values of J_i S^-1. No inverse of W is ever
formed: one Cholesky (LAPACK dpotrf) per weight, then triangular solves (dtrsm / dtrsv).

This module is plain numpy/scipy (no entity, no signal): `WSOT` uses it through `WeightedSolver`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.linalg import blas, lapack

from ..graph.signal import Input
from .solver import HierarchySolver, Level

__all__ = ["WeightedSolver", "cholesky_of", "cholesky_upper", "weighted_pinv"]

_dpotrf = lapack.dpotrf
_dtrsm = blas.dtrsm
_dtrsv = blas.dtrsv


def cholesky_upper(W: np.ndarray) -> np.ndarray:
    """S upper triangular with S^T S = W (W symmetric positive definite), as a Fortran-ordered array.

    Raises ValueError when W is not square, not finite or not positive definite."""
    W = np.asarray(W, dtype=float)
    if W.ndim != 2 or W.shape[0] != W.shape[1]:
        raise ValueError(f"the weight must be a square matrix, got shape {W.shape}")
    S, info = _dpotrf(W, lower=0, clean=1, overwrite_a=0)
    # (a nan or inf of the upper triangle, the one read, ends on the diagonal: one test on success)
    if info != 0 or not math.isfinite(S.diagonal().sum()):
        if not np.isfinite(W).all():
            raise ValueError("the weight holds nan or inf")
        raise ValueError(f"the {W.shape[0]}x{W.shape[0]} weight is not positive definite "
                         f"(Cholesky failed at column {info})")
    return S


def cholesky_of(inp: Input) -> np.ndarray:
    """`cholesky_upper` of the value of `inp`, factored once per value by the entity that computes it: the
    source's entity, when it offers `cholesky_of(output)` (Dynamic for its `inertia`, once per kinematics
    pass), gives the factor it made for that value this tick, so that a WSOT weighted by `dyn.inertia` and a
    MassApparent of the same A(q) share one Cholesky of A, owned by the tick that computed A (no process-wide
    cache). Otherwise (a constant, another entity) the value is factored here. The factor is read-only for the
    caller."""
    src = inp.source
    if src is not None:
        own = getattr(src.entity, "cholesky_of", None)
        if own is not None:
            S = own(src)
            if S is not None:
                return S
    return cholesky_upper(inp.value)


def weighted_pinv(J: np.ndarray, W: np.ndarray, rcond: float = 1e-12) -> np.ndarray:
    """J#_W = S^-1 pinv(J S^-1) (W = S^T S): at full row rank W^-1 J^T (J W^-1 J^T)^-1 (eq. 12)."""
    J = np.asarray(J, dtype=float)
    S = cholesky_upper(W)
    js = _dtrsm(1.0, S, np.array(J, order="F"), side=1, lower=0)  # J S^-1 (solves X S = J)
    p = np.linalg.pinv(js, rcond=rcond)  # (n x m)
    return _dtrsm(1.0, S, np.asfortranarray(p), side=0, lower=0)  # S^-1 p


class WeightedSolver:
    """A `HierarchySolver` in the coordinates u = S qdot of a weight W = S^T S: the weighted hierarchy.

    `set_weight(W)` factors the weight (once per new value); `solve` and `solve_stacked` take the same
    arguments as the plain solver's and return qdot. With W = I the results are the plain solver's exactly
    (S = I: every product and solve by it is exact)."""

    def __init__(self, n: int) -> None:
        self.n = n
        self.plain = HierarchySolver(n)
        self.S = np.asfortranarray(np.eye(n))
        self._u0 = np.zeros(n)

    @property
    def path(self) -> str:
        return self.plain.path

    def set_weight(self, W: np.ndarray, factor: np.ndarray | None = None) -> None:
        """Factor W (n x n, symmetric positive definite): ValueError otherwise. `factor`: its Cholesky factor,
        already made this tick by the entity that computed W (`cholesky_of`), used instead."""
        if W.shape != (self.n, self.n):
            raise ValueError(f"the weight is {W.shape[0]}x{W.shape[1] if W.ndim == 2 else 1} but the stack "
                             f"has {self.n} degrees of freedom")
        self.S = factor if factor is not None else cholesky_upper(W)

    def _q0(self, q0: np.ndarray | None) -> np.ndarray | None:
        if q0 is None:
            return None
        u0 = self._u0
        np.matmul(self.S, q0, out=u0)  # u0 = S q0
        return u0

    def _back(self, u: np.ndarray, out: np.ndarray | None) -> np.ndarray:
        """qdot = S^-1 u (in `out` when given)."""
        x = _dtrsv(self.S, u, lower=0, overwrite_x=0)
        if out is None:
            return x
        out[:] = x
        return out

    def solve_stacked(self, J: np.ndarray, e: np.ndarray, rows: tuple[int, ...], lams: tuple[float, ...],
                      q0: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray | None:
        """As `HierarchySolver.solve_stacked` (J and e overwritten; None: call `solve`), weighted."""
        if J.shape[0] == 0:  # no row (every task popped): q0 or 0, as the plain solver; J may have no column
            return self.plain._nothing_to_solve(len(rows), q0, out)
        # J S^-1 in place: a C-ordered J is the transpose of a Fortran one, so solve S^T Y = J^T instead
        js = _dtrsm(1.0, self.S, J.T, side=0, lower=0, trans_a=1, overwrite_b=1)
        if not np.shares_memory(js, J):  # (the wrapper copied: write the result back)
            J[:] = js.T
        u = self.plain.solve_stacked(J, e, rows, lams, self._q0(q0))
        if u is None:
            return None
        return self._back(u, out)

    def solve(self, levels: Sequence[Level], damping: float = 1e-6, q0: np.ndarray | None = None,
              out: np.ndarray | None = None) -> np.ndarray:
        """As `HierarchySolver.solve` (same errors, by level), weighted."""
        S = self.S
        wl: list = []
        for lv in levels:
            J = lv[0]
            if isinstance(J, np.ndarray) and J.ndim == 2 and J.shape[1] == self.n and J.shape[0]:
                J = _dtrsm(1.0, S, np.array(J.T, dtype=float, order="F"), side=0, lower=0, trans_a=1).T
            wl.append((J, *lv[1:]))
        u = self.plain.solve(wl, damping, self._q0(q0))
        return self._back(u, out)
