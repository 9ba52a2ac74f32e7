"""Force-based control (paper IV, eq. 11-14) on MuJoCo: the cost of the force graph, the real-time factor of
demos/force.sot, and how faithful the admittance is.

* one tick of the force graph: the pull of `OpenHRP.control` in demos/force.sot's graph (Dynamic with the CRBA
  A(q) of size nv = 38, the wrist's ForceCompensation, MassApparent and the WSOT sharing one Cholesky of A per
  tick, IntegratorForceExact, the WSOT's triangular solves), while a person pulls the hand; median and p99 over
  the ticks, the same graph with a plain SOT beside it, the same WSOT graph with BLAS on every core (as numpy and
  scipy start, without sotshell's one-thread limit: on a loaded machine a BLAS thread waiting for a core stalls
  the tick), and the weighted solve alone;
* the real-time factor of demos/force.sot as written (simulated time over the ticks' wall time; target >= 5),
  and over the process's CPU time (the machine is shared: its other load shows in wall time only);
* fidelity: the hand's measured velocity (MuJoCo) along a pull of 5, 15 and 30 N forward, sideways and up,
  against f/B (and against (f - dead zone)/B, what the integrator is given); the apparent mass seen in the
  response to a force step (the time constant tau of the hand's velocity along the force: m = B tau) against
  Lambda = (J A^-1 J^T)^-1 along the force (and Lambda + the hand's own 1.38 kg, which the sensor also feels).

    python benchmarks/bench_force.py [--json FILE] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

TARGET_RTF = 5.0
DEMO = ROOT / "demos" / "force.sot"
HAND = "wrist_left_ft_link"
B = 150.0
DEAD_ZONE = 1.0
HAND_MASS = 1.38407


def graph_script(stack: str = "WSOT") -> str:
    """demos/force.sot's graph (before it plays), with the stack of the given class."""
    text = DEMO.read_text()
    text = text[: text.index("OpenHRP.play 200")]
    text = text.replace("import force-graph.sot", (ROOT / "demos" / "force-graph.sot").read_text())
    if stack == "SOT":
        text = text.replace("new WSOT sot", "new SOT sot").replace("plug dyn.inertia sot.weight\n", "")
    return text


def _interp(stack: str = "WSOT") -> Any:
    from sotshell import Interpreter

    it = Interpreter(robot="talos")
    it.execute(graph_script(stack), str(DEMO))
    return it


def tick_cost(ticks: int) -> dict[str, Any]:
    """Per tick: the graph's pull (control) and the whole tick, standing 0.5 s then pulled 15 N forward."""
    from threadpoolctl import threadpool_limits

    out: dict[str, Any] = {}
    for stack in ("WSOT", "SOT", "WSOT-blas-threads"):
        it = _interp(stack.split("-")[0])
        dev = it.pool.entities["OpenHRP"]
        it.execute("OpenHRP.play 100")
        it.execute(f"OpenHRP.pull {HAND} 15 0 0")
        graph, whole = [], []
        threads = os.cpu_count() if stack.endswith("threads") else None  # (None: sotshell's limit, 1)
        c0 = time.process_time()
        with threadpool_limits(limits=threads, user_api="blas"):
            for _ in range(ticks):
                g0 = dev.figures.control_s
                t0 = time.perf_counter()
                dev.tick()
                whole.append(time.perf_counter() - t0)
                graph.append(dev.figures.control_s - g0)
        cpu = time.process_time() - c0
        g, w = np.array(graph) * 1e6, np.array(whole) * 1e6
        out[stack] = {"graph_us": {"median": float(np.median(g)), "p99": float(np.percentile(g, 99))},
                      "tick_us": {"median": float(np.median(w)), "p99": float(np.percentile(w, 99))},
                      "cpu_us_per_tick": 1e6 * cpu / ticks, "fell": dev.fell}
        if stack == "WSOT":
            out["weighted_solve_us"] = _solve_cost(it)
        for e in list(it.pool.entities.values()):
            e.on_destroy()
    return out


