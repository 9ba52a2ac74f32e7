"""The tasks with inequalities of the 2010 SoT and the stacks that solve them (the HQP: `control.hqp`).

    new TaskInequality taskComIneq          # sot-dyninv: bounds on features' errors
    taskComIneq.add featureCom
    set taskComIneq.selec 011
    set taskComIneq.referenceInf [3](-0.08,-0.045,0)
    set taskComIneq.referenceSup [3](0.11,0.335,0)
    set taskComIneq.dt 0.005
    new TaskJointLimits taskLim             # sot-dyninv: joint position limits as velocity bounds
    plug dyn.position taskLim.position
    plug dyn.lowerJl taskLim.referenceInf
    plug dyn.upperJl taskLim.referenceSup
    set taskLim.dt 0.005
    new SolverKine sot                      # or SOTH, or the SOT itself: any stack takes them
    sot.setSize 38
    sot.push taskLim
    sot.push taskComIneq

A task with inequalities gives, instead of ė*, a vector of bounds (`MultiBound`, sot-core's value type:
`[2]((0,1),(--,0.5))`) on J q̇: its `task` output. The bounds of the originals:

* `TaskUnilateral` (sot-core): ``(referenceInf − position)/dt <= J q̇ <= (referenceSup − position)/dt``, J the
  features' Jacobian (the identity when the task has no feature).
* `TaskInequality` (sot-dyninv): on the features' error e (rows of `selec`),
  ``(referenceInf − e)·K <= J q̇ <= (referenceSup − e)·K`` with K = controlGain/dt; a reference not given
  leaves that side open. `normalizedPosition` = (e − referenceInf)/(referenceSup − referenceInf).
* `TaskJointLimits` (sot-dyninv): identity rows on the joints of `selec`, bounds
  ``(referenceInf − position)·K`` and ``(referenceSup − position)·K`` with K = 1/(dt·controlGain). Rows of joints
  without limits (the free-flyer's: −inf and +inf) bound nothing and are left out. sotshell adds the input
  `velocityLimit` (e.g. `dyn.upperVl`): the bounds are clipped to ±velocityLimit, so one task holds both the
  position and the velocity limits.

A stack holding one of them (SOT, SOTH, SolverKine) solves the strict hierarchy of equalities and bounds with
`HQPSolver` (a lower level never degrades a higher one, equality or bound); with none, the SOT's equality solver
as before.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, command, types
from ..graph.commands import Bool, Choice, Size
from ..graph.signal import Signal
from ..language.literals import Flags
from ..language.multibound import MultiBounds
from .features.base import EMPTY
from . import compiled
from .hqp import ENGINES
from .memory_soth import make_memories
from .row_kernel import BoundKernel, Stale, inputs_of, keeps_methods
from .sot import SOT
from .task import Task

if TYPE_CHECKING:
    from ..graph.pool import Pool


class BoundedTask(Task):
    """A task whose `task` output is a vector of bounds (MultiBound) on J q̇ rather than ė*."""

    bounded = True  # a stack holding one solves the HQP

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.task = self.add_output("task", types.MULTIBOUND, self._compute_bounds, (),
                                    doc="bounds on J q̇ (MultiBound: single, (inf,sup), (--,sup), (inf,--))")
        self._lo = np.zeros(0)
        self._hi = np.zeros(0)
        self._bounded_deps()

    # what the bounds and the jacobian read (a subclass says)
    def bound_signals(self) -> list[Signal]:
        return []

    def jacobian_signals(self) -> list[Signal]:
        return [f.jacobian for f in self.features]

    def _rebuild(self) -> None:
        super()._rebuild()
        if "task" in self.signals and self.task.stype is types.MULTIBOUND:
            self._bounded_deps()

    def _bounded_deps(self) -> None:
        self.task.set_deps(self.bound_signals())
        self.jacobian.set_deps(self.jacobian_signals())
        self.notify_changed()

    def stack_signals(self) -> list[Signal]:
        return [self.jacobian, self.task, self.controlSelec]

    def law_signals(self) -> list[Signal]:
        return [self.controlGain]

    def bound_kernel(self, n: int) -> BoundKernel | None:
        """This task's rows, for its configuration now, as a kernel a compiled stack of n columns calls
        (`BoundKernel`: its Jacobian and bounds from its inputs); None (here, and for a subclass that computes them
        otherwise, or outputs set to constants): the stack pulls its `jacobian` and `task` outputs."""
        return None

    def kernel_inputs(self) -> tuple[Signal, ...] | None:
        """What `bound_kernel` reads (the stack's control depends on them then, not on this task's outputs); None
        when it gives no kernel."""
        if not self._own_kernel():
            return None
        return inputs_of(self, self.jacobian, self.task)

    def _own_kernel(self) -> bool:
        """Whether `bound_kernel` gives one (a subclass that has one says when)."""
        return False

    def _outputs_free(self) -> bool:
        """Neither output set to a constant (a kernel computes what the outputs would)."""
        return not (self.jacobian.is_constant or self.task.is_constant)

    def bounds(self, t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(J, lo, hi) at time t, for a stack's HQP."""
        J = self.jacobian(t)
        b = self.task(t)
        if J.ndim != 2 or J.shape[0] != b.size:
            raise ArgError(f"{self.name}: {b.size} bounds but a jacobian of shape {J.shape}")
        return J, b.lo, b.hi

    def _compute_bounds(self, t: int) -> MultiBounds:
        raise NotImplementedError

    def _bufs(self, m: int) -> tuple[np.ndarray, np.ndarray]:
        if self._lo.shape != (m,):
            self._lo = np.empty(m)
            self._hi = np.empty(m)
        return self._lo, self._hi

    def _dt(self, t: int) -> float:
        dt = self.signals["dt"](t)
        if not (dt > 0 and math.isfinite(dt)):
            raise ArgError(f"{self.name}.dt must be a positive period in seconds, got {dt}")
        return float(dt)

    def _refs(self, t: int, m: int, what: str) -> tuple[np.ndarray | None, np.ndarray | None]:
        """referenceInf / referenceSup (None when not given), checked against m rows."""
        out = []
        for name in ("referenceInf", "referenceSup"):
            sig = self.signals[name]
            v = sig(t) if sig.is_set else EMPTY
            if v.size == 0:
                out.append(None)
                continue
            if v.shape != (m,):
                raise ArgError(f"{self.name}.{name} has size {v.size} but {what} has {m}")
            out.append(v)
        return out[0], out[1]


