r"""Prioritised inverse kinematics: the control law of the stack of tasks (Mansard et al., eq. 8-9).

The law
-------
Tasks by decreasing priority i = 1..p, each a Jacobian :math:`J_i` (m_i x n) and a desired task
velocity :math:`\dot e_i` (m_i)::

    qdot_0 = q0 (default 0)
    qdot_i = qdot_{i-1} + (J_i P_{i-1})^+ (edot_i - J_i qdot_{i-1})          (eq. 8)
    P_i    = projector onto the null space of (J_1; ...; J_i),  P_0 = I      (eq. 9)

``^+`` is the damped pseudo-inverse: singular values s become s / (s^2 + lambda^2) (Tikhonov), and
singular values below ``threshold = max(rtol * ||J_i||_F, drop * lambda)`` are dropped (treated as
exact zeros), so singular configurations give finite, bounded velocities, and an exactly
rank-deficient task (duplicated rows) loses no null-space direction it does not use.

Why a null-space basis gives eq. 8
----------------------------------
Let Z (n x r, Z^T Z = I) be an orthonormal basis of the null space left by levels 1..i-1, so
P_{i-1} = Z Z^T. Put A = J_i Z (m_i x r) with SVD A = U S V^T. Then J_i P_{i-1} = U S (Z V)^T is an
SVD of J_i P_{i-1} with the same singular values, hence (damped, with the same dropping rule)

    (J_i P_{i-1})^+ = Z V S^+ U^T = Z A^+,

i.e. eq. 8 is a damped least-squares problem in the r reduced coordinates: u = A^+ b,
b = edot_i - J_i qdot_{i-1}, qdot_i = qdot_{i-1} + Z u. The projector recursion is
P_i = Z (I - V_k V_k^T) Z^T, so the next basis is Z_i = Z N with N an orthonormal basis of
null(A) in R^r. Lower levels only ever add vectors Z_i(...), and J_j Z_i = 0 for j <= i, so a
lower level cannot change J_j qdot of a higher one (priority holds to rounding, whatever the
damping). Nothing n x n is ever formed and no SVD is computed:

* a QR factorisation of A^T (r x m) = Q R gives both pieces: Q[:, :k] spans the row space of A and
  Q[:, k:] = N spans its null space (k the rank, read off |R_jj| of the column-pivoted QR);
* in those coordinates A = R_k^T Q_k^T (up to the pivoting permutation), so
  A^+_lambda b = Q_k argmin_w ||R_k^T w - b||^2 + lambda^2 ||w||^2, a small m x k damped
  least-squares problem, solved stably by a QR of [[R_k^T, b], [lambda I, 0]].

The two paths of :meth:`HierarchySolver.solve`
----------------------------------------------
*Fast path* (the common, well-conditioned case: 18 LAPACK/BLAS calls whatever the number of levels,
e.g. the Talos paper stack). The levels that fit (cumulated rows K <= n, the "head") are factored
together: one unpivoted Householder QR of the stacked J_head^T = Q R. Taking the columns in priority
order *is* the recursion above: the reflectors of level i act only on the coordinates left free by
levels < i, so in the rotated coordinates y = Q^T qdot

    J_i qdot = sum_{j <= i} R_ji^T y_j     (R_ji: rows of level j, columns of level i)

and eq. 8 becomes the block forward substitution y_i = (R_ii^T)^+ (edot_i - sum_{j<i} R_ji^T y_j),
the R_ii (m_i x m_i) having the singular values of J_i P_{i-1}. The damped inverse of the square
R_ii^T has the inverse R_ii^T + lambda^2 R_ii^{-1}, so all head levels make one linear system

    (R^T + E) y_head = edot_head,   E = blockdiag(lambda_i^2 R_ii^{-1}).

One triangular inverse R^{-1} serves both the certificates below (its diagonal blocks are the
R_ii^{-1}) and the solve: with F = R^{-T} E, ||F|| <= rho = lambda_max^2 ||R^{-1}||_F^2, and when rho is
below NEUMANN_RHO (the damping small against every singular value, the usual case) one Neumann
correction y = (I - F) R^{-T} edot is the solution to rounding (error <= rho^2 / (1 - rho)); otherwise one
LU of R^T + E.

The first level that does not fit (usually the posture) lives in the r = n - K coordinates left.
One application of the reflectors to [[y_head, 0], [0, I_r]] gives both qdot_head = Q [y_head; 0]
and the null-space basis Z = Q [0; I_r] (n x (r + 1): cheaper than applying Q to the level's m x n
Jacobian from the right). With B^T = J Z its damped least squares
(B B^T + lambda^2 I) y_r = B (edot - J qdot_head) is one Cholesky; the null space is then empty and
the levels below are skipped (they cannot act). Finally qdot = q0 + qdot_head + Z y_r.

Every rank decision of the fast path is *certified*: sigma_min(R_ii) >= 1 / ||R_ii^{-1}||_F (the
inverse is at hand; first through the bound 1 / ||R^{-1}||_F for all levels at once) must exceed
FAST_MARGIN x the level's threshold, and for the last level lambda_min(B B^T + lambda^2 I) >= 1 /
||U^{-1}||_F^2 (U its Cholesky factor) must show B of full rank, the damping not dominating and cond
<= 1 / GRAM_RCOND (the Gram matrix squares the condition number). Otherwise the solve goes on by the
robust path, from the first level that is not certified (the levels above it are kept).

*Robust path*: the recursion level by level with an explicit basis Z, the column-pivoted QR
(``dgeqp3``) for the rank, the damped least squares through the stacked QR, and ``dormqr`` to
update Z. It handles rank-deficient and singular tasks and damping comparable to the singular
values, and stops as soon as the null space is empty.

All LAPACK/BLAS routines are called through ``scipy.linalg.lapack`` / ``scipy.linalg.blas`` directly: on small
matrices the wrapper overhead, not the flops, is the cost, so the number of calls per solve is what is kept small
(see :attr:`HierarchySolver.lapack_calls`). The fast path's products too (not numpy's BLAS, another build), with
the layouts its compiled kernel uses: where the machine has a C compiler, `control/compiled/hierarchy_fast.c` makes
the same calls to the same routines (scipy's, through their Cython capsules) in one call, so the two give the same
answer to the bit, and a decline of the kernel is answered by the Python path, which says where the robust one
resumes (`HierarchySolver.compiled`).
"""

