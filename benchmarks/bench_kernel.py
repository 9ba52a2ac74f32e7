"""The solver's kernel, four ways: which mechanism the hierarchy's fast path should run on (issue 20, item 2).

The stacks are the benchmark workloads' own (`talos-paper-stack`, `g1-8-tasks`: J and ė* of one tick, captured
from sotshell's SOT after 100 steps; both take the fast path). Each mechanism computes the fast path of eq. 8-9
(sotshell/control/solver.py's docstring): one QR of the head levels' J^T, R^{-1} (its Frobenius norm: the
certificate), the damped block forward substitution by one Neumann correction, the null-space basis Z, the last
level's damped least squares by a Cholesky of B B^T + λ² I (and its inverse's norm: the certificate):

* `lapack`: `HierarchySolver.solve_stacked`'s Python path (`compiled = False`: scipy.linalg.lapack / blas called
  directly, 18 calls);
* `C`: the same calls from C (sotshell/control/compiled/hierarchy_fast.c, scipy's routines through their Cython
  capsules, one call a solve: the solver's default where a C compiler is), the same answer to the bit; its build
  (an empty disk cache) and its load in a new process are timed, and the reach demo's peak memory with it;
* `numpy`: the same algorithm through numpy's and scipy's high-level functions (np.linalg.qr, solve_triangular,
  cho_factor ...);
* `numba`: the same algorithm compiled by numba (`@njit(cache=True)`, Householder QR and the triangular
  algebra written out, one call per solve); its first compile (empty cache) and its load from the on-disk cache
  (a new process) are timed, and the memory it adds to a process (the reach demo's limit is 350 MB).

Each answer is compared to `lapack`'s (the certified solver). Run:

    python benchmarks/bench_kernel.py [--json FILE] [--table FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

WORKLOADS = ("talos-paper-stack", "g1-8-tasks")


def captured_stack(name: str) -> tuple[np.ndarray, np.ndarray, tuple[int, ...], tuple[float, ...]]:
    """J, ė*, rows and dampings of one tick of the workload's SOT (after 100 steps)."""
    from benchmarks.engines import load_engine
    from benchmarks.workloads import WORKLOADS as ALL
    from benchmarks.workloads import Reference
    from sotshell.robots.model import load_robot

    w = ALL[name]
    robot = load_robot(w.robot)
    eng = load_engine("sotshell", w, robot, Reference(w, robot))
    for k in range(100):
        eng.step(k)
    sot = next(e for e in eng.pool.entities.values() if e.class_name == "SOT")
    got: dict = {}
    real = sot.solve_rows

    def spy(J, e, rows, lams, n):
        got.update(J=J.copy(), e=e.copy(), rows=tuple(rows), lams=tuple(lams))
        return real(J, e, rows, lams, n)

    sot.solve_rows = spy
    eng.step(100)
    return got["J"], got["e"], got["rows"], got["lams"]


def head_of(rows: tuple[int, ...], n: int) -> tuple[int, int, int]:
    """(K, the head's rows; x0, x1: the rows of the first level that does not fit) as the fast path cuts."""
    K = 0
    r0 = 0
    for m in rows:
        if m == 0:
            continue
        if K + m > n:
            return K, r0, r0 + m
        K += m
        r0 += m
    return K, r0, r0


def lam_blocks(rows: tuple[int, ...], lams: tuple[float, ...], K: int) -> np.ndarray:
    """λ_i² on the diagonal blocks of the head (K x K), 0 elsewhere."""
    bd = np.zeros((K, K))
    r0 = 0
    for m, lam in zip(rows, lams):
        if m == 0:
            continue
        if r0 + m > K:
            break
        bd[r0 : r0 + m, r0 : r0 + m] = lam * lam
        r0 += m
    return bd


# -- plain numpy ---------------------------------------------------------------------------------------------
def fast_path_numpy(J, e, K, x0, x1, bd, lam_x):
    from scipy.linalg import cho_factor, cho_solve, solve_triangular

    n = J.shape[1]
    Q, R = np.linalg.qr(J[:K].T, mode="complete")
    Rk = R[:K, :K]
    rinv = solve_triangular(Rk, np.eye(K))
    cert = np.linalg.norm(rinv)
    y = e[:K] @ rinv
    y = y - ((rinv * bd) @ y) @ rinv
    qh = Q[:, :K] @ y
    if x1 == x0:
        return qh, cert
    Z = Q[:, K:]
    jx = J[x0:x1]
    bt = jx @ Z
    b = e[x0:x1] - jx @ qh
    G = bt.T @ bt + lam_x * lam_x * np.eye(n - K)
    c = cho_factor(G)
    yr = cho_solve(c, bt.T @ b)
    cert2 = np.linalg.norm(solve_triangular(c[0], np.eye(n - K), lower=c[1]))
    return qh + Z @ yr, cert + cert2