def _solve_cost(it: Any, n: int = 2000) -> dict[str, float]:
    """The weighted solve alone on the tick's stack (factor W, J S^-1, the hierarchy, S^-1 u) vs the plain one."""
    from sotshell.control.solver import HierarchySolver
    from sotshell.control.weighted import WeightedSolver

    levels = [(it.value(f"{t}.jacobian"), it.value(f"{t}.task")) for t in
              ("taskFeet", "taskCom", "taskForceLH", "taskPosture")]
    A = it.value("dyn.inertia")
    rows = tuple(j.shape[0] for j, _ in levels)
    J = np.vstack([j for j, _ in levels])
    e = np.concatenate([x for _, x in levels])
    ws, ps = WeightedSolver(38), HierarchySolver(38)
    res = {}
    for name, fn in (("weighted", lambda: (ws.set_weight(A), ws.solve_stacked(J.copy(), e.copy(), rows,
                                                                             (1e-6,) * 4))),
                     ("plain", lambda: ps.solve_stacked(J.copy(), e.copy(), rows, (1e-6,) * 4))):
        for _ in range(50):
            fn()
        ts = []
        for _ in range(n):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
        res[f"{name}_median_us"] = float(np.median(ts) * 1e6)
        res[f"{name}_p99_us"] = float(np.percentile(ts, 99) * 1e6)
    return res


def demo_rtf(demo: Path = DEMO) -> dict[str, Any]:
    """A demo as written: its device's real-time factor, wall and CPU."""
    from sotshell import Interpreter

    it = Interpreter(robot="talos")
    it.execute(f"pushImportPaths {demo.parent}")
    c0 = time.process_time()
    it.execute(demo.read_text(), str(demo))
    cpu = time.process_time() - c0
    s = it.pool.entities["OpenHRP"].summary()
    r = {"realtime_factor": s["realtime_factor"], "realtime_factor_cpu": s["sim_time_s"] / cpu,
         "sim_time_s": s["sim_time_s"], "tick_us": s["tick_us"], "fell": s["fell"], "force": s.get("force")}
    for e in list(it.pool.entities.values()):
        e.on_destroy()
    return r


