"""Where a tick's time goes: the graph's bookkeeping against the maths of each entity (issue 20's premise).

For each workload (`talos-paper-stack`, `g1-8-tasks`: benchmarks/workloads.py, sotshell's engine), in one
process, medians over many ticks of:

* `step`: the whole timed step of `python -m benchmarks` (set the moving references, `OpenHRP.tick()`);
* `pull`: `sot.control(t)` at a new time (the graph's walk: every output of the plan brought up to date);
* `flat`: the same outputs recomputed by a flat replay of the plan without any time-stamp or version check
  (what a compiled plan that keeps today's entity code would cost): pull − flat is the bookkeeping;
* each output's own computation, called alone (Dynamic's kinematics and op-points, the features, the SOT);
* the SOT's stacking (its control with the solve left out) and the solve (`HierarchySolver.solve_stacked`);
* the robot's integration (`advance`).

    python benchmarks/bench_breakdown.py [--json FILE] [--table FILE]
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

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

WORKLOADS = ("talos-paper-stack", "g1-8-tasks")


def median_us(fn, n: int = 2000, warm: int = 200) -> float:
    for _ in range(warm):
        fn()
    ts = []
    for _ in range(n):
        t0 = time.perf_counter_ns()
        fn()
        ts.append(time.perf_counter_ns() - t0)
    return statistics.median(ts) / 1e3


def breakdown(name: str) -> dict:
    from benchmarks.engines import load_engine
    from benchmarks.workloads import WORKLOADS as ALL
    from benchmarks.workloads import Reference
    from sotshell.graph import signal as S
    from sotshell.robots.model import load_robot

    w = ALL[name]
    robot = load_robot(w.robot)
    eng = load_engine("sotshell", w, robot, Reference(w, robot))
    k = [0]

    def step():
        eng.step(k[0])
        k[0] += 1

    res: dict = {"workload": name, "step_us": median_us(step)}
    pool, dev = eng.pool, eng.device
    sot = next(e for e in pool.entities.values() if e.class_name == "SOT")
    control = sot.control
    plan = control._plan
    flat_steps = []
    for o, fn, fed, pulled, _ in plan:
        copies = fed + tuple((d, d.source) for d in pulled if d.is_input and d.source is not None)
        flat_steps.append((o, fn, copies))
    versions_ = S._versions

    def flat(t):
        for o, fn, copies in flat_steps:
            for d, src in copies:
                d.value = src.value
                if src.version > d.version:
                    d.version = src.version
            if fn is not None:
                o.value = fn(t)
                o.version = o._seen = next(versions_)
            o.time = t
        return control.value

    def ticked(pull):
        def one():
            t = pool.time + 1
            pool.time = t
            t0 = time.perf_counter_ns()
            u = pull(t)
            dt = time.perf_counter_ns() - t0
            dev.advance(t, u)
            return dt
        return one

    for label, pull in (("pull_us", control.__call__), ("flat_us", flat)):
        one = ticked(pull)
        for _ in range(200):
            one()
        res[label] = statistics.median([one() for _ in range(2000)]) / 1e3
    res["bookkeeping_us"] = res["pull_us"] - res["flat_us"]
    t = pool.time
    outputs = {}
    for o, *_ in plan:
        if o._fn is not None and o is not control:
            outputs[o.fullname] = median_us(lambda fn=o._fn: fn(t), n=1000, warm=50)
    res["outputs_us"] = outputs
    res["entities_sum_us"] = sum(outputs.values())
    # the SOT: its stacking (the solve stubbed) and the solve alone
    captured: dict = {}
    real = sot.solve_rows

    def stub(J, e, rows, lams, n):
        captured.update(J=J.copy(), e=e.copy(), rows=rows, lams=lams)
        return sot._out

    sot.solve_rows = stub
    res["sot_stacking_us"] = median_us(lambda: sot._compute_control(t), n=1000)
    sot.solve_rows = real
    solver = sot.solver
    J, e = captured["J"], captured["e"]
    res["solve_us"] = median_us(lambda: solver.solve_stacked(J, e.copy(), captured["rows"], captured["lams"]), n=1000)
    u = control.value.copy()
    res["advance_us"] = median_us(lambda: dev.advance(t, u), n=1000)
    res["load"] = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return res


def table(rows: list[dict], info: dict) -> str:
    out = [f"Where a tick's time goes — {info['cpu']}, {info['cores']} cores, {info['date']} (medians, µs)", "",
           "| workload | step | pull (walk) | flat replay | bookkeeping | entities' own | SOT stacking | solve | "
           "advance | load |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['workload']} | {r['step_us']:.0f} | {r['pull_us']:.0f} | {r['flat_us']:.0f} | "
                   f"{r['bookkeeping_us']:.0f} | {r['entities_sum_us']:.0f} | {r['sot_stacking_us']:.0f} | "
                   f"{r['solve_us']:.0f} | {r['advance_us']:.0f} | {r['load']} |")
    for r in rows:
        out += ["", f"{r['workload']}: each output's own computation (µs)", ""]
        out += [f"    {v:6.1f}  {k}" for k, v in sorted(r["outputs_us"].items(), key=lambda kv: -kv[1])]
    return "\n".join(out) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json")
    ap.add_argument("--table")
    a = ap.parse_args()
    np.seterr(all="ignore")
    rows = [breakdown(w) for w in WORKLOADS]
    info = machine()
    text = table(rows, info)
    print(text)
    if a.json:
        Path(a.json).write_text(json.dumps({"machine": info, "versions": versions("numpy", "scipy", "pin"),
                                            "breakdown": rows}, indent=2) + "\n")
    if a.table:
        Path(a.table).write_text(text)


if __name__ == "__main__":
    main()
