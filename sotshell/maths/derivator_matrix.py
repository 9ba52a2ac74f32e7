"""`Derivator<Matrix>` (sot-core 2010): the finite difference of a matrix signal, as `Derivator<vector>` computes
it for vectors (same `dt`, a 2010 rate above 1 included; 0 at the first time and after a change of shape)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..graph import Entity, types
from .derivator import DT_DEFAULT, _positive, period

if TYPE_CHECKING:
    from ..graph.pool import Pool


class DerivatorMatrix(Entity):
    """out = (in(t) − in(t′)) / ((t − t′)·dt), entry by entry, for a matrix."""

    class_name = "Derivator<Matrix>"
    doc = "out = (in(t) - in(t')) / ((t - t') dt) of a matrix, 0 at the first time"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._prev: np.ndarray | None = None
        self._t_prev: int | None = None
        self._cur: np.ndarray | None = None
        self._t_cur: int | None = None
        self.in_ = self.add_input("in", types.MATRIX, doc="the matrix to differentiate")
        self.dt = self.add_input("dt", types.DOUBLE, default=DT_DEFAULT, validator=_positive,
                                 doc="the time of one tick, in seconds (above 1: a 2010 rate in Hz)")
        self.out = self.add_output("out", types.MATRIX, self._compute, (self.in_, self.dt), always=True,
                                   doc="(in(t) - in(t')) / ((t - t') dt)")

    def _compute(self, t: int) -> np.ndarray:
        x = np.array(self.in_.value, dtype=float)
        dt = _positive(self.dt.value, self.dt.fullname)
        if self._t_cur is not None and t > self._t_cur:
            self._t_prev, self._prev = self._t_cur, self._cur
        self._cur, self._t_cur = x, t
        if self._prev is None or self._t_prev is None or self._prev.shape != x.shape:
            self._t_prev = None
            return np.zeros_like(x)
        return (x - self._prev) / ((t - self._t_prev) * period(dt))
