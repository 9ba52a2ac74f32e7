"""`WhichFootUpper` (sot-pattern-generator): which foot is the support (the lower one), with a hysteresis.

whichFoot = the index of the support foot (left 0, right 1 by default: `index left|right [n]`): the last
one stays until the other is lower by more than `trigger` (5e-4 m) in the waist frame; worldMlfoot /
worldMrfoot = [worldRsensor · waistRsensorᵀ, 0] · waistMfoot, the feet seen from a waist turned as the IMU
says. waistRsensor defaults to the rotation of waistMsensor (waistRsensorOUT), as in 2010.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ...errors import ArgError
from ...graph import Arg, Entity, command, types
from ...graph.commands import Word

if TYPE_CHECKING:
    from ...graph.pool import Pool


class WhichFootUpper(Entity):
    """The support foot from the feet heights in the waist frame; the feet turned by the IMU."""

    class_name = "WhichFootUpper"
    doc = "whichFoot (the support foot: left 0, right 1), worldMlfoot, worldMrfoot; index, trigger"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.index = {"left": 0, "right": 1}
        self.threshold = 5e-4
        self.last = "left"
        self.waistMsensor = self.add_input("waistMsensor", types.HOMO, default=np.eye(4),
                                           doc="the IMU in the waist frame (4x4); default identity")
        self.waistRsensorOUT = self.add_output("waistRsensorOUT", types.MATRIX,
                                               lambda t: self.waistMsensor(t)[:3, :3].copy(), (self.waistMsensor,),
                                               doc="the rotation of waistMsensor")
        self.waistRsensor = self.add_input("waistRsensor", types.MATRIX, doc="the IMU in the waist (3x3)")
        self.waistRsensor.plug(self.waistRsensorOUT)
        self.worldRsensor = self.add_input("worldRsensor", types.MATRIX, doc="the IMU's attitude (3x3)")
        self.waistMlfoot = self.add_input("waistMlfoot", types.HOMO, doc="the left foot in the waist frame")
        self.waistMrfoot = self.add_input("waistMrfoot", types.HOMO, doc="the right foot in the waist frame")
        rot = (self.waistRsensor, self.worldRsensor)
        self.add_output("worldMlfoot", types.HOMO, lambda t: self._world(t, self.waistMlfoot), (self.waistMlfoot, *rot),
                        doc="the left foot seen from the waist turned as the IMU says")
        self.add_output("worldMrfoot", types.HOMO, lambda t: self._world(t, self.waistMrfoot), (self.waistMrfoot, *rot),
                        doc="the right foot seen from the waist turned as the IMU says")
        self.add_output("whichFoot", types.INT, self._which, (self.waistMlfoot, self.waistMrfoot),
                        doc="the support foot's index (left 0, right 1 by default)")

    def _world(self, t: int, foot) -> np.ndarray:  # noqa: ANN001 - an input
        w = np.eye(4)
        w[:3, :3] = self.worldRsensor(t) @ self.waistRsensor(t).T
        return w @ foot(t)

    def _which(self, t: int) -> int:
        left = float(self.waistMlfoot(t)[2, 3])
        right = float(self.waistMrfoot(t)[2, 3])
        if self.last == "right":
            if not right - self.threshold < left:
                self.last = "left"
        elif not left - self.threshold < right:
            self.last = "right"
        return self.index[self.last]

    @command("index", Arg("foot", Word()), Arg("value", Word(), default=None),
             help="index left|right [n]: the number whichFoot gives for a foot; without n, show it.")
    def index_cmd(self, foot: str, value: str | None = None) -> str | None:
        if foot not in self.index:
            raise ArgError(f"{self.name}.index: usage is index {{left|right}} [<value>], got '{foot}'")
        if value is None:
            return f"index = {self.index[foot]}"
        try:
            self.index[foot] = int(value)
        except ValueError:
            raise ArgError(f"{self.name}.index: expected an integer, got '{value}'") from None
        self.invalidate()
        return None

    @command("trigger", Arg("value", Word(), default=None),
             help="The height difference that switches the support foot (m). No argument: show it.")
    def trigger_cmd(self, value: str | None = None) -> str | None:
        if value is None:
            return f"trigger = {self.threshold:g}"
        try:
            self.threshold = float(value)
        except ValueError:
            raise ArgError(f"{self.name}.trigger: expected a number, got '{value}'") from None
        return None
