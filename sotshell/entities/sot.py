"""`SOT`: the stack of tasks (paper eq. 8-9): tasks by decreasing priority -> the joint velocity q̇.

    new SOT sot
    sot.push taskTwofeet
    sot.push taskCom
    plug sot.control OpenHRP.control

For tasks i = 1..n (top first) with J_i = task.jacobian and ė_i = task.task,
q̇_i = q̇_{i−1} + (J_i P_{i−1})⁺(ė_i − J_i q̇_{i−1}), q̇_0 = q0 (or 0), P_i the projector onto the null space of
(J_1 … J_i); the damped solve is `sotshell.solver.HierarchySolver`. Constraints (`addConstraint task`) come
before every task, with ė = 0: the motion stays in the null space of their Jacobians. Changing the stack
(push, pop, rm, up, down, clear) rebuilds the dependencies of `control`: the next tick uses the new stack.
`control` is written into one buffer (a consumer that keeps it copies it).

The hot path: a plain task (every row, no feed-forward, no output set to a constant: `Task.stackable`) is
stacked here straight from its features' jacobians and errors, ė = −λ·e computed in the stacked buffer, so
its own `jacobian` and `task` outputs are not computed each tick (they still are whenever read); the solver
then works in that one buffer. The numbers are those of the tasks' outputs (a test holds them equal through
every change), and a task tells its stacks when it stops or starts being plain.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import EntityArg, Size
from ..graph.signal import Output
from ..solver import HierarchySolver, LevelError
from .checks import MAX_DAMPING, finite, in_range
from .features.base import EMPTY, zeros

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from .task import Task


class SOT(Entity):
    """q̇ = the prioritised, damped solution of J_i q̇ = ė_i, tasks top first (eq. 8-9)."""

    class_name = "SOT"
    kind = "sot"
    doc = "stack of tasks: control = q̇ by strict priorities (push, pop, rm, up, down, display)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.stack: list[Task] = []  # top priority first
        self.constraints: list[Task] = []
        self.nb_joints: int | None = None
        self.damping = self.add_input("damping", types.DOUBLE, default=1e-6,
                                      doc="damping λ of the pseudo-inverses: σ/(σ²+λ²) (default 1e-6)",
                                      validator=in_range(0.0, MAX_DAMPING, "a damping"))
        self.q0 = self.add_input("q0", types.VECTOR, default=EMPTY, doc="initial velocity q̇_0 (default 0)",
                                 validator=finite(f"{name}.q0"))
        self.state = self.add_input("state", types.VECTOR, default=EMPTY,
                                    doc="the robot state: gives the size nv when the stack is empty")
        self.control = self.add_output("control", types.VECTOR, self._compute_control, (),
                                       doc="q̇ (size nv): the joint velocity realising the stack")
        self._solver: HierarchySolver | None = None
        self._out = np.zeros(0)
        self._levels: list[tuple[np.ndarray, np.ndarray] | tuple[np.ndarray, np.ndarray, float]] = []
        # the stack: each task, whether it is stackable, and then its features' (jacobian, error) outputs
        self._stacked: list[tuple[Task, bool, tuple[tuple[Output, Output], ...]]] = []
        self._jparts: list[np.ndarray] = []
        self._eparts: list[np.ndarray] = []
        self._jbuf = np.zeros((0, 0))
        self._ebuf = np.zeros(0)
        self._rebuild()

    # -- structure -----------------------------------------------------------------------------------------
    def _rebuild(self) -> None:
        """The dependencies of `control`: a stackable task (see `Task.stackable`) through its features'
        jacobians and errors and its gain, any other through its `jacobian` and `task` outputs."""
        deps: list = [self.damping, self.q0, self.state]
        for c in self.constraints:
            deps.append(c.jacobian)
        self._stacked = []
        for task in self.stack:
            stackable = task.stackable()
            pairs = tuple((f.jacobian, f.error) for f in task.features) if stackable else ()
            self._stacked.append((task, stackable, pairs))
            if stackable:
                deps += [f.jacobian for f in task.features] + [f.error for f in task.features]
                deps += [task.controlGain, task.damping]
            else:
                deps += [task.jacobian, task.task, task.damping]
        self.control.set_deps(deps)

    def task_changed(self, task: Task) -> None:
        """A task's features, selection or constants changed (called by the task)."""
        if task in self.stack or task in self.constraints:
            self._rebuild()

    def graph_clusters(self) -> list[tuple[str, list[Entity]]]:
        tasks = [t for t in self.stack if t.name in self.pool.entities]
        return [(f"{self.name} (stack)", tasks)] if tasks else []

    def graph_links(self) -> list[tuple[Entity, str]]:
        live = [t for t in self.stack if t.name in self.pool.entities]
        return [(c, "constraint") for c in self.constraints if c.name in self.pool.entities] + \
            ([(live[0], "stack")] if live else [])

    # -- the control law -----------------------------------------------------------------------------------
    def _size(self, t: int) -> int:
        """nv: `nbJoints`, else the size of `state`, else the width of the first jacobian with rows (read
        from the dependencies, pulled already), else the robot's."""
        if self.nb_joints is not None:
            return self.nb_joints
        s = self.state.value
        if s.size:
            return int(s.size)
        for c in self.constraints:
            n = _width(c.jacobian.value)
            if n:
                return n
        for task, stackable, pairs in self._stacked:
            for sig in [j for j, _ in pairs] if stackable else (task.jacobian,):
                n = _width(sig.value)
                if n:
                    return n
        from .dynamic import robot_of

        return robot_of(self.pool).nv

    def _compute_control(self, t: int) -> np.ndarray:
        """Stack (J_i, ė_i) top first into one buffer and solve eq. 8-9 into the output buffer.

        The jacobians and task vectors are stacked here, a stackable task's straight from its features
        (ė* = −λ·e, computed in the stacked buffer), so a tick makes one copy of them; the solver works in
        that buffer (`HierarchySolver.solve_stacked`). When it needs more than its fast path, or a size is
        wrong, the levels are given again from the tasks' own outputs (`solve`, which names the level)."""
        lam0 = self.damping.value
        jparts = self._jparts
        eparts = self._eparts
        jparts.clear()
        eparts.clear()
        rows: list[int] = []
        lams: list[float] = []
        gains: list[float] = []  # the factor of each level's stacked errors (1: a task vector already)
        for c in self.constraints:
            J = c.jacobian.value  # every signal read here is a dependency: pulled just before
            m = J.shape[0]
            if m:
                jparts.append(J)
                eparts.append(zeros(m))
                rows.append(m)
                lams.append(lam0)
                gains.append(1.0)
        for task, stackable, pairs in self._stacked:
            if stackable:
                mj = me = 0
                for jsig, esig in pairs:
                    J = jsig.value
                    e = esig.value
                    if J.shape[0]:  # (a joint-limit feature far from every limit has no row)
                        jparts.append(J)
                        mj += J.shape[0]
                    if e.shape[0]:
                        eparts.append(e)
                        me += e.shape[0]
                gain = -task.controlGain.value
            else:
                J = task.jacobian.value
                e = task.task.value
                mj, me = J.shape[0], e.shape[0]
                if mj:
                    jparts.append(J)
                if me:
                    eparts.append(e)
                gain = 1.0
            if mj != me:
                return self._solve_levels(t, self._size(t))  # names the task and what is wrong
            if mj:  # (a task of zero rows asks nothing)
                lam = task.damping.value
                if not math.isfinite(lam):
                    return self._solve_levels(t, self._size(t))
                rows.append(mj)
                lams.append(lam if lam > 0 else lam0)
                gains.append(gain)
        # nv as `_size` finds it: the first jacobian with rows is the first part
        if self.nb_joints is None and not self.state.value.size and jparts and jparts[0].ndim == 2:
            n = jparts[0].shape[1]
        else:
            n = self._size(t)
        solver, q0 = self._solver_and_q0(n)
        total = sum(rows)
        if total == 0 or not (lam0 >= 0.0 and math.isfinite(lam0)):
            return self._solve_levels(t, n)
        if q0 is not None and not np.isfinite(q0).all():
            return self._solve_levels(t, n)
        if self._jbuf.shape[0] < total or self._jbuf.shape[1] != n:
            self._jbuf = np.empty((max(total, 2 * self._jbuf.shape[0]), n))
            self._ebuf = np.empty(self._jbuf.shape[0])
        jb = self._jbuf[:total]
        eb = self._ebuf[:total]
        try:
            np.concatenate(jparts, out=jb)
            np.concatenate(eparts, out=eb)
        except ValueError:  # a jacobian of another width, a task vector that is not a vector
            return self._solve_levels(t, n)
        g0 = gains[0]
        if gains.count(g0) == len(gains):  # one gain for every level (the usual script): one product
            if g0 != 1.0:
                eb *= g0
        else:
            r0 = 0
            for m, g in zip(rows, gains):
                if g != 1.0:
                    seg = eb[r0 : r0 + m]
                    seg *= g
                r0 += m
        qd = solver.solve_stacked(jb, eb, tuple(rows), tuple(lams), q0, out=self._out)
        if qd is None:
            return self._solve_levels(t, n)
        return qd

    def _solver_and_q0(self, n: int) -> tuple[HierarchySolver, np.ndarray | None]:
        """The solver for n degrees of freedom (made again when n changes) and q0 (None when not given)."""
        solver = self._solver
        if solver is None or solver.n != n:
            solver = self._solver = HierarchySolver(n)
            self._out = np.zeros(n)
        q0 = self.q0.value
        if q0.size == 0:
            return solver, None
        if q0.shape != (n,):
            raise ArgError(f"{self.name}.q0 has size {q0.size} but the stack has {n} degrees of freedom")
        return solver, q0

    def _solve_levels(self, t: int, n: int) -> np.ndarray:
        """The levels from the tasks' `jacobian` and `task` outputs, solved by `HierarchySolver.solve`
        (every path; a level it refuses is named by its task)."""
        levels = self._levels
        levels.clear()
        # (refresh: a stackable task's outputs are not dependencies of `control`; brought up to date here as
        # `control` itself is, whether this is a tick or a user's read at the same time)
        for c in self.constraints:
            J = c.jacobian.refresh(t)
            if J.shape[0]:
                levels.append((J, zeros(J.shape[0])))
        for task in self.stack:
            J = task.jacobian.refresh(t)
            if J.shape[0]:  # a task of zero rows asks nothing
                e = task.task.refresh(t)
                lam = task.damping.value
                levels.append((J, e, lam) if lam > 0 else (J, e))
        solver, q0 = self._solver_and_q0(n)
        try:
            return solver.solve(levels, self.damping.value, q0, out=self._out)
        except LevelError as e:  # name the task instead of the level number
            self._explain(t, n)
            who = _level_name(self, e.level, levels)
            raise ArgError(f"{self.name}: {f'task {who}: {e.reason}' if who else e}") from None
        except ValueError as e:
            raise ArgError(f"{self.name}: {e}") from None

    def _explain(self, t: int, n: int) -> None:
        """Raise the ArgError for the first task whose jacobian or task vector has the wrong size."""
        for task in self.constraints + self.stack:
            J = task.jacobian.value
            if not J.shape[0]:
                continue
            if J.ndim != 2 or J.shape[1] != n:
                raise ArgError(f"{self.name}: task {task.name} has a jacobian of "
                               f"{J.shape[1] if J.ndim == 2 else 1} columns but the stack has {n} degrees of "
                               f"freedom{' (nbJoints)' if self.nb_joints is not None else ''}")
            if task in self.stack and task.task.value.shape[0] != J.shape[0]:
                task.check_rows(t)
                raise ArgError(f"{self.name}: task {task.name} has a task vector of size "
                               f"{task.task.value.size} but a jacobian of {J.shape[0]} rows")

    # -- commands ------------------------------------------------------------------------------------------
    def _index(self, task: Task) -> int:
        if task not in self.stack:
            raise ArgError(f"task {task.name} is not in the stack {self.name} "
                           f"({', '.join(t.name for t in self.stack) or 'empty'})")
        return self.stack.index(task)

    @command("push", Arg("task", EntityArg("task")), help="Add a task at the bottom (lowest priority).")
    def push(self, task: Task) -> None:
        if task in self.stack:
            raise ArgError(f"task {task.name} is already in the stack {self.name}")
        self.stack.append(task)
        self._rebuild()

    @command("pop", help="Remove the task pushed last (the lowest priority).")
    def pop(self) -> None:
        if not self.stack:
            raise ArgError(f"the stack {self.name} is empty: nothing to pop")
        self.stack.pop()
        self._rebuild()

    @command("rm", Arg("task", EntityArg("task")), help="Remove a task from the stack.", aliases=("remove",))
    def rm(self, task: Task) -> None:
        del self.stack[self._index(task)]
        self._rebuild()

    @command("up", Arg("task", EntityArg("task")), help="Raise a task's priority by one.")
    def up(self, task: Task) -> None:
        i = self._index(task)
        if i > 0:
            self.stack[i - 1], self.stack[i] = self.stack[i], self.stack[i - 1]
            self._rebuild()

    @command("down", Arg("task", EntityArg("task")), help="Lower a task's priority by one.")
    def down(self, task: Task) -> None:
        i = self._index(task)
        if i < len(self.stack) - 1:
            self.stack[i + 1], self.stack[i] = self.stack[i], self.stack[i + 1]
            self._rebuild()

    @command("clear", help="Empty the stack.")
    def clear(self) -> None:
        self.stack.clear()
        self._rebuild()

    @command("addConstraint", Arg("task", EntityArg("task")),
             help="A constraint above every task: the motion keeps J q̇ = 0 for its jacobian.")
    def add_constraint(self, task: Task) -> None:
        if task in self.constraints:
            raise ArgError(f"{task.name} is already a constraint of {self.name}")
        self.constraints.append(task)
        self._rebuild()

    @command("clearConstraint", help="Remove every constraint.")
    def clear_constraint(self) -> None:
        self.constraints.clear()
        self._rebuild()

    @command("nbJoints", Arg("n", Size(1)), help="The size of q̇ (else from state, a jacobian, or the robot).")
    def set_nb_joints(self, n: int) -> None:
        self.nb_joints = n
        self.control.invalidate()

    def stack_tasks(self) -> list[Task]:
        """The constraints then the tasks, top priority first (for the run summary's final errors)."""
        return list(self.constraints) + list(self.stack)

    @command("display", help="The stack, top priority first.")
    def display_stack(self) -> str:
        if not self.stack and not self.constraints:
            return f"{self.name}: empty stack"
        lines = [f"{self.name}: {len(self.stack)} task{'s' if len(self.stack) != 1 else ''}, top first"]
        for c in self.constraints:
            lines.append(f"  constraint {c.name}")
        for i, task in enumerate(self.stack, 1):
            try:
                e = task.error.refresh(self.pool.time)
                info = f" ({e.shape[0]} rows, |e| = {np.linalg.norm(e):.3g})"
            except (ArgError, ValueError) as err:  # not computable yet (an unplugged input): say why
                info = f" (not computable now: {err})"
            lines.append(f"  {i}. {task.name}{info}")
        return "\n".join(lines)

    def display(self) -> str:
        return super().display() + "\n" + self.display_stack()

    def on_destroy(self) -> None:
        self.stack.clear()
        self.constraints.clear()

    def forget(self, other: Entity) -> None:
        """A destroyed task leaves the stack."""
        super().forget(other)
        changed = False
        if other in self.stack:
            self.stack.remove(other)
            changed = True
        if other in self.constraints:
            self.constraints.remove(other)
            changed = True
        if changed:
            self._rebuild()


def _width(j: np.ndarray | None) -> int:
    """The number of columns of a jacobian with rows, else 0."""
    return int(j.shape[1]) if j is not None and j.ndim == 2 and j.shape[0] else 0


def _level_name(sot: SOT, k: int, levels: list) -> str | None:
    """The task behind solver level k (the levels list as built by `_compute_control`)."""
    if not 0 <= k < len(levels):
        return None
    J = levels[k][0]
    for task in sot.constraints + sot.stack:
        if task.jacobian.value is J:
            return task.name
    return None
