"""The simulated robot: MuJoCo physics under joint position servos, read out in Pinocchio's layout.

One `step_tick()` is one control period (5 ms): the description's physics sub-steps with the servo targets
held. Measurements (joint positions and velocities, force/torque sensors, IMU, ZMP) come back in the
conventions of the Pinocchio model and of the SoT's Device entity.
"""

from __future__ import annotations

import gc
import math
import os
import struct
import zlib
from pathlib import Path

import mujoco  # sotshell/robots/sim/__init__.py has set the MUJOCO_GL default before this runs
import numpy as np

from sotshell.robots.model import RobotModel
from sotshell.robots.sim.gl import gl_problem, other_hint
from sotshell.robots.sim.mujoco_model import MujocoRobot, build_mujoco_model
from sotshell.robots.sim.person import Person

__all__ = ["Simulation", "write_png"]


def write_png(path: str | Path, rgb: np.ndarray) -> None:
    """Write an (h, w, 3) uint8 image as PNG (zlib only: no imaging library needed)."""
    img = np.ascontiguousarray(rgb, dtype=np.uint8)
    h, w = img.shape[:2]
    raw = np.empty((h, 1 + 3 * w), dtype=np.uint8)
    raw[:, 0] = 0  # filter type "none" on every row
    raw[:, 1:] = img.reshape(h, 3 * w)

    def chunk(tag: bytes, payload: bytes) -> bytes:
        return struct.pack(">I", len(payload)) + tag + payload + struct.pack(">I", zlib.crc32(tag + payload))

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw.tobytes(), 6)) + chunk(b"IEND", b"")
    Path(path).write_bytes(png)


