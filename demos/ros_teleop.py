"""Drive demos/ros.sot without ROS: a Zenoh router where rmw_zenohd would be (tcp/127.0.0.1:7447, the node's
default), a Twist on /cmd_vel, /joint_states and /com read back, all with eclipse-zenoh and rosbags.

    python demos/ros_teleop.py --vx 0.2 --wz 0.1 --seconds 20 &     # first: the node connects to it
    sotshell demos/ros.sot --ros

Each second it prints how many /joint_states it received, the last CoM and the joint count; at the end it
sends a zero Twist (the robot stops after its step).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402
import zenoh  # noqa: E402

from sotshell.tools.ros import messages as M  # noqa: E402
from sotshell.tools.ros import wire  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--vx", type=float, default=0.2)
    ap.add_argument("--vy", type=float, default=0.0)
    ap.add_argument("--wz", type=float, default=0.0)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--listen", default="tcp/127.0.0.1:7447")
    args = ap.parse_args()
    domain = wire.domain_id()
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([args.listen]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    session = zenoh.open(conf)
    got = {"joint_states": 0, "com": None, "names": 0}

    def on_joints(sample: zenoh.Sample) -> None:
        m = M.deserialize(sample.payload.to_bytes(), "sensor_msgs/msg/JointState")
        got["joint_states"] += 1
        got["names"] = len(m.name)

    def on_com(sample: zenoh.Sample) -> None:
        got["com"] = np.round(M.deserialize(sample.payload.to_bytes(), "std_msgs/msg/Float64MultiArray").data, 3)

    def key(topic: str, msgtype: str, hash_: str | None = None) -> str:
        return wire.topic_key(domain, topic, wire.dds_type(msgtype), hash_ or wire.type_hash(msgtype))

    subs = [session.declare_subscriber(key("/joint_states", "sensor_msgs/msg/JointState", "*"), on_joints),
            session.declare_subscriber(key("/com", "std_msgs/msg/Float64MultiArray", "*"), on_com)]
    pub = session.declare_publisher(key("/cmd_vel", "geometry_msgs/msg/Twist"))
    gid = wire.gid("ros_teleop")
    twist = M.KINDS["twist"]
    seq = 0

    def send(vx: float, vy: float, wz: float) -> None:
        nonlocal seq
        seq += 1
        data = M.serialize(twist.to_msg(np.array([vx, vy, 0.0, 0.0, 0.0, wz]), 0))
        pub.put(data, attachment=wire.attachment(seq, time.time_ns(), gid))

    print(f"router on {args.listen}, domain {domain}: sending /cmd_vel {args.vx} {args.vy} {args.wz} "
          f"for {args.seconds:g} s", flush=True)
    end = time.monotonic() + args.seconds
    last = 0.0
    try:
        while time.monotonic() < end:
            send(args.vx, args.vy, args.wz)
            if time.monotonic() - last >= 1.0:
                last = time.monotonic()
                print(f"/joint_states: {got['joint_states']} messages ({got['names']} joints), /com {got['com']}",
                      flush=True)
            time.sleep(0.1)
        send(0.0, 0.0, 0.0)
        time.sleep(0.5)
    except KeyboardInterrupt:
        send(0.0, 0.0, 0.0)
    finally:
        for s in subs:
            s.undeclare()
        session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
