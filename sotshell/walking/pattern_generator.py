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
(on by default); `--summary` counts the adjusted steps.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ArgError, SotError
from ..graph import Arg, command, types
from ..graph.commands import Bool, CommandSpec, Double, SubCommands, Word, subcommand
from . import PARAMETERS, Parameter, StepAdjustmentGains, WalkingPatternGenerator, adjust_footstep
from ..graph.checks import check_size
from ..robots.dynamic import robot_of
from .pattern_generator_2010 import OPTIONS_2010, PatternGenerator2010

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from ..language.parser import Token
    from ..robots.model import RobotModel

STEPSEQ_HELP = """\
:stepseq x0 y0 th0  x1 y1 th1 ...   (metres, metres, degrees; the jrl-walkgen convention)
  * the first triple only names the initial support foot: x0 = 0, th0 = 0, and the sign of y0:
    y0 < 0 the right foot supports first (the left foot makes the first step), y0 > 0 the left one;
  * every later triple places the OTHER foot relative to the current support foot, in the new foot's
    heading:  yaw_new = yaw_support + th,  p_new = p_support + Rz(yaw_support + th) (x, y);
    x forward, y to the left: y > 0 moves the left foot, y < 0 the right one (signs alternate);
  * write the closing step yourself (0 +-spacing 0) to end with the feet side by side.
  Talos (feet 0.17 m apart), 3 steps of 0.2 m then the closing step:
    pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.2 0.17 0.0  0.0 -0.17 0.0"""


#: `pg.parsecmd :command args...`: the walking commands, declared like commands (help, completion and
#: located errors come from here); the parameters from the engine's table (`walking.PARAMETERS`: each
#: spelling written once), then the 2010 options (`OPTIONS_2010`). Each function gets the generator and the
#: values; what it refuses (ArgError, ValueError) is said as `pg.parsecmd :command: ...` at the command's word.
PARSECMD = SubCommands(sigil=":", ignore_case=True, optional=True, label="command", epilog=STEPSEQ_HELP)
_UNIT_ARG = {"s": "seconds", "m": "metres", "deg": "degrees"}


def _parameter(name: str, param: Parameter) -> None:
    def run(pg: PatternGenerator, value: Any) -> None:
        pg.engine.set_parameter(name, value)

    arg = Arg(_UNIT_ARG[param.unit], Double()) if param.unit else Arg("mode", Word())  # (walkmode: the engine reads it)
    PARSECMD.add(CommandSpec(":" + param.spelling, (arg,), param.help, run))


for _name, _param in PARAMETERS.items():
    _parameter(_name, _param)


@subcommand(PARSECMD, ":stepseq", Arg("steps", Double(), rest=True, default=(), help="x y th ..."),
            help="walk these relative footsteps (see below)")
def _stepseq(pg: PatternGenerator, values: list[float]) -> None:
    values = list(values)
    if not values:
        raise ArgError(f"give the footsteps x y th ...\n{STEPSEQ_HELP}")
    if len(values) >= 6 and values[:3] == [0.0, 0.0, 0.0]:
        # 2010 scripts wrote 0 0 0 first: the support is the foot the next step does not move
        values[1] = -math.copysign(0.5 * pg.engine_spacing(), values[4])
    pg.engine.walk_stepseq(values)
    pg._walk_started()


def _walk_at(pg: PatternGenerator, vx: float, vy: float, w: float) -> None:
    was = pg.engine.in_process
    pg.engine.set_velocity(vx, vy, w)
    if pg.engine.in_process and not was:
        pg._walk_started()


_VELOCITY = (Arg("vx", Double(), help="m/s"), Arg("vy", Double(), help="m/s"), Arg("w", Double(), help="rad/s"))
PARSECMD.add(CommandSpec(":setVelReference", _VELOCITY, "walk at vx, vy (m/s, robot frame) turning at w (rad/s), "
                         "steps planned on line; 0 0 0 stops", _walk_at))
PARSECMD.add(CommandSpec(":HerdtOnline", _VELOCITY, "the same as :setVelReference (jrl-walkgen's on-line mode)",
                         _walk_at))


