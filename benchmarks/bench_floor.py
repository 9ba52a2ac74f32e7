"""The floor of the control step: sotshell's graph against its own control written out by hand (no graph), and
the peers, on the equality workloads, in turns in one process.

Why: issue 20 asks for DAQP / sotshell >= 1.7 and mink, pink / sotshell >= 3. `sotshell-general` is the same
script with the stack's compiled program off (`sot.compile false`): the two give the same configuration to the bit
(reported), so their ratio is what the compiled stack (sotshell/control/stack_program.py) saves. The `flat` engine
(benchmarks/engines/flat_engine.py) is the same control as the graph's (the same Pinocchio calls, feature maths
and solver; its configuration is compared with the graph's at every step and the largest difference reported)
without entities, signals or time stamps: the best a compiled plan that keeps Pinocchio's Python bindings and
scipy's LAPACK can do. So `daqp / flat` is the most any such plan can reach, and `flat / sotshell` the share of
the step that is the graph's own. The flat step's solve is also timed alone (the captured rows, solved again).

    python benchmarks/bench_floor.py [--steps N] [--json FILE] [--table FILE]
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.engines import load_engine, missing  # noqa: E402
from benchmarks.machine import machine, versions  # noqa: E402

WORKLOADS = ("talos-paper-stack", "g1-8-tasks")
ENGINES = ("sotshell", "sotshell-general", "sotshell-python-solve", "flat", "daqp", "mink", "pink")
ROUNDS = 10


def _solve_alone(flat, n: int = 2000) -> tuple[float, float]:
    """The median time of the flat engine's last solve done again on its rows (µs): the solver's share, by its
    compiled kernel and by its Python path (in turns)."""
    captured = {}
    solver = flat.solver
    real = solver.solve_stacked

    def capture(J, e, rows, lams, q0=None, out=None):
        captured.update(J=J.copy(), e=e.copy(), rows=rows, lams=lams)
        return real(J, e, rows, lams, q0, out)

    solver.solve_stacked = capture
    try:
        flat.step(10**6)  # (a step at a far time: only its rows are kept)
    finally:
        solver.solve_stacked = real
    J, e0, rows, lams = captured["J"], captured["e"], captured["rows"], captured["lams"]
    out = np.zeros(J.shape[1])
    ts: dict[bool, list[int]] = {True: [], False: []}
    for _ in range(ROUNDS):
        for compiled in (True, False):
            solver.compiled = compiled
            solver.reset_plans()
            real(J, e0.copy(), rows, lams, None, out)
            for _ in range(n // ROUNDS):
                e = e0.copy()
                t0 = time.perf_counter_ns()
                real(J, e, rows, lams, None, out)
                ts[compiled].append(time.perf_counter_ns() - t0)
    solver.compiled = True
    solver.reset_plans()
    return statistics.median(ts[True]) / 1e3, statistics.median(ts[False]) / 1e3


def kernel_status() -> str:
    """The solver's compiled kernel, in words: where it was loaded from and what building it cost (this run)."""
    from sotshell.control import compiled

    st = compiled.status()
    if not st["available"]:
        return f"not available ({st['why']})"
    built = st["built_s"]
    return (f"built in this run in {built:.2f} s" if built is not None else "loaded from the disk cache") + \
        f", loaded in {st['load_s'] * 1e3:.2f} ms"


