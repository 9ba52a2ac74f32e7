"""demos/ros-graph.sot on a loopback router: a Twist on /cmd_vel, sent while the robot ticks in the background
in MuJoCo, reaches the pattern generator at the first tick after its arrival, and the robot walks; the walk's
/joint_states and /com come out; demos/ros.sot's recording opens in rosbags."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sotshell.shell.interpreter import Interpreter

pytest.importorskip("zenoh")
pytest.importorskip("rosbags")

from ros_loopback import Listener, Talker, loopback_router, wait_for  # noqa: E402

from sotshell.tools.ros import messages as M  # noqa: E402

DEMOS = Path(__file__).resolve().parent.parent / "demos"


@pytest.fixture(scope="module")
def router():
    yield from loopback_router()


def _twist(vx: float, vy: float, wz: float):
    return M.KINDS["twist"].to_msg(np.array([vx, vy, 0.0, 0.0, 0.0, wz]), 0)


def test_cmd_vel_reaches_the_pattern_generator_within_one_tick_and_the_robot_walks(router):
    js = Listener(router, "/joint_states", "sensor_msgs/msg/JointState")
    com = Listener(router, "/com", "std_msgs/msg/Float64MultiArray")
    cmd = Talker(router, "/cmd_vel", "geometry_msgs/msg/Twist")
    it = Interpreter()
    try:
        it.run_file(DEMOS / "ros-graph.sot")
        it.execute("OpenHRP.play 100")
        pg = it.pool.entities["pg"]
        rec = it.pool.entities["ros_subscribe"].topics["cmd_vel"]
        assert it.value("pg.inprocess") == 0 and rec.count == 0
        x0 = it.value("dynMeasured.com")[0]
        # subscribers on the router see the node's samples: wait until /cmd_vel is matched too
        assert wait_for(lambda: len(js.samples) > 0)
        it.execute("OpenHRP.start")  # the robot ticks in the background while the command comes
        try:
            assert wait_for(lambda: it.pool.time > 140)
            for _ in range(100):  # until it arrives (the route to the node may take a moment the first time)
                cmd.send(_twist(0.2, 0.0, 0.1))
                if wait_for(lambda: rec.taken > 0, timeout=0.1):
                    break
            assert rec.taken > 0
            assert wait_for(lambda: pg._vel_applied != (0.0, 0.0, 0.0), timeout=5)
        finally:
            it.execute("OpenHRP.stop")
        # read at the first tick after its arrival, and the generator took it at that very tick
        assert rec.decoded_tick - rec.arrival_tick <= 1
        assert pg._vel_tick == rec.decoded_tick
        assert pg._vel_applied == (0.2, 0.0, 0.1)
        it.execute("OpenHRP.play 900")
        assert it.value("pg.inprocess") == 1
        assert it.value("dynMeasured.com")[0] > x0 + 0.1  # walked forward
        assert it.value("OpenHRP.robotState")[2] > 0.9  # standing: the base high
        assert wait_for(lambda: len(com.samples) > 100)
        names = list(it.pool.entities["OpenHRP"].robot.actuated_joint_names)
        assert list(js.messages()[-1].name) == names
    finally:
        it.session.close()
        for x in (js, com, cmd):
            x.close()


def test_the_demo_records_its_walk_in_a_rosbag2(router, tmp_path):
    from rosbags.rosbag2 import Reader

    text = (DEMOS / "ros.sot").read_text().replace("/tmp/sotshell-ros", str(tmp_path))
    assert "import ros-graph.sot" in text and "param ticks 6000" in text
    it = Interpreter()
    try:
        it.run_file(DEMOS / "ros-graph.sot")
        it.execute(text.replace("import ros-graph.sot", "").replace("param ticks 6000", "param ticks 200"))
    finally:
        it.session.close()
    with Reader(tmp_path / "walk-tr") as reader:
        assert reader.message_count == 10 * 200
        assert {c.topic for c in reader.connections} >= {"/comref", "/joints", "/cmd_vel"}
        assert {c.msgtype for c in reader.connections if c.topic == "/joints"} == {"sensor_msgs/msg/JointState"}
