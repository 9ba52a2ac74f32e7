"""`StepQueue` (sot-pattern-generator): the next footprints, and a change asked for the first of them.

Four footprints (x, y, θ in degrees, relative as in `:stepseq`, and the foot that lands); `startSequence`
refills it with the start of an on-line walk: the support triple (0, −y0/2, 0) then three steps in place
(0, ±y0, 0), y0 the feet spacing (`yZeroStep`, 0.19 on HRP-2, the robot's own by default); `pushStep`
appends one and drops the oldest, on the other foot than the last.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ...errors import ArgError
from ...graph import Arg, Entity, command
from ...graph.commands import Double
from ...robots.dynamic import robot_of

if TYPE_CHECKING:
    from ...graph.pool import Pool

LEFT, RIGHT = "LF", "RF"


@dataclass
class FootPrint:
    x: float
    y: float
    theta: float
    contact: str  # the foot that lands: LF or RF


def feet_spacing(pool: Pool) -> float:
    """The distance between the soles in the robot's reference posture."""
    robot = robot_of(pool)
    m = robot.model
    d = m.createData()
    pin.framesForwardKinematics(m, d, np.asarray(robot.reference_q))
    lp = d.oMf[robot.joint_id("left_foot")].translation
    rp = d.oMf[robot.joint_id("right_foot")].translation
    return float(np.hypot(*(lp - rp)[:2]))


class StepQueue(Entity):
    """The four next footprints of an on-line walk (sot-pattern-generator's StepQueue)."""

    class_name = "StepQueue"
    doc = "the next footprints of an on-line walk: startSequence, pushStep x y th, changeFirstStep, yZeroStep"
    QUEUE_SIZE = 4

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.zero_step = round(feet_spacing(pool), 4)
        self.steps: list[FootPrint] = []
        self.first_change: FootPrint | None = None
        self.start_sequence()

    def start_sequence(self) -> None:
        y0 = self.zero_step
        self.steps = [FootPrint(0.0, -y0 / 2, 0.0, RIGHT), FootPrint(0.0, y0, 0.0, LEFT),
                      FootPrint(0.0, -y0, 0.0, RIGHT), FootPrint(0.0, y0, 0.0, LEFT)]
        self.first_change = None

    def push_step(self, x: float, y: float, theta: float) -> FootPrint:
        contact = RIGHT if self.steps[-1].contact == LEFT else LEFT
        fp = FootPrint(x, y, theta, contact)
        self.steps.append(fp)
        self.steps.pop(0)
        self.first_change = None
        return fp

    @command("startSequence", help="Refill with the start of an on-line walk (support triple, three steps in place).")
    def _start(self) -> None:
        self.start_sequence()

    @command("pushStep", Arg("x", Double()), Arg("y", Double()), Arg("theta", Double(), default=0.0),
             help="Append a footprint (on the other foot than the last) and drop the oldest.")
    def _push(self, x: float, y: float, theta: float = 0.0) -> None:
        self.push_step(x, y, theta)

    @command("changeFirstStep", Arg("x", Double()), Arg("y", Double()), Arg("theta", Double(), default=0.0),
             help="Ask that the first footprint become (x, y, theta).")
    def _change(self, x: float, y: float, theta: float = 0.0) -> None:
        self.first_change = FootPrint(x, y, theta, self.steps[0].contact)

    @command("yZeroStep", Arg("y", Double(), default=None),
             help="The feet spacing of the steps in place (m). No argument: show it.")
    def _y_zero(self, y: float | None = None) -> str | None:
        if y is None:
            return f"yzero = {self.zero_step:g}"
        if not y > 0:
            raise ArgError(f"{self.name}.yZeroStep: expected a spacing > 0 m, got {y:g}")
        self.zero_step = y
        return None

    def display(self) -> str:
        lines = [f"StepQueue <{self.name}>:"]
        for i, fp in enumerate(self.steps):
            lines.append(f"step {i}: {fp.contact}, ({fp.x:g} {fp.y:g} {fp.theta:g})")
        if self.first_change is not None:
            c = self.first_change
            lines.append(f"first step changed to ({c.x:g} {c.y:g} {c.theta:g})")
        return "\n".join(lines)
