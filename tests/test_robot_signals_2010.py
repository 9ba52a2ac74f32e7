"""The 2010 robot signals on the kinematic RobotSimu (and the ones it shares with the MuJoCo Device)."""

import numpy as np
import pinocchio as pin

from sotshell import Interpreter


def _robot(it: Interpreter, speed: float = 0.01) -> None:
    it.execute(f"new RobotSimu OpenHRP\nnew VectorConstant u\nu.resize 38\nu.fill {speed}\n"
               "plug u.out OpenHRP.control\nnew Dynamic dyn\nplug OpenHRP.state dyn.position")


def test_attitude_is_a_perfect_imu_and_previous_state_lags_one_tick():
    it = Interpreter()
    _robot(it)
    it.execute("OpenHRP.play 3")
    s3 = it.value("OpenHRP.state")
    np.testing.assert_allclose(it.value("OpenHRP.attitude"), pin.rpy.rpyToMatrix(*s3[3:6]), atol=1e-14)
    it.execute("OpenHRP.inc")
    np.testing.assert_array_equal(it.value("OpenHRP.previousState"), s3)
    np.testing.assert_array_equal(it.value("OpenHRP.motorcontrol"), it.value("OpenHRP.state")[6:])
    assert it.value("OpenHRP.previousControl").shape == (38,)
    it.execute("OpenHRP.inc")
    np.testing.assert_allclose(it.value("OpenHRP.previousControl"), 0.01)
    np.testing.assert_array_equal(it.value("OpenHRP.robotState"), it.value("OpenHRP.state"))
    np.testing.assert_allclose(it.value("OpenHRP.velocity"), 0.01)
    np.testing.assert_array_equal(it.value("OpenHRP.forceRARM"), np.zeros(6))
    np.testing.assert_array_equal(it.value("OpenHRP.forceLARM"), np.zeros(6))


def test_zmp_reads_the_kinematic_zmp_or_passes_a_reference_through():
    it = Interpreter()
    _robot(it)
    it.execute("OpenHRP.play 2\nset dyn.velocity [38](" + ",".join(["0.01"] * 38) + ")")
    # unplugged: the Newton-Euler ZMP of the motion, as Dynamic.zmp computes it (constant velocity here)
    it.execute("OpenHRP.zmp\nOpenHRP.play 2")
    np.testing.assert_allclose(it.value("OpenHRP.zmp"), it.value("dyn.zmp"), atol=1e-9)
    # 2010: plug pg.zmpref OpenHRP.zmp; zmppreviouscontroller is what it was one tick before
    it.execute("new VectorConstant z\nset z.out [3](0.1,0.02,0)\nplug z.out OpenHRP.zmp\nOpenHRP.inc\n"
               "set z.out [3](0.2,0.03,0)\nOpenHRP.inc")
    np.testing.assert_allclose(it.value("OpenHRP.zmp"), [0.2, 0.03, 0])
    it.execute("set z.out [3](0.3,0.04,0)")
    np.testing.assert_allclose(it.value("OpenHRP.zmppreviouscontroller"), [0.2, 0.03, 0])
    it.execute("unplug OpenHRP.zmp\nOpenHRP.inc")  # back to the kinematic ZMP
    np.testing.assert_allclose(it.value("OpenHRP.zmp"), it.value("dyn.zmp"), atol=1e-9)
