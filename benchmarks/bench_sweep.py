"""`sotshell sweep` on Dask: throughput for 1 and 2 workers, the overhead per run, and the push-recovery maps.

* throughput: the same runs of demos/walk-push.sot (a 0.2 s push mid-walk, 7 s simulated each) on a local
  cluster of 1 and of 2 workers: simulated seconds per wall second of the sweep (the cluster's start apart);
* overhead per run: runs of a script that builds the walking graph and plays no tick (the interpreter, the
  entities, the MuJoCo model): the first run of a worker (imports, the robot models loaded) and the later
  ones (the models cached in the worker's process);
* the push-recovery maps: demos/walk-push.sot over 8 directions x forces, both robots, stabilizer on and off
  (`stab.stop` also stops the foot compliance); per direction, the smallest force that made the robot fall.
  The map is one sweep, the README's command; its picture is written with --plot.

    python benchmarks/bench_sweep.py [--json FILE] [--plot FILE.png] [--quick] [--workers N]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402
from sotshell.sweep.engine import Engine, Run  # noqa: E402
from sotshell.sweep.output import make_row  # noqa: E402
from sotshell.sweep.params import combinations, parse_params  # noqa: E402

PUSH = ROOT / "demos" / "walk-push.sot"
FORCES = "15,30,60,120"
ANGLES = "0:315:45"
# what the README's map command sweeps (the same runs as `sotshell sweep`, see main())
MAP_PARAMS = ["robot=talos,g1", f"force={FORCES}", f"angle={ANGLES}", "stabilizer=start,stop"]
TARGET_N = {"talos": 60.0, "g1": 30.0}


def _sweep(engine: Engine, runs: list[Run]) -> tuple[list[dict[str, Any]], float]:
    t0 = time.perf_counter()
    rows = [make_row(i, runs[i].variables, runs[i].robot, res) for i, res in engine.map(runs)]
    return sorted(rows, key=lambda r: r["run"]), time.perf_counter() - t0


def _runs(params: list[str], script: Path = PUSH, timeout: float | None = 900.0) -> list[Run]:
    return [Run(str(script), v, v.get("robot"), (), timeout) for v in combinations(parse_params(params))]


def throughput(workers: int, n_runs: int) -> dict[str, Any]:
    """n_runs pushes (talos, 40 N, directions spread) on `workers` local workers."""
    angles = ",".join(str(45 * (i % 8)) for i in range(n_runs))
    runs = _runs(["robot=talos", "force=40", f"angle={angles}"])[:n_runs]
    load = os.getloadavg()[0]  # the machine is shared: what else ran says how much of it a worker got
    t0 = time.perf_counter()
    with Engine(workers=workers) as engine:
        start_s = time.perf_counter() - t0
        rows, wall = _sweep(engine, runs)
    sim = sum(float(r.get("sim_time_s") or 0.0) for r in rows)
    return {"workers": workers, "runs": len(rows), "cluster_start_s": start_s, "wall_s": wall, "sim_s": sim,
            "load_average_1min_before": load,
            "sim_s_per_wall_s": sim / wall, "statuses": [r["status"] for r in rows],
            "run_wall_s": [r["run_wall_s"] for r in rows]}


def overhead(n_runs: int) -> dict[str, Any]:
    """Runs that build the walking graph and tick nothing, one worker: first run vs cached."""
    script = ROOT / "benchmarks" / "scripts" / "sweep-build-only.sot"
    runs = [Run(str(script), {"robot": "talos"}, "talos", (), None) for _ in range(n_runs)]
    with Engine(workers=1) as engine:
        rows, wall = _sweep(engine, runs)
    walls = [float(r["run_wall_s"]) for r in rows]
    later = walls[1:]
    return {"runs": len(rows), "first_run_s": walls[0], "cached_median_s": statistics.median(later),
            "cached_max_s": max(later), "statuses": [r["status"] for r in rows], "sweep_wall_s": wall}


def falls_from(rows: list[dict[str, Any]]) -> dict[str, dict[str, dict[str, float | None]]]:
    """robot -> stabilizer -> direction -> the smallest force that fell (None: survived every force)."""
    out: dict[str, dict[str, dict[str, float | None]]] = {}
    for r in rows:
        d = out.setdefault(r["robot"], {}).setdefault(str(r["stabilizer"]), {})
        key = f"{r['angle']:g}"
        d.setdefault(key, None)
        if r["status"] == "fell":
            d[key] = min(d[key] or float("inf"), float(r["force"]))
    return out


def push_map(workers: int, params: list[str]) -> dict[str, Any]:
    runs = _runs(params)
    with Engine(workers=workers) as engine:
        rows, wall = _sweep(engine, runs)
    return {"params": params, "runs": len(rows), "wall_s": wall, "rows": rows, "falls_from_n": falls_from(rows),
            "statuses": {s: sum(r["status"] == s for r in rows) for s in {r["status"] for r in rows}}}


def map_from_file(path: str) -> dict[str, Any]:
    """The push map of a `sotshell sweep -o rows.json` run (the README's command) instead of running it again."""
    data = json.loads(Path(path).read_text())
    rows = data["rows"]
    return {"params": data["sweep"]["params"], "runs": len(rows), "wall_s": data["sweep"]["wall_s"],
            "workers": data["sweep"]["workers"], "from": path, "rows": rows, "falls_from_n": falls_from(rows),
            "statuses": {s: sum(r["status"] == s for r in rows) for s in {r["status"] for r in rows}}}


def run(quick: bool = False, workers: int = 2, map_rows: str | None = None) -> dict[str, Any]:
    n = 2 if quick else 8
    res: dict[str, Any] = {"benchmark": "sweep", "quick": quick}
    res["throughput"] = [throughput(1, n), throughput(2, n)]
    one, two = res["throughput"]
    res["speedup_2_over_1"] = two["sim_s_per_wall_s"] / one["sim_s_per_wall_s"]
    res["overhead"] = overhead(3 if quick else 5)
    params = ["robot=talos,g1", "force=60", "angle=0,90", "stabilizer=start"] if quick else MAP_PARAMS
    res["push_map"] = map_from_file(map_rows) if map_rows else push_map(workers, params)
    res["machine"] = machine()
    res["versions"] = versions("dask", "distributed")
    return res


def table(res: dict[str, Any]) -> str:
    lines = ["| workers | runs | wall s | simulated s | simulated s per wall s | cluster start s | load before |",
             "|---|---|---|---|---|---|---|"]
    for t in res["throughput"]:
        lines.append(f"| {t['workers']} | {t['runs']} | {t['wall_s']:.1f} | {t['sim_s']:.1f} | "
                     f"{t['sim_s_per_wall_s']:.2f} | {t['cluster_start_s']:.1f} | "
                     f"{t['load_average_1min_before']:.1f} |")
    o = res["overhead"]
    lines.append(f"\nspeed-up 2 over 1 worker: x{res['speedup_2_over_1']:.2f}; overhead per run: first "
                 f"{o['first_run_s']:.2f} s, cached median {o['cached_median_s']:.2f} s (max {o['cached_max_s']:.2f})")
    m = res["push_map"]
    lines.append(f"\npush recovery (0.2 s on the chest mid-walk): the smallest force that made the robot fall, "
                 f"N (- : survived every force of {m['params']})\n")
    header = False
    for robot, by_stab in m["falls_from_n"].items():
        for stab, dirs in by_stab.items():
            if not header:
                lines.append("| robot | stabilizer | " + " | ".join(f"{a} deg" for a in dirs) + " |")
                lines.append("|---|---|" + "---|" * len(dirs))
                header = True
            cells = " | ".join("-" if v is None else f"{v:g}" for v in dirs.values())
            lines.append(f"| {robot} | {stab} | {cells} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results (with machine and versions) to this file")
    ap.add_argument("--plot", help="draw the push-recovery map (sotshell.sweep.plot)")
    ap.add_argument("--quick", action="store_true", help="a few runs of each part")
    ap.add_argument("--workers", type=int, default=2, help="workers of the map's sweep (default 2)")
    ap.add_argument("--map-rows", metavar="ROWS.json", help="take the push map from the rows of `sotshell sweep "
                    "-o ROWS.json` (the README's command) instead of sweeping it again")
    args = ap.parse_args()
    res = run(args.quick, args.workers, args.map_rows)
    print(table(res))
    if args.plot:
        from sotshell.sweep.plot import plot_sweep

        names = [p.split("=")[0] for p in res["push_map"]["params"]]
        print(plot_sweep(res["push_map"]["rows"], names, args.plot,
                         title="push recovery: 0.2 s on the chest mid-walk (demos/walk-push.sot)"))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1, default=str) + "\n")


if __name__ == "__main__":
    main()
