"""The hierarchy solver's compiled fast path (sotshell/control/compiled): built here, the Python path's answer to
the bit, cached on disk across processes, and a clear word when it cannot be had.

The kernel makes the fast path's LAPACK and BLAS calls from C through scipy's own routines, and the Python path
makes its products by the same routines with the same layouts, so the two are compared with `==`, not a
tolerance: the demos' figures (tests/test_parity.py) are then the same with or without a C compiler.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import numpy as np
import pytest

from sotshell.control import compiled
from sotshell.control.solver import HierarchySolver

ROOT = Path(__file__).resolve().parent.parent
CAN_BUILD = (any(shutil.which(c) for c in ("cc", "gcc", "clang"))
             and (Path(sysconfig.get_paths()["include"]) / "Python.h").exists())
needs_kernel = pytest.mark.skipif(not compiled.status()["available"],
                                  reason=f"no compiled kernel here: {compiled.status().get('why')}")


def test_the_kernel_is_built_where_a_compiler_is_or_says_why_not():
    st = compiled.status()
    if CAN_BUILD and os.environ.get("SOTSHELL_COMPILED", "").lower() not in ("off", "0", "no", "none"):
        assert st["available"], st.get("why")
        assert Path(st["path"]).exists()
    else:
        assert not st["available"] and st["why"]


def _stack(rng: np.random.Generator, trial: int) -> tuple[int, list, np.ndarray | None]:
    n = int(rng.integers(5, 45))
    rows = [int(rng.integers(0, 14)) for _ in range(int(rng.integers(1, 6)))]
    if trial % 3 == 0:
        rows[-1] = n  # a posture: the level that exhausts the null space
    if trial % 7 == 0:
        rows[0] = 0  # no head: the whole stack is that level
        rows[-1] = n
    levels = []
    for m in rows:
        J = rng.standard_normal((m, n))
        if m > 1 and rng.random() < 0.15:
            J[-1] = J[0]  # a duplicated row: rank-deficient, the kernel declines
        lam = float(rng.choice([0.0, 1e-6, 1e-3, 0.1, 1.0]))  # (1.0: the head solved by an LU)
        levels.append((J, rng.standard_normal(m), lam))
    q0 = rng.standard_normal(n) if rng.random() < 0.3 else None
    return n, levels, q0


@needs_kernel
def test_the_kernel_gives_the_python_paths_answer_to_the_bit():
    rng = np.random.default_rng(20)
    seen: dict[str, int] = {"fast": 0, "robust": 0, "lu": 0, "no head": 0}
    for trial in range(1500):
        n, levels, q0 = _stack(rng, trial)
        a = HierarchySolver(n)
        b = HierarchySolver(n)
        b.compiled = False
        qa = a.solve(levels, q0=q0)
        qb = b.solve(levels, q0=q0)
        assert np.array_equal(qa, qb), (trial, np.abs(qa - qb).max())
        assert (a.path, a.ranks, a.nullity, a.head_solve, a.lapack_calls) == \
               (b.path, b.ranks, b.nullity, b.head_solve, b.lapack_calls)
        seen[a.path] += 1
        seen["lu"] += a.path == "fast" and a.head_solve == "lu"
        seen["no head"] += a.path == "fast" and not levels[0][0].shape[0]
    assert min(seen.values()) > 20, seen  # every case met: the kernel's, its declines, the LU, no head
    solver = HierarchySolver(6)
    solver.solve([(np.eye(2, 6), np.ones(2))])
    assert next(iter(solver._plans.values())).native is not None  # (the kernel was the one compared)


@needs_kernel
def test_what_the_hqp_reads_after_a_solve_is_the_python_paths():
    """`fast_state` (the QR of the head, its tau, R^-1): HQPSolver reads its held rows' multipliers from it."""
    rng = np.random.default_rng(3)
    levels = [(rng.standard_normal((6, 20)), rng.standard_normal(6)),
              (rng.standard_normal((3, 20)), rng.standard_normal(3)),
              (rng.standard_normal((20, 20)), rng.standard_normal(20))]
    states = []
    for on in (True, False):
        s = HierarchySolver(20)
        s.compiled = on
        s.solve(levels)
        assert s.path == "fast"
        _, qr, tau, rinv = s.fast_state
        states.append((qr.copy(), tau.copy(), rinv.copy()))
    for x, y in zip(*states):
        assert np.array_equal(x, y)


