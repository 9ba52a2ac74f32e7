"""ZMP preview control on the cart-table model (Kajita et al. 2003), x and y at once.

The model per horizontal axis is a triple integrator with jerk input,
``x = (c, c', c'')``, ZMP ``p = c - (z_c / g) c''``. The controller is the
optimal servo of Katayama et al. (1985) used by Kajita: integral of the ZMP
error plus state feedback plus a preview of the future ZMP reference,

    u(k) = -G_i sum_{i<=k} (p(i) - p_ref(i)) - G_x x(k) - sum_{j=1}^{N-1} G_d(j) p_ref(k + j),

with the gains from the discrete algebraic Riccati equation of the error system.
The reference is assumed constant after the window (the tail of the preview series
is added to the last gain), which makes the law translation invariant.
The gains depend only on ``(dt, z_c, preview_time, Qe, R, g)``; they are computed
once per parameter tuple and cached at module level, so rebuilding is free.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PreviewController", "PreviewGains", "preview_gains", "clear_gain_cache"]


@dataclass(frozen=True)
class PreviewGains:
    """Read-only discrete model and gains for one parameter tuple (shared, never mutated)."""

    A: np.ndarray  # (3, 3) discrete cart-table dynamics
    B: np.ndarray  # (3,) jerk input
    C: np.ndarray  # (3,) ZMP output row
    Gi: float  # gain on the integrated ZMP error
    Gx: np.ndarray  # (3,) state feedback
    Gd: np.ndarray  # (N - 1,) preview gains, Gd[j - 1] multiplies p_ref(k + j)
    n_preview: int  # rows of the reference window, current tick included


_GAIN_CACHE: dict[tuple[float, ...], PreviewGains] = {}


def clear_gain_cache() -> None:
    """Forget every cached gain set (tests, or to free memory)."""
    _GAIN_CACHE.clear()


def _solve_dare(a: np.ndarray, b: np.ndarray, q: np.ndarray, r: float) -> np.ndarray:
    """Stabilising solution of the DARE; scipy when present, else a Riccati iteration."""
    try:
        from scipy.linalg import solve_discrete_are
    except ImportError:  # pragma: no cover - scipy is a declared dependency of the venv
        solve_discrete_are = None
    if solve_discrete_are is not None:
        return np.asarray(solve_discrete_are(a, b, q, np.array([[r]])))
    p = q.copy()
    for _ in range(200000):
        bp = b.T @ p
        k = np.linalg.solve(r + bp @ b, bp @ a)
        p_new = a.T @ p @ a - a.T @ p @ b @ k + q
        if np.max(np.abs(p_new - p)) <= 1e-12 * max(1.0, np.max(np.abs(p_new))):
            return p_new
        p = p_new
    raise RuntimeError("Riccati iteration did not converge")


def preview_gains(
    dt: float,
    com_height: float,
    preview_time: float = 1.6,
    qe: float = 1.0,
    r: float = 1e-6,
    gravity: float = 9.81,
) -> PreviewGains:
    """Gains for a parameter tuple, from the cache when already computed (the DARE is solved once)."""
    for name, value in (("dt", dt), ("com_height", com_height), ("preview_time", preview_time),
                        ("qe", qe), ("r", r), ("gravity", gravity)):
        if not np.isfinite(value) or value <= 0.0:
            raise ValueError(f"preview control: {name} must be a positive number, got {value!r}")
    n_preview = int(round(preview_time / dt))
    if n_preview < 2:
        raise ValueError(
            f"preview control: preview_time must cover at least 2 ticks of dt={dt}, got {preview_time}"
        )
    key = (float(dt), float(com_height), float(preview_time), float(qe), float(r), float(gravity))
    cached = _GAIN_CACHE.get(key)
    if cached is not None:
        return cached

    a = np.array([[1.0, dt, dt * dt / 2.0], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
    b = np.array([dt**3 / 6.0, dt * dt / 2.0, dt])
    c = np.array([1.0, 0.0, -com_height / gravity])
    # Error system on (e, dx): e(k+1) = e(k) + C A dx(k) + C B du(k) - dp_ref(k+1).
    at = np.zeros((4, 4))
    at[0, 0] = 1.0
    at[0, 1:] = c @ a
    at[1:, 1:] = a
    bt = np.concatenate(([c @ b], b)).reshape(4, 1)
    qt = np.zeros((4, 4))
    qt[0, 0] = qe
    p = _solve_dare(at, bt, qt, r)
    s = float(r + (bt.T @ p @ bt)[0, 0])
    k = (bt.T @ p @ at)[0] / s
    gi = float(k[0])
    gx = k[1:].copy()
    ac = at - bt @ k.reshape(1, 4)
    gd = np.empty(n_preview - 1)
    ident = np.array([1.0, 0.0, 0.0, 0.0])
    x = -ac.T @ p @ ident
    gd[0] = -gi
    for j in range(1, n_preview - 1):
        gd[j] = float(bt[:, 0] @ x) / s
        x = ac.T @ x
    # The reference is taken constant after the window: the rest of the (geometric) gain
    # series is folded into the last gain, so the law is translation invariant
    # (G_x[0] + sum G_d = 0: a robot standing still anywhere gets zero jerk).
    tail = np.linalg.solve(np.eye(4) - ac.T, x)
    gd[-1] += float(bt[:, 0] @ tail) / s
    for arr in (a, b, c, gx, gd):
        arr.setflags(write=False)
    gains = PreviewGains(A=a, B=b, C=c, Gi=gi, Gx=gx, Gd=gd, n_preview=n_preview)
    _GAIN_CACHE[key] = gains
    return gains


class PreviewController:
    """Cart-table CoM driven by ZMP preview control, both horizontal axes in one state.

    ``step(window)`` takes the ZMP reference for the ticks ``k, k+1, ..., k + n_preview - 1``
    (row 0 is the current tick, used for the integral error; rows 1.. are the preview)
    and advances the model one ``dt``. ``com`` (3, z = ``com_height``), ``com_vel``,
    ``com_acc`` and ``zmp`` (model ZMP, z = 0) are updated in place after each step.
    """

    def __init__(
        self,
        dt: float,
        com_height: float,
        preview_time: float = 1.6,
        qe: float = 1.0,
        r: float = 1e-6,
        gravity: float = 9.81,
    ) -> None:
        self.gains = preview_gains(dt, com_height, preview_time, qe, r, gravity)
        self.dt = float(dt)
        self.com_height = float(com_height)
        self.gravity = float(gravity)
        self.n_preview = self.gains.n_preview
        self._x = np.zeros((3, 2))  # rows: position, velocity, acceleration; columns: x, y
        self._esum = np.zeros(2)
        self._u = np.zeros(2)
        self._tmp = np.zeros((3, 2))
        self._gd = self.gains.Gd
        self._gx = self.gains.Gx
        self._a = self.gains.A
        self._b = self.gains.B.reshape(3, 1)
        self._c2 = self.com_height / self.gravity
        self.com = np.zeros(3)
        self.com_vel = np.zeros(3)
        self.com_acc = np.zeros(3)
        self.zmp = np.zeros(3)
        self.reset(np.zeros(2))

    def reset(self, com_xy: np.ndarray, com_vel_xy: np.ndarray | None = None,
              com_acc_xy: np.ndarray | None = None) -> None:
        """Put the cart at ``com_xy`` (at rest unless velocities are given) and clear the integral."""
        xy = np.asarray(com_xy, dtype=float).reshape(-1)
        if xy.shape != (2,) and xy.shape != (3,):
            raise ValueError(f"reset: com_xy must have 2 (or 3) components, got shape {xy.shape}")
        self._x[:] = 0.0
        self._x[0] = xy[:2]
        if com_vel_xy is not None:
            self._x[1] = np.asarray(com_vel_xy, dtype=float).reshape(-1)[:2]
        if com_acc_xy is not None:
            self._x[2] = np.asarray(com_acc_xy, dtype=float).reshape(-1)[:2]
        self._esum[:] = 0.0
        self._publish()

    def copy_state_from(self, other: PreviewController) -> None:
        """Take over another controller's cart state and integral (used when the CoM height changes)."""
        self._x[:] = other._x
        self._esum[:] = other._esum
        self._publish()

    def _publish(self) -> None:
        (c0, c1), (v0, v1), (a0, a1) = self._x.tolist()  # (plain floats: six numbers, the same bits)
        com, vel, acc, zmp, c2 = self.com, self.com_vel, self.com_acc, self.zmp, self._c2
        com[0], com[1], com[2] = c0, c1, self.com_height
        vel[0], vel[1] = v0, v1
        acc[0], acc[1] = a0, a1
        zmp[0], zmp[1] = c0 - c2 * a0, c1 - c2 * a1

    def step(self, zmp_ref_window: np.ndarray) -> None:
        """Advance one tick following the reference window of shape ``(n_preview, 2)``."""
        w = zmp_ref_window
        if w.shape != (self.n_preview, 2):
            raise ValueError(
                f"PreviewController.step: window must have shape ({self.n_preview}, 2), got {w.shape}"
            )
        x = self._x
        esum, zmp = self._esum, self.zmp
        w00, w01 = w[0].tolist()
        esum[0] += float(zmp[0]) - w00
        esum[1] += float(zmp[1]) - w01
        u = self._u
        np.dot(self._gd, w[1:], out=u)
        u += self._gx @ x
        u += self.gains.Gi * self._esum
        np.negative(u, out=u)
        np.dot(self._a, x, out=self._tmp)
        self._tmp += self._b * u
        x[:] = self._tmp
        self._publish()

    @property
    def state(self) -> np.ndarray:
        """Copy of the (3, 2) cart state: rows position, velocity, acceleration; columns x, y."""
        return self._x.copy()
