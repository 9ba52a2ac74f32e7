"""What 2010 scripts asked of HRP-2 and OpenHRP that a simulation has no use for, accepted with one located
note per command ("HRP-2 hardware: ignored in simulation"), never silently.

`RobotHardware` is mixed into the robot entities (RobotSimu, Device): the commands `withPseudoTorque` and
`withPreviousControl`, and the signals `ptorque` (joint torques: MuJoCo's actuator torques on the simulated
robot, zeros on the kinematic one), `motorcontrol` (what is sent to the motors: the state, the joint targets)
and `zmppreviouscontroller` (the ZMP of HRP-2's own stabiliser, which a simulation does not run: zeros).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Bool, Choice, Text, Word
from ..graph.names_2010 import HARDWARE_NOTE
from ..language.numbers import parse_bool

if TYPE_CHECKING:
    from ..graph.pool import Pool

NOTE = HARDWARE_NOTE  # (graph/names_2010.py)

#: The force/torque sensors of OpenHRP's `withForces SENSOR ON`, in its numbering (0 to 3).
FORCE_SENSORS = ("forceRLEG", "forceLLEG", "forceRARM", "forceLARM")


_ZERO3 = np.zeros(3)
_ZERO3.flags.writeable = False

def hardware_note(pool: Pool, what: str) -> None:
    """Print `file:line:col: note: HRP-2 hardware: ignored in simulation (what)` at the command being run."""
    pool.session.note(f"{NOTE} ({what})")


class RobotHardware(Entity):
    """HRP-2's extra device signals and switches (mixed into the robot entities)."""

    def add_hardware_signals(self) -> None:
        """The signals of OpenHRP's SoT plugin; called by the robot once its `state` exists."""
        state = self.signals["state"]
        self.ptorque = self.add_output("ptorque", types.VECTOR, self._ptorque, (state,),
                                       doc="joint torques as measured (zeros where the robot measures none)")
        self.motorcontrol = self.add_output("motorcontrol", types.VECTOR, self._motorcontrol, (state,),
                                            doc="what the motors are sent: the joint targets (the state "
                                                "without its free-flyer)")
        self.zmppreviouscontroller = self.add_output(
            "zmppreviouscontroller", types.VECTOR, self._zmp_previous, (state,),
            doc="the ZMP of the previous controller: zeros on the Device (HRP-2's own stabiliser does not run), "
                "the zmp input of the previous tick on the kinematic robot")
        self.previouscontrol = self.add_output("previouscontrol", types.VECTOR, lambda t: state.value, (state,),
                                               doc="the previous controller's joint command: the state (none runs)")
        self.with_pseudo_torque = False
        self.with_previous_control = False
        self.with_forces = dict.fromkeys(FORCE_SENSORS, True)  # withForces: what an old script asked for

    def _zmp_previous(self, t: int) -> np.ndarray:
        """zmppreviouscontroller: no previous controller runs in simulation (a robot that keeps its ZMP
        input, the kinematic one, overrides this)."""
        return _ZERO3

    def _motorcontrol(self, t: int) -> np.ndarray:
        s = self.signals["state"].value
        robot = getattr(self, "robot", None)
        return s[6:].copy() if robot is not None and s.shape[0] == robot.nv else s.copy()

    def _ptorque(self, t: int) -> np.ndarray:
        """The actuators' joint torques of a simulated robot (MuJoCo's qfrc_actuator, in the tangent layout of
        the state: the free-flyer's six entries are 0, nothing actuates it); zeros on the kinematic robot."""
        sim = getattr(self, "sim", None)
        data, mj = getattr(sim, "data", None), getattr(sim, "mj", None)
        n = self.signals["state"].value.shape[0]
        index = getattr(mj, "dof_index", None)
        if data is None or index is None or len(index) != n:
            return np.zeros(n)
        tau = np.take(data.qfrc_actuator, index)
        tau[:6] = 0.0
        return tau

    @command("pause", help="Stop the background loop (OpenHRP's pause; the same as stop).")
    def pause(self) -> None:
        self.commands()["stop"].fn(self)

    @command("withPseudoTorque", Arg("on", Bool(), default=None),
             help="HRP-2: publish the motors' pseudo-torques (a note: ptorque is always there); no argument: show.")
    def with_pseudo_torque_cmd(self, on: bool | None = None) -> str | None:
        if on is None:
            return f"withPseudoTorque = {int(self.with_pseudo_torque)}"
        self.with_pseudo_torque = on
        hardware_note(self.pool, f"{self.name}.withPseudoTorque: ptorque is always published")
        return None

    @command("withPreviousControl", Arg("on", Bool(), default=None),
             help="HRP-2: publish the previous controller's command (a note: none runs here); no argument: show.")
    def with_previous_control_cmd(self, on: bool | None = None) -> str | None:
        if on is None:
            return f"withPreviousControl = {int(self.with_previous_control)}"
        self.with_previous_control = on
        hardware_note(self.pool, f"{self.name}.withPreviousControl: no previous controller runs in simulation")
        return None

    @command("withForces", Arg("sensor", Word(), default="true",
                               help="on/off for every sensor, or a sensor's number (0 forceRLEG, 1 forceLLEG, "
                                    "2 forceRARM, 3 forceLARM)"),
             Arg("on", Bool(), default=None, help="with a sensor's number: on or off"),
             help="For old scripts (`withForces 1`, `withForces 2 1`): the force/torque signals are always "
                  "published (measured on the Device, zero on the kinematic robot); this records which ones the "
                  "script asked for.")
    def set_with_forces(self, sensor: str = "true", on: bool | None = None) -> None:
        if on is None:
            self.with_forces = dict.fromkeys(FORCE_SENSORS, parse_bool(sensor))
            return
        if sensor not in ("0", "1", "2", "3"):
            raise ArgError(f"{self.name}.withForces: the sensor is 0 (forceRLEG), 1 (forceLLEG), 2 (forceRARM) "
                           f"or 3 (forceLARM), got '{sensor}'")
        self.with_forces[FORCE_SENSORS[int(sensor)]] = on

    @command("reinit", Arg("args", Text(), rest=True, default=()),
             help="HRP-2: take the current position again from the motor command or the sensors (a note).")
    def reinit(self, args: list[str]) -> None:
        hardware_note(self.pool, f"{self.name}.reinit: the state is the simulation's, there is no motor command to "
                                 f"read back")

    @command("refstate", Arg("source", Choice("rs", "mc"), default=None),
             help="HRP-2: the state from the sensors (rs) or the motor command (mc) (a note); no argument: show.")
    def refstate(self, source: str | None = None) -> str | None:
        if source is None:
            return "reference state rs"
        hardware_note(self.pool, f"{self.name}.refstate {source}: the simulated robot's state is both")
        return None
