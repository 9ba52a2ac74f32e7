"""The SoT's tick against MuJoCo's own step: how much the control costs beside the physics it drives.

For each demo (stand, reach, force, walk) on each robot (Talos, G1), run it as `sotshell --robot R demos/X.sot`
does (in this process) and read the Device's figures: the whole tick (time + 1, the control pulled through the
graph, limits, integration, servo targets, the physics' sub-steps, the after-tick list), the control's part
(`graph_and_sot`) and the physics inside the tick. In the same process, MuJoCo alone: `mj_step` of the same
model for the same sub-steps per period, the robot standing in its reference posture, timed after each tick of
the run on a separate copy (paired: the machine's speed, which changes during a run on this VM, is then the same
for both; `_PairedStep`), and 400 periods after the run as before stop 46 (reported beside it). The issue's
target: the whole tick <= 2.0 x that paired `mj_step` period.

    python benchmarks/bench_mujoco.py [--json FILE] [--quick] [--robots talos,g1] [--demos stand,reach]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

DEMOS = ("stand", "reach", "force", "walk")
ROBOTS = ("talos", "g1")
TARGET_RATIO = 2.0


def mj_step_period_us(robot: str, periods: int = 400) -> tuple[float, int]:
    """MuJoCo alone: the median time (us) of `mj_step` for one control period's sub-steps, standing."""
    import mujoco

    from sotshell.robots.model import load_robot
    from sotshell.robots.sim.simulation import Simulation

    sim = Simulation(load_robot(robot))
    sim.reset()
    m, d, k = sim.model, sim.data, sim.substeps
    for _ in range(50):
        mujoco.mj_step(m, d, k)
    times = []
    for _ in range(periods):
        t0 = time.perf_counter_ns()
        mujoco.mj_step(m, d, k)
        times.append(time.perf_counter_ns() - t0)
    sim.close()
    return statistics.median(times) / 1e3, k


class _PairedStep:
    """While in the `with`, after each call of `Device.tick` time one control period of MuJoCo alone (`mj_step` of
    a separate copy of the same model, standing, the same sub-steps), so that the baseline is sampled tick by tick
    with the demo: a machine whose speed changes during a run (this 2-core VM's does, by 1.5x) then slows both
    alike, where a baseline timed after the run may fall in another phase. The standing copy is put back to its
    start every `reset_every` periods (untimed)."""

    def __init__(self, robot: str, reset_every: int = 400) -> None:
        self.robot, self.reset_every = robot, reset_every
        self.times: list[int] = []

    def __enter__(self) -> list[int]:
        import mujoco

        from sotshell.robots.device import Device
        from sotshell.robots.model import load_robot
        from sotshell.robots.sim.simulation import Simulation

        sim = self.sim = Simulation(load_robot(self.robot))
        sim.reset()
        m, d, k = sim.model, sim.data, sim.substeps
        self.substeps = k
        for _ in range(50):
            mujoco.mj_step(m, d, k)
        start = (d.qpos.copy(), d.qvel.copy(), d.act.copy(), d.ctrl.copy())
        real = self.real = Device.__dict__["tick"]
        times = self.times
        every = self.reset_every
        clock = time.perf_counter_ns

        def tick(*a, **kw):
            try:
                return real(*a, **kw)
            finally:
                if len(times) % every == every - 1:
                    d.qpos[:], d.qvel[:], d.act[:], d.ctrl[:] = start
                    d.time = 0.0
                    mujoco.mj_forward(m, d)
                t0 = clock()
                mujoco.mj_step(m, d, k)
                times.append(clock() - t0)

        Device.tick = tick
        return times

    def __exit__(self, *exc: object) -> None:
        from sotshell.robots.device import Device

        Device.tick = self.real
        self.sim.close()


class _Timed:
    """Record the duration (ns) of each call of a method of a class while in the `with` (the median is then
    robust to the other processes of a shared machine, which a mean over the run is not)."""

    def __init__(self, cls: type, name: str) -> None:
        self.cls, self.name, self.times = cls, name, []

    def __enter__(self) -> list[int]:
        real = self.real = self.cls.__dict__[self.name]
        times = self.times

        def timed(*a, **k):
            t0 = time.perf_counter_ns()
            try:
                return real(*a, **k)
            finally:
                times.append(time.perf_counter_ns() - t0)

        setattr(self.cls, self.name, timed)
        return times

    def __exit__(self, *exc: object) -> None:
        setattr(self.cls, self.name, self.real)


