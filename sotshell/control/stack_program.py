"""The compiled stack: a SOT's levels as one flat program, its features' rows written straight into one buffer.

Why (issue 20): the general path of a tick pulls each feature's `error` and `jacobian` outputs through the graph,
each task hands them to a `StackedRows` and `assemble` copies them into the solver's buffer. Once the graph
under the stack has stayed the same for a tick, `SOT` makes a `StackProgram` instead: for each level, the rows
of each feature, by the feature's own `RowKernel` (control/row_kernel.py: its maths, written into the views of
the buffer this program owns) or, for a feature without one, its outputs pulled and copied; then each level's
law (`stacked.apply_laws`, the general path's own) and the solve: the equality solver, or the HQP
(`hqp_stack.hqp_solve`) when a level gives bounds (a bounded task's Jacobian and bounds by its own `BoundKernel`
from its inputs, or its outputs pulled and copied).
The answer is the general path's to the bit (the same calls on the same values; tests/test_stack_program.py).

What keeps it right: the SOT's `control` then depends on what the features read (`Feature.kernel_inputs`), not
on their outputs, so that a tick pulls Dynamic's op-points and the references but no feature output; a feature's
outputs are computed only when someone reads them (a tracer, the web view, `get`), from the same inputs. The
program holds while the graph's wiring count (`signal.WIRING`) is the one it was made at, and each kernel checks
what a `set` can change without rewiring (a row selection, sizes); anything else, or any error, and the tick
takes the general path (which names the error as it always did) and the program is made again.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..graph.entity import Entity
from ..graph.signal import WIRING, Output, Signal
from .hqp_stack import hqp_solve, is_bounded
from .row_kernel import RowKernel, Stale, keeps_methods
from .stacked import apply_laws
from .task import Task

if TYPE_CHECKING:
    from .features.base import Feature


def inlined_source(d: Signal) -> Output | None:
    """The output whose function a program calls in place of pulling it into the input d (a `pure` one, not
    set to a constant: an op-point of Dynamic), or None."""
    src = d.source if d.is_input else None
    if isinstance(src, Output) and src.pure and not src.is_constant:
        return src
    return None


def feature_reads(task: Task, f: Feature) -> tuple[Signal, ...]:
    """The inputs a program reads for a feature of a task: what its error and Jacobian read, and what its errordot
    reads when the program makes the task's feed-forward itself (`own_feedforward`)."""
    return f.inputs_of(f.error, f.jacobian, f.errordot) if own_feedforward(task) else f.kernel_inputs()


def own_feedforward(task: Task) -> bool:
    """Whether a program makes a task's feed-forward itself: `Task.law` with ∂e/∂t (its features' errordot)."""
    return task._feedforward and keeps_methods(task, Task, "law", "law_signals")


def compilable(task: Task) -> bool:
    """Whether a task's level can be written by a program: a `Task` whose rows are its features' (or its own
    outputs') as `Task.write_rows` gives them; another law (`law`) is fine, another `write_rows` is not."""
    return isinstance(task, Task) and keeps_methods(task, Task, "write_rows", "stack_signals")


class _OutputRows(RowKernel):
    """A feature without a kernel (or a task read through its outputs): its outputs pulled, then copied."""

    __slots__ = ("jac", "err", "jv", "ev")

    def __init__(self, feature: Feature | Task, jac: Output, err: Output) -> None:
        e = err.value  # (computed by the general tick before the program is made; its size may change)
        super().__init__(feature, e.shape[0] if isinstance(e, np.ndarray) and e.ndim == 1 else 0)  # type: ignore
        self.jac, self.err = jac, err
        self.jv = self.ev = None

    def pull(self, t: int, n: int) -> int:
        """Pull the two outputs (as a user's read does: a value at time t is checked against its inputs, for
        `control` may be read again after the tick); their row count (Stale when they do not fit)."""
        J, e = self.jac.refresh(t), self.err.refresh(t)
        if not isinstance(J, np.ndarray) or not isinstance(e, np.ndarray) or e.ndim != 1 or J.ndim != 2 or \
                J.shape[0] != e.shape[0] or (J.shape[1] != n and e.shape[0]):
            raise Stale  # (a part without rows may have no width: a task without features)
        self.jv, self.ev = J, e
        return e.shape[0]

    def write(self, t: int) -> None:
        if self.rows:
            self.J[...] = self.jv
            self.e[...] = self.ev


