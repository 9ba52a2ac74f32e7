"""Force-based control (paper IV, eq. 11-14): the weighted solve, WSOT, the 2010 force entities, the person in
MuJoCo, and the force demo's figures; real Pinocchio, MuJoCo and Talos."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import pinocchio as pin
from scipy.linalg import expm

from sotshell import Interpreter, SotError
from sotshell.control.force.compensation import dead_zone, force_transform
from sotshell.control.solver import solve_hierarchy
from sotshell.control.weighted import WeightedSolver, cholesky_upper, weighted_pinv

ROOT = Path(__file__).resolve().parents[1]
DEMOS = ROOT / "demos"


def _spd(rng: np.random.Generator, n: int) -> np.ndarray:
    a = rng.standard_normal((n, n))
    return a @ a.T + 0.1 * np.eye(n)


# -- the weighted solve (sotshell/control/weighted.py) -------------------------------------------------------------

@pytest.mark.parametrize("seed", range(5))
def test_weighted_pinv_is_eq_12(seed):
    rng = np.random.default_rng(seed)
    n, m = 12, 5
    W = _spd(rng, n)
    J = rng.standard_normal((m, n))
    Wi = np.linalg.inv(W)
    ref = Wi @ J.T @ np.linalg.inv(J @ Wi @ J.T)
    np.testing.assert_allclose(weighted_pinv(J, W), ref, rtol=1e-9, atol=1e-10)
    S = cholesky_upper(W)
    np.testing.assert_allclose(S.T @ S, W, rtol=1e-12, atol=1e-12)


def test_weighted_solver_is_the_least_weighted_norm_solution_and_keeps_priorities():
    rng = np.random.default_rng(7)
    n = 10
    W = _spd(rng, n)
    J1, e1 = rng.standard_normal((3, n)), rng.standard_normal(3)
    J2, e2 = rng.standard_normal((4, n)), rng.standard_normal(4)
    s = WeightedSolver(n)
    s.set_weight(W)
    # one level: J#_W e
    np.testing.assert_allclose(s.solve([(J1, e1)], 0.0), weighted_pinv(J1, W) @ e1, atol=1e-10)
    # two levels: the first exact; the second, in the W-orthogonal null space of the first, least squares
    q = s.solve([(J1, e1), (J2, e2)], 0.0)
    np.testing.assert_allclose(J1 @ q, e1, atol=1e-10)
    # both levels can be met (7 rows, 10 joints): the least W-norm solution of both, eq. 12 on the stack
    J12, e12 = np.vstack([J1, J2]), np.concatenate([e1, e2])
    np.testing.assert_allclose(q, weighted_pinv(J12, W) @ e12, atol=1e-9)
    # a second level that cannot be met: the first still is, exactly
    J3 = np.vstack([J1[:1] * 2.0, rng.standard_normal((8, n))])
    q3 = s.solve([(J1, e1), (J3, rng.standard_normal(9))], 0.0)
    np.testing.assert_allclose(J1 @ q3, e1, atol=1e-9)
    # the stacked path gives the same
    Jb = np.ascontiguousarray(np.vstack([J1, J2]))
    eb = np.concatenate([e1, e2])
    qs = s.solve_stacked(Jb, eb, (3, 4), (1e-12, 1e-12))
    assert qs is not None  # (well conditioned: the fast path)
    np.testing.assert_allclose(qs, q, atol=1e-9)


def test_weighted_solver_with_identity_is_the_plain_solver_exactly():
    rng = np.random.default_rng(3)
    n = 9
    levels = [(rng.standard_normal((2, n)), rng.standard_normal(2)), (rng.standard_normal((4, n)),
                                                                      rng.standard_normal(4))]
    s = WeightedSolver(n)
    s.set_weight(np.eye(n))
    assert np.array_equal(s.solve(levels, 1e-6), solve_hierarchy(levels, n, 1e-6))


def test_a_weight_that_is_not_positive_definite_is_refused():
    with pytest.raises(ValueError, match="not positive definite"):
        cholesky_upper(np.diag([1.0, -1.0, 2.0]))
    with pytest.raises(ValueError, match="square"):
        cholesky_upper(np.zeros((2, 3)))


# -- WSOT on the Talos model ------------------------------------------------------------------------------

STACK = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lf left_foot
dyn.createOpPoint lh left_hand
new FeaturePoint6d featureLf
plug dyn.lf featureLf.position
plug dyn.Jlf featureLf.Jq
new FeaturePoint6d featureLfDes
featureLf.initSdes featureLfDes
new Task taskFeet
taskFeet.add featureLf
set taskFeet.controlGain 10
new FeaturePoint6d featureLH
plug dyn.lh featureLH.position
plug dyn.Jlh featureLH.Jq
set featureLH.reference [4,4]((1,0,0,0.35),(0,1,0,0.3),(0,0,1,0.95),(0,0,0,1))
set featureLH.selec 000111
new Task taskLH
taskLH.add featureLH
new FeaturePosture featurePosture
plug OpenHRP.state featurePosture.state
copy OpenHRP.state featurePosture.posture
new Task taskPosture
taskPosture.add featurePosture
"""


