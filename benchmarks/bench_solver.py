"""The prioritised IK solver on the Talos "paper stack" (target: <= 50 us median on the 2-core machine),
against the naive eq. 8 loop (a full SVD per level, a 38 x 38 projector: about 320 us).

Stack, by decreasing priority, with real Pinocchio Jacobians of Talos (free-flyer, nv = 38) at half-sitting:
right foot 6-D, left foot 6-D (sole frames), centre of mass 3-D, left hand position 3-D, posture (the 32
actuated joints: the last 32 columns of the identity).

    python benchmarks/bench_solver.py [--json FILE] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from importlib import metadata
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.machine import machine, versions  # noqa: E402

Levels = list[tuple[np.ndarray, np.ndarray]]


def _robots_dir() -> Path:
    """example-robot-data's robots/ folder, found from the installed distribution."""
    for f in metadata.files("example-robot-data") or []:
        if str(f).endswith("talos_data/robots/talos_reduced.urdf"):
            return Path(str(f.locate())).parents[2]
    raise FileNotFoundError("talos_reduced.urdf not found in the example-robot-data distribution")


def talos_stack(stretched: bool = False, seed: int = 0) -> tuple[Levels, int]:
    """The five-level paper stack of Talos at half-sitting, or with straight knees (where the CoM height is
    nearly out of reach once the feet are fixed: its smallest singular value drops from 0.075 to 0.012)."""
    import pinocchio as pin

    robots = _robots_dir()
    model = pin.buildModelFromUrdf(
        str(robots / "talos_data/robots/talos_reduced.urdf"), pin.JointModelFreeFlyer()
    )
    pin.loadReferenceConfigurations(model, str(robots / "talos_data/srdf/talos.srdf"), False)
    q = model.referenceConfigurations["half_sitting"].copy()
    if stretched:  # straight legs: hip pitch, knee and ankle pitch at zero
        for side in ("left", "right"):
            for j in (3, 4, 5):
                q[model.joints[model.getJointId(f"leg_{side}_{j}_joint")].idx_q] = 0.0
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    feet = [
        pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL)
        for f in ("right_sole_link", "left_sole_link")
    ]
    jcom = pin.jacobianCenterOfMass(model, data, q)
    hand = pin.getFrameJacobian(
        model, data, model.getFrameId("gripper_left_base_link"), pin.LOCAL_WORLD_ALIGNED
    )[:3]
    nv = model.nv
    posture = np.hstack([np.zeros((nv - 6, 6)), np.eye(nv - 6)])
    rng = np.random.default_rng(seed)
    jacs = [feet[0], feet[1], jcom, hand, posture]
    return [(np.ascontiguousarray(J), 0.1 * rng.standard_normal(J.shape[0])) for J in jacs], nv


def naive_hierarchy(levels: Levels, n: int, damping: float) -> np.ndarray:
    """Eq. 8-9 verbatim: a damped SVD pseudo-inverse of J_i P_{i-1} per level, an n x n projector."""
    qdot = np.zeros(n)
    proj = np.eye(n)
    for J, e in levels:
        u, s, vt = np.linalg.svd(J @ proj, full_matrices=False)
        keep = s > max(1e-10 * np.linalg.norm(J), 1e-3 * damping)
        sinv = np.where(keep, s / (s * s + damping * damping), 0.0)
        qdot = qdot + (vt.T * sinv) @ (u.T @ (e - J @ qdot))
        vk = vt[keep]
        proj = proj - vk.T @ vk
    return qdot


def _time(fn, repetitions: int) -> dict[str, float]:
    """Median and p99 of one call, in microseconds, after a short warm-up."""
    for _ in range(min(300, repetitions)):
        fn()
    samples = []
    clock = time.perf_counter_ns
    for _ in range(repetitions):
        t0 = clock()
        fn()
        samples.append((clock() - t0) / 1000.0)
    samples.sort()
    return {
        "median_us": statistics.median(samples),
        "p99_us": samples[min(len(samples) - 1, int(0.99 * len(samples)))],
        "min_us": samples[0],
        "repetitions": repetitions,
    }


def _time_pair(fa, fb, repetitions: int) -> dict[str, float]:
    """Medians of two calls timed alternately: both see the same machine load (and colder caches)."""
    clock = time.perf_counter_ns
    ta: list[float] = []
    tb: list[float] = []
    for _ in range(repetitions):
        t0 = clock()
        fa()
        t1 = clock()
        fb()
        t2 = clock()
        ta.append((t1 - t0) / 1000.0)
        tb.append((t2 - t1) / 1000.0)
    ma, mb = statistics.median(ta), statistics.median(tb)
    return {"solver_median_us": ma, "naive_median_us": mb, "speedup": mb / ma, "repetitions": repetitions}


