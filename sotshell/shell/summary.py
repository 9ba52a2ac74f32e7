"""The run summary (`sotshell --summary FILE.json`): what the run did, gathered once at exit.

The session's own figures (robot, ticks, wall time), every entity's `summary()` (a device's fall and
real-time figures, a pattern generator's walk), and the final error norm of each task of each stack.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import SotError

if TYPE_CHECKING:
    from .interpreter import Interpreter


def run_summary(it: Interpreter, wall: float) -> dict[str, Any]:
    """The summary of the session `it` after `wall` seconds of wall-clock time."""
    data: dict[str, Any] = {"robot": it.session.robot, "ticks": it.pool.time,
                            "session_wall_time_s": wall}
    for e in it.pool.entities.values():
        part = e.summary()
        if part:
            data.update(part)
    tasks: dict[str, float | None] = {}
    for e in it.pool.entities.values():
        for t in e.stack_tasks():
            try:
                tasks[t.name] = float(np.linalg.norm(it.value(f"{t.name}.error")))
            except SotError:
                tasks[t.name] = None
    data["tasks"] = tasks
    return data
