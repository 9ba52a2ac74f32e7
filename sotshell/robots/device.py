"""`Device`: the simulated robot (the paper's OpenHRP entity) on MuJoCo, under joint position servos.

    new Device OpenHRP                 # the --robot (Talos by default), standing in its reference posture
    plug sot.control OpenHRP.control
    plug OpenHRP.state dyn.position
    OpenHRP.play 2000                  # 10 s at 5 ms

One tick (`RobotBase.tick` does the bookkeeping): time += 1; pull `control` (q̇, size nv) — which evaluates
the whole graph, SOT included, on the state of the previous tick; the joint part is clipped to the joint
velocity limits; state ← state ⊕ control·dt (Pinocchio integrate, free-flyer included); the joints are
clipped to their position limits; the servo targets ← the joints of the state; the physics sub-steps of one
period; publish `state`. The measurements (`robotState`, `velocity`, `forceRLEG` ... `zmp`) are read from
the simulator when something pulls them (they depend on `state`, so once per tick at most).

This is the position-controlled robot of the SoT: the controller works on the integrated `state` (open
loop), the servos make the real robot follow it, and the stack must keep the CoM over the feet for the robot
to balance. Safety at the device: a control with nan/inf holds the last finite command (the joints stay where
they are) and warns once; velocity and position limits are enforced before the servo targets; a fall (base
below the robot's `fall_height`) stops `play` / the loop with a message; an error inside a tick stops the
loop with a located message and leaves the time and the state as they were.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ArgError
from ..graph import Arg, command, types
from ..graph.commands import Double, Int, PathArg, Word
from ..graph.signal import invalidate_all
from .device_summary import DeviceFigures, device_summary
from .hardware import FORCE_SENSORS
from .robot_simu import RobotBase, check_finite_state
from .tick_loop import StopAfterTick

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from .sim.recorder import Recorder
    from .sim.simulation import Simulation
    from .sim.viewer import Viewer
    from .sim.interaction import InteractionLog

#: The force/torque signals (OpenHRP's, in its numbering) and the simulator's sensor behind each.
_WRENCHES = dict(zip(FORCE_SENSORS, ("rleg", "lleg", "rarm", "larm"), strict=True))
#: The ankle sensors' means over a tick's sub-steps (`Simulation.mean_wrench`).
_MEAN_WRENCHES = {"forceRLEGmean": "rleg", "forceLLEGmean": "lleg"}
#: A joint further than this beyond a position limit counts as limited (rad); rounding on the limit does not.
_LIMIT_TOL = 1e-6
#: `settle`: the robot is at rest once no joint and no base coordinate moves faster than this (rad/s, m/s):
#: Talos settling on its soles gets there in about 2 s (its speed falls by ten every 0.3 s by then), and a
#: millimetre of the hand is 1e-5 m/s for 0.1 s.
SETTLE_SPEED = 1e-5
#: `settle`'s default longest wait (simulated seconds).
SETTLE_SECONDS = 5.0


class FallError(StopAfterTick):
    """The robot fell during a tick (the tick itself completed)."""


class Device(RobotBase):
    """The robot on MuJoCo: integrates q̇ into the state, servos the joints to it, publishes its sensors."""

    class_name = "Device"
    doc = ("the simulated robot (MuJoCo): state ⊕ control·dt -> joint servos; measured robotState, velocity, "
           "forces, attitude, zmp; play, start/stop, push, snapshot, record")

    can_undo_tick = False  # (MuJoCo's step is done)

    def __init__(self, name: str, pool: Pool) -> None:
        from .sim.simulation import Simulation

        super().__init__(name, pool)
        robot = self.robot
        assert robot is not None
        self.sim: Simulation = Simulation(robot)
        self.dt = self.sim.tick
        self.realtime = pool.session.realtime
        nv = robot.nv
        self._nv = nv
        self._lower = np.array(robot.lower_limits_state[6:])
        self._upper = np.array(robot.upper_limits_state[6:])
        # (the limits widened by the tolerance of the count, made once: the tick only compares)
        self._lower_tol = self._lower - _LIMIT_TOL
        self._upper_tol = self._upper + _LIMIT_TOL
        vl = np.array(robot.velocity_limits[6:], dtype=float)
        vl[~(np.isfinite(vl) & (vl > 0))] = np.inf  # a URDF without a limit: none
        self._vlim = vl
        self._q = np.array(robot.reference_q)
        self._u = np.zeros(nv)
        # what the summary tells (the pacing's figures are the tick loop's: self.loop)
        self.figures = DeviceFigures(base_height_min=self.sim.base_height())
        self._down = False
        self._fall_pending: str | None = None
        self._warned_limits: set[str] = set()
        self.recorder: Recorder | None = None
        self._record_reports: list[str] = []
        self.viewer: Viewer | None = None
        self.interaction: InteractionLog | None = None  # the person's commands and the robot's answer
        self.settled: dict[str, Any] | None = None  # what the last `settle` measured (the summary's `settle`)

        self.robotState = self.add_output("robotState", types.VECTOR, self._measured_state, (self.state,),
                                          doc="measured q (simulator): xyz, roll-pitch-yaw, joints")
        self.velocity = self.add_output("velocity", types.VECTOR, self._measured_velocity, (self.state,),
                                        doc="measured q̇ (base twist in the base frame, then joint rates)")
        for sig, sensor in _WRENCHES.items():
            self.add_output(sig, types.VECTOR, self._wrench_fn(self.sim.wrench, sensor), (self.state,),
                            doc=f"6-D force/torque of the {sensor} sensor (sensor frame; +weight on z)")
        for sig, sensor in _MEAN_WRENCHES.items():
            self.add_output(sig, types.VECTOR, self._wrench_fn(self.sim.mean_wrench, sensor), (self.state,),
                            doc=f"the {sensor} sensor's wrench, the mean over the tick's physics sub-steps (what "
                                f"moved the robot during the tick: ExternalForceObserver)")
        self.attitude = self.add_output("attitude", types.MATRIX, lambda t: self.sim.attitude(),
                                        (self.state,), doc="base orientation (IMU; 3x3, world from base)")
        self.zmp = self.add_output("zmp", types.VECTOR, lambda t: self.sim.zmp(), (self.state,),
                                   doc="measured ZMP on the floor (from the ankle force sensors)")
        self._measured = [self.signals[n] for n in ("robotState", "velocity", "attitude", "zmp", *_WRENCHES,
                                                     *_MEAN_WRENCHES)]

        self.record_problem: str | None = None  # why the --record video was not made (the exit status says so)
        if pool.session.record:  # --record: the run goes on without the video; the exit status is 1
            try:
                pool.emit(self.start_record(str(pool.session.record)))
            except ArgError as e:
                self.record_problem = str(e)
                pool.warn(f"no video: {e}")
        if pool.session.viewer:
            self.open_viewer()

    # -- measurements (lazy: computed when pulled, once per tick) ------------------------------------------
    def _measured_state(self, t: int) -> np.ndarray:
        return self.robot.q_to_state(self.sim.measured_q())

    def _measured_velocity(self, t: int) -> np.ndarray:
        return self.sim.measured_v()

    @staticmethod
    def _wrench_fn(read: Callable[[str], np.ndarray], sensor: str) -> Any:
        def wrench(t: int) -> np.ndarray:
            return read(sensor)

        return wrench

    def _measurements_changed(self) -> None:
        """The simulator moved (a tick's physics, `set`): the next pull reads it again."""
        invalidate_all(self._measured)

    # -- one tick ------------------------------------------------------------------------------------------
    #: a control with nan/inf is replaced by zero (the last finite command held: `RobotBase._apply_control`)
    holds_nonfinite_control = True

    def _pull_control(self, t: int) -> np.ndarray:
        """The control pulled (the whole graph, SOT included), timed for the summary."""
        t0 = _time.perf_counter()
        try:
            return self.control(t)
        finally:
            self.figures.control_s += _time.perf_counter() - t0

    def _limit_warn(self, kind: str, t: int, joint: int) -> None:
        if kind in self._warned_limits:
            return
        self._warned_limits.add(kind)
        jname = self.robot.actuated_joint_names[joint]
        # a note, not a warning: the device keeps every joint within its limits, as a robot's servos do
        self.pool.emit(f"note: {self.name}: tick {t}: joint {jname} is at its {kind} limit; the device holds "
                       f"it there, as the robot's servos would (the summary counts such ticks)")

    def advance(self, t: int, control: np.ndarray) -> None:
        """Limits, integration, servo targets, physics; publishes the state (nothing raises after physics)."""
        u = control
        vj = u[6:]
        over = np.abs(vj) > self._vlim
        if over.any():
            self.figures.velocity_limited_ticks += 1
            self._limit_warn("velocity", t, int(np.argmax(over)))
            u = self._u
            u[:] = control
            np.clip(vj, -self._vlim, self._vlim, out=u[6:])
        # integrate on the configuration kept alongside the state (no roll-pitch-yaw round trip)
        q = pin.integrate(self.robot.model, self._q, u * self.dt)
        check_finite_state(q, self.name)  # (nothing has changed yet)
        joints = q[7:]
        out = (joints < self._lower_tol) | (joints > self._upper_tol)
        if out.any():  # counted when clearly beyond; a joint resting on its limit is clipped silently
            self.figures.position_limited_ticks += 1
            self._limit_warn("position", t, int(np.argmax(out)))
        np.maximum(joints, self._lower, out=joints)  # (np.clip's, in two ufuncs without its own overhead)
        np.minimum(joints, self._upper, out=joints)
        state = self.robot.q_to_state(q)
        state.flags.writeable = False
        q.flags.writeable = False
        self._q = q
        self._q_of = state  # (configuration_of: Dynamic reads q instead of converting the state)
        sim = self.sim
        sim.set_targets(q)
        t0 = _time.perf_counter()
        sim.step_tick()
        self.figures.physics_s += _time.perf_counter() - t0
        # The measurements are now those after this tick's physics, whoever pulled them earlier in the tick
        # (the control reads the latest ones, those of the tick before): the next pull reads the simulator again.
        self._measurements_changed()
        if self.interaction is not None:
            self.interaction.sample()
        h = sim.base_height()
        figures = self.figures
        if h < figures.base_height_min:
            figures.base_height_min = h
        if not self._down and h < self.robot.description.fall_height:
            self._down = True
            figures.fell = True
            if figures.fall_tick is None:
                figures.fall_tick = t
            self._fall_pending = (f"the robot fell at tick {t} (t = {t * self.dt:.2f} s): its base is "
                                  f"{h:.2f} m above the floor, below the fall height "
                                  f"{self.robot.description.fall_height:g} m of {self.robot.name}")
        self.state.publish(state, t)

    def tick(self, hold: bool = False) -> int:
        """One tick, timed; then the video frame and the viewer; FallError once, when the robot falls."""
        t0 = _time.perf_counter()
        try:
            t = super().tick(hold)
            t1 = _time.perf_counter()
            if self.recorder is not None:
                self.recorder.capture(self.ticks * self.dt)
            if self.viewer is not None and not self.viewer.sync():
                self.viewer = None
                self.pool.emit(f"{self.name}: the viewer window was closed")
            self.figures.output_s += _time.perf_counter() - t1
        finally:
            self.figures.wall_s += _time.perf_counter() - t0
        if self._fall_pending is not None:
            msg, self._fall_pending = self._fall_pending, None
            raise FallError(msg)
        return t

    @property
    def fell(self) -> bool:
        """Whether the robot fell during the session (the summary's `fell`)."""
        return self.figures.fell

    # -- commands ------------------------------------------------------------------------------------------
    # -- set, resize, timestep (declared in RobotBase): the simulator's part -----------------------------------
    set_needs_stop = True  # the simulator is reset

    def _place(self, state: np.ndarray) -> None:
        """The robot put at `state` in the simulator, at rest (its measurements read again)."""
        q = self.robot.state_to_q(state)
        self.sim.reset(q)
        self._q = q
        self.state.publish(state, self.pool.time)
        self.fault_hold.clear()
        self._down = self.sim.has_fallen()
        self._measurements_changed()
        self.settled = None  # (a new pose in the air: not the settled one)

    @command("settle", Arg("seconds", Double(), default=SETTLE_SECONDS,
                           help="the longest wait, in simulated seconds"),
             help="Start from the robot standing at rest: the physics runs, the servos holding the state's joints, "
                  "until the robot is at rest on its feet (the clock does not move); then the state is the "
                  "measured configuration (base and joints) and the servos keep their offset (a bumpless start).")
    def settle(self, seconds: float = SETTLE_SECONDS) -> str:
        """What a real robot's controller starts from: the robot already standing, the state read from its
        sensors. A state put by `set` is a pose in the air: on the floor the soles sink into their contact
        and tilt under the load, the base follows, and the servos sag under the joints' loads; a controller
        that integrates its state open loop from the unsettled pose would keep that difference (for
        kinetalos.py's Talos, 2.7 mrad of base tilt: 2 mm at the hand). The contact and CoM references a
        script takes at its start are then where the feet and the CoM really are. The servos keep the
        offset between their targets and the measured joints (`Simulation.hold_offset`), so that the first
        tick does not sag the robot again. Said: how long, how far the base moved, the servos' offset."""
        self._not_running("settle")
        if not (math.isfinite(seconds) and seconds > 0):
            raise ArgError(f"{self.name}.settle: the longest wait is a positive number of seconds, got {seconds:g}")
        sim, robot = self.sim, self.robot
        if sim.has_fallen():
            raise ArgError(f"{self.name}.settle: the robot is down ({self.name}.set a standing state first)")
        before = sim.measured_q().copy()
        start = self.state.value
        ticks, most = 0, max(1, math.ceil(seconds / self.dt - 1e-9))
        speed = math.inf
        while ticks < most:
            sim.step_tick()
            ticks += 1
            speed = float(np.abs(sim.measured_v()).max())
            if sim.has_fallen() or speed < SETTLE_SPEED:
                break
        if sim.has_fallen() or speed >= SETTLE_SPEED:
            why = ("the robot fell" if sim.has_fallen() else
                   f"the robot still moves at {speed:.1e} after {ticks * self.dt:g} s (at rest: {SETTLE_SPEED:g})")
            self._place(start)  # back at the state, at rest, as before the command
            raise ArgError(f"{self.name}.settle: {why}; the state is as it was (a longer wait: "
                           f"{self.name}.settle SECONDS, or a state whose soles carry the robot)")
        q = sim.measured_q().copy()
        np.clip(q[7:], self._lower, self._upper, out=q[7:])
        q[3:7] /= np.linalg.norm(q[3:7])
        offset = sim.hold_offset(q)
        state = robot.unit_q_to_state(q)
        state.flags.writeable = False
        q.flags.writeable = False
        self._q, self._q_of = q, state
        self.state.publish(state, self.pool.time)
        self.fault_hold.clear()
        self._measurements_changed()
        r0 = pin.Quaternion(before[3:7]).toRotationMatrix()
        r1 = pin.Quaternion(q[3:7]).toRotationMatrix()
        self.settled = {
            "physics_s": ticks * self.dt,
            "base_moved_m": float(np.linalg.norm(q[:3] - before[:3])),
            "base_turned_rad": float(np.linalg.norm(pin.log3(r0.T @ r1))),
            "servo_offset_max_rad": float(np.abs(offset).max()) if offset.size else 0.0,
        }
        f = self.settled
        return (f"{self.name}.settle: the robot came to rest on its feet in {f['physics_s']:.2f} s of physics "
                f"(the clock stays at {self.pool.time}): its base moved {1e3 * f['base_moved_m']:.2f} mm and "
                f"turned {1e3 * f['base_turned_rad']:.2f} mrad; the state is the measured configuration, the "
                f"servos keep their offset from it (up to {1e3 * f['servo_offset_max_rad']:.2f} mrad: their "
                f"sag under the load), so the robot does not move when the control starts")

    def _resize_to(self, n: int) -> None:
        raise ArgError(f"{self.name}.resize: the simulated {self.robot.name} has a state of size "
                       f"{self._nv} (6 + {self._nv - 6} joints), not {n}")

    def _period_rule(self) -> str:
        return f" (a multiple of the physics step {float(self.sim.model.opt.timestep):g} s)"

    def _set_period(self, dt: float) -> None:
        step = float(self.sim.model.opt.timestep)
        k = round(dt / step)
        if k < 1 or abs(k * step - dt) > 1e-9:
            raise ArgError(f"{self.name}.timestep: the period must be a positive multiple of the physics "
                           f"step {step:g} s, got {dt:g}")
        self._not_running("timestep")
        self.dt = self.sim.tick = k * step
        self.sim.substeps = k

    @command("push", Arg("body", Word(), help="a named frame (chest, left_hand...) or a MuJoCo body"),
             Arg("fx", Double()), Arg("fy", Double()), Arg("fz", Double()),
             Arg("duration", Double(), help="seconds of simulated time"),
             help="Push the robot: a world-frame force (N) on a body for a duration (s), from the next tick.")
    def push(self, body: str, fx: float, fy: float, fz: float, duration: float) -> None:
        try:
            self.sim.push(body, np.array([fx, fy, fz]), duration)
        except ValueError as e:
            raise ArgError(f"{self.name}.push: {e}") from None

    # -- a person (sotshell.robots.sim.person): hands that hold, lead, pull and release bodies ---------------------
    def _person(self, kind: str, body: str, action: Any) -> None:
        try:
            action()
        except ValueError as e:
            raise ArgError(f"{self.name}.{kind}: {e}") from None
        if self.interaction is None:
            from .sim.interaction import InteractionLog

            self.interaction = InteractionLog(self.sim)
        self.interaction.begin(kind, body)

    @command("hold", Arg("body", Word(), help="a named frame (left_hand...) or a MuJoCo body"),
             Arg("x", Double()), Arg("y", Double()), Arg("z", Double()),
             Arg("stiffness", Double(), help="N/m"), Arg("damping", Double(), help="N·s/m"),
             help="A person holds a body: a spring-damper from its grip point to the world point x y z.")
    def hold(self, body: str, x: float, y: float, z: float, stiffness: float, damping: float) -> None:
        self._person("hold", body, lambda: self.sim.hold(body, np.array([x, y, z]), stiffness, damping))

    @command("lead", Arg("body", Word()), Arg("vx", Double()), Arg("vy", Double()), Arg("vz", Double()),
             help="The person holding a body moves the held point at a world velocity (m/s).")
    def lead(self, body: str, vx: float, vy: float, vz: float) -> None:
        self._person("lead", body, lambda: self.sim.lead(body, np.array([vx, vy, vz])))

    @command("pull", Arg("body", Word()), Arg("fx", Double()), Arg("fy", Double()), Arg("fz", Double()),
             Arg("duration", Double(), default=math.inf, help="seconds of simulated time (default: until released)"),
             help="A person pulls a body at its grip point with a world force (N), for a duration (s) or until "
                  "released.")
    def pull(self, body: str, fx: float, fy: float, fz: float, duration: float = math.inf) -> None:
        self._person("pull", body, lambda: self.sim.pull(body, np.array([fx, fy, fz]), duration))

    @command("release", Arg("body", Word()), help="The person lets a held or pulled body go.")
    def release(self, body: str) -> None:
        def go() -> None:
            if not self.sim.release(body):
                raise ValueError(f"nobody holds {body!r}")

        self._person("release", body, go)

    @command("interaction", help="What the person did and how the robot answered (the summary's force section).")
    def show_interaction(self) -> str:
        if self.interaction is None:
            return f"{self.name}: no person has touched the robot (hold, lead, pull)"
        return self.interaction.report(self.pool)

    @command("pushdir", Arg("body", Word(), help="a named frame (chest, left_hand...) or a MuJoCo body"),
             Arg("force", Double(), help="newtons"),
             Arg("angle", Double(), help="degrees from the world's +x axis toward +y (0 forward, 90 left)"),
             Arg("duration", Double(), help="seconds of simulated time"),
             help="Push the robot horizontally: FORCE N toward ANGLE degrees, for a duration (s), from the next tick.")
    def push_direction(self, body: str, force: float, angle: float, duration: float) -> None:
        a = math.radians(angle)
        self.push(body, force * math.cos(a), force * math.sin(a), 0.0, duration)

    @command("snapshot", Arg("file", PathArg()), Arg("width", Int(16), default=640),
             Arg("height", Int(16), default=480), reads_only=True,
             help="Render the robot offscreen into a PNG file (headless: MUJOCO_GL=osmesa).")
    def snapshot(self, path: str, width: int = 640, height: int = 480) -> str:
        if not path.lower().endswith(".png"):
            raise ArgError(f"{self.name}.snapshot: give a .png file name, got '{path}'")
        try:
            p = self.sim.snapshot(path, width, height)
        except (ValueError, RuntimeError) as e:
            raise ArgError(f"{self.name}.snapshot: {e}") from None
        return f"wrote {p} ({width}x{height})"

    @command("record", Arg("file", PathArg()), Arg("fps", Double(), default=None),
             Arg("width", Int(16), default=None), Arg("height", Int(16), default=None),
             help="Record a video of the next ticks into FILE.mp4 (imageio-ffmpeg) or FILE.gif (Pillow).")
    def start_record(self, path: str, fps: float | None = None, width: int | None = None,
                     height: int | None = None) -> str:
        from .sim.recorder import RecordError, Recorder

        if self.recorder is not None:
            raise ArgError(f"{self.name}.record: already recording {self.recorder.path} "
                           f"({self.name}.stoprecord first)")
        try:
            self.recorder = Recorder(self.sim, path, fps, width, height)
        except RecordError as e:
            raise ArgError(f"{self.name}.record: {e}") from None
        r = self.recorder
        return f"recording {r.path} at {r.fps:g} fps ({r.width}x{r.height}) until {self.name}.stoprecord"

    @command("stoprecord", help="Finish the video being recorded (waits for the last frames to be drawn).")
    def stop_record(self) -> str:
        r = self.recorder
        if r is None:
            raise ArgError(f"{self.name}.stoprecord: nothing is being recorded ({self.name}.record FILE "
                           f"first)")
        self.recorder = None
        with self.pool.unlocked():  # the last frames may take seconds: other threads get the pool meanwhile
            report = r.close()
        self._record_reports.append(report)
        if r.error is not None:
            self.record_problem = report
        return report

    @command("viewer", help="Open MuJoCo's interactive viewer on the simulation (needs a display).")
    def open_viewer(self) -> str | None:
        from .sim.viewer import open_viewer

        if self.viewer is not None and self.viewer.running:
            return f"{self.name}: the viewer is already open"
        viewer, problem = open_viewer(self.sim.model, self.sim.data)
        if viewer is None:
            self.pool.warn(f"{self.name}: no viewer: {problem}")
            return None
        self.viewer = viewer
        return None

    @command("fallen", reads_only=True, help="Print whether the robot is down now (1) or up (0).")
    def fallen(self) -> str:
        return "1" if self.sim.has_fallen() else "0"

    # -- report --------------------------------------------------------------------------------------------
    def summary(self) -> dict[str, Any]:
        """What the run did, merged into `--summary out.json` (`device_summary`), with the person's
        interaction and the video reports."""
        data = device_summary(self)
        if self.settled is not None:
            data["settle"] = dict(self.settled)
        if self.interaction is not None:
            data["force"] = self.interaction.summary(self.pool)
            data["force"]["fell"] = self.fell
        if self._record_reports or self.recorder is not None:
            r = self.recorder
            now = [f"recording {r.path}: {r.frames_taken} frames so far"] if r is not None else []
            data["record"] = self._record_reports + now
        return data

    def display(self) -> str:
        s = self.summary()
        fell = f", fell at tick {self.figures.fall_tick}" if self.fell else ""
        h = self.sim.base_height()
        return super().display() + (f"\n  {self.robot.name} on MuJoCo: {s['ticks']} ticks, "
                                    f"{s['sim_time_s']:.2f} s simulated, base at {h:.3f} m{fell}")

    def finish(self) -> None:
        """Stop the loop and write the video, so that the run summary reports them complete."""
        super().finish()
        if self.recorder is not None:
            self.pool.emit(self.stop_record())

    def on_destroy(self) -> None:
        super().on_destroy()
        if self.recorder is not None:
            try:
                self.pool.emit(self.stop_record())
            except Exception as e:  # noqa: BLE001 - closing must go on
                self.pool.warn(f"{self.name}: recording: {e}")
        if self.viewer is not None:
            self.viewer.close()
            self.viewer = None
        self.sim.close()

