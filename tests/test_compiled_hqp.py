"""The HQP's compiled helpers (sotshell/control/compiled/hqp_kernel.c): the bookkeeping around DAQP (the turn of a
level to rows of one norm, the unmet check and the warm start's senses), the Python path's answer to the bit; the
exact and hybrid engines' checks of a warm start's multipliers, the Python path's verdicts; and a clear refusal of
arrays it cannot read (the Python path then computes).

The kernel makes the products by scipy's BLAS and the rotations' arithmetic as the Python floats do, so the two are
compared with `==`: an HQP stack's answers are the same with or without a C compiler.
"""

from __future__ import annotations

from contextlib import nullcontext

import numpy as np
import pytest

from benchmarks.hqp_problems import random_hierarchy
from sotshell.control import compiled, hqp
from sotshell.control.hqp import UNMET_TOL, HQPSolver

needs_kernel = pytest.mark.skipif(not compiled.status("hqp")["available"],
                                  reason=f"no compiled kernel here: {compiled.status('hqp').get('why')}")


class _python_path:
    """Within the `with`, the HQP computes as on a machine without the kernel."""

    def __enter__(self) -> None:
        self.real = hqp._hqp_kernel
        hqp._hqp_kernel = lambda: None

    def __exit__(self, *exc: object) -> None:
        hqp._hqp_kernel = self.real


def test_the_hqp_kernel_is_built_where_the_solver_kernel_is():
    a, b = compiled.status("hierarchy_fast"), compiled.status("hqp")
    assert a["available"] == b["available"]
    assert b["available"] or b["why"]


@needs_kernel
def test_the_turn_to_rows_of_one_norm_is_the_python_paths_to_the_bit():
    """2000 random levels of 1-7 rows on 1-44 columns, rows of norms 1e-3 to 1e3, some duplicated: the same bits;
    the rows then of one norm (to 1e-12 relative) and the least squares the same."""
    rng = np.random.default_rng(3)
    for trial in range(2000):
        m, n = int(rng.integers(1, 8)), int(rng.integers(1, 45))
        R = rng.standard_normal((m, n)) * 10.0 ** rng.uniform(-3, 3, size=(m, 1))
        if m > 1 and trial % 7 == 0:
            R[-1] = R[0]
        b = rng.standard_normal(m)
        Rk, bk, Rp, bp = R.copy(), b.copy(), R.copy(), b.copy()
        hqp._equalize_rows(Rk, bk)
        with _python_path():
            hqp._equalize_rows(Rp, bp)
        assert np.array_equal(Rk, Rp) and np.array_equal(bk, bp), trial
        if trial % 7:
            norms = np.linalg.norm(Rk, axis=1)
            assert norms.max() - norms.min() <= 1e-12 * norms.max() * m, trial
        x = rng.standard_normal(n)
        assert np.linalg.norm(Rk @ x - bk) == pytest.approx(np.linalg.norm(R @ x - b), rel=1e-9, abs=1e-9)


@needs_kernel
def test_arrays_the_hqp_kernel_cannot_read_are_turned_by_the_python_path():
    rng = np.random.default_rng(4)
    R, b = rng.standard_normal((3, 10)), rng.standard_normal(3)
    want_R, want_b = R.copy(), b.copy()
    hqp._equalize_rows(want_R, want_b)
    kernel = compiled.hqp()
    with pytest.raises(ValueError, match="C-contiguous"):
        kernel.equalize_rows(np.asfortranarray(R), b.copy(), 3, 10)
    with pytest.raises(ValueError, match="float64"):
        kernel.equalize_rows(R.astype(np.float32), b.copy(), 3, 10)
    with pytest.raises(ValueError, match="needed"):
        kernel.equalize_rows(R.copy(), b[:2].copy(), 3, 10)
    F = np.asfortranarray(R)
    fb = b.copy()
    hqp._equalize_rows(F, fb)
    assert np.array_equal(F, want_R) and np.array_equal(fb, want_b)
    with pytest.raises(ValueError, match="int32"):
        kernel.warm_sense(np.zeros(4), np.zeros(4, dtype=np.int64), np.zeros(4, dtype=np.int32))
    with pytest.raises(ValueError, match="increasing"):
        kernel.unmet(R, np.zeros(10), np.zeros(3), np.zeros(3), np.array([0, 0]), 3, 10, UNMET_TOL)


