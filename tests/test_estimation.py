"""The sot-dynamic estimators: AngleEstimator, WaistAttitudeFromSensor, WaistPoseFromSensorAndContact,
ZmprefFromCom and Kalman, against their 2010 formulas, a perfect IMU (RobotSimu) and MuJoCo's own base pose."""

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError


def mat(m: np.ndarray) -> str:
    rows = ",".join("(" + ",".join(f"{x:.17g}" for x in r) + ")" for r in np.atleast_2d(m))
    return f"[{m.shape[0]},{m.shape[1]}]({rows})"


def vec(v: np.ndarray) -> str:
    return f"[{len(v)}](" + ",".join(f"{x:.17g}" for x in v) + ")"


def rx(a):
    return pin.rpy.rpyToMatrix(a, 0, 0)


def ry(a):
    return pin.rpy.rpyToMatrix(0, a, 0)


def rz(a):
    return pin.rpy.rpyToMatrix(0, 0, a)


def homo(r, p=(0, 0, 0)):
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = p
    return m


def test_angle_estimator_factors_the_leg_rotation_as_2010():
    """R = Rz(-z) Rx(x) Ry(-y): the angles, flexibility and drift of sot-dynamic's formulas."""
    it = Interpreter()
    x, y, z = 0.05, -0.03, 0.4
    w_r_chest = rz(-z) @ rx(x) @ ry(-y)  # waistRchest = waistRleg = I: R is the attitude itself
    it.execute(f"new AngleEstimator est\nset est.sensorWorldRotation {mat(w_r_chest)}\n"
               f"set est.contactEmbeddedPosition {mat(np.eye(4))}")
    np.testing.assert_allclose(it.value("est.angles"), [x, y, z], atol=1e-12)
    np.testing.assert_allclose(it.value("est.flexibility"), rx(x) @ ry(-y), atol=1e-12)
    np.testing.assert_allclose(it.value("est.drift"), rz(z), atol=1e-12)
    np.testing.assert_allclose(it.value("est.sensorCorrectedRotation"), rx(x) @ ry(-y), atol=1e-12)
    # the IMU in the chest, turned by 0.2 rad about z in the waist: the waist's attitude removes it
    chest = homo(rz(0.2), (0, 0, 0.3))
    it.execute(f"set est.sensorWorldRotation {mat(w_r_chest @ rz(0.2))}\n"
               f"set est.sensorEmbeddedPosition {mat(chest)}")
    np.testing.assert_allclose(it.value("est.angles"), [x, y, z], atol=1e-12)
    np.testing.assert_allclose(it.value("est.waistWorldRotation"), rx(x) @ ry(-y), atol=1e-12)
    assert it.execute("est.fromSensor") == "fromSensor = true"
    assert "expected true or false" in str(pytest.raises(SotError, it.execute, "est.fromSensor maybe").value)


def test_angle_estimator_with_a_perfect_imu_gives_the_base_pose():
    """RobotSimu's attitude is exact: a known ankle flexion is found, and the waist pose is the state's."""
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn0\nplug OpenHRP.state dyn0.position\n"
               "set dyn0.ffposition [6](0,0,0,0,0,0)\ndyn0.createOpPoint lf left_foot")
    waist_m_leg = it.value("dyn0.lf")
    flex = rx(0.03) @ ry(-0.02)
    contact = homo(rz(0.4), (0.1, 0.2, 0.0))
    w_m_waist = contact @ homo(flex) @ np.linalg.inv(waist_m_leg)
    state = it.value("OpenHRP.state").copy()  # (value gives a read-only snapshot)
    state[:3] = w_m_waist[:3, 3]
    state[3:6] = pin.rpy.matrixToRpy(w_m_waist[:3, :3])
    it.execute(f"OpenHRP.set {vec(state)}\nnew AngleEstimator est\n"
               "plug OpenHRP.attitude est.sensorWorldRotation\nplug dyn0.lf est.contactEmbeddedPosition\n"
               f"set est.contactWorldPosition {mat(contact)}")
    np.testing.assert_allclose(it.value("OpenHRP.attitude"), w_m_waist[:3, :3], atol=1e-12)
    np.testing.assert_allclose(it.value("est.angles"), [0.03, 0.02, -0.4], atol=1e-9)
    np.testing.assert_allclose(it.value("est.waistWorldPoseRPY"), state[:6], atol=1e-9)
    it.execute("est.fromSensor false")  # the model alone misses the flexion
    assert np.abs(it.value("est.waistWorldPoseRPY")[3:5] - state[3:5]).max() > 0.015
    # the free-flyer velocity that keeps a foot still: J q̇ = 0
    it.execute("new Dynamic dyn\nplug OpenHRP.state dyn.position\ndyn.createOpPoint lf left_foot\n"
               "plug dyn.Jlf est.jacobian")
    qdot = np.linspace(-0.2, 0.3, state.size)
    it.execute(f"set est.qdot {vec(qdot)}")
    out = it.value("est.qdotOUT")
    np.testing.assert_allclose(out[6:], qdot[6:])
    np.testing.assert_allclose(it.value("dyn.Jlf") @ out, 0, atol=1e-9)


