"""What the simulated robot counts as it ticks, and its part of the run summary (`--summary out.json`).

The `Device` adds to a `DeviceFigures` in its tick (a fall, the lowest base, the ticks whose control was
limited, where the tick's time went; the held ticks are its `FaultHold`'s); `device_summary` turns it, the
device's tick loop's pacing figures (`TickLoop`: paced and late ticks, the wall clock) and the simulator's
final state into the dict the summary merges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol


class Summarised(Protocol):
    """What `device_summary` reads of the robot it summarises (the Device; no import of it: the Device
    imports this module)."""

    figures: DeviceFigures
    loop: Any  # its TickLoop: the pacing's figures
    ticks: int
    dt: float
    sim: Any  # its Simulation
    robot: Any
    realtime: bool
    fault_hold: Any  # its FaultHold: the held ticks per kind


@dataclass
class DeviceFigures:
    """The Device's counters over a session (all ticks of every `play` and background run)."""

    fell: bool = False
    fall_tick: int | None = None  # the first tick the robot was down
    base_height_min: float = math.inf  # the lowest base height seen (m)
    velocity_limited_ticks: int = 0  # ticks whose joint velocities were clipped
    position_limited_ticks: int = 0  # ticks with a joint clearly beyond a position limit (clipped)
    wall_s: float = 0.0  # inside the ticks (compute)
    control_s: float = 0.0  # pulling the control: the whole graph, SOT included
    physics_s: float = 0.0  # MuJoCo's sub-steps
    output_s: float = 0.0  # the video frame and the viewer

    def reset_times(self) -> None:
        """Time from zero (a benchmark's measured part)."""
        self.wall_s = self.control_s = self.physics_s = self.output_s = 0.0


def device_summary(dev: Summarised) -> dict[str, Any]:
    """The run figures of `dev`: `wall_time_s` is the wall clock while the robot played or ran (pacing
    included) and `realtime_factor` simulated over wall time; `compute_time_s` is the time inside the ticks
    and `compute_realtime_factor` simulated over it (how far faster than real time the computation goes)."""
    f, loop = dev.figures, dev.loop
    sim_time = dev.ticks * dev.dt
    per = (1e6 / dev.ticks) if dev.ticks else 0.0
    sim = dev.sim
    base = sim.data.qpos[sim.mj.root_qpos: sim.mj.root_qpos + 2]
    return {
        "robot": dev.robot.name,
        "ticks": dev.ticks,
        "dt_s": dev.dt,
        "sim_time_s": sim_time,
        "wall_time_s": loop.run_wall_s,
        "realtime_factor": sim_time / loop.run_wall_s if loop.run_wall_s > 0 else None,
        "compute_time_s": f.wall_s,
        "compute_realtime_factor": sim_time / f.wall_s if f.wall_s > 0 else None,
        "realtime": dev.realtime,
        "fell": f.fell,
        "fall_tick": f.fall_tick,
        "base_height_min_m": f.base_height_min,
        "base_height_final_m": sim.base_height(),
        "base_xy_final_m": [float(base[0]), float(base[1])],
        "late_ticks": loop.late_ticks,
        "paced_ticks": loop.paced_ticks,
        "worst_lateness_ms": 1e3 * loop.worst_lateness_s,
        "tick_us": {
            "total": f.wall_s * per,
            "graph_and_sot": f.control_s * per,
            "physics": f.physics_s * per,
            "video_and_viewer": f.output_s * per,
        },
        "nonfinite_control_ticks": dev.fault_hold.ticks["nonfinite"],
        "velocity_limited_ticks": f.velocity_limited_ticks,
        "position_limited_ticks": f.position_limited_ticks,
    }