def _stacks(it: Interpreter, *names: str) -> None:
    for s in names:
        it.execute(f"{s}.push taskFeet\n{s}.push taskLH\n{s}.push taskPosture")


def test_wsot_with_identity_equals_sot():
    it = Interpreter(robot="talos")
    it.execute(STACK + "new SOT sot\nnew WSOT wsot\nnew WSOT wsotI\nnew MatrixConstant eye\neye.resize 38 38\n"
               "eye.eye\nplug eye.out wsotI.weight")
    _stacks(it, "sot", "wsot", "wsotI")
    ref = it.value("sot.control")
    assert np.linalg.norm(ref) > 1e-3
    np.testing.assert_array_equal(it.value("wsot.control"), ref)  # unplugged: W = I
    np.testing.assert_array_equal(it.value("wsotI.control"), ref)


def test_wsot_weighted_by_the_inertia():
    it = Interpreter(robot="talos")
    it.execute(STACK + "new WSOT wsot\nplug dyn.inertia wsot.weight\nwsot.push taskLH")
    A = it.value("dyn.inertia")
    J, e = it.value("taskLH.jacobian"), it.value("taskLH.task")
    q = it.value("wsot.control")
    Ai = np.linalg.inv(A)
    np.testing.assert_allclose(q, Ai @ J.T @ np.linalg.solve(J @ Ai @ J.T, e), rtol=1e-6, atol=1e-9)
    # the joints' block alone is completed by the identity on the free-flyer
    it.execute("new Selec<matrix> Aa\nplug dyn.inertia Aa.in\nAa.iselec 6 38\nAa.jselec 6 38\n"
               "plug Aa.out wsot.weight")
    W = np.eye(38)
    W[6:, 6:] = A[6:, 6:]
    Wi = np.linalg.inv(W)
    np.testing.assert_allclose(it.value("wsot.control"), Wi @ J.T @ np.linalg.solve(J @ Wi @ J.T, e),
                               rtol=1e-6, atol=1e-9)


def test_wsot_refuses_a_bad_weight_with_a_located_message():
    it = Interpreter(robot="talos")
    it.execute(STACK + "new WSOT wsot\nwsot.push taskLH\nnew MatrixConstant w\nw.resize 3 3\nw.eye\n"
               "plug w.out wsot.weight")
    with pytest.raises(SotError, match=r"t.sot:1:1: .*wsot.weight: the weight is 3x3 but the stack has 38"):
        it.execute("wsot.control", "t.sot")


# -- the 2010 entities ------------------------------------------------------------------------------------

@pytest.mark.parametrize("cls,friction", [("IntegratorForceExact", "diagonal"), ("IntegratorForceExact", "coupled"),
                                          ("IntegratorForce", "diagonal")])
