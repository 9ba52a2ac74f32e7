"""A command must not break a graph that is ticking: while a robot's background loop runs, a command that
would make the next tick's control fail is refused, and the graph is put back as it was.

How: before the command, what a command can change is noted (every input's source and constant, every
output's constant, each non-robot entity's own lists and values); after it, each running robot is asked
for the control its next tick would pull (`control_problem`). If one that computed before fails now, the
notes are put back, every output is made to compute again, and the command fails with a located message.
A `destroy` of an entity the control depends on is refused before anything is done (it cannot be undone).
Commands that only read, and those that run other commands (`run`, `try`, a procedure), are not watched
themselves: the commands they run are, one by one.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ..errors import ArgError
from ..graph.signal import Input, Output, Signal, wiring_changed

if TYPE_CHECKING:
    from ..graph.entity import Entity
    from ..graph.pool import Pool

#: Builtins that only read, or that run other commands (each of which is watched on its own).
UNWATCHED = frozenset({"get", "echo", "help", "signalTime", "compute", "run", "import", "try", "chrono", "sleep",
                       "prompt", "dispmat", "writegraph", "factory", "displayPlugins", "pushImportPaths",
                       "popImportPaths", "new", "reset", "exit", "quit", "ls", "show",
                       "precision"})
#: Entity commands that only read.
READ_ONLY = frozenset({"help", "print", "signals", "signalDep", "display", "stop", "start", "fallen",
                       "snapshot", "list", "listFeature", "listTask"})


def running_robots(pool: Pool) -> list[Any]:
    """The robots whose background loop runs and computes its control (not already holding a fault), seen
    from another thread than the loop's own (a periodic command runs inside a tick: not watched)."""
    me = threading.current_thread()
    return [e for e in pool.entities.values()
            if getattr(e, "running", False) and getattr(e, "hold_reason", "x") is None
            and getattr(e, "loop_thread", None) is not me and callable(getattr(e, "control_problem", None))]


def watched(head: str) -> bool:
    """Whether the command named `head` (`set`, `sot.push`, ...) may change the graph."""
    ename, dot, word = head.partition(".")
    if dot:
        return ename.lower() != "pool" and word not in READ_ONLY
    return head not in UNWATCHED


def feeds(sig: Signal, entity: Entity) -> bool:
    """Whether pulling `sig` reads a signal of `entity` (through plugs and dependencies)."""
    seen: set[int] = set()
    stack: list[Signal] = [sig]
    while stack:
        s = stack.pop()
        if id(s) in seen:
            continue
        seen.add(id(s))
        if s.entity is entity and s is not sig:
            return True
        stack.extend(s.dependencies())
    return False


class _Notes:
    """What a command can change in the graph, to put it back."""

    def __init__(self, pool: Pool, robots: list[Any]) -> None:
        self.pool = pool
        self.entities = dict(pool.entities)
        self.inputs: list[tuple[Input, Any, Any, bool]] = []
        self.outputs: list[tuple[Output, bool, Any, tuple]] = []
        self.states: list[tuple[Entity, dict[str, Any]]] = []
        self.factory = pool.factory.snapshot()  # (a refused loadPlugin leaves no class registered)
        robot_ids = {id(r) for r in robots}
        for e in pool.entities.values():
            for s in e.signals.values():
                if isinstance(s, Input):
                    self.inputs.append((s, s.source, s.value, s._has_value))
                elif isinstance(s, Output):
                    self.outputs.append((s, s._constant, s.value, s.deps))
            if id(e) not in robot_ids and getattr(e, "kind", "") != "device":
                self.states.append((e, _shallow(vars(e))))

    def restore(self) -> None:
        self.pool.factory.restore(self.factory)
        for e, state in self.states:
            vars(e).update(state)
        for s, source, value, has in self.inputs:
            if s.source is not source or s.value is not value or s._has_value != has:
                s.source, s.value, s._has_value = source, value, has
                s.version = _bump()
        for o, const, value, deps in self.outputs:
            if o._constant != const or o.deps != deps or ((const or o._fn is None) and o.value is not value):
                o._constant, o.deps = const, deps
                if const or o._fn is None:  # a constant, or a value the entity publishes (a robot's state)
                    o.value = value
        wiring_changed()
        self.pool.names_changed()  # (an entity's signals may have been put back)
        for e in self.pool.entities.values():
            for name in ("_rebuild_deps", "_rebuild"):  # (a feature's, a task's and a stack's structure)
                rebuild = getattr(e, name, None)
                if callable(rebuild):
                    rebuild()
            e.invalidate()


def _bump() -> int:
    from ..graph import signal

    return next(signal._versions)


def _shallow(d: dict[str, Any]) -> dict[str, Any]:
    """The entity's attributes, with its lists, dicts and sets copied one level (what commands change)."""
    return {k: (type(v)(v) if type(v) in (list, dict, set) else v) for k, v in d.items()}


def run_watched(pool: Pool, head: str, action: Callable[[], Any]) -> Any:
    """Run `action` (the command named `head`); refuse it, the graph put back, if it breaks a running loop."""
    if not watched(head):
        return action()
    robots = running_robots(pool)
    if not robots:
        return action()
    if head == "destroy":
        return action()  # checked by `check_destroy` before (an entity cannot be brought back)
    notes = _Notes(pool, robots)
    result = action()
    for r in robots:
        problem = r.control_problem()
        if problem is not None:
            notes.restore()
            raise ArgError(f"refused while {r.name} runs: {problem}; the graph is left as it was")
    return result


def check_destroy(pool: Pool, entity: Entity) -> None:
    """Refuse to destroy an entity that a running robot's control is computed from."""
    for r in running_robots(pool):
        if r is not entity and feeds(r.control, entity):
            raise ArgError(f"refused while {r.name} runs: {r.name}.control is computed from "
                           f"'{entity.name}' ({entity.class_name}); stop {r.name} or unplug it first")
