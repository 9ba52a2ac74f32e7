"""The HQP's compiled bookkeeping around DAQP (sotshell/control/compiled/hqp_kernel.c): the turn of a level to rows of
one norm, the unmet check and the warm start's senses, the Python path's answer to the bit, and a clear refusal of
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
