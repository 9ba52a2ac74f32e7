"""Whole-body IK benchmarks: sotshell against pink, mink and DAQP's hierarchical QP.

    python -m benchmarks [--quick] [--only WORKLOAD] [--engines a,b] [--steps N [--warmup M]] [--json FILE]

Every engine of a workload runs in this process, one after the other, on the same model, the same
references and the same number of steps (benchmarks/workloads.py). Per engine: median, p95 and p99 of the
time per step (after the warm-up), the task errors at the end, and the ratio to sotshell (the engine's
median over sotshell's: below 1 is faster than sotshell). An engine whose package is not installed gets a
row that says so.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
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
    FULL_TICK_TICKS,
    GRAPH_OVERHEAD_TICKS,
    ROUNDS,
    WORKLOADS,
    Reference,
    TaskEvaluator,
    Workload,
)

DISTS = (
    "sotshell",
    "numpy",
    "scipy",
    "pin",
    "mujoco",
    "example-robot-data",
    "pin-pink",
    "mink",
    "daqp",
    "qpsolvers",
)
REACH = ROOT / "demos" / "reach.sot"
SAMPLE_EVERY = 10  # task errors are sampled (untimed) every this many timed steps for the run's maximum
CONVENTIONS = (
    "kinematic robot; step k aims at the references at t = (k+1) dt, dead-beat gain (pink/mink gain 1, "
    "SoT controlGain = rate); errors by one Pinocchio evaluator on the configuration each engine reaches; "
    f"engines run in one process, taking turns of steps/{ROUNDS} timed steps each (each keeps its own state), so "
    "that a slow spell of the shared machine falls on all of them; step times are wall-clock per step "
    "(perf_counter_ns), after the warm-up, with Python's garbage collector left on"
)


def percentiles(samples: list[float]) -> dict[str, float]:
    """median, p95, p99, mean, min and max of a list of samples."""
    a = np.asarray(samples, dtype=float)
    return {
        "median": float(np.median(a)),
        "p95": float(np.percentile(a, 95)),
        "p99": float(np.percentile(a, 99)),
        "mean": float(a.mean()),
        "min": float(a.min()),
        "max": float(a.max()),
    }


def _max_errors(errors: dict[str, dict[str, float]]) -> tuple[float, float]:
    pos = [e["pos"] for e in errors.values() if "pos" in e]
    rot = [e["rot"] for e in errors.values() if "rot" in e]
    return (max(pos) if pos else 0.0), (max(rot) if rot else 0.0)


def run_engine(name: str, workload: Workload, robot, ref: Reference) -> dict[str, Any]:
    """One engine on one workload: warm-up, timed steps, errors at the end. Never raises."""
    row = new_row(name)
    for _ in engine_rounds(row, workload, robot, ref, workload.steps):
        pass
    return row


def new_row(name: str) -> dict[str, Any]:
    info = ENGINES[name]
    return {"engine": name, "strict": info.strict, "version": versions(info.dist)[info.dist]}


def engine_rounds(row: dict[str, Any], workload: Workload, robot, ref: Reference, chunk: int):
    """Run one engine on a workload, pausing (yield) after every `chunk` timed steps, so that the engines
    of a workload can take turns and a slow spell of a shared machine falls on all of them; fills `row`."""
    name = row["engine"]
    absent = missing(name)
    if absent:
        row.update(status="not installed", detail=f"missing module(s): {', '.join(absent)}")
        return
    evaluator = TaskEvaluator(ref)
    try:
        engine = load_engine(name, workload, robot, ref)
        for k in range(workload.warmup):
            engine.step(k)
        times: list[float] = []
        run_pos = run_rot = 0.0
        gc.collect()
        clock = time.perf_counter_ns
        first = workload.warmup
        model = robot.model
        vmax = model.velocityLimit[6:]
        speed = 0.0
        q_before = None
        for i, k in enumerate(range(first, first + workload.steps)):
            sample = i % SAMPLE_EVERY == SAMPLE_EVERY - 1
            if sample:
                q_before = engine.current_q()
            t0 = clock()
            engine.step(k)
            times.append((clock() - t0) / 1000.0)
            if (i + 1) % chunk == 0 and i + 1 < workload.steps:
                yield
            if sample:
                q_after = engine.current_q()
                p, r = _max_errors(evaluator.errors(q_after, (k + 1) * workload.dt))
                run_pos, run_rot = max(run_pos, p), max(run_rot, r)
                v = pin.difference(model, q_before, q_after)[6:] / workload.dt
                speed = max(speed, float(np.max(np.abs(v) / vmax)))
        q = engine.current_q()
        t_end = (first + workload.steps) * workload.dt
        errors = evaluator.errors(q, t_end)
        pos, rot = _max_errors(errors)
        within = evaluator.within(errors)
        row.update(
            status="ok",
            steps=workload.steps,
            warmup=workload.warmup,
            step_us=percentiles(times),
            errors_end=errors,
            max_pos_error_end_m=pos,
            max_rot_error_end_rad=rot,
            max_pos_error_run_m=max(run_pos, pos),
            max_rot_error_run_rad=max(run_rot, rot),
            within_tolerance=within,
            reached=all(within.values()),
            joint_limit_violation_rad=evaluator.joint_limit_violation(q),
            joint_speed_over_limit_max=speed,
            info=engine.info(),
        )
    except Exception as e:  # an engine that fails is reported, the others still run
        row.update(
            status="failed", detail=f"{type(e).__name__}: {e}", traceback=traceback.format_exc(limit=4)
        )


def run_ik_workload(workload: Workload, engines: list[str] | None = None) -> dict[str, Any]:
    """Every engine of a workload, one after the other, on the same robot model and references."""
    from sotshell.robots.model import load_robot

    robot = load_robot(workload.robot)
    ref = Reference(workload, robot)
    names = [e for e in workload.engines if engines is None or e in engines]
    rows = [new_row(n) for n in names]
    chunk = max(1, workload.steps // ROUNDS)
    turns = [engine_rounds(r, workload, robot, ref, chunk) for r in rows]
    while turns:  # the engines take turns, `chunk` steps each
        for t in list(turns):
            if next(t, StopIteration) is StopIteration:
                turns.remove(t)
    base = next((r for r in rows if r["engine"] == "sotshell" and r["status"] == "ok"), None)
    for r in rows:
        r["ratio_to_sotshell"] = (
            r["step_us"]["median"] / base["step_us"]["median"]
            if base is not None and r["status"] == "ok"
            else None
        )
    tasks = [
        {
            "name": t.name,
            "kind": t.kind,
            "frame": t.frame,
            "level": t.level,
            "weight": t.weight,
            "tolerance_m": t.tolerance,
            "tolerance_rad": t.rot_tolerance,
            "moving": t.motion is not None,
        }
        for t in workload.tasks
    ]
    return {
        "kind": "ik",
        "status": "ok",
        "description": workload.description,
        "robot": workload.robot,
        "nv": robot.nv,
        "rate_hz": workload.rate_hz,
        "dt_s": workload.dt,
        "steps": workload.steps,
        "warmup": workload.warmup,
        "joint_limits": workload.limits,
        "tasks": tasks,
        "engines": rows,
        "conventions": CONVENTIONS,
    }


def run_graph_overhead(ticks: int) -> dict[str, Any]:
    """100 chained Add<vector>: ns per recomputed signal and per cached read (benchmarks/bench_graph.py)."""
    from benchmarks.bench_graph import graph_overhead

    try:
        g = graph_overhead(ticks)
    except Exception as e:
        return {"kind": "graph", "status": "failed", "detail": f"{type(e).__name__}: {e}"}
    return {
        "kind": "graph",
        "status": "ok",
        "ticks": ticks,
        "chain": 100,
        "recompute_ns": {"median": g["recompute_ns_median"], "p99": g["recompute_ns_p99"]},
        "cached_read_ns": {"median": g["cached_read_ns_median"], "p99": g["cached_read_ns_p99"]},
        "numpy_add_ns": g["numpy_add_ns"],
        "numpy_add_paired_ns": g["numpy_add_paired_ns"],
        "recompute_over_numpy_add": g["recompute_over_numpy_add"],
        "targets_ns": {"recompute": 1000, "cached_read": 200},
        "target_ratio": 2.0,
    }


def _shown(path: Path) -> str:
    """A path relative to the repository when it is inside it."""
    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def _find_device(it) -> Any:
    """The script's robot: a MuJoCo `Device` if there is one, else any device entity (RobotSimu)."""
    devices = [
        e for e in it.pool.entities.values() if getattr(e, "kind", "") == "device" and hasattr(e, "tick")
    ]
    devices.sort(key=lambda e: e.class_name != "Device")
    return devices[0] if devices else None


