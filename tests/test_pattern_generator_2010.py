"""The 2010 PatternGenerator: its further signals, commands and parsecmd options, jrl-walkgen's step stack, and
steps added while walking (addStep, the on-line stepping entities)."""

import math

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError
from sotshell.walking.pattern_generator import PARSECMD
from sotshell.walking.pg.commands import OPTIONS_2010, arc_triples
from sotshell.walking import PARAMETERS

DT = 0.005


def _pg(extra: str = "") -> Interpreter:
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control\n"
               "new PatternGenerator pg\n" + extra + "pg.initState")
    return it


def _play(it: Interpreter, n: int) -> None:
    it.execute("OpenHRP.periodicCall addSignal pg.comref" if "pg.comref" not in
               it.execute("OpenHRP.periodicCall print") else "")
    it.execute(f"OpenHRP.play {n}")


def test_2010_spellings_name_the_same_signals():
    it = _pg("new Dynamic dyn\nplug OpenHRP.state dyn.position\nplug dyn.com pg.com\n")
    it.execute("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17 0.0  0.0 -0.17 0.0")
    _play(it, 700)
    for old, new in (("LeftFootRef", "leftfootref"), ("RightFootRef", "rightfootref"), ("ZMPRef", "zmpref"),
                     ("dcomref", "comrefvel")):
        np.testing.assert_array_equal(it.value(f"pg.{old}"), it.value(f"pg.{new}"))
    it.execute("new Dynamic d2\nplug OpenHRP.state d2.position\nd2.createOpPoint lf left_foot\n"
               "plug d2.lf pg.leftfootcurrentpos")
    assert it.pool.signal("pg.leftfootcurrent").source is it.pool.signal("d2.lf")


def test_support_foot_dot_and_init_refs_during_a_walk():
    it = _pg()
    init_left = it.value("pg.leftfootref")
    it.execute("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.0 0.17 0.0")
    seen = set()
    prev = None
    for _ in range(900):
        it.execute("OpenHRP.inc")
        phase, sup = it.value("pg.contactphase"), it.value("pg.SupportFoot")
        if phase == 1:  # the left foot supports
            assert sup == 1
        elif phase == -1:
            assert sup == 0
        seen.add((phase, sup))
        lf, dlf = it.value("pg.leftfootref"), it.value("pg.dotleftfootref")
        if phase:  # the foot in the air
            swing = "pg.rightfootref" if phase == 1 else "pg.leftfootref"
            np.testing.assert_array_equal(it.value("pg.flyingfootref"), it.value(swing))
        if prev is not None and phase == -1:  # the left foot swings: d/dt of its pose
            np.testing.assert_allclose(dlf[:3], (lf - prev)[:3] / DT, atol=0.02)
        np.testing.assert_array_equal(dlf[3], [0, 0, 0, 1])  # as sot-pattern-generator fills it
        prev = lf
    assert {(1, 1), (-1, 0)} <= seen
    np.testing.assert_array_equal(it.value("pg.initleftfootref"), init_left)
    np.testing.assert_allclose(it.value("pg.initwaistposref"), it.value("OpenHRP.state")[:3], atol=1e-9)
    np.testing.assert_allclose(it.value("pg.initwaistattref"), it.value("OpenHRP.state")[3:6], atol=1e-9)
    assert it.value("pg.leftfootref")[0, 3] > init_left[0, 3] + 0.15


def test_init_state_from_the_plugged_position_and_walkingerrorposition():
    it = _pg()
    state = it.value("OpenHRP.state").copy()  # (value gives a read-only snapshot)
    state[0] += 0.3  # the robot stands elsewhere
    it.execute("OpenHRP.set [38](" + ",".join(f"{v:.17g}" for v in state) + ")\nplug OpenHRP.state pg.position\n"
               "pg.initState")
    assert it.value("pg.initleftfootref")[0, 3] == pytest.approx(0.3 - 0.00885, abs=1e-4)
    motor = np.full(32, 0.01)
    it.execute("set pg.motorcontrol [32](" + ",".join(["0.01"] * 32) + ")")
    np.testing.assert_allclose(it.value("pg.walkingerrorposition"), (it.value("pg.legsref")[6:] - motor) / DT)
    it.execute("plug OpenHRP.previousState pg.motorcontrol")  # the full state: its joints are used
    np.testing.assert_allclose(it.value("pg.walkingerrorposition"),
                               (it.value("pg.legsref")[6:] - it.value("OpenHRP.state")[6:]) / DT)