from __future__ import annotations

import math
import threading
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.linalg import blas, lapack

from . import compiled

__all__ = [
    "DROP",
    "FAST_MARGIN",
    "GRAM_RCOND",
    "NEUMANN_RHO",
    "RTOL",
    "HierarchySolver",
    "LevelError",
    "solve_hierarchy",
]

RTOL = 1e-10
"""Relative rank tolerance: a singular value below RTOL * ||J_i||_F is an exact zero."""
DROP = 1e-3
"""Singular values below DROP * damping are dropped ("much smaller than the damping")."""
FAST_MARGIN = 10.0
"""The fast path keeps a level only if a proven lower bound of its sigma_min is FAST_MARGIN x threshold."""
GRAM_RCOND = 1e-8
"""... and solves the level that exhausts the null space by a Cholesky only if cond(G) <= 1 / GRAM_RCOND."""
NEUMANN_RHO = 1e-8
"""The damped head system is solved by one Neumann correction when its bound rho is below this (error rho^2),
else by an LU."""

_dnrm2 = blas.dnrm2
_dgemv = blas.dgemv
_dgeqrf = lapack.dgeqrf
_dgeqp3 = lapack.dgeqp3
_dormqr = lapack.dormqr
_dtrtrs = lapack.dtrtrs
_dtrtri = lapack.dtrtri
_dgesv = lapack.dgesv
_dposv = lapack.dposv
_dsyrk = blas.dsyrk
_dgemm = blas.dgemm
_TINY2 = 1e-200  # a damping whose square is below this is treated as zero
_NDARRAY = np.ndarray
_LOCAL = threading.local()  # per-thread solvers of solve_hierarchy()
_F64 = np.dtype(np.float64)

Level = tuple[np.ndarray, np.ndarray] | tuple[np.ndarray, np.ndarray, float]


class LevelError(ValueError):
    """A level given to the solver has a wrong shape, a bad damping or non-finite values.

    ``str(err)`` reads ``level k: reason`` (k from 1); ``level`` (from 0, in the order given) and ``reason``
    let a caller name the level in its own terms (the SOT names the task) without parsing the text.
    """

    def __init__(self, level: int, reason: str) -> None:
        super().__init__(f"level {level + 1}: {reason}")
        self.level = level
        self.reason = reason


class _Decline(Exception):
    """Internal: the fast path cannot certify this problem; use the robust path."""


