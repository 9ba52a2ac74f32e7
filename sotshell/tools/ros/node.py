"""The session's ROS 2 node on Zenoh: one eclipse-zenoh session speaking rmw_zenoh's wire format (`wire.py`),
shared by the RosPublish / RosSubscribe / RosJointState entities and the `run_command` service.

The node is a session service (`pool.session.service("ros")`), made by the first entity that needs it (or by
the command line's `--ros`), closed when the session ends. Its Zenoh configuration, as rmw_zenoh's:

- `ZENOH_SESSION_CONFIG_URI`: a Zenoh configuration file, used as it is;
- otherwise a peer that connects to the router at `tcp/localhost:7447` (rmw_zenohd's default; none there is
  not an error: peers on this machine still meet through the router when it comes) and listens on loopback
  only (`tcp/127.0.0.1:0`), multicast scouting off;
- `ZENOH_CONFIG_OVERRIDE` (`key=value;key=value`, values in JSON5) changes keys of either;
- `listen` / `connect` given by the caller (`--ros ADDR`) replace the endpoints; one that is not on loopback
  is said in a warning, as `--web-host` does.

The domain is `ROS_DOMAIN_ID` (0 when unset).

Messages leave from the node's sender thread, not from the control loop's: the entities stamp a tick's
messages and keep their bytes, the node's `after_tick` (the tick's last step) hands them to the sender thread,
which puts them on Zenoh in their order while the control thread sleeps until its next tick. This is
dynamic_graph_bridge's design (its RosPublish fills a `realtime_tools::RealtimePublisher`, whose own thread
publishes): what Zenoh's `put` costs (its first put of a tick wakes Zenoh's transmission and takes tens of µs)
is kept off the tick. The queue is bounded (`QUEUE_LIMIT` messages): when the link cannot keep up, new
messages are dropped and counted (`dropped`), never waited for.
"""

from __future__ import annotations

import itertools
import json
import os
import queue
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ...errors import ArgError
from . import wire

if TYPE_CHECKING:
    from ...graph.pool import Pool

SERVICE_NAME = "ros"
ROUTER = "tcp/localhost:7447"
LOOPBACK_LISTEN = "tcp/127.0.0.1:0"
QUEUE_LIMIT = 10_000
"""messages waiting for the sender thread at most (50 s of 10 topics at 20 Hz; 1 s of 50 topics every tick)"""


def is_loopback_endpoint(endpoint: str) -> bool:
    """Whether a Zenoh endpoint (`tcp/HOST:PORT`) names this machine only."""
    locator = endpoint.split("#", 1)[0]
    _, _, address = locator.partition("/")
    host = address.rsplit(":", 1)[0].strip("[]") if ":" in address else address
    return host in ("localhost", "::1") or host.startswith("127.")


def _config(listen: list[str] | None, connect: list[str] | None, warn: Callable[[str], None]) -> Any:
    import zenoh

    uri = os.environ.get("ZENOH_SESSION_CONFIG_URI")
    if uri:
        conf = zenoh.Config.from_file(uri)
    else:
        conf = zenoh.Config()
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("connect/endpoints", json.dumps([ROUTER]))
        conf.insert_json5("listen/endpoints", json.dumps([LOOPBACK_LISTEN]))
        conf.insert_json5("scouting/multicast/enabled", "false")
    for item in filter(None, (x.strip() for x in os.environ.get("ZENOH_CONFIG_OVERRIDE", "").split(";"))):
        key, eq, value = item.partition("=")
        if not eq:
            raise ValueError(f"ZENOH_CONFIG_OVERRIDE: '{item}' is not KEY=VALUE")
        conf.insert_json5(key.strip(), value.strip())
    if listen is not None:
        conf.insert_json5("listen/endpoints", json.dumps(listen))
    if connect is not None:
        conf.insert_json5("connect/endpoints", json.dumps(connect))
    try:
        listening = json.loads(conf.get_json("listen/endpoints"))
    except (ValueError, TypeError):  # a per-mode form ({peer: [...]}) or none: nothing to check here
        listening = []
    open_to = [e for e in listening if isinstance(e, str) and not is_loopback_endpoint(e)]
    if open_to:
        warn(f"the ROS 2 node listens on {', '.join(open_to)}, not only on loopback: other machines may "
             f"publish into this graph and, with --allow-code, run commands in it")
    return conf


def undeclare(*declared: Any) -> None:
    """Undeclare Zenoh endpoints (publishers, subscribers, queryables, liveliness tokens), each one the
    session already dropped skipped."""
    for z in declared:
        try:
            z.undeclare()
        except Exception:  # noqa: BLE001 - the session may be closed already
            pass


