"""`PatternGenerator` (`pg`, paper III-B.8): walking references for the stack of tasks.

    new PatternGenerator pg
    plug dyn.lleg pg.leftfootcurrent     # optional: initState reads the robot from these three,
    plug dyn.rleg pg.rightfootcurrent    # otherwise from the robot's reference posture
    plug dyn.com pg.comcurrent
    pg.parsecmd :singlesupporttime 0.8
    pg.initState
    pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.0 0.17 0.0

It wraps the ZMP preview-control engine of :mod:`sotshell.walking` and advances it one control period
per new graph time (every output is recomputed once per tick; a gap in time is caught up step by step, so
the references are always those of the current time). Feet references are the sole frames; velocities are
given in the frame that a `FeaturePoint6d` desired feature's `errordotIN` expects (the reference frame's own
axes, Pinocchio LOCAL), so that the feet tasks feed them forward.

`:stepseq` follows jrl-walkgen (see :mod:`sotshell.walking.footsteps` and `pg.help parsecmd`).
`legsref` (the paper's articular mode, for `taskLegs`) is a full state vector: the leg joints solved by a
per-leg Newton IK from the feet references relative to a waist placed so that the whole-body CoM (upper body
at the posture of `initState`) is on the CoM reference, the free-flyer at that waist pose.

After each tick the entity records the walk (the device calls `after_tick`): plug the measured robot in
(`plug OpenHRP.robotState pg.measuredstate`, `plug OpenHRP.zmp pg.zmpmeasured`) and `summary()` reports the
steps, the distance, the stance feet's slip, the ZMP and CoM tracking errors and whether the robot fell.

**Step adjustment** (:mod:`sotshell.walking.step_adjustment`): plug the measured DCM's offset from the plan
(`plug stab.dcmerror pg.dcmerror`; a stopped stabilizer gives zeros) and, after each tick of a single
support, the foot in the air is sent where the DCM will be when it lands (a push, a slip), within the step
limits; an offset toward the stance side lands it early and moves the stance foot's next step outward (no
crossing). The law's gains are the robot's `[step_adjustment]` table; `pg.stepAdjustment off` turns it off
(on by default); `--summary` counts the adjusted steps. With an external force plugged (`plug
pushobserver.force pg.externalforce`, an `ExternalForceObserver`), a lift-off waits while the robot is pushed
toward its next stance foot (`held_lift_off`: the robot's `hold_force`; `--summary` counts the held lift-offs).

The entity is composed of parts, each in its module: the engine (:mod:`..generator`), the `parsecmd`
sub-commands (:mod:`.commands`), the frames of the outputs (:mod:`.frames`), the legs' IK (:mod:`.legs`), the
step adjustment's state (:mod:`.adjust`) and the record of the walk (:mod:`.record`). The 2010 signals and
commands (sot-pattern-generator's) are declared here with the others.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ...errors import ArgError, SotError, did_you_mean
from ...graph import Arg, Entity, command, types
from ...graph.checks import check_size
from ...graph.commands import Bool, Choice, CommandSpec, Double, Text, Word
from ...graph.signal import Input
from ...language import literals as lit
from ...robots.dynamic import robot_of
from ..generator import WalkingPatternGenerator
from ..parameters import PARAMETERS
from ..step_adjustment import GAIN_NAMES, StepAdjustmentGains
from .adjust import StepAdjuster
from .commands import PARSECMD, SIGNAL_ALIASES
from .frames import FRAMES, Frames, homo_dot
from .legs import LegsIK
from .record import WalkRecorder

if TYPE_CHECKING:
    from ...graph.pool import Pool
    from ...language.parser import Token

__all__ = ["PatternGenerator"]


class PatternGenerator(Entity):
    """Footsteps -> CoM, ZMP and feet references by ZMP preview control (Kajita 2003), one step per tick."""

    class_name = "PatternGenerator"
    doc = ("walking references from footsteps (ZMP preview control): comref, zmpref, leftfootref, "
           "rightfootref, their velocities, waistattitude, inprocess, legsref; pg.parsecmd :stepseq ...")

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.robot = robot_of(pool)
        desc = self.robot.description
        # Step limits from the robot's description: its longest step from side by side ([walking]
        # max_step_length; without it the engine's default); the feet keep a centimetre between their soles.
        # one engine step per tick, at the session's control period: read again when the generator ticks
        # (`_sync_period`), so that a robot made, or its timestep set, after the generator is followed
        walk = {k: v for k, v in desc.walking if (k in PARAMETERS and k != "com_height") or k == "velocity_start_hold"}
        self.engine = WalkingPatternGenerator(pool.session.control_period, **walk,
                                              min_foot_distance=round(desc.feet.sole_size[1] + 0.01, 3))
        self._legs = LegsIK(self.robot)
        self._mdata = self.robot.model.createData()
        self._t = pool.time
        self._recorder = WalkRecorder(self.robot, self._legs.fids)

        self.leftfootcurrent = self.add_input("leftfootcurrent", types.HOMO,
                                              doc="the left sole now (e.g. dyn.lleg), read by initState")
        self.rightfootcurrent = self.add_input("rightfootcurrent", types.HOMO,
                                               doc="the right sole now (e.g. dyn.rleg), read by initState")
        self.comcurrent = self.add_input("comcurrent", types.VECTOR, doc="the CoM now (dyn.com), read by initState")
        self.legscom = self.add_input("legscom", types.VECTOR, default=np.zeros(0),
                                      doc="CoM the legsref IK puts the waist on (e.g. a stabilizer's); default comref")
        self.measuredstate = self.add_input("measuredstate", types.VECTOR, default=np.zeros(0),
                                            doc="the measured robot (OpenHRP.robotState), for the walk summary")
        self.zmpmeasured = self.add_input("zmpmeasured", types.VECTOR, default=np.zeros(0),
                                          doc="the measured ZMP (OpenHRP.zmp), for the walk summary")
        self.velocitydes = self.add_input("velocitydes", types.VECTOR, default=np.zeros(0),
                                          doc="vx vy w (robot frame): plugged, it drives :setVelReference "
                                              "(a change of 0.01 applied at most once a step; below 0.02: 0)")
        self._vel_applied = (0.0, 0.0, 0.0)
        self._vel_tick = -(10**9)
        self._vel_warned = False
        self.dcmerror = self.add_input("dcmerror", types.VECTOR, default=np.zeros(0),
                                       doc="the measured DCM's offset from the plan's, world x y (stab.dcmerror): "
                                           "plugged, the step adjustment moves the footstep in the air")
        self.externalforce = self.add_input("externalforce", types.VECTOR, default=np.zeros(0),
                                            doc="the external force on the robot, world (an ExternalForceObserver's "
                                                "force): plugged, a lift-off waits while the robot is pushed toward "
                                                "its next stance foot (the robot's hold_force)")
        self._adjuster = StepAdjuster(StepAdjustmentGains(**dict(desc.step_adjustment)))
        self.adjust_on = True

        e = self.engine

        def out(name: str, stype: types.SignalType, fn: Any, doc: str) -> None:
            self.add_output(name, stype, fn, always=True, doc=doc)

        out("comref", types.VECTOR, lambda t: self._framed_point(t, e.com),
            "CoM reference (world; see FrameReference)")
        out("comrefvel", types.VECTOR, lambda t: self._at(t, e.com_vel), "its velocity (world)")
        out("comrefacc", types.VECTOR, lambda t: self._at(t, e.com_acc), "its acceleration (world)")
        out("zmpref", types.VECTOR, self._zmp_out,
            "ZMP reference on the ground (world; see FrameReference, :SetZMPFrame local: the waist frame)")
        out("leftfootref", types.HOMO, lambda t: self._framed_pose(t, e.left_foot),
            "left sole reference (4x4, world; see FrameReference)")
        out("rightfootref", types.HOMO, lambda t: self._framed_pose(t, e.right_foot),
            "right sole reference (4x4, world; see FrameReference)")
        out("leftfootrefvel", types.VECTOR, lambda t: self._local_twist(t, e.left_foot, e.left_foot_vel),
            "its twist (linear, angular) in its own axes: a FeaturePoint6d desired errordotIN")
        out("rightfootrefvel", types.VECTOR, lambda t: self._local_twist(t, e.right_foot, e.right_foot_vel),
            "its twist (linear, angular) in its own axes: a FeaturePoint6d desired errordotIN")
        out("leftfootrefvelworld", types.VECTOR, lambda t: self._at(t, e.left_foot_vel),
            "the left sole's velocity in world axes (LOCAL_WORLD_ALIGNED)")
        out("rightfootrefvelworld", types.VECTOR, lambda t: self._at(t, e.right_foot_vel),
            "the right sole's velocity in world axes (LOCAL_WORLD_ALIGNED)")
        out("waistattitude", types.VECTOR, self._waist_rpy, "waist orientation reference, roll pitch yaw (rad)")
        out("waistattitudematrix", types.HOMO, self._waist_homo,
            "the same as a 4x4 (rotation only, no translation): the desired pose of a waist rotation task")
        out("inprocess", types.INT, lambda t: self._int(t, "in_process"), "1 while walking, else 0")
        out("contactphase", types.INT, lambda t: self._int(t, "contact_phase"),
            "0 double support, 1 left support (right foot in the air), -1 right support")
        self.add_output("legsref", types.VECTOR, self._legs_ref, (self.legscom,), always=True,
                        doc="articular mode: the state with the legs solved from the feet references (taskLegs)")
        # -- the 2010 state, inputs and outputs
        self.frames = Frames()
        self.files: dict[str, str] = {}
        self.model_built = False
        self.zmp_algorithm = "Kajita"
        self.step_stack: list[tuple[float, float, float]] = []
        self.last_support = 1
        self.online = False
        self.init_by_real_state = True
        self._support = 1
        nv = self.robot.nv
        self.position = self.add_input("position", types.VECTOR, default=np.zeros(0),
                                       doc="the robot's state (OpenHRP.state): initState starts from it")
        self.motorcontrol = self.add_input("motorcontrol", types.VECTOR, default=np.zeros(0),
                                           doc="the joints commanded now (OpenHRP.previousState or a joint "
                                               "vector): walkingerrorposition is measured from them")
        self.zmppreviouscontroller = self.add_input(
            "zmppreviouscontroller", types.VECTOR, default=np.zeros(3),
            doc="2010: the ZMP of the previous controller; the ZMP reference starts at the CoM as in 2010")

        def out(name: str, stype: types.SignalType, fn: Any, doc: str) -> None:
            self.add_output(name, stype, fn, always=True, doc=doc)

        out("SupportFoot", types.INT, self._support_foot,
            "1 the left foot supports (or will: the ZMP moves onto it), 0 the right one (kept in double support)")
        out("dotleftfootref", types.HOMO, lambda t: self._dot(t, e.left_foot, e.left_foot_vel),
            "d/dt of leftfootref: [[w x R, v], [0 0 0 1]] (world axes)")
        out("dotrightfootref", types.HOMO, lambda t: self._dot(t, e.right_foot, e.right_foot_vel),
            "d/dt of rightfootref: [[w x R, v], [0 0 0 1]] (world axes)")
        self._init_feet = [np.array(e.left_foot), np.array(e.right_foot)]
        self._init_com = np.array(e.com)
        self._init_waist = np.eye(4)
        self.add_output("initleftfootref", types.HOMO, lambda t: self._framed_pose(t, self._init_feet[0]),
                        doc="the left sole at initState")
        self.add_output("initrightfootref", types.HOMO, lambda t: self._framed_pose(t, self._init_feet[1]),
                        doc="the right sole at initState")
        self.add_output("initcomref", types.VECTOR, lambda t: self._init_com.copy(), doc="the CoM at initState")
        self.add_output("initzmpref", types.VECTOR, lambda t: np.array([*self._init_com[:2], 0.0]),
                        doc="the ZMP at initState (the CoM's projection)")
        self.add_output("walkingerrorposition", types.VECTOR, self._walking_error,
                        (self.motorcontrol, self.position), always=True,
                        doc=f"(legsref joints - motorcontrol) / dt: the joint velocity to the walking posture "
                            f"({nv - 6})")
        out("flyingfootref", types.HOMO, self._flying_foot,
            "the foot in the air (in double support: the one that moves next), as leftfootref")
        out("waistposition", types.VECTOR, lambda t: self._framed_pose(t, self._waist(t))[:3, 3].copy(),
            "the waist position in the FrameReference frame")
        self.add_output("initwaistposref", types.VECTOR, lambda t: self._init_waist[:3, 3].copy(),
                        doc="the waist position at initState")
        self.add_output("initwaistattref", types.VECTOR,
                        lambda t: np.asarray(pin.rpy.matrixToRpy(self._init_waist[:3, :3]), dtype=float),
                        doc="the waist attitude at initState (roll, pitch, yaw)")
        out("waistattitudeabsolute", types.VECTOR, self._waist_rpy,
            "the waist orientation in the world, roll pitch yaw (as waistattitude)")
        out("waistpositionabsolute", types.VECTOR, lambda t: self._waist(t)[:3, 3].copy(),
            "the waist position in the world (the legsref free-flyer)")

    # -- time ------------------------------------------------------------------------------------------------
    def advance(self, t: int) -> None:
        """Bring the engine to graph time t: one preview-control step per tick since the last one."""
        n = t - self._t
        if n <= 0:
            return
        self.sync_period()
        if self.velocitydes.source is not None or self.velocitydes.value.size:
            self._follow_velocity(t)
        step = self.engine.step
        for _ in range(n):
            step()
        self._t = t

    def sync_period(self) -> None:
        """Step at the session's control period (whichever robot set it, before or after this generator was
        made); a walk under way finishes at the period it was planned at, and the new one applies after it."""
        period = self.pool.session.control_period
        e = self.engine
        if period != e.dt and not e.in_process:
            e.set_period(period)

    def _at(self, t: int, value: np.ndarray) -> np.ndarray:
        self.advance(t)
        return value.copy()  # the engine updates in place; a reader may keep last tick's value

    def _int(self, t: int, attr: str) -> int:
        self.advance(t)
        return int(getattr(self.engine, attr))

    def _local_twist(self, t: int, pose: np.ndarray, vel: np.ndarray) -> np.ndarray:
        self.advance(t)
        r = pose[:3, :3]
        out = np.empty(6)
        out[:3] = r.T @ vel[:3]
        out[3:] = r.T @ vel[3:]
        return out

    def _waist_rpy(self, t: int) -> np.ndarray:
        self.advance(t)
        return np.asarray(pin.rpy.matrixToRpy(self.engine.waist_attitude), dtype=float)

    def _waist_homo(self, t: int) -> np.ndarray:
        self.advance(t)
        m = np.eye(4)
        m[:3, :3] = self.engine.waist_attitude
        return m

    def _legs_ref(self, t: int) -> np.ndarray:
        self.advance(t)
        e = self.engine
        com = self.legscom(t)
        if com.size == 0:
            com = e.com
        else:
            check_size(com, 3, f"{self.name}.legscom")
        return self._legs.solve(e.left_foot, e.right_foot, com, e.waist_attitude).copy()

    def _follow_velocity(self, t: int) -> None:
        """The velocity mode from the signal `velocitydes` (e.g. a hand's admittance velocity), below 0.02 taken
        as 0: the walk integrates it every tick (its steps follow that integral: the robot ends where the signal
        took it, see `WalkingPatternGenerator.set_velocity`); the steps are replanned at once when it moved by
        more than 0.01, at most once a step (as jrl-walkgen's on-line mode takes one reference per step), and
        at each touch-down otherwise."""
        v = self.velocitydes(t)
        if v.size == 0:
            return
        check_size(v, 3, f"{self.name}.velocitydes")
        want = tuple(0.0 if abs(x) < 0.02 else float(x) for x in v)
        e = self.engine
        period = float(e.get_parameter("single_support")) + float(e.get_parameter("double_support"))
        replan = (max(abs(a - b) for a, b in zip(want, self._vel_applied)) >= 0.01
                  and not (e.in_process and (t - self._vel_tick) * e.dt < period - 1e-9))
        was = e.in_process
        try:
            if replan:
                e.set_velocity(*want)
            else:
                e.track_velocity(*want)
        except ValueError as exc:
            if not self._vel_warned:
                self._vel_warned = True
                self.pool.warn(f"{self.name}.velocitydes: {exc}; the walk keeps its velocity")
            return
        if not replan:
            return
        self._vel_applied = want
        self._vel_tick = t
        if e.in_process and not was:
            self.walk_started()

    # -- commands ----------------------------------------------------------------------------------------------
    @command("parsecmd", subcommands=PARSECMD,
             help="A walking command: :stepseq x y th ..., :singlesupporttime s, ... (no argument: the list).")
    def parsecmd(self, spec: CommandSpec | None, args: list[Any], word: Token | None) -> str | None:
        if spec is None:
            return self.commands()["parsecmd"].describe(f"{self.name}.")
        self.advance(self.pool.time)
        try:
            return spec.fn(self, *args)
        except ValueError as exc:  # (ArgError included) what the command or the engine refuses, located
            raise SotError(f"{self.name}.parsecmd {spec.name}: {exc}", word.loc if word else None) from None

    @command("initState", help="Start from the robot now: feet and CoM from the plugged inputs, else the "
             "reference posture; the references become these values.")
    def init_state(self) -> None:
        t = self.pool.time
        self.advance(t)
        self.sync_period()
        if self.engine.in_process:
            raise ArgError(f"{self.name}.initState: the robot is walking; {self.name}.stop and wait for "
                           f"{self.name}.inprocess to be 0")
        ins = (self.leftfootcurrent, self.rightfootcurrent, self.comcurrent)
        plugged = [s.is_set for s in ins]
        # 2010: the feet and the CoM from the robot's state (`position`) when it is plugged; the feet from
        # leftfootcurrent/rightfootcurrent, the CoM from comcurrent (`com`) when those are
        real = self.init_by_real_state and self.position.is_set and self.position.refresh(t).size > 0
        if (plugged[0] != plugged[1]) or (plugged[0] and not plugged[2] and not real):
            missing = ", ".join(s.name for s, p in zip(ins, plugged, strict=True) if not p)
            raise ArgError(f"{self.name}.initState: plug all of leftfootcurrent, rightfootcurrent, comcurrent "
                           f"(or none, for the reference posture or the plugged position); missing: {missing}")
        q = np.array(self.robot.reference_q)
        if real:
            state = np.asarray(self.position.refresh(t), dtype=float)
            check_size(state, self.robot.nv, f"{self.name}.position")
            q = self.robot.state_to_q(state)
        m, d = self.robot.model, self._mdata
        pin.framesForwardKinematics(m, d, q)
        if plugged[0]:
            left, right = (np.asarray(s.refresh(t), dtype=float) for s in ins[:2])
        else:
            left = d.oMf[self.robot.joint_id("left_foot")].homogeneous.copy()
            right = d.oMf[self.robot.joint_id("right_foot")].homogeneous.copy()
        if plugged[2]:
            com = np.asarray(self.comcurrent.refresh(t), dtype=float)
            check_size(com, 3, f"{self.name}.comcurrent")
        else:
            com = pin.centerOfMass(m, d, q, False).copy()
        try:
            self.engine.init_state(left, right, com)
        except ValueError as exc:
            raise ArgError(f"{self.name}.initState: {exc}") from None
        self._legs.reset(q)
        self._t = t
        self.set_init_refs()
        for s in self.signals.values():
            if not s.is_input:
                s.invalidate()

    @command("stepAdjustment", Arg("on", Bool(), default=None),
             help="Step adjustment on the measured DCM (pg.dcmerror plugged): on (the default) or off; no "
                  "argument: show it and what it did.")
    def step_adjustment_cmd(self, on: bool | None = None) -> str | None:
        if on is None:
            r = self._recorder.rec
            g = self._adjuster.gains
            plugged = "plugged" if self.dcmerror.is_set else "not plugged: nothing is adjusted"
            return (f"stepAdjustment = {int(self.adjust_on)} (dcmerror {plugged}; "
                    f"threshold {g.threshold:g} m, gain {g.gain:g}, max shift {g.max_shift:g} m): "
                    f"{r.adjusted} steps adjusted, {r.early} landed early, largest shift {r.max_shift:.3f} m")
        self.adjust_on = on
        return None

    @command("stepAdjustmentGain", Arg("name", Choice(*GAIN_NAMES)), Arg("value", Double(), default=None),
             help="A gain of the step adjustment's law (the robot's [step_adjustment] table, robots/*.toml): "
                  "its value, or set it (from the next tick on; > 0, or 0 for the switches that are off by "
                  "default: forward_threshold, step_timing, double_support_threshold, hold_force, hold_dcm).")
    def step_adjustment_gain(self, name: str, value: float | None = None) -> str | None:
        """Why a command: a script or a test compares a gain's values on the same walk (``pg.stepAdjustmentGain
        hold_dcm 0`` before the steps; ``$name`` for a sweep's parameter) without a robot file of its own."""
        g = self._adjuster.gains
        if value is None:
            return f"{name} = {getattr(g, name):g}"
        switch = getattr(StepAdjustmentGains(), name) == 0.0  # (0: off, its default)
        if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not switch):
            want = ">= 0" if switch else "> 0"
            raise ArgError(f"{self.name}.stepAdjustmentGain {name}: expected a finite value {want}, got {value:g}")
        self._adjuster.gains = dataclasses.replace(g, **{name: value})
        return None

    @command("stop", help="Finish the steps under way, bring the feet side by side and stand.")
    def stop(self) -> None:
        self.advance(self.pool.time)
        self.engine.stop()

    @command("footsteps", help="The footsteps not landed yet: foot, x, y, yaw (deg), lift-off time from now.")
    def footsteps(self) -> str:
        self.advance(self.pool.time)
        steps = self.engine.planned_footsteps()
        if not steps:
            return "no footstep planned"
        return "\n".join(f"{s.foot:5} x={s.x:+.3f} y={s.y:+.3f} yaw={math.degrees(s.theta):+6.1f} "
                         f"lift-off in {s.start:.3f} s" for s in steps)

    @command("getParameters", help="The walking parameters now.")
    def get_parameters(self) -> str:
        return "\n".join(f"{k} = {v}" for k, v in self.engine.parameters.items())

    # -- the record of the walk --------------------------------------------------------------------------------
    def _measure(self, t: int) -> tuple[np.ndarray | None, np.ndarray | None, float | None]:
        """Measured CoM, feet positions (2, 3) and base height from `measuredstate`, if plugged."""
        s = self.measuredstate
        if not s.is_set:
            return None, None, None
        try:
            state = s(t)
        except ArgError:
            return None, None, None
        if state.shape != (self.robot.nv,):
            return None, None, None
        return self._recorder.measure(state)

    def _read(self, sig: Input, t: int) -> np.ndarray | None:
        """A plugged input's value at t, None when it is not plugged or cannot be read."""
        if not sig.is_set:
            return None
        try:
            return sig(t)
        except ArgError:
            return None

    def after_tick(self, t: int) -> None:
        """Advance to t, adjust the step under way (the measured DCM), record the walk: steps, distance, slip
        of the stance feet, ZMP and CoM errors."""
        self.advance(t)
        e = self.engine
        com, feet, base = self._measure(t)
        zmp = None
        # (read every tick: the observer integrates its balance tick by tick)
        force = self._read(self.externalforce, t) if self.externalforce.is_set else None
        if e.in_process:
            gains = self._adjuster.gains
            err = None
            if self.adjust_on and (e.contact_phase != 0 or gains.double_support_threshold > 0.0 or
                                   gains.hold_dcm > 0.0):
                err = self._read(self.dcmerror, t)
                if err is not None and err.shape not in ((3,), (2,)):
                    err = None
            if force is not None and force.shape != (3,):
                force = None
            if self.adjust_on and (force is not None or (err is not None and gains.hold_dcm > 0.0)):
                self._adjuster.hold(e, force, self._recorder.rec, err)
            if err is not None and (e.contact_phase != 0 or gains.double_support_threshold > 0.0):
                self._adjuster.tick(e, t, err, self._recorder.rec)
            zmp = self._read(self.zmpmeasured, t)
        self._recorder.tick(e, com, feet, base, zmp)

    def summary(self) -> dict[str, Any]:
        """The walk's figures for `--summary` (None where the measurement was not plugged)."""
        return self._recorder.summary(self.adjust_on and self.dcmerror.is_set)

    # -- signals -------------------------------------------------------------------------------------------
    def signal(self, name: str) -> Any:
        return super().signal(SIGNAL_ALIASES.get(name, name))

    def engine_spacing(self) -> float:
        lp, rp = self.engine.left_foot[:3, 3], self.engine.right_foot[:3, 3]
        return float(np.hypot(*(lp - rp)[:2]))

    def _support_foot(self, t: int) -> int:
        self.advance(t)
        s = self.engine.support_foot
        if s == "left":
            self._support = 1
        elif s == "right":
            self._support = 0
        return self._support

    def _dot(self, t: int, pose: np.ndarray, vel: np.ndarray) -> np.ndarray:
        self.advance(t)
        return homo_dot(pose, vel)

    def _waist(self, t: int) -> np.ndarray:
        state = self.signals["legsref"](t)
        m = np.eye(4)
        m[:3, :3] = pin.rpy.rpyToMatrix(float(state[3]), float(state[4]), float(state[5]))
        m[:3, 3] = state[:3]
        return m

    def _origin_inverse(self, t: int) -> np.ndarray | None:
        """The inverse of FrameReference's origin (None in the world frame)."""
        e = self.engine
        return self.frames.origin_inverse(lambda: self._support_foot(t) == 1, e.left_foot, e.right_foot,
                                          lambda: self._waist(t))

    def _framed_pose(self, t: int, pose: np.ndarray) -> np.ndarray:
        self.advance(t)
        return self.frames.pose(self._origin_inverse(t), pose)

    def _framed_point(self, t: int, p: np.ndarray) -> np.ndarray:
        self.advance(t)
        return self.frames.point(self._origin_inverse(t), p)

    def _zmp_out(self, t: int) -> np.ndarray:
        if self.frames.zmp == "local":
            self.advance(t)
            w = self._waist(t)
            return w[:3, :3].T @ (self.engine.zmp - w[:3, 3])
        return self._framed_point(t, self.engine.zmp)

    def _walking_error(self, t: int) -> np.ndarray:
        q = self.signals["legsref"](t)[6:]
        m = self.motorcontrol(t)
        n = q.size
        if m.size == 0:
            pos = self.position(t)
            if pos.size == 0:
                raise ArgError(f"{self.name}.walkingerrorposition: plug {self.name}.motorcontrol (e.g. "
                               f"OpenHRP.previousState) or {self.name}.position")
            m = pos
        if m.size == n + 6:
            m = m[6:]
        if m.size != n:
            raise ArgError(f"{self.name}.motorcontrol must have the {n} joints (or the state of size {n + 6}), "
                           f"got a vector of size {m.size}")
        return (q - m) / self.engine.dt

    def walk_started(self) -> None:
        """A walk started (a command): the record counts a new walk."""
        self._recorder.walk_started()

    def start_online(self, values: list[float]) -> None:
        """:StartOnLineStepSequencing: walk these steps (`:stepseq` triples); addStep appends more."""
        self.advance(self.pool.time)
        self.engine.walk_stepseq(values)
        self.online = True
        self.step_stack.clear()
        self.walk_started()

    def stop_online(self) -> None:
        """:StopOnLineStepSequencing: finish the steps committed, close, stand."""
        self.advance(self.pool.time)
        self.online = False
        self.engine.stop()

    def set_init_refs(self) -> None:
        e = self.engine
        self._init_feet = [np.array(e.left_foot), np.array(e.right_foot)]
        self._init_com = np.array(e.com)
        # the waist of the legs' IK on the CoM reference (not legscom: nothing else is pulled at initState)
        state = self._legs.solve(e.left_foot, e.right_foot, e.com, e.waist_attitude)
        self._init_waist = np.eye(4)
        self._init_waist[:3, :3] = pin.rpy.rpyToMatrix(float(state[3]), float(state[4]), float(state[5]))
        self._init_waist[:3, 3] = state[:3]

    def _flying_foot(self, t: int) -> np.ndarray:
        self.advance(t)
        e = self.engine
        phase = e.contact_phase
        if phase == 0:  # the foot that moves next: the other than the support foot named
            phase = 1 if self._support_foot(t) == 1 else -1
        return self._framed_pose(t, e.right_foot if phase == 1 else e.left_foot)

    # -- the HRP-2 model files ------------------------------------------------------------------------------
    def _file(self, what: str, path: str) -> None:
        self.files[what] = path
        robot = self.robot
        self.pool.session.note(f"{self.name}: the model comes from the robot file ({robot.description.source.name}); "
                               f"the {what} '{path}' is not read")

    @command("setVrmlDir", Arg("dir", Text()), help="HRP-2's VRML directory: recorded, noted (the model is the "
             "robot file's).")
    def set_vrml_dir(self, path: str) -> None:
        self._file("VRML directory", path)

    @command("setVrml", Arg("file", Text()), help="HRP-2's VRML main file: recorded, noted.")
    def set_vrml(self, path: str) -> None:
        self._file("VRML main file", path)

    @command("setXmlSpec", Arg("file", Text()), help="HRP-2's specificities file: recorded, noted.")
    def set_xml_spec(self, path: str) -> None:
        self._file("XML specificities file", path)

    @command("setXmlRank", Arg("file", Text()), help="HRP-2's joint rank file: recorded, noted.")
    def set_xml_rank(self, path: str) -> None:
        self._file("XML rank file", path)

    @command("setParamPreview", Arg("file", Text()),
             help="The preview control's parameter file: recorded, noted (the gains are computed).")
    def set_param_preview(self, path: str) -> None:
        self.files["preview control parameters"] = path
        self.pool.session.note(f"{self.name}: the preview gains are computed from the CoM height (Kajita 2003), with "
                               f"a {self.engine.preview_time:g} s window (:previewcontroltime); '{path}' is not read")

    @command("setFiles", Arg("files", Text(), rest=True),
             help="The five files (preview parameters, VRML dir, VRML file, specificities, rank): noted.")
    def set_files(self, paths: list[str]) -> None:
        if len(paths) != 5:
            raise ArgError(f"{self.name}.setFiles takes 5 files (preview parameters, VRML directory, VRML file, "
                           f"specificities, rank), got {len(paths)}")
        for what, p in zip(("preview control parameters", "VRML directory", "VRML main file",
                            "XML specificities file", "XML rank file"), paths, strict=True):
            self.files[what] = p
        self.pool.session.note(f"{self.name}: the model comes from the robot file and the preview gains are computed; "
                               "the files are not read")

    @command("displayFiles", Arg("which", Word(), default=None), help="The files given (recorded only).")
    def display_files(self, which: str | None = None) -> str:
        keys = {"vrmldir": "VRML directory", "xmlspecificity": "XML specificities file",
                "xmlrank": "XML rank file", "vrmlmain": "VRML main file"}
        if which in keys:
            return self.files.get(keys[which], "")
        return "\n".join(f"  - {k}: {v}" for k, v in self.files.items()) or "no file given"

    @command("buildModel", help="Build the pattern generator on the robot file's model (the 2010 VRML files "
             "are not needed).")
    def build_model(self) -> str | None:
        if self.model_built:
            return "  !! Already parsed."
        self.model_built = True
        robot = self.robot
        self.pool.session.note(f"{self.name}.buildModel: built on the model of the robot file "
                               f"({robot.description.source.name}, {robot.nv - 6} joints); the VRML/XML files are "
                               "not read")
        return None

    # -- frames and options ---------------------------------------------------------------------------------
    @command("FrameReference", Arg("frame", Word(), default=None),
             help="The frame of comref, zmpref, the feet references: World, Egocentered (the support foot), "
                  "LeftFootcentered, Waistcentered. No argument: show it.")
    def frame_reference_cmd(self, frame: str | None = None) -> str | None:
        if frame is None:
            return self.frames.reference
        if frame not in FRAMES:
            raise ArgError(f"{self.name}.FrameReference: unknown frame '{frame}'{did_you_mean(frame, FRAMES)}; "
                           f"expected one of {', '.join(FRAMES)}")
        self.frames.reference = frame
        self.invalidate()
        return None

    @command("timestep", Arg("dt", Double(), default=None),
             help="The generator's period (the robot's). No argument: show it.")
    def timestep(self, dt: float | None = None) -> str | None:
        self.sync_period()
        e = self.engine
        if dt is None:
            return f"Timestep: {e.dt:g}"
        if not dt > 0:
            raise ArgError(f"{self.name}.timestep: expected a period > 0 s, got {dt:g}")
        if abs(dt - e.dt) > 1e-12:
            self.pool.session.note(f"{self.name}.timestep: the pattern generator runs at the robot's period, "
                                   f"{e.dt:g} s; {dt:g} s is not used")
        return None

    @command("InitPositionByRealState", Arg("on", Word(), default=None),
             help="initState from the real state (position, the default) or the reference posture.")
    def init_position_by_real_state(self, on: str | None = None) -> str | None:
        if on is None:
            return f"InitPositionByRealState:{int(self.init_by_real_state)}"
        try:
            self.init_by_real_state = lit.parse_bool(on)
        except (ArgError, ValueError):
            raise ArgError(f"{self.name}.InitPositionByRealState: expected 1/0 or true/false, got '{on}'") from None
        return None

    @command("addStep", Arg("x", Double()), Arg("y", Double()), Arg("theta", Double(), default=0.0),
             help="Append a step after the last footstep (relative, degrees), while walking or to start.")
    def add_step(self, x: float, y: float, theta: float = 0.0) -> None:
        pg: PatternGenerator = self  # type: ignore[assignment]
        pg.advance(pg.pool.time)
        was = pg.engine.in_process
        try:
            pg.engine.add_steps([x, y, theta])
        except ValueError as exc:
            raise ArgError(f"{pg.name}.addStep: {exc}") from None
        if not was:
            pg.walk_started()

    @command("addOnLineStep", Arg("x", Double()), Arg("y", Double()), Arg("theta", Double(), default=0.0),
             help="The same as addStep (2010: jrl-walkgen's AddOnLineStep).")
    def add_online_step(self, x: float, y: float, theta: float = 0.0) -> None:
        self.add_step(x, y, theta)

    @command("ChangeNextStep", Arg("time", Double()), Arg("x", Double()), Arg("y", Double()),
             Arg("theta", Double(), default=0.0),
             help="2010: change the next step (ChangeOnLineStep); noted: a planned step is not changed.")
    def change_next_step(self, time: float, x: float, y: float, theta: float = 0.0) -> str:
        self.pool.session.note(f"{self.name}.ChangeNextStep: sotshell does not change a step already planned (the "
                               "preview window would change under way); addStep adds a step after the last one")
        return "-1"