def run_full_tick(ticks: int, script: Path = REACH) -> dict[str, Any]:
    """demos/reach.sot on MuJoCo: ticks per second and real-time factor of the whole tick (graph + physics).

    The script runs first as written (its own ticks are the warm-up); then `ticks` more ticks are timed one
    by one, each the device's `tick()` (what `OpenHRP.inc` does): the graph pull, the SOT, the physics.
    """
    shown = _shown(script)
    if not script.is_file():
        return {"kind": "tick", "status": f"{shown} not found"}
    try:
        from sotshell import Interpreter

        it = Interpreter()
        it.run_file(script)
        device = _find_device(it)
        if device is None:
            return {"kind": "tick", "status": "failed", "detail": f"{script.name} creates no device"}
        if getattr(device, "running", False):
            device.stop()
        warm = int(it.pool.time)
        times: list[float] = []
        clock = time.perf_counter_ns
        gc.collect()
        for _ in range(ticks):
            t0 = clock()
            device.tick()
            times.append((clock() - t0) / 1000.0)
        period = float(device.dt)
        total = sum(times) / 1e6
        return {
            "kind": "tick",
            "status": "ok",
            "script": shown,
            "device": f"{device.name} ({device.class_name})",
            "warmup_ticks": warm,
            "ticks": ticks,
            "period_s": period,
            "tick_us": percentiles(times),
            "ticks_per_s": ticks / total,
            "real_time_factor": ticks * period / total,
        }
    except Exception as e:
        return {"kind": "tick", "status": "failed", "detail": f"{type(e).__name__}: {e}"}


