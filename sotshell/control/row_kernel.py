"""`RowKernel`: a feature's rows written straight into a stack's buffer, for the compiled stack.

Why: a tick of a stack of plain tasks spends most of its time outside the maths, in the signals between the
features and the stack (each feature's `error` and `jacobian` outputs pulled, then copied into the stack's buffer
by its task). A feature class that can, gives the stack (`Feature.row_kernel`) a kernel for its configuration of
that moment: the same numpy and Pinocchio calls as its outputs (one method of the feature serves both: the same
bits), writing its rows into the views of the stack's buffer given by `bind`, no output computed. The stack is
then one flat program (control/stack_program.py). A kernel checks, each tick, the few things it was made for (its
row selection, its desired feature, the sizes of what it reads) and raises `Stale` when they no longer hold: the
stack then takes its general path for that tick (which names any error as it always did) and makes its program
again.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..graph.entity import Entity


class Stale(Exception):
    """The compiled stack no longer matches the graph: the general path for this tick, a new program next."""


class RowKernel:
    """The rows of one feature in a compiled stack: `rows` of them, written by `write(t)` into `J`, `e`."""

    __slots__ = ("feature", "rows", "J", "e", "full_n")

    def __init__(self, feature: Entity, rows: int) -> None:
        self.feature = feature
        self.rows = rows
        self.J = np.zeros((rows, 0))
        self.e = np.zeros(rows)
        self.full_n = None

    def errordot_from(self, full_n: int, base: type) -> None:
        """Let `errordot` compute ∂e/∂t itself (`Feature.errordot_rows` on full_n rows) when the feature computes
        it as `base` does (else its output is pulled)."""
        if keeps_methods(self.feature, base, "_compute_errordot", "errordot_rows"):
            self.full_n = full_n

    def bind(self, J: np.ndarray, e: np.ndarray) -> None:
        """The views of the stack's buffer (rows x n, and rows) this kernel writes from now on."""
        self.J, self.e = J, e

    def write(self, t: int) -> None:
        """The feature's error and Jacobian rows at time t (its inputs pulled already) into `e` and `J`; raises
        Stale when the configuration it was made for changed, and whatever the feature's own outputs would
        raise for a bad input."""
        raise NotImplementedError

    def errordot(self, t: int) -> np.ndarray:
        """∂e/∂t of the kernel's rows (a task's feed-forward): `Feature.errordot_rows` when the feature computes it
        the base way and the kernel knows its sizes, else its `errordot` output (pulled as a user's read)."""
        f = self.feature
        full = self.full_n
        if full is not None:
            return f.errordot_rows(t, self.rows, full)  # type: ignore[attr-defined]
        return f.errordot.refresh(t)  # type: ignore[attr-defined]


class BoundKernel(RowKernel):
    """A bounded task's rows in a compiled stack (control/inequality.py): `write(t)` puts its Jacobian into the
    stack's rows (`J`) and its bounds into `lo` and `hi` (the kernel's own, read by the stack's HQP), from the task's
    inputs, by the task's own methods (those of its `jacobian` and `task` outputs: the same bits); no output
    computed."""

    __slots__ = ("lo", "hi")

    def __init__(self, task: Entity, rows: int) -> None:
        super().__init__(task, rows)
        self.lo = np.full(rows, -np.inf)
        self.hi = np.full(rows, np.inf)


def inputs_of(entity: Entity, *outputs: Any) -> tuple[Any, ...]:
    """What these outputs of an entity read, its own outputs replaced by what they read in turn: what a compiled
    stack depends on when it computes the outputs' maths itself."""
    out: dict[int, Any] = {}
    seen: set[int] = set()
    todo = [d for o in outputs for d in o.deps]
    while todo:
        d = todo.pop(0)
        if d.is_input or d.entity is not entity:
            out.setdefault(id(d), d)
        elif id(d) not in seen:  # an output of the entity's own: what it reads
            seen.add(id(d))
            todo.extend(d.deps)
    return tuple(out.values())


def keeps_methods(obj: Any, cls: type, *names: str) -> bool:
    """Whether obj's class uses cls's own methods `names` (a subclass that overrides one computes something
    else: a kernel written for cls would not be its maths)."""
    kind = type(obj)
    return all(getattr(kind, n) is getattr(cls, n) for n in names)
