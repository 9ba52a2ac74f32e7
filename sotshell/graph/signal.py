"""Time-stamped signals: outputs computed lazily from their dependencies, inputs fed by one source.

A pull `sig(t)` is the hot path of every control tick: when `t` is not later than the last evaluation it is
one comparison; otherwise the dependencies are pulled first and the value is recomputed only if one of
them changed since (a global version counter says so), so no value is computed twice for the same time.

The pulled output walks its plan: the outputs it depends on, transitively, in dependency order (itself
last), each brought up to date in one loop instead of a recursion of calls. A plan is kept until the wiring
changes anywhere (a plug, an unplug, a plugged input set to a constant, an entity's new dependencies).

Every read goes through the plan. A tick's pull `sig(t)` trusts a value already computed at t; a user's read
`sig.refresh(t)` (printing a signal, `compute`, `Interpreter.value`) also sees what changed at the same time
(a `set` between two ticks), and costs one comparison when nothing anywhere changed since its last read (a
global count of changes made outside the pulls: sets, plugs, publications, invalidations). A plug that would
close a loop is refused; a loop made otherwise (an entity's own dependencies) is reported by the pull that
finds it, naming the signals.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import ArgError
from .types import SignalType

if TYPE_CHECKING:
    from .entity import Entity

_versions = itertools.count(1)
_wiring = [0]  # bumped at every change of a dependency edge: the plans made before are stale
_changes = [0]  # bumped at every change made outside a pull: a user's read is current while it stays
#: `CHANGES[0]`, the count of changes made outside the pulls (sets, plugs, publications, invalidations):
#: a value read at time t stays the value at t while it is the same (read it, never write it)
CHANGES = _changes
#: `WIRING[0]`, the count of changes of dependency edges (plugs, new dependencies, outputs set to constants): what
#: was derived from the graph's shape (a plan, a compiled stack) holds while it is the same (read it only)
WIRING = _wiring


def wiring_changed() -> None:
    """A dependency edge changed: every output makes its plan again at its next pull."""
    _wiring[0] += 1
    _changes[0] += 1


class SignalError(ArgError):
    """A signal that cannot give a value (unplugged input, failed computation)."""


class EntityBug(Exception):
    """A computation raised what only a bug raises (KeyError, IndexError, TypeError, AttributeError): not a
    user's mistake. Carries the signal whose computation failed and the original exception."""

    def __init__(self, signal: Signal, error: BaseException) -> None:
        super().__init__(f"internal error in entity '{signal.entity.name}' ({signal.entity.class_name}), "
                         f"computing {signal.fullname}: {type(error).__name__}: {error}")
        self.signal = signal
        self.error = error


class Signal:
    """A named, typed value of an entity with the time of its last evaluation."""

    __slots__ = ("name", "entity", "stype", "value", "time", "version", "doc", "readers")
    is_input = False
    source: Signal | None = None  # only inputs have one

    def __init__(self, name: str, entity: Entity, stype: SignalType, doc: str = "") -> None:
        self.name = name
        self.entity = entity
        self.stype = stype
        self.value: Any = None
        self.time = -1
        self.version = 0
        self.doc = doc
        self.readers: list[Input] = []  # the inputs plugged into this signal

    @property
    def fullname(self) -> str:
        return f"{self.entity.name}.{self.name}"

    def __call__(self, t: int) -> Any:
        raise NotImplementedError

    def refresh(self, t: int) -> Any:
        """The value at time t, recomputed even at the same time if a dependency changed (user reads)."""
        return self(t)

    def dependencies(self) -> Sequence[Signal]:
        return ()

    def kind(self) -> str:
        return "in" if self.is_input else "out"

    def describe(self) -> str:
        return f"{self.fullname} ({self.kind()}, {self.stype.name})"

    def __repr__(self) -> str:
        return f"<{self.describe()}>"


