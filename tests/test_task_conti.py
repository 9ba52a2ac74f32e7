"""TaskConti (sot-core's): pushing it causes no jump in the control; it then blends into −λ·e."""

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from tests.test_task_sot import COM, FEET, ROBOT

HAND = """
new FeaturePoint6d featureLH
plug dyn.lh featureLH.position
plug dyn.Jlh featureLH.Jq
set featureLH.reference [4,4]((1,0,0,0.45),(0,1,0,0.35),(0,0,1,1.05),(0,0,0,1))
set featureLH.selec 000111
new {cls} taskLH
taskLH.add featureLH
set taskLH.controlGain 5
"""


def jump_at_push(cls: str, touch: bool) -> tuple[float, float]:
    it = Interpreter(robot="talos")
    it.execute(ROBOT + FEET + COM + HAND.format(cls=cls) + "set taskCom.controlGain 2\nnew SOT sot\n"
               "plug sot.control OpenHRP.control\nsot.push taskFeet\nsot.push taskCom\nOpenHRP.play 5")
    before = it.value("sot.control")
    if touch:
        it.execute("taskLH.mu 50\ntaskLH.touch sot.control")
    it.execute("sot.push taskLH\nOpenHRP.inc")
    after = it.value("sot.control")
    it.execute("OpenHRP.play 200")
    return float(np.linalg.norm(after - before)), float(np.linalg.norm(it.value("featureLH.error")))


def test_pushing_a_touched_task_conti_causes_no_jump():
    plain_jump, plain_err = jump_at_push("Task", False)
    conti_jump, conti_err = jump_at_push("TaskConti", True)
    assert plain_jump > 0.05  # the plain task jumps to −λ·e at once
    assert conti_jump < 0.02 * plain_jump  # from what the control already did
    assert conti_err < 0.02 and plain_err < 0.02  # both reach the target in 1 s


def test_task_conti_law_and_commands():
    it = Interpreter()
    it.execute("new FeatureGeneric f\nset f.errorIN [2](1,2)\nset f.jacobianIN [2,3]((1,0,0),(0,1,0))\n"
               "new TaskConti t\nt.add f\nset t.controlGain 2\nnew VectorConstant v\nv.set [3](0.5,-1,0)")
    np.testing.assert_allclose(it.value("t.task"), [-2, -4])  # not touched: −λ·e
    assert it.execute("t.timeRef") == "timeRef = not significant (not touched)"
    it.execute("t.mu 200\nt.touch v.out")
    np.testing.assert_allclose(it.value("t.task"), [0.5, -1])  # at t0: J·q̇0
    assert it.execute("t.timeRef") == "timeRef = 0"
    it.pool.time = 1  # one period later: c = exp(−200·0.005)
    c = np.exp(-1.0)
    it.execute("v.set [3](0,0,0)")  # (the touched value was copied)
    np.testing.assert_allclose(it.value("t.task"), (c - 1) * 2 * np.array([1, 2]) + c * np.array([0.5, -1]))
    with pytest.raises(SotError, match="mu must be finite and >= 0"):
        it.execute("t.mu -1")