@pytest.mark.slow
def test_estimators_on_mujoco_agree_with_its_base_pose():
    """On the MuJoCo Device (its IMU, its joints): the estimated waist pose is MuJoCo's own base pose."""
    it = Interpreter()
    it.execute("""
new Device OpenHRP
new VectorConstant u
u.resize 38
plug u.out OpenHRP.control
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lf left_foot
# the left sole in the waist frame: from the command (the model), and from the measured joints
new Dynamic dyn0
plug OpenHRP.state dyn0.position
set dyn0.ffposition [6](0,0,0,0,0,0)
dyn0.createOpPoint lf left_foot
new Dynamic dynm
plug OpenHRP.robotState dynm.position
set dynm.ffposition [6](0,0,0,0,0,0)
dynm.createOpPoint lf left_foot
new AngleEstimator est
plug OpenHRP.attitude est.sensorWorldRotation
plug dyn0.lf est.contactEmbeddedPosition
new AngleEstimator estm
plug OpenHRP.attitude estm.sensorWorldRotation
plug dynm.lf estm.contactEmbeddedPosition
new WaistAttitudeFromSensor wa
plug OpenHRP.attitude wa.attitudeIN
""")
    lf = it.value("dyn.lf")  # where the sole stands: flat on the ground (the model's sole has a 1.7 mrad roll)
    contact = homo(rz(pin.rpy.matrixToRpy(lf[:3, :3])[2]), lf[:3, 3])
    it.execute(f"set est.contactWorldPosition {mat(contact)}\nset estm.contactWorldPosition {mat(contact)}\n"
               "OpenHRP.play 120")
    truth = it.value("OpenHRP.robotState")[:6]  # MuJoCo's free joint
    measured = it.value("estm.waistWorldPoseRPY")
    commanded = it.value("est.waistWorldPoseRPY")
    it.execute("est.fromSensor false")
    model_only = it.value("est.waistWorldPoseRPY")
    # measured joints and the IMU: the base within a few tenths of a millimetre, its attitude to 0.1 mrad
    assert np.abs(measured[:3] - truth[:3]).max() < 1e-3
    assert np.abs(measured[3:] - truth[3:]).max() < 1e-4
    # the commanded joints (the servos sag): the IMU restores the attitude the model alone misses
    assert np.abs(model_only[3:5] - truth[3:5]).max() > 5e-4
    assert np.abs(commanded[3:5] - truth[3:5]).max() < 1e-4
    assert np.abs(commanded[:3] - truth[:3]).max() < 2e-3
    np.testing.assert_allclose(it.value("wa.attitude"), truth[3:], atol=1e-5)


def test_waist_pose_from_sensor_and_contact():
    it = Interpreter()
    w_m_c = homo(rz(0.3) @ rx(0.1), (0.1, -0.2, -0.7))
    att = rz(0.5) @ ry(0.05)
    it.execute(f"new WaistPoseFromSensorAndContact wp\nset wp.contact {mat(w_m_c)}\n"
               f"set wp.attitudeIN {mat(att)}")
    inv = np.linalg.inv(w_m_c)
    assert it.execute("wp.fromSensor") == "fromSensor = false"  # the 2010 default
    np.testing.assert_allclose(it.value("wp.positionWaist"),
                               np.r_[inv[:3, 3], pin.rpy.matrixToRpy(inv[:3, :3])], atol=1e-12)
    it.execute("wp.setFromSensor true")
    np.testing.assert_allclose(it.value("wp.positionWaist"), np.r_[inv[:3, 3], 0, 0.05, 0.5], atol=1e-12)
    assert it.execute("wp.getFromSensor") == "true"
    # the IMU in a chest turned in the waist
    it.execute(f"set wp.position {mat(homo(rz(0.2)))}\nset wp.attitudeIN {mat(att @ rz(0.2))}")
    np.testing.assert_allclose(it.value("wp.attitude"), [0, 0.05, 0.5], atol=1e-12)


def test_zmpref_from_com():
    it = Interpreter()
    waist = homo(rz(0.3), (0.2, 0.1, 0.8))
    com, dcom = np.array([0.25, 0.05, 0.85]), np.array([0.1, -0.2, 0.0])
    it.execute(f"new ZmprefFromCom z\nset z.waist {mat(waist)}\nset z.com {vec(com)}\nset z.dcom {vec(dcom)}")
    p = com + 0.005 * dcom
    p[2] = -0.105
    np.testing.assert_allclose(it.value("z.zmpref"), np.linalg.inv(waist)[:3] @ np.r_[p, 1], atol=1e-12)
    it.execute("z.dt 0.01\nz.footHeight 0")
    p = com + 0.01 * dcom
    p[2] = 0.0
    np.testing.assert_allclose(it.value("z.zmpref"), np.linalg.inv(waist)[:3] @ np.r_[p, 1], atol=1e-12)
    assert it.execute("z.footHeight") == "footHeight = 0"


def test_kalman_filters_a_constant_like_the_textbook():
    """A scalar constant seen through noise: x_est and P follow the Kalman recursion step by step."""
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nplug u.out OpenHRP.control\n"
               "new Kalman k\nset k.F [1,1]((1))\nset k.H [1,1]((1))\nset k.Q [1,1]((0.01))\n"
               "set k.R [1,1]((0.5))\nk.setInitialState [1](0)\nk.setInitialVariance [1,1]((1))\n"
               "OpenHRP.periodicCall addSignal k.x_est")
    ys = [1.2, 0.8, 1.1, 0.95, 1.05]
    x, p = 0.0, 1.0
    for y in ys:
        it.execute(f"set k.y [1]({y})\nOpenHRP.inc")
        pp = p + 0.01
        k = pp / (pp + 0.5)
        x, p = x + k * (y - x), pp - k * pp
        assert it.value("k.x_est")[0] == pytest.approx(x, abs=1e-12)
        assert it.value("k.P")[0, 0] == pytest.approx(p, abs=1e-12)
    err = pytest.raises(SotError, it.execute, "set k.F [2,2]((1,0),(0,1))\nOpenHRP.inc").value
    assert "k.F must be 1x1" in str(err)
