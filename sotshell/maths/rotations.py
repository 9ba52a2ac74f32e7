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

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Choice, Int
from ..graph.checks import check_size
from .frames import _Convert, check_rotation
from .products import _Mixed

if TYPE_CHECKING:
    from ..graph.pool import Pool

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


class SkewSymToVector(_Convert):
    """out = w such that in = [w]x, the vector of a skew-symmetric matrix (Pinocchio's unSkew)."""

    class_name = "SkewSymToVector"
    doc = "out = the vector w (3) of the skew-symmetric matrix in = [w]x (3x3)"
    in_type = types.MATRIX
    in_doc = "a skew-symmetric matrix (3x3)"
    out_doc = "w (3)"

    def convert(self, m: np.ndarray) -> np.ndarray:
        if m.shape != (3, 3):
            raise ArgError(f"{self.name}.in must be 3x3, got {m.shape[0]}x{m.shape[1]}")
        return pin.unSkew(m)


class HomoToMatrix(_Convert):
    """out = in, a rigid transform as a plain 4x4 matrix (to plug into matrix inputs)."""

    class_name = "HomoToMatrix"
    doc = "out = the transform in as a plain matrix (4x4)"
    out_type = types.MATRIX
    in_doc = "a rigid transform"
    out_doc = "the same 4x4, typed matrix"

    def convert(self, m: np.ndarray) -> np.ndarray:
        return np.array(m)


class MatrixToHomo(_Convert):
    """out = in, a 4x4 matrix checked as a rigid transform."""

    class_name = "MatrixToHomo"
    doc = "out = the 4x4 matrix in as a rigid transform (checked)"
    in_type = types.MATRIX
    out_type = types.HOMO
    in_doc = "a 4x4 rigid transform, typed matrix"
    out_doc = "the same, typed matrixHomo"

    def convert(self, m: np.ndarray) -> np.ndarray:
        from ..language.literals import check_homogeneous

        return check_homogeneous(np.array(m, dtype=float))


def _twist_se3(v: np.ndarray, who: str) -> pin.SE3:
    """The rigid transform M of a twist transform V = [[R, [p]x R], [0, R]]."""
    if v.shape != (6, 6):
        raise ArgError(f"{who} must be a 6x6 twist transform, got {v.shape[0]}x{v.shape[1]}")
    r = check_rotation(v[:3, :3], f"{who} (its rotation block)")
    return pin.SE3(r, pin.unSkew(v[:3, 3:] @ r.T))


class InverseMatrixTwist(_Convert):
    """out = V⁻¹ = the twist transform of M⁻¹ (`Inverse<matrixtwist>`)."""

    class_name = "Inverse<matrixtwist>"
    doc = "out = the inverse of the twist transform in (6x6)"
    in_type = out_type = types.MATRIX
    in_doc = "a twist transform (6x6)"
    out_doc = "its inverse"

    def convert(self, v: np.ndarray) -> np.ndarray:
        return _twist_se3(v, f"{self.name}.in").inverse().action


class MultiplyMatrixTwist(_Mixed):
    """out = in1 · in2 of two twist transforms (`Multiply<matrixtwist>`)."""

    class_name = "Multiply<matrixtwist>"
    doc = "out = in1 * in2, two twist transforms (6x6)"
    in1_type = in2_type = out_type = types.MATRIX
    in1_doc = in2_doc = "a twist transform (6x6)"
    out_doc = "in1 * in2"

    def op(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return (_twist_se3(a, f"{self.name}.in1") * _twist_se3(b, f"{self.name}.in2")).action