class Output(Signal):
    """An output: `fn(t)` computes the value from the entity's inputs (declared in `deps`)."""

    __slots__ = ("_func", "deps", "always", "_seen", "_constant", "_plan", "_plan_wiring", "_read_mark", "watchers",
                 "pure")

    def __init__(self, name: str, entity: Entity, stype: SignalType, fn: Callable[[int], Any] | None,
                 deps: Sequence[Signal] = (), always: bool = False, doc: str = "") -> None:
        super().__init__(name, entity, stype, doc)
        self._func = fn
        self.deps: tuple[Signal, ...] = tuple(deps)
        self.always = always
        #: its value is a cheap function of its dependencies alone, with no effect (an op-point of a kinematics
        #: pass): a compiled reader may call its function where it reads it instead of pulling it (it then stays
        #: as it was until someone pulls it)
        self.pure = False
        self._seen = -1
        self._constant = False
        self._plan: tuple[tuple[Output, Callable[[int], Any] | None, tuple[tuple[Signal, Output], ...],
                                tuple[Signal, ...], tuple[Signal, ...]], ...] = ()
        self._plan_wiring = -1
        self._read_mark = -1
        #: outputs computed from what this one reads by a path that skips it (a compiled stack reads a feature's
        #: inputs, not its outputs): invalidated with it
        self.watchers: list[Output] = []

    def __call__(self, t: int) -> Any:
        """The value at time t, as a tick pulls it: a value computed at t (or later) is trusted."""
        if t <= self.time:
            return self.value
        self._walk(t, False)
        return self.value

    def refresh(self, t: int) -> Any:
        """The value at time t, as a user reads it: what changed at t since the last computation (a `set`
        between two ticks) is seen too. One comparison when nothing changed anywhere since the last read at
        t; at an earlier time than the signal's own, the value it has (signals keep no history)."""
        if t < self.time or (t == self.time and self._read_mark == _changes[0]):
            return self.value
        self._walk(t, True)
        self._read_mark = _changes[0]
        return self.value

    def _walk(self, t: int, recheck: bool) -> None:
        """Bring each output of the plan up to time t, dependencies first (the one pull path). `recheck`: an
        output already at time t is checked again against its dependencies (a user's read)."""
        if self._plan_wiring != _wiring[0]:
            self._make_plan()
        native = _native[0]
        if native is not None:  # (the same loop in C: pull_walk.c; the errors mapped here as below)
            if native is _UNLOADED:
                native = _load_native()
            if native is not None:
                try:
                    missing = native.walk(self._plan, t, recheck)
                except (KeyError, IndexError, TypeError, AttributeError) as e:
                    raise EntityBug(getattr(e, "_sot_walk_failed", None) or native.failed(), e) from e
                except BaseException as e:
                    _blame(e, getattr(e, "_sot_walk_failed", None) or native.failed())
                    raise
                if missing:
                    o = native.failed()
                    err = SignalError(f"output signal '{o.fullname}' has no value yet")
                    _blame(err, o)
                    raise err
                return
        # Each output of the plan, dependencies first: the hot path of every tick. An output dependency is
        # earlier in the plan, so already at time t. The inputs that held a constant when the plan was made
        # are only compared, and only if nothing else changed (a constant input is the same until a `set`,
        # which gives it a new version).
        for o, fn, fed, pulled, constants in self._plan:
            if t <= o.time and (t < o.time or not recheck):
                continue
            old = o.time
            o.time = t
            seen = o._seen
            changed = (o.always and t > old) or seen < 0
            try:
                # inputs plugged into an output (the usual dependency): Input.__call__ inlined; an output is
                # current up to its time, so only one older than t is pulled
                for d, src in fed:
                    d.value = src.value if t <= src.time else src(t)
                    v = src.version
                    if v > d.version:
                        d.version = v
                    else:
                        v = d.version  # (never below its own: a plug is a change)
                    if v > seen:
                        changed = True
                for d in pulled:
                    src = d.source
                    if src is not None:  # an input plugged into an input: its own source may be newer
                        d.value = src(t)
                        if src.version > d.version:
                            d.version = src.version
                    elif d.is_input:  # an input without a value when the plan was made: it raises if still so
                        d(t)
                    elif t > d.time:  # an output outside the plan (its wiring changed during this pull)
                        d(t)
                    if d.version > seen:
                        changed = True
                if not changed:
                    for d in constants:
                        if d.version > seen:
                            changed = True
                            break
                if changed and fn is not None:
                    o.value = fn(t)
                    o.version = o._seen = next(_versions)
                elif o.value is None and o._fn is None:
                    raise SignalError(f"output signal '{o.fullname}' has no value yet")
            except (KeyError, IndexError, TypeError, AttributeError) as e:
                o.time = old
                raise EntityBug(o, e) from e
            except BaseException as e:
                o.time = old
                _blame(e, o)
                raise

    def _make_plan(self) -> None:
        """The outputs this one depends on through plugged inputs and output dependencies, each after
        its own dependencies, this one last. Raises SignalError naming the signals of a loop."""
        order: list[Output] = []
        seen: set[int] = set()
        path: list[Signal] = []  # the outputs being expanded: the current path of the depth-first walk
        on_path: set[int] = set()
        stack: list[tuple[Signal, bool]] = [(self, False)]
        while stack:  # iterative post-order (a long chain would exceed Python's recursion limit)
            sig, expanded = stack.pop()
            if expanded:
                order.append(sig)  # type: ignore[arg-type]
                path.pop()
                on_path.discard(id(sig))
                continue
            if id(sig) in seen:
                if id(sig) in on_path:  # reached again from its own dependencies
                    loop = path[[id(s) for s in path].index(id(sig)):] + [sig]
                    raise SignalError("signals form a loop: " + " -> ".join(s.fullname for s in loop))
                continue
            seen.add(id(sig))
            if sig.is_input:
                if sig.source is not None:
                    stack.append((sig.source, False))
                continue
            stack.append((sig, True))
            path.append(sig)
            on_path.add(id(sig))
            for d in reversed(sig.deps):  # type: ignore[attr-defined]
                if id(d) not in seen or id(d) in on_path:
                    stack.append((d, False))
        self._plan = tuple(_plan_entry(o) for o in order)
        self._plan_wiring = _wiring[0]

    @property
    def _fn(self) -> Callable[[int], Any] | None:
        """The function that computes the value (None: the entity publishes it)."""
        return self._func

    @_fn.setter
    def _fn(self, fn: Callable[[int], Any] | None) -> None:
        # the plans hold the function: a new one (an entity that swaps its computation) makes them again
        self._func = fn
        wiring_changed()

    @property
    def is_constant(self) -> bool:
        """Whether `set` (or `freeze`) gave this output a constant: its function is no longer called."""
        return self._constant

    def set_deps(self, deps: Sequence[Signal]) -> None:
        """New dependencies (a task gained a feature, a stack changed): recompute at the next pull."""
        self.deps = tuple(deps)
        wiring_changed()
        self.invalidate()

    def invalidate(self) -> None:
        """The entity changed something the value depends on: recompute at the next pull, even at the same time
        (and so do its `watchers`)."""
        self._seen = -1
        _changes[0] += 1
        for w in self.watchers:
            w.invalidate()

    def set_constant(self, value: Any, t: int) -> None:
        """`set` on an output: from now on it holds this value."""
        self._constant = True
        self.value = value
        self.time = t
        self.version = self._seen = next(_versions)
        wiring_changed()  # (the plans that hold its function make themselves again)
        self.entity.output_set(self)

    def publish(self, value: Any, t: int) -> None:
        """The entity writes a value it measured itself (a device's state each tick)."""
        self.value = value
        self.time = t
        self.version = self._seen = next(_versions)
        _changes[0] += 1

    def dependencies(self) -> Sequence[Signal]:
        return self.deps

    def noted(self) -> tuple[bool, Any, tuple[Signal, ...]]:
        """What a command can change of this output (its constant, its dependencies), for `restore`."""
        return self._constant, self.value, self.deps

    def restore(self, noted: tuple[bool, Any, tuple[Signal, ...]]) -> None:
        """Put back what `noted` returned (a rolled-back command): the dependencies through `set_deps`, the
        value only where it is a constant or one the entity publishes (a computed one is recomputed)."""
        const, value, deps = noted
        published = const or self._fn is None  # a constant, or a value the entity publishes (a robot's state)
        if self._constant == const and self.deps == deps and not (published and self.value is not value):
            return
        self._constant = const
        if published:
            self.value = value
        self.set_deps(deps)


