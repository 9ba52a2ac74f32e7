"""The 2010 forms the real sessions still met (issue 24), each with what it does here: the session of
tests/data/scripts2010/forms-2010.sot runs every command, and each form does what 2010 did with it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

from tests.test_scripts2010 import run_session

SCRIPTS = Path(__file__).parent / "data" / "scripts2010"


def test_the_forms_session_runs_every_command(tmp_path, monkeypatch):
    monkeypatch.chdir(SCRIPTS)
    it, total, failures = run_session([SCRIPTS / "forms-2010.sot"], {})
    print(f"\nforms-2010.sot: {total - len(failures)}/{total} commands succeed")
    assert total > 50
    assert failures == []
    assert [t.name for t in it.pool.get("sot").stack_tasks()] == ["taskRh"]
    assert "rc" not in it.pool.entities  # the lab's class: noted, nothing made


def shell() -> tuple[Interpreter, list[str]]:
    out: list[str] = []
    it = Interpreter(robot="talos", sink=out.append)
    it.pool.session.note = out.append  # (the notes, as printed)
    return it, out


def test_a_single_bit_flag():
    it, _ = shell()
    it.execute("new FeatureGeneric f\nsetflag f.selec #22")
    flags = it.value("f.selec")
    assert flags.indices(40).tolist() == [22]
    it.execute("set f.selec #!3")
    assert 3 not in flags.indices(10).tolist() and it.value("f.selec").indices(5).tolist() == [0, 1, 2, 4]
    it.execute("set f.selec #2:3  # a comment still ends the line")
    assert it.value("f.selec").indices(8).tolist() == [2, 3]
    assert it.execute("#22 a line that starts with # is a comment") == ""


def test_gain_adaptive_with_one_argument_is_a_constant_gain():
    it, _ = shell()
    it.execute("new GainAdaptive g\ng.set 2.5\nset g.error [3](10,0,0)")
    assert it.value("g.gain") == 2.5
    it.execute("set g.error [3](0,0,0)")
    assert it.value("g.gain") == 2.5
    with pytest.raises(SotError, match="G alone"):
        it.execute("g.set 1 2")
    it.execute("g.set 6 1.5 30")  # (the three-number form unchanged)
    assert it.value("g.gain") == pytest.approx(6.0)


def test_clamp_workspace_bounds_with_six_numbers():
    it, _ = shell()
    it.execute("new ClampWorkspace c\nc.bounds 0.1 0.5 -0.4 0.1 0.5 1.2")
    assert it.pool.get("c").bounds[:3] == [(0.1, 0.5), (-0.4, 0.1), (0.5, 1.2)]
    it.execute("c.bounds 1 -0.2 0.2")
    assert it.pool.get("c").bounds[1] == (-0.2, 0.2)
    with pytest.raises(SotError, match="axis 2"):
        it.execute("c.bounds 0 1 0 1 2 1")
    assert it.pool.get("c").bounds[0] == (0.1, 0.5)  # refused whole: nothing changed
    with pytest.raises(SotError, match="the axis is 0, 1 or 2"):
        it.execute("c.bounds 0.5 0 1")


def test_a_procedure_called_with_an_empty_argument_list():
    it, out = shell()
    it.execute("proc resettr\n-> echo reset\nendproc\nresettr ()\n"
               "proc outer\n-> proc inner\n-> -> resettr ()\n-> endproc\n-> inner\nendproc\nouter")
    assert out == ["reset", "reset"]
    with pytest.raises(SotError) as e:  # 2010 looked `resettr()` up whole: 'Unknown function'
        it.execute("resettr()", "s.sot")
    assert "'proc resettr()' defines 'resettr()'" in e.value.message and e.value.loc.column == 1
    it.execute("proc resettr()\n-> echo the other\nendproc\nresettr()")  # ... and ran `proc resettr()`
    assert out[-1] == "the other"


def test_server_command_has_its_2010_signals_before_a_client():
    it, _ = shell()
    it.execute("new ServerCommand coshell\nnew VectorConstant v\nv.resize 3\nplug v.out coshell.posRSIN")
    sc = it.pool.get("coshell")
    for name in ("headSOUT", "connectSOUT", "forceRSOUT", "forceLSOUT", "gripSOUT", "velRSOUT", "velLSOUT",
                 "posRSIN", "posLSIN", "velRSIN", "velLSIN", "forceRSIN", "forceLSIN", "ffpositionSIN"):
        assert name in sc.signals  # (those of sot-openhrp-scripts' teleoperation/initConnec*)
    assert sc.remote.create_output("headSOUT") == 0  # a client creating it gets the same signal
    assert sc.remote.create_input("posRSIN") == 0
    sc.remote.write(0, [0.1, 0.2])
    assert it.value("coshell.headSOUT").tolist() == [0.1, 0.2]


def test_gripper_control_2010_law_holds_within_the_joint_range():
    """sot-core 2010's GripperControl (sot-openhrp-scripts' grip): `upperLimitFullIN` / `lowerLimitFullIN` are the
    joints' position limits (`dyn.upperJl` selected by selec); without positionDes the reference holds the grip
    where it is and opens it toward the middle of the range while it squeezes."""
    it, _ = shell()
    it.execute("new GripperControl g\nset g.positionFullIN [4](0,0.8,0,0)\nset g.upperLimitFullIN [4](9,1,9,9)\n"
               "set g.lowerLimitFullIN [4](-9,0,-9,-9)\nset g.selec 0010")
    assert it.value("g.upperLimitReducedOUT").tolist() == [1.0]
    assert it.value("g.positionReducedOUT").tolist() == [0.8]
    assert np.allclose(it.value("g.reference"), [0.8])  # no torque: held where it is
    it.execute("set g.torque [1](4)\nset g.torqueLimit [1](3)\ng.offset 0.5")  # squeezing toward the upper limit
    n = 2 * 0.8 - 1  # the normalised position, 0.6
    assert np.allclose(it.value("g.reference", 1), [(0.5 * n + 1) / 2])  # toward the middle, 0.65
    assert np.allclose(it.value("g.reference", 2), [(0.25 * n + 1) / 2])
    it.execute("set g.torque [1](-4)")  # the torque against the closing direction: the factor comes back
    assert np.allclose(it.value("g.reference", 3), [(0.5 * n + 1) / 2])
    it.execute("new GripperControl g2\nset g2.position [1](0.5)")
    with pytest.raises(SotError, match="no positionDes, and no upperLimit and lowerLimit"):
        it.execute("compute g2.reference")


def test_sot_constraint_is_the_projector_of_the_constraints():
    it, _ = shell()
    it.execute("new SOT sot\nsot.nbJoints 3\nnew FeatureGeneric f\nset f.errorIN [1](0)\n"
               "set f.jacobianIN [1,3]((1,1,0))\nnew Task t\nt.add f")
    assert np.allclose(it.value("sot.constraint"), np.eye(3))
    it.execute("sot.addConstraint t")
    p = it.value("sot.constraint")
    assert np.allclose(np.array([[1.0, 1.0, 0.0]]) @ p, 0) and np.allclose(p @ p, p)
    assert np.linalg.matrix_rank(p) == 2


@pytest.mark.parametrize("name", ["sotShellFunctions.so", "HumanoidRobotSCD.so", "motion.so", "sotFIRFilter.so",
                                  "sotNextStepOpenHRP.so", "lib/plugin/sotFIRFilter.so", "sotSOTH.so",
                                  "/opt/openrobots/lib/plugin/collision-detector.so", "lead-follow.so"])
def test_the_2010_plugin_names(name):
    it, out = shell()
    it.execute(f"loadPlugin {name}", "s.sot")
    lab = any(x in name for x in ("SCD", "motion", "collision", "lead-follow"))
    assert any("laboratory's own" in line for line in out) == lab


def test_a_lab_class_is_noted_and_makes_nothing():
    it, out = shell()
    it.execute("new ReproConstraints rc", "s.sot")
    assert "rc" not in it.pool.entities
    assert any(line.startswith("s.sot:1:1: note:") and "ReproConstraints" in line for line in out)
    with pytest.raises(SotError, match="unknown entity class"):
        it.execute("new ReproConstraint rc")  # (a typo is still an error)


def test_pattern_generator_and_time_line_options():
    it, out = shell()
    it.execute("new PatternGenerator pg\npg.parsecmd :numberstepsbeforestop 4\n"
               "pg.parsecmd :SetAlgoForZmpTrajectory HerdtStepPos\nnew TimeLine tl\ntl.stepmodificationmode change")
    assert it.pool.get("pg").zmp_algorithm == "HerdtStepPos"
    assert any(":numberstepsbeforestop" in line for line in out)
    assert it.execute("tl.stepmodificationmode") == "change"
    with pytest.raises(SotError, match="expected add or change"):
        it.execute("tl.stepmodificationmode sideways")
    # sot-openhrp-scripts' walking/startherdt and startherdtsteppos: Herdt's MPC settings, accepted with a note
    it.execute("pg.parsecmd :setfeetconstraint XY 0.04 0.04\n"
               "pg.parsecmd :setstepspositions 0.1 0.0 0.0  0.2 0.0 0.0")
    assert any(":setfeetconstraint: margins of Herdt's MPC" in line for line in out)
    assert any(":setstepspositions: the 2 positions" in line for line in out)
    with pytest.raises(SotError, match="expected triples"):
        it.execute("pg.parsecmd :setstepspositions 0.1 0.0")
    with pytest.raises(SotError, match="margins must be >= 0"):
        it.execute("pg.parsecmd :setfeetconstraint XY -0.04 0.04")


def _queue(it: Interpreter):
    it.execute("new StepQueue q")
    return it.pool.get("q")


def test_the_joystick_step_computer_moves_the_first_step():
    it, _ = shell()
    q = _queue(it)
    it.execute("new StepComputerJoystick joy\nset joy.joystickin [3](0.05,0.01,20)")
    joy = it.pool.get("joy")
    first = q.steps[0]
    joy.change_first_step(q, 0)
    ch = q.first_change
    assert ch.theta == 9.0  # clipped
    c, s = np.cos(np.radians(9)), np.sin(np.radians(9))
    x, y = first.x + 0.05, first.y + 0.01
    assert (ch.x, ch.y) == pytest.approx((x * c + y * s, -x * s + y * c))
    assert it.value("joy.laststep")[:3].tolist() == pytest.approx([ch.x, ch.y, 9.0])
    joy.next_step(q, 0)  # in place, on the other foot
    assert q.steps[-1].x == 0 and abs(q.steps[-1].y) == q.zero_step


def test_the_force_step_computer_steps_from_the_velocity():
    it, _ = shell()
    q = _queue(it)
    it.execute("new StepComputerForce sf\nset sf.velocity [3](0.1,0.01,0.01)\nset sf.contactfoot 0")
    sf = it.pool.get("sf")
    sf.change_first_step(q, 0)
    ch = q.first_change
    # vy and ω inside the dead zone: a step 0.1 forward, on the right of the left support foot (y = -0.19)
    assert (ch.x, ch.y, ch.theta) == pytest.approx((0.1, -0.19, 0.0))
    it.execute("set sf.velocity [3](0.5,0,0)")
    sf.change_first_step(q, 0)
    assert q.first_change.x <= 0.25  # clipped to the reachable region
    # the hands' force from the waist's displacement since thisIsZero
    pose = "[4,4]((1,0,0,{x}),(0,1,0,0),(0,0,1,0.8),(0,0,0,1))"
    it.execute(f"new StepObserver stepobs\nsf.setObserver\nset sf.posrefwaist {pose.format(x=0.3)}\n"
               f"sf.thisIsZero record\nset sf.posrefwaist {pose.format(x=0.35)}\nset sf.stiffness [3](100,100,1)")
    assert it.value("sf.displacement").tolist() == pytest.approx([0.05, 0.0, 0.0])
    assert it.value("sf.force").tolist() == pytest.approx([5.0, 0.0, 0.0])
    it.execute(f"set sf.waistMlhand {pose.format(x=0.4)}")
    assert it.value("sf.forceL")[:2].tolist() == pytest.approx([-5.0, 0.0])


def test_sot_constraint_names_the_constraint_whose_jacobian_does_not_fit():
    it, _ = shell()
    it.execute("new SOT sot\nsot.nbJoints 3\nnew Task t0\nnew FeatureGeneric f\nset f.errorIN [1](0)\n"
               "set f.jacobianIN [1,2]((1,1))\nnew Task t1\nt1.add f\nsot.addConstraint t0\nsot.addConstraint t1")
    with pytest.raises(SotError) as e:  # (t0 has no rows: the one that does not fit is t1)
        it.value("sot.constraint")
    assert "the jacobian of t1 does not have 3 columns" in e.value.message
