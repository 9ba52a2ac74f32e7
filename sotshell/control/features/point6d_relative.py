"""`FeaturePoint6dRelative`: the pose of a frame a (`position`, `Jq`) in another frame b (`positionRef`,
`JqRef`): two feet kept together, a hand held in the other hand (paper III-B.7).

The current value is the relative pose r = bMa = oMb⁻¹·oMa, the desired one d the desired feature's relative
pose (`initSdes feature` sets it to the current one), else `reference`, else the identity. The error is
sot-core's: that of Merr = aMb·(aMb_des)⁻¹ = r⁻¹·d, i.e. with dMr = d⁻¹·r = (R, p), e = [−Rᵀp; −log3(R)]
(`FeaturePoint6d`'s `frame current` error; `frame` does not change it, as in sot-core). The Jacobian is its
exact derivative, through the relative twist of a with respect to b expressed in a:
ν = Ja − Ad(aMb)·Jb (both Jacobians in their local frames, as `Dynamic` gives them):
J = −[νv + [Rᵀp]×·νω; Jlog3(R)·νω].

`dotposition`, `dotpositionRef` (2010, for TaskPD: the time derivatives of the two 4x4 poses, e.g.
`pg.dotrightfootref`) give `errordot` the derivative of this feature's own relative pose aMb = (R, t) =
(RaᵀRb, Raᵀ(tb − ta)) as [t; uθ]: ṫ = ṘaᵀΔ + Raᵀ(ṫb − ṫa), and d(uθ)/dt = Jlog3(R)·(RᵀṘ)∨ with
Ṙ = ṘaᵀRb + RaᵀṘb (exact; sot-core took the uθ of Ṙ itself). 2010 scripts read it on the desired feature
(`plug featureTwofeetDes.errordot taskTwofeetPD.errorDot`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ...errors import ArgError
from ...graph import Arg, command, types
from ...graph.commands import EntityArg
from ...graph.signal import Signal
from .base import Feature, _given
from .point6d import PoseFeature, _se3

if TYPE_CHECKING:
    from ...graph.pool import Pool


def _relative(f: FeaturePoint6dRelative, oma: np.ndarray, omb: np.ndarray) -> pin.SE3:
    """bMa = oMb⁻¹·oMa from f's `position` and `positionRef` values (each size-checked, position first)."""
    a = _se3(oma, f, "position")
    return _se3(omb, f, "positionRef").actInv(a)


#: The default of the two pose-rate inputs: an empty *matrix* (0 x 0), so that it prints as one
#: (`fx.dotposition` -> [0,0]()); a 1-D empty vector here broke the matrix formatter.
_NO_RATE = np.zeros((0, 0))
_NO_RATE.flags.writeable = False


