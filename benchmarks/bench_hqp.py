"""The HQP solver against DAQP's hierarchical mode on random hierarchies (5 levels, 40 variables, mixed
equalities and bounds: `benchmarks.hqp_problems`), both checked against the level-by-level reference.

Per seed: sotshell's cascade (cold: no active set), its warm start (the same problem again: the last active set,
the equality solver, the optimality checks), a warm start on a perturbed problem (the next tick of a
controller), and `daqp.solve` with `break_points` (DAQP 0.11 has no warm start across calls in hierarchical
mode). Accuracy: the largest difference of a level's optimal |w| from the reference.

    python benchmarks/bench_hqp.py [--json FILE] [--seeds N]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.hqp_problems import DaqpHierarchical, random_hierarchy, reference, slack  # noqa: E402
from benchmarks.machine import machine, versions  # noqa: E402
from sotshell.control.hqp import HQPSolver  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"


def _err(levels, x, norms) -> float:
    return max(abs(float(np.linalg.norm(slack(J, lo, hi, x))) - n) for (J, lo, hi), n in zip(levels, norms))


def _time(fn, reps: int) -> float:
    best = []
    for _ in range(reps):
        t0 = time.perf_counter()
        fn()
        best.append(time.perf_counter() - t0)
    return statistics.median(best) * 1e6


def run(seeds: int, reps: int = 5) -> dict:
    rows = []
    for seed in range(seeds):
        levels = random_hierarchy(seed)
        _, norms = reference(levels)
        rng = np.random.default_rng(1000 + seed)
        moved = [(J + 1e-4 * rng.normal(size=J.shape), lo + 1e-3, hi + 1e-3) for J, lo, hi in levels]
        _, norms_moved = reference(moved)
        s = HQPSolver(40)

        def cold(s: HQPSolver = s, levels: list = levels) -> np.ndarray:
            s.reset_aset()
            return s.solve_levels(levels, damping=0.0)

        x_cold = cold()
        iters = s.iterations
        t_cold = _time(cold, reps)
        s.solve_levels(levels, damping=0.0)
        x_warm = s.solve_levels(levels, damping=0.0)
        warm_path = s.path
        t_warm = _time(lambda s=s, levels=levels: s.solve_levels(levels, damping=0.0), reps)

        ticks = []
        for _ in range(reps):  # the next tick of a controller: the last active set, on moved rows
            s.reset_aset()
            s.solve_levels(levels, damping=0.0)
            t0 = time.perf_counter()
            x_next = s.solve_levels(moved, damping=0.0)
            ticks.append(time.perf_counter() - t0)
        next_path = s.path
        t_next = statistics.median(ticks) * 1e6
        d = DaqpHierarchical(levels)
        x_daqp = d.solve()
        t_daqp = _time(d.solve, reps)
        d.sense[:] = 0  # the rows as hard inequalities (DAQP still relaxes the levels it cannot meet)
        x_hard = d.solve()
        rows.append({
            "seed": seed,
            "rows": int(sum(J.shape[0] for J, _, _ in levels)),
            "reference_norms": norms,
            "cascade_us": t_cold, "cascade_iterations": iters, "cascade_err": _err(levels, x_cold, norms),
            "warm_us": t_warm, "warm_path": warm_path, "warm_err": _err(levels, x_warm, norms),
            "next_tick_us": t_next, "next_tick_path": next_path,
            "next_tick_err": _err(moved, x_next, norms_moved),
            "daqp_us": t_daqp, "daqp_err": _err(levels, x_daqp, norms),
            "daqp_hard_rows_err": _err(levels, x_hard, norms),
        })
    return {"machine": machine(), "versions": versions(), "load": os.getloadavg(), "problems": rows}


def table(res: dict) -> str:
    head = (f"{'seed':>4} {'rows':>4} {'cascade µs':>11} {'it':>4} {'err':>8} {'warm µs':>8} {'err':>8} "
            f"{'next µs':>8} {'path':>8} {'err':>8} {'daqp µs':>8} {'daqp err':>9} {'(hard rows)':>11}")
    lines = ["HQP: random hierarchies, 5 levels, 40 variables (errors: largest |w_k| difference from the "
             "level-by-level reference)", f"load {res['load'][0]:.2f}", head]
    for r in res["problems"]:
        lines.append(f"{r['seed']:>4} {r['rows']:>4} {r['cascade_us']:>11.0f} {r['cascade_iterations']:>4} "
                     f"{r['cascade_err']:>8.1e} {r['warm_us']:>8.0f} {r['warm_err']:>8.1e} "
                     f"{r['next_tick_us']:>8.0f} {r['next_tick_path']:>8} {r['next_tick_err']:>8.1e} "
                     f"{r['daqp_us']:>8.0f} {r['daqp_err']:>9.1e} {r['daqp_hard_rows_err']:>11.1e}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results here (default benchmarks/results/bench_hqp.json)")
    ap.add_argument("--seeds", type=int, default=8)
    args = ap.parse_args(argv)
    res = run(args.seeds)
    text = table(res)
    print(text)
    out = Path(args.json) if args.json else RESULTS / "bench_hqp.json"
    out.write_text(json.dumps(res, indent=1))
    out.with_suffix(".txt").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
