"""`IntegratorForceExact` and `IntegratorForce` (sot-dynamic, 2010): the mass–damper M v̇ + B v = f of the
admittance law (paper eq. 11), integrated once per tick; `velocity` is what a force task tracks.

    new IntegratorForceExact integratorLH
    plug compLH.torsorNullified integratorLH.force
    plug massLH.massInverse integratorLH.massInverse
    plug frictionLH.out integratorLH.friction          # MatrixDiagonal of [150,150,150,0.7,0.7,0.7]

Exact: with f held over the step dt and C = M⁻¹B, v⁺ = e^{−dt C} v + ∫₀^dt e^{−s C} ds · M⁻¹ f, i.e.
v⁺ = e^{−dt C}(v − B⁻¹f) + B⁻¹f when B is invertible (one matrix exponential of the augmented
[[−C, M⁻¹f], [0, 0]], so a singular B, a free direction, is integrated exactly too). Euler:
v̇ = M⁻¹(f − B v), v⁺ = v + dt v̇. The velocity starts at 0 and is kept between ticks; a pull k ticks after
the previous one integrates over k·dt. `dt` (default 0.005 s) sets the step, `reset` sets v back to 0.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import expm, lapack

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Double, Vector

if TYPE_CHECKING:
    from ...graph.pool import Pool

_dsyevd = lapack.dsyevd


class _Integrator(Entity):
    """Inputs force f, massInverse M⁻¹, friction B; the velocity v kept between ticks."""

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.dt = 0.005
        self.v = np.zeros(0)
        self._last: int | None = None
        self.force = self.add_input("force", types.VECTOR, doc="the measured wrench f (m)")
        self.massInverse = self.add_input("massInverse", types.MATRIX, doc="M⁻¹ (m x m)")
        self.friction = self.add_input("friction", types.MATRIX, doc="B (m x m)")
        deps = (self.force, self.massInverse, self.friction)
        self.velocity = self.add_output("velocity", types.VECTOR, self._velocity, deps, always=True,
                                        doc="v, the admittance velocity (m), kept between ticks")

    def _inputs(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        f = self.force.value
        minv = self.massInverse.value
        b = self.friction.value
        m = f.shape[0]
        if f.ndim != 1:
            raise ArgError(f"{self.name}.force must be a vector")
        for sig, mat in ((self.massInverse, minv), (self.friction, b)):
            if mat.shape != (m, m):
                raise ArgError(f"{sig.fullname} is {'x'.join(map(str, mat.shape))} but the force has size {m}: "
                               f"it must be {m}x{m}")
        if self.v.shape != (m,):
            self.v = np.zeros(m)
        return f, minv, b

    def _steps(self, t: int) -> int:
        k = 1 if self._last is None else t - self._last
        self._last = t
        return max(k, 0)

    def _velocity(self, t: int) -> np.ndarray:
        raise NotImplementedError

    @command("dt", Arg("dt", Double(), default=None), help="The integration step in seconds (default 0.005).")
    def set_dt(self, dt: float | None = None) -> str | None:
        if dt is None:
            return f"{self.dt:g}"
        if not (dt > 0 and np.isfinite(dt)):
            raise ArgError(f"{self.name}.dt: the step must be positive and finite, got {dt:g}")
        self.dt = float(dt)
        return None

    @command("reset", Arg("velocity", Vector(), default=None),
             help="Set the kept velocity (default: back to 0).")
    def reset(self, v: np.ndarray | None = None) -> None:
        self.v = np.zeros(self.v.shape) if v is None else np.array(v, dtype=float)
        self.velocity.invalidate()


class IntegratorForceExact(_Integrator):
    """v⁺ = e^{−dt M⁻¹B}(v − B⁻¹f) + B⁻¹f: the mass–damper integrated exactly over each step."""

    class_name = "IntegratorForceExact"
    doc = "mass–damper M v̇ + B v = f integrated exactly (matrix exponential): velocity"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._aug = np.zeros((0, 0))
        self._bf = np.zeros((0, 0))

    def _velocity(self, t: int) -> np.ndarray:
        f, minv, b = self._inputs()
        k = self._steps(t)
        if k == 0:
            return self.v
        h = k * self.dt
        m = f.shape[0]
        bd = b.diagonal()
        if m and bd.min() > 0.0 and np.count_nonzero(b) == m and np.array_equal(minv, minv.T):
            v = self._symmetric(f, minv, bd, h)
            if v is not None:
                self.v = v
                return v
        a, bf = self._aug, self._bf
        if a.shape != (m + 1, m + 1):
            a = self._aug = np.zeros((m + 1, m + 1))
            bf = self._bf = np.zeros((m, m + 1))
        # the augmented [[-hC, hM⁻¹f], [0, 0]] = h M⁻¹ [-B | f] on its first m rows, in one product
        np.negative(b, out=bf[:, :m])
        bf[:, m] = f
        top = a[:m]
        np.matmul(minv, bf, out=top)
        top *= h
        if not math.isfinite(top.sum()):
            raise ArgError(f"{self.name}: the force, massInverse or friction holds nan or inf")
        e = expm(a)  # (scipy's Padé with scaling and squaring: ~35 µs on the 7x7)
        v = e[:m, :m] @ self.v  # (a new vector: the value published at the tick before stays as it was)
        v += e[:m, m]
        self.v = v
        return v

    def _symmetric(self, f: np.ndarray, minv: np.ndarray, bd: np.ndarray, h: float) -> np.ndarray | None:
        """The same exact step when B = diag(b), b > 0, and M⁻¹ is symmetric (MatrixDiagonal's friction,
        MassApparent's J A⁻¹ Jᵀ): with w = B^½ v and φ = B^-½ f, ẇ = K (φ − w), K = B^½ M⁻¹ B^½ symmetric
        positive semi-definite, so w⁺ = φ + U e^{−hΛ} Uᵀ (w − φ) from one symmetric eigendecomposition
        K = U Λ Uᵀ (LAPACK dsyevd) instead of a matrix exponential. None: not finite (the general path
        then says so)."""
        r = np.sqrt(bd)
        K = minv * r[:, None]
        K *= r
        lam, U, info = _dsyevd(K, compute_v=1, lower=0)
        if info != 0 or not math.isfinite(lam.sum()):
            return None
        phi = f / r
        z = (self.v * r - phi) @ U  # Uᵀ (w − φ)
        z *= np.exp(-h * lam)
        w = U @ z
        w += phi
        w /= r
        if not math.isfinite(w.sum()):
            return None
        return w


class IntegratorForce(_Integrator):
    """Euler: v̇ = M⁻¹(f − B v), v⁺ = v + dt v̇ (outputs velocity and velocityDerivative)."""

    class_name = "IntegratorForce"
    doc = "mass–damper M v̇ + B v = f integrated by Euler steps: velocity, velocityDerivative"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._vdot = np.zeros(0)
        self.velocityDerivative = self.add_output("velocityDerivative", types.VECTOR, self._derivative,
                                                  (self.velocity,), doc="v̇ = M⁻¹(f − B v) of the last step")

    def _velocity(self, t: int) -> np.ndarray:
        f, minv, b = self._inputs()
        k = self._steps(t)
        v = self.v
        for _ in range(k):
            self._vdot = minv @ (f - b @ v)
            v = v + self.dt * self._vdot
        self.v = v
        return v

    def _derivative(self, t: int) -> np.ndarray:
        return self._vdot if self._vdot.shape == self.v.shape else np.zeros(self.v.shape)