ROUND_MARGIN = 1e-12
"""rad/s: TaskJointLimits' bounds are this much inside (q_min − q)·K and (q_max − q)·K. A solver holds a joint on
its bound to rounding (the exact engine; DAQP's after `HQPSolver` brings its q̇ back within its simple bounds),
and q <- q + q̇·dt may then end a rounding (2.2e-16·|q|) past the limit; dt·ROUND_MARGIN is above it."""


def _selected(sel: Flags, m: int) -> np.ndarray:
    return np.asarray(sel.indices(m), dtype=int)


class TaskInequality(BoundedTask):
    """Bounds on the features' error: (referenceInf − e)·K <= J q̇ <= (referenceSup − e)·K, K = controlGain/dt."""

    class_name = "TaskInequality"
    doc = "sot-dyninv: bounds (refInf - e)·gain/dt <= J q̇ <= (refSup - e)·gain/dt on the rows of selec"

    def __init__(self, name: str, pool: Pool) -> None:
        self.referenceInf = None
        Task.__init__(self, name, pool)
        self.referenceInf = self.add_input("referenceInf", types.VECTOR, default=EMPTY,
                                           doc="lower bound of the error (empty: no lower bound)")
        self.referenceSup = self.add_input("referenceSup", types.VECTOR, default=EMPTY,
                                           doc="upper bound of the error (empty: no upper bound)")
        self.dt = self.add_input("dt", types.DOUBLE, doc="the control period (s)")
        self._all = Flags.all()
        self.selec = self.add_input("selec", types.FLAGS, default=self._all, doc="rows of the error kept")
        self.normalizedPosition = self.add_output(
            "normalizedPosition", types.VECTOR, self._normalized, (),
            doc="(e − referenceInf)/(referenceSup − referenceInf) on the rows of selec")
        self.size = self.add_output("size", types.INT, lambda t: int(self._rows(t).size), (self.error, self.selec),
                                    doc="number of rows kept")
        self._lo = np.zeros(0)
        self._hi = np.zeros(0)
        self.task = self.add_output("task", types.MULTIBOUND, self._compute_bounds, (),
                                    doc="bounds on J q̇ (MultiBound)")
        self._bounded_deps()
        self.normalizedPosition.set_deps([self.error, self.referenceInf, self.referenceSup, self.selec])

    def bound_signals(self) -> list[Signal]:
        if self.referenceInf is None:
            return []
        return [self.error, self.referenceInf, self.referenceSup, self.dt, self.controlGain, self.selec]

    def jacobian_signals(self) -> list[Signal]:
        sigs: list[Signal] = [f.jacobian for f in self.features]
        return sigs + [self.selec] if self.referenceInf is not None else sigs

    def _rows(self, t: int) -> np.ndarray:
        return _selected(self.selec(t), self.error(t).size)

    def _compute_jacobian(self, t: int) -> np.ndarray:
        J = super()._compute_jacobian(t)
        if self.selec.value is self._all:
            return J
        return J[_selected(self.selec.value, J.shape[0])]

    def _compute_bounds(self, t: int) -> MultiBounds:
        e = self.error(t)
        rows = _selected(self.selec(t), e.size)
        k = self.controlGain(t) / self._dt(t)
        inf, sup = self._refs(t, e.size, "the error")
        if inf is None and sup is None:
            raise ArgError(f"{self.name}: neither referenceInf nor referenceSup is given (one side at least)")
        es = e[rows]
        lo = (inf[rows] - es) * k if inf is not None else np.full(rows.size, -math.inf)
        hi = (sup[rows] - es) * k if sup is not None else np.full(rows.size, math.inf)
        if k < 0:
            lo, hi = hi, lo
        return MultiBounds(lo, hi)

    def _normalized(self, t: int) -> np.ndarray:
        e = self.error(t)
        rows = _selected(self.selec(t), e.size)
        inf, sup = self._refs(t, e.size, "the error")
        if inf is None or sup is None:
            raise ArgError(f"{self.name}.normalizedPosition needs both referenceInf and referenceSup")
        with np.errstate(divide="ignore", invalid="ignore"):
            return (e[rows] - inf[rows]) / (sup[rows] - inf[rows])


