"""`ContactOdometry`: where the controller's world lies in the physical one, from the feet that carry the robot.

A kinematic controller integrates its own state: when a sole creeps on the floor (a yaw under a pull, a slip)
its model does not see it. The loaded soles show it: for each foot, the planar transform that takes its sole
in the controller's model (``leftfoot``, ``rightfoot``: ``dyn.lf``, ``dyn.rf``) onto the measured one
(``leftfootmeasured``, ``rightfootmeasured``: a `Dynamic` on the measured state), averaged by the vertical
force each foot carries (``forceLLEG``, ``forceRLEG``, the ankles' sensors; unplugged: both feet alike)::

    physical = R(yaw) · model + (x, y)          (in the plane; a foot carrying under 5 % of the load is left out)

``offset`` = (x, y, yaw). Its rate ``offsetrate`` is the rate of a first-order low-pass of it (``timeconstant``,
default 0.5 s; about (offset - filtered) / tau), whose integral is the offset's change: a foot landing a little
off shows as a short rate that adds up to the jump.

``pointvelocity`` (3, world axes of the model, z 0): the velocity that the creep of the feet gives ``point``
(a 4x4 pose in the model, e.g. ``dyn.lh``) *relative to the loaded feet*, seen in the controller's world:
yaw rate × (point - the loaded feet's centre). A translation of the feet (a slip) carries the point and the feet
alike and does not show. Added to a hand's velocity in the model, it gives the hand's velocity relative to the
feet as it is on the floor (the feet turning under the robot swing the hand that the model keeps in place).

``commodel`` and ``zmpmodel``: the measured CoM (``com``, e.g. a `Dynamic` on the measured state) and ZMP
(``zmp``, the device's) brought into the controller's world, model = R(yaw)ᵀ (physical - (x, y)): what a
stabilizer compares with its references, which are in that world (the measured ones are off by the offset
itself: Talos's CoM 0.13 m sideways after a 1 m walk turned 0.17 rad; on G1 that offset passed the step
adjustment's 4 cm threshold and moved its steps until it fell). A zero ZMP (no load on the feet) stays zero.
``tomodel``: that transform (4x4).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Entity, types
from ...graph.checks import check_homo, positive

if TYPE_CHECKING:
    from ...graph.pool import Pool

#: a foot carrying under this fraction of the load is taken as in the air
_LOADED = 0.05


class ContactOdometry(Entity):
    """The controller's world in the physical one (x, y, yaw) from the loaded soles, its rate, and the velocity
    the feet's creep gives a point relative to them."""

    class_name = "ContactOdometry"
    doc = ("offset = (x, y, yaw): physical = R(yaw) model + (x, y), from the loaded soles (leftfoot/rightfoot "
           "the model's, leftfootmeasured/rightfootmeasured the measured, forceLLEG/forceRLEG the loads); "
           "offsetrate (filtered, timeconstant); pointvelocity = yaw rate x (point - loaded feet centre)")

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._check_tau = positive(f"{name}.timeconstant (s)")
        homo = types.HOMO
        self.leftfoot = self.add_input("leftfoot", homo, doc="the left sole in the controller's model (dyn.lf)")
        self.rightfoot = self.add_input("rightfoot", homo, doc="the right sole in the controller's model (dyn.rf)")
        self.leftfootmeasured = self.add_input("leftfootmeasured", homo, doc="the left sole measured")
        self.rightfootmeasured = self.add_input("rightfootmeasured", homo, doc="the right sole measured")
        self.forceLLEG = self.add_input("forceLLEG", types.VECTOR, default=np.zeros(0),
                                        doc="the left ankle's wrench (its z: the load); unplugged: feet alike")
        self.forceRLEG = self.add_input("forceRLEG", types.VECTOR, default=np.zeros(0),
                                        doc="the right ankle's wrench (its z: the load); unplugged: feet alike")
        self.point = self.add_input("point", homo, default=np.eye(4),
                                    doc="a pose in the model (e.g. dyn.lh) for pointvelocity")
        self.timeconstant = self.add_input("timeconstant", types.DOUBLE, default=0.5, validator=self._check_tau,
                                           doc="the rate's filter (s)")
        deps = (self.leftfoot, self.rightfoot, self.leftfootmeasured, self.rightfootmeasured,
                self.forceLLEG, self.forceRLEG)
        self.offset = self.add_output("offset", types.VECTOR, self._offset, deps, always=True,
                                      doc="(x, y, yaw): physical = R(yaw) model + (x, y)")
        self.offsetrate = self.add_output("offsetrate", types.VECTOR, self._rate, (self.offset,), always=True,
                                          doc="the offset's rate, first-order filtered (timeconstant)")
        self.pointvelocity = self.add_output("pointvelocity", types.VECTOR, self._point_velocity,
                                             (self.offsetrate, self.point), always=True,
                                             doc="yaw rate x (point - loaded feet centre), model world axes")
        self.com = self.add_input("com", types.VECTOR, default=np.zeros(3), doc="the measured CoM (physical world)")
        self.zmp = self.add_input("zmp", types.VECTOR, default=np.zeros(3), doc="the measured ZMP (physical world)")
        self.tomodel = self.add_output("tomodel", types.HOMO, self._to_model, (self.offset,), always=True,
                                       doc="the transform from the physical world to the controller's (4x4)")
        self.commodel = self.add_output("commodel", types.VECTOR, self._com_model, (self.offset, self.com),
                                        always=True, doc="the measured CoM in the controller's world")
        self.zmpmodel = self.add_output("zmpmodel", types.VECTOR, self._zmp_model, (self.offset, self.zmp),
                                        always=True, doc="the measured ZMP in the controller's world (0: no load)")
        self._t: int | None = None
        self._value = np.zeros(3)
        self._filtered = np.zeros(3)
        self._rate_value = np.zeros(3)
        self._centre = np.zeros(2)
        self._weights = (0.5, 0.5)

    # -- the offset --------------------------------------------------------------------------------------------
    def _loads(self, t: int) -> tuple[float, float]:
        fl, fr = self.forceLLEG(t), self.forceRLEG(t)
        if fl.size < 3 or fr.size < 3:
            return 0.5, 0.5
        zl, zr = max(float(fl[2]), 0.0), max(float(fr[2]), 0.0)
        total = zl + zr
        if total <= 1e-9:
            return self._weights  # in the air: the last feet that carried it
        wl, wr = zl / total, zr / total
        wl = 0.0 if wl < _LOADED else wl
        wr = 0.0 if wr < _LOADED else wr
        s = wl + wr
        return wl / s, wr / s

    def _offset(self, t: int) -> np.ndarray:
        model = (check_homo(self.leftfoot(t), f"{self.name}.leftfoot"),
                 check_homo(self.rightfoot(t), f"{self.name}.rightfoot"))
        meas = (check_homo(self.leftfootmeasured(t), f"{self.name}.leftfootmeasured"),
                check_homo(self.rightfootmeasured(t), f"{self.name}.rightfootmeasured"))
        weights = self._loads(t)
        self._weights = weights
        s = c = 0.0
        for w, m, p in zip(weights, model, meas):
            if w > 0.0:
                r = p[:3, :3] @ m[:3, :3].T
                yaw = math.atan2(r[1, 0], r[0, 0])
                s += w * math.sin(yaw)
                c += w * math.cos(yaw)
        yaw = math.atan2(s, c)
        if self._t is not None:  # continuous through +-pi
            yaw = self._value[2] + math.remainder(yaw - self._value[2], 2.0 * math.pi)
        cy, sy = math.cos(yaw), math.sin(yaw)
        x = y = 0.0
        cx = cyy = 0.0
        for w, m, p in zip(weights, model, meas):
            if w > 0.0:
                mx, my = float(m[0, 3]), float(m[1, 3])
                x += w * (float(p[0, 3]) - (cy * mx - sy * my))
                y += w * (float(p[1, 3]) - (sy * mx + cy * my))
                cx += w * mx
                cyy += w * my
        value = np.array([x, y, yaw])
        self._centre[:] = (cx, cyy)
        if self._t is None:
            self._filtered[:] = value
            self._rate_value[:] = 0.0
        elif t > self._t:
            tau = self._check_tau(float(self.timeconstant(t)))  # (a plugged one is not validated)
            dt = (t - self._t) * self.pool.session.control_period
            # the exact first-order step over dt: the filtered value moves toward the offset
            k = 1.0 - math.exp(-dt / tau)
            before = self._filtered.copy()
            self._filtered += k * (value - self._filtered)
            self._rate_value[:] = (self._filtered - before) / dt
        self._value = value
        self._t = t
        return value.copy()

    def _rate(self, t: int) -> np.ndarray:
        self.offset(t)
        return self._rate_value.copy()

    def _point_velocity(self, t: int) -> np.ndarray:
        w = float(self.offsetrate(t)[2])
        p = check_homo(self.point(t), f"{self.name}.point")
        dx, dy = float(p[0, 3]) - self._centre[0], float(p[1, 3]) - self._centre[1]
        return np.array([-w * dy, w * dx, 0.0])

    # -- the measured points in the controller's world ----------------------------------------------------------
    def _to_model(self, t: int) -> np.ndarray:
        x, y, yaw = self.offset(t)
        c, s = math.cos(yaw), math.sin(yaw)
        m = np.eye(4)
        m[0, 0], m[0, 1], m[1, 0], m[1, 1] = c, s, -s, c
        m[0, 3], m[1, 3] = -(c * x + s * y), -(-s * x + c * y)
        return m

    def _in_model(self, t: int, p: np.ndarray, who: str) -> np.ndarray:
        if p.shape != (3,):
            raise ArgError(f"{who} must be a 3-D point, got a vector of size {p.shape[0]}")
        x, y, yaw = self.offset(t)
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = float(p[0]) - x, float(p[1]) - y
        return np.array([c * dx + s * dy, -s * dx + c * dy, float(p[2])])

    def _com_model(self, t: int) -> np.ndarray:
        return self._in_model(t, self.com(t), f"{self.name}.com")

    def _zmp_model(self, t: int) -> np.ndarray:
        z = self.zmp(t)
        if z.shape == (3,) and z[0] == 0.0 and z[1] == 0.0:
            return z.copy()
        return self._in_model(t, z, f"{self.name}.zmp")
