"""The bounded tasks' compiled arithmetic (sotshell/control/compiled/bounds_kernel.c): TaskJointLimits' bounds,
TaskSupportPolygon's upper bounds, Jacobian rows and test of the feet held, the Python path's to the bit on random
values (NaNs, infinities and joints beyond their limits among them), and the Python path where the kernel cannot
read an array; a whole talos-limits run the same with and without the kernel."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sotshell import Interpreter
from sotshell.control import compiled

needs_kernel = pytest.mark.skipif(not compiled.status("bounds")["available"],
                                  reason=f"no compiled kernel here: {compiled.status('bounds').get('why')}")

LIMITS = """new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
new TaskJointLimits taskLimits
plug dyn.position taskLimits.position
plug dyn.lowerJl taskLimits.referenceInf
plug dyn.upperJl taskLimits.referenceSup
set taskLimits.dt 0.005
dyn.createOpPoint lf left_foot
dyn.createOpPoint rf right_foot
new TaskSupportPolygon taskPolygon
plug dyn.com taskPolygon.com
plug dyn.Jcom taskPolygon.Jcom
plug dyn.lf taskPolygon.leftFoot
plug dyn.rf taskPolygon.rightFoot
set taskPolygon.dt 0.005
"""


@pytest.fixture(scope="module")
def tasks():
    it = Interpreter(robot="talos")
    it.execute(LIMITS)
    t = it.pool.time
    lim, poly = it.pool.entities["taskLimits"], it.pool.entities["taskPolygon"]
    lim.task(t)
    poly.task(t)
    poly.jacobian(t)
    return lim, poly


def _python(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(compiled, "bounds", lambda: None)


@needs_kernel
def test_the_joint_limits_bounds_are_the_python_paths_to_the_bit(tasks, monkeypatch):
    lim, _ = tasks
    rng = np.random.default_rng(5)
    q0 = lim.position.value
    nq = q0.size
    rows = lim._rows_of(q0, lim.referenceInf.value, lim.referenceSup.value, 0)
    m = rows.size
    for trial in range(400):
        q = rng.uniform(-3, 3, nq)
        inf = q + rng.uniform(-2, 0.5, nq)  # (some joints beyond a limit)
        sup = inf + rng.uniform(0, 3, nq)
        if trial % 5 == 0:
            q[rng.integers(nq)] = math.nan
        if trial % 7 == 0:
            sup[rng.integers(nq)] = math.inf
        vmax = rng.uniform(0, 5, nq) if trial % 2 else np.zeros(0)
        k = float(rng.uniform(0.1, 400))
        out = []
        for path in ("compiled", "python"):
            if path == "python":
                _python(monkeypatch)
            lo, hi = np.empty(m), np.empty(m)
            lim._fill_bounds(q, inf, sup, vmax, k, lo, hi)
            out.append((lo, hi))
        monkeypatch.undo()
        for a, b in zip(out[0], out[1]):
            np.testing.assert_array_equal(a, b, err_msg=str(trial))
        assert np.all((out[0][0] <= out[0][1]) | np.isnan(out[0][0]) | np.isnan(out[0][1]))


@needs_kernel
def test_the_polygon_s_rows_bounds_and_feet_test_are_the_python_paths_to_the_bit(tasks, monkeypatch):
    _, poly = tasks
    rng = np.random.default_rng(6)
    nv = poly.Jcom.value.shape[1]
    for trial in range(300):
        k = int(rng.integers(3, 9))
        ang = np.sort(rng.uniform(0, 2 * math.pi, k))
        n = np.stack((np.cos(ang), np.sin(ang)), axis=1)
        d = rng.uniform(-0.1, 0.3, k)
        c = rng.uniform(-0.3, 0.3, 3)
        if trial % 9 == 0:
            c[0] = math.nan
        Jc = rng.standard_normal((3, nv))
        poly._n, poly._d, poly._nc = n, d, np.empty(k)
        margin, scale = float(rng.uniform(0, 0.05)), float(rng.uniform(1, 400))
        out = []
        for path in ("compiled", "python"):
            if path == "python":
                _python(monkeypatch)
            hi, J = np.full(8, 7.0), np.full((8, nv), 7.0)
            poly.min_distance = math.inf
            poly._upper_bounds(c, margin, scale, hi)
            poly._jacobian_rows(Jc, J)
            out.append((hi, J, poly.min_distance))
        monkeypatch.undo()
        np.testing.assert_array_equal(out[0][0], out[1][0], err_msg=str(trial))
        np.testing.assert_array_equal(out[0][1], out[1][1], err_msg=str(trial))
        assert out[0][2] == out[1][2] or (math.isnan(out[0][2]) and math.isnan(out[1][2])), trial
        assert np.all(out[0][0][k:] == math.inf) and np.all(out[0][1][k:] == 0.0)
        feet = rng.standard_normal((8, 4))
        poly._feet = feet.copy()
        moved = feet + rng.uniform(-2e-4, 2e-4, feet.shape) * (trial % 3)
        if trial % 11 == 0:
            moved[0, 0] = math.nan
        held = poly._feet_held(moved)
        _python(monkeypatch)
        poly._feet_diff = np.empty(feet.shape)
        assert poly._feet_held(moved) == held, trial
        monkeypatch.undo()


@needs_kernel
def test_arrays_the_kernel_cannot_read_are_refused_and_the_python_path_computes(tasks):
    lim, poly = tasks
    kernel = compiled.bounds()
    q = lim.position.value
    lo, hi = np.empty(3), np.empty(3)
    idx = np.arange(3, dtype=np.int32)
    with pytest.raises(ValueError):
        kernel.joint_bounds(q.astype(np.float32), q, q, np.zeros(0), idx, 1.0, 0.0, lo, hi)
    with pytest.raises(ValueError):  # (a joint index outside q)
        kernel.joint_bounds(q, q, q, np.zeros(0), np.array([0, q.size], dtype=np.int32), 1.0, 0.0, lo[:2], hi[:2])
    with pytest.raises(ValueError):
        kernel.polygon_jacobian(np.zeros((3, 2)), 3, np.zeros((3, 5))[:, ::2], 3, np.zeros((8, 3)))
    # a strided CoM Jacobian (not C-contiguous): the same rows, by numpy
    Jc = np.asfortranarray(np.random.default_rng(1).standard_normal((3, 12)))
    poly._n = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    out = np.full((8, 12), 3.0)
    poly._jacobian_rows(Jc, out)
    np.testing.assert_array_equal(out[:3], poly._n[:, :1] * Jc[0] + poly._n[:, 1:2] * Jc[1])
    assert np.all(out[3:] == 0.0)


def test_talos_limits_runs_the_same_with_and_without_the_kernel(monkeypatch):
    """200 steps of the benchmark workload with the kernel, then without (a machine with no C compiler): the
    same configuration, bit for bit."""
    from benchmarks.engines import load_engine
    from benchmarks.workloads import WORKLOADS, Reference
    from sotshell.robots.model import load_robot

    w = WORKLOADS["talos-limits"]
    robot = load_robot(w.robot)
    ref = Reference(w, robot)
    finals = []
    for path in ("compiled", "python"):
        if path == "python":
            _python(monkeypatch)
        eng = load_engine("sotshell", w, robot, ref)
        for k in range(200):
            eng.step(k)
        finals.append(eng.current_q().copy())
    np.testing.assert_array_equal(finals[0], finals[1])