def test_integrator_against_the_closed_form(cls, friction):
    """M v' + B v = f from v = 0 with f constant: v(t) = (I - e^{-t M^-1 B}) B^-1 f. A diagonal B with a
    symmetric M^-1 takes the exact integrator's eigendecomposition; a coupled B its matrix exponential."""
    it = Interpreter()
    rng = np.random.default_rng(1)
    M = _spd(rng, 6) + 2 * np.eye(6)
    B = np.diag([150.0, 150, 150, 0.7, 0.7, 0.7])
    if friction == "coupled":
        B[0, 1] = B[1, 0] = 20.0
    f = np.array([15.0, -5, 3, 0.2, 0.1, -0.3])
    Mi = np.linalg.inv(M)
    Mi = (Mi + Mi.T) / 2  # (exactly symmetric, as MassApparent's J A^-1 J^T)
    it.execute(f"new {cls} integ\nset integ.force {_vec(f)}\nset integ.massInverse {_mat(Mi)}\n"
               f"set integ.friction {_mat(B)}")
    dt, n = 0.005, 40
    for t in range(1, n + 1):
        v = it.value("integ.velocity", t)
    closed = (np.eye(6) - expm(-n * dt * Mi @ B)) @ np.linalg.solve(B, f)
    if cls == "IntegratorForceExact":
        np.testing.assert_allclose(v, closed, rtol=1e-9, atol=1e-12)
    else:  # Euler: first order in dt, and not the exact value
        err = np.abs(v - closed).max()
        assert 1e-8 < err < 0.05 * np.abs(closed).max()
        assert it.value("integ.velocityDerivative", n).shape == (6,)


def test_integrator_exact_with_a_free_direction_and_skipped_ticks():
    """A zero friction (B singular) is integrated exactly too; a pull k ticks later integrates over k·dt."""
    it = Interpreter()
    it.execute("new IntegratorForceExact integ\nset integ.force [2](2,4)\nset integ.massInverse "
               "[2,2]((0.5,0),(0,0.25))\nset integ.friction [2,2]((0,0),(0,1))\ninteg.dt 0.01")
    v = it.value("integ.velocity", 10)  # first pull: one step
    np.testing.assert_allclose(v[0], 0.5 * 2 * 0.01, rtol=1e-12)
    v = it.value("integ.velocity", 110)  # 100 steps at once
    np.testing.assert_allclose(v[0], 0.5 * 2 * 1.01, rtol=1e-10)
    np.testing.assert_allclose(v[1], 4 * (1 - np.exp(-0.25 * 1.01)), rtol=1e-10)
    it.execute("integ.reset")
    assert it.value("integ.velocity", 110).tolist() == [0.0, 0.0]


def test_mass_apparent_is_lambda():
    it = Interpreter(robot="talos")
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "dyn.createOpPoint lh left_hand\nnew MassApparent m\nplug dyn.Jlh m.jacobian\n"
               "plug dyn.inertia m.inertia\nnew MassApparent m2\nplug dyn.Jlh m2.jacobian\n"
               "new Inverse<matrix> Ai\nplug dyn.inertia Ai.in\nplug Ai.out m2.inertiaInverse")
    J, A = it.value("dyn.Jlh"), it.value("dyn.inertia")
    lam = np.linalg.inv(J @ np.linalg.solve(A, J.T))
    np.testing.assert_allclose(it.value("m.mass"), lam, rtol=1e-8)
    np.testing.assert_allclose(it.value("m2.massInverse"), it.value("m.massInverse"), rtol=1e-8, atol=1e-12)


def test_matrix_diagonal_and_dim_default():
    it = Interpreter()
    it.execute("new MatrixDiagonal d\nset d.in [3](1,2,3)")
    np.testing.assert_array_equal(it.value("d.out"), np.diag([1.0, 2, 3]))
    it.execute("d.resize 2 4")
    np.testing.assert_array_equal(it.value("d.out"), np.array([[1.0, 0, 0, 0], [0, 2, 0, 0]]))
    it.execute("new FeatureGeneric f\nf.dimDefault 6\nset f.jacobianIN [6,2]((1,0),(0,1),(0,0),(0,0),(0,0),(0,0))")
    assert it.value("f.error").tolist() == [0.0] * 6
    assert it.execute("f.dimDefault").strip() == "6"


