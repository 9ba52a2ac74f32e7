"""`FeaturePoint6d`: the pose of a frame (an op-point of `Dynamic`), and the pose maths shared with
`FeaturePoint6dRelative`.

With oMc the current pose (`position`) and oMd the desired one (the desired feature's `position`, else the
`reference` input, else the world frame), and dMc = oMd⁻¹·oMc = (R, p) the pose of the current frame in the
desired one, the error is sot-core's:

* `frame desired` (default): e = [p; uθ], uθ = log3(R) (`pin.log3`): dMc;
* `frame current`: e = [−Rᵀp; −log3(R)]: the translation and rotation of cMd = dMc⁻¹, the desired pose seen
  from the current frame (sot-core's wMh⁻¹·wMhd).

With ν = Jq·q̇ the twist of the current frame in its own axes (`Dynamic`'s `J<name>` are LOCAL), the exact
Jacobians are J = [R·Jv; Jlog3(R)·Jω] (desired) and J = −[Jv + [Rᵀp]×·Jω; Jlog3(R)·Jω] (current), where Jv,
Jω are the rows 0-2 and 3-5 of Jq (sot-core's own are first-order only: see docs/compat.md). Flags 0-2
select the translation, 3-5 the rotation.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Choice, EntityArg
from ...graph.signal import Input, Signal
from ..row_kernel import RowKernel, Stale, keeps_methods
from .base import Feature

if TYPE_CHECKING:
    from ...graph.pool import Pool

_I4 = np.eye(4)
_I4.flags.writeable = False


#: Which rows of the pose a feature selects: all six, the translation, the rotation, or another set.
BLOCK_FULL, BLOCK_TRANSLATION, BLOCK_ROTATION, BLOCK_OTHER = range(4)


def _block_of(rows: list[int]) -> int:
    if rows == [0, 1, 2, 3, 4, 5]:
        return BLOCK_FULL
    if rows == [0, 1, 2]:
        return BLOCK_TRANSLATION
    if rows == [3, 4, 5]:
        return BLOCK_ROTATION
    return BLOCK_OTHER


def _se3(m: np.ndarray, entity: Entity, signal: str) -> pin.SE3:
    if m.shape != (4, 4):
        raise ArgError(f"{entity.name}.{signal} must be a 4x4 homogeneous matrix, got a {m.shape[0]}x"
                       f"{m.shape[1] if m.ndim > 1 else 1} matrix")
    return pin.SE3(m)


class PoseFeature(Feature):
    """Common part of the 6-D pose features: the relative pose dMc, its error and Jacobian."""

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.frame = "desired"
        self._inverse = self.seen_from_current()
        # a subclass with its own `full_error` / `full_jacobian` (the hooks of a feature): every row goes through them
        self._own_full = not keeps_methods(self, PoseFeature, "full_error", "full_jacobian")
        self.position = self.add_input("position", types.HOMO, doc="current pose of the frame (world)")
        self.Jq = self.add_input("Jq", types.MATRIX, doc="its Jacobian, 6 x nv, local frame (dyn.J<name>)")

    def _pose_outputs(self, pose_inputs: tuple[Signal, ...], jac_inputs: tuple[Signal, ...]) -> None:
        self.reference = self.add_input("reference", types.HOMO, default=_I4,
                                        doc="desired pose when there is no sdes (default: the world frame)")
        self._dmc = np.eye(4)  # dMc of the last error; R and p are views of it
        self._R = self._dmc[:3, :3]
        self._p = self._dmc[:3, 3]
        self._e = np.zeros(6)
        self._e3 = np.zeros(3)
        self._dinv_key = -1  # the version of the desired pose that _dinv was made from
        self._dinv = np.eye(4)
        self._parts_key: object = False
        self._parts_val = (True, True)
        self._block = BLOCK_FULL
        self._block_flags: object = None  # the selec value `_block` was computed for
        self._J = np.zeros((6, 0))
        self._J3 = np.zeros((3, 0))
        self.declare_outputs(pose_inputs, jac_inputs)

    def reference_signals(self) -> tuple[Signal, ...]:
        return (self.reference,)

    jacobian_uses_error = True  # J needs R = dRc, computed with the error

    # -- hooks (the inputs they read are dependencies of the error: pulled just before) ---------------------
    def _current(self, t: int) -> np.ndarray:
        """oMc, the current pose (4x4)."""
        raise NotImplementedError

    def _desired_pose(self, t: int, des: Feature) -> pin.SE3:
        """oMd from the desired feature."""
        raise NotImplementedError

    def _desired_key(self, des: Feature) -> int:
        """The newest version of the desired feature's signals (versions are one global counter, so it grows
        when any of them changes): oMd is converted again only then."""
        raise NotImplementedError

    def _sdes_changed(self, sig: Input) -> None:
        self._dinv_key = -1  # another desired feature: its versions say nothing of the one before
        super()._sdes_changed(sig)

    def _twist_jacobian(self, t: int) -> np.ndarray:
        """ν = J·q̇: the twist of the current frame relative to the reference one, in the current frame."""
        raise NotImplementedError

    # -- maths ---------------------------------------------------------------------------------------------
    def _parts(self, t: int) -> tuple[bool, bool]:
        """Whether the selected rows use the translation (0-2) and the rotation (3-5); sets `_block`."""
        idx = self._rows(t, 6)
        if idx is not self._parts_key:
            if idx is None:
                rows = range(6)
            elif type(idx) is slice:
                rows = range(6)[idx]
            else:
                rows = [int(i) for i in idx]
            self._parts_val = (any(r < 3 for r in rows), any(r >= 3 for r in rows))
            self._block = _block_of(list(rows))
            self._parts_key = idx
        return self._parts_val

    def _compose(self, t: int, des: Feature | None) -> None:
        """dMc = oMd⁻¹·oMc (the composition of the two rigid transforms) into `_dmc`: R and p are its views.
        oMd⁻¹ (`pin.SE3.inverse`) is made again only when the desired pose changed."""
        key = self._desired_key(des) if des is not None else self.reference.version
        if key != self._dinv_key:
            if des is not None:
                d = self._desired_pose(t, des)
            else:
                d = _se3(self.reference.value, self, "reference")
            self._dinv = d.inverse().homogeneous
            self._dinv_key = key
        np.dot(self._dinv, self._current(t), out=self._dmc)

    def seen_from_current(self) -> bool:
        """Whether the error is that of cMd = dMc⁻¹ (sot-core's `frame current`, and its relative feature):
        e = [−Rᵀp; −log3(R)]; else that of dMc, e = [p; log3(R)]. Kept in `_inverse` (read per tick)."""
        return self.frame == "current"

    def full_error(self, t: int, des: Feature | None) -> np.ndarray:
        """e = [p; uθ] (desired) or [−Rᵀp; −uθ] (current) of dMc = (R, p), uθ = log3(R) (only when a rotation
        row is selected)."""
        self._compose(t, des)
        if self._parts_val[1]:  # (the parts of this selec: `_compute_error` keeps them)
            return self._error_rows(BLOCK_FULL, self._e)
        self._error_rows(BLOCK_TRANSLATION, self._e[:3])
        return self._e

    def full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        """J = [R·Jv; Jlog3(R)·Jω] (desired) or −[Jv + [Rᵀp]×·Jω; Jlog3(R)·Jω] (current), ν = Jq·q̇ = (Jv, Jω);
        the rotation rows only when one of them is selected."""
        nu = self._checked_twist_jacobian()
        J = self._J
        if J.shape != nu.shape:
            J = self._J = np.zeros(nu.shape)
        if self._parts_val[1]:  # (the parts of this selec: `_compute_error` keeps them)
            return self._jacobian_rows(BLOCK_FULL, nu, J)
        J[3:] = 0.0  # rows not selected
        self._jacobian_rows(BLOCK_TRANSLATION, nu, J[:3])
        return J

    def _error_rows(self, block: int, out: np.ndarray) -> np.ndarray:
        """The error rows of `block` (BLOCK_FULL: 6, BLOCK_TRANSLATION / BLOCK_ROTATION: 3) of the dMc composed
        last, into out: [p; log3 R], or [−Rᵀp; −log3 R] seen from the current frame. The one place of the pose
        error: the `error` output and the compiled stack's kernel both write through it."""
        inv = self._inverse
        if block != BLOCK_ROTATION:
            if not inv:
                out[:3] = self._p
            else:
                np.dot(self._p, self._R, out=out[:3])  # Rᵀp
        if block != BLOCK_TRANSLATION:
            out[-3:] = pin.log3(self._R)
        if inv:
            np.negative(out, out=out)
        return out

    def _jacobian_rows(self, block: int, nu: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The Jacobian rows of `block` for the twist Jacobian ν (6 x nv) and the R composed last, into out:
        [R·Jv; Jlog3(R)·Jω] (desired) or −[Jv + [Rᵀp]×·Jω; Jlog3(R)·Jω] (current). The one place of the pose
        Jacobian (the `jacobian` output and the compiled stack's kernel)."""
        if block != BLOCK_TRANSLATION:
            np.dot(pin.Jlog3(self._R), nu[3:], out=out[-3:])
        if block != BLOCK_ROTATION:
            self._translation_rows(nu, out[:3])
        if self._inverse:
            np.negative(out, out=out)
        return out

    def _checked_twist_jacobian(self) -> np.ndarray:
        nu = self._twist_jacobian(0)
        if nu.ndim != 2 or nu.shape[0] != 6:
            raise ArgError(f"{self.name}.Jq must be a 6 x nv matrix, got {nu.shape[0]}x"
                           f"{nu.shape[1] if nu.ndim > 1 else 1}")
        return nu

    def _translation_rows(self, nu: np.ndarray, out: np.ndarray) -> np.ndarray:
        """R·Jv (desired frame) or Jv + [Rᵀp]×·Jω (current frame, before its sign) into `out` (3 x nv)."""
        if not self._inverse:
            return np.dot(self._R, nu[:3], out=out)
        np.dot(pin.skew(np.dot(self._p, self._R)), nu[3:], out=out)
        out += nu[:3]
        return out

    # -- the selected block only: a position (rows 0-2) or an orientation (rows 3-5) task computes 3 rows --
    def _compute_error(self, t: int) -> np.ndarray:
        if self.selec.value is not self._block_flags:  # (selec is a dependency: pulled just before)
            self._parts(t)
            self._block_flags = self.selec.value
        block = self._block
        if block == BLOCK_OTHER or (block == BLOCK_FULL and self._own_full):
            return super()._compute_error(t)  # every row (`full_error`), then the selected ones
        self._full_n = 6
        self._compose(t, self._des)
        return self._error_rows(block, self._e if block == BLOCK_FULL else self._e3)

    def _compute_jacobian(self, t: int) -> np.ndarray:
        block = self._block  # set by the error, a dependency computed just before
        if block == BLOCK_OTHER or (block == BLOCK_FULL and self._own_full):
            return super()._compute_jacobian(t)
        nu = self._twist_jacobian(t)
        if nu.ndim != 2 or nu.shape[0] != 6:
            self._checked_twist_jacobian()  # raises the size error
        if block == BLOCK_FULL:
            J = self._J
            if J.shape != nu.shape:
                J = self._J = np.zeros(nu.shape)
        else:
            J = self._J3
            if J.shape[1] != nu.shape[1]:
                J = self._J3 = np.zeros((3, nu.shape[1]))
        return self._jacobian_rows(block, nu, J)

    def row_kernel(self, n: int) -> RowKernel | None:
        """The selected block (every row, the translation or the rotation) as rows of a compiled stack; None for
        another selection, or for a subclass that computes its rows otherwise."""
        if self._own_full or not keeps_methods(self, PoseFeature, "_compute_error", "_compute_jacobian", "_compose",
                                               "_error_rows", "_jacobian_rows", "_translation_rows"):
            return None
        self._parts(self.pool.time)
        if self._block == BLOCK_OTHER:
            return None
        return _PoseRows(self, self._block)

    # -- commands ------------------------------------------------------------------------------------------
    @command("frame", Arg("frame", Choice("desired", "current"), default=None),
             help="The error of the current pose in the desired frame (default) or of the desired pose seen "
                  "from the current frame (sot-core's `current`); no argument: show it.")
    def set_frame(self, frame: str | None = None) -> str | None:
        if frame is None:
            return self.frame
        self.frame = frame
        self._inverse = self.seen_from_current()
        self.error.invalidate()
        self.jacobian.invalidate()
        return None


class _PoseRows(RowKernel):
    """A pose feature's selected block in a compiled stack: dMc composed, then `_error_rows` and `_jacobian_rows`
    (the feature's own) into the stack's rows."""

    __slots__ = ("block", "flags", "inverse", "des")

    def __init__(self, f: PoseFeature, block: int) -> None:
        super().__init__(f, 6 if block == BLOCK_FULL else 3)
        self.errordot_from(6, Feature)
        self.block = block
        self.flags = f.selec.value
        self.inverse = f._inverse
        self.des = f._des

    def write(self, t: int) -> None:
        f: PoseFeature = self.feature  # type: ignore[assignment]
        if f.selec.value is not self.flags or f._inverse != self.inverse or f._des is not self.des:
            raise Stale
        f._compose(t, self.des)
        nu = f._twist_jacobian(t)
        if nu.shape != (6, self.J.shape[1]):
            raise Stale  # (the general path names the size)
        f._error_rows(self.block, self.e)
        f._jacobian_rows(self.block, nu, self.J)


class FeaturePoint6d(PoseFeature):
    """e(q) = [p; uθ] of oMd⁻¹·oMc(q) (frame desired) or of oMc(q)⁻¹·oMd (frame current); J(q) = ∂e/∂q with
    Jq the local Jacobian of c."""

    class_name = "FeaturePoint6d"
    doc = "6-D pose of a frame: e = [translation; uθ] of the current pose in the desired one"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._pose_outputs((self.position,), (self.Jq,))

    def _current(self, t: int) -> np.ndarray:
        m = self.position.value
        if m.shape != (4, 4):
            _se3(m, self, "position")  # raises the size error
        return m

    def _desired_pose(self, t: int, des: Feature) -> pin.SE3:
        assert isinstance(des, FeaturePoint6d)
        return _se3(des.position.value, des, "position")

    def _desired_key(self, des: Feature) -> int:
        return des.position.version  # type: ignore[attr-defined]  (sdes is checked to be a FeaturePoint6d)

    def desired_signals(self, des: Feature) -> tuple[Signal, ...]:
        assert isinstance(des, FeaturePoint6d)
        return (des.position,)

    def _twist_jacobian(self, t: int) -> np.ndarray:
        return self.Jq.value

    @command("initSdes", Arg("feature", EntityArg("FeaturePoint6d")),
             help="Make FEATURE the desired one, holding the current pose.")
    def init_sdes(self, des: FeaturePoint6d) -> None:
        if des is self:
            raise ArgError(f"{self.name}.initSdes: the desired feature must be another FeaturePoint6d")
        self._check_sdes(des)  # (before anything changes: a refused sdes leaves des's position as it was)
        m = np.array(self.position.refresh(self.pool.time), dtype=float)
        des.position.set_value(m, self.pool.time)
        self.sdes.set_value(des, self.pool.time)