class FeaturePoint6dRelative(PoseFeature):
    """e(q) = [t; uθ] of (oMb⁻¹·oMa)(q)⁻¹·d (sot-core's Merr); J(q) = ∂e/∂q through ν = Ja − Ad(aMb)·Jb."""

    class_name = "FeaturePoint6dRelative"
    doc = "6-D pose of frame a (position) in frame b (positionRef), e.g. one foot in the other"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.positionRef = self.add_input("positionRef", types.HOMO, doc="pose of the reference frame b")
        self.JqRef = self.add_input("JqRef", types.MATRIX, doc="its Jacobian, 6 x nv, in its local frame")
        self.dotposition = self.add_input("dotposition", types.MATRIX, default=_NO_RATE,
                                          doc="2010: d/dt of position (4x4), for errordot; default 0")
        self.dotpositionRef = self.add_input("dotpositionRef", types.MATRIX, default=_NO_RATE,
                                             doc="2010: d/dt of positionRef (4x4), for errordot; default 0")
        self.dotposition.on_change = self.dotpositionRef.on_change = self._feedforward_changed
        self._rel = pin.SE3.Identity()
        self._nu = np.zeros((6, 0))
        self._pose_outputs((self.position, self.positionRef), (self.Jq, self.JqRef))

    def seen_from_current(self) -> bool:
        return True  # sot-core's relative error, whatever `frame` says

    def _current(self, t: int) -> np.ndarray:
        self._rel = _relative(self, self.position.value, self.positionRef.value)
        return self._rel.homogeneous

    def _desired_pose(self, t: int, des: Feature) -> pin.SE3:
        assert isinstance(des, FeaturePoint6dRelative)
        return _relative(des, des.position.value, des.positionRef.value)

    def _desired_key(self, des: Feature) -> int:
        assert isinstance(des, FeaturePoint6dRelative)
        return max(des.position.version, des.positionRef.version)

    def desired_signals(self, des: Feature) -> tuple[Signal, ...]:
        assert isinstance(des, FeaturePoint6dRelative)
        return (des.position, des.positionRef)

    def has_feedforward(self) -> bool:
        return super().has_feedforward() or _given(self.dotposition) or _given(self.dotpositionRef)

    def _rebuild_deps(self) -> None:
        super()._rebuild_deps()
        self.errordot.set_deps(self.errordot.deps + (self.position, self.positionRef, self.dotposition,
                                                     self.dotpositionRef))

    def _compute_errordot(self, t: int) -> np.ndarray:
        ed = super()._compute_errordot(t)
        da, db = self.dotposition.value, self.dotpositionRef.value
        if da.size == 0 and db.size == 0:
            return ed
        full = np.zeros(6)
        full[:] = self._pose_rate(self.position.value, self.positionRef.value, da, db)
        idx = self._rows(t, 6)
        move = full if idx is None else full[idx]
        if move.shape != ed.shape:
            raise ArgError(f"{self.name}: errordot has {move.size} rows but errordotIN gives {ed.size}")
        return ed + move

    def _pose_rate(self, oma: np.ndarray, omb: np.ndarray, da: np.ndarray, db: np.ndarray) -> np.ndarray:
        """d/dt [t; uθ] of aMb = oMa⁻¹·oMb, from the derivatives of the two 4x4 poses (an empty one: 0)."""
        a, b = _se3(oma, self, "position"), _se3(omb, self, "positionRef")
        zero = np.zeros((4, 4))
        da = zero if da.size == 0 else self._rate(da, "dotposition")
        db = zero if db.size == 0 else self._rate(db, "dotpositionRef")
        ra, rb = a.rotation, b.rotation
        r = ra.T @ rb
        r_dot = da[:3, :3].T @ rb + ra.T @ db[:3, :3]
        t_dot = da[:3, :3].T @ (b.translation - a.translation) + ra.T @ (db[:3, 3] - da[:3, 3])
        w = r.T @ r_dot  # [ω]× in the frame of R (skew up to rounding)
        omega = 0.5 * np.array([w[2, 1] - w[1, 2], w[0, 2] - w[2, 0], w[1, 0] - w[0, 1]])
        return np.concatenate([t_dot, pin.Jlog3(r) @ omega])

    def _rate(self, m: np.ndarray, which: str) -> np.ndarray:
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise ArgError(f"{self.name}.{which} must be a finite 4x4 matrix (the derivative of a pose), got "
                           f"shape {m.shape}")
        return m

    def _twist_jacobian(self, t: int) -> np.ndarray:
        ja = self.Jq.value
        jb = self.JqRef.value
        if ja.shape != jb.shape or ja.ndim != 2 or ja.shape[0] != 6:
            raise ArgError(f"{self.name}.Jq and JqRef must both be 6 x nv matrices, got {ja.shape} and "
                           f"{jb.shape}")
        nu = self._nu
        if nu.shape != ja.shape:
            nu = self._nu = np.empty(ja.shape)
        np.dot(self._rel.inverse().action, jb, out=nu)
        np.subtract(ja, nu, out=nu)
        return nu

    @command("initSdes", Arg("feature", EntityArg("FeaturePoint6dRelative")),
             help="Make FEATURE the desired one, holding the current relative pose.")
    def init_sdes(self, des: FeaturePoint6dRelative) -> None:
        if des is self:
            raise ArgError(f"{self.name}.initSdes: the desired feature must be another "
                           f"FeaturePoint6dRelative")
        self._check_sdes(des)  # (before anything changes: a refused sdes leaves des's position as it was)
        t = self.pool.time
        rel = _relative(self, self.position.refresh(t), self.positionRef.refresh(t)).homogeneous
        des.position.set_value(rel, t)
        des.positionRef.set_value(np.eye(4), t)
        self.sdes.set_value(des, t)