def invalidate_all(outputs: Sequence[Output]) -> None:
    """`invalidate` each output and forget its time (a device's measurements after its physics: the next pull
    computes them again, even at the same time), in one pass: a tick does it for a dozen signals."""
    for o in outputs:
        o._seen = -1
        o.time = -1
        if o.watchers:
            for w in o.watchers:
                w.invalidate()
    _changes[0] += 1


class Input(Signal):
    """An input: reads its one source (an output plugged into it) or a constant given by `set`."""

    __slots__ = ("source", "_has_value", "on_change", "validator", "default", "fallback", "_fb_time")
    is_input = True

    def __init__(self, name: str, entity: Entity, stype: SignalType, default: Any = None,
                 validator: Callable[[Any], Any] | None = None, doc: str = "",
                 fallback: Callable[[int], Any] | None = None) -> None:
        """`fallback(t)`: what the input reads while nothing is plugged into it and no value is set (computed
        once per time: `RobotSimu.zmp` reads the ZMP of its own motion); with one, `default` is only what the
        input shows before its first read, not a value it holds."""
        super().__init__(name, entity, stype, doc)
        self.source: Signal | None = None
        self._has_value = default is not None and fallback is None
        self.value = default
        self.default = default if fallback is None else None
        if default is not None:
            self.version = next(_versions)
        self.on_change: Callable[[Input], None] | None = None
        self.validator = validator
        self.fallback = fallback
        self._fb_time = -1

    def __call__(self, t: int) -> Any:
        src = self.source
        if src is not None:
            v = self.value = src(t)  # kept: an entity may read `.value` right after its dependencies are pulled
            if src.version > self.version:  # an input's version never goes back: a new plug is a change
                self.version = src.version
            return v
        if self._has_value:
            return self.value
        if self.fallback is not None:
            if t != self._fb_time:
                self.value = self.fallback(t)
                self._fb_time = t
                self.version = next(_versions)
            return self.value
        raise SignalError(f"input signal '{self.fullname}' is not plugged and has no value "
                          f"(plug a source into it or set it)")

    def refresh(self, t: int) -> Any:
        src = self.source
        if src is not None:
            v = self.value = src.refresh(t)
            if src.version > self.version:
                self.version = src.version
            return v
        return self(t)

    @property
    def is_set(self) -> bool:
        return self.source is not None or self._has_value

    def check(self, value: Any) -> Any:
        """Type (and size, where the entity says) check of a value before it is accepted."""
        value = self.stype.check(value)
        if self.validator is not None:
            value = self.validator(value)
        return value

    def set_value(self, value: Any, t: int) -> None:
        """`set`: a constant (checked first, so a bad value leaves the input as it was)."""
        value = self.check(value)
        old = self._state()
        if self.source is not None:
            self._detach()
            wiring_changed()
        self.value = value
        self._has_value = True
        self.time = t
        self.version = next(_versions)
        _changes[0] += 1
        self._changed(old)

    def plug(self, source: Signal) -> None:
        if not self.stype.accepts(source.stype):
            raise SignalError(f"cannot plug {source.describe()} into {self.describe()}: types differ")
        if _reaches(source, self):
            raise SignalError(f"plugging {source.fullname} into {self.fullname} would make a dependency loop")
        old = self._state()
        self._attach(source)
        wiring_changed()
        self.version = next(_versions)
        self._changed(old)

    def unplug(self) -> None:
        """Remove the source; the input falls back to its default value, if it has one."""
        old = self._state()
        self._detach()
        wiring_changed()
        self.value = self.default
        self._has_value = self.default is not None
        self.version = next(_versions)
        self._changed(old)

    def _state(self) -> tuple[Signal | None, Any, bool]:
        return self.source, self.value, self._has_value

    def noted(self) -> tuple[Signal | None, Any, bool]:
        """What a command can change of this input (its source or its constant), for `restore`."""
        return self._state()

    def restore(self, noted: tuple[Signal | None, Any, bool]) -> None:
        """Put back what `noted` returned (a rolled-back command) through the plug's own bookkeeping: the
        source's list of readers is right again, and the input counts as changed. The entity is not told
        (`on_change`): it is put back as a whole (`Pool.transaction`)."""
        source, value, has = noted
        if self.source is source and self.value is value and self._has_value == has:
            return
        if self.source is not source:
            self._attach(source)
            wiring_changed()
        self.value, self._has_value = value, has
        self.version = next(_versions)
        _changes[0] += 1

    def _changed(self, old: tuple[Signal | None, Any, bool]) -> None:
        """Tell the entity (`on_change`); if it refuses the change (raises), the input is put back as it was
        (and the entity told again), so that a failed command leaves the graph unchanged."""
        if self.on_change is None:
            return
        try:
            self.on_change(self)
        except BaseException:
            source, self.value, self._has_value = old
            self._attach(source)
            wiring_changed()
            self.version = next(_versions)
            try:
                self.on_change(self)
            except Exception:  # noqa: BLE001 - the old state was accepted before; the first error is the one
                pass
            raise

    def _attach(self, source: Signal | None) -> None:
        """`source` feeds this input from now on (None: nothing does); its list of readers says so."""
        self._detach()
        if source is not None:
            self.source = source
            source.readers.append(self)

    def _detach(self) -> None:
        src = self.source
        if src is not None:
            self.source = None
            if self in src.readers:
                src.readers.remove(self)

    def dependencies(self) -> Sequence[Signal]:
        return (self.source,) if self.source is not None else ()


