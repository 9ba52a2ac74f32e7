"""ROS 2 over Zenoh with real parts on loopback: an eclipse-zenoh router in this process (what rmw_zenohd is
to ROS 2 nodes), the graph's node connecting to it, and the other side written with eclipse-zenoh and rosbags'
typestore as a ROS 2 program on rmw_zenoh would see it. Every wait is bounded."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest

from sotshell.errors import SotError
from sotshell.shell.interpreter import Interpreter

zenoh = pytest.importorskip("zenoh")
pytest.importorskip("rosbags")

from ros_loopback import Listener, loopback_router, wait_for  # noqa: E402

from sotshell.tools.ros import messages as M  # noqa: E402
from sotshell.tools.ros import wire  # noqa: E402

DEMOS = Path(__file__).resolve().parent.parent / "demos"


@pytest.fixture(scope="module")
def router():
    yield from loopback_router()


def _stand_graph() -> str:
    text = (DEMOS / "stand.sot").read_text()
    return text[: text.index("OpenHRP.play 2000")]


def test_the_attachment_is_rmw_zenohs_33_bytes():
    from zenoh.ext import Int64, z_serialize

    g = bytes(range(16))
    att = wire.attachment(7, 1_700_000_000_123_456_789, g)
    assert len(att) == 33 == wire.ATTACHMENT_SIZE
    # what rmw_zenoh's AttachmentData::serialize_to_zbytes writes: zenoh-ext's serializer of (i64, i64, [u8; 16])
    assert att == z_serialize((Int64(7), Int64(1_700_000_000_123_456_789), g)).to_bytes()
    assert wire.read_attachment(att) == (7, 1_700_000_000_123_456_789, g)
    with pytest.raises(ValueError):
        wire.read_attachment(att[:-1])


def test_key_expressions_and_tokens_are_rmw_zenohs():
    assert wire.dds_type("sensor_msgs/msg/JointState") == "sensor_msgs::msg::dds_::JointState_"
    h = wire.type_hash("sensor_msgs/msg/JointState")
    assert h == "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e"
    assert wire.topic_key(0, "/joint_states", "sensor_msgs::msg::dds_::JointState_", h) == \
        f"0/joint_states/sensor_msgs::msg::dds_::JointState_/{h}"
    # design.md's examples, rebuilt
    assert wire.node_token(0, "aac3178e146ba6f1fc6e6a4085e77f21", 0, "listener") == \
        "@ros2_lv/0/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%/listener"
    s = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"
    assert wire.type_hash("std_msgs/msg/String") == s
    assert wire.endpoint_token(0, "8b20917502ee955ac4476e0266340d5c", 0, 10, wire.PUBLISHER, "talker", "/chatter",
                               "std_msgs::msg::dds_::String_", s, depth=7) == \
        f"@ros2_lv/0/8b20917502ee955ac4476e0266340d5c/0/10/MP/%/%/talker/%chatter/std_msgs::msg::dds_::String_/{s}/" \
        "::,7:,:,:,,"


def test_joint_states_and_a_published_vector_reach_a_zenoh_subscriber(router):
    """The robot in MuJoCo; /joint_states and /com decoded by a subscriber of eclipse-zenoh + rosbags."""
    js = Listener(router, "/joint_states", "sensor_msgs/msg/JointState")
    com = Listener(router, "/com", "std_msgs/msg/Float64MultiArray")
    tokens: list[str] = []
    lv = router.liveliness().declare_subscriber("@ros2_lv/0/**", lambda s: tokens.append(str(s.key_expr)),
                                                history=True)
    it = Interpreter()
    try:
        it.execute(_stand_graph() + "new RosPublish ros_publish\nros_publish.add vector dyn.com /com 0\n"
                   "new RosJointState rosjs\nplug OpenHRP.state rosjs.state\nrosjs.rate 0")
        zid = it.session.service("ros").zid
        assert wait_for(lambda: sum(zid in t for t in tokens) >= 2)  # the node and RosPublish's publisher
        it.execute("OpenHRP.play 1")  # RosJointState's publisher comes with its first tick
        assert wait_for(lambda: sum(zid in t for t in tokens) >= 3)
        js.samples.clear()
        it.execute("OpenHRP.play 40")
        # (a sample of the first `play 1` may still arrive after the clear: wait for the last tick's, not for
        # a count, then check it is the robot's state and CoM exactly)
        q, c = it.value("OpenHRP.state")[6:], it.value("dyn.com")
        assert wait_for(lambda: len(js.samples) >= 40 and len(com.samples) >= 40
                        and np.array_equal(js.messages()[-1].position, q)
                        and np.array_equal(com.messages()[-1].data, c))
        names = list(it.pool.entities["OpenHRP"].robot.actuated_joint_names)
        last = js.messages()[-1]
        assert list(last.name) == names and len(names) == 32
        np.testing.assert_array_equal(last.position, q)
        np.testing.assert_array_equal(com.messages()[-1].data, c)
        key, _, att = com.samples[-1]
        assert key == "0/com/std_msgs::msg::dds_::Float64MultiArray_/" + wire.type_hash(
            "std_msgs/msg/Float64MultiArray")
        seqs = [wire.read_attachment(a)[0] for _, _, a in com.samples]
        assert seqs == list(range(1, len(seqs) + 1))  # from 1, one per message
        stamp = wire.read_attachment(att)[1]
        assert abs(stamp - time.time_ns()) < 60e9
        assert len({wire.read_attachment(a)[2] for _, _, a in com.samples}) == 1
        # what `ros2 topic list` builds its graph from
        mine = [t for t in tokens if zid in t]
        assert f"@ros2_lv/0/{zid}/0/0/NN/%/%/sotshell" in mine
        assert any(t.startswith(f"@ros2_lv/0/{zid}/0/") and "/MP/%/%/sotshell/%joint_states/sensor_msgs::msg::"
                   "dds_::JointState_/RIHS01_a13ee3a3" in t for t in mine)
        assert it.execute("ros_publish.list") == "com vector /com 0"
    finally:
        it.session.close()
        js.close()
        com.close()
        lv.undeclare()


def test_a_publisher_drives_a_task_reference_through_ros_subscribe(router):
    """The CoM task's reference from /com_ref while the robot stands in MuJoCo: the CoM goes where told."""
    it = Interpreter()
    pub = router.declare_publisher(wire.topic_key(0, "/com_ref", wire.dds_type("std_msgs/msg/Float64MultiArray"),
                                                  wire.type_hash("std_msgs/msg/Float64MultiArray")))
    g = wire.gid("test")
    seq = iter(range(1, 1000))

    def send(v) -> None:
        data = M.serialize(M.KINDS["vector"].to_msg(np.asarray(v, dtype=float), 0))
        pub.put(data, attachment=wire.attachment(next(seq), time.time_ns(), g))

    try:
        it.execute(_stand_graph() + "new RosSubscribe ros_subscribe\nros_subscribe.add vector comref /com_ref\n"
                   "OpenHRP.play 20")
        rs = it.pool.entities["ros_subscribe"]
        rec = rs.topics["comref"]
        start = it.value("dyn.com").copy()
        target = start + [0.0, 0.03, 0.0]
        assert wait_for(lambda: (send(target), time.sleep(0.05), rec.count > 0)[2], timeout=10)
        it.execute("plug ros_subscribe.comref featureComDes.errorIN\nOpenHRP.play 300")
        np.testing.assert_allclose(it.value("dyn.com")[:2], target[:2], atol=0.004)
        target2 = start - [0.0, 0.02, 0.0]
        n = rec.count
        send(target2)
        assert wait_for(lambda: rec.count > n)
        it.execute("OpenHRP.play 300")
        np.testing.assert_allclose(it.value("dyn.com")[:2], target2[:2], atol=0.004)
        assert it.value("OpenHRP.robotState")[2] > 0.9 * it.value("OpenHRP.state")[2]  # still standing
        assert "comref vector /com_ref" in it.execute("ros_subscribe.list")
    finally:
        it.session.close()
        pub.undeclare()