@subcommand(PARSECMD, ":stop", help="finish the current step, close, stand (as pg.stop)")
def _stop(pg: PatternGenerator) -> None:
    pg.engine.stop()


PARSECMD.extend(OPTIONS_2010)



class _LegsIK:
    """Leg joints from feet and CoM references: per-leg Newton steps, the waist moved onto the CoM.

    The upper body keeps the posture given at `reset`; the waist attitude is the generator's. Each call
    starts from the previous solution, so two CoM corrections and two Newton steps per leg and per call
    are enough at 5 ms (a reference moves a few millimetres per tick).
    """

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        m = self.model = robot.model
        self.data = m.createData()
        self.fids = [robot.joint_id("left_foot"), robot.joint_id("right_foot")]
        self.cols: list[np.ndarray] = []
        self.qidx: list[np.ndarray] = []
        for fid in self.fids:
            joints = [j for j in m.supports[m.frames[fid].parentJoint] if j > 1]
            self.cols.append(np.array([m.idx_vs[j] for j in joints]))
            self.qidx.append(np.array([m.idx_qs[j] for j in joints]))
        self.q = np.array(robot.reference_q)
        self.state = np.array(robot.reference_state)
        self.iterations = 0
        # a touch of damping keeps a stretched knee (the leg's singularity) finite
        self._damp = 1e-8 * np.eye(len(self.cols[0]))

    def reset(self, q: np.ndarray) -> None:
        self.q[:] = q

    def solve(self, left: np.ndarray, right: np.ndarray, com: np.ndarray, waist: np.ndarray,
              com_passes: int = 2, newton: int = 2) -> np.ndarray:
        m, d, q = self.model, self.data, self.q
        q[3:7] = pin.Quaternion(waist).coeffs()
        targets = (pin.SE3(left), pin.SE3(right))
        for _ in range(com_passes):
            c = pin.centerOfMass(m, d, q, False)
            q[0] += com[0] - c[0]
            q[1] += com[1] - c[1]
            q[2] += com[2] - c[2]
            for _ in range(newton):
                # one kinematics pass serves both legs: they are independent chains below the waist
                pin.computeJointJacobians(m, d, q)
                for target, fid, cols, qi in zip(targets, self.fids, self.cols, self.qidx, strict=True):
                    cur = pin.updateFramePlacement(m, d, fid)
                    err = pin.log6(cur.actInv(target)).vector
                    J = pin.getFrameJacobian(m, d, fid, pin.LOCAL)[:, cols]
                    q[qi] += np.linalg.solve(J.T @ J + self._damp, J.T @ err)
                    self.iterations += 1
        np.clip(q[7:], self.robot.lower_limits_q[7:], self.robot.upper_limits_q[7:], out=q[7:])
        return self.robot.q_to_state(q, out=self.state)


class _WalkRecord:
    """What after_tick gathers for the summary (reference vs measured, while a walk is in process)."""

    def __init__(self) -> None:
        self.steps = 0
        self.distance = 0.0
        self.zmp_sq = 0.0
        self.zmp_n = 0
        self.com_sq = 0.0
        self.com_n = 0
        self.slip = 0.0
        self.fell = False
        self.start_xy: np.ndarray | None = None
        self.last_xy: np.ndarray | None = None
        self.anchor: list[np.ndarray | None] = [None, None]
        self.prev_phase = 0
        self.measured = False
        # step adjustment: steps whose footstep moved, those landed early, the largest shift (m)
        self.adjusted = 0
        self.early = 0
        self.max_shift = 0.0