def test_velocitydes_walks_while_plugged():
    it = _pg("new VectorConstant v\nset v.out [3](0.1,0,0)\n")
    it.execute("plug v.out pg.velocitydes")
    _play(it, 1000)
    assert it.value("pg.inprocess") == 1
    assert it.value("pg.comref")[0] > 0.02
    it.execute("set v.out [3](0,0,0)")
    _play(it, 1600)
    assert it.value("pg.inprocess") == 0


def test_frame_reference_and_zmp_frame():
    it = _pg()
    it.execute("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17 0.0  0.0 -0.17 0.0")
    _play(it, 500)
    world = {k: it.value(f"pg.{k}") for k in ("comref", "zmpref", "leftfootref", "rightfootref")}
    it.execute("pg.FrameReference LeftFootcentered")
    assert it.execute("pg.FrameReference") == "LeftFootcentered"
    inv = np.linalg.inv(world["leftfootref"])
    np.testing.assert_allclose(it.value("pg.leftfootref"), np.eye(4), atol=1e-12)
    np.testing.assert_allclose(it.value("pg.rightfootref"), inv @ world["rightfootref"], atol=1e-12)
    np.testing.assert_allclose(it.value("pg.comref"), (inv @ np.r_[world["comref"], 1])[:3], atol=1e-12)
    it.execute("pg.FrameReference Egocentered")  # the support foot: right (the left swings first)
    assert it.value("pg.SupportFoot") == 0
    np.testing.assert_allclose(it.value("pg.rightfootref"), np.eye(4), atol=1e-12)
    err = pytest.raises(SotError, it.execute, "pg.FrameReference Worl", "t.sot").value
    assert "did you mean 'World'" in str(err) and err.loc.line == 1
    it.execute("pg.FrameReference World\npg.parsecmd :SetZMPFrame local")
    s = it.value("pg.legsref")
    w = pin.SE3(pin.rpy.rpyToMatrix(*s[3:6]), s[:3])
    np.testing.assert_allclose(it.value("pg.zmpref"), w.actInv(world["zmpref"]), atol=1e-12)
    np.testing.assert_allclose(it.value("pg.waistpositionabsolute"), s[:3], atol=1e-12)


def test_2010_options_are_accepted_with_located_notes(tmp_path):
    it = _pg()
    script = """pg.parsecmd :samplingperiod 0.005
pg.parsecmd :previewcontroltime 1.4
pg.parsecmd :armparameters 0.5
pg.parsecmd :LimitsFeasibility 0.0
pg.parsecmd :ZMPShiftParameters 0.015 0.015 0.015 0.015
pg.parsecmd :TimeDistributeParameters 2.0 3.5 1.0 3.0
pg.parsecmd :UpperBodyMotionParameters 0.0 -0.5 0.0
pg.parsecmd :SetAlgoForZmpTrajectory Morisawa
pg.parsecmd :SetAlgoForZmpTrajectory Kajita
pg.parsecmd :onlinechangestepframe relative
pg.parsecmd :samplingperiod 0.01
pg.setParamPreview ${HRP2_CONFIG_DIRECTORY}/PreviewControlParameters.ini
pg.setVrmlDir ${HRP2_MODEL_DIRECTORY}/
pg.setVrml HRP2JRLmainsmall.wrl
pg.setXmlSpec HRP2Specificities.xml
pg.setXmlRank HRP2LinkJointRank.xml
pg.buildModel
pg.buildModel
"""
    out = it.execute(script, "w.sot").splitlines()
    notes = [ln for ln in out if ": note: " in ln]
    lines = {int(ln.split(":")[1]) for ln in notes}
    # noted: arm swing, step-over x3, ZMP shift, Morisawa, another period, the five files, buildModel
    assert lines == {3, 4, 5, 6, 7, 8, 11, 12, 13, 14, 15, 16, 17}
    assert all(ln.startswith("w.sot:") for ln in notes)
    assert "Already parsed" in out[-1]
    assert it.pool.entities["pg"].engine.preview_time == pytest.approx(1.4)
    assert it.execute("pg.displayFiles vrmlmain") == "HRP2JRLmainsmall.wrl"
    for bad, msg in ((":ZMPShiftParameters 0.015 0.015", "takes 4 arguments"),
                     (":SetAlgoForZmpTrajectory Kajta", "did you mean 'Kajita'"),
                     (":armparameters fast", "expected a number"),
                     (":SetZMPFrame waist", "expected world or local"),
                     (":previewcontroltime 0.001", "at least 2 dt")):
        err = pytest.raises(SotError, it.execute, f"pg.parsecmd {bad}", "b.sot").value
        assert msg in str(err) and err.loc.filename == "b.sot"


