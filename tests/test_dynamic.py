"""Dynamic: the robot model entity against Pinocchio itself (real Talos and G1 models)."""

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError


@pytest.fixture(scope="module")
def robot():
    from sotshell.robots.model import load_robot

    return load_robot("talos")


@pytest.fixture
def dyn_it():
    it = Interpreter(robot="talos")
    it.execute("""
new Dynamic dyn
dyn.createOpPoint lh left_hand
dyn.createOpPoint rleg 6
""")
    return it


def random_state(robot, seed=0):
    rng = np.random.default_rng(seed)
    q = pin.randomConfiguration(robot.model)
    q[:3] = rng.normal(scale=0.3, size=3)
    return q, robot.q_to_state(q)


def set_state(it, state):
    it.pool.signal("dyn.position").set_value(state, it.pool.time)


def test_op_point_pose_and_local_jacobian_match_pinocchio(dyn_it, robot):
    q, s = random_state(robot)
    set_state(dyn_it, s)
    m, d = robot.model, robot.model.createData()
    fid = robot.joint_id("left_hand")
    pin.computeJointJacobians(m, d, q)
    pin.updateFramePlacements(m, d)
    np.testing.assert_allclose(dyn_it.value("dyn.lh"), d.oMf[fid].homogeneous, atol=1e-12)
    np.testing.assert_allclose(dyn_it.value("dyn.Jlh"), pin.getFrameJacobian(m, d, fid, pin.LOCAL),
                               atol=1e-12)


def test_rank_names_the_joint_as_in_the_paper(dyn_it, robot):
    q, s = random_state(robot, 1)
    set_state(dyn_it, s)
    # rank 6 (free-flyer = rank 0) is Pinocchio joint 7: Talos' leg_left_6_joint (HRP-2's right ankle)
    assert robot.model.names[7] == "leg_left_6_joint"
    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, q)
    np.testing.assert_allclose(dyn_it.value("dyn.rleg")[:3, 3], d.oMi[7].translation, atol=1e-12)


def test_local_jacobian_is_the_derivative_of_the_pose(dyn_it, robot):
    """ν = J·v: the pose moves by exp6(J v dt) in its own frame."""
    q, s = random_state(robot, 2)
    set_state(dyn_it, s)
    M0 = pin.SE3(dyn_it.value("dyn.lh"))
    J = dyn_it.value("dyn.Jlh")
    v = np.random.default_rng(3).normal(size=robot.nv)
    h = 1e-7
    set_state(dyn_it, robot.q_to_state(pin.integrate(robot.model, q, v * h)))
    M1 = pin.SE3(dyn_it.value("dyn.lh"))
    nu = pin.log6(M0.actInv(M1)).vector / h
    np.testing.assert_allclose(nu, J @ v, rtol=1e-5, atol=1e-6)


def test_com_and_its_jacobian(dyn_it, robot):
    q, s = random_state(robot, 4)
    set_state(dyn_it, s)
    d = robot.model.createData()
    np.testing.assert_allclose(dyn_it.value("dyn.com"), pin.centerOfMass(robot.model, d, q), atol=1e-12)
    np.testing.assert_allclose(dyn_it.value("dyn.Jcom"), pin.jacobianCenterOfMass(robot.model, d, q),
                               atol=1e-12)


