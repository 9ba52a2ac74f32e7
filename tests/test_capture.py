"""The capturability bound (sotshell.walking.capture) and the push map's cells (sotshell.sweep.pushmap)."""

from __future__ import annotations

import json
import math

import pytest

from sotshell.sweep.pushmap import main, smallest_falling_force
from sotshell.walking.capture import CaptureModel, GaitPhase, capture_force, phase_at

TALOS = CaptureModel(mass=90.3, com_height=0.877, sole_length=0.21, sole_width=0.13, foot_spacing=0.17,
                     max_shift=0.15, min_foot_distance=0.14, shortest_swing=0.15, recovery_swing=0.5,
                     recovery_double_support=0.1, shortest_double_support=0.02)


def test_the_phase_of_an_instant():
    assert phase_at(1.0, 2.6, 0.8, 0.2) == GaitPhase("both", pytest.approx(1.6), "left")
    p = phase_at(3.6 + 0.3, 2.6, 0.8, 0.2)  # 0.3 s into the second swing: the right foot, on the left one
    assert p.stance == "left" and p.left == pytest.approx(0.5) and p.next_swing == "right"
    d = phase_at(2.6 + 0.9, 2.6, 0.8, 0.2)  # the double support after the first step
    assert d.stance == "both" and d.left == pytest.approx(0.1) and d.next_swing == "right"


def test_a_walk_of_some_steps_ends_standing():
    """After the last step's landing the robot stands on both feet for good (no lift-off to come): a push
    there has the standing robot's bound, not that of the swing an endless walk would have."""
    last = phase_at(2.6 + 9 * 1.0 + 0.5, 2.6, 0.8, 0.2, steps=10)  # the tenth swing, by the right foot
    assert last.stance == "left" and last.left == pytest.approx(0.3)
    for t in (2.6 + 9 * 1.0 + 0.85, 2.6 + 10 * 1.0 + 0.5, 60.0):
        p = phase_at(t, 2.6, 0.8, 0.2, steps=10)
        assert p.stance == "both" and p.left == math.inf and p.next_swing == "left"
    assert phase_at(60.0, 2.6, 0.8, 0.2).left < 1.0  # (without an end: still walking)
    standing = capture_force(TALOS, phase_at(60.0, 2.6, 0.8, 0.2, steps=10), 90.0, 0.2)
    assert standing == pytest.approx(capture_force(TALOS, GaitPhase("both", math.inf, "left"), 90.0, 0.2))
    # standing, the DCM is where the ZMP is (the middle): the ankles hold the room to the sole's edge from there
    w = TALOS.omega
    hold = TALOS.mass * w * w * math.exp(w * 0.2) / (math.exp(w * 0.2) - 1.0)  # N per metre of ZMP room
    assert standing >= hold * (0.5 * TALOS.sole_width + 0.5 * TALOS.foot_spacing) - 1e-9


def test_the_ankles_alone_match_the_closed_form():
    """No step (no time left to land one, no shift): the force whose DCM offset the sole's edge just holds."""
    m = CaptureModel(**{**TALOS.__dict__, "max_shift": 0.0})
    w = m.omega
    a = 0.5 * m.sole_length
    want = m.mass * w * w * a * math.exp(w * 0.2) / (math.exp(w * 0.2) - 1.0)
    assert capture_force(m, GaitPhase("left", 0.5, "right"), 0.0, 0.2) == pytest.approx(want)


def test_a_diagonal_push_is_held_axis_by_axis():
    """Pushed along a diagonal, the forward and the sideways parts of the push are each held by their own axis
    (the LIP's two motions are independent, the sole a box): the bound is the smaller of the two axes' bounds
    over the push's components, not the sole's extent along the diagonal. With the ankles alone (no step),
    toward the stance side, it is the narrow side's: (W/2 + the plan's DCM in from the sole's centre) over
    sin 45°, where a ZMP at the sole's corner would claim (L/2 + W/2)·cos 45°."""
    from sotshell.walking.capture import _planned_dcm_share

    ankles_only = CaptureModel(**{**TALOS.__dict__, "max_shift": 0.0})
    ss = GaitPhase("left", 0.5, "right")
    w = TALOS.omega
    hold = TALOS.mass * w * w * math.exp(w * 0.2) / (math.exp(w * 0.2) - 1.0)  # N per metre of ZMP room
    lead = (1.0 - _planned_dcm_share(TALOS, ss)) * TALOS.foot_spacing
    for a in (45, 135):  # (left: the stance side)
        assert capture_force(ankles_only, ss, a, 0.2) == pytest.approx(hold * (0.5 * TALOS.sole_width + lead) /
                                                                        math.sqrt(0.5))
    for p in (ss, GaitPhase("right", 0.2, "left"), GaitPhase("both", 0.1, "left")):
        for a in (30, 45, 120, 200, 300):
            c, s = math.cos(math.radians(a)), math.sin(math.radians(a))
            fx = capture_force(TALOS, p, 0 if c > 0 else 180, 0.2)
            fy = capture_force(TALOS, p, 90 if s > 0 else 270, 0.2)
            assert capture_force(TALOS, p, a, 0.2) == pytest.approx(min(fx / abs(c), fy / abs(s)))
    # toward the stance side's diagonals a G1-sized sole (7 cm wide) holds little more than sideways
    g1 = CaptureModel(mass=33.3, com_height=0.673, sole_length=0.18, sole_width=0.07, foot_spacing=0.237,
                      max_shift=0.12, min_foot_distance=0.08, shortest_swing=0.12, recovery_swing=0.4,
                      recovery_double_support=0.05, shortest_double_support=0.02)
    side = capture_force(g1, ss, 90.0, 0.2)
    assert capture_force(g1, ss, 45.0, 0.2) == pytest.approx(side / math.sin(math.radians(45)))


