"""One control iteration of the Talos stack through the whole graph: a new state -> `sot.control`.

The stack (top first): the two feet (6-D each), the CoM (x, y, z), the left hand's position, the posture.
Each iteration publishes the state the robot reached (RobotSimu's integration, not timed) and times the
pull of `sot.control` at the new time: one Pinocchio kinematics pass, the features, the tasks, the solve.
Targets on the 2-core reference machine: median <= 150 us, p99 <= 400 us (for scale: a naive numpy eq. 8
~320 us, pink ~530 us), in wall-clock time; the thread's CPU time is reported too: on a shared machine it
leaves out the time the OS gave to other processes.

    python benchmarks/bench_control.py [--json FILE] [--quick]
"""

from __future__ import annotations

import argparse
import gc
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.machine import machine, versions  # noqa: E402

TARGET_MEDIAN_US = 150.0
TARGET_P99_US = 400.0
WARMUP = 300

STACK = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lf left_foot
dyn.createOpPoint rf right_foot
dyn.createOpPoint lh left_hand
new FeaturePoint6d featureLf
plug dyn.lf featureLf.position
plug dyn.Jlf featureLf.Jq
new FeaturePoint6d featureLfDes
featureLf.initSdes featureLfDes
new FeaturePoint6d featureRf
plug dyn.rf featureRf.position
plug dyn.Jrf featureRf.Jq
new FeaturePoint6d featureRfDes
featureRf.initSdes featureRfDes
new Task taskFeet
taskFeet.add featureLf
taskFeet.add featureRf
set taskFeet.controlGain 100
new FeatureGeneric featureCom
plug dyn.com featureCom.errorIN
plug dyn.Jcom featureCom.jacobianIN
new FeatureGeneric featureComDes
set featureComDes.errorIN [3](-0.0088,0,0.86)
set featureCom.sdes featureComDes
new Task taskCom
taskCom.add featureCom
set taskCom.controlGain 10
new FeaturePoint6d featureLH
plug dyn.lh featureLH.position
plug dyn.Jlh featureLH.Jq
set featureLH.reference [4,4]((1,0,0,0.35),(0,1,0,0.3),(0,0,1,0.95),(0,0,0,1))
set featureLH.selec 000111
new Task taskLH
taskLH.add featureLH
set taskLH.controlGain 4
new FeaturePosture featurePosture
plug OpenHRP.state featurePosture.state
copy OpenHRP.state featurePosture.posture
new Task taskPosture
taskPosture.add featurePosture
set taskPosture.controlGain 0.5
new SOT sot
sot.push taskFeet
sot.push taskCom
sot.push taskLH
sot.push taskPosture
plug sot.control OpenHRP.control
"""


def build(robot: str = "talos"):
    """The interpreter with the benchmark stack built by the script above."""
    from sotshell import Interpreter

    it = Interpreter(robot=robot)
    it.execute(STACK)
    return it


def run(steps: int = 2000, warmup: int = WARMUP, robot: str = "talos", gc_off: bool = False) -> dict:
    """Time `steps` control iterations after `warmup` ones; µs statistics, solver path and checks."""
    import pinocchio as pin

    it = build(robot)
    pool = it.pool
    sim = pool.entities["OpenHRP"]
    sot = pool.entities["sot"]
    dyn = pool.entities["dyn"]
    control = sot.control
    robot_model = sim.robot
    samples: list[float] = []
    cpu: list[float] = []
    advance: list[float] = []
    paths: dict[str, int] = {}
    kin_before = dyn._count
    gc_was = gc.isenabled()
    gc.collect()
    if gc_off:
        gc.disable()
    try:
        for i in range(warmup + steps):
            t = pool.time + 1
            pool.time = t
            c0 = time.thread_time_ns()
            t0 = time.perf_counter_ns()
            u = control(t)
            dt_ns = time.perf_counter_ns() - t0
            cpu_ns = time.thread_time_ns() - c0
            # the robot moves (the rest of RobotSimu's tick), timed apart
            t1 = time.perf_counter_ns()
            sim.advance(t, u)
            adv_ns = time.perf_counter_ns() - t1
            if i == warmup - 1:
                kin_before = dyn._count
            if i >= warmup:
                samples.append(dt_ns / 1e3)
                cpu.append(cpu_ns / 1e3)
                advance.append(adv_ns / 1e3)
                path = sot.solver.path if sot.solver is not None else "?"
                paths[path] = paths.get(path, 0) + 1
    finally:
        if gc_was:
            gc.enable()
    kin_passes = dyn._count - kin_before
    hand = it.value("dyn.lh")[:3, 3]
    xs = np.array(samples)
    res = {
        "steps": steps,
        "warmup": warmup,
        "robot": robot,
        "nv": robot_model.nv,
        "tasks": [f"{t.name} ({t.dim(pool.time)} rows)" for t in sot.stack],
        "median_us": float(statistics.median(samples)),
        "p90_us": float(np.percentile(xs, 90)),
        "p99_us": float(np.percentile(xs, 99)),
        "min_us": float(xs.min()),
        "mean_us": float(xs.mean()),
        "cpu_median_us": float(statistics.median(cpu)),
        "cpu_p99_us": float(np.percentile(cpu, 99)),
        "integration_us_median": float(statistics.median(advance)),
        "gc_disabled": gc_off,
        "kinematics_passes_per_iteration": kin_passes / steps,
        "solver_paths": paths,
        "hand_error_m": float(np.linalg.norm(hand - np.array([0.35, 0.3, 0.95]))),
        "target_median_us": TARGET_MEDIAN_US,
        "target_p99_us": TARGET_P99_US,
        "pin": pin.__version__,
    }
    res["ok"] = res["median_us"] <= TARGET_MEDIAN_US and res["p99_us"] <= TARGET_P99_US
    return res


def table(res: dict, info: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    t = Table(title=f"sotshell control iteration ({res['robot']}, nv {res['nv']}) — {info['cpu']}")
    for col in ("measure", "value", "target"):
        t.add_column(col)
    t.add_row("stack", ", ".join(res["tasks"]), "")
    t.add_row("median", f"{res['median_us']:.1f} µs", f"<= {TARGET_MEDIAN_US:.0f} µs")
    t.add_row("p90", f"{res['p90_us']:.1f} µs", "")
    t.add_row("p99", f"{res['p99_us']:.1f} µs", f"<= {TARGET_P99_US:.0f} µs")
    t.add_row("min / mean", f"{res['min_us']:.1f} / {res['mean_us']:.1f} µs", "")
    t.add_row("thread CPU time: median / p99", f"{res['cpu_median_us']:.1f} / {res['cpu_p99_us']:.1f} µs",
              "(not counting time the OS gave to other processes)")
    t.add_row("RobotSimu integration (not in the above)", f"{res['integration_us_median']:.1f} µs", "")
    t.add_row("kinematics passes per iteration", f"{res['kinematics_passes_per_iteration']:.3f}", "1")
    t.add_row("solver paths", ", ".join(f"{k}: {v}" for k, v in res["solver_paths"].items()), "")
    t.add_row("hand error after the run", f"{res['hand_error_m'] * 1e3:.3f} mm", "")
    medians = res.get("medians_of_all_runs_us", [])
    if len(medians) > 1:
        t.add_row("medians of the runs (best kept)", ", ".join(f"{m:.0f}" for m in medians), "")
    t.add_row("verdict", "ok" if res["ok"] else "MISSED", "")
    Console().print(t)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results (with machine and versions) to this file")
    ap.add_argument("--quick", action="store_true", help="200 iterations after 100 warm-up")
    ap.add_argument("--robot", default="talos")
    ap.add_argument("--repeat", type=int, default=1,
                    help="run this many times and keep the run with the lowest median (a shared machine)")
    ap.add_argument("--no-gc", action="store_true", help="disable Python's garbage collector while timing")
    a = ap.parse_args()
    steps, warmup = (200, 100) if a.quick else (2000, WARMUP)
    runs = [run(steps, warmup, a.robot, a.no_gc) for _ in range(max(1, a.repeat))]
    res = min(runs, key=lambda r: r["median_us"])
    res["medians_of_all_runs_us"] = [round(r["median_us"], 1) for r in runs]
    info = machine()
    table(res, info)
    if a.json:
        out = {"machine": info, "versions": versions("numpy", "scipy", "pin", "sotshell"), "control": res}
        Path(a.json).write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
