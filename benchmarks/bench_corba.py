"""The CORBA server (paper II-C) while the MuJoCo robot ticks in real time: round trips, load, faults.

The server runs in this process: `demos/remote.sot` (Talos on MuJoCo, feet + CoM + hand + posture), its
background loop paced at 5 ms, and a SotServer on loopback. Clients are other processes (real GIOP over TCP):
- round trip: one client, runAndRead("sot.display") and readVector("dyn.com"), median and p99
  (targets: median <= 0.5 ms, p99 <= 2 ms);
- load: 8 clients x 2,000 mixed calls (runAndRead of a unique echo, readVector, writeOutputVectorSignal into
  the hand target): lost or mismatched replies (target 0), late ticks (target <= 0.5 %), server memory;
- faults (the server started with --allow-code, so that `run` is tried): a client killed mid-call, a client
  that never reads, 10 MB of text, malformed UTF-8, a command that raises, `run` of a missing file: the server
  answers afterwards and the loop kept ticking.
Late ticks are the device's own count (a tick that ended after its deadline), over each phase.

    python benchmarks/bench_corba.py [--json FILE] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

DEMO = ROOT / "demos" / "remote.sot"
TARGET_MEDIAN_MS, TARGET_P99_MS, TARGET_LATE = 0.5, 2.0, 0.005


# -- clients (run as separate processes: `--worker KIND URI N ID`) ---------------------------------------
def worker(kind: str, uri: str, n: int, ident: int) -> dict[str, Any]:
    import numpy as np

    from sotshell.remote import RemoteError, connect

    c = connect(uri, timeout=10)
    if kind == "roundtrip":
        out: dict[str, Any] = {}
        for name, call in (("runAndRead(sot.display)", lambda: c.run_and_read("sot.display")),
                           ("readVector(dyn.com)", lambda: c.read_vector("dyn.com"))):
            for _ in range(50):
                call()
            ts = np.empty(n)
            for i in range(n):
                t0 = time.perf_counter()
                call()
                ts[i] = time.perf_counter() - t0
            ts *= 1e3
            out[name] = {"calls": n, "median_ms": float(np.median(ts)), "p99_ms": float(np.percentile(ts, 99)),
                         "max_ms": float(ts.max())}
        return out
    rank = c.create_output_vector_signal("benchTarget")
    lost = mismatched = 0
    t0 = time.perf_counter()
    for i in range(n):
        try:
            k = i % 3
            if k == 0:
                tag = f"client{ident}-call{i}"
                if c.run_and_read(f"echo {tag}") != tag:
                    mismatched += 1
            elif k == 1:
                if c.read_vector("dyn.com").shape != (3,):
                    mismatched += 1
            else:
                c.write_output_vector_signal(rank, [0.0, 0.0, 0.0])
        except RemoteError:
            lost += 1
    return {"calls": n, "lost": lost, "mismatched": mismatched, "wall_s": time.perf_counter() - t0}


def _spawn(kind: str, uri: str, n: int, ident: int = 0) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, __file__, "--worker", kind, uri, str(n), str(ident)],
                            stdout=subprocess.PIPE, text=True, cwd=ROOT)


def _result(p: subprocess.Popen, timeout: float = 600) -> dict[str, Any]:
    out, _ = p.communicate(timeout=timeout)
    if p.returncode != 0:
        return {"failed": p.returncode}
    return json.loads(out.strip().splitlines()[-1])


# -- the server side -------------------------------------------------------------------------------------
def rss_mb() -> float:
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


class Phase:
    """The device's late and paced ticks over a phase."""

    def __init__(self, dev: Any) -> None:
        self.dev = dev
        self.late0, self.paced0, self.t0 = dev.loop.late_ticks, dev.loop.paced_ticks, time.perf_counter()

    def figures(self) -> dict[str, Any]:
        late, paced = self.dev.loop.late_ticks - self.late0, self.dev.loop.paced_ticks - self.paced0
        return {"ticks": paced, "late_ticks": late, "late_pct": 100.0 * late / paced if paced else None,
                "wall_s": time.perf_counter() - self.t0}


