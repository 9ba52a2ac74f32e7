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
from .base import Feature

if TYPE_CHECKING:
    from ...graph.pool import Pool


class FeatureJointLimits(Feature):
    """e(q) = n(q) − clip(n(q), −b, b), n = 2(q − l)/w − 1; J = diag(2/w); the active rows only."""

    class_name = "FeatureJointLimits"
    doc = "joint limits: error = normalised overshoot into the zone within threshold·range of a limit"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.threshold = 0.1
        self.joint = self.add_input("joint", types.VECTOR, doc="the state q (size nv)")
        self.upperJl = self.add_input("upperJl", types.VECTOR, doc="upper limits (state layout, dyn.upperJl)")
        self.lowerJl = self.add_input("lowerJl", types.VECTOR, doc="lower limits (state layout, dyn.lowerJl)")
        self._e = np.zeros(0)
        self._gain = np.zeros(0)
        self._act = np.zeros(0, dtype=np.intp)
        self._limits_key: tuple = ()
        self._lim: tuple[np.ndarray, np.ndarray, np.ndarray] = (np.zeros(0), np.zeros(0), np.zeros(0, bool))
        self._outputs((self.joint, self.upperJl, self.lowerJl), (self.joint, self.upperJl, self.lowerJl))

    #: The jacobian keeps the active rows that the error found (and overrides `_compute_jacobian` for that).
    jacobian_uses_error = True

    def _limits(self, up: np.ndarray, lo: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per joint: the lower limit, 2/w and 1 (both 0 where a limit is infinite, so that n = 0 there);
        recomputed only when the limits change (they are constants of the robot)."""
        key = (self.upperJl.version, self.lowerJl.version, up.shape)
        if key != self._limits_key:
            with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
                w = up - lo
                g = 2.0 / w
            finite = np.isfinite(lo) & np.isfinite(up) & np.isfinite(g) & (w > 0)
            g[~finite] = 0.0
            self._lim = (np.where(finite, lo, 0.0), g, finite.astype(float))
            self._limits_key = key
        return self._lim

    def _normalised(self, t: int) -> tuple[np.ndarray, np.ndarray]:
        q, up, lo = self.joint(t), self.upperJl(t), self.lowerJl(t)
        if not q.shape == up.shape == lo.shape:
            raise ArgError(f"{self.name}: joint, upperJl and lowerJl must have one size, got {q.size}, "
                           f"{up.size} and {lo.size}")
        lo0, g, one = self._limits(up, lo)
        n = (q - lo0) * g
        n -= one
        return n, g

    def _full_error(self, t: int, des: Feature | None) -> np.ndarray:
        n, g = self._normalised(t)
        b = 1.0 - 2.0 * self.threshold
        self._gain = g * (np.abs(n) > b)
        e = self._e = np.maximum(n, -b)  # n - clip(n, -b, b), with two ufuncs and no temporary
        np.minimum(e, b, out=e)
        np.subtract(n, e, out=e)
        return e

    def _active(self) -> np.ndarray:
        """Indices, among the full rows, of the selected rows that are active (after `_full_error`)."""
        g = self._gain
        idx = self._rows(0, g.size)
        if idx is None:
            return np.flatnonzero(g)
        rows = np.arange(g.size)[idx]
        return rows[g[rows] != 0.0]

    def _compute_error(self, t: int) -> np.ndarray:
        e = self._full_error(t, self._des)
        self._full_n = e.shape[0]
        self._act = self._active()
        return e[self._act]

    def _compute_jacobian(self, t: int) -> np.ndarray:
        act = self._act  # the active rows of this time: the error is a dependency, computed just before
        J = np.zeros((act.size, self._gain.size))
        J[np.arange(act.size), act] = self._gain[act]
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