def test_a_step_raises_the_bound_and_the_stance_side_is_the_weakest():
    ss = GaitPhase("left", 0.5, "right")  # on the left foot: pushed left (90 deg) is toward the stance side
    f = {a: capture_force(TALOS, ss, a, 0.2) for a in (0, 90, 180, 270)}
    ankles = capture_force(CaptureModel(**{**TALOS.__dict__, "max_shift": 0.0}), ss, 0, 0.2)
    assert f[0] > ankles and f[0] == pytest.approx(f[180])
    assert f[90] < f[270]  # the stance side waits for the second step
    # a later landing leaves the DCM longer to diverge: a lower bound
    assert capture_force(TALOS, GaitPhase("left", 0.5, "right"), 270, 0.2) > capture_force(
        CaptureModel(**{**TALOS.__dict__, "shortest_swing": 0.5}), ss, 270, 0.2)
    # the targets are within the bound, from every direction, at every phase
    for t in [2.6 + 0.05 * k for k in range(40)]:
        p = phase_at(t, 2.6, 0.8, 0.2)
        assert min(capture_force(TALOS, p, a, 0.2) for a in range(0, 360, 45)) > 60.0


def rows(cells):
    return [{"run": i, "robot": "talos", "pushtick": t, "angle": a, "force": f, "status": s, "dt_s": 0.005}
            for i, (t, a, f, s) in enumerate(cells)]


def test_the_smallest_falling_force_per_cell(tmp_path, capsys):
    r = rows([(720, 0, 60, "ok"), (720, 0, 90, "fell"), (720, 0, 120, "fell"), (720, 45, 60, "ok"),
              (720, 45, 90, "ok"), (770, 0, 60, "fell"), (770, 45, 60, "failed")])
    ticks, angles, cells = smallest_falling_force(r)
    assert ticks == [720.0, 770.0] and angles == [0.0, 45.0]
    assert cells[(720.0, 0.0)] == (90.0, True) and cells[(720.0, 45.0)] == (90.0, False)
    assert cells[(770.0, 0.0)] == (60.0, True) and (770.0, 45.0) not in cells  # a failed run is no result
    f = tmp_path / "rows.json"
    f.write_text(json.dumps({"sweep": {}, "rows": r}))
    png = tmp_path / "map.png"
    assert main([str(f), "-o", str(png)]) == 0
    assert png.stat().st_size > 1000
    out = capsys.readouterr().out
    assert ">90/" in out and "wrote" in out
    assert main([str(tmp_path / "missing.json")]) == 1


def test_toward_the_stance_side_a_step_adds_next_to_nothing_to_the_ankles():
    """Pushed toward its stance foot, the robot can only step out with that foot, whose weight must first go on
    the other one, short of the plan's ZMP by the feet's distance: the DCM then diverges further out. So the
    bound there is the ankles' own (the stance sole's edge against the plan's DCM, which is in from the sole's
    centre toward where the foot in the air lands), for Talos and for a G1-sized robot, not the two-step bound
    the LIP would give if the ZMP stayed at the stance sole's edge during that step."""
    from sotshell.walking.capture import _planned_dcm_share

    g1 = CaptureModel(mass=33.3, com_height=0.673, sole_length=0.18, sole_width=0.07, foot_spacing=0.237,
                      max_shift=0.12, min_foot_distance=0.08, shortest_swing=0.12, recovery_swing=0.4,
                      recovery_double_support=0.05, shortest_double_support=0.02)
    for m in (TALOS, g1):
        ss = GaitPhase("left", 0.5, "right")
        w = m.omega
        lead = (1.0 - _planned_dcm_share(m, ss)) * m.foot_spacing  # (0.5 s before the touch-down: 2.2-2.4 cm)
        assert 0.02 < lead < 0.03
        ankles = m.mass * w * w * (0.5 * m.sole_width + lead) * math.exp(w * 0.2) / (math.exp(w * 0.2) - 1.0)
        inward = capture_force(m, ss, 90.0, 0.2)
        assert ankles <= inward < 1.05 * ankles
        assert capture_force(m, ss, 270.0, 0.2) > 1.5 * inward  # outward: the foot in the air catches it
    # a G1 pushed 0.2 s toward its stance side 0.5 s before the touch-down is held by a force of about 54 N at its
    # CoM, no more; just after the lift-off, its DCM nearly on the sole's centre, by 39 N
    assert capture_force(g1, GaitPhase("left", 0.5, "right"), 90.0, 0.2) == pytest.approx(53.7, abs=0.5)
    assert capture_force(g1, GaitPhase("left", 0.8, "right"), 90.0, 0.2) == pytest.approx(38.8, abs=0.5)


