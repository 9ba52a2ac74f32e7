"""`WaistAttitudeFromSensor` and `WaistPoseFromSensorAndContact` (sot-dynamic, 2010).

`attitude` = roll-pitch-yaw of worldRchest · waistRchestᵀ (the waist's orientation from the IMU), with
R = Rz(yaw) Ry(pitch) Rx(roll). `positionWaist` (6) = [the translation of waistMcontact⁻¹; the attitude's
roll-pitch-yaw when `fromSensor true`, else that of waistMcontact⁻¹]: the waist pose in the contact frame,
the world when the support foot stands at the origin (as the 2010 scripts placed it). `fromSensor` is false
by default, as in 2010.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ...graph import types
from ...graph.checks import check_homo
from ...maths.frames import check_rotation
from ._flag import FromSensorFlag

if TYPE_CHECKING:
    from ...graph.pool import Pool


class WaistAttitudeFromSensor(FromSensorFlag):
    """The waist's roll-pitch-yaw from the IMU attitude and the IMU's place in the waist."""

    class_name = "WaistAttitudeFromSensor"
    doc = "attitude = rpy(worldRchest · waistRchestᵀ): attitudeIN (IMU, 3x3), position (waistMchest)"
    from_sensor = True

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.attitudeIN = self.add_input("attitudeIN", types.MATRIX,
                                         validator=lambda r: check_rotation(r, "the value"),
                                         doc="the IMU's attitude worldRchest (3x3), e.g. OpenHRP.attitude")
        self.position = self.add_input("position", types.HOMO, default=np.eye(4),
                                       doc="the IMU in the waist frame, waistMchest; default identity")
        self.attitude = self.add_output("attitude", types.VECTOR, self._attitude, (self.attitudeIN, self.position),
                                        doc="the waist's roll, pitch, yaw in the world")

    def _attitude(self, t: int) -> np.ndarray:
        w_r_chest = self.attitudeIN(t)
        waist_m_chest = check_homo(self.position(t), f"{self.name}.position")
        return np.asarray(pin.rpy.matrixToRpy(w_r_chest @ waist_m_chest[:3, :3].T), dtype=float)


class WaistPoseFromSensorAndContact(WaistAttitudeFromSensor):
    """The waist pose [translation; rpy] from the contact foot (and the IMU when fromSensor)."""

    class_name = "WaistPoseFromSensorAndContact"
    doc = ("positionWaist = [translation of waistMcontact⁻¹; rpy of the IMU (fromSensor) or of "
           "waistMcontact⁻¹]; inputs attitudeIN, position, contact")
    from_sensor = False

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.contact = self.add_input("contact", types.HOMO, doc="the contact foot in the waist frame (4x4)")
        self.positionWaist = self.add_output("positionWaist", types.VECTOR, self._position_waist,
                                             (self.contact,), always=True,
                                             doc="(x, y, z, roll, pitch, yaw) of the waist in the contact frame")

    def _position_waist(self, t: int) -> np.ndarray:
        waist_m_contact = check_homo(self.contact(t), f"{self.name}.contact")
        r = waist_m_contact[:3, :3]
        out = np.empty(6)
        out[:3] = -r.T @ waist_m_contact[:3, 3]
        if self.from_sensor:
            out[3:] = self.attitude(t)
        else:
            out[3:] = pin.rpy.matrixToRpy(r.T)
        return out
