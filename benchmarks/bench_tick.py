"""The full control tick on the simulated robot: graph + SOT + MuJoCo physics, on Talos `demos/reach.sot`.

Issue targets: real-time factor >= 5 in fast mode (<= 1 ms per 5 ms tick); in real-time mode >= 99.9 % of
ticks on time over 60 s (--quick: 5 s); a real-time `play 1000` of the standing stack (demos/stand.sot) holds
its period: < 0.5 % late ticks and 5 s of wall clock plus at most what its late ticks lost (the figure the
test suite used to time; a timed test flakes under load); peak memory of `sotshell demos/reach.sot` <= 400 MB.
Also measured: the per-tick split (graph, SOT solve, physics, the device's own work) and what recording a video
costs.

    python benchmarks/bench_tick.py [--json FILE] [--quick]

The time split: the device times its control pull (the whole graph, SOT included), its physics sub-steps
and the whole tick; the SOT's solver is timed by wrapping its solve entry `solve_stacked` on the instance, so
"graph" is the control pull less the solve.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

REACH = ROOT / "demos" / "reach.sot"
TARGET_RT_FACTOR = 5.0
TARGET_ON_TIME = 0.999
TARGET_PEAK_MB = 400.0
TARGET_STAND_LATE = 0.005
STAND = ROOT / "demos" / "stand.sot"


def reach_phases() -> tuple[str, list[str]]:
    """demos/reach.sot as (the graph before the first play, each phase up to and including its play)."""
    text = REACH.read_text()
    lines = text.splitlines()
    first = next(i for i, ln in enumerate(lines) if ln.startswith("plug sot.control")) + 1
    setup = "\n".join(ln for ln in lines[:first] if not ln.startswith("echo"))
    phases, cur = [], []
    for ln in lines[first:]:
        if ln.startswith("echo") or not ln.strip() or ln.startswith("#"):
            continue
        cur.append(ln)
        if ln.startswith("OpenHRP.play"):
            phases.append("\n".join(cur))
            cur = []
    return setup, phases


class _TimedSolve:
    """Wraps a solver's one solve entry, `solve_stacked` (on the instance), and adds up its time."""

    def __init__(self, solver: Any) -> None:
        self.seconds = 0.0
        self.calls = 0
        solver.solve_stacked = self._timed(solver.solve_stacked)

    def _timed(self, fn: Any) -> Any:
        def call(*args: Any, **kw: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kw)
            finally:
                self.seconds += time.perf_counter() - t0
                self.calls += 1

        return call


def _session(robot: str = "talos") -> tuple[Any, Any, _TimedSolve]:
    from sotshell import Interpreter

    it = Interpreter(robot=robot, sink=lambda text: None)
    setup, _ = reach_phases()
    it.execute(setup, str(REACH))
    it.execute("OpenHRP.inc")  # the first tick creates the solver
    sot = it.pool.entities["sot"]
    timed = _TimedSolve(sot.solver)
    return it, it.pool.entities["OpenHRP"], timed


def _reset_counters(dev: Any, timed: _TimedSolve) -> None:
    dev.ticks = 0
    dev.figures.reset_times()
    dev.loop.reset_figures()
    timed.seconds, timed.calls = 0.0, 0


def fast_mode(robot: str = "talos") -> dict[str, Any]:
    """The whole reach demo as fast as possible; the per-tick split in microseconds."""
    it, dev, timed = _session(robot)
    _, phases = reach_phases()
    _reset_counters(dev, timed)
    t0 = time.perf_counter()
    for p in phases:
        it.execute(p, str(REACH))
    elapsed = time.perf_counter() - t0
    n = dev.ticks
    per = 1e6 / n
    s = dev.summary()
    split = {
        "total": dev.figures.wall_s * per,
        "graph": (dev.figures.control_s - timed.seconds) * per,
        "sot_solve": timed.seconds * per,
        "physics": dev.figures.physics_s * per,
        "device_rest": (dev.figures.wall_s - dev.figures.control_s - dev.figures.physics_s) * per,
    }
    out = {"robot": robot, "ticks": n, "sim_time_s": n * dev.dt, "wall_time_s": dev.figures.wall_s,
           "script_wall_s": elapsed, "realtime_factor": n * dev.dt / dev.figures.wall_s, "tick_us": split,
           "fell": s["fell"], "target_realtime_factor": TARGET_RT_FACTOR}
    out["ok"] = bool(out["realtime_factor"] >= TARGET_RT_FACTOR)
    _close(it)
    return out


