"""`talos-limits`: joint limits + feet + CoM in the support polygon + a hand target out of reach + posture, on
Talos, for sotshell (strict HQP through its signal graph), DAQP's hierarchical QP and mink (weighted QP with
`ConfigurationLimit`, `VelocityLimit` and a support-polygon `Limit`), on the same rows.

Per engine: the time per step (median, p95, p99; the timed step as in `python -m benchmarks`), and, measured
after every step on the configuration reached (untimed, one Pinocchio evaluator): the largest joint-limit
violation, the largest joint speed over its limit, the feet's largest error, the CoM's smallest margin in the
support polygon (negative: outside), and the hand's distance to its (unreachable) target at the end. The
engines take turns of steps/50 steps, so that a slow spell of the shared machine falls on all of them.

    python benchmarks/bench_limits.py [--quick] [--json FILE]    (also: python -m benchmarks --only talos-limits)
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import sys
import time
import traceback
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.engines import ENGINES, load_engine, missing  # noqa: E402
from benchmarks.machine import machine, versions  # noqa: E402
from benchmarks.workloads import (  # noqa: E402
    POLYGON_MARGIN,
    ROUNDS,
    TALOS_LIMITS,
    Reference,
    TaskEvaluator,
    Workload,
)

RESULTS = ROOT / "benchmarks" / "results"


def _engine_turns(row: dict[str, Any], workload: Workload, robot, ref: Reference, chunk: int):
    name = row["engine"]
    absent = missing(name)
    if absent:
        row.update(status="not installed", detail=f"missing module(s): {', '.join(absent)}")
        return
    ev = TaskEvaluator(ref)
    model = robot.model
    vmax = model.velocityLimit[6:]
    try:
        engine = load_engine(name, workload, robot, ref)
        for k in range(workload.warmup):
            engine.step(k)
        times: list[float] = []
        worst_limit = worst_speed = worst_feet = 0.0
        min_margin = np.inf
        q_prev = engine.current_q()
        clock = time.perf_counter_ns
        gc.collect()
        first = workload.warmup
        for i, k in enumerate(range(first, first + workload.steps)):
            t0 = clock()
            engine.step(k)
            times.append((clock() - t0) / 1000.0)
            q = engine.current_q()
            e = ev.errors(q, (k + 1) * workload.dt)
            worst_limit = max(worst_limit, ev.joint_limit_violation(q))
            worst_feet = max(worst_feet, e["left_foot"]["pos"], e["right_foot"]["pos"])
            min_margin = min(min_margin, e["polygon"]["margin"])
            v = pin.difference(model, q_prev, q)[6:] / workload.dt
            worst_speed = max(worst_speed, float(np.max(np.abs(v) - vmax)))
            q_prev = q
            if (i + 1) % chunk == 0 and i + 1 < workload.steps:
                yield
        a = np.asarray(times)
        row.update(status="ok", step_us={"median": float(np.median(a)), "p95": float(np.percentile(a, 95)),
                                         "p99": float(np.percentile(a, 99)), "mean": float(a.mean())},
                   joint_limit_violation_max_rad=worst_limit, joint_speed_over_limit_max_rad_s=max(worst_speed, 0.0),
                   feet_error_max_m=worst_feet, polygon_margin_min_m=float(min_margin),
                   hand_error_end_m=float(e["left_hand"]["pos"]), info=engine.info())
    except Exception as err:  # an engine that fails is reported, the others still run
        row.update(status="failed", detail=f"{type(err).__name__}: {err}", traceback=traceback.format_exc(limit=4))


def run_limits(workload: Workload = TALOS_LIMITS, engines: list[str] | None = None) -> dict[str, Any]:
    """Every engine of the workload on the same model and references, taking turns."""
    from sotshell.robots.model import load_robot

    robot = load_robot(workload.robot)
    ref = Reference(workload, robot)
    # (the workload's engines, or those asked: `sotshell-general` too, the stack's general path beside the compiled one)
    names = list(workload.engines) if engines is None else [e for e in engines if e in ENGINES]
    rows = [{"engine": n, "strict": ENGINES[n].strict, "version": versions(ENGINES[n].dist)[ENGINES[n].dist]}
            for n in names]
    chunk = max(1, workload.steps // ROUNDS)
    turns = [_engine_turns(r, workload, robot, ref, chunk) for r in rows]
    while turns:
        for t in list(turns):
            if next(t, StopIteration) is StopIteration:
                turns.remove(t)
    base = next((r for r in rows if r["engine"] == "sotshell" and r["status"] == "ok"), None)
    for r in rows:
        r["ratio_to_sotshell"] = (r["step_us"]["median"] / base["step_us"]["median"]
                                  if base is not None and r["status"] == "ok" else None)
    return {"kind": "limits", "status": "ok", "description": workload.description, "robot": workload.robot,
            "nv": robot.nv, "rate_hz": workload.rate_hz, "steps": workload.steps, "warmup": workload.warmup,
            "polygon_margin_asked_m": POLYGON_MARGIN, "engines": rows, "load": os.getloadavg()}


def table(res: dict[str, Any]) -> str:
    lines = [f"talos-limits — {res['description']}",
             f"{res['steps']} steps after {res['warmup']} warm-up, {res['rate_hz']:g} Hz, nv {res['nv']}, "
             f"load {res['load'][0]:.2f}; the polygon margin asked is {res['polygon_margin_asked_m'] * 100:g} cm",
             f"{'engine':<9} {'prio':<8} {'median µs':>10} {'p95 µs':>9} {'× sotshell':>10} {'limit viol rad':>14} "
             f"{'speed over':>10} {'feet err m':>10} {'CoM margin m':>12} {'hand err m':>10}"]
    for r in res["engines"]:
        prio = "strict" if r["strict"] else "weighted"
        if r["status"] != "ok":
            lines.append(f"{r['engine']:<9} {prio:<8} {r['status']}: {r.get('detail', '')}")
            continue
        s = r["step_us"]
        lines.append(f"{r['engine']:<9} {prio:<8} {s['median']:>10.1f} {s['p95']:>9.1f} "
                     f"{r['ratio_to_sotshell']:>10.2f} {r['joint_limit_violation_max_rad']:>14.2e} "
                     f"{r['joint_speed_over_limit_max_rad_s']:>10.2e} {r['feet_error_max_m']:>10.2e} "
                     f"{r['polygon_margin_min_m']:>12.4f} {r['hand_error_end_m']:>10.3f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced step counts")
    ap.add_argument("--json", help="write the results here (default benchmarks/results/bench_limits.json)")
    ap.add_argument("--engines", help="comma-separated engines (default: the workload's; sotshell-general: the "
                                      "stack's general path)")
    args = ap.parse_args(argv)
    wl = TALOS_LIMITS.quick() if args.quick else TALOS_LIMITS
    res = run_limits(wl, args.engines.split(",") if args.engines else None)
    res["machine"] = machine()
    text = table(res)
    print(text)
    out = Path(args.json) if args.json else RESULTS / "bench_limits.json"
    out.write_text(json.dumps(res, indent=1, default=str))
    out.with_suffix(".txt").write_text(text + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
