"""rmw_zenoh's wire format (ros2/rmw_zenoh `docs/design.md`, `attachment_helpers.cpp`, `liveliness_utils.cpp`,
as of rmw_zenoh 0.6 / Jazzy, Zenoh 1.x): the names and bytes a ROS 2 node on rmw_zenoh expects, and nothing
else. The CDR itself is rosbags' (`messages.py`); this module builds strings and one 33-byte attachment.

- Data key expression: `<domain>/<topic without its leading and trailing '/'>/<DDS type>/<RIHS01 hash>`, e.g.
  `0/joint_states/sensor_msgs::msg::dds_::JointState_/RIHS01_a13e...`.
- Attachment of every sample: the sequence number (int64 LE, from 1 per publisher), the source timestamp
  (int64 LE, ns since the UNIX epoch), the GID's length as zenoh-ext's LEB128 (one byte, 16) and the 16-byte
  GID. rmw_zenoh drops a sample without it.
- Liveliness tokens: `@ros2_lv/<domain>/<zid>/<nid>/<id>/<NN|MP|MS|SS|SC>/<enclave>/<namespace>/<node>` and for
  an endpoint `.../<mangled topic>/<DDS type>/<hash>/<qos>`; '/' is mangled to '%', an empty part is '%'.
- The QoS chunk `<reliability>:<durability>:<history>,<depth>:<deadline s>,<ns>:<lifespan s>,<ns>:<liveliness>,
  <lease s>,<ns>`, a component empty where it is rmw_zenoh's default (RELIABLE, VOLATILE, KEEP_LAST, depth 42,
  infinite durations, AUTOMATIC).
"""

from __future__ import annotations

import hashlib
import os
import struct

from . import messages as M

ADMIN_SPACE = "@ros2_lv"
NODE, PUBLISHER, SUBSCRIPTION, SERVICE, CLIENT = "NN", "MP", "MS", "SS", "SC"
GID_SIZE = 16
_ATTACHMENT = struct.Struct("<qqB16s")
ATTACHMENT_SIZE = _ATTACHMENT.size  # 33

DEFAULT_DEPTH = 10
"""The history depth the endpoints announce (rclcpp's usual 10; rmw_zenoh's default, left empty, is 42)."""


def domain_id() -> int:
    """ROS_DOMAIN_ID (0 when unset); a value that is not an integer in 0..232 is refused."""
    text = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"ROS_DOMAIN_ID must be an integer, got {text!r}") from None
    if not 0 <= value <= 232:
        raise ValueError(f"ROS_DOMAIN_ID must be within 0..232, got {value}")
    return value


def dds_type(msgtype: str) -> str:
    """`sensor_msgs/msg/JointState` -> `sensor_msgs::msg::dds_::JointState_` (rmw_zenoh's type name)."""
    pkg, sub, name = msgtype.split("/")
    return f"{pkg}::{sub}::dds_::{name}_"


def type_hash(msgtype: str) -> str:
    """REP-2016's RIHS01 hash of a message type, from rosbags' typestore (Jazzy's definitions)."""
    return M.typestore().hash_rihs01(msgtype)


def topic_key(domain: int, topic: str, dds: str, hash_: str) -> str:
    """The data key expression of a topic (or a service)."""
    return f"{domain}/{topic.strip('/')}/{dds}/{hash_}"


def mangle(name: str) -> str:
    """A name inside a liveliness token: every '/' made '%', an empty name '%'."""
    return name.replace("/", "%") or "%"


def qos(depth: int = DEFAULT_DEPTH) -> str:
    """The QoS chunk of an endpoint: reliable, volatile, keep last `depth` (the rest rmw_zenoh's defaults)."""
    return f"::,{depth if depth != 42 else ''}:,:,:,,"


def node_token(domain: int, zid: str, nid: int, node: str, namespace: str = "/", enclave: str = "") -> str:
    return "/".join([ADMIN_SPACE, str(domain), zid, str(nid), str(nid), NODE, mangle(enclave),
                     mangle(namespace.strip("/")), mangle(node)])


def endpoint_token(domain: int, zid: str, nid: int, eid: int, kind: str, node: str, topic: str, dds: str,
                   hash_: str, namespace: str = "/", enclave: str = "", depth: int = DEFAULT_DEPTH) -> str:
    """The liveliness token of a publisher (MP), subscription (MS), service (SS) or client (SC)."""
    full_topic = "/" + topic.strip("/")
    return "/".join([ADMIN_SPACE, str(domain), zid, str(nid), str(eid), kind, mangle(enclave),
                     mangle(namespace.strip("/")), mangle(node), mangle(full_topic), dds, hash_, qos(depth)])


def gid(token: str) -> bytes:
    """A 16-byte GID for an endpoint, from its liveliness token (unique as the token is; rmw_zenoh hashes the
    token too, with XXH3-128: the bytes differ, which only matters for matching a GID to a token)."""
    return hashlib.blake2b(token.encode(), digest_size=GID_SIZE).digest()


def attachment(sequence: int, timestamp_ns: int, gid_: bytes) -> bytes:
    """The 33 bytes rmw_zenoh expects with every sample: seq, timestamp (ns), LEB128 16, the GID."""
    return _ATTACHMENT.pack(sequence, timestamp_ns, GID_SIZE, gid_)


def read_attachment(data: bytes) -> tuple[int, int, bytes]:
    """(sequence, timestamp ns, GID) of an attachment; ValueError when it is not rmw_zenoh's 33 bytes."""
    if len(data) != ATTACHMENT_SIZE or data[16] != GID_SIZE:
        raise ValueError(f"not an rmw_zenoh attachment ({len(data)} bytes)")
    seq, ts, _, g = _ATTACHMENT.unpack(data)
    return seq, ts, g
