"""`TaskSelfCollision`: chosen pairs of the robot's bodies kept apart by a safety distance, as bounds.

    new TaskSelfCollision taskCollision
    plug dyn.position taskCollision.position
    taskCollision.addPair left_hand chest      # the robot file's frames, links or geometries
    set taskCollision.safetyDistance 0.05
    set taskCollision.dt 0.005
    sot.push taskCollision                                       # high in the stack

The distances come from Pinocchio's collision library (coal) on the robot's collision geometry (the URDF's
`<collision>` meshes and primitives; a body is the convex hull of all the geometries on its joint: it contains
them, so a distance between hulls is a safe under-estimate, and GJK on hulls is fast). For each pair, the
witness points p1, p2 and the direction n = (p2 − p1)/d give the row J_d = nᵀ(J_p2 − J_p1) (J_p: the world
velocity of the point of its body) with the bound J_d q̇ >= −min((d − safetyDistance)·K, maxApproachSpeed),
K = controlGain/dt (mink's CollisionAvoidanceLimit, strict here, with the velocity damper's cap on the approach
speed: 0.5 m/s by default).
The smallest distance met over the run is in the run summary (`self_collision_min_distance_m`).

A known limit: the distance between convex hulls is not smooth where the closest features change, and a row is
first order: over one tick it predicts the distance only for a small motion. The rows are meant under the joint
limits (TaskJointLimits with `velocityLimit`): a hand driven at a dead-beat gain into Talos's chest (the chest
held) then stays out, 0.3 mm within its 3 cm (tests/test_inequality.py). Without velocity limits that hierarchy
asked up to 6,900 rad/s of one arm joint in its first tick, a motion no first-order row predicts, and the hand went
25 cm into the chest although every tick met its bound (the approach-speed cap does not change that: nothing
bounds the motion along the other directions).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from ..errors import ArgError, did_you_mean
from ..graph import Arg, command, types
from ..graph.commands import Word
from ..graph.signal import Signal
from ..language.multibound import MultiBounds
from .inequality import BoundedTask
from .task import Task

if TYPE_CHECKING:
    from ..graph.pool import Pool


DEFAULT_APPROACH_SPEED = 0.5
"""m/s: how fast a pair may close in (a hand toward the torso). The one-tick bound −(d − d_s)·K alone lets a
dead-beat task close a 20 cm gap in one tick, a motion the first-order row cannot predict (tens of rad/s on an
arm): the hand went 25 cm into Talos's chest although every tick met its bound. Capped (the velocity damper of
Faverjon and Tournassoud, 1987; Kanoun et al., 2011), a tick moves a pair at most 2.5 mm closer at 200 Hz."""


def collision_model(robot: Any) -> pin.GeometryModel:
    """The robot's collision geometry (its URDF's meshes, found in example-robot-data's share folder)."""
    urdf = robot.description.urdf
    dirs = [str(p) for p in urdf.parents if p.name == "share"] + [str(urdf.parent.parent)]
    return pin.buildGeomFromUrdf(robot.model, str(urdf), pin.COLLISION, package_dirs=dirs)


def _points(obj: pin.GeometryObject) -> np.ndarray:
    """Points of a collision geometry whose convex hull contains it (a mesh's vertices, a primitive's corners,
    a round one's polygons circumscribed), in its joint's frame."""
    g = obj.geometry
    name = type(g).__name__
    if hasattr(g, "vertices"):
        local = np.asarray(g.vertices(), dtype=float)
    elif name == "Box":
        local = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]) * np.asarray(g.halfSide)
    elif name in ("Cylinder", "Capsule", "Cone"):
        a = np.linspace(0, 2 * math.pi, 16, endpoint=False)
        rad = g.radius / math.cos(math.pi / 16)  # the 16-gon around the circle
        ring = np.stack((rad * np.cos(a), rad * np.sin(a)), axis=1)
        h = g.halfLength + (g.radius if name == "Capsule" else 0.0)
        local = np.vstack([np.c_[ring, np.full(16, z)] for z in (-h, h)])
    elif name == "Sphere":
        c = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        local = c * g.radius  # the cube around the sphere
    else:
        raise ArgError(f"collision geometry {obj.name}: a {name} is not handled")
    M = obj.placement
    return local @ M.rotation.T + M.translation


