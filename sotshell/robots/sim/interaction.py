"""What a person did to the simulated robot and how the robot answered: the `force` section of `--summary`.

The Device opens a phase at each of the person's commands (pull, hold, lead, release) and samples, every tick
after the physics, the force the person applies and the grip point's position and velocity (MuJoCo's, not
the controller's); each body has its own phases (two hands, two at once). A phase's steady state is its
second half: the mean force, the mean velocity, the speed along the force. After a release the drift is how
far the point moved from where it was let go, over the next `drift_window_s` (in the world, and relative to the
robot's base: a robot that sways or settles carries its hands along). `feet_moved_m` is the largest
horizontal distance of a sole from where it was at the first person command: the feet's slip while standing
(a walk moves them on purpose). With a force integrator in the graph (IntegratorForceExact /
IntegratorForce), the expected speed f/B uses its translational friction B (the mean of its first three
diagonal entries).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ...graph.pool import Pool
    from .simulation import Simulation


@dataclass
class Phase:
    kind: str  # pull, hold, lead, release
    body: str
    start_s: float
    times: list[float] = field(default_factory=list)
    forces: list[np.ndarray] = field(default_factory=list)
    where: tuple[int, int] = (-1, -1)  # (MuJoCo body, site) of the grip point
    points: list[np.ndarray] = field(default_factory=list)
    velocities: list[np.ndarray] = field(default_factory=list)
    bases: list[np.ndarray] = field(default_factory=list)  # the robot's base (free-flyer) position


class InteractionLog:
    """Phases of the person's interaction, sampled once per tick."""

    drift_window_s = 2.0

    def __init__(self, sim: Simulation) -> None:
        self.sim = sim
        self.phases: list[Phase] = []
        self._current: dict[str, Phase] = {}  # each body's phase now (two hands: two phases at once)
        self._feet0: dict[str, tuple[int, np.ndarray]] = {}
        self.feet_slip = 0.0

    def begin(self, kind: str, body: str) -> None:
        if not self._feet0:
            for f in ("left_foot", "right_foot"):
                site = self.sim.mj.frame_sites.get(f)
                if site is not None:  # (the sole's site, and where it was)
                    self._feet0[f] = (site, self.sim.frame_position(f))
        ph = Phase(kind, body, self.sim.time, where=self.sim.grip_site(body))
        self.phases.append(ph)
        self._current[body] = ph

    def sample(self) -> None:
        """After a tick's physics: each body's current phase (force, point, velocity); the feet's slip."""
        if not self._current:
            return
        sim = self.sim
        person = sim.person
        rq = sim.mj.root_qpos
        base = sim.data.qpos[rq : rq + 3].copy()
        for ph in self._current.values():
            bid, site = ph.where
            g = person.grips.get(bid)
            f = g.force.copy() if g is not None else np.zeros(3)  # (released, or a pull that ended: none)
            ph.times.append(sim.time)
            ph.forces.append(f)
            ph.points.append(person.point(bid, site))
            ph.velocities.append(person.point_velocity(bid, site))
            ph.bases.append(base)
        site_xpos = sim.data.site_xpos
        for site, p0 in self._feet0.values():
            p = site_xpos[site]
            d = math.hypot(p[0] - p0[0], p[1] - p0[1])
            if d > self.feet_slip:
                self.feet_slip = d

    def summary(self, pool: Pool | None = None) -> dict[str, Any]:
        b = _friction(pool) if pool is not None else None
        out: list[dict[str, Any]] = []
        for ph in self.phases:
            n = len(ph.times)
            if n == 0:
                continue
            half = slice(n // 2, n)
            f = np.mean(ph.forces[half], axis=0)
            v = np.mean(ph.velocities[half], axis=0)
            fn = float(np.linalg.norm(f))
            item: dict[str, Any] = {"kind": ph.kind, "body": ph.body, "start_s": round(ph.start_s, 3),
                                    "duration_s": round(ph.times[-1] - ph.start_s, 3)}
            if ph.kind == "release":
                p0, b0 = ph.points[0], ph.bases[0]
                k = sum(1 for t in ph.times if t - ph.times[0] <= self.drift_window_s)
                item["drift_m"] = round(float(max(np.linalg.norm(p - p0) for p in ph.points[:k])), 5)
                # the same relative to the robot's base (a robot that sways or settles moves its hands too)
                item["drift_from_base_m"] = round(float(max(np.linalg.norm((p - b) - (p0 - b0)) for p, b in
                                                            zip(ph.points[:k], ph.bases[:k]))), 5)
                item["drift_window_s"] = round(min(self.drift_window_s, ph.times[-1] - ph.times[0]), 3)
            else:
                item["force_N"] = [round(float(x), 3) for x in f]
                item["velocity_m_s"] = [round(float(x), 5) for x in v]
                if fn > 1e-9:
                    along = float(v @ f) / fn
                    item["speed_along_force_m_s"] = round(along, 5)
                    if b:
                        item["f_over_B_m_s"] = round(fn / b, 5)
                        item["speed_over_f_over_B"] = round(along / (fn / b), 4)
            out.append(item)
        return {"phases": out, "friction_B": b, "feet_moved_m": round(self.feet_slip, 5)}


    def report(self, pool: Pool | None = None) -> str:
        """The summary as lines of text, one per phase."""
        s = self.summary(pool)
        lines = []
        for ph in s["phases"]:
            head = f"{ph['start_s']:6.2f} s  {ph['kind']:7s} {ph['body']} ({ph['duration_s']:.2f} s)"
            if ph["kind"] == "release":
                lines.append(f"{head}: drift {1e3 * ph['drift_m']:.1f} mm over {ph['drift_window_s']:.2f} s "
                             f"({1e3 * ph['drift_from_base_m']:.1f} mm from the robot's base)")
                continue
            f = ph["force_N"]
            line = f"{head}: force ({f[0]:.2f}, {f[1]:.2f}, {f[2]:.2f}) N"
            if "speed_along_force_m_s" in ph:
                line += f", speed along it {ph['speed_along_force_m_s']:.4f} m/s"
            if "f_over_B_m_s" in ph:
                line += f" against f/B = {ph['f_over_B_m_s']:.4f} (x {ph['speed_over_f_over_B']:.3f})"
            lines.append(line)
        lines.append(f"feet moved {1e3 * s['feet_moved_m']:.1f} mm" +
                     (f", friction B = {s['friction_B']:g} N.s/m" if s["friction_B"] else ""))
        return "\n".join(lines)


def _friction(pool: Pool) -> float | None:
    """The translational friction of the first force integrator of the graph (None without one)."""
    for e in pool.entities.values():
        if e.class_name in ("IntegratorForceExact", "IntegratorForce"):
            fr = getattr(e, "friction", None)
            B = fr.value if fr is not None else None
            if isinstance(B, np.ndarray) and B.ndim == 2 and B.shape[0] >= 3:
                return float(np.mean(np.diag(B)[:3]))
    return None
