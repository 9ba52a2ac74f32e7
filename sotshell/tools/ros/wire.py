"""rmw_zenoh's wire format (ros2/rmw_zenoh `docs/design.md`, `attachment_helpers.cpp`, `liveliness_utils.cpp`,
as of rmw_zenoh 0.6 / Jazzy, Zenoh 1.x): the names and bytes a ROS 2 node on rmw_zenoh expects, and nothing
else. The CDR itself is rosbags' (`messages.py`); this module builds strings and one 33-byte attachment.

- Data key expression: `<domain>/<topic without its leading and trailing '/'>/<DDS type>/<RIHS01 hash>`, e.g.
  `0/joint_states/sensor_msgs::msg::dds_::JointState_/RIHS01_a13e...`. The hash is REP-2011's RIHS01, computed
  here (`rihs01`) as rosidl_generator_type_description does, from rosbags' field definitions.
- Attachment of every sample: the sequence number (int64 LE, from 1 per publisher), the source timestamp
  (int64 LE, ns since the UNIX epoch), the GID's length as zenoh-ext's LEB128 (one byte, 16) and the 16-byte
  GID. rmw_zenoh drops a sample without it.
- An endpoint's GID: XXH3-128 of its liveliness token, the low 64 bits then the high 64 bits, each little-endian
  (rmw_zenoh's `Entity` constructor, `liveliness_utils.cpp`, with its `simplified_xxhash3.cpp`).
- Liveliness tokens: `@ros2_lv/<domain>/<zid>/<nid>/<id>/<NN|MP|MS|SS|SC>/<enclave>/<namespace>/<node>` and for
  an endpoint `.../<mangled topic>/<DDS type>/<hash>/<qos>`; '/' is mangled to '%', an empty part is '%'.
- The QoS chunk `<reliability>:<durability>:<history>,<depth>:<deadline s>,<ns>:<lifespan s>,<ns>:<liveliness>,
  <lease s>,<ns>`, a component empty where it is rmw_zenoh's default (RELIABLE, VOLATILE, KEEP_LAST, depth 42,
  infinite durations, AUTOMATIC).
"""

from __future__ import annotations

import hashlib
import json
import os
import struct
from collections.abc import Callable, Sequence
from functools import cache
from typing import Any

from . import messages as M

ADMIN_SPACE = "@ros2_lv"
NODE, PUBLISHER, SUBSCRIPTION, SERVICE, CLIENT = "NN", "MP", "MS", "SS", "SC"
GID_SIZE = 16
_ATTACHMENT = struct.Struct("<qqB16s")
ATTACHMENT_SIZE = _ATTACHMENT.size  # 33
ATTACHMENT_HEAD = struct.Struct("<qq")
"""the attachment's first 16 bytes (sequence number, timestamp): all that changes from one sample to the next"""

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


RIHS01_PREFIX = "RIHS01_"

_FIELD_TYPE_ID = {"int8": 2, "uint8": 3, "char": 3, "int16": 4, "uint16": 5, "int32": 6, "uint32": 7, "int64": 8,
                  "uint64": 9, "float32": 10, "float64": 11, "float128": 12, "bool": 15, "byte": 16, "string": 17}
"""type_description_interfaces/msg/FieldType's ids of a .msg's basic types. `char` is 3 (UINT8), not 13 (CHAR):
rosidl_adapter turns a .msg's `char` into IDL's `uint8` before the hash is computed (rosbags' own `hash_rihs01`
gives 13, hence a wrong hash for every type that holds a char, such as a service's ServiceEventInfo)."""
_BOUNDED_STRING, _ARRAY, _BOUNDED_SEQUENCE, _SEQUENCE = 21, 48, 96, 144


