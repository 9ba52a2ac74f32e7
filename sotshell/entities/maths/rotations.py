"""Rotations and twists of the 2010 library, every rotation by Pinocchio (`pin.exp3`, `pin.log3`, `pin.rpy`,
`pin.SE3`).

    Inverse<matrixrotation>        out = Rᵀ
    VectorToRotation               out = R_a0(in_0) · R_a1(in_1) · ...  (commands `size n`, `axis i X|Y|Z`)
    HomoToTwist                    out = the 6x6 twist transform of M = (R, p): [[R, [p]x R], [0, R]]
    EndomorphismBasis              out = (P R Pᵀ, P p): the transform in1 = (R, p) seen in the basis in2 = P
    PoseUThetaToMatrixHomo         (x, y, z, uθ) -> the 4x4 transform
    PoseRollPitchYawToPoseUTheta   (x, y, z, roll, pitch, yaw) -> (x, y, z, uθ)
    ComposeVector<RPY+T>           in1 = roll, pitch, yaw; in2 = x, y, z -> out = (x, y, z, roll, pitch, yaw)
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Choice, Int
from ..checks import check_size
from .frames import _Convert, check_rotation
from .products import _Mixed

if TYPE_CHECKING:
    from ...graph.pool import Pool

_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]), "Z": np.array([0.0, 0.0, 1.0])}


class InverseMatrixRotation(_Convert):
    """out = R⁻¹ = Rᵀ (`Inverse<matrixrotation>`)."""

    class_name = "Inverse<matrixrotation>"
    doc = "out = the inverse (transpose) of the rotation in (3x3)"
    in_type = out_type = types.MATRIX
    in_check = "rotation"
    in_doc = "a rotation (3x3)"
    out_doc = "in transposed"
    out_shape = (3, 3)

    def convert(self, r: np.ndarray) -> np.ndarray:
        self._buf[:] = r.T
        return self._buf


class HomoToTwist(_Convert):
    """out = the twist (velocity) transform of a rigid transform, Pinocchio's SE3 action matrix (6x6)."""

    class_name = "HomoToTwist"
    doc = "out = the 6x6 twist transform [[R, [p]x R], [0, R]] of the transform in"
    out_type = types.MATRIX
    in_doc = "a rigid transform"
    out_doc = "the twist transform (6x6), velocities as (linear, angular)"

    def convert(self, m: np.ndarray) -> np.ndarray:
        return pin.SE3(m).action


class PoseUThetaToMatrixHomo(_Convert):
    """out = (exp3(uθ), p) from the 6-vector (x, y, z, uθ)."""

    class_name = "PoseUThetaToMatrixHomo"
    doc = "out = the 4x4 transform of the pose in = x, y, z, u*theta (6)"
    in_type = types.VECTOR
    out_type = types.HOMO
    in_check = 6
    in_doc = "x, y, z, u*theta (6)"
    out_doc = "the rigid transform (4x4)"

    def convert(self, v: np.ndarray) -> np.ndarray:
        return pin.SE3(pin.exp3(v[3:]), v[:3]).homogeneous


class PoseRollPitchYawToPoseUTheta(_Convert):
    """out = (p, log3(R(rpy))) from (x, y, z, roll, pitch, yaw)."""

    class_name = "PoseRollPitchYawToPoseUTheta"
    doc = "out = x, y, z, u*theta (6) of the pose in = x, y, z, roll, pitch, yaw (6)"
    in_type = types.VECTOR
    in_check = 6
    in_doc = "x, y, z, roll, pitch, yaw (6)"
    out_doc = "x, y, z, u*theta (6)"
    out_shape = (6,)

    def convert(self, v: np.ndarray) -> np.ndarray:
        self._buf[:3] = v[:3]
        self._buf[3:] = pin.log3(pin.rpy.rpyToMatrix(v[3:]))
        return self._buf


class EndomorphismBasis(_Mixed):
    """out = (P R Pᵀ, P p) for in1 = (R, p) and in2 = P: the transform as a map, written in the basis P."""

    class_name = "EndomorphismBasis"
    doc = "out = (P R P^T, P p): the transform in1 = (R, p) written in the basis of the rotation in2 = P"
    in1_type = out_type = types.HOMO
    in2_type = types.MATRIX
    in2_check = "rotation"
    in1_doc = "a rigid transform"
    in2_doc = "the new basis, a rotation (3x3)"
    out_doc = "the transform in the new basis"

    def op(self, m: np.ndarray, p: np.ndarray) -> np.ndarray:
        check_rotation(p, f"{self.name}.in2")
        return pin.SE3(p @ m[:3, :3] @ p.T, p @ m[:3, 3]).homogeneous


class ComposeVectorRPYT(_Mixed):
    """out = (x, y, z, roll, pitch, yaw) from in1 = (roll, pitch, yaw) and in2 = (x, y, z)."""

    class_name = "ComposeVector<RPY+T>"
    doc = "out = in2 (translation, 3) then in1 (roll, pitch, yaw, 3): a 6-D pose vector"
    in1_check = in2_check = 3
    in1_doc = "roll, pitch, yaw (3)"
    in2_doc = "x, y, z (3)"
    out_doc = "x, y, z, roll, pitch, yaw (6)"

    def op(self, rpy: np.ndarray, p: np.ndarray) -> np.ndarray:
        check_size(rpy, 3, f"{self.name}.in1 (roll, pitch, yaw)")
        check_size(p, 3, f"{self.name}.in2 (the translation)")
        return np.concatenate((p, rpy))


class VectorToRotation(Entity):
    """out = R_a0(in_0) · R_a1(in_1) · …: a rotation from angles about chosen axes (`size`, `axis`)."""

    class_name = "VectorToRotation"
    doc = "out = the product of the rotations of angle in_i about axis_i (size n, axis i X|Y|Z)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.axes: list[str] = []
        self.in_ = self.add_input("in", types.VECTOR, doc="the angles, one per axis")
        self.out = self.add_output("out", types.MATRIX, self._compute, (self.in_,), doc="the rotation (3x3)")

    def _compute(self, t: int) -> np.ndarray:
        angles = self.in_.value
        if angles.shape[0] < len(self.axes):
            raise ArgError(f"{self.name}: {len(self.axes)} axes are declared but in has {angles.shape[0]} angles")
        r = np.eye(3)
        for i, ax in enumerate(self.axes):
            r = r @ pin.exp3(_AXES[ax] * angles[i])
        return r

    @command("size", Arg("n", Int(0), default=None), help="Set the number of angles (every axis X), or show it.")
    def size(self, n: int | None = None) -> str | None:
        if n is None:
            return f"size = {len(self.axes)}"
        self.axes = ["X"] * n
        self.invalidate()
        return None

    @command("axis", Arg("i", Int(0)), Arg("axis", Choice("X", "Y", "Z"), default=None),
             help="Set the axis of angle i (X, Y or Z), or show it.")
    def axis(self, i: int, ax: str | None = None) -> str | None:
        if i >= len(self.axes):
            raise ArgError(f"{self.name}.axis: there are {len(self.axes)} angles (set 'size' first), no angle {i}")
        if ax is None:
            return f"axis[{i}] = {self.axes[i]}"
        self.axes[i] = ax
        self.invalidate()
        return None


CLASSES = [InverseMatrixRotation, HomoToTwist, PoseUThetaToMatrixHomo, PoseRollPitchYawToPoseUTheta,
           EndomorphismBasis, ComposeVectorRPYT, VectorToRotation]