def test_a_long_push_and_a_late_instant_give_a_bound():
    """A push longer than the earliest landing (0.4 s, the issue's) and every phase of the cycle: a finite,
    positive bound, lower for the longer push of the same force."""
    for t in [2.6 + 0.05 * k for k in range(40)]:
        p = phase_at(t, 2.6, 0.8, 0.2)
        for a in range(0, 360, 45):
            f4 = capture_force(TALOS, p, a, 0.4)
            assert 0.0 < f4 < capture_force(TALOS, p, a, 0.2) and math.isfinite(f4)


def test_a_push_above_the_com_is_held_by_less_force():
    """The bound is of the force at the push point: its moment about the ground is that of a force
    F·h_push/h_com at the CoM."""
    ss = GaitPhase("left", 0.5, "right")
    high = CaptureModel(**{**TALOS.__dict__, "push_height": 1.25})
    for a in (0, 90, 225):
        assert capture_force(high, ss, a, 0.2) == pytest.approx(capture_force(TALOS, ss, a, 0.2) * 0.877 / 1.25)


def test_the_push_height_of_the_chest_is_its_body_s_centre_of_mass():
    from sotshell.sweep.pushmap import push_height

    assert 1.1 < push_height("talos") < 1.4
    assert 0.8 < push_height("g1") < 1.1
    assert push_height("g1", "no_such_frame") is None


def test_a_double_support_has_the_room_that_its_planned_dcm_leaves():
    """In a double support the plan moves the ZMP across, from the sole of the foot about to swing to the other
    one, and its DCM leads it (50 ms before the lift-off the ZMP is 3/4 of the way, the DCM nearly on the next
    stance sole). Pushed sideways, the lift-off held for as long as it takes leaves the plan: the room is the
    hull's edge on the push's side from where the plan's DCM is (the LIP's ξ(Δ) <= edge), not from the plan's
    ZMP. So along the double support the bound toward the next stance foot falls, toward the foot about to
    swing it grows, and late in it the first is little above the single support's on that foot's sole alone."""
    ds = [phase_at(2.6 + 0.8 + f * 0.2, 2.6, 0.8, 0.2) for f in (0.0, 0.25, 0.5, 0.75, 1.0 - 1e-9)]
    assert [p.share for p in ds] == pytest.approx([0.0, 0.25, 0.5, 0.75, 1.0])
    assert all(p.stance == "both" and p.next_swing == "right" for p in ds)  # the right foot swings next
    toward_stance = [capture_force(TALOS, p, 90.0, 0.2) for p in ds]  # left: the next stance foot's side
    toward_swing = [capture_force(TALOS, p, 270.0, 0.2) for p in ds]
    assert all(a > b for a, b in zip(toward_stance, toward_stance[1:]))
    assert all(a < b for a, b in zip(toward_swing, toward_swing[1:]))
    ss_inward = capture_force(TALOS, phase_at(2.6 + 1.0 + 1e-9, 2.6, 0.8, 0.2), 90.0, 0.2)  # just lifted off
    assert toward_stance[-1] == pytest.approx(ss_inward, rel=1e-6)  # (the DCM's room the same across the lift-off)
    w = TALOS.omega
    hold = TALOS.mass * w * w * math.exp(w * 0.2) / (math.exp(w * 0.2) - 1.0)  # N per metre of ZMP room
    for p, f in zip(ds, toward_stance):
        # the plan's DCM: the LIP's bounded solution under the plan's ZMP, a Riemann sum of ω ∫ exp(-ω s) p(s) ds
        # over the double support's ramp, then swings on alternate soles and ramps across (2 ms, 8 s)
        def zmp(s, p=p):
            if s < p.left:
                return p.share + (1.0 - p.share) * s / p.left
            k, into = divmod(s - p.left, 1.0)
            side = 1.0 if int(k) % 2 == 0 else 0.0
            return side if into < 0.8 else side + (1.0 - 2.0 * side) * (into - 0.8) / 0.2
        h = 0.002
        u = sum(w * math.exp(-w * (i + 0.5) * h) * zmp((i + 0.5) * h) * h for i in range(4000))
        assert f == pytest.approx(hold * (0.5 * TALOS.sole_width + (1.0 - u) * TALOS.foot_spacing), rel=1e-5)
        if p.share < 0.9:  # (the DCM ahead of the ZMP, toward the next stance foot; at the lift-off the ZMP is on
            assert 1.0 - u < 1.0 - p.share  # that sole and the DCM already turns toward the next landing)
    # the first double support: the middle during the still start, then toward the first stance sole
    assert phase_at(1.0, 2.6, 0.8, 0.2, first_double=1.0).share == pytest.approx(0.5)
    assert phase_at(2.2, 2.6, 0.8, 0.2, first_double=1.0).share == pytest.approx(0.8)
    # standing after the last landing: from the last stance sole back to the middle
    landed = 2.6 + 9 * 1.0 + 0.8
    assert [phase_at(landed + d, 2.6, 0.8, 0.2, steps=10, last_double=1.0).share for d in (0.0, 0.5, 3.0)] == \
        pytest.approx([0.0, 0.25, 0.5])