def faults(uri: str, client: Any, dev: Any) -> dict[str, Any]:
    """Each fault, then: does the server answer, and did the loop tick meanwhile?"""
    out: dict[str, Any] = {}

    def still_serving(name: str, before: int, detail: str) -> None:
        time.sleep(0.1)  # 20 ticks' time: the loop must have ticked meanwhile
        ok = client.run_and_read("echo alive") == "alive"
        out[name] = {"serving": ok, "loop_ticked": dev.loop.paced_ticks > before, "detail": detail}

    t = dev.loop.paced_ticks
    code = f"from sotshell.remote import connect; connect({uri!r}).run_and_read('sleep 3')"
    victim = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT)
    time.sleep(1.5)
    victim.kill()
    victim.wait()
    still_serving("client killed mid-call", t, "killed during a remote 'sleep 3'")
    t = dev.loop.paced_ticks
    host, port = uri.split("::")[1].split("/")[0].rsplit(":", 1)
    s = socket.create_connection((host, int(port)))
    s.sendall(b"GIOP\x01\x02\x01\x00\x00\x00\x10\x00half a request")
    time.sleep(0.5)
    still_serving("client that never reads", t, "half a GIOP request, the connection held open")
    s.close()
    from sotshell.remote import RemoteError

    t = dev.loop.paced_ticks
    try:
        client.run_and_read("echo " + "x" * (10 << 20))
        detail = "accepted (!)"
    except RemoteError as e:
        detail = str(e)
    still_serving("10 MB of command text", t, detail)
    t = dev.loop.paced_ticks
    still_serving("malformed UTF-8", t, client._server.runAndRead("echo \xff\xfe").splitlines()[0])
    t = dev.loop.paced_ticks
    still_serving("a command that raises", t, client.run_and_read("dyn.createOpPoint x no_such_frame")
                  .splitlines()[0])
    t = dev.loop.paced_ticks
    still_serving("run of a missing file", t, client.run_and_read("run no/such/file.sot").splitlines()[0])
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--json")
    p.add_argument("--quick", action="store_true", help="fewer calls (a check that it runs)")
    p.add_argument("--worker", nargs=4, metavar=("KIND", "URI", "N", "ID"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.worker:
        kind, uri, n, ident = args.worker
        print(json.dumps(worker(kind, uri, int(n), int(ident))))
        return 0
    os.environ.setdefault("MUJOCO_GL", "osmesa")
    from sotshell import Interpreter
    from sotshell.remote import connect
    from sotshell.remote.server import SotServer

    n_rt, n_load, clients = (200, 200, 8) if args.quick else (2000, 2000, 8)
    it = Interpreter(sink=lambda text: None)
    it.execute(DEMO.read_text(), str(DEMO))
    dev = it.pool.entities["OpenHRP"]
    server = SotServer(it, allow_code=True)  # (so that `run` of a missing file reaches the file lookup)
    uri = server.start()
    result: dict[str, Any] = {"benchmark": "bench_corba", "machine": machine(),
                              "versions": versions("numpy", "pin", "mujoco", "cmeel-omniorbpy", "cmeel-omniorb"),
                              "uri": uri, "robot": "talos (MuJoCo, demos/remote.sot)", "quick": args.quick,
                              "load_average_at_start": os.getloadavg()}
    time.sleep(1.0)
    ph = Phase(dev)
    time.sleep(3.0)
    result["idle"] = ph.figures()

    ph = Phase(dev)
    rt = _result(_spawn("roundtrip", uri, n_rt))
    result["roundtrip"] = {**rt, **ph.figures()}

    # the load: the output the clients write is plugged into the hand target (zeros: the hand stays)
    c = connect(uri, timeout=10)
    c.write_output_vector_signal(c.create_output_vector_signal("benchTarget"), [0.0, 0.0, 0.0])
    c.run("plug corba.benchTarget lhOffset.in2")
    mem0 = rss_mb()
    ph = Phase(dev)
    procs = [_spawn("load", uri, n_load, i) for i in range(clients)]
    res = [_result(q) for q in procs]
    load = ph.figures()
    mem1 = rss_mb()
    ph2 = Phase(dev)
    res2 = [_result(q) for q in [_spawn("load", uri, n_load, 100 + i) for i in range(clients)]]
    mem2 = rss_mb()
    load2 = ph2.figures()
    total = sum(r.get("calls", 0) for r in res + res2)
    result["load"] = {"clients": clients, "calls_per_client": n_load, "rounds": 2, "calls": total,
                      "lost": sum(r.get("lost", 0) for r in res + res2) +
                      sum(n_load for r in res + res2 if "failed" in r),
                      "mismatched": sum(r.get("mismatched", 0) for r in res + res2),
                      "round1": load, "round2": load2,
                      "late_pct": 100.0 * (load["late_ticks"] + load2["late_ticks"]) /
                      max(1, load["ticks"] + load2["ticks"]),
                      "server_rss_mb": {"before": mem0, "after_round1": mem1, "after_round2": mem2},
                      "calls_per_s": total / (load["wall_s"] + load2["wall_s"])}
    result["faults"] = faults(uri, c, dev)
    result["fell"] = bool(dev.fell)
    result["load_average_at_end"] = os.getloadavg()
    c.close()
    it.execute("OpenHRP.stop")
    server.stop()

    rr = result["roundtrip"]
    checks = {
        "roundtrip_median": all(v["median_ms"] <= TARGET_MEDIAN_MS for k, v in rr.items() if isinstance(v, dict)),
        "roundtrip_p99": all(v["p99_ms"] <= TARGET_P99_MS for k, v in rr.items() if isinstance(v, dict)),
        "no_lost_or_mismatched": result["load"]["lost"] == 0 and result["load"]["mismatched"] == 0,
        "late_ticks_under_load": result["load"]["late_pct"] <= 100 * TARGET_LATE,
        "faults_survived": all(f["serving"] and f["loop_ticked"] for f in result["faults"].values()),
    }
    result["targets"] = {"median_ms": TARGET_MEDIAN_MS, "p99_ms": TARGET_P99_MS, "late_pct": 100 * TARGET_LATE}
    result["checks"] = checks
    print(table(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")
        Path(args.json).with_suffix(".txt").write_text(table(result) + "\n")
    return 0


def table(r: dict[str, Any]) -> str:
    m, v = r["machine"], r["versions"]
    la = r["load_average_at_start"]
    lines = [f"bench_corba — {m['date']}, {m['cpu']} ({m['cores']} cores, load average {la[0]:.1f} at the "
             f"start), Python {v['python']}, omniORBpy {v['cmeel-omniorbpy']}, omniORB {v['cmeel-omniorb']}, "
             f"mujoco {v['mujoco']}",
             "", "| what | median | p99 | max | late ticks during |", "|---|---|---|---|---|"]
    rt = r["roundtrip"]
    for k, x in rt.items():
        if isinstance(x, dict):
            lines.append(f"| {k} ({x['calls']} calls) | {x['median_ms']:.3f} ms | {x['p99_ms']:.3f} ms | "
                         f"{x['max_ms']:.2f} ms | {rt['late_ticks']} of {rt['ticks']} ({rt['late_pct']:.2f} %) |")
    ld = r["load"]
    idle = r["idle"]
    rss = ld["server_rss_mb"]
    lines += ["", "| load | figure |", "|---|---|",
              f"| calls | {ld['clients']} clients x {ld['calls_per_client']} x {ld['rounds']} rounds = {ld['calls']}"
              f" ({ld['calls_per_s']:.0f} calls/s) |",
              f"| lost / mismatched replies | {ld['lost']} / {ld['mismatched']} |",
              f"| late ticks under load | {ld['late_pct']:.2f} % (round 1: {ld['round1']['late_ticks']} of "
              f"{ld['round1']['ticks']}, round 2: {ld['round2']['late_ticks']} of {ld['round2']['ticks']}) |",
              f"| late ticks idle (no client, 3 s) | {idle['late_ticks']} of {idle['ticks']} |",
              f"| server RSS | {rss['before']:.0f} MB before, {rss['after_round1']:.0f} after round 1, "
              f"{rss['after_round2']:.0f} after round 2 |",
              "", "| fault | serving after | loop ticked | answer |", "|---|---|---|---|"]
    for k, f in r["faults"].items():
        lines.append(f"| {k} | {f['serving']} | {f['loop_ticked']} | {f['detail'][:90]} |")
    lines += ["", "targets: " + ", ".join(f"{k} {'met' if ok else 'NOT met'}" for k, ok in r["checks"].items())]
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