# -- numba ---------------------------------------------------------------------------------------------------
NUMBA_SOURCE = '''
import numpy as np
from numba import njit


@njit(cache=True)
def fast_path(J, e, K, x0, x1, bd, lam_x):
    n = J.shape[1]
    r = n - K
    # Householder QR of A = J_head^T (n x K) as dgeqr2, kept transposed (row c of At = column c of A: the
    # inner loops run over contiguous memory)
    At = J[:K].copy()
    V = np.zeros((K, n))  # reflector j in row j (v_j = 1)
    taus = np.zeros(K)
    for j in range(K):
        nrm = 0.0
        for i in range(j, n):
            nrm += At[j, i] * At[j, i]
        nrm = np.sqrt(nrm)
        a0 = At[j, j]
        alpha = -nrm if a0 >= 0 else nrm
        v0 = a0 - alpha
        V[j, j] = 1.0
        vv = 1.0
        for i in range(j + 1, n):
            V[j, i] = At[j, i] / v0
            vv += V[j, i] * V[j, i]
        tau = 2.0 / vv
        taus[j] = tau
        for c in range(j, K):
            s = 0.0
            for i in range(j, n):
                s += V[j, i] * At[c, i]
            s *= tau
            for i in range(j, n):
                At[c, i] -= s * V[j, i]
    # R^{-1} (upper triangular, by columns; R[a, b] = At[b, a])
    rinv = np.zeros((K, K))
    for c in range(K):
        rinv[c, c] = 1.0 / At[c, c]
        for q in range(c - 1, -1, -1):
            s = 0.0
            for k in range(q + 1, c + 1):
                s += At[k, q] * rinv[k, c]
            rinv[q, c] = -s / At[q, q]
    cert = np.sqrt(np.sum(rinv * rinv))
    y = e[:K] @ rinv
    ey = (rinv * bd) @ y
    y = y - ey @ rinv
    # W = Q [[y, 0], [0, I_r]] (n x (r + 1)), kept transposed: the reflectors applied from the last one
    Wt = np.zeros((r + 1, n))
    Wt[0, :K] = y
    for c in range(r):
        Wt[c + 1, K + c] = 1.0
    for j in range(K - 1, -1, -1):
        tau = taus[j]
        for c in range(r + 1):
            s = 0.0
            for i in range(j, n):
                s += V[j, i] * Wt[c, i]
            s *= tau
            for i in range(j, n):
                Wt[c, i] -= s * V[j, i]
    qh = Wt[0].copy()
    if x1 == x0:
        return qh, cert
    Zt = Wt[1:]  # Z^T (r x n)
    jx = J[x0:x1]
    bt = jx @ np.ascontiguousarray(Zt.T)
    b = e[x0:x1] - jx @ qh
    G = bt.T @ bt
    for i in range(r):
        G[i, i] += lam_x * lam_x
    L = np.linalg.cholesky(G)
    rhs = bt.T @ b
    w = np.zeros(r)  # L w = rhs, then L^T yr = w
    for i in range(r):
        s = rhs[i]
        for k in range(i):
            s -= L[i, k] * w[k]
        w[i] = s / L[i, i]
    yr = np.zeros(r)
    for i in range(r - 1, -1, -1):
        s = w[i]
        for k in range(i + 1, r):
            s -= L[k, i] * yr[k]
        yr[i] = s / L[i, i]
    linv = np.linalg.inv(L)
    cert2 = np.sqrt(np.sum(linv * linv))
    return qh + yr @ Zt, cert + cert2
'''


def numba_module(cache_dir: Path):
    """The numba kernel's module, written into cache_dir (its on-disk cache goes beside it)."""
    src = cache_dir / "sot_kernel_numba.py"
    src.write_text(NUMBA_SOURCE)
    sys.path.insert(0, str(cache_dir))
    import importlib

    return importlib.import_module("sot_kernel_numba")


