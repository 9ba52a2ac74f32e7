"""Entities: named nodes that own signals and declared commands."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, ClassVar

from ..errors import ArgError, did_you_mean
from .commands import Arg, CommandSpec, Int, Word, collect_commands, command
from .names_2010 import SIGNAL_SPELLINGS
from .signal import Input, Output, Signal
from .types import SignalType

if TYPE_CHECKING:
    from .pool import Pool




class Entity:
    """Base of every entity class. Subclasses set `class_name`, declare signals in `__init__`
    with `add_input` / `add_output`, and commands with `@command`.

    What a subclass may override is declared here, each hook with when it is called: `after_tick`,
    `summary`, `stack_tasks`, `configuration_of`, `on_destroy`, `finish`, `output_set`, `forget`,
    `graph_links`, `graph_clusters`, `display`. (A feature's hooks are declared on `Feature`, a task's on
    `Task`, a robot's on `RobotBase`.)
    Entities that hold others (a task its features, a stack its tasks) learn of their changes by
    `subscribe`; the changed entity calls `notify_changed` (no scan of the pool).
    """

    class_name: ClassVar[str] = "Entity"
    aliases: ClassVar[tuple[str, ...]] = ()
    kind: ClassVar[str] = ""  # "feature", "task", "sot", "device"... for Pool.listFeature / listTask
    doc: ClassVar[str] = ""
    _commands: ClassVar[dict[str, CommandSpec]] = {}

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        cls._commands = collect_commands(cls)

    def __init__(self, name: str, pool: Pool) -> None:
        self.name = name
        self.pool = pool
        self.signals: dict[str, Signal] = {}
        self._subscribers: list[Callable[[Entity], None]] = []

    # -- signals -----------------------------------------------------------------------------------------
    def add_input(self, name: str, stype: SignalType, default: Any = None,
                  validator: Callable[[Any], Any] | None = None, doc: str = "",
                  fallback: Callable[[int], Any] | None = None) -> Input:
        """An input; `fallback(t)`: what it reads while neither plugged nor set (see `Input`)."""
        sig = Input(name, self, stype, default, validator, doc, fallback)
        self.signals[name] = sig
        self.pool.names_changed()
        return sig

    def add_output(self, name: str, stype: SignalType, fn: Callable[[int], Any] | None,
                   deps: Sequence[Signal] = (), always: bool = False, doc: str = "") -> Output:
        sig = Output(name, self, stype, fn, deps, always, doc)
        self.signals[name] = sig
        self.pool.names_changed()
        return sig

    def remove_signal(self, name: str) -> None:
        sig = self.signals.pop(name)
        self.pool.names_changed()
        self.pool.forget_signal(sig)

    #: Other names of a class's signals (an old library's spelling -> the signal's name), found by `signal`
    #: but not listed: e.g. the 2010 Kalman's `Ymes` for `y`.
    signal_aliases: dict[str, str] = {}

    def signal(self, name: str) -> Signal:
        sig = self.signals.get(name)
        if sig is None:
            alt = self.signal_aliases.get(name) or SIGNAL_SPELLINGS.get(name)
            sig = self.signals.get(alt) if alt else None
        if sig is None:
            raise ArgError(f"entity '{self.name}' ({self.class_name}) has no signal '{name}'"
                           f"{did_you_mean(name, self.signals)}")
        return sig

    def rebuild(self) -> None:
        """Make again what the entity derives from its own lists (a feature's, a task's or a stack's
        dependencies): called after its attributes were put back by a rolled-back command
        (`Pool.transaction`). Nothing to do by default."""

    def invalidate(self) -> None:
        """Something an output depends on changed inside the entity: recompute outputs at the next pull."""
        for s in self.signals.values():
            if isinstance(s, Output):
                s.invalidate()

    # -- commands ----------------------------------------------------------------------------------------
    @classmethod
    def commands(cls) -> dict[str, CommandSpec]:
        return cls._commands

    @classmethod
    def is_a(cls, what: str) -> bool:
        """True when this class, a base or its kind is named `what` (case-insensitive)."""
        w = what.lower()
        return cls.kind.lower() == w or any(getattr(k, "class_name", "").lower() == w for k in cls.__mro__)

    # -- change notifications ----------------------------------------------------------------------------
    def subscribe(self, fn: Callable[[Entity], None]) -> None:
        """Call `fn(self)` whenever this entity's structure changes (`notify_changed`); once per callback."""
        if fn not in self._subscribers:
            self._subscribers.append(fn)

    def unsubscribe(self, fn: Callable[[Entity], None]) -> None:
        if fn in self._subscribers:
            self._subscribers.remove(fn)

    def notify_changed(self) -> None:
        """Tell the subscribers that what they read of this entity changed shape (a task's features, its
        constant outputs, a feature's feed-forward): a stack makes its dependencies again."""
        for fn in list(self._subscribers):
            fn(self)

    # -- hooks a subclass may override ------------------------------------------------------------------
    #: `after_tick(t)`, when a class defines it: called by the robot once per control tick, after the new
    #: state of tick t is published (a tracer records, a pattern generator gathers its walk figures). Left
    #: None here so that a robot calls only the entities that have one (`Pool.after_tick_hooks`).
    after_tick: Callable[[int], None] | None = None

    def summary(self) -> dict[str, Any] | None:
        """At the end of a run (`--summary`): this entity's figures for the run summary, or None."""
        return None

    def stack_tasks(self) -> list[Entity]:
        """The tasks this entity stacks, top priority first (a SOT): the run summary gives their final
        errors. Called once, at the end of a run."""
        return []

    def configuration_of(self, state: Any) -> Any:
        """For a robot: the Pinocchio configuration (size nq) of `state` when it is the state it published
        last, else None. Called by a model entity (`Dynamic`) reading that state, once per tick, to spare the
        roll-pitch-yaw conversion."""
        return None

    def on_destroy(self) -> None:
        """Release what the entity holds (threads, files, simulators)."""

    def finish(self) -> None:
        """The session ends: complete what is in flight (a background loop, a video) before the run summary."""

    def output_set(self, sig: Output) -> None:
        """One of the entity's outputs was given a constant (`set` on an output, `freeze`)."""

    def forget(self, other: Entity) -> None:
        """`other` was destroyed: drop every reference to it (the pool calls this on every remaining entity).

        By default, entity-typed inputs that point to it fall back to their default; a task drops a destroyed
        feature, a stack a destroyed task."""
        for s in self.signals.values():
            if isinstance(s, Input) and s.stype.name == "entity" and s.source is None and s.value is other:
                s.unplug()
        self._subscribers = [fn for fn in self._subscribers if getattr(fn, "__self__", None) is not other]

    # -- what writegraph draws besides plugs -------------------------------------------------------------
    def graph_links(self) -> list[tuple[Entity, str]]:
        """Entities this one uses without a plug (a task's features), as (entity, label)."""
        return []

    def graph_clusters(self) -> list[tuple[str, list[Entity]]]:
        """Groups to draw around entities (a stack of tasks, top priority first)."""
        return []

    def display(self) -> str:
        """What `e.print` shows: each signal, where an input comes from and which inputs read it."""
        readers: dict[int, list[str]] = {}
        for e in self.pool.entities.values():
            for s in e.signals.values():
                if isinstance(s, Input) and s.source is not None and s.source.entity is self:
                    readers.setdefault(id(s.source), []).append(s.fullname)
        lines = [f"{self.name} ({self.class_name})"]
        for s in self.signals.values():
            read = readers.get(id(s))
            lines.append(f"  {s.kind():3} {s.name} ({s.stype.name}){self._signal_state(s)}"
                         + (f" -> {', '.join(read)}" if read else ""))
        return "\n".join(lines)

    @staticmethod
    def _signal_state(s: Signal) -> str:
        if isinstance(s, Input):
            if s.source is not None:
                return f" <- {s.source.fullname}"
            return " = constant" if s.is_set else " (not plugged)"
        return ""

    # -- the built-in commands of every entity -----------------------------------------------------------
    @command("help", Arg("command", Word(), default=None), reads_only=True,
             help="List this entity's commands, or explain one.")
    def _help(self, name: str | None = None) -> str:
        cmds = self.commands()
        if name is not None:
            spec = cmds.get(name)
            if spec is None:
                raise ArgError(f"{self.class_name} has no command '{name}'{did_you_mean(name, cmds)}")
            return spec.describe(f"{self.name}.")
        lines = [f"{self.name} ({self.class_name}){': ' + self.doc if self.doc else ''}", "commands:"]
        for key, spec in sorted(cmds.items()):
            if key != spec.name:  # an alias: listed under its command's own name
                continue
            lines.append(f"  {spec.usage(self.name + '.'):48} {spec.help}")
        lines.append("signals:")
        for s in self.signals.values():
            lines.append(f"  {s.kind():3} {s.name:24} {s.stype.name:10} {s.doc}")
        return "\n".join(lines)

    @command("print", reads_only=True, help="Show the entity, its signals and where each input comes from.")
    def _print(self) -> str:
        return self.display()

    @command("signals", reads_only=True, help="List the signals (in/out, type).")
    def _signals(self) -> str:
        return "\n".join(f"{s.kind():3} {s.stype.name:10} {s.fullname}" for s in self.signals.values())

    @command("signalDep", Arg("signal", Word()), Arg("depth", Int(0), default=-1), reads_only=True,
             help="Show the tree of signals a signal depends on.")
    def _signal_dep(self, name: str, depth: int = -1) -> str:
        lines: list[str] = []

        def walk(s: Signal, level: int, seen: frozenset[int]) -> None:
            mark = " (loop)" if id(s) in seen else ""
            lines.append(f"{'  ' * level}{'`-- ' if level else ''}{s.describe()}{mark}")
            if mark or (depth >= 0 and level >= depth):
                return
            for d in s.dependencies():
                walk(d, level + 1, seen | {id(s)})

        walk(self.signal(name), 0, frozenset())
        return "\n".join(lines)