def test_force_compensation_formula_and_dead_zone():
    it = Interpreter()
    R = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    Rs = np.array([[1.0, 0, 0], [0, 0, -1], [0, 1, 0]])
    K = np.diag([1.0, 1.1, 0.9, 1, 1, 1])
    c = np.array([0.01, -0.02, -0.07])
    g = np.array([0, 0, -13.5, 0, 0, 0])
    raw = np.array([3.0, -2, 10, 0.4, -0.1, 0.2])
    pre = np.array([0.1, 0, 0, 0, 0.01, 0])
    it.execute(f"new ForceCompensation c\nset c.torsorIN {_vec(raw)}\nset c.worldRhand {_mat(R)}\n"
               f"set c.handRsensor {_mat(Rs)}\nset c.sensorCom {_vec(c)}\nset c.gravity {_vec(g)}\n"
               f"set c.precompensation {_vec(pre)}\nset c.gain {_mat(K)}\n"
               "set c.deadZoneLimit [6](1,1,1,0.1,0.1,0.1)")
    hvs = np.kron(np.eye(2), Rs)
    expect = hvs @ K @ (raw + pre) - force_transform(R.T, c) @ g
    np.testing.assert_allclose(it.value("c.torsor"), expect, rtol=1e-12)
    th = np.array([1, 1, 1, 0.1, 0.1, 0.1])
    np.testing.assert_allclose(it.value("c.torsorNullified"), np.sign(expect) * np.maximum(abs(expect) - th, 0))
    np.testing.assert_array_equal(dead_zone(np.array([0.5, -0.5, 2.0, -2.0]), np.ones(4)), [0, 0, 1, -1])
    with pytest.raises(SotError, match="c.sensorCom must be of size 3"):
        it.execute("set c.sensorCom [2](0,0)\nc.torsor")


# -- the wrist sensors and the person in MuJoCo -----------------------------------------------------------

HAND_AT_REST = """
new Device OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
new VectorConstant still
still.resize 38
plug still.out OpenHRP.control
import force-graph.sot
"""


def test_compensation_reads_zero_for_a_hand_at_rest_in_every_orientation():
    """The wrist sensor reads the hand's weight; ForceCompensation (the demo's calibration) removes it, in
    hand orientations far apart (elbow and wrist joints moved), the robot standing still."""
    from sotshell.robots.model import load_robot

    robot = load_robot("talos")
    names = list(robot.actuated_joint_names)
    it = Interpreter(robot="talos")
    it.execute(f"pushImportPaths {DEMOS}\n" + HAND_AT_REST)
    base = np.array(robot.q_to_state(robot.reference_q))
    poses = [{}, {"arm_left_7_joint": 1.2}, {"arm_left_7_joint": -1.2, "arm_left_5_joint": 1.5},
             {"arm_left_4_joint": -1.8, "arm_left_6_joint": 0.5}, {"arm_left_1_joint": 0.8, "arm_left_5_joint": -1.5},
             {"arm_left_2_joint": 1.0, "arm_left_7_joint": 0.7}]
    angles = []
    for pose in poses:
        s = base.copy()
        for j, v in pose.items():
            i = names.index(j)
            s[6 + i] = np.clip(v, robot.lower_limits_state[6 + i], robot.upper_limits_state[6 + i])
        it.execute(f"OpenHRP.set {_vec(s)}\nOpenHRP.play 100")
        raw = it.value("OpenHRP.forceLARM")
        tor = it.value("compLH.torsor")
        assert np.linalg.norm(raw[:3]) > 12  # the hand's weight (1.38 kg) is measured ...
        assert np.linalg.norm(tor[:3]) < 0.3, (pose, tor)  # ... and compensated
        assert np.linalg.norm(tor[3:]) < 0.03, (pose, tor)
        angles.append(it.value("lhRot.out")[:, 2])
    # the orientations tried are far apart (the sensor's z axis turned by more than 45 degrees)
    spread = max(np.degrees(np.arccos(np.clip(a @ b, -1, 1))) for a in angles for b in angles)
    assert spread > 45