class Publisher:
    """One ROS 2 publisher: a Zenoh publisher on the topic's key, its liveliness token, its sequence."""

    def __init__(self, node: RosNode, topic: str, msgtype: str, depth: int = wire.DEFAULT_DEPTH) -> None:
        import zenoh

        self.topic = "/" + topic.strip("/")
        self.msgtype = msgtype
        dds, hash_ = wire.dds_type(msgtype), wire.type_hash(msgtype)
        self.key = wire.topic_key(node.domain, topic, dds, hash_)
        self.token_key = node.endpoint_token(wire.PUBLISHER, topic, dds, hash_, depth)
        self.gid = wire.gid(self.token_key)
        # declared once and reused: Zenoh resolves the key's routes at declaration, not at every put
        self._pub = node.session.declare_publisher(self.key, congestion_control=zenoh.CongestionControl.DROP)
        self._token = node.session.liveliness().declare_token(self.token_key)
        self.sequence = 0
        self._attachment = bytearray(wire.attachment(0, 0, self.gid))
        """the 33 bytes, made once: each message writes its sequence number and time into the first 16"""
        self._node = node
        self.sender = node.sender

    def message(self, data: bytes) -> tuple[Any, bytes, bytes]:
        """One message stamped now (its sequence number and time in rmw_zenoh's attachment), for
        `Sender.send` with others of the same tick."""
        self.sequence += 1
        att = self._attachment
        wire.ATTACHMENT_HEAD.pack_into(att, 0, self.sequence, time.time_ns())
        return self._pub, data, bytes(att)

    def close(self) -> None:
        self._node.sender.flush(1.0)  # its queued messages leave before the publisher is undeclared
        undeclare(self._token, self._pub)
        self._node.forget(self)


class Subscription:
    """One ROS 2 subscription: `callback(payload bytes, attachment bytes or None)` on Zenoh's thread."""

    def __init__(self, node: RosNode, topic: str, msgtype: str,
                 callback: Callable[[bytes, bytes | None], None], depth: int = wire.DEFAULT_DEPTH) -> None:
        self.topic = "/" + topic.strip("/")
        self.msgtype = msgtype
        dds, hash_ = wire.dds_type(msgtype), wire.type_hash(msgtype)
        # any hash: a publisher of another distribution's definition still reaches us; the CDR decides
        self.key = wire.topic_key(node.domain, topic, dds, "*")
        self.token_key = node.endpoint_token(wire.SUBSCRIPTION, topic, dds, hash_, depth)

        def on_sample(sample: Any) -> None:
            att = sample.attachment
            callback(sample.payload.to_bytes(), att.to_bytes() if att is not None else None)

        self._sub = node.session.declare_subscriber(self.key, on_sample)
        self._token = node.session.liveliness().declare_token(self.token_key)
        self._node = node

    def close(self) -> None:
        undeclare(self._token, self._sub)
        self._node.forget(self)


class Sender:
    """The node's sender thread: Zenoh puts in the order they were queued, off the control loop's thread."""

    def __init__(self, limit: int = QUEUE_LIMIT) -> None:
        self._queue: queue.SimpleQueue[list[tuple[Any, bytes, bytes]] | threading.Event | None] = queue.SimpleQueue()
        self._queued = 0  # messages in the queue (an estimate across the two threads: it only bounds it)
        self._pending: list[tuple[Any, bytes, bytes]] = []  # this tick's, until `kick`
        self.limit = limit
        self.sent = 0
        self.dropped = 0
        self.failed = 0
        self._thread = threading.Thread(target=self._run, name="sotshell-ros-sender", daemon=True)
        self._thread.start()

    @property
    def ident(self) -> int | None:
        """The thread's id (`time.pthread_getcpuclockid(ident)` reads its CPU time: the benchmark does)."""
        return self._thread.ident

    def send(self, messages: list[tuple[Any, bytes, bytes]]) -> None:
        """Keep a tick's messages (`Publisher.message`) for the end of the tick (`kick`): the sender thread
        then wakes once for all of them, when the control thread has finished its tick and sleeps (woken
        sooner, it would take the interpreter's lock from the tick at each of the tick's C calls)."""
        if self._queued + len(self._pending) + len(messages) > self.limit:
            self.dropped += len(messages)
            return
        self._pending.extend(messages)

    def kick(self) -> None:
        """Hand the messages kept so far to the sender thread (the node's `after_tick`: the tick's last step)."""
        if self._pending:
            batch, self._pending = self._pending, []
            self._queued += len(batch)
            self._queue.put(batch)

    def _run(self) -> None:
        get = self._queue.get
        while (item := get()) is not None:
            if isinstance(item, threading.Event):  # a flush: everything queued before it is sent
                item.set()
                continue
            for pub, data, att in item:
                try:
                    pub.put(data, attachment=att)
                    self.sent += 1
                except Exception:  # noqa: BLE001 - a publisher undeclared with messages queued, a closed session
                    self.failed += 1
            self._queued -= len(item)

    def flush(self, timeout: float = 5.0) -> bool:
        """Wait until every message queued so far has been handed to Zenoh; False if it took over `timeout` s
        (or the thread has ended)."""
        if not self._thread.is_alive():
            return False
        self.kick()
        done = threading.Event()
        self._queue.put(done)
        return done.wait(timeout)

    def stop(self, timeout: float = 5.0) -> None:
        """Send what is queued, then end the thread."""
        if self._thread.is_alive():
            self.kick()
            self._queue.put(None)
            self._thread.join(timeout)


