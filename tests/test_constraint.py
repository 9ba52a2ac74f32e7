"""`Constraint` (sot-core 2010): jacobians stacked and kept at J q̇ = 0 above every task of the SOT."""

import numpy as np
import pytest

from sotshell import Interpreter, SotError

SETUP = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lleg left_sole_link
dyn.createOpPoint lh left_hand
new FeaturePoint6d fLH
plug dyn.lh fLH.position
plug dyn.Jlh fLH.Jq
set fLH.selec 000111
set fLH.reference [4,4]((1,0,0,0.3),(0,1,0,0.4),(0,0,1,1.1),(0,0,0,1))
new Task taskLH
taskLH.add fLH
set taskLH.controlGain 1
new SOT sot
plug OpenHRP.state sot.state
sot.push taskLH
plug sot.control OpenHRP.control
new Constraint foot
foot.addJacobian dyn.Jlleg
"""


def test_the_constrained_jacobian_does_not_move_and_the_task_still_acts():
    it = Interpreter(robot="talos")
    it.execute(SETUP)
    free = it.value("sot.control").copy()
    it.execute("sot.addConstraint foot")
    u = it.value("sot.control")
    J = it.value("dyn.Jlleg")
    np.testing.assert_allclose(it.value("foot.jacobian"), J)
    assert np.abs(J @ u).max() < 1e-9  # the foot keeps still
    assert np.abs(J @ free).max() > 1e-3  # (without the constraint it would not)
    Jh = it.value("dyn.Jlh")[:3]
    np.testing.assert_allclose(Jh @ u, Jh @ free, atol=1e-6)  # the hand task is still realised
    assert "constraint foot" in it.execute("sot.printConstraint")
    it.execute("sot.rmConstraint foot")
    np.testing.assert_allclose(it.value("sot.control"), free, atol=1e-12)


def test_its_jacobians_stack_and_bad_ones_are_refused():
    it = Interpreter(robot="talos")
    it.execute(SETUP + "foot.add dyn.Jlh\n")
    assert it.value("foot.jacobian").shape == (12, 38)
    it.execute("foot.rmJacobian dyn.Jlh")
    assert it.value("foot.jacobian").shape == (6, 38)
    with pytest.raises(SotError, match="not a matrix"):
        it.execute("foot.addJacobian dyn.com")
    with pytest.raises(SotError, match="already in foot"):
        it.execute("foot.addJacobian dyn.Jlleg")
    it.execute("foot.clear")
    assert it.value("foot.jacobian").size == 0


def test_a_feature_from_a_task_carries_its_error_and_jacobian():
    it = Interpreter(robot="talos")
    it.execute(SETUP + "new FeatureTask fromHand\nfromHand.task taskLH\nnew Task taskBoth\ntaskBoth.add fromHand\n")
    np.testing.assert_allclose(it.value("taskBoth.error"), it.value("taskLH.error"))
    np.testing.assert_allclose(it.value("taskBoth.jacobian"), it.value("taskLH.jacobian"))
    assert "from task taskLH" in it.execute("fromHand.print")
    with pytest.raises(SotError):
        it.execute("fromHand.task nosuch")