@needs_kernel
def test_the_warm_senses_and_the_unmet_check_are_the_python_paths():
    rng = np.random.default_rng(5)
    kernel = compiled.hqp()
    for trial in range(300):
        nk, n = int(rng.integers(1, 40)), int(rng.integers(1, 40))
        lam = rng.standard_normal(n + nk) * (rng.random(n + nk) < 0.5)
        lam[rng.random(n + nk) < 0.05] = np.nan
        sense = rng.choice(np.array([0, 8], dtype=np.int32), n + nk)
        out = np.empty_like(sense)
        kernel.warm_sense(lam, sense, out)
        want = sense.copy()
        want[lam != 0.0] |= 1
        want[lam < 0.0] |= 2
        assert np.array_equal(out, want), trial
        A, x = rng.standard_normal((nk, n)), rng.standard_normal(n)
        v = A @ x
        up = v + rng.choice([-1e-3, -1e-7, 0.0, 1.0, np.inf], nk)
        low = np.minimum(up, v - rng.choice([1e-3, 1e-7, 0.0, np.inf], nk))
        up[rng.random(nk) < 0.05] = np.nan
        starts = np.unique(np.concatenate(([0], rng.integers(0, nk, 3)))).astype(np.intp)
        got = kernel.unmet(A, x, up, low, starts, nk, n, UNMET_TOL)
        far = np.maximum(A @ x - up, low - A @ x)
        ref = np.logical_or.reduceat(far > UNMET_TOL * (1.0 + np.abs(A @ x)), starts).tolist()
        assert got == ref, trial


@needs_kernel
def test_the_daqp_engine_gives_the_same_bits_with_or_without_the_kernel():
    """Random hierarchies whose levels conflict (so that a level is turned, or given slacks), each followed by five
    nearby problems (every solve after the first from the last one's working set): the same bits both ways."""
    used: list[bool] = []
    for seed in (0, 3, 7, 11):
        levels = random_hierarchy(seed)
        J = np.vstack([lv[0] for lv in levels])
        lo = np.concatenate([lv[1] for lv in levels])
        hi = np.concatenate([lv[2] for lv in levels])
        rows = tuple(lv[0].shape[0] for lv in levels)
        answers = []
        for use_kernel in (True, False):
            s = HQPSolver(40, engine="daqp")
            xs = []
            rng = np.random.default_rng(seed)
            with _python_path() if not use_kernel else nullcontext():
                for _ in range(6):
                    xs.append(s.solve(J, lo, hi, rows, (0.0,) * 5).copy())
                    J = J + 1e-3 * rng.standard_normal(J.shape)
            answers.append(xs)
            lay = s._daqp_layout
            used.append(bool(lay.turned or lay.slacked))
            J = np.vstack([lv[0] for lv in levels])
        for a, b in zip(*answers):
            assert np.array_equal(a, b), seed
    assert any(used)  # (the turn or the slacks were used)


@needs_kernel
def test_talos_limits_stack_the_same_bits_with_or_without_the_kernel():
    """The HQPs talos-limits' stack met over 80 ticks (the unreachable hand's level turned), solved in their order
    by the stack's DAQP engine with and without the kernel: the same answers, bit for bit."""
    from benchmarks.bench_hqp import talos_limits_problems

    problems = talos_limits_problems(80)
    answers = []
    for use_kernel in (True, False):
        s = HQPSolver(problems[0][0].shape[1], engine="daqp")
        with _python_path() if not use_kernel else nullcontext():
            answers.append([s.solve(J, lo, hi, rows, lams).copy() for J, lo, hi, rows, lams in problems])
        assert s._daqp_layout.turned
    for i, (a, b) in enumerate(zip(*answers)):
        assert np.array_equal(a, b), i


def _fused_case(rng: np.random.Generator, mx: int = 3) -> tuple:
    """A segment as `HQPSolver._fused_checks` meets it: K held or fixed rows (the head, its QR), the level x of mx
    rows that exhausts the null space (n - K = 2 left) and a level below of m1 rows; random sides, scales, targets."""
    from types import SimpleNamespace

    from scipy.linalg.lapack import dgeqrf

    n = int(rng.integers(6, 41))
    K, m1 = n - 2, int(rng.integers(1, 12))
    Js = rng.standard_normal((K + mx + m1, n)) * 10.0 ** rng.uniform(-1, 1)
    qr, tau, _, _ = dgeqrf(np.asfortranarray(Js[:K].T))
    rinv = np.asfortranarray(np.linalg.inv(np.triu(qr[:K, :K])))
    sgk = np.zeros(K)
    held = rng.choice(K, size=int(rng.integers(0, 4)), replace=False)
    sgk[held] = rng.choice([-1.0, 1.0], size=held.size)
    sg = np.concatenate((sgk, np.zeros(mx + m1)))
    plan = SimpleNamespace(x=1, K=K, head=(0,))
    s = HQPSolver(n, engine="exact")
    fl = s._fused_layout(plan, (K, mx, m1), sg, [-1, 0, 1], [(1, K, mx), (2, K + mx, m1)], [0])
    tgt = rng.standard_normal(K + mx + m1) * 10.0 ** rng.uniform(-3, 1)
    xn = rng.standard_normal(n) * 0.1
    return s, fl, Js, tgt, xn, qr, tau, rinv, np.arange(K + mx + m1), [-1, 0, 1]


