"""The walking demo (demos/walk.sot) in fast mode on MuJoCo: real-time factor and the walk's figures.

Runs the demo as written (10 steps of 0.2 m, stabilizer on), the same with the stabilizer stopped, and the
stabilized walk pushed sideways (40 N on the chest for 0.2 s in a single support at mid-walk). Per run: the
device's real-time factor (simulated time over the ticks' wall time) and the time per tick split into graph
(pattern generator, stabilizer, SOT) and physics, plus the pattern generator's summary (steps, distance,
stance-foot slip, ZMP and CoM tracking errors, fall). Target: real-time factor >= 5 on the 2-core machine.
`--quick` walks 4 steps (and skips the push).

    python benchmarks/bench_walk.py [--json FILE] [--quick]
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

TARGET_RTF = 5.0
DEMO = ROOT / "demos" / "walk.sot"
FOUR = "0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.0 0.17 0.0"


def script(stabilizer: bool = True, quick: bool = False, push: str | None = None) -> str:
    """demos/walk.sot, shortened for --quick, with the stabilizer stopped or a push at mid-walk."""
    text = DEMO.read_text()
    walk = re.compile(r"^pg\.parsecmd :stepseq .*$", re.M)
    if quick:
        text = walk.sub(f"pg.parsecmd :stepseq {FOUR}", text, count=1)
        text = re.sub(r"^OpenHRP\.play 3600$", "OpenHRP.play 2200", text, count=1, flags=re.M)
    if not stabilizer:
        text = walk.sub(lambda m: "stab.stop\n" + m.group(0), text, count=1)
    if push:
        # mid-walk: the sixth step's single support (tick 1700 = 0.5 s + 1.6 s + 1 s + 5.4 s + 0.4 s)
        text = re.sub(r"^OpenHRP\.play 3600$", f"OpenHRP.play 1600\nOpenHRP.push {push}\nOpenHRP.play 2000",
                      text, count=1, flags=re.M)
    return text


def walk_once(stabilizer: bool = True, quick: bool = False, push: str | None = None) -> dict[str, Any]:
    """One run of the demo; the device's timing and the walk's figures."""
    from sotshell import Interpreter, SotError

    it = Interpreter()
    t0 = time.perf_counter()
    error = None
    try:
        it.execute(script(stabilizer, quick, push), str(DEMO))
    except SotError as e:  # a fall stops `play`: report it with the figures up to there
        error = e.message
    wall = time.perf_counter() - t0
    dev = it.pool.entities["OpenHRP"].summary()
    walk = it.pool.entities["pg"].summary()["walk"]
    return {
        "stabilizer": stabilizer,
        "push": push,
        "realtime_factor": dev["compute_realtime_factor"],
        "tick_us": dev["tick_us"],
        "sim_time_s": dev["sim_time_s"],
        "script_wall_s": wall,
        "error": error,
        **walk,
    }


def run(quick: bool = False) -> dict[str, Any]:
    """Every run of the benchmark and whether the target real-time factor is met."""
    walk_once(True, quick=True)  # warm-up: imports, model loading, the first MuJoCo steps and caches
    runs = {"stabilized": walk_once(True, quick), "open_loop": walk_once(False, quick)}
    if not quick:
        runs["stabilized_pushed"] = walk_once(True, quick, "chest 0 40 0 0.2")
        runs["open_loop_pushed"] = walk_once(False, quick, "chest 0 40 0 0.2")
    # the machine's other load moves the timing by up to 2x: the real-time factor is the median of 3 runs
    rtfs = sorted([runs["stabilized"]["realtime_factor"]] +
                  [walk_once(True, quick)["realtime_factor"] for _ in range(2)])
    rtf = rtfs[1]
    return {
        "realtime_factor_runs": rtfs,
        "realtime_factor_median": rtf,
        "benchmark": "walk",
        "demo": str(DEMO.relative_to(ROOT)),
        "quick": quick,
        "target_realtime_factor": TARGET_RTF,
        "meets_target": bool(rtf is not None and rtf >= TARGET_RTF),
        "runs": runs,
        "machine": machine(),
        "versions": versions(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results (with machine and versions) to this file")
    ap.add_argument("--quick", action="store_true", help="4 steps, no push")
    args = ap.parse_args()
    res = run(args.quick)
    for name, r in res["runs"].items():
        t = r["tick_us"]
        print(f"{name:18} rtf {r['realtime_factor']:5.2f}  tick {t['total']:6.0f} us (graph {t['graph_and_sot']:5.0f},"
              f" physics {t['physics']:4.0f})  steps {r['steps']:2}  {r['distance_m']:.3f} m  slip "
              f"{r['max_foot_slip_m']}  zmp rms {r['zmp_error_rms_m']}  com rms {r['com_error_rms_m']}  "
              f"fell {r['fell']}")
    runs = ", ".join(f"{x:.2f}" for x in res["realtime_factor_runs"])
    print(f"stabilized walk, real-time factor of 3 runs: {runs}; median {res['realtime_factor_median']:.2f}, "
          f"target >= {TARGET_RTF:g}: {'met' if res['meets_target'] else 'NOT met'}")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()
