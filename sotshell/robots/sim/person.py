"""A person in the simulation: hands holding robot bodies, as springs–dampers or as a constant pull.

A grip acts at a point of a body: a named frame of the robot description (`left_hand`: its frame's origin) or
a MuJoCo body (its origin, e.g. `wrist_left_ft_link`, the wrist's force sensor). Two kinds:

* hold: F = k (p − x) − d ẋ_rel, from the grip point x to an anchor p that the person moves at a velocity
  (`lead`), ẋ_rel = ẋ − ṗ; the force follows the robot's motion (a person guiding a hand);
* pull: a constant world force for a duration (a person pulling with a given force).

Each physics sub-step the forces are written into MuJoCo's `xfrc_applied` of the body, as the force at the
body's centre of mass plus the torque (x − c) × F, i.e. exactly the force at the grip point.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

__all__ = ["Grip", "Person"]


@dataclass
class Grip:
    """One hand of the person on one body."""

    body: int
    site: int  # a frame's site, or -1: the body's origin
    kind: str  # "hold" or "pull"
    anchor: np.ndarray = field(default_factory=lambda: np.zeros(3))
    anchor_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))
    stiffness: float = 0.0
    damping: float = 0.0
    force: np.ndarray = field(default_factory=lambda: np.zeros(3))  # the force of a pull; the last applied
    end: float = float("inf")  # simulated time when a pull stops


class Person:
    """The grips of a person on a simulation's bodies; `apply` writes their forces for one sub-step."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.model, self.data = model, data
        self.grips: dict[int, Grip] = {}
        self._vel = np.zeros(6)

    def point(self, body: int, site: int) -> np.ndarray:
        """A grip point in the world: a site's origin, or the body's (site -1)."""
        d = self.data
        return (d.site_xpos[site] if site >= 0 else d.xpos[body]).copy()

    def point_velocity(self, body: int, site: int) -> np.ndarray:
        """A grip point's velocity in the world (from the body's spatial velocity)."""
        d = self.data
        mujoco.mj_objectVelocity(self.model, d, mujoco.mjtObj.mjOBJ_BODY, body, self._vel, 0)
        w, v = self._vel[:3], self._vel[3:]
        return v + _cross(w, self.point(body, site) - d.xpos[body])

    def hold(self, body: int, site: int, anchor: np.ndarray, k: float, d: float) -> Grip:
        g = Grip(body, site, "hold", np.array(anchor, float), np.zeros(3), float(k), float(d))
        self.grips[body] = g
        return g

    def pull(self, body: int, site: int, force: np.ndarray, end: float) -> Grip:
        g = Grip(body, site, "pull", force=np.array(force, float), end=end)
        self.grips[body] = g
        return g

    def release(self, body: int) -> Grip | None:
        g = self.grips.pop(body, None)
        if g is not None:
            self.data.xfrc_applied[body] = 0.0
        return g

    def clear(self) -> None:
        self.grips.clear()

    def apply(self, dt: float) -> None:
        """Write every grip's force into xfrc_applied (zeroing its body first), then move the anchors by dt.
        A pull whose time is over is released."""
        d = self.data
        t = d.time + 1e-9
        for body, g in list(self.grips.items()):
            if g.kind == "pull":
                if t >= g.end:
                    self.release(body)
                    continue
                f = g.force
            else:
                x = self.point(g.body, g.site)
                xd = self.point_velocity(g.body, g.site)
                f = g.stiffness * (g.anchor - x) + g.damping * (g.anchor_velocity - xd)
                g.force = f
                g.anchor += g.anchor_velocity * dt
            x = d.site_xpos[g.site] if g.site >= 0 else d.xpos[body]
            c = d.xipos[body]
            rx, ry, rz = x[0] - c[0], x[1] - c[1], x[2] - c[2]
            fx, fy, fz = f
            w = d.xfrc_applied[body]
            w[:3] = f
            w[3] = ry * fz - rz * fy  # (x − c) × F, in scalars (the hot path: each sub-step)
            w[4] = rz * fx - rx * fz
            w[5] = rx * fy - ry * fx


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of 3-vectors (np.cross costs ~10 µs of axis handling for this)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])