def realtime_mode(seconds: float, robot: str = "talos") -> dict[str, Any]:
    """The reach phases over and over, paced to the wall clock, for `seconds`: the share of ticks on time."""
    it, dev, timed = _session(robot)
    _, phases = reach_phases()
    it.execute("OpenHRP.realtime true")
    _reset_counters(dev, timed)
    total = round(seconds / dev.dt)
    t0 = time.perf_counter()
    i = 0
    while dev.ticks < total:
        phase = phases[i % len(phases)]
        if i >= len(phases):  # later rounds: the stack stays as the last phase left it
            phase = "\n".join(ln for ln in phase.splitlines() if not ln.startswith("sot."))
        left = total - dev.ticks
        head, _, play = phase.rpartition("\n")
        n = min(int(play.split()[1]), left)
        if head:
            it.execute(head, str(REACH))
        it.execute(f"OpenHRP.play {n}", str(REACH))
        i += 1
    wall = time.perf_counter() - t0
    paced = dev.loop.paced_ticks
    on_time = 1.0 - dev.loop.late_ticks / paced if paced else 0.0
    out = {"robot": robot, "period_s": dev.dt, "seconds": seconds, "ticks": dev.ticks, "wall_s": wall,
           "drift_ms": 1e3 * (wall - dev.ticks * dev.dt), "late_ticks": dev.loop.late_ticks,
           "on_time_ratio": on_time, "worst_lateness_ms": 1e3 * dev.loop.worst_lateness_s,
           "tick_us": 1e6 * dev.figures.wall_s / dev.ticks, "fell": dev.fell, "target_on_time": TARGET_ON_TIME}
    out["ok"] = bool(on_time >= TARGET_ON_TIME)
    _close(it)
    return out


G1_500HZ = ROOT / "benchmarks" / "scripts" / "g1-8-tasks.sot"


def realtime_g1_500hz(seconds: float) -> dict[str, Any]:
    """G1 at 500 Hz (`OpenHRP.timestep 0.002`): the g1-8-tasks stack on the kinematic robot (MuJoCo's G1 steps
    2.5 ms, so its Device ticks at 200 Hz at most), paced to the wall clock for `seconds`."""
    from sotshell import Interpreter

    it = Interpreter(robot="g1", sink=lambda text: None)
    it.run_file(G1_500HZ)
    dev = it.pool.entities["OpenHRP"]
    it.execute("OpenHRP.play 50\nOpenHRP.realtime true")
    dev.loop.reset_figures()
    n = round(seconds / dev.dt)
    t0 = time.perf_counter()
    it.execute(f"OpenHRP.play {n}")
    wall = time.perf_counter() - t0
    paced = dev.loop.paced_ticks
    on_time = 1.0 - dev.loop.late_ticks / paced if paced else 0.0
    out = {"robot": "g1", "script": str(G1_500HZ.relative_to(ROOT)), "period_s": dev.dt, "seconds": seconds,
           "ticks": n, "wall_s": wall, "drift_ms": 1e3 * (wall - n * dev.dt), "late_ticks": dev.loop.late_ticks,
           "on_time_ratio": on_time, "worst_lateness_ms": 1e3 * dev.loop.worst_lateness_s,
           "target_on_time": TARGET_ON_TIME}
    out["ok"] = bool(on_time >= TARGET_ON_TIME)
    _close(it)
    return out


def realtime_stand(ticks: int = 1000) -> dict[str, Any]:
    """A real-time `play` of the standing stack (demos/stand.sot's graph, 20 ticks of warm-up first): the
    share of late ticks and the wall clock over its schedule (N periods, plus what late ticks lost)."""
    from sotshell import Interpreter

    it = Interpreter(robot="talos", sink=lambda text: None)
    text = STAND.read_text()
    it.execute(text[text.index("new Device OpenHRP"): text.index("OpenHRP.play")], str(STAND))
    it.execute("OpenHRP.play 20\nOpenHRP.realtime true")
    dev = it.pool.entities["OpenHRP"]
    dev.loop.reset_figures()
    t0 = time.perf_counter()
    it.execute(f"OpenHRP.play {ticks}")
    wall = time.perf_counter() - t0
    loop = dev.loop
    scheduled = ticks * dev.dt
    late_share = loop.late_ticks / loop.paced_ticks if loop.paced_ticks else 1.0
    out = {"ticks": ticks, "paced_ticks": loop.paced_ticks, "late_ticks": loop.late_ticks,
           "late_share": late_share, "worst_lateness_ms": 1e3 * loop.worst_lateness_s, "wall_s": wall,
           "scheduled_s": scheduled, "over_schedule_ms": 1e3 * (wall - scheduled), "fell": dev.fell,
           "target_late_share": TARGET_STAND_LATE}
    allowed = scheduled + 0.05 + loop.late_ticks * loop.worst_lateness_s
    out["ok"] = bool(late_share < TARGET_STAND_LATE and scheduled - 0.01 < wall < allowed and not dev.fell)
    _close(it)
    return out


