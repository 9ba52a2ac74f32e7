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
from . import compiled
from .inequality import BoundedTask
from .row_kernel import BoundKernel, Stale, keeps_methods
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
        self._feet = np.zeros((0, 4))  # the feet's poses of the last polygon, stacked (4 rows each)
        self._feet_now = np.zeros((0, 4))
        self._feet_diff = np.zeros((0, 4))
        self._nc = np.zeros(0)  # n_iᵀ c_xy of the last bounds
        # the bounds, kept from tick to tick: the lower ones never change (-inf), the upper ones are written in
        # place (the rows of missing edges stay +inf)
        self._lo_b = np.full(ROWS, -math.inf)
        self._hi_b = np.full(ROWS, math.inf)
        self._bounds_value = MultiBounds(self._lo_b, self._hi_b)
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
        # (every signal read here is a dependency: pulled already, read by its value)
        contact = self.contact.value
        if contact.shape != (2,):
            raise ArgError(f"{self.name}.contact must be [2](left,right), got a vector of size {contact.size}")
        left, right = contact[0] > 0.5, contact[1] > 0.5
        feet = (self.leftFoot.value, self.rightFoot.value) if left and right else \
            (self.leftFoot.value,) if left else (self.rightFoot.value,) if right else ()
        if not feet:
            raise ArgError(f"{self.name}: no foot in contact (contact is (0,0)): no support polygon")
        rows = 4 * len(feet)
        now = self._feet_now
        if now.shape[0] != rows:
            now = self._feet_now = np.empty((rows, 4))
            self._feet_diff = np.empty((rows, 4))
        np.concatenate(feet, out=now)
        if self._hull is not None and self._feet.shape == now.shape and self._feet_held(now):
            return self._hull  # the feet have not moved (held): the same polygon
        pts = [self._corners @ M[:2, :2].T + M[:2, 3] for M in feet]
        hull = convex_hull(np.vstack(pts))
        n, d = edges(hull)
        self._n, self._d = n, d
        self._nc = np.empty(n.shape[0])
        self._hull, self._feet = hull, now.copy()
        return hull

    def _feet_held(self, now: np.ndarray) -> bool:
        """Whether every entry of the feet's poses is within HULL_TOL of the last polygon's (compiled where the
        kernel can read the arrays: control/compiled/bounds_kernel.c)."""
        kernel = compiled.bounds()
        if kernel is not None:
            try:
                return kernel.feet_held(now, self._feet, HULL_TOL)
            except ValueError:
                pass
        diff = np.subtract(now, self._feet, out=self._feet_diff)
        return bool(np.abs(diff, out=diff).max() <= HULL_TOL)

    def _distance(self, t: int) -> float:
        c = self.com(t)
        self.polygon(t)
        return self._track(float(np.min(self._d - self._n @ c[:2])))

    def _track(self, dist: float) -> float:
        if dist < self.min_distance:
            self.min_distance = dist
        return dist

    def _compute_jacobian(self, t: int) -> np.ndarray:
        Jc = self.Jcom.value  # (a dependency, as the polygon: pulled already)
        if Jc.ndim != 2 or Jc.shape[0] < 2:
            raise ArgError(f"{self.name}.Jcom must be the CoM's 3 x nv Jacobian, got a matrix of shape {Jc.shape}")
        if self._J.shape != (ROWS, Jc.shape[1]):
            self._J = np.zeros((ROWS, Jc.shape[1]))
        self._jacobian_rows(Jc, self._J)
        return self._J

    def _jacobian_rows(self, Jc: np.ndarray, out: np.ndarray) -> None:
        """n_iᵀ J_c,xy into the first rows of out (ROWS x nv), one per edge, 0 on the others: the `jacobian` output
        and the compiled stack's kernel write through it. By the compiled kernel where it can read the arrays,
        else by numpy: the same two products and sum (n_i0·J_c,x + n_i1·J_c,y), the same bits."""
        n = self._n
        k = n.shape[0]
        nv = out.shape[1]
        kernel = compiled.bounds()
        if kernel is not None and Jc.shape[1] == nv:
            try:
                kernel.polygon_jacobian(n, k, Jc, nv, out)
                return
            except ValueError:
                pass
        rows = out[:k]
        np.multiply(n[:, :1], Jc[0], out=rows)
        rows += n[:, 1:2] * Jc[1]
        out[k:] = 0.0

    def _compute_bounds(self, t: int) -> MultiBounds:
        # (every signal read here is a dependency, as the CoM, the polygon, margin and controlGain: pulled already)
        self._upper_bounds(self.com.value, self.margin.value, self._scale(t), self._hi_b)
        return self._bounds_value

    def _scale(self, t: int) -> float:
        """K = controlGain/dt (dt checked)."""
        dt = self.dt.value
        return self.controlGain.value / (dt if dt > 0 and math.isfinite(dt) else self._dt(t))

    def _upper_bounds(self, c: np.ndarray, margin: float, scale: float, hi: np.ndarray) -> None:
        """(d_i − margin − n_iᵀ c_xy)·scale into hi's first rows (one per edge), +inf on the others, the CoM's
        smallest distance to an edge tracked: the `task` output and the compiled stack's kernel write through
        it. By the compiled kernel where it can read the arrays, else by numpy: the same operations in the same
        order (n_iᵀ c = n_i0·c_x + n_i1·c_y), the same bits."""
        if c.ndim != 1 or c.shape[0] < 2:
            raise ArgError(f"{self.name}.com must be the CoM (a 3-vector), got a value of shape {c.shape}")
        n, nc, d = self._n, self._nc, self._d
        k = n.shape[0]
        kernel = compiled.bounds()
        if kernel is not None:
            try:
                self._track(kernel.polygon_upper(n, d, c, k, margin, scale, hi))
                return
            except ValueError:
                pass
        np.multiply(n[:, 0], c[0], out=nc)
        nc += n[:, 1] * c[1]
        row = hi[:k]
        np.subtract(d, nc, out=row)  # the distance to each edge
        self._track(float(row.min()))
        np.subtract(d, margin, out=row)
        row -= nc
        row *= scale
        hi[k:] = math.inf

    def _own_kernel(self) -> bool:
        return self._outputs_free() and keeps_methods(
            self, TaskSupportPolygon, "_polygon", "_compute_jacobian", "_compute_bounds", "_jacobian_rows",
            "_upper_bounds", "_scale")

    def bound_kernel(self, n: int) -> BoundKernel | None:
        return _PolygonRows(self) if self._own_kernel() else None

    def summary(self) -> dict[str, Any] | None:
        if not math.isfinite(self.min_distance):
            return None
        return {"support_polygon_min_margin_m": self.min_distance}


class _PolygonRows(BoundKernel):
    """TaskSupportPolygon in a compiled stack: the polygon of the feet (`_polygon`), its edges' rows
    (`_jacobian_rows`) and upper bounds (`_upper_bounds`), the task's own, from its inputs."""

    __slots__ = ()

    def __init__(self, task: TaskSupportPolygon) -> None:
        super().__init__(task, ROWS)

    def write(self, t: int) -> None:
        f: TaskSupportPolygon = self.feature  # type: ignore[assignment]
        Jc = f.Jcom.value
        if Jc.ndim != 2 or Jc.shape[0] < 2 or Jc.shape[1] != self.J.shape[1]:
            raise Stale  # (the general path names the size)
        f._polygon(t)
        f._jacobian_rows(Jc, self.J)
        f._upper_bounds(f.com.value, f.margin.value, f._scale(t), self.hi)