class RosNode:
    """A ROS 2 node (`/sotshell` by default) on a Zenoh session: publishers, subscriptions, services."""

    def __init__(self, name: str = "sotshell", namespace: str = "/", listen: list[str] | None = None,
                 connect: list[str] | None = None, warn: Callable[[str], None] = print) -> None:
        import zenoh

        self.name = name
        self.namespace = namespace
        self.domain = wire.domain_id()
        self.session = zenoh.open(_config(listen, connect, warn))
        self.zid = str(self.session.zid())
        self._ids = itertools.count(1)
        self.nid = 0
        self._node_token = self.session.liveliness().declare_token(
            wire.node_token(self.domain, self.zid, self.nid, name, namespace))
        self._endpoints: list[Any] = []
        self._lock = threading.Lock()
        self.sender = Sender()
        self.closed = False

    def endpoint_token(self, kind: str, topic: str, dds: str, hash_: str, depth: int = wire.DEFAULT_DEPTH) -> str:
        return wire.endpoint_token(self.domain, self.zid, self.nid, next(self._ids), kind, self.name, topic, dds,
                                   hash_, self.namespace, depth=depth)

    def publisher(self, topic: str, msgtype: str) -> Publisher:
        p = Publisher(self, topic, msgtype)
        with self._lock:
            self._endpoints.append(p)
        return p

    def subscription(self, topic: str, msgtype: str, callback: Callable[[bytes, bytes | None], None]) -> Subscription:
        s = Subscription(self, topic, msgtype, callback)
        with self._lock:
            self._endpoints.append(s)
        return s

    def after_tick(self, t: int) -> None:
        """The tick's last step (a session service's): what the tick published leaves now, on the sender
        thread, while the control thread sleeps until the next tick."""
        self.sender.kick()

    def add_endpoint(self, endpoint: Any) -> None:
        """Keep an endpoint made elsewhere (a service server) so that `close` undeclares it."""
        with self._lock:
            self._endpoints.append(endpoint)

    def forget(self, endpoint: Any) -> None:
        with self._lock:
            if endpoint in self._endpoints:
                self._endpoints.remove(endpoint)

    def close(self) -> None:
        """Undeclare every endpoint and the node, close the Zenoh session."""
        if self.closed:
            return
        self.closed = True
        self.sender.stop()  # what the graph published before the end still goes out
        for e in list(self._endpoints):
            e.close()
        try:
            self._node_token.undeclare()
        finally:
            self.session.close()


def node_of(pool: Pool) -> RosNode:
    """The session's node, made now (with the default configuration) if no one made it yet."""
    services = pool.session.services
    node = services.get(SERVICE_NAME)
    if node is None or node.closed:
        if node is not None:
            pool.session.remove_service(SERVICE_NAME)
        try:
            node = RosNode(warn=pool.warn)
        except ImportError as e:
            raise ArgError(f"ROS 2 topics need eclipse-zenoh, rosbags and xxhash: pip install -e '.[ros]' in a clone "
                           f"({e})") from None
        except ValueError as e:  # ROS_DOMAIN_ID, ZENOH_CONFIG_OVERRIDE
            raise ArgError(str(e)) from None
        except Exception as e:  # noqa: BLE001 - zenoh's own (a config file it refuses, an endpoint taken)
            raise ArgError(f"the ROS 2 node cannot start on Zenoh: {type(e).__name__}: {e}") from None
        pool.session.add_service(SERVICE_NAME, node)
    return node
