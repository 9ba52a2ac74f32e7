"""The commands of sot-dynamic's 2010 `Dynamic` (DynamicHrp2) that sotshell's Dynamic takes as well.

    dyn.setComputeCom 1              # and setComputeZmp, setComputeVelocity, setComputeAcceleration,
                                     # setComputeAccelerationCoM, setComputeMomentum, setComputeBackwardDynamics:
                                     # the same as setProperty ComputeXxx true|false
    dyn.createAcceleration accrh 22  # signal accrh: the spatial acceleration of a joint (local frame, 6)
    dyn.parse / dyn.setFiles ...     # HRP-2's model files: a note, the model is the robot file's
    set dyn.gearRatio [36](...)      # motor data (gearRatio, inertiaRotor): a note, the simulation has no rotor;
    dyn.inertiaReal                  # but the inertia they imply is computed: A(q) + diag(gearRatio² inertiaRotor)
    dyn.debugInertia ...             # HRP-2 debugging of the rotor inertias: a note
    plug ffdot.out dyn.ffvelocity    # the free-flyer's velocity / acceleration (6), over velocity[:6] /
    plug ffddot.out dyn.ffacceleration  # acceleration[:6] as ffposition is over position[:6]

Mixed into `Dynamic` (dynamic.py), which owns the model, the data and the kinematics pass used here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Int, Text, Word
from ..graph.signal import Input
from .hardware import hardware_note

if TYPE_CHECKING:
    from ..graph.pool import Pool  # noqa: F401

_EMPTY = np.zeros(0)
_EMPTY.flags.writeable = False


def _flag(value: int) -> bool:
    return value != 0


class Dynamic2010(Entity):
    """setCompute*, createAcceleration and the HRP-2 model commands of the 2010 Dynamic."""

    def add_2010_signals(self) -> None:
        """gearRatio and inertiaRotor, the motor data 2010 scripts set (a note when they do)."""
        for name, what in (("gearRatio", "the motors' gear ratios"), ("inertiaRotor", "the rotors' inertias")):
            sig = self.add_input(name, types.VECTOR, default=_EMPTY, doc=f"{what} (HRP-2: ignored in simulation)")
            sig.on_change = self._motor_data_set
        ffv = self.add_input("ffvelocity", types.VECTOR, default=_EMPTY, validator=self._check_ff6,
                             doc="free-flyer velocity (6, linear and angular in the base frame), over velocity[:6]")
        ffa = self.add_input("ffacceleration", types.VECTOR, default=_EMPTY, validator=self._check_ff6,
                             doc="free-flyer acceleration (6), over acceleration[:6]")
        self._ffv, self._ffa = ffv, ffa
        for o in (self.zmp, self.torques, self.momenta):
            o.set_deps((*o.deps, ffv, ffa))
        self._va_joints = self._va  # the class's: velocity and acceleration as given
        self._va = self._va_2010  # type: ignore[method-assign]
        self._vbuf = np.zeros(self.nv)
        self._abuf = np.zeros(self.nv)
        g, ir = self.signals["gearRatio"], self.signals["inertiaRotor"]
        self.inertiaReal = self.add_output("inertiaReal", types.MATRIX, self._inertia_real, (self.inertia, g, ir),
                                           doc="inertia + diag(gearRatio^2 inertiaRotor): with the rotors")

    def _inertia_real(self, t: int) -> np.ndarray:
        """A(q) + diag(r² I_rotor) (a rotor of inertia I_rotor behind a gear of ratio r adds r² I_rotor to its
        joint's diagonal); vectors of size nv, or nv − 6 (the joints only); none set: A(q)."""
        a = np.array(self.inertia.value)
        g, ir = self.signals["gearRatio"].value, self.signals["inertiaRotor"].value
        if g.size == 0 or ir.size == 0:
            return a
        nv = a.shape[0]
        if g.shape != ir.shape or g.shape[0] not in (nv, nv - 6):
            raise ArgError(f"{self.name}: gearRatio ({g.shape[0]}) and inertiaRotor ({ir.shape[0]}) must both have "
                           f"size {nv} (every dof) or {nv - 6} (the joints) to make inertiaReal")
        off = nv - g.shape[0]
        a[np.arange(off, nv), np.arange(off, nv)] += g * g * ir
        return a

    def _check_ff6(self, v: np.ndarray) -> np.ndarray:
        if v.size not in (0, 6):
            raise ArgError(f"a free-flyer velocity or acceleration has 6 entries, got {v.size}")
        return v

    def _va_2010(self, t: int, accel: bool) -> tuple[np.ndarray, np.ndarray]:
        """velocity and acceleration with ffvelocity / ffacceleration, when given, as their first six entries."""
        v, a = self._va_joints(t, accel)
        ffv = self._ffv(t)
        ffa = self._ffa(t) if accel else _EMPTY
        if ffv.size not in (0, 6) or ffa.size not in (0, 6):  # a plugged value is not checked on its way in
            self._check_ff6(ffv if ffv.size not in (0, 6) else ffa)
        if ffv.size:
            self._vbuf[:] = v
            self._vbuf[:6] = ffv
            v = self._vbuf
        if ffa.size:
            self._abuf[:] = a
            self._abuf[:6] = ffa
            a = self._abuf
        return v, a

    def _motor_data_set(self, sig: Input) -> None:
        hardware_note(self.pool, f"{sig.fullname}: the simulated joints have no motor model")

    def _set_compute(self, prop: str, on: int) -> None:
        self.commands()["setProperty"].fn(self, prop, _flag(on))

    @command("setComputeCom", Arg("on", Int()), help="1: compute com/Jcom; 0: keep their last value.")
    def set_compute_com(self, on: int) -> None:
        self._set_compute("ComputeCoM", on)

    @command("setComputeZmp", Arg("on", Int()), help="Accepted (zmp is computed when read).")
    def set_compute_zmp(self, on: int) -> None:
        self._set_compute("ComputeZMP", on)

    @command("setComputeVelocity", Arg("on", Int()), help="Accepted (computed when read).")
    def set_compute_velocity(self, on: int) -> None:
        self._set_compute("ComputeVelocity", on)

    @command("setComputeAcceleration", Arg("on", Int()), help="Accepted (computed when read).")
    def set_compute_acceleration(self, on: int) -> None:
        self._set_compute("ComputeAcceleration", on)

    @command("setComputeAccelerationCoM", Arg("on", Int()), help="Accepted (computed when read).")
    def set_compute_acceleration_com(self, on: int) -> None:
        self._set_compute("ComputeAccelerationCoM", on)

    @command("setComputeMomentum", Arg("on", Int()), help="Accepted (momenta is computed when read).")
    def set_compute_momentum(self, on: int) -> None:
        self._set_compute("ComputeMomentum", on)

    @command("setComputeBackwardDynamics", Arg("on", Int()), help="Accepted (torques are computed when read).")
    def set_compute_backward_dynamics(self, on: int) -> None:
        self._set_compute("ComputeBackwardDynamics", on)

    @command("createAcceleration", Arg("name", Word()),
             Arg("joint", Word(), help="rank (free-flyer 0) or joint/frame name"),
             help="Signal NAME: the spatial acceleration (linear, angular; local frame) of a joint from q, v, a.")
    def create_acceleration(self, name: str, joint: str) -> None:
        fid = self._frame(joint)
        self._free(name)
        model, data = self.model, self._ddata

        def acc(t: int) -> np.ndarray:
            v, a = self._va(t, True)
            pin.forwardKinematics(model, data, self._q, v, a)
            return pin.getFrameAcceleration(model, data, fid, pin.LOCAL).vector

        self.add_output(name, types.VECTOR, acc, (self.kinematics, self.velocity, self.acceleration,
                                                  self.signals["ffvelocity"], self.signals["ffacceleration"]),
                        doc=f"spatial acceleration of {self.robot.frame_name(fid)} (local frame, 6)")
        self.op_points[name] = (fid, (name,))

    @command("debugInertia", Arg("args", Text(), rest=True, default=()),
             help="HRP-2: a debugging print of the rotor inertias (a note: see inertiaReal).")
    def debug_inertia(self, args: list[str]) -> None:
        hardware_note(self.pool, f"{self.name}.debugInertia: inertiaReal holds the inertia with the rotors")

    @command("parse", help="HRP-2: read the VRML model files (a note: the model is the robot file's).")
    def parse(self) -> None:
        hardware_note(self.pool, f"{self.name}.parse: the model is {self.robot.name}'s, loaded from its robot file")

    @command("setFiles", Arg("files", Text(), rest=True, default=()),
             help="HRP-2: the VRML and XML model files (a note: the model is the robot file's).")
    def set_files(self, files: list[str]) -> None:
        hardware_note(self.pool, f"{self.name}.setFiles: the model is {self.robot.name}'s, loaded from its robot file")
