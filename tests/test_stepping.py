"""The on-line stepping entities against their sot-pattern-generator formulas."""

import math

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError
from sotshell.walking.stepping.hands import clip_step, hands_frame, step_from_hands


def mat(m):
    return f"[{m.shape[0]},{m.shape[1]}](" + ",".join("(" + ",".join(f"{x:.17g}" for x in r) + ")" for r in m) + ")"


def pose(x, y, z=0.0, yaw=0.0):
    m = np.eye(4)
    m[:3, :3] = pin.rpy.rpyToMatrix(0, 0, yaw)
    m[:3, 3] = (x, y, z)
    return m


def test_step_observer_frame_between_the_hands():
    it = Interpreter()
    lh, rh, lf = pose(0.4, 0.25, 1.0), pose(0.3, -0.15, 1.1), pose(0.1, 0.1, 0.0, yaw=0.3)
    it.execute(f"new StepObserver o\nset o.lefthand {mat(lh)}\nset o.righthand {mat(rh)}\nset o.leftfoot {mat(lf)}")
    got = it.value("o.position2handLeft")
    plh = (np.linalg.inv(lf) @ lh)[:3, 3]
    prh = (np.linalg.inv(lf) @ rh)[:3, 3]
    np.testing.assert_allclose(got[:3, 3], 0.5 * (plh + prh), atol=1e-12)
    yaw = math.atan2(prh[0] - plh[0], plh[1] - prh[1])
    np.testing.assert_allclose(got[:3, :3], pin.rpy.rpyToMatrix(0, 0, yaw), atol=1e-12)


def test_step_from_hands_is_in_place_when_the_hands_did_not_move_and_follows_them():
    lf, rf = pose(0.0, 0.085), pose(0.0, -0.085)
    lh, rh = pose(0.3, 0.2, 1.0), pose(0.3, -0.2, 1.0)
    ref0 = hands_frame(lh, rh, rf)  # the left foot supports (sfoot 0): the right one flies
    assert step_from_hands(0, lf, rf, ref0, ref0) == pytest.approx((0.0, -0.17, 0.0))
    moved = hands_frame(pose(0.4, 0.2, 1.0), pose(0.4, -0.2, 1.0), rf)
    assert step_from_hands(0, lf, rf, moved, ref0) == pytest.approx((0.1, -0.17, 0.0))
    turned = hands_frame(lh @ pose(0, 0, yaw=0.2), rh @ pose(0, 0, yaw=0.2), rf)  # yaw of the line unchanged
    assert step_from_hands(0, lf, rf, turned, ref0)[2] == pytest.approx(0.0)


def test_clip_step_keeps_hrp2s_reachable_region():
    assert clip_step(0.1, 0.2) == (0.1, 0.2)  # inside
    assert clip_step(0.5, 0.01) == (0.25, 0.16)  # too far forward, too close: the corner
    assert clip_step(0.0, -0.1) == (0.0, -0.16)
    x, y = clip_step(-0.4, 0.4)
    assert x < 0 and y <= 0.30 + 1e-12 and abs(x) <= 0.25


def test_step_queue():
    it = Interpreter()
    it.execute("new StepQueue q\nq.yZeroStep 0.19")
    q = it.pool.entities["q"]
    q.start_sequence()
    assert [(s.x, s.y, s.contact) for s in q.steps] == [(0, -0.095, "RF"), (0, 0.19, "LF"), (0, -0.19, "RF"),
                                                         (0, 0.19, "LF")]
    it.execute("q.pushStep 0.1 -0.2 5")
    assert [(s.x, s.y, s.theta, s.contact) for s in q.steps][-1] == (0.1, -0.2, 5.0, "RF")
    assert len(q.steps) == 4 and q.steps[0].contact == "LF"
    it.execute("q.changeFirstStep 0.05 0.2 0")
    assert "first step changed" in it.execute("q.print")


def test_which_foot_upper_hysteresis_and_world_feet():
    it = Interpreter()
    att = pin.rpy.rpyToMatrix(0.02, -0.01, 0.3)
    it.execute(f"new WhichFootUpper w\nset w.worldRsensor {mat(att)}\n"
               f"set w.waistMlfoot {mat(pose(0, 0.1, -0.9))}\nset w.waistMrfoot {mat(pose(0, -0.1, -0.9))}")
    assert it.value("w.whichFoot") == 0  # equal heights: the left foot (the last one) stays
    it.execute(f"set w.waistMlfoot {mat(pose(0, 0.1, -0.8998))}")  # 0.2 mm higher: under the trigger
    assert it.value("w.whichFoot") == 0
    it.execute(f"set w.waistMlfoot {mat(pose(0, 0.1, -0.85))}")  # the left foot lifts: the right supports
    assert it.value("w.whichFoot") == 1
    it.execute(f"set w.waistMlfoot {mat(pose(0, 0.1, -0.9))}")  # back level: the right one stays
    assert it.value("w.whichFoot") == 1
    it.execute("w.index right 7")
    assert it.value("w.whichFoot") == 7
    expect = np.eye(4)
    expect[:3, :3] = att
    np.testing.assert_allclose(it.value("w.worldMrfoot"), expect @ pose(0, -0.1, -0.9), atol=1e-12)
    with pytest.raises(SotError, match="usage is index"):
        it.execute("w.index middle")