def demo_tick(robot: str, demo: str) -> dict:
    """Run demos/DEMO.sot on ROBOT (as the CLI does, here) and return the Device's per-tick figures (us): the
    means over the run from its summary, the medians of each tick and of its physics."""
    from sotshell.robots.device import Device
    from sotshell.robots.sim.simulation import Simulation
    from sotshell.shell.cli import main

    paired = _PairedStep(robot)
    with tempfile.TemporaryDirectory() as tmp, _Timed(Device, "tick") as ticks, \
            _Timed(Simulation, "step_tick") as physics, paired as alone:
        out = Path(tmp) / "s.json"
        cwd = os.getcwd()
        os.chdir(ROOT / "demos")
        try:
            code = main(["--robot", robot, f"{demo}.sot", "--summary", str(out)])
        finally:
            os.chdir(cwd)
        if code != 0:
            raise RuntimeError(f"{demo}.sot on {robot} exited with {code}")
        s = json.loads(out.read_text())
    us = s["tick_us"]
    return {"ticks": s["ticks"], "tick_mean_us": us["total"], "control_mean_us": us["graph_and_sot"],
            "physics_in_tick_mean_us": us["physics"], "tick_us": statistics.median(ticks) / 1e3,
            "physics_in_tick_us": statistics.median(physics) / 1e3, "fell": s["fell"],
            "mj_step_paired_us": statistics.median(alone) / 1e3, "substeps": paired.substeps}


def load() -> str:
    try:
        return " ".join(f"{x:.2f}" for x in os.getloadavg())
    except OSError:
        return "?"


def run(robots: tuple[str, ...], demos: tuple[str, ...], periods: int) -> dict:
    rows = []
    for robot in robots:
        for demo in demos:
            before = load()
            r = demo_tick(robot, demo)
            alone_us, k = mj_step_period_us(robot, periods)
            step_us = r["mj_step_paired_us"]
            r.update(robot=robot, demo=demo, substeps=k, mj_step_period_us=step_us, mj_step_after_us=alone_us,
                     ratio_tick_over_mj_step=r["tick_us"] / step_us,
                     ratio_tick_over_mj_step_after=r["tick_us"] / alone_us,
                     ratio_tick_over_physics_in_tick=r["tick_us"] / r["physics_in_tick_us"],
                     load_before=before, load_after=load())
            r["met"] = r["ratio_tick_over_mj_step"] <= TARGET_RATIO
            rows.append(r)
            print(f"{robot:6s} {demo:6s} tick {r['tick_us']:7.1f} us (control {r['control_mean_us']:6.1f}, physics "
                  f"{r['physics_in_tick_us']:6.1f}) mj_step x{k} {step_us:6.1f} us (after the run {alone_us:6.1f}) -> "
                  f"{r['ratio_tick_over_mj_step']:.2f} (load {r['load_after']})", flush=True)
    return {"target_ratio": TARGET_RATIO, "rows": rows}


def table(res: dict, info: dict) -> str:
    lines = [f"SoT tick over MuJoCo's mj_step (same model, same sub-steps, same process) — {info['cpu']}, "
             f"{info['cores']} cores, {info['date']}",
             "",
             "Medians over the ticks of the run (means in parentheses); mj_step alone: the median of one period of a "
             "separate standing copy of the model timed after each tick of the run (paired, so that both see the same "
             "phases of the machine's speed; in parentheses: 400 periods timed after the run, as before stop 46). "
             f"The stacks: {info.get('stack_path', 'compiled (the default)')}.",
             "",
             "| robot | demo | ticks | whole tick µs | control µs (mean) | physics in tick µs | mj_step period µs "
             "| tick / mj_step | target | load (1, 5, 15 min) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        lines.append(f"| {r['robot']} | {r['demo']} | {r['ticks']} | {r['tick_us']:.0f} ({r['tick_mean_us']:.0f}) | "
                     f"{r['control_mean_us']:.0f} | {r['physics_in_tick_us']:.0f} ({r['physics_in_tick_mean_us']:.0f}) "
                     f"| {r['mj_step_period_us']:.0f} ({r.get('mj_step_after_us', r['mj_step_period_us']):.0f}; "
                     f"x{r['substeps']}) | {r['ratio_tick_over_mj_step']:.2f} | <= {TARGET_RATIO:g} "
                     f"{'met' if r['met'] else 'missed'} | "
                     f"{r['load_after']} |")
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results (with machine and versions) to this file")
    ap.add_argument("--table", help="write the markdown table to this file")
    ap.add_argument("--quick", action="store_true", help="stand and reach only, Talos only")
    ap.add_argument("--robots", default=",".join(ROBOTS))
    ap.add_argument("--demos", default=",".join(DEMOS))
    ap.add_argument("--general", action="store_true",
                    help="every stack on its general path (`sot.compile false`): the tick before the compiled stack")
    a = ap.parse_args()
    robots = ("talos",) if a.quick else tuple(a.robots.split(","))
    demos = ("stand", "reach") if a.quick else tuple(a.demos.split(","))
    if a.general:
        from sotshell.control.sot import SOT

        SOT.compile_default = False
    res = run(robots, demos, 200 if a.quick else 400)
    info = machine()
    info["stack_path"] = "general (sot.compile false)" if a.general else "compiled (the default)"
    text = table(res, info)
    print(text)
    if a.json:
        Path(a.json).write_text(json.dumps({"machine": info, "versions": versions("numpy", "scipy", "pin", "mujoco",
                                                                                  "sotshell"), "mujoco": res},
                                           indent=2) + "\n")
    if a.table:
        Path(a.table).write_text(text)


if __name__ == "__main__":
    main()
