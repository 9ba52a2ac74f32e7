"""The pool (every entity by name, the current time) and the factory (class name -> class)."""

from __future__ import annotations

import contextlib
import importlib
import re
import threading
import time
from collections.abc import Callable, Iterator
from typing import Any

from ..errors import ArgError, did_you_mean
from .entity import Entity
from .session import Session
from .signal import CHANGES, Input, Signal, wiring_changed

_TEMPLATE = re.compile(r"^([^<>]+)<(.+)>$")


def class_key(name: str) -> str:
    """`Selec<vector>`, `Selec_of_vector` and `selec<Vector>` all name one class."""
    m = _TEMPLATE.match(name.strip())
    if m:
        params = [p.strip() for p in m.group(2).split(",")]
        name = m.group(1) + "_of_" + "_".join(params)
    return name.replace(" ", "").lower()


class Factory:
    """Class names -> entity classes, filled by plugins. A class may be given lazily as 'module:Class'
    so that loading the library costs nothing until the class is used."""

    def __init__(self) -> None:
        self._classes: dict[str, type[Entity] | str] = {}
        self._names: dict[str, str] = {}  # key -> the name as registered
        self._plugin_of: dict[str, str] = {}
        self._own_name: dict[str, str] = {}  # key -> the class's own name (an alias's class), for a lazy class
        #: plugin name -> the classes it added (`PluginRegistry.loaded`): kept here so that a snapshot of the
        #: factory (a refused command put back) takes the plugin list back with its classes
        self.plugins: dict[str, list[str]] = {}

    def register(self, name: str, cls: type[Entity] | str, plugin: str = "builtin",
                 own_name: str | None = None) -> None:
        """`name` -> `cls` (or 'module:Class', imported at the first lookup). `own_name`: the class's own name
        when `name` is another spelling of it; a lazy class that does not set `class_name` gets that name
        (the library's key: a class name written once)."""
        key = class_key(name)
        self._classes[key] = cls
        self._names[key] = name
        self._plugin_of[key] = plugin
        self._own_name[key] = own_name or name

    def snapshot(self) -> tuple[dict, ...]:
        """The registrations and the loaded plugins, to put back when a plugin fails half-way (or a command
        is refused while a robot runs)."""
        return dict(self._classes), dict(self._names), dict(self._plugin_of), dict(self._own_name), dict(self.plugins)

    def restore(self, saved: tuple[dict, ...]) -> None:
        self._classes, self._names, self._plugin_of, self._own_name = (dict(d) for d in saved[:4])
        self.plugins.clear()  # (the same dict: PluginRegistry.loaded is it)
        self.plugins.update(saved[4])

    def unregister(self, name: str) -> None:
        key = class_key(name)
        for d in (self._classes, self._names, self._plugin_of, self._own_name):
            d.pop(key, None)

    def lookup(self, name: str) -> type[Entity]:
        key = class_key(name)
        cls = self._classes.get(key)
        if cls is None:
            raise self.unknown(name)
        if isinstance(cls, str):
            module, _, attr = cls.partition(":")
            cls = getattr(importlib.import_module(module), attr)
            if "class_name" not in vars(cls):  # named by its registration only
                cls.class_name = self._own_name.get(key, name)
            self._classes[key] = cls
        return cls

    def unknown(self, name: str) -> ArgError:
        """The error for a class name that is not registered, with the closest registered one."""
        return ArgError(f"unknown entity class '{name}'{did_you_mean(name, self._names.values())}"
                        f" (see 'factory list')")

    def has(self, name: str) -> bool:
        return class_key(name) in self._classes

    def names(self) -> list[str]:
        return sorted(self._names.values(), key=str.lower)

    def classes_of(self, plugin: str) -> list[str]:
        return [self._names[k] for k, p in self._plugin_of.items() if p == plugin]

    def plugin_of(self, name: str) -> str:
        return self._plugin_of.get(class_key(name), "")


class Transaction:
    """What a command can change in the graph, noted before it so that it can be rolled back: each signal's
    plug, constant and dependencies (`Signal.noted`), and the attributes of the entities `keep` names (their
    lists, dicts and sets copied one level: what commands change), and the factory's classes and plugins.
    A rollback puts each signal back through
    the signal itself (`restore`: a plug's readers stay right), then asks each entity to make again what it
    derives from its lists (`Entity.rebuild`) and to recompute."""

    def __init__(self, pool: Pool, keep: Callable[[Entity], bool]) -> None:
        self.pool = pool
        self.signals = [(s, s.noted()) for e in pool.entities.values() for s in e.signals.values()]
        self.states = [(e, _shallow(vars(e))) for e in pool.entities.values() if keep(e)]
        self.factory = pool.factory.snapshot()  # (a refused loadPlugin leaves no class registered)

    def rollback(self) -> None:
        self.pool.factory.restore(self.factory)
        for e, state in self.states:
            vars(e).update(state)
        for s, noted in self.signals:
            s.restore(noted)
        wiring_changed()
        self.pool.names_changed()  # (an entity's signals may have been put back)
        for e in self.pool.entities.values():
            e.rebuild()
            e.invalidate()


def _shallow(d: dict[str, Any]) -> dict[str, Any]:
    return {k: (type(v)(v) if type(v) in (list, dict, set) else v) for k, v in d.items()}


