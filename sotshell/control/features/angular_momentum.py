"""`FeatureAngularMomentum`: the angular momentum about the CoM, held at zero (resolved momentum control).

    new FeatureAngularMomentum featureMomentum
    plug dyn.Jmomenta featureMomentum.Jmomenta     # A_G(q), Dynamic's centroidal momentum matrix (6 x nv)
    set featureMomentum.selec 110                  # its pitch and yaw rows (roll 0, pitch 1, yaw 2)
    plug pg.inprocess featureMomentum.active       # only while walking (0: the feature has no row)
    new Task taskMomentum
    taskMomentum.add featureMomentum

Why: the cart-table model behind the pattern generator lumps the robot in its CoM. A swing leg moved forward
fast has an angular momentum about the CoM that the model does not see, and its rate is a moment on the body
that the plan does not count. A task J q̇ = 0 on the angular rows of the centroidal momentum matrix A_G (Kajita
et al., "Resolved momentum control", IROS 2003, with a zero reference), below the feet, the CoM and the waist,
makes the free joints (the arms, the torso) carry the opposite momentum. Measured in MuJoCo on Talos's 0.35 m
steps in 0.8 + 0.2 s (demos/walk.sot, docs/push-map.md "The angular momentum held at zero"): the pitch momentum
4.45 -> 1.28 kg m²/s RMS, the base's pitch range 0.044 -> 0.026 rad, and the walk that fell goes to its end.

The error is zero (the rows ask q̇ for zero angular momentum, whatever the gain), the jacobian the angular rows
3-5 of `Jmomenta` (Pinocchio's centroidal map: world axes, about the CoM) chosen by `selec`. While `active` is
0 the feature has no row and the task leaves the stack's solution exactly as without it: the posture below then
brings the arms back, which a zero-momentum row would forbid.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import types
from ..row_kernel import RowKernel, Stale
from .base import Feature, FullRows

if TYPE_CHECKING:
    from ...graph.pool import Pool

_ZERO = np.zeros(3)
_ZERO.flags.writeable = False
_NO_ROWS = np.zeros(0)
_NO_ROWS.flags.writeable = False


class FeatureAngularMomentum(Feature):
    """e = 0, J = the angular rows of A_G (selec: roll, pitch, yaw); no row while `active` is 0."""

    class_name = "FeatureAngularMomentum"
    doc = "angular momentum about the CoM held at zero: J = the angular rows of A_G (dyn.Jmomenta), e = 0"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.Jmomenta = self.add_input("Jmomenta", types.MATRIX,
                                       doc="the centroidal momentum matrix A_G (6 x nv, dyn.Jmomenta)")
        self.active = self.add_input("active", types.INT, default=1,
                                     doc="1: the rows act; 0: no row (plug pg.inprocess: only while walking)")
        self._none = np.zeros((0, 0))
        self.declare_outputs((self.active,), (self.Jmomenta, self.active))

    def full_error(self, t: int, des: Feature | None) -> np.ndarray:
        return _ZERO

    def full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        a = self.Jmomenta.value  # (an input of the jacobian's dependencies: pulled just before)
        if a.ndim != 2 or a.shape[0] != 6:
            raise ArgError(f"{self.name}.Jmomenta must be the 6 x nv centroidal momentum matrix (dyn.Jmomenta), "
                           f"got {'x'.join(map(str, a.shape))}")
        return a[3:]

    def _compute_error(self, t: int) -> np.ndarray:
        if not self.active.value:
            return _NO_ROWS
        return super()._compute_error(t)

    def _compute_errordot(self, t: int) -> np.ndarray:
        if not self.active.value:  # (no row: an errordotIN given, of the 3 rows, waits for the rows to come back)
            return _NO_ROWS
        return super()._compute_errordot(t)

    def _compute_jacobian(self, t: int) -> np.ndarray:
        if not self.active.value:
            n = self.Jmomenta.value.shape[-1]
            if self._none.shape[1] != n:
                self._none = np.zeros((0, n))
            return self._none
        return super()._compute_jacobian(t)

    def row_kernel(self, n: int) -> RowKernel | None:
        """The rows of selec as rows of a compiled stack (the zero error and A_G's angular rows copied, no output
        pulled), or no row while inactive; the kernel goes Stale when `active` changes (the stack then makes its
        program again: twice a walk). None for a subclass that computes its rows otherwise."""
        if not self._copies_full_rows(FeatureAngularMomentum):
            return None
        a = self.Jmomenta.value
        if a is None or a.shape != (6, n):
            return None
        if not self.active.value:
            return _MomentumRows(self, 0, 3)
        return _MomentumRows.of(self, 3)


class _MomentumRows(FullRows):
    """A FeatureAngularMomentum in a compiled stack, active (its rows) or not (none), Stale once that changes."""

    __slots__ = ("acting",)

    def __init__(self, f: FeatureAngularMomentum, rows: int, full: int | None = None) -> None:
        super().__init__(f, rows, full, FeatureAngularMomentum)  # (its own `_compute_errordot`: none while inactive)
        self.acting = bool(f.active.value)

    def holds(self) -> bool:
        return super().holds() and bool(self.feature.active.value) == self.acting  # type: ignore[attr-defined]

    def write(self, t: int) -> None:
        if self.acting:
            super().write(t)
        elif not self.holds():
            raise Stale

    def errordot(self, t: int) -> np.ndarray:
        return super().errordot(t) if self.acting else _NO_ROWS