def test_person_commands_and_their_mistakes():
    it = Interpreter(robot="talos")
    it.execute("new Device OpenHRP\nnew VectorConstant still\nstill.resize 38\nplug still.out OpenHRP.control")
    with pytest.raises(SotError, match=r"t.sot:1:1: error: OpenHRP.lead: nobody holds 'left_hand'"):
        it.execute("OpenHRP.lead left_hand 0.1 0 0", "t.sot")
    with pytest.raises(SotError, match="OpenHRP.release: nobody holds"):
        it.execute("OpenHRP.release left_hand")
    with pytest.raises(SotError, match="unknown body 'lefthand'"):
        it.execute("OpenHRP.hold lefthand 0 0 1 100 10")
    with pytest.raises(SotError, match="stiffness >= 0"):
        it.execute("OpenHRP.hold left_hand 0 0 1 -5 10")
    dev = it.pool.entities["OpenHRP"]
    p0 = dev.sim.frame_position("left_hand")
    it.execute(f"OpenHRP.hold left_hand {p0[0] + 0.05} {p0[1]} {p0[2]} 400 20\nOpenHRP.play 20")
    g = next(iter(dev.sim.person.grips.values()))
    assert g.force[0] > 5  # the spring pulls the hand forward
    it.execute("OpenHRP.lead left_hand 0.1 0 0\nOpenHRP.play 20\nOpenHRP.release left_hand\nOpenHRP.play 5")
    assert not dev.sim.person.grips and not dev.sim.data.xfrc_applied.any()
    phases = dev.summary()["force"]["phases"]
    assert [p["kind"] for p in phases] == ["hold", "lead", "release"]
    assert "drift" in it.execute("OpenHRP.interaction")
    it.execute("OpenHRP.withForces true")


@pytest.mark.slow
def test_force_demo_figures(tmp_path):
    """demos/force.sot: the hand moves at f/B (within 15 %) along the pull, stays where it is let go (<= 1 cm
    over 2 s), the feet do not slip, the robot stays up."""
    out = tmp_path / "force.json"
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", str(DEMOS / "force.sot"), "--summary", str(out)],
                       capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    s = json.loads(out.read_text())
    f = s["force"]
    pulls = [p for p in f["phases"] if p["kind"] == "pull"]
    assert len(pulls) == 2
    for p in pulls:
        assert abs(np.linalg.norm(p["force_N"]) - 15) < 1e-6
        assert abs(p["speed_over_f_over_B"] - 1) < 0.15, p
    release = [p for p in f["phases"] if p["kind"] == "release"][0]
    assert release["drift_m"] <= 0.01 and release["drift_window_s"] >= 1.99
    assert f["feet_moved_m"] < 0.01
    assert not s["fell"] and not f["fell"]
    assert "speed along it" in r.stdout


def _speed_along(phase, force: np.ndarray) -> float:
    """A pull's mean speed along its force over its second half, from where the grip point went (the summary's
    speed is the mean of one velocity sample a tick, at the same sub-step each time: on G1 the hand's velocity
    alternates between the two sub-steps, the servos' answer to each tick's new target, and that sample reads
    7 % below the hand's real speed sideways)."""
    n = len(phase.times)
    k0, k1 = n // 2, n - 1
    v = (phase.points[k1] - phase.points[k0]) / (phase.times[k1] - phase.times[k0])
    return float(v @ force) / float(np.linalg.norm(force))


@pytest.mark.slow
def test_force_demo_runs_on_g1():
    """demos/force.sot on G1 (its simulated wrist sensors at the rubber hands, force-hand-g1.sot): the hand
    moves at f/B within 15 % both ways, stays put when let go, the feet stay put, the robot stays up."""
    it = Interpreter(robot="g1", variables={"robot": "g1"})
    it.import_paths.insert(0, str(DEMOS))
    out = it.execute((DEMOS / "force.sot").read_text(), str(DEMOS / "force.sot"))
    assert "speed along it" in out
    dev = it.pool.entities["OpenHRP"]
    f = dev.summary()["force"]
    pulls = [p for p in f["phases"] if p["kind"] == "pull"]
    assert len(pulls) == 2 and all(p["body"] == "left_rubber_hand" for p in pulls)
    for p, ph in zip(pulls, [ph for ph in dev.interaction.phases if ph.kind == "pull"]):
        assert abs(_speed_along(ph, np.array(p["force_N"])) / p["f_over_B_m_s"] - 1) < 0.15, p
        assert abs(p["speed_over_f_over_B"] - 1) < 0.2, p  # (the summary's sampled speed, above)
    release = [p for p in f["phases"] if p["kind"] == "release"][0]
    assert release["drift_m"] <= 0.01
    # the soles stay put (within 2 mm: they crept 12 mm at MuJoCo's default contact impedance, robots/g1.toml)
    assert f["feet_moved_m"] <= 0.002 and not f["fell"]


