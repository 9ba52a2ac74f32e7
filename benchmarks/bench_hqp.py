"""The HQP solver against DAQP's hierarchical mode on random hierarchies (5 levels, 40 variables, mixed
equalities and bounds: `benchmarks.hqp_problems`), both checked against the level-by-level reference.

Per seed: sotshell's cascade (cold: no active set), its warm start (the same problem again: the last active set,
the equality solver, the optimality checks), a warm start on a perturbed problem (the next tick of a
controller), and `daqp.solve` with `break_points` (DAQP 0.11 has no warm start across calls in hierarchical
mode). Accuracy: the largest difference of a level's optimal |w| from the reference.

Then a robot's problems: the HQPs talos-limits' stack solves tick after tick (joint limits > feet > CoM in the
support polygon > a hand out of reach > posture; `tests/test_inequality.py` captures them the same way), solved
in their order by each engine as a stack would (DAQP from the last solve's working set, as the DAQP engine does;
DAQP from scratch; sotshell's exact engine from its last active set), each timed, and every `--every`-th one
against the level-by-level reference: the largest excess of a level's |w| over the reference's, relative.

    python benchmarks/bench_hqp.py [--json FILE] [--seeds N] [--ticks N] [--every K]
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
        # the stacks' engine: DAQP, with the levels it cannot meet given slack variables or turned (found on the
        # first solve, which solves again; the second is a tick's)
        sd = HQPSolver(40, engine="daqp")
        sd.solve_levels(levels, damping=0.0)
        x_stack = sd.solve_levels(levels, damping=0.0)
        t_stack = _time(lambda sd=sd, levels=levels: sd.solve_levels(levels, damping=0.0), reps)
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
            "stack_daqp_us": t_stack, "stack_daqp_err": _err(levels, x_stack, norms),
        })
    return {"machine": machine(), "versions": versions(), "load": os.getloadavg(), "problems": rows}


def talos_limits_problems(ticks: int, engine: str = "daqp") -> list[tuple]:
    """The HQPs (J, lo, hi, rows, lams) of talos-limits' stack over `ticks` ticks, as it solved them with its HQP
    engine `engine` (DAQP's: the trajectory the figures here were measured on, the stacks' default until stop 43)."""
    return talos_limits_stack(ticks, engine)[0]


def talos_limits_stack(ticks: int, engine: str = "daqp") -> tuple[list[tuple], HQPSolver]:
    """`talos_limits_problems`, and the stack's own solver that solved them."""
    from benchmarks.engines.sotshell_engine import SotshellEngine
    from benchmarks.workloads import TALOS_LIMITS, Reference
    from sotshell.robots.model import load_robot

    robot = load_robot(TALOS_LIMITS.robot)
    eng = SotshellEngine(TALOS_LIMITS, robot, Reference(TALOS_LIMITS, robot))
    eng.pool.get("sot").hqp_engine = engine
    eng.step(0)
    solver = eng.pool.get("sot")._hqp
    seen: list[tuple] = []
    real = solver.solve

    def capture(J, lo, hi, rows, lams, q0=None, out=None):
        seen.append((J.copy(), lo.copy(), hi.copy(), rows, lams))
        return real(J, lo, hi, rows, lams, q0, out)

    solver.solve = capture
    for k in range(1, ticks + 1):
        eng.step(k)
    return seen, solver


ROBOT_ENGINES = (("daqp, warm", "daqp", True), ("daqp, from scratch", "daqp", False),
                 ("exact, warm", "exact", True))