class _BoundRows(RowKernel):
    """A task with bounds (control/inequality.py): its Jacobian and bounds (`bounds(t)`, its outputs) pulled, the
    Jacobian copied into the stack's rows, lo and hi kept for the HQP."""

    __slots__ = ("jv", "lo", "hi")

    def __init__(self, task: Task) -> None:
        J = task.jacobian.value
        super().__init__(task, J.shape[0] if isinstance(J, np.ndarray) and J.ndim == 2 else 0)
        self.jv = self.lo = self.hi = None

    def pull(self, t: int, n: int) -> int:
        J, lo, hi = self.feature.bounds(t)  # type: ignore[attr-defined]
        if J.ndim != 2 or (J.shape[1] != n and J.shape[0]):
            raise Stale
        self.jv, self.lo, self.hi = J, lo, hi
        return J.shape[0]

    def write(self, t: int) -> None:
        if self.rows:
            self.J[...] = self.jv


class _Level:
    """One level of the program: its task (a constraint of the SOT: law ė = 0) and its row writers."""

    __slots__ = ("task", "constraint", "kernels", "rows", "outputs_mode", "flags", "mask", "bounded", "own_ff",
                 "off")

    def __init__(self, task: Task, constraint: bool, bounded: bool, kernels: list[RowKernel], outputs_mode: bool,
                 n: int) -> None:
        self.task = task
        self.bounded = bounded  # (its law is its bounds: scale 1, lo and hi written over)
        self.constraint = constraint and not self.bounded
        self.kernels = kernels
        self.rows = 0
        self.outputs_mode = outputs_mode
        self.flags = task.controlSelec.value
        self.mask = task._joint_mask(n)
        # a task whose law is Task's with a feed-forward: its offset −∂e/∂t made here from the kernels' errordot
        self.own_ff = not outputs_mode and not self.bounded and own_feedforward(task)
        self.off = np.zeros(0)


