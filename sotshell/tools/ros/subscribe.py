"""RosSubscribe (dynamic_graph_bridge): ROS 2 topics over Zenoh into the graph, as output signals.

    new RosSubscribe ros_subscribe
    ros_subscribe.add twist cmd_vel /cmd_vel     # an output ros_subscribe.cmd_vel: the last Twist received
    plug ros_subscribe.cmd_vel sel.in
    ros_subscribe.list / rm cmd_vel / clear

Before its first message a signal holds the type's zero (a double 0, a vector3 or twist zeros, a matrixHomo
the identity, a vector or matrix empty). Zenoh's thread only keeps the last sample's bytes; the signal, which
is recomputed at every tick, decodes a new sample when it reads it. A command that arrives between two ticks
is therefore in the graph at the next tick, decoded once. A sample that does not decode as the topic's type
(or whose value the type refuses) is dropped with one warning per topic; the signal keeps its last value.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ArgError
from ...graph import Arg, Entity, command
from ...graph.commands import Choice, Word
from ...graph.signal import Output
from . import messages as M
from .node import node_of
from .publish import _ros_topic

if TYPE_CHECKING:
    from ...graph.pool import Pool

_ZEROS: dict[str, Any] = {"double": 0.0, "unsigned": 0, "vector": np.zeros(0), "matrix": np.zeros((0, 0)),
                          "vector3": np.zeros(3), "matrixHomo": np.eye(4), "twist": np.zeros(6)}


def _zero(kind_name: str) -> Any:
    z = _ZEROS[kind_name.removesuffix("_stamped")]
    return z.copy() if isinstance(z, np.ndarray) else z


class _Received:
    """One subscribed topic: the last sample's bytes (written by Zenoh's thread), its decoded value."""

    __slots__ = ("signal", "kind", "subscription", "raw", "raw_arrival", "raw_tick", "value", "taken", "arrival",
                 "arrival_tick", "decoded_tick", "count", "warned", "pool")

    def __init__(self, kind: M.Kind, zero: Any, pool: Pool) -> None:
        self.pool = pool
        self.signal: Output | None = None
        self.kind = kind
        self.subscription: Any = None
        self.raw: bytes | None = None  # a new sample not yet decoded (one reference: swapped atomically)
        self.raw_arrival = 0.0
        self.raw_tick = 0
        self.value = zero
        self.taken = 0  # samples decoded
        self.arrival = 0.0  # perf_counter() of the decoded sample's arrival
        self.arrival_tick = 0  # the graph's time when it arrived (the last tick done then)
        self.decoded_tick = 0  # the tick that read it: arrival_tick + 1 while the robot runs
        self.count = 0  # samples received
        self.warned = False

    def on_sample(self, payload: bytes, attachment: bytes | None) -> None:
        """Zenoh's thread: keep the sample (a later one replaces one not yet read)."""
        self.raw_arrival = time.perf_counter()
        self.raw_tick = self.pool.time
        self.raw = payload
        self.count += 1


class RosSubscribe(Entity):
    """ROS 2 topics over Zenoh as output signals: `add TYPE SIGNAL TOPIC` (the last message received)."""

    class_name = "RosSubscribe"
    doc = "ROS 2 topics over Zenoh into output signals: add TYPE SIGNAL TOPIC, rm, clear, list"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.topics: dict[str, _Received] = {}

    def _read(self, rec: _Received, t: int) -> Any:
        raw = rec.raw
        if raw is not None:
            rec.raw = None
            arrival, tick = rec.raw_arrival, rec.raw_tick
            try:
                value = rec.signal.stype.check(rec.kind.to_value(M.deserialize(raw, rec.kind.msgtype)))
            except Exception as e:  # noqa: BLE001 - whatever a peer sent, the control loop goes on
                if not rec.warned:
                    rec.warned = True
                    self.pool.warn(f"{self.name}: a message on {rec.subscription.topic} is not a "
                                   f"{rec.kind.msgtype} the signal takes ({type(e).__name__}: {e}); dropped")
                return rec.value
            rec.value = value
            rec.taken += 1
            rec.arrival, rec.arrival_tick, rec.decoded_tick = arrival, tick, t
        return rec.value

    @command("add", Arg("type", Choice(*M.KINDS)), Arg("signal", Word(), help="the output to make"),
             Arg("topic", Word()), help="Subscribe to a ROS 2 topic: the output SIGNAL holds its last message.")
    def add(self, kind_name: str, name: str, topic: str) -> None:
        kind = M.KINDS[kind_name]
        topic = _ros_topic(topic)
        if name in self.signals:
            raise ArgError(f"{self.name} has a signal '{name}' already; 'rm {name}' first or choose another name")
        if any(r.subscription.topic == topic for r in self.topics.values()):
            raise ArgError(f"{self.name} subscribes to {topic} already")
        rec = _Received(kind, _zero(kind_name), self.pool)
        rec.subscription = node_of(self.pool).subscription(topic, kind.msgtype, rec.on_sample)
        rec.signal = self.add_output(name, kind.stype, lambda t, r=rec: self._read(r, t), always=True,
                                     doc=f"the last {kind.msgtype} received on {topic}")
        self.topics[name] = rec

    @command("rm", Arg("signal", Word(), help="the signal or the topic"), help="Stop subscribing to a topic.")
    def rm(self, which: str) -> None:
        rec = self._topic(which)
        del self.topics[rec.signal.name]
        rec.subscription.close()
        self.remove_signal(rec.signal.name)

    @command("clear", help="Stop subscribing to every topic.")
    def clear(self) -> None:
        for name in list(self.topics):
            self.rm(name)

    @command("list", help="The subscribed topics: signal, type, topic, messages received.")
    def list_topics(self) -> str:
        return "\n".join(f"{name} {r.kind.name} {r.subscription.topic} {r.count}" for name, r in self.topics.items())

    def _topic(self, which: str) -> _Received:
        rec = self.topics.get(which) or next((r for r in self.topics.values() if r.subscription.topic == which),
                                             None)
        if rec is None:
            known = ", ".join(f"{n} ({r.subscription.topic})" for n, r in self.topics.items()) or "none"
            raise ArgError(f"{self.name} has no signal or topic '{which}' (it subscribes to: {known})")
        return rec

    def on_destroy(self) -> None:
        for rec in self.topics.values():
            rec.subscription.close()
        self.topics.clear()

    def summary(self) -> dict[str, Any] | None:
        return {"received": {r.subscription.topic: r.count for r in self.topics.values()}}