def run(
    quick: bool = False,
    only: str | None = None,
    engines: list[str] | None = None,
    sizes: dict[str, tuple[int, int]] | None = None,
) -> dict[str, Any]:
    """Every workload (or `only` one); `sizes` overrides (steps, warm-up) per workload (tiny test runs)."""
    size = "quick" if quick else "full"
    results: dict[str, Any] = {}
    for name, wl in WORKLOADS.items():
        if only is not None and name != only:
            continue
        t0 = time.perf_counter()
        if name == "graph-overhead":
            res = run_graph_overhead(
                sizes[name][0] if sizes and name in sizes else GRAPH_OVERHEAD_TICKS[size]
            )
        elif name == "full-tick":
            res = run_full_tick(sizes[name][0] if sizes and name in sizes else FULL_TICK_TICKS[size])
        elif name == "talos-limits":  # its own measures (limits, feet, polygon at every step): bench_limits
            from benchmarks.bench_limits import run_limits

            assert wl is not None
            w = wl.sized(*sizes[name]) if sizes and name in sizes else (wl.quick() if quick else wl)
            res = run_limits(w, engines)
        else:
            assert wl is not None
            w = wl.sized(*sizes[name]) if sizes and name in sizes else (wl.quick() if quick else wl)
            res = run_ik_workload(w, engines)
        res["wall_s"] = time.perf_counter() - t0
        results[name] = res
    return {"machine": machine(), "versions": versions(*DISTS), "quick": quick, "workloads": results}


# -- presentation -----------------------------------------------------------------------------------------


