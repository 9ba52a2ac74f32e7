"""`Kalman` (sot-core): a linear Kalman filter, one predict-update step per new time.

    x̂⁻ = x_pred (default F x̂),   ŷ = y_pred (default H x̂⁻)
    P⁻ = F P Fᵀ + Q,   S = H P⁻ Hᵀ + R,   K = P⁻ Hᵀ S⁻¹
    x̂ = x̂⁻ + K (y − ŷ),   P = P⁻ − K H P⁻

Inputs y (the measure), F, H, Q, R, and optionally x_pred / y_pred (a non-linear model's prediction, as the
later sot-core); outputs x_est and P. At time 0 they are the initial values (`setInitialState`,
`setInitialVariance`); each later time makes one step from the last estimate.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Matrix, Vector

if TYPE_CHECKING:
    from ...graph.pool import Pool

_EMPTY = np.zeros(0)


class Kalman(Entity):
    """Linear Kalman filter: x_est and P from y, F, H, Q, R (one step per tick)."""

    class_name = "Kalman"
    doc = "linear Kalman filter: inputs y, F, H, Q, R (x_pred, y_pred optional); outputs x_est, P"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.x = np.zeros(0)
        self.P = np.zeros((0, 0))
        self._stepped = 0  # the time of the estimate held
        self.y = self.add_input("y", types.VECTOR, doc="the measure")
        self.F = self.add_input("F", types.MATRIX, doc="the transition model")
        self.H = self.add_input("H", types.MATRIX, doc="the measure model")
        self.Q = self.add_input("Q", types.MATRIX, doc="the transition noise's covariance")
        self.R = self.add_input("R", types.MATRIX, doc="the measure noise's covariance")
        self.x_pred = self.add_input("x_pred", types.VECTOR, default=_EMPTY,
                                     doc="the predicted state (default F x_est)")
        self.y_pred = self.add_input("y_pred", types.VECTOR, default=_EMPTY,
                                     doc="the predicted measure (default H x_pred)")
        ins = (self.y, self.F, self.H, self.Q, self.R, self.x_pred, self.y_pred)
        self.x_est = self.add_output("x_est", types.VECTOR, self._x_est, ins, doc="the state estimate")
        self.P_out = self.add_output("P", types.MATRIX, self._p, ins, doc="its covariance")

    def _step(self, t: int) -> None:
        if t <= self._stepped:
            return
        n = self.x.size
        f, h, q, r = self.F(t), self.H(t), self.Q(t), self.R(t)
        y = self.y(t)
        m = y.size
        for what, a, shape in (("F", f, (n, n)), ("Q", q, (n, n)), ("H", h, (m, n)), ("R", r, (m, m))):
            if a.shape != shape:
                raise ArgError(f"{self.name}.{what} must be {shape[0]}x{shape[1]} (state {n}, measure {m}), "
                               f"got {a.shape[0]}x{a.shape[1] if a.ndim > 1 else 1}")
        xp = self.x_pred(t)
        xp = f @ self.x if xp.size == 0 else xp
        yp = self.y_pred(t)
        yp = h @ xp if yp.size == 0 else yp
        if xp.shape != (n,) or yp.shape != (m,):
            raise ArgError(f"{self.name}: x_pred must have size {n} and y_pred size {m}")
        pp = f @ self.P @ f.T + q
        s = h @ pp @ h.T + r
        try:
            k = np.linalg.solve(s.T, (pp @ h.T).T).T
        except np.linalg.LinAlgError:
            raise ArgError(f"{self.name}: the innovation covariance H P Hᵀ + R is singular") from None
        self.x = xp + k @ (y - yp)
        self.P = pp - k @ h @ pp
        self._stepped = t

    def _x_est(self, t: int) -> np.ndarray:
        self._step(t)
        return self.x.copy()

    def _p(self, t: int) -> np.ndarray:
        self._step(t)
        return self.P.copy()

    @command("setInitialState", Arg("x", Vector()), help="The initial estimate (its size is the state's).")
    def set_initial_state(self, x: np.ndarray) -> None:
        self.x = np.array(x, dtype=float)
        if self.P.shape != (x.size, x.size):
            self.P = np.zeros((x.size, x.size))
        self._stepped = self.pool.time
        self.invalidate()

    @command("setInitialVariance", Arg("P", Matrix()), help="The initial covariance (n x n).")
    def set_initial_variance(self, p: np.ndarray) -> None:
        if p.ndim != 2 or p.shape[0] != p.shape[1] or (self.x.size and p.shape[0] != self.x.size):
            n = f"{self.x.size}x{self.x.size}" if self.x.size else "square"
            raise ArgError(f"{self.name}.setInitialVariance: expected a {n} matrix (the state's covariance), "
                           f"got {p.shape[0]}x{p.shape[1] if p.ndim > 1 else 1}")
        self.P = np.array(p, dtype=float)
        if self.x.size == 0:
            self.x = np.zeros(p.shape[0])
        self._stepped = self.pool.time
        self.invalidate()
