"""A command must not break a graph that is ticking: while a robot's background loop runs, a command that
would make the next tick's control fail is refused, and the graph is put back as it was.

How: the command runs in a `Pool.transaction()` (the graph notes what a command can change: every signal's
plug and constant, each non-robot entity's own lists and values); after it, each running robot is asked
for the control its next tick would pull (`control_problem`). If one that computed before fails now, the
transaction rolls the graph back through its own plug bookkeeping, and the command fails with a located
message. This module keeps only the policy: which commands are watched, and when.
A `destroy` of an entity the control depends on is refused before anything is done (it cannot be undone).
Commands declared `reads_only`, and those that run other commands (`runs_commands`: `run`, `try`; a procedure),
are not watched themselves: the commands they run are, one by one.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from ..errors import ArgError
from ..graph.commands import CommandSpec
from ..graph.signal import Signal
from .registry import is_watched

if TYPE_CHECKING:
    from ..graph.entity import Entity
    from ..graph.pool import Pool

def running_robots(pool: Pool) -> list[Any]:
    """The robots whose background loop runs and computes its control (not already holding a fault), seen
    from another thread than the loop's own (a periodic command runs inside a tick: not watched)."""
    me = threading.current_thread()
    return [e for e in pool.entities.values()
            if getattr(e, "running", False) and getattr(e, "hold_reason", "x") is None
            and getattr(e, "loop_thread", None) is not me and callable(getattr(e, "control_problem", None))]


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


def run_watched(pool: Pool, spec: CommandSpec, action: Callable[[], Any]) -> Any:
    """Run `action` (the command declared by `spec`); refuse it, the graph put back, if it breaks a running
    loop. What is watched is read from the declaration (`registry.is_watched`: not a command that only reads,
    runs other commands, creates an entity, or destroys one: `destroy` is checked by `check_destroy` before,
    since an entity cannot be brought back)."""
    if not is_watched(spec):
        return action()
    robots = running_robots(pool)
    if not robots:
        return action()
    robot_ids = {id(r) for r in robots}
    with pool.transaction(keep=lambda e: id(e) not in robot_ids and e.kind != "device"):
        result = action()
        for r in robots:
            problem = r.control_problem()
            if problem is not None:  # (the transaction puts the graph back)
                raise ArgError(f"refused while {r.name} runs: {problem}; the graph is left as it was")
    return result


def check_destroy(pool: Pool, entity: Entity) -> None:
    """Refuse to destroy an entity that a running robot's control is computed from."""
    for r in running_robots(pool):
        if r is not entity and feeds(r.control, entity):
            raise ArgError(f"refused while {r.name} runs: {r.name}.control is computed from "
                           f"'{entity.name}' ({entity.class_name}); stop {r.name} or unplug it first")