def run_robot(ticks: int, every: int) -> dict:
    """Each engine on talos-limits' problems in their order: time per solve, and the relative excess of each
    level's |w| over the level-by-level reference on every `every`-th problem."""
    problems = talos_limits_problems(ticks)
    checked = list(range(every - 1, len(problems), every))
    refs = {}
    for i in checked:
        J, lo, hi, rows, _ = problems[i]
        refs[i] = reference(_levels(J, lo, hi, rows))[1]
    out = []
    for label, engine, warm in ROBOT_ENGINES:
        s = HQPSolver(problems[0][0].shape[1], engine=engine)
        s.warm = warm
        times, excess = [], None
        for i, (J, lo, hi, rows, lams) in enumerate(problems):
            if not warm:
                s.reset_aset()
            t0 = time.perf_counter()
            x = s.solve(J, lo, hi, rows, lams)
            times.append((time.perf_counter() - t0) * 1e6)
            if i in refs:
                levels = _levels(J, lo, hi, rows)
                gap = [(float(np.linalg.norm(slack(Jk, lk, hk, x))) - n) / max(1.0, n)
                       for (Jk, lk, hk), n in zip(levels, refs[i])]
                excess = gap if excess is None else [max(a, b) for a, b in zip(excess, gap)]
        steady = times[len(times) // 4:]
        out.append({"engine": label, "median_us": statistics.median(steady),
                    "p95_us": float(np.percentile(steady, 95)), "level_excess": excess})
    levels = ["limits", "feet", "CoM polygon", "hand", "posture"]
    return {"ticks": ticks, "checked": len(checked), "levels": levels,
            "reference_norms_last": refs[checked[-1]], "engines": out}


def _levels(J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...]) -> list:
    starts = np.cumsum((0,) + tuple(rows))
    return [(J[a:b], lo[a:b], hi[a:b]) for a, b in zip(starts[:-1], starts[1:])]


def table(res: dict) -> str:
    head = (f"{'seed':>4} {'rows':>4} {'cascade µs':>11} {'it':>4} {'err':>8} {'warm µs':>8} {'err':>8} "
            f"{'next µs':>8} {'path':>8} {'err':>8} {'daqp µs':>8} {'daqp err':>9} {'(hard rows)':>11} "
            f"{'stack µs':>9} {'stack err':>9}")
    lines = ["HQP: random hierarchies, 5 levels, 40 variables (errors: largest |w_k| difference from the "
             "level-by-level reference; stack: engine daqp as the stacks solve, its unmet levels given slack "
             "variables or turned to rows of one norm)", f"load {res['load'][0]:.2f}", head]
    for r in res["problems"]:
        lines.append(f"{r['seed']:>4} {r['rows']:>4} {r['cascade_us']:>11.0f} {r['cascade_iterations']:>4} "
                     f"{r['cascade_err']:>8.1e} {r['warm_us']:>8.0f} {r['warm_err']:>8.1e} "
                     f"{r['next_tick_us']:>8.0f} {r['next_tick_path']:>8} {r['next_tick_err']:>8.1e} "
                     f"{r['daqp_us']:>8.0f} {r['daqp_err']:>9.1e} {r['daqp_hard_rows_err']:>11.1e} "
                     f"{r['stack_daqp_us']:>9.0f} {r['stack_daqp_err']:>9.1e}")
    robot = res.get("talos_limits")
    if robot:
        lines += ["", f"HQP: talos-limits' own problems, {robot['ticks']} ticks solved in order (µs: the last three "
                  f"quarters), {robot['checked']} checked against the level-by-level reference (the excess of each "
                  "level's |w| over the reference's, relative to max(1, |w_ref|))",
                  f"{'engine':<34} {'median µs':>9} {'p95 µs':>8} " + " ".join(f"{n:>12}" for n in robot["levels"])]
        for e in robot["engines"]:
            lines.append(f"{e['engine']:<34} {e['median_us']:>9.1f} {e['p95_us']:>8.1f} "
                         + " ".join(f"{v:>12.1e}" for v in e["level_excess"]))
        lines.append("reference |w| per level at the last one checked: "
                     + ", ".join(f"{v:.4g}" for v in robot["reference_norms_last"]))
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results here (default benchmarks/results/bench_hqp.json)")
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--ticks", type=int, default=400, help="talos-limits' ticks captured (0: none)")
    ap.add_argument("--every", type=int, default=20, help="check every K-th of them against the reference")
    args = ap.parse_args(argv)
    res = run(args.seeds)
    if args.ticks > 0:
        res["talos_limits"] = run_robot(args.ticks, args.every)
    text = table(res)
    print(text)
    out = Path(args.json) if args.json else RESULTS / "bench_hqp.json"
    out.write_text(json.dumps(res, indent=1))
    out.with_suffix(".txt").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
