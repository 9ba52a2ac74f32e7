"""Step adjustment: the law (a DCM offset -> a footstep shift, clamped to the step limits), the engine's
re-plan of the swing under way, and the pattern generator's command and summary (no physics: fast)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sotshell import Interpreter
from sotshell.walking import StepAdjustmentGains, WalkingPatternGenerator, adjust_footstep

OMEGA = math.sqrt(9.81 / 0.7)
GAINS = StepAdjustmentGains(threshold=0.04, gain=1.0, max_shift=0.12, max_width=0.35, shortest_swing=0.12,
                            latest=0.08, horizon=0.4, crossover=0.03, max_speed=10.0)
# G1-like: standing on the left foot at (0, 0.118), the right foot swings to (0.15, -0.119)
SUPPORT, PLANNED = (0.0, 0.118, 0.0), (0.15, -0.119, 0.0)
LIMITS = dict(min_foot_distance=0.08, foot_spacing=0.237, max_step_length=0.3)


def law(offset, remaining=0.3, gains=GAINS, foot="right", support=SUPPORT, planned=PLANNED):
    return adjust_footstep(foot, support, planned, offset, remaining, OMEGA, gains, **LIMITS)


def expected(offset, remaining, gains=GAINS):
    e = np.array(offset, dtype=float)
    n = float(np.linalg.norm(e))
    return e * (1.0 - gains.threshold / n) * math.exp(OMEGA * min(remaining, gains.horizon)) * gains.gain


def test_under_the_threshold_or_too_late_nothing_changes():
    assert law((0.0, -0.039)) is None
    assert law((0.03, 0.025)) is None  # |e| = 0.039
    assert law((0.0, -0.2), remaining=0.05) is None  # lands in less than `latest`


def test_along_the_sole_the_forward_threshold_holds_and_between_the_axes_the_ellipse():
    """A sole is longer than wide: with forward_threshold, a forward offset the ankles take is left alone (it
    decays by itself) while the same offset sideways moves the foot; what is counted is the part beyond the
    ellipse of the two thresholds, in the support foot's heading frame."""
    from dataclasses import replace

    from sotshell.walking.step_adjustment import threshold_along

    g = replace(GAINS, forward_threshold=0.07)
    assert law((0.06, 0.0), gains=g) is None
    assert law((0.06, 0.0)) is not None  # (the isotropic threshold acts on it)
    assert law((0.0, -0.06), gains=g) is not None
    a = law((0.09, 0.0), gains=g)
    grow = math.exp(OMEGA * min(0.3, g.horizon))
    assert a.predicted[0] == pytest.approx((0.09 - 0.07) * grow)
    assert threshold_along(1.0, 0.0, 0.0, g) == pytest.approx(0.07)
    assert threshold_along(0.0, 1.0, 0.0, g) == pytest.approx(0.04)
    assert threshold_along(0.0, 1.0, math.pi / 2, g) == pytest.approx(0.07)  # the support foot turned 90 deg
    r = threshold_along(1.0, 1.0, 0.0, g)
    assert (0.5 / 0.07**2 + 0.5 / 0.04**2) * r * r == pytest.approx(1.0)
    assert threshold_along(1.0, 0.0, 0.0, GAINS) == GAINS.threshold  # 0: the threshold alone


def test_an_outward_offset_moves_the_swing_foot_by_the_predicted_dcm():
    a = law((0.0, -0.05), remaining=0.3)
    want = expected((0.0, -0.05), 0.3)
    assert a is not None and not a.clamped
    assert a.shift == pytest.approx(tuple(want), abs=1e-12)
    assert a.predicted == pytest.approx(tuple(want), abs=1e-12)
    assert a.remaining == 0.3 and a.carry == (0.0, 0.0)
    # forward: the step lengthens; the prediction looks at most `horizon` ahead
    b = law((0.05, 0.0), remaining=0.7)
    assert b.shift[0] == pytest.approx(expected((0.05, 0.0), 0.4)[0]) and b.shift[1] == pytest.approx(0.0)


