"""The decision program of the paper's case study (IV-B): it watches the walk over CORBA and switches the stack.

    sotshell demos/case-study.sot --serve              # prints: serving at corbaloc::127.0.0.1:PORT/sot
    python demos/decision.py corbaloc::127.0.0.1:PORT/sot [--json out.json]
    python demos/decision.py --spawn [--json out.json] # starts that server itself, and stops it at the end

Every `--period` seconds (1 s, as in the paper) it reads `pg.inprocess`; once the walk has ended it sends
`sot.rm taskLegs`, `sot.push taskForce`, `sot.push taskForceLH`, with the feet and CoM tasks above the force
tasks and a posture below them (SWITCH). Then (unless --no-person) a person pulls
both wrists apart (15 N each, sideways) for 2 s and lets go, and the program reads what the robot did
(`OpenHRP.interaction`, `OpenHRP.fallen`) and how far the measured CoM moved from where it was at the
switch. It reports the switch's delay as an upper bound in the robot's time: from the last tick at which
the walk was seen going on to the tick at which the tasks were switched.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from sotshell.remote import RemoteError, connect

DT = 0.005
# The paper's switch (sot.rm taskLegs, sot.push taskForce, sot.push taskForceLH) in the paper's force stack:
# the feet and the CoM held where the walk left them (references taken now) above the force tasks, the whole
# body's posture at the switch below them (case-study-graph.sot). The commands run one by one between ticks:
# for the tick or two in between the stack is empty (the joints hold) or a prefix of the new one.
SWITCH = "\n".join((
    "featureLf.initSdes featureLfDes", "featureRf.initSdes featureRfDes", "copy dyn.com featureComDes.errorIN",
    "copy OpenHRP.state featureRest.posture", "sot.clear", "sot.push taskFeet", "sot.push taskCom",
    "sot.push taskForce", "sot.push taskForceLH", "sot.push taskRest"))
# the person pulls the wrists apart, 15 N each (left hand to the left, right hand to the right: no net force on
# the robot; the CoM's drift is measured)
PULLS = (("wrist_left_ft_link", "0 15 0"), ("wrist_right_ft_link", "0 -15 0"))


def robot_tick(sot: Any) -> int:
    """The robot's time now (the tick of its last published state)."""
    return int(sot.run_and_read("signalTime OpenHRP.state").strip().split()[-1])


def wait_for_walk_end(sot: Any, period: float, timeout: float) -> tuple[int, int, float]:
    """Poll pg.inprocess every `period` s until it is 0: (last tick seen walking, tick seen stopped, wall s)."""
    start = time.monotonic()
    last_walking = robot_tick(sot)
    while True:
        ip = int(sot.value("pg.inprocess"))
        tick = robot_tick(sot)
        if ip == 0:
            return last_walking, tick, time.monotonic() - start
        last_walking = tick
        if time.monotonic() - start > timeout:
            raise RemoteError(f"the walk did not end within {timeout:g} s")
        time.sleep(period)


def com_sample(sot: Any) -> list[float]:
    """The measured CoM (MuJoCo's state through dynMeasured) and the base's position, in the world: [6]."""
    com = [float(x) for x in sot.value("dynMeasured.com")]
    base = [float(x) for x in sot.value("OpenHRP.robotState")[:3]]
    return com + base


def person(sot: Any, seconds: float) -> list[list[float]]:
    """A person pulls both wrists apart, 15 N each, for `seconds` of the robot's time, then lets go; the
    measured CoM and base sampled every 0.1 s of wall time, from the switch to 2 s after the release."""
    samples = [com_sample(sot)]
    for lines, span in (("\n".join(f"OpenHRP.pull {h} {f}" for h, f in PULLS), seconds),
                        ("\n".join(f"OpenHRP.release {h}" for h, _ in PULLS), 2.0)):
        sot.run(lines)
        t0 = robot_tick(sot)
        stuck = time.monotonic() + 30 + 5 * span  # (the robot's loop stopped: say so rather than wait)
        while (robot_tick(sot) - t0) * DT < span:
            if time.monotonic() > stuck:
                raise RemoteError("the robot's time no longer advances (its loop stopped)")
            time.sleep(0.1)
            samples.append(com_sample(sot))
    return samples


