"""`AngleEstimator` (sot-dynamic, 2010): the flexibility of the support ankle from the IMU attitude.

    R = worldRchest · waistRchestᵀ · waistRleg   (the leg's orientation seen by the IMU)
      = Rz(−z) · Rx(x) · Ry(−y)                 (z: the yaw, taken as the gyro's drift; x, y: the flexion)

`angles` = (x, y, z), `flexibility` = Rx(x) Ry(−y) (footRleg), `drift` = Rz(z) (worldRworldest),
`sensorCorrectedRotation` = drift · worldRchest, `waistWorldRotation` = that · waistRchestᵀ,
`waistWorldPosition` = contactWorldPosition · [flexibility, 0] · waistMleg⁻¹ (without the flexibility when
`fromSensor false`; contactWorldPosition defaults to the identity, the 2010 formula), `waistWorldPoseRPY` =
its (x, y, z, roll, pitch, yaw), the free-flyer of `dyn.ffposition`.

On the MuJoCo `Device`, `sensorWorldRotation` is `OpenHRP.attitude` (the IMU on the base, so
`sensorEmbeddedPosition` defaults to the identity), `contactEmbeddedPosition` the support sole in the waist
frame (a `Dynamic` with `ffposition` 0), `contactWorldPosition` where that sole stands. On `RobotSimu` the
attitude is exact, so the flexibility is the identity up to rounding.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ...errors import ArgError
from ...graph.checks import check_homo
from ...graph import types
from ...maths.frames import check_rotation
from ._flag import FromSensorFlag

if TYPE_CHECKING:
    from ...graph.pool import Pool

_TOL = 1e-6


def factor_angles(r: np.ndarray) -> np.ndarray:
    """(x, y, z) with r = Rz(−z) Rx(x) Ry(−y), as sot-dynamic computes them (x = ±π/2 is its singular case)."""
    if abs(r[0, 1]) < _TOL and abs(r[1, 1]) < _TOL:
        x = math.pi / 2 if r[2, 1] > 0 else -math.pi / 2
        return np.array([x, 0.0, math.atan2(-r[0, 2], r[0, 0])])
    y = math.atan2(r[2, 0], r[2, 2])
    z = math.atan2(r[0, 1], r[1, 1])
    if abs(r[2, 0]) > abs(r[2, 2]):
        x = math.atan2(r[2, 1] * math.sin(y), r[2, 0])
    else:
        x = math.atan2(r[2, 1] * math.cos(y), r[2, 2])
    return np.array([x, y, z])


def flexibility_matrix(x: float, y: float) -> np.ndarray:
    """Rx(x) · Ry(−y)."""
    cx, sx, cy, sy = math.cos(x), math.sin(x), math.cos(y), math.sin(y)
    return np.array([[cy, 0.0, -sy], [-sx * sy, cx, -sx * cy], [cx * sy, sx, cx * cy]])


def drift_matrix(z: float) -> np.ndarray:
    """Rz(z)."""
    c, s = math.cos(z), math.sin(z)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _inv(m: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    r = m[:3, :3]
    out[:3, :3] = r.T
    out[:3, 3] = -r.T @ m[:3, 3]
    return out


class AngleEstimator(FromSensorFlag):
    """The ankle's flexion and the waist pose from the IMU attitude and the support foot (sot-dynamic)."""

    class_name = "AngleEstimator"
    doc = ("ankle flexibility from the IMU: angles, flexibility, drift, sensorCorrectedRotation, "
           "waistWorldRotation, waistWorldPosition, waistWorldPoseRPY (for dyn.ffposition); fromSensor")
    from_sensor = True

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.sensorWorldRotation = self.add_input(
            "sensorWorldRotation", types.MATRIX, validator=lambda r: check_rotation(r, "the value"),
            doc="the IMU's attitude, worldRchest (3x3), e.g. OpenHRP.attitude")
        self.sensorEmbeddedPosition = self.add_input(
            "sensorEmbeddedPosition", types.HOMO, default=np.eye(4),
            doc="the IMU in the waist frame, waistMchest (4x4); default identity: the IMU on the base")
        self.contactWorldPosition = self.add_input(
            "contactWorldPosition", types.HOMO, default=np.eye(4),
            doc="the support foot in the world (4x4); default identity: the foot is the world's origin, as "
                "in 2010 (whose waistWorldPosition had no such term)")
        self.contactEmbeddedPosition = self.add_input(
            "contactEmbeddedPosition", types.HOMO, doc="the support leg in the waist frame, waistMleg (4x4)")
        self.jacobian = self.add_input("jacobian", types.MATRIX,
                                       doc="the support foot's Jacobian (6 x nv), for xff_dot")
        self.qdot = self.add_input("qdot", types.VECTOR, doc="q̇ (nv), for xff_dot and qdotOUT")
        s, e, cw, ce = (self.sensorWorldRotation, self.sensorEmbeddedPosition, self.contactWorldPosition,
                        self.contactEmbeddedPosition)
        self.angles = self.add_output("angles", types.VECTOR, self._angles, (s, e, ce),
                                      doc="(x, y, z): R = Rz(-z) Rx(x) Ry(-y); x, y the flexion, z the drift")
        self.flexibility = self.add_output("flexibility", types.MATRIX, self._flex, (self.angles,),
                                           doc="Rx(x) Ry(-y): the leg in the foot frame (footRleg)")
        self.drift = self.add_output("drift", types.MATRIX, self._drift, (self.angles,),
                                     doc="Rz(z): worldRworldest, the yaw the IMU is taken to have drifted")
        self.sensorCorrectedRotation = self.add_output(
            "sensorCorrectedRotation", types.MATRIX, self._corrected, (self.drift, s),
            doc="drift · worldRchest")
        self.waistWorldRotation = self.add_output(
            "waistWorldRotation", types.MATRIX, self._waist_rot, (self.sensorCorrectedRotation, e),
            doc="the waist's orientation: sensorCorrectedRotation · waistRchestᵀ")
        self.waistWorldPosition = self.add_output(
            "waistWorldPosition", types.HOMO, self._waist_pose, (ce, cw), always=True,
            doc="contactWorldPosition · [flexibility, 0] · waistMleg⁻¹ (no flexibility if fromSensor false)")
        self.waistWorldPoseRPY = self.add_output(
            "waistWorldPoseRPY", types.VECTOR, self._waist_rpy, (self.waistWorldPosition,),
            doc="the same as (x, y, z, roll, pitch, yaw): plug into dyn.ffposition")
        self.xff_dot = self.add_output("xff_dot", types.VECTOR, self._xff_dot, (self.jacobian, self.qdot),
                                       doc="-Jff⁻¹ Ja q̇a: the free-flyer velocity that keeps the foot still")
        self.qdotOUT = self.add_output("qdotOUT", types.VECTOR, self._qdot_out, (self.xff_dot, self.qdot),
                                       doc="q̇ with its free-flyer part replaced by xff_dot")

    def _angles(self, t: int) -> np.ndarray:
        w_r_chest = self.sensorWorldRotation(t)
        waist_m_chest = check_homo(self.sensorEmbeddedPosition(t), f"{self.name}.sensorEmbeddedPosition")
        waist_m_leg = check_homo(self.contactEmbeddedPosition(t), f"{self.name}.contactEmbeddedPosition")
        r = w_r_chest @ (waist_m_chest[:3, :3].T @ waist_m_leg[:3, :3])
        return factor_angles(r)

    def _flex(self, t: int) -> np.ndarray:
        a = self.angles(t)
        return flexibility_matrix(a[0], a[1])

    def _drift(self, t: int) -> np.ndarray:
        return drift_matrix(self.angles(t)[2])

    def _corrected(self, t: int) -> np.ndarray:
        return self.drift(t) @ self.sensorWorldRotation(t)

    def _waist_rot(self, t: int) -> np.ndarray:
        waist_m_chest = check_homo(self.sensorEmbeddedPosition(t), f"{self.name}.sensorEmbeddedPosition")
        return self.sensorCorrectedRotation(t) @ waist_m_chest[:3, :3].T

    def _waist_pose(self, t: int) -> np.ndarray:
        waist_m_leg = check_homo(self.contactEmbeddedPosition(t), f"{self.name}.contactEmbeddedPosition")
        contact = check_homo(self.contactWorldPosition(t), f"{self.name}.contactWorldPosition")
        leg_m_waist = _inv(waist_m_leg)
        if self.from_sensor:
            foot_m_leg = np.eye(4)
            foot_m_leg[:3, :3] = self.flexibility(t)
            leg_m_waist = foot_m_leg @ leg_m_waist
        return contact @ leg_m_waist

    def _waist_rpy(self, t: int) -> np.ndarray:
        m = self.waistWorldPosition(t)
        out = np.empty(6)
        out[:3] = m[:3, 3]
        out[3:] = pin.rpy.matrixToRpy(m[:3, :3])
        return out

    def _xff_dot(self, t: int) -> np.ndarray:
        j = self.jacobian(t)
        dq = self.qdot(t)
        if j.ndim != 2 or j.shape[0] != 6 or j.shape[1] < 6 or dq.shape != (j.shape[1],):
            raise ArgError(f"{self.name}.xff_dot: expected a 6 x n jacobian and a q̇ of size n, got "
                           f"{'x'.join(map(str, j.shape))} and {dq.size}")
        try:
            return -np.linalg.solve(j[:, :6], j[:, 6:] @ dq[6:])
        except np.linalg.LinAlgError:
            raise ArgError(f"{self.name}.xff_dot: the free-flyer block of the jacobian is singular") from None

    def _qdot_out(self, t: int) -> np.ndarray:
        out = np.array(self.qdot(t), dtype=float)
        out[:6] = self.xff_dot(t)
        return out
