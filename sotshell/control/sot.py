"""`SOT`: the stack of tasks (paper eq. 8-9): tasks by decreasing priority -> the joint velocity q̇.

    new SOT sot
    sot.push taskTwofeet
    sot.push taskCom
    plug sot.control OpenHRP.control

For tasks i = 1..n (top first) with J_i = task.jacobian and ė_i = task.task,
q̇_i = q̇_{i−1} + (J_i P_{i−1})⁺(ė_i − J_i q̇_{i−1}), q̇_0 = q0 (or 0), P_i the projector onto the null space of
(J_1 … J_i); the damped solve is `sotshell.control.solver.HierarchySolver`. Constraints (`addConstraint task`) come
before every task, with ė = 0: the motion stays in the null space of their Jacobians. Changing the stack
(push, pop, rm, up, down, clear) rebuilds the dependencies of `control`: the next tick uses the new stack.
`control` is written into one buffer (a consumer that keeps it copies it).

The hot path: once the graph under the stack has held for a tick, `control` is the compiled stack
(control/stack_program.py): each feature's rows written straight into one buffer by its kernel (or its outputs
copied), the laws, the solve, the same bits as the general path below; `compile false` keeps the general path. On
the general path a plain task (every row, no output set to a constant: `Task.stackable`) is stacked here straight
from its features' jacobians and errors, ė = −λ·e computed in the stacked buffer, so its own `jacobian` and `task`
outputs are not computed each tick (they still are whenever read); the solver then works in that one buffer. The
numbers are those of the tasks' outputs (a test holds them equal through every change), and a task tells its
stacks when it stops or starts being plain.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Bool, EntityArg, Size, Word
from .hqp_stack import hqp_control, is_bounded
from .solver import HierarchySolver, LevelError
from .stack_program import StackProgram, program_inputs
from .stacked import RowsError, StackedRows, WidthError
from ..graph.checks import MAX_DAMPING, finite, in_range
from .features.base import EMPTY

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from .task import Task


class SOT(Entity):
    """q̇ = the prioritised, damped solution of J_i q̇ = ė_i, tasks top first (eq. 8-9)."""

    class_name = "SOT"
    kind = "sot"
    #: whether a new stack compiles (`compile`): a benchmark sets it False to time the general path alone
    compile_default = True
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
        self.constraint = self.add_output("constraint", types.MATRIX, self._compute_constraint, (),
                                          doc="2010: the projector I − J⁺J onto the constraints' null space "
                                              "(nv x nv; the identity without constraint)")
        self._solver: HierarchySolver | None = None
        self._out = np.zeros(0)
        self._rows = StackedRows()
        self.compiles = self.compile_default  # `compile`: whether a program may be made
        self._watched: list = []  # the features' outputs whose invalidation invalidates `control` (`_watch`)
        self._program: StackProgram | None = None  # the compiled stack (control/stack_program.py), when made
        self._program_deps = False  # whether `control` depends on the features' inputs (a program may run)
        self._program_wait = 1  # general ticks before the next program is made
        self._program_backoff = 1
        self._program_start = 0  # program_ticks when the program was made
        self.program_ticks = 0  # ticks the compiled stack computed (the others took the general path)
        self._rebuild()

    # -- structure -----------------------------------------------------------------------------------------
    def rebuild(self) -> None:  # (Entity's hook: after a rolled-back command)
        self._rebuild()

    def _rebuild(self) -> None:
        """The dependencies of `control`: what each task reads to write its rows (`Task.stack_signals`)."""
        deps: list = [self.damping, self.q0, self.state]
        self._bounded = getattr(self, "always_hqp", False) or any(map(is_bounded, self.constraints + self.stack))
        self._drop_program(rewired=True)
        inputs = program_inputs(self) if self.compiles else None
        self._program_deps = inputs is not None
        self._watch(inputs is not None)
        if inputs is not None:  # what the features read: a tick then pulls no feature output (stack_program.py)
            deps += inputs
        else:
            for task in self.constraints + self.stack:
                deps += task.stack_signals()
                deps.append(task.damping)
        self.control.set_deps(list(dict.fromkeys(deps)))  # (each once: op-points of one Dynamic share its kinematics)
        self.constraint.set_deps([self.state] + [c.jacobian for c in self.constraints])

    def _watch(self, on: bool) -> None:
        """Watch the outputs of the stacked features (while `control` reads their inputs instead): a feature that
        invalidates them (a command that changes its maths, e.g. `frame`) invalidates the control too."""
        for o in self._watched:
            if self.control in o.watchers:
                o.watchers.remove(self.control)
        self._watched = [o for task in self.constraints + self.stack for f in task.features
                         for o in (f.error, f.jacobian, f.errordot)] if on else []
        for o in self._watched:
            o.watchers.append(self.control)

    def _task_changed(self, task: Entity) -> None:
        """A task's features, feed-forward or constants changed (the task notifies its subscribers)."""
        if task in self.stack or task in self.constraints:
            self._rebuild()

    def _hold(self, task: Task) -> None:
        task.subscribe(self._task_changed)
        self._rebuild()

    def _release(self, task: Task) -> None:
        if task not in self.stack and task not in self.constraints:
            task.unsubscribe(self._task_changed)
        self._rebuild()

    def graph_clusters(self) -> list[tuple[str, list[Entity]]]:
        tasks = [t for t in self.stack if t.name in self.pool.entities]
        return [(f"{self.name} (stack)", tasks)] if tasks else []

    def graph_links(self) -> list[tuple[Entity, str]]:
        live = [t for t in self.stack if t.name in self.pool.entities]
        return [(c, "constraint") for c in self.constraints if c.name in self.pool.entities] + \
            ([(live[0], "stack")] if live else [])

    # -- the control law -----------------------------------------------------------------------------------
    def assemble_levels(self, buf: StackedRows, tasks: list, t: int) -> tuple[np.ndarray, np.ndarray]:
        """`buf.assemble()`, its errors said with the task they come from (level i is `tasks[i]`): the one
        place for both the equality path and the HQP path (control/hqp_stack.py)."""
        try:
            return buf.assemble()
        except RowsError as err:
            task = tasks[err.level]
            if not is_bounded(task):
                task.check_rows(t)  # names the feature
            raise ArgError(f"{self.name}: task {task.name}: {err}") from None
        except WidthError as err:
            raise ArgError(f"{self.name}: task {tasks[err.level].name} has a jacobian of {err.cols} columns but "
                           f"the stack has {err.n} degrees of freedom"
                           f"{' (nbJoints)' if self.nb_joints is not None else ''}") from None
        except ValueError as err:
            if len(err.args) > 1:
                raise ArgError(f"{self.name}: task {tasks[err.args[1]].name}: {err.args[0]}") from None
            raise

    def _compute_control(self, t: int) -> np.ndarray:
        """Each constraint then each task, top first, writes its rows into one buffer; eq. 8-9 solved there: by
        the compiled stack once the graph under it has held for a tick, else by the general path."""
        lam0 = self.damping.value
        if not (lam0 >= 0.0 and math.isfinite(lam0)):
            raise ArgError(f"{self.name}.damping must be finite and >= 0, got {lam0}")
        program = self._program
        if program is not None:
            try:
                u = program.run(t, lam0)
            except Exception:  # noqa: BLE001 - stale, or an error that the general path names as it always did
                self._drop_program(not program.holds())
            else:
                self.program_ticks += 1
                return u
        # a task with inequalities: the hierarchical QP (control.hqp_stack); else the equality solver
        general = self._hqp_control if self._bounded else self._general_control
        if not self._program_deps:
            return general(t, lam0)
        tasks = self.constraints + self.stack
        for task in tasks:  # (control depends on the features' inputs: their outputs are pulled here, as a
            for sig in task.stack_signals():  # user's read does: checked against their inputs even at time t)
                sig.refresh(t)
        u = general(t, lam0)
        self._program_wait -= 1
        if self._program_wait <= 0:
            self._make_program()
        return u

    def _hqp_control(self, t: int, lam0: float) -> np.ndarray:
        return hqp_control(self, t)

    def _make_program(self) -> None:
        """The compiled stack for the graph as it is now (none while the stack has no row)."""
        self._program_wait = self._program_backoff
        rows = getattr(self, "_hqp_rows", None) if self._bounded else self._rows
        n = rows.n if rows is not None else 0
        if n:
            try:
                program = StackProgram(self, n)
            except Exception:  # noqa: BLE001 - a feature's kernel could not be made: the general path goes on
                self._program_backoff = min(2 * self._program_backoff, 1024)
                return
            if program.J.shape[0]:
                self._program = program
                self._program_start = self.program_ticks

    def _drop_program(self, rewired: bool) -> None:
        """The compiled stack no longer fits (the graph changed, or a check or an error of the tick): the general
        path until it is made again, after one general tick (more, doubling, while programs last under 2 ticks:
        a graph that changes every tick is not compiled for nothing)."""
        program = self._program
        self._program = None
        if program is not None and self.program_ticks - self._program_start < 2:
            self._program_backoff = min(2 * self._program_backoff, 1024)
        elif program is not None or rewired:
            self._program_backoff = 1
        self._program_wait = self._program_backoff

    def _general_control(self, t: int, lam0: float) -> np.ndarray:
        """The general path: each task's `write_rows` into `StackedRows`, `assemble`, the solve."""
        buf = self._rows
        buf.reset(self.nb_joints if self.nb_joints is not None else self.state.value.size)
        lams: list[float] = []
        for task in self.constraints:
            task.write_rows(buf, t)
            buf.set_constraint()  # J q̇ = 0
            lams.append(lam0)
        for task in self.stack:
            task.write_rows(buf, t)
            lam = task.damping.value
            if not math.isfinite(lam):
                raise ArgError(f"{self.name}: task {task.name} has a damping of {lam}")
            lams.append(lam if lam > 0 else lam0)
        tasks = self.constraints + self.stack if self.constraints else self.stack
        J, e = self.assemble_levels(buf, tasks, t)
        n = buf.n
        if not n:  # nothing written, no size given: the robot's
            from ..robots.dynamic import robot_of

            n = robot_of(self.pool).nv
        try:
            return self.solve_rows(J, e, buf.row_counts(), tuple(lams), n)
        except LevelError as err:  # name the task instead of the level number
            who = tasks[err.level].name if 0 <= err.level < len(tasks) else None
            raise ArgError(f"{self.name}: {f'task {who}: {err.reason}' if who else err}") from None

    def _compute_constraint(self, t: int) -> np.ndarray:
        """sot-core's constraintSOUT: what the constraints leave free, P = I − J⁺J of their stacked Jacobians
        (read by 2010 scripts; not on the tick's path)."""
        n = self.nb_joints if self.nb_joints is not None else self.state.value.size
        if not n:
            from ..robots.dynamic import robot_of

            n = robot_of(self.pool).nv
        given = [(c.name, np.asarray(c.jacobian.value, dtype=float)) for c in self.constraints]
        given = [(name, j) for name, j in given if j.size]
        if not given:
            return np.eye(n)
        bad = [name for name, j in given if j.ndim != 2 or j.shape[1] != n]
        if bad:
            raise ArgError(f"{self.name}.constraint: the jacobian of {bad[0]} does not have {n} columns")
        J = np.vstack([j for _, j in given])
        return np.eye(n) - np.linalg.pinv(J) @ J

    def solve_rows(self, J: np.ndarray, e: np.ndarray, rows: tuple[int, ...], lams: tuple[float, ...],
                   n: int) -> np.ndarray:
        """q̇ for the stacked levels (J, ė: `rows[i]` rows each, damping `lams[i]`) on n degrees of freedom,
        into the output buffer. The one solve of the stack: a subclass with another solver overrides it."""
        solver = self._solver
        if solver is None or solver.n != n:
            solver = self._solver = HierarchySolver(n)
            self._out = np.zeros(n)
        return solver.solve_stacked(J, e, rows, lams, self._q0(n), out=self._out)

    def _q0(self, n: int) -> np.ndarray | None:
        """The free motion q0 of eq. 9 (None when not given), checked against the stack's size."""
        q0 = self.q0.value
        if q0.size == 0:
            return None
        if q0.shape != (n,):
            raise ArgError(f"{self.name}.q0 has size {q0.size} but the stack has {n} degrees of freedom")
        if not np.isfinite(q0).all():
            raise ArgError(f"{self.name}.q0 contains NaN or inf")
        return q0

    @property
    def solver(self) -> HierarchySolver | None:
        """The solver of the last control (its `path`, `ranks`, `nullity` describe that solve), None before."""
        return self._solver

    # -- commands ------------------------------------------------------------------------------------------
    def _index(self, task: Task) -> int:
        if task not in self.stack:
            raise ArgError(f"task {task.name} is not in the stack {self.name} "
                           f"({', '.join(t.name for t in self.stack) or 'empty'})")
        return self.stack.index(task)

    @command("push", Arg("task", EntityArg("task")),
             help="Add a task at the bottom (lowest priority); a task already in the stack stays where it is.")
    def push(self, task: Task) -> None:
        if task in self.stack:
            # (sot-core's push appended it a second time, at the bottom, where a task already met above can do
            # nothing: 2010 scripts push a task again after a change of plan, and run on)
            self.pool.session.note(f"task {task.name} is already in the stack {self.name} (level "
                                   f"{self.stack.index(task) + 1} of {len(self.stack)}): kept there, not pushed "
                                   f"again")
            return
        self.stack.append(task)
        self._hold(task)

    @command("pop", help="Remove the task pushed last (the lowest priority).")
    def pop(self) -> None:
        if not self.stack:
            raise ArgError(f"the stack {self.name} is empty: nothing to pop")
        self._release(self.stack.pop())

    @command("rm", Arg("task", EntityArg("task")), help="Remove a task from the stack.", aliases=("remove",))
    def rm(self, task: Task) -> None:
        del self.stack[self._index(task)]
        self._release(task)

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
        tasks = list(self.stack)
        self.stack.clear()
        for task in tasks:
            self._release(task)
        self._rebuild()

    @command("addConstraint", Arg("task", EntityArg("task")),
             help="A constraint above every task: the motion keeps J q̇ = 0 for its jacobian.")
    def add_constraint(self, task: Task) -> None:
        if task in self.constraints:
            raise ArgError(f"{task.name} is already a constraint of {self.name}")
        self.constraints.append(task)
        self._hold(task)

    @command("rmConstraint", Arg("task", EntityArg("task")),
             help="Remove a constraint (one that is not there: a note, as sot-core ignored it).")
    def rm_constraint(self, task: Task) -> None:
        if task not in self.constraints:  # sot-core's removeConstraint returned when it did not find it
            self.pool.session.note(f"{task.name} is not a constraint of {self.name} "
                                   f"({', '.join(c.name for c in self.constraints) or 'none'}): nothing removed")
            return
        self.constraints.remove(task)
        self._release(task)

    @command("gradient", Arg("task", Word(), default=None),
             help="2010: `gradient rm` (or 0) clears the gradient task, no argument shows it; a task as gradient "
                  "(projected after the whole stack) is not in sotshell: push it at the lowest priority instead.")
    def gradient(self, task: str | None = None) -> str | None:
        if task is None:
            return "gradient = undef."
        if task in ("rm", "0"):
            return None  # sotshell never holds a gradient task: there is nothing to clear
        raise ArgError(f"{self.name}.gradient {task}: a gradient task is not in sotshell (sot-core projected it "
                       f"after the whole stack); 'sot.push {task}' puts it at the lowest priority instead")

    @command("printConstraint", help="The constraints, in order.")
    def print_constraint(self) -> str:
        if not self.constraints:
            return f"{self.name}: no constraint"
        return "\n".join(f"{self.name}: constraint {c.name}" for c in self.constraints)

    @command("compile", Arg("on", Bool(), default=None),
             help="Whether the stack runs as one compiled program once the graph under it holds for a tick "
                  "(default true: the same control, faster); no argument: show it and the ticks it computed.")
    def set_compile(self, on: bool | None = None) -> str | None:
        if on is None:
            state = "running" if self._program is not None else "not made yet" if self._program_deps else \
                "off" if not self.compiles else "not possible for this stack (a task that writes its own rows)"
            on_off = "true" if self.compiles else "false"
            return f"{on_off} (program {state}; {self.program_ticks} ticks computed by it)"
        self.compiles = on
        self._rebuild()
        return None

    @command("recomputeEachTime", Arg("on", Bool(), default=None),
             help="Recompute the control at every new time even if nothing it reads changed (sot-core's); no "
                  "argument: show it.")
    def recompute_each_time(self, on: bool | None = None) -> str | None:
        if on is None:
            return "true" if self.control.always else "false"
        self.control.always = bool(on)
        return None

    @command("clearConstraint", help="Remove every constraint.")
    def clear_constraint(self) -> None:
        tasks = list(self.constraints)
        self.constraints.clear()
        for task in tasks:
            self._release(task)
        self._rebuild()

    @command("nbJoints", Arg("n", Size(1)), help="The size of q̇ (else from state, a jacobian, or the robot).")
    def set_nb_joints(self, n: int) -> None:
        from ..robots.dynamic import HRP2_STATE_SIZES, robot_of

        if n in HRP2_STATE_SIZES:
            robot = robot_of(self.pool)
            if robot.nv != n:  # a 2010 script written for HRP-2 (`sot.nbJoints 36`) on another robot
                self.pool.session.note(f"{self.name}.nbJoints: {n} is HRP-2's size; the stack keeps the size of "
                                       f"{robot.name}'s q̇ ({robot.nv}), from its tasks' jacobians")
                return
        self.nb_joints = n
        self.control.invalidate()

    def stack_tasks(self) -> list[Task]:
        """The constraints then the tasks, top priority first (for the run summary's final errors)."""
        return list(self.constraints) + list(self.stack)

    @command("display", reads_only=True, help="The stack, top priority first.")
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
        self._watch(False)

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