def test_the_shift_is_clamped_to_the_limits():
    # a large outward offset: max_shift (0.12), and the feet at most max_width (0.35) apart
    a = law((0.0, -0.2), remaining=0.3)
    assert a.clamped
    assert 0.118 - (PLANNED[1] + a.shift[1]) == pytest.approx(0.35)
    wide = law((0.0, -0.2), remaining=0.3, gains=StepAdjustmentGains(**{**GAINS.__dict__, "max_width": 1.0}))
    assert math.hypot(*wide.shift) == pytest.approx(0.12)
    # what the foot can still reach: max_speed x the time left
    slow = law((0.0, -0.2), remaining=0.1, gains=StepAdjustmentGains(**{**GAINS.__dict__, "max_speed": 0.3}))
    assert math.hypot(*slow.shift) == pytest.approx(0.03)
    # forward: the step stays within max_step_length of the side-by-side placement
    fwd = law((0.3, 0.0), remaining=0.3, gains=StepAdjustmentGains(**{**GAINS.__dict__, "max_shift": 1.0}))
    assert PLANNED[0] + fwd.shift[0] == pytest.approx(0.3)


def test_an_offset_toward_the_stance_side_lands_early_and_steps_the_stance_foot_outward():
    """Pushed left while standing on the left foot: the right foot cannot go there without crossing."""
    a = law((0.0, 0.08), remaining=0.4)
    want = expected((0.0, 0.08), 0.4)[1]
    assert a.remaining == pytest.approx(GAINS.shortest_swing)
    lateral = SUPPORT[1] - (PLANNED[1] + a.shift[1])
    assert lateral >= LIMITS["min_foot_distance"] - 1e-12  # no crossing, no collision
    assert a.shift[1] > 0.0 and a.carry[1] > 0.0 and a.carry[0] == 0.0
    # the swing foot takes what it can, the stance foot's next step the rest (up to max_shift)
    assert a.shift[1] + a.carry[1] == pytest.approx(min(want, a.shift[1] + GAINS.max_shift))
    # a small inward offset: only the swing foot moves in, on time
    b = law((0.0, 0.045), remaining=0.3)
    assert b.remaining == 0.3 and b.carry == (0.0, 0.0) and 0.0 < b.shift[1] <= GAINS.crossover


def test_the_law_works_in_the_support_foot_heading():
    """The same step turned by 90 degrees: the shift turns with it."""
    yaw = math.pi / 2
    rot = np.array([[0.0, -1.0], [1.0, 0.0]])
    sup = (*(rot @ SUPPORT[:2]), yaw)
    pl = (*(rot @ PLANNED[:2]), yaw)
    a = law((0.0, -0.2), remaining=0.3)
    b = law(tuple(rot @ np.array([0.0, -0.2])), remaining=0.3, support=sup, planned=pl)
    assert b.shift == pytest.approx(tuple(rot @ np.array(a.shift)), abs=1e-12)


def walking(steps=(0.0, -0.085, 0.0, 0.2, 0.17, 0.0, 0.2, -0.17, 0.0, 0.2, 0.17, 0.0, 0.0, -0.17, 0.0)):
    g = WalkingPatternGenerator(0.005)
    g.walk_stepseq(list(steps))
    for _ in range(320 + 200 + 60):  # still start, initial double support, 0.3 s into the first swing
        g.step()
    return g


def run_out(g: WalkingPatternGenerator) -> np.ndarray:
    rows = []
    while g.in_process:
        g.step()
        rows.append(np.r_[g.com, g.zmp, g.left_foot[:3, 3], g.right_foot[:3, 3], g.contact_phase])
    return np.array(rows)


def test_a_zero_adjustment_changes_nothing():
    a, b = walking(), walking()
    b.adjust_swing((0.0, 0.0))
    ra, rb = run_out(a), run_out(b)
    assert ra.shape == rb.shape and np.array_equal(ra, rb)


def test_a_shift_moves_the_footstep_and_the_steps_after_it():
    g = walking()
    st, support, remaining, elapsed = g.swing()
    assert st.foot == "left" and remaining == pytest.approx(0.5) and elapsed == pytest.approx(0.3)
    before = [(s.x, s.y) for s in g.planned_footsteps()]
    g.adjust_swing((0.0, 0.05))
    after = [(s.x, s.y) for s in g.planned_footsteps()]
    assert np.allclose(np.array(after) - np.array(before), [0.0, 0.05])
    rows = run_out(g)
    # the left foot lands 5 cm further left, where the single supports on it put the ZMP
    assert rows[-1, 7] == pytest.approx(before[-2][1] + 0.05)
    assert np.any(np.isclose(rows[:, 4], before[0][1] + 0.05) & (rows[:, -1] == 1))


