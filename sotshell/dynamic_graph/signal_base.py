"""`SignalBase`: dynamic-graph-python's signal object, on a sotshell signal.

    robot.dynamic.com.recompute(0)
    taskCom.featureDes.errorIN.value = robot.dynamic.com.value
    sot.control.value, sot.control.time, feature.position.unplug()

`.value` reads the signal as the shell prints it (recomputed at the robot's clock from what changed since,
a numpy array or a float, the caller's copy); `.value = x` sets it as `set` does (a tuple, a list or a
numpy array; an input then holds a constant, an output becomes constant). Errors are located SotErrors at
the Python line.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..graph import types
from ..graph.signal import Input, Output, Signal
from ..language import literals as lit
from . import _runtime as R
from .flags import Flags


class SignalBase:
    """A signal of an entity, seen from Python."""

    __slots__ = ("obj",)

    def __init__(self, signal: Signal) -> None:
        object.__setattr__(self, "obj", signal)

    def __setattr__(self, name: str, value: Any) -> None:
        if name == "value":
            self._set(value)
        elif name == "time":  # dynamic-graph-python allowed it; here the time is the last computation's
            raise R.located(ValueError(f"{self.obj.fullname}.time is the time of its last computation: the "
                                       f"robot's clock moves it (recompute(t) to compute it at t)"))
        else:
            raise AttributeError(f"signal {self.obj.fullname} has no attribute {name!r} to set")

    # -- identity ------------------------------------------------------------------------------------------
    @property
    def name(self) -> str:
        """The full name dynamic-graph gives: `Class(entity)::input(type)::name`."""
        return self.getName()

    @property
    def fullname(self) -> str:
        return self.obj.fullname

    def getName(self) -> str:
        s = self.obj
        kind = "input" if s.is_input else "output"
        return f"{s.entity.class_name}({s.entity.name})::{kind}({s.stype.name})::{s.name}"

    def getClassName(self) -> str:
        return self.obj.stype.name

    def __str__(self) -> str:
        s = self.obj
        kind = "Cst" if s.is_input and s.source is None else ("Ptr" if s.is_input else "Fun")
        return f"{self.getName()} (Type {kind})"

    def __repr__(self) -> str:
        return f"<SignalBase {self.getName()}>"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, SignalBase) and other.obj is self.obj

    def __hash__(self) -> int:
        return id(self.obj)

    # -- time and value ------------------------------------------------------------------------------------
    @property
    def time(self) -> int:
        """The time of the signal's last evaluation (-1: never)."""
        return int(self.obj.time)

    @property
    def value(self) -> Any:
        """The value now (a float, an int, a bool, a numpy array: the caller's copy)."""
        it = R.session()
        return R.run(self.obj.fullname, lambda: _copy(it.read(self.obj)))

    def _set(self, value: Any) -> None:
        it = R.session()
        sig = self.obj
        if isinstance(value, SignalBase):
            value = value.obj.refresh(it.pool.time)
        value = R.graph_value(value)  # an Entity (registered by `entity`, above this module): its sotshell entity

        def do() -> None:
            v = value
            if sig.stype is types.FLAGS and not isinstance(v, lit.Flags):
                v = Flags(v)  # a string as sot-core 4 reads it: its first character is row 0
            elif sig.stype is types.ENTITY and isinstance(v, str):
                v = types.ENTITY.parse(v, it.pool)  # an entity by its name (2011's `feature.sdes.value = name`)
            if isinstance(sig, Input):
                sig.set_value(sig.stype.copy(v) if isinstance(v, np.ndarray) else v, it.pool.time)
            else:
                assert isinstance(sig, Output)
                sig.set_constant(sig.stype.check(v), it.pool.time)

        R.run(f"set {sig.fullname}", do)

    def recompute(self, time: int) -> None:
        """Compute the signal at `time`. A time after the robot's clock is read at the clock (sotshell
        signals keep no future: a value computed ahead would ignore its inputs until the robot got
        there), said once."""
        it = R.session()
        t = int(time)
        if t > it.pool.time and any(e.kind == "device" for e in it.pool.entities.values()):
            R.note_once("recompute-ahead", f"{self.obj.fullname}.recompute({t}): after the robot's clock "
                        f"({it.pool.time}); computed at the clock")
            t = it.pool.time
        R.run(self.obj.fullname, lambda: it.read(self.obj, t))

    # -- plugging ------------------------------------------------------------------------------------------
    def unplug(self) -> None:
        sig = self.obj
        if not isinstance(sig, Input):
            raise R.located(ValueError(f"{sig.fullname} is an output signal: only an input is unplugged"))
        R.run(f"unplug {sig.fullname}", sig.unplug)

    def isPlugged(self) -> bool:
        return isinstance(self.obj, Input) and self.obj.source is not None

    def getPlugged(self) -> SignalBase | None:
        src = self.obj.source
        return SignalBase(src) if src is not None else None

    def displayDependencies(self, depth: int = 1) -> None:
        deps = self.obj.dependencies() if not self.obj.is_input else (
            (self.obj.source,) if self.obj.source is not None else ())
        R.session().session.emit(f"{self.obj.fullname} <- " + ", ".join(d.fullname for d in deps))


def _copy(v: Any) -> Any:
    if isinstance(v, np.ndarray):
        return np.array(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    from ..graph.entity import Entity as SotEntity

    if isinstance(v, SotEntity):  # an entity signal (a feature's sdes): its Python object (`classes.wrap`)
        return R.wrap_entity(v)
    return v


def stringToTuple(vector: str) -> tuple[float, ...]:
    """`[3](1,2,3)` -> (1.0, 2.0, 3.0), as dynamic-graph-python's helper."""
    from ..language import literals as lit

    return tuple(float(x) for x in lit.parse_vector(vector))


def tupleToString(vector: Any) -> str:
    from ..language import literals as lit

    return lit.format_vector(np.asarray(vector, dtype=float))


R.register_word(SignalBase, lambda s: s.fullname)  # a signal passed to a command: its full name


class CommandSignal(SignalBase):
    """A signal that shares its name with a command of sotshell's entity (TaskJointLimits' and
    TaskInequality's `selec`: the signal of the originals, and sotshell's command that sets it from a range
    of joints): the signal, as in the originals (`task.selec.value = '110'`), that runs the command when
    called (`task.selec('6:38')`)."""

    __slots__ = ("command",)

    def __init__(self, signal: Signal, command: Any) -> None:
        super().__init__(signal)
        object.__setattr__(self, "command", command)

    def __call__(self, *args: Any) -> Any:
        return self.command(*args)
