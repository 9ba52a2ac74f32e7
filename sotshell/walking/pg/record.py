"""The record of a walk for `--summary`: steps, distance, the stance feet's slip, ZMP and CoM tracking, a fall.

Apart from the entity because it only reads (the references and the measured robot) and sums up; the entity
gives it, after each tick, the engine and what it measured (`WalkRecorder.tick`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from ...robots.model import RobotModel
    from ..generator import WalkingPatternGenerator

__all__ = ["WalkRecord", "WalkRecorder"]


class WalkRecord:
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
        self.anchor: list[tuple[float, float] | None] = [None, None]  # each stance foot's place (x, y)
        self.prev_phase = 0
        self.measured = False
        # step adjustment: steps whose footstep moved, those landed early, the largest shift (m)
        self.adjusted = 0
        self.early = 0
        self.max_shift = 0.0
        # steps started early from a double support (the next lift-off brought forward)
        self.started_early = 0
        # lift-offs held while the robot was pushed toward its next stance foot, and the time held (s)
        self.held_lift_offs = 0
        self.held_s = 0.0


class WalkRecorder:
    """Measures the robot (CoM, soles, base height from its state) and keeps the `WalkRecord` of its walks."""

    def __init__(self, robot: RobotModel, feet_frames: list[int]) -> None:
        self.robot = robot
        self.fids = feet_frames
        self.data = robot.model.createData()
        self.q = np.array(robot.reference_q)
        self.rec = WalkRecord()
        self.was_walking = False

    def walk_started(self) -> None:
        """A new walk: the steps count on, the distance and the feet's anchors start again."""
        self.rec.prev_phase = 0
        self.rec.start_xy = None
        self.rec.anchor = [None, None]

    def measure(self, state: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """Measured CoM, soles' positions (2, 3) and base height of the state (size nv): one kinematics pass
        (the CoM from its placements: `centerOfMass` given q would make a second one)."""
        m, d, q = self.robot.model, self.data, self.q
        self.robot.state_to_q(state, out=q)
        pin.forwardKinematics(m, d, q)
        feet = np.array([pin.updateFramePlacement(m, d, fid).translation for fid in self.fids])
        com = pin.centerOfMass(m, d, pin.KinematicLevel.POSITION, False)
        return com, feet, float(state[2])

    def tick(self, e: WalkingPatternGenerator, com: np.ndarray | None, feet: np.ndarray | None,
             base: float | None, zmp: np.ndarray | None) -> None:
        """One tick's figures: ``e`` the engine after the tick, the rest measured (None: not plugged)."""
        rec = self.rec
        if base is not None:
            rec.measured = True
            if base < self.robot.description.fall_height:
                rec.fell = True
        if not e.in_process:
            if self.was_walking and rec.start_xy is not None and rec.last_xy is not None:
                rec.distance += float(np.linalg.norm(rec.last_xy - rec.start_xy))
                rec.start_xy = None
            self.was_walking = False
            return
        self.was_walking = True
        xy = (com if com is not None else e.com)[:2].copy()
        if rec.start_xy is None:
            rec.start_xy = xy
        rec.last_xy = xy
        phase = e.contact_phase
        if rec.prev_phase != 0 and phase == 0:
            rec.steps += 1
        rec.prev_phase = phase
        # (the sums on plain floats: a tick's few numbers cost less that way than through numpy's small arrays)
        if com is not None:
            (c0, c1, c2), (r0, r1, r2) = com.tolist(), e.com.tolist()
            d0, d1, d2 = c0 - r0, c1 - r1, c2 - r2
            rec.com_sq += d0 * d0 + d1 * d1 + d2 * d2
            rec.com_n += 1
        if zmp is not None and zmp.shape == (3,):
            z0, z1 = float(zmp[0]), float(zmp[1])
            if z0 != 0.0 or z1 != 0.0:
                d0, d1 = z0 - float(e.zmp[0]), z1 - float(e.zmp[1])
                rec.zmp_sq += d0 * d0 + d1 * d1
                rec.zmp_n += 1
        if feet is not None:
            # a foot is in stance unless it is the swing foot of a single support
            swing = 1 if phase == 1 else (0 if phase == -1 else -1)
            for k in (0, 1):
                if k == swing:
                    rec.anchor[k] = None
                    continue
                a = rec.anchor[k]
                x, y = float(feet[k, 0]), float(feet[k, 1])
                if a is None:
                    rec.anchor[k] = (x, y)
                else:
                    slip = math.hypot(x - a[0], y - a[1])
                    if slip > rec.slip:
                        rec.slip = slip

    def summary(self, adjusting: bool) -> dict[str, Any]:
        """The walk's figures (None where the measurement was not plugged); ``adjusting``: the step adjustment
        was on and had its input."""
        rec = self.rec
        distance = rec.distance
        if self.was_walking and rec.start_xy is not None and rec.last_xy is not None:
            distance += float(np.linalg.norm(rec.last_xy - rec.start_xy))
        return {"walk": {
            "steps": rec.steps,
            "distance_m": round(distance, 4),
            "max_foot_slip_m": round(rec.slip, 5) if rec.measured else None,
            "zmp_error_rms_m": round(math.sqrt(rec.zmp_sq / rec.zmp_n), 5) if rec.zmp_n else None,
            "com_error_rms_m": round(math.sqrt(rec.com_sq / rec.com_n), 5) if rec.com_n else None,
            "fell": rec.fell if rec.measured else None,
            "step_adjustment": {"on": adjusting, "adjusted_steps": rec.adjusted,
                                "early_landings": rec.early, "max_shift_m": round(rec.max_shift, 4),
                                "early_lift_offs": rec.started_early, "held_lift_offs": rec.held_lift_offs,
                                "held_s": round(rec.held_s, 3)},
        }}