def test_landing_early_shortens_the_swing_and_the_next_step_carries_the_rest():
    g = walking()
    before = g.planned_footsteps()
    g.adjust_swing((0.0, 0.0), 0.12, carry=(0.0, -0.06), next_swing=0.4, next_double_support=0.05)
    steps = g.planned_footsteps()
    assert steps[0].single_support == pytest.approx(0.3 + 0.12)
    assert steps[1].start == pytest.approx(0.12 + 0.05) and steps[1].single_support == pytest.approx(0.4)
    assert steps[1].y == pytest.approx(before[1].y - 0.06)
    z = []
    for _ in range(24):
        g.step()
        z.append(g.left_foot[2, 3])
    assert z[23] == 0.0 and min(z) >= 0.0  # on the ground 0.12 s from now, never below it
    assert g.contact_phase == 0


def test_no_foot_in_the_air_is_refused():
    g = WalkingPatternGenerator(0.005)
    assert g.swing() is None
    with pytest.raises(ValueError, match="no foot is in the air"):
        g.adjust_swing((0.0, 0.1))


def test_the_pattern_generator_adjusts_on_its_dcmerror_and_reports_it():
    """Kinematic graph (no physics): a DCM offset written into pg.dcmerror moves the swing foot outward."""
    it = Interpreter(robot="talos")
    it.execute("new PatternGenerator pg\npg.initState")
    pg = it.pool.entities["pg"]
    assert "stepAdjustment = 1" in it.execute("pg.stepAdjustment")
    it.execute("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.0 0.17 0.0")
    t = it.pool.time
    for _ in range(320 + 200 + 40):
        t += 1
        it.pool.time = t
        pg.after_tick(t)
    planned = pg.engine.planned_footsteps()[0]
    assert planned.foot == "left"
    it.execute("set pg.dcmerror [3](0.0,0.25,0.0)")  # beyond Talos's threshold (0.15 m)
    t += 1
    it.pool.time = t
    pg.after_tick(t)
    moved = pg.engine.planned_footsteps()[0]
    assert moved.y > planned.y + 0.05 and moved.x == pytest.approx(planned.x, abs=0.05)
    walk = pg.summary()["walk"]["step_adjustment"]
    assert walk["on"] and walk["adjusted_steps"] == 1 and walk["max_shift_m"] > 0.05
    # off: the offset is ignored
    it.execute("pg.stepAdjustment off")
    y = pg.engine.planned_footsteps()[0].y
    for _ in range(5):
        t += 1
        it.pool.time = t
        pg.after_tick(t)
    assert pg.engine.planned_footsteps()[0].y == y and not pg.summary()["walk"]["step_adjustment"]["on"]


# -- step timing (Khadiv et al. 2016) and the double support cut short ------------------------------------------
TIMED = StepAdjustmentGains(**{**GAINS.__dict__, "step_timing": 0.1, "shift_cost": 0.05})


def residual(a, offset, remaining, gains=TIMED):
    """The DCM offset at touch-down that the adjusted step leaves (world, m)."""
    e = np.array(offset, dtype=float)
    n = float(np.linalg.norm(e))
    grown = e * (1.0 - gains.threshold / n) * math.exp(OMEGA * min(a.remaining, gains.horizon)) * gains.gain
    return float(np.linalg.norm(grown - np.array(a.shift)))


def test_a_step_that_cannot_reach_the_dcm_lands_earlier_and_leaves_less_offset():
    """Pushed outward hard: at the planned time the shift is clamped (max_shift); landing earlier the DCM has
    diverged less, so the same limits absorb more of it."""
    offset, remaining = (0.0, -0.12), 0.4
    late = law(offset, remaining=remaining)
    timed = law(offset, remaining=remaining, gains=TIMED)
    assert late.clamped and late.remaining == remaining
    assert timed.remaining < remaining - 0.05
    assert residual(timed, offset, remaining) < residual(late, offset, remaining) - 0.02
    # the limits hold whatever the time
    assert SUPPORT[1] - (PLANNED[1] + timed.shift[1]) <= 0.35 + 1e-12
    assert math.hypot(*timed.shift) <= TIMED.max_shift + 1e-12