_UNLOADED = object()
_native: list[Any] = [_UNLOADED]
"""The pull loop compiled (`pull_walk.c` built by `sotshell.native`), None where it cannot be had (no compiler,
SOTSHELL_COMPILED=off): `Output._walk` then runs its own Python loop, which gives the same values, times,
versions and errors."""


def _load_native() -> Any:
    """The compiled pull loop, initialised with the signals' classes and the version counter (or None)."""
    _native[0] = _native_state()["module"]
    return _native[0]


def _native_state() -> dict[str, Any]:
    from .. import native

    def init(mod: Any) -> None:
        mod.init(Output, Input, _versions)

    return native.loaded("pull_walk", Path(__file__).with_name("pull_walk.c"), init)


def native_status() -> dict[str, Any]:
    """Whether the pull loop is the compiled one: {"available", "why" (when not), "path", "built_s", "load_s"}."""
    return {k: v for k, v in _native_state().items() if k != "module"}


def _blame(e: BaseException, o: Output) -> None:
    """Name on the exception the output whose computation raised it (the innermost one: set once), so that
    a robot holding its command can say which signal failed."""
    if getattr(e, "sot_signal", None) is None:
        try:
            e.sot_signal = o.fullname  # type: ignore[attr-defined]
        except (AttributeError, TypeError):  # an exception type without a __dict__
            pass