class Simulation:
    """MuJoCo simulation of a robot model, stepped one control tick at a time."""

    def __init__(self, robot: RobotModel) -> None:
        self.robot = robot
        self.mj: MujocoRobot = build_mujoco_model(robot)
        self.model: mujoco.MjModel = self.mj.model
        self.data: mujoco.MjData = mujoco.MjData(self.model)
        sim = robot.description.simulator
        self.tick: float = sim.tick
        self.substeps: int = sim.substeps
        self._lower = np.ascontiguousarray(robot.lower_limits_q[7:])
        self._upper = np.ascontiguousarray(robot.upper_limits_q[7:])
        self._weight = robot.mass * float(np.linalg.norm(self.model.opt.gravity))
        self._pushes: dict[int, float] = {}  # body id -> simulated time at which the force stops
        self._push_force: dict[int, np.ndarray] = {}
        self.person = Person(self.model, self.data)  # hands holding or pulling bodies (sotshell.robots.sim.person)
        self._renderers: dict[tuple[int, int], mujoco.Renderer] = {}
        self._rot = np.empty(9)
        feet = [n for n in ("lleg", "rleg") if n in self.mj.ft_adr]
        self._foot_sites = np.array([self.mj.ft_sites[n] for n in feet], dtype=np.intp)
        # sensordata indices laid out as (foot, xyz, force|torque) for one batched rotation per call
        self._foot_adr = np.array(
            [[[self.mj.ft_adr[n][0] + i, self.mj.ft_adr[n][1] + i] for i in range(3)] for n in feet],
            dtype=np.intp,
        ).reshape(-1)
        self._foot_raw = np.empty(len(feet) * 6)
        # The wrists' (not the feet's) F/T sensors read the mean over a tick's sub-steps, as a real sensor's
        # filter would: the servos' motion within a tick is periodic, and one sample per tick, always at the
        # same phase of it, would read the hand's inertia as a steady force (3 N at 0.1 m/s). The feet's mean
        # is kept too (`mean_wrench`), for a balance of the momentum over the tick; their `wrench` stays the
        # sample, which the walking controllers were tuned on.
        arms = [n for n in self.mj.ft_adr if n not in ("lleg", "rleg")]
        self._arms = frozenset(arms)
        meaned = arms + feet
        self._avg_adr = np.array([a + i for n in meaned for a in self.mj.ft_adr[n] for i in range(3)], np.intp)
        self._avg_slot = {n: k for k, n in enumerate(meaned)}
        self._avg = np.zeros(self._avg_adr.size)
        self._avg_valid = False
        self._foot_world = np.empty((len(feet), 3, 2))
        self._foot_rot = np.empty((len(feet), 9))  # the soles' site rotations, gathered each tick (`zmp`)
        # What the servos add to every target after a bumpless start (`hold_offset`): None, the target itself.
        self.servo_offset: np.ndarray | None = None
        self.reset(robot.reference_q)

    # -- state ---------------------------------------------------------------------------------------------

    @property
    def time(self) -> float:
        """Simulated time in seconds since the last reset."""
        return float(self.data.time)

    def _check_q(self, q: np.ndarray) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if q.shape != (self.robot.nq,):
            raise ValueError(
                f"expected a Pinocchio configuration of size {self.robot.nq}, got shape {q.shape}"
            )
        if not np.all(np.isfinite(q)):
            raise ValueError("configuration contains nan or inf")
        return q

    def reset(self, q_pin: np.ndarray | None = None) -> None:
        """Place the robot at rest in configuration q (its lowest sole on the floor), servo targets = q."""
        q = self.robot.reference_q if q_pin is None else self._check_q(q_pin)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self.mj.q_to_qpos(q, d.qpos)
        quat = d.qpos[self.mj.root_qpos + 3 : self.mj.root_qpos + 7]
        quat /= np.linalg.norm(quat)
        mujoco.mj_kinematics(m, d)
        # Lowest point of the sole boxes: centre z minus the half-sizes projected on the vertical.
        g = self.mj.sole_geoms
        zmat = d.geom_xmat[g].reshape(-1, 3, 3)[:, 2, :]
        lowest = float(np.min(d.geom_xpos[g, 2] - np.sum(np.abs(zmat) * m.geom_size[g], axis=1)))
        d.qpos[self.mj.root_qpos + 2] -= lowest
        self._pushes.clear()
        self._push_force.clear()
        self.person.clear()
        self._avg_valid = False
        self.servo_offset = None
        self.set_targets(q)
        mujoco.mj_forward(m, d)

    def set_targets(self, q_pin: np.ndarray) -> None:
        """Joint position targets from a Pinocchio configuration (the free-flyer part is ignored), plus the
        servo offset of a bumpless start (`hold_offset`), clipped to the joint limits."""
        q = np.asarray(q_pin, dtype=float)
        if q.shape != (self.robot.nq,):
            raise ValueError(
                f"expected a Pinocchio configuration of size {self.robot.nq}, got shape {q.shape}"
            )
        ctrl = self.data.ctrl
        if self.servo_offset is None:
            np.maximum(q[7:], self._lower, out=ctrl)  # (np.clip's, in two ufuncs without its own overhead)
        else:
            np.add(q[7:], self.servo_offset, out=ctrl)
            np.maximum(ctrl, self._lower, out=ctrl)
        np.minimum(ctrl, self._upper, out=ctrl)

    def hold_offset(self, q_pin: np.ndarray) -> np.ndarray:
        """A bumpless start at the configuration q (the measured one, at rest): the servos keep the offset
        between their targets now and q's joints, so that the targets of q are the targets they hold now
        and the robot does not move when a controller starts from q. Returns the offset (rad).

        Position servos of finite stiffness hold a loaded joint a little below its target (a P servo's
        steady error, its load over its gain); a controller that starts from the measured joints and sends
        them as targets would have the robot sag that much again at its first tick."""
        q = np.asarray(q_pin, dtype=float)
        off = np.array(self.data.ctrl, dtype=float) - q[7:]
        self.servo_offset = off
        return off

    def step_tick(self) -> None:
        """Advance one control tick (the description's sub-steps), ending pushes whose time is over."""
        m, d = self.model, self.data
        person = self.person
        avg = self._avg
        if not self._pushes and not person.grips:
            if not avg.size:
                mujoco.mj_step(m, d, self.substeps)
                return
            avg[:] = 0.0
            for _ in range(self.substeps):
                mujoco.mj_step(m, d)
                avg += d.sensordata[self._avg_adr]  # (the sensors at the start of each sub-step)
            avg *= 1.0 / self.substeps
            self._avg_valid = True
            return
        step = float(m.opt.timestep)
        avg[:] = 0.0
        for _ in range(self.substeps):
            if person.grips:
                person.apply(step)
                for body, f in self._push_force.items():  # a push adds to the person's force on a body
                    if body in person.grips:
                        d.xfrc_applied[body, :3] += f
                    else:
                        d.xfrc_applied[body, :3] = f
                        d.xfrc_applied[body, 3:] = 0.0
            mujoco.mj_step(m, d)
            if avg.size:
                avg += d.sensordata[self._avg_adr]
            t = d.time + 1e-9
            for body in [b for b, end in self._pushes.items() if t >= end]:
                d.xfrc_applied[body] = 0.0
                del self._pushes[body]
                del self._push_force[body]
        avg *= 1.0 / self.substeps
        self._avg_valid = True

    # -- measurements --------------------------------------------------------------------------------------

    def measured_q(self, out: np.ndarray | None = None) -> np.ndarray:
        """The simulated configuration in Pinocchio's layout (size nq)."""
        return self.mj.qpos_to_q(self.data.qpos, out)

    def measured_v(self, out: np.ndarray | None = None) -> np.ndarray:
        """The simulated velocity in Pinocchio's layout (size nv; free-flyer twist in the base frame)."""
        v = np.empty(self.robot.nv) if out is None else out
        d, rd = self.data, self.mj.root_dof
        np.take(d.qvel, self.mj.dof_index, out=v)
        # MuJoCo's free joint: linear velocity in the world frame, angular in the body frame. The rotation
        # comes from qpos (xmat still holds the kinematics of the last sub-step's start).
        rq = self.mj.root_qpos
        mujoco.mju_quat2Mat(self._rot, d.qpos[rq + 3 : rq + 7])
        np.matmul(d.qvel[rd : rd + 3], self._rot.reshape(3, 3), out=v[:3])
        return v

    def wrench(self, name: str) -> np.ndarray:
        """6-D force + torque of an F/T sensor of the description ("rleg", "lleg", ...) in the sensor frame.

        Sign as a real F/T sensor reports the load: the force and torque the measured side (sole, hand)
        exerts on the limb, so a standing robot's ankle sensors read +weight along their z axis. A wrist reads
        its mean over the tick (`mean_wrench`), an ankle its sample at the tick's last sub-step.
        """
        return self.mean_wrench(name) if name in self._arms else self._sample(name)

    def _sample(self, name: str) -> np.ndarray:
        adr = self.mj.ft_adr.get(name)
        if adr is None:
            raise ValueError(f"unknown force sensor {name!r}; expected one of {', '.join(self.mj.ft_adr)}")
        w = np.empty(6)
        s = self.data.sensordata
        np.negative(s[adr[0] : adr[0] + 3], out=w[:3])
        np.negative(s[adr[1] : adr[1] + 3], out=w[3:])
        return w

    def mean_wrench(self, name: str) -> np.ndarray:
        """`wrench` averaged over the last tick's physics sub-steps (the forces that moved the robot during
        that tick, as a sensor's anti-aliasing filter would give them); the sample before the first tick.

        Why: a balance of momentum over a tick (`ExternalForceObserver`) needs the mean; one sample, always at
        the same phase of the servos' motion within the tick, leaves a steady error (G1 walking: up to 29 N)."""
        k = self._avg_slot.get(name)
        if k is None or not self._avg_valid:
            return self._sample(name)
        w = np.empty(6)
        np.negative(self._avg[6 * k : 6 * k + 6], out=w)
        return w

    def zmp(self) -> np.ndarray:
        """The measured ZMP (centre of pressure on the floor, z = 0) from the ankle F/T sensors.

        The floor's reaction on each foot is the negated sensor reading; its moment about the world origin
        gives px = -My / Fz, py = Mx / Fz. Zeros when the feet carry (almost) nothing.
        """
        d = self.data
        # what each leg exerts on its (massless) sole plate, world frame: the floor's reaction is its opposite
        np.take(d.sensordata, self._foot_adr, out=self._foot_raw)
        d.site_xmat.take(self._foot_sites, axis=0, out=self._foot_rot)  # (the method: np.take's wrapper costs more)
        np.matmul(self._foot_rot.reshape(-1, 3, 3), self._foot_raw.reshape(-1, 3, 2), out=self._foot_world)
        fz = mx = my = 0.0
        for (f, t), p in zip(
            self._foot_world.transpose(0, 2, 1).tolist(), d.site_xpos[self._foot_sites].tolist()
        ):
            # the reaction -(f, t) at p; its moment about the world origin is -(t + p x f)
            fz -= f[2]
            mx -= t[0] + p[1] * f[2] - p[2] * f[1]
            my -= t[1] + p[2] * f[0] - p[0] * f[2]
        if fz < 1e-3 * self._weight:
            return np.zeros(3)
        return np.array([-my / fz, mx / fz, 0.0])

    def attitude(self, out: np.ndarray | None = None) -> np.ndarray:
        """The base orientation (3x3 rotation, world from base) from the IMU's orientation sensor."""
        a = self.mj.imu_adr["quat"]
        mujoco.mju_quat2Mat(self._rot, self.data.sensordata[a : a + 4])
        r = np.empty((3, 3)) if out is None else out
        r[:] = self._rot.reshape(3, 3)
        return r

    def gyro(self) -> np.ndarray:
        """The IMU's angular velocity (rad/s, IMU frame)."""
        a = self.mj.imu_adr["gyro"]
        return self.data.sensordata[a : a + 3].copy()

    def accelerometer(self) -> np.ndarray:
        """The IMU's specific force (m/s^2, IMU frame; +g upwards at rest)."""
        a = self.mj.imu_adr["acc"]
        return self.data.sensordata[a : a + 3].copy()

    def base_height(self) -> float:
        """Height of the free-flyer's origin above the floor."""
        return float(self.data.qpos[self.mj.root_qpos + 2])

    def has_fallen(self) -> bool:
        """True once the base is lower than the description's fall height."""
        return self.base_height() < self.robot.description.fall_height

    def frame_position(self, name: str) -> np.ndarray:
        """World position of a named frame (`left_foot`, `chest`, ...) in the simulation."""
        site = self.mj.frame_sites.get(name)
        if site is None:
            raise ValueError(f"unknown frame {name!r}; expected one of {', '.join(self.mj.frame_sites)}")
        return self.data.site_xpos[site].copy()

    # -- perturbations -------------------------------------------------------------------------------------

    def body_id(self, body: str) -> int:
        """MuJoCo body id of a body (URDF link) name or a named frame of the description (`chest`, ...)."""
        name = self.robot.named_frames.get(body, body)
        bid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if bid <= 0 and body in self.robot.named_frames:
            bid = int(self.model.site_bodyid[self.mj.frame_sites[body]])
        if bid <= 0:
            names = list(self.robot.named_frames) + self.mj.body_names()
            raise ValueError(f"unknown body {body!r}; expected one of: {', '.join(names)}")
        return bid

    def push(self, body: str, force: np.ndarray, duration_s: float) -> None:
        """Apply a world-frame force (N) at a body's centre of mass for `duration_s` seconds of sim time."""
        f = np.asarray(force, dtype=float)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise ValueError(f"expected a finite force of 3 components (fx fy fz), got {force!r}")
        if not (isinstance(duration_s, (int, float)) and math.isfinite(duration_s) and duration_s > 0):
            raise ValueError(f"expected a positive duration in seconds, got {duration_s!r}")
        bid = self.body_id(body)
        self.data.xfrc_applied[bid, :3] = f
        self.data.xfrc_applied[bid, 3:] = 0.0
        self._pushes[bid] = self.data.time + float(duration_s)
        self._push_force[bid] = f.copy()

    def grip_site(self, body: str) -> tuple[int, int]:
        """(body id, site id or -1) of a grip point: a named frame's site, else a MuJoCo body's origin."""
        bid = self.body_id(body)
        site = self.mj.frame_sites.get(body, -1)
        return bid, site

    def hold(self, body: str, anchor: np.ndarray, stiffness: float, damping: float) -> None:
        """A person holds a body: a spring (N/m) and damper (N·s/m) from its grip point to a world point."""
        a = np.asarray(anchor, dtype=float)
        if a.shape != (3,) or not np.all(np.isfinite(a)):
            raise ValueError(f"expected a finite point of 3 components (x y z), got {anchor!r}")
        for what, x in (("stiffness", stiffness), ("damping", damping)):
            if not (math.isfinite(x) and x >= 0):
                raise ValueError(f"expected a {what} >= 0, got {x!r}")
        bid, site = self.grip_site(body)
        self.person.hold(bid, site, a, stiffness, damping)

    def lead(self, body: str, velocity: np.ndarray) -> None:
        """The person holding a body walks its anchor at a world velocity (m/s)."""
        v = np.asarray(velocity, dtype=float)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"expected a finite velocity of 3 components (vx vy vz), got {velocity!r}")
        g = self.person.grips.get(self.body_id(body))
        if g is None or g.kind != "hold":
            raise ValueError(f"nobody holds {body!r} (hold it first)")
        g.anchor_velocity[:] = v

    def pull(self, body: str, force: np.ndarray, duration_s: float) -> None:
        """A person pulls a body at its grip point with a constant world force (N) for a duration (s; inf: until
        released)."""
        f = np.asarray(force, dtype=float)
        if f.shape != (3,) or not np.all(np.isfinite(f)):
            raise ValueError(f"expected a finite force of 3 components (fx fy fz), got {force!r}")
        if not (isinstance(duration_s, (int, float)) and duration_s > 0 and not math.isnan(duration_s)):
            raise ValueError(f"expected a positive duration in seconds (inf: until released), got {duration_s!r}")
        bid, site = self.grip_site(body)
        self.person.pull(bid, site, f, self.data.time + float(duration_s))

    def release(self, body: str) -> bool:
        """The person lets a body go; False when nobody held it."""
        return self.person.release(self.body_id(body)) is not None

    # -- pictures ------------------------------------------------------------------------------------------

    def render(self, width: int = 640, height: int = 480) -> np.ndarray:
        """An RGB picture (height, width, 3) from a camera looking at the robot."""
        if not (
            isinstance(width, int)
            and isinstance(height, int)
            and 16 <= width <= 1920
            and 16 <= height <= 1080
        ):
            raise ValueError(f"expected a picture size between 16x16 and 1920x1080, got {width}x{height}")
        key = (width, height)
        renderer = self._renderers.get(key)
        if renderer is None:
            gc.collect()  # run pending finalizers of old GL contexts now, not inside MuJoCo's context setup
            problem = gl_problem()
            if problem is not None:
                raise RuntimeError(f"cannot render offscreen: {problem}")
            try:
                renderer = mujoco.Renderer(self.model, height, width)
            except Exception as exc:  # the GL backend (osmesa, egl, glfw) failed to load or start
                backend = os.environ.get("MUJOCO_GL", "glfw")
                raise RuntimeError(f"cannot render offscreen with MUJOCO_GL={backend}: {exc}; "
                                   f"{other_hint(backend)}") from exc
            self._renderers[key] = renderer
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        size = float(self.robot.reference_q[2])  # the robot's size: its base height when standing
        cam.lookat[:] = self.data.xpos[self.mj.root_body]
        cam.lookat[2] = min(cam.lookat[2], 0.7 * size)  # mid-body when standing, the base when lying
        cam.distance = 3.2 * size
        cam.azimuth, cam.elevation = 150.0, -15.0
        renderer.update_scene(self.data, camera=cam)
        return renderer.render()

    def snapshot(self, path: str | Path, width: int = 640, height: int = 480) -> Path:
        """Render the current scene offscreen and write it as a PNG file."""
        p = Path(path)
        if not p.parent.is_dir():
            raise ValueError(f"cannot write {str(p)!r}: folder {str(p.parent)!r} does not exist")
        write_png(p, self.render(width, height))
        return p

    def close(self) -> None:
        """Free the offscreen renderers (their GL contexts)."""
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()
