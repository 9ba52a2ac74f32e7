"""`Stabilizer`: closes the walking loop on the measured ZMP and base attitude by correcting the CoM reference.

    new Stabilizer stab
    plug pg.comref stab.comref
    plug pg.comrefvel stab.comrefvel
    plug pg.zmpref stab.zmpref
    plug OpenHRP.zmp stab.zmp
    plug OpenHRP.attitude stab.attitude
    plug stab.comrefcorrected featureComDes.errorIN
    plug stab.comrefcorrectedvel featureComDes.errordotIN

Why: a position-controlled robot tracks its kinematic CoM exactly, but the real CoM is where the whole robot
is, and that one moves away from the plan when the robot tilts on its soles (a push, a footstep plan the
preview model does not fit). The correction Δ (horizontal, added to `comref`) follows, per axis,

    Δ̇ = −k_dcm·(Δ + d + ḋ/ω) − k_zmp·(p̄ − p_ref),     |Δ| <= maxcorrection,

* d: how far the tilt has carried the real CoM from the kinematic one, d = h·(pitch, −roll) of the measured
  base attitude (h: the CoM height above the ZMP reference), or, when a measured CoM is plugged in `com`,
  d = com − (comref + Δ). The first term keeps the real *divergent component of motion* ξ = c + ċ/ω
  (Englsberger 2011; what makes a LIP fall) on the reference one by moving the kinematic CoM the other way:
  Δ → −(d + ḋ/ω) at the rate k_dcm.
* p̄: the measured ZMP, low-pass filtered (time constant `zmpfilter`). The second term leans the body
  against what the preview model missed (an external force, a CoM offset): a ZMP ahead of its reference
  moves the CoM back. Through the cart-table model (p = c − c̈/ω²) this loop is stable only if the filter is
  slower than the ZMP's non-minimum-phase response, k_zmp < zmpfilter·ω² (checked when gains are set).
* comrefcorrectedvel = comrefvel + Δ̇, so the CoM task feeds the correction forward as well.

**Foot compliance** (ankle damping control, Kajita 2010 / Caron 2019): plug the feet references and the ankle
force sensors,

    plug pg.leftfootref stab.leftfootref        plug OpenHRP.forceLLEG stab.forceLLEG
    plug pg.rightfootref stab.rightfootref      plug OpenHRP.forceRLEG stab.forceRLEG
    plug pg.contactphase stab.contactphase      (the feet tasks then follow stab.leftfootrefcorrected ...)

and each loaded foot's reference is tilted (roll, pitch about its sole frame) so that its measured centre of
pressure follows the desired one: θ̇ = ±kfoot·(p_measured − p_desired) − θ/footrecovery, |θ| <= maxfootangle,
the roll's rate weighted by `footroll` (1 by default; 0: about the pitch axis only. Talos walks with 0: pushed
sideways at a lift-off, its roll compliance set off a lateral rocking that grew until a foot slid).
The desired CoP is the ZMP reference in the sole of a single support (both axes, kept inside the sole), and in
a double support the ZMP reference's offset along each foot, centred across it. A foot pressing on its toe
turns toe up, so the sole stays flat on the floor instead of rocking on its edge (a stiff position-controlled
robot on a rigid floor cannot do that by itself), and the CoM feedback above keeps authority over the ZMP.
The gains of a robot are in its `robots/*.toml` (`[stabilizer]`); `kfoot` 0 turns the compliance off.

**Landing on the real floor** (`landingtilt`, Kajita 2010's foot height control read from the attitude): a robot
rocked onto a sole's edge is tilted as a whole, and its swing foot, brought down to the kinematic floor, stops short
of the real one. The swing foot's reference is turned about the stance sole by the inverse of the measured base
tilt beyond `landingdeadband` (the walk's own rocking), faded in after lift-off; the landed foot lets it go with
`landingrecovery` after touch-down, so that the double support rights the robot.

**A landed foot that carries nothing** (`landingdescent`, the same foot height control read from the forces): in a
double support, the foot that has just landed, if it carries almost nothing (under 5 % of the measured weight,
for 20 ms) while the ZMP reference gives it more than `landingload` of it, is still above the real floor (the
robot tilted on the other foot, a floor lower than the model's); its reference goes down at `landingdescent` m/s,
`landingdepth` at most, until it touches; once it carries weight (or the next single support begins) the offset
goes with `landingrecovery`, as the landing tilt's, so that the double support rights the robot. Seen: Talos,
pushed during a side step (the feet 0.27 m apart), landed a foot that carried 0 N for the whole double support;
the other foot lifted off on time, the robot dropped onto the landed foot (2.1 kN) and fell over it.

**Both feet loaded as planned** (`forcedifference`, Kajita 2010's foot force difference control): in a double
support the feet's heights part on their measured vertical loads, the foot that carries more than the ZMP
reference gives it raised and the other lowered, each by half of `forcedifference` m/s times the loads' difference
over their sum less the plan's, `landingdepth` apart at most, let go with `forcedifferencerecovery`. Seen: G1,
pushed late in a double support, took the push and went on rocking from one sole's edge to the other (the whole
weight on one foot even with both down) until it tipped over an outer edge.

`stab.stop` makes the outputs equal to the references (the open-loop walk); `stab.start` closes the loops again.
The output is computed once per tick (dt: the robot's period, 5 ms by default; a gap in time is integrated
as one longer step).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Entity, command, types
from ..graph.signal import Input
from ..graph.checks import check_size, positive
from .timeline import yaw_matrices

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from ..robots.description import RobotDescription

GRAVITY = 9.81
_EMPTY = np.zeros(0)
_EMPTY.flags.writeable = False


UNLOADED_SHARE = 0.05  # a foot under this share of the measured weight is not on the floor (the landing descent)
UNLOADED_FOR_S = 0.02  # ... when it stays so this long (s): a bounce at a touch-down lasts a tick or two


def _positive(name: str, strict: bool = False):
    """The validator of a stabilizer gain (non-negative) or time constant (`strict`: positive)."""
    return positive(f"stabilizer {name}", strict)


def _release(x: np.ndarray, a: float) -> None:
    """An offset let go (x -= a·x, the first-order decay of one tick, a = dt / time constant), zero once all of it
    is under 1e-9: the landing tilt's and the landing descent's release after touch-down."""
    x -= a * x
    if float(np.abs(x).max()) < 1e-9:
        x[:] = 0.0


def tilt_of(attitude: np.ndarray) -> tuple[float, float]:
    """(roll, pitch) of a base attitude given as a 3x3 / 4x4 rotation or a roll-pitch-yaw vector.

    Roll and pitch are read in the heading frame (yaw removed): the tilt from upright, whatever the heading.
    """
    roll, pitch, _ = attitude_angles(attitude)
    return roll, pitch


def attitude_angles(attitude: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, heading) of a base attitude (as `tilt_of` reads it): the tilt in the heading frame and the
    heading (yaw) itself, one reading for both (the landing tilt turns its rotation by that heading)."""
    a = np.asarray(attitude, dtype=float)
    if a.shape == (3,):
        return float(a[0]), float(a[1]), float(a[2])
    if a.shape in ((3, 3), (4, 4)):
        r = a[:3, :3]
        # z axis of the base in world coordinates, brought into the heading frame
        yaw = math.atan2(r[1, 0], r[0, 0])
        c, s = math.cos(yaw), math.sin(yaw)
        zx, zy, zz = r[0, 2], r[1, 2], r[2, 2]
        hx, hy = c * zx + s * zy, -s * zx + c * zy
        return math.atan2(-hy, zz), math.atan2(hx, zz), yaw
    raise ArgError(f"attitude must be a rotation (3x3 or 4x4) or roll-pitch-yaw (3), got shape {a.shape}")