def recording_cost(seconds: float = 1.0) -> dict[str, Any]:
    """The reach graph with an .mp4 being recorded: wall time of the ticks, rendering per frame."""
    try:
        import imageio_ffmpeg  # noqa: F401
    except ImportError:
        return {"skipped": "imageio-ffmpeg is not installed (pip install imageio-ffmpeg)"}
    it, dev, timed = _session()
    _, phases = reach_phases()
    head = phases[0].rpartition("\n")[0]
    it.execute(head)
    n = round(seconds / dev.dt)
    with tempfile.TemporaryDirectory() as d:
        _reset_counters(dev, timed)
        t0 = time.perf_counter()
        it.execute(f"OpenHRP.play {n}")
        plain = time.perf_counter() - t0
        it.execute(f"OpenHRP.record {d}/bench.mp4")
        t0 = time.perf_counter()
        it.execute(f"OpenHRP.play {n}")
        ticking = time.perf_counter() - t0
        rec = dev.recorder
        it.execute("OpenHRP.stoprecord")
        total = time.perf_counter() - t0
        frames = rec.frames_written
        out = {"sim_s": seconds, "fps": rec.fps, "size": [rec.width, rec.height], "frames": frames,
               "ticks_wall_s_without": plain, "ticks_wall_s_recording": ticking,
               "until_file_written_s": total, "render_ms_per_frame": 1e3 * rec.render_s / max(frames, 1),
               "mujoco_gl": os.environ.get("MUJOCO_GL", "")}
    _close(it)
    return out


def peak_memory(script: Path = REACH, robot: str = "talos", cold: bool = False) -> dict[str, Any]:
    """Peak resident memory of `sotshell --robot ROBOT SCRIPT` in a subprocess (/usr/bin/time -v, else
    getrusage). ``cold``: with an empty model cache (the first start on a machine: MuJoCo compiles the robot,
    robots/sim/model_cache.py); else with the user's cache (filled by a first start)."""
    cmd = [sys.executable, "-m", "sotshell.shell.cli", "--robot", robot, str(script)]
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    command = f"sotshell --robot {robot} {script.relative_to(ROOT)}"
    if cold:
        with tempfile.TemporaryDirectory() as empty:
            return _peak(cmd, dict(env, SOTSHELL_CACHE=empty), command, "cold (empty)")
    subprocess.run(cmd, capture_output=True, cwd=ROOT, env=env)  # (fills the cache if it is empty)
    return _peak(cmd, env, command, "warm")


def _peak(cmd: list[str], env: dict[str, str], command: str, cache: str) -> dict[str, Any]:
    """One measured run of ``cmd``: its peak resident memory and how it was read."""
    if shutil.which("time") and Path("/usr/bin/time").exists():
        r = subprocess.run(["/usr/bin/time", "-v", *cmd], capture_output=True, text=True, cwd=ROOT, env=env)
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr)
        peak_kb = int(m.group(1)) if m else None
        how = "/usr/bin/time -v"
    else:
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        r = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, env=env)
        peak_kb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        if peak_kb <= before:
            peak_kb = None  # an earlier child was bigger: getrusage cannot tell
        how = "getrusage(RUSAGE_CHILDREN)"
    mb = peak_kb / 1024 if peak_kb else None
    ok = bool(mb is not None and mb <= TARGET_PEAK_MB)
    return {"command": command, "returncode": r.returncode, "peak_mb": mb, "measured_with": how,
            "target_mb": TARGET_PEAK_MB, "ok": ok, "model_cache": cache}


def _close(it: Any) -> None:
    for e in list(it.pool.entities.values()):
        e.on_destroy()


