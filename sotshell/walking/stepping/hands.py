"""Steps from where the hands are: `StepObserver` (a reference frame between the two hands, seen from a foot
or the waist) and `StepComputerPos` (the step that follows the hands' displacement since `thisIsZero`).

`step_from_hands` is sot-pattern-generator's computation (NextStep::nextStep, StepComputerPos::changeFirstStep):
with sf the support foot, ff the flying one, ref the hands' frame seen from ff now and ref0 at `thisIsZero`,
the flying foot goes where the hands' displacement ref0 -> ref carries it, expressed in the support foot:
t = sfRref0 · t(ref0Mref) + t(sfMff), yaw = yaw(sfRref0 ref0Rref sfRref0ᵀ) + yaw(sfRff); the step is then
(x, y) in the new foot's heading frame (the `:stepseq` convention) and θ in degrees.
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

if TYPE_CHECKING:
    from ...graph.pool import Pool


def inv(m: np.ndarray) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = m[:3, :3].T
    out[:3, 3] = -m[:3, :3].T @ m[:3, 3]
    return out


def hands_frame(w_m_lh: np.ndarray, w_m_rh: np.ndarray, w_m_ref: np.ndarray) -> np.ndarray:
    """The frame half-way between the hands, its yaw that of the right-to-left hand line, seen from ref."""
    ref_m_w = inv(w_m_ref)
    plh = (ref_m_w @ w_m_lh)[:3, 3]
    prh = (ref_m_w @ w_m_rh)[:3, 3]
    out = np.eye(4)
    out[:3, :3] = pin.rpy.rpyToMatrix(0.0, 0.0, math.atan2(prh[0] - plh[0], plh[1] - prh[1]))
    out[:3, 3] = 0.5 * (plh + prh)
    return out


def step_from_hands(sfoot: int, w_m_lf: np.ndarray, w_m_rf: np.ndarray, ff_m_ref: np.ndarray,
                    ff_m_ref0: np.ndarray) -> tuple[float, float, float]:
    """(x, y, yaw[rad]) of the flying foot in the support foot (sfoot != 1: the left foot supports)."""
    sf_m_ff = inv(w_m_lf) @ w_m_rf if sfoot != 1 else inv(w_m_rf) @ w_m_lf
    ref0_m_ref = inv(ff_m_ref0) @ ff_m_ref
    sf_m_ref0 = sf_m_ff @ ff_m_ref0
    r0 = sf_m_ref0[:3, :3]
    t_sf = r0 @ ref0_m_ref[:3, 3] + sf_m_ff[:3, 3]
    r_ref = r0 @ ref0_m_ref[:3, :3] @ r0.T
    yaw = pin.rpy.matrixToRpy(r_ref)[2] + pin.rpy.matrixToRpy(sf_m_ff[:3, :3])[2]
    return float(t_sf[0]), float(t_sf[1]), float(yaw)


def clip_step(x: float, y: float) -> tuple[float, float]:
    """sot-pattern-generator's StepChecker::clipStep (HRP-2's reachable region: |y| >= 0.16, |y| <= 0.30,
    |x| <= 0.25 m, through the corner (0.20, 0.30))."""
    min_y, max_y, max_x, edge_x, edge_y = 0.16, 0.30, 0.25, 0.20, 0.30
    x0, y0 = abs(x), abs(y)
    if x0 == 0.0:
        xr, yr = 0.0, min(max(y0, min_y), max_y)
    else:
        alpha = y0 / x0
        x_inter = min_y / alpha if alpha > 0 else math.inf
        if alpha < min_y / max_x:
            xr, yr = max_x, min_y
        else:
            if alpha < edge_y / edge_x:
                delta1 = (min_y - edge_y) / (max_x - edge_x)
                x_inter2 = (edge_y - delta1 * edge_x) / (alpha - delta1)
            else:
                delta2 = (edge_y - max_y) / edge_x
                x_inter2 = max_y / (alpha - delta2)
            if x0 < x_inter:
                xr, yr = x_inter, min_y
            elif x0 > x_inter2:
                xr, yr = x_inter2, alpha * x_inter2
            else:
                xr, yr = x0, y0
    return (-xr if x < 0 else xr), (-yr if y < 0 else yr)


class StepObserver(Entity):
    """The hands' frame seen from the left foot, the right foot and the waist (sot-pattern-generator)."""

    class_name = "StepObserver"
    doc = "the frame between the hands seen from each foot and the waist: position2handLeft/Right/Waist"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        h = types.HOMO
        self.lefthand = self.add_input("lefthand", h, doc="the left hand in the world (4x4)")
        self.righthand = self.add_input("righthand", h, doc="the right hand in the world (4x4)")
        self.leftfoot = self.add_input("leftfoot", h, doc="the left foot in the world (4x4)")
        self.rightfoot = self.add_input("rightfoot", h, doc="the right foot in the world (4x4)")
        self.waist = self.add_input("waist", h, doc="the waist in the world (4x4)")
        hands = (self.lefthand, self.righthand)
        for out, frame in (("position2handLeft", self.leftfoot), ("position2handRight", self.rightfoot),
                           ("position2handWaist", self.waist)):
            self.add_output(out, h, self._fn(frame), (frame, *hands),
                            doc=f"the hands' frame seen from {frame.name}")

    def _fn(self, frame):  # noqa: ANN001, ANN202 - a small closure
        def compute(t: int) -> np.ndarray:
            return hands_frame(self.lefthand(t), self.righthand(t), frame(t))

        return compute