def test_g1_feet_stay_put_while_a_hand_is_pulled_at_15_n():
    """G1 standing on force.sot's stack (feet, CoM, the compliant left hand, posture): pulled at 15 N where the
    demo does not pull (its compliant hand backward, then the right hand, held by the posture task, outward and
    up), its soles move by at most 2 mm (MuJoCo's default, soft contact let them creep 7-12 mm: robots/g1.toml's
    solimp is stiffer), and its base stays still once let go."""
    it = Interpreter(robot="g1", variables={"robot": "g1"})
    text = (DEMOS / "force.sot").read_text()
    it.import_paths.insert(0, str(DEMOS))
    it.execute(text.split("OpenHRP.play 200")[0] + "OpenHRP.play 200", str(DEMOS / "force.sot"))
    it.execute("OpenHRP.pull $hand_sensor -15 0 0\nOpenHRP.play 300\nOpenHRP.release $hand_sensor\n"
               "OpenHRP.pull right_hand 0 -12 9\nOpenHRP.play 300\nOpenHRP.release right_hand\nOpenHRP.play 300")
    dev = it.pool.entities["OpenHRP"]
    f = dev.summary()["force"]
    assert [p["kind"] for p in f["phases"]] == ["pull", "release", "pull", "release"]
    assert all(abs(np.linalg.norm(p["force_N"]) - 15) < 1e-6 for p in f["phases"] if p["kind"] == "pull")
    # the compliant hand moved back at about f/B (0.1 m/s): the pull reached the robot
    assert f["phases"][0]["speed_over_f_over_B"] > 0.8
    assert f["feet_moved_m"] <= 0.002 and not f["fell"]
    assert np.abs(dev.sim.measured_v()[:6]).max() < 0.02  # let go 1.5 s ago: the base is still


def _vec(v) -> str:
    return f"[{len(v)}](" + ",".join(repr(float(x)) for x in v) + ")"


def _mat(m) -> str:
    m = np.asarray(m)
    return f"[{m.shape[0]},{m.shape[1]}](" + ",".join("(" + ",".join(repr(float(x)) for x in r) + ")"
                                                     for r in m) + ")"


def test_pattern_generator_velocity_from_a_signal():
    """pg.velocitydes plugged: the velocity mode starts from it (as :setVelReference), 0 below 0.02."""
    it = Interpreter(robot="talos")
    it.execute(f"pushImportPaths {DEMOS}\nimport walk-graph.sot\nnew VectorConstant v\nv.set [3](0.01,0,0)\n"
               "plug v.out pg.velocitydes\nOpenHRP.play 20")
    assert int(it.value("pg.inprocess")) == 0
    it.execute("v.set [3](0.1,0,0)\nOpenHRP.play 20")
    assert int(it.value("pg.inprocess")) == 1
    it.execute("v.set [2](0.1,0)")
    with pytest.raises(SotError, match="pg.velocitydes must be a vector of size 3"):
        it.execute("OpenHRP.play 300")


@pytest.mark.slow
def test_lead_by_hand_walks_after_the_person(tmp_path):
    """demos/lead-by-hand.sot: led by the wrist at 0.1 m/s for 10 s, the hand's admittance driving the velocity
    mode (no catch-up term, no pg.stop), Talos walks >= 0.95 m of the person's 1 m (0.98 m), does not fall, and
    stands at the end having stopped by itself. The robot yaws 0.17-0.19 rad on its feet under the pull, which
    its controller (the state integrated from the control) does not see: the odometry from the loaded soles
    (ContactOdometry) adds the velocity that this yaw gives the hand about the feet (0.90 m without it)."""
    out = tmp_path / "lead.json"
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", str(DEMOS / "lead-by-hand.sot"), "--summary",
                        str(out)], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "catchUp" not in (DEMOS / "lead-by-hand.sot").read_text()
    s = json.loads(out.read_text())
    assert s["walk"]["distance_m"] >= 0.95 and not s["walk"]["fell"] and not s["fell"]
    assert s["walk"]["max_foot_slip_m"] < 0.015
    lead = [p for p in s["force"]["phases"] if p["kind"] == "lead"][0]
    assert lead["speed_along_force_m_s"] > 0.08  # the wrist went with the person (0.1 m/s)
    assert r.stdout.split("walking (1) or standing (0):")[1].split()[0] == "0"  # the walk ended by itself


