"""Recordings as rosbag2 with MCAP storage (tools/ros/bag.py): a Tracer or TracerRealTime with the suffix
.mcap, read back by rosbags' reader AND by the mcap library, message by message, against the .dat tracer
recording the same signals on the same ticks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sotshell.errors import SotError
from sotshell.shell.interpreter import Interpreter

pytest.importorskip("rosbags")
pytest.importorskip("mcap")

# a robot moving (a control of constant joint velocities), its model, and signals of every recorded type
SETUP = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lf left_foot
set OpenHRP.control [38](0.1,0.02,0,0,0,0.01,0.1,0.2,-0.1,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0)
new VectorConstant two
two.set [1](2)
"""
TRACED = [("dyn.com", "com"), ("dyn.lf", "lf"), ("OpenHRP.state", "state"), ("dyn.Jcom", "jcom")]


def _tracer(it: Interpreter, cls: str, name: str, where: Path, suffix: str) -> None:
    lines = [f"new {cls} {name}"] + [f"{name}.add {s} {n}" for s, n in TRACED]
    lines += [f"{name}.open {where} {name}- {suffix}", f"{name}.start"]
    it.execute("\n".join(lines))


def _dat(path: Path) -> np.ndarray:
    return np.array([[float(x) for x in line.split()] for line in path.read_text().splitlines()])


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    """200 ticks recorded four ways at once: Tracer .dat, Tracer .mcap, TracerRealTime .mcap."""
    where = tmp_path_factory.mktemp("bags")
    it = Interpreter()
    it.execute(SETUP)
    _tracer(it, "Tracer", "dat", where, ".dat")
    _tracer(it, "Tracer", "bag", where, ".mcap")
    _tracer(it, "TracerRealTime", "rt", where, ".mcap")
    it.execute("OpenHRP.play 120\nrt.trace\nOpenHRP.play 80\ndat.close\nbag.close\nrt.close")
    joint_names = list(it.pool.entities["OpenHRP"].robot.actuated_joint_names)
    return where, joint_names


def test_a_tracer_writes_a_rosbag2_with_mcap_storage(recorded):
    where, _ = recorded
    for name in ("bag", "rt"):
        d = where / f"{name}-{name}"
        assert (d / "metadata.yaml").is_file()
        assert (d / f"{name}-{name}.mcap").read_bytes()[:8] == b"\x89MCAP0\r\n"


@pytest.mark.parametrize("name", ["bag", "rt"])
def test_rosbags_reads_every_message_in_order_with_the_dat_values(recorded, name):
    from rosbags.rosbag2 import Reader

    from sotshell.tools.ros.messages import typestore

    where, joint_names = recorded
    ts = typestore()
    with Reader(where / f"{name}-{name}") as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        assert types == {"/com": "std_msgs/msg/Float64MultiArray", "/lf": "geometry_msgs/msg/TransformStamped",
                         "/state": "sensor_msgs/msg/JointState", "/jcom": "std_msgs/msg/Float64MultiArray"}
        assert reader.message_count == 4 * 200
        got: dict[str, list] = {t: [] for t in types}
        stamps = []
        for conn, ns, raw in reader.messages():
            stamps.append(ns)
            got[conn.topic].append((ns, ts.deserialize_cdr(raw, conn.msgtype)))
    assert stamps == sorted(stamps)  # in time order, TracerRealTime's buffers merged too
    com, lf, state, jcom = (_dat(where / f"dat-{n}.dat") for n in ("com", "lf", "state", "jcom"))
    for i in range(200):
        t = int(com[i, 0])
        ns = round(t * 0.005 * 1e9)
        assert [m[0] for m in (got["/com"][i], got["/lf"][i], got["/state"][i], got["/jcom"][i])] == [ns] * 4
        np.testing.assert_array_equal(got["/com"][i][1].data, com[i, 1:])
        js = got["/state"][i][1]
        assert list(js.name) == joint_names and js.header.stamp.sec * 10**9 + js.header.stamp.nanosec == ns
        np.testing.assert_array_equal(js.position, state[i, 7:])  # the joints, after xyz and roll-pitch-yaw
        m = got["/jcom"][i][1]
        assert [(d.label, d.size) for d in m.layout.dim] == [("rows", 3), ("cols", 38)]
        np.testing.assert_array_equal(m.data, jcom[i, 1:])
        tf = got["/lf"][i][1]
        assert tf.header.frame_id == "/dynamic_graph/world" and tf.child_frame_id == "lf"
        homo = lf[i, 1:].reshape(4, 4)
        np.testing.assert_allclose([tf.transform.translation.x, tf.transform.translation.y,
                                    tf.transform.translation.z], homo[:3, 3], atol=0)
        from sotshell.tools.ros.messages import rotation
        q = tf.transform.rotation
        np.testing.assert_allclose(rotation(q.x, q.y, q.z, q.w), homo[:3, :3], atol=1e-12)