def test_a_bad_sample_is_dropped_with_one_warning_and_the_value_kept(router):
    it = Interpreter()
    warnings: list[str] = []
    it.pool.warn = warnings.append
    pub = router.declare_publisher(wire.topic_key(0, "/v3", wire.dds_type("geometry_msgs/msg/Vector3"), "x"))
    try:
        it.execute("new RosSubscribe rs\nrs.add vector3 v /v3")
        assert list(it.value("rs.v")) == [0, 0, 0]
        rec = it.pool.entities["rs"].topics["v"]
        good = M.serialize(M.KINDS["vector3"].to_msg([1, 2, 3], 0))
        for _ in range(100):  # until the route from this publisher to the node is there
            pub.put(good, attachment=wire.attachment(1, 0, bytes(16)))
            if wait_for(lambda: rec.count > 0, timeout=0.1):
                break
        n = rec.count
        assert n > 0
        it.pool.time += 1
        assert list(it.value("rs.v")) == [1, 2, 3]
        pub.put(b"\x00\x01\x00\x00garbage", attachment=wire.attachment(2, 0, bytes(16)))
        pub.put(b"\x00\x01", attachment=wire.attachment(3, 0, bytes(16)))
        assert wait_for(lambda: rec.count == n + 2)
        it.pool.time += 1
        assert list(it.value("rs.v")) == [1, 2, 3]
        assert len([w for w in warnings if "dropped" in w]) == 1
    finally:
        it.session.close()
        pub.undeclare()