@needs_kernel
def test_the_warm_starts_checks_are_the_python_paths():
    """`fused_checks` (the exact and hybrid engines' test of a warm start's multipliers, levels x and x + 1 of a
    segment): on 3000 random segments the Python path's verdict (pass, a held row of level x of the wrong sign and
    which rows, no multipliers of the right sign at level x + 1); every verdict met. Where level x has other than
    3 rows (the SVD case) the kernel declines (code 3) and the Python path decides."""
    verdicts = {"pass": 0, "level x": 0, "level x + 1": 0}
    for trial in range(3000):
        rng = np.random.default_rng(trial)
        s, fl, *args = _fused_case(rng)
        got = s._fused_checks(fl, *args)
        fix = s._fix_dual
        s._fix_dual = None
        with _python_path():
            want = s._fused_checks(fl, *args)
        assert got is want and fix == s._fix_dual, trial
        verdicts["pass" if want is hqp._PASS else "level x" if fix is not None else "level x + 1"] += 1
    assert min(verdicts.values()) >= 50, verdicts
    s, fl, *args = _fused_case(np.random.default_rng(1), mx=4)
    Js, tgt, xn, qr, tau, rinv = args[:6]
    code, _ = compiled.hqp().fused_checks(Js, tgt, xn, qr.T, tau, rinv.T, fl[7].T, fl[10], fl[1], 4, fl[3], fl[9],
                                          fl[5], fl[6], hqp.SIGN_TOL)
    assert code == 3


@needs_kernel
def test_arrays_the_checks_kernel_cannot_read_are_refused():
    """Fortran-ordered rows, a buffer of the wrong size, int64 held rows, a held row outside the head: a ValueError,
    nothing read (`_fused_checks` then decides in Python)."""
    s, fl, Js, tgt, xn, qr, tau, rinv, *_ = _fused_case(np.random.default_rng(5))
    K, mx, m1 = fl[1], fl[2], fl[3]
    good = [Js, tgt, xn, qr.T, tau, rinv.T, fl[7].T, fl[10], K, mx, m1, fl[9], fl[5], fl[6], hqp.SIGN_TOL]
    assert compiled.hqp().fused_checks(*good)[0] in (0, 1, 2)
    bad = {0: np.asfortranarray(Js), 5: np.ascontiguousarray(np.ones((K + 1, K + 1))), 6: np.empty((mx + 1, xn.size)),
           11: fl[9].astype(np.int64), 3: np.asfortranarray(qr.T)}
    if fl[9].size:
        bad[11] = np.full_like(fl[9], K)
    for i, arr in bad.items():
        args = list(good)
        args[i] = arr
        with pytest.raises(ValueError):
            compiled.hqp().fused_checks(*args)


@needs_kernel
def test_the_warm_starts_primal_test_is_the_python_paths():
    """`primal_ok` (a warm start's rows against their intervals, the equalities not looked at): on 2000 random cases,
    rows placed on their bounds to within the tolerance's own size, the Python path's verdict (`expect` from the
    Python path's codes: true; one code changed: false); arrays it cannot read refused."""
    from scipy.linalg.blas import dgemv

    kernel = compiled.hqp()
    rng = np.random.default_rng(11)
    seen = set()
    for trial in range(2000):
        m, n = int(rng.integers(1, 80)), int(rng.integers(1, 45))
        J = rng.standard_normal((m, n))
        x = rng.standard_normal(n)
        v = dgemv(1.0, J.T, x, trans=1)
        # (bounds at v, a tolerance's size either side of it, or far: rows inside, on the edge, outside)
        lo = v - rng.standard_normal(m) * rng.choice([0.0, 1e-10, 1.0], size=m, p=[0.2, 0.4, 0.4])
        hi = np.maximum(lo, v + rng.standard_normal(m) * rng.choice([0.0, 1e-10, 1.0], size=m, p=[0.2, 0.4, 0.4]))
        lo[rng.random(m) < 0.2] = -np.inf
        eq = np.flatnonzero(rng.random(m) < 0.3).astype(np.int32)
        tol = hqp.FEAS_TOL * (1.0 + np.abs(v))
        code = np.subtract(v > hi + tol, v < lo - tol, dtype=np.int8)
        code.put(eq, 0)
        want = trial % 2 == 0
        expect = code.copy()
        if not want:
            expect[int(rng.integers(m))] += 1
        got = kernel.primal_ok(J, x, lo, hi, eq, expect.tobytes(), hqp.FEAS_TOL)
        assert got is want, trial
        seen.add(bool(code.any()))
    assert seen == {True, False}  # (cases with rows out of their interval, and without)
    J, x = rng.standard_normal((4, 3)), rng.standard_normal(3)
    lo, hi, eq, ex = -np.ones(4), np.ones(4), np.zeros(1, dtype=np.int32), bytes(4)
    for args in ((np.asfortranarray(J), x, lo, hi, eq, ex), (J, x, lo[:3], hi, eq, ex), (J, x, lo, hi, eq, bytes(5)),
                 (J, x, lo, hi, eq.astype(np.int64), ex), (J, x, lo, hi, np.array([4], dtype=np.int32), ex)):
        with pytest.raises(ValueError):
            kernel.primal_ok(*args, hqp.FEAS_TOL)