def run(name: str, steps: int) -> dict:
    from benchmarks.workloads import WORKLOADS as ALL
    from benchmarks.workloads import Reference
    from sotshell.robots.model import load_robot

    w = ALL[name]
    robot = load_robot(w.robot)
    ref = Reference(w, robot)
    engines = {e: load_engine(e, w, robot, ref) for e in ENGINES if not missing(e)}
    for eng in engines.values():
        for k in range(w.warmup):
            eng.step(k)
    times: dict[str, list[int]] = {e: [] for e in engines}
    worst = paths = kernel = 0.0
    chunk = steps // ROUNDS
    clock = time.perf_counter_ns
    gc.collect()
    k0 = w.warmup
    for _ in range(ROUNDS):
        for e, eng in engines.items():
            ts = times[e]
            for k in range(k0, k0 + chunk):
                t0 = clock()
                eng.step(k)
                ts.append(clock() - t0)
        k0 += chunk
        worst = max(worst, float(np.abs(engines["flat"].current_q() - engines["sotshell"].current_q()).max()))
        if "sotshell-general" in engines:  # (the compiled stack and the general path: the same bits)
            paths = max(paths, float(np.abs(engines["sotshell-general"].current_q() -
                                            engines["sotshell"].current_q()).max()))
        if "sotshell-python-solve" in engines:  # (the solver's kernel and its Python path: the same bits)
            kernel = max(kernel, float(np.abs(engines["sotshell-python-solve"].current_q() -
                                              engines["sotshell"].current_q()).max()))
    med = {e: statistics.median(v) / 1e3 for e, v in times.items()}
    p95 = {e: float(np.percentile(v, 95)) / 1e3 for e, v in times.items()}
    p99 = {e: float(np.percentile(v, 99)) / 1e3 for e, v in times.items()}
    solve, solve_python = _solve_alone(engines["flat"])
    return {"workload": name, "steps": chunk * ROUNDS, "median_us": med, "p95_us": p95, "p99_us": p99,
            "over_sotshell": {e: med[e] / med["sotshell"] for e in med},
            "over_flat": {e: med[e] / med["flat"] for e in med},
            "flat_solve_alone_us": solve, "flat_solve_alone_python_us": solve_python, "flat_vs_graph_max_dq": worst,
            "compiled_vs_general_max_dq": paths, "kernel_vs_python_solve_max_dq": kernel,
            "load": " ".join(f"{x:.2f}" for x in os.getloadavg())}


def table(result: dict) -> str:
    info = result["machine"]
    out = [f"The floor of the control step — {info['cpu']}, {info['cores']} cores, {info['date']}", "",
           "`sotshell`: the scripts through the graph, the stack compiled (the default); `general`: the same with "
           "`sot.compile false` (each feature's outputs pulled, stacked by its task); `python solve`: the same with "
           "the solver's fast path in Python instead of its compiled kernel (sotshell/control/compiled: "
           f"{result['kernel']}); `flat`: the graph's own control "
           "written out by hand (no entity, no signal), the same solver. Medians (µs), in turns, one process; the "
           "ratios are the peers' medians over sotshell's (issue 20: daqp >= 1.7, mink and pink >= 3).",
           "", "| workload | sotshell | general | python solve | flat (floor) | daqp | mink | pink | "
           "general / sotshell | python solve / sotshell | daqp / sotshell | mink / sotshell | pink / sotshell | "
           "flat / sotshell | daqp / flat | flat's solve alone (kernel / Python) | "
           "max abs(q_sotshell - q_general) | max abs(q_sotshell - q_python_solve) | max abs(q_flat - q_sotshell) | "
           "load |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in result["rows"]:
        med, over, flat = r["median_us"], r["over_sotshell"], r["over_flat"]
        us = [f"{med[e]:.0f}" if e in med else "—" for e in ENGINES]
        ratios = [f"{over[e]:.2f}" if e in over else "—"
                  for e in ("sotshell-general", "sotshell-python-solve", "daqp", "mink", "pink", "flat")]
        ratios.append(f"{flat['daqp']:.2f}" if "daqp" in flat else "—")
        paths = r.get("compiled_vs_general_max_dq")
        out.append(f"| {r['workload']} | " + " | ".join(us + ratios) +
                   f" | {r['flat_solve_alone_us']:.0f} / {r['flat_solve_alone_python_us']:.0f} | "
                   f"{'—' if paths is None else f'{paths:.1e}'} | {r['kernel_vs_python_solve_max_dq']:.1e} | "
                   f"{r['flat_vs_graph_max_dq']:.1e} | {r['load']} |")
    return "\n".join(out) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--json")
    ap.add_argument("--table")
    a = ap.parse_args()
    np.seterr(all="ignore")
    result = {"benchmark": "bench_floor", "machine": machine(),
              "versions": versions("numpy", "scipy", "pin", "daqp", "mink", "pin-pink"),
              "kernel": kernel_status(),
              "rows": [run(w, a.steps) for w in WORKLOADS]}
    text = table(result)
    print(text)
    if a.json:
        Path(a.json).write_text(json.dumps(result, indent=2) + "\n")
    if a.table:
        Path(a.table).write_text(text)


if __name__ == "__main__":
    main()