def time_us(fns: dict, n: int = 3000, rounds: int = 10) -> dict:
    """The median time (us) of each function, timed in turns (n / rounds calls of each, then the next), so that a
    slow spell of the shared machine falls on all of them."""
    ts: dict = {k: [] for k in fns}
    for fn in fns.values():
        for _ in range(200):
            fn()
    for _ in range(rounds):
        for k, fn in fns.items():
            for _ in range(n // rounds):
                t0 = time.perf_counter_ns()
                fn()
                ts[k].append(time.perf_counter_ns() - t0)
    return {k: statistics.median(v) / 1e3 for k, v in ts.items()}


def c_kernel_costs(cache: Path) -> dict:
    """The C kernel's build (an empty disk cache), its load and first solve in a new process, and the reach demo's
    peak memory with it and with `SOTSHELL_COMPILED=off`."""
    code = ("import time, json, numpy as np\nt0 = time.perf_counter()\nfrom sotshell.control import compiled\n"
            "from sotshell.control.solver import HierarchySolver\ns = compiled.status()\n"
            "HierarchySolver(38).solve([(np.random.rand(20, 38), np.random.rand(20))])\n"
            "print(json.dumps({'available': s['available'], 'why': s.get('why'), 'built_s': s.get('built_s'), "
            "'first_solve_s': time.perf_counter() - t0}))")
    env = dict(os.environ, SOTSHELL_CACHE=str(cache / "c-cache"), PYTHONPATH=str(ROOT))
    runs = [json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                                      check=True).stdout.split("\n")[-2]) for _ in range(2)]
    out = {"available": runs[0]["available"], "why": runs[0]["why"], "build_s": runs[0]["built_s"],
           "new_process_import_and_first_solve_s": runs[1]["first_solve_s"]}
    if out["available"]:
        out["reach_peak_mb_with"] = reach_peak_mb(dict(os.environ), False)
        out["reach_peak_mb_off"] = reach_peak_mb(dict(os.environ, SOTSHELL_COMPILED="off"), False)
    return out


def reach_peak_mb(env: dict, with_kernel: bool) -> float:
    """The peak resident memory (MB) of `sotshell demos/reach.sot` in a fresh process, with or without the numba
    kernel loaded (from its cache) first: the issue's limit is 350 MB."""
    load = ("import numpy as np, sot_kernel_numba as k\n"
            "k.fast_path(np.random.rand(20, 38), np.random.rand(20), 12, 12, 20, np.zeros((12, 12)), 1e-6)\n"
            if with_kernel else "")
    code = (load + "import resource, tempfile, os\nfrom sotshell.shell.cli import main\n"
            "out = os.path.join(tempfile.mkdtemp(), 's.json')\n"
            f"assert main([{str(ROOT / 'demos' / 'reach.sot')!r}, '--summary', out]) == 0\n"
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    return int(out.stdout.split()[-1]) / 1024


def measure(name: str, nb, first: bool) -> tuple[dict, float | None]:
    """The four mechanisms on one workload's stack: times (us, in turns) and differences to `lapack`; the numba
    kernel's first call (compile) time when `first`."""
    from sotshell.control.solver import HierarchySolver

    J, e, rows, lams = captured_stack(name)
    n = J.shape[1]
    K, x0, x1 = head_of(rows, n)
    bd = lam_blocks(rows, lams, K)
    lam_x = lams[rows.index(x1 - x0, len([m for m in rows if m]) - 1)] if x1 > x0 else 0.0
    solver = HierarchySolver(n)
    solver.compiled = False
    kernel = HierarchySolver(n)
    out = np.zeros(n)
    out_c = np.zeros(n)

    def lapack_solve():
        return solver.solve_stacked(J, e.copy(), rows, lams, None, out=out)

    def c_solve():
        return kernel.solve_stacked(J, e.copy(), rows, lams, None, out=out_c)

    ref = lapack_solve().copy()
    qc = c_solve().copy()
    row = {"n": n, "rows": list(rows), "K": K, "path": solver.path, "head_solve": solver.head_solve,
           "lapack_calls": solver.lapack_calls,
           "c_kernel": next(iter(kernel._plans.values())).native is not None}
    if row["c_kernel"]:
        row["c_max_rel_diff"] = float(np.abs(qc - ref).max() / np.abs(ref).max())
    qn, _ = fast_path_numpy(J, e, K, x0, x1, bd, lam_x)
    row["numpy_max_rel_diff"] = float(np.abs(qn - ref).max() / np.abs(ref).max())
    secs = None
    if nb is not None:
        t0 = time.perf_counter()
        qb, _ = nb.fast_path(J, e, K, x0, x1, bd, lam_x)
        if first:
            secs = time.perf_counter() - t0
        row["numba_max_rel_diff"] = float(np.abs(qb - ref).max() / np.abs(ref).max())
    fns = {"lapack_us": lapack_solve, "numpy_us": lambda: fast_path_numpy(J, e, K, x0, x1, bd, lam_x)}
    if row["c_kernel"]:
        fns["c_us"] = c_solve
    if nb is not None:
        fns["numba_us"] = lambda: nb.fast_path(J, e, K, x0, x1, bd, lam_x)
    row.update(time_us(fns))
    return row, secs


def run() -> dict:
    res: dict = {"workloads": {}}
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp)
        env = dict(os.environ, NUMBA_CACHE_DIR=str(cache / "cache"), PYTHONPATH=f"{cache}:{ROOT}")
        os.environ["NUMBA_CACHE_DIR"] = env["NUMBA_CACHE_DIR"]
        try:
            t0 = time.perf_counter()
            nb = numba_module(cache)
            import_s = time.perf_counter() - t0
        except ImportError as e:
            nb, import_s = None, 0.0
            res["numba"] = f"not installed ({e})"
        res["c"] = c_kernel_costs(cache)
        compile_s = None
        for name in WORKLOADS:
            row, secs = measure(name, nb, compile_s is None)
            if secs is not None:
                compile_s = secs
            res["workloads"][name] = row
        if nb is not None:
            # a new process loading the kernel from the on-disk cache, and the memory numba adds
            code = ("import time, numpy as np\nt0 = time.perf_counter()\nimport sot_kernel_numba as k\n"
                    "J = np.random.rand(20, 38); e = np.random.rand(20); bd = np.zeros((12, 12))\n"
                    "k.fast_path(J, e, 12, 12, 20, bd, 1e-6)\nprint(time.perf_counter() - t0)")
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
            res["numba"] = {
                "version": versions("numba")["numba"],
                "import_s": import_s,
                "first_compile_s": compile_s,
                "cached_load_and_first_call_s": float(out.stdout.split()[-1]),
                "reach_peak_mb_without": reach_peak_mb(env, False),
                "reach_peak_mb_with": reach_peak_mb(env, True),
            }
    return res