def test_mistakes_are_located_and_leave_the_graph_as_it_was(router):
    it = Interpreter()
    try:
        it.execute("new VectorConstant c\nc.set [3](1,2,3)\nnew RosPublish p\nnew RosSubscribe s")
        with pytest.raises(SotError, match=r"expected one of .* got 'vectr' \(did you mean 'vector'\?\)") as e:
            it.execute("p.add vectr c.out /c", "x.sot")
        assert (e.value.loc.line, e.value.loc.column) == (1, 7)
        with pytest.raises(SotError, match=r"'1bad' is not a ROS 2 topic name"):
            it.execute("p.add vector c.out 1bad")
        with pytest.raises(SotError, match=r"c.out is a vector signal, a double topic needs a double"):
            it.execute("p.add double c.out /c")
        with pytest.raises(SotError, match=r"has no signal"):
            it.execute("p.add vector c.nosuch /c")
        assert it.pool.entities["p"].signals == {} and it.execute("p.list") == ""  # nothing added
        it.execute("p.add vector c.out /c")
        with pytest.raises(SotError, match=r"publishes on /c already"):
            it.execute("p.add vector c.out /c")
        with pytest.raises(SotError, match=r"publishes no signal or topic 'zz'"):
            it.execute("p.rm zz")
        with pytest.raises(SotError, match=r"a period is a number of seconds >= 0"):
            it.execute("p.rate /c -1")
        it.execute("p.rm /c")
        assert it.execute("p.list") == "" and "c" not in it.pool.entities["p"].signals
        with pytest.raises(SotError, match=r"s has no signal or topic 'x'"):
            it.execute("s.rm x")
    finally:
        it.session.close()


def test_ros_domain_id_moves_every_key(router, monkeypatch):
    monkeypatch.setenv("ROS_DOMAIN_ID", "7")
    got = Listener(router, "/d", "std_msgs/msg/Float64", domain=7)
    it = Interpreter()
    try:
        it.execute("new RobotSimu OpenHRP\nset OpenHRP.control [38](" + ",".join(["0"] * 38) + ")\n"
                   "new VectorConstant c\nc.set [1](2.5)\nnew Selec<vector> s\nplug c.out s.in\n"
                   "new RosPublish p\np.add vector c.out /d 0\nOpenHRP.play 3")
        assert it.session.service("ros").domain == 7
    finally:
        it.session.close()
    monkeypatch.setenv("ROS_DOMAIN_ID", "x")
    with pytest.raises(ValueError, match="ROS_DOMAIN_ID must be an integer"):
        wire.domain_id()
    got.close()


def test_run_command_is_the_remote_prompt_with_the_corba_policy(router):
    from sotshell.remote import ros_command

    it = Interpreter()
    req, resp = ros_command.service_types()
    try:
        it.execute("new VectorConstant c\nc.set [2](1,2)")
        service = ros_command.start(it, allow_code=False)
        key = wire.topic_key(0, "/run_command", wire.dds_type(ros_command.SRV_TYPE), ros_command.service_hash())

        def call(text: str):
            payload = M.serialize(M.msg(req)(input=text))
            att = wire.attachment(5, time.time_ns(), wire.gid("client"))
            for _ in range(50):  # the queryable may take a moment to reach the router
                replies = list(router.get(key, payload=payload, attachment=att, timeout=5.0))
                ok = [r.ok for r in replies if r.ok is not None]
                if ok:
                    assert wire.read_attachment(ok[0].attachment.to_bytes())[0] == 5  # echoed
                    return M.typestore().deserialize_cdr(ok[0].payload.to_bytes(), resp)
                time.sleep(0.1)
            raise AssertionError("no reply")

        r = call("c.sout")
        assert r.result == "[2](1,2)" and r.standardoutput == r.result and r.standarderror == ""
        r = call("c.set [2](3,4)\nc.sout")
        assert r.result == "[2](3,4)"
        r = call("c.nosuch")
        assert r.standarderror.startswith("<run_command>:1:1: error:") and r.result == ""
        r = call("new Tracer tr\ntr.open /tmp/ x .dat")
        assert "refused" in r.standarderror and "--allow-code" in r.standarderror
        assert service.calls >= 4
        tokens = [str(r.ok.key_expr) for r in router.liveliness().get("@ros2_lv/0/**", timeout=5.0) if r.ok]
        assert any("/SS/%/%/sotshell/%run_command/dynamic_graph_bridge_msgs::srv::dds_::RunCommand_/RIHS01_" in t
                   for t in tokens)
    finally:
        it.session.close()


