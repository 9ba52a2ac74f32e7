"""`Derivator<vector>` and `Derivator<double>`: the finite difference of a signal between consecutive times.

    out(t) = (in(t) − in(t′)) / ((t − t′)·dt)

with t′ the previous time the output was computed at and `dt` the period of one tick (input, default 5 ms).
A `dt` above 1 is read as 2010 scripts meant it: sot-core's Derivator of 2010 multiplied the difference by its
`dt` (default 1), so they set the control rate there (`set d.dt 200` for 5 ms); no period of a control loop
is above a second, so out = (in(t) − in(t′))·dt/(t − t′) then (see docs/compat.md).
Dividing by the ticks elapsed keeps the rate right when the output is not pulled at every tick. The output
is 0 at the first time (and after the input changes size): there is nothing to differentiate against yet.
The output is recomputed at every new time even when the input did not change (its derivative is then 0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

import numpy as np

from ..errors import ArgError
from ..graph import Entity, types

if TYPE_CHECKING:
    from ..graph.pool import Pool

DT_DEFAULT = 0.005


def period(dt: float) -> float:
    """The tick's period in seconds that `dt` stands for: itself, or 1/dt for a 2010 rate above 1 (Hz)."""
    return 1.0 / dt if dt > 1.0 else dt


def _positive(dt: float, who: str = "the value") -> float:
    if not dt > 0.0:
        raise ArgError(f"{who} must be a positive time step in seconds, got {dt}")
    return dt


class _Derivator(Entity):
    value_type: ClassVar[str] = "vector"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        stype = types.VECTOR if self.value_type == "vector" else types.DOUBLE
        self.in_ = self.add_input("in", stype, doc="the signal to differentiate")
        self.dt = self.add_input("dt", types.DOUBLE, default=DT_DEFAULT, validator=_positive,
                                 doc="the time of one tick, in seconds")
        self.out = self.add_output("out", stype, self._compute, (self.in_, self.dt), always=True,
                                   doc="(in(t) - in(t')) / ((t - t') dt)")
        self._t_prev: int | None = None  # the last time before the current one, and the input then
        self._t_cur: int | None = None  # the time of the last computation, and the input then


class DerivatorVector(_Derivator):
    """out = the rate of change of a vector signal, entry by entry."""

    class_name = "Derivator<vector>"
    doc = "out = (in(t) - in(t')) / ((t - t') dt), 0 at the first time"
    value_type = "vector"

    def __init__(self, name: str, pool: Pool) -> None:
        self._prev = np.zeros(0)
        self._cur = np.zeros(0)
        self._buf = np.zeros(0)
        super().__init__(name, pool)

    def _compute(self, t: int) -> np.ndarray:
        x = self.in_(t)
        dt = _positive(self.dt(t), self.dt.fullname)  # a plugged dt is not checked on its way in
        n = x.shape[0]
        if self._t_cur is not None and t > self._t_cur:
            self._t_prev = self._t_cur
            self._prev, self._cur = self._cur, self._prev  # swap the two buffers, no allocation
        if self._cur.shape[0] != n:
            self._cur = np.empty(n)
            self._buf = np.empty(n)
        self._cur[:] = x
        self._t_cur = t
        if self._t_prev is None or self._prev.shape[0] != n:
            self._t_prev = None
            self._buf[:] = 0.0
            return self._buf
        np.subtract(x, self._prev, out=self._buf)
        self._buf *= 1.0 / ((t - self._t_prev) * period(dt))
        return self._buf


class DerivatorDouble(_Derivator):
    """out = the rate of change of a double signal."""

    class_name = "Derivator<double>"
    doc = "out = (in(t) - in(t')) / ((t - t') dt), 0 at the first time"
    value_type = "double"

    def __init__(self, name: str, pool: Pool) -> None:
        self._prev = 0.0
        self._cur = 0.0
        super().__init__(name, pool)

    def _compute(self, t: int) -> float:
        x = float(self.in_(t))
        dt = _positive(self.dt(t), self.dt.fullname)  # a plugged dt is not checked on its way in
        if self._t_cur is not None and t > self._t_cur:
            self._t_prev, self._prev = self._t_cur, self._cur
        self._cur, self._t_cur = x, t
        if self._t_prev is None:
            return 0.0
        return (x - self._prev) / ((t - self._t_prev) * period(dt))
