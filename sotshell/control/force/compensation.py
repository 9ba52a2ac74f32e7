"""`ForceCompensation` (sot-dynamic, 2010): the wrench of a wrist's 6-axis sensor without the hand's weight.

    new ForceCompensation compLH
    plug OpenHRP.forceLARM compLH.torsorIN
    plug rotLH.out compLH.worldRhand          # the sensor frame's rotation (HomoToRotation of dyn.<op-point>)
    set compLH.sensorCom [3](0,0,-0.07)       # the hand's CoM in the sensor frame (m)
    set compLH.gravity [6](0,0,-9.81,0,0,0)   # the hand's weight in the world (m·g, N)
    set compLH.deadZoneLimit [6](1,1,1,0.1,0.1,0.1)

Outputs, with hXw = F(worldRhandᵀ, sensorCom) (the force transform of the homogeneous matrix (Rᵀ, c):
[[R, 0], [[c]× R, R]]) and hVs = diag(handRsensor, handRsensor):

    torsor          = hVs · K · (torsorIN + precompensation) − hXw · gravity + momentumIN
    torsorNullified = the dead zone of torsorNullifiedIN (plugged to torsor), per component with th = |limit|:
                      0 if |x| < th, x + th if x <= −th, x − th if x >= th

With the Device's sign (a sensor reads what the hand exerts on the arm, so a hand at rest reads its weight),
`torsor` is the wrench the environment applies to the hand, in the hand frame, at the sensor's origin.

The 2010 momentum term: when the hand moves, the sensor also reads the wrench its own inertia takes,

    momentum = sensorXhand · (inertiaJoint · acceleration + velocity ×* (inertiaJoint · velocity))

(Newton-Euler; `velocity` the hand's twist and `acceleration` its spatial acceleration, both in the sensor
frame, e.g. J_local·q̇ and its Derivator; `inertiaJoint` the hand's 6x6 spatial inertia at the joint frame,
`sensorJoint` where that frame is in the sensor frame, 0 when the inertia is given at the sensor).
As in 2010 it is not compensated by default (`momentumIN` = 0): `compensateMomentum true` (or
`plug compLH.momentum compLH.momentumIN`) adds it to `torsor`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Bool

if TYPE_CHECKING:
    from ...graph.pool import Pool


def _fixed(v: np.ndarray, shape: tuple[int, ...], who: str) -> np.ndarray:
    if v.shape != shape:
        want = "x".join(map(str, shape))
        raise ArgError(f"{who} must be of size {want}, got {'x'.join(map(str, v.shape)) or 'a scalar'}")
    return v


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of 3-vectors, in scalars (np.cross costs ~10 µs of axis handling)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def skew(t: np.ndarray) -> np.ndarray:
    """[t]×, the cross-product matrix."""
    return np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])


def force_transform(R: np.ndarray, t: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """F(R, t) = [[R, 0], [[t]× R, R]]: a wrench [f; τ] from a frame to another, M = (R, t)."""
    x = np.zeros((6, 6)) if out is None else out
    x[:3, :3] = R
    x[3:, 3:] = R
    x[3:, :3] = skew(t) @ R
    x[:3, 3:] = 0.0
    return x


def dead_zone(x: np.ndarray, limit: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
    """0 inside |x_i| < |limit_i|, else x_i moved towards 0 by |limit_i| (continuous)."""
    th = np.abs(limit)
    y = np.empty_like(x) if out is None else out
    np.subtract(np.abs(x), th, out=y)
    np.maximum(y, 0.0, out=y)
    y *= np.sign(x)
    return y


_Z6 = np.zeros(6)
_Z3 = np.zeros(3)
_I3 = np.eye(3)
_I6 = np.eye(6)
_Z66 = np.zeros((6, 6))
for _a in (_Z6, _Z3, _I3, _I6, _Z66):
    _a.flags.writeable = False


class ForceCompensation(Entity):
    """torsor = hVs·K·(torsorIN + precompensation) − F(worldRhandᵀ, sensorCom)·gravity; then a dead zone."""

    class_name = "ForceCompensation"
    doc = "a wrist sensor's wrench without the hand's weight (torsor), then a dead zone (torsorNullified)"

    #: the C++ member's name, as some later scripts spell it
    signal_aliases = {"transSensorJoint": "sensorJoint"}

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        v, m = types.VECTOR, types.MATRIX
        self.torsorIN = self.add_input("torsorIN", v, doc="the raw 6-D wrench of the sensor (sensor frame)")
        self.worldRhand = self.add_input("worldRhand", m, doc="the hand's (sensor's) rotation in the world (3x3)")
        self.handRsensor = self.add_input("handRsensor", m, default=_I3,
                                          doc="the sensor's rotation in the hand frame (3x3; default I)")
        self.sensorCom = self.add_input("sensorCom", v, default=_Z3,
                                        doc="the hand's centre of mass in the sensor frame (3, m)")
        self.gravity = self.add_input("gravity", v, default=_Z6,
                                      doc="the hand's weight as a world wrench (6: [0,0,-m·g,0,0,0], N)")
        self.precompensation = self.add_input("precompensation", v, default=_Z6,
                                              doc="an offset added to the raw wrench (6)")
        self.gain = self.add_input("gain", m, default=_I6, doc="the calibration matrix K (6x6; default I)")
        self.deadZoneLimit = self.add_input("deadZoneLimit", v, default=_Z6,
                                            doc="per component, the magnitude under which the wrench is 0 (6)")
        self.momentumIN = self.add_input("momentumIN", v, default=_Z6,
                                         doc="the hand's inertial wrench, added (6; default 0; plug momentum)")
        # -- the 2010 momentum term: the hand's own inertia when it moves (Newton-Euler at the sensor)
        self.velocity = self.add_input("velocity", v, default=_Z6,
                                       doc="the hand's twist [v; w] in the sensor frame (6, e.g. J_local q')")
        self.acceleration = self.add_input("acceleration", v, default=_Z6,
                                           doc="the hand's spatial acceleration in the sensor frame (6)")
        self.inertiaJoint = self.add_input("inertiaJoint", m, default=_Z66,
                                           doc="the hand's spatial inertia (6x6) at the joint frame's origin")
        self.transSensorJoint = self.add_input("sensorJoint", v, default=_Z3,
                                               doc="the joint frame's origin in the sensor frame (3; default 0)")
        self.sensorXhand = self.add_output("sensorXhand", m, self._sensor_x_hand, (self.transSensorJoint,),
                                           doc="F(I, sensorJoint): joint-frame wrench -> sensor frame (6x6)")
        self.momentum = self.add_output("momentum", v, self._momentum,
                                        (self.velocity, self.acceleration, self.sensorXhand, self.inertiaJoint),
                                        doc="sXh·(I·a + v ×* I·v): the wrench the hand's inertia needs (6)")
        self.handXworld = self.add_output("handXworld", m, self._hand_x_world,
                                          (self.worldRhand, self.sensorCom),
                                          doc="F(worldRhandᵀ, sensorCom): world wrench -> hand frame (6x6)")
        self.handVsensor = self.add_output("handVsensor", m, self._hand_v_sensor, (self.handRsensor,),
                                           doc="diag(handRsensor, handRsensor) (6x6)")
        self.torsor = self.add_output("torsor", v, self._torsor,
                                      (self.torsorIN, self.precompensation, self.gravity, self.worldRhand,
                                       self.sensorCom, self.handRsensor, self.gain, self.momentumIN),
                                      doc="the compensated wrench, hand frame (6)")
        self.torsorNullifiedIN = self.add_input("torsorNullifiedIN", v,
                                                doc="the wrench the dead zone applies to (plugged to torsor)")
        self.torsorNullifiedIN.plug(self.torsor)
        self.torsorNullified = self.add_output("torsorNullified", v, self._nullified,
                                               (self.torsorNullifiedIN, self.deadZoneLimit),
                                               doc="torsor with the dead zone applied (6)")
        self._hxw = np.zeros((6, 6))
        self._hvs = np.zeros((6, 6))
        self._sxh = np.zeros((6, 6))
        self._mom = np.zeros(6)
        self._t = np.zeros(6)
        self._rg = np.zeros((2, 3))
        self._n = np.zeros(6)

    def _hand_x_world(self, t: int) -> np.ndarray:
        R = _fixed(self.worldRhand.value, (3, 3), f"{self.name}.worldRhand")
        c = _fixed(self.sensorCom.value, (3,), f"{self.name}.sensorCom")
        return force_transform(R.T, c, self._hxw)

    def _hand_v_sensor(self, t: int) -> np.ndarray:
        R = _fixed(self.handRsensor.value, (3, 3), f"{self.name}.handRsensor")
        return force_transform(R, _Z3, self._hvs)

    def _torsor(self, t: int) -> np.ndarray:
        """hVs·K·(raw + pre) − hXw·g + momentum, without forming the 6x6 transforms (the hot path): with
        R = worldRhand, hXw·g = [Rᵀg_f; c × Rᵀg_f + Rᵀg_τ]."""
        raw = _fixed(self.torsorIN.value, (6,), f"{self.name}.torsorIN")
        pre = _fixed(self.precompensation.value, (6,), f"{self.name}.precompensation")
        g = _fixed(self.gravity.value, (6,), f"{self.name}.gravity")
        K = _fixed(self.gain.value, (6, 6), f"{self.name}.gain")
        mom = _fixed(self.momentumIN.value, (6,), f"{self.name}.momentumIN")
        R = _fixed(self.worldRhand.value, (3, 3), f"{self.name}.worldRhand")
        c = _fixed(self.sensorCom.value, (3,), f"{self.name}.sensorCom")
        hRs = _fixed(self.handRsensor.value, (3, 3), f"{self.name}.handRsensor")
        r = self._t
        np.add(raw, pre, out=r)
        if K is not _I6:
            r = K @ r
        if hRs is not _I3:
            r = (hRs @ r.reshape(2, 3).T).T.reshape(6)  # (both halves rotated at once)
        rg = self._rg
        np.matmul(g.reshape(2, 3), R, out=rg)  # rows: (Rᵀg_f)ᵀ, (Rᵀg_τ)ᵀ
        gf, gt = rg[0], rg[1]
        cx, cy, cz = c
        fx, fy, fz = gf
        out = self._t
        out[:3] = r[:3] - gf
        out[3] = r[3] - (cy * fz - cz * fy) - gt[0]
        out[4] = r[4] - (cz * fx - cx * fz) - gt[1]
        out[5] = r[5] - (cx * fy - cy * fx) - gt[2]
        if mom is not _Z6:
            out += mom
        return out

    def _sensor_x_hand(self, t: int) -> np.ndarray:
        c = _fixed(self.transSensorJoint.value, (3,), f"{self.name}.transSensorJoint")
        return force_transform(_I3, c, self._sxh)

    def _momentum(self, t: int) -> np.ndarray:
        """Newton-Euler for the hand beyond the sensor: f = I·a + v ×* (I·v) (Featherstone's spatial form: the
        acceleration is the spatial one, d/dt of the body-frame twist), moved to the sensor frame. With the
        Device's sign it is what the measured wrench lacks for the environment's wrench: torsor += momentum."""
        vel = _fixed(self.velocity.value, (6,), f"{self.name}.velocity")
        acc = _fixed(self.acceleration.value, (6,), f"{self.name}.acceleration")
        inertia = _fixed(self.inertiaJoint.value, (6, 6), f"{self.name}.inertiaJoint")
        iv = inertia @ vel
        f = inertia @ acc
        v, w = vel[:3], vel[3:]
        f[:3] += _cross(w, iv[:3])  # [v; w] ×* [f; tau] = [w × f; v × f + w × tau]
        f[3:] += _cross(v, iv[:3]) + _cross(w, iv[3:])
        return np.matmul(self.sensorXhand.value, f, out=self._mom)

    @command("compensateMomentum", Arg("on", Bool(), default=None),
             help="Plug momentum into momentumIN (true) or unplug it (false): the hand's inertia removed.")
    def compensate_momentum(self, on: bool | None = None) -> str | None:
        if on is None:
            return "true" if self.momentumIN.source is self.momentum else "false"
        if on:
            self.momentumIN.plug(self.momentum)
        elif self.momentumIN.source is not None:
            self.momentumIN.unplug()
        return None

    def _nullified(self, t: int) -> np.ndarray:
        x = _fixed(self.torsorNullifiedIN.value, (6,), f"{self.name}.torsorNullifiedIN")
        lim = _fixed(self.deadZoneLimit.value, (6,), f"{self.name}.deadZoneLimit")
        return dead_zone(x, lim, self._n)
