"""Quaternions as sot-core 2010 wrote them: a 4-vector (w, x, y, z), scalar first (sot's VectorQuaternion).

`MatrixToQuaternion`, `MatrixHomoToPoseQuaternion` (x, y, z, w, qx, qy, qz), `Inverse<unitquat>` (the
conjugate), `Multiply<quaternion>` (the Hamilton product) and `Derivator<VectorQuaternion>`. Conversions and
products are Pinocchio's (`pin.Quaternion`, whose coefficients are stored x, y, z, w: reordered here only).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..graph import Entity, types
from ..graph.checks import check_size
from .derivator import DerivatorVector
from .frames import _Convert

if TYPE_CHECKING:
    from ..graph.pool import Pool


def quat_of_rotation(r: np.ndarray, out: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a rotation matrix into `out` (w >= 0, the sign sot-core's positive-trace branch gives)."""
    c = pin.Quaternion(r).coeffs()  # x, y, z, w
    s = -1.0 if c[3] < 0 else 1.0
    out[0] = s * c[3]
    out[1:] = s * c[:3]
    return out


def pin_quat(q: np.ndarray) -> pin.Quaternion:
    """The Pinocchio quaternion of a (w, x, y, z) vector (not normalised: products stay bilinear)."""
    return pin.Quaternion(float(q[0]), float(q[1]), float(q[2]), float(q[3]))


class MatrixToQuaternion(_Convert):
    """out = the unit quaternion (w, x, y, z) of a rotation matrix."""

    class_name = "MatrixToQuaternion"
    doc = "out = the quaternion (w, x, y, z) of the rotation in (3x3)"
    in_type = types.MATRIX
    in_check = "rotation"
    in_doc = "a rotation (3x3)"
    out_doc = "w, x, y, z (4)"
    out_shape = (4,)

    def convert(self, r: np.ndarray) -> np.ndarray:
        return quat_of_rotation(r, self._buf)


class MatrixHomoToPoseQuaternion(_Convert):
    """out = (x, y, z, w, qx, qy, qz): a rigid transform as translation and unit quaternion (7)."""

    class_name = "MatrixHomoToPoseQuaternion"
    doc = "out = translation (3) then the quaternion w, x, y, z (4) of the transform in"
    in_doc = "a rigid transform"
    out_doc = "x, y, z, w, qx, qy, qz (7)"
    out_shape = (7,)

    def convert(self, m: np.ndarray) -> np.ndarray:
        self._buf[:3] = m[:3, 3]
        quat_of_rotation(m[:3, :3], self._buf[3:])
        return self._buf


class InverseUnitQuat(_Convert):
    """out = q* = (w, −x, −y, −z), the inverse of a unit quaternion (`Inverse<unitquat>`)."""

    class_name = "Inverse<unitquat>"
    doc = "out = the conjugate (w, -x, -y, -z) of the unit quaternion in"
    in_type = types.VECTOR
    in_check = 4
    in_doc = "a unit quaternion w, x, y, z (4)"
    out_doc = "w, -x, -y, -z (4)"
    out_shape = (4,)

    def convert(self, q: np.ndarray) -> np.ndarray:
        self._buf[0] = q[0]
        np.negative(q[1:], out=self._buf[1:])
        return self._buf


class MultiplyQuaternion(Entity):
    """out = in1 ⊗ in2, the Hamilton product of two quaternions (w, x, y, z) (`Multiply<quaternion>`)."""

    class_name = "Multiply<quaternion>"
    doc = "out = in1 * in2, the quaternion (Hamilton) product, quaternions as w, x, y, z"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.in1 = self.add_input("in1", types.VECTOR, validator=lambda v: check_size(v, 4, "the quaternion"),
                                  doc="w, x, y, z (4)")
        self.in2 = self.add_input("in2", types.VECTOR, validator=lambda v: check_size(v, 4, "the quaternion"),
                                  doc="w, x, y, z (4)")
        self._buf = np.zeros(4)
        self.out = self.add_output("out", types.VECTOR, self._compute, (self.in1, self.in2), doc="in1 * in2")

    def _compute(self, t: int) -> np.ndarray:
        a = check_size(self.in1.value, 4, f"{self.name}.in1")
        b = check_size(self.in2.value, 4, f"{self.name}.in2")
        c = (pin_quat(a) * pin_quat(b)).coeffs()
        self._buf[0] = c[3]
        self._buf[1:] = c[:3]
        return self._buf


class DerivatorVectorQuaternion(DerivatorVector):
    """The finite difference of a quaternion signal, entry by entry, as `Derivator<vector>` computes it.

    2010 scripts compute an angular velocity from it: ω = 2·q̇ ⊗ q* (`Multiply<quaternion>` with
    `Inverse<unitquat>`, then `Multiply<vector,double>` by 2)."""

    class_name = "Derivator<VectorQuaternion>"
    doc = "out = (q(t) - q(t')) / ((t - t') dt) of a quaternion w, x, y, z, 0 at the first time"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.in_.validator = lambda v: check_size(v, 4, "the quaternion")


class QuaternionToMatrix(_Convert):
    """out = the rotation of a quaternion (w, x, y, z), normalised first."""

    class_name = "QuaternionToMatrix"
    doc = "out = the rotation (3x3) of the quaternion in = w, x, y, z"
    in_type = types.VECTOR
    out_type = types.MATRIX
    in_check = 4
    in_doc = "w, x, y, z (4)"
    out_doc = "the rotation (3x3)"

    def convert(self, q: np.ndarray) -> np.ndarray:
        if not np.linalg.norm(q) > 0.0:
            from ..errors import ArgError

            raise ArgError(f"{self.name}: the zero quaternion is no rotation")
        return pin_quat(q).normalized().toRotationMatrix()


class UThetaToQuaternion(_Convert):
    """out = the unit quaternion (w, x, y, z) of the rotation vector uθ (exact; 2010's formula was not)."""

    class_name = "UThetaToQuaternion"
    doc = "out = the quaternion w, x, y, z of the rotation u*theta in (3)"
    in_type = types.VECTOR
    in_check = 3
    in_doc = "u*theta (3)"
    out_doc = "w, x, y, z (4)"
    out_shape = (4,)

    def convert(self, ut: np.ndarray) -> np.ndarray:
        return quat_of_rotation(pin.exp3(ut), self._buf)