@pytest.mark.slow
def test_lead_by_hand_walks_after_the_person_on_g1(tmp_path):
    """The same demo on G1: >= 0.95 m of the person's 1 m (0.994 m), no fall, the walk ended by itself. G1 fell
    (11.8 s) while its stabilizer compared the measured CoM in the physical world with its reference in the
    controller's: the world offset read as a DCM error past its 4 cm step-adjustment threshold."""
    out = tmp_path / "lead-g1.json"
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--robot", "g1", str(DEMOS / "lead-by-hand.sot"),
                        "--summary", str(out)], capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    s = json.loads(out.read_text())
    assert s["walk"]["distance_m"] >= 0.95 and not s["walk"]["fell"] and not s["fell"]
    assert s["walk"]["max_foot_slip_m"] < 0.02
    assert r.stdout.split("walking (1) or standing (0):")[1].split()[0] == "0"  # the walk ended by itself


@pytest.mark.slow
def test_case_study_over_corba(tmp_path):
    """demos/decision.py --spawn: the server runs demos/case-study.sot; over CORBA on loopback the client sees
    the walk end (pg.inprocess), switches taskLegs for the two force tasks within 1.5 s, a person pulls both
    wrists apart: they comply (speed within 15 % of f/B), the robot stays up."""
    out = tmp_path / "case.json"
    r = subprocess.run([sys.executable, str(DEMOS / "decision.py"), "--spawn", "--json", str(out)],
                       capture_output=True, text=True, timeout=900, cwd=ROOT)
    assert r.returncode == 0, r.stdout + r.stderr
    s = json.loads(out.read_text())
    assert s["switch_delay_bound_s"] <= 1.5
    assert s["walk_seen_ended_tick"] > 1000  # (the six steps took their time)
    stack = "\n".join(s["stack"])
    assert "taskLegs" not in stack and "taskForce (" in stack and "taskForceLH (" in stack
    assert stack.index("taskFeet (") < stack.index("taskCom (") < stack.index("taskForce (")  # balance on top
    assert s["com_drift_world_m"] < 0.01 and s["com_drift_from_base_m"] < 0.01  # (33 mm without the CoM task)
    pulls = [ln for ln in s["interaction"] if " pull " in ln]
    assert len(pulls) == 2
    for ln in pulls:
        ratio = float(ln.rsplit("(x ", 1)[1].rstrip(")"))
        assert abs(ratio - 1) < 0.15, ln
    assert s["fallen"] == 0


# -- the hand's inertia (the 2010 momentum term of ForceCompensation) --------------------------------------

def test_momentum_is_newton_euler_of_the_hand():
    """momentum = sXh (I a + v x* I v): Pinocchio's spatial inertia and force cross product agree."""
    rng = np.random.default_rng(3)
    inertia = pin.Inertia(1.4, np.array([0.01, -0.02, -0.07]), np.diag([0.012, 0.011, 0.004]))
    v, a, t = rng.standard_normal(6), rng.standard_normal(6), np.array([0.0, 0.0, 0.03])
    it = Interpreter()
    it.execute(f"new ForceCompensation c\nset c.velocity {_vec(v)}\nset c.acceleration {_vec(a)}\n"
               f"set c.inertiaJoint {_mat(inertia.matrix())}\nset c.transSensorJoint {_vec(t)}")
    f = inertia * pin.Motion(a) + pin.Motion(v).cross(inertia * pin.Motion(v))
    expect = force_transform(np.eye(3), t) @ f.vector
    np.testing.assert_allclose(it.value("c.momentum"), expect, rtol=1e-12, atol=1e-12)
    # not compensated by default (2010); compensateMomentum adds it to torsor, and takes it away again
    it.execute(f"set c.torsorIN {_vec(np.zeros(6))}\nset c.worldRhand {_mat(np.eye(3))}")
    assert it.value("c.torsor").tolist() == [0.0] * 6
    it.execute("c.compensateMomentum true")
    np.testing.assert_allclose(it.value("c.torsor"), expect, rtol=1e-12, atol=1e-12)
    it.execute("c.compensateMomentum false")
    assert it.value("c.torsor").tolist() == [0.0] * 6


