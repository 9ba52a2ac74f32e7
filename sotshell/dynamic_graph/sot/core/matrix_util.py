"""sot-core's `matrix_util`: small conversions between numpy, tuples and roll-pitch-yaw.

Written from what sot-core's functions return (its unit test's assertions hold: tests/test_python_face.py):
tuples of tuples for matrices, a tuple for a vector, rotations as 4x4 homogeneous tuples.
"""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np


def matrixToTuple(M: Any) -> tuple[tuple[Any, ...], ...]:
    """A 2-D array (or np.matrix) as a tuple of row tuples."""
    return tuple(tuple(row) for row in np.asarray(M).tolist())


def vectorToTuple(M: Any) -> tuple[Any, ...]:
    """A vector (1-D, a row or a column matrix) as a tuple."""
    a = np.asarray(M)
    if a.ndim == 1:
        return tuple(a.tolist())
    if a.shape[0] == 1:
        return tuple(a[0].tolist())
    return tuple(a[:, 0].tolist())


def rotate(axis: str, ang: float) -> tuple[tuple[float, ...], ...]:
    """The 4x4 homogeneous rotation of `ang` radians about the axis 'x', 'y' or 'z'."""
    c, s = math.cos(ang), math.sin(ang)
    if axis == "x":
        return ((1, 0, 0, 0), (0, c, -s, 0), (0, s, c, 0), (0, 0, 0, 1))
    if axis == "y":
        return ((c, 0, s, 0), (0, 1, 0, 0), (-s, 0, c, 0), (0, 0, 0, 1))
    if axis == "z":
        return ((c, -s, 0, 0), (s, c, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
    raise ValueError(f"rotate: the axis is 'x', 'y' or 'z', got {axis!r}")


def rpy2tr(r: float, p: float, y: float) -> tuple[tuple[float, ...], ...]:
    """Roll, pitch, yaw -> the 4x4 homogeneous rotation Rz(y)·Ry(p)·Rx(r), as tuples."""
    m = np.array(rotate("z", y), dtype=float) @ np.array(rotate("y", p), dtype=float) @ np.array(
        rotate("x", r), dtype=float)
    return matrixToTuple(m)


def tr2rpy(M: Any) -> list[float]:
    """A rotation (3x3 or the rotation part of a 4x4) -> [yaw, pitch, roll] as sot-core orders them."""
    m = np.asarray(M, dtype=float)
    p = math.atan2(-m[2][0], math.sqrt(m[2][1] ** 2 + m[2][2] ** 2))
    if abs(p - math.pi / 2) < 0.001:
        return [0.0, float(p), float(math.atan2(m[0][1], m[1][1]))]
    if abs(p + math.pi / 2) < 0.001:
        return [0.0, float(p), float(-math.atan2(m[0][1], m[1][1]))]
    return [float(math.atan2(m[1][0], m[0][0])), float(p), float(math.atan2(m[2][1], m[2][2]))]


def matrixToRPY(M: Any) -> list[float]:
    """A 4x4 homogeneous matrix -> the pose [x, y, z, roll, pitch, yaw]."""
    m = np.asarray(M, dtype=float)
    rot = tr2rpy(m)
    return [float(m[0][3]), float(m[1][3]), float(m[2][3]), rot[2], rot[1], rot[0]]


def RPYToMatrix(pr: Any) -> np.ndarray:
    """The pose [x, y, z, roll, pitch, yaw] -> a 4x4 homogeneous matrix."""
    m = np.array(rpy2tr(pr[3], pr[4], pr[5]), dtype=float)
    m[0:3, 3] = pr[0:3]
    return m


def distVector(M2: Any, M1: Any) -> list[float]:
    """The translation of M1 minus the translation of M2."""
    a, b = np.asarray(M1, dtype=float), np.asarray(M2, dtype=float)
    return [float(a[i][3] - b[i][3]) for i in range(3)]


def generateOrthonormalM(v1: Any) -> tuple[tuple[float, ...], ...]:
    """A rotation whose first column is v1 normalised (the others by Gram-Schmidt of random vectors)."""
    e1 = np.asarray(v1, dtype=float).ravel()
    e1 = e1 / np.linalg.norm(e1)
    basis = [e1]
    while len(basis) < 3:
        v = np.array([random.random() for _ in range(3)])
        for e in basis:
            v = v - v.dot(e) * e
        n = np.linalg.norm(v)
        if n > 1e-9:
            basis.append(v / n)
    m = np.column_stack(basis)
    return matrixToTuple(m)


def quaternionToMatrix(q: Any) -> list[list[float]]:
    """A unit quaternion (x, y, z, w) -> its 3x3 rotation as nested lists."""
    x, y, z, w = q
    return [[1 - 2 * y**2 - 2 * z**2, 2 * x * y - 2 * z * w, 2 * x * z + 2 * y * w],
            [2 * x * y + 2 * z * w, 1 - 2 * x**2 - 2 * z**2, 2 * y * z - 2 * x * w],
            [2 * x * z - 2 * y * w, 2 * y * z + 2 * x * w, 1 - 2 * x**2 - 2 * y**2]]
