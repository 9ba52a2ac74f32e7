"""`FeatureJointLimits`: keep joints away from their limits (inputs `joint`, `upperJl`, `lowerJl`, plugged
from the robot's state and `dyn.upperJl` / `dyn.lowerJl`).

Per joint i, with l, u its limits, w = u − l and n = 2(q − l)/w − 1 the normalised position (−1 at the lower
limit, +1 at the upper one), the row is active when q is within `threshold`·w of a limit, i.e. |n| > b with
b = 1 − 2·threshold:

    e_i = n − clip(n, −b, b)      J_i = (2/w)·δ_i on active rows, 0 elsewhere

so the error is zero inside the allowed zone and the normalised overshoot into the zone near a limit (a
task on it pushes the joint back, continuously). Joints with an infinite limit (the free-flyer) are never
active; `actuate` drops the free-flyer's six rows altogether (selec = #6:).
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
    """e(q) = n(q) − clip(n(q), −b, b), n = 2(q − l)/w − 1; J = diag(2/w) on active rows."""

    class_name = "FeatureJointLimits"
    doc = "joint limits: error = normalised overshoot into the zone within threshold·range of a limit"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.threshold = 0.1
        self.joint = self.add_input("joint", types.VECTOR, doc="the state q (size nv)")
        self.upperJl = self.add_input("upperJl", types.VECTOR, doc="upper limits (state layout, dyn.upperJl)")
        self.lowerJl = self.add_input("lowerJl", types.VECTOR, doc="lower limits (state layout, dyn.lowerJl)")
        self._e = np.zeros(0)
        self._J = np.zeros((0, 0))
        self._gain = np.zeros(0)
        self._outputs((self.joint, self.upperJl, self.lowerJl), (self.joint, self.upperJl, self.lowerJl))

    def _normalised(self, t: int) -> tuple[np.ndarray, np.ndarray]:
        q, up, lo = self.joint(t), self.upperJl(t), self.lowerJl(t)
        if not q.shape == up.shape == lo.shape:
            raise ArgError(f"{self.name}: joint, upperJl and lowerJl must have one size, got {q.size}, "
                           f"{up.size} and {lo.size}")
        with np.errstate(invalid="ignore", divide="ignore"):
            w = up - lo
            n = 2.0 * (q - lo) / w - 1.0
            g = 2.0 / w
        finite = np.isfinite(n) & np.isfinite(g) & (w > 0)
        n[~finite] = 0.0
        g[~finite] = 0.0
        return n, g

    def _full_error(self, t: int, des: Feature | None) -> np.ndarray:
        n, g = self._normalised(t)
        b = 1.0 - 2.0 * self.threshold
        self._gain = g * (np.abs(n) > b)
        self._e = n - np.clip(n, -b, b)
        return self._e

    def _full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        self.error(t)  # the active rows of this time
        g = self._gain
        J = self._J
        if J.shape != (g.size, g.size):
            J = self._J = np.zeros((g.size, g.size))
        else:
            J[:] = 0.0
        J.ravel()[:: g.size + 1] = g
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