def table(res: dict, info: dict) -> str:
    lines = [f"The hierarchy's fast path, four mechanisms — {info['cpu']}, {info['cores']} cores, {info['date']}, "
             f"load {' '.join(f'{x:.2f}' for x in os.getloadavg())}", "",
             "| workload | n | rows | lapack (Python path) µs | C kernel µs | numpy µs | numba µs | C / numpy / numba: "
             "max rel. diff to lapack |",
             "|---|---|---|---|---|---|---|---|"]
    nan = float("nan")
    for name, r in res["workloads"].items():
        lines.append(f"| {name} | {r['n']} | {r['rows']} | {r['lapack_us']:.1f} ({r['lapack_calls']} calls) | "
                     f"{r.get('c_us', nan):.1f} | {r['numpy_us']:.1f} | {r.get('numba_us', nan):.1f} | "
                     f"{r.get('c_max_rel_diff', nan):.1e} / {r['numpy_max_rel_diff']:.1e} / "
                     f"{r.get('numba_max_rel_diff', nan):.1e} |")
    c = res.get("c", {})
    if c.get("available"):
        first = c["new_process_import_and_first_solve_s"]
        lines += ["", f"C kernel (gcc, on first use): build {c['build_s']:.2f} s (an empty disk cache), a new process "
                      f"importing the solver, loading the kernel and solving once {first:.2f} s; "
                      f"peak memory of demos/reach.sot with it: {c['reach_peak_mb_with']:.0f} MB, with "
                      f"SOTSHELL_COMPILED=off: {c['reach_peak_mb_off']:.0f} MB (limit 350 MB)"]
    elif c:
        lines += ["", f"C kernel: not available ({c['why']})"]
    nb = res.get("numba")
    if isinstance(nb, dict):
        lines += ["", f"numba {nb['version']}: import {nb['import_s']:.2f} s, first compile "
                      f"{nb['first_compile_s']:.2f} s, a new process loading it from the cache and calling it once "
                      f"{nb['cached_load_and_first_call_s']:.2f} s; peak memory of demos/reach.sot: "
                      f"{nb['reach_peak_mb_without']:.0f} MB, with the numba kernel loaded: "
                      f"{nb['reach_peak_mb_with']:.0f} MB (limit 350 MB)"]
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json")
    ap.add_argument("--table")
    a = ap.parse_args()
    res = run()
    info = machine()
    text = table(res, info)
    print(text)
    if a.json:
        Path(a.json).write_text(json.dumps({"machine": info, "versions": versions("numpy", "scipy", "numba"),
                                            "kernel": res}, indent=2) + "\n")
    if a.table:
        Path(a.table).write_text(text)


if __name__ == "__main__":
    main()