class Pool:
    """Every entity by name, the factory, the current time (the robot's clock, in ticks) and the lock that
    keeps a tick whole.

    `session` is what the shell gives the entities (the robot, the control period, sinks, services: see
    `graph/session.py`); `emit` is where entities print (the interpreter collects it).
    """

    def __init__(self, session: Session | None = None) -> None:
        self.entities: dict[str, Entity] = {}
        self.factory = Factory()
        self.time = 0
        self.lock = threading.RLock()
        self.session = session if session is not None else Session()
        self.emit: Callable[[str], None] = print
        self.warn: Callable[[str], None] = lambda text: self.emit("warning: " + text)
        self.matrix_style = "sot"
        self.precision: int | None = None  # significant digits of printed values (None: all)
        self._after_tick: list[Callable[[int], None]] | None = None
        #: bumped whenever the names of the graph change (an entity created or destroyed, a signal added or
        #: removed): what a cache of names -> signals (`signal`, `Interpreter.value`) is valid for
        self.generation = 0
        self._by_ref: dict[str, Signal] = {}

    @contextlib.contextmanager
    def unlocked(self) -> Iterator[None]:
        """Release the lock however deeply this thread holds it, and take it back after: a background loop
        ticks meanwhile (a `sleep`, real-time pacing, a video being finished)."""
        depth = 0
        while True:
            try:
                self.lock.release()
                depth += 1
            except RuntimeError:
                break
        try:
            yield
        finally:
            for _ in range(depth):
                self.lock.acquire()

    @contextlib.contextmanager
    def transaction(self, keep: Callable[[Entity], bool] = lambda e: True) -> Iterator[Transaction]:
        """`with pool.transaction() as tx:` — if the block raises, the graph is rolled back to what it was at
        its start (see `Transaction`; `keep` says which entities' own attributes are noted too) and the
        exception goes on. Entities made or destroyed inside are not undone."""
        tx = Transaction(self, keep)
        try:
            yield tx
        except BaseException:
            tx.rollback()
            raise

    def sleep_unlocked(self, seconds: float) -> None:
        with self.unlocked():
            time.sleep(seconds)

    def create(self, class_name: str, name: str) -> Entity:
        if name in self.entities:
            other = self.entities[name]
            raise ArgError(f"an entity named '{name}' already exists ({other.class_name})")
        if "." in name or not name:
            raise ArgError(f"'{name}' is not a valid entity name (no '.' allowed)")
        cls = self.factory.lookup(class_name)
        entity = cls(name, self)
        self.entities[name] = entity
        self._after_tick = None
        self.names_changed()
        return entity

    def get(self, name: str) -> Entity:
        e = self.entities.get(name)
        if e is None:
            raise ArgError(f"entity '{name}' does not exist{did_you_mean(name, self.entities)}")
        return e

    def destroy(self, name: str) -> None:
        entity = self.get(name)
        entity.on_destroy()
        del self.entities[name]
        self._after_tick = None
        self.names_changed()
        for sig in entity.signals.values():
            self.forget_signal(sig)
        for other in list(self.entities.values()):
            other.forget(entity)

    def after_tick_hooks(self) -> list[Callable[[int], None]]:
        """The `after_tick(t)` methods of the entities that have one (a tracer, a pattern generator), in
        creation order: what a robot calls once its new state is published. Kept until an entity is created
        or destroyed, so that a tick does not look through every entity."""
        hooks = self._after_tick
        if hooks is None:
            hooks = [e.after_tick for e in self.entities.values() if e.after_tick is not None]
            self._after_tick = hooks
        return hooks

    def names_changed(self) -> None:
        """An entity or a signal came or went: the caches of names -> signals are stale (and so is what a
        user read: `CHANGES` counts it as a change)."""
        self.generation += 1
        self._by_ref.clear()
        CHANGES[0] += 1

    def forget_signal(self, sig: Signal) -> None:
        """Unplug every input that reads `sig` (its entity goes away)."""
        for reader in self.readers_of(sig):
            reader.unplug()

    def signal(self, ref: str, direction: str | None = None) -> Signal:
        """`entity.signal` -> the signal; direction 'in' requires an input. Found names are kept until
        `names_changed`."""
        s = self._by_ref.get(ref)
        if s is None:
            s = self._by_ref[ref] = self._lookup(ref)
        if direction == "in" and not s.is_input:
            raise ArgError(f"'{ref}' is an output signal; an input signal is expected here")
        return s

    def _lookup(self, ref: str) -> Signal:
        name, dot, sig = ref.partition(".")
        if not dot or not sig:
            raise ArgError(f"expected a signal as entity.signal, got '{ref}'")
        return self.get(name).signal(sig)

    def readers_of(self, sig: Signal) -> list[Input]:
        """The inputs plugged into `sig`."""
        return list(sig.readers)

    def complete_signal(self, prefix: str, direction: str | None = None) -> list[str]:
        name, dot, rest = prefix.partition(".")
        if not dot:
            return [n + "." for n in self.entities if n.startswith(prefix)]
        e = self.entities.get(name)
        if e is None:
            return []
        return [f"{name}.{s}" for s, sig in e.signals.items()
                if s.startswith(rest) and (direction is None or sig.is_input == (direction == "in"))]

    def of_kind(self, kind: str) -> list[Entity]:
        return [e for e in self.entities.values() if e.is_a(kind)]