def fidelity(forces: tuple[float, ...], pull_s: float) -> list[dict[str, Any]]:
    """The hand's steady velocity along a pull, for each force and direction; the apparent mass at 15 N."""
    rows = []
    for name, d in (("forward", (1.0, 0, 0)), ("sideways", (0, 1.0, 0)), ("up", (0, 0, 1.0))):
        for f in forces:
            it = _interp()
            dev = it.pool.entities["OpenHRP"]
            it.execute("OpenHRP.play 100")
            R = it.value("lhRot.out")
            dirn = np.array(d)
            ds = R.T @ dirn  # the pull's direction in the sensor frame (where Lambda is expressed)
            lam = it.value("massLH.mass")[:3, :3]
            lam_along = float(1.0 / (ds @ np.linalg.inv(lam) @ ds))
            fx, fy, fz = (f * dirn).tolist()
            it.execute(f"OpenHRP.pull {HAND} {fx} {fy} {fz}")
            n = int(round(pull_s / 0.005))
            sim = dev.sim
            bid, site = sim.grip_site(HAND)
            vel = []
            for _ in range(n):
                dev.tick()
                vel.append(sim.person.point_velocity(bid, site) @ dirn)
            v = np.array(vel)
            steady = float(np.mean(v[n // 2:]))
            row = {"direction": name, "force_N": f, "speed_m_s": steady, "f_over_B": f / B,
                   "ratio": steady / (f / B), "ratio_dead_zone": steady / (max(f - DEAD_ZONE, 0) / B),
                   "fell": dev.fell}
            if f == 15.0:
                # time constant: first time the speed reaches 63 % of its steady value
                k = int(np.argmax(v >= 0.632 * steady)) if steady > 0 else 0
                tau = (k + 1) * 0.005
                row.update({"tau_s": tau, "apparent_mass_kg": B * tau, "lambda_kg": lam_along,
                            "lambda_plus_hand_kg": lam_along + HAND_MASS})
            rows.append(row)
            for e in list(it.pool.entities.values()):
                e.on_destroy()
    return rows


def run(quick: bool = False) -> dict[str, Any]:
    load0 = os.getloadavg()[0]
    ticks = 200 if quick else 600
    cost = tick_cost(ticks)
    rtf = [demo_rtf() for _ in range(1 if quick else 3)]
    # the reference on the same (shared) machine at the same time: standing, no force graph
    stand = demo_rtf(ROOT / "demos" / "stand.sot")
    rtfs = sorted(r["realtime_factor"] for r in rtf)
    fid = fidelity((15.0,) if quick else (5.0, 15.0, 30.0), 1.0 if quick else 1.5)
    return {"benchmark": "force", "demo": str(DEMO.relative_to(ROOT)), "quick": quick,
            "tick_cost": cost, "demo_runs": rtf, "realtime_factor_runs": rtfs,
            "realtime_factor_median": rtfs[len(rtfs) // 2],
            "realtime_factor_cpu_median": float(np.median([r["realtime_factor_cpu"] for r in rtf])),
            "stand_reference": {k: stand[k] for k in ("realtime_factor", "realtime_factor_cpu", "tick_us")},
            "target_realtime_factor": TARGET_RTF,
            "meets_target": bool(rtfs[len(rtfs) // 2] >= TARGET_RTF), "fidelity": fid,
            "load_average_1min": [round(load0, 2), round(os.getloadavg()[0], 2)],
            "machine": machine(), "versions": versions("numpy", "scipy", "pin", "mujoco", "threadpoolctl")}


def table(res: dict[str, Any]) -> str:
    c = res["tick_cost"]
    lines = ["| what | median | p99 |", "|---|---|---|"]
    for stack in ("WSOT", "SOT", "WSOT-blas-threads"):
        if stack not in c:
            continue
        g, t = c[stack]["graph_us"], c[stack]["tick_us"]
        what = "WSOT, BLAS on every core" if stack.endswith("threads") else stack
        lines.append(f"| force graph, {what} (pull of control) | {g['median']:.0f} us | {g['p99']:.0f} us |")
        lines.append(f"| whole tick, {what} (graph + physics + person) | {t['median']:.0f} us | {t['p99']:.0f} us |")
    w = c["weighted_solve_us"]
    lines.append(f"| weighted solve alone (Cholesky of A, J S^-1, hierarchy, S^-1 u) | {w['weighted_median_us']:.0f} us"
                 f" | {w['weighted_p99_us']:.0f} us |")
    lines.append(f"| plain solve alone, same stack | {w['plain_median_us']:.0f} us | {w['plain_p99_us']:.0f} us |")
    runs = ", ".join(f"{x:.2f}" for x in res["realtime_factor_runs"])
    ref = res["stand_reference"]
    lines += ["", f"demos/force.sot real-time factor (wall): {runs}; median {res['realtime_factor_median']:.2f} "
              f"(target >= {TARGET_RTF:g}: {'met' if res['meets_target'] else 'NOT met'}); over CPU time: "
              f"{res['realtime_factor_cpu_median']:.2f}; demos/stand.sot at the same time (no force graph): wall "
              f"{ref['realtime_factor']:.2f}, CPU {ref['realtime_factor_cpu']:.2f}",
              "",
              "| pull | force (N) | speed (m/s) | f/B | speed / (f/B) | speed / ((f-dz)/B) | tau (s) | m = B tau (kg) "
              "| Lambda (kg) | Lambda + hand (kg) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in res["fidelity"]:
        extra = (f"{r['tau_s']:.3f} | {r['apparent_mass_kg']:.2f} | {r['lambda_kg']:.2f} | "
                 f"{r['lambda_plus_hand_kg']:.2f}" if "tau_s" in r else " | | |")
        lines.append(f"| {r['direction']} | {r['force_N']:g} | {r['speed_m_s']:.4f} | {r['f_over_B']:.4f} | "
                     f"{r['ratio']:.3f} | {r['ratio_dead_zone']:.3f} | {extra} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results (with machine and versions) to this file")
    ap.add_argument("--quick", action="store_true", help="fewer ticks, one demo run, 15 N only")
    args = ap.parse_args()
    res = run(args.quick)
    txt = table(res)
    m = res["machine"]
    print(f"{m['date']} on {m['cpu']} ({m['cores']} cores, load average {res['load_average_1min'][0]} at the start, "
          f"{res['load_average_1min'][1]} at the end); {res['versions']}")
    print(txt)
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
        Path(args.json).with_suffix(".txt").write_text(txt + "\n")


if __name__ == "__main__":
    main()