def test_the_node_listens_on_loopback_unless_told_and_says_so(router):
    from sotshell.tools.ros.node import RosNode, is_loopback_endpoint

    assert is_loopback_endpoint("tcp/127.0.0.1:0") and is_loopback_endpoint("tcp/[::1]:7447")
    assert is_loopback_endpoint("tcp/localhost:7447") and not is_loopback_endpoint("tcp/0.0.0.0:7448")
    said: list[str] = []
    node = RosNode(warn=said.append)
    node.close()
    assert said == []
    node = RosNode(listen=["tcp/0.0.0.0:0"], warn=said.append)
    node.close()
    assert len(said) == 1 and "tcp/0.0.0.0:0, not only on loopback" in said[0]


def test_the_command_line_starts_the_node_and_its_service(router):
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--ros", "-c", "echo up"], capture_output=True,
                       text=True, timeout=120, cwd=Path(__file__).resolve().parent.parent)
    assert r.returncode == 0, r.stderr
    assert "ROS 2 node /sotshell on Zenoh (domain 0" in r.stdout and "service /run_command" in r.stdout
    assert "up" in r.stdout.splitlines()


def test_messages_leave_from_the_sender_thread_in_order_and_a_full_queue_drops(router):
    """The tick only keeps its messages: at its end they go to the node's sender thread, where Zenoh's put
    runs (dynamic_graph_bridge's realtime publisher); the messages keep their order across topics, `rm` sends
    what was queued before undeclaring, and a full queue drops new messages (counted) instead of blocking the
    control loop."""
    import threading

    from sotshell.tools.ros.node import Sender

    a = Listener(router, "/a", "std_msgs/msg/Float64MultiArray")
    b = Listener(router, "/b", "std_msgs/msg/Float64MultiArray")
    it = Interpreter()
    try:
        it.execute("new VectorConstant va\nva.set [1](0)\nnew VectorConstant vb\nvb.set [1](0)\n"
                   "new RosPublish pub\npub.add vector va.out /a 0\npub.add vector vb.out /b 0")
        node = it.session.service("ros")
        threads: set[int] = set()
        sender = node.sender
        pubs = [tp.publisher for tp in it.pool.entities["pub"].topics.values()]
        time.sleep(0.5)  # the router learns the publishers
        for p in pubs:  # record the thread each Zenoh put runs on
            class Spy:
                def put(self, data, attachment=None, zp=p._pub) -> None:
                    threads.add(threading.get_ident())
                    zp.put(data, attachment=attachment)

            p._pub = Spy()
        pub = it.pool.entities["pub"]
        pub.after_tick(0)  # a tick's messages wait for its end (the node's after_tick) ...
        time.sleep(0.05)
        assert sender.sent == 0 and not threads
        node.after_tick(0)  # ... then leave
        assert wait_for(lambda: sender.sent == 2 and len(a.samples) == 1 and len(b.samples) == 1)
        a.samples.clear()
        b.samples.clear()
        for t in range(1, 51):
            it.execute(f"va.set [1]({t})\nvb.set [1]({-t})")
            pub.after_tick(t)
        assert sender.flush(5.0)
        assert threads and threading.get_ident() not in threads  # never on the caller's thread
        assert wait_for(lambda: len(a.samples) >= 50 and len(b.samples) >= 50)
        assert [m.data[0] for m in a.messages()] == list(range(1, 51))
        assert [m.data[0] for m in b.messages()] == [-t for t in range(1, 51)]
        assert sender.sent >= 100 and sender.dropped == 0 and sender.failed == 0
        it.execute("va.set [1](99)")
        pub.after_tick(51)
        it.execute("pub.rm a")  # the last message of /a is sent before its publisher goes
        assert wait_for(lambda: len(a.samples) == 51) and a.messages()[-1].data[0] == 99
    finally:
        it.session.close()
        a.close()
        b.close()
    # a full queue: the sending side never waits
    full = Sender(limit=3)
    gate = threading.Event()

    class Slow:
        @staticmethod
        def put(data, attachment=None) -> None:
            gate.wait(5.0)

    full.send([(Slow, b"x", b"")] * 3)
    full.kick()  # the tick's end: the thread takes them (and waits in the first put)
    t0 = time.perf_counter()
    full.send([(Slow, b"y", b"")] * 2)
    assert time.perf_counter() - t0 < 0.05 and full.dropped == 2
    gate.set()
    assert full.flush(5.0) and full.sent == 3
    full.stop()
