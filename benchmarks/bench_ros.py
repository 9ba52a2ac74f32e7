"""ROS 2 over Zenoh and MCAP recordings on demos/walk.sot's walk (Talos in MuJoCo, 200 Hz): what they cost the tick
and what the recordings weigh.

Two runs of the same 30 s (--quick: 5 s) walk in this process, each a fresh interpreter:
1. the walk alone: the tick's wall time (the baseline);
2. the walk with a RosPublish of 10 signals published every tick (8 vectors as Float64MultiArray, the two
   foot references as Transform) to a subscriber on a Zenoh router in another process (loopback, what
   rmw_zenohd and a ROS 2 subscriber are to the node), a RosJointState every tick, and two Tracers recording
   the same 10 signals, one into `.dat` files, one into a rosbag2 with MCAP storage. Each hook's time is
   measured around its own `after_tick` (wall: perf_counter; CPU: the control thread's thread_time, which a
   loaded machine inflates far less), so the cost of each is read directly, not as a difference of two
   noisy runs.

Reported: the publish cost per tick in µs and as a share of the 5 ms tick (the target: <= 5 %) and of the
measured tick; the messages the subscriber received; the sizes of the .dat files and of the .mcap; the
recording read back by rosbags' reader and by the mcap library (every message, in time order).

    python benchmarks/bench_ros.py [--json FILE] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

DEMO = ROOT / "demos" / "walk.sot"
TARGET_SHARE = 0.05
SIGNALS = [("pg.comref", "vector", "comref"), ("pg.zmpref", "vector", "zmpref"),
           ("pg.leftfootref", "matrixHomo", "leftfootref"), ("pg.rightfootref", "matrixHomo", "rightfootref"),
           ("stab.comrefcorrected", "vector", "comrefcorrected"), ("OpenHRP.zmp", "vector", "zmpmeasured"),
           ("dynMeasured.com", "vector", "commeasured"), ("dyn.com", "vector", "com"),
           ("OpenHRP.state", "vector", "state"), ("OpenHRP.robotState", "vector", "robotstate")]


def _walk(ticks: int) -> tuple[str, str]:
    """demos/walk.sot as (its graph, a walk of `ticks` ticks: the same steps, then standing)."""
    text = DEMO.read_text()
    m = re.search(r"^import walk-graph\.sot$", text, re.M)
    assert m is not None
    walk = text[m.end():]
    walk = re.sub(r"^OpenHRP\.play 3600$", f"OpenHRP.play {ticks - 100}", walk, flags=re.M)
    return text[: m.end()], walk


class _Timed:
    """An entity's after_tick, timed; `first`: signals pulled (and timed apart) before it, so that what is
    timed is the hook's own work, not the computation of values that any reader (a tracer, the web view, the
    stack at the next tick) would pay for."""

    def __init__(self, entity: Any, first: list[Any] = ()) -> None:
        self.fn = entity.after_tick
        self.first = list(first)
        self.s = self.pull_s = self.cpu_s = 0.0
        self.each: list[float] = []  # the wall time of every call (s): its median and p99
        self.calls = 0
        entity.after_tick = self

    def __call__(self, t: int) -> None:
        t0 = time.perf_counter()
        for sig in self.first:
            sig(t)
        t1 = time.perf_counter()
        c1 = time.thread_time()
        self.fn(t)
        self.cpu_s += time.thread_time() - c1
        took = time.perf_counter() - t1
        self.s += took
        self.each.append(took)
        self.pull_s += t1 - t0
        self.calls += 1


_PEER = """
import json, sys, zenoh
conf = zenoh.Config()
conf.insert_json5("mode", '"router"')
conf.insert_json5("listen/endpoints", json.dumps(["tcp/127.0.0.1:%d"]))
conf.insert_json5("scouting/multicast/enabled", "false")
s = zenoh.open(conf)
n = [0, 0]
def count(sample):
    n[0] += 1
    n[1] += len(sample.payload.to_bytes())
