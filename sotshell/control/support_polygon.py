"""`TaskSupportPolygon`: the CoM's ground projection kept inside the support polygon of the feet in contact.

    new TaskSupportPolygon taskPolygon
    plug dyn.com taskPolygon.com
    plug dyn.Jcom taskPolygon.Jcom
    plug dyn.lf taskPolygon.leftFoot
    plug dyn.rf taskPolygon.rightFoot
    set taskPolygon.contact [2](1,1)          # which feet touch the ground (left, right)
    set taskPolygon.margin 0.02               # m, inside every edge
    set taskPolygon.dt 0.005
    sot.push taskPolygon                      # below the feet, above the hands

The polygon is the convex hull of the soles of the feet in contact (the robot file's box soles, `[feet]`
sole_size and sole_center, placed by the foot frames), recomputed every tick from the feet's poses: not a
fixed box. Each edge i, outward normal n_i and offset d_i (n_iᵀ p <= d_i inside), gives one bound on the CoM's
horizontal velocity: n_iᵀ J_c,xy q̇ <= (d_i − margin − n_iᵀ c_xy)·K with K = controlGain/dt, so the CoM
may approach an edge to the margin at most in one period scaled by the gain. The task has a fixed number of
rows (8, the most edges of the hull of two rectangles): the rows of missing edges are inert (0 ≤ +inf).

Outputs: `task` (the bounds), `jacobian`, `polygon` (its vertices, one per row, counter-clockwise), and
`distance`: the CoM's signed distance to the polygon's boundary (positive inside); its smallest value over
the run is in the run summary (`support_polygon_min_margin_m`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ArgError
from ..graph import types
from ..graph.signal import Signal
from ..language.multibound import MultiBounds
from .inequality import BoundedTask
from .task import Task

if TYPE_CHECKING:
    from ..graph.pool import Pool

ROWS = 8  # edges of the hull of two rectangles, at most
HULL_TOL = 1e-4  # feet that moved less than this (m, and in their rotation entries) keep the last polygon


def convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull of 2-D points, counter-clockwise, without collinear points (Andrew's monotone chain)."""
    pts = sorted(map(tuple, np.round(points, 12)))
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o: tuple, a: tuple, b: tuple) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple] = []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple] = []
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1])