def best_of(repeats: int, robot: str = "talos") -> dict[str, Any]:
    """`fast_mode` `repeats` times: the run of median total time, with every run's real-time factor."""
    runs = sorted((fast_mode(robot) for _ in range(repeats)), key=lambda r: r["tick_us"]["total"])
    mid = dict(runs[len(runs) // 2])
    mid["realtime_factor_runs"] = [r["realtime_factor"] for r in runs]
    return mid


def run(quick: bool = False) -> dict[str, Any]:
    """Every measurement; `quick` runs the reach demo once (not 3 times), paces 5 s instead of 60 s and
    records 0.5 s instead of 2 s."""
    repeats = 1 if quick else 3
    return {
        "benchmark": "tick",
        "quick": quick,
        "machine": machine(),
        "versions": versions("numpy", "scipy", "pin", "mujoco"),
        "fast": best_of(repeats),
        "fast_g1": best_of(repeats, "g1"),
        "realtime": realtime_mode(5.0 if quick else 60.0),
        "realtime_g1_500hz": realtime_g1_500hz(5.0 if quick else 60.0),
        "realtime_stand": realtime_stand(),
        "memory": peak_memory(),
        "memory_cold": peak_memory(cold=True) if Path("/usr/bin/time").exists() else None,
        "memory_g1": peak_memory(robot="g1"),
        "recording": recording_cost(0.5 if quick else 2.0),
    }


def _print(res: dict[str, Any]) -> None:
    for key in ("fast", "fast_g1"):
        f = res[key]
        s = f["tick_us"]
        print(f"fast mode, {f['robot']} reach.sot: {f['ticks']} ticks, real-time factor "
              f"{f['realtime_factor']:.1f} "
              f"({s['total']:.0f} us/tick: graph {s['graph']:.0f}, SOT {s['sot_solve']:.0f}, physics "
              f"{s['physics']:.0f}, device {s['device_rest']:.0f})" + ("" if key != "fast" else
                                                                        f"  [target >= {TARGET_RT_FACTOR:g}: "
                                                                        f"{'ok' if f['ok'] else 'MISSED'}]"))
    for key in ("realtime", "realtime_g1_500hz"):
        r = res[key]
        print(f"real-time mode, {r['robot']} at {1 / r['period_s']:.0f} Hz, {r['seconds']:g} s: {r['late_ticks']} late "
              f"of {r['ticks']} ticks, on time {100 * r['on_time_ratio']:.2f} %, worst {r['worst_lateness_ms']:.1f} ms "
              f"late, drift {r['drift_ms']:.0f} ms  [target >= {100 * TARGET_ON_TIME:g} %: "
              f"{'ok' if r['ok'] else 'MISSED'}]")
    st = res["realtime_stand"]
    print(f"real-time play {st['ticks']} of the standing stack: {st['late_ticks']} late of {st['paced_ticks']} "
          f"({100 * st['late_share']:.2f} %, worst {st['worst_lateness_ms']:.1f} ms), wall {st['wall_s']:.3f} s for "
          f"{st['scheduled_s']:g} s scheduled  [target < {100 * TARGET_STAND_LATE:g} % late, on schedule: "
          f"{'ok' if st['ok'] else 'MISSED'}]")
    for key in ("memory", "memory_cold", "memory_g1"):
        m = res.get(key)
        if not m:
            continue
        peak = f"{m['peak_mb']:.0f} MB" if m["peak_mb"] else "unknown"
        print(f"peak memory of {m['command']}, model cache {m['model_cache']}: {peak} ({m['measured_with']})  "
              f"[target <= {TARGET_PEAK_MB:g} MB: {'ok' if m['ok'] else 'MISSED'}]")
    v = res["recording"]
    if "skipped" in v:
        print(f"recording: skipped, {v['skipped']}")
    else:
        print(f"recording {v['sim_s']:g} s at {v['fps']:g} fps {v['size'][0]}x{v['size'][1]} "
              f"(MUJOCO_GL={v['mujoco_gl'] or 'default'}): ticks {v['ticks_wall_s_without']:.2f} s -> "
              f"{v['ticks_wall_s_recording']:.2f} s while recording, file written after "
              f"{v['until_file_written_s']:.2f} s; {v['render_ms_per_frame']:.0f} ms per frame")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--json", metavar="FILE", help="write the results as JSON")
    p.add_argument("--quick", action="store_true", help="5 s of real-time pacing instead of 60 s")
    args = p.parse_args(argv)
    res = run(args.quick)
    _print(res)
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    ok = (res["fast"]["ok"] and res["realtime"]["ok"] and res["realtime_g1_500hz"]["ok"] and res["realtime_stand"]["ok"]
          and res["memory"]["ok"])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