class StackProgram:
    """A SOT's levels, made once for the graph as it is: `run(t, lam0)` is the control at time t."""

    def __init__(self, sot: Entity, n: int) -> None:
        self.sot = sot
        self.n = n
        self.wiring = WIRING[0]
        self.levels: list[_Level] = []
        self.pulled: list[_OutputRows | _BoundRows] = []
        self.hqp = bool(sot._bounded)  # (a level with bounds, or a stack that always solves the HQP)
        self.inlined: list = []  # (input, its source's function): the op-points a kernel reads, called in place
        for constraint, task in [(True, c) for c in sot.constraints] + [(False, t) for t in sot.stack]:
            bounded = is_bounded(task)
            outputs_mode = not bounded and task._from_outputs()
            if bounded:  # (its own kernel from its inputs, else its outputs pulled)
                kernels: list[RowKernel] = [task.bound_kernel(n) or _BoundRows(task)]
            elif outputs_mode:
                kernels = [_OutputRows(task, task.jacobian, task.task)]
            else:
                kernels = [f.row_kernel(n) or _OutputRows(f, f.jacobian, f.error) for f in task.features]
            self.pulled += [k for k in kernels if isinstance(k, (_OutputRows, _BoundRows))]
            for k in kernels:
                if not isinstance(k, (_OutputRows, _BoundRows)):
                    for d in feature_reads(task, k.feature):  # type: ignore[arg-type]
                        src = inlined_source(d)
                        if src is not None:
                            self.inlined.append((d, src._fn))
            self.levels.append(_Level(task, constraint, bounded, kernels, outputs_mode, n))
        self.kernels = [k for lv in self.levels for k in lv.kernels]
        self.bounded = [lv.bounded for lv in self.levels]  # (for the HQP: which levels give bounds)
        self.J = np.zeros((0, n))
        self.e = self.lo = self.hi = np.zeros(0)
        self.counts: tuple[int, ...] = ()
        self._layout()

    def _layout(self) -> None:
        """Each kernel's rows in the buffer, level after level (again when a pulled feature's size changed)."""
        rows = [k.rows for k in self.kernels]
        total = sum(rows)
        if self.J.shape[0] != total:
            self.J = np.zeros((total, self.n))
            self.e = np.zeros(total)
            self.lo = np.zeros(total)
            self.hi = np.zeros(total)
        r = 0
        counts = []
        for lv in self.levels:
            r0 = r
            for k in lv.kernels:
                k.bind(self.J[r : r + k.rows], self.e[r : r + k.rows])
                r += k.rows
            lv.rows = r - r0
            if lv.own_ff and lv.off.shape[0] != lv.rows:
                lv.off = np.zeros(lv.rows)
            counts.append(lv.rows)
        self.counts = tuple(counts)

    def holds(self) -> bool:
        """Whether the graph's wiring is still the one the program was made for."""
        return WIRING[0] == self.wiring

    def run(self, t: int, lam0: float) -> np.ndarray:
        """The control at t: every level's rows, their laws, the solve (`SOT.solve_rows`). Raises Stale when
        the program no longer fits the graph, or what a kernel or the solve raises: the caller then takes the
        general path, which says it as it always did."""
        if not self.holds():
            raise Stale
        n = self.n
        sot = self.sot
        if (sot.nb_joints if sot.nb_joints is not None else sot.state.value.shape[0] or n) != n:
            raise Stale  # (the stack's size as the general path takes it: nbJoints, else the state's)
        resized = False
        for k in self.pulled:
            m = k.pull(t, n)
            if m != k.rows:
                k.rows = m
                resized = True
        if resized:
            self._layout()
        for d, fn in self.inlined:  # (the input as a pull would set it: its source computed at t)
            d.value = fn(t)
        for k in self.kernels:
            k.write(t)
        levels = []
        scales = []
        lams = []
        plain = True
        for lv in self.levels:
            task = lv.task
            if task.controlSelec.value is not lv.flags:
                raise Stale
            if lv.outputs_mode or lv.bounded:
                scale, offset = 1.0, None
            elif lv.own_ff:  # (Task.law: −λ, −∂e/∂t, the features' errordot stacked)
                scale = -task.controlGain.value
                offset = lv.off
                r = 0
                for k in lv.kernels:
                    ed = k.errordot(t)
                    if ed.shape != (k.rows,):
                        raise Stale  # (the general path names the size)
                    np.negative(ed, out=offset[r : r + k.rows])
                    r += k.rows
            else:
                scale, offset = task.law(t)
            if lv.constraint:
                scale, offset = 0.0, None
                lams.append(lam0)
            else:
                lam = task.damping.value
                if not math.isfinite(lam):
                    raise Stale
                lams.append(lam if lam > 0 else lam0)
            if offset is not None or lv.mask is not None:
                plain = False
            levels.append((lv.rows, scale, offset, lv.mask))
            scales.append(scale)
        J, e = self.J, self.e
        if scales:
            try:
                apply_laws(J, e, levels, scales, plain)
            except ValueError:
                raise Stale from None
        if J.shape[0] == 0:
            raise Stale  # (no row: the general path's answer, q0 or zero, and its size rules)
        if not self.hqp:
            return sot.solve_rows(J, e, self.counts, tuple(lams), n)
        lo, hi = self.lo, self.hi  # lo = hi = ė* on the equality rows, the bounds on the others
        lo[...] = e
        hi[...] = e
        r = 0
        for lv in self.levels:
            if lv.bounded and lv.rows:
                k = lv.kernels[0]  # (a BoundKernel or _BoundRows)
                lo[r : r + lv.rows] = k.lo  # type: ignore[attr-defined]
                hi[r : r + lv.rows] = k.hi  # type: ignore[attr-defined]
            r += lv.rows
        return hqp_solve(sot, t, J, lo, hi, self.counts, tuple(lams), n, self.bounded)


def program_inputs(sot: Entity) -> list | None:
    """The signals a SOT's control reads when it runs a program (`control`'s dependencies then), or None when a
    task of its stack cannot be compiled (the general path's dependencies stay)."""
    deps: list = []
    for task in sot.constraints + sot.stack:
        if is_bounded(task):  # (what its kernel reads, or its Jacobian and bounds: its outputs)
            reads = task.kernel_inputs()
            if reads is None:
                deps += task.stack_signals()
            else:
                for d in reads:
                    src = inlined_source(d)
                    deps += src.deps if src is not None else (d,)
                deps.append(task.controlSelec)
            deps.append(task.damping)
            continue
        if not compilable(task):
            return None
        if task._from_outputs():
            deps += task.stack_signals()
        else:
            task.stack_signals()  # (keeps the task's mode)
            for f in task.features:
                for d in feature_reads(task, f):
                    src = inlined_source(d)
                    deps += src.deps if src is not None else (d,)
            # (a feed-forward made by the program: what the errordots read, not the task's stacked output)
            deps += [task.controlGain] if own_feedforward(task) else list(task.law_signals())
            deps.append(task.controlSelec)
        deps.append(task.damping)
    return deps


__all__ = ["StackProgram", "Stale", "compilable", "program_inputs"]