def test_a_long_swing_s_landing_time_counts_the_whole_divergence():
    """0.7 s before its touch-down (beyond the shift's `horizon`, 0.4 s), a foot that steps out for a 6 cm DCM
    offset: the shift, counted to the horizon, fits the limits, but the DCM goes on diverging for the whole swing.
    The landing time is chosen on the whole divergence to each candidate touch-down (what a LIP does, the ZMP at
    the sole's edge meanwhile): the swing is shortened, so that the step lands where the DCM will be (G1 traced,
    784/67 at 30 N: the outward step in the plan's 0.8 s swing let the offset grow from 6 to 20 cm)."""
    gains = StepAdjustmentGains(**{**GAINS.__dict__, "step_timing": 0.03, "shift_cost": 0.05})
    offset = (0.0, -0.06)  # outward: the right foot swings on the right
    a = law(offset, remaining=0.7, gains=gains)
    assert not law(offset, remaining=0.7).clamped  # (without timing: within the limits at the horizon)
    assert a.remaining < 0.7 - 0.15
    # where the DCM will be at the new touch-down, against where the step lands
    e = np.array(offset) * (1.0 - gains.threshold / 0.06) * math.exp(OMEGA * a.remaining)
    assert abs(e[1] - a.shift[1]) < 0.03
    assert law((0.0, -0.045), remaining=0.7, gains=gains).remaining > 0.65  # a small one, little shortened


def test_a_step_within_the_limits_keeps_its_time():
    """A small offset the planned step absorbs: shortening the swing would only cost."""
    a = law((0.0, -0.05), remaining=0.3, gains=TIMED)
    assert a.remaining == 0.3 and not a.clamped
    assert a.shift == pytest.approx(tuple(expected((0.0, -0.05), 0.3)), abs=1e-12)


def test_the_double_support_is_cut_short_past_its_threshold():
    from sotshell.walking.step_adjustment import cut_double_support

    g = StepAdjustmentGains(double_support_threshold=0.05, shortest_double_support=0.02)
    assert cut_double_support((0.03, 0.03), 0.15, g) is None  # |e| = 0.042
    assert cut_double_support((0.0, 0.06), 0.15, g) == pytest.approx(0.02)
    assert cut_double_support((0.0, 0.06), 0.015, g) is None  # it ends sooner anyway
    assert cut_double_support((0.0, 0.5), 0.15, StepAdjustmentGains()) is None  # off by default


def test_the_next_step_starts_early_from_a_double_support():
    g = walking()
    while g.contact_phase != 0:  # to the double support after the first step
        g.step()
    g.step()
    step, left = g.double_support()
    before = g.planned_footsteps()
    assert left == pytest.approx(0.2 - 0.005) and step.foot == before[0].foot
    assert g.start_next_step(0.05)
    after = g.planned_footsteps()
    assert after[0].start == pytest.approx(0.05)
    assert [(s.foot, s.x, s.y) for s in after] == [(s.foot, s.x, s.y) for s in before]
    assert after[0].single_support == pytest.approx(before[0].single_support)
    zmp_target = g.left_foot[:2, 3] if step.foot == "right" else g.right_foot[:2, 3]
    for _ in range(11):  # lift-off at 10 ticks, in the air after it
        g.step()
    assert g.contact_phase != 0 and np.allclose(g.zmp[:2], zmp_target)
    assert not g.start_next_step(0.05)  # in a single support: nothing to cut


def test_a_lift_off_is_held_while_pushed_toward_the_next_stance_foot():
    """Past `hold_force` sideways toward the foot that will carry the robot, the double support lasts
    `hold_time` more: at the first sign of the push within `hold_window` of the lift-off, then again only at the
    lift-off, `longest_hold` in all;
    a push the other way, a weaker one, or the gain 0 (the default) hold nothing."""
    from sotshell.walking.step_adjustment import held_lift_off

    g = StepAdjustmentGains(hold_force=8.0, hold_time=0.3, longest_hold=0.6)
    left = (0.0, 1.0)  # the next stance foot is on the left
    assert held_lift_off((0.0, 12.0), left, 0.05, 0.0, 0.005, g) == pytest.approx(0.3)
    assert held_lift_off((0.0, 12.0), left, 0.15, 0.0, 0.005, g) is None  # the lift-off is further than hold_window
    assert held_lift_off((20.0, 7.9), left, 0.05, 0.0, 0.005, g) is None  # forward, or too weak sideways
    assert held_lift_off((0.0, -30.0), left, 0.05, 0.0, 0.005, g) is None  # toward the foot about to swing
    assert held_lift_off((0.0, 12.0), left, 0.2, 0.3, 0.005, g) is None  # held already, lift-off not yet due
    assert held_lift_off((0.0, 12.0), left, 0.005, 0.3, 0.005, g) == pytest.approx(0.3)  # still pushed at it
    assert held_lift_off((0.0, 12.0), left, 0.005, 0.5, 0.005, g) == pytest.approx(0.1)  # the cap
    assert held_lift_off((0.0, 12.0), left, 0.005, 0.6, 0.005, g) is None
    assert held_lift_off((0.0, 100.0), left, 0.05, 0.0, 0.005, StepAdjustmentGains()) is None  # off by default