def test_the_arc_step_stack_walks_on_circles():
    """:supportfoot 1 / :arc 0 0.75 30 -1 / :lastsupport / :finish: the feet on two circles about the centre."""
    it = _pg()
    it.execute("pg.parsecmd :supportfoot 1\npg.parsecmd :arc 0.0 0.75 30.0 -1\npg.parsecmd :lastsupport\n"
               "pg.parsecmd :finish")
    steps = it.pool.entities["pg"].engine.planned_footsteps()
    lf, rf = it.value("pg.leftfootref"), it.value("pg.rightfootref")
    mid = 0.5 * (lf[:2, 3] + rf[:2, 3])
    centre = mid + np.array([0.0, 0.75])
    half = 0.5 * (lf[1, 3] - rf[1, 3])
    arc = steps[:-1]
    for st in arc:
        r = math.hypot(st.x - centre[0], st.y - centre[1])
        assert r == pytest.approx(0.75 + half if st.foot == "right" else 0.75 - half, abs=1e-9)
    assert math.degrees(arc[-1].theta) == pytest.approx(30.0)
    last = steps[-1]  # the feet side by side at the end
    other = arc[-1]
    assert (last.foot, math.hypot(last.x - other.x, last.y - other.y)) == ("left", pytest.approx(2 * half))
    assert len(arc_triples(0.0, 0.75, 30.0, -1, 2 * half)[0]) == len(arc)
    _play(it, 2000)
    assert it.value("pg.inprocess") == 0
    np.testing.assert_allclose(it.value("pg.rightfootref")[:2, 3], [other.x, other.y], atol=1e-9)
    err = pytest.raises(SotError, it.execute, "pg.parsecmd :finish").value
    assert "step stack is empty" in str(err)


def test_a_step_added_while_walking_is_taken():
    it = _pg()
    it.execute("pg.parsecmd :StartOnLineStepSequencing 0.0 -0.085 0.0  0.0 0.17 0.0  0.0 -0.17 0.0")
    _play(it, 300)
    assert it.value("pg.inprocess") == 1
    # the left foot forward, then the right (jrl-walkgen's spelling)
    it.execute("pg.addStep 0.2 0.17 0.0\npg.parsecmd :addstandardonlinestep 0.0 -0.17 0.0")
    assert ": note: " in it.execute("pg.ChangeNextStep 0.805 0.1 0.0 0.0", "c.sot")
    feet = [(s.foot, round(s.x, 4)) for s in it.pool.entities["pg"].engine.planned_footsteps()]
    x = pytest.approx(0.2 - 0.0088, abs=1e-3)
    assert feet[-2:] == [("left", x), ("right", x)]
    _play(it, 2000)
    assert it.value("pg.inprocess") == 0
    assert it.value("pg.leftfootref")[0, 3] == pytest.approx(0.2 - 0.00885, abs=1e-4)
    assert it.value("pg.rightfootref")[0, 3] == pytest.approx(0.2 - 0.00885, abs=1e-4)
    err = pytest.raises(SotError, it.execute, "pg.addStep 0.2 -0.3 0.0\npg.addStep 0.0 -0.17 0.0").value
    assert "cross" in str(err)  # the feet alternate: a right step after the right one is refused


