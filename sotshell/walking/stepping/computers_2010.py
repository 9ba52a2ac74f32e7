"""The other two step computers of sot-pattern-generator (2009-2010), for a `TimeLine` (`setComputer`):

- `StepComputerJoystick`: the first step changed by a joystick's (dx, dy, dθ[deg]) added to it
  (`joystickin`; none readable: the step stays), θ clipped to ±9°; `laststep` = (x, y, θ, contactfoot).
- `StepComputerForce` (Evrard, Mansard): the first step from a velocity (`velocity`: vx, vy, ω) with a dead
  zone (3 cm, 2°), the feet spacing added (±0.19 m as in 2010), clipped as StepChecker::clipStep; and the
  force the hands feel from the waist's displacement since `thisIsZero record` (`displacement` = (x, y, yaw)
  of posrefwaist in its zero, `force` = stiffness ∘ displacement, `forceL` / `forceR` the hands' 6-D share).

Both put the next step in place as `StepComputerPos` does (they are StepComputerPos for the TimeLine, without
its hand inputs). The last rotation into the new foot's frame uses the x before rotation for both coordinates
(2010's joystick reused the rotated x for y: a slip, not kept).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Word
from ._links import linked
from .hands import StepComputerPos, clip_step, inv

if TYPE_CHECKING:
    from ...graph.pool import Pool

THETA_MAX = 9.0


def _in_new_foot(x: float, y: float, theta_deg: float) -> tuple[float, float]:
    c, s = math.cos(math.radians(theta_deg)), math.sin(math.radians(theta_deg))
    return x * c + y * s, -x * s + y * c


class StepComputerJoystick(StepComputerPos):
    """Steps in place, the first one moved by the joystick (sot-pattern-generator's sotStepComputerJoystick)."""

    class_name = "StepComputerJoystick"
    doc = "steps for a StepQueue: in place, the first one moved by joystickin (dx, dy, dθ in degrees)"

    def __init__(self, name: str, pool: Pool) -> None:
        Entity.__init__(self, name, pool)  # (not StepComputerPos's hand inputs)
        self.observer = None
        self.joystickin = self.add_input("joystickin", types.VECTOR, doc="(dx, dy, dθ[deg]) added to the step")
        self.contactfoot = self.add_input("contactfoot", types.INT, default=0,
                                          doc="the support foot: 0 left, 1 right")
        self._last = np.zeros(3)
        self.add_output("laststep", types.VECTOR, self._laststep, (self.contactfoot,),
                        doc="the last step changed: x, y, θ, contactfoot")

    def _laststep(self, t: int) -> np.ndarray:
        return np.array([*self._last, float(self.contactfoot(t))])

    def change_first_step(self, queue, t: int) -> None:  # noqa: ANN001 - a StepQueue
        step = queue.steps[0]
        try:
            j = np.asarray(self.joystickin(t), dtype=float)
            if j.shape != (3,) or not np.isfinite(j).all():
                raise ArgError(f"{self.name}.joystickin must be 3 finite numbers, got {j.size}")
        except ArgError as e:  # 2010: "No joystick input stay on the spot"
            self.pool.session.note(f"{self.name}: no joystick input ({e}): the step stays")
            j = np.zeros(3)
        x, y = step.x + j[0], step.y + j[1]
        theta = max(-THETA_MAX, min(THETA_MAX, step.theta + j[2]))
        x, y = _in_new_foot(x, y, theta)
        queue.first_change = type(step)(x, y, theta, step.contact)
        self._last[:] = (x, y, theta)

    @command("thisIsZero", Arg("what", Word(), default=None), help="Not supported (2010: 'Not supported').")
    def this_is_zero(self, what: str | None = None) -> str:
        return "Not supported"


class StepComputerForce(StepComputerPos):
    """Steps from a velocity, and the hands' force from the waist's displacement (sotStepComputerForce)."""

    class_name = "StepComputerForce"
    doc = ("steps for a StepQueue: the first from velocity (vx, vy, ω); displacement/force/forceL/forceR "
           "from posrefwaist since thisIsZero record")

    def __init__(self, name: str, pool: Pool) -> None:
        Entity.__init__(self, name, pool)
        h, v = types.HOMO, types.VECTOR
        self.observer = None
        self.waistMlhand = self.add_input("waistMlhand", h, doc="the left hand in the waist (4x4)")
        self.waistMrhand = self.add_input("waistMrhand", h, doc="the right hand in the waist (4x4)")
        self.posrefwaist = self.add_input("posrefwaist", h, doc="the hands' reference frame in the waist (4x4)")
        self.stiffness = self.add_input("stiffness", v, default=np.zeros(0), doc="3 stiffnesses (x, y, yaw)")
        self.velocity = self.add_input("velocity", v, doc="(vx, vy, ω) of the next step")
        self.contactfoot = self.add_input("contactfoot", types.INT, default=0,
                                          doc="the support foot: 0 left, 1 right")
        self.wa_m_ref0 = np.eye(4)
        self.displacement = self.add_output("displacement", v, self._displacement, (self.posrefwaist,),
                                            doc="x, y, yaw of posrefwaist in its zero (waist frame)")
        self.force = self.add_output("force", v, self._force, (self.displacement, self.stiffness),
                                     doc="stiffness ∘ displacement (0 without 3 stiffnesses)")
        self.add_output("forceL", v, self._hand(self.waistMlhand), (self.waistMlhand, self.posrefwaist, self.force),
                        doc="the left hand's 6-D force")
        self.add_output("forceR", v, self._hand(self.waistMrhand), (self.waistMrhand, self.posrefwaist, self.force),
                        doc="the right hand's 6-D force")

    def _displacement(self, t: int) -> np.ndarray:
        if self.observer is None:
            return np.zeros(3)  # 2010: "Observer not set", a zero displacement
        wa_m_ref = self.posrefwaist.value
        ref0_m_ref = inv(self.wa_m_ref0) @ wa_m_ref
        r0 = self.wa_m_ref0[:3, :3]
        t_wa = r0 @ ref0_m_ref[:3, 3]
        yaw = pin.rpy.matrixToRpy(r0 @ ref0_m_ref[:3, :3] @ r0.T)[2]
        return np.array([t_wa[0], t_wa[1], yaw])

    def _force(self, t: int) -> np.ndarray:
        dx, k = self.displacement.value, self.stiffness.value
        return k * dx if dx.shape == (3,) and k.shape == (3,) else np.zeros(3)

    def _hand(self, hand):  # noqa: ANN001, ANN202 - a small closure
        def compute(t: int) -> np.ndarray:
            return hand_force(hand.value, self.posrefwaist.value, self.force.value)
        return compute

    def change_first_step(self, queue, t: int) -> None:  # noqa: ANN001 - a StepQueue
        v = np.asarray(self.velocity(t), dtype=float)
        if v.shape != (3,) or not np.isfinite(v).all():
            raise ArgError(f"{self.name}.velocity must be 3 finite numbers (vx, vy, ω), got size {v.size}")
        sfoot = int(self.contactfoot(t))
        x, y, theta = float(v[0]), float(v[1]), math.degrees(float(v[2]))
        x = 0.0 if abs(x) < 0.03 else x
        y = 0.0 if abs(y) < 0.03 else y
        theta = 0.0 if abs(theta) < 2 else theta
        y += -0.19 if sfoot != 1 else 0.19
        theta = max(-THETA_MAX, min(THETA_MAX, theta))
        if sfoot != 1 and y > 0:
            y = -0.001
        elif sfoot == 1 and y < 0:
            y = 0.001
        nx, ny = clip_step(x, y)
        x, y = _in_new_foot(nx, ny, theta)
        queue.first_change = type(queue.steps[0])(x, y, theta, queue.steps[0].contact)

    @command("setObserver", Arg("name", Word(), default="stepobs"), help="The StepObserver (default stepobs).")
    def set_observer(self, name: str = "stepobs") -> None:
        self.observer = linked(self.pool, name, "StepObserver", f"{self.name}.setObserver")  # type: ignore[assignment]

    @command("thisIsZero", Arg("what", Word()), help="record: posrefwaist now is the zero; disp: show it.")
    def this_is_zero(self, what: str) -> str | None:
        if what == "record":
            self.wa_m_ref0 = np.array(self.posrefwaist.refresh(self.pool.time), dtype=float)
            self.displacement.invalidate()
            return None
        if what == "disp":
            return f"zero = {self.wa_m_ref0.tolist()}"
        raise ArgError(f"{self.name}.thisIsZero: expected record or disp, got '{what}'")


def hand_force(wa_m_h: np.ndarray, wa_m_ref: np.ndarray, f: np.ndarray) -> np.ndarray:
    """sotStepComputerForce::computeHandForce: the planar force (−F, and the yaw torque as a force at the
    hand's lever arm from the reference), as a 6-D force in the hand's frame (rotation only)."""
    if f.shape != (3,):
        return np.zeros(6)
    oa = np.array([wa_m_h[0, 3] - wa_m_ref[0, 3], wa_m_h[1, 3] - wa_m_ref[1, 3], 0.0])
    tau_oa = np.cross(np.array([0.0, 0.0, -f[2]]), oa)
    lever = 2.0 * np.linalg.norm(tau_oa) * np.linalg.norm(oa)
    tau_oa = np.zeros(3) if lever < 1e-12 else tau_oa / lever
    w = np.zeros(6)
    w[0], w[1] = tau_oa[0] - f[0], tau_oa[1] - f[1]
    r = wa_m_h[:3, :3].T  # the twist of the inverse pose without its translation: a rotation of both parts
    return np.concatenate([r @ w[:3], r @ w[3:]])
