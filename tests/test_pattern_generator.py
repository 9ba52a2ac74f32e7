"""PatternGenerator and Stabilizer entities through the real interpreter (no physics: fast).

Time is advanced by hand (`it.pool.time = t`, as a device does) or by the kinematic robot `RobotSimu`."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError

STEPS4 = "0.0 -0.085 0.0  0.2 0.17 0.0  0.2 -0.17 0.0  0.2 0.17 0.0  0.0 -0.17 0.0"


@pytest.fixture
def it() -> Interpreter:
    return Interpreter()


def pg_of(it: Interpreter):
    it.execute("new PatternGenerator pg\npg.initState")
    return it.pool.entities["pg"]


def advance(it: Interpreter, ticks: int, *signals: str) -> list[list[np.ndarray]]:
    """Tick the graph time by hand, reading the given signals at each new time."""
    rows = []
    for _ in range(ticks):
        it.pool.time += 1
        rows.append([np.array(it.value(s, it.pool.time)) for s in signals])
    return rows


def snapshot(it: Interpreter, pg) -> tuple:
    e = pg.engine
    return (dict(e.parameters), e.in_process, e.mode, len(e.planned_footsteps()),
            np.array(it.value("pg.comref")), np.array(it.value("pg.leftfootref")))


def same(a: tuple, b: tuple) -> bool:
    return a[:4] == b[:4] and np.array_equal(a[4], b[4]) and np.array_equal(a[5], b[5])


# -- invalid commands leave the generator as it was -----------------------------------------------------------
@pytest.mark.parametrize("line, words", [
    ("pg.parsecmd :stepsq 0 -0.085 0", ["has no command ':stepsq'", "did you mean ':stepseq'"]),
    ("pg.parsecmd :singlesupporttime -0.8", ["single_support", "-0.8"]),
    ("pg.parsecmd :doublesupporttime -0.1", ["double_support", ">= 0"]),
    ("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.6 0.17 0.0  0.0 -0.17 0.0", ["step 1", "longer than", "max_step_length"]),
    ("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 -0.17 0.0", ["feet would cross"]),
    ("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 0.17", ["multiple of 3"]),
    ("pg.parsecmd :stepseq 0.0 -0.085 0.0  0.2 x 0.0", ["expected a number", "'x'"]),
    ("pg.parsecmd :omega", ["takes 1 argument"]),
    ("pg.parsecmd :walkmode 7", ["walkmode 7 is not supported"]),
    ("pg.parsecmd :setVelReference 3.0 0 0", ["cannot step that fast"]),
    ("pg.parsecmd singlesupporttime 0.8", ["starts with ':'"]),
])
def test_bad_parsecmd_is_a_located_error_and_changes_nothing(it, line, words):
    pg = pg_of(it)
    advance(it, 3, "pg.comref")
    before = snapshot(it, pg)
    with pytest.raises(SotError) as info:
        it.execute(line, "walk.sot")
    msg = str(info.value)
    assert msg.startswith("walk.sot:1:")
    for w in words:
        assert w in msg
    assert same(snapshot(it, pg), before)


def test_a_bad_parameter_while_walking_keeps_the_walk(it):
    pg = pg_of(it)
    it.execute(f"pg.parsecmd :stepseq {STEPS4}")
    advance(it, 50, "pg.comref")
    before = snapshot(it, pg)
    with pytest.raises(SotError, match="already walking"):
        it.execute(f"pg.parsecmd :stepseq {STEPS4}")
    with pytest.raises(SotError, match="com_height cannot change while walking"):
        it.execute("pg.parsecmd :comheight 0.8")
    assert same(snapshot(it, pg), before)


def test_parameters_are_set_and_help_shows_the_convention(it):
    pg = pg_of(it)
    it.execute("pg.parsecmd :singlesupporttime 0.7\npg.parsecmd :doublesupporttime 0.1\n"
               "pg.parsecmd :stepheight 0.04\npg.parsecmd :omega 5\npg.parsecmd :walkmode 0")
    p = pg.engine.parameters
    assert (p["single_support"], p["double_support"], p["step_height"], p["omega"]) == (0.7, 0.1, 0.04, 5.0)
    text = it.execute("pg.help parsecmd")
    for w in (":stepseq", "first triple only names the initial support foot", "Rz(yaw_support + th)",
              ":setVelReference", ":singlesupporttime"):
        assert w in text


def test_initstate_needs_all_three_inputs_or_none(it):
    it.execute("new Dynamic dyn\nnew RobotSimu OpenHRP\nplug OpenHRP.state dyn.position\n"
               "dyn.createOpPoint lf left_foot\nnew PatternGenerator pg\nplug dyn.lf pg.leftfootcurrent")
    with pytest.raises(SotError, match="missing: rightfootcurrent, comcurrent"):
        it.execute("pg.initState")


def test_initstate_reads_the_robot_where_it_is(it):
    """A robot moved 0.3 m forward and turned: the references start from its feet and CoM."""
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "dyn.createOpPoint lf left_foot\ndyn.createOpPoint rf right_foot\n"
               "new PatternGenerator pg\nplug dyn.lf pg.leftfootcurrent\nplug dyn.rf pg.rightfootcurrent\n"
               "plug dyn.com pg.comcurrent")
    s = np.array(it.value("OpenHRP.state"))
    s[0] += 0.3
    s[5] = 0.4
    dev = it.pool.entities["OpenHRP"]
    dev.state.publish(s, it.pool.time)
    it.execute("pg.initState")
    assert np.allclose(it.value("pg.leftfootref"), it.value("dyn.lf"), atol=1e-12)
    assert np.allclose(it.value("pg.rightfootref"), it.value("dyn.rf"), atol=1e-12)
    assert np.allclose(it.value("pg.comref"), it.value("dyn.com"), atol=1e-12)
    assert it.value("pg.waistattitude")[2] == pytest.approx(0.4, abs=1e-6)
    # a walk from there goes along the robot's heading
    it.execute(f"pg.parsecmd :stepseq {STEPS4}")
    advance(it, 2000, "pg.comref")
    c0, c1 = s[:2], np.array(it.value("pg.comref"))[:2]
    assert it.value("pg.inprocess") == 0
    d = c1 - c0
    assert math.hypot(*d) == pytest.approx(0.6, abs=0.02)
    assert math.atan2(d[1], d[0]) == pytest.approx(0.4, abs=0.03)


# -- the outputs through the graph ------------------------------------------------------------------------------
def test_a_walk_through_the_graph(it, tmp_path):
    pg = pg_of(it)
    lf0 = np.array(it.value("pg.leftfootref"))
    it.execute(f"pg.parsecmd :stepseq {STEPS4}")
    sig = ["pg.comref", "pg.comrefvel", "pg.zmpref", "pg.leftfootref", "pg.leftfootrefvel", "pg.rightfootref",
           "pg.inprocess", "pg.contactphase", "pg.waistattitudematrix"]
    rows = advance(it, 2400, *sig)
    inproc = np.array([int(r[6]) for r in rows])
    phase = np.array([int(r[7]) for r in rows])
    assert inproc[0] == 1 and inproc[-1] == 0
    assert set(phase) == {-1, 0, 1}
    # 4 triples after the support one: left, right, left, then the right foot closes
    assert np.sum((phase[1:] == 0) & (phase[:-1] != 0)) == 4
    lf, rf = rows[-1][3], rows[-1][5]
    assert lf[0, 3] - lf0[0, 3] == pytest.approx(0.6, abs=1e-9)
    assert rf[0, 3] == pytest.approx(lf[0, 3], abs=1e-9)
    assert lf[1, 3] - rf[1, 3] == pytest.approx(0.17, abs=2e-3)
    # the CoM ends over the middle of the feet, at rest, its height constant
    com = np.array([r[0] for r in rows])
    assert com[-1, 0] == pytest.approx(0.5 * (lf[0, 3] + rf[0, 3]), abs=1e-3)
    assert np.ptp(com[:, 2]) < 1e-12
    # velocities are the references' derivatives (the CoM in world axes, the feet in their own axes)
    dt = 0.005
    vel = np.array([r[1] for r in rows])
    assert np.allclose(np.diff(com, axis=0) / dt, 0.5 * (vel[1:] + vel[:-1]), atol=2e-3)
    checked = 0
    for k in range(1, len(rows) - 1, 7):
        if np.linalg.norm(rows[k + 1][4] - rows[k - 1][4]) > 0.02:
            continue  # lift-off and touch-down: the swing height profile's velocity jumps there
        checked += 1
        a, b = rows[k - 1][3], rows[k + 1][3]
        twist = pin.log6(pin.SE3(a).actInv(pin.SE3(b))).vector / (2 * dt)
        assert np.allclose(twist, rows[k][4], atol=5e-3), k
    assert checked > 300
    # the ZMP reference stays under a sole or between them
    zmp = np.array([r[2] for r in rows])
    assert np.all(zmp[:, 0] >= -0.02) and np.all(zmp[:, 0] <= 0.62)
    assert np.all(np.abs(zmp[:, 1]) <= 0.086)
    assert np.allclose(rows[100][8][:3, :3], np.eye(3))
    # the summary without measurements: steps from the plan, distance from the reference
    for t in range(it.pool.time - 2400 + 1, it.pool.time + 1):
        pg.after_tick(t)
    walk = pg.summary()["walk"]
    assert walk["max_foot_slip_m"] is None and walk["zmp_error_rms_m"] is None and walk["fell"] is None


def test_outputs_are_computed_once_per_tick_and_catch_up_gaps(it):
    pg = pg_of(it)
    it.execute(f"pg.parsecmd :stepseq {STEPS4}")
    calls = {"n": 0}
    step = pg.engine.step

    def counted() -> None:
        calls["n"] += 1
        step()

    pg.engine.step = counted
    for _ in range(10):
        it.pool.time += 1
        for s in ("pg.comref", "pg.zmpref", "pg.leftfootref", "pg.rightfootref", "pg.inprocess"):
            it.value(s, it.pool.time)
    assert calls["n"] == 10
    it.pool.time += 25  # nobody read for 25 ticks: the references are those of the current time
    it.value("pg.comref", it.pool.time)
    assert calls["n"] == 35
    old = np.array(it.value("pg.comref"))
    it.value("pg.comref", it.pool.time)  # the same time again: nothing moves
    assert calls["n"] == 35 and np.array_equal(old, it.value("pg.comref"))


def test_stop_finishes_the_step_and_stands(it):
    pg = pg_of(it)
    it.execute("pg.parsecmd :setVelReference 0.2 0 0")
    advance(it, 900, "pg.comref")
    assert it.value("pg.inprocess") == 1
    it.execute("pg.stop")
    for _ in range(4000):
        it.pool.time += 1
        if it.value("pg.inprocess", it.pool.time) == 0:
            break
    assert it.value("pg.inprocess") == 0
    lf, rf = np.array(it.value("pg.leftfootref")), np.array(it.value("pg.rightfootref"))
    assert lf[0, 3] > 0.1  # it walked
    assert lf[0, 3] == pytest.approx(rf[0, 3], abs=1e-9)  # feet side by side
    assert lf[1, 3] - rf[1, 3] == pytest.approx(0.17, abs=2e-3)
    assert pg.engine.mode == "idle"


def test_legsref_puts_the_feet_on_their_references(it):
    """The articular mode: the state from legsref has its soles on the references and its CoM on comref."""
    pg = pg_of(it)
    robot = pg.robot
    it.execute(f"pg.parsecmd :stepseq {STEPS4}")
    m, d = robot.model, robot.model.createData()
    worst = 0.0
    for k in range(700):
        it.pool.time += 1
        legs = np.array(it.value("pg.legsref", it.pool.time))
        if k % 25:
            continue
        q = robot.state_to_q(legs)
        pin.framesForwardKinematics(m, d, q)
        for name, ref in (("left_foot", "pg.leftfootref"), ("right_foot", "pg.rightfootref")):
            err = pin.log6(d.oMf[robot.joint_id(name)].actInv(pin.SE3(np.array(it.value(ref))))).vector
            worst = max(worst, float(np.linalg.norm(err)))
        c = pin.centerOfMass(m, d, q)
        assert np.linalg.norm(c - it.value("pg.comref")) < 5e-3, k
    assert worst < 1e-3
    # only the free-flyer and the leg joints move
    ref = robot.reference_state
    arms = [robot.rank_of(n) + 5 for n in robot.actuated_joint_names if not n.startswith("leg_")]
    assert np.allclose(legs[arms], ref[arms])


def test_summary_keys(it):
    pg = pg_of(it)
    assert set(pg.summary()["walk"]) == {"steps", "distance_m", "max_foot_slip_m", "zmp_error_rms_m",
                                         "com_error_rms_m", "fell", "step_adjustment"}


def test_g1_limits_come_from_its_size():
    it = Interpreter(robot="g1")
    pg = pg_of(it)
    assert pg.engine.parameters["max_step_length"] < 0.35
    with pytest.raises(SotError, match="max_step_length"):
        it.execute("pg.parsecmd :stepseq 0.0 -0.12 0.0  0.35 0.237 0.0  0.0 -0.237 0.0")
    it.execute("pg.parsecmd :stepseq 0.0 -0.12 0.0  0.15 0.237 0.0  0.0 -0.237 0.0")
    assert it.value("pg.inprocess") == 1


# -- the stabilizer (no physics: the measurements are set by hand) --------------------------------------------
def stab(it: Interpreter):
    it.execute("new Stabilizer stab\nset stab.comref [3](0.1,0.0,0.87)\nset stab.comrefvel [3](0,0,0)\n"
               "set stab.zmpref [3](0.1,0.0,0.0)\nset stab.zmp [3](0.1,0.0,0.0)")
    return it.pool.entities["stab"]


def test_stabilizer_passes_the_reference_when_nothing_is_wrong_or_stopped(it):
    stab(it)
    rows = advance(it, 50, "stab.comrefcorrected", "stab.comrefcorrectedvel")
    assert np.allclose(rows[-1][0], [0.1, 0.0, 0.87]) and np.allclose(rows[-1][1], 0)
    it.execute("set stab.com [3](0.13,0.0,0.87)\nstab.stop")
    rows = advance(it, 50, "stab.comrefcorrected")
    assert np.allclose(rows[-1][0], [0.1, 0.0, 0.87])


def test_stabilizer_moves_the_com_against_the_measured_offset(it):
    """The real CoM held 2 cm ahead of the reference: the kinematic CoM goes back, steadily, no overshoot."""
    stab(it)
    it.execute("set stab.com [3](0.12,0.0,0.87)")
    rows = advance(it, 2, "stab.correction")
    it.execute("set stab.com [3](0.12,0.0,0.87)")  # stands still: no rate
    rows = advance(it, 1200, "stab.correction", "stab.comrefcorrectedvel")
    corr = np.array([r[0] for r in rows])
    # d = com - (comref + correction): a real CoM that does not follow the command keeps pulling it back
    assert corr[-1, 0] < -0.015
    assert abs(corr[-1, 1]) < 1e-9
    assert np.all(np.diff(corr[:, 0]) <= 1e-12)  # monotonic, no overshoot
    assert rows[-1][1][0] == pytest.approx((corr[-1, 0] - corr[-2, 0]) / 0.005, abs=1e-9)


def test_stabilizer_correction_is_bounded(it):
    stab(it)
    it.execute("set stab.maxcorrection 0.01\nset stab.com [3](0.5,0.3,0.87)")
    rows = advance(it, 2000, "stab.correction")
    assert np.hypot(*rows[-1][0][:2]) == pytest.approx(0.01, abs=1e-9)


def test_stabilizer_tilt_estimate(it):
    """Without a measured CoM: a base pitched forward by 0.02 rad puts the CoM h*0.02 ahead."""
    from sotshell.walking.stabilizer import tilt_of

    r = pin.rpy.rpyToMatrix(0.01, 0.02, 1.2)
    assert tilt_of(r) == pytest.approx((0.01, 0.02), abs=2e-4)
    stab(it)
    it.execute("set stab.attitude " + "[3,3](" + ",".join(
        "(" + ",".join(repr(float(x)) for x in row) + ")" for row in pin.rpy.rpyToMatrix(0.0, 0.02, 0.0)) + ")")
    rows = advance(it, 3, "stab.dcmerror")
    assert rows[-1][0][0] == pytest.approx(0.87 * math.sin(0.02), rel=0.05)


def test_stabilizer_rejects_bad_gains(it):
    stab(it)
    with pytest.raises(SotError, match="non-negative"):
        it.execute("set stab.kdcm -1")
    with pytest.raises(SotError, match="positive"):
        it.execute("set stab.zmpfilter 0")


# -- the plot command's errors (no walk needed) ------------------------------------------------------------
def test_plot_without_matplotlib_says_how_to_install(tmp_path, monkeypatch, capsys):
    import sys

    from sotshell.shell.plot_command import main

    (tmp_path / "comref.dat").write_text("1 0 0 0.87\n2 0.001 0 0.87\n")
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    assert main([str(tmp_path)]) == 1
    assert "pip install -e '.[plot]'" in capsys.readouterr().err


def test_plot_of_a_directory_without_a_walk(tmp_path, capsys):
    from sotshell.shell.plot_command import main

    (tmp_path / "other.dat").write_text("1 2 3\n")
    assert main([str(tmp_path / "nowhere")]) == 1
    assert "no trace directory" in capsys.readouterr().err
    assert main([str(tmp_path)]) == 1
    assert "no CoM trace" in capsys.readouterr().err


def test_the_generator_runs_at_the_robots_period():
    """Made after `OpenHRP.timestep 0.01`, one engine step per tick is 10 ms; a period changed afterwards is
    followed (the next tick, initState) rather than walking at the wrong speed."""
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nOpenHRP.timestep 0.01\nnew PatternGenerator pg")
    assert it.pool.entities["pg"].engine.dt == 0.01
    it.execute("pg.initState\nOpenHRP.timestep 0.005\npg.initState")
    assert it.pool.entities["pg"].engine.dt == 0.005


def _walk_at(order: list[str]) -> tuple[float, np.ndarray, float]:
    """A short walk on RobotSimu at a 10 ms period with the generator made in `order`; its period, the CoM
    reference after 400 ticks and pg.timestep's answer."""
    it = Interpreter()
    made = {"robot": "new RobotSimu OpenHRP\nOpenHRP.timestep 0.01\nnew VectorConstant u\nu.resize 38\n"
                     "plug u.out OpenHRP.control",
            "pg": "new PatternGenerator pg"}
    it.execute("\n".join(made[k] for k in order))
    it.execute(f"pg.initState\npg.parsecmd :stepseq {STEPS4}\nOpenHRP.play 400")
    pg = it.pool.entities["pg"]
    return pg.engine.dt, it.value("pg.comref"), it.execute("pg.timestep")


def test_the_generators_period_does_not_depend_on_creation_order():
    """The generator made before the robot (whose timestep is then set) steps at the same period as one made
    after it: the same walk, the same references."""
    dt_before, com_before, shown_before = _walk_at(["pg", "robot"])
    dt_after, com_after, shown_after = _walk_at(["robot", "pg"])
    assert dt_before == dt_after == 0.01 and shown_before == shown_after == "Timestep: 0.01"
    np.testing.assert_allclose(com_before, com_after, atol=1e-12)
    assert com_after[0] > 0.01  # it walked forward (4 s at 10 ms a tick)