def test_inertia_torques_momenta(dyn_it, robot):
    q, s = random_state(robot, 5)
    rng = np.random.default_rng(6)
    v, a = rng.normal(size=robot.nv), rng.normal(size=robot.nv)
    set_state(dyn_it, s)
    dyn_it.pool.signal("dyn.velocity").set_value(v, 0)
    dyn_it.pool.signal("dyn.acceleration").set_value(a, 0)
    d = robot.model.createData()
    M = pin.crba(robot.model, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    A = dyn_it.value("dyn.inertia")
    np.testing.assert_allclose(A, M, atol=1e-10)
    np.testing.assert_allclose(A, A.T, atol=0)
    np.testing.assert_allclose(dyn_it.value("dyn.torques"), pin.rnea(robot.model, d, q, v, a), atol=1e-9)
    h = pin.computeCentroidalMomentum(robot.model, d, q, v)
    np.testing.assert_allclose(dyn_it.value("dyn.momenta"), h.vector, atol=1e-10)


def test_centroidal_momentum_matrix_gives_the_momenta(dyn_it, robot):
    """Jmomenta = A_G(q): A_G·v is the centroidal momentum Pinocchio computes (linear, then angular about the
    CoM), and its linear rows are the mass times the CoM Jacobian (a check independent of the centroidal map)."""
    q, s = random_state(robot, 7)
    v = np.random.default_rng(8).normal(size=robot.nv)
    set_state(dyn_it, s)
    dyn_it.pool.signal("dyn.velocity").set_value(v, 0)
    AG = dyn_it.value("dyn.Jmomenta")
    assert AG.shape == (6, robot.nv)
    np.testing.assert_allclose(AG @ v, dyn_it.value("dyn.momenta"), atol=1e-9)
    mass = pin.computeTotalMass(robot.model)
    np.testing.assert_allclose(AG[:3], mass * dyn_it.value("dyn.Jcom"), atol=1e-9)


def test_zmp_of_a_static_robot_is_under_the_com(dyn_it, robot):
    set_state(dyn_it, np.array(robot.reference_state))
    com = dyn_it.value("dyn.com")
    np.testing.assert_allclose(dyn_it.value("dyn.zmp"), [com[0], com[1], 0.0], atol=1e-10)


def test_zmp_moves_against_the_com_acceleration(dyn_it, robot):
    """Cart-table: zmp_x = c_x − (c_z / g)·c̈_x when only the base accelerates forward."""
    set_state(dyn_it, np.array(robot.reference_state))
    a = np.zeros(robot.nv)
    a[0] = 1.0  # base linear acceleration (base frame = world frame: no rotation in the reference posture)
    dyn_it.pool.signal("dyn.acceleration").set_value(a, 0)
    com = dyn_it.value("dyn.com")
    np.testing.assert_allclose(dyn_it.value("dyn.zmp")[0], com[0] - com[2] / 9.81, atol=1e-3)


def test_kinematics_once_per_tick_and_lazy(robot):
    it = Interpreter(robot="talos")
    it.execute("""
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lh left_hand
dyn.createOpPoint rf right_foot
new VectorConstant zero
zero.resize 38
plug zero.out OpenHRP.control
""")
    dyn = it.pool.entities["dyn"]
    for t in range(1, 6):
        it.execute("OpenHRP.inc")
        before = dyn._count
        for name in ("lh", "Jlh", "rf", "Jrf", "com"):
            dyn.signals[name](t)
        assert dyn._count == before + 1
    # nothing asked for the CoM Jacobian, the inertia or the torques: never computed
    assert dyn.Jcom.time == -1 and dyn.inertia.time == -1 and dyn.torques.time == -1


def test_the_robots_own_configuration_is_used_for_the_state_it_published(robot):
    """Plugged to a robot, Dynamic takes the configuration the robot keeps beside its state (no roll-pitch-yaw
    conversion); the poses are those of that state; a state from elsewhere is converted."""
    it = Interpreter(robot="talos")
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "dyn.createOpPoint lh left_hand\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control")
    rng = np.random.default_rng(4)
    it.pool.signal("u.out").set_constant(rng.normal(scale=0.3, size=38), it.pool.time)
    robot_simu = it.pool.entities["OpenHRP"]
    d = robot.model.createData()
    for _ in range(3):
        it.execute("OpenHRP.inc")
        state = robot_simu.state.value
        assert robot_simu.configuration_of(state) is not None
        pin.framesForwardKinematics(robot.model, d, robot.state_to_q(state))
        np.testing.assert_allclose(it.value("dyn.lh"), d.oMf[robot.joint_id("left_hand")].homogeneous,
                                   atol=1e-12)
    assert robot_simu.configuration_of(state.copy()) is None  # another array: converted
    q, s = random_state(robot, 3)
    it.execute("unplug dyn.position")
    set_state(it, s)
    pin.framesForwardKinematics(robot.model, d, q)
    np.testing.assert_allclose(it.value("dyn.lh"), d.oMf[robot.joint_id("left_hand")].homogeneous, atol=1e-12)