def test_next_step_pg_sot_walks_steps_from_the_hands(tmp_path):
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control\n"
               "new PatternGenerator pg\npg.initState\nnew NextStepPgSot ns\nns.initPg pg\n"
               "plug pg.leftfootref ns.leftfoot\nplug pg.rightfootref ns.rightfoot\n"
               f"set ns.positionLeft {mat(pose(0.3, 0.2, 1.0))}\nset ns.positionRight {mat(pose(0.3, -0.2, 1.0))}\n"
               "ns.thisIsZero record\nOpenHRP.periodicCall addSignal ns.trigger\nns.state start\n"
               "OpenHRP.periodicCall addSignal pg.comref\nOpenHRP.play 500")
    assert it.value("pg.inprocess") == 1
    fps = it.pool.entities["ns"].footprints
    assert len(fps) >= 6 and fps[4][0] == pytest.approx(0.0, abs=1e-9)  # in place while the hands stay
    assert [math.copysign(1, y) for _, y, _ in fps[1:6]] == [1, -1, 1, -1, 1]  # the feet alternate
    it.execute(f"set ns.positionLeft {mat(pose(0.4, 0.2, 1.0))}\nset ns.positionRight {mat(pose(0.4, -0.2, 1.0))}\n"
               "OpenHRP.play 400")
    assert fps[-1][0] > 0.05  # the hands moved forward: so does the next step
    it.execute("ns.state stop\nOpenHRP.play 2500")
    assert it.value("pg.inprocess") == 0
    it.execute(f"new PGManager m\nm.initPg pg\nm.savesteps {tmp_path / 's.dat'}")
    assert (tmp_path / "s.dat").exists()
    with pytest.raises(SotError, match="a PatternGenerator is expected"):
        it.execute("m.initPg OpenHRP")


def test_destroying_a_linked_entity_unlinks_it():
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew PatternGenerator pg\nnew StepQueue stepqueue\nnew PGManager steppg\n"
               "steppg.initPg\nnew TimeLine tl\ntl.setQueue\ntl.setPGManager")
    tl = it.pool.entities["tl"]
    assert [label for _, label in tl.graph_links()] == ["queue", "PG manager"]
    it.execute("destroy stepqueue")
    assert tl.queue is None and [label for _, label in tl.graph_links()] == ["PG manager"]
    it.execute("tl.state start\nOpenHRP.periodicCall addSignal tl.trigger\nnew VectorConstant u\nu.resize 38\n"
               "plug u.out OpenHRP.control")
    out = it.execute("OpenHRP.inc")  # the time line stops with a message; the robot goes on
    assert "no queue set" in out and it.execute("tl.state") == "state = stopped"


def test_next_step_alone_records_footprints_that_follow_the_hands():
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control\n"
               f"new NextStep ns\nset ns.leftfoot {mat(pose(0, 0.085))}\nset ns.rightfoot {mat(pose(0, -0.085))}\n"
               f"set ns.positionLeft {mat(pose(0.3, 0.2, 1.0))}\nset ns.positionRight {mat(pose(0.3, -0.2, 1.0))}\n"
               "ns.thisIsZero record\nOpenHRP.periodicCall addSignal ns.trigger\nns.state start\n"
               f"set ns.positionLeft {mat(pose(0.35, 0.2, 1.0))}\nset ns.positionRight {mat(pose(0.35, -0.2, 1.0))}\n"
               "OpenHRP.play 200")
    fps = it.pool.entities["ns"].footprints
    assert len(fps) == 6 and fps[4][0] == pytest.approx(0.05) and fps[5][0] == pytest.approx(0.05)
    assert fps[4][1] * fps[5][1] < 0  # the feet alternate


def test_the_steps_follow_posrefleft_and_posrefright_plugged_into_the_hands_frames():
    """2010's NextStep read the hands' frames through its inputs posrefleft / posrefright, plugged into
    position2handLeft / Right (sot-openhrp-scripts' walkreact: `compute stepper.posrefleft`); plugged elsewhere,
    the steps follow that."""
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control\n"
               f"new NextStep ns\nset ns.leftfoot {mat(pose(0, 0.085))}\nset ns.rightfoot {mat(pose(0, -0.085))}\n"
               f"set ns.positionLeft {mat(pose(0.3, 0.2, 1.0))}\nset ns.positionRight {mat(pose(0.3, -0.2, 1.0))}\n"
               "compute ns.posrefleft\ncompute ns.posrefright")
    np.testing.assert_array_equal(it.value("ns.posrefleft"), it.value("ns.position2handLeft"))
    np.testing.assert_array_equal(it.value("ns.posrefright"), it.value("ns.position2handRight"))
    it.execute("ns.thisIsZero record\nOpenHRP.periodicCall addSignal ns.trigger\nns.state start\n"
               f"set ns.posrefleft {mat(it.value('ns.position2handLeft') @ pose(0.05, 0))}\n"
               f"set ns.posrefright {mat(it.value('ns.position2handRight') @ pose(0.05, 0))}\n"
               "OpenHRP.play 200")
    fps = it.pool.entities["ns"].footprints
    assert len(fps) == 6 and fps[4][0] == pytest.approx(0.05) and fps[5][0] == pytest.approx(0.05)
