"""The ROS 2 messages a signal travels as, from rosbags' typestore (Jazzy's definitions): no hand-written CDR.

One table (`KINDS`) names, for each of dynamic_graph_bridge's signal kinds (`double`, `unsigned`, `vector`,
`matrix`, `vector3`, `matrixHomo`, `twist` and the `_stamped` forms), the ROS 2 message type, the graph type of
the signal and the two conversions (value -> message, message -> value). The recordings (`bag.py`) and the
topics (`publish.py`, `subscribe.py`) both read it, so a vector is the same `std_msgs/msg/Float64MultiArray` in
an MCAP file and on the wire.

Vectors and matrices travel as `std_msgs/msg/Float64MultiArray` (a matrix with its two dimensions in the
layout, row-major), not as the bridge's own `dynamic_graph_bridge_msgs/Vector`/`Matrix`: every ROS 2
installation and tool (Foxglove, PlotJuggler, `ros2 topic echo`) has the standard type.
"""

from __future__ import annotations

from collections.abc import Callable
import math
import struct
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from ...graph import types
from ...graph.types import SignalType

FRAME_ID = "/dynamic_graph/world"
"""The frame of the stamped messages (dynamic_graph_bridge's)."""


@lru_cache(maxsize=1)
def typestore() -> Any:
    """rosbags' typestore of ROS 2 Jazzy (the message classes, their CDR and their RIHS01 hashes)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def msg(name: str) -> Any:
    """The message class `name` (`std_msgs/msg/Float64`)."""
    return typestore().types[name]


def serialize(message: Any) -> bytes:
    """CDR (little endian, with its 4-byte encapsulation header) of a message object."""
    return bytes(typestore().serialize_cdr(message, message.__msgtype__))


def deserialize(data: bytes | memoryview, msgtype: str) -> Any:
    return typestore().deserialize_cdr(data, msgtype)


def stamp(ns: int) -> Any:
    """builtin_interfaces/msg/Time of a time in nanoseconds."""
    sec, nsec = divmod(int(ns), 1_000_000_000)
    return msg("builtin_interfaces/msg/Time")(sec=sec, nanosec=nsec)


def header(ns: int, frame_id: str = FRAME_ID) -> Any:
    return msg("std_msgs/msg/Header")(stamp=stamp(ns), frame_id=frame_id)


def stamp_ns(message: Any) -> int | None:
    """The header stamp of a message in nanoseconds (None: the message has no header)."""
    h = getattr(message, "header", None)
    return None if h is None else h.stamp.sec * 1_000_000_000 + h.stamp.nanosec


# -- rotations (a matrixHomo's rotation <-> a quaternion x y z w) ----------------------------------------------
def quaternion(r: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w) of a rotation matrix (Shepperd's method: the largest pivot)."""
    return _quaternion(np.asarray(r, dtype=float)[:3, :3].tolist())