def _plan_entry(o: Output) -> tuple[Output, Callable[[int], Any] | None, tuple[tuple[Signal, Output], ...],
                                     tuple[Signal, ...], tuple[Signal, ...]]:
    """An output of a plan with its function (None: a constant, or an output its entity publishes) and its
    dependencies split: the inputs plugged into an output (with that output; a plug or an unplug makes the
    plan again), the others to pull (outputs, inputs plugged into an input, unset inputs), and the inputs
    holding a constant (only their versions matter). A `set` of the output makes the plan again."""
    constants = tuple(d for d in o.deps if d.is_input and d.source is None and d._has_value)
    fed = tuple((d, d.source) for d in o.deps if d.is_input and d.source is not None and not d.source.is_input)
    fed_ids = {id(d) for d, _ in fed}
    pulled = tuple(d for d in o.deps if d not in constants and id(d) not in fed_ids)
    return o, (None if o._constant else o._fn), fed, pulled, constants


def _reaches(start: Signal, target: Signal) -> bool:
    """Whether pulling `start` would pull `target` (a plug target -> source edge would close a loop).

    Searched downstream from `target` (what reads it, through the `readers` of each signal and the outputs of
    its entity that depend on it), which is small when a graph is built from its sources on: a chain of
    10,000 entities plugs in linear time."""
    seen: set[int] = set()
    stack = [target]
    while stack:
        s = stack.pop()
        if s is start:
            return True
        if id(s) in seen:
            continue
        seen.add(id(s))
        stack.extend(s.readers)
        for o in s.entity.signals.values():
            if not o.is_input and s in o.deps:  # type: ignore[attr-defined]
                stack.append(o)
    return False