def rihs01(name: str, fields_of: Callable[[str], Sequence[tuple[str, Any]]]) -> str:
    """REP-2011's RIHS01 hash of type `name`, as rosidl_generator_type_description's `calculate_type_hash`:
    sha256 of the JSON of {type_description, referenced_type_descriptions (sorted by name)}, each type its
    name and fields (name; type_id, capacity, string_capacity, nested_type_name), no default values, no
    constants, an empty structure given rosidl's `uint8 structure_needs_at_least_one_member`, written with
    separators ', ' and ': '. `fields_of(type)`: the type's fields in rosbags' form (`typestore.fielddefs[t][1]`)."""
    from rosbags.typesys.store import Nodetype

    seen: dict[str, dict[str, Any] | None] = {}

    def field(fname: str, desc: Any) -> dict[str, Any]:
        base, capacity, string_capacity, nested = 0, 0, 0, ""
        if desc[0] == Nodetype.ARRAY:
            base, capacity, desc = _ARRAY, desc[1][1], desc[1][0]
        elif desc[0] == Nodetype.SEQUENCE:
            capacity = desc[1][1]
            base, desc = (_BOUNDED_SEQUENCE if capacity else _SEQUENCE), desc[1][0]
        kind, rest = desc
        if kind == Nodetype.NAME:
            tid, nested = base + 1, rest
            describe(rest)
        elif rest[0] == "string" and rest[1]:
            tid, string_capacity = base + _BOUNDED_STRING, rest[1]
        else:
            tid = base + _FIELD_TYPE_ID[rest[0]]
        return {"name": fname, "type": {"type_id": tid, "capacity": capacity, "string_capacity": string_capacity,
                                         "nested_type_name": nested}}

    def describe(t: str) -> None:
        if t in seen:
            return
        seen[t] = None  # before the fields: a type met again while describing is not described twice
        fields = list(fields_of(t)) or [("structure_needs_at_least_one_member", (Nodetype.BASE, ("uint8", 0)))]
        seen[t] = {"type_name": t, "fields": [field(n, d) for n, d in fields]}

    describe(name)
    full = {"type_description": seen[name],
            "referenced_type_descriptions": [d for t, d in sorted(seen.items()) if t != name]}
    text = json.dumps(full, ensure_ascii=True, separators=(", ", ": "))
    return RIHS01_PREFIX + hashlib.sha256(text.encode("utf-8")).hexdigest()


@cache
def type_hash(msgtype: str) -> str:
    """RIHS01 of a message type of rosbags' typestore (ROS 2 Jazzy's definitions)."""
    ts = M.typestore()
    return rihs01(msgtype, lambda t: ts.fielddefs[t][1])


def service_hash(srvtype: str, request: str, response: str) -> str:
    """RIHS01 of a service `pkg/srv/Name` whose request and response are the .msg texts given: rosidl
    describes a service as a type of three fields, `request_message`, `response_message` and `event_message`,
    the event `Name_Event` being `service_msgs/msg/ServiceEventInfo info`, `Name_Request[<=1] request`,
    `Name_Response[<=1] response` (rosidl_parser's `Service`). Checked against rmw_zenoh's design.md
    (example_interfaces/srv/AddTwoInts) and std_srvs/srv/Trigger's published key."""
    from rosbags.typesys import get_types_from_msg
    from rosbags.typesys.store import Nodetype as N

    def parse(text: str) -> list[tuple[str, Any]]:
        (fields,) = (f for _, f in get_types_from_msg(text, "sotshell_srv/msg/Part").values())
        return list(fields)

    req, resp, event = srvtype + "_Request", srvtype + "_Response", srvtype + "_Event"
    own = {req: parse(request), resp: parse(response),
           event: [("info", (N.NAME, "service_msgs/msg/ServiceEventInfo")),
                   ("request", (N.SEQUENCE, ((N.NAME, req), 1))), ("response", (N.SEQUENCE, ((N.NAME, resp), 1)))],
           srvtype: [("request_message", (N.NAME, req)), ("response_message", (N.NAME, resp)),
                     ("event_message", (N.NAME, event))]}
    ts = M.typestore()
    return rihs01(srvtype, lambda t: own[t] if t in own else ts.fielddefs[t][1])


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
    """An endpoint's 16-byte GID, as rmw_zenoh makes it: XXH3-128 of its liveliness token, the low 64 bits then
    the high 64 bits, little-endian (that is, the 128-bit value's 16 bytes little-endian)."""
    import xxhash

    return xxhash.xxh3_128_intdigest(token.encode()).to_bytes(GID_SIZE, "little")


def attachment(sequence: int, timestamp_ns: int, gid_: bytes) -> bytes:
    """The 33 bytes rmw_zenoh expects with every sample: seq, timestamp (ns), LEB128 16, the GID."""
    return _ATTACHMENT.pack(sequence, timestamp_ns, GID_SIZE, gid_)


def read_attachment(data: bytes) -> tuple[int, int, bytes]:
    """(sequence, timestamp ns, GID) of an attachment; ValueError when it is not rmw_zenoh's 33 bytes."""
    if len(data) != ATTACHMENT_SIZE or data[16] != GID_SIZE:
        raise ValueError(f"not an rmw_zenoh attachment ({len(data)} bytes)")
    seq, ts, _, g = _ATTACHMENT.unpack(data)
    return seq, ts, g
