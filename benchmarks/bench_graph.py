"""Graph overhead, parsing speed and start-up (issue targets: <= 0.8 us per recomputed signal, <= 0.2 us per
cached read, also through Interpreter.value; >= 20,000 parsed lines/s, --check <= 0.5 s, prompt ready <= 1 s).

    python benchmarks/bench_graph.py [--json FILE] [--quick] [--graph-only]

`--graph-only`: the graph overhead alone (a before/after of the pull path in seconds).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.machine import machine, versions  # noqa: E402


def chain(n: int = 100):
    """n Add<vector> entities in a chain, fed by one constant that changes every tick."""
    from sotshell import Interpreter

    it = Interpreter()
    lines = ["new VectorConstant src", "src.set [3](1,2,3)", "new VectorConstant one", "one.set [3](1,1,1)"]
    prev = "src.out"
    for i in range(n):
        lines += [f"new Add<vector> add{i}", f"plug {prev} add{i}.in1", f"plug one.out add{i}.in2"]
        prev = f"add{i}.out"
    it.execute("\n".join(lines))
    return it, it.pool.signal(prev), it.pool.entities["src"]


def graph_overhead(ticks: int, n: int = 100) -> dict[str, float]:
    it, tail, src = chain(n)
    value = np.array([1.0, 2.0, 3.0])
    recompute: list[float] = []
    # numpy's own 3-vector add, n of them timed right after each pull (paired: a machine whose speed changes
    # during the run, as this VM's does, then slows both alike; the ratio is the measure)
    a, b, out = np.ones(3), np.ones(3), np.empty(3)
    add = np.add
    paired: list[float] = []
    for t in range(1, ticks + 1):
        src.out.publish(value, t)  # the head changes: every entity of the chain recomputes
        t0 = time.perf_counter_ns()
        tail(t)
        recompute.append((time.perf_counter_ns() - t0) / n)
        t0 = time.perf_counter_ns()
        for _ in range(n):
            add(a, b, out)
        paired.append((time.perf_counter_ns() - t0) / n)
    expected = value + n
    assert np.allclose(tail(ticks), expected)
    cached: list[float] = []
    sigs = [it.pool.signal(f"add{i}.out") for i in range(n)]
    for _ in range(max(ticks // 10, 20)):
        t0 = time.perf_counter_ns()
        for s in sigs:
            s(ticks)
        cached.append((time.perf_counter_ns() - t0) / n)
    # a user's read of the chain's end through Interpreter.value (its cache of reads: a name lookup and two
    # comparisons; nothing changed, so its read-only snapshot) and through the signal's own user read
    # (refresh): one comparison whatever the depth
    ref = tail.fullname
    it.value(ref)
    via_value: list[float] = []
    via_refresh: list[float] = []
    for _ in range(max(ticks // 10, 20)):
        t0 = time.perf_counter_ns()
        for _ in range(n):
            tail.refresh(ticks)
        via_refresh.append((time.perf_counter_ns() - t0) / n)
        t0 = time.perf_counter_ns()
        for _ in range(n):
            it.value(ref)
        via_value.append((time.perf_counter_ns() - t0) / n)
    # numpy's own cost of one 3-vector add into a buffer, for scale
    a, b, out = np.ones(3), np.ones(3), np.empty(3)
    t0 = time.perf_counter_ns()
    for _ in range(10000):
        np.add(a, b, out=out)
    numpy_add = (time.perf_counter_ns() - t0) / 10000
    paired_add = statistics.median(paired)
    return {"recompute_ns_median": statistics.median(recompute), "recompute_ns_p99": _p(recompute, 99),
            "numpy_add_paired_ns": paired_add,
            "recompute_over_numpy_add": statistics.median(recompute) / paired_add,
            "cached_read_ns_median": statistics.median(cached), "cached_read_ns_p99": _p(cached, 99),
            "user_read_ns_median": statistics.median(via_refresh), "user_read_ns_p99": _p(via_refresh, 99),
            "value_read_ns_median": statistics.median(via_value), "value_read_ns_p99": _p(via_value, 99),
            "numpy_add_ns": numpy_add}


def _p(xs: list[float], q: float) -> float:
    return float(np.percentile(xs, q))


def parsing(lines: int) -> dict[str, float]:
    from sotshell.language.parser import parse

    src = Path(__file__).resolve().parents[1] / "demos"
    sample = "\n".join(p.read_text() for p in sorted(src.glob("*.sot"))) if src.is_dir() else ""
    sample = sample or "set featureComDes.errorIN [3](0,-0,0.64)\nsot.push taskCom\n"
    text = ""
    while text.count("\n") < lines:
        text += sample + "\n"
    parse(text)
    t0 = time.perf_counter()
    parse(text)
    dt = time.perf_counter() - t0
    return {"lines": text.count("\n"), "lines_per_s": text.count("\n") / dt}


def startup(repeats: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "thousand.sot"
        made = [f"new FeatureGeneric featureComDes{i}" for i in range(7)]
        f.write_text("\n".join(made + [f"set featureComDes{i % 7}.errorIN [3](0,-0,0.64)  # line {i}"
                                        for i in range(993)]))
        check, ready = [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--check", str(f)], check=True)
            check.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "-i"], input=b"", check=True,
                           capture_output=True)
            ready.append(time.perf_counter() - t0)
    return {"check_1000_lines_s": statistics.median(check), "prompt_ready_s": statistics.median(ready)}


def run(quick: bool = False, graph_only: bool = False) -> dict[str, object]:
    res: dict[str, object] = {"machine": machine(), "versions": versions("numpy", "lark", "sotshell"),
                              "load_average_1min": os.getloadavg()[0],  # (a shared machine: the figures scale)
                              "graph_overhead": graph_overhead(200 if quick else 3000)}
    if not graph_only:
        res["parsing"] = parsing(2000 if quick else 20000)
        res["startup"] = startup(1 if quick else 5)
    return res


def table(res: dict) -> None:
    from rich.console import Console
    from rich.table import Table

    g, p, s = res["graph_overhead"], res.get("parsing"), res.get("startup")
    load = res.get("load_average_1min")
    t = Table(title=f"sotshell graph and language — {res['machine']['cpu']}"
                    + (f", load average {load:.1f}" if load is not None else ""))
    for col in ("measure", "median", "p99", "target"):
        t.add_column(col)
    t.add_row("recomputed signal (chain of 100 Add<vector>)", f"{g['recompute_ns_median']:.0f} ns",
              f"{g['recompute_ns_p99']:.0f} ns", "<= 800 ns")
    t.add_row("cached read", f"{g['cached_read_ns_median']:.0f} ns", f"{g['cached_read_ns_p99']:.0f} ns", "<= 200 ns")
    t.add_row("user's cached read (sig.refresh, end of the chain)", f"{g['user_read_ns_median']:.0f} ns",
              f"{g['user_read_ns_p99']:.0f} ns", "<= 200 ns")
    t.add_row("cached read through Interpreter.value", f"{g['value_read_ns_median']:.0f} ns",
              f"{g['value_read_ns_p99']:.0f} ns", "<= 200 ns")
    t.add_row("numpy add of a 3-vector (for scale)", f"{g['numpy_add_ns']:.0f} ns", "", "")
    t.add_row("  the same, timed after each pull (paired)", f"{g['numpy_add_paired_ns']:.0f} ns", "", "")
    t.add_row("recomputed signal / paired numpy add", f"{g['recompute_over_numpy_add']:.2f}", "", "<= 2")
    if p is not None and s is not None:
        _language_rows(t, p, s)
    Console().print(t)


def _language_rows(t, p: dict, s: dict) -> None:
    t.add_row("parsing", f"{p['lines_per_s']:.0f} lines/s", "", ">= 20000 lines/s")
    t.add_row("sotshell --check, 1000 lines", f"{s['check_1000_lines_s']:.3f} s", "", "<= 0.5 s")
    t.add_row("prompt ready (start, read EOF, exit)", f"{s['prompt_ready_s']:.3f} s", "", "<= 1 s")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--json")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--graph-only", action="store_true")
    a = ap.parse_args()
    res = run(a.quick, a.graph_only)
    table(res)
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=2) + "\n")


if __name__ == "__main__":
    main()
