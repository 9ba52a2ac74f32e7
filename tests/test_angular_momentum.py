"""FeatureAngularMomentum: the angular momentum about the CoM held at zero by a task, on the real Talos model."""

from __future__ import annotations

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from tests.test_inequality import FEET, ROBOT  # (the robot, its op-points and both feet held)

GRAPH = ROBOT + FEET + """
new FeatureGeneric featureCom
plug dyn.com featureCom.errorIN
plug dyn.Jcom featureCom.jacobianIN
new FeatureGeneric featureComDes
copy dyn.com featureComDes.errorIN
set featureCom.sdes featureComDes
new Task taskCom
taskCom.add featureCom
set taskCom.controlGain 200
new FeatureAngularMomentum featureMomentum
plug dyn.Jmomenta featureMomentum.Jmomenta
set featureMomentum.selec 110
new Task taskMomentum
taskMomentum.add featureMomentum
new FeaturePosture featurePosture
plug OpenHRP.state featurePosture.state
copy OpenHRP.state featurePosture.posture
new Task taskPosture
taskPosture.add featurePosture
set taskPosture.controlGain 10
new SOT sot
sot.push taskLf
sot.push taskRf
sot.push taskCom
"""

ARM = 6 + 14  # arm_left_1_joint in the state (6 free-flyer entries, then the joints in the model's order)


def _it(with_momentum: bool) -> Interpreter:
    it = Interpreter(robot="talos")
    it.execute(GRAPH + ("sot.push taskMomentum\n" if with_momentum else "") + "sot.push taskPosture\n"
               "plug sot.control OpenHRP.control\n")
    posture = it.pool.signal("featurePosture.posture").value.copy()
    posture[ARM] += 0.5  # the posture asks the left shoulder to turn
    it.pool.signal("featurePosture.posture").set_value(posture, it.pool.time)
    return it


def _now(it: Interpreter, sig: str) -> np.ndarray:
    return it.pool.signal(sig).refresh(it.pool.time)


def test_the_rows_are_the_selected_angular_rows_and_the_error_zero():
    it = _it(True)
    A = _now(it, "dyn.Jmomenta")
    np.testing.assert_array_equal(_now(it, "featureMomentum.jacobian"), A[4:6])  # pitch, yaw
    np.testing.assert_array_equal(_now(it, "featureMomentum.error"), np.zeros(2))
    it.execute("set featureMomentum.active 0")
    assert _now(it, "featureMomentum.error").shape == (0,)
    assert _now(it, "featureMomentum.jacobian").shape == (0, A.shape[1])


def test_the_task_keeps_the_momentum_at_zero_while_the_posture_moves_an_arm():
    """Without the task the shoulder's turn makes angular momentum about the CoM; with it, the pitch and yaw
    momentum of the control are zero (the other joints move against the arm) and the arm still turns."""
    for it, expect_zero in ((_it(False), False), (_it(True), True)):
        A = _now(it, "dyn.Jmomenta").copy()  # (at the state the tick's control is computed at)
        it.pool.get("OpenHRP").tick()
        u = it.pool.signal("sot.control").value
        L = A[3:] @ u
        assert abs(u[ARM]) > 1.0  # the arm turns toward its posture (10 x 0.5 rad/s asked)
        if expect_zero:
            assert np.abs(L[1:]).max() < 1e-9 and abs(L[0]) > 1e-3  # pitch and yaw held, the roll left free
        else:
            assert np.abs(L[1:]).max() > 1e-2


def test_inactive_leaves_the_stack_as_without_it():
    """With `active` 0 the task has no row: the control is the one of the stack without it, to the bit."""
    free, held = _it(False), _it(True)
    held.execute("set featureMomentum.active 0")
    for it in (free, held):
        it.pool.get("OpenHRP").tick()
    np.testing.assert_array_equal(free.pool.signal("sot.control").value, held.pool.signal("sot.control").value)


def test_a_wrong_momentum_matrix_is_named():
    it = _it(True)
    it.execute("unplug featureMomentum.Jmomenta\nset featureMomentum.Jmomenta [3,2]((1,2),(3,4),(5,6))")
    with pytest.raises(SotError, match=r"featureMomentum\.Jmomenta must be the 6 x nv centroidal momentum matrix"):
        it.execute("OpenHRP.inc")
