"""`TaskConti` (sot-core's): a task pushed without a jump in the control.

    taskHand.touch sot.control      # the control now: the task starts from what it already does
    taskHand.mu 20                  # how fast it then blends into −λ·e (1/s)
    sot.push taskHand

After `touch SIG` (a joint velocity q̇₀, usually the stack's control), the first computation fixes the
reference time t₀, and then ė* = (c − 1)·λ·e + c·J·q̇₀ with c = exp(−μ·(t − t₀)·dt): at t₀ the task asks J·q̇₀,
what the control already gives it (so the stack's control does not jump), and it blends continuously into the
usual −λ·e. sot-core writes c = exp(μ·(t₀ − t)/200), 200 Hz being HRP-2's rate; here dt is the robot's period.
Before a `touch` it is a plain Task. A q̇₀ of nv − 6 values (a control without the free-flyer, as in 2010) is
applied to the actuated joints (the last columns).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, command
from ..graph.commands import Double, SignalArg
from ..graph.signal import Signal
from .task import Task

if TYPE_CHECKING:
    from ..graph.pool import Pool


class TaskConti(Task):
    """ė* = (c − 1)·λ·e + c·J·q̇₀, c = exp(−μ (t − t₀) dt), after `touch`; else −λ·e."""

    class_name = "TaskConti"
    doc = "task blended from the control at its push: touch SIG (q̇₀), mu (1/s); no jump in the control"

    def __init__(self, name: str, pool: Pool) -> None:
        self.mu = 0.0
        self.q0: np.ndarray | None = None
        self.time_ref: int | None = None  # None: not touched; -1: set at the next computation
        self._jq = np.zeros(0)
        super().__init__(name, pool)

    def law_signals(self) -> Sequence[Signal]:
        base = tuple(super().law_signals())
        return base + (self.jacobian,) if self.q0 is not None else base

    def stack_signals(self) -> list[Signal]:
        # the law depends on time itself once touched: `task` recomputes at every new time (`always`), and a
        # stack depends on it, so that its control does too
        sigs = super().stack_signals()
        return sigs + [self.task] if self.q0 is not None and self.task not in sigs else sigs

    def law(self, t: int) -> tuple[float, np.ndarray | None]:
        q0 = self.q0
        if q0 is None:
            return super().law(t)
        if self.time_ref is None or self.time_ref < 0:
            self.time_ref = t
        c = math.exp(-self.mu * (t - self.time_ref) * self.pool.session.control_period)
        J = self.jacobian.value
        if q0.shape[0] == J.shape[1]:
            jq = np.dot(J, q0)
        elif q0.shape[0] == J.shape[1] - 6:
            jq = np.dot(J[:, 6:], q0)
        else:
            raise ArgError(f"{self.name}: the touched velocity has size {q0.shape[0]} but the jacobian has "
                           f"{J.shape[1]} columns")
        jq *= c
        return (c - 1.0) * self.controlGain.value, jq

    @command("touch", Arg("signal", SignalArg()), help="Start from this joint velocity (e.g. sot.control) now.")
    def touch(self, sig: Signal) -> None:
        value = np.array(sig.refresh(self.pool.time), dtype=float)
        if value.ndim != 1:
            raise ArgError(f"{self.name}.touch: {sig.fullname} is not a vector")
        self.q0 = value
        self.time_ref = -1
        self.task.always = True
        self._rebuild()

    @command("timeRef", help="The reference time t₀ (set at the first computation after touch).")
    def show_time_ref(self) -> str:
        if self.time_ref is None:
            return "timeRef = not significant (not touched)"
        return "timeRef = to be set" if self.time_ref < 0 else f"timeRef = {self.time_ref}"

    @command("mu", Arg("mu", Double(), default=None), help="The blending rate μ (1/s); no argument: show it.")
    def set_mu(self, mu: float | None = None) -> str | None:
        if mu is None:
            return f"mu = {self.mu:g}"
        if not math.isfinite(mu) or mu < 0:
            raise ArgError(f"{self.name}.mu must be finite and >= 0, got {mu}")
        self.mu = float(mu)
        self.task.invalidate()
        self.notify_changed()
        return None
