"""The control entities of the 2010 library that are not task or stack internals, against their 2010
formulas: OpPointModifior (with its Jacobian checked by finite differences on Talos), JointLimitator,
NeckLimitation, ClampWorkspace, CoMFreezer, GripperControl."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError
from sotshell.language.literals import format_matrix, format_vector


def vec(v) -> str:
    return format_vector(np.asarray(v, dtype=float))


def mat(m) -> str:
    return format_matrix(np.asarray(m, dtype=float))


T_TOOL = pin.SE3(pin.exp3(np.array([0.3, -0.2, 0.5])), np.array([0.05, -0.02, 0.12])).homogeneous


def test_op_point_modifier_position_and_exact_jacobian(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "dyn.createOpPoint rh arm_right_7_joint\nnew OpPointModifior tool\n"
               f"tool.transfo {mat(T_TOOL)}\nplug dyn.rh tool.positionIN\nplug dyn.Jrh tool.jacobianIN")
    q0 = it.value("OpenHRP.state").copy()  # (value gives a read-only snapshot)
    q0[6:] += np.random.default_rng(3).uniform(-0.3, 0.3, q0.shape[0] - 6)
    it.execute(f"OpenHRP.set {vec(q0)}")
    m0 = it.value("tool.position")
    assert np.allclose(m0, it.value("dyn.rh") @ T_TOOL)
    jac = it.value("tool.jacobian")
    robot = it.pool.get("OpenHRP")
    eps = 1e-6
    for k in (6, 20, 25, q0.shape[0] - 1):  # a few arm and torso joints, through the robot's integration
        dq = np.zeros(q0.shape[0])
        dq[k] = 1.0
        it.execute(f"OpenHRP.set {vec(robot.integrate(q0, dq, eps))}")
        m1 = it.value("tool.position")
        fd = pin.log6(pin.SE3(m0).inverse() * pin.SE3(m1)).vector / eps  # local-frame velocity
        assert np.allclose(jac[:, k], fd, atol=1e-4), k
    assert "Transformation" in it.execute("tool.getTransfo")
    with pytest.raises(SotError, match="rigid transform"):
        it.execute("tool.transfo [4,4]((2,0,0,0),(0,1,0,0),(0,0,1,0),(0,0,0,1))")
    it.execute("new OpPointModifier later")  # the later spelling


def test_op_point_modifier_transfo_signal(it: Interpreter) -> None:
    it.execute(f"new MatrixConstant m\nm.resize 4 4\nm.eye\nnew OpPointModifior op\nset op.positionIN {mat(T_TOOL)}")
    it.execute("new Compose<RPY+T> c\nset c.in1 [3](0,0,0.5)\nset c.in2 [3](0.1,0,0)\nop.transfoSignal c.out")
    assert np.allclose(it.value("op.position"), T_TOOL @ it.value("c.out"))


def test_joint_limitator_stops_joints_that_would_leave_their_limits(it: Interpreter) -> None:
    it.execute("new JointLimitator jl\nset jl.joint [8](0,0,0,0,0,0,0.99,0)\n"
               "set jl.upperJl [8](9,9,9,9,9,9,1,1)\nset jl.lowerJl [8](-9,-9,-9,-9,-9,-9,-1,-1)\n"
               "set jl.controlIN [8](100,0,0,0,0,0,3,-3)")
    # 0.99 + 3*0.005 > 1: the joint is stopped; the free-flyer never is
    assert np.allclose(it.value("jl.control"), [100, 0, 0, 0, 0, 0, 0, -3])
    it.execute("set jl.controlIN [2](3,-1)")  # a control without the free-flyer: the last joints
    assert np.allclose(it.value("jl.control"), [0, -1])
    assert np.allclose(it.value("jl.widthJl"), [18] * 6 + [2, 2])


@pytest.mark.parametrize("pan,tilt,expected", [
    (0.0, 0.9, 0.6981), (0.0, 0.3, 0.3), (0.5, 0.9, 0.6981 - 0.5 * 25 / 42), (-0.5, 0.9, 0.6981 - 0.5 * 25 / 42),
    (0.5, 0.1, 0.1)])
def test_neck_limitation(it: Interpreter, pan: float, tilt: float, expected: float) -> None:
    it.execute(f"new NeckLimitation n\nn.rank 0 1\nset n.joint [3]({pan},{tilt},7)")
    assert np.allclose(it.value("n.jointLimited"), [pan, expected, 7])


def test_neck_limitation_default_ranks_are_hrp2s(it: Interpreter) -> None:
    it.execute("new NeckLimitation n\nset n.joint [3](0,1,2)")
    with pytest.raises(SotError, match="no pan at 14"):
        it.value("n.jointLimited")


def test_clamp_workspace_modes(it: Interpreter) -> None:
    ref = np.eye(4)
    hand = pin.SE3(np.eye(3), np.array([0.3, -0.3, 0.35])).homogeneous  # inside the default box
    it.execute(f"new ClampWorkspace cw\nset cw.positionref {mat(ref)}\nset cw.position {mat(hand)}")
    assert np.allclose(np.diag(it.value("cw.alpha"))[:3], 1) and np.allclose(np.diag(it.value("cw.alphabar"))[:3], 0)
    it.execute("cw.mode 0")
    assert np.allclose(it.value("cw.alpha"), 0)
    it.execute("cw.mode 2")
    a = np.diag(it.value("cw.alpha"))
    assert np.all((a[:3] >= 0) & (a[:3] <= 1))
    assert np.allclose(np.diag(it.value("cw.alphabar"))[:3], 1 - a[:3])
    r = it.value("cw.ref")
    assert np.allclose(r[:3, 3], [0.325, -0.325, 0.35])
    with pytest.raises(SotError, match="0, 1 or 2"):
        it.execute("cw.mode 3")


def test_clamp_workspace_2010_one_value_forms(it: Interpreter) -> None:
    """sot-openhrp-scripts' clamp-workspace: theta_min / theta_max in degrees (ref's yaw at the box's y bounds),
    dm_min ... dm_max_yaw one at a time, beta kept and shown as sot-core did."""
    hand = pin.SE3(np.eye(3), np.array([0.3, -0.4, 0.35])).homogeneous  # at the box's lower y bound
    it.execute(f"new ClampWorkspace cw\nset cw.positionref {mat(np.eye(4))}\nset cw.position {mat(hand)}\n"
               "cw.theta_min -20\ncw.theta_max 20\ncw.dm_min 0.01\ncw.dm_max_yaw 0.2")
    r = it.value("cw.ref")
    np.testing.assert_allclose(r[:3, :3], pin.rpy.rpyToMatrix(0.0, -math.pi / 2, math.radians(-20)), atol=1e-12)
    cw = it.pool.get("cw")
    assert cw.dm == (0.01, 0.025) and cw.dm_yaw == (0.019, 0.2)
    assert it.execute("cw.beta 1.2") == "beta = 1.2" and it.execute("cw.theta_max").startswith("theta_max = 0.349")


def test_com_freezer_holds_the_reference_after_the_walk(it: Interpreter) -> None:
    it.execute("new CoMFreezer cf\nset cf.PGInProcess 1")
    values = []
    for t in range(1, 400):
        walking = 1 if t < 50 else 0
        it.execute(f"set cf.PGInProcess {walking}\nset cf.CoMRef [3]({t},0,0.8)")
        values.append(it.value("cf.freezedCoM", t)[0])
    assert values[10] == 11  # follows while walking
    assert values[49 + 150] == 49 + 151  # and 200 ticks after the stop
    assert values[-1] == values[50 + 200] < 399  # then held


def test_gripper_control_backs_off_when_squeezing(it: Interpreter) -> None:
    it.execute("new GripperControl g\nset g.position [2](0.1,0.1)\nset g.positionDes [2](0.5,0.5)")
    assert np.allclose(it.value("g.reference", 1), [0.5, 0.5])  # no torque given: straight to the target
    it.execute("set g.torque [2](10,0)\nset g.torqueLimit [2](5,5)")
    ref = it.value("g.reference", 2)
    assert np.isclose(ref[0], 0.1 + 0.9 * 0.4) and np.isclose(ref[1], 0.5)
    ref = it.value("g.reference", 3)
    assert np.isclose(ref[0], 0.1 + 0.81 * 0.4)
    it.execute("new GripperControl g2\nset g2.positionFullIN [4](1,2,3,4)\nset g2.selec 0110\n"
               "set g2.positionDes [2](2,3)")
    assert np.allclose(it.value("g2.reference"), [2, 3])
    with pytest.raises(SotError, match=r"\(0, 1\)"):
        it.execute("g.offset 1.5")


# -- the idioms of the 2010 force scripts (sot-openhrp-scripts' scripts-sot/force) --------------------------

def test_a_force_task_jacobian_feeds_its_own_integrator_once_its_dimension_is_given(it: Interpreter) -> None:
    """`p3.dimDefault 6` then `plug p3.jacobian JRHact.in`: the Jacobian no longer reads errorIN, so the
    integrator that makes errorIN (through the apparent mass of that Jacobian) is no loop; `set p3.sdes` with
    no value clears the desired feature; `withForces 2 1` names a sensor."""
    it.execute("new Device OpenHRP\nOpenHRP.withForces 2 1\nOpenHRP.withForces false\n"
               "new Dynamic dyn\nplug OpenHRP.state dyn.position\ndyn.createOpPoint 0 arm_right_7_joint\n"
               "new FeatureGeneric p3\nplug dyn.J0 p3.jacobianIN\nset p3.sdes\n"
               "new MassApparent massRH\nnew Selec<matrix> JRHact\nJRHact.iselec 0 6\nJRHact.jselec 0 38\n"
               "plug JRHact.out massRH.jacobian\nnew Inverse<matrix> Ainv\nplug dyn.inertia Ainv.in\n"
               "plug Ainv.out massRH.inertiaInverse\nnew IntegratorForceExact forceInt\n"
               "plug massRH.massInverse forceInt.massInverse\nnew MatrixDiagonal friction\n"
               "set friction.in [6](150,150,150,20,20,20)\nplug friction.out forceInt.friction\n"
               "set forceInt.force [6](10,0,0,0,0,0)\nplug forceInt.velocity p3.errorIN")
    with pytest.raises(SotError, match="loop"):  # before the dimension is given, J reads errorIN
        it.execute("plug p3.jacobian JRHact.in")
    it.execute("p3.dimDefault 6\nplug p3.jacobian JRHact.in")
    assert it.value("p3.jacobian").shape == (6, it.value("dyn.J0").shape[1])
    v = it.value("p3.error")
    assert v.shape == (6,) and v[0] > 0 and np.allclose(v, it.value("forceInt.velocity"))
    assert it.pool.get("OpenHRP").with_forces == dict.fromkeys(["forceRLEG", "forceLLEG", "forceRARM",
                                                                 "forceLARM"], False)
    with pytest.raises(SotError, match="0 \\(forceRLEG\\)"):
        it.execute("OpenHRP.withForces 7 1")
    with pytest.raises(SotError, match="missing VALUE"):
        it.execute("set friction.in")


def test_angle_estimator_without_contact_world_position_puts_the_foot_at_the_origin(it: Interpreter) -> None:
    # 2010's waistWorldPosition was [flexibility, 0]·waistMleg⁻¹: the support foot is the world's origin
    leg = pin.SE3(pin.rpy.rpyToMatrix(0.1, -0.2, 0.3), np.array([0.05, -0.1, -0.6])).homogeneous
    it.execute(f"new AngleEstimator flex\nflex.fromSensor false\nset flex.contactEmbeddedPosition {mat(leg)}")
    np.testing.assert_allclose(it.value("flex.waistWorldPosition"), np.linalg.inv(leg), atol=1e-9)
    pose = it.value("flex.waistWorldPoseRPY")
    np.testing.assert_allclose(pose[:3], np.linalg.inv(leg)[:3, 3], atol=1e-9)


def test_point6d_relative_errordot_is_the_rate_of_its_error_from_the_poses_rates(it: Interpreter) -> None:
    # two moving poses oMa(s), oMb(s); 2010's dotposition / dotpositionRef are their 4x4 derivatives
    def poses(s: float) -> tuple[np.ndarray, np.ndarray]:
        a = pin.SE3(pin.exp3(np.array([0.3, -0.2, 0.5]) * (1 + s)),
                    np.array([0.1, 0.2, 0.3]) + s * np.array([1, -2, 0.5]))
        b = pin.SE3(pin.exp3(np.array([-0.4, 0.1, 0.2]) + s * np.array([0.2, 0.7, -0.3])),
                    np.array([0.0, -0.1, 0.8]))
        return a.homogeneous, b.homogeneous

    h = 1e-6
    (a0, b0), (a1, b1) = poses(0.0), poses(h)
    it.execute(f"new FeaturePoint6dRelative f\nset f.position {mat(a0)}\nset f.positionRef {mat(b0)}")
    e0 = it.value("f.error").copy()
    np.testing.assert_allclose(it.value("f.errordot"), np.zeros(6))  # no rates given: a still reference
    it.execute(f"set f.position {mat(a1)}\nset f.positionRef {mat(b1)}")
    finite_diff = (it.value("f.error") - e0) / h
    it.execute(f"set f.position {mat(a0)}\nset f.positionRef {mat(b0)}\n"
               f"set f.dotposition {mat((a1 - a0) / h)}\nset f.dotpositionRef {mat((b1 - b0) / h)}")
    np.testing.assert_allclose(it.value("f.errordot"), finite_diff, atol=1e-4)
    it.execute("set f.selec 000111")  # sot-core's flags: the last character is row 0 (the translation)
    np.testing.assert_allclose(it.value("f.errordot"), finite_diff[:3], atol=1e-4)
    with pytest.raises(SotError, match="4x4"):
        it.execute("set f.dotposition [2,2]((1,0),(0,1))\nf.errordot")


def test_sot_gradient_rm_is_accepted_and_a_gradient_task_is_a_located_refusal(it: Interpreter) -> None:
    it.execute("new SOT sot\nnew Task tk\nsot.gradient rm\nsot.gradient 0")
    assert it.execute("sot.gradient") == "gradient = undef."
    with pytest.raises(SotError, match="push tk") as e:
        it.execute("sot.gradient tk", "g.sot")
    assert str(e.value.loc) == "g.sot:1:1"
