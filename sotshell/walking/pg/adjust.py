"""The step adjustment applied to the engine each tick: the law of :mod:`..step_adjustment` on the measured DCM.

Apart from the entity because it keeps its own state (the swing it adjusts and what it gave that swing so far)
and reads nothing but the engine and the DCM offset it is handed.
"""

from __future__ import annotations

import math

import numpy as np

from ..generator import WalkingPatternGenerator
from ..step_adjustment import StepAdjustmentGains, adjust_footstep, cut_double_support, held_lift_off
from .record import WalkRecord

__all__ = ["StepAdjuster"]


class StepAdjuster:
    """Moves the swing under way where the measured DCM will be (`tick`), counting what it did in a record."""

    def __init__(self, gains: StepAdjustmentGains) -> None:
        self.gains = gains
        self._key: tuple[str, int] | None = None  # the swing adjusted: (foot, lift-off tick)
        self._done = np.zeros(2)  # the shift given to that swing so far (world x, y)
        self._carry_done = np.zeros(2)
        self._early = False
        self._held = 0.0  # s the double support under way has been held (`hold`)
        self._hold_key: tuple[str, float, float] | None = None  # its next step (foot, x, y)

    def hold(self, e: WalkingPatternGenerator, force: np.ndarray | None, rec: WalkRecord,
             dcm_offset: np.ndarray | None = None) -> None:
        """In a double support, hold the next lift-off while the external force ``force`` (world; the
        observer's) pushes the robot toward the foot that will carry it, or, at the lift-off, while the DCM
        offset ``dcm_offset`` (world; stab.dcmerror) is beyond the plan's toward it (`held_lift_off`)."""
        if e.contact_phase != 0:
            self._hold_key = None
            return
        coming = e.coming_lift_off()
        if coming is None:
            return
        st, remaining, feet = coming
        key = (st.foot, st.x, st.y)
        if key != self._hold_key:
            self._hold_key = key
            self._held = 0.0
        stance = 1 if st.foot == "left" else 0  # the foot that will carry the robot
        yaw = float(feet[0, 3]) + 0.5 * math.remainder(float(feet[1, 3]) - float(feet[0, 3]), 2.0 * math.pi)
        side = (-math.sin(yaw), math.cos(yaw))  # the feet's sideways axis, toward the left
        sign = 1.0 if (feet[stance, 0] - feet[1 - stance, 0]) * side[0] + \
            (feet[stance, 1] - feet[1 - stance, 1]) * side[1] > 0.0 else -1.0
        more = held_lift_off(force, (sign * side[0], sign * side[1]), remaining, self._held, e.dt, self.gains,
                             dcm_offset)
        if more is None:
            return
        if e.hold_lift_off(more, self.gains.hold_zmp_back if self._held == 0.0 else 0.0):
            if self._held == 0.0:
                rec.held_lift_offs += 1
            self._held += more
            rec.held_s += more

    def tick(self, e: WalkingPatternGenerator, t: int, err: np.ndarray, rec: WalkRecord) -> None:
        """The law on the DCM offset ``err`` (world x, y), applied to the swing under way at tick ``t`` (in a
        double support: the next lift-off brought forward, when the robot's gains say so)."""
        if e.contact_phase == 0:
            ds = e.double_support()
            if ds is not None:
                cut = cut_double_support(err, ds[1], self.gains)
                if cut is not None and e.start_next_step(cut):
                    rec.started_early += 1
            return
        if math.hypot(err[0], err[1]) <= self.gains.smallest_threshold:
            return  # the usual tick: nothing to do, nothing allocated
        sw = e.swing()
        if sw is None:
            return
        st, support, remaining, elapsed = sw
        key = (st.foot, t - int(round(elapsed / e.dt)))
        if key != self._key:
            self._key = key
            self._done[:] = 0.0
            self._carry_done[:] = 0.0
            self._early = False
        lim = e.limits
        # the footstep as planned before this swing's adjustments
        planned = (st.x - self._done[0], st.y - self._done[1], st.theta)
        omega = math.sqrt(9.81 / e.com_height)
        plan_dcm = None
        if self.gains.step_timing > 0.0:  # the plan's DCM from the stance ZMP (the timing law counts its motion)
            plan_dcm = (e.com[0] + e.com_vel[0] / omega - e.zmp[0], e.com[1] + e.com_vel[1] / omega - e.zmp[1])
        law = adjust_footstep(st.foot, support, planned, err[:2], remaining, omega, self.gains,
                              lim.min_foot_distance, lim.foot_spacing, lim.max_step_length, plan_dcm)
        if law is None:
            return
        shift = np.array(law.shift) - self._done
        carry = np.array(law.carry) - self._carry_done
        early = law.remaining < remaining - 1e-9
        if float(np.hypot(*shift)) < 0.01 and float(np.hypot(*carry)) < 0.01 and not early:
            return
        quick = self.gains.recovery_swing if early else None
        e.adjust_swing(shift, law.remaining if early else None, carry, quick,
                       self.gains.recovery_double_support if early else math.inf)
        if not np.any(self._done) and not np.any(self._carry_done) and not self._early:
            rec.adjusted += 1
        if early and not self._early:
            rec.early += 1
            self._early = True
        self._done += shift
        self._carry_done += carry
        rec.max_shift = max(rec.max_shift, float(np.hypot(*self._done)), float(np.hypot(*self._carry_done)))