def run(repetitions: int = 2000) -> dict:
    """Time the solver (fast path, other dampings, a singular stack) and the naive loop; check accuracy."""
    from sotshell.control.solver import HierarchySolver, solve_hierarchy

    load_before = os.getloadavg()[0]  # the 2 cores are shared: a loaded machine slows every number
    levels, n = talos_stack()
    straight, _ = talos_stack(stretched=True)
    solver = HierarchySolver(n)
    out = np.empty(n)
    cases: dict[str, dict] = {}

    def case(name: str, lv: Levels, damping: float, reps: int) -> None:
        qd = solver.solve(lv, damping)
        info = {"path": solver.path, "ranks": list(solver.ranks), "lapack_calls": solver.lapack_calls}
        ref = naive_hierarchy(lv, n, damping)
        info["max_abs_diff_vs_naive"] = float(np.abs(qd - ref).max())
        # priority: each level's J_j qdot is what the stack truncated after level j gives
        info["priority_max_abs_diff"] = max(
            float(np.abs(lv[j][0] @ qd - lv[j][0] @ solver.solve(lv[: j + 1], damping)).max())
            for j in range(len(lv))
        )
        info.update(_time(lambda: solver.solve(lv, damping, out=out), reps))
        cases[name] = info

    case("paper stack, damping 1e-6", levels, 1e-6, repetitions)
    case("paper stack, damping 1e-4", levels, 1e-4, repetitions)
    case("paper stack, damping 0", levels, 0.0, repetitions)
    case("straight knees, damping 1e-4", straight, 1e-4, repetitions)
    # a script that pushes the CoM task twice: a level of rank 0, certified nowhere -> robust path
    twice = levels[:3] + [levels[2]] + levels[3:]
    case("CoM task pushed twice (rank 0 level), 1e-6", twice, 1e-6, max(repetitions // 4, 50))
    cases["solve_hierarchy() wrapper, damping 1e-6"] = _time(
        lambda: solve_hierarchy(levels, n, 1e-6), repetitions
    )
    cases["naive eq. 8 loop (SVD + projector), 1e-6"] = _time(
        lambda: naive_hierarchy(levels, n, 1e-6), repetitions
    )
    interleaved = _time_pair(
        lambda: solver.solve(levels, 1e-6, out=out),
        lambda: naive_hierarchy(levels, n, 1e-6),
        max(repetitions // 4, 50),
    )

    return {
        "benchmark": "solver",
        "stack": "Talos half-sitting: right foot 6, left foot 6, CoM 3, left hand 3, posture 32 (n = 38)",
        "target_median_us": 50.0,
        "machine": machine(),
        "load_average_1min": {"before": load_before, "after": os.getloadavg()[0]},
        "versions": versions("numpy", "scipy", "pin", "example-robot-data"),
        "cases": cases,
        "interleaved_with_naive": interleaved,
    }


def _print(result: dict) -> None:
    """A rich table of the cases."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"HierarchySolver — {result['stack']}")
    for col in ("case", "median µs", "p99 µs", "path", "calls", "|Δ| vs naive", "priority |Δ|"):
        table.add_column(col, justify="left" if col in ("case", "path") else "right")
    for name, c in result["cases"].items():
        table.add_row(
            name,
            f"{c['median_us']:.1f}",
            f"{c['p99_us']:.1f}",
            str(c.get("path", "")),
            str(c.get("lapack_calls", "")),
            f"{c['max_abs_diff_vs_naive']:.1e}" if "max_abs_diff_vs_naive" in c else "",
            f"{c['priority_max_abs_diff']:.1e}" if "priority_max_abs_diff" in c else "",
        )
    console = Console(width=130)
    console.print(table)
    p = result["interleaved_with_naive"]
    console.print(
        f"alternating with the naive loop (same load, but each evicts the other's caches): "
        f"solver {p['solver_median_us']:.1f} µs, "
        f"naive {p['naive_median_us']:.1f} µs, speed-up x{p['speedup']:.1f}"
    )
    m, v = result["machine"], result["versions"]
    la = result["load_average_1min"]
    console.print(f"load average (1 min) before / after: {la['before']:.2f} / {la['after']:.2f}")
    console.print(
        f"{m['cpu']} ({m['cores']} cores), {m['platform']}; " + ", ".join(f"{k} {x}" for k, x in v.items())
    )


def main(argv: list[str] | None = None) -> int:
    """Command line: run, print the table, optionally write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path, help="write the results to this JSON file")
    ap.add_argument("--quick", action="store_true", help="200 repetitions instead of 2000")
    args = ap.parse_args(argv)
    result = run(200 if args.quick else 2000)
    _print(result)
    if args.json:
        args.json.write_text(json.dumps(result, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
