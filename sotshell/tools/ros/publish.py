"""RosPublish and RosJointState (dynamic_graph_bridge): signals out as ROS 2 topics over Zenoh.

    new RosPublish ros_publish
    ros_publish.add vector com /com           # an input ros_publish.com, published on /com
    plug dyn.com ros_publish.com
    ros_publish.add vector dyn.com /com       # the same in one line: the input named after the topic, plugged
    ros_publish.rate /com 0                   # every tick (default 0.05 s, the bridge's 20 Hz)
    ros_publish.list / rm com / clear

    new RosJointState js                      # /joint_states: the robot's joints by the model's names
    plug OpenHRP.state js.state
    js.rate 0.01

Types (`add TYPE ...`): double, unsigned, vector, matrix, vector3, matrixHomo, twist, and vector3_stamped,
matrixHomo_stamped, twist_stamped (messages.py names the ROS 2 message of each). The robot calls `after_tick`
once per tick: each topic whose period has passed reads its signal, makes the message (rosbags' CDR) and
keeps it, stamped, with rmw_zenoh's attachment; at the tick's end the node's sender thread puts the tick's
messages on Zenoh (node.py), while the control thread sleeps, as dynamic_graph_bridge's realtime publisher
does, so Zenoh's own cost stays off the tick. A signal that fails to compute, or a value its type cannot
carry, is skipped with one warning per topic; the control loop goes on.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ArgError, SotError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Choice, Double, Word
from ...graph.signal import Input, Signal
from . import messages as M
from .node import node_of

if TYPE_CHECKING:
    from ...graph.pool import Pool

DEFAULT_PERIOD = 0.05
"""dynamic_graph_bridge's: a topic is published at most every 50 ms."""
JOINT_STATE_PERIOD = 0.01
"""dynamic_graph_bridge's ROS_JOINT_STATE_PUBLISHER_RATE."""
_FAILURES = (ArgError, SotError, ValueError, TypeError, ArithmeticError, np.linalg.LinAlgError)


def _ros_topic(topic: str) -> str:
    clean = M.ros_name(topic)
    if clean != "/" + topic.strip("/"):
        raise ArgError(f"'{topic}' is not a ROS 2 topic name (letters, digits, '_' and '/'; a part does not start "
                       f"with a digit): '{clean}' would be")
    return clean


def _ticks(pool: Pool, seconds: float) -> int:
    """A period in ticks of the control period (0: every tick)."""
    if not seconds >= 0:
        raise ArgError(f"a period is a number of seconds >= 0, got {seconds}")
    return max(1, round(seconds / pool.session.control_period)) if seconds > 0 else 1


class _Topic:
    """One published signal: its input, its kind, its publisher and its period (ticks)."""

    __slots__ = ("signal", "kind", "encode", "publisher", "every", "next_t", "warned", "seconds")

    def __init__(self, signal: Input, kind: M.Kind, publisher: Any, every: int, seconds: float) -> None:
        self.signal = signal
        self.kind = kind
        self.encode = M.Encoder(kind)
        self.publisher = publisher
        self.every = every
        self.seconds = seconds
        self.next_t = -1
        self.warned = False


class RosPublish(Entity):
    """Signals published as ROS 2 topics over Zenoh (rmw_zenoh's wire format): `add TYPE SIGNAL TOPIC`."""

    class_name = "RosPublish"
    doc = "publish signals as ROS 2 topics over Zenoh: add TYPE SIGNAL TOPIC [PERIOD], rate, rm, clear, list"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.topics: dict[str, _Topic] = {}  # by signal name
        self.published = 0

    # -- the tick -----------------------------------------------------------------------------------------
    def after_tick(self, t: int) -> None:
        """Publish every topic whose period has passed (its signal computed at t)."""
        now = None
        out: list[tuple[Any, bytes, bytes]] = []
        for tp in self.topics.values():
            if t < tp.next_t:
                continue
            tp.next_t = t + tp.every
            try:
                v = tp.signal(t)
                if now is None:
                    now = time.time_ns()
                data = tp.encode(v, now)
            except _FAILURES as e:
                if not tp.warned:
                    tp.warned = True
                    self.pool.warn(f"{self.name}: {tp.signal.fullname} is not published on "
                                   f"{tp.publisher.topic}: {e}")
                continue
            out.append(tp.publisher.message(data))
        if out:  # one item for the tick's messages: the sender thread wakes once
            tp.publisher.sender.send(out)
            self.published += len(out)

    # -- commands ----------------------------------------------------------------------------------------
    @command("add", Arg("type", Choice(*M.KINDS)),
             Arg("signal", Word(), help="the input to make, or ENTITY.SIGNAL to publish (the input is then "
                                        "named after the topic and plugged)"),
             Arg("topic", Word()), Arg("period", Double(), default=DEFAULT_PERIOD,
                                       help="seconds between messages (0: every tick)"),
             help="Publish a signal on a ROS 2 topic (an input of this entity, published every PERIOD s).")
    def add(self, kind_name: str, signal: str, topic: str, period: float = DEFAULT_PERIOD) -> None:
        kind = M.KINDS[kind_name]
        topic = _ros_topic(topic)
        every = _ticks(self.pool, period)
        source: Signal | None = None
        name = signal
        if "." in signal:
            source = self.pool.signal(signal)
            name = topic.strip("/").replace("/", "_")
            if not kind.stype.accepts(source.stype):
                raise ArgError(f"{source.fullname} is a {source.stype.name} signal, a {kind_name} topic needs a "
                               f"{kind.stype.name}")
        if any(tp.publisher.topic == topic for tp in self.topics.values()):
            raise ArgError(f"{self.name} publishes on {topic} already")
        if name in self.signals:
            raise ArgError(f"{self.name} has a signal '{name}' already; 'rm {name}' first or choose another name")
        publisher = node_of(self.pool).publisher(topic, kind.msgtype)  # before the graph changes: may fail
        sig = self.add_input(name, kind.stype, doc=f"published on {topic} ({kind.msgtype})")
        if source is not None:
            sig.plug(source)
        self.topics[name] = _Topic(sig, kind, publisher, every, period)

    @command("rate", Arg("topic", Word(), help="the topic or the signal"), Arg("period", Double()),
             help="Publish a topic every PERIOD seconds (0: every tick).")
    def rate(self, which: str, period: float) -> None:
        tp = self._topic(which)
        tp.every = _ticks(self.pool, period)
        tp.seconds = period
        tp.next_t = -1

    @command("rm", Arg("signal", Word(), help="the signal or the topic"), help="Stop publishing a signal.")
    def rm(self, which: str) -> None:
        tp = self._topic(which)
        del self.topics[tp.signal.name]
        tp.publisher.close()
        self.remove_signal(tp.signal.name)

    @command("clear", help="Stop publishing every signal.")
    def clear(self) -> None:
        for name in list(self.topics):
            self.rm(name)

    @command("list", help="The published signals: signal, type, topic, period.")
    def list_topics(self) -> str:
        return "\n".join(f"{name} {tp.kind.name} {tp.publisher.topic} {tp.seconds:g}"
                         for name, tp in self.topics.items())

    def _topic(self, which: str) -> _Topic:
        tp = self.topics.get(which) or next((x for x in self.topics.values() if x.publisher.topic == which), None)
        if tp is None:
            known = ", ".join(f"{n} ({x.publisher.topic})" for n, x in self.topics.items()) or "none"
            raise ArgError(f"{self.name} publishes no signal or topic '{which}' (it publishes: {known})")
        return tp

    def on_destroy(self) -> None:
        for tp in self.topics.values():
            tp.publisher.close()
        self.topics.clear()

    def summary(self) -> dict[str, Any] | None:
        return {"published": self.published, "topics": {tp.publisher.topic: tp.kind.msgtype
                                                        for tp in self.topics.values()}}