def test_ffposition_overrides_the_free_flyer(dyn_it, robot):
    s = np.array(robot.reference_state)
    set_state(dyn_it, s)
    com0 = dyn_it.value("dyn.com")
    dyn_it.execute("set dyn.ffposition [6](0.5,-0.2,1.2,0,0,0)")
    com1 = dyn_it.value("dyn.com")
    np.testing.assert_allclose(com1 - com0, [0.5, -0.2, 1.2 - s[2]], atol=1e-12)
    dyn_it.execute("unplug dyn.ffposition")
    np.testing.assert_allclose(dyn_it.value("dyn.com"), com0, atol=1e-12)


def test_limits_in_the_state_layout(dyn_it, robot):
    up, lo = dyn_it.value("dyn.upperJl"), dyn_it.value("dyn.lowerJl")
    assert up.shape == lo.shape == (robot.nv,)
    assert np.all(np.isinf(up[:6])) and np.all(up[6:] > lo[6:])
    np.testing.assert_array_equal(up[6:], robot.model.upperPositionLimit[7:])


def test_compute_com_property(dyn_it, robot):
    set_state(dyn_it, np.array(robot.reference_state))
    c0 = dyn_it.value("dyn.com")
    dyn_it.execute("dyn.setProperty ComputeCoM false")
    assert dyn_it.execute("dyn.getProperty ComputeCoM") == "false"
    dyn_it.execute("set dyn.ffposition [6](1,0,1,0,0,0)")
    np.testing.assert_allclose(dyn_it.value("dyn.com"), c0)  # kept, not recomputed
    dyn_it.execute("dyn.setProperty ComputeCoM true")
    assert abs(dyn_it.value("dyn.com")[0] - c0[0] - 1.0) < 1e-12


def test_create_jacobian_position_and_destroy(dyn_it, robot):
    q, s = random_state(robot, 7)
    set_state(dyn_it, s)
    dyn_it.execute("""
dyn.createJacobian Jw left_hand world
dyn.createJacobian Ja left_hand local_world_aligned
dyn.createPosition head head
""")
    d = robot.model.createData()
    pin.computeJointJacobians(robot.model, d, q)
    pin.updateFramePlacements(robot.model, d)
    fid = robot.joint_id("left_hand")
    np.testing.assert_allclose(dyn_it.value("dyn.Jw"), pin.getFrameJacobian(robot.model, d, fid, pin.WORLD),
                               atol=1e-12)
    np.testing.assert_allclose(dyn_it.value("dyn.Ja"),
                               pin.getFrameJacobian(robot.model, d, fid, pin.LOCAL_WORLD_ALIGNED), atol=1e-12)
    hid = robot.joint_id("head")
    np.testing.assert_allclose(dyn_it.value("dyn.head"), d.oMf[hid].homogeneous, atol=1e-12)
    dyn_it.execute("""
new FeaturePoint6d f
plug dyn.lh f.position
dyn.destroyOpPoint lh
""")
    signals = dyn_it.pool.entities["dyn"].signals
    assert "lh" not in signals and "Jlh" not in signals
    assert dyn_it.pool.signal("f.position").source is None
    listing = dyn_it.execute("dyn.displayOpPoints")
    assert "rleg: leg_left_6_joint" in listing and "lh" not in listing.split()


def test_errors_are_clear(dyn_it):
    with pytest.raises(SotError, match="left_hnd"):
        dyn_it.execute("dyn.createOpPoint x left_hnd")
    with pytest.raises(SotError, match="rank 99 out of range"):
        dyn_it.execute("dyn.createOpPoint x 99")
    with pytest.raises(SotError, match="already has a signal 'lh'"):
        dyn_it.execute("dyn.createOpPoint lh right_hand")
    with pytest.raises(SotError, match="size 38"):
        dyn_it.execute("set dyn.position [3](1,2,3)")
    with pytest.raises(SotError, match="not plugged"):
        dyn_it.value("dyn.com")
    with pytest.raises(SotError, match="no op-point"):
        dyn_it.execute("dyn.destroyOpPoint nothing")


def test_ndof_and_other_robots():
    assert Interpreter(robot="talos").execute("new Dynamic d\nd.ndof") == "38"
    it = Interpreter(robot="g1")
    assert it.execute("new Dynamic d\nd.ndof") == "35"
    it.execute("new RobotSimu r\nplug r.state d.position\nd.createOpPoint lf left_foot")
    assert abs(it.value("d.lf")[2, 3]) < 1e-9  # the reference posture has its soles on z = 0