class _Plan:
    """What the fast path needs to know about a stack's shape, computed once per shape."""

    __slots__ = (
        "K",
        "head",
        "bounds",
        "lam2",
        "lam2min",
        "dthr_max",
        "masks",
        "rinv",
        "lam_bd",
        "lam2max",
        "tri_f",
        "x",
        "x_rows",
        "lam_x",
        "eye",
        "basis",
        "work",
        "ranks",
        "nullity",
        "prune_first",
        "native",
        "tau",
        "calls",
    )

    def __init__(self, n: int, rows: list[int], lams: list[float], drop: float, kernel: Any = None) -> None:
        nonempty = [i for i, m in enumerate(rows) if m]
        K = 0
        sizes: list[int] = []
        for i in nonempty:
            if K + rows[i] > n:
                break
            sizes.append(rows[i])
            K += rows[i]
        nhead = len(sizes)
        head = nonempty[:nhead]
        self.K = K
        self.head = head
        ranks = [0] * len(rows)
        self.bounds: list[tuple[int, int, float]] = []
        r0 = 0
        for i in head:
            self.bounds.append((r0, r0 + rows[i], drop * lams[i]))
            ranks[i] = rows[i]
            r0 += rows[i]
        head_lams = [lams[i] for i in head]
        # masks of the damped head system (a zero damping is replaced by a negligible one)
        self.lam2 = [max(lam * lam, _TINY2) for lam in head_lams]
        self.lam2min = min(self.lam2, default=1.0)
        self.lam2max = max(self.lam2, default=0.0)
        self.rinv = self.lam_bd = self.tri_f = np.empty((0, 0))
        self.dthr_max = max((b[2] for b in self.bounds), default=0.0)
        self.masks = (np.empty((0, 0)),) * 4
        if K:
            lam_rows = np.repeat(np.asarray(self.lam2), sizes)
            tri = np.triu(np.ones((K, K)))
            bd = np.zeros((K, K))
            for lo, hi, _ in self.bounds:
                bd[lo:hi, lo:hi] = 1.0
            # (Fortran order, as the QR and R^{-1}: elementwise products of one memory order are the fast ones)
            self.lam_bd = np.asfortranarray(bd * lam_rows[:, None])  # picks lambda_i^2 R_ii^{-1} out of R^{-1}
            self.tri_f = np.asfortranarray(tri)
            bd = np.asfortranarray(bd * tri / lam_rows[:, None])
            self.masks = (tri, bd, np.empty((K, K)), np.empty((K, K), order="F"))
            self.rinv = np.empty((K, K), order="F")
        r = n - K
        self.x = -1  # the level that exhausts the null space (index in `rows`), if any
        self.x_rows = 0
        self.lam_x = 0.0
        self.eye = np.empty((0, 0))
        self.basis = self.work = np.empty((0, 0))
        self.nullity = r
        if nhead < len(nonempty) and r > 0:
            self.x = nonempty[nhead]
            self.x_rows = rows[self.x]
            self.lam_x = lams[self.x]
            self.eye = np.asfortranarray(np.eye(r) * (self.lam_x * self.lam_x))
            if K:
                # [e_K+1 .. e_n] after a zero column: Q applied to it gives [0, Z], Z the null-space basis
                self.basis = np.zeros((n, r + 1), order="F")
                self.basis[K:, 1:] = np.eye(r)
                self.work = np.empty((n, r + 1), order="F")
            ranks[self.x] = r
            self.nullity = 0
        self.ranks = tuple(ranks)
        self.prune_first = False  # the stack had exactly-zero rows: `solve_stacked` drops them first
        # the compiled fast path (control/compiled), when it can be had: its plan, the tau of its QR, and the
        # LAPACK/BLAS calls the fast path makes (the Python path counts the same ones as it goes)
        self.native = None
        self.tau = np.empty(K)
        head_calls = 6 if K else 0  # (QR, inverse, norm, two products, the Neumann product or the LU)
        if self.x >= 0:
            self.calls = head_calls + 6 + (4 if K else 0)
        else:
            self.calls = head_calls + (1 if K else 0)
        if kernel is not None and (self.x >= 0 or K):
            self.native = (kernel.solve, kernel.plan(
                n, K, self.x_rows, self.lam_x, self.lam2max, self.dthr_max, drop, FAST_MARGIN, GRAM_RCOND,
                NEUMANN_RHO, sizes, self.lam2, self.rinv, self.tau), kernel.solve_rows)


