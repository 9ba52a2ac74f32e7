"""`TaskPD`: a task with a derivative term (sot-core's TaskPD): ė* = −λ·e − β·ė.

    new TaskPD taskCom
    taskCom.add featureCom
    taskCom.beta 0.5           # no argument: show β (default 1)

`errorDotOUT` is sot-core's: the difference of the error between two of its computations (e(t) − e(t')), zero
the first time or when the size changes; the input `errorDot` is plugged into it at creation (plug another
estimate of ė there, e.g. a `Derivator`). The law is `Task`'s with −β·errorDot added to its offset (`law`), so the
stack and the `task` output both use it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, command, types
from ..graph.commands import Double
from ..graph.signal import Signal
from .task import Task

if TYPE_CHECKING:
    from ..graph.pool import Pool


class TaskPD(Task):
    """ė* = −λ·e − β·ė, ė the error's change since its last computation (or what `errorDot` is plugged to)."""

    class_name = "TaskPD"
    doc = "task with a derivative term: task = −controlGain·error − beta·errorDot (beta, default 1)"

    def __init__(self, name: str, pool: Pool) -> None:
        self.beta = 1.0
        self._previous = np.zeros(0)
        self._edot = np.zeros(0)
        self._pdbuf = np.zeros(0)
        super().__init__(name, pool)
        self.errorDotOUT = self.add_output("errorDotOUT", types.VECTOR, self._compute_error_dot, (self.error,),
                                           doc="e(t) − e at the previous computation (sot-core's)")
        self.errorDot = self.add_input("errorDot", types.VECTOR, doc="ė used by the law (default: errorDotOUT)")
        self.errorDot.plug(self.errorDotOUT)
        self._rebuild()

    def _compute_error_dot(self, t: int) -> np.ndarray:
        e = self.error.value
        if self._previous.shape == e.shape:
            np.subtract(e, self._previous, out=self._edot)
        else:
            self._edot = np.zeros(e.shape)
            self._previous = np.empty(e.shape)
        self._previous[...] = e
        return self._edot

    def law_signals(self) -> Sequence[Signal]:
        base = tuple(super().law_signals())
        ed = getattr(self, "errorDot", None)  # (not yet made while Task.__init__ runs)
        return base + (ed,) if ed is not None else base

    def law(self, t: int) -> tuple[float, np.ndarray | None]:
        scale, offset = super().law(t)
        ed = self.errorDot.value
        off = self._pdbuf
        if off.shape != ed.shape:
            off = self._pdbuf = np.empty(ed.shape)
        np.multiply(ed, -self.beta, out=off)
        if offset is not None:
            if offset.shape != off.shape:
                raise ArgError(f"{self.name}: errorDot has size {ed.size} but errorTimeDerivative {offset.size}")
            off += offset
        return scale, off

    @command("beta", Arg("beta", Double(), default=None), help="The gain β of the derivative term; no argument: "
                                                                "show it.")
    def set_beta(self, beta: float | None = None) -> str | None:
        if beta is None:
            return f"{self.beta:g}"
        if not np.isfinite(beta):
            raise ArgError(f"{self.name}.beta must be finite, got {beta}")
        self.beta = float(beta)
        self.task.invalidate()
        self.notify_changed()  # the stacks that hold it compute again, even at the same time
        return None