def edges(hull: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit normals (k x 2) and offsets (k) of a counter-clockwise polygon: nᵀp <= d inside."""
    a = hull
    b = np.roll(hull, -1, axis=0)
    t = b - a
    n = np.stack((t[:, 1], -t[:, 0]), axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return n, np.einsum("ij,ij->i", n, a)


class TaskSupportPolygon(BoundedTask):
    """n_iᵀ J_c,xy q̇ <= (d_i − margin − n_iᵀ c_xy)·controlGain/dt for each edge of the feet's support polygon."""

    class_name = "TaskSupportPolygon"
    doc = "CoM inside the support polygon of the feet in contact (a margin inside each edge), as bounds"

    def __init__(self, name: str, pool: Pool) -> None:
        self.com = None
        Task.__init__(self, name, pool)
        from ..robots.dynamic import robot_of

        feet = robot_of(pool).description.feet
        sx, sy = feet.sole_size[0] / 2, feet.sole_size[1] / 2
        cx, cy = feet.sole_center
        self._corners = np.array([[cx + sx, cy + sy], [cx - sx, cy + sy], [cx - sx, cy - sy], [cx + sx, cy - sy]])
        self.com = self.add_input("com", types.VECTOR, doc="the CoM (dyn.com)")
        self.Jcom = self.add_input("Jcom", types.MATRIX, doc="its Jacobian (dyn.Jcom)")
        self.leftFoot = self.add_input("leftFoot", types.HOMO, doc="the left sole's pose (dyn.lf)")
        self.rightFoot = self.add_input("rightFoot", types.HOMO, doc="the right sole's pose (dyn.rf)")
        self.contact = self.add_input("contact", types.VECTOR, default=np.ones(2),
                                      doc="which feet are in contact, (left, right): 1 or 0 (default both)")
        self.margin = self.add_input("margin", types.DOUBLE, default=0.01, doc="kept inside every edge (m)")
        self.dt = self.add_input("dt", types.DOUBLE, doc="the control period (s)")
        self.polygon = self.add_output("polygon", types.MATRIX, self._polygon,
                                       (self.leftFoot, self.rightFoot, self.contact),
                                       doc="the support polygon's vertices (k x 2, counter-clockwise)")
        self.distance = self.add_output("distance", types.DOUBLE, self._distance, (self.com, self.polygon),
                                        doc="the CoM's signed distance to the polygon's boundary (inside > 0)")
        self.task = self.add_output("task", types.MULTIBOUND, self._compute_bounds, (),
                                    doc="bounds on J q̇ (MultiBound)")
        self.error.set_deps([self.com])
        self._J = np.zeros((ROWS, 0))
        self._n = np.zeros((0, 2))
        self._d = np.zeros(0)
        self._key: tuple = ()
        self.min_distance = math.inf
        self._hull: np.ndarray | None = None
        self._feet: list[np.ndarray] = []
        self._bounded_deps()

    def bound_signals(self) -> list[Signal]:
        if self.com is None:
            return []
        return [self.com, self.polygon, self.margin, self.dt, self.controlGain]

    def jacobian_signals(self) -> list[Signal]:
        if self.com is None:
            return []
        return [self.Jcom, self.polygon]

    def _compute_error(self, t: int) -> np.ndarray:
        if self.com is None:
            return super()._compute_error(t)
        return self.com(t)

    def _polygon(self, t: int) -> np.ndarray:
        pts = []
        contact = self.contact(t)
        if contact.shape != (2,):
            raise ArgError(f"{self.name}.contact must be [2](left,right), got a vector of size {contact.size}")
        feet = [foot(t) for on, foot in zip(contact.tolist(), (self.leftFoot, self.rightFoot)) if on > 0.5]
        if self._hull is not None and len(feet) == len(self._feet) and all(
                np.abs(M - P).max() <= HULL_TOL for M, P in zip(feet, self._feet)):
            return self._hull  # the feet have not moved (held): the same polygon
        for M in feet:
            pts.append(self._corners @ M[:2, :2].T + M[:2, 3])
        if not pts:
            raise ArgError(f"{self.name}: no foot in contact (contact is (0,0)): no support polygon")
        hull = convex_hull(np.vstack(pts))
        n, d = edges(hull)
        self._n, self._d = n, d
        self._hull, self._feet = hull, [M.copy() for M in feet]
        return hull

    def _distance(self, t: int) -> float:
        c = self.com(t)
        self.polygon(t)
        dist = float(np.min(self._d - self._n @ c[:2]))
        if dist < self.min_distance:
            self.min_distance = dist
        return dist

    def _compute_jacobian(self, t: int) -> np.ndarray:
        Jc = self.Jcom(t)
        self.polygon(t)
        k = self._n.shape[0]
        if self._J.shape != (ROWS, Jc.shape[1]):
            self._J = np.zeros((ROWS, Jc.shape[1]))
        self._J[:k] = self._n @ Jc[:2]
        self._J[k:] = 0.0
        return self._J

    def _compute_bounds(self, t: int) -> MultiBounds:
        c = self.com(t)
        self.polygon(t)
        self.distance(t)
        k = self._n.shape[0]
        gain = self.controlGain(t) / self._dt(t)
        hi = np.full(ROWS, math.inf)
        hi[:k] = (self._d - self.margin(t) - self._n @ c[:2]) * gain
        return MultiBounds(np.full(ROWS, -math.inf), hi)

    def summary(self) -> dict[str, Any] | None:
        if not math.isfinite(self.min_distance):
            return None
        return {"support_polygon_min_margin_m": self.min_distance}

