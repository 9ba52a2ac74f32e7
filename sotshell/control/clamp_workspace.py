"""ClampWorkspace (sot-core): how much of a hand's motion to let through, by how close the hand is to the
sides of a box-shaped workspace expressed in a reference frame (the waist, the other hand).

With x the position of `position` in the frame `positionref`, and for each axis i the distance
dm_i = min(max(x_i − lo_i, 0), max(hi_i − x_i, 0)) to the box's sides, Y_i = (dm_i − dm_min)/(dm_max − dm_min)
clamped to [0, 1]:

    mode 0: alpha = 0, alphabar = 1            mode 1 (default): alpha = 1, alphabar = 0 on the translations
    mode 2: alpha_ii = ½(1 + tanh(1/Y − 1/(1 − Y))), alphabar_ii = 1 − alpha_ii (and the yaw, with its own dm)

alpha and alphabar are 6x6; in frame `point` (default) they are carried into the hand's frame by the twist
transforms of the rotation between the two frames. `ref` is the pose at the box's centre the hand should go
to, rotated by a yaw interpolated between theta_min and theta_max along y.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Choice, Double, Int

if TYPE_CHECKING:
    from ..graph.pool import Pool


def _blend(y: float) -> float:
    """½(1 + tanh(1/Y − 1/(1 − Y))), 0 at Y = 0 and 1 at Y = 1."""
    if y <= 0.0:
        return 0.0
    if y >= 1.0:
        return 1.0
    return 0.5 * (1.0 + math.tanh(1.0 / y - 1.0 / (1.0 - y)))


class ClampWorkspace(Entity):
    """alpha, alphabar (6x6) and ref (4x4) from the hand's position in a reference frame's box."""

    class_name = "ClampWorkspace"
    doc = "alpha/alphabar (6x6) weights from the hand's distance to the sides of a box in positionref's frame"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.bounds = [(0.15, 0.5), (-0.4, -0.25), (0.15, 0.55)]
        self.dm = (0.019, 0.025)
        self.dm_yaw = (0.019, 0.119)
        self.theta = (-30.0 * math.pi / 180.0, 5.0 * math.pi / 180.0)
        self.mode = 1
        self.beta = 1.0  # (sot-core 2010's beta and scale: settable and shown, used by none of its formulas)
        self.scale = 0.0
        self.frame = "point"
        self.positionref = self.add_input("positionref", types.HOMO, doc="the frame of the box (4x4)")
        self.position = self.add_input("position", types.HOMO, doc="the hand (4x4)")
        self._state = self.add_output("update", types.INT, self._update, (self.positionref, self.position),
                                      doc="the computation alpha, alphabar and ref read (internal)")
        deps = (self._state,)
        self.alpha = self.add_output("alpha", types.MATRIX, lambda t: self._alpha, deps, doc="6x6")
        self.alphabar = self.add_output("alphabar", types.MATRIX, lambda t: self._alphabar, deps, doc="6x6")
        self.ref = self.add_output("ref", types.HOMO, lambda t: self._ref, deps, doc="the pose to go to (4x4)")
        self._alpha = np.zeros((6, 6))
        self._alphabar = np.eye(6)
        self._ref = np.eye(4)

    def _update(self, t: int) -> int:
        pref = pin.SE3(self.positionref.value)
        p_in_ref = pref.inverse() * pin.SE3(self.position.value)
        x = p_in_ref.translation
        alpha, alphabar = np.zeros((6, 6)), np.eye(6)
        for i in range(3):
            lo, hi = self.bounds[i]
            dm = min(max(x[i] - lo, 0.0), max(hi - x[i], 0.0))
            y = min(max((dm - self.dm[0]) / (self.dm[1] - self.dm[0]), 0.0), 1.0)
            if self.mode == 0:
                alpha[i, i], alphabar[i, i] = 0.0, 1.0
            elif self.mode == 1:
                alpha[i, i], alphabar[i, i] = 1.0, 0.0
            else:
                alpha[i, i] = _blend(y)
                alphabar[i, i] = 1.0 - alpha[i, i]
            if i == 2 and self.mode == 2:
                y = min(max((dm - self.dm_yaw[0]) / (self.dm_yaw[1] - self.dm_yaw[0]), 0.0), 1.0)
                alpha[5, 5] = _blend(y)
                alphabar[5, 5] = 1.0 - alpha[5, 5]
        if self.frame == "point":
            rot = pin.SE3(p_in_ref.rotation, np.zeros(3))  # the rotations only, as in 2010
            to_ref, to_point = rot.action, rot.inverse().action
            alpha = to_point @ alpha @ to_ref
            alphabar = to_point @ alphabar @ to_ref
        self._alpha, self._alphabar = alpha, alphabar
        centre = np.array([0.5 * (lo + hi) for lo, hi in self.bounds])
        (ylo, yhi) = self.bounds[1]
        yaw = self.theta[0] + (self.theta[1] - self.theta[0]) * (x[1] - ylo) / (yhi - ylo)
        self._ref = pin.SE3(pin.rpy.rpyToMatrix(0.0, -math.pi / 2, yaw), centre).homogeneous
        return t

    @command("mode", Arg("mode", Int(0)), help="0: alpha = 0; 1: alpha = 1 (default); 2: blended near the sides.")
    def set_mode(self, m: int) -> None:
        if m not in (0, 1, 2):
            raise ArgError(f"{self.name}.mode: expected 0, 1 or 2, got {m}")
        self.mode = m
        self.invalidate()

    @command("bounds", Arg("axis", Double()), Arg("min", Double()), Arg("max", Double()),
             Arg("ymax", Double(), default=None), Arg("zmin", Double(), default=None),
             Arg("zmax", Double(), default=None),
             help="The box's extent along axis 0, 1 or 2 of positionref's frame (m): `bounds AXIS MIN MAX`, or "
                  "the three at once, `bounds XMIN XMAX YMIN YMAX ZMIN ZMAX` (2010's form).")
    def set_bounds(self, a: float, b: float, c: float, d: float | None = None, e: float | None = None,
                   f: float | None = None) -> None:
        if d is None and e is None and f is None:
            if a not in (0.0, 1.0, 2.0):
                raise ArgError(f"{self.name}.bounds: the axis is 0, 1 or 2, got {a:g}")
            ranges = [(int(a), b, c)]
        elif d is None or e is None or f is None:
            raise ArgError(f"{self.name}.bounds: give AXIS MIN MAX, or the six XMIN XMAX YMIN YMAX ZMIN ZMAX")
        else:
            ranges = [(0, a, b), (1, c, d), (2, e, f)]
        for i, lo, hi in ranges:
            if not lo < hi:
                raise ArgError(f"{self.name}.bounds: min {lo:g} must be below max {hi:g} (axis {i})")
        for i, lo, hi in ranges:
            self.bounds[i] = (lo, hi)
        self.invalidate()

    @command("dm", Arg("min", Double()), Arg("max", Double()), help="Distances (m) where the blend starts and ends.")
    def set_dm(self, lo: float, hi: float) -> None:
        if not lo < hi:
            raise ArgError(f"{self.name}.dm: min {lo:g} must be below max {hi:g}")
        self.dm = (lo, hi)
        self.invalidate()

    @command("dmYaw", Arg("min", Double()), Arg("max", Double()), help="The same for the yaw (mode 2).")
    def set_dm_yaw(self, lo: float, hi: float) -> None:
        if not lo < hi:
            raise ArgError(f"{self.name}.dmYaw: min {lo:g} must be below max {hi:g}")
        self.dm_yaw = (lo, hi)
        self.invalidate()

    @command("theta", Arg("min", Double()), Arg("max", Double()), help="The yaw of ref at the box's y bounds (rad).")
    def set_theta(self, lo: float, hi: float) -> None:
        self.theta = (lo, hi)
        self.invalidate()

    # -- sot-core 2010's one-value forms (sot-openhrp-scripts' clamp-workspace, hri) ------------------------
    @command("theta_min", Arg("degrees", Double(), default=None),
             help="2010: the yaw of ref at the box's lower y bound, in degrees; no argument: show it.")
    def set_theta_min(self, deg: float | None = None) -> str | None:
        return self._one("theta_min", deg, 0)

    @command("theta_max", Arg("degrees", Double(), default=None),
             help="2010: the yaw of ref at the box's upper y bound, in degrees; no argument: show it.")
    def set_theta_max(self, deg: float | None = None) -> str | None:
        return self._one("theta_max", deg, 1)

    def _one(self, what: str, deg: float | None, i: int) -> str | None:
        if deg is None:
            return f"{what} = {self.theta[i]:g}"
        theta = list(self.theta)
        theta[i] = math.radians(deg)
        self.theta = (theta[0], theta[1])
        self.invalidate()
        return None

    @command("dm_min", Arg("m", Double()), help="2010: where the blend starts (m), as `dm MIN MAX`'s first.")
    def set_dm_min(self, v: float) -> None:
        self.set_dm(v, self.dm[1])

    @command("dm_max", Arg("m", Double()), help="2010: where the blend ends (m), as `dm MIN MAX`'s second.")
    def set_dm_max(self, v: float) -> None:
        self.set_dm(self.dm[0], v)

    @command("dm_min_yaw", Arg("m", Double()), help="2010: the same for the yaw (`dmYaw`'s first).")
    def set_dm_min_yaw(self, v: float) -> None:
        self.set_dm_yaw(v, self.dm_yaw[1])

    @command("dm_max_yaw", Arg("m", Double()), help="2010: the same for the yaw (`dmYaw`'s second).")
    def set_dm_max_yaw(self, v: float) -> None:
        self.set_dm_yaw(self.dm_yaw[0], v)

    @command("beta", Arg("value", Double(), default=None),
             help="2010: a parameter sot-core kept and showed but used in none of its formulas (nor does this); "
                  "no argument: show it.")
    def set_beta(self, v: float | None = None) -> str:
        return self._kept("beta", v)

    @command("scale", Arg("value", Double(), default=None),
             help="2010: the same (kept and shown, used by no formula); no argument: show it.")
    def set_scale(self, v: float | None = None) -> str:
        return self._kept("scale", v)

    def _kept(self, what: str, v: float | None) -> str:
        """2010's beta and scale: set when given, shown as sot-core showed them either way."""
        if v is not None:
            setattr(self, what, v)
        return f"{what} = {getattr(self, what):g}"

    @command("frame", Arg("frame", Choice("point", "ref")),
             help="Give alpha and alphabar in the hand's frame (point) or in positionref's (ref).")
    def set_frame(self, f: str) -> None:
        self.frame = f
        self.invalidate()
