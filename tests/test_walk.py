"""Walking in MuJoCo: the demos' stack (pattern generator, stabilizer, feet / CoM / waist / posture tasks) on
the simulated Talos. The scripts are the demo files themselves, with a shorter footstep plan where it says."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

DEMOS = Path(__file__).resolve().parent.parent / "demos"
STEPSEQ = re.compile(r"^pg\.parsecmd :stepseq .*$", re.M)


def demo_text(name: str, stepseq: str | None = None, play: int | None = None, before_walk: str = "") -> str:
    """A demo's text, its footsteps and its walking time replaced; `before_walk` runs just before them."""
    text = (DEMOS / name).read_text()
    if stepseq is not None:
        assert STEPSEQ.search(text), name
        text = STEPSEQ.sub(lambda m: f"{before_walk}\npg.parsecmd :stepseq {stepseq}", text, count=1)
    if play is not None:
        text = re.sub(r"^OpenHRP\.play 3600$", f"OpenHRP.play {play}", text, count=1, flags=re.M)
    return text


def run(text: str, name: str = "walk.sot") -> tuple[Interpreter, dict]:
    it = Interpreter()
    it.execute(text, str(DEMOS / name))  # named as the demo file: its `import walk-graph.sot` is found beside it
    pg, dev = it.pool.entities["pg"], it.pool.entities["OpenHRP"]
    return it, {**pg.summary()["walk"], "device": dev.summary()}


FOUR = "0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.0 0.17 0.0"
# 1.6 s still start + 1 s first double support + 5 steps (4.8 s) + 1 s final double support + settling: 11 s


TRACE = """new Tracer tr
tr.add pg.comref comref
tr.add pg.zmpref zmpref
tr.add pg.leftfootref leftfootref
tr.add pg.rightfootref rightfootref
tr.add OpenHRP.zmp zmp
tr.add dynMeasured.com com
tr.open {dir}/
tr.start"""


