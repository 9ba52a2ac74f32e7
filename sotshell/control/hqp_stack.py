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
from .solver import LevelError

if TYPE_CHECKING:
    from ..graph.entity import Entity


DEFAULT_ENGINE = "daqp"
"""The HQP engine of a stack (SolverKine/SOTH: `setEngine`): DAQP's hierarchical QP, the fastest on robot stacks
(benchmarks/results/bench_limits.txt); "exact": `control.hqp`'s own search (matches the level-by-level
reference to 1e-8 on random hierarchies where DAQP 0.11 does not: benchmarks/results/bench_hqp.txt)."""


def is_bounded(task: object) -> bool:
    """Whether a task gives bounds rather than ė* (the tasks of `control.inequality`)."""
    return bool(getattr(task, "bounded", False))


def hqp_control(sot: Entity, t: int) -> np.ndarray:
    """q̇ of the stack's hierarchy of equalities and bounds at time t (into the stack's output buffer). `sot` is
    the SOT entity (control/sot.py, which calls this when a level carries bounds: it is not imported here, so
    that the stack and its HQP path make no import circle)."""
    lam0 = sot.damping.value
    if not (lam0 >= 0.0 and math.isfinite(lam0)):
        raise ArgError(f"{sot.name}.damping must be finite and >= 0, got {lam0}")
    n = sot.nb_joints if sot.nb_joints is not None else sot.state.value.size
    tasks = sot.constraints + sot.stack
    js: list[np.ndarray] = []
    los: list[np.ndarray] = []
    his: list[np.ndarray] = []
    rows: list[int] = []
    lams: list[float] = []
    ncons = len(sot.constraints)
    for i, task in enumerate(tasks):
        if is_bounded(task):
            J, lo, hi = task.bounds(t)
        else:
            J = task.jacobian(t)
            lo = hi = np.zeros(J.shape[0]) if i < ncons else task.task(t)
            if J.ndim != 2 or lo.shape != (J.shape[0],):
                raise ArgError(f"{sot.name}: task {task.name}: task vector of size {lo.size} but a jacobian of "
                               f"shape {J.shape}")
        if not n and J.shape[0]:
            n = J.shape[1]
        if J.shape[0] and J.shape[1] != n:
            raise ArgError(f"{sot.name}: task {task.name} has a jacobian of {J.shape[1]} columns but the stack has "
                           f"{n} degrees of freedom{' (nbJoints)' if sot.nb_joints is not None else ''}")
        mask = task._joint_mask(n) if J.shape[0] else None
        if mask is not None:
            J = J * mask
        js.append(J)
        los.append(lo)
        his.append(hi)
        rows.append(J.shape[0])
        lam = task.damping.value if i >= ncons else 0.0
        lams.append(lam if lam > 0 else lam0)
    if not n:
        from ..robots.dynamic import robot_of

        n = robot_of(sot.pool).nv
    solver: HQPSolver | None = getattr(sot, "_hqp", None)
    engine = getattr(sot, "hqp_engine", DEFAULT_ENGINE)
    if solver is None or solver.n != n or solver.engine != engine:
        solver = sot._hqp = HQPSolver(n, engine=engine)
    if getattr(sot, "_debug_next", False):
        solver.debug = True
        sot._debug_next = False
    if sum(rows):
        J = np.concatenate(js) if len(js) > 1 else js[0]
        lo = np.concatenate(los) if len(los) > 1 else los[0]
        hi = np.concatenate(his) if len(his) > 1 else his[0]
    else:
        J, lo, hi = np.zeros((0, n)), np.zeros(0), np.zeros(0)
    debug = solver.debug
    try:
        qd = solver.solve(J, lo, hi, tuple(rows), tuple(lams), sot._q0(n))
    except LevelError as err:
        who = tasks[err.level].name if 0 <= err.level < len(tasks) else None
        raise ArgError(f"{sot.name}: {f'task {who}: {err.reason}' if who else err}") from None
    if debug:
        lines = solver.trace or ["(the last active set was right: no search)"]
        sot.pool.session.note(f"{sot.name}: solve at t = {t} ({solver.path}):\n  " + "\n  ".join(lines))
    out = sot._out
    if not getattr(sot, "free_floating", True):
        qd = qd[6:]
    if out.shape != qd.shape:
        out = sot._out = np.zeros(qd.shape)
    out[...] = qd
    return out
