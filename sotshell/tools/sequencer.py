"""Sequencer (sot-core): events scheduled at given ticks, counted from the first tick after `play`.

    new Sequencer seq
    seq.sot sot                        # the stack the task events act on
    seq.addTask 200 taskLH             # push taskLH 200 ticks (1 s) after play
    seq.rmTask 600 taskLH              # and remove it 2 s later
    seq.addCmd 400 set taskLH.controlGain 2
    seq.play                           # also 2010's `add addToSot T TASK`, `add rmFromSot T TASK`, `add cmd T ...`
                                       # and 2009's `addEvent add|rm T TASK`, `stop` (= pause), `verbose`

The events of a tick run once, after the robot published its state for that tick (the Sequencer is called
like a tracer, and its `trigger` may also be refreshed by `OpenHRP.periodicCall addSignal seq.trigger`, as in
2010 scripts: an event never runs twice). A failing event is reported with its tick and the others go on.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import ArgError, SotError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Bool, Choice, EntityArg, Int, Text

if TYPE_CHECKING:
    from ..graph.pool import Pool


@dataclass
class _Event:
    kind: str  # "add", "rm" or "cmd"
    what: Any  # a task, or the command line
    run: Callable[[], None] | None = None  # the command line, compiled

    def describe(self) -> str:
        if self.kind == "cmd":
            return f"Run: {self.what}"
        return f"{'Add' if self.kind == 'add' else 'Remove'}<{self.what.name}>"


class Sequencer(Entity):
    """Task pushes, removals and command lines at ticks counted from `play`."""

    class_name = "Sequencer"
    doc = "events at given ticks after play: addTask T TASK, rmTask T TASK, addCmd T LINE; sot NAME; play/pause"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.sot: Entity | None = None
        self.events: dict[int, list[_Event]] = {}
        self.playing = False
        self.verbose = False
        self.time_init = -1
        self._last_t: int | None = None
        self.trigger = self.add_output("trigger", types.INT, self._trigger, always=True,
                                       doc="pulling it runs the events of the current tick (once)")

    # -- running -------------------------------------------------------------------------------------------
    def _trigger(self, t: int) -> int:
        self.after_tick(t)
        return t

    def after_tick(self, t: int) -> None:
        if not self.playing or t == self._last_t:
            return
        self._last_t = t
        if self.time_init < 0:
            self.time_init = t
        for ev in list(self.events.get(t - self.time_init, ())):
            if self.verbose:
                self.pool.session.emit(f"{self.name}: tick {t - self.time_init}: {ev.describe()}")
            try:
                self._run(ev)
            except (SotError, ArgError) as e:
                msg = e.message if isinstance(e, SotError) else str(e)
                self.pool.warn(f"{self.name}: tick {t - self.time_init} ({ev.describe()}): {msg}")

    def _run(self, ev: _Event) -> None:
        if ev.kind == "cmd":
            ev.run()
            return
        if self.sot is None or self.pool.entities.get(self.sot.name) is not self.sot:
            raise ArgError(f"no stack to {ev.kind} {ev.what.name}: give it with '{self.name}.sot SOTNAME'")
        name = "push" if ev.kind == "add" else "rm"
        if ev.kind == "add" and ev.what in _stack_of(self.sot):
            return  # already in the stack: pushing it again would fail; the event is done
        spec = self.sot.commands()[name]
        spec.fn(self.sot, ev.what)

    # -- commands ------------------------------------------------------------------------------------------
    @command("sot", Arg("sot", EntityArg("sot")), help="The stack of tasks the task events act on.",
             aliases=("sotpointer",))
    def set_sot(self, sot: Entity) -> None:
        self.sot = sot

    def _schedule(self, t: int, ev: _Event) -> None:
        self.events.setdefault(t, []).append(ev)

    @command("addTask", Arg("tick", Int(0)), Arg("task", EntityArg("task")),
             help="Push a task on the stack TICK ticks after play.")
    def add_task(self, t: int, task: Entity) -> None:
        self._schedule(t, _Event("add", task))

    @command("rmTask", Arg("tick", Int(0)), Arg("task", EntityArg("task")),
             help="Remove a task from the stack TICK ticks after play.")
    def rm_task(self, t: int, task: Entity) -> None:
        self._schedule(t, _Event("rm", task))

    @command("addCmd", Arg("tick", Int(0)), Arg("line", Text(), rest=True),
             help="Run a command line TICK ticks after play.")
    def add_cmd(self, t: int, words: list[str]) -> None:
        self._schedule(t, self._cmd_event(t, " ".join(words)))

    def _cmd_event(self, t: int, line: str) -> _Event:
        compile_line = self.pool.session.compile_line
        if compile_line is None:
            raise ArgError("command events need the interpreter (this pool has none)")
        # a syntax error is reported now, not when the tick comes
        return _Event("cmd", line, compile_line(line, f"<{self.name} t={t}>"))

    @command("add", Arg("event", Choice("addToSot", "rmFromSot", "cmd")), Arg("tick", Int(0)),
             Arg("args", Text(), rest=True),
             help="2010 form: add addToSot T TASK | add rmFromSot T TASK | add cmd T LINE.")
    def add(self, kind: str, t: int, args: list[str]) -> None:
        if kind == "cmd":
            if not args:
                raise ArgError(f"{self.name}.add cmd {t}: the command line is missing")
            return self.add_cmd(t, args)
        if len(args) != 1:
            raise ArgError(f"{self.name}.add {kind} {t}: expected one task name, got {len(args)} words")
        task = self.pool.get(args[0])
        if not task.is_a("task"):
            raise ArgError(f"entity '{task.name}' is a {task.class_name}, but a task is expected here")
        self._schedule(t, _Event("add" if kind == "addToSot" else "rm", task))
        return None

    @command("addEvent", Arg("event", Choice("add", "rm", "cmd")), Arg("tick", Int(0)),
             Arg("args", Text(), rest=True),
             help="The 2009 form: addEvent add T TASK | addEvent rm T TASK | addEvent cmd T LINE.")
    def add_event(self, kind: str, t: int, args: list[str]) -> None:
        self.add({"add": "addToSot", "rm": "rmFromSot"}.get(kind, kind), t, args)

    @command("verbose", Arg("on", Bool(), default=True),
             help="Print each event as it runs (no argument: on).")
    def set_verbose(self, on: bool = True) -> None:
        self.verbose = on

    @command("rm", Arg("tick", Int(0)), help="Forget the events of a tick.")
    def rm(self, t: int) -> None:
        if self.events.pop(t, None) is None:
            raise ArgError(f"{self.name} has no event at tick {t} (see '{self.name}.print')")

    @command("clear", help="Forget every event.", aliases=("clearAll",))
    def clear(self) -> None:
        self.events.clear()

    @command("play", help="Start counting ticks from the next one (events run as their tick comes).",
             aliases=("start",))
    def play(self) -> None:
        self.playing = True

    @command("pause", help="Stop running events (the count goes on from where it is at the next play).",
             aliases=("stop",))
    def pause(self) -> None:
        self.playing = False

    @command("reset", help="Count again from the next tick after play.")
    def reset(self) -> None:
        self.time_init = -1
        self._last_t = None

    def forget(self, other: Entity) -> None:
        super().forget(other)
        if other is self.sot:
            self.sot = None
        for t in list(self.events):
            self.events[t] = [e for e in self.events[t] if e.what is not other]
            if not self.events[t]:
                del self.events[t]

    def display(self) -> str:
        lines = [f"Sequencer {self.name} (t0={self.time_init}, mode={'play' if self.playing else 'pause'}, "
                 f"sot={self.sot.name if self.sot else 'none'}):"]
        for t in sorted(self.events):
            lines.append(f"  - t={t}: " + " ".join(e.describe() for e in self.events[t]))
        return "\n".join(lines)


def _stack_of(sot: Entity) -> list[Entity]:
    tasks = getattr(sot, "stack_tasks", None)
    return list(tasks()) if callable(tasks) else []