class RosJointState(Entity):
    """The robot's joints on /joint_states (sensor_msgs/msg/JointState, the model's joint names)."""

    class_name = "RosJointState"
    doc = "publish the robot's state on /joint_states (sensor_msgs/msg/JointState with the model's joint names)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.state = self.add_input("state", types.VECTOR, doc="xyz, roll-pitch-yaw, joints (OpenHRP.state)")
        self.velocity = self.add_input("velocity", types.VECTOR, default=np.zeros(0),
                                       doc="optional: the velocities, same layout (OpenHRP.velocity)")
        self.topic = "/joint_states"
        self.seconds = JOINT_STATE_PERIOD
        self.every = _ticks(pool, JOINT_STATE_PERIOD)
        self._next_t = -1
        self._publisher: Any = None  # made at the first tick (the node starts with the first one that needs it)
        self._names: list[str] | None = None
        self._encode: M.Encoder | None = None
        self._warned = False
        self.published = 0

    def _joint_names(self) -> list[str]:
        if self._names is None:
            src = self.state.source
            robot = getattr(src.entity, "robot", None) if src is not None else None
            if robot is None:
                from ...robots.dynamic import robot_of

                robot = robot_of(self.pool)
            self._names = list(robot.actuated_joint_names)
        return self._names

    def after_tick(self, t: int) -> None:
        if t < self._next_t:
            return
        self._next_t = t + self.every
        try:
            q = self.state(t)
            names = self._joint_names()
            n = len(names)
            if q.shape[0] != 6 + n:
                raise ValueError(f"the state has {q.shape[0]} numbers, the model's joints 6 + {n}")
            dq = self.velocity(t)
            if dq.shape[0] == 6 + n:
                data = M.serialize(M.joint_state(time.time_ns(), names, q[6:], dq[6:]))
            else:  # the positions alone: written into the bytes of the last message
                if self._encode is None:
                    self._encode = M.joint_state_encoder(names)
                data = self._encode(q[6:], time.time_ns())
            if self._publisher is None:
                self._publisher = node_of(self.pool).publisher(self.topic, "sensor_msgs/msg/JointState")
        except _FAILURES as e:
            if not self._warned:
                self._warned = True
                self.pool.warn(f"{self.name}: the joint state is not published on {self.topic}: {e}")
            return
        self._publisher.sender.send([self._publisher.message(data)])  # leaves at the tick's end
        self.published += 1

    @command("topic", Arg("topic", Word()), help="Publish on another topic (default /joint_states).")
    def set_topic(self, topic: str) -> None:
        topic = _ros_topic(topic)
        if self._publisher is not None:
            self._publisher.close()
            self._publisher = None
        self.topic = topic

    @command("rate", Arg("period", Double()), help="Publish every PERIOD seconds (default 0.01; 0: every tick).")
    def rate(self, period: float) -> None:
        self.every = _ticks(self.pool, period)
        self.seconds = period
        self._next_t = -1

    def on_destroy(self) -> None:
        if self._publisher is not None:
            self._publisher.close()
            self._publisher = None

    def summary(self) -> dict[str, Any] | None:
        return {"published": self.published, "topic": self.topic}
