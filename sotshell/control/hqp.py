r"""A hierarchy of equalities and inequalities (HQP): strict priorities, every level with bounds.

The problem
-----------
Levels k = 1..p by decreasing priority, each a block of rows ``lo_k <= J_k qdot <= hi_k`` (an equality when
``lo == hi``, a side open when it is -inf / +inf). The slack of a row is its distance to its interval,
``w_i = J_i qdot - clip(J_i qdot, lo_i, hi_i)``. The solution is lexicographic (Kanoun et al. 2011, Escande,
Mansard and Wieber 2014): level k minimises ``1/2 |w_k|^2 (+ damping)`` over the qdot that keep every level
above at its optimum. The optimal slack of a level is unique, so "at its optimum" means: the rows of the
levels above that ended with a non-zero slack (the equalities, the violated bounds) are fixed at the value
they reached, and those that ended inside their interval stay constraints ``lo <= J_i qdot <= hi`` for
every level below. A lower level therefore never degrades what a higher one achieved, equalities or bounds.

Two ways to the same answer
---------------------------
*The cascade* (`_cascade`, always correct): level by level, in the coordinates u of the null space Z of the
rows fixed so far (qdot = x + Z u), a primal active-set method on the level's piecewise-quadratic cost
with the inequality rows of the levels above as hard constraints. Each iteration: the damped least-squares
step of the current piece in the null space of the hard rows at a bound (one SVD of a small matrix),
a ratio test that stops at the first hard row hitting a bound (it joins the working set) or the first
row of the level crossing its interval's bound (it enters or leaves the least squares); at a full step
the multipliers of the working set (one least squares), and the row of wrong sign leaves. The damping is
today's: ``lambda^2 |u|^2`` on the level's own displacement, as in `HierarchySolver`.

*The fast path* (`_guess`, each tick when a recent active set is still right, the usual case of a
controller): the active set of a solve says, for every row, whether it is inside its interval, in the least
squares at one of its bounds (a violated bound, an equality) or held at a bound for some levels below. With
it the HQP is an equality-only hierarchy, solved by `HierarchySolver` (the equality solver of the stack) in
`_segments`: the rows held from level a are an undamped level just before level a's least-squares rows,
and where a hold ends (level b) a new hierarchy (a *segment*) starts with every row fixed so far (one
undamped level) -- usually one or two `HierarchySolver` calls. The guess is accepted only if it is the
cascade's answer: the rows inside are within their bounds, the violated ones still violated (same side),
and the multipliers of the held rows at every level below have the right sign (the lexicographic optimality
conditions of soth), read off the QR that `HierarchySolver` made (`fast_state`): no least squares of their
own. Where that QR cannot say (its robust path, rows not independent) the levels are solved one by one
(`_levels_slow`, SVDs and a non-negative least squares). The active sets of the last HISTORY ticks are
tried, the one that was right last time first (a controller chattering between two active sets, as
talos-limits does, finds its set two ticks back); then the likeliest one amended where it proved wrong
(the rows out of their interval held, the held rows of a wrong multiplier at a level moved to their other bound
or let go, all of them at once);
otherwise the cascade runs, resumed from the first level found wrong when it can, and its active set is
kept for the next ticks (`reset_aset` forgets them, as sot-dyninv's `resetAset`).

An equality-only hierarchy never comes here: the stack solves it with `HierarchySolver` as before.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from scipy.linalg.blas import dgemm as _dgemm
from scipy.linalg.blas import dgemv as _dgemv
from scipy.linalg.blas import dsyrk as _dsyrk
from scipy.linalg.lapack import dgecon as _dgecon
from scipy.linalg.lapack import dgesdd as _dgesdd
from scipy.linalg.lapack import dgetrf as _dgetrf
from scipy.linalg.lapack import dgetrs as _dgetrs
from scipy.linalg.lapack import dlange as _dlange
from scipy.linalg.lapack import dormqr as _dormqr

from . import compiled
from .solver import HierarchySolver, LevelError

__all__ = ["HQPSolver", "INSIDE", "VIOL_LO", "VIOL_HI", "HELD_LO", "HELD_HI", "EQUALITY", "slacks"]

INSIDE, VIOL_HI, VIOL_LO, HELD_HI, HELD_LO, EQUALITY = 0, 1, -1, 2, -2, 3
"""Row states of the active set: inside its interval; in the least squares at its upper / lower bound
(violated); held at its upper / lower bound for the levels below; an equality row."""

FEAS_TOL = 1e-10
"""A row within this of its interval is inside (the cascade's feasibility tolerance)."""
SIGN_TOL = 1e-9
"""A multiplier of the wrong sign by less than this (relative to the gradient) is taken as zero."""
ENGINES = ("exact", "daqp", "hybrid")
"""The engines of `HQPSolver`: this module's (exact: the cascade and its warm start), DAQP's hierarchical QP, or the
two (hybrid: the warm start, and DAQP where it fails, its answer seeding the next ticks' warm start)."""
HYBRID_RECENT = 2
"""The hybrid engine's guesses of the last ticks' active sets (the one right last time, then one more) before DAQP
answers: no amended set (stop 47: on talos-limits and reach-far a guess that fails costs 50-700 us, DAQP 140-330,
and the sets after the second were right on 1-2 % of the ticks; three sets and an amended one made a failing tick
4-6 guesses, 1-2 ms). The exact engine tries them all (`HISTORY`) and amends (`MAX_GUESSES`)."""
HYBRID_RETRY_GUESSES = 2
"""The hybrid engine's guesses on the tick after a back-off: the set read off the last DAQP answer, then that set
amended where it proved wrong. (One until stop 47: on talos-limits the set read off DAQP's answer was wrong by a
row on every retry, and the engine backed off for the whole run once its active set had changed.)"""
HYBRID_BACKOFF = 255
"""The most ticks the hybrid engine leaves to DAQP alone after the active sets read off its answers proved wrong
(1, 3, 7, ... after 1, 2, 3, ... such ticks without `HYBRID_CALM` fast ones between): a stack whose active set
changes every tick costs DAQP's time, not the failed guesses'. The tick after a back-off guesses from the set read
off the last DAQP answer (`HYBRID_RETRY_GUESSES`); wrong, it backs off again at once, for longer. (31 until stop 44:
reach-far's retries failed, 1.5 ms each, 45 us a tick.)"""
HYBRID_CHURN = 2
"""Ticks in a row whose warm start failed while the set read off DAQP's answer was right (the active set moving on
every tick: a hand reaching through the joint limits) after which the hybrid engine backs off too. (Not counted
until stop 47: talos-limits' first 130 ticks cost 1-1.2 ms each, its guesses failing on every one.)"""
HYBRID_CALM = 16
"""Fast ticks in a row after which the hybrid engine's next back-off is one step shorter (2 ** k - 1 ticks, k one
less). (Until stop 47 one right retry made it one tick again: reach-far's moving target, right for a few ticks and
wrong again, failed 4-6 guesses every 3-10 ticks, its p99 tick 2-3 x DAQP's; a reset after 50 fast ticks instead
kept a long back-off after talos-limits' first 130 ticks for isolated failures later.)"""
SEED_TOL = 1e-7
"""`_seeded`: a row of DAQP's answer within this of a bound (relative to 1 + its value) is at it."""
DAQP_INF = 1e30
DAQP_SOFT = 8
DAQP_ACTIVE, DAQP_LOWER = 1, 2
"""DAQP's sense bits: a row in the starting working set, and at its lower bound (a negative multiplier)."""
UNMET_TOL = 1e-5
"""A level of DAQP's answer is unmet when a row is further than this from its interval (relative to 1 + its value):
ten times DAQP's primal tolerance, below which the metric DAQP measures a least squares in changes nothing."""
TURN_RELEASE = 100
"""A level turned to rows of one norm, or given slack variables, goes back to its own rows after it has been met this
many solves in a row."""
EVEN_RECHECK = 50
"""An unmet level found with rows of one norm (nothing to turn) is looked at again after this many solves."""
MAX_GUESSES = 10
"""Guesses of the active set per solve (the last one, then amended) before the search from scratch. (talos-limits:
20 would leave 9 of 300 steady ticks to the search instead of 21, the mean tick 1.0 ms instead of 1.7, but the
amended sets accepted after the 10th guess in ticks 86-101 leave the feet 1.6e-10 off, 2e-9 from the cascade's
answer: kept at 10.)"""
SQUARE_RCOND = 1e-8
"""`_segments` solves n fixed rows by an LU when its condition estimate is above this, else by HierarchySolver."""
HISTORY = 3
"""Active sets of the last ticks tried as they were before the last one is amended."""
RTOL = 1e-10
"""Relative rank tolerance of the least squares and of the null-space updates."""

_DECLINE = object()
"""`_segments` cannot decide (the slow path `_levels_slow` does)."""
_PASS = object()
"""`_fused_checks`: the checks pass."""
_NO_ROWS = np.zeros(0, dtype=int)
_NO_ROWS.flags.writeable = False
_add_reduce = np.add.reduce  # (the ufuncs' reduce: what the arrays' sum / min / max / any call, less the wrappers)
_minimum_reduce = np.minimum.reduce
_maximum_reduce = np.maximum.reduce

Bounded = tuple[np.ndarray, np.ndarray, np.ndarray] | tuple[np.ndarray, np.ndarray, np.ndarray, float]


def slacks(J: np.ndarray, lo: np.ndarray, hi: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The slack of every row: its distance to its interval, signed (positive above hi, negative below lo)."""
    v = J @ x
    return v - np.clip(v, lo, hi)


class HQPSolver:
    """Solve a strict hierarchy of bounded rows ``lo_k <= J_k qdot <= hi_k`` on ``n`` degrees of freedom.

    One per controller: it keeps the active set of the last solve for the next (`reset_aset` forgets it).
    After a solve, ``path`` ("fast": the last active set was right; "cascade": it was searched),
    ``iterations`` (active-set iterations of the cascade), ``states`` (one code per row, see INSIDE ..
    EQUALITY) describe it.
    """

    def __init__(self, n: int, rtol: float = RTOL, engine: str = "exact") -> None:
        if int(n) != n or n < 1:
            raise ValueError(f"n must be a positive integer, got {n!r}")
        if engine not in ENGINES:
            raise ValueError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
        self.engine = engine
        #: DAQP starts from the last solve's working set (`_DaqpLayout.warm_sense`); off, every solve from scratch
        self.warm = True
        #: a level of equalities DAQP's answer does not meet is solved again with its rows turned to rows of one norm
        #: (`_DaqpLayout.turn`), and so while it stays unmet: DAQP measures a least squares in rows of unit norm, the
        #: hierarchy as it is; off, DAQP's own metric (the levels it can meet are the same)
        self.turn_levels = True
        self._daqp_layout: _DaqpLayout | None = None
        self._daqp_solver: HQPSolver | None = None  # engine="hybrid": DAQP where the warm start fails
        self._backoffs = 0  # hybrid: back-offs in a row (the next lasts 2 ** this - 1 ticks, HYBRID_BACKOFF at most)
        self._daqp_only = 0  # hybrid: the ticks DAQP answers alone before the warm start is tried again
        self._retry = False  # hybrid: this tick follows a back-off (`HYBRID_RETRY_GUESSES`, then DAQP without a check)
        self._calm = 0  # hybrid: fast ticks in a row since the last failure or shortening (`HYBRID_CALM`)
        self._churns = 0  # hybrid: ticks in a row whose warm start failed and the set read off DAQP's answer was right
        # whether a guess may take the slow path where the fast checks cannot decide (the hybrid engine: its first
        # guess of a tick, the set right last time, and the set read off DAQP's answer; its others ask DAQP instead,
        # whose answer costs less than the level-by-level path)
        self._slow_ok = True
        self._daqp = None  # the daqp module (imported here for the engines that call it)
        # The solver's own libraries, loaded when it is made rather than in the middle of a run: scipy.optimize (its
        # nnls, which the checks of a held row's multipliers reach the first time a level has no freedom left)
        # takes 0.15-0.5 s to import, and a reach-far run stalled 130-146 ms on the tick that first needed it
        import scipy.optimize  # noqa: F401

        if engine != "exact":
            import daqp  # (75 ms)

            self._daqp = daqp
        self._abs = np.empty((0, 0))  # `_solve_daqp`'s |J|, ones and row sums (kept while J's shape is)
        self._ones = np.empty(0)
        self._rsum = np.empty(0)
        self._last: tuple | None = None
        self.n = int(n)
        self.rtol = float(rtol)
        self.eq_solver = HierarchySolver(self.n)
        self.states: np.ndarray = np.zeros(0, dtype=np.int8)
        self._layout: tuple[int, ...] | None = None
        self.path = "cascade"
        self.iterations = 0
        self.debug = False  # one solve's trace is kept in `trace` (sot-dyninv's debugOnce)
        self.trace: list[str] = []
        self.why = ""  # why the last warm start was rejected
        self.guesses = 0  # active sets tried by the last solve before it found the answer (or searched)
        self._fix: tuple[np.ndarray, object] = (np.zeros(0, dtype=int), INSIDE)
        self._resume: tuple | None = None  # where the search goes on when the fast path found the levels above
        # the rows held at a bound: row -> [(side, first level held for, first level not held for), ...]
        self.holds: dict[int, list[list[int]]] = {}
        # the last HISTORY (states, holds, the segments of `_seg_layout` for them)
        self._hist: list[tuple[np.ndarray, dict[int, list[list[int]]], dict]] = []
        self._lag = 1  # the active set that was right last time: that of `_lag` ticks back
        self._base: tuple | None = None  # the active set `_recent` tried first
        self._base_after: tuple | None = None  # what `_recent`'s guess of it found wrong: (states, holds, the fixes)
        self._level: tuple | None = None  # (rows, the level of each row)
        self._x1_why = ""  # why `_fused_x1` declined
        self._fused_c = np.zeros((0, 2))  # `_fused_checks`' [[1, 0], [c0, N]]
        self._lohi = np.empty(0)  # the bounds stacked (lo, hi): `_segments` takes each row's target from it
        self._seg_cache: dict | None = None  # `_seg_layout`'s segments of the active set tried
        self.want_resume = True  # a rejected warm start says where the search resumes (`_levels_slow`)
        self._dual_reject = False
        self._fix_dual: tuple[list[int], int] | None = None  # (rows, level): held rows found wrong there
        self._flipped: set[int] = set()  # rows `_amend` moved to their other bound in this solve
        self.levels_path = ""  # how the last warm start with held rows solved its levels

    # ------------------------------------------------------------------ public API
    def reset_aset(self) -> None:
        """Forget the active set: the next solve searches it from scratch (sot-dyninv's `resetAset`)."""
        self._layout = None
        self.states = np.zeros(0, dtype=np.int8)
        if self._daqp_layout is not None:
            self._daqp_layout.lam = None
        if self._daqp_solver is not None:
            self._daqp_solver.reset_aset()
        self._backoffs = self._daqp_only = self._calm = self._churns = 0
        self._retry = False

    def solve_levels(self, levels: Sequence[Bounded], damping: float = 1e-6,
                     q0: np.ndarray | None = None) -> np.ndarray:
        """qdot for ``levels`` = [(J_1, lo_1, hi_1), ...] top first (a fourth item: the level's damping)."""
        n = self.n
        js, los, his, rows, lams = [], [], [], [], []
        for k, lev in enumerate(levels):
            J = np.asarray(lev[0], dtype=float)
            lo = np.asarray(lev[1], dtype=float).reshape(-1)
            hi = np.asarray(lev[2], dtype=float).reshape(-1)
            if J.ndim != 2 or J.shape[1] != n:
                raise LevelError(k, f"jacobian of shape {J.shape}, expected (m, {n})")
            if lo.shape != (J.shape[0],) or hi.shape != (J.shape[0],):
                raise LevelError(k, f"bounds of sizes {lo.size}, {hi.size} for {J.shape[0]} rows")
            js.append(J)
            los.append(lo)
            his.append(hi)
            rows.append(J.shape[0])
            lams.append(float(lev[3]) if len(lev) > 3 else float(damping))
        if not js:
            return np.zeros(n) if q0 is None else np.array(q0, dtype=float)
        return self.solve(np.concatenate(js), np.concatenate(los), np.concatenate(his), tuple(rows),
                          tuple(lams), q0)

    def solve(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
              lams: tuple[float, ...], q0: np.ndarray | None = None,
              out: np.ndarray | None = None) -> np.ndarray:
        """The one solve: the levels stacked (``J``: sum(rows) x n; ``lo``, ``hi``: its bounds, -inf / +inf
        for an open side, ``lo == hi`` for an equality), ``rows`` the sizes of the levels top first, ``lams``
        their dampings. ``q0``: the motion the hierarchy starts from (default 0). Raises LevelError naming a
        level whose values are not finite or whose bounds cross (lo > hi)."""
        n = self.n
        total = J.shape[0]
        if J.shape != (total, n) or lo.shape != (total,) or hi.shape != (total,) or sum(rows) != total:
            raise ValueError(f"stacked rows of shapes {J.shape}, {lo.shape}, {hi.shape} for levels {rows} "
                             f"on {n} degrees of freedom")
        if self.engine == "daqp":
            qd = self._solve_daqp(J, lo, hi, rows, q0)  # (it checks the rows as `_check` does, and more cheaply)
            if qd is not None:
                self.debug = False
                if out is not None:
                    out[...] = qd
                    return out
                return qd
        elif self._daqp_only > 0 and self._layout == rows and self.states.shape == (total,):
            return self._backing_off(J, lo, hi, rows, lams, q0, out)  # (engine="hybrid"; DAQP checks the rows)
        else:
            self._check(J, lo, hi, rows)
        x0 = np.zeros(n) if q0 is None else np.array(q0, dtype=float)
        level = self._level_of(rows)
        if self._layout != rows or self.states.shape != (total,):
            self._layout = None
        qd = None
        self.guesses = 0
        self._resume = None
        self._base_after = None
        hybrid = self.engine == "hybrid"
        if self._layout is None:
            self._hist.clear()
        elif len(self._hist) > 1:
            # the active sets of the last ticks as they were, the one that was right last time first (a controller
            # that chatters between two active sets, one tick each, finds its set two ticks back)
            qd = self._recent(J, lo, hi, rows, lams, level, x0)
        if self._layout is not None and qd is None:
            # the last active set, amended a few times where it proved wrong (rows leaving their interval are
            # held, violated rows back inside released, ...), before the search from scratch
            # (first by the fast checks only, a held row of a wrong multiplier let go at that level; then as
            # before, with the slow checks, which say where the search resumes)
            base = self._base if self._base is not None else (self.states, self.holds)
            self._base = None
            # (hybrid: no search after, so no slow pass to say where it resumes; after `_recent`, no amended set)
            tries = (HYBRID_RETRY_GUESSES if self._retry else 1) if hybrid else MAX_GUESSES
            for slow in (False,) if hybrid else (False, True):
                self._resume = None
                self._flipped: set[int] = set()
                self.want_resume = slow
                after = None if slow else self._base_after
                if after is not None:
                    # `_recent` tried the base as it was: its verdict amended, not made again (the same guess)
                    self.states, self.holds, self._fix, self._fix_dual = after[0].copy(), after[1], after[2], after[3]
                    n_try = tries - 1 if tries > 1 and self._amend() else 0
                else:
                    self.states = base[0].copy()
                    self.holds = base[1]
                    n_try = 1 if slow else tries
                for _ in range(n_try):
                    # (the slow pass: where the search resumes)
                    self.guesses += 1
                    self._slow_ok = not hybrid or self.guesses == 1
                    qd = self._guess(J, lo, hi, rows, lams, level, x0)
                    if qd is not None or self._resume is not None or not self._amend():
                        break
                self.want_resume = True
                if qd is not None:
                    break
        self._slow_ok = True
        if qd is None and hybrid:
            qd = self._from_daqp(J, lo, hi, rows, lams, level, x0, q0, check=not self._retry)
            self._layout = rows
        elif qd is None:
            start, self._resume = self._resume, None
            qd = self._cascade(J, lo, hi, rows, lams, level, x0, start)
            self.path = "cascade" if start is None else f"resumed at level {start[0] + 1}"
            self._layout = rows
        else:
            self.path = "fast"
            self.iterations = 0
            self._churns = 0
            self._calm += 1
            if self._calm >= HYBRID_CALM:  # (calm: the next back-off one step shorter)
                self._calm = 0
                self._backoffs = max(0, self._backoffs - 1)
        if self.path != "fast":
            self._calm = 0
        self._retry = False
        cache = self._seg_cache if self._seg_cache is not None and self.path == "fast" else {}
        self._seg_cache = None
        self._hist.append((self.states.copy(), self.holds, cache))
        if len(self._hist) > HISTORY:
            del self._hist[0]
        self.debug = False
        if out is not None:
            out[...] = qd
            return out
        return qd

    def _level_of(self, rows: tuple[int, ...]) -> np.ndarray:
        """The level of each stacked row for levels of sizes `rows` (kept while the sizes are)."""
        lv = self._level
        if lv is None or lv[0] != rows:
            lv = self._level = (rows, np.repeat(np.arange(len(rows)), rows))
        return lv[1]

    # ------------------------------------------------------------------ the hybrid engine's fallback
    def _backing_off(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
                     lams: tuple[float, ...], q0: np.ndarray | None, out: np.ndarray | None) -> np.ndarray:
        """engine="hybrid" while it backs off (the active sets read off DAQP's answers were wrong lately): DAQP alone,
        the warm start tried again after `_daqp_only` ticks."""
        self._daqp_only -= 1
        self.guesses = 0
        qd = self._daqp_solver.solve(J, lo, hi, rows, lams, q0)
        self.iterations = self._daqp_solver.iterations
        self.path = "daqp, backing off"
        if self._daqp_only == 0:
            # the next tick tries again, from the active set read off this tick's answer (the sets of the ticks
            # before the back-off are up to 255 ticks old), once (`_retry`)
            self.states, self.holds = _seeded(J, lo, hi, self._level_of(rows), len(rows), qd)
            self._hist.clear()
            self._retry = True
        if out is not None:
            out[...] = qd
            return out
        return qd

    def _from_daqp(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
                   lams: tuple[float, ...], level: np.ndarray, x0: np.ndarray,
                   q0: np.ndarray | None, check: bool = True) -> np.ndarray:
        """engine="hybrid", where the warm start found no answer: DAQP's hierarchical QP solves this tick (a
        tenth of the search's time), and the active set is read off its answer (`_seeded`) for the next ticks.
        That set is tried at once on this tick: accepted by the checks (the usual case), its answer is the
        exact engine's (DAQP's to its tolerance, 1e-6, otherwise) and the next ticks start from it. Not tried
        (`check` false: the tick after a back-off, whose guesses from a set read off DAQP's answer were wrong):
        DAQP's answer, and a longer back-off."""
        dq = self._daqp_solver
        if dq is None:
            dq = self._daqp_solver = HQPSolver(self.n, self.rtol, engine="daqp")
        x = dq.solve(J, lo, hi, rows, lams, q0)
        self.iterations = dq.iterations
        self.states, self.holds = _seeded(J, lo, hi, level, len(rows), x)
        if not check:
            self._back_off()
            self.path = "daqp"
            return x
        self._resume = None
        self._flipped = set()
        self.want_resume = False
        self.guesses += 1
        qs = self._guess(J, lo, hi, rows, lams, level, x0)
        self.want_resume = True
        if qs is None:  # (its set, amended where it proved wrong, is the next tick's first guess)
            self._amend()
            self._back_off()
            self.path = "daqp"
            return x
        self.path = "daqp, seeded"
        if self.guesses > 1:  # (the warm start had failed: the active set moves)
            self._churns += 1
            if self._churns >= HYBRID_CHURN:
                self._back_off()
        return qs

    def _back_off(self) -> None:
        """DAQP alone for the next 1, 3, 7, ... ticks (`HYBRID_BACKOFF` at most), longer after each back-off in a
        row: the warm start is tried again after them."""
        self._backoffs += 1
        self._daqp_only = min(2 ** self._backoffs - 1, HYBRID_BACKOFF)

    # ------------------------------------------------------------------ DAQP's hierarchical mode
    def _solve_daqp(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
                    q0: np.ndarray | None) -> np.ndarray | None:
        """One call of DAQP's hierarchical QP (C, `break_points` = the row where each level ends; the top level's
        rows hard, the others soft so that a level it cannot meet is met at best under the levels above). None
        when DAQP fails (an infeasible top level, ...): the exact search then runs. No Tikhonov damping: DAQP
        regularises its least-distance problems itself.

        The top level's unit rows (joint limits: q̇_j within bounds) become DAQP's simple bounds on the
        variables; rows without any coefficient (a polygon's missing edges) are left out. What that makes of
        the rows (`_DaqpLayout`: which row goes where, the buffers DAQP reads) is kept while the levels' sizes,
        the pattern of the zero rows and the top level's unit rows are the same (the usual tick): then a tick
        only copies the bounds and the rows into DAQP's buffers."""
        daqp = self._daqp
        if daqp is None:
            import daqp

            self._daqp = daqp
        nz = [m for m in rows if m]
        if not nz:
            self.path = "daqp"
            return np.zeros(self.n) if q0 is None else np.array(q0, dtype=float)
        m0 = nz[0]
        # |J| summed by rows (one product): its sum is finite only if J is (the check of `_check`, which names the
        # level when it fails), and its zero rows are J's
        ab = self._abs
        if ab.shape != J.shape:
            ab = self._abs = np.empty(J.shape)
            self._ones = np.ones(J.shape[1])
            self._rsum = np.empty(J.shape[0])
        np.abs(J, out=ab)
        rs = np.dot(ab, self._ones, out=self._rsum)
        if not (math.isfinite(float(_add_reduce(rs))) and float(_minimum_reduce(hi - lo, initial=math.inf)) >= 0.0):
            self._check(J, lo, hi, rows)
        nonzero = rs > 0.0
        lay = self._daqp_layout
        if lay is None or not lay.fits(rows, nonzero, J, m0):
            lay = self._daqp_layout = _DaqpLayout(self.n, J, rows, nonzero, m0)
        if q0 is None:
            bu, bl = lay.bounds(lo, hi)
        else:
            v0 = J @ q0
            bu, bl = lay.bounds(lo - v0, hi - v0)
        A = lay.A_of(J)
        turn = self.turn_levels
        if lay.turned and turn:
            A = lay.turn(A, bu, bl, lay.turned)
        if lay.slacked and turn:
            x, flag, info = lay.solve_with_slacks(daqp, A, bu, bl)
        else:
            sense = lay.warm_sense() if self.warm else lay.sense
            x, _, flag, info = daqp.solve(None, None, A, bu, bl, sense, lay.breaks)
            if flag < 0 and sense is not lay.sense:  # (the last tick's working set did not serve: from scratch)
                x, _, flag, info = daqp.solve(None, None, A, bu, bl, lay.sense, lay.breaks)
        if flag >= 0 and lay.soft and turn:
            # DAQP measures a level's least squares in rows of unit norm (it scales every row): a level that cannot
            # be met is then met in that metric, not the hierarchy's (talos-limits' hand out of reach: 2.6 %
            # further). A level of equalities: its rows turned by an orthogonal matrix to rows of one norm are the
            # same least squares, which DAQP then measures as it is; a level with bounds: its rows' slacks as
            # variables of their own, the rows hard at the top and the slacks' unit rows the level. Solved again
            # so, and from now on while the level is unmet
            turn_more, slack_more = lay.unmet(A, bu, bl, np.asarray(x))
            if turn_more or slack_more:
                if turn_more:
                    A = lay.turn(A, bu, bl, turn_more)  # (the levels turned before are so already, and their bounds)
                for k in turn_more:
                    lay.turned[k] = 0
                for k in slack_more:
                    lay.slacked[k] = 0
                if lay.slacked:
                    x, flag, info = lay.solve_with_slacks(daqp, A, bu, bl)
                else:
                    x, _, flag, info = daqp.solve(None, None, A, bu, bl, lay.sense, lay.breaks)
        self.iterations = info["iterations"]
        if flag < 0:
            lay.lam = None
            self.why = f"DAQP failed (exitflag {flag})"
            return None
        lay.lam = info["lam"] if not lay.slacked else None
        qd = np.asarray(x, dtype=float)
        lay.clip(qd)
        if q0 is not None:
            qd = qd + q0
        self.path = "daqp"
        self._last = (J, lo, hi, qd)
        self._layout = rows
        return qd

    def states_of_last(self) -> np.ndarray:
        """The row states (INSIDE .. EQUALITY) of the last solve: the active set the exact engine keeps, or,
        after a DAQP solve, where its solution puts each row (on a bound: held; beyond it: violated)."""
        if self.engine != "daqp" or self._last is None:
            return self.states
        J, lo, hi, qd = self._last
        v = J @ qd
        tol = FEAS_TOL * (1.0 + np.abs(v))
        return np.where(lo == hi, EQUALITY, np.where(v > hi + tol, VIOL_HI, np.where(
            v < lo - tol, VIOL_LO, np.where(np.abs(v - hi) <= tol, HELD_HI, np.where(
                np.abs(v - lo) <= tol, HELD_LO, INSIDE))))).astype(np.int8)

    # ------------------------------------------------------------------ checks
    @staticmethod
    def _check(J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...]) -> None:
        # (one sum finds a NaN or an inf in J; hi - lo >= 0 everywhere says lo <= hi, no NaN, and no empty
        # interval: lo = hi = +inf or -inf gives inf - inf = NaN; the minimum of an array with a NaN is NaN)
        if math.isfinite(float(_add_reduce(J, axis=None))) and \
                float(_minimum_reduce(hi - lo, initial=math.inf)) >= 0.0:
            return
        r0 = 0
        for k, m in enumerate(rows):
            sl = slice(r0, r0 + m)
            if not np.isfinite(J[sl]).all():
                raise LevelError(k, "jacobian contains NaN or inf")
            if np.isnan(lo[sl]).any() or np.isnan(hi[sl]).any():
                raise LevelError(k, "bounds contain NaN")
            if (lo[sl] > hi[sl]).any():
                i = int(np.argmax(lo[sl] > hi[sl]))
                raise LevelError(k, f"row {i}: lower bound {lo[r0 + i]:g} above upper bound {hi[r0 + i]:g}")
            if (lo[sl] == math.inf).any() or (hi[sl] == -math.inf).any():
                raise LevelError(k, "a lower bound of +inf or an upper bound of -inf")
            r0 += m

    # ------------------------------------------------------------------ fast path
    def _recent(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
                lams: tuple[float, ...], level: np.ndarray, x0: np.ndarray) -> np.ndarray | None:
        """The first of the last ticks' active sets (each tried once, as it was, the one of the lag that was
        right last time first) that is this tick's answer, else None (the states and holds then are undefined:
        the caller sets them)."""
        hist = self._hist
        lags = [self._lag] + [lag for lag in range(1, len(hist) + 1) if lag != self._lag]
        if self.engine == "hybrid":
            lags = lags[:HYBRID_RECENT]
        seen: list[tuple[bytes, dict]] = []
        self.want_resume = False
        try:
            for lag in lags:
                if lag > len(hist):
                    continue
                st, holds, cache = hist[-lag]
                key = (st.tobytes(), holds)
                if any(key[0] == a and key[1] == b for a, b in seen):
                    continue
                seen.append(key)
                if not seen[1:]:
                    self._base = (st, holds)  # the likeliest: amended if none is right
                self.states = st
                self.holds = holds  # (shared with the history: `_guess` copies it before it changes it)
                self._seg_cache = cache
                self.guesses += 1
                self._slow_ok = self.engine != "hybrid" or self.guesses == 1
                qd = self._guess(J, lo, hi, rows, lams, level, x0)
                if qd is not None:
                    self._lag = lag
                    return qd
                if not seen[1:]:  # (the base: what its guess found wrong, for the amended guesses)
                    self._base_after = (self.states, self.holds, self._fix, self._fix_dual)
        finally:
            self.want_resume = True
        self._seg_cache = None
        self._lag = 1
        return None

    def _guess(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
               lams: tuple[float, ...], level: np.ndarray, x0: np.ndarray) -> np.ndarray | None:
        """The last active set's solution if it is the HQP's, else None (with what to change in `_fix`).

        Without a held row: the equality hierarchy of the levels' least-squares rows, by `HierarchySolver`.
        With held rows: the levels one by one (`_levels`), each held row a constraint of the levels it was
        held for (from the level that met it to the one that let it go)."""
        eq = lo == hi
        cache = self._seg_cache  # (the masks of a recent active set, for this pattern of equalities: kept)
        key = eq.tobytes() if cache is not None else b""
        masks = cache.get(key) if cache is not None else None
        if masks is None:
            st = self.states
            st = np.where(eq, EQUALITY, np.where(st == EQUALITY, INSIDE, st)).astype(np.int8)
            vh, vl = st == VIOL_HI, st == VIOL_LO
            ls = (st == EQUALITY) | vh | vl
            # what the primal checks expect of each row (up - down: +1 above its interval, -1 below, 0 within;
            # the equalities, which they do not look at, set to 0 on both sides), as bytes
            expect = (vh.view(np.int8) - vl.view(np.int8)).tobytes()
            eqrows = np.flatnonzero(st == EQUALITY)
            masks = (st, ls, (st == HELD_HI) | (st == HELD_LO), st == INSIDE, vh, vl,
                     bool((vh | vl).any()), expect, eqrows, eqrows.astype(np.int32))
            if cache is not None:
                cache[key] = masks
        st, ls, held, inside, vh, vl, viol, expect, eqrows, eqrows32 = masks
        st = self.states = st.copy()
        self._fix = (_NO_ROWS, INSIDE)
        self._fix_dual = None
        if self.holds:
            qd = self._levels(J, lo, hi, None, ls, rows, lams, level, x0)
            if qd is None:
                return None
        else:
            target = np.where(st > 0, hi, lo)  # (equalities: lo == hi)
            order: list[np.ndarray] = []
            for k in range(len(rows)):
                order.append(np.flatnonzero((level == k) & ls))
            idx = np.concatenate(order)
            if idx.size == 0:
                qd = x0.copy()
            else:
                Je = np.ascontiguousarray(J[idx])
                e = target[idx] - Je @ x0
                qd = self.eq_solver.solve_stacked(Je, e, tuple(a.size for a in order), lams, None) + x0
        # (every row where its state says: the tests below all pass; by the HQP kernel where it is built, the same
        # product by the same BLAS routine and the same tests)
        if _compiled_call("primal_ok", J, qd, lo, hi, eqrows32, expect, FEAS_TOL) is True:
            return qd
        v = _dgemv(1.0, J.T, qd, trans=1)  # (J qdot, as the kernel makes it)
        tol = FEAS_TOL * (1.0 + np.abs(v))
        up = v > hi + tol
        dn = v < lo - tol
        code = np.subtract(up, dn, dtype=np.int8)
        code.put(eqrows, 0)
        if code.tobytes() == expect:
            return qd
        off = up | dn
        if (off & inside).any():
            above, below = inside & up, inside & dn
            # held for the levels below its own (a row of the last level: violated at its own)
            out = np.flatnonzero(above | below)
            last = level[out] == len(rows) - 1
            self._fix = (out, np.where(above[out], np.where(last, VIOL_HI, HELD_HI),
                                       np.where(last, VIOL_LO, HELD_LO)))
            self.holds = _copy_holds(self.holds)  # (the history's may be shared)
            for i, code in zip(out.tolist(), self._fix[1].tolist()):
                if abs(code) == 2:
                    self.holds[i] = [[code, int(level[i]) + 1, len(rows)]]
            return self._no("a row inside its interval is out of it")
        out = held & off
        if out.any():  # let go too early: held to the end
            rows_out = np.flatnonzero(out)
            self._fix = (rows_out, st[out])
            self.holds = _copy_holds(self.holds)
            for i in rows_out.tolist():
                self.holds[i][-1][2] = len(rows)
            return self._no("a row let go by a level leaves its interval")
        back = ((vh & (v <= hi + tol)) | (vl & (v >= lo - tol))) if viol else None
        if back is not None and back.any():
            self._fix = (np.flatnonzero(back), INSIDE)
            return self._no("a violated row is not violated any more")
        return qd

    def _levels(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, target: np.ndarray, ls: np.ndarray,
                rows: tuple[int, ...], lams: tuple[float, ...], level: np.ndarray,
                x0: np.ndarray) -> np.ndarray | None:
        """The levels with their held rows: by `_segments` (one or two equality hierarchies) when it can decide,
        else (or, when a rejection should say where the search resumes, `want_resume`) by `_levels_slow`."""
        qd = self._segments(J, lo, hi, target, ls, rows, lams, level, x0)
        self.levels_path = "segments"
        if qd is _DECLINE and not self._slow_ok:
            return self._no("the segments cannot decide (the hybrid engine asks DAQP rather than the slow path)")
        if qd is _DECLINE or (qd is None and self.want_resume and self._dual_reject):
            self.levels_path = "slow" if qd is _DECLINE else "segments, then slow"
            if target is None:
                target = np.where(self.states > 0, hi, lo)  # (equalities: lo == hi)
            return self._levels_slow(J, lo, hi, target, ls, rows, lams, level, x0)
        return qd

    def _segments(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, target: np.ndarray, ls: np.ndarray,
                  rows: tuple[int, ...], lams: tuple[float, ...], level: np.ndarray,
                  x0: np.ndarray) -> object:
        """The levels with their held rows as equality hierarchies solved by `HierarchySolver`, and the
        multipliers of the held rows from its factorisation: the solution, None (rejected: `why`) or _DECLINE
        (the fast path of `HierarchySolver` could not certify a segment, or a level has no unique multipliers).

        A row held from level a to level b (excluded) is an undamped level just before level a's least-squares
        rows (with the right active set the optimum is the same: the held rows are on their bound, and the
        damping of level a acts on the displacement orthogonal to them). A *segment* runs from a level to the
        next one where a hold ends; the next segment starts with one undamped level of every row fixed so far
        (the least-squares rows of the levels above at the value they reached, the rows still held at their
        bound). In the coordinates y = Q^T qdot of the QR J_head^T = Q R of a segment, a head level i is
        ``sum_{j<=i} R_ji^T y_j`` and its damping acts on y_i only, so the multipliers mu of the rows above it
        solve ``R_{<i,<i} mu = -R_{<i,i} r_i`` (r_i: its residual); for the level after the head (the one that
        exhausts the null space) ``R mu = -(J_x Q_head)^T r_x``. A held row's multiplier has the right sign
        when the level pushes it out of its interval (HELD_HI: >= 0)."""
        self._dual_reject = False
        n = self.n
        cache = self._seg_cache
        key = (rows, lams, ls.tobytes())
        segs = cache.get(key) if cache is not None else None
        if segs is None:
            segs = self._seg_layout(ls, rows, lams, level)
            if cache is not None:
                cache[key] = segs
        x = x0  # (not written to: each segment makes a new x)
        eqs = self.eq_solver
        total = lo.size
        lohi = self._lohi
        if lohi.size != 2 * total:
            lohi = self._lohi = np.empty(2 * total)
        lohi[:total] = lo
        lohi[total:] = hi
        for k, rows_all, sizes, dmp, sg, kinds, nf, sel, square, checks, holdb, aux in segs:
            es = aux.get("es")
            if es is None:
                es = aux["es"] = np.empty(rows_all.size)
            # (take without out=: numpy's take into a given array is slower than into a new one)
            tgt = lohi.take(sel)
            if not np.isfinite(tgt).all():
                return self._no("a held row has no bound on its side")
            Js = J.take(rows_all, axis=0)
            np.dot(Js, x, out=es)
            np.subtract(tgt, es, out=es)
            if nf:
                es[:nf] = 0.0  # the least-squares rows of the levels above: at the value they reached
            if square:
                # the rows fixed so far leave no freedom (n of them, independent): the level below does not
                # move, its multipliers solve C^T nu = -g with C those rows (one LU)
                got = self._square(Js, es, tgt, sg, rows_all, kinds[1], x)
                if got is None:
                    return None
                if got is not _DECLINE:
                    x = got
                    continue
            dx = eqs.solve_stacked(Js, es, sizes, dmp, None)
            st = eqs.fast_state
            if st is None or st[0] is not eqs._plans.get((sizes, dmp)):
                return self._declined(f"segment at level {k + 1}: not by the solver's fast path")
            plan, qr, tau, rinv = st
            xn = x + dx
            fz = aux.get("fused")
            if fz is None or fz[0] is not plan:
                fz = aux["fused"] = (plan, self._fused_layout(plan, sizes, sg, kinds, checks, holdb),
                                     {b: f for f, b in enumerate(plan.head)})
            if fz[1] is not None:
                got = self._fused_checks(fz[1], Js, tgt, xn, qr, tau, rinv, rows_all, kinds)
                if got is not _PASS:
                    return got
                x = xn
                continue
            # the multipliers of the held rows, for each least-squares block below one
            bi = fz[2]
            for b in holdb:
                if b not in bi:  # rows held or fixed beyond the head: met in least squares, or not moved at all
                    r0 = sum(sizes[:b])
                    r1 = r0 + sizes[b]
                    tb = tgt[r0:r1]
                    dv = Js[r0:r1] @ xn - tb
                    if b == 0 and nf:
                        dv[:nf] = Js[:nf] @ dx  # (the least-squares rows of the levels above: not moved)
                    if float(np.abs(dv).max()) > FEAS_TOL * (1.0 + float(np.abs(tb).max())):
                        return self._declined("held rows beyond the head of a segment off their bound")
            for b, r0, m in checks:
                res = Js[r0:r0 + m] @ xn - tgt[r0:r0 + m]
                if b in bi:
                    c0 = plan.bounds[bi[b]][0]
                    if c0 != r0:
                        return self._declined("a head level not where it was put")
                    gh = qr[:c0, c0:c0 + m] @ res
                    mu = rinv[:c0, :c0] @ gh
                elif b == plan.x or (plan.x < 0 and plan.K == n):
                    # the level after the head (it exhausts the null space, or the head did: no freedom)
                    K = plan.K
                    if K != r0:
                        return self._declined("the head does not end above the last level")
                    g = Js[r0:r0 + m].T @ res
                    qtg, _, info = _dormqr("L", "T", qr, tau, g, 1)
                    if info != 0:
                        return self._declined("dormqr failed")
                    gh = qtg[:K]
                    mu = rinv @ gh
                elif b == plan.x + 1 and plan.x >= 0 and plan.K + sizes[plan.x] == r0 and \
                        kinds[plan.x] >= 0:
                    # the level just below the one that exhausts the null space (no freedom left): the rows
                    # above are one more than the degrees of freedom or so. In Q's coordinates the gradient g
                    # and the rows B of the level above: (gh, gz), (Bh, Bz); its multipliers c (free) solve
                    # Bz c = -gz (c = c0 + N t), then nu = -R^{-1} (gh + Bh c): is there a t with the held
                    # rows' multipliers of the right sign?
                    K = plan.K
                    mx = sizes[plan.x]
                    W = np.empty((n, mx + 1), order="F")
                    W[:, 0] = Js[r0:r0 + m].T @ res
                    W[:, 1:] = Js[K:r0].T
                    W, _, info = _dormqr("L", "T", qr, tau, W, mx + 1, overwrite_c=1)
                    if info != 0:
                        return self._declined("dormqr failed")
                    w0 = W[:, 0]
                    gn = math.sqrt(float(w0 @ w0))
                    if gn <= 1e-9 * (1.0 + float(np.abs(tgt[r0:r0 + m]).max())):
                        continue
                    u_, sv, vt, info = _dgesdd(W[K:, 1:], full_matrices=1)
                    rk = sv.size
                    if info != 0 or rk == 0 or sv[-1] <= 1e-12 * sv[0]:
                        return self._declined("the level that exhausts the null space is not of full rank")
                    c0 = vt[:rk].T @ ((u_[:, :rk].T @ -W[K:, 0]) / sv)
                    P = rinv @ W[:K]  # R^{-1} [gh, Bh]
                    nu0 = -(P[:, 0] + P[:, 1:] @ c0)
                    N1 = -(P[:, 1:] @ vt[rk:].T)
                    tol = SIGN_TOL * (gn + float(np.abs(nu0).max()))
                    sgk = sg[:K]
                    on = sgk != 0.0
                    ok = _one_free_multiplier_ok(N1[on] * sgk[on, None], -tol - nu0[on] * sgk[on])
                    if ok is None:
                        return self._declined("multipliers of more than one free dimension")
                    if not ok:
                        self._dual_reject = True
                        return self._no("a held row has a multiplier of the wrong sign")
                    continue
                else:
                    # a level below the one that exhausts the null space: no freedom, more active rows
                    # than degrees of freedom maybe (multipliers not unique): is there one of the right
                    # signs? (a non-negative least squares, the free rows' multipliers split in two)
                    g = Js[r0:r0 + m].T @ res
                    gn = float(np.linalg.norm(g))
                    if gn > 1e-9 * (1.0 + float(np.abs(tgt[r0:r0 + m]).max())):
                        from scipy.optimize import nnls

                        C = Js[:r0]
                        sgc = sg[:r0]
                        free = sgc == 0.0
                        Cf = C[free].T
                        A = np.hstack((C[~free].T * sgc[~free], Cf, -Cf))
                        _, rn = nnls(A, -g)
                        if rn > 1e-9 * gn + 1e-12:
                            self._dual_reject = True
                            return self._no("a held row has a multiplier of the wrong sign")
                    continue
                # (mu solves R mu = R_{<i,i} r: the multipliers of G^T nu = -grad are nu = -mu)
                wrong = -mu * sg[:r0]
                worst = float(_minimum_reduce(wrong))
                if worst >= 0.0:
                    continue
                gn = math.sqrt(float(gh @ gh))
                thr = -SIGN_TOL * (gn + float(np.abs(mu).max()))
                if gn > 1e-9 * (1.0 + float(np.abs(tgt[r0:r0 + m]).max())) and worst < thr:
                    self._fix_dual = (_wrong_rows(rows_all, wrong, thr), kinds[b])
                    self._dual_reject = True
                    return self._no("a held row has a multiplier of the wrong sign")
            x = xn
        return x if x is not x0 else x0.copy()

    def _fused_layout(self, plan, sizes: tuple[int, ...], sg: np.ndarray, kinds: list[int],
                      checks: list[tuple[int, int, int]], holdb: list[int]) -> tuple | None:
        """What `_fused_checks` needs for a segment whose checks are those of the level that exhausts the null
        space (x) and of the one just below it (x + 1), every held or fixed block in the head (the usual
        tick of a controller with a target out of reach); None for any other segment (the general checks)."""
        x = plan.x
        if x < 0 or any(b not in plan.head for b in holdb) or kinds[x] < 0:
            return None
        K = plan.K
        mx = sizes[x]
        if len(checks) != 2 or checks[0] != (x, K, mx) or checks[1][:2] != (x + 1, K + mx):
            return None
        sgk = sg[:K]
        on = np.flatnonzero(sgk != 0.0)
        return (x, K, mx, checks[1][2], on, sgk[on].copy(), -sgk, np.empty((self.n, mx + 2), order="F"),
                sgk[on].tolist(), on.astype(np.int32), np.empty(K))

    def _fused_checks(self, fl: tuple, Js: np.ndarray, tgt: np.ndarray, xn: np.ndarray, qr: np.ndarray,
                      tau: np.ndarray, rinv: np.ndarray, rows_all: np.ndarray, kinds: list[int]) -> object:
        """The checks of levels x and x + 1 of `_segments` (the same tests, in the same order), with one
        application of Q^T and one product with R^{-1} for both: _PASS when they pass, else what `_segments`
        returns (None: rejected, _DECLINE). By the HQP kernel where it is built (`fused_checks`, the same tests in
        C: the usual case, level x + 1's multipliers free in one dimension), else here."""
        xl, K, mx, m1, on, sgon, sgneg, W = fl[:8]
        got = _compiled_call("fused_checks", Js, tgt, xn, qr.T, tau, rinv.T, W.T, fl[10], K, mx, m1, fl[9], sgon,
                             sgneg, SIGN_TOL)
        if got is not _NOT_DONE and got[0] != 3:
            code, thr = got
            if code == 0:
                return _PASS
            if code == 1:
                self._fix_dual = (_wrong_rows(rows_all, fl[10], thr), kinds[xl])
            self._dual_reject = True
            return self._no("a held row has a multiplier of the wrong sign")
        r1 = K + mx
        r2 = r1 + m1
        res = Js[K:r2] @ xn
        res -= tgt[K:r2]
        np.dot(res[:mx], Js[K:r1], out=W[:, 0])  # the gradient of level x
        np.dot(res[mx:], Js[r1:r2], out=W[:, 1])  # the gradient of level x + 1
        W[:, 2:] = Js[K:r1].T  # the rows of level x
        W, _, info = _dormqr("L", "T", qr, tau, W, mx + 2, overwrite_c=1)
        if info != 0:
            return self._declined("dormqr failed")
        M = rinv @ W[:K]
        # level x: R mu = (Q^T g)_head, its multipliers nu = -mu
        mu = M[:, 0]
        wrong = mu * sgneg
        worst = float(_minimum_reduce(wrong))
        if worst < 0.0:
            gh = W[:K, 0]
            gn = math.sqrt(float(gh @ gh))
            thr = -SIGN_TOL * (gn + float(np.abs(mu).max()))
            if gn > 1e-9 * (1.0 + float(np.abs(tgt[K:r1]).max())) and worst < thr:
                self._fix_dual = (_wrong_rows(rows_all, wrong, thr), kinds[xl])
                self._dual_reject = True
                return self._no("a held row has a multiplier of the wrong sign")
        # level x + 1 (see `_segments`): is there a t with the held rows' multipliers of the right sign? (its gate,
        # a gradient too small to say, only where the test does not pass: it would pass it anyway)
        w0 = W[:, 1]
        gn = math.sqrt(float(w0 @ w0))
        verdict = self._fused_x1(fl, W, M, gn)
        if verdict is _PASS or gn <= 1e-9 * (1.0 + float(_maximum_reduce(np.abs(tgt[r1:r2])))):
            return _PASS
        if verdict is _DECLINE:
            return self._declined(self._x1_why)
        self._dual_reject = True
        return self._no("a held row has a multiplier of the wrong sign")

    def _fused_x1(self, fl: tuple, W: np.ndarray, M: np.ndarray, gn: float) -> object:
        """The test of level x + 1 of `_fused_checks`: _PASS, None (a multiplier of the wrong sign) or _DECLINE
        (why in `_x1_why`); nothing else changed."""
        K, mx, on, sgon = fl[1], fl[2], fl[4], fl[5]
        P = M[:, 1:]  # R^{-1} [gh, Bh]
        got = _min_norm_2x3(W[K:, 1:].tolist()) if mx == 3 and W.shape[0] - K == 2 else None
        if got is not None:
            c0, nv = got  # (Bz well conditioned: what the SVD below gives, by two Gram-Schmidt steps)
            vt = None
            rk = 2
        else:
            u_, sv, vt, info = _dgesdd(W[K:, 2:], full_matrices=1)
            rk = sv.size
            if info != 0 or rk == 0 or sv[-1] <= 1e-12 * sv[0]:
                self._x1_why = "the level that exhausts the null space is not of full rank"
                return _DECLINE
            c0 = vt[:rk].T @ ((u_[:, :rk].T @ -W[K:, 1]) / sv)
            if vt.shape[0] == rk + 1:
                nv = vt[rk]
        if vt is None or vt.shape[0] == rk + 1:
            # one free dimension (the usual case): nu(t) = nu0 + N1 t, -[nu0, N1] = P [[1, 0], [c0, N]] in one
            # product; then the test below (a t >= bnd for the held rows, a = N1 sg, bnd = -tol - nu0 sg) row
            # by row in Python floats (a few dozen rows: cheaper than a dozen vector operations)
            C = self._fused_c
            if C.shape != (mx + 1, 2):
                C = self._fused_c = np.zeros((mx + 1, 2))
                C[0, 0] = 1.0
            C[1:, 0] = c0
            C[1:, 1] = nv
            V = P @ C  # (-nu0, -N1)
            tol = SIGN_TOL * (gn + float(_maximum_reduce(np.abs(V[:, 0]))))
            t_lo, t_hi = -math.inf, math.inf
            for (v0, v1), sd in zip(V.take(on, axis=0).tolist(), fl[8]):
                a_ = -v1 * sd
                b_ = -tol + v0 * sd
                if abs(a_) > 1e-12 * (1.0 + abs(b_)):
                    q_ = b_ / a_
                    if a_ > 0.0:
                        if q_ > t_lo:
                            t_lo = q_
                    elif q_ < t_hi:
                        t_hi = q_
                    if t_lo > t_hi:
                        break
                elif not b_ <= 0.0:
                    t_lo = math.inf  # (a row that cannot move with t, of the wrong sign)
                    break
            return _PASS if t_lo <= t_hi else None
        nu0 = -(P[:, 0] + P[:, 1:] @ c0)
        N1 = -(P[:, 1:] @ vt[rk:].T)
        tol = SIGN_TOL * (gn + float(np.abs(nu0).max()))
        ok = _one_free_multiplier_ok(N1[on] * sgon[:, None], -tol - nu0[on] * sgon)
        if ok is None:
            self._x1_why = "multipliers of more than one free dimension"
            return _DECLINE
        return _PASS if ok else None

    def _square(self, Js: np.ndarray, es: np.ndarray, tgt: np.ndarray, sg: np.ndarray, rows_all: np.ndarray,
                lev: int, x: np.ndarray) -> object:
        """A segment of n fixed rows (Js[:n], independent) and one level (lev) of least-squares rows below, which
        cannot move: x (corrected for the fixed rows' rounding), None when a held row's multiplier is of the wrong
        sign, _DECLINE when the fixed rows are not well conditioned (the general path then)."""
        n = self.n
        C = Js[:n]
        lu, piv, info = _dgetrf(C)
        if info != 0:
            return _DECLINE
        anorm = float(_dlange("I", C.T))  # (C's 1-norm: C^T's infinity norm, C^T in Fortran order as it is)
        rc, info = _dgecon(lu, anorm)
        if info != 0 or not rc > SQUARE_RCOND:
            return _DECLINE
        dx, info = _dgetrs(lu, piv, es[:n])
        xn = x + dx
        res = Js[n:] @ xn - tgt[n:]
        g = Js[n:].T @ res
        gn = math.sqrt(float(g @ g))  # (what np.linalg.norm does for a vector)
        if gn > 1e-9 * (1.0 + float(np.abs(tgt[n:]).max())):
            nu, info = _dgetrs(lu, piv, -g, trans=1)
            wrong = nu * sg[:n]
            thr = -SIGN_TOL * (gn + float(np.abs(nu).max()))
            if float(wrong.min()) < thr:
                self._fix_dual = (_wrong_rows(rows_all, wrong, thr), lev)
                self._dual_reject = True
                return self._no("a held row has a multiplier of the wrong sign")
        return xn

    def _seg_layout(self, ls: np.ndarray, rows: tuple[int, ...], lams: tuple[float, ...],
                    level: np.ndarray) -> list[tuple]:
        """The segments of `_segments` for the active set (the holds, the least-squares rows `ls`): per segment
        (first level, its rows in order, the sizes and dampings of its blocks, each row's side (+1 / -1 held,
        0 free), each block's level (-1: rows held or fixed), the leading rows fixed at their value, where the
        target is the upper / lower bound (None: nowhere)). The same for every tick with that active set."""
        p = len(rows)
        total = ls.size
        held: list[dict[int, int]] = [{} for _ in range(p)]
        for row, ivs in self.holds.items():
            for sd, a, b in ivs:
                for k in range(a, min(b, p)):
                    held[k][row] = sd
        ls_rows = np.flatnonzero(ls)
        cuts = np.searchsorted(level[ls_rows], np.arange(p + 1))
        fixed: list[np.ndarray] = []  # the least-squares rows of the segments done
        segs: list[tuple] = []
        k = 0
        while k < p:
            # the segment: from k to the first level where a row held at the level before is not held (or not
            # on the same side) any more
            e = k + 1
            while e < p and all(held[e].get(r_) == sd for r_, sd in held[e - 1].items()):
                e += 1
            idx: list[np.ndarray] = []
            sizes: list[int] = []
            dmp: list[float] = []
            sgn: list[np.ndarray] = []
            kinds: list[int] = []  # per block: the level of its least-squares rows, -1 for a constraint block
            nf = 0
            prev: dict[int, int] = {}
            if k:
                prev = held[k - 1]
                carried = [r_ for r_, sd in held[k].items() if prev.get(r_) == sd]
                fr = np.concatenate(fixed + [np.asarray(carried, dtype=int)])
                if fr.size:
                    idx.append(fr)
                    sizes.append(fr.size)
                    dmp.append(0.0)
                    s_ = np.zeros(fr.size)
                    s_[fr.size - len(carried):] = [1.0 if held[k][r_] > 0 else -1.0 for r_ in carried]
                    sgn.append(s_)
                    kinds.append(-1)
                    nf = fr.size - len(carried)
            for lev in range(k, e):
                before = held[lev - 1] if lev > k else prev
                new = [r_ for r_, sd in held[lev].items() if before.get(r_) != sd]
                if new:
                    idx.append(np.asarray(new, dtype=int))
                    sizes.append(len(new))
                    dmp.append(0.0)
                    sgn.append(np.asarray([1.0 if held[lev][r_] > 0 else -1.0 for r_ in new]))
                    kinds.append(-1)
                lsr = ls_rows[cuts[lev]:cuts[lev + 1]]
                if lsr.size:
                    idx.append(lsr)
                    sizes.append(lsr.size)
                    dmp.append(lams[lev])
                    sgn.append(np.zeros(lsr.size))
                    kinds.append(lev)
                    fixed.append(lsr)
            if idx:
                sg = np.concatenate(sgn)
                ra = np.concatenate(idx)
                # the target of each row in (lo, hi) stacked: held rows their side's bound, the others their
                # state's (upper for an equality or an upper bound violated)
                up = np.where(sg != 0.0, sg > 0.0, self.states[ra] > 0)
                sel = ra + total * up
                square = bool(k) and sizes[0] == self.n and kinds[0] == -1 and len(sizes) == 2 and kinds[1] >= 0
                checks: list[tuple[int, int, int]] = []  # the least-squares blocks with held rows above
                r0 = 0
                for b, m in enumerate(sizes):
                    if kinds[b] >= 0 and sg[:r0].any():
                        checks.append((b, r0, m))
                    r0 += m
                holdb = [b for b, kd in enumerate(kinds) if kd < 0]  # the blocks of held or fixed rows
                # (the last item: what `_segments` keeps for this segment, its buffers and its plan's checks)
                segs.append((k, ra, tuple(sizes), tuple(dmp), sg, kinds, nf, sel, square, checks, holdb, {}))
            k = e
        return segs

    def _declined(self, why: str) -> object:
        self.why = why
        return _DECLINE

    def _levels_slow(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, target: np.ndarray, ls: np.ndarray,
                     rows: tuple[int, ...], lams: tuple[float, ...], level: np.ndarray,
                     x0: np.ndarray) -> np.ndarray | None:
        """The levels one by one with their held rows: level k minimises its least squares (damped on its own
        displacement u) under its held rows at their bound, in the null space Z of the rows fixed above; then
        the multipliers of its held rows (right sign, by a non-negative least squares)."""
        n = self.n
        x = x0.copy()
        Z = np.eye(n)
        p = len(rows)
        # the held rows of each level (and their side), the least-squares rows of each level: once
        per: list[list[tuple[int, float]]] = [[] for _ in range(p)]
        for row, ivs in self.holds.items():
            for sd, a, b in ivs:
                for k in range(a, min(b, p)):
                    per[k].append((row, 1.0 if sd > 0 else -1.0))
        ls_rows = np.flatnonzero(ls)
        cuts = np.searchsorted(level[ls_rows], np.arange(p + 1))
        for k in range(p):
            r = Z.shape[1]
            if r == 0:
                break
            lsr = ls_rows[cuts[k]:cuts[k + 1]]
            if not per[k] and lsr.size == 0:
                continue
            hk = np.fromiter((r_ for r_, _ in per[k]), dtype=int, count=len(per[k]))
            side = np.fromiter((s_ for _, s_ in per[k]), dtype=float, count=len(per[k]))
            lam = lams[k]
            u = np.zeros(r)
            N = None
            xs = x.copy()
            if hk.size:
                G = J[hk] @ Z
                bound = np.where(side > 0, hi[hk], lo[hk])
                if not np.isfinite(bound).all():  # (held on an open side: a stale active set)
                    return self._no("a held row has no bound on its side")
                g = bound - J[hk] @ x
                ug, sg, vgt = np.linalg.svd(G, full_matrices=True)
                rank = int(np.count_nonzero(sg > RTOL * max(float(sg[0]) if sg.size else 0.0, 1e-300)))
                if rank:
                    u = vgt[:rank].T @ ((ug[:, :rank].T @ g) / sg[:rank])
                if np.linalg.norm(G @ u - g) > FEAS_TOL * (1.0 + float(np.abs(bound).max())):
                    return self._no("a held row cannot reach its bound")
                N = vgt[rank:].T
            if lsr.size:
                Jl = J[lsr]
                A = Jl @ Z
                c = target[lsr] - Jl @ x - A @ u
                AN = A if N is None else A @ N
                if AN.shape[1]:
                    thr = max(self.rtol * float(np.linalg.norm(Jl)), 1e-3 * lam)
                    M = np.vstack((AN, lam * np.eye(AN.shape[1]))) if lam > 0 else AN
                    rhs = np.concatenate((c, np.zeros(AN.shape[1]))) if lam > 0 else c
                    y = _lstsq(M, rhs, thr)
                    u = u + (y if N is None else N @ y)
            x += Z @ u
            if hk.size and lsr.size:
                Jl = J[lsr]
                grad = Z.T @ (Jl.T @ (Jl @ x - target[lsr])) + lam * lam * u
                gn = float(np.linalg.norm(grad))
                if gn > 1e-9 * (1.0 + float(np.abs(target[lsr]).max())):
                    from scipy.optimize import nnls  # (imported on first use: scipy.optimize is slow to load)

                    Gt = (J[hk] @ Z).T
                    _, res = nnls(Gt * side, -grad)
                    if res > 1e-9 * gn + 1e-12:
                        # the levels above are right: the search goes on from this level (if x is feasible)
                        self._resume = self._resume_state(J, lo, hi, ls, level, k, xs, Z)
                        return self._no("a held row has a multiplier of the wrong sign")
            if lsr.size:
                Z = _null_update(J[lsr] @ Z, Z, max(self.rtol * float(np.linalg.norm(J[lsr])), 1e-3 * lam))
        return x

    def _resume_state(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, ls: np.ndarray, level: np.ndarray,
                      k: int, x: np.ndarray, Z: np.ndarray) -> tuple | None:
        """The cascade's state at the start of level k from the fast path's: x, Z, the states, the holds of
        the levels above (cut at k) and, as working set, the held rows on their bound at x. None when x leaves
        an interval of the levels above (the primal search needs a feasible start)."""
        above = (level < k) & ~ls
        v = J[above] @ x
        tol = FEAS_TOL * (1.0 + np.abs(v))
        if (v > hi[above] + tol).any() or (v < lo[above] - tol).any():
            return None
        holds: dict[int, list[list[int]]] = {}
        work: list[int] = []
        st = self.states.copy()
        for row, ivs in self.holds.items():
            kept = [[sd, a, min(b, k)] for sd, a, b in ivs if a < k]
            kept = [iv for iv in kept if iv[1] < iv[2]]
            if not kept:
                continue
            sd = kept[-1][0]
            v = float(J[row] @ x)
            bound = hi[row] if sd > 0 else lo[row]
            if kept[-1][2] == k and abs(v - bound) <= FEAS_TOL * (1.0 + abs(v)):
                work.append(row)
                kept[-1][2] = len(self._layout or ())
                st[row] = sd
            holds[row] = kept
        if work:
            keep = _independent(J[work] @ Z)
            for i in sorted(set(range(len(work))) - set(keep), reverse=True):
                row = work.pop(i)
                holds[row][-1][2] = k
        return (k, x.copy(), Z.copy(), st, holds, work)

    def _amend(self) -> bool:
        """Change the rows the last guess found wrong; False when it named none (search from scratch)."""
        rows, new = self._fix
        if rows.size == 0:
            if self._fix_dual is None:
                return False
            wrong, k = self._fix_dual  # held for the levels above k only
            self._fix_dual = None
            holds = self.holds = _copy_holds(self.holds)
            for row in wrong:
                ivs = holds.get(row, [])
                if row not in self._flipped and any(a == k for _, a, _ in ivs):
                    # met at this level: the level pushes it off its bound, to the other one first (a target out of
                    # reach takes a joint from one limit to the other); let go if that is wrong too
                    self._flipped.add(row)
                    holds[row] = [[-sd, a, b] if a == k else [sd, a, b] for sd, a, b in ivs]
                    self.states[row] = holds[row][-1][0]
                    continue
                ivs = [[sd, a, min(b, k)] if a < k < b else [sd, a, b] for sd, a, b in ivs if not a == k]
                if ivs:
                    holds[row] = ivs
                    self.states[row] = ivs[-1][0]
                else:
                    holds.pop(row, None)
                    self.states[row] = INSIDE
            return True
        self.states[rows] = new
        return True

    def _no(self, why: str) -> None:
        """The last active set is not the answer (said in the trace of a debugOnce)."""
        self.why = why
        if self.debug:
            self.trace.append(f"warm start rejected: {why}")
        return None

    # ------------------------------------------------------------------ the cascade
    def _cascade(self, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
                 lams: tuple[float, ...], level: np.ndarray, x0: np.ndarray,
                 start: tuple | None = None) -> np.ndarray:
        """Level by level, a primal active-set method in the null space of the rows fixed above.

        ``start`` = (level k0, x, Z, states, holds, working set): go on from level k0 (the fast path found the
        levels above right), else from the top."""
        n = self.n
        total = J.shape[0]
        eq = lo == hi
        nlev = len(rows)
        if start is None:
            k0 = 0
            st = np.zeros(total, dtype=np.int8)
            x = x0.copy()
            Z = np.eye(n)
            work: list[int] = []  # hard rows at a bound (their side in st: HELD_HI / HELD_LO)
            holds: dict[int, list[list[int]]] = {}  # row -> [(side, from level, to level (excluded)), ...]
        else:
            k0, x, Z, st, holds, work = start
        # inequality rows of the levels above, inside their interval at their optimum
        hard = (level < k0) & ~eq & (np.abs(st) != 1) & (st != EQUALITY)
        iters = 0
        trace = self.trace if self.debug else None
        if trace is not None:
            trace.clear()
        r0 = 0
        for k, m in enumerate(rows):
            r1 = r0 + m
            if k < k0:
                r0 = r1
                continue
            if m == 0 or Z.shape[1] == 0:
                # nothing to do, or no freedom left: the level's rows get their states at x
                self._states_at(J, lo, hi, eq, x, st, r0, r1)
                r0 = r1
                continue
            lam = lams[k]
            mine = np.arange(r0, r1)
            Jk = J[r0:r1]
            self._states_at(J, lo, hi, eq, x, st, r0, r1)
            xs = x.copy()
            thr = max(self.rtol * float(np.linalg.norm(Jk)), 1e-3 * lam)
            cap = 20 * (m + int(hard.sum()) + 5)
            while True:
                iters += 1
                if iters > 10 * cap + 1000:
                    raise RuntimeError("HQP: the active-set search does not converge")
                sk = st[r0:r1]
                lsm = sk != INSIDE
                lsr = mine[lsm]
                tgt = np.where(sk[lsm] > 0, hi[lsr], lo[lsr])
                A = J[lsr] @ Z
                c = tgt - J[lsr] @ x
                u = Z.T @ (x - xs)
                if work:
                    G = J[work] @ Z
                    N = _null(G, len(work))
                else:
                    N = None
                AN = A if N is None else A @ N
                r = AN.shape[1]
                if lam > 0.0:
                    un = u if N is None else N.T @ u
                    M = np.vstack((AN, lam * np.eye(r)))
                    rhs = np.concatenate((c, -lam * un))
                else:
                    M, rhs = AN, c
                if M.shape[0] and r:
                    y = _lstsq(M, rhs, thr)
                    p = y if N is None else N @ y
                    dx = Z @ p
                else:
                    dx = np.zeros(n)
                # ratio test: hard rows off their bound, the level's rows crossing a bound of their interval
                t, hit, new = 1.0, -1, 0
                if float(np.abs(dx).max(initial=0.0)) > 0.0:
                    cand = np.flatnonzero(hard)
                    if work:
                        cand = np.setdiff1d(cand, work, assume_unique=True)
                    ineq = mine[~eq[r0:r1]]
                    cand = np.concatenate((cand, ineq))
                    if cand.size:
                        v = J[cand] @ x
                        g = J[cand] @ dx
                        stc = st[cand]
                        t, hit, new = _ratio(v, g, lo[cand], hi[cand], stc, level[cand] == k, cand)
                x += t * dx
                if hit >= 0:
                    if level[hit] == k:
                        st[hit] = new  # a row of the level enters or leaves the least squares
                    else:
                        iv = holds.setdefault(hit, [])
                        if iv and iv[-1][2] == k and iv[-1][0] == new:
                            iv[-1][2] = nlev  # let go and met again on the same side in one level: as before
                        else:
                            iv.append([new, k, nlev])
                        st[hit] = new
                        work.append(hit)
                    if trace is not None:
                        trace.append(f"level {k + 1}: step {t:.3g}, row {hit} -> state {new}")
                    continue
                # a full step: the minimum of this piece; the multipliers of the working set
                if not work:
                    break
                sk = st[r0:r1]
                lsm = sk != INSIDE
                lsr = mine[lsm]
                tgt = np.where(sk[lsm] > 0, hi[lsr], lo[lsr])
                grad = Z.T @ (J[lsr].T @ (J[lsr] @ x - tgt)) + lam * lam * (Z.T @ (x - xs))
                G = J[work] @ Z
                gn = float(np.linalg.norm(grad))
                nu = np.linalg.lstsq(G.T, -grad, rcond=None)[0]
                side = np.where(st[work] == HELD_HI, 1.0, -1.0)
                wrong = nu * side
                j = int(np.argmin(wrong))
                if gn <= 1e-13 or wrong[j] >= -SIGN_TOL * gn:
                    break
                row = work.pop(j)
                holds[row][-1][2] = k  # held for the levels above this one only
                if trace is not None:
                    trace.append(f"level {k + 1}: row {row} released (multiplier {nu[j]:.3g})")
            # the level's least-squares rows are fixed at their value; its inside rows bound the levels below
            # (a violated row back on its bound, zero slack, is inside: it bounds the levels below, not fixed)
            self._settle(J, lo, hi, x, st, r0, r1)
            sk = st[r0:r1]
            lsr = mine[sk != INSIDE]
            ins = mine[(sk == INSIDE) & ~eq[r0:r1]]
            hard[ins] = True
            if lsr.size:
                Z = _null_update(J[lsr] @ Z, Z, thr)
            if work:  # held rows that no freedom can move any more, or that others now imply, are let go
                G = J[work] @ Z
                keep = _independent(G)
                for i in sorted(set(range(len(work))) - set(keep), reverse=True):
                    work.pop(i)
            r0 = r1
        self.iterations = iters
        # the rows held at a bound for the warm start: every hard row that met a bound, with the levels it was held
        # for (to the end for those of the working set, and those no freedom is left to move)
        ever = np.zeros(total, dtype=bool)
        for row, iv in list(holds.items()):
            iv[:] = [i for i in iv if i[1] < i[2]]
            if iv:
                ever[row] = True
                st[row] = iv[-1][0]
            else:
                del holds[row]
        ever &= hard
        st[hard & ~ever] = INSIDE
        self.holds = holds
        self.states = st
        return x

    @staticmethod
    def _settle(J: np.ndarray, lo: np.ndarray, hi: np.ndarray, x: np.ndarray, st: np.ndarray, r0: int,
                r1: int) -> None:
        """Rows r0:r1 in the least squares at a bound they no longer violate become inside."""
        v = J[r0:r1] @ x
        tol = FEAS_TOL * (1.0 + np.abs(v))
        s = st[r0:r1]
        s[((s == VIOL_HI) & (v <= hi[r0:r1] + tol)) | ((s == VIOL_LO) & (v >= lo[r0:r1] - tol))] = INSIDE

    @staticmethod
    def _states_at(J: np.ndarray, lo: np.ndarray, hi: np.ndarray, eq: np.ndarray, x: np.ndarray,
                   st: np.ndarray, r0: int, r1: int) -> None:
        """The states of rows r0:r1 where x is: equality, violated (which side) or inside."""
        v = J[r0:r1] @ x
        tol = FEAS_TOL * (1.0 + np.abs(v))
        s = np.where(v > hi[r0:r1] + tol, VIOL_HI, np.where(v < lo[r0:r1] - tol, VIOL_LO, INSIDE))
        s[eq[r0:r1]] = EQUALITY
        st[r0:r1] = s


class _DaqpLayout:
    """How stacked rows go to DAQP's hierarchical QP, and DAQP's buffers, kept from tick to tick.

    The top level's unit rows are simple bounds on the variables (``cols``: their joints), the other rows
    but the zero ones the rows of A (``runs``: contiguous ranges of kept rows, so that a tick copies slices,
    or hands J's own rows when they are one range). Made when the levels' sizes, the zero rows or the top
    level's unit rows change; `fits` says whether it still holds."""

    __slots__ = ("rows", "nonzero", "top", "m0", "unit", "cols", "dup", "runs", "sense", "breaks", "A", "bu",
                 "bl", "n", "view", "unit_slice", "col_slice", "gather", "bu_tail", "bl_tail", "lam", "warm",
                 "mask", "soft", "starts", "turned", "slacked", "even", "Ar")

    def __init__(self, n: int, J: np.ndarray, rows: tuple[int, ...], nonzero: np.ndarray, m0: int) -> None:
        self.n = n
        self.rows = rows
        self.nonzero = nonzero.tobytes()
        self.m0 = m0
        nnz = np.count_nonzero(J, axis=1)
        top = np.zeros(J.shape[0], dtype=bool)
        top[:m0] = True
        unit = top & (nnz == 1) & (J.max(axis=1) == 1.0)
        keep = ~unit & nonzero
        self.unit = np.flatnonzero(unit)
        self.cols = J[unit].argmax(axis=1)
        self.dup = np.unique(self.cols).size != self.cols.size
        u = self.unit
        self.unit_slice = slice(int(u[0]), int(u[-1]) + 1) if u.size and u[-1] - u[0] + 1 == u.size else None
        c = self.cols  # (the joints of the unit rows in order, the usual case: read and written by a slice)
        self.col_slice = slice(int(c[0]), int(c[-1]) + 1) if c.size and not self.dup and \
            np.array_equal(c, np.arange(c[0], c[0] + c.size)) else None
        # what the layout takes from the values of J: which of the top level's rows are unit rows, and their joints
        # (its other rows, a top-level CoM inequality say, change every tick: they are rows of A like any other)
        self.top = self._unit_bytes(J)
        idx = np.flatnonzero(keep)
        cuts = np.flatnonzero(np.diff(idx) != 1) + 1
        self.runs = [(int(r[0]), int(r[-1]) + 1) for r in np.split(idx, cuts) if r.size]
        nk = int(idx.size)
        starts = np.cumsum((0,) + rows[:-1])
        kept_rows = [int(np.count_nonzero(keep[r0:r0 + m])) for r0, m in zip(starts, rows)]
        levels = [m for m in kept_rows if m]
        ntop = int(np.count_nonzero(keep[:m0]))
        sense = np.full(n + nk, DAQP_SOFT, dtype=np.int32)
        sense[: n + ntop] = 0  # the simple bounds and the top level hard (DAQP fails if they are not feasible)
        breaks = n + np.cumsum(levels) if levels else np.array([n])
        if ntop == 0:
            breaks = np.concatenate(([n], breaks))
        self.sense = sense
        self.breaks = breaks.astype(np.int32)
        self.lam = None  # the last solve's multipliers (DAQP's order), the next one's working set
        # the levels below the top as ranges of A's rows, and those of them turned to rows of one norm (`turn`):
        # level -> the solves since it was last unmet (it goes back to its own rows after TURN_RELEASE of them)
        self.soft = [(int(a) - n, int(b) - n) for a, b in zip(breaks[:-1], breaks[1:]) if b > a]
        self.starts = np.array([a for a, _ in self.soft], dtype=np.intp)
        self.turned: dict[int, int] = {}
        self.slacked: dict[int, int] = {}  # levels with bounds given slack variables (`solve_with_slacks`), as turned
        self.even: dict[int, int] = {}  # unmet levels of rows of one norm: solves until they are looked at again
        self.Ar = np.empty((nk, J.shape[1]))
        self.warm = np.empty_like(sense)
        self.mask = np.empty(sense.shape, dtype=bool)
        self.view = len(self.runs) == 1  # A is a view of J's rows
        self.A = np.empty((nk, J.shape[1]))
        self.bu = np.full(n + nk, DAQP_INF)  # (the simple bounds of the joints without a unit row stay so)
        self.bl = np.full(n + nk, -DAQP_INF)
        # The usual layout (one unit row per joint, the joints with one the last ones, from some joint d0 on): DAQP's
        # bounds from d0 on are lo's and hi's entries in one order, `gather` (one take each, into `bu_tail` and
        # `bl_tail`). Their open sides go as they are (±inf): DAQP gives the same answer as with its own ±1e30 (its
        # DAQP_INF), bit for bit on the 3600 problems of talos-limits and reach-far that stop 36 compared, and
        # tests/test_inequality.py holds it to that.
        self.gather = None
        dst = np.concatenate((self.cols, n + np.arange(nk)))
        if not self.dup and dst.size:
            order = np.argsort(dst, kind="stable")
            d0 = int(dst[order[0]])
            if np.array_equal(dst[order], np.arange(d0, n + nk)):
                self.gather = np.concatenate((self.unit, idx))[order]
                self.bu_tail, self.bl_tail = self.bu[d0:], self.bl[d0:]

    def fits(self, rows: tuple[int, ...], nonzero: np.ndarray, J: np.ndarray, m0: int) -> bool:
        return rows == self.rows and m0 == self.m0 and nonzero.tobytes() == self.nonzero and \
            self._unit_bytes(J) == self.top

    def _unit_bytes(self, J: np.ndarray) -> bytes:
        """The bytes of the top level's unit rows of J (what the layout takes from J's values)."""
        return (J[self.unit_slice] if self.unit_slice is not None else J[self.unit]).tobytes()

    def A_of(self, J: np.ndarray) -> np.ndarray:
        """The rows of A (J's kept rows): a view of J when they are contiguous, else copied into A's buffer."""
        if self.view:
            a, b = self.runs[0]
            return J[a:b]
        A = self.A
        p = 0
        for a, b in self.runs:
            A[p:p + b - a] = J[a:b]
            p += b - a
        return A

    def turn(self, A: np.ndarray, bu: np.ndarray, bl: np.ndarray, levels: Iterable[int]) -> np.ndarray:
        """A with the rows of each of `levels` turned to rows of one norm (`_equalize_rows`), in the layout's own
        copy when A is a view of J (which stays as it is); the same turn on those levels' targets in bu and bl.
        A level whose rows are not all equalities this tick (lo < hi somewhere) is left as it is."""
        if self.view and A is not self.Ar:
            self.Ar[...] = A
            A = self.Ar
        n = self.n
        for k in levels:
            a, b = self.soft[k]
            up = bu[n + a:n + b]
            if up.tobytes() == bl[n + a:n + b].tobytes():
                _equalize_rows(A[a:b], up)
                bl[n + a:n + b] = up
        return A

    def unmet(self, A: np.ndarray, bu: np.ndarray, bl: np.ndarray, x: np.ndarray) -> tuple[list[int], list[int]]:
        """The levels below the top, of two rows or more whose rows are not of one norm, that x leaves unmet beyond
        DAQP's tolerance (DAQP measured them in its own metric: each row's residual over its norm), not yet turned
        or given slack variables: (the levels of equalities, to turn; the others, to solve with slack variables).
        Counts the met solves of those turned or given slacks, and lets them go after TURN_RELEASE."""
        n = self.n
        up, low = bu[n:], bl[n:]
        off = _compiled_call("unmet", A, x, up, low, self.starts, A.shape[0], A.shape[1], UNMET_TOL)
        if off is _NOT_DONE:
            v = _dgemv(1.0, A.T, x, trans=1)  # (A x by scipy's BLAS, as the kernel)
            # the distance of each row to its interval (an open side, ±inf, is never passed), against the tolerance
            far = np.maximum(v - up, low - v)
            off = np.logical_or.reduceat(far > UNMET_TOL * (1.0 + np.abs(v)), self.starts).tolist()
        turn: list[int] = []
        slack: list[int] = []
        for k, (a, b) in enumerate(self.soft):
            met = not off[k]
            for held in (self.turned, self.slacked):
                if k in held:
                    held[k] = held[k] + 1 if met else 0
                    if held[k] >= TURN_RELEASE:
                        del held[k]
                    break
            else:
                if met or b - a < 2:
                    continue
                even = self.even.get(k, 0)
                if even > 0:  # (rows of one norm lately: a posture's unit rows, say; looked at again now and then)
                    self.even[k] = even - 1
                    continue
                if of_one_norm(A[a:b]):
                    self.even[k] = EVEN_RECHECK
                elif up[a:b].tobytes() == low[a:b].tobytes():
                    turn.append(k)
                else:
                    slack.append(k)
        return turn, slack

    def solve_with_slacks(self, daqp: Any, A: np.ndarray, bu: np.ndarray, bl: np.ndarray) -> tuple:
        """DAQP's hierarchical QP with the levels of `slacked` given slack variables w of their own: their rows
        lo <= J q̇ - w <= hi hard at the top (always feasible), and at their own level the unit rows w = 0, whose
        least squares DAQP measures as the hierarchy does (rows of one norm). The same lexicographic optimum in
        q̇ (at that level's optimum a row of nonzero slack is at its bound plus w); from scratch each time (a
        level that cannot be met is rare in a robot's stack). Returns (q̇, exitflag, info)."""
        n = self.n
        levels = sorted(self.slacked)
        sizes = [self.soft[k][1] - self.soft[k][0] for k in levels]
        E = sum(sizes)
        N = n + E
        nk = A.shape[0]
        t0 = self.soft[0][0]  # (A's rows above the first level below the top: the top level's own)
        A2 = np.zeros((nk + E, N))
        b_up = np.empty(N + nk + E)
        b_lo = np.empty(N + nk + E)
        sense = np.zeros(N + nk + E, dtype=np.int32)
        b_up[:n], b_lo[:n], sense[:n] = bu[:n], bl[:n], self.sense[:n]
        b_up[n:N], b_lo[n:N] = DAQP_INF, -DAQP_INF
        A2[:t0, :n] = A[:t0]
        b_up[N:N + t0], b_lo[N:N + t0], sense[N:N + t0] = bu[n:n + t0], bl[n:n + t0], self.sense[n:n + t0]
        r, c = t0, n
        for k, m in zip(levels, sizes):  # the slacked levels' rows with their slacks, hard at the top
            a, b = self.soft[k]
            A2[r:r + m, :n] = A[a:b]
            A2[r:r + m, c:c + m] = -np.eye(m)
            b_up[N + r:N + r + m], b_lo[N + r:N + r + m] = bu[n + a:n + b], bl[n + a:n + b]
            r += m
            c += m
        A2[r:, :n] = A[t0:]  # the levels below the top as they are, but the slacked ones: w = 0
        b_up[N + r:], b_lo[N + r:], sense[N + r:] = bu[n + t0:], bl[n + t0:], self.sense[n + t0:]
        c = n
        for k, m in zip(levels, sizes):
            a, b = self.soft[k]
            rows = slice(r + a - t0, r + b - t0)
            A2[rows] = 0.0
            A2[rows, c:c + m] = np.eye(m)
            b_up[N + r + a - t0:N + r + b - t0] = 0.0
            b_lo[N + r + a - t0:N + r + b - t0] = 0.0
            c += m
        breaks = self.breaks + 2 * E
        # (a tighter primal tolerance than DAQP's 1e-6: the random hierarchies' levels 1e-6 -> 1e-8 of the reference;
        # DAQP may find a tight tolerance infeasible, then its own)
        x, _, flag, info = daqp.solve(None, None, A2, b_up, b_lo, sense, breaks, primal_tol=1e-9)
        if flag < 0:
            x, _, flag, info = daqp.solve(None, None, A2, b_up, b_lo, sense, breaks)
        return np.asarray(x)[:n], flag, info

    def warm_sense(self) -> np.ndarray:
        """The senses with the last solve's working set marked (DAQP_ACTIVE where its multiplier is not zero,
        DAQP_LOWER where it is negative): DAQP starts from it instead of from nothing. On a tick close to the last
        one that is most of the answer (talos-limits: 36 iterations instead of 83). The answer is the same
        optimum to DAQP's tolerances, not to the bit: another path of pivots. The plain senses while there is
        no last solve in this layout."""
        lam = self.lam
        if lam is None:
            return self.sense
        w, mask = self.warm, self.mask
        if _compiled_call("warm_sense", lam, self.sense, w) is not _NOT_DONE:
            return w
        w[...] = self.sense
        np.not_equal(lam, 0.0, out=mask)
        np.bitwise_or(w, DAQP_ACTIVE, out=w, where=mask)
        np.less(lam, 0.0, out=mask)
        np.bitwise_or(w, DAQP_LOWER, out=w, where=mask)
        return w

    def clip(self, x: np.ndarray) -> None:
        """DAQP's solution may leave a simple bound by up to its primal tolerance (1e-6; seen: 5e-9 rad/s on
        talos-limits, a joint then 5e-11 rad past its limit, and 2e-7 at a dead-beat gain): the variables of the
        simple bounds (the joint limits) are brought back within them, a change below that tolerance."""
        cs = self.col_slice
        if cs is not None:
            v = x[cs]
            np.minimum(v, self.bu[cs], out=v)  # (np.clip's own overhead is several ufuncs')
            np.maximum(v, self.bl[cs], out=v)
        elif self.cols.size:
            cols = self.cols
            x[cols] = np.clip(x[cols], self.bl[cols], self.bu[cols])

    def bounds(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """DAQP's upper and lower bounds: the simple bounds (±DAQP_INF where no unit row: written once, when the
        layout is made), then the kept rows'; gathered in one take per side in the usual layout (`gather`, the
        open sides left at ±inf), else copied row range by row range and clipped to ±DAQP_INF."""
        n, bu, bl = self.n, self.bu, self.bl
        g = self.gather
        if g is not None:
            hi.take(g, out=self.bu_tail)  # (the method: np.take's wrapper costs as much as the copy)
            lo.take(g, out=self.bl_tail)
            return bu, bl
        sbu, sbl = bu[:n], bl[:n]
        cols = self.cols
        if cols.size:
            if self.dup:  # (two unit rows on one joint: the tighter bounds)
                sbu.fill(DAQP_INF)
                sbl.fill(-DAQP_INF)
                np.minimum.at(sbu, cols, hi[self.unit])
                np.maximum.at(sbl, cols, lo[self.unit])
            elif self.unit_slice is not None and self.col_slice is not None:
                cs, us = self.col_slice, self.unit_slice
                np.minimum(hi[us], DAQP_INF, out=sbu[cs])
                np.maximum(lo[us], -DAQP_INF, out=sbl[cs])
            else:
                sbu[cols] = np.minimum(hi[self.unit], DAQP_INF)
                sbl[cols] = np.maximum(lo[self.unit], -DAQP_INF)
        p = n
        for a, b in self.runs:
            q = p + b - a
            np.minimum(hi[a:b], DAQP_INF, out=bu[p:q])
            np.maximum(lo[a:b], -DAQP_INF, out=bl[p:q])
            p = q
        return bu, bl


def of_one_norm(R: np.ndarray) -> bool:
    """Whether the rows of R have one norm (to 1e-12 relative): a level DAQP measures as the hierarchy does."""
    norms = np.einsum("ij,ij->i", R, R)
    top = float(_maximum_reduce(norms))
    return top - float(_minimum_reduce(norms)) <= 1e-12 * top


def _equalize_rows(R: np.ndarray, b: np.ndarray) -> None:
    """Turn the rows of an equality level R x = b (in place, both) by an orthogonal matrix Q into rows of one
    norm: the same least squares (|Q (R x - b)| = |R x - b|) and the same row space, but a solver that measures
    each row's residual over its norm (DAQP) then measures the level's as it is, up to one factor. Q: at most
    m - 1 Givens rotations, each bringing one more row to the mean squared norm (Bendel and Mickey 1978), found
    on the m x m Gram matrix R R^T in plain floats (a level has a few rows: only the entries between the rows
    still to bring are kept up to date), then one product. The Gram matrix and the products by scipy's BLAS, as
    the compiled kernel (control/compiled/hqp_kernel.c) makes them: the two give the same bits, and the kernel is
    the one used where it can be had (R and b C-contiguous float64)."""
    m, n = R.shape
    if not m or not n:
        return  # (nothing to turn)
    if _compiled_call("equalize_rows", R, b, m, n) is not _NOT_DONE:
        return
    G = _dsyrk(1.0, R.T, trans=1)  # (the upper triangle of R R^T)
    M = G.tolist()
    for i in range(m):
        for j in range(i):
            M[i][j] = M[j][i]
    d = [M[k][k] for k in range(m)]
    mu = 0.0
    for v in d:  # (in order, as the kernel sums: Python 3.12's sum() of floats compensates)
        mu += v
    mu = mu / m
    Q = [[0.0] * m for _ in range(m)]
    for k in range(m):
        Q[k][k] = 1.0
    free = list(range(m))
    for _ in range(m - 1):
        i = j = free[0]
        for k in free:
            if d[k] < d[i]:
                i = k
            elif d[k] > d[j]:
                j = k
        di, dj, mij = d[i], d[j], M[i][j]
        if not dj - di > 1e-15 * mu:
            break
        # |c r_i + s r_j|^2 = mu: (dj - mu) t^2 + 2 mij t + (di - mu) = 0 in t = s / c, roots of opposite signs
        # (di < mu < dj); the smaller one, written so that nothing cancels
        disc = math.sqrt(max(mij * mij - (dj - mu) * (di - mu), 0.0))
        den = mij + math.copysign(disc, mij)
        t = -(di - mu) / den if den != 0.0 else 0.0
        c = 1.0 / math.sqrt(1.0 + t * t)
        sn = t * c
        free.remove(i)
        mi, mj = M[i], M[j]
        for k in free:  # row j against the rows still free (the Gram matrix is symmetric: one side kept)
            if k != j:
                v = c * mj[k] - sn * mi[k]
                mj[k] = v
                M[k][j] = v
        d[j] = di + dj - mu
        qi, qj = Q[i], Q[j]
        Q[i] = [c * a + sn * e for a, e in zip(qi, qj)]
        Q[j] = [c * e - sn * a for a, e in zip(qi, qj)]
    q = np.array(Q)
    R[...] = _dgemm(1.0, R.T, q.T).T  # ((Q R)^T = R^T Q^T, in the column-major layouts BLAS reads)
    b[...] = _dgemv(1.0, q.T, b, trans=1)


def _hqp_kernel() -> Any:
    """The HQP kernel (control/compiled/hqp_kernel.c: the DAQP engine's bookkeeping, the exact engine's checks of a
    warm start), None where it cannot be had."""
    return compiled.hqp()


_NOT_DONE = object()
"""`_compiled_call`: the kernel did not compute (the caller's Python path does, to the same bits)."""


def _compiled_call(name: str, *args: Any) -> Any:
    """The HQP kernel's `name(*args)`; _NOT_DONE where there is no kernel here or it refuses the arrays (not
    C-contiguous float64, too short, ...: it raises ValueError and reads nothing)."""
    kernel = _hqp_kernel()
    if kernel is None:
        return _NOT_DONE
    try:
        return getattr(kernel, name)(*args)
    except ValueError:
        return _NOT_DONE


def _min_norm_2x3(wz: list[list[float]]) -> tuple[list[float], list[float]] | None:
    """For the rows [[g_0, b_00, b_01, b_02], [g_1, b_10, b_11, b_12]] (`_fused_checks`' level below the one that
    exhausts the null space, in the last two coordinates): the least-norm c of B c = -g and a unit vector of
    B's null space, by Gram-Schmidt on B's two rows (B^T = [q1 q2] R); None unless B's singular values are
    within 1e-6 of each other's scale (the SVD then decides, as it does on its own)."""
    (g0, a0, a1, a2), (g1, b0, b1, b2) = wz
    na = math.sqrt(a0 * a0 + a1 * a1 + a2 * a2)
    if not na > 0.0:
        return None
    q0, q1, q2 = a0 / na, a1 / na, a2 / na
    r12 = q0 * b0 + q1 * b1 + q2 * b2
    p0, p1, p2 = b0 - r12 * q0, b1 - r12 * q1, b2 - r12 * q2
    r22 = math.sqrt(p0 * p0 + p1 * p1 + p2 * p2)
    # sigma_min / sigma_max >= det R / ||R||_F^2
    if not na * r22 > 1e-6 * (na * na + r12 * r12 + r22 * r22):
        return None
    p0, p1, p2 = p0 / r22, p1 / r22, p2 / r22
    # B c = R^T [q1 q2]^T c = -g: the least-norm c is [q1 q2] R^{-T} (-g)
    z1 = -g0 / na
    z2 = (-g1 - r12 * z1) / r22
    c0 = [z1 * q0 + z2 * p0, z1 * q1 + z2 * p1, z1 * q2 + z2 * p2]
    return c0, [q1 * p2 - q2 * p1, q2 * p0 - q0 * p2, q0 * p1 - q1 * p0]



def _one_free_multiplier_ok(a: np.ndarray, bnd: np.ndarray) -> bool | None:
    """Whether some t makes every row's signed multiplier right, ``a t >= bnd`` row by row (``a``: m x d, the
    multipliers' free directions, d <= 1): with d = 0 the multipliers are unique (``0 >= bnd``); with d = 1 the
    rows bound t from below and above (rows of a negligible coefficient must hold at t = 0). None when d > 1
    (the caller takes the slow path)."""
    if a.shape[1] == 0:
        return bool((bnd <= 0.0).all())
    if a.shape[1] > 1:
        return None
    a = a[:, 0]
    big = np.abs(a) > 1e-12 * (1.0 + np.abs(bnd))
    if not bool((bnd[~big] <= 0.0).all()):
        return False
    q_ = bnd[big] / a[big]  # (|a| > 0 there)
    pos = a[big] > 0
    return float(q_[pos].max(initial=-math.inf)) <= float(q_[~pos].min(initial=math.inf))


def _seeded(J: np.ndarray, lo: np.ndarray, hi: np.ndarray, level: np.ndarray, nlev: int,
            x: np.ndarray) -> tuple[np.ndarray, dict[int, list[list[int]]]]:
    """The active set read off a solution x (DAQP's): equalities, rows beyond a bound (in the least squares at it),
    rows at a bound held from the first level below their own that x leaves unmet (a level met exactly has no
    multiplier to give them: the hold matters where a level is not met) to the last; the last level's rows
    are its own least squares. The warm start's checks say whether it is the answer."""
    v = J @ x
    tol = SEED_TOL * (1.0 + np.abs(v))
    eq = lo == hi
    up, down = v > hi + tol, v < lo - tol
    st = np.zeros(J.shape[0], dtype=np.int8)
    st[up], st[down], st[eq] = VIOL_HI, VIOL_LO, EQUALITY
    at_hi = ~eq & ~up & (np.abs(v - hi) <= tol)
    at_lo = ~eq & ~down & (np.abs(v - lo) <= tol)
    far = np.maximum(v - hi, lo - v) > 10.0 * tol
    unmet = sorted({int(k) for k in level[far]})
    holds: dict[int, list[list[int]]] = {}
    for i in np.flatnonzero((at_hi | at_lo) & (level < nlev - 1)).tolist():
        code = HELD_HI if at_hi[i] else HELD_LO
        start = next((k for k in unmet if k > level[i]), nlev - 1)
        st[i] = code
        holds[i] = [[code, start, nlev]]
    return st, holds


def _wrong_rows(rows_all: np.ndarray, wrong: np.ndarray, thr: float) -> list[int]:
    """The held rows whose multiplier is of the wrong sign beyond thr (the worst first): `_amend` changes them all."""
    bad = np.flatnonzero(wrong < thr)
    return [int(rows_all[j]) for j in bad[np.argsort(wrong[bad], kind="stable")]]


def _copy_holds(holds: dict[int, list[list[int]]]) -> dict[int, list[list[int]]]:
    return {row: [list(iv) for iv in ivs] for row, ivs in holds.items()}


def _ratio(v: np.ndarray, g: np.ndarray, lo: np.ndarray, hi: np.ndarray, st: np.ndarray, own: np.ndarray,
           idx: np.ndarray) -> tuple[float, int, int]:
    """The first event along x + t dx, t in [0, 1]: (t, row, its new state), row -1 when none.

    A hard row (not `own`) or an inside row of the level meets a bound when it moves towards it; a violated
    row of the level meets the bound it violates when it moves back."""
    tiny = 1e-13 * (1.0 + np.abs(v))
    with np.errstate(divide="ignore", invalid="ignore"):
        up = np.where(g > tiny, (hi - v) / g, np.inf)
        down = np.where(g < -tiny, (lo - v) / g, np.inf)
    inside = st == INSIDE
    hard = ~own
    # hard rows and the level's inside rows: the first bound they meet
    t_up = np.where(inside | hard, up, np.inf)
    t_dn = np.where(inside | hard, down, np.inf)
    # violated rows coming back to the bound they violate
    with np.errstate(divide="ignore", invalid="ignore"):
        back_hi = np.where(own & (st == VIOL_HI) & (g < -tiny), (hi - v) / g, np.inf)
        back_lo = np.where(own & (st == VIOL_LO) & (g > tiny), (lo - v) / g, np.inf)
    t_back = np.minimum(back_hi, back_lo)
    allt = np.stack((t_up, t_dn, t_back))
    allt = np.maximum(allt, 0.0)
    j = int(np.argmin(allt))
    kind, i = divmod(j, v.size)
    t = float(allt[kind, i])
    if not t < 1.0:
        return 1.0, -1, 0
    row = int(idx[i])
    if kind == 2:
        return t, row, INSIDE
    if own[i]:
        return t, row, VIOL_HI if kind == 0 else VIOL_LO
    return t, row, HELD_HI if kind == 0 else HELD_LO


def _null(G: np.ndarray, k: int) -> np.ndarray:
    """An orthonormal basis of the null space of G (k rows, independent but for rounding)."""
    _, s, vt = np.linalg.svd(G, full_matrices=True)
    rank = int(np.count_nonzero(s > 1e-12 * max(float(s[0]) if s.size else 0.0, 1e-300)))
    return vt[rank:].T


def _lstsq(M: np.ndarray, b: np.ndarray, thr: float) -> np.ndarray:
    """min-norm least squares, singular values at or below thr dropped (the damped solver's rule)."""
    u, s, vt = np.linalg.svd(M, full_matrices=False)
    keep = s > thr
    return vt[keep].T @ ((u[:, keep].T @ b) / s[keep])


def _null_update(A: np.ndarray, Z: np.ndarray, thr: float) -> np.ndarray:
    """Z times a basis of the null space of A (singular values at or below thr are zeros)."""
    _, s, vt = np.linalg.svd(A, full_matrices=True)
    rank = int(np.count_nonzero(s > thr))
    return Z @ vt[rank:].T


def _independent(G: np.ndarray) -> list[int]:
    """Indices of a maximal set of independent rows of G, in order (rows of norm ~0 left out)."""
    keep: list[int] = []
    basis = np.zeros((0, G.shape[1]))
    scale = max(float(np.abs(G).max(initial=0.0)), 1e-300)
    for i, row in enumerate(G):
        rest = row - basis.T @ (basis @ row) if basis.size else row.copy()
        nr = float(np.linalg.norm(rest))
        if nr > 1e-9 * scale:
            keep.append(i)
            basis = np.vstack((basis, rest / nr))
    return keep