def test_a_map_of_another_plan_gets_no_bound(tmp_path, capsys):
    """The bound models walk-push.sot's plan (its still start, steps and timings): a sweep of another script
    (the velocity mode, the turn) is mapped without one rather than with walk-push.sot's phases."""
    r = rows([(720, 0, 60, "ok"), (720, 90, 60, "fell")])
    for script, bounded in (("demos/walk-push.sot", True), ("demos/walk-velocity-push.sot", False)):
        f = tmp_path / "rows.json"
        f.write_text(json.dumps({"sweep": {"script": script}, "rows": r}))
        assert main([str(f), "-o", str(tmp_path / "map.png")]) == 0
        out = capsys.readouterr().out
        assert (">60/" in out) == bounded and ("no capture bound" in out) != bounded


def test_the_planned_dcm_is_the_pattern_generator_s():
    """The bound's plan of the DCM (`_planned_dcm_share`) is the pattern generator's own: G1's timings and steps,
    its planned CoM and CoM velocity at instants across the double supports between steps and the single supports,
    ξ = c + ċ/ω placed between the feet (a single support: the stance sole and the landing), against the model's
    share for the same instant (to 0.005 of the
    feet's distance: the preview controller's CoM is not exactly the LIP's). The model walks on without end: the
    double supports before the last two steps (there the plan's DCM turns toward the final stop, 0.02 off)."""
    from sotshell.walking.capture import _planned_dcm_share
    from sotshell.walking.generator import WalkingPatternGenerator

    g1 = CaptureModel(mass=33.3, com_height=0.673, sole_length=0.18, sole_width=0.07, foot_spacing=0.237,
                      max_shift=0.12, min_foot_distance=0.08, shortest_swing=0.12, recovery_swing=0.4,
                      recovery_double_support=0.05, shortest_double_support=0.02)
    e = WalkingPatternGenerator(0.005, com_height=0.673, single_support=0.8, double_support=0.2)
    e.walk_stepseq([0.0, -0.1185, 0.0] + [0.12, 0.237, 0.0, 0.12, -0.237, 0.0] * 4 + [0.0, 0.237, 0.0])
    w = g1.omega
    seen = 0
    swings = 0
    for _ in range(2000):
        e.step()
        sw = e.swing()
        if sw is not None and seen:  # a single support after the first step: stance sole 1, landing 0
            st, support, remaining, _ = sw
            u = (e.com[1] + e.com_vel[1] / w - st.y) / (support[1] - st.y)
            stance = "left" if st.foot == "right" else "right"
            assert u == pytest.approx(_planned_dcm_share(g1, GaitPhase(stance, remaining, st.foot)), abs=0.005)
            swings += 1
        ds = e.double_support()
        if ds is None or e.contact_phase != 0 or ds[1] > 0.2 - 1e-9:  # (the landing's tick: the swing's last)
            continue
        step, left = ds
        feet = (e.left_foot[1, 3], e.right_foot[1, 3])
        swing, stance = (feet[0], feet[1]) if step.foot == "left" else (feet[1], feet[0])
        u = (e.com[1] + e.com_vel[1] / w - swing) / (stance - swing)
        share = 1.0 - left / 0.2
        assert u == pytest.approx(_planned_dcm_share(g1, GaitPhase("both", left, step.foot, share)), abs=0.005)
        seen += 1
    assert seen > 100 and swings > 500