def _subtree_inertia(model, data, root: int) -> np.ndarray:
    """The spatial inertia (6x6, at the body's origin, in its frame) of a MuJoCo body and all below it."""
    import mujoco

    R0, p0 = data.xmat[root].reshape(3, 3), data.xpos[root]
    total = pin.Inertia.Zero()
    for b in range(model.nbody):
        a = b
        while a > root:
            a = model.body_parentid[a]
        if a != root:
            continue
        r = np.empty(9)
        mujoco.mju_quat2Mat(r, model.body_iquat[b])
        Ri = r.reshape(3, 3)
        body = pin.Inertia(model.body_mass[b], model.body_ipos[b], Ri @ np.diag(model.body_inertia[b]) @ Ri.T)
        R, p = data.xmat[b].reshape(3, 3), data.xpos[b]
        total += pin.SE3(R0.T @ R, R0.T @ (p - p0)).act(body)
    return total.matrix()


HAND_MOVED = HAND_AT_REST + """
new Dynamic dynM
plug OpenHRP.robotState dynM.position
dynM.createOpPoint lh wrist_left_ft_link
new HomoToRotation lhRotM
plug dynM.lh lhRotM.in
plug lhRotM.out compLH.worldRhand
new Multiply<matrix,vector> twistLH
plug dynM.Jlh twistLH.in1
plug OpenHRP.velocity twistLH.in2
new Derivator<vector> accLH
plug twistLH.out accLH.in
plug twistLH.out compLH.velocity
plug accLH.out compLH.acceleration
"""


@pytest.mark.slow
def test_a_moving_hand_reads_about_zero_once_its_inertia_is_compensated():
    """The shoulder and the elbow swing the hand at 1.2 Hz (accelerations of several m/s^2): the compensated
    wrench without the momentum term reads the hand's inertia (a median of ~15 N); with it (the hand's spatial
    inertia from the model, its twist J q' measured and differentiated), a third of that or less."""
    import mujoco

    from sotshell.robots.model import load_robot

    names = list(load_robot("talos").actuated_joint_names)
    it = Interpreter(robot="talos")
    it.execute(f"pushImportPaths {DEMOS}\n" + HAND_MOVED)
    sim = it.pool.entities["OpenHRP"].sim
    body = mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_BODY, "wrist_left_ft_link")
    it.execute(f"set compLH.inertiaJoint {_mat(_subtree_inertia(sim.model, sim.data, body))}\nOpenHRP.play 100")
    shoulder, elbow = 6 + names.index("arm_left_1_joint"), 6 + names.index("arm_left_4_joint")
    w = 2 * np.pi * 1.2
    off, on = [], []
    for k in range(200):
        u = np.zeros(38)
        u[shoulder] = u[elbow] = -0.35 * w * np.sin(w * k * 0.005)  # (away from both joints' upper limits)
        it.execute(f"set still.out {_vec(u)}\nOpenHRP.play 1")
        if k >= 40:
            it.execute("compLH.compensateMomentum false")
            off.append(np.linalg.norm(it.value("compLH.torsor")[:3]))
            it.execute("compLH.compensateMomentum true")
            on.append(np.linalg.norm(it.value("compLH.torsor")[:3]))
    assert it.pool.entities["OpenHRP"].figures.position_limited_ticks == 0
    assert np.median(off) > 8.0  # the hand's inertia is felt ...
    assert np.median(on) < 0.4 * np.median(off), (np.median(on), np.median(off))  # ... and mostly removed
    print(f"median |f|: {np.median(off):.1f} N without the momentum term, {np.median(on):.1f} N with it")


def test_the_force_demos_pass_check():
    """--check reads the force demos without error: `import force-hand-$robot.sot` is known when it runs only
    (a target with a variable is not looked for)."""
    demos = [str(DEMOS / n) for n in ("force.sot", "lead-by-hand.sot", "case-study.sot")]
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--check", *demos], capture_output=True,
                       text=True, timeout=120, cwd=ROOT)
    assert r.returncode == 0 and "no error" in r.stdout, r.stdout + r.stderr