def test_a_lift_off_waits_while_the_dcm_is_still_beyond_the_plan_s_toward_the_next_stance_foot():
    """The push over (no force), the DCM it drove still beyond the plan's toward the foot that will carry the robot
    alone: at the lift-off (not before) it waits `hold_time` more, within `longest_hold`; toward the other foot,
    under `hold_dcm`, or with `hold_dcm` 0 (the default), it lifts off."""
    from sotshell.walking.step_adjustment import held_lift_off

    g = StepAdjustmentGains(hold_force=8.0, hold_time=0.3, longest_hold=0.6, hold_dcm=0.02)
    left = (0.0, 1.0)
    assert held_lift_off(None, left, 0.005, 0.0, 0.005, g, (0.0, 0.03)) == pytest.approx(0.3)
    assert held_lift_off((0.0, 0.0), left, 0.005, 0.3, 0.005, g, (0.01, 0.05)) == pytest.approx(0.3)
    assert held_lift_off((0.0, 0.0), left, 0.005, 0.5, 0.005, g, (0.0, 0.05)) == pytest.approx(0.1)  # the cap
    assert held_lift_off(None, left, 0.05, 0.0, 0.005, g, (0.0, 0.05)) is None  # the lift-off not yet due
    assert held_lift_off(None, left, 0.005, 0.0, 0.005, g, (0.0, 0.015)) is None  # under hold_dcm
    assert held_lift_off(None, left, 0.005, 0.0, 0.005, g, (0.0, -0.05)) is None  # toward the foot about to swing
    assert held_lift_off(None, left, 0.005, 0.0, 0.005, g, None) is None  # no DCM measured
    off = StepAdjustmentGains(hold_force=8.0)
    assert held_lift_off(None, left, 0.005, 0.0, 0.005, off, (0.0, 0.05)) is None


def test_a_held_lift_off_keeps_the_steps_and_sends_the_zmp_back_toward_the_middle():
    g = walking()
    while g.contact_phase != 0:  # to the double support after the first step
        g.step()
    for _ in range(30):  # 0.15 s into it: the ZMP reference three quarters of the way to the next support sole
        g.step()
    step, left, feet = g.coming_lift_off()
    before = g.planned_footsteps()
    zmp = g.zmp[:2].copy()
    mid = 0.5 * (feet[0, :2] + feet[1, :2])
    assert left == pytest.approx(0.05) and step.foot == before[0].foot
    assert g.hold_lift_off(0.3, zmp_back=0.5)
    after = g.planned_footsteps()
    assert after[0].start == pytest.approx(0.35)
    assert [(s.foot, s.x, s.y, s.single_support) for s in after] == \
        [(s.foot, s.x, s.y, s.single_support) for s in before]
    assert np.allclose(g.zmp[:2], zmp)  # continuous now
    target = feet[0, :2] if step.foot == "right" else feet[1, :2]  # the next support sole
    for _ in range(35):  # the middle of the held double support: half-way back from the ramp to the middle
        g.step()
    ramp = zmp + 0.5 * (target - zmp)
    assert g.contact_phase == 0 and np.allclose(g.zmp[:2], ramp + 0.5 * (mid - ramp))
    for _ in range(36):
        g.step()
    assert g.contact_phase != 0 and np.allclose(g.zmp[:2], target)  # lifted off, on the support sole
    assert g.coming_lift_off() is None and not g.hold_lift_off(0.3)  # in a single support: nothing to hold
    first_ds = WalkingPatternGenerator(0.005)  # the first double support of a walk has a lift-off to come too
    first_ds.walk_stepseq([0.0, -0.085, 0.0, 0.2, 0.17, 0.0])
    for _ in range(330):  # the still start, then 10 ticks into the initial double support
        first_ds.step()
    assert first_ds.coming_lift_off() is not None


def test_the_robot_files_know_every_gain_of_the_law():
    """robots/*.toml's [step_adjustment] keys (checked by the robot layer, which cannot import walking) are the
    law's own gains, one list kept equal to the other."""
    from sotshell.robots.description import STEP_ADJUSTMENT_KEYS
    from sotshell.walking.step_adjustment import GAIN_NAMES

    assert sorted(STEP_ADJUSTMENT_KEYS) == sorted(GAIN_NAMES)