class TaskSelfCollision(BoundedTask):
    """nᵀ(J_p2 − J_p1) q̇ >= −min((d − safetyDistance)·controlGain/dt, maxApproachSpeed) for each chosen pair
    of bodies (closer than the safety distance: they move apart at up to maxApproachSpeed)."""

    class_name = "TaskSelfCollision"
    doc = "self-collision avoidance: chosen body pairs kept a safety distance apart (Pinocchio/coal distances)"

    def __init__(self, name: str, pool: Pool) -> None:
        self.position = None
        Task.__init__(self, name, pool)
        from ..robots.dynamic import robot_of

        self.robot = robot_of(pool)
        self.model = self.robot.model
        self.data = self.model.createData()
        self.geom: pin.GeometryModel | None = None
        self._hulls: list[tuple[int, Any, str]] = []  # bodies: (joint, convex hull in the joint's frame, name)
        self._bodies: dict[str, int] = {}
        self.pairs: list[tuple[int, int]] = []  # pairs of bodies
        self.position = self.add_input("position", types.VECTOR, doc="the robot state (dyn.position)")
        self.safetyDistance = self.add_input("safetyDistance", types.DOUBLE, default=0.05,
                                             doc="the smallest distance allowed between a pair (m)")
        self.dt = self.add_input("dt", types.DOUBLE, doc="the control period (s)")
        self.maxApproachSpeed = self.add_input(
            "maxApproachSpeed", types.DOUBLE, default=DEFAULT_APPROACH_SPEED,
            doc="the fastest two bodies of a pair may come closer (m/s), and move apart when closer than the "
                "safety distance (the velocity damper's speed; inf: the one-tick bound alone)")
        self.distances = self.add_output("distances", types.VECTOR, self._distances, (self.position,),
                                         doc="the distance of each pair (m)")
        self.task = self.add_output("task", types.MULTIBOUND, self._compute_bounds, (),
                                    doc="bounds on J q̇ (MultiBound)")
        self.error.set_deps([self.distances])
        self._J = np.zeros((0, self.model.nv))
        self._d = np.zeros(0)
        self._q = np.zeros(self.model.nq)
        self.min_distance = math.inf
        import coal

        self._req = coal.DistanceRequest()
        self._res = coal.DistanceResult()  # (cleared before each pair's query)
        self._w = np.zeros(6)  # a pair's row in a body's jacobian: (n, (p - o) x n)
        self._bounded_deps()

    def bound_signals(self) -> list[Signal]:
        if self.position is None:
            return []
        return [self.distances, self.safetyDistance, self.dt, self.controlGain, self.maxApproachSpeed]

    def jacobian_signals(self) -> list[Signal]:
        return [] if self.position is None else [self.distances]

    def _compute_error(self, t: int) -> np.ndarray:
        return super()._compute_error(t) if self.position is None else self.distances(t)

    def _body(self, name: str) -> int:
        """The index of a body (made once): the convex hull of the geometries named, in their joint's frame."""
        if name in self._bodies:
            return self._bodies[name]
        if self.geom is None:
            self.geom = collision_model(self.robot)
        objs = self.geom.geometryObjects
        names = [g.name for g in objs]
        m = self.model
        if name in self.robot.named_frames:  # the robot file's frames (left_hand, chest, waist, ...): every
            joint = m.frames[m.getFrameId(self.robot.named_frames[name])].parentJoint  # geometry of the joint
            found = [i for i, g in enumerate(objs) if g.parentJoint == joint]
        elif name in names:
            found = [names.index(name)]
        else:
            found = [i for i, g in enumerate(names) if g.rsplit("_", 1)[0] == name]
        if not found:
            links = sorted({g.rsplit("_", 1)[0] for g in names} | set(self.robot.named_frames))
            raise ArgError(f"{self.name}: '{name}' is neither a frame, a link with collision geometry nor a "
                           f"geometry of {self.robot.name}{did_you_mean(name, links)}")
        joints = {objs[i].parentJoint for i in found}
        if len(joints) != 1:
            raise ArgError(f"{self.name}: '{name}' has geometries on several joints; name one link")
        pts = np.vstack([_points(objs[i]) for i in found])
        import coal

        vec = coal.StdVec_Vec3s()
        for p in pts:
            vec.append(p)
        hull = coal.ConvexBase.convexHull(vec, False, None)
        self._hulls.append((joints.pop(), hull, name))
        self._bodies[name] = len(self._hulls) - 1
        return self._bodies[name]

    @command("addPair", Arg("body1", Word()), Arg("body2", Word()),
             help="Keep two bodies apart: the robot file's frames (left_hand, chest, waist: every geometry of the "
                  "frame's joint), link names (all their collision geometries) or geometry names.")
    def add_pair(self, body1: str, body2: str) -> None:
        a, b = self._body(body1), self._body(body2)
        if a == b or (a, b) in self.pairs or (b, a) in self.pairs:
            raise ArgError(f"{self.name}: the pair {body1} - {body2} is already kept apart (or is one body)")
        if self._hulls[a][0] == self._hulls[b][0]:
            raise ArgError(f"{self.name}: {body1} and {body2} move with one joint: their distance never changes")
        self.pairs.append((a, b))
        self.distances.invalidate()
        self.notify_changed()

    @command("listPairs", help="The pairs kept apart and their last distances.")
    def list_pairs(self) -> str:
        if not self.pairs:
            return f"{self.name}: no pair"
        d = self._d if self._d.size == len(self.pairs) else [math.nan] * len(self.pairs)
        return "\n".join(f"  {self._hulls[a][2]} - {self._hulls[b][2]}: {x:.4f} m" for (a, b), x in zip(self.pairs, d))

    def _distances(self, t: int) -> np.ndarray:
        """Distances, witness points and the rows nᵀ(J_p2 − J_p1), for the pairs, at the state."""
        s = self.position(t)
        m, data = self.model, self.data
        if s.shape != (m.nv,):
            raise ArgError(f"{self.name}.position must be the robot state (size {m.nv}), got size {s.size}")
        q = self.robot.state_to_q(s, self._q)
        k = len(self.pairs)
        if self._J.shape != (k, m.nv):
            self._J = np.zeros((k, m.nv))
            self._d = np.zeros(k)
        if not k:
            return self._d
        import coal

        pin.computeJointJacobians(m, data, q)
        req = self._req
        res = self._res
        w = self._w
        for r, (a, b) in enumerate(self.pairs):
            ja, ha, _ = self._hulls[a]
            jb, hb, _ = self._hulls[b]
            Ma, Mb = data.oMi[ja], data.oMi[jb]
            res.clear()
            d = coal.distance(ha, coal.Transform3s(Ma.rotation, Ma.translation),
                              hb, coal.Transform3s(Mb.rotation, Mb.translation), req, res)
            p1, p2 = res.getNearestPoint1(), res.getNearestPoint2()
            gap = p2 - p1
            norm = math.sqrt(float(gap @ gap))
            n = gap / norm if norm > 1e-9 else np.array(res.normal)
            self._d[r] = d
            # the row n^T (J_p2 - J_p1), J_p = J_v - [p - o]x J_w the world velocity of a point p of a body whose
            # joint is at o: n^T J_p = n^T J_v + ((p - o) x n)^T J_w (three products, no 3 x nv cross product)
            row = self._J[r]
            w[:3] = n
            w[3:] = _cross(p2 - Mb.translation, n)
            np.dot(w, pin.getJointJacobian(m, data, jb, pin.LOCAL_WORLD_ALIGNED), out=row)
            w[:3] = -n
            w[3:] = _cross(n, p1 - Ma.translation)
            row += w @ pin.getJointJacobian(m, data, ja, pin.LOCAL_WORLD_ALIGNED)
        low = float(self._d.min())
        if low < self.min_distance:
            self.min_distance = low
        return self._d

    def _compute_jacobian(self, t: int) -> np.ndarray:
        self.distances(t)
        return self._J

    def _compute_bounds(self, t: int) -> MultiBounds:
        d = self.distances(t)
        k = self.controlGain(t) / self._dt(t)
        vmax = self.maxApproachSpeed(t)
        if not vmax > 0:
            raise ArgError(f"{self.name}.maxApproachSpeed must be > 0 (m/s; inf for no cap), got {vmax}")
        lo = np.clip(-(d - self.safetyDistance(t)) * k, -vmax, vmax)
        return MultiBounds(lo, np.full(d.size, math.inf))

    def summary(self) -> dict[str, Any] | None:
        if not math.isfinite(self.min_distance):
            return None
        return {"self_collision_min_distance_m": self.min_distance,
                "self_collision_safety_distance_m": float(self.safetyDistance.value)}


def _cross(a: np.ndarray, b: np.ndarray) -> tuple[float, float, float]:
    """a x b of two 3-vectors (np.cross takes 10 us on them: it is written for arrays of vectors)."""
    a0, a1, a2 = a.tolist()
    b0, b1, b2 = b.tolist()
    return (a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0)
