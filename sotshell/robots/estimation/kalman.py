"""`Kalman` (sot-core): a linear Kalman filter, one predict-update step per new time.

    x̂⁻ = x_pred (default F x̂),   ŷ = y_pred (default H x̂⁻)
    P⁻ = F P Fᵀ + Q,   S = H P⁻ Hᵀ + R,   K = P⁻ Hᵀ S⁻¹
    x̂ = x̂⁻ + K (y − ŷ),   P = P⁻ − K H P⁻

Inputs y (the measure), F, H, Q, R, and optionally x_pred / y_pred (a non-linear model's prediction, as the
later sot-core); outputs x_est and P. At time 0 they are the initial values (`setInitialState`,
`setInitialVariance`); each later time makes one step from the last estimate.

The 2010 sot-core spellings: `Ymes` (y), `A` (F), `Xest` (x_est); and its model set-ups from the current
measure z (m entries), with dt the control period unless given:

    kf.constantVelocity NOISE [NOISE_STATE [DT]]      # x = [y; ẏ]: F = [[I, dt I], [0, I]]
    kf.constantAcceleration NOISE [NOISE_STATE [DT]]  # x = [y; ẏ; ÿ]: F = [[I, dt I, dt²/2 I], [0, I, dt I], [0, 0, I]]

H = [I 0 ...], R = NOISE·I, Q the white-noise (jerk / acceleration) model scaled by NOISE_STATE, x̂ = [z; 0 ...],
P the 2010 start covariance. (sot-core's constant-acceleration F had dt²/2 where the last diagonal block is
I: an evident slip, which made the acceleration vanish at each step.)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Double, Matrix, Vector

if TYPE_CHECKING:
    from ...graph.pool import Pool

_EMPTY = np.zeros(0)


class Kalman(Entity):
    """Linear Kalman filter: x_est and P from y, F, H, Q, R (one step per tick)."""

    class_name = "Kalman"
    doc = "linear Kalman filter: inputs y, F, H, Q, R (x_pred, y_pred optional); outputs x_est, P"
    signal_aliases = {"Ymes": "y", "A": "F", "Xest": "x_est"}  # sot-core 2010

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

    # -- the 2010 model set-ups ------------------------------------------------------------------------------
    @command("constantVelocity", Arg("noise", Double()), Arg("noiseState", Double(), default=None),
             Arg("dt", Double(), default=None),
             help="2010: a constant-velocity model of the current measure (R = noise·I, Q from noiseState "
                  "(default: noise), dt default the control period).")
    def constant_velocity(self, noise: float, noise_state: float | None = None, dt: float | None = None) -> None:
        self._constant_model(2, noise, noise_state, dt)

    @command("constantAcceleration", Arg("noise", Double()), Arg("noiseState", Double(), default=None),
             Arg("dt", Double(), default=None),
             help="2010: a constant-acceleration model of the current measure (R = noise·I, Q from noiseState "
                  "(default: noise), dt default the control period).")
    def constant_acceleration(self, noise: float, noise_state: float | None = None,
                              dt: float | None = None) -> None:
        self._constant_model(3, noise, noise_state, dt)

    def _constant_model(self, order: int, noise: float, noise_state: float | None, dt: float | None) -> None:
        """F, H, Q, R, x̂ and P of sot-core's initFilterCteVelocity / initFilterCteAcceleration, for the
        measure as it is now (z0 = z1 = z2 = z, so the start velocity and acceleration are 0)."""
        z = np.asarray(self.y.refresh(self.pool.time), dtype=float)
        if z.ndim != 1 or z.size == 0:
            raise ArgError(f"{self.name}: the measure y (Ymes) must be a vector with a value first "
                           f"(plug it, then compute its source)")
        dt = self.pool.session.control_period if dt is None else dt
        sq = noise if noise_state is None else noise_state
        if not (np.isfinite(noise) and np.isfinite(sq) and noise >= 0 and sq >= 0):
            raise ArgError(f"{self.name}: the noises must be finite and >= 0, got {noise:g} and {sq:g}")
        if not (np.isfinite(dt) and dt > 0):
            raise ArgError(f"{self.name}: dt must be a positive time (s), got {dt:g}")
        sr = noise
        m, eye = z.size, np.eye(z.size)
        # per measured component, the 1-D blocks of the model (position, velocity[, acceleration])
        if order == 2:
            f1 = np.array([[1.0, dt], [0.0, 1.0]])
            q1 = sq * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
            p1 = np.array([[sr, sr / (2 * dt)], [sr / (2 * dt), sq * 2 * dt / 3 + sr / (2 * dt**2)]])
        else:
            f1 = np.array([[1.0, dt, dt**2 / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
            q1 = sq * np.array([[dt**5 / 20, dt**4 / 8, dt**3 / 6],
                                [dt**4 / 8, dt**3 / 3, dt**2 / 2],
                                [dt**3 / 6, dt**2 / 2, dt]])
            c = 9 * dt**2 * sq / 40 + 6 / dt**3 * sr
            p1 = np.array([[sr, 1.5 / dt * sr, sr / dt**2],
                           [1.5 / dt * sr, dt**3 / 3 * sq + 13 / (2 * dt**2) * sr, c],
                           [sr / dt**2, c, 23 * dt / 30 * sq + 6 / dt**4 * sr]])
        t = self.pool.time
        self.F.set_value(np.kron(f1, eye), t)
        h = np.zeros((m, order * m))
        h[:, :m] = eye
        self.H.set_value(h, t)
        self.Q.set_value(np.kron(q1, eye), t)
        self.R.set_value(sr * eye, t)
        self.x = np.concatenate([z] + [np.zeros(m)] * (order - 1))
        self.P = np.kron(p1, eye)
        self._stepped = t
        self.invalidate()