def test_the_mcap_library_reads_every_message_in_order(recorded):
    from mcap.reader import make_reader

    from sotshell.tools.ros.messages import typestore

    where, joint_names = recorded
    ts = typestore()
    com = _dat(where / "dat-com.dat")
    with open(where / "bag-bag" / "bag-bag.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary.statistics.message_count == 800
        assert {c.topic for c in summary.channels.values()} == {"/com", "/lf", "/state", "/jcom"}
        assert {s.name for s in summary.schemas.values()} >= {"sensor_msgs/msg/JointState"}
        assert all(s.encoding == "ros2msg" for s in summary.schemas.values())
        times, coms = [], []
        for schema, channel, message in reader.iter_messages(log_time_order=False):  # as written
            times.append(message.log_time)
            assert channel.message_encoding == "cdr"
            m = ts.deserialize_cdr(message.data, schema.name)
            if channel.topic == "/com":
                coms.append(np.asarray(m.data))
            if channel.topic == "/state":
                assert list(m.name) == joint_names
    assert times == sorted(times) and len(times) == 800
    np.testing.assert_array_equal(np.array(coms), com[:, 1:])


def test_sotshell_plot_reads_a_recording(tmp_path):
    pytest.importorskip("matplotlib")
    from sotshell.shell.plot_command import main
    from sotshell.walking.plot import read_trace_dir

    it = Interpreter()
    it.execute(SETUP + f"new Tracer tr\ntr.add dyn.com com\ntr.add dyn.lf leftfootref\ntr.open {tmp_path} w- .mcap\n"
                       "tr.start\nOpenHRP.play 50\ntr.close")
    roles = read_trace_dir(tmp_path / "w-tr")
    assert roles["com"].shape == (50, 4) and roles["com"][0, 0] == 1.0  # times in ticks, as from .dat files
    assert roles["leftfootref"].shape == (50, 17)
    assert main([str(tmp_path / "w-tr" / "w-tr.mcap"), "-o", str(tmp_path / "w.png")]) == 0
    assert (tmp_path / "w.png").stat().st_size > 1000


def test_recording_mistakes_are_located_and_change_nothing(tmp_path):
    it = Interpreter()
    it.execute(SETUP + "new Tracer tr\ntr.add dyn.com a-b")
    (tmp_path / "ptr").mkdir()
    (tmp_path / "ptr" / "mine.txt").write_text("not a recording")
    with pytest.raises(SotError, match=r"exists and is not a recording") as e:
        it.execute(f"tr.open {tmp_path} p .mcap", "x.sot")
    assert e.value.loc.line == 1 and (tmp_path / "ptr" / "mine.txt").is_file()
    assert not it.pool.entities["tr"].is_open
    it.execute(f"tr.open {tmp_path} b .mcap")
    with pytest.raises(SotError, match=r"the topic /a_b .* is recorded already"):
        it.execute("tr.add dyn.com a_b")
    assert [t.name for t in it.pool.entities["tr"].traces] == ["a-b"]
    with pytest.raises(SotError, match=r"close it .*sotshell plot"):
        it.execute("tr.plot")
    it.execute("tr.start\nOpenHRP.play 3\ntr.close\ntr.open " + str(tmp_path) + " b .mcap\ntr.close")  # replaced
    from sotshell.tools.ros.bag import read_bag
    assert read_bag(tmp_path / "btr") == {}


@pytest.mark.parametrize("kind", ["double", "vector", "matrix", "vector3", "matrixHomo", "twist", "unsigned",
                                  "vector3_stamped", "matrixHomo_stamped", "twist_stamped"])
def test_the_encoder_writes_exactly_rosbags_bytes(kind):
    """The per-topic encoder (rosbags' bytes once per shape, the numbers written in place after) gives, value
    after value, shape changes and zeros included, what rosbags' serializer gives."""
    from sotshell.tools.ros import messages as M

    rng = np.random.default_rng(3)
    k = M.KINDS[kind]
    enc = M.Encoder(k)

    def value(i: int):
        if kind == "double":
            return float(rng.normal()) if i % 5 else 0.0
        if kind == "unsigned":
            return int(rng.integers(0, 1000))
        if kind == "matrix":
            return rng.normal(size=(3, 4) if i < 6 else (2, 5))
        if kind.startswith("matrixHomo"):
            from scipy.spatial.transform import Rotation

            m = np.eye(4)
            m[:3, :3] = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
            m[:3, 3] = rng.normal(size=3)
            return m
        n = 3 if kind.startswith("vector3") else 6 if kind.startswith("twist") else (4 if i < 6 else 7)
        return np.zeros(n) if i in (2, 3) else rng.normal(size=n)

    for i in range(12):
        v = value(i)
        ns = 1_000_000_007 * i
        assert enc(v, ns) == M.serialize(k.to_msg(v, ns)), i
    if k.numbers is not None:
        assert enc.offset >= 0  # the fast path was taken at the end


def test_a_realtime_tracer_started_before_its_recording_is_opened(tmp_path):
    """TracerRealTime records into memory before any file is open (as in 2010): lines kept then cannot go
    into a rosbag2 opened later; it says so once and records the ticks after."""
    it = Interpreter()
    warnings: list[str] = []
    it.pool.warn = warnings.append
    it.execute(SETUP + f"new TracerRealTime rt\nrt.add dyn.com com\nrt.start\nOpenHRP.play 5\n"
                       f"rt.open {tmp_path} r .mcap\nOpenHRP.play 7\nrt.close")
    from sotshell.tools.ros.bag import read_bag

    assert read_bag(tmp_path / "rrt")["/com"].shape == (7, 4)
    assert [w for w in warnings if "5 lines recorded before the rosbag2 was opened" in w]


def test_a_zstd_recording_is_smaller_and_read_by_both_readers(tmp_path):
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader

    it = Interpreter()
    it.execute(SETUP + "new Tracer a\nnew Tracer b\nb.compression zstd\n"
               + "".join(f"{t}.add {s} {n}\n" for t in "ab" for s, n in TRACED)
               + f"a.open {tmp_path} x .mcap\nb.open {tmp_path} x .mcap\na.start\nb.start\nOpenHRP.play 150\n"
                 "a.close\nb.close")
    assert it.execute("b.compression") == "zstd" and it.execute("a.compression") == "none"
    plain, packed = (tmp_path / "xa" / "xa.mcap"), (tmp_path / "xb" / "xb.mcap")
    assert packed.stat().st_size < 0.6 * plain.stat().st_size
    with Reader(tmp_path / "xb") as r:
        assert sum(1 for _ in r.messages()) == 600
    with open(packed, "rb") as f:
        reader = make_reader(f)
        assert {c.compression for c in reader.get_summary().chunk_indexes} == {"zstd"}
        msgs = list(reader.iter_messages())
    with open(plain, "rb") as f:
        assert [m.data for _, _, m in msgs] == [m.data for _, _, m in make_reader(f).iter_messages()]
    with pytest.raises(SotError, match=r"expected none or zstd, got 'lz4'"):
        it.execute("a.compression lz4")


def test_the_joint_state_encoder_writes_exactly_rosbags_bytes():
    """/joint_states and a recorded robotState: positions and stamp written in place, value after value (zeros
    first, when the numbers are not yet found once), equal to rosbags' serializer."""
    from sotshell.tools.ros import messages as M

    names = [f"joint_{i}" for i in range(5)]
    enc = M.joint_state_encoder(names)
    rng = np.random.default_rng(5)
    for i in range(10):
        q = np.zeros(5) if i < 2 else rng.normal(size=5)
        ns = 1_700_000_000_000_000_000 + 5_000_007 * i
        assert enc(q, ns) == M.serialize(M.joint_state(ns, names, q)), i
    assert enc.offset >= 0
