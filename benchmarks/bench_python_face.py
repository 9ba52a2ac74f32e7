"""The Python face adds nothing to the tick (issue 26: the same graph built from Python and from .sot ticks
in the same time, within 5 %), and what driving the robot from Python (`robot.increment(dt)` per tick)
costs on top of `play`.

    python benchmarks/bench_python_face.py [--json FILE] [--quick]

demos/reach-kinematic.sot and demos/reach-kinematic.py build the same graph in two sessions; after the
scripts (1200 ticks each, the warm-up), rounds of 200 ticks alternate between the sessions (each in every
position of a round in turn), and the median time per tick of the rounds is compared; a second session of
the .sot script shows the noise of the measure. The Python-driven rounds call `OpenHRP.increment(0.005)`
200 times from Python on the .py session.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402


def sessions():
    """Two sessions of the .sot script (their difference is the noise of the measure) and one of the .py."""
    from sotshell import Interpreter
    from sotshell.dynamic_graph.runner import run_python

    out = []
    for _ in range(2):
        sot = Interpreter()
        sot.run_file(ROOT / "demos" / "reach-kinematic.sot")
        out.append(sot)
    py = Interpreter()
    run_python(py, ROOT / "demos" / "reach-kinematic.py")
    return out[0], out[1], py


def run(quick: bool) -> dict:
    import sotshell.dynamic_graph as dg

    dg.reset()
    sot, sot2, py = sessions()
    rounds, n = (5, 100) if quick else (21, 200)
    per_tick: dict[str, list[float]] = {"sot": [], "sot_again": [], "python": [], "python_increment": []}
    dg.configure(interpreter=py)
    robot = dg.wrap(py.pool.get("OpenHRP"))

    def increments() -> None:
        for _ in range(n):
            robot.increment(0.005)

    runs = [("sot", lambda: sot.execute(f"OpenHRP.play {n}")), ("sot_again", lambda: sot2.execute(f"OpenHRP.play {n}")),
            ("python", lambda: py.execute(f"OpenHRP.play {n}")), ("python_increment", increments)]
    for r in range(rounds):
        for key, fn in runs[r % 4:] + runs[:r % 4]:  # each in every position of the round, in turn
            t0 = time.perf_counter()
            fn()
            per_tick[key].append((time.perf_counter() - t0) / n)
    med = {k: statistics.median(v) * 1e6 for k, v in per_tick.items()}
    return {"machine": machine(), "versions": versions("numpy", "pinocchio", "sotshell"),
            "load_average_1min": os.getloadavg()[0], "rounds": rounds, "ticks_per_round": n,
            "tick_us_median": med, "python_over_sot": med["python"] / med["sot"],
            "sot_again_over_sot": med["sot_again"] / med["sot"],
            "increment_over_play": med["python_increment"] / med["python"],
            "increment_overhead_us": med["python_increment"] - med["python"]}


def table(res: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    m = res["tick_us_median"]
    t = Table(title=f"the Python face and the tick — {res['machine']['cpu']}, load average "
                    f"{res['load_average_1min']:.1f}, demos/reach-kinematic (Talos, 5 tasks)")
    for col in ("measure", "median per tick", "ratio", "target"):
        t.add_column(col)
    t.add_row("graph built by the .sot script, `OpenHRP.play`", f"{m['sot']:.0f} us", "1", "")
    t.add_row("the same, another session (the noise)", f"{m['sot_again']:.0f} us",
              f"{res['sot_again_over_sot']:.3f}", "")
    t.add_row("graph built by the .py script, `OpenHRP.play`", f"{m['python']:.0f} us",
              f"{res['python_over_sot']:.3f}", "within 5 % (0.95 to 1.05)")
    t.add_row("the .py graph, `robot.increment(0.005)` from Python", f"{m['python_increment']:.0f} us",
              f"{res['increment_over_play']:.3f} (of play)", "")
    Console().print(t)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json")
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    res = run(a.quick)
    table(res)
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()
