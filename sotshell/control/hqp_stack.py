"""A stack of tasks with inequalities: its levels read as bounded rows and solved by `HQPSolver`.

`SOT._compute_control` comes here when one of its tasks (or constraints) gives bounds (`bounded`, a
`control.inequality` task) or the stack always solves the HQP (SolverKine, SOTH); a stack of equalities only
keeps the equality solver's path. Levels, top first: the constraints (J q̇ = 0), then each task: an equality
task's rows with lo = hi = its `task` output (ė*), a bounded task's rows with its bounds. A task's joint
selection (`controlSelec`) zeroes the other joints' columns, its `damping` (when positive) replaces the stack's.
The exact engine keeps its active set from tick to tick (the warm start of soth and sot-dyninv's SolverKine).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from .hqp import HQPSolver
from .memory_soth import fill_memories
from .solver import LevelError
from .stacked import StackedRows

if TYPE_CHECKING:
    from ..graph.entity import Entity


DEFAULT_ENGINE = "hybrid"
"""The HQP engine of a stack (SolverKine/SOTH: `setEngine`): "hybrid", the exact engine's warm start and DAQP where
it fails (the strict optimum where the warm start holds, DAQP's to its tolerance on the other ticks); "daqp": DAQP's
hierarchical QP alone (with the levels it cannot meet solved again as the hierarchy measures them); "exact":
`control.hqp`'s own search (matches the level-by-level reference to 1e-8 on random hierarchies where DAQP 0.11 does
not: benchmarks/results/bench_hqp.txt). The default since stop 47, when the hybrid's back-offs were made to follow
the failures (`control.hqp`'s HYBRID_*): ticked in turns, its median tick 0.66-0.81 of DAQP's on talos-limits and
0.93-0.95 on reach-far, its p99 1.1-1.2 x (docs/inequalities.md). Until then "daqp", whose tails were the shorter
where the active set changes every few ticks."""


def is_bounded(task: object) -> bool:
    """Whether a task gives bounds rather than ė* (the tasks of `control.inequality`)."""
    return bool(getattr(task, "bounded", False))


def hqp_control(sot: Entity, t: int) -> np.ndarray:
    """q̇ of the stack's hierarchy of equalities and bounds at time t (into the stack's output buffer). `sot` is
    the SOT entity (control/sot.py, which calls this when a level carries bounds: it is not imported here, so
    that the stack and its HQP path make no import circle).

    The rows go through a `StackedRows` buffer of the stack's own (kept from tick to tick, as the equality
    path's): an equality task writes its rows there (`Task.write_rows`: its features' values and its law, the
    numbers of its `jacobian` and `task` outputs without computing them), a bounded task its jacobian and
    bounds; then one copy into the stacked J, lo, hi the solver reads."""
    lam0 = sot.damping.value
    if not (lam0 >= 0.0 and math.isfinite(lam0)):
        raise ArgError(f"{sot.name}.damping must be finite and >= 0, got {lam0}")
    n = sot.nb_joints if sot.nb_joints is not None else sot.state.value.size
    tasks = sot.constraints + sot.stack if sot.constraints else sot.stack
    buf: StackedRows | None = getattr(sot, "_hqp_rows", None)
    if buf is None:
        buf = sot._hqp_rows = StackedRows()
    buf.reset(n)
    bounds: list[tuple[np.ndarray, np.ndarray] | None] = []
    lams: list[float] = []
    ncons = len(sot.constraints)
    for i, task in enumerate(tasks):
        if is_bounded(task):
            J, lo, hi = task.bounds(t)
            mask = task._joint_mask(buf.n or J.shape[1]) if J.shape[0] else None
            buf.add_level((J,), (lo,), 1.0, None, mask)
            bounds.append((lo, hi))
        else:
            task.write_rows(buf, t)
            if i < ncons:
                buf.set_constraint()  # J q̇ = 0
            bounds.append(None)
        if i >= ncons:
            lam = task.damping.value
            lams.append(lam if lam > 0 else lam0)
        else:
            lams.append(lam0)
    rows = buf.row_counts()
    total = sum(rows)
    lo, hi = _bound_buffers(sot, total)
    J = _assemble(sot, buf, bounds, lo, hi) if total else None
    if J is None:  # (no rows, or parts that do not fit: the buffer's own assembly names the task)
        J, e = sot.assemble_levels(buf, tasks, t)  # (the buffer's errors said with their task)
        r0 = 0
        for m, b in zip(rows, bounds):
            r1 = r0 + m
            if b is None:  # an equality level: lo = hi = ė*
                lo[r0:r1] = e[r0:r1]
                hi[r0:r1] = e[r0:r1]
            else:
                lo[r0:r1] = b[0]
                hi[r0:r1] = b[1]
            r0 = r1
    n = buf.n
    if not n:
        from ..robots.dynamic import robot_of

        n = robot_of(sot.pool).nv
    if not total:
        J = np.zeros((0, n))
    return hqp_solve(sot, t, J, lo, hi, rows, tuple(lams), n, [b is not None for b in bounds])


def hqp_solve(sot: Entity, t: int, J: np.ndarray, lo: np.ndarray, hi: np.ndarray, rows: tuple[int, ...],
              lams: tuple[float, ...], n: int, bounded: list[bool]) -> np.ndarray:
    """The HQP of the stacked levels (J, lo ≤ J q̇ ≤ hi: lo = hi = ė* on an equality level; `rows[i]` rows each,
    damping `lams[i]`, `bounded[i]` whether level i gives bounds) on n degrees of freedom, into the stack's output
    buffer: the one solve of `hqp_control` and of the compiled stack (control/stack_program.py)."""
    engine = getattr(sot, "hqp_engine", DEFAULT_ENGINE)
    solver: HQPSolver | None = getattr(sot, "_hqp", None)
    if solver is None or solver.n != n or solver.engine != engine:
        solver = sot._hqp = HQPSolver(n, engine=engine)
    if getattr(sot, "_debug_next", False):
        solver.debug = True
        sot._debug_next = False
    debug = solver.debug
    free = getattr(sot, "free_floating", True)
    out = sot._out
    if free and out.shape != (n,):
        out = sot._out = np.zeros(n)
    try:
        qd = solver.solve(J, lo, hi, rows, lams, sot._q0(n), out=out if free else None)
    except LevelError as err:
        tasks = sot.constraints + sot.stack
        who = tasks[err.level].name if 0 <= err.level < len(tasks) else None
        raise ArgError(f"{sot.name}: {f'task {who}: {err.reason}' if who else err}") from None
    if getattr(sot, "fill_memory", False):  # SOTH.fillMemorySignal: each task's rows and residuals, for traces
        ncons = len(sot.constraints)
        r = sum(rows[:ncons])
        fill_memories(sot.pool, sot.stack, J[r:], lo[r:], hi[r:], rows[ncons:], bounded[ncons:],
                      out if free else qd, t)
    if debug:
        lines = solver.trace or ["(the last active set was right: no search)"]
        sot.pool.session.note(f"{sot.name}: solve at t = {t} ({solver.path}):\n  " + "\n  ".join(lines))
    if free:
        return out
    qd = qd[6:]
    if out.shape != qd.shape:
        out = sot._out = np.zeros(qd.shape)
    out[...] = qd
    return out


def _assemble(sot: Entity, buf: StackedRows, bounds: list, lo: np.ndarray, hi: np.ndarray) -> np.ndarray | None:
    """The levels' rows copied once into the stack's J buffer, their ė* (scale·e + offset, as
    `StackedRows.assemble` computes it) or bounds into lo and hi: the errors are concatenated into lo, then each
    equality level's law is applied there and copied to hi, each bounded level's bounds written over. None when
    the parts do not fit (the caller then lets `StackedRows.assemble` say which task)."""
    jparts = buf.jparts
    n = buf.n or (jparts[0].shape[1] if jparts[0].ndim == 2 else 0)
    total = lo.shape[0]
    Jb = getattr(sot, "_hqp_J", None)
    if Jb is None or Jb.shape != (total, n):
        Jb = sot._hqp_J = np.empty((total, n))
    try:
        np.concatenate(jparts, out=Jb)
        np.concatenate(buf.eparts, out=lo)
    except ValueError:
        return None
    r0 = 0
    for (m, scale, offset, mask), b in zip(buf.levels, bounds):
        r1 = r0 + m
        if m:
            if b is None:
                seg = lo[r0:r1]
                if scale == 0.0:
                    seg[:] = 0.0
                elif scale != 1.0:
                    seg *= scale
                if offset is not None:
                    if offset.shape != (m,):
                        return None
                    seg += offset
                hi[r0:r1] = seg
            else:
                lo[r0:r1] = b[0]
                hi[r0:r1] = b[1]
            if mask is not None:
                seg = Jb[r0:r1]
                seg *= mask
        r0 = r1
    buf.n = n
    return Jb


def _bound_buffers(sot: Entity, total: int) -> tuple[np.ndarray, np.ndarray]:
    """The stack's lo and hi buffers of `total` rows (kept from tick to tick)."""
    lo = getattr(sot, "_hqp_lo", None)
    if lo is None or lo.shape[0] != total:
        lo = sot._hqp_lo = np.empty(total)
        sot._hqp_hi = np.empty(total)
    return lo, sot._hqp_hi