def com_drift(samples: list[list[float]]) -> dict[str, float]:
    """The CoM's largest horizontal distance from where it was at the switch: in the world, and relative to
    the robot's base (m)."""
    c0, b0 = samples[0][:3], samples[0][3:]
    world = max(math.hypot(s[0] - c0[0], s[1] - c0[1]) for s in samples)
    rel = max(math.hypot((s[0] - s[3]) - (c0[0] - b0[0]), (s[1] - s[4]) - (c0[1] - b0[1])) for s in samples)
    return {"com_drift_world_m": round(world, 4), "com_drift_from_base_m": round(rel, 4)}


def study(uri: str, period: float, timeout: float, with_person: bool) -> dict[str, Any]:
    sot = connect(uri, timeout=10)
    walking, stopped, _ = wait_for_walk_end(sot, period, timeout)
    sot.run(SWITCH)
    switched = robot_tick(sot)
    out: dict[str, Any] = {
        "walk_seen_until_tick": walking, "walk_seen_ended_tick": stopped, "switch_tick": switched,
        "switch_delay_bound_s": round((switched - walking) * DT, 3),
        "stack": sot.run_and_read("sot.display").strip().splitlines(),
    }
    if with_person:
        out.update(com_drift(person(sot, 2.0)))
        out["interaction"] = sot.run_and_read("OpenHRP.interaction").strip().splitlines()
    out["fallen"] = int(sot.run_and_read("OpenHRP.fallen").strip().split()[-1])
    sot.run("OpenHRP.stop")
    sot.close()
    return out


def spawn(ior: Path) -> subprocess.Popen[bytes]:
    """`sotshell demos/case-study.sot --serve --ior-file IOR`, waited for until the IOR is written."""
    demos = Path(__file__).resolve().parent
    exe = Path(sys.executable).with_name("sotshell")
    cmd = [str(exe) if exe.exists() else "sotshell", str(demos / "case-study.sot"), "--serve", "--ior-file", str(ior)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    while not (ior.exists() and ior.read_text().strip()):
        if proc.poll() is not None:
            raise RemoteError(f"the server stopped: {proc.stderr.read().decode() if proc.stderr else ''}")
        if time.monotonic() > deadline:
            proc.terminate()
            raise RemoteError("the server did not start within 120 s")
        time.sleep(0.2)
    return proc


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("uri", nargs="?", help="the server (corbaloc::HOST:PORT/sot, IOR:..., file:PATH)")
    p.add_argument("--spawn", action="store_true", help="start `sotshell demos/case-study.sot --serve` itself")
    p.add_argument("--period", type=float, default=1.0, help="seconds between two polls (default 1)")
    p.add_argument("--timeout", type=float, default=120.0, help="give up if the walk has not ended by then (s)")
    p.add_argument("--no-person", action="store_true", help="switch the tasks only")
    p.add_argument("--json", help="write the figures there")
    args = p.parse_args(argv)
    if not args.uri and not args.spawn:
        p.error("give the server's URI, or --spawn")
    proc = None
    tmp = tempfile.TemporaryDirectory()
    try:
        uri = args.uri
        if args.spawn:
            ior = Path(tmp.name) / "sot.ior"
            proc = spawn(ior)
            uri = "file:" + str(ior)
        out = study(uri, args.period, args.timeout, not args.no_person)
    except RemoteError as e:
        print(f"decision: {e}", file=sys.stderr)
        return 1
    finally:
        if proc is not None:
            proc.terminate()
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()
        tmp.cleanup()
    print(f"the walk ended; tasks switched at tick {out['switch_tick']}, at most {out['switch_delay_bound_s']} s "
          f"after the walk was last seen going on")
    print("\n".join(out["stack"] + out.get("interaction", [])))
    if "com_drift_world_m" in out:
        print(f"the CoM moved {1e3 * out['com_drift_world_m']:.1f} mm in the world from the switch on "
              f"({1e3 * out['com_drift_from_base_m']:.1f} mm relative to the base)")
    print(f"fallen: {out['fallen']}")
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2) + "\n")
    return 0 if out["fallen"] == 0 and out["switch_delay_bound_s"] <= 1.5 else 2


if __name__ == "__main__":
    sys.exit(main())