class StepComputerPos(Entity):
    """Steps in place, the first changed by the hands' displacement (sot-pattern-generator)."""

    class_name = "StepComputerPos"
    doc = ("steps for a StepQueue: in place, the first one following the hands (posrefleft/posrefright, "
           "contactfoot; setObserver, thisIsZero record)")
    THETA_MAX = 9.0

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.posrefleft = self.add_input("posrefleft", types.HOMO,
                                         doc="the hands' frame seen from the left foot (stepobs.position2handLeft)")
        self.posrefright = self.add_input("posrefright", types.HOMO,
                                          doc="the hands' frame seen from the right foot")
        self.contactfoot = self.add_input("contactfoot", types.INT,
                                          doc="the support foot: 0 left, 1 right (WhichFootUpper.whichFoot)")
        self.observer: StepObserver | None = None
        self.lf_ref0 = np.eye(4)
        self.rf_ref0 = np.eye(4)

    def next_step(self, queue, t: int) -> None:  # noqa: ANN001 - a StepQueue
        """Push the next step in place, on the other foot than the last one queued."""
        y0 = queue.zero_step
        queue.push_step(0.0, -y0 if queue.steps[-1].contact == "LF" else y0, 0.0)

    def change_first_step(self, queue, t: int) -> None:  # noqa: ANN001 - a StepQueue
        """Ask the queue to change its first step to where the hands' displacement takes the flying foot."""
        obs = self.observer
        if obs is None:
            raise ArgError(f"{self.name}: no observer ({self.name}.setObserver NAME first)")
        sfoot = int(self.contactfoot(t))
        w_m_lf, w_m_rf = obs.leftfoot(t), obs.rightfoot(t)
        if sfoot != 1:
            ff_m_ref, ff_m_ref0 = self.posrefright(t), self.rf_ref0
        else:
            ff_m_ref, ff_m_ref0 = self.posrefleft(t), self.lf_ref0
        x, y, yaw = step_from_hands(sfoot, w_m_lf, w_m_rf, ff_m_ref, ff_m_ref0)
        theta = max(-self.THETA_MAX, min(self.THETA_MAX, math.degrees(yaw)))
        if sfoot != 1 and y > 0:
            y = -0.001
        elif sfoot == 1 and y < 0:
            y = 0.001
        nx, ny = clip_step(x, y)
        c, s = math.cos(math.radians(theta)), math.sin(math.radians(theta))
        queue.first_change = type(queue.steps[0])(nx * c + ny * s, -nx * s + ny * c, theta, queue.steps[0].contact)

    @command("setObserver", Arg("name", Word(), default="stepobs"), help="The StepObserver that gives the feet.")
    def set_observer(self, name: str = "stepobs") -> None:
        self.observer = linked(self.pool, name, "StepObserver", f"{self.name}.setObserver")  # type: ignore[assignment]

    @command("thisIsZero", Arg("what", Word()), help="record: the hands' frames now are the zero; "
             "disp_left / disp_right: show them.")
    def this_is_zero(self, what: str) -> str | None:
        if what == "record":
            t = self.pool.time
            self.rf_ref0 = np.array(self.posrefright.refresh(t), dtype=float)
            self.lf_ref0 = np.array(self.posrefleft.refresh(t), dtype=float)
            return None
        if what == "disp_left":
            return f"zero_left = {self.lf_ref0.tolist()}"
        if what == "disp_right":
            return f"zero_right = {self.rf_ref0.tolist()}"
        raise ArgError(f"{self.name}.thisIsZero: expected record, disp_left or disp_right, got '{what}'")

    def forget(self, other: Entity) -> None:
        super().forget(other)
        if other is self.observer:
            self.observer = None

    def graph_links(self) -> list[tuple[Entity, str]]:
        return [(self.observer, "observer")] if self.observer is not None else []
