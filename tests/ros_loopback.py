"""What the ROS 2 tests share: an eclipse-zenoh router in this process on a free loopback port (what rmw_zenohd
is to ROS 2 nodes; the graph's nodes connect to it through ZENOH_CONFIG_OVERRIDE), a subscriber as rmw_zenoh
makes one, and a bounded wait."""

from __future__ import annotations

import json
import socket
import time
from collections.abc import Callable, Iterator

import pytest

from sotshell.tools.ros import messages as M
from sotshell.tools.ros import wire


def wait_for(cond: Callable[[], bool], timeout: float = 10.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.002)
    return cond()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def loopback_router() -> Iterator[object]:
    """A router session; the environment points new nodes at it until the generator is closed."""
    import zenoh

    port = free_port()
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    session = zenoh.open(conf)
    mp = pytest.MonkeyPatch()
    mp.setenv("ZENOH_CONFIG_OVERRIDE", f'connect/endpoints=["tcp/127.0.0.1:{port}"]')
    mp.delenv("ROS_DOMAIN_ID", raising=False)
    mp.delenv("ZENOH_SESSION_CONFIG_URI", raising=False)
    try:
        yield session
    finally:
        mp.undo()
        session.close()


class Listener:
    """A ROS 2 subscriber as rmw_zenoh makes one: a Zenoh subscriber on the topic's key, any hash."""

    def __init__(self, session, topic: str, msgtype: str, domain: int = 0) -> None:
        self.samples: list[tuple[str, bytes, bytes | None]] = []
        key = wire.topic_key(domain, topic, wire.dds_type(msgtype), "*")
        self.msgtype = msgtype
        self._sub = session.declare_subscriber(key, lambda s: self.samples.append(
            (str(s.key_expr), s.payload.to_bytes(), s.attachment.to_bytes() if s.attachment is not None else None)))

    def messages(self) -> list:
        return [M.typestore().deserialize_cdr(p, self.msgtype) for _, p, _ in list(self.samples)]

    def close(self) -> None:
        self._sub.undeclare()


class Talker:
    """A ROS 2 publisher as rmw_zenoh makes one: the topic's key with its hash, the 33-byte attachment."""

    def __init__(self, session, topic: str, msgtype: str, domain: int = 0) -> None:
        self.msgtype = msgtype
        self._pub = session.declare_publisher(wire.topic_key(domain, topic, wire.dds_type(msgtype),
                                                             wire.type_hash(msgtype)))
        self.gid = wire.gid(f"talker {topic}")
        self.seq = 0

    def send(self, message) -> None:
        self.seq += 1
        self._pub.put(M.serialize(message), attachment=wire.attachment(self.seq, time.time_ns(), self.gid))

    def close(self) -> None:
        self._pub.undeclare()
