"""CoMFreezer (sot-core): the CoM reference of a pattern generator, held once the walk ended.

freezedCoM follows CoMRef while PGInProcess is set, and for 200 ticks (1 s) after it switched off, then
keeps the last value: the stack is not disturbed by a reference that drifts after a walk.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..graph import Entity, types

if TYPE_CHECKING:
    from ..graph.pool import Pool

HOLD_AFTER_STOP = 200  # ticks


class CoMFreezer(Entity):
    """freezedCoM = CoMRef while walking and 1 s after, then its last value."""

    class_name = "CoMFreezer"
    doc = "freezedCoM = CoMRef while PGInProcess and 200 ticks after it stops, then held"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._last = np.zeros(3)
        self._previous_in_process = False
        self._last_stop = -1
        self.CoMRef = self.add_input("CoMRef", types.VECTOR, doc="the CoM reference (pg.comref)")
        self.PGInProcess = self.add_input("PGInProcess", types.INT, doc="1 while walking (pg.inprocess)")
        self.freezedCoM = self.add_output("freezedCoM", types.VECTOR, self._compute,
                                          (self.CoMRef, self.PGInProcess), always=True,
                                          doc="the reference, held after the walk")

    def _compute(self, t: int) -> np.ndarray:
        walking = bool(self.PGInProcess.value)
        ref = self.CoMRef.value
        if self._last_stop < 0:  # the first value
            self._last_stop = t
            self._last = np.array(ref, dtype=float)
            self._previous_in_process = walking
            return self._last
        if walking:
            self._last = np.array(ref, dtype=float)
        elif self._previous_in_process:  # the walk just ended
            self._last_stop = t
            self._last = np.array(ref, dtype=float)
        elif t < self._last_stop + HOLD_AFTER_STOP:
            self._last = np.array(ref, dtype=float)
        self._previous_in_process = walking
        return self._last