def _quaternion(rows: list[list[float]]) -> tuple[float, float, float, float]:
    """`quaternion` of a rotation given as rows of Python floats: the same operations in the same order as on
    numpy's scalars (the same doubles), a few times faster (the publishing tick calls it)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = rows[0][:3], rows[1][:3], rows[2][:3]
    tr = m00 + m11 + m22
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        w, x, y, z = 0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        w, x, y, z = (m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        w, x, y, z = (m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        w, x, y, z = (m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s
    n = math.sqrt(w * w + x * x + y * y + z * z)
    return x / n, y / n, z / n, w / n


def rotation(x: float, y: float, z: float, w: float) -> np.ndarray:
    """The rotation matrix of a quaternion (normalised first; the identity for a zero one)."""
    n = np.sqrt(x * x + y * y + z * z + w * w)
    if n == 0:
        return np.eye(3)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


# -- the conversions -----------------------------------------------------------------------------------------
def _layout(dims: tuple[tuple[str, int, int], ...] = ()) -> Any:
    dim = msg("std_msgs/msg/MultiArrayDimension")
    return msg("std_msgs/msg/MultiArrayLayout")(dim=[dim(label=a, size=b, stride=c) for a, b, c in dims],
                                               data_offset=0)


def _vector_msg(v: Any, ns: int) -> Any:
    data = np.ascontiguousarray(v, dtype=np.float64).ravel()
    return msg("std_msgs/msg/Float64MultiArray")(layout=_layout(), data=data)


def _matrix_msg(v: Any, ns: int) -> Any:
    a = np.atleast_2d(np.asarray(v, dtype=np.float64))
    rows, cols = a.shape
    return msg("std_msgs/msg/Float64MultiArray")(
        layout=_layout((("rows", rows, rows * cols), ("cols", cols, cols))), data=np.ascontiguousarray(a).ravel())


def _array_value(m: Any) -> np.ndarray:
    data = np.array(m.data, dtype=float)
    dims = m.layout.dim
    if len(dims) == 2 and dims[0].size * dims[1].size == data.size:
        return data.reshape(dims[0].size, dims[1].size)
    return data


def _vector3(v: Any) -> Any:
    a = np.asarray(v, dtype=float).ravel()
    if a.size != 3:
        raise ValueError(f"a vector3 needs 3 numbers, the signal has {a.size}")
    return msg("geometry_msgs/msg/Vector3")(x=float(a[0]), y=float(a[1]), z=float(a[2]))


def _transform(v: Any) -> Any:
    m = np.asarray(v, dtype=float)
    x, y, z, w = quaternion(m[:3, :3])
    t = msg("geometry_msgs/msg/Vector3")(x=float(m[0, 3]), y=float(m[1, 3]), z=float(m[2, 3]))
    return msg("geometry_msgs/msg/Transform")(translation=t, rotation=msg("geometry_msgs/msg/Quaternion")(
        x=x, y=y, z=z, w=w))


def _homo_value(tf: Any) -> np.ndarray:
    out = np.eye(4)
    q = tf.rotation
    out[:3, :3] = rotation(q.x, q.y, q.z, q.w)
    out[:3, 3] = tf.translation.x, tf.translation.y, tf.translation.z
    return out


def _twist(v: Any) -> Any:
    a = np.asarray(v, dtype=float).ravel()
    if a.size != 6:
        raise ValueError(f"a twist needs 6 numbers (linear, angular), the signal has {a.size}")
    return msg("geometry_msgs/msg/Twist")(linear=_vector3(a[:3]), angular=_vector3(a[3:]))


def _twist_value(tw: Any) -> np.ndarray:
    return np.array([tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z])


def _v3_value(v: Any) -> np.ndarray:
    return np.array([v.x, v.y, v.z])


@dataclass(frozen=True)
class Kind:
    """One of dynamic_graph_bridge's signal kinds: its ROS 2 type, its graph type, both conversions."""

    name: str
    msgtype: str
    stype: SignalType
    to_msg: Callable[[Any, int], Any]
    """(value, stamp in ns) -> message object"""
    to_value: Callable[[Any], Any]
    """message object -> a value of `stype`"""
    numbers: Callable[[Any], np.ndarray | tuple[float, ...]] | None = None
    """value -> the float64s of its message in wire order, one dimension (its only fields that change with the
    value, for a given shape), or None: `Encoder` then has rosbags serialize every message"""
    stamped: bool = False
    """the message starts with a std_msgs/Header: its stamp (sec, nanosec) changes with every message too"""


def _f64(v: Any) -> np.ndarray:
    return np.ascontiguousarray(v, dtype=np.float64).ravel()


def _homo_numbers(v: Any) -> tuple[float, ...]:
    rows = np.asarray(v, dtype=float).tolist()
    return (rows[0][3], rows[1][3], rows[2][3], *_quaternion(rows))


def _stamped(kind: Kind, msgtype: str, field: str, **extra: str) -> Kind:
    cls_name = msgtype

    def to_msg(v: Any, ns: int) -> Any:
        return msg(cls_name)(header=header(ns), **{field: kind.to_msg(v, ns)}, **extra)

    return Kind(kind.name + "_stamped", msgtype, kind.stype, to_msg, lambda m: kind.to_value(getattr(m, field)),
                kind.numbers, stamped=True)


_BASE = [
    Kind("double", "std_msgs/msg/Float64", types.DOUBLE, lambda v, ns: msg("std_msgs/msg/Float64")(data=float(v)),
         lambda m: float(m.data), lambda v: np.array([float(v)])),
    Kind("unsigned", "std_msgs/msg/UInt32", types.INT,
         lambda v, ns: msg("std_msgs/msg/UInt32")(data=int(v) & 0xFFFFFFFF), lambda m: int(m.data)),
    Kind("vector", "std_msgs/msg/Float64MultiArray", types.VECTOR, _vector_msg, lambda m: _array_value(m).ravel(),
         _f64),
    Kind("matrix", "std_msgs/msg/Float64MultiArray", types.MATRIX, _matrix_msg,
         lambda m: np.atleast_2d(_array_value(m)), lambda v: _f64(np.atleast_2d(np.asarray(v, dtype=float)))),
    Kind("vector3", "geometry_msgs/msg/Vector3", types.VECTOR, lambda v, ns: _vector3(v), _v3_value, _f64),
    Kind("matrixHomo", "geometry_msgs/msg/Transform", types.HOMO, lambda v, ns: _transform(v), _homo_value,
         _homo_numbers),
    Kind("twist", "geometry_msgs/msg/Twist", types.VECTOR, lambda v, ns: _twist(v), _twist_value, _f64),
]
_BY_NAME = {k.name: k for k in _BASE}

KINDS: dict[str, Kind] = {
    **_BY_NAME,
    "vector3_stamped": _stamped(_BY_NAME["vector3"], "geometry_msgs/msg/Vector3Stamped", "vector"),
    "matrixHomo_stamped": _stamped(_BY_NAME["matrixHomo"], "geometry_msgs/msg/TransformStamped", "transform",
                                   child_frame_id=""),
    "twist_stamped": _stamped(_BY_NAME["twist"], "geometry_msgs/msg/TwistStamped", "twist"),
}
"""The kinds by their name in `add TYPE SIGNAL TOPIC`."""