def test_four_steps_in_mujoco(tmp_path):
    it, w = run(demo_text("walk.sot", FOUR, play=2200, before_walk=TRACE.format(dir=tmp_path)))
    assert not w["fell"] and not w["device"]["fell"]
    assert w["steps"] == 5
    assert it.value("pg.inprocess") == 0
    assert w["distance_m"] == pytest.approx(0.8, abs=0.05)
    assert w["max_foot_slip_m"] < 0.01
    assert w["zmp_error_rms_m"] < 0.06
    assert w["com_error_rms_m"] < 0.01
    base = it.value("OpenHRP.robotState")
    assert abs(base[1]) < 0.02 and abs(base[5]) < 0.03  # no side drift, no yaw
    assert base[2] > 0.95
    # the picture of the walk, from the trace
    pytest.importorskip("matplotlib")
    from sotshell.shell.plot_command import main

    it.execute("tr.close")
    assert main([str(tmp_path), "-o", str(tmp_path / "walk.png")]) == 0
    png = (tmp_path / "walk.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20000
    from sotshell.walking.plot import footprints, read_trace_dir

    tr = read_trace_dir(tmp_path)
    assert set(tr) == {"comref", "zmpref", "leftfootref", "rightfootref", "zmp", "com"}
    # the left foot stands at its start, then after each of its steps (3 of them): 4 footprints
    assert len(footprints(tr["leftfootref"])) == 4


def test_walk_legs_in_mujoco():
    """The paper's articular mode: taskLegs on pg.legsref, 4 steps."""
    it, w = run(demo_text("walk-legs.sot", FOUR, play=2200), "walk-legs.sot")
    assert not w["fell"] and w["steps"] == 5
    assert w["distance_m"] == pytest.approx(0.8, abs=0.05)
    assert w["max_foot_slip_m"] < 0.01


def test_a_push_at_mid_walk_with_the_stabilizer():
    """40 N on the chest, sideways, for 0.2 s in the third step's single support."""
    text = demo_text("walk.sot", FOUR, play=1000)
    text += "\nOpenHRP.push chest 0 40 0 0.2\nOpenHRP.play 1200\n"
    it, w = run(text)
    assert not w["fell"]
    assert w["steps"] == 5 and it.value("pg.inprocess") == 0
    assert w["distance_m"] == pytest.approx(0.8, abs=0.06)


#: walk-graph.sot's angular momentum task left without rows (its `active` no longer follows pg.inprocess)
MOMENTUM_OFF = "unplug featureMomentum.active\nset featureMomentum.active 0\n"


def _pushed(demo: str, pushtick: int, angle: float, robot: str = "talos", force: float = 60.0, extra: str = "",
            **gains: float | None) -> dict:
    """A pushing demo (walk-push.sot, walk-turn-push.sot: ``force`` N on the chest for 0.2 s at ``pushtick``
    toward ``angle``), the walk going on to its end; the Stabilizer's ``gains`` given set before the walk (None:
    the robot's), and the ``extra`` lines. Its walk summary."""
    text = (DEMOS / demo).read_text()
    extra += "".join(f"set stab.{name} {value}\n" for name, value in gains.items() if value is not None)
    text = text.replace("OpenHRP.play 100\n", f"{extra}OpenHRP.play 100\n", 1)
    it = Interpreter(robot=robot, variables={"pushtick": str(pushtick), "angle": str(angle), "force": f"{force:g}",
                                             "aftertick": "2100"})
    it.execute(text, str(DEMOS / demo))
    return it.pool.entities["pg"].summary()["walk"]


def _pushed_as_the_right_stance_begins(kfoot: float | None, landingtilt: float | None = None,
                                      landingdescent: float | None = None) -> dict:
    """demos/walk-push.sot pushed forward at pushtick 900 (the left foot's lift-off); ``kfoot`` / ``landingtilt``
    / ``landingdescent`` given: the Stabilizer's foot compliance / landing tilt / landing descent at that gain."""
    return _pushed("walk-push.sot", 900, 0, kfoot=kfoot, landingtilt=landingtilt, landingdescent=landingdescent)


@pytest.mark.slow
def test_a_forward_push_at_the_lift_off_is_taken_by_the_ankles():
    """Issue 23: pushed forward as the left foot lifts off (the right stance begins), Talos used to pivot on its
    stance toe for a whole step (the DCM 0.1 m ahead, under the step adjustment's threshold) and fell after the
    next landing. The foot compliance (robots/talos.toml [stabilizer] kfoot) keeps the soles flat: the walk goes
    on, no slide. The landing tilt (the next foot set down on the floor the pitched robot stands on) takes it
    by itself too, and so does the landing descent (the landed foot that carries nothing goes down to the floor),
    and since stop 37 the angular momentum held at zero while walking (walk-graph.sot's taskMomentum); without any
    of them, the robot falls."""
    w = _pushed_as_the_right_stance_begins(None)
    assert not w["fell"] and w["steps"] == 10
    assert w["distance_m"] == pytest.approx(1.8, abs=0.05)
    assert w["max_foot_slip_m"] < 0.03
    w = _pushed_as_the_right_stance_begins(0.0, landingdescent=0.0)  # no ankle damping: the landing tilt alone
    assert not w["fell"] and w["steps"] == 10
    w = _pushed_as_the_right_stance_begins(0.0, 0.0)  # the landing descent alone
    assert not w["fell"] and w["steps"] == 10
    w = _pushed_as_the_right_stance_begins(0.0, 0.0, 0.0)  # the angular momentum held at zero alone
    assert not w["fell"] and w["steps"] == 10
    with pytest.raises(SotError, match="fell"):  # none
        _pushed("walk-push.sot", 900, 0, extra=MOMENTUM_OFF, kfoot=0.0, landingtilt=0.0, landingdescent=0.0)


def _pushed_in_a_side_step(descent: float | None) -> dict:
    """demos/walk-turn-push.sot (walk-turn's quarter turn, then side steps of 0.1 m) pushed toward world +x (the
    robot's right, after the turn) at pushtick 2220, as its left foot steps out; ``descent`` given: the
    Stabilizer's landing descent at that speed."""
    return _pushed("walk-turn-push.sot", 2220, 0, landingdescent=descent)


@pytest.mark.slow
def test_a_foot_that_lands_short_of_the_floor_goes_down_to_it():
    """Pushed toward its right as its left foot steps out sideways (the feet 0.27 m apart), Talos, tilted on its
    right foot, set the left one down above the real floor: it carried 0 N for the whole double support, the right
    foot lifted off on time, the robot dropped onto the left one and fell over it. The landing descent (the foot
    that should carry weight and carries nothing goes down until it touches, robots/talos.toml) takes it; since
    stop 37 the angular momentum held at zero while walking takes it too; without either, it falls."""
    w = _pushed_in_a_side_step(None)
    assert not w["fell"] and w["steps"] == 10 and w["max_foot_slip_m"] < 0.03
    w = _pushed_in_a_side_step(0.0)
    assert not w["fell"] and w["steps"] == 10
    with pytest.raises(SotError, match="fell"):
        _pushed("walk-turn-push.sot", 2220, 0, extra=MOMENTUM_OFF, landingdescent=0.0)


@pytest.mark.slow
def test_g1_pushed_forward_at_a_lift_off_sets_its_foot_down_on_the_floor():
    """G1, pushed forward at 30 N as its right foot lifts off (walk-push.sot, pushtick 720), ended the stance rolled
    0.04 rad on its right sole's outer edge; the left foot landed above the floor and carried nothing for the
    whole double support, the weight then fell on it at once and a rocking grew until it fell. The landing
    descent (robots/g1.toml) sets the foot down: the walk goes on to its end. (So does the hip strategy, which
    rolls the torso against the sideways part of the roll, the angular momentum held at zero while walking, and,
    since stop 44, the foot force difference control, which levels the robot onto both feet in the double support,
    and since stop 45 the lift-off held while the DCM is beyond the plan's (hold_dcm): without any of them, it
    falls.)"""
    w = _pushed("walk-push.sot", 720, 0, robot="g1", force=30)
    assert not w["fell"] and w["steps"] == 10 and w["max_foot_slip_m"] < 0.03
    no_hip = "featureHip.gains 0 0.02 0.3 0.05\n"
    w = _pushed("walk-push.sot", 720, 0, robot="g1", force=30, extra=no_hip + MOMENTUM_OFF, landingdescent=0.0)
    assert not w["fell"] and w["steps"] == 10  # the force difference control alone
    no_dcm_hold = "pg.stepAdjustmentGain hold_dcm 0\n"
    w = _pushed("walk-push.sot", 720, 0, robot="g1", force=30, extra=no_hip + MOMENTUM_OFF, landingdescent=0.0,
                forcedifference=0.0)
    assert not w["fell"] and w["steps"] == 10  # the lift-off held on the DCM alone
    with pytest.raises(SotError, match="fell"):  # (with the soles' roll compliance of before stop 46 too)
        _pushed("walk-push.sot", 720, 0, robot="g1", force=30, extra=no_hip + MOMENTUM_OFF + no_dcm_hold,
                landingdescent=0.0, forcedifference=0.0, footroll=1.0)
    w = _pushed("walk-push.sot", 720, 0, robot="g1", force=30, landingdescent=0.0)
    assert not w["fell"] and w["steps"] == 10


@pytest.mark.slow
def test_g1_pushed_toward_its_next_stance_foot_waits_to_lift_off():
    """G1 pushed at 20 N toward its left 50 ms before its left foot is to carry it (walk-push.sot, pushtick 710:
    the double support before the second step) fell: it lifted its right foot on time and the push drove it over
    its left sole's outer edge. The momentum observer (demos/walk-graph.sot) sees the push within 10 ms; the
    lift-off waits 0.3 s (robots/g1.toml hold_force), the ZMP reference half-way back to the feet's middle, and
    the walk goes on to its end (since stop 45 held 0.3 s more at the lift-off: the DCM still beyond the plan's,
    hold_dcm). Without the observer's force the landing time chosen on the DCM (step_timing, stop 45) takes it
    too: the next step lands early; without either, it falls."""
    w = _pushed("walk-push.sot", 710, 90, robot="g1", force=20)
    assert not w["fell"] and w["steps"] == 10 and w["max_foot_slip_m"] < 0.03
    assert w["step_adjustment"]["held_lift_offs"] == 1 and w["step_adjustment"]["held_s"] == pytest.approx(0.6)
    w = _pushed("walk-push.sot", 710, 90, robot="g1", force=20, extra="pg.stepAdjustmentGain hold_dcm 0\n")
    assert not w["fell"] and w["step_adjustment"]["held_s"] == pytest.approx(0.3)  # the force's hold alone
    w = _pushed("walk-push.sot", 710, 90, robot="g1", force=20, extra="unplug pg.externalforce\n")
    assert not w["fell"] and w["step_adjustment"]["early_landings"] >= 1
    with pytest.raises(SotError, match="fell"):
        _pushed("walk-push.sot", 710, 90, robot="g1", force=20,
                extra="unplug pg.externalforce\npg.stepAdjustmentGain step_timing 0\n")


@pytest.mark.slow
def test_g1_waits_to_lift_off_while_its_dcm_is_beyond_the_plan_s():
    """G1 pushed at 30 N toward its right in the right single support (walk-push.sot, pushtick 1010: beyond the
    capture bound there, 22 N, and yet taken): its left foot lands, its right one steps 9 cm out, and the double
    support after that step begins with the DCM 15 cm beyond the plan's toward the right foot, which is to carry
    it next. Lifting the left foot on time, it fell over the right sole's outer edge. Held at the lift-off while
    the DCM is 2 cm beyond the plan's toward that foot (robots/g1.toml hold_dcm; 0.6 s in all), the ZMP at that
    edge brings the DCM back to 3 cm and the walk goes on; without it, it falls. (The landing time chosen on the
    DCM, step_timing, takes it as well, without a hold: it is off in the first two runs.)"""
    no_timing = "pg.stepAdjustmentGain step_timing 0\n"
    w = _pushed("walk-push.sot", 1010, 270, robot="g1", force=30, extra=no_timing)
    assert not w["fell"] and w["steps"] == 10 and w["max_foot_slip_m"] < 0.03
    assert w["step_adjustment"]["held_lift_offs"] >= 1
    with pytest.raises(SotError, match="fell"):  # (with the soles' roll compliance of before stop 46 too)
        _pushed("walk-push.sot", 1010, 270, robot="g1", force=30,
                extra=no_timing + "pg.stepAdjustmentGain hold_dcm 0\n", footroll=1.0)
    w = _pushed("walk-push.sot", 1010, 270, robot="g1", force=30)
    assert not w["fell"] and w["steps"] == 10 and w["max_foot_slip_m"] < 0.03


def test_a_turn_in_mujoco():
    """walk-turn's footsteps, shortened: 3 steps turning 15 degrees each, then the closing step."""
    turn = "0.0 0.085 0.0  0.0 -0.17 -15.0  0.0 0.17 -15.0  0.0 -0.17 -15.0  0.0 0.17 0.0"
    it, w = run(demo_text("walk-turn.sot", turn, play=2000), "walk-turn.sot")
    assert not w["fell"] and it.value("pg.inprocess") == 0
    yaw = it.value("OpenHRP.robotState")[5]
    assert yaw == pytest.approx(math.radians(-45.0), abs=math.radians(5.0))
    assert w["max_foot_slip_m"] < 0.015


@pytest.mark.slow
def test_the_ten_step_demo(tmp_path):
    """demos/walk.sot as the CLI runs it: 1.8 m forward, standing at the end, figures in --summary."""
    from sotshell.shell.cli import main

    out = tmp_path / "walk.json"
    assert main([str(DEMOS / "walk.sot"), "--summary", str(out)]) == 0
    data = json.loads(out.read_text())
    w = data["walk"]
    assert w["steps"] == 10 and not w["fell"] and not data["fell"]
    assert data["ticks"] == 100 + 3600  # the whole demo ran: standing again (pg.inprocess 0) at the end
    assert w["distance_m"] >= 1.5
    assert w["max_foot_slip_m"] < 0.015
    # (9.0 mm before the angular momentum was held at zero while walking, 10.2 with it: docs/push-map.md)
    assert np.isfinite(w["zmp_error_rms_m"]) and w["com_error_rms_m"] < 0.011
