"""What the browser shows of the graph: the robot's MuJoCo model posed from a robot entity, and markers.

For a `Device` the pose is the simulation's (`qpos` copied as it ticks); for the kinematic `RobotSimu` the
MuJoCo model is built from the same robot as `sotshell/robots/sim` builds it and posed from the entity's `state`
(no physics). The markers make the SoT visible, read from the signals' values of the last tick:

* each task's target: pose features as small frames (x red, y green, z blue), the CoM target as a yellow
  sphere;
* the CoM (red) and its projection on the floor, the ZMP measured by the device (blue disc) and the pattern
  generator's reference ZMP (cyan disc), the support polygon (green: the convex hull of the soles on the
  floor);
* the pattern generator's footsteps not landed yet (translucent soles: left blue, right orange).

`Scene.frame()` runs on the control thread, a few tens of times a second (not every tick): it copies what
it needs and returns it, the viewer thread draws it.
"""

from __future__ import annotations

import copy
import math
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from ..control.features.generic import FeatureGeneric
from ..control.features.point6d import PoseFeature
from .studio import MARKER_DTYPE

if TYPE_CHECKING:
    from ..robots.robot_simu import RobotBase
    from ..graph.pool import Pool
    from ..robots.sim.mujoco_model import MujocoRobot

__all__ = ["Scene", "convex_hull"]

_SPHERE = int(mujoco.mjtGeom.mjGEOM_SPHERE)
_CAPSULE = int(mujoco.mjtGeom.mjGEOM_CAPSULE)
_CYLINDER = int(mujoco.mjtGeom.mjGEOM_CYLINDER)
_BOX = int(mujoco.mjtGeom.mjGEOM_BOX)
_I3 = np.eye(3).ravel()
#: Rotations taking a capsule's axis (local z) onto x, y, z.
_AXES = (np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float), np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float),
         np.eye(3))
_RGB = ((0.9, 0.15, 0.15, 1), (0.15, 0.8, 0.15, 1), (0.2, 0.35, 0.95, 1))
_FLOOR = 0.002  # markers on the floor sit this high, above the floor's surface
_POLYGON = 0.024  # the support polygon's edges, just above the soles (whose edges they follow)
_CONTACT = 0.01  # a sole whose lowest corner is below this height (m) touches the floor


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull of 2-D points, counter-clockwise (Andrew's monotone chain); a few points only."""
    pts = sorted(map(tuple, points.tolist()))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def cross(o: tuple[float, ...], a: tuple[float, ...], b: tuple[float, ...]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, ...]] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[float, ...]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _yaw(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0])


