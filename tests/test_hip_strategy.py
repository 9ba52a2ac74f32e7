"""The hip strategy (sotshell/walking/hip_strategy.py): the torso rolled toward a sideways push beyond the ankles,
one feature row while it acts and none otherwise; G1 pushed toward its stance side early in a single support
walks on (it fell before), and an unpushed walk never uses it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from sotshell.robots.description import load_description
from sotshell.shell.cli import main

DEMOS = Path(__file__).resolve().parent.parent / "demos"
ROBOTS = Path(__file__).resolve().parent.parent / "robots"


def _hip(robot: str) -> Interpreter:
    it = Interpreter(robot=robot)
    it.execute("new HipStrategy h")
    it.pool.signal("h.state").set_value(np.zeros(it.pool.get("h").nv), 0)
    it.pool.signal("h.dcmerror").set_value(np.zeros(3), 0)
    return it


def test_a_robot_without_a_hip_strategy_table_never_uses_it():
    it = _hip("talos")
    it.pool.signal("h.dcmerror").set_value(np.array([0.0, 0.3, 0.0]), 0)
    for t in range(1, 20):
        assert it.value("h.error", t).shape == (0,) and it.value("h.jacobian", t).shape[0] == 0
    assert "joint (none), gain 0" in it.execute("h.gains")
    with pytest.raises(SotError, match="names no torso roll joint"):
        it.execute("h.gains 10 0.02 0.3 0.05")


def test_a_lateral_dcm_offset_rolls_the_torso_toward_it_then_lets_go():
    it = _hip("g1")
    h = it.pool.get("h")
    assert (h.joint_name, h.gain, h.threshold, h.max_angle, h.time_constant) == \
        ("waist_roll_joint", 20.0, 0.02, 0.3, 0.05)
    assert it.value("h.error", 1).shape == (0,)  # nothing asked: no row
    it.pool.signal("h.dcmerror").set_value(np.array([0.0, 0.03, 0.0]), 1)  # 1 cm past the threshold, to the left
    e = it.value("h.error", 2)
    # θ* = -20 x 0.01 = -0.2 rad (the head toward +y), filtered: θ = -0.2 x 0.005 / 0.05 after one period
    np.testing.assert_allclose(e, [0.02])  # q - (q0 + θ), q = q0
    J = it.value("h.jacobian", 2)
    assert J.shape == (1, h.nv) and J[0, h.index] == 1.0 and J.sum() == 1.0
    for t in range(3, 200):
        it.value("h.error", t)
    assert h.theta == pytest.approx(-0.2, abs=1e-6)
    it.pool.signal("h.dcmerror").set_value(np.array([0.0, 0.5, 0.0]), 200)
    for t in range(200, 400):
        it.value("h.error", t)
    assert h.theta == pytest.approx(-0.3, abs=1e-6)  # within max_angle
    it.pool.signal("h.dcmerror").set_value(np.zeros(3), 400)
    for t in range(400, 700):
        rows = it.value("h.error", t).shape[0]
    assert rows == 0 and h.theta == 0.0  # back within AT_REST: no row, the posture holds the joint again
    assert h.summary() == {"hip_strategy_activations": 1, "hip_strategy_peak_rad": pytest.approx(0.3)}
    # in the heading: a DCM offset forward, the walk heading 90 degrees left, is a lateral one to the right
    it.execute("set h.heading [4,4]((0,-1,0,0),(1,0,0,0),(0,0,1,0),(0,0,0,1))")
    it.pool.signal("h.dcmerror").set_value(np.array([0.03, 0.0, 0.0]), 700)
    for t in range(700, 900):
        it.value("h.error", t)
    assert h.theta == pytest.approx(0.2, abs=1e-6)


def test_the_description_names_its_keys(tmp_path):
    text = (ROBOTS / "g1.toml").read_text().replace("time_constant = 0.05", "time_constant = 0.05\ndelay = 0.1")
    (tmp_path / "g1.toml").write_text(text)
    with pytest.raises(ValueError, match="hip_strategy: unknown delay"):
        load_description(str(tmp_path / "g1.toml"))
    assert dict(load_description("g1").hip_strategy)["joint"] == "waist_roll_joint"
    assert load_description("talos").hip_strategy == ()


def _walk_pushed(tmp_path: Path, tick: int, force: float, before_play: str = "") -> tuple[int, dict]:
    """demos/walk-push.sot on G1, pushed toward 270 deg at `tick`, with the angular momentum task left without
    rows (it changes which of these instants fall: docs/push-map.md), `before_play` run before the walk: the exit
    status and the run's summary."""
    out = tmp_path / f"push-{tick}.json"
    walk_push = tmp_path / "walk-push.sot"  # walk-push.sot with taskMomentum off (next to walk-graph.sot's copy)
    walk_push.write_text((DEMOS / "walk-push.sot").read_text().replace(
        "OpenHRP.play 100\n", "unplug featureMomentum.active\nset featureMomentum.active 0\n" + before_play +
        "OpenHRP.play 100\n", 1))
    (tmp_path / "walk-graph.sot").write_text((DEMOS / "walk-graph.sot").read_text())
    code = main(["--robot", "g1", str(walk_push), "--param", f"pushtick={tick}", "--param", "angle=270",
                 "--param", f"force={force}", "--param", "aftertick=2100", "--summary", str(out)])
    return code, json.loads(out.read_text())


@pytest.mark.slow
def test_g1_pushed_toward_its_stance_side_early_in_a_single_support_walks_on(tmp_path):
    """demos/walk-push.sot, 18 N x 0.2 s toward the stance side (270 deg, on the right foot) 75-95 ms after a
    lift-off (64-67 % of the LIP's bound there, 27-29 N: stop 45's, counted from the plan's DCM; 82 % of the 22 N
    counted from the sole's centre before): with the hip strategy G1 walks on to the end at each of these
    instants, the strategy used; without it (gain 0), the landing time chosen on the DCM off (step_timing, stop
    45) and without the lift-off held on the DCM at the next double support (hold_dcm, stop 45: that hold alone
    takes it) it falls. At 20 N (before stop 45) the outcome flipped
    from one instant to the next 5 ms later (927 and 937 fell, 932, 942 and 947 walked on) and with the rounding
    of the control: this test held at 937 alone until the solver's products moved to scipy's BLAS (issue 20)."""
    for tick in (927, 937, 947):
        code, data = _walk_pushed(tmp_path, tick, 18)
        assert code == 0 and not data["fell"] and data["ticks"] == 100 + tick + 2100, tick
        assert data["hip_strategy_activations"] >= 1 and data["hip_strategy_peak_rad"] <= 0.3 + 1e-9
    # (and with the soles' compliance about the roll axis too, as before stop 46: without it, robots/g1.toml's
    # footroll 0, the ankles take this push by themselves)
    no_hip = "featureHip.gains 0 0.02 0.3 0.05\npg.stepAdjustmentGain step_timing 0\nset stab.footroll 1\n"
    assert not _walk_pushed(tmp_path, 937, 18, no_hip)[1]["fell"]  # the lift-off held on the DCM alone
    assert _walk_pushed(tmp_path, 937, 18, no_hip + "pg.stepAdjustmentGain hold_dcm 0\n")[1]["fell"]
    assert not _walk_pushed(tmp_path, 937, 18, no_hip.replace("footroll 1", "footroll 0") +
                            "pg.stepAdjustmentGain hold_dcm 0\n")[1]["fell"]  # the pitch-only ankles alone
