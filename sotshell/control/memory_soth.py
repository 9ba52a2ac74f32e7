"""`MemoryTaskSOTH` (sot-core 2010's SotH::MemoryTaskSOTH): what an HQP stack did with each task, for traces.

    soth.fillMemorySignal 1                   # before or after the pushes
    soth.push taskHand
    tr.add taskHand_memSOTH.JK J1             # the rows the solve used for that task (m x n)
    tr.add taskHand_memSOTH.diff diff1        # how far the control is from each of its rows

With `fillMemorySignal` on, a `SOTH` (or `SolverKine`) keeps one entity `<task>_memSOTH` per task of its stack
(made when the flag is set and at each push while it is on) and writes into it after every control: `JK`, the
task's rows as the solve used them (the joint mask of a bounded task applied), and `diff`, for each row i with
u the control: an equality row's ė*_i − (JK u)_i, a bounded row's min((JK u)_i − lo_i, hi_i − (JK u)_i)
(negative: the bound is violated; an open side counts as +inf). The formulas are sot-core 2010's (sot-h.cpp).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..graph import Entity, types

if TYPE_CHECKING:
    from ..graph.pool import Pool

SUFFIX = "_memSOTH"  # sot-core's name of a task's memory entity: task.getName() + "_memSOTH"


class MemoryTaskSOTH(Entity):
    """JK and diff of one task of an HQP stack, written by the stack after each control (fillMemorySignal)."""

    class_name = "MemoryTaskSOTH"
    doc = "what a SOTH stack did with one task (fillMemorySignal): JK, its rows, and diff, the control's residuals"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.JK = self.add_output("JK", types.MATRIX, None, doc="the task's rows as the solve used them (m x n)")
        self.diff = self.add_output("diff", types.VECTOR, None,
                                    doc="per row: ė* − JK·u (equality), min(JK·u − lo, hi − JK·u) (bounds)")

    def write(self, jk: np.ndarray, lo: np.ndarray, hi: np.ndarray, bounded: bool, u: np.ndarray, t: int) -> None:
        """Publish the rows `jk` (copied) and their residuals for the control u at time t: lo = hi = ė* on the
        rows of an equality task, its bounds on a bounded task's (an open side is ±inf: the other side counts)."""
        jku = jk @ u
        diff = np.minimum(jku - lo, hi - jku) if bounded else lo - jku
        self.JK.publish(jk.copy(), t)
        self.diff.publish(diff, t)


def memory_name(task: Entity) -> str:
    return task.name + SUFFIX


def make_memories(pool: Pool, tasks: Sequence[Entity]) -> None:
    """The memory entity of each task, made where it is missing (a name taken by another class is left to it)."""
    for task in tasks:
        if memory_name(task) not in pool.entities:
            pool.create(MemoryTaskSOTH.class_name, memory_name(task))


def fill_memories(pool: Pool, tasks: Sequence[Entity], J: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                  rows: Sequence[int], bounded: Sequence[bool], u: np.ndarray, t: int) -> None:
    """Write each task's rows of the stacked J, lo, hi (levels in `tasks`' order, `rows[i]` rows each,
    `bounded[i]`: whether they are bounds) and the residuals of the control u into its memory entity, where it
    has one."""
    r0 = 0
    for task, m, b in zip(tasks, rows, bounded):
        mem = pool.entities.get(memory_name(task))
        if isinstance(mem, MemoryTaskSOTH):
            mem.write(J[r0:r0 + m], lo[r0:r0 + m], hi[r0:r0 + m], b, u, t)
        r0 += m