class PatternGenerator(PatternGenerator2010):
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
        walk = {k: v for k, v in desc.walking if k in PARAMETERS and k != "com_height"}
        self.engine = WalkingPatternGenerator(pool.session.control_period, **walk,
                                              min_foot_distance=round(desc.feet.sole_size[1] + 0.01, 3))
        self._legs = _LegsIK(self.robot)
        self._mdata = self.robot.model.createData()
        self._mq = np.array(self.robot.reference_q)
        self._t = pool.time
        self._record = _WalkRecord()
        self._was_walking = False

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
        self.adjust_gains = StepAdjustmentGains(**dict(desc.step_adjustment))
        self.adjust_on = True
        self._adjust_key: tuple[str, int] | None = None  # the swing adjusted: (foot, lift-off tick)
        self._adjust_done = np.zeros(2)  # the shift given to that swing so far (world x, y)
        self._carry_done = np.zeros(2)
        self._adjust_early = False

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
        self.init_2010()

    # -- time ------------------------------------------------------------------------------------------------
    def _advance(self, t: int) -> None:
        """Bring the engine to graph time t: one preview-control step per tick since the last one."""
        n = t - self._t
        if n <= 0:
            return
        self._sync_period()
        if self.velocitydes.source is not None or self.velocitydes.value.size:
            self._follow_velocity(t)
        step = self.engine.step
        for _ in range(n):
            step()
        self._t = t

    def _sync_period(self) -> None:
        """Step at the session's control period (whichever robot set it, before or after this generator was
        made); a walk under way finishes at the period it was planned at, and the new one applies after it."""
        period = self.pool.session.control_period
        e = self.engine
        if period != e.dt and not e.in_process:
            e.set_period(period)

    def _at(self, t: int, value: np.ndarray) -> np.ndarray:
        self._advance(t)
        return value.copy()  # the engine updates in place; a reader may keep last tick's value

    def _int(self, t: int, attr: str) -> int:
        self._advance(t)
        return int(getattr(self.engine, attr))

    def _local_twist(self, t: int, pose: np.ndarray, vel: np.ndarray) -> np.ndarray:
        self._advance(t)
        r = pose[:3, :3]
        out = np.empty(6)
        out[:3] = r.T @ vel[:3]
        out[3:] = r.T @ vel[3:]
        return out

    def _waist_rpy(self, t: int) -> np.ndarray:
        self._advance(t)
        return np.asarray(pin.rpy.matrixToRpy(self.engine.waist_attitude), dtype=float)

    def _waist_homo(self, t: int) -> np.ndarray:
        self._advance(t)
        m = np.eye(4)
        m[:3, :3] = self.engine.waist_attitude
        return m

    def _legs_ref(self, t: int) -> np.ndarray:
        self._advance(t)
        e = self.engine
        com = self.legscom(t)
        if com.size == 0:
            com = e.com
        else:
            check_size(com, 3, f"{self.name}.legscom")
        return self._legs.solve(e.left_foot, e.right_foot, com, e.waist_attitude).copy()

    def _follow_velocity(self, t: int) -> None:
        """The velocity mode from the signal `velocitydes` (e.g. a hand's admittance velocity): the walking
        velocity is changed when it moved by more than 0.01, at most once a step (each change replans the
        steps, as jrl-walkgen's on-line mode takes one reference per step); below 0.02 it is 0."""
        v = self.velocitydes(t)
        if v.size == 0:
            return
        check_size(v, 3, f"{self.name}.velocitydes")
        want = tuple(0.0 if abs(x) < 0.02 else float(x) for x in v)
        if max(abs(a - b) for a, b in zip(want, self._vel_applied)) < 0.01:
            return
        e = self.engine
        period = float(e.get_parameter("single_support")) + float(e.get_parameter("double_support"))
        if e.in_process and (t - self._vel_tick) * e.dt < period - 1e-9:
            return
        was = self.engine.in_process
        try:
            self.engine.set_velocity(*want)
        except ValueError as e:
            if not self._vel_warned:
                self._vel_warned = True
                self.pool.warn(f"{self.name}.velocitydes: {e}; the walk keeps its velocity")
            return
        self._vel_applied = want
        self._vel_tick = t
        if self.engine.in_process and not was:
            self._walk_started()

    # -- commands ----------------------------------------------------------------------------------------------
    @command("parsecmd", subcommands=PARSECMD,
             help="A walking command: :stepseq x y th ..., :singlesupporttime s, ... (no argument: the list).")
    def parsecmd(self, spec: CommandSpec | None, args: list[Any], word: Token | None) -> str | None:
        if spec is None:
            return self.commands()["parsecmd"].describe(f"{self.name}.")
        self._advance(self.pool.time)
        try:
            return spec.fn(self, *args)
        except ValueError as exc:  # (ArgError included) what the command or the engine refuses, located
            raise SotError(f"{self.name}.parsecmd {spec.name}: {exc}", word.loc if word else None) from None

    @command("initState", help="Start from the robot now: feet and CoM from the plugged inputs, else the "
             "reference posture; the references become these values.")
    def init_state(self) -> None:
        t = self.pool.time
        self._advance(t)
        self._sync_period()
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
            r = self._record
            g = self.adjust_gains
            plugged = "plugged" if self.dcmerror.is_set else "not plugged: nothing is adjusted"
            return (f"stepAdjustment = {int(self.adjust_on)} (dcmerror {plugged}; "
                    f"threshold {g.threshold:g} m, gain {g.gain:g}, max shift {g.max_shift:g} m): "
                    f"{r.adjusted} steps adjusted, {r.early} landed early, largest shift {r.max_shift:.3f} m")
        self.adjust_on = on
        return None

    @command("stop", help="Finish the steps under way, bring the feet side by side and stand.")
    def stop(self) -> None:
        self._advance(self.pool.time)
        self.engine.stop()

    @command("footsteps", help="The footsteps not landed yet: foot, x, y, yaw (deg), lift-off time from now.")
    def footsteps(self) -> str:
        self._advance(self.pool.time)
        steps = self.engine.planned_footsteps()
        if not steps:
            return "no footstep planned"
        return "\n".join(f"{s.foot:5} x={s.x:+.3f} y={s.y:+.3f} yaw={math.degrees(s.theta):+6.1f} "
                         f"lift-off in {s.start:.3f} s" for s in steps)

    @command("getParameters", help="The walking parameters now.")
    def get_parameters(self) -> str:
        return "\n".join(f"{k} = {v}" for k, v in self.engine.parameters.items())

    # -- the record of the walk --------------------------------------------------------------------------------
    def _walk_started(self) -> None:
        self._record.prev_phase = 0
        self._record.start_xy = None
        self._record.anchor = [None, None]

    def _measure(self, t: int) -> tuple[np.ndarray | None, np.ndarray | None, np.ndarray | None]:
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
        m, d, q = self.robot.model, self._mdata, self._mq
        self.robot.state_to_q(state, out=q)
        pin.forwardKinematics(m, d, q)
        feet = np.array([pin.updateFramePlacement(m, d, fid).translation for fid in self._legs.fids])
        com = pin.centerOfMass(m, d, q, False)
        return com, feet, np.array([state[2]])

    def after_tick(self, t: int) -> None:
        """Advance to t and record the walk: steps, distance, slip of the stance feet, ZMP and CoM errors."""
        self._advance(t)
        e, rec = self.engine, self._record
        com, feet, base = self._measure(t)
        if base is not None:
            rec.measured = True
            if base[0] < self.robot.description.fall_height:
                rec.fell = True
        walking = e.in_process
        if not walking:
            if self._was_walking and rec.start_xy is not None and rec.last_xy is not None:
                rec.distance += float(np.linalg.norm(rec.last_xy - rec.start_xy))
                rec.start_xy = None
            self._was_walking = False
            return
        self._was_walking = True
        if self.adjust_on and self.dcmerror.is_set:
            self._adjust_step(t)
        xy = (com if com is not None else e.com)[:2].copy()
        if rec.start_xy is None:
            rec.start_xy = xy
        rec.last_xy = xy
        phase = e.contact_phase
        if rec.prev_phase != 0 and phase == 0:
            rec.steps += 1
        rec.prev_phase = phase
        if com is not None:
            rec.com_sq += float(np.sum((com - e.com) ** 2))
            rec.com_n += 1
        z = self.zmpmeasured
        if z.is_set:
            try:
                zm = z(t)
            except ArgError:
                zm = np.zeros(0)
            if zm.shape == (3,) and np.any(zm[:2] != 0.0):
                rec.zmp_sq += float(np.sum((zm[:2] - e.zmp[:2]) ** 2))
                rec.zmp_n += 1
        if feet is not None:
            # a foot is in stance unless it is the swing foot of a single support
            swing = 1 if phase == 1 else (0 if phase == -1 else -1)
            for k in (0, 1):
                if k == swing:
                    rec.anchor[k] = None
                    continue
                a = rec.anchor[k]
                if a is None:
                    rec.anchor[k] = feet[k, :2].copy()
                else:
                    rec.slip = max(rec.slip, float(np.linalg.norm(feet[k, :2] - a)))

    def _adjust_step(self, t: int) -> None:
        """The step-adjustment law on the measured DCM offset, applied to the swing under way."""
        e = self.engine
        if e.contact_phase == 0:
            return
        try:
            err = self.dcmerror(t)
        except ArgError:
            return
        if err.shape != (3,) and err.shape != (2,):
            return
        if math.hypot(err[0], err[1]) <= self.adjust_gains.threshold:
            return  # the usual tick: nothing to do, nothing allocated
        sw = e.swing()
        if sw is None:
            return
        st, support, remaining, elapsed = sw
        key = (st.foot, t - int(round(elapsed / e.dt)))
        if key != self._adjust_key:
            self._adjust_key = key
            self._adjust_done[:] = 0.0
            self._carry_done[:] = 0.0
            self._adjust_early = False
        lim = e.limits
        # the footstep as planned before this swing's adjustments
        planned = (st.x - self._adjust_done[0], st.y - self._adjust_done[1], st.theta)
        omega = math.sqrt(9.81 / e.com_height)
        law = adjust_footstep(st.foot, support, planned, err[:2], remaining, omega, self.adjust_gains,
                              lim.min_foot_distance, lim.foot_spacing, lim.max_step_length)
        if law is None:
            return
        shift = np.array(law.shift) - self._adjust_done
        carry = np.array(law.carry) - self._carry_done
        early = law.remaining < remaining - 1e-9
        if float(np.hypot(*shift)) < 0.01 and float(np.hypot(*carry)) < 0.01 and not early:
            return
        quick = self.adjust_gains.recovery_swing if early else None
        e.adjust_swing(shift, law.remaining if early else None, carry, quick,
                       self.adjust_gains.recovery_double_support if early else math.inf)
        rec = self._record
        if not np.any(self._adjust_done) and not np.any(self._carry_done) and not self._adjust_early:
            rec.adjusted += 1
        if early and not self._adjust_early:
            rec.early += 1
            self._adjust_early = True
        self._adjust_done += shift
        self._carry_done += carry
        rec.max_shift = max(rec.max_shift, float(np.hypot(*self._adjust_done)), float(np.hypot(*self._carry_done)))

    def summary(self) -> dict[str, Any]:
        """The walk's figures for `--summary` (None where the measurement was not plugged)."""
        rec = self._record
        distance = rec.distance
        if self._was_walking and rec.start_xy is not None and rec.last_xy is not None:
            distance += float(np.linalg.norm(rec.last_xy - rec.start_xy))
        return {"walk": {
            "steps": rec.steps,
            "distance_m": round(distance, 4),
            "max_foot_slip_m": round(rec.slip, 5) if rec.measured else None,
            "zmp_error_rms_m": round(math.sqrt(rec.zmp_sq / rec.zmp_n), 5) if rec.zmp_n else None,
            "com_error_rms_m": round(math.sqrt(rec.com_sq / rec.com_n), 5) if rec.com_n else None,
            "fell": rec.fell if rec.measured else None,
            "step_adjustment": {"on": self.adjust_on and self.dcmerror.is_set, "adjusted_steps": rec.adjusted,
                                "early_landings": rec.early, "max_shift_m": round(rec.max_shift, 4)},
        }}