class HierarchySolver:
    """Solve eq. 8-9 for a stack of tasks on ``n`` degrees of freedom, reusing its workspace.

    Create one per controller and call :meth:`solve` every tick; it is not thread-safe (the
    workspace is shared between calls). After a solve, ``ranks`` (rank used per level, in the
    order given, 0 for skipped or empty levels), ``nullity`` (dimension of the null space left
    by the whole stack), ``path`` ("fast" or "robust") and ``lapack_calls`` (calls of scipy's
    LAPACK and BLAS routines, made from Python or from the compiled kernel; numpy's products, which only the
    robust path makes, are not counted) describe it; ``head_solve`` says how the
    fast path solved its head levels last ("neumann" or "lu", see :data:`NEUMANN_RHO`); ``fast_state`` is, after
    a solve by the fast path, (its plan, the QR of J_head^T in LAPACK's form, its tau, R^{-1}), valid until the
    next solve (None after any other path): what `HQPSolver` reads the multipliers of its held rows from.
    """

    def __init__(self, n: int, rtol: float = RTOL, drop: float = DROP) -> None:
        if int(n) != n or n < 1:
            raise ValueError(f"n must be a positive integer, got {n!r}")
        self.n = int(n)
        self.rtol = float(rtol)
        self.drop = float(drop)
        self._cap = 0
        self._jbuf = np.empty((0, self.n))
        self._ebuf = np.empty(0)
        self._v = np.zeros(self.n)
        self._work = np.empty((0, self.n))  # the head of J, factored in place by the fast path
        self._plans: dict[tuple, _Plan] = {}
        self.ranks: tuple[int, ...] = ()
        self.nullity: int = self.n
        self.path: str = "fast"
        self.head_solve: str = ""
        self.lapack_calls: int = 0
        # after a fast-path solve: (plan, QR of J_head^T, its tau, R^{-1}) for a caller's dual checks (HQPSolver)
        self.fast_state: tuple | None = None
        #: the fast path by its compiled kernel (control/compiled) when the machine has one; False: the Python
        #: path (the same algorithm; for comparisons). Read when a stack's shape is first met (`reset_plans`).
        self.compiled = True

    def reset_plans(self) -> None:
        """Forget the plans made for each stack shape (after `compiled` changed, say)."""
        self._plans.clear()

    # ------------------------------------------------------------------ public API
    def solve(
        self,
        levels: Sequence[Level],
        damping: float = 1e-6,
        q0: np.ndarray | None = None,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """Return qdot for ``levels`` = [(J_1, edot_1), (J_2, edot_2), ...] by decreasing priority.

        A level may carry its own damping as a third item ``(J, edot, damping)``. Levels with
        0 rows are skipped; an empty stack gives qdot = q0 (or 0). ``out`` (shape (n,)) receives
        the result in place and is returned. Raises LevelError (a ValueError) naming the level
        for wrong shapes, a bad damping or non-finite values.
        """
        n = self.n
        lam0 = float(damping)
        if not (lam0 >= 0.0 and math.isfinite(lam0)):
            raise ValueError(f"damping must be finite and >= 0, got {damping!r}")
        if q0 is not None:
            q0 = np.asarray(q0, dtype=float)
            if q0.shape != (n,):
                raise ValueError(f"q0 has shape {q0.shape} but expected ({n},)")
            if not np.isfinite(q0).all():
                raise ValueError("q0 contains NaN or inf")

        # ---- validate shapes; NaN/inf are found by one norm of the stacked buffer below
        jacs: list[np.ndarray] = []
        errs: list[np.ndarray] = []
        rows: list[int] = []
        own: list[float] | None = None  # per-level dampings, only if some level has its own
        total = 0
        for idx, lev in enumerate(levels):
            J = lev[0]
            e = lev[1]
            if J.__class__ is not _NDARRAY or J.dtype is not _F64:
                J = np.asarray(J, dtype=float)
            if e.__class__ is not _NDARRAY or e.dtype is not _F64:
                e = np.asarray(e, dtype=float)
            sh = J.shape
            if len(sh) != 2 or sh[1] != n or e.shape != sh[:1]:
                _raise_shape(idx, J, e, n)
            if len(lev) > 2 and lev[2] is not None:
                lam = float(lev[2])
                if not (lam >= 0.0 and math.isfinite(lam)):
                    raise LevelError(idx, f"damping must be finite and >= 0, got {lev[2]!r}")
                if own is None:
                    own = [lam0] * idx
                own.append(lam)
            elif own is not None:
                own.append(lam0)
            m = sh[0]
            rows.append(m)
            if m:
                jacs.append(J)
                errs.append(e)
                total += m

        if total == 0:
            return self._nothing_to_solve(len(rows), q0, out)

        lams = own if own is not None else [lam0] * len(rows)
        if total > self._cap:
            self._cap = max(total, 2 * self._cap)
            self._jbuf = np.empty((self._cap, n))
            self._ebuf = np.empty(self._cap)
        jbuf = self._jbuf[:total]
        ebuf = self._ebuf[:total]
        if len(jacs) == 1:
            jbuf[...] = jacs[0]
            ebuf[...] = errs[0]
        else:
            np.concatenate(jacs, out=jbuf)
            np.concatenate(errs, out=ebuf)
        return self.solve_stacked(jbuf, ebuf, tuple(rows), tuple(lams), q0, out)

    def _nothing_to_solve(self, levels: int, q0: np.ndarray | None, out: np.ndarray | None) -> np.ndarray:
        """No row at any level: the solution is q0 (or 0), every level of rank 0, the whole space free."""
        self.ranks = (0,) * levels
        self.nullity = self.n
        self.path = "fast"
        self.lapack_calls = 0
        return _deliver(q0.copy() if q0 is not None else np.zeros(self.n), out, self.n)

    def solve_stacked(
        self,
        J: np.ndarray,
        e: np.ndarray,
        rows: tuple[int, ...],
        lams: tuple[float, ...],
        q0: np.ndarray | None = None,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """The one solve: levels already stacked by the caller (a stack of tasks writes its rows in one buffer).

        ``J`` (sum(rows) x n, C-contiguous float64) and ``e`` hold the levels one after the other, ``rows``
        their sizes (0 allowed), ``lams`` their dampings (finite, >= 0), ``q0`` (shape (n,), finite) as in
        :meth:`solve`; the caller has checked all of that (:meth:`solve` does it for a list of levels). ``e``
        is overwritten, ``J`` is not. The fast path first; rows whose Jacobian row is exactly zero are dropped
        when it cannot certify the stack (remembered for that shape, so the next tick drops them first); then
        the robust path, resumed from the first level the fast path could not certify. Raises LevelError
        naming the first level whose values are not finite.
        """
        n = self.n
        total = J.shape[0]
        if total == 0:
            return self._nothing_to_solve(len(rows), q0, out)
        key = (rows, lams)
        plan = self._plans.get(key)
        if plan is None:
            plan = self._new_plan(key, list(rows), list(lams))
        elif plan.prune_first:  # zero rows last time: drop them before the fast path
            pruned = _without_zero_rows(J, e, rows)
            if pruned is not None:
                return self.solve_stacked(*pruned, lams, q0, out)
            plan.prune_first = False
        native = plan.native
        if native is not None and q0 is None:
            # the compiled fast path, with the norms and the head's copy below (one call): the same answer
            head = self._head(plan.K)
            direct = out is not None and out.shape == (n,) and out.dtype is _F64 and out.flags.c_contiguous and \
                out.flags.writeable
            res = out if direct else np.empty(n)
            self.fast_state = None
            status = self._native(plan, head, native[2], native[1], J, e, head, res, self.rtol, total)
            if status == 0:
                return res if direct else _deliver(res, out, n)
            if status == 2:
                _raise_nonfinite(J, e, rows)
            native = None  # (declined: the Python path, which says where the robust one resumes)
        scale = _dnrm2(J.ravel())
        if not (math.isfinite(scale) and math.isfinite(_dnrm2(e))):
            _raise_nonfinite(J, e, rows)
        if q0 is not None:
            # eq. 8 is affine in qdot: solve for qdot - q0 with edot_i - J_i q0 (one gemv).
            _dgemv(-1.0, J.T, q0, 1.0, e, trans=1, overwrite_y=1)
        head = self._head(plan.K)
        head[...] = J[: plan.K]  # the QR works in place: J stays whole for the robust path
        self.fast_state = None
        lim = self.rtol * scale
        if native is not None:  # the same fast path, compiled: one call (q0 taken out of e above)
            res = np.empty(n)
            if self._native(plan, head, native[0], native[1], J, e, head, res, lim) == 0:
                res += q0
                return _deliver(res, out, n)
            head[...] = J[: plan.K]  # (declined: the Python path again, which says where the robust one resumes)
        try:
            qd = self._solve_fast(plan, head, J, e, lim)
            self.path = "fast"
        except _Decline as why:
            pruned = _without_zero_rows(J, e, rows)
            if pruned is not None:
                # Rows whose Jacobian row is exactly zero (a joint-limit feature's inactive joints) act on
                # nothing: without them the stack is often well-conditioned again and the fast path applies.
                plan.prune_first = True
                qd = self.solve_stacked(*pruned, lams)  # (e is already relative to q0 here)
                if q0 is not None:
                    qd += q0
                return _deliver(qd, out, n)
            self.path = "robust"
            jacs, errs = _levels_of(J, e, rows)
            qd = self._solve_robust(jacs, errs, list(rows), list(lams), None,
                                    why.args[0] if why.args else None)
        if q0 is not None:
            qd += q0
        self.lapack_calls += 2  # the two norms
        return _deliver(qd, out, n)

    def _head(self, K: int) -> np.ndarray:
        """The buffer the fast path factors the head's rows in (K x n, C order)."""
        work = self._work
        if work.shape[0] < K or work.shape[1] != self.n:
            work = self._work = np.empty((max(K, 2 * work.shape[0]), self.n))
        return work[:K]

    def _native(self, plan: _Plan, head: np.ndarray, call: Any, *args: Any) -> int:
        """One call of the compiled kernel: 0 when it solved (the solver then says what the Python fast path would
        say of it), 1 when it declined, 2 when the rows are not finite (`solve_rows`, nothing done)."""
        try:
            status, lu = call(*args)
        except ValueError:  # (arrays the kernel does not read: not C-contiguous float64; the Python path does)
            return 1
        if status != 0:
            return status
        self.path = "fast"
        if plan.K:
            self.head_solve = "lu" if lu else "neumann"
        self.ranks = plan.ranks
        self.nullity = plan.nullity
        self.lapack_calls = plan.calls + 2
        self.fast_state = (plan, head.T, plan.tau, plan.rinv)
        return 0

    def _new_plan(self, key: tuple, rows: list[int], lams: list[float]) -> _Plan:
        if len(self._plans) > 64:
            self._plans.clear()
        kernel = compiled.hierarchy_fast() if self.compiled else None
        plan = self._plans[key] = _Plan(self.n, rows, lams, self.drop, kernel)
        return plan

    # ------------------------------------------------------------------ fast path
    def _solve_fast(self, p: _Plan, head: np.ndarray, jbuf: np.ndarray, ebuf: np.ndarray,
                    lim: float) -> np.ndarray:
        """One QR of the head levels, a block forward substitution, a Cholesky for the next level.

        Every rank decision is certified with a margin: a level is accepted only if a rigorous lower
        bound of its smallest singular value exceeds FAST_MARGIN * its threshold (``lim`` is
        RTOL * ||J_stack||_F >= RTOL * ||J_i||_F; ``head``: a copy of the head rows of ``jbuf``, factored in
        place). Raises _Decline otherwise, with where the robust
        path can resume when the levels above the doubtful one are certified.
        """
        K = p.K
        calls = 0
        v = self._v
        qr = tau = y = None
        if K:
            # Householder QR of J_head^T, in place in the stacking buffer (n x K, Fortran order).
            qr, tau, _, info = _dgeqrf(head.T, overwrite_a=1)
            # (R^T + E) y = edot_head with E = blockdiag(lambda_i^2 R_ii^{-1}). One triangular inverse R^{-1}
            # gives the certificates (its diagonal blocks are the R_ii^{-1}) and the solution: with
            # F = R^{-T} E, y = (I + F)^{-1} R^{-T} edot, and ||F|| <= rho = lambda_max^2 ||R^{-1}||_F^2, so
            # y = (I - F) R^{-T} edot leaves an error <= rho^2 / (1 - rho) |y|: rounding when rho <= NEUMANN_RHO.
            tri, _, rup, dmat = p.masks
            rblk = qr[:K, :K]
            rinv = np.multiply(rblk, p.tri_f, out=p.rinv)  # R, without the reflectors below the diagonal
            rinv, info = _dtrtri(rinv, overwrite_c=1)
            nrm = _dnrm2(rinv.T.ravel()) if info == 0 else math.inf
            # sigma_min(R_ii) >= 1 / ||R_ii^{-1}||_F >= 1 / ||R^{-1}||_F, for every level
            if not nrm * FAST_MARGIN * max(lim, p.dthr_max) < 1.0:
                f = self._first_weak_level(p, rinv, lim, info)
                if f >= 0:
                    raise _Decline(self._resume_at(p, f, qr, tau, ebuf, calls + 3))
                # (every block passed on its own: the bound through the whole inverse was loose)
            calls += 5
            e = ebuf[:K]
            # (the products by scipy's BLAS, as the compiled kernel makes them: the two paths agree to the bit)
            y = _dgemv(1.0, rinv, e, trans=1)  # R^{-T} edot
            ey = _dgemv(1.0, np.multiply(rinv, p.lam_bd, out=dmat), y)  # E R^{-T} edot
            if p.lam2max * nrm * nrm <= NEUMANN_RHO:
                y = _dgemv(-1.0, rinv, ey, 1.0, y, trans=1, overwrite_y=1)
                self.head_solve = "neumann"
                calls += 1
            else:  # the damping is not small against every singular value: one LU of R^T + E
                np.multiply(rblk, tri, out=rup)
                dmat += rup.T
                _, _, y, info = _dgesv(dmat, e, overwrite_a=1)
                self.head_solve = "lu"
                calls += 1
                if info != 0:
                    raise _Decline
        if p.x >= 0:
            # The first level that does not fit: damped least squares in the r coordinates left. One
            # application of the reflectors to [[y, 0], [0, I_r]] gives qdot_head = Q [y; 0] and the
            # null-space basis Z = Q [0; I_r]; then B^T = J_x Z and b = edot_x - J_x qdot_head.
            m = p.x_rows
            lam = p.lam_x
            b = ebuf[K : K + m]
            jx = jbuf[K : K + m]
            if K:
                w = p.work
                w[...] = p.basis
                w[:K, 0] = y
                w, _, info = _dormqr("L", "N", qr, tau, w, p.basis.shape[1], overwrite_c=1)
                qh = w[:, 0]
                z = w[:, 1:]
                bt = _dgemm(1.0, jx.T, z, trans_a=1)  # (m x r, Fortran order)
                b = _dgemv(-1.0, jx.T, qh, 1.0, b, trans=1)
                calls += 3
                # G = B B^T + lambda^2 I (upper triangle; the lower one stays 0) in one syrk on lambda^2 I
                g = _dsyrk(1.0, bt, beta=1.0, c=p.eye, trans=1)
                yr = _dgemv(1.0, bt, b, trans=1)  # the right-hand side B b
            else:  # (B^T = J_x, the whole space)
                g = _dsyrk(1.0, jx.T, beta=1.0, c=p.eye)
                yr = _dgemv(1.0, jx.T, b)
            ufac, yr, info = _dposv(g, yr, overwrite_a=1, overwrite_b=1)
            trace = _dnrm2(ufac.T.ravel()) ** 2  # ||U||_F^2 = trace(G) >= lambda_max(G)
            uinv, info2 = _dtrtri(ufac, overwrite_c=1)
            calls += 6
            # lambda_min(G) >= 1 / ||U^{-1}||_F^2; B has full rank with margin and G is well conditioned
            lmin = 1.0 / _dnrm2(uinv.T.ravel()) ** 2 if info == 0 and info2 == 0 else 0.0
            sthr = FAST_MARGIN * max(lim, self.drop * lam)
            if not (lmin >= GRAM_RCOND * trace and lmin >= 2.0 * lam * lam + sthr * sthr):
                raise _Decline(self._resume_state(p, qr, tau, y, K, p.x, calls))
            if K:
                qd = _dgemv(1.0, z, yr, 1.0, qh)  # qdot = qdot_head + Z y_r
                calls += 1
            else:
                qd = yr
        elif K:
            v[:K] = y
            v[K:] = 0.0
            qd, _, info = _dormqr("L", "N", qr, tau, v, 1)
            calls += 1
        else:
            qd = v.copy()
        self.ranks = p.ranks
        self.nullity = p.nullity
        self.lapack_calls = calls
        self.fast_state = (p, qr, tau, p.rinv)
        return qd

    def _first_weak_level(self, p: _Plan, rinv: np.ndarray, lim: float, info: int) -> int:
        """Index (in the head) of the first level whose sigma_min bound 1 / ||R_ii^{-1}||_F fails (R^{-1}
        given), -1 if none does."""
        if info != 0:
            return 0  # an exact zero on the diagonal: nothing of the inverse can be trusted
        for f, (r0, r1, dthr) in enumerate(p.bounds):
            if not np.linalg.norm(rinv[r0:r1, r0:r1]) * FAST_MARGIN * max(lim, dthr) < 1.0:
                return f
        return -1

    def _resume_at(
        self, p: _Plan, f: int, qr: np.ndarray, tau: np.ndarray, ebuf: np.ndarray, calls: int
    ) -> tuple[int, np.ndarray, np.ndarray, tuple[int, ...], int] | None:
        """Resume state at head level f: the levels above it solved by the prefix of the QR."""
        k = p.bounds[f][0]
        if k == 0:
            return None
        y, c = self._head_solve(p, qr, ebuf, k)
        return self._resume_state(p, qr, tau, y, k, p.head[f], calls + c)

    def _head_solve(self, p: _Plan, qr: np.ndarray, ebuf: np.ndarray, k: int) -> tuple[np.ndarray, int]:
        """Coordinates y of the first k head rows (whole levels): the damped forward substitution."""
        tri, bds, rup, dmat = (a[:k, :k] for a in p.masks)
        rblk = qr[:k, :k]
        np.multiply(rblk, tri, out=rup)
        np.multiply(rblk, bds, out=dmat)
        dinv, info = _dtrtri(dmat)
        if info != 0:
            raise _Decline
        dinv += rup.T
        _, _, y, info = _dgesv(dinv, ebuf[:k])
        if info != 0:
            raise _Decline
        return y, 2

    def _resume_state(
        self,
        p: _Plan,
        qr: np.ndarray | None,
        tau: np.ndarray | None,
        y: np.ndarray | None,
        k: int,
        level: int,
        calls: int,
    ) -> tuple[int, np.ndarray, np.ndarray, tuple[int, ...], int]:
        """The first k head coordinates as a start for the robust path: (level, Z, qdot, ranks, calls)."""
        n = self.n
        ranks = [0] * len(p.ranks)
        for i in p.head:
            if i == level:
                break
            ranks[i] = p.ranks[i]
        if not k:
            return level, np.eye(n, order="F"), np.zeros(n), tuple(ranks), calls
        assert qr is not None and tau is not None and y is not None
        e = np.zeros((n, n - k), order="F")
        e[k:] = np.eye(n - k)
        z, _, info = _dormqr("L", "N", qr[:, :k], tau[:k], e, n - k, overwrite_c=1)
        v = np.zeros(n)
        v[:k] = y
        qd, _, info = _dormqr("L", "N", qr[:, :k], tau[:k], v, 1, overwrite_c=1)
        return level, z, qd, tuple(ranks), calls + 2

    def _threshold(self, J: np.ndarray, lam: float) -> float:
        """Singular values of level J (damping lam) at or below this are treated as zeros."""
        return max(self.rtol * _dnrm2(J.ravel()), self.drop * lam)

    # ------------------------------------------------------------------ robust path
    def _solve_robust(
        self,
        jacs: list[np.ndarray],
        errs: list[np.ndarray],
        rows: list[int],
        lams: list[float],
        q0: np.ndarray | None,
        resume: tuple[int, np.ndarray, np.ndarray, tuple[int, ...], int] | None = None,
    ) -> np.ndarray:
        """Level-by-level recursion with an explicit null-space basis and pivoted QR.

        ``resume`` = (level index, Z, qdot without q0, ranks so far, calls so far) continues a
        fast-path solve whose head levels were fine, from the level that was not.
        """
        n = self.n
        where = [i for i, m in enumerate(rows) if m]
        lams = [lams[i] for i in where]
        if resume is None:
            start, z, qd, ranks, calls = 0, np.eye(n, order="F"), np.zeros(n), [0] * len(rows), 0
        else:
            start, z, qd, done, calls = resume
            start = where.index(start)
            ranks = list(done)
        r = z.shape[1]
        if q0 is not None:
            qd += q0
        last = len(jacs) - 1
        for li in range(start, len(jacs)):
            J = jacs[li]
            if r == 0:
                break  # the null space is empty: lower levels cannot act
            m = J.shape[0]
            a = J @ z  # m x r in C order, so a.T is r x m in Fortran order
            b = errs[li] - J @ qd
            qr, jpvt, tau, _, info = _dgeqp3(a.T, overwrite_a=1)
            calls += 1
            p = min(r, m)
            above = np.abs(qr.diagonal()[:p]) > self._threshold(J, lams[li])
            k = p if above.all() else int(np.argmin(above))
            if k == 0:
                continue
            # damped least squares min ||R_k^T w - P^T b||^2 + lam^2 ||w||^2 by a stacked QR
            s = np.zeros((m + k, k + 1), order="F")
            np.multiply(qr[:k, :].T, _tril_mask(m, k), out=s[:m, :k])
            s[:m, k] = b[jpvt - 1]
            s.ravel(order="F")[m : m + k * (m + k + 1) : m + k + 1] = lams[li]  # s[m + j, j]
            sq, _, _, info = _dgeqrf(s, overwrite_a=1)
            w, info = _dtrtrs(sq[:k, :k], sq[:k, k])
            calls += 2
            if li == last or k == r:
                # no level below can use a null space: map w back without updating Z
                wq = np.zeros(r)
                wq[:k] = w
                wq, _, info = _dormqr("L", "N", qr[:, :p], tau[:p], wq, 1)
                qd += z @ wq
                calls += 1
                r -= k
                ranks[where[li]] = k
                break
            # Z Q: its first k columns span the part of the null space this level uses
            zq, _, info = _dormqr("R", "N", qr[:, :p], tau[:p], z, max(1, n), overwrite_c=1)
            calls += 1
            qd += zq[:, :k] @ w
            z = zq[:, k:]
            r -= k
            ranks[where[li]] = k
        self.ranks = tuple(ranks)
        self.nullity = r
        self.lapack_calls = calls
        return qd


_TRIL: dict[tuple[int, int], np.ndarray] = {}


def _without_zero_rows(
    J: np.ndarray, e: np.ndarray, rows: tuple[int, ...]
) -> tuple[np.ndarray, np.ndarray, tuple[int, ...]] | None:
    """The stack with its all-zero Jacobian rows removed (J, e, rows per level), or None when there is none."""
    keep = J.any(axis=1)
    if keep.all():
        return None
    counts = []
    r0 = 0
    for m in rows:
        counts.append(int(np.count_nonzero(keep[r0 : r0 + m])))
        r0 += m
    return np.ascontiguousarray(J[keep]), e[keep], tuple(counts)


def _levels_of(J: np.ndarray, e: np.ndarray, rows: tuple[int, ...]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """The non-empty levels of a stacked buffer, as views."""
    jacs: list[np.ndarray] = []
    errs: list[np.ndarray] = []
    r0 = 0
    for m in rows:
        if m:
            jacs.append(J[r0 : r0 + m])
            errs.append(e[r0 : r0 + m])
        r0 += m
    return jacs, errs


def _tril_mask(m: int, k: int) -> np.ndarray:
    """Cached m x k lower-trapezoidal mask of ones (the transpose of an upper-trapezoidal R)."""
    got = _TRIL.get((m, k))
    if got is None:
        if len(_TRIL) > 256:
            _TRIL.clear()
        got = _TRIL[(m, k)] = np.tril(np.ones((m, k)))
    return got


def _raise_shape(idx: int, J: np.ndarray, e: np.ndarray, n: int) -> None:
    """Raise the LevelError for a level whose jacobian or task vector has the wrong shape."""
    if J.ndim == 2 and J.shape[1] == n:
        m = J.shape[0]
        raise LevelError(idx, f"task vector has shape {e.shape} but the jacobian has {m} rows "
                              f"(expected shape ({m},))")
    shape = "x".join(str(s) for s in J.shape) if J.ndim else "a scalar"
    m = e.shape[0] if e.ndim == 1 else (J.shape[0] if J.ndim else 1)  # the rows the task vector asks for
    raise LevelError(idx, f"jacobian is {shape} but expected {m} rows x {n} columns")


def _raise_nonfinite(J: np.ndarray, e: np.ndarray, rows: tuple[int, ...]) -> None:
    """Raise the LevelError naming the first level whose jacobian or task vector is not finite."""
    r0 = 0
    for idx, m in enumerate(rows):
        if m:
            if not np.isfinite(J[r0 : r0 + m]).all():
                raise LevelError(idx, "jacobian contains NaN or inf")
            if not np.isfinite(e[r0 : r0 + m]).all():
                raise LevelError(idx, "task vector contains NaN or inf")
        r0 += m
    raise ValueError("the stacked jacobians or task vectors overflow (values too large)")


def _deliver(res: np.ndarray, out: np.ndarray | None, n: int) -> np.ndarray:
    """Copy the result into ``out`` when given (checking its shape), else return it (a fresh array)."""
    if out is None:
        return res
    if out.shape != (n,):
        raise ValueError(f"out has shape {out.shape} but expected ({n},)")
    out[...] = res
    return out


def solve_hierarchy(
    levels: Sequence[Level],
    n: int,
    damping: float = 1e-6,
    q0: np.ndarray | None = None,
) -> np.ndarray:
    """Return qdot of eq. 8-9 for ``levels`` (by decreasing priority) on ``n`` dofs.

    Convenience wrapper around a :class:`HierarchySolver` kept per thread and per n (so that its
    workspace and cached plans are reused); a controller should rather own its solver.
    """
    solvers = getattr(_LOCAL, "solvers", None)
    if solvers is None:
        solvers = _LOCAL.solvers = {}
    solver = solvers.get(n)
    if solver is None:
        solver = solvers[n] = HierarchySolver(n)
    return solver.solve(levels, damping, q0)
