"""A tele-operator for demos/remote.sot (paper II-C): it moves the robot's left hand over CORBA.

    sotshell demos/remote.sot --serve          # prints: serving at corbaloc::127.0.0.1:PORT/sot
    python demos/remote_operator.py corbaloc::127.0.0.1:PORT/sot [--seconds 10] [--json out.json]

At 50 Hz it writes a moving hand target (a circle of 6 cm in the frontal plane, 4 s a turn, after a 1 s move
forward) into the output signal corba.handTarget, plugged into the hand task's offset; it reads the measured
hand position back through the input signal corba.handMeasured (recorded by the server at every tick:
[time stamp, x, y, z]) and prints the tracking error. At the end the hand goes back and the plugs are undone.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time

import numpy as np

from sotshell.remote import RemoteError, connect


def offset_at(t: float) -> np.ndarray:
    """The hand's target, as an offset from its initial position (m), t seconds after the start."""
    forward = np.array([0.15, 0.0, 0.10]) * min(t, 1.0)
    if t <= 1.0:
        return forward
    a = 2 * math.pi * (t - 1.0) / 4.0
    return forward + 0.06 * np.array([0.0, math.sin(a), 1.0 - math.cos(a)])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("uri")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--rate", type=float, default=50.0)
    p.add_argument("--json", help="write the figures there")
    args = p.parse_args(argv)
    try:
        sot = connect(args.uri, timeout=5)
        sot.register_client()
        target = sot.create_output_vector_signal("handTarget")
        measured = sot.create_input_vector_signal("handMeasured")
        sot.write_output_vector_signal(target, offset_at(0.0))
        sot.run("plug corba.handTarget lhOffset.in2\nplug lhPos.out corba.handMeasured")
        p0 = sot.value("lhPos.out") - offset_at(0.0)  # the initial hand position (the offset is 0 at t=0)
    except RemoteError as e:
        print(f"remote_operator: {e}", file=sys.stderr)
        return 1
    period = 1.0 / args.rate
    errors: list[float] = []
    late = 0
    start = time.perf_counter()
    stamp0 = None
    i = 0
    try:
        while True:
            t = i * period
            if t > args.seconds:
                break
            sot.write_output_vector_signal(target, offset_at(t))
            rec = sot.read_input_vector_signal(measured)  # [stamp, x, y, z]
            stamp0 = rec[0] if stamp0 is None else stamp0
            err = float(np.linalg.norm(rec[1:] - (p0 + offset_at(t))))
            if t >= 1.0:
                errors.append(err)
            if i % int(args.rate) == 0:
                print(f"t = {t:5.2f} s  robot time {rec[0] - stamp0:5.2f} s  hand {np.round(rec[1:], 3)}  "
                      f"tracking error {1e3 * err:6.1f} mm", flush=True)
            i += 1
            delay = start + i * period - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            else:
                late += 1
        sot.write_output_vector_signal(target, [0.0, 0.0, 0.0])
        time.sleep(1.0)
        sot.run("set lhOffset.in2 [3](0,0,0)")
        fell = sot.run_and_read("OpenHRP.fallen")
    except RemoteError as e:
        print(f"remote_operator: the server went away: {e}", file=sys.stderr)
        return 1
    finally:
        try:
            sot.close()
        except RemoteError:
            pass
    e = np.array(errors) if errors else np.zeros(1)
    figures = {"samples": i, "rate_hz": args.rate, "late_samples": late, "error_mean_mm": 1e3 * float(e.mean()),
               "error_p95_mm": 1e3 * float(np.percentile(e, 95)), "error_max_mm": 1e3 * float(e.max()),
               "fallen": fell}
    print(f"tracking error over the circle: mean {figures['error_mean_mm']:.1f} mm, p95 "
          f"{figures['error_p95_mm']:.1f} mm, max {figures['error_max_mm']:.1f} mm ({i} samples at "
          f"{args.rate:g} Hz, {late} late); the robot is {'down' if fell.strip() == '1' else 'up'}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
