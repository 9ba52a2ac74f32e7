"""Walking references: ZMP preview control, the :stepseq footstep convention, the pattern generator."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sotshell.walking import (
    PreviewController,
    StepLimits,
    WalkingPatternGenerator,
    plan_stepseq,
    preview_gains,
    relative_triple,
)

SPACING = 0.17
HALF = SPACING / 2


def straight_seq(n_forward: int = 9, length: float = 0.2) -> list[float]:
    """Right foot supports first; n_forward steps of ``length``, then the closing step."""
    seq = [0.0, -HALF, 0.0]
    side = 1.0
    for _ in range(n_forward):
        seq += [length, side * SPACING, 0.0]
        side = -side
    return seq + [0.0, side * SPACING, 0.0]


def run(g: WalkingPatternGenerator, max_seconds: float = 40.0, on_tick=None) -> dict[str, np.ndarray]:
    """Step until the walk ends, recording every reference (copies: outputs are updated in place)."""
    rec: dict[str, list] = {k: [] for k in ("com", "com_vel", "com_acc", "zmp", "zmp_model", "left", "right",
                                            "left_vel", "right_vel", "waist", "phase", "t")}
    n = 0
    while g.in_process:
        assert n * g.dt < max_seconds, "the walk did not end"
        g.step()
        n += 1
        if on_tick is not None:
            on_tick(g, n)
        rec["com"].append(g.com.copy())
        rec["com_vel"].append(g.com_vel.copy())
        rec["com_acc"].append(g.com_acc.copy())
        rec["zmp"].append(g.zmp.copy())
        rec["zmp_model"].append(g.zmp_model.copy())
        rec["left"].append(g.left_foot.copy())
        rec["right"].append(g.right_foot.copy())
        rec["left_vel"].append(g.left_foot_vel.copy())
        rec["right_vel"].append(g.right_foot_vel.copy())
        rec["waist"].append(g.waist_attitude.copy())
        rec["phase"].append(g.contact_phase)
        rec["t"].append(g.time)
    return {k: np.array(v) for k, v in rec.items()}


def yaw(m: np.ndarray) -> float:
    return math.atan2(m[1, 0], m[0, 0])


def fingerprint(g: WalkingPatternGenerator) -> tuple:
    return (g.parameters, g.in_process, g.mode, g.velocity, g.com.tobytes(), g.zmp.tobytes(),
            g.left_foot.tobytes(), g.right_foot.tobytes(), [str(s) for s in g.planned_footsteps()])


@pytest.fixture(scope="module")
def straight_walk() -> tuple[WalkingPatternGenerator, dict[str, np.ndarray]]:
    g = WalkingPatternGenerator()
    g.walk_stepseq(straight_seq())
    return g, run(g)


# --------------------------------------------------------------------------- preview control
def test_gains_are_cached_and_the_law_is_translation_invariant() -> None:
    a = PreviewController(0.005, 0.87)
    t0 = time.perf_counter()
    b = PreviewController(0.005, 0.87)
    rebuild = time.perf_counter() - t0
    assert a.gains is b.gains  # same arrays, the Riccati equation was solved once
    assert rebuild < 0.01
    assert preview_gains(0.005, 0.80) is not a.gains
    assert a.n_preview == 320
    g = a.gains
    assert abs(g.Gx[0] + g.Gd.sum()) < 1e-3 * abs(g.Gx[0])  # standing still anywhere: no jerk
    assert not g.Gd.flags.writeable
    with pytest.raises(ValueError, match="com_height"):
        PreviewController(0.005, -1.0)
    with pytest.raises(ValueError, match="window"):
        a.step(np.zeros((10, 2)))


def test_preview_standing_still_stays_still() -> None:
    pc = PreviewController(0.005, 0.87)
    pc.reset(np.array([0.4, -0.2]))
    window = np.tile([0.4, -0.2], (pc.n_preview, 1))
    for _ in range(400):
        pc.step(window)
    assert np.allclose(pc.com, [0.4, -0.2, 0.87], atol=1e-9)
    assert np.allclose(pc.com_vel, 0.0, atol=1e-9)


def test_cart_table_zmp_follows_the_step_sequence_within_1cm(straight_walk) -> None:
    g, rec = straight_walk
    err = np.abs(rec["zmp_model"][:, :2] - rec["zmp"][:, :2]).max()
    assert err < 0.01
    # the model ZMP is the cart-table one: p = c - z_c / g * c''
    p = rec["com"][:, :2] - g.com_height / 9.81 * rec["com_acc"][:, :2]
    assert np.allclose(p, rec["zmp_model"][:, :2], atol=1e-12)
    # the CoM does not jerk at the start (the preview window fills before the ZMP moves)
    assert np.abs(rec["com_acc"][:, :2]).max() < 1.5


# --------------------------------------------------------------------------- walking
def test_ten_steps_of_20cm_go_18m_and_end_standing(straight_walk) -> None:
    g, rec = straight_walk
    assert not g.in_process
    assert rec["left"][-1][0, 3] == pytest.approx(1.8, abs=1e-12)
    assert rec["right"][-1][0, 3] == pytest.approx(1.8, abs=1e-12)
    assert g.com[0] == pytest.approx(1.8, abs=1e-4) and g.com[0] >= 1.8 - 1e-4
    assert g.com[1] == pytest.approx(0.0, abs=1e-4)
    assert g.com[2] == pytest.approx(0.87)
    assert np.allclose(g.com_vel, 0.0)
    # standing: references hold still
    before = (g.com.copy(), g.left_foot.copy(), g.right_foot.copy(), g.zmp.copy())
    for _ in range(20):
        g.step()
    assert all(np.array_equal(a, b) for a, b in zip(before, (g.com, g.left_foot, g.right_foot, g.zmp)))
    assert g.contact_phase == 0 and g.support_foot == "both"


def _single_supports(phase: np.ndarray) -> list[tuple[int, int, int]]:
    """(start, stop, phase) of each run of non-zero contact phase."""
    runs = []
    k = 0
    while k < len(phase):
        if phase[k] != 0:
            j = k
            while j < len(phase) and phase[j] == phase[k]:
                j += 1
            runs.append((k, j, int(phase[k])))
            k = j
        else:
            k += 1
    return runs


def test_feet_alternate_and_the_support_foot_does_not_move(straight_walk) -> None:
    g, rec = straight_walk
    runs = _single_supports(rec["phase"])
    assert [r[2] for r in runs] == [-1, 1] * 5  # right supports first (y < 0 in the first triple)
    for a, b, ph in runs:
        support = rec["left"] if ph == 1 else rec["right"]
        swing = rec["right"] if ph == 1 else rec["left"]
        assert np.all(support[a - 1:b + 1] == support[a - 1])  # exactly still, from lift-off to touch-down
        assert np.all(swing[a:b, 2, 3] > 0.0)  # in the air
    ds = rec["phase"] == 0
    assert np.all(rec["left"][ds, 2, 3] == 0.0) and np.all(rec["right"][ds, 2, 3] == 0.0)
    # ZMP reference: the support sole centre during single support
    for a, b, ph in runs:
        support = rec["left"] if ph == 1 else rec["right"]
        assert np.array_equal(rec["zmp"][a:b, :2], support[a:b, :2, 3])


def test_swing_apex_equals_step_height(straight_walk) -> None:
    _, rec = straight_walk
    for a, b, ph in _single_supports(rec["phase"]):
        swing = rec["right"] if ph == 1 else rec["left"]
        assert swing[a:b, 2, 3].max() == pytest.approx(0.05, abs=1e-12)
    g = WalkingPatternGenerator()
    g.set_parameter("stepheight", 0.08)
    g.walk_stepseq(straight_seq(2))
    rec2 = run(g)
    assert max(rec2["left"][:, 2, 3].max(), rec2["right"][:, 2, 3].max()) == pytest.approx(0.08, abs=1e-12)


def test_feet_velocities_are_the_derivative_of_the_references() -> None:
    g = WalkingPatternGenerator(omega=10.0)
    g.walk_stepseq([0, -HALF, 0, 0.2, SPACING, 10.0, 0.1, -SPACING, 0.0, 0, SPACING, 0])
    rec = run(g)
    dt = g.dt
    for name in ("left", "right"):
        T, v = rec[name], rec[name + "_vel"]
        lin = (T[2:, :3, 3] - T[:-2, :3, 3]) / (2 * dt)
        # angular velocity from R' R^T (central difference)
        dR = (T[2:, :3, :3] - T[:-2, :3, :3]) / (2 * dt)
        W = dR @ np.transpose(T[1:-1, :3, :3], (0, 2, 1))
        ang = np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]], axis=1)
        mid = rec["phase"][1:-1] != 0
        mid &= (rec["phase"][:-2] != 0) & (rec["phase"][2:] != 0)
        assert np.abs(lin[mid] - v[1:-1][mid, :3]).max() < 2e-3
        assert np.abs(ang[mid] - v[1:-1][mid, 3:]).max() < 2e-2
    # with omega the swing foot pitches, and lands flat
    pitch = [math.asin(-T[2, 0]) for T in rec["left"]]
    assert max(pitch) == pytest.approx(math.radians(10.0), abs=1e-3)
    c, s = math.cos(math.radians(10.0)), math.sin(math.radians(10.0))
    flat = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    assert np.allclose(rec["left"][-1][:3, :3], flat, atol=1e-12)  # landed flat, turned 10 degrees


def test_turn_a_quarter_circle() -> None:
    g = WalkingPatternGenerator()
    seq = [0.0, -HALF, 0.0]
    side = 1.0
    for _ in range(6):
        seq += [0.1, side * SPACING, 15.0]
        side = -side
    seq += [0.0, side * SPACING, 0.0]
    g.walk_stepseq(seq)
    rec = run(g)
    for T in (g.left_foot, g.right_foot):
        assert math.degrees(yaw(T)) == pytest.approx(90.0, abs=1e-9)
    assert math.degrees(yaw(g.waist_attitude)) == pytest.approx(90.0, abs=1e-9)
    # side by side, the left foot on the left (now -x)
    d = g.left_foot[:3, 3] - g.right_foot[:3, 3]
    assert d[0] == pytest.approx(-SPACING, abs=1e-12) and d[1] == pytest.approx(0.0, abs=1e-12)
    assert np.abs(rec["zmp_model"][:, :2] - rec["zmp"][:, :2]).max() < 0.01
    # the waist yaw turned progressively
    yaws = np.unwrap([yaw(W) for W in rec["waist"]])
    assert np.all(np.diff(yaws) >= -1e-12)


def test_side_steps_both_ways() -> None:
    g = WalkingPatternGenerator()
    g.walk_stepseq([0.0, -HALF, 0.0] + [0.0, SPACING + 0.1, 0.0, 0.0, -SPACING, 0.0] * 3)
    run(g)
    assert g.left_foot[1, 3] == pytest.approx(HALF + 0.3)
    assert g.right_foot[1, 3] == pytest.approx(-HALF + 0.3)
    assert g.left_foot[0, 3] == pytest.approx(0.0) and g.com[1] == pytest.approx(0.3, abs=1e-4)
    # to the right: the left foot supports first (y > 0 in the first triple)
    g.walk_stepseq([0.0, HALF, 0.0, 0.0, -(SPACING + 0.05), 0.0, 0.0, SPACING, 0.0])
    rec = run(g)
    assert _single_supports(rec["phase"])[0][2] == 1
    assert g.right_foot[1, 3] == pytest.approx(-HALF + 0.25)


def test_rotated_stance_walks_in_its_own_frame() -> None:
    g = WalkingPatternGenerator()
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # facing +y
    lf, rf = np.eye(4), np.eye(4)
    lf[:3, :3] = rf[:3, :3] = R
    lf[:3, 3] = [1.0 - HALF, 2.0, 0.1]
    rf[:3, 3] = [1.0 + HALF, 2.0, 0.1]
    g.init_state(lf, rf, np.array([1.0, 2.0, 0.95]))
    assert g.com_height == pytest.approx(0.85)
    g.walk_stepseq(straight_seq(3))
    run(g)
    assert g.left_foot[1, 3] == pytest.approx(2.6) and g.left_foot[0, 3] == pytest.approx(1.0 - HALF)
    assert g.left_foot[2, 3] == pytest.approx(0.1) and g.com[2] == pytest.approx(0.95)
    assert np.allclose(g.left_foot[:3, :3], R)


def test_velocity_mode_walks_then_stops() -> None:
    g = WalkingPatternGenerator()

    def command(gen: WalkingPatternGenerator, n: int) -> None:
        if n == int(8.0 / gen.dt):
            gen.set_velocity(0.0, 0.0, 0.0)

    g.set_velocity(0.1, 0.0, 0.0)
    assert g.in_process and g.mode == "velocity"
    rec = run(g, on_tick=command)
    assert not g.in_process
    assert g.com[0] > 0.4
    d = g.left_foot[:3, 3] - g.right_foot[:3, 3]
    assert d[0] == pytest.approx(0.0, abs=1e-9) and d[1] == pytest.approx(SPACING, abs=1e-9)
    assert np.abs(rec["zmp_model"][:, :2] - rec["zmp"][:, :2]).max() < 0.01
    # turning while walking
    g.set_velocity(0.05, 0.0, 0.15)
    for _ in range(int(10.0 / g.dt)):
        g.step()
    g.stop()
    run(g)
    assert math.degrees(yaw(g.waist_attitude)) > 45.0


def _stance_x(g: WalkingPatternGenerator) -> float:
    return 0.5 * float(g.left_foot[0, 3] + g.right_foot[0, 3])


def test_velocity_mode_lifts_off_within_a_step_and_the_preview_follows() -> None:
    """From standing the first step lifts off initial_double_support (1 s, a step's time) after the command, with
    no still hold; the balanced first double support keeps the preview's model ZMP on its reference (without it
    the model ZMP jumped 0.9 m off the feet at the first tick). velocity_start_hold adds a still time first."""
    for hold, lift in ((0.0, 1.0), (1.6, 2.6)):
        g = WalkingPatternGenerator(velocity_start_hold=hold)
        g.set_velocity(0.1, 0.0, 0.0)
        rec = run(g, on_tick=lambda gen, n: gen.set_velocity(0.0, 0.0, 0.0) if n == 1000 else None)
        first = rec["t"][np.argmax(rec["phase"] != 0)]
        assert first == pytest.approx(lift, abs=2 * g.dt)
        assert np.abs(rec["zmp_model"][:, :2] - rec["zmp"][:, :2]).max() < 0.005
    with pytest.raises(ValueError, match="velocity_start_hold"):
        WalkingPatternGenerator(velocity_start_hold=-1.0)


def test_velocity_mode_ends_where_the_reference_went() -> None:
    """A command sampled every tick (track_velocity, as pg.velocitydes), varying, started at 0.02 m/s as a hand
    starts: the steps make up the late start and the changes the preview window had committed, and with the
    command at zero the feet come side by side where its integral went (the old velocity mode ended 0.2-0.3 m
    short: its start waited 2.6 s and it planned each step from the last one). Steps never go back, and never
    catch up by more than a tenth of the longest step beyond the steady step."""
    g = WalkingPatternGenerator()
    g.set_velocity(0.02, 0.0, 0.0)
    x0 = _stance_x(g)
    integral = [0.0]

    def command(gen: WalkingPatternGenerator, n: int) -> None:
        t = n * gen.dt
        v = 0.0 if t >= 10.0 else min(0.02 + 0.1 * t, 0.1 + 0.04 * math.sin(t))
        integral[0] += gen.velocity[0] * gen.dt  # what the engine integrated this tick
        gen.track_velocity(v, 0.0, 0.0)

    rec = run(g, on_tick=command)
    end = _stance_x(g)
    assert end >= x0 + integral[0] - 0.01
    assert end <= x0 + integral[0] + 0.14 * 1.6 + 0.07  # at most the committed steps (fastest command) beyond
    d = g.left_foot[:3, 3] - g.right_foot[:3, 3]
    assert d[0] == pytest.approx(0.0, abs=1e-9) and d[1] == pytest.approx(SPACING, abs=1e-9)
    for k in (0, 1):
        x = np.array([m[0, 3] for m in rec["left" if k == 0 else "right"]])
        assert np.all(np.diff(x) >= -1e-12)  # no step back
    assert g.planned_footsteps() == []
    # each landed step ahead of its support foot: at most the fastest steady step (0.14 m/s x 1 s) + 0.04 m
    landed = [i for i in range(1, len(rec["t"])) if rec["phase"][i - 1] != 0 and rec["phase"][i] == 0]
    ahead = [abs(rec["left"][i][0, 3] - rec["right"][i][0, 3]) for i in landed]
    assert max(ahead) <= 0.14 + 0.1 * g.limits.max_step_length + 1e-9
    assert len(landed) >= 10
    assert np.abs(rec["zmp_model"][:, :2] - rec["zmp"][:, :2]).max() < 0.01


def test_velocity_mode_zero_command_walks_to_the_reference_and_stop_does_not() -> None:
    """A walk started at 0.02 m/s whose command went to 0.15 m/s the next tick lags its reference (the first
    steps were committed at 0.02); stopped by a zero command 3 s later, the feet come side by side where the
    reference went (0.45 m), to the millimetre; stop() ends after the committed steps instead, short of it."""
    ends = {}
    for how in ("zero", "stop"):
        g = WalkingPatternGenerator()
        g.set_velocity(0.02, 0.0, 0.0)
        x0 = _stance_x(g)

        def halt(gen: WalkingPatternGenerator, n: int, how: str = how) -> None:
            if n == 1:
                gen.track_velocity(0.15, 0.0, 0.0)
            if n == 600:
                gen.set_velocity(0.0, 0.0, 0.0) if how == "zero" else gen.stop()

        run(g, on_tick=halt)
        ends[how] = _stance_x(g) - x0
    assert ends["zero"] == pytest.approx(0.02 * 0.005 + 0.15 * 2.995, abs=0.002)
    assert ends["stop"] < ends["zero"] - 0.1


def test_track_velocity_refuses_what_the_robot_cannot_step() -> None:
    g = WalkingPatternGenerator()
    g.track_velocity(0.1, 0.0, 0.0)  # not walking from a velocity: nothing
    assert g.velocity == (0.0, 0.0, 0.0) and not g.in_process
    g.set_velocity(0.1, 0.0, 0.0)
    with pytest.raises(ValueError, match="cannot step that fast"):
        g.track_velocity(1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="finite"):
        g.track_velocity(float("nan"), 0.0, 0.0)
    assert g.velocity == (0.1, 0.0, 0.0)


def test_stop_finishes_the_committed_steps_and_stands(straight_walk) -> None:
    _, full = straight_walk
    g = WalkingPatternGenerator()
    g.walk_stepseq(straight_seq())

    def stop_at_5s(gen: WalkingPatternGenerator, n: int) -> None:
        if n == int(5.0 / gen.dt):
            gen.stop()

    rec = run(g, on_tick=stop_at_5s)
    assert len(rec["t"]) < len(full["t"]) - 500
    assert 0.2 < g.com[0] < 1.8
    d = g.left_foot[:3, 3] - g.right_foot[:3, 3]
    assert d[0] == pytest.approx(0.0, abs=1e-12) and d[1] == pytest.approx(SPACING)
    assert np.abs(rec["zmp_model"][:, :2] - rec["zmp"][:, :2]).max() < 0.01
    # identical to the full walk before the stop (nothing inside the preview window changed)
    k = int(5.0 / g.dt)
    assert np.array_equal(rec["com"][:k], full["com"][:k])


# --------------------------------------------------------------------------- validation
BAD_CALLS = [
    ("set_parameter", ("singlesupporttime", -0.1), "single_support"),
    ("set_parameter", ("doublesupporttime", -0.2), "double_support"),
    ("set_parameter", ("stepheight", "high"), "step_height"),
    ("set_parameter", ("comheight", 0.0), "com_height"),
    ("set_parameter", ("nonsense", 1.0), "unknown parameter"),
    ("set_parameter", ("walkmode", 2), "walkmode 2"),
    ("walk_stepseq", ([0, -HALF, 0, 0.5, SPACING, 0],), "max_step_length"),
    ("walk_stepseq", ([0, -HALF, 0, 0.2, -SPACING, 0],), "cross"),
    ("walk_stepseq", ([0, -HALF, 0, 0.1, 0.08, 0],), "too close"),
    ("walk_stepseq", ([0, -HALF, 0, 0.1, SPACING, 60.0],), "max_step_yaw"),
    ("walk_stepseq", ([0, -HALF, 0, 0.1, SPACING],), "multiple of 3"),
    ("walk_stepseq", ([0, 0, 0, 0.1, SPACING, 0],), "sign of y"),
    ("walk_stepseq", ([0, -HALF, 0],), "at least one step"),
    ("set_velocity", (1.0, 0.0, 0.0), "cannot step that fast"),
    ("set_velocity", (float("nan"), 0.0, 0.0), "finite"),
]


@pytest.mark.parametrize("method,args,message", BAD_CALLS)
def test_bad_commands_raise_and_leave_the_generator_unchanged(method, args, message) -> None:
    g = WalkingPatternGenerator()
    before = fingerprint(g)
    with pytest.raises(ValueError, match=message):
        getattr(g, method)(*args)
    assert fingerprint(g) == before


def test_bad_commands_while_walking_change_nothing() -> None:
    a, b = WalkingPatternGenerator(), WalkingPatternGenerator()
    seq = straight_seq(4)
    a.walk_stepseq(seq)
    b.walk_stepseq(seq)

    def meddle(gen: WalkingPatternGenerator, n: int) -> None:
        if n == 900:
            before = fingerprint(gen)
            for call, args in (("set_parameter", ("singlesupporttime", -1.0)),
                               ("set_parameter", ("comheight", 0.7)),
                               ("walk_stepseq", (seq,)),
                               ("set_velocity", (3.0, 0.0, 0.0)),
                               ("set_parameter", ("bogus", 0))):
                with pytest.raises(ValueError):
                    getattr(gen, call)(*args)
            assert fingerprint(gen) == before

    ra, rb = run(a), run(b, on_tick=meddle)
    for key in ("com", "zmp", "left", "right"):
        assert np.array_equal(ra[key], rb[key])


def test_a_parameter_that_makes_the_velocity_infeasible_is_refused() -> None:
    g = WalkingPatternGenerator()
    g.set_velocity(0.3, 0.0, 0.0)  # 0.3 m per 1 s step
    for _ in range(100):
        g.step()
    before = fingerprint(g)
    with pytest.raises(ValueError, match="cannot step that fast"):
        g.set_parameter("singlesupporttime", 1.5)  # 0.51 m steps
    assert fingerprint(g) == before
    g.set_parameter("singlesupporttime", 0.6)  # shorter steps are fine
    assert g.get_parameter("single_support") == 0.6


def test_parameters_apply_to_the_next_plan() -> None:
    g = WalkingPatternGenerator()
    g.set_parameter(":singlesupporttime", 0.6)
    g.set_parameter("doublesupporttime", 0.1)
    g.set_parameter("walkmode", 4)
    assert g.get_parameter("single_support") == 0.6 and g.parameters["walkmode"] == 4
    steps = g.walk_stepseq(straight_seq(2))
    assert steps[1].start - steps[0].start == pytest.approx(0.7)
    rec = run(g)
    lengths = [b - a for a, b, _ in _single_supports(rec["phase"])]
    assert all(n == round(0.6 / g.dt) - 1 for n in lengths)  # ticks strictly inside the swing


# --------------------------------------------------------------------------- footstep convention
def test_stepseq_convention_rotates_the_offset_by_the_new_heading() -> None:
    left, right = (0.0, HALF, 0.0), (0.0, -HALF, 0.0)
    steps = plan_stepseq(left, right, [0, -HALF, 0, 0.2, SPACING, 30.0, 0.0, -SPACING, 0.0],
                         initial_double_support=1.0, single_support=0.8, double_support=0.2)
    s1, s2 = steps
    assert s1.foot == "left" and s1.support == "right"
    c, s = math.cos(math.radians(30)), math.sin(math.radians(30))
    assert (s1.x, s1.y) == pytest.approx((c * 0.2 - s * SPACING, -HALF + s * 0.2 + c * SPACING))
    assert s1.theta == pytest.approx(math.radians(30))
    assert s2.foot == "right" and s2.theta == pytest.approx(math.radians(30))
    assert (s1.start, s2.start, s2.end) == pytest.approx((1.0, 2.0, 2.8))


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-0.15, 0.3), st.floats(0.0, 0.1), st.floats(-25.0, 25.0)),
                min_size=1, max_size=8))
def test_stepseq_round_trip(raw) -> None:
    seq = [0.0, -HALF, 0.0]
    side = 1.0
    for x, extra, th in raw:
        seq += [x, side * (SPACING + extra), th]
        side = -side
    steps = plan_stepseq((0.0, HALF, 0.0), (0.0, -HALF, 0.0), seq)
    poses = {"left": (0.0, HALF, 0.0), "right": (0.0, -HALF, 0.0)}
    for k, step in enumerate(steps):
        x, y, th = relative_triple(poses[step.support], (step.x, step.y, step.theta))
        assert (x, y, math.degrees(th)) == pytest.approx(tuple(seq[3 * k + 3:3 * k + 6]), abs=1e-9)
        poses[step.foot] = (step.x, step.y, step.theta)
    assert [s.foot for s in steps] == ["left", "right"] * (len(steps) // 2) + ["left"] * (len(steps) % 2)


@settings(max_examples=30, deadline=None)
@given(st.floats(0.41, 2.0), st.sampled_from([1.0, -1.0]))
def test_too_long_steps_are_refused(x, sign) -> None:
    with pytest.raises(ValueError, match="longer than max_step_length"):
        plan_stepseq((0.0, HALF, 0.0), (0.0, -HALF, 0.0), [0, -HALF, 0, sign * x, SPACING, 0],
                     limits=StepLimits(max_step_length=0.4))


# --------------------------------------------------------------------------- cost
def test_step_cost_per_tick() -> None:
    g = WalkingPatternGenerator()
    g.walk_stepseq(straight_seq(4))
    n = 0
    t0 = time.perf_counter()
    while g.in_process:
        g.step()
        n += 1
    per_tick = (time.perf_counter() - t0) / n
    print(f"WalkingPatternGenerator.step: {per_tick * 1e6:.1f} us per tick over {n} ticks")
    assert per_tick < 300e-6
