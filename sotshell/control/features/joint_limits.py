"""`FeatureJointLimits`: keep joints away from their limits (inputs `joint`, `upperJl`, `lowerJl`, plugged
from the robot's state and `dyn.upperJl` / `dyn.lowerJl`).

Per joint i, with l, u its limits, w = u − l and n = 2(q − l)/w − 1 the normalised position (−1 at the lower
limit, +1 at the upper one), the row is active when q is within `threshold`·w of a limit, i.e. |n| > b with
b = 1 − 2·threshold:

    e_i = n − clip(n, −b, b)      J_i = (2/w)·δ_i on active rows, 0 elsewhere

so the error is zero inside the allowed zone and the normalised overshoot into the zone near a limit (a
task on it pushes the joint back, continuously). Joints with an infinite limit (the free-flyer) are never
active; `actuate` drops the free-flyer's six rows altogether (selec = #6:).

Only the active rows (among the selected ones) are output, so the feature's dimension follows the joints
that are near a limit: with none near, it has no row and its level costs the solver nothing (the inactive
rows, all zero, would only make the stack rank-deficient).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Arg, command, types
from ...graph.commands import Double
from ...language.literals import parse_flags
from .base import Feature, zeros

if TYPE_CHECKING:
    from ...graph.pool import Pool


#: The share of a joint's range, at each end, where its row is active (`setThreshold` changes it).
DEFAULT_THRESHOLD = 0.1

class FeatureJointLimits(Feature):
    """e(q) = n(q) − clip(n(q), −b, b), n = 2(q − l)/w − 1; J = diag(2/w); the active rows only."""

    class_name = "FeatureJointLimits"
    doc = "joint limits: error = normalised overshoot into the zone within threshold·range of a limit"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.threshold = DEFAULT_THRESHOLD
        self.joint = self.add_input("joint", types.VECTOR, doc="the state q (size nv)")
        self.upperJl = self.add_input("upperJl", types.VECTOR, doc="upper limits (state layout, dyn.upperJl)")
        self.lowerJl = self.add_input("lowerJl", types.VECTOR, doc="lower limits (state layout, dyn.lowerJl)")
        self._n = np.zeros(0)
        self._abs = np.zeros(0)
        self._mask = np.zeros(0, dtype=bool)
        self._act = np.zeros(0, dtype=np.intp)
        self._none = np.zeros((0, 0))  # the jacobian when no joint is near a limit
        self._key: tuple = ()
        self._prep: tuple[np.ndarray, np.ndarray] = (np.zeros(0), np.zeros(0))
        self.declare_outputs((self.joint, self.upperJl, self.lowerJl), (self.joint, self.upperJl, self.lowerJl))

    #: The jacobian keeps the active rows that the error found (and overrides `_compute_jacobian` for that).
    jacobian_uses_error = True

    def _prepared(self, t: int, up: np.ndarray, lo: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Per joint: g = 2/w and c = g·l + 1, both 0 where a limit is infinite and on the rows `selec` leaves
        out (so that n = g·q − c = 0 there: never active); recomputed only when the limits or `selec` change
        (the limits are constants of the robot)."""
        size = up.shape[0]
        key = (self.upperJl.version, self.lowerJl.version, size, self.selec.value)
        if key != self._key:
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                w = up - lo
                g = 2.0 / w
            keep = np.isfinite(lo) & np.isfinite(up) & np.isfinite(g) & (w > 0)
            idx = self._rows(t, size)
            selected = np.zeros(size, dtype=bool)
            selected[slice(None) if idx is None else idx] = True
            keep &= selected
            g = np.where(keep, g, 0.0)
            self._prep = (g, np.where(keep, g * np.where(keep, lo, 0.0) + 1.0, 0.0))
            self._n, self._abs, self._mask = np.zeros(size), np.zeros(size), np.zeros(size, dtype=bool)
            self._key = key
        return self._prep

    def _normalised(self, t: int) -> np.ndarray:
        """n = 2(q − l)/w − 1 per joint (0 where a limit is infinite or the row is not selected)."""
        q, up, lo = self.joint.value, self.upperJl.value, self.lowerJl.value  # dependencies: pulled
        if not q.shape == up.shape == lo.shape:
            raise ArgError(f"{self.name}: joint, upperJl and lowerJl must have one size, got {q.size}, "
                           f"{up.size} and {lo.size}")
        g, c = self._prepared(t, up, lo)
        n = np.multiply(q, g, out=self._n)
        n -= c
        return n

    def _compute_error(self, t: int) -> np.ndarray:
        n = self._normalised(t)
        self._full_n = n.shape[0]
        b = 1.0 - 2.0 * self.threshold
        act = self._act = np.greater(np.abs(n, out=self._abs), b, out=self._mask).nonzero()[0]
        if not act.size:
            return zeros(0)
        na = n[act]
        return na - np.clip(na, -b, b)

    def _compute_jacobian(self, t: int) -> np.ndarray:
        act = self._act  # the active rows of this time: the error is a dependency, computed just before
        g = self._prep[0]
        if not act.size:
            if self._none.shape[1] != g.size:
                self._none = np.zeros((0, g.size))
            return self._none
        J = np.zeros((act.size, g.size))
        J[np.arange(act.size), act] = g[act]
        return J

    @command("setThreshold", Arg("threshold", Double()),
             help="Fraction of each joint's range, near a limit, where the feature is active (0 to 0.5).")
    def set_threshold(self, x: float) -> None:
        if not 0.0 <= x < 0.5:
            raise ArgError(f"{self.name}.setThreshold: expected a fraction in [0, 0.5), got {x}")
        self.threshold = x
        self.error.invalidate()
        self.jacobian.invalidate()

    @command("actuate", help="Use the actuated joints only (drop the free-flyer's six rows: selec = #6:).")
    def actuate(self) -> None:
        self.selec.set_value(parse_flags("#6:"), self.pool.time)
