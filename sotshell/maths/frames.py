"""Frame changes between rotations, rigid transforms and their vector forms (paper III-A.7).

Roll-pitch-yaw follows sot-core and Pinocchio: R = Rz(yaw)·Ry(pitch)·Rx(roll), vector (roll, pitch, yaw).
uθ is the rotation vector, log3(R). Every rotation and rigid-transform computation is Pinocchio's
(`pin.log3`, `pin.rpy`, `pin.SE3`); this module only checks sizes and places blocks.

Inputs of a fixed size check it both when set (`set e.in [2](...)` fails at once) and when a plugged value
arrives (reported at the command that pulled the output). A 3x3 matrix input must be a rotation.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import pinocchio as pin

from ..errors import ArgError
from ..graph import Entity, types
from ..graph.types import SignalType
from ..graph.checks import check_size

if TYPE_CHECKING:
    from ..graph.pool import Pool

_TOL = 1e-6
_I3 = np.eye(3)


def check_rotation(r: np.ndarray, who: str) -> np.ndarray:
    """`r` if it is a 3x3 rotation (orthonormal, determinant +1), else an ArgError naming `who`."""
    if r.shape != (3, 3):
        raise ArgError(f"{who} must be a 3x3 rotation matrix, got a {r.shape[0]}x{r.shape[1]} matrix")
    if not np.all(np.isfinite(r)):
        raise ArgError(f"{who} holds nan or inf, it is not a rotation matrix")
    if np.abs(r @ r.T - _I3).max() > _TOL or np.linalg.det(r) < 0:
        raise ArgError(f"{who} is not a rotation matrix (it must be orthonormal with determinant 1)")
    return r


class _Check:
    """What an input holds: 'rotation', a vector size, or anything of its type (None)."""

    def __init__(self, what: str | int | None, who: str) -> None:
        self.what = what
        self.who = who

    def __call__(self, value: np.ndarray) -> np.ndarray:
        if self.what == "rotation":
            return check_rotation(value, self.who)
        if isinstance(self.what, int):
            return check_size(value, self.what, self.who)
        return value


class _Convert(Entity):
    """One input `in` -> one output `out`, computed by `convert` (which fills `self._buf` or returns anew)."""

    in_type: ClassVar[SignalType] = types.HOMO
    out_type: ClassVar[SignalType] = types.VECTOR
    in_check: ClassVar[str | int | None] = None
    in_doc: ClassVar[str] = ""
    out_doc: ClassVar[str] = ""
    out_shape: ClassVar[tuple[int, ...]] = ()

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._check = _Check(self.in_check, f"{name}.in")
        self._buf = np.zeros(self.out_shape)
        self.in_ = self.add_input("in", self.in_type, validator=_Check(self.in_check, "the value"),
                                  doc=self.in_doc)
        self.out = self.add_output("out", self.out_type, self._compute, (self.in_,), doc=self.out_doc)

    def _compute(self, t: int) -> np.ndarray:
        return self.convert(self._check(self.in_(t)))

    def convert(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError


class _Compose(Entity):
    """in1 (a rotation, in some form) and in2 (a translation) -> out, the 4x4 rigid transform."""

    in1_type: ClassVar[SignalType] = types.MATRIX
    in1_check: ClassVar[str | int] = "rotation"
    in1_doc: ClassVar[str] = ""
    rotation: ClassVar[Callable[[np.ndarray], np.ndarray]]

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._check1 = _Check(self.in1_check, f"{name}.in1")
        self._check2 = _Check(3, f"{name}.in2 (the translation)")
        self.in1 = self.add_input("in1", self.in1_type, validator=_Check(self.in1_check, "the value"),
                                  doc=self.in1_doc)
        self.in2 = self.add_input("in2", types.VECTOR, validator=_Check(3, "the translation"),
                                  doc="the translation (3)")
        self.out = self.add_output("out", types.HOMO, self._compute, (self.in1, self.in2),
                                   doc="the rigid transform (4x4)")
        self._out = np.eye(4)
        self._in1_version = -1  # the rotation block of `_out` is that of in1 at this version

    def _compute(self, t: int) -> np.ndarray:
        """The rotation is converted (and checked) again only when in1 changed: a reference that moves by
        its translation costs one copy of 3 numbers."""
        p = self._check2(self.in2.value)  # both inputs are dependencies: pulled just before
        out = self._out
        in1 = self.in1
        if in1.version != self._in1_version:
            m = pin.SE3(type(self).rotation(self._check1(in1.value)), p).homogeneous
            out[...] = m
            self._in1_version = in1.version
        else:
            out[:3, 3] = p
        return out


class ComposeRT(_Compose):
    """out = (R, p): a rotation matrix and a translation into a rigid transform (`Compose<R+T>`)."""

    class_name = "Compose<R+T>"
    doc = "out = the 4x4 transform of rotation in1 (3x3) and translation in2 (3)"
    in1_doc = "the rotation (3x3)"
    rotation = staticmethod(lambda r: r)


class ComposeRPYT(_Compose):
    """out = (R(rpy), p): roll-pitch-yaw and a translation into a rigid transform (`Compose<RPY+T>`)."""

    class_name = "Compose<RPY+T>"
    doc = "out = the 4x4 transform of roll-pitch-yaw in1 (3) and translation in2 (3)"
    in1_type = types.VECTOR
    in1_check = 3
    in1_doc = "roll, pitch, yaw (3)"
    rotation = staticmethod(pin.rpy.rpyToMatrix)


class MatrixHomoToPoseUTheta(_Convert):
    """out = (p, log3(R)): a rigid transform as translation and rotation vector uθ (6)."""

    class_name = "MatrixHomoToPoseUTheta"
    doc = "out = translation (3) then u*theta = log3(R) (3) of the transform in"
    in_doc = "a rigid transform"
    out_doc = "x, y, z, u*theta (6)"
    out_shape = (6,)

    def convert(self, m: np.ndarray) -> np.ndarray:
        self._buf[:3] = m[:3, 3]
        self._buf[3:] = pin.log3(m[:3, :3])
        return self._buf


class MatrixHomoToPoseRollPitchYaw(_Convert):
    """out = (p, rpy(R)): a rigid transform as translation and roll-pitch-yaw (6)."""

    class_name = "MatrixHomoToPoseRollPitchYaw"
    doc = "out = translation (3) then roll, pitch, yaw (3) of the transform in"
    in_doc = "a rigid transform"
    out_doc = "x, y, z, roll, pitch, yaw (6)"
    out_shape = (6,)

    def convert(self, m: np.ndarray) -> np.ndarray:
        self._buf[:3] = m[:3, 3]
        self._buf[3:] = pin.rpy.matrixToRpy(m[:3, :3])
        return self._buf


class PoseRollPitchYawToMatrixHomo(_Convert):
    """out = (R(rpy), p) from the 6-vector (x, y, z, roll, pitch, yaw)."""

    class_name = "PoseRollPitchYawToMatrixHomo"
    doc = "out = the 4x4 transform of the pose in = x, y, z, roll, pitch, yaw (6)"
    in_type = types.VECTOR
    out_type = types.HOMO
    in_check = 6
    in_doc = "x, y, z, roll, pitch, yaw (6)"
    out_doc = "the rigid transform (4x4)"

    def convert(self, v: np.ndarray) -> np.ndarray:
        return pin.SE3(pin.rpy.rpyToMatrix(v[3:]), v[:3]).homogeneous


class HomoToTranslation(_Convert):
    """out = p, the translation of a rigid transform (3)."""

    class_name = "HomoToTranslation"
    doc = "out = the translation (3) of the transform in"
    in_doc = "a rigid transform"
    out_doc = "x, y, z (3)"
    out_shape = (3,)

    def convert(self, m: np.ndarray) -> np.ndarray:
        self._buf[:] = m[:3, 3]
        return self._buf


class MatrixHomoToPose(HomoToTranslation):
    """out = p, the position part of a rigid transform (3); the same as HomoToTranslation."""

    class_name = "MatrixHomoToPose"
    doc = "out = the position x, y, z (3) of the transform in"


class HomoToRotation(_Convert):
    """out = R, the rotation block of a rigid transform (a 3x3 matrix)."""

    class_name = "HomoToRotation"
    doc = "out = the rotation (3x3) of the transform in"
    out_type = types.MATRIX
    in_doc = "a rigid transform"
    out_doc = "the rotation (3x3)"
    out_shape = (3, 3)

    def convert(self, m: np.ndarray) -> np.ndarray:
        self._buf[:] = m[:3, :3]
        return self._buf


class RPYToMatrix(_Convert):
    """out = Rz(yaw)·Ry(pitch)·Rx(roll) from (roll, pitch, yaw)."""

    class_name = "RPYToMatrix"
    doc = "out = the rotation (3x3) of roll, pitch, yaw in (3)"
    in_type = types.VECTOR
    out_type = types.MATRIX
    in_check = 3
    in_doc = "roll, pitch, yaw (3)"
    out_doc = "the rotation (3x3)"

    def convert(self, v: np.ndarray) -> np.ndarray:
        return pin.rpy.rpyToMatrix(v)


class MatrixToRPY(_Convert):
    """out = (roll, pitch, yaw) of a rotation matrix, pitch in [-π/2, π/2]."""

    class_name = "MatrixToRPY"
    doc = "out = roll, pitch, yaw (3) of the rotation in (3x3)"
    in_type = types.MATRIX
    in_check = "rotation"
    in_doc = "a rotation (3x3)"
    out_doc = "roll, pitch, yaw (3)"

    def convert(self, r: np.ndarray) -> np.ndarray:
        return pin.rpy.matrixToRpy(r)


class MatrixToUTheta(_Convert):
    """out = uθ = log3(R), the rotation vector of a rotation matrix."""

    class_name = "MatrixToUTheta"
    doc = "out = u*theta = log3(R) (3) of the rotation in (3x3)"
    in_type = types.MATRIX
    in_check = "rotation"
    in_doc = "a rotation (3x3)"
    out_doc = "u*theta (3)"

    def convert(self, r: np.ndarray) -> np.ndarray:
        return pin.log3(r)
