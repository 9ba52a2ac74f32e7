"""Recordings as rosbag2 with MCAP storage (what Foxglove, PlotJuggler, Rerun and `ros2 bag` open), written
with rosbags' Writer and read back with its Reader: no hand-written CDR or MCAP.

A Tracer whose suffix is `.mcap` (`tr.open /tmp/walk walk- .mcap`) writes one rosbag2 directory
`<dir>/<prefix><tracer>/` holding `<prefix><tracer>.mcap` and `metadata.yaml`; each traced signal is one
topic (`/<name>`, the name `tr.add` gave it made a ROS name), its messages stamped with the graph's time
(tick x control period, from 0). A vector is a `std_msgs/msg/Float64MultiArray`, a matrix the same with
its two dimensions, a homogeneous matrix a `geometry_msgs/msg/TransformStamped`, a double a
`std_msgs/msg/Float64`, an int or bool a `std_msgs/msg/Int64`, and a robot's state (`OpenHRP.state`,
`robotState`) a `sensor_msgs/msg/JointState` with the model's joint names (the free-flyer's six numbers are
not joints and are left out). The bag's custom data keep the control period, so that `sotshell plot`
reads the times back in ticks as from the `.dat` files.
"""

from __future__ import annotations

import shutil
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from . import messages as M

PERIOD_KEY = "sotshell.control_period"


class BagError(ValueError):
    """A recording that cannot be written or read (said to the user without a traceback)."""


def device_joint_names(signal: Any) -> list[str] | None:
    """The model's actuated joint names when `signal` is a robot's state (xyz, rpy, joints), else None."""
    entity = signal.entity
    robot = getattr(entity, "robot", None)
    if getattr(entity, "kind", "") != "device" or signal.name not in ("state", "robotState") or robot is None:
        return None
    return list(robot.actuated_joint_names)


class Channel:
    """One topic of a recording: its connection and how a value becomes its message."""

    __slots__ = ("topic", "msgtype", "connection", "encode", "names")

    def __init__(self, topic: str, signal: Any) -> None:
        self.topic = topic
        self.names = device_joint_names(signal)
        if self.names is not None:
            names = self.names
            n = len(names)
            self.msgtype = "sensor_msgs/msg/JointState"

            positions = M.joint_state_encoder(names)

            def encode(v: Any, ns: int) -> bytes:
                a = np.asarray(v, dtype=float)
                if a.size != 6 + n:  # a resized state: no joint names for it
                    raise ValueError(f"the state has {a.size} numbers, the model 6 + {n}")
                return positions(a[6:], ns)
        else:
            kind = M.kind_of_signal(signal.stype, topic.lstrip("/"))
            self.msgtype = kind.msgtype
            encode = M.Encoder(kind)  # type: ignore[assignment]
        self.encode = encode
        self.connection: Any = None


def _is_our_bag(path: Path) -> bool:
    """A directory holding only what a recording writes (metadata.yaml and .mcap files): safe to replace."""
    return path.is_dir() and all(p.is_file() and (p.name == "metadata.yaml" or p.suffix == ".mcap")
                                 for p in path.iterdir())