def _status_in_a_new_process(env: dict[str, str]) -> dict:
    code = ("import json; from sotshell.control import compiled; s = compiled.status(); s.pop('module', None); "
            "print(json.dumps(s))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, PYTHONPATH=str(ROOT), **env))
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not CAN_BUILD, reason="no C compiler or no Python headers: nothing to build")
def test_built_once_then_loaded_from_the_disk_cache(tmp_path):
    env = {"SOTSHELL_CACHE": str(tmp_path), "SOTSHELL_COMPILED": "on"}
    first = _status_in_a_new_process(env)
    assert first["available"] and first["built_s"] is not None and first["built_s"] > 0
    assert Path(first["path"]).is_relative_to(tmp_path)
    again = _status_in_a_new_process(env)
    assert again["available"] and again["built_s"] is None and again["path"] == first["path"]


def test_turned_off_it_says_so_and_the_solver_still_solves(tmp_path):
    st = _status_in_a_new_process({"SOTSHELL_COMPILED": "off", "SOTSHELL_CACHE": str(tmp_path)})
    assert st == {"available": False, "why": "SOTSHELL_COMPILED=off"}
    code = ("import numpy as np; from sotshell.control.solver import HierarchySolver; s = HierarchySolver(4); "
            "q = s.solve([(np.eye(2, 4), np.array([1.0, 2.0]))]); "
            "print(np.allclose(q, [1, 2, 0, 0], atol=1e-9), s.path)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, PYTHONPATH=str(ROOT), SOTSHELL_COMPILED="off"))
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["True", "fast"]


@needs_kernel
def test_arrays_the_kernel_cannot_read_are_solved_by_the_python_path():
    """A Fortran-ordered J, a read-only one, a float32 or Fortran `out`: the kernel refuses to read them (it
    never misreads memory) and the Python path solves them, the same answer as the C-ordered case."""
    rng = np.random.default_rng(5)
    J = rng.standard_normal((9, 12))
    e = rng.standard_normal(9)
    rows, lams = (3, 6), (1e-6, 1e-6)
    want = HierarchySolver(12).solve_stacked(J.copy(), e.copy(), rows, lams)
    readonly = J.copy()
    readonly.flags.writeable = False
    for Jx in (np.asfortranarray(J), readonly, J[:, ::1]):
        got = HierarchySolver(12).solve_stacked(Jx, e.copy(), rows, lams)
        assert np.array_equal(got, want)
    for out in (np.zeros(12, dtype=np.float32), np.zeros((12, 2))[:, 0]):
        got = HierarchySolver(12).solve_stacked(J.copy(), e.copy(), rows, lams, out=out)
        assert got is out and np.allclose(out, want, rtol=1e-6, atol=1e-6)
    kernel = compiled.hierarchy_fast()
    plan = HierarchySolver(12)
    plan.solve_stacked(J.copy(), e.copy(), rows, lams)
    fn, cap, rows_fn = next(iter(plan._plans.values())).native
    with pytest.raises(ValueError, match="float64"):
        fn(cap, J.astype(np.float32), e, np.zeros((9, 12)), np.zeros(12), 1e-12)
    with pytest.raises(ValueError, match="needed"):
        fn(cap, J[:2], e, np.zeros((9, 12)), np.zeros(12), 1e-12)
    with pytest.raises(ValueError, match="needed"):
        rows_fn(cap, J, e, np.zeros((9, 12)), np.zeros(12), 1e-10, 2)
    bad = J.copy()
    bad[4, 5] = np.nan
    assert rows_fn(cap, bad, e, np.zeros((9, 12)), np.zeros(12), 1e-10, 9) == (2, 0)  # (not finite: nothing done)
    assert kernel is not None


@pytest.mark.skipif(not CAN_BUILD, reason="no C compiler or no Python headers: nothing to build")
def test_a_cached_kernel_that_does_not_load_is_built_again(tmp_path):
    env = {"SOTSHELL_CACHE": str(tmp_path), "SOTSHELL_COMPILED": "on"}
    first = _status_in_a_new_process(env)
    Path(first["path"]).write_bytes(b"not a shared object")  # (a file cut short, say)
    again = _status_in_a_new_process(env)
    assert again["available"] and again["built_s"] is not None and again["path"] == first["path"]


@pytest.mark.skipif(not CAN_BUILD, reason="no C compiler or no Python headers: nothing to build")
def test_a_cache_that_cannot_be_written_still_gives_the_kernel(tmp_path):
    blocked = tmp_path / "file"
    blocked.write_text("a file where the cache's directory would be")
    st = _status_in_a_new_process({"SOTSHELL_CACHE": str(blocked), "SOTSHELL_COMPILED": "on"})
    assert st["available"] and st["built_s"] is not None and not Path(st["path"]).is_relative_to(blocked)