def test_the_time_line_sends_steps_that_follow_the_hands():
    """StepQueue, StepObserver, StepComputerPos, PGManager, TimeLine: steps in place, then forward when the
    hands move forward; the steps sent while walking are walked."""
    it = _pg()
    hand = "[4,4]((1,0,0,{x}),(0,1,0,{y}),(0,0,1,1),(0,0,0,1))"
    it.execute(f"""new StepQueue stepqueue
new StepObserver stepobs
plug pg.leftfootref stepobs.leftfoot
plug pg.rightfootref stepobs.rightfoot
set stepobs.lefthand {hand.format(x=0.3, y=0.2)}
set stepobs.righthand {hand.format(x=0.3, y=-0.2)}
new StepComputerPos stepcomp
stepcomp.setObserver stepobs
plug stepobs.position2handLeft stepcomp.posrefleft
plug stepobs.position2handRight stepcomp.posrefright
set stepcomp.contactfoot 0
stepcomp.thisIsZero record
new PGManager steppg
steppg.initPg
new TimeLine tl
tl.setQueue
tl.setComputer
tl.setPGManager
OpenHRP.periodicCall addSignal tl.trigger
tl.state start""")
    _play(it, 700)
    assert it.execute("tl.state") == "state = started"
    assert it.value("pg.inprocess") == 1
    assert abs(it.value("pg.leftfootref")[0, 3] + 0.00885) < 1e-4  # in place so far
    it.execute(f"set stepobs.lefthand {hand.format(x=0.4, y=0.2)}\n"
               f"set stepobs.righthand {hand.format(x=0.4, y=-0.2)}")
    _play(it, 2400)
    sent = it.pool.entities["steppg"].sent
    assert any(x > 0.05 for x, _, _ in sent)  # forward steps were sent while walking ...
    assert it.value("pg.leftfootref")[0, 3] > 0.05  # ... and walked
    it.execute("tl.state stop")
    _play(it, 2500)
    assert it.value("pg.inprocess") == 0


# -- parsecmd on the declared sub-commands (issue 10, item 6) ---------------------------------------------------
def test_parsecmd_is_one_declaration_with_the_2010_options_and_the_engines_parameters():
    """Every 2010 option and every engine parameter is a declared parsecmd sub-command; each parameter's
    spelling (written once, in the engine's table) sets that parameter."""
    assert set(OPTIONS_2010.names()) <= set(PARSECMD.names())
    it = _pg()
    e = it.pool.entities["pg"].engine
    for name, param in PARAMETERS.items():
        assert PARSECMD.get(":" + param.spelling) is not None
        value = "0" if name == "walkmode" else repr(float(e.get_parameter(name)) * 1.1)
        it.execute(f"pg.parsecmd :{param.spelling.upper()} {value}")  # (case does not matter)
        assert e.get_parameter(name) == pytest.approx(float(value))


@pytest.mark.parametrize("line, column, words", [
    ("pg.parsecmd :stepsq 0 -0.085 0", 13, ["pg.parsecmd has no command ':stepsq'", "did you mean ':stepseq'"]),
    ("pg.parsecmd :ZMPShiftParamters 1 2 3 4", 13, ["did you mean ':ZMPShiftParameters'"]),
    ("pg.parsecmd stepseq 0 -0.085 0", 13, ["starts with ':'", "did you mean ':stepseq'"]),
    ("pg.parsecmd :arc 0 0.75 30", 13, ["pg.parsecmd :arc takes 4 arguments, got 3", "missing S",
                                        "usage: pg.parsecmd :arc X Y DEG S"]),
    ("pg.parsecmd :lastsupport now", 26, ["pg.parsecmd :lastsupport: too many arguments ('now'"]),
    ("pg.parsecmd :omega 1 2", 22, ["too many arguments ('2'"]),
    ("pg.parsecmd :stepseq 0 -0.085 x", 31, ["argument STEPS", "expected a number, got 'x'"]),
    ("pg.parsecmd :SetZMPFrame waist", 26, ["expected world or local, got 'waist'"]),
    ("pg.parsecmd :supportfoot 2", 13, ["pg.parsecmd :supportfoot: the support foot must be 1", "got 2"]),
    ("pg.parsecmd :finish", 13, ["pg.parsecmd :finish: the step stack is empty"]),
])
def test_parsecmd_errors_are_located_from_the_declaration(line, column, words):
    it = _pg()
    err = pytest.raises(SotError, it.execute, line, "w.sot").value
    assert (err.loc.filename, err.loc.line, err.loc.column) == ("w.sot", 1, column), str(err)
    for w in words:
        assert w in err.message


def test_parsecmd_completes_its_commands_and_their_arguments():
    it = _pg()
    assert it.complete("pg.parsecmd :sto") == [":stop", ":StopOnLineStepSequencing"]  # (case does not matter)
    assert it.complete("pg.parsecmd :StartOn") == [":StartOnLineStepSequencing"]
    assert ":singlesupporttime" in it.complete("pg.parsecmd :s")
    assert it.complete("pg.parsecmd :SetZMPFrame l") == ["local"]
    assert it.complete("pg.parsecmd :setalgoforzmptrajectory Mor") == ["Morisawa"]
    assert it.complete("pg.parsecmd :onlinechangestepframe ") == ["relative", "absolute"]