sub = s.declare_subscriber("0/**", count)
print("ready", flush=True)
sys.stdin.read()
print(json.dumps(n), flush=True)
s.close()
"""


def _peer() -> tuple[Any, int]:
    """A Zenoh router with a subscriber to every topic, in another process (as a ROS 2 subscriber and
    rmw_zenohd would be: no share of this process's interpreter lock)."""
    import socket
    import subprocess

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.Popen([sys.executable, "-c", _PEER % port], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc, port


def one(ticks: int, ros: bool, where: Path, paced: bool = False) -> dict[str, Any]:
    from sotshell import Interpreter

    graph, walk = _walk(ticks)
    out: dict[str, Any] = {"ros_and_recordings": ros, "ticks": ticks, "paced": paced}
    peer = None
    received = [0, 0]
    it = Interpreter(settings={"realtime": paced})
    timed: dict[str, _Timed] = {}
    try:
        if ros:
            peer, port = _peer()
            os.environ["ZENOH_CONFIG_OVERRIDE"] = f'connect/endpoints=["tcp/127.0.0.1:{port}"]'
        it.execute(graph, str(DEMO))
        if ros:
            lines = ["new RosPublish ros_publish"] + [f"ros_publish.add {k} {s} /{n} 0" for s, k, n in SIGNALS]
            lines += ["new RosJointState rosjs", "plug OpenHRP.robotState rosjs.state", "rosjs.rate 0"]
            for name, suffix in (("dat", ".dat"), ("bag", ".mcap"), ("zbag", ".mcap")):
                lines += [f"new Tracer {name}"] + [f"{name}.add {s} {n}" for s, _, n in SIGNALS]
                lines += [f"{name}.compression zstd"] if name == "zbag" else []
                lines += [f"{name}.open {where} walk- {suffix}", f"{name}.start"]
            it.execute("\n".join(lines))
            pulled = [it.pool.signal(s) for s, _, _ in SIGNALS]
            for name in ("ros_publish", "rosjs", "dat", "bag", "zbag"):
                timed[name] = _Timed(it.pool.entities[name], pulled if name == "ros_publish" else ())
            it.pool._after_tick = None  # the hooks are looked up again (the timed ones)
            time.sleep(1.0)  # the router learns the node's publishers
        dev = it.pool.entities["OpenHRP"]
        sender = it.session.services["ros"].sender if ros else None
        ticks0, wall0 = dev.ticks, dev.figures.wall_s
        cpu0 = time.thread_time()
        sender0 = _thread_cpu(sender)
        it.execute(walk, str(DEMO))
        cpu = time.thread_time() - cpu0
        sender_cpu = _thread_cpu(sender) - sender0
        n, wall = dev.ticks - ticks0, dev.figures.wall_s - wall0
        out["tick_us"] = round(1e6 * wall / n, 1)
        out["tick_cpu_us"] = round(1e6 * cpu / n, 1)
        out["walked"] = bool(it.value("dyn.com")[0] > 0.5)
        out["late_ticks"] = dev.loop.late_ticks
        if ros:
            it.execute("dat.close\nbag.close\nzbag.close")
            time.sleep(1.0)
            received[:] = json.loads(peer.communicate("", timeout=60)[0].strip())
            peer = None
            per = {k: 1e6 * v.s / max(v.calls, 1) for k, v in timed.items()}
            out["hook_us"] = {k: round(v, 1) for k, v in per.items()}
            out["hook_median_us"] = {k: round(1e6 * statistics.median(v.each), 1) for k, v in timed.items()}
            out["hook_p99_us"] = {k: round(1e6 * _p99(v.each), 1) for k, v in timed.items()}
            cpu = {k: 1e6 * v.cpu_s / max(v.calls, 1) for k, v in timed.items()}
            out["hook_cpu_us"] = {k: round(v, 1) for k, v in cpu.items()}
            out["publish_cpu_us"] = round(cpu["ros_publish"], 1)
            out["publish_cpu_share_of_5ms"] = round(cpu["ros_publish"] / 5000, 4)
            out["signals_us"] = round(1e6 * timed["ros_publish"].pull_s / max(timed["ros_publish"].calls, 1), 1)
            out["publish_us"] = round(per["ros_publish"], 1)
            out["publish_share_of_5ms"] = round(per["ros_publish"] / 5000, 4)
            out["publish_share_of_tick"] = round(per["ros_publish"] / out["tick_us"], 4)
            out["sender_cpu_us"] = round(1e6 * sender_cpu / n, 1)
            out["publish_and_sender_cpu_share_of_5ms"] = round((cpu["ros_publish"] + cpu["rosjs"]
                                                                + 1e6 * sender_cpu / n) / 5000, 4)
            out["sender_dropped"] = sender.dropped
            out["joint_state_us"] = round(per["rosjs"], 1)
            out["published"] = it.pool.entities["ros_publish"].published + it.pool.entities["rosjs"].published
            out["received"] = received[0]
            out["received_mb"] = round(received[1] / 1e6, 2)
            out["tracer_dat_us"] = round(per["dat"], 1)
            out["tracer_mcap_us"] = round(per["bag"], 1)
            dat = sum(p.stat().st_size for p in where.glob("walk-*.dat"))
            mcap = where / "walk-bag" / "walk-bag.mcap"
            out["dat_bytes"] = dat
            out["mcap_bytes"] = mcap.stat().st_size
            out["mcap_over_dat"] = round(mcap.stat().st_size / dat, 3)
            zmcap = where / "walk-zbag" / "walk-zbag.mcap"
            out["mcap_zstd_bytes"] = zmcap.stat().st_size
            out["mcap_zstd_over_dat"] = round(zmcap.stat().st_size / dat, 3)
            z = _read_back(zmcap, ticks)
            out["mcap_zstd_read_back"] = {k: z[k] for k in ("rosbags_messages", "rosbags_in_order", "mcap_messages",
                                                              "mcap_in_order")}
            out.update(_read_back(mcap, ticks))
    finally:
        for e in list(it.pool.entities.values()):
            e.on_destroy()
        it.session.close()
        if peer is not None:
            peer.kill()
        os.environ.pop("ZENOH_CONFIG_OVERRIDE", None)
    return out


def _p99(xs: list[float]) -> float:
    """The 99th percentile (the value 1 % of the calls exceed)."""
    ordered = sorted(xs)
    return ordered[min(len(ordered) - 1, int(0.99 * len(ordered)))]


def _thread_cpu(sender: Any) -> float:
    """The CPU seconds the node's sender thread (Zenoh's puts) has used so far (0 without one)."""
    if sender is None or sender.ident is None:
        return 0.0
    return time.clock_gettime(time.pthread_getcpuclockid(sender.ident))


def _read_back(mcap: Path, ticks: int) -> dict[str, Any]:
    """Every message of the recording through rosbags' reader and the mcap library: counts and order."""
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader

    from sotshell.tools.ros.messages import typestore

    ts = typestore()
    t0 = time.perf_counter()
    with Reader(mcap.parent) as r:
        stamps = [ns for _, ns, raw in r.messages()]
        rosbags_n = len(stamps)
        rosbags_ordered = stamps == sorted(stamps)
    rosbags_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    with open(mcap, "rb") as f:
        times, decoded = [], 0
        for schema, _, message in make_reader(f).iter_messages(log_time_order=False):
            times.append(message.log_time)
            ts.deserialize_cdr(message.data, schema.name)
            decoded += 1
    return {"rosbags_messages": rosbags_n, "rosbags_in_order": rosbags_ordered, "rosbags_read_s": round(rosbags_s, 2),
            "mcap_messages": decoded, "mcap_in_order": times == sorted(times),
            "mcap_read_s": round(time.perf_counter() - t0, 2), "expected_messages": ticks * len(SIGNALS)}


def run(quick: bool = False) -> dict[str, Any]:
    """The walk alone and with ROS and the recordings, as fast as it goes, then both paced to the wall clock
    (`--realtime`, as on a robot: the control thread sleeps between ticks, and the sender thread runs then)."""
    ticks = 1000 if quick else 6000
    with tempfile.TemporaryDirectory() as d:
        base = one(ticks, False, Path(d))
        ros = one(ticks, True, Path(d))
    with tempfile.TemporaryDirectory() as d:
        paced_base = one(ticks, False, Path(d), paced=True)
        paced_ros = one(ticks, True, Path(d), paced=True)
    import zenoh

    vers = {**versions(), "eclipse-zenoh": _v("eclipse-zenoh"), "rosbags": _v("rosbags"), "mcap": _v("mcap")}
    added = paced_ros["tick_us"] - paced_base["tick_us"]
    return {"benchmark": "bench_ros", "machine": machine(), "versions": vers,
            "load": os.getloadavg(), "quick": quick, "target_publish_share": TARGET_SHARE,
            "runs": [base, ros, paced_base, paced_ros],
            "meets_target_wall": ros["publish_share_of_5ms"] <= TARGET_SHARE,
            "meets_target_cpu": ros["publish_cpu_share_of_5ms"] <= TARGET_SHARE,
            "meets_target_paced": paced_ros["publish_share_of_5ms"] <= TARGET_SHARE,
            "paced_tick_added_us": round(added, 1), "zenoh_module": zenoh.__name__}


def _v(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "not installed"


def table(res: dict[str, Any]) -> str:
    base, ros, paced_base, paced_ros = res["runs"]
    secs = ros["ticks"] * 0.005
    rows = [
        f"Walk of demos/walk.sot, {ros['ticks']} ticks ({secs:g} s at 200 Hz); load {res['load'][0]:.2f} "
        f"{res['load'][1]:.2f} {res['load'][2]:.2f} on {res['machine']['cores']} cores",
        "",
        "Wall: perf_counter (waits for a core included: a loaded machine inflates it); CPU: the control thread's "
        "own time (thread_time), what a quiet machine would take.",
        "",
        "| what | wall per tick (µs) | wall share of 5 ms | CPU per tick (µs) | CPU share of 5 ms |",
        "|---|---|---|---|---|",
        f"| tick, walk alone | {base['tick_us']} | {base['tick_us'] / 5000:.1%} | {base['tick_cpu_us']} | "
        f"{base['tick_cpu_us'] / 5000:.1%} |",
        f"| tick, with everything below | {ros['tick_us']} | {ros['tick_us'] / 5000:.1%} | {ros['tick_cpu_us']} | "
        f"{ros['tick_cpu_us'] / 5000:.1%} |",
        f"| computing the 10 signals at the tick's time (any reader pays it once) | {ros['signals_us']} | "
        f"{ros['signals_us'] / 5000:.2%} | – | – |",
    ]
    hooks = [("ros_publish", "RosPublish, 10 signals every tick (messages, CDR, queued for the sender)"),
             ("rosjs", "RosJointState every tick"), ("dat", "Tracer, 10 signals to .dat"),
             ("bag", "Tracer, 10 signals to .mcap"), ("zbag", "Tracer, 10 signals to .mcap, zstd chunks")]
    for key, label in hooks:
        w, c = ros["hook_us"][key], ros["hook_cpu_us"][key]
        rows.append(f"| {label} | {w} | {w / 5000:.2%} | {c} | {c / 5000:.2%} |")
    rows.append(f"| the node's sender thread: every message's Zenoh put, off the tick (its own CPU) | – | – | "
                f"{ros['sender_cpu_us']} | {ros['sender_cpu_us'] / 5000:.2%} |")
    rows += [
        "",
        f"RosPublish + RosJointState + the sender thread, CPU: {ros['publish_and_sender_cpu_share_of_5ms']:.2%} of "
        f"the 5 ms tick (on another core than the tick's when one is free); messages dropped by a full queue: "
        f"{ros['sender_dropped']}.",
        "",
        f"Published {ros['published']} messages, received {ros['received']} by a subscriber on the loopback "
        f"router (another process), {ros['received_mb']} MB. Target: RosPublish <= "
        f"{res['target_publish_share']:.0%} of the 5 ms tick: wall {'met' if res['meets_target_wall'] else 'NOT met'}, "
        f"CPU {'met' if res['meets_target_cpu'] else 'NOT met'}.",
        "",
        "| recording of the 10 signals | bytes | messages read back | in time order |",
        "|---|---|---|---|",
        f"| .dat files (text) | {ros['dat_bytes']:,} | – | – |",
        f"| rosbag2 .mcap (rosbags) | {ros['mcap_bytes']:,} (x{ros['mcap_over_dat']} the .dat) | rosbags "
        f"{ros['rosbags_messages']}, mcap {ros['mcap_messages']} of {ros['expected_messages']} | rosbags "
        f"{ros['rosbags_in_order']}, mcap {ros['mcap_in_order']} |",
        f"| rosbag2 .mcap, zstd chunks | {ros['mcap_zstd_bytes']:,} (x{ros['mcap_zstd_over_dat']} the .dat) | "
        f"rosbags {ros['mcap_zstd_read_back']['rosbags_messages']}, mcap {ros['mcap_zstd_read_back']['mcap_messages']}"
        f" | rosbags {ros['mcap_zstd_read_back']['rosbags_in_order']}, mcap "
        f"{ros['mcap_zstd_read_back']['mcap_in_order']} |",
        "",
        "Paced to the wall clock (`--realtime`, 200 Hz, as on a robot): the time inside a tick (wall).",
        "",
        "| paced | tick, walk alone (µs) | tick, with everything (µs) | RosPublish in the tick (µs, share of 5 ms) | "
        "RosJointState (µs) | late ticks (alone / with) |",
        "|---|---|---|---|---|---|",
        f"| {paced_ros['ticks']} ticks | {paced_base['tick_us']} | {paced_ros['tick_us']} | "
        f"{paced_ros['publish_us']} ({paced_ros['publish_share_of_5ms']:.2%}) | {paced_ros['joint_state_us']} | "
        f"{paced_base['late_ticks']} / {paced_ros['late_ticks']} |",
        "",
        "RosPublish and RosJointState in the tick, wall, per tick: "
        + "; ".join(f"{label} median {run['hook_median_us'][key]} µs, p99 {run['hook_p99_us'][key]} µs"
                    for run, how in ((ros, "as fast as it goes"), (paced_ros, "paced"))
                    for key, label in (("ros_publish", f"RosPublish {how}"), ("rosjs", "RosJointState")))
        + ".",
        "",
        f"Target (paced): RosPublish <= {res['target_publish_share']:.0%} of the 5 ms tick: "
        f"{'met' if res['meets_target_paced'] else 'NOT met'}; everything above added "
        f"{res['paced_tick_added_us']} µs to the paced tick (the difference of two runs: noisy).",
    ]
    return "\n".join(rows) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--quick", action="store_true")
    args = ap.parse_args()
    res = run(args.quick)
    text = table(res)
    print(text)
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
        Path(args.json).with_suffix(".txt").write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