class _StateBounds(BoundedTask):
    """Common part of TaskJointLimits and TaskUnilateral: bounds from a `position` input (the robot state)."""

    def __init__(self, name: str, pool: Pool) -> None:
        self.position = None
        Task.__init__(self, name, pool)
        self.position = self.add_input("position", types.VECTOR, doc="the robot state q (dyn.position)")
        self.referenceInf = self.add_input("referenceInf", types.VECTOR, doc="lower limits (dyn.lowerJl)")
        self.referenceSup = self.add_input("referenceSup", types.VECTOR, doc="upper limits (dyn.upperJl)")
        self.dt = self.add_input("dt", types.DOUBLE, doc="the control period (s)")
        self._lo = np.zeros(0)
        self._hi = np.zeros(0)
        self._jac = np.zeros((0, 0))
        self._jac_key: tuple = ()
        self.task = self.add_output("task", types.MULTIBOUND, self._compute_bounds, (),
                                    doc="bounds on J q̇ (MultiBound)")
        self.error.set_deps([self.position])
        self._bounded_deps()

    def _compute_error(self, t: int) -> np.ndarray:
        if self.position is None:
            return super()._compute_error(t)
        return self.position(t)

    def _limits(self, t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        q = self.position(t)
        inf, sup = self.referenceInf(t), self.referenceSup(t)
        if inf.shape != q.shape or sup.shape != q.shape:
            raise ArgError(f"{self.name}: position, referenceInf and referenceSup must have one size, got "
                           f"{q.size}, {inf.size}, {sup.size}")
        return q, inf, sup


class TaskJointLimits(_StateBounds):
    """(q_min − q)·K <= q̇_i <= (q_max − q)·K on the joints of selec, K = 1/(dt·controlGain)."""

    class_name = "TaskJointLimits"
    doc = "sot-dyninv: joint limits as bounds (refInf - q)/(dt·gain) <= q̇ <= (refSup - q)/(dt·gain)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._all = Flags.all()
        self.selec = self.add_input("selec", types.FLAGS, default=self._all, doc="joints bounded (default all)")
        self.velocityLimit = self.add_input(
            "velocityLimit", types.VECTOR, default=EMPTY,
            doc="sotshell: |q̇| limits (state layout, dyn.upperVl); the bounds are clipped to them (empty: none)")
        self.normalizedPosition = self.add_output(
            "normalizedPosition", types.VECTOR, self._normalized,
            (self.position, self.referenceInf, self.referenceSup, self.selec),
            doc="(q − referenceInf)/(referenceSup − referenceInf) on the joints bounded")
        self._rows_key: tuple = ()
        self._rows_cache = np.zeros(0, dtype=int)
        self._rows_i32 = np.zeros(0, dtype=np.int32)  # (the same joints, as the compiled kernel reads them)
        self._rows_index: slice | np.ndarray = self._rows_cache
        self._bounds_value: MultiBounds | None = None  # the bounds, written in place each tick
        self._tmp = np.zeros(0)
        self.activeSize = self.add_output("activeSize", types.INT, lambda t: int(self._rows(t).size),
                                          (self.position, self.selec, self.referenceInf, self.referenceSup),
                                          doc="number of joints bounded")
        self._bounded_deps()

    def bound_signals(self) -> list[Signal]:
        if self.position is None or "selec" not in self.signals:
            return []
        return [self.position, self.referenceInf, self.referenceSup, self.dt, self.controlGain, self.selec,
                self.velocityLimit]

    def jacobian_signals(self) -> list[Signal]:
        if self.position is None or "selec" not in self.signals:
            return []
        return [self.position, self.referenceInf, self.referenceSup, self.selec]

    def _rows(self, t: int) -> np.ndarray:
        """The joints of selec with at least one finite limit (kept while selec and the limits are the same)."""
        q, inf, sup = self._limits(t)
        return self._rows_of(q, inf, sup, t)

    def _rows_of(self, q: np.ndarray, inf: np.ndarray, sup: np.ndarray, t: int) -> np.ndarray:
        sel = self.selec.value
        key = (sel, self.referenceInf.version, self.referenceSup.version, q.size)
        if key != self._rows_key:
            rows = _selected(sel, q.size)
            rows = rows[np.isfinite(inf[rows]) | np.isfinite(sup[rows])]
            self._rows_cache = rows
            self._rows_i32 = rows.astype(np.int32)
            # (a contiguous range of joints, the usual case, is read by slices: no copy)
            self._rows_index = slice(int(rows[0]), int(rows[-1]) + 1) \
                if rows.size and rows[-1] - rows[0] + 1 == rows.size else rows
            self._rows_key = key
        return self._rows_cache

    def _compute_jacobian(self, t: int) -> np.ndarray:
        return self._selection_jacobian(self._rows(t), self.position.value.size)

    def _selection_jacobian(self, rows: np.ndarray, n: int) -> np.ndarray:
        """The identity rows of the joints bounded (kept while they are the same): the `jacobian` output's and the
        compiled stack's kernel's."""
        if self._jac_key and self._jac_key[0] is self._rows_key:  # (the same rows as the last jacobian's)
            return self._jac
        key = (self._rows_key, n, rows.tobytes())
        if key[1:] != self._jac_key[1:]:
            J = np.zeros((rows.size, n))
            J[np.arange(rows.size), rows] = 1.0
            self._jac = J
        self._jac_key = key
        return self._jac

    def _compute_bounds(self, t: int) -> MultiBounds:
        # (every signal read here is a dependency of `task`: pulled already, read by its value)
        q, inf, sup = self.position.value, self.referenceInf.value, self.referenceSup.value
        if inf.shape != q.shape or sup.shape != q.shape:
            self._limits(t)  # (raises, naming the sizes)
        rows = self._rows_of(q, inf, sup, t)
        k, vmax = self._factors(t, q)
        m = rows.size
        b = self._bounds_value
        if b is None or b.lo.shape != (m,):
            b = self._bounds_value = MultiBounds(np.empty(m), np.empty(m))
        self._fill_bounds(q, inf, sup, vmax, k, b.lo, b.hi)
        return b

    def _factors(self, t: int, q: np.ndarray) -> tuple[float, np.ndarray]:
        """K = 1/(dt·controlGain) and the velocity limits (empty: none), checked (read by their values: pulled
        already)."""
        gain = self.controlGain.value
        if gain == 0:
            raise ArgError(f"{self.name}.controlGain is 0: the bounds are (limit - q)/(dt·controlGain)")
        dt = self.dt.value
        k = 1.0 / ((dt if dt > 0 and math.isfinite(dt) else self._dt(t)) * gain)
        vmax = self.velocityLimit.value
        if vmax.size and vmax.shape != q.shape:
            raise ArgError(f"{self.name}.velocityLimit has size {vmax.size} but position has {q.size}")
        return k, vmax

    def _fill_bounds(self, q: np.ndarray, inf: np.ndarray, sup: np.ndarray, vmax: np.ndarray, k: float,
                     lo: np.ndarray, hi: np.ndarray) -> None:
        """The bounds of the joints `_rows_of` chose into lo and hi: by the compiled kernel
        (control/compiled/bounds_kernel.c) where it can read the arrays, else by numpy, the same operations (the
        expressions in the comments) in the same order: the same bits."""
        kernel = compiled.bounds()
        if kernel is not None:
            try:
                kernel.joint_bounds(q, inf, sup, vmax, self._rows_i32, k, ROUND_MARGIN, lo, hi)
                return
            except ValueError:
                pass  # (an array it cannot read: numpy's path)
        if self._tmp.shape != lo.shape:
            self._tmp = np.empty(lo.shape)
        tmp = self._tmp
        ix = self._rows_index
        qs = q[ix]
        np.subtract(inf[ix], qs, out=lo)  # lo = (inf - q)·k
        lo *= k
        np.subtract(sup[ix], qs, out=hi)  # hi = (sup - q)·k
        hi *= k
        if vmax.size:
            v = vmax[ix]
            np.maximum(lo, np.negative(v, out=tmp), out=lo)  # lo = max(lo, -v)
            np.minimum(hi, v, out=hi)  # hi = min(hi, v)
        # tightened by ROUND_MARGIN: a solver meets a bound to rounding, and q + q̇·dt may then end one rounding
        # past the limit
        lo += ROUND_MARGIN
        hi -= ROUND_MARGIN
        # a joint found beyond its limit: it is only asked to come back (never pushed further out); (these two
        # also keep lo <= hi where the margin crossed them)
        np.minimum(lo, np.maximum(hi, 0.0, out=tmp), out=lo)  # lo = min(lo, max(hi, 0))
        np.maximum(hi, lo, out=hi)  # hi = max(hi, lo)

    def _own_kernel(self) -> bool:
        return self._outputs_free() and keeps_methods(
            self, TaskJointLimits, "_compute_bounds", "_compute_jacobian", "_selection_jacobian", "_fill_bounds",
            "_factors", "_rows_of")

    def bound_kernel(self, n: int) -> BoundKernel | None:
        return _JointLimitRows(self) if self._own_kernel() else None

    def _normalized(self, t: int) -> np.ndarray:
        q, inf, sup = self._limits(t)
        rows = self._rows(t)
        with np.errstate(divide="ignore", invalid="ignore"):
            return (q[rows] - inf[rows]) / (sup[rows] - inf[rows])


class _JointLimitRows(BoundKernel):
    """TaskJointLimits in a compiled stack: the identity rows of its joints and their bounds, by the task's own
    `_selection_jacobian` and `_fill_bounds`, from its inputs."""

    __slots__ = ()

    def __init__(self, task: TaskJointLimits) -> None:
        super().__init__(task, task._rows_cache.size)  # (the joints of the last general tick)

    def write(self, t: int) -> None:
        f: TaskJointLimits = self.feature  # type: ignore[assignment]
        q, inf, sup = f.position.value, f.referenceInf.value, f.referenceSup.value
        n = self.J.shape[1]
        if inf.shape != q.shape or sup.shape != q.shape or q.shape != (n,):
            raise Stale  # (the general path names the sizes)
        rows = f._rows_of(q, inf, sup, t)
        if rows.size != self.rows:
            raise Stale  # (other joints bounded: a new layout)
        k, vmax = f._factors(t, q)
        self.J[...] = f._selection_jacobian(rows, n)
        f._fill_bounds(q, inf, sup, vmax, k, self.lo, self.hi)


class TaskUnilateral(_StateBounds):
    """(referenceInf − position)/dt <= J q̇ <= (referenceSup − position)/dt (sot-core)."""

    class_name = "TaskUnilateral"
    doc = "sot-core: bounds (refInf - position)/dt <= J q̇ <= (refSup - position)/dt (J: the features', or I)"

    def bound_signals(self) -> list[Signal]:
        if self.position is None:
            return []
        return [self.position, self.referenceInf, self.referenceSup, self.dt]

    def jacobian_signals(self) -> list[Signal]:
        sigs: list[Signal] = [f.jacobian for f in self.features]
        return sigs if sigs or self.position is None else [self.position]

    def _compute_jacobian(self, t: int) -> np.ndarray:
        if self.features:
            return super()._compute_jacobian(t)
        n = self.position(t).size
        if self._jac.shape != (n, n):
            self._jac = np.eye(n)
        return self._jac

    def _compute_bounds(self, t: int) -> MultiBounds:
        q, inf, sup = self._limits(t)
        k = 1.0 / self._dt(t)
        return MultiBounds((inf - q) * k, (sup - q) * k)


class SolverKine(SOT):
    """sot-dyninv's kinematic HQP solver entity: a stack of tasks with equalities and bounds (soth)."""

    class_name = "SolverKine"
    doc = "hierarchical QP stack (sot-dyninv): push/up/down/rm/clear, setSize, damping, resetAset, debugOnce"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.always_hqp = True
        self.free_floating = True
        from .hqp_stack import DEFAULT_ENGINE

        self.hqp_engine = DEFAULT_ENGINE
        self.velocity = self.add_input("velocity", types.VECTOR, default=EMPTY,
                                       doc="q̇ (second-order kinematics only: not in sotshell)")

    @command("setEngine", Arg("engine", Choice(*ENGINES)),
             help="The HQP engine: daqp (DAQP's hierarchical QP, fast), exact (sotshell's own active-set "
                  "search with warm start: the exact lexicographic optimum) or hybrid (that warm start, and DAQP "
                  "where it fails).")
    def set_engine(self, engine: str) -> None:
        self.hqp_engine = engine
        self.control.invalidate()

    @command("setSize", Arg("n", Size(1)), help="The number of degrees of freedom (the size of q̇).")
    def set_size(self, n: int) -> None:
        self.set_nb_joints(n)

    @command("getSize", help="The number of degrees of freedom.")
    def get_size(self) -> str:
        return str(self.nb_joints if self.nb_joints is not None else "unset")

    @command("resetAset", help="Forget the active set: the next control searches it from scratch.")
    def reset_aset(self) -> None:
        if self._hqp is not None:
            self._hqp.reset_aset()
        self.control.invalidate()

    @command("debugOnce", help="Show the active-set search of the next control (one line per step).")
    def debug_once(self) -> None:
        self._debug_next = True

    @command("setControlFreeFloating", Arg("on", Bool()),
             help="false: control leaves out the free-flyer's 6 velocities (size nv - 6).")
    def set_control_free_floating(self, on: bool) -> None:
        self.free_floating = bool(on)
        self.control.invalidate()

    @command("decompo", Arg("level", Size(0)), help="The active set of a level: each row's state.")
    def decompo(self, level: int) -> str:
        hq = self._hqp
        if hq is None or hq._layout is None or level >= len(hq._layout):
            return f"{self.name}: no solve of level {level} yet"
        r0 = sum(hq._layout[:level])
        names = {0: "inside", 1: "upper (violated)", -1: "lower (violated)", 2: "held at upper",
                 -2: "held at lower", 3: "equality"}
        states = hq.states_of_last()[r0:r0 + hq._layout[level]]
        return "\n".join(f"  row {i}: {names[int(s)]}" for i, s in enumerate(states))


class SOTH(SolverKine):
    """The stack of tasks on the hierarchical QP (soth): SolverKine's commands, the SOT's signals."""

    class_name = "SOTH"
    doc = "stack of tasks with inequalities (soth HQP): push/up/down/rm/clear, setSize, damping, resetAset"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.fill_memory = False  # sot-core 2010's fillMemorySignal (read by control.hqp_stack)

    @command("fillMemorySignal", Arg("on", Bool(), default=None),
             help="Keep, for each task of the stack, an entity <task>_memSOTH whose signals JK (the task's rows "
                  "as solved) and diff (the control's residual on each row) are written after every control; "
                  "no argument: show it.")
    def fill_memory_signal(self, on: bool | None = None) -> str | None:
        if on is None:
            return f"fillMemorySignal = {'true' if self.fill_memory else 'false'}"
        self.fill_memory = bool(on)
        if self.fill_memory:
            make_memories(self.pool, self.stack)
        return None

    def _hold(self, task: Task) -> None:  # (a task pushed, or a constraint added: SOT's commands)
        super()._hold(task)
        if self.fill_memory and task in self.stack:
            make_memories(self.pool, [task])