def _fmt(x: float | None, digits: int = 1) -> str:
    return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def tables(res: dict[str, Any]) -> list:
    """The rich tables of a result (one per workload); details of engines that did not run go in captions."""
    from rich.table import Table

    out = []
    for name, w in res["workloads"].items():
        notes: list[str] = []
        if w["kind"] == "ik":
            t = Table(
                title=f"{name} — {w['description']}\n{w['steps']} steps after {w['warmup']} warm-up, "
                f"{w['rate_hz']:g} Hz, nv {w['nv']}",
                title_justify="left",
            )
            for col in (
                "engine",
                "priorities",
                "median µs",
                "p95 µs",
                "p99 µs",
                "pos err end µm",
                "rot err end µrad",
                "targets",
                "× sotshell",
                "status",
            ):
                t.add_column(col, justify="left" if col in ("engine", "priorities", "status") else "right")
            for r in w["engines"]:
                prio = "strict" if r["strict"] else "weighted"
                if r["status"] != "ok":
                    t.add_row(r["engine"], prio, "", "", "", "", "", "", "", r["status"])
                    notes.append(f"{r['engine']}: {r['status']}: {r.get('detail', '')}")
                    continue
                s = r["step_us"]
                ratio = r["ratio_to_sotshell"]
                t.add_row(
                    r["engine"],
                    prio,
                    _fmt(s["median"]),
                    _fmt(s["p95"]),
                    _fmt(s["p99"]),
                    _fmt(r["max_pos_error_end_m"] * 1e6, 2),
                    _fmt(r["max_rot_error_end_rad"] * 1e6, 2),
                    "reached" if r["reached"] else "MISSED",
                    "—" if ratio is None else f"{ratio:.2f}",
                    f"ok {r['version']}",
                )
        elif w["kind"] == "limits":
            t = Table(title=f"{name} — {w['description']}\n{w['steps']} steps after {w['warmup']} warm-up, "
                      f"{w['rate_hz']:g} Hz, nv {w['nv']}", title_justify="left")
            for col in ("engine", "priorities", "median µs", "p95 µs", "× sotshell", "limit viol rad",
                        "feet err µm", "CoM margin mm", "hand err m", "status"):
                t.add_column(col)
            for r in w["engines"]:
                prio = "strict" if r["strict"] else "weighted"
                if r["status"] != "ok":
                    t.add_row(r["engine"], prio, "", "", "", "", "", "", "", r["status"])
                    notes.append(f"{r['engine']}: {r['status']}: {r.get('detail', '')}")
                    continue
                t.add_row(r["engine"], prio, _fmt(r["step_us"]["median"]), _fmt(r["step_us"]["p95"]),
                          f"{r['ratio_to_sotshell']:.2f}", f"{r['joint_limit_violation_max_rad']:.1e}",
                          _fmt(r["feet_error_max_m"] * 1e6, 1), _fmt(r["polygon_margin_min_m"] * 1e3, 1),
                          _fmt(r["hand_error_end_m"], 3), f"ok {r['version']}")
        elif w["kind"] == "graph":
            t = Table(title=f"{name} — chain of 100 Add<vector>", title_justify="left")
            for col in ("measure", "median ns", "p95 ns", "p99 ns", "target", "median met"):
                t.add_column(col)
            if w["status"] == "ok":
                for label, key, target in (("recomputed signal", "recompute_ns", 1000),
                                           ("cached read", "cached_read_ns", 200)):
                    med = w[key]["median"]
                    t.add_row(label, _fmt(med, 0), "—", _fmt(w[key]["p99"], 0), f"<= {target} ns",
                              "yes" if med <= target else "no")
                t.add_row("numpy add of a 3-vector (scale)", _fmt(w["numpy_add_ns"], 0), "", "", "", "")
                if "recompute_over_numpy_add" in w:
                    r = w["recompute_over_numpy_add"]
                    t.add_row("recomputed / numpy add timed after each pull", f"{r:.2f}",
                              f"(add {_fmt(w['numpy_add_paired_ns'], 0)} ns)", "", "<= 2", "yes" if r <= 2.0 else "no")
            else:
                t.add_row("", "", "", "", "", w["status"])
                notes.append(w.get("detail", ""))
        else:
            t = Table(title=f"{name} — demos/reach.sot on MuJoCo", title_justify="left")
            for col in ("median µs", "p95 µs", "p99 µs", "ticks/s", "real-time factor", "status"):
                t.add_column(col)
            if w["status"] == "ok":
                s = w["tick_us"]
                t.add_row(
                    _fmt(s["median"]),
                    _fmt(s["p95"]),
                    _fmt(s["p99"]),
                    _fmt(w["ticks_per_s"], 0),
                    _fmt(w["real_time_factor"], 2),
                    "ok",
                )
            else:
                t.add_row("", "", "", "", "", w["status"])
                if "detail" in w:
                    notes.append(w["detail"])
        notes = [n for n in notes if n]
        if notes:
            t.caption = "\n".join(notes)
            t.caption_justify = "left"
        out.append(t)
    return out


def print_tables(res: dict[str, Any]) -> None:
    from rich.console import Console

    console = Console(width=max(Console().width, 150))
    m, v = res["machine"], res["versions"]
    console.print(
        f"[bold]sotshell benchmarks[/] — {m['cpu']}, {m['cores']} cores, {m['platform']}, "
        f"Python {v['python']}"
    )
    console.print(", ".join(f"{k} {val}" for k, val in v.items() if k != "python"))
    for t in tables(res):
        console.print(t)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="reduced step counts (under a minute)")
    ap.add_argument("--only", choices=list(WORKLOADS), help="run one workload")
    ap.add_argument("--engines", help="comma-separated subset of engines (default: all)")
    ap.add_argument(
        "--steps", type=int, help="timed steps (ticks) of every workload instead of its own count"
    )
    ap.add_argument(
        "--warmup", type=int, help="warm-up steps of the IK workloads (with --steps; default 10%%)"
    )
    ap.add_argument("--json", metavar="FILE", help="write the results as JSON")
    a = ap.parse_args(argv)
    engines = [e.strip() for e in a.engines.split(",")] if a.engines else None
    if engines:
        unknown = [e for e in engines if e not in ENGINES]
        if unknown:
            ap.error(f"unknown engine(s) {', '.join(unknown)}; known: {', '.join(ENGINES)}")
    sizes = None
    if a.steps is not None:
        if a.steps < 1:
            ap.error("--steps must be at least 1")
        warm = a.warmup if a.warmup is not None else a.steps // 10
        sizes = {name: (a.steps, warm) for name in WORKLOADS}
    res = run(a.quick, a.only, engines, sizes)
    print_tables(res)
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2, default=float) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