_STAMP = struct.Struct("<iI")
"""builtin_interfaces/Time (int32 sec, uint32 nanosec), little-endian CDR"""
_STAMP_AT = 4
"""where a stamped message's stamp is: right after the 4-byte encapsulation header (its header's first field)"""


class Encoder:
    """One topic's CDR, made by rosbags: the whole message is serialized by rosbags when the value's shape is
    new, and the offset of its numbers (the only fields that change for a given shape: a vector's data, a
    transform's translation and rotation) found in those bytes; later values of that shape are written there
    (one copy) instead of going through rosbags' serializer again, which in a control tick costs several
    times more; a stamped message's stamp is written at its fixed place too. Kinds without `numbers`
    (unsigned), and numbers that cannot be found once in the bytes (e.g. all zeros, which the lengths also
    spell), go through rosbags every time."""

    __slots__ = ("kind", "shape", "template", "offset", "n", "view")

    def __init__(self, kind: Kind) -> None:
        self.kind = kind
        self.shape: tuple[int, ...] | None = None
        self.template = bytearray()
        self.offset = -1
        self.n = 0
        self.view: np.ndarray | None = None
        """the template's numbers (float64, little-endian) as an array over its bytes: a value is copied in"""

    def __call__(self, v: Any, ns: int) -> bytes:
        numbers = self.kind.numbers
        if numbers is None:
            return serialize(self.kind.to_msg(v, ns))
        x = numbers(v)
        shape = np.shape(v)
        view = self.view
        if view is not None and shape == self.shape and len(x) == self.n:
            view[:] = x
            if self.kind.stamped:
                _STAMP.pack_into(self.template, _STAMP_AT, *divmod(int(ns), 1_000_000_000))
            return bytes(self.template)
        data = serialize(self.kind.to_msg(v, ns))
        x = np.asarray(x, dtype=float)
        block = x.astype("<f8").tobytes()
        at = data.find(block) if block else -1
        unique = at >= 0 and data.find(block, at + 1) < 0
        if self.kind.stamped and at < _STAMP_AT + _STAMP.size:  # the numbers must not be the stamp's bytes
            unique = False
        self.shape, self.n = shape, x.size
        self.offset = at if unique else -1
        self.template = bytearray(data)
        self.view = np.frombuffer(self.template, dtype="<f8", count=self.n, offset=at) if unique else None
        return data


def joint_state_encoder(names: list[str]) -> Encoder:
    """An encoder of sensor_msgs/msg/JointState with these joint names, from the positions alone (no velocity,
    no effort): `encoder(positions, ns)`, rosbags' bytes the first time, the positions and stamp written in
    place after."""
    names = list(names)
    return Encoder(Kind("joint_state", "sensor_msgs/msg/JointState", types.VECTOR,
                        lambda v, ns: joint_state(ns, names, v), lambda m: np.array(m.position, dtype=float),
                        _f64, stamped=True))


def joint_state(ns: int, names: list[str], position: np.ndarray, velocity: np.ndarray | None = None) -> Any:
    """sensor_msgs/msg/JointState of the actuated joints (names of the model)."""
    empty = np.zeros(0)
    return msg("sensor_msgs/msg/JointState")(
        header=header(ns, ""), name=names, position=np.ascontiguousarray(position, dtype=np.float64),
        velocity=empty if velocity is None else np.ascontiguousarray(velocity, dtype=np.float64), effort=empty)


def homo_stamped(child_frame_id: str) -> Kind:
    """matrixHomo_stamped with the child frame named (a TransformStamped from FRAME_ID to it)."""
    return _stamped(_BY_NAME["matrixHomo"], "geometry_msgs/msg/TransformStamped", "transform",
                    child_frame_id=child_frame_id)


def kind_of_signal(stype: SignalType, name: str = "") -> Kind:
    """The kind a recording uses for a signal of this graph type (a matrixHomo as a TransformStamped to the
    frame `name`)."""
    if stype is types.HOMO:
        return homo_stamped(name)
    if stype is types.MATRIX:
        return KINDS["matrix"]
    if stype is types.VECTOR:
        return KINDS["vector"]
    if stype is types.DOUBLE:
        return KINDS["double"]
    if stype in (types.INT, types.BOOL):
        return Kind("int", "std_msgs/msg/Int64", stype, lambda v, ns: msg("std_msgs/msg/Int64")(data=int(v)),
                    lambda m: int(m.data))
    raise ValueError(f"a {stype.name} signal has no ROS 2 message")


def ros_name(name: str) -> str:
    """A ROS 2 topic name from any text: letters, digits, '_' and '/' kept, the rest made '_', a leading '/';
    a part may not start with a digit."""
    parts = []
    for part in name.strip("/").split("/"):
        clean = "".join(c if c.isascii() and (c.isalnum() or c == "_") else "_" for c in part) or "_"
        parts.append("_" + clean if clean[0].isdigit() else clean)
    return "/" + "/".join(parts)
