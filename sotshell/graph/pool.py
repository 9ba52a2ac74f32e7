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
from .signal import Input, Signal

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

    def register(self, name: str, cls: type[Entity] | str, plugin: str = "builtin") -> None:
        key = class_key(name)
        self._classes[key] = cls
        self._names[key] = name
        self._plugin_of[key] = plugin

    def unregister(self, name: str) -> None:
        key = class_key(name)
        for d in (self._classes, self._names, self._plugin_of):
            d.pop(key, None)

    def lookup(self, name: str) -> type[Entity]:
        key = class_key(name)
        cls = self._classes.get(key)
        if cls is None:
            raise self.unknown(name)
        if isinstance(cls, str):
            module, _, attr = cls.partition(":")
            cls = getattr(importlib.import_module(module), attr)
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


class Pool:
    """Every entity by name, the factory, the current time and the lock that keeps a tick whole.

    `settings` carries options from the command line (the robot, pacing) to entity constructors;
    `emit` is where entities print (the interpreter collects it).
    """

    def __init__(self) -> None:
        self.entities: dict[str, Entity] = {}
        self.factory = Factory()
        self.time = 0
        self.lock = threading.RLock()
        self.settings: dict[str, Any] = {}
        self.emit: Callable[[str], None] = print
        self.warn: Callable[[str], None] = lambda text: self.emit("warning: " + text)
        self.matrix_style = "sot"
        self._after_tick: list[Callable[[int], None]] | None = None
        self._tick_hooks: list[Callable[[int], None]] = []  # a service's (the --web view), not an entity's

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
            hooks = [h for e in self.entities.values() if (h := getattr(e, "after_tick", None)) is not None]
            hooks += self._tick_hooks
            self._after_tick = hooks
        return hooks

    def add_tick_hook(self, hook: Callable[[int], None]) -> None:
        """Call `hook(t)` after each tick, after the entities' own (a service that is not an entity)."""
        self._tick_hooks.append(hook)
        self._after_tick = None

    def remove_tick_hook(self, hook: Callable[[int], None]) -> None:
        if hook in self._tick_hooks:
            self._tick_hooks.remove(hook)
        self._after_tick = None

    def forget_signal(self, sig: Signal) -> None:
        """Unplug every input that reads `sig` (its entity goes away)."""
        for reader in self.readers_of(sig):
            reader.unplug()

    def signal(self, ref: str, direction: str | None = None) -> Signal:
        """`entity.signal` -> the signal; direction 'in' requires an input."""
        name, dot, sig = ref.partition(".")
        if not dot or not sig:
            raise ArgError(f"expected a signal as entity.signal, got '{ref}'")
        s = self.get(name).signal(sig)
        if direction == "in" and not s.is_input:
            raise ArgError(f"'{ref}' is an output signal; an input signal is expected here")
        return s

    def readers_of(self, sig: Signal) -> list[Input]:
        return [s for e in self.entities.values() for s in e.signals.values()
                if isinstance(s, Input) and s.source is sig]

    def complete_signal(self, prefix: str, direction: str | None = None) -> list[str]:
        name, dot, rest = prefix.partition(".")
        if not dot:
            return [n + "." for n in self.entities if n.startswith(prefix)]
        e = self.entities.get(name)
        if e is None:
            return []
        return [f"{name}.{s}" for s, sig in e.signals.items()
                if s.startswith(rest) and (direction != "in" or sig.is_input)]

    def of_kind(self, kind: str) -> list[Entity]:
        return [e for e in self.entities.values() if e.is_a(kind)]