class BagWriter:
    """A rosbag2 (MCAP storage) being written: `channel` per traced signal, `write` per message."""

    def __init__(self, path: Path, period: float, compression: str = "none") -> None:
        from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin, Writer

        if path.exists():
            if not _is_our_bag(path):
                raise BagError(f"{path} exists and is not a recording (only metadata.yaml and .mcap files may be "
                               f"there to be replaced); remove it or choose another name")
            shutil.rmtree(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        self.path = path
        self.file = path / f"{path.name}.mcap"
        self.period = period
        self._writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.set_custom_data(PERIOD_KEY, repr(float(period)))
        if compression == "zstd":  # MCAP's chunks compressed (what `ros2 bag record --compression-mode storage` does)
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        self._writer.open()
        self.count = 0
        self._topics: set[str] = set()

    def channel(self, name: str, signal: Any) -> Channel:
        """A new topic for a traced signal (its name made a ROS name)."""
        topic = M.ros_name(name)
        if topic in self._topics:
            raise BagError(f"the topic {topic} (of the name '{name}') is recorded already; give another name")
        ch = Channel(topic, signal)
        self._topics.add(topic)
        ch.connection = self._writer.add_connection(ch.topic, ch.msgtype, typestore=M.typestore())
        return ch

    def stamp(self, t: int) -> int:
        """The graph's time of tick t in nanoseconds."""
        return round(t * self.period * 1e9)

    def write(self, ch: Channel, ns: int, data: bytes) -> None:
        self._writer.write(ch.connection, ns, data)
        self.count += 1

    def write_many(self, items: Iterable[tuple[int, Channel, bytes]]) -> None:
        w = self._writer.write
        n = 0
        for ns, ch, data in items:
            w(ch.connection, ns, data)
            n += 1
        self.count += n

    def close(self) -> None:
        self._writer.close()


# -- reading ---------------------------------------------------------------------------------------------
def is_bag(path: str | Path) -> bool:
    """A rosbag2 directory with an .mcap file, or an .mcap file itself."""
    p = Path(path)
    if p.is_file():
        return p.suffix == ".mcap"
    return p.is_dir() and (p / "metadata.yaml").is_file() and any(p.glob("*.mcap"))


def bag_dir(path: str | Path) -> Path:
    p = Path(path)
    return p.parent if p.is_file() else p


def numbers(message: Any) -> np.ndarray:
    """The numbers of a recorded message as `.dat` lines have them (a transform: its 4x4 matrix row-major,
    a joint state: its positions)."""
    t = message.__msgtype__
    if t == "sensor_msgs/msg/JointState":
        return np.asarray(message.position, dtype=float)
    if t in ("geometry_msgs/msg/TransformStamped", "geometry_msgs/msg/Transform"):
        tf = message.transform if hasattr(message, "transform") else message
        return M._homo_value(tf).ravel()
    if t == "geometry_msgs/msg/PoseStamped":
        p = message.pose
        m = np.eye(4)
        m[:3, :3] = M.rotation(p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)
        m[:3, 3] = p.position.x, p.position.y, p.position.z
        return m.ravel()
    if hasattr(message, "data"):
        return np.atleast_1d(np.asarray(message.data, dtype=float)).ravel()
    for kind in M.KINDS.values():
        if kind.msgtype == t:
            return np.atleast_1d(np.asarray(kind.to_value(message), dtype=float)).ravel()
    raise BagError(f"no numbers in a {t} message")


def read_bag(path: str | Path) -> dict[str, np.ndarray]:
    """Topic -> array, one row per message in time order: the time in ticks (the bag's control period; the
    stamp in seconds / 0.005 when it has none), then the numbers (rows of another width padded with nan)."""
    from rosbags.rosbag2 import Reader, ReaderError

    d = bag_dir(path)
    try:
        reader = Reader(d)
        reader.open()
    except (ReaderError, OSError) as e:
        raise BagError(f"{d} is not a readable rosbag2: {e}") from None
    rows: dict[str, tuple[list[float], list[np.ndarray]]] = {}
    try:
        custom = getattr(getattr(reader.storage, "metadata", None), "custom", None) or {}
        period = float(custom.get(PERIOD_KEY, 0.005))
        for conn, ns, raw in reader.messages():
            values = numbers(M.deserialize(raw, conn.msgtype))
            times, vals = rows.setdefault(conn.topic, ([], []))
            times.append(ns * 1e-9 / period)
            vals.append(values)
    finally:
        reader.close()
    out: dict[str, np.ndarray] = {}
    for topic, (times, vals) in rows.items():
        width = max((v.size for v in vals), default=0)
        a = np.full((len(vals), 1 + width), np.nan)
        a[:, 0] = np.round(times, 9)
        for i, v in enumerate(vals):
            a[i, 1:1 + v.size] = v
        out[topic] = a
    return out