def description_of(pool: Pool) -> RobotDescription | None:
    """The robot's description (its stabilizer and hip-strategy gains, sole and ankle sensors), None if it cannot
    be read."""
    from ..robots.description import load_description

    try:
        return load_description(pool.session.robot)
    except (ValueError, OSError):
        return None


def _ankle_offsets(desc: RobotDescription | None) -> tuple[tuple[float, float, float], ...]:
    """Where the left and right ankle sensors sit in their sole frames (their axes are the sole's)."""
    out = []
    for name in ("lleg", "rleg"):
        try:
            out.append(tuple(desc.ft_sensor(name).offset) if desc is not None else (0.0, 0.0, 0.0))
        except ValueError:
            out.append((0.0, 0.0, 0.0))
    return tuple(out)


def _half_sole(desc: RobotDescription | None) -> tuple[float, float]:
    if desc is None:
        return (0.1, 0.05)
    return (0.5 * desc.feet.sole_size[0], 0.5 * desc.feet.sole_size[1])


def _roll_pitch(roll: float, pitch: float) -> np.ndarray:
    """R = Ry(pitch) Rx(roll): a sole's tilt in its own frame."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    return np.array([[cp, sp * sr, sp * cr], [0.0, cr, -sr], [-sp, cp * sr, cp * cr]])


def _planned_right_share(zmp: np.ndarray, refs: tuple[np.ndarray, np.ndarray]) -> float:
    """The share of the weight a double support's plan gives the right foot: the ZMP reference's place along the
    segment from the left sole to the right one (0 on the left sole, 1 on the right, 0.5 for feet at one place)."""
    a, b = refs[0][:2, 3], refs[1][:2, 3]
    seg = b - a
    den = float(seg @ seg)
    return min(max(float((zmp[:2] - a) @ seg) / den, 0.0), 1.0) if den > 0.0 else 0.5


def _point(sig: Input, t: int, empty_ok: bool = False) -> np.ndarray:
    """The value of a 3-D point or velocity input at t (empty when `empty_ok`: not given), size checked."""
    return check_size(sig(t), 3, sig.fullname, empty_ok)


class Stabilizer(Entity):
    """comrefcorrected = comref + Δ, Δ from the measured ZMP and the base tilt (DCM and ZMP feedback)."""

    class_name = "Stabilizer"
    doc = "CoM reference corrected from the measured ZMP and base attitude: comrefcorrected (+ vel); start/stop"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        desc = description_of(pool)
        gains = dict(desc.stabilizer) if desc is not None else {}
        self._sensor_offsets = _ankle_offsets(desc)
        # the CoM height above the soles (the description's [walking] com_height; then the one the references
        # give, once the loop has run): omega of the stability check
        self._height = float(dict(desc.walking).get("com_height", 0.9)) if desc is not None else 0.9
        self.comref = self.add_input("comref", types.VECTOR, doc="CoM reference (pg.comref)")
        self.comrefvel = self.add_input("comrefvel", types.VECTOR, default=_EMPTY,
                                        doc="its velocity (pg.comrefvel); default 0")
        self.zmpref = self.add_input("zmpref", types.VECTOR, doc="ZMP reference (pg.zmpref)")
        self.zmp = self.add_input("zmp", types.VECTOR, default=_EMPTY,
                                  doc="measured ZMP (OpenHRP.zmp); zeros or unplugged: no ZMP feedback")
        self.attitude = self.add_input("attitude", types.MATRIX, default=np.eye(3),
                                       doc="measured base attitude, 3x3 (OpenHRP.attitude); default upright")
        self.com = self.add_input("com", types.VECTOR, default=_EMPTY,
                                  doc="measured CoM, if known (else estimated from the attitude)")
        # Gains, measured on Talos in MuJoCo (10 steps of 0.2 m, 40 N pushes on the chest): k_dcm 1 /s
        # halves the CoM tracking error and survives the pushes; 2 /s and more excite the soles' toe-heel
        # rocking (the IK, the servos and the contacts delay the correction) and the robot falls. The ZMP
        # term is off by default: every k_zmp > 0 tried made the ZMP error larger (it lags the plan by the
        # swing legs' inertia, which a CoM shift cannot remove); the filter bounds it when it is used.
        # 5 cm of correction at most: a quarter of the sole length, enough for a 40 N push.
        self.kdcm = self.add_input("kdcm", types.DOUBLE, default=gains.get("kdcm", 0.5),
                                   validator=_positive("kdcm"),
                                   doc="rate of the DCM correction, 1/s (default 0.5, or the robot's)")
        self.kzmp = self.add_input("kzmp", types.DOUBLE, default=gains.get("kzmp", 0.0),
                                   validator=_positive("kzmp"),
                                   doc="gain of the ZMP error on the CoM velocity, 1/s (default 0: off)")
        self.zmpfilter = self.add_input("zmpfilter", types.DOUBLE, default=0.1,
                                        validator=_positive("zmpfilter", strict=True),
                                        doc="time constant of the measured ZMP's low-pass filter, s (default 0.1)")
        self.tiltfilter = self.add_input("tiltfilter", types.DOUBLE, default=0.02,
                                         validator=_positive("tiltfilter", strict=True),
                                         doc="time constant of the tilt's low-pass filter, s (default 0.02)")
        self.kdot = self.add_input("kdot", types.DOUBLE, default=1.0, validator=_positive("kdot"),
                                   doc="weight of the tilt's rate in the DCM: xi = d + kdot * d' / omega (default 1)")
        self.maxcorrection = self.add_input("maxcorrection", types.DOUBLE, default=gains.get("maxcorrection", 0.05),
                                            validator=_positive("maxcorrection"),
                                            doc="largest horizontal correction, m (default 0.05)")
        # -- the feet: ankle compliance on the measured centres of pressure
        self.leftfootref = self.add_input("leftfootref", types.HOMO, doc="left sole reference (pg.leftfootref)")
        self.rightfootref = self.add_input("rightfootref", types.HOMO, doc="right sole reference (pg.rightfootref)")
        self.forceLLEG = self.add_input("forceLLEG", types.VECTOR, default=_EMPTY,
                                        doc="left ankle wrench (OpenHRP.forceLLEG); unplugged: no foot compliance")
        self.forceRLEG = self.add_input("forceRLEG", types.VECTOR, default=_EMPTY,
                                        doc="right ankle wrench (OpenHRP.forceRLEG)")
        self.contactphase = self.add_input("contactphase", types.INT, default=0,
                                           doc="planned support (pg.contactphase): 0 double, 1 left, -1 right")
        self.kfoot = self.add_input("kfoot", types.DOUBLE, default=gains.get("kfoot", 0.0),
                                    validator=_positive("kfoot"),
                                    doc="foot tilt rate per metre of CoP error, rad/(m s) (default: the robot's)")
        self.footroll = self.add_input("footroll", types.DOUBLE, default=gains.get("footroll", 1.0),
                                       validator=_positive("footroll"),
                                       doc="weight of the roll axis in the foot compliance (1: as pitch, the default; "
                                           "0: pitch only)")
        self.footrecovery = self.add_input("footrecovery", types.DOUBLE, default=gains.get("footrecovery", 0.3),
                                           validator=_positive("footrecovery", strict=True),
                                           doc="time constant that brings a foot's tilt back to zero, s")
        self.maxfootangle = self.add_input("maxfootangle", types.DOUBLE, default=gains.get("maxfootangle", 0.1),
                                           validator=_positive("maxfootangle"), doc="largest foot tilt, rad")
        self.copfilter = self.add_input("copfilter", types.DOUBLE, default=gains.get("copfilter", 0.01),
                                        validator=_positive("copfilter", strict=True),
                                        doc="time constant of the measured CoPs' low-pass filter, s")
        self.landingtilt = self.add_input("landingtilt", types.DOUBLE, default=gains.get("landingtilt", 0.0),
                                          validator=_positive("landingtilt"),
                                          doc="weight of the measured base tilt in the swing foot's landing (1: the "
                                              "foot lands on the real floor; 0: off; default: the robot's, else 0)")
        self.landingrecovery = self.add_input("landingrecovery", types.DOUBLE,
                                              default=gains.get("landingrecovery", 0.3),
                                              validator=_positive("landingrecovery", strict=True),
                                              doc="time constant of the landing tilt's fade-in (lift-off) and "
                                                  "release (after touch-down), s")
        self.landingdeadband = self.add_input("landingdeadband", types.DOUBLE,
                                              default=gains.get("landingdeadband", 0.0),
                                              validator=_positive("landingdeadband"),
                                              doc="the tilt a walk has by itself, left to the soles: only the tilt "
                                                  "beyond it is undone, rad (default: the robot's, else 0)")
        self.landingdescent = self.add_input("landingdescent", types.DOUBLE,
                                             default=gains.get("landingdescent", 0.0),
                                             validator=_positive("landingdescent"),
                                             doc="how fast a foot that should carry weight in a double support but "
                                                 "does not goes down to the real floor, m/s (0: off; default: the "
                                                 "robot's, else 0)")
        self.landingdepth = self.add_input("landingdepth", types.DOUBLE, default=gains.get("landingdepth", 0.02),
                                           validator=_positive("landingdepth"),
                                           doc="the farthest a landed foot goes down below its reference, m "
                                               "(default 0.02)")
        self.landingload = self.add_input("landingload", types.DOUBLE, default=gains.get("landingload", 0.3),
                                          validator=_positive("landingload"),
                                          doc="the share of the weight the ZMP reference gives a foot above which "
                                              "it goes down while it carries nothing (default 0.3)")
        self.forcedifference = self.add_input("forcedifference", types.DOUBLE,
                                              default=gains.get("forcedifference", 0.0),
                                              validator=_positive("forcedifference"),
                                              doc="foot force difference control in the double supports (Kajita et "
                                                  "al. 2010): the feet's heights part at this rate, m/s, per unit "
                                                  "of the weight's share that the feet carry off the plan's (0: off; "
                                                  "default: the robot's, else 0)")
        self.forcedifferencerecovery = self.add_input("forcedifferencerecovery", types.DOUBLE,
                                                      default=gains.get("forcedifferencerecovery", 0.5),
                                                      validator=_positive("forcedifferencerecovery", strict=True),
                                                      doc="time constant that brings the feet's height difference "
                                                          "back to zero, s (default 0.5)")
        self.leftfootrefcorrected = self.add_output("leftfootrefcorrected", types.HOMO, self._left_corrected,
                                                    always=True, doc="the left sole reference, tilted (feet task)")
        self.rightfootrefcorrected = self.add_output("rightfootrefcorrected", types.HOMO, self._right_corrected,
                                                     always=True, doc="the right sole reference, tilted (feet task)")
        self.footangles = self.add_output("footangles", types.VECTOR, self._foot_angles, always=True,
                                          doc="the feet's tilts: left roll, pitch, right roll, pitch (rad)")
        self.copmeasured = self.add_output("copmeasured", types.VECTOR, self._cops, always=True,
                                           doc="the feet's measured CoPs in their soles: left x, y, right x, y (m)")
        self._half_sole = _half_sole(desc)
        self._tf: int | None = None
        self._theta = np.zeros((2, 2))  # foot (left, right) x (roll, pitch)
        self._cop = np.zeros((2, 2))
        self._cop_ok = [False, False]
        self._feet_out = [np.eye(4), np.eye(4)]
        # the landing tilt of each foot: (roll, pitch) of the rotation about `_lt_pivot` applied to its reference
        self._lt = np.zeros((2, 2))
        self._lt_pivot = np.zeros((2, 3))
        self._lt_yaw = np.zeros(2)  # the heading the tilt was read in
        self._dz = np.zeros(2)  # the landing descent of each foot (m, <= 0), added to its reference's height
        self._fdz = 0.0  # the force difference control's left-minus-right height offset (m), half on each foot
        self._unloaded = 0.0  # how long (s) the landed foot has carried nothing it should in this double support
        self._swung: int | None = None  # the foot (0 left, 1 right) in the air in the last single support
        self.comrefcorrected = self.add_output("comrefcorrected", types.VECTOR, self._corrected, always=True,
                                               doc="comref + correction (for the CoM task's desired feature)")
        self.comrefcorrectedvel = self.add_output("comrefcorrectedvel", types.VECTOR, self._corrected_vel,
                                                  always=True, doc="its velocity (the desired feature's errordotIN)")
        self.correction = self.add_output("correction", types.VECTOR, self._correction, always=True,
                                          doc="the correction Δ (x, y, 0)")
        self.dcmerror = self.add_output("dcmerror", types.VECTOR, self._dcm_error, always=True,
                                        doc="d + ḋ/ω: the real DCM's offset the tilt caused (x, y, 0)")
        self.active = True
        self._t: int | None = None
        self._delta = np.zeros(2)
        self._rate = np.zeros(2)
        self._zf: np.ndarray | None = None
        self._d_prev: tuple[float, float] | None = None  # the filtered tilt offset of the last tick
        self._xi = np.zeros(2)
        self._out = np.zeros(3)
        self._vel = np.zeros(3)
        for s in (self.kzmp, self.zmpfilter):
            s.on_change = self._check_stability

    # -- gains -----------------------------------------------------------------------------------------------
    def _check_stability(self, _sig: Input) -> None:
        kz, tau = self.kzmp.value, self.zmpfilter.value
        bound = tau * GRAVITY / self._height  # omega^2 = g / h: the robot's CoM height (smaller robots: larger omega)
        if kz is not None and tau is not None and kz >= bound:
            self.pool.warn(f"{self.name}: kzmp {kz:g} >= zmpfilter x omega^2 = {bound:.2f}: the ZMP loop may be "
                           f"unstable (slow the filter or lower kzmp)")

    # -- the one update per tick -----------------------------------------------------------------------------
    def _update(self, t: int) -> None:
        if self._t is not None and t <= self._t:
            return
        dt = self.pool.session.control_period * (1 if self._t is None else t - self._t)
        first = self._t is None
        self._t = t
        c_ref = _point(self.comref, t)
        v_ref = _point(self.comrefvel, t, empty_ok=True)
        p_ref = _point(self.zmpref, t)
        if not self.active:
            self._delta[:] = 0.0
            self._rate[:] = 0.0
            self._zf = None
            self._d_prev = None
            self._xi[:] = 0.0
        else:
            self._feedback(t, dt, first, c_ref, p_ref)
        self._out[:] = c_ref
        self._out[:2] += self._delta
        self._vel[:] = v_ref if v_ref.size else 0.0
        self._vel[:2] += self._rate

    def _feedback(self, t: int, dt: float, first: bool, c_ref: np.ndarray, p_ref: np.ndarray) -> None:
        # (the arithmetic on plain floats: the 2-vectors' numpy operations, one by one, cost more than the
        # numbers; the same operations in the same order, so the same results to the bit)
        h = max(float(c_ref[2] - p_ref[2]), 0.1)
        self._height = h
        omega = math.sqrt(GRAVITY / h)
        dl0, dl1 = self._delta.tolist()
        # where the tilt has carried the real CoM from the kinematic one
        com = _point(self.com, t, empty_ok=True)
        if com.size:
            cr0, cr1 = float(c_ref[0]), float(c_ref[1])
            d0, d1 = float(com[0]) - (cr0 + dl0), float(com[1]) - (cr1 + dl1)
        else:
            roll, pitch = tilt_of(self.attitude(t))
            d0, d1 = h * math.sin(pitch), -h * math.sin(roll)
        prev = self._d_prev
        if prev is None:
            dd0 = dd1 = 0.0
            self._d_prev = (d0, d1)
        else:
            a = min(1.0, dt / self.tiltfilter(t))
            p0, p1 = prev
            d0, d1 = p0 + a * (d0 - p0), p1 + a * (d1 - p1)
            dd0, dd1 = (d0 - p0) / dt, (d1 - p1) / dt
            self._d_prev = (d0, d1)
        kdot = self.kdot(t)
        x0, x1 = d0 + kdot * dd0 / omega, d1 + kdot * dd1 / omega
        xi = self._xi
        xi[0], xi[1] = x0, x1
        kdcm = self.kdcm(t)
        r0, r1 = -kdcm * (dl0 + x0), -kdcm * (dl1 + x1)
        # the measured ZMP, filtered; zeros (no load on the feet) or unplugged: no ZMP term
        z = self.zmp(t)
        if z.shape == (3,) and (z[0] != 0.0 or z[1] != 0.0):
            if self._zf is None:
                self._zf = z[:2].copy()
            else:
                a = min(1.0, dt / self.zmpfilter(t))
                self._zf += a * (z[:2] - self._zf)
        if self._zf is not None and not first:
            kz = self.kzmp(t)
            zf0, zf1 = self._zf.tolist()
            r0 -= kz * (zf0 - float(p_ref[0]))
            r1 -= kz * (zf1 - float(p_ref[1]))
        n0, n1 = dl0 + r0 * dt, dl1 + r1 * dt
        lim = self.maxcorrection(t)
        n = float(np.hypot(n0, n1))
        if n > lim:
            f = lim / n
            n0, n1 = n0 * f, n1 * f
        rate = self._rate
        rate[0], rate[1] = (n0 - dl0) / dt, (n1 - dl1) / dt
        self._delta[0], self._delta[1] = n0, n1

    # -- the feet ------------------------------------------------------------------------------------------------
    def _update_feet(self, t: int) -> None:
        if self._tf is not None and t <= self._tf:
            return
        dt = self.pool.session.control_period * (1 if self._tf is None else t - self._tf)
        self._tf = t
        refs = (self.leftfootref(t), self.rightfootref(t))
        kfoot = self.kfoot(t)
        descent = self.landingdescent(t) if self.active else 0.0
        kfd = self.forcedifference(t) if self.active else 0.0
        on = self.active and kfoot > 0.0  # off: the sensors are not even read
        wrenches = (self.forceLLEG(t), self.forceRLEG(t)) if on or descent > 0.0 or kfd > 0.0 else ()
        sensed = bool(wrenches) and wrenches[0].shape == (6,) and wrenches[1].shape == (6,)
        on = on and sensed
        if not on:
            self._theta[:] = 0.0
            self._cop_ok = [False, False]
        else:
            self._feet_feedback(t, dt, refs, wrenches, kfoot, self.footroll(t))
        if not self.active:
            self._lt[:] = 0.0  # (stopped: the references as they are, at once)
            self._dz[:] = 0.0
            self._fdz = 0.0
        else:
            if (kfd > 0.0 and sensed) or self._fdz != 0.0:
                self._force_difference(t, dt, refs, wrenches if sensed else None, kfd)
            w = self.landingtilt(t)
            if w > 0.0 or self._lt.any():
                self._landing_tilt(t, dt, refs, w)
            if (descent > 0.0 and sensed) or self._dz.any():
                self._landing_descent(t, dt, refs, wrenches if sensed else None, descent)
        lts, yaws, thetas, dzs = self._lt.tolist(), self._lt_yaw.tolist(), self._theta.tolist(), self._dz.tolist()
        for i in (0, 1):
            out = self._feet_out[i]
            out[:] = refs[i]
            l0, l1 = lts[i]
            if l0 != 0.0 or l1 != 0.0:
                # rotated about the pivot (the stance sole) by the tilt the robot has on the floor, undone
                rot = _roll_pitch(l0, l1)
                if yaws[i] != 0.0:
                    rz = yaw_matrices(self._lt_yaw[i])
                    rot = rz @ rot @ rz.T
                piv = self._lt_pivot[i]
                out[:3, 3] = piv + rot @ (refs[i][:3, 3] - piv)
                out[:3, :3] = rot @ refs[i][:3, :3]
            th0, th1 = thetas[i]
            if th0 != 0.0 or th1 != 0.0:
                out[:3, :3] = out[:3, :3] @ _roll_pitch(th0, th1)
            if dzs[i] != 0.0:
                out[2, 3] += dzs[i]
            if self._fdz != 0.0:
                out[2, 3] += 0.5 * self._fdz if i == 0 else -0.5 * self._fdz

    def _landing_descent(self, t: int, dt: float, refs: tuple[np.ndarray, np.ndarray],
                         wrenches: tuple[np.ndarray, np.ndarray] | None, speed: float) -> None:
        """The landing descent (the module's docstring): in the double support after a foot's swing, that foot,
        when it carries under UNLOADED_SHARE of the measured weight for UNLOADED_FOR_S while its planned share (the
        ZMP reference's place between the two soles) is above `landingload`, goes down at ``speed``, to
        `landingdepth` at most; otherwise (on the floor, in the air, the other foot) its offset goes with the time
        constant `landingrecovery`, as the landing tilt's: the double support rights the robot."""
        phase = self.contactphase(t)
        dz = self._dz
        if phase != 0:
            self._swung = 0 if phase == -1 else 1  # the foot in the air: the one that lands next
            self._unloaded = 0.0
        down = [False, False]
        if phase == 0 and wrenches is not None and speed > 0.0 and self._swung is not None:
            i = self._swung
            fl, fr = max(float(wrenches[0][2]), 0.0), max(float(wrenches[1][2]), 0.0)
            total = fl + fr
            if total > 0.0:  # (nothing on the floor at all, a hop: no share to read)
                right = _planned_right_share(_point(self.zmpref, t), refs)
                planned = right if i == 1 else 1.0 - right
                if planned > self.landingload(t) and (fr if i == 1 else fl) < UNLOADED_SHARE * total:
                    self._unloaded += dt
                    if self._unloaded >= UNLOADED_FOR_S:  # (a bounce of a tick or two is no missed floor)
                        dz[i] = max(dz[i] - speed * dt, -self.landingdepth(t))
                        down[i] = True
                else:
                    self._unloaded = 0.0
        if dz.any():
            a = min(1.0, dt / self.landingrecovery(t))
            for i in (0, 1):
                if not down[i] and dz[i] != 0.0:
                    _release(dz[i:i + 1], a)

    def _force_difference(self, t: int, dt: float, refs: tuple[np.ndarray, np.ndarray],
                          wrenches: tuple[np.ndarray, np.ndarray] | None, gain: float) -> None:
        """Foot force difference control (Kajita et al. 2010): in a double support the difference of the feet's
        measured vertical forces is brought to the plan's (the ZMP reference's place between the soles) by parting
        their heights, the overloaded foot raised and the other lowered, each by half, at ``gain`` m/s per unit of
        the weight's share off the plan; the offset decays with `forcedifferencerecovery` and stays within
        `landingdepth`. A robot rocking from one sole's edge to the other's in a double support (G1 after a push:
        the whole weight on one foot, then on the other) is levelled onto both feet."""
        a = min(1.0, dt / self.forcedifferencerecovery(t))
        z = self._fdz - a * self._fdz
        if wrenches is not None and self.contactphase(t) == 0 and gain > 0.0:
            fl, fr = max(float(wrenches[0][2]), 0.0), max(float(wrenches[1][2]), 0.0)
            total = fl + fr
            if total > 0.0:
                right = _planned_right_share(_point(self.zmpref, t), refs)
                # (fl - fr) / total against the plan's (1 - right) - right: > 0, the left foot carries too much
                z += gain * dt * ((fl - fr) / total - (1.0 - 2.0 * right))
        lim = self.landingdepth(t)
        self._fdz = min(max(z, -lim), lim) if abs(z) >= 1e-9 else 0.0

    def _landing_tilt(self, t: int, dt: float, refs: tuple[np.ndarray, np.ndarray], w: float) -> None:
        """The swing foot lands on the floor the robot really stands on (Kajita et al. 2010's foot height control,
        from the attitude): a robot rocked onto a sole's edge is tilted as a whole, so a swing foot brought down
        to the kinematic floor stops short of the real one on the raised side (seen: Talos rolled 0.04 rad on its
        stance edge after a sideways push, the landing foot unloaded for the whole double support, then the weight
        falling on it at once, a rocking that grew step after step). The swing foot's reference is turned about
        the stance sole by the inverse of the measured base tilt (weight `landingtilt`), faded in after lift-off;
        after touch-down the landed foot keeps it and lets it go with the time constant `landingrecovery`, so
        that the double support rights the robot instead of dropping it. Heading frame: the tilt is roll and pitch
        about the base's heading, applied to the world-frame references."""
        phase = self.contactphase(t)
        a = min(1.0, dt / self.landingrecovery(t))
        roll, pitch, yaw = attitude_angles(self.attitude(t)) if w > 0.0 else (0.0, 0.0, 0.0)
        # the rotation that undoes the tilt (about the heading axes; the walk's headings change slowly)
        band = self.landingdeadband(t)
        g0 = -w * math.copysign(max(abs(roll) - band, 0.0), roll)
        g1 = -w * math.copysign(max(abs(pitch) - band, 0.0), pitch)
        lt = self._lt
        for i in (0, 1):
            swing = phase == (-1 if i == 0 else 1)
            l0, l1 = lt[i].tolist()
            if swing:
                self._lt_pivot[i] = refs[1 - i][:3, 3]
                self._lt_yaw[i] = yaw
                lt[i, 0], lt[i, 1] = l0 + a * (g0 - l0), l1 + a * (g1 - l1)
            elif l0 != 0.0 or l1 != 0.0:  # (the float form of `_release`)
                l0, l1 = l0 - a * l0, l1 - a * l1
                lt[i, 0], lt[i, 1] = (l0, l1) if max(abs(l0), abs(l1)) >= 1e-9 else (0.0, 0.0)

    def _feet_feedback(self, t: int, dt: float, refs: tuple[np.ndarray, np.ndarray],
                       wrenches: tuple[np.ndarray, np.ndarray], kfoot: float, roll: float) -> None:
        # (on plain floats, the same operations in the same order as numpy's on the arrays: the same bits)
        phase = self.contactphase(t)
        zmp = _point(self.zmpref, t)
        z0, z1 = float(zmp[0]), float(zmp[1])
        ws = (wrenches[0].tolist(), wrenches[1].tolist())
        fz_total = max(ws[0][2] + ws[1][2], 1e-9)
        decay = dt / self.footrecovery(t)
        a = min(1.0, dt / self.copfilter(t))
        lim = self.maxfootangle(t)
        hx, hy = self._half_sole
        cop, theta = self._cop, self._theta
        for i in (0, 1):
            ref, w = refs[i], ws[i]
            planned = phase == 0 or phase == (1 if i == 0 else -1)
            fz = w[2]
            if not planned or fz < 0.1 * fz_total or fz <= 0.0:
                self._cop_ok[i] = False
                th0, th1 = theta[i].tolist()
                theta[i, 0], theta[i, 1] = th0 - decay * th0, th1 - decay * th1
                continue
            ox, oy, oz = self._sensor_offsets[i]
            cx = ox - (w[4] + oz * w[0]) / fz
            cy = oy + (w[3] - oz * w[1]) / fz
            if self._cop_ok[i]:
                c0, c1 = cop[i].tolist()
                c0 += a * (cx - c0)
                c1 += a * (cy - c1)
            else:
                c0, c1 = cx, cy
                self._cop_ok[i] = True
            cop[i, 0], cop[i, 1] = c0, c1
            # the desired CoP: the ZMP reference in this sole (single support), its offset along the foot only
            # (double support), inside the sole
            (r00, r01, _, x), (r10, r11, _, y) = ref[:2].tolist()
            dx, dy = z0 - x, z1 - y
            px = r00 * dx + r10 * dy
            py = r01 * dx + r11 * dy if phase != 0 else 0.0
            px = min(max(px, -0.8 * hx), 0.8 * hx)
            py = min(max(py, -0.8 * hy), 0.8 * hy)
            ex, ey = c0 - px, c1 - py
            th0, th1 = theta[i].tolist()
            th0 += dt * (roll * kfoot * ey) - decay * th0  # pressing on the left edge: lift it (roll +)
            th1 += dt * (-kfoot * ex) - decay * th1  # pressing on the toe: toe up (pitch -)
            theta[i, 0] = min(max(th0, -lim), lim)
            theta[i, 1] = min(max(th1, -lim), lim)

    def _left_corrected(self, t: int) -> np.ndarray:
        self._update_feet(t)
        return self._feet_out[0].copy()

    def _right_corrected(self, t: int) -> np.ndarray:
        self._update_feet(t)
        return self._feet_out[1].copy()

    def _foot_angles(self, t: int) -> np.ndarray:
        self._update_feet(t)
        return self._theta.reshape(4).copy()

    def _cops(self, t: int) -> np.ndarray:
        self._update_feet(t)
        return self._cop.reshape(4).copy()

    def _corrected(self, t: int) -> np.ndarray:
        self._update(t)
        return self._out.copy()

    def _corrected_vel(self, t: int) -> np.ndarray:
        self._update(t)
        return self._vel.copy()

    def _correction(self, t: int) -> np.ndarray:
        self._update(t)
        return np.array([self._delta[0], self._delta[1], 0.0])

    def _dcm_error(self, t: int) -> np.ndarray:
        self._update(t)
        return np.array([self._xi[0], self._xi[1], 0.0])

    # -- commands ----------------------------------------------------------------------------------------------
    @command("start", help="Close the loop: correct the CoM reference (the default).")
    def start(self) -> None:
        self.active = True

    @command("stop", help="Open the loop: comrefcorrected = comref (the correction is dropped).")
    def stop(self) -> None:
        self.active = False

    @command("status", help="Whether the loop is closed, and the correction now.")
    def status(self) -> str:
        return (f"{self.name}: {'active' if self.active else 'stopped'}, correction "
                f"({self._delta[0]:+.4f}, {self._delta[1]:+.4f}) m")