class Scene:
    """The MuJoCo model of one robot entity, its pose each display frame, and the markers."""

    def __init__(self, robot: RobotBase, mj: MujocoRobot) -> None:
        self.robot = robot
        self.mj = mj
        # The viewer gets its own copy: the control thread keeps stepping the simulation's model and data.
        self.model: mujoco.MjModel = copy.deepcopy(mj.model)
        self.data = mujoco.MjData(self.model)
        self._sim = getattr(robot, "sim", None)  # a Device's Simulation
        feet = robot.robot.description.feet if robot.robot is not None else None
        self._sole = np.array(feet.sole_size, float) / 2 if feet is not None else np.array([0.1, 0.06, 0.01])
        self._corners = np.array([[sx, sy, -1.0] for sx in (-1, 1) for sy in (-1, 1)], float)
        self._rows: list[tuple[int, Any, Any, Any, Any]] = []
        self.state_size = mujoco.mj_stateSize(self.model, int(mujoco.mjtState.mjSTATE_QPOS)
                                              | int(mujoco.mjtState.mjSTATE_TIME))
        self.pose()

    @staticmethod
    def mujoco_robot(robot: RobotBase) -> MujocoRobot | None:
        """The MuJoCo model of a robot entity: the simulation's for a Device, built for a RobotSimu (slow:
        call it off the control thread)."""
        sim = getattr(robot, "sim", None)
        if sim is not None:
            return sim.mj
        if robot.robot is None:
            return None
        from ..robots.sim.mujoco_model import build_mujoco_model

        return build_mujoco_model(robot.robot)

    # -- the pose ------------------------------------------------------------------------------------------
    def pose(self) -> None:
        """Copy the robot's configuration into the viewer's data and run the kinematics (for the markers)."""
        d = self.data
        if self._sim is not None:
            d.qpos[:] = self._sim.data.qpos
            d.time = self._sim.data.time
        else:
            r = self.robot
            state = r.state.value
            if r.robot is not None and state.shape == (r.robot.nv,):
                q = r.configuration_of(state)
                if q is None:
                    q = r.robot.state_to_q(state)
                self.mj.q_to_qpos(q, d.qpos)
            d.time = r.pool.time * r.dt
        mujoco.mj_kinematics(self.model, d)

    # -- the markers ---------------------------------------------------------------------------------------
    def _add(self, gtype: int, size: Any, pos: Any, mat: Any, rgba: Any) -> None:
        self._rows.append((gtype, size, pos, mat, rgba))

    def _frame(self, pose: np.ndarray, length: float = 0.16) -> None:
        R, p = pose[:3, :3], pose[:3, 3]
        self._add(_SPHERE, (0.016, 0, 0), p, _I3, (1, 1, 1, 1))
        for k in range(3):
            axis = R[:, k]
            self._add(_CAPSULE, (0.008, length / 2, 0), p + axis * (length / 2), (R @ _AXES[k]).ravel(), _RGB[k])

    def _disc(self, xy: Any, radius: float, rgba: Any, z: float = _FLOOR) -> None:
        self._add(_CYLINDER, (radius, 0.001, 0), (float(xy[0]), float(xy[1]), z), _I3, rgba)

    def _segment(self, a: np.ndarray, b: np.ndarray, width: float, rgba: Any) -> None:
        d = b - a
        n = float(np.hypot(d[0], d[1]))
        if n < 1e-9:
            return
        self._add(_BOX, (n / 2, width / 2, 0.001), ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2, _POLYGON),
                  _yaw(math.atan2(d[1], d[0])), rgba)

    def frame(self, pool: Pool, t: int) -> np.ndarray:
        """Pose the robot and gather the markers of this instant (an array of MARKER_DTYPE)."""
        self.pose()
        self._rows = []
        try:
            self._support_polygon()
            self._balance(pool, t)
            self._targets(pool)
            self._footsteps(pool)
        finally:
            rows, self._rows = self._rows, []
        return np.array(rows, MARKER_DTYPE)

    def _support_polygon(self) -> None:
        d, g = self.data, self.mj.sole_geoms
        pts = []
        for gid in g:
            R = d.geom_xmat[gid].reshape(3, 3)
            size = self.model.geom_size[gid]
            corners = d.geom_xpos[gid] + (self._corners * size) @ R.T
            if corners[:, 2].min() < _CONTACT:
                pts.append(corners[:, :2])
        if not pts:
            return
        hull = convex_hull(np.vstack(pts))
        for i in range(len(hull)):
            self._segment(hull[i], hull[(i + 1) % len(hull)], 0.008, (0.1, 0.85, 0.2, 1))

    def _balance(self, pool: Pool, t: int) -> None:
        for e in pool.entities.values():
            cls = e.class_name
            if cls == "Dynamic":
                com = e.signals["com"].value
                if isinstance(com, np.ndarray) and com.shape == (3,) and np.all(np.isfinite(com)):
                    self._add(_SPHERE, (0.03, 0, 0), com, _I3, (0.95, 0.1, 0.1, 1))
                    self._disc(com, 0.03, (0.95, 0.1, 0.1, 1), _POLYGON + 0.002)
            elif cls == "PatternGenerator":
                zmp = e.signals["zmpref"].value
                if isinstance(zmp, np.ndarray) and zmp.size >= 2 and np.all(np.isfinite(zmp[:2])):
                    self._disc(zmp, 0.022, (0.1, 0.9, 0.95, 1), _POLYGON + 0.003)
        if self._sim is not None:
            zmp = self.robot.signals["zmp"](t)
            if zmp.size >= 2 and np.all(np.isfinite(zmp[:2])):
                self._disc(zmp, 0.022, (0.15, 0.25, 0.95, 1), _POLYGON + 0.004)

    def _targets(self, pool: Pool) -> None:
        seen: set[str] = set()
        for sot in pool.of_kind("sot"):
            for task in sot.stack_tasks():
                for f in getattr(task, "features", ()):
                    if f.name in seen:
                        continue
                    seen.add(f.name)
                    des = f.sdes.value if f.sdes.is_set else None
                    if isinstance(f, PoseFeature):
                        pose = des.position.value if des is not None and des.position.is_set else f.reference.value
                        if isinstance(pose, np.ndarray) and pose.shape == (4, 4) and np.all(np.isfinite(pose)):
                            self._frame(pose)
                    elif isinstance(f, FeatureGeneric) and des is not None:
                        src = f.errorIN.source
                        target = des.errorIN.value if des.errorIN.is_set else None
                        if (src is not None and src.name == "com" and isinstance(target, np.ndarray)
                                and target.shape == (3,) and np.all(np.isfinite(target))):
                            self._add(_SPHERE, (0.035, 0, 0), target, _I3, (1.0, 0.85, 0.1, 1))
                            self._disc(target, 0.015, (1.0, 0.85, 0.1, 1), _POLYGON + 0.005)

    def _footsteps(self, pool: Pool) -> None:
        sx, sy = self._sole[0], self._sole[1]
        for e in pool.entities.values():
            if e.class_name != "PatternGenerator":
                continue
            for st in e.engine.planned_footsteps():
                rgba = (0.2, 0.45, 1.0, 0.45) if st.foot.startswith("l") else (1.0, 0.55, 0.1, 0.45)
                self._add(_BOX, (sx, sy, 0.002), (st.x, st.y, _FLOOR), _yaw(st.theta), rgba)
