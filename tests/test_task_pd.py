"""TaskPD (sot-core's): task = −λ·e − β·errorDot, errorDot the error's change between two computations."""

import numpy as np
import pytest

from sotshell import Interpreter, SotError

J = "[2,3]((1,0,0.5),(0,1,-0.5))"


def make():
    it = Interpreter()
    it.execute(f"new FeatureGeneric f\nset f.errorIN [2](1,2)\nset f.jacobianIN {J}\n"
               "new TaskPD t\nt.add f\nset t.controlGain 2\nt.beta 0.5\nnew SOT sot\nsot.nbJoints 3\nsot.push t")
    return it


def test_the_law_and_the_stack_use_the_derivative_term():
    it = make()
    assert it.execute("t.beta") == "0.5"
    np.testing.assert_allclose(it.value("t.task"), [-2, -4])  # first computation: errorDot = 0
    it.value("sot.control")
    it.pool.time = 1
    it.execute("set f.errorIN [2](0.5,1.5)")
    np.testing.assert_allclose(it.value("t.errorDotOUT"), [-0.5, -0.5])
    np.testing.assert_allclose(it.value("t.task"), [-1 + 0.25, -3 + 0.25])
    jac = np.array([[1, 0, 0.5], [0, 1, -0.5]])
    qd = it.value("sot.control")
    np.testing.assert_allclose(jac @ qd, [-0.75, -2.75], atol=1e-6)  # the stack writes the same law
    it.execute("t.beta 0")
    np.testing.assert_allclose(jac @ it.value("sot.control"), [-1, -3], atol=1e-6)


def test_beta_must_be_finite_and_errordot_sized():
    it = make()
    with pytest.raises(SotError, match="beta must be finite"):
        it.execute("t.beta nan")
    it.execute("set t.errorDot [3](1,1,1)")
    with pytest.raises(SotError, match="has size 3 but the error has 2"):
        it.value("t.task")
    with pytest.raises(SotError, match="task t: a law offset of size 3 for 2 rows"):
        it.value("sot.control")
