"""ContactOdometry: the controller's world in the physical one from the loaded soles; FIRFilter's moving average."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sotshell import Interpreter


def _homo(x: float, y: float, yaw: float) -> str:
    c, s = math.cos(yaw), math.sin(yaw)
    rows = [(c, -s, 0, x), (s, c, 0, y), (0, 0, 1, 0.0), (0, 0, 0, 1)]
    return "[4,4](" + ",".join("(" + ",".join(repr(float(v)) for v in r) + ")" for r in rows) + ")"


def _moved(x: float, y: float, yaw: float, off: tuple[float, float, float]) -> tuple[float, float, float]:
    ox, oy, oyaw = off
    c, s = math.cos(oyaw), math.sin(oyaw)
    return c * x - s * y + ox, s * x + c * y + oy, yaw + oyaw


@pytest.fixture
def it() -> Interpreter:
    it = Interpreter()
    it.execute("new ContactOdometry odo")
    return it


def _feet(it: Interpreter, off: tuple[float, float, float], left=(0.3, 0.1, 0.05), right=(0.2, -0.1, -0.02),
          loads=(300.0, 300.0)) -> None:
    it.execute(f"set odo.leftfoot {_homo(*left)}\nset odo.rightfoot {_homo(*right)}\n"
               f"set odo.leftfootmeasured {_homo(*_moved(*left, off))}\n"
               f"set odo.rightfootmeasured {_homo(*_moved(*right, off))}\n"
               f"set odo.forceLLEG [6](0,0,{loads[0]},0,0,0)\nset odo.forceRLEG [6](0,0,{loads[1]},0,0,0)")


def test_the_offset_is_the_planar_transform_from_the_model_soles_to_the_measured_ones(it):
    off = (0.03, -0.05, -0.19)
    _feet(it, off)
    assert np.allclose(it.value("odo.offset", 1), off)


def test_a_foot_in_the_air_is_left_out(it):
    """The right sole 2 cm off its model pose in the air (a swing's tracking) does not move the offset."""
    off = (0.01, 0.02, 0.1)
    _feet(it, off, loads=(600.0, 1.0))
    it.execute(f"set odo.rightfootmeasured {_homo(0.22, -0.1, 0.1)}")
    assert np.allclose(it.value("odo.offset", 1), off)


def test_the_rate_and_the_velocity_it_gives_a_point_about_the_loaded_feet(it):
    """The feet turning at 0.02 rad/s under a point 0.4 m to their left: the point moves at 0.008 m/s forward
    relative to them (and the rate's integral is the offset's change)."""
    rate = 0.02
    dt = 0.005
    left, right = (0.0, 0.1, 0.0), (0.0, -0.1, 0.0)
    it.execute(f"set odo.point {_homo(0.0, 0.4, 0.0)}")
    total = 0.0
    for t in range(1, 2001):  # 5 s turning, then 5 s still
        _feet(it, (0.0, 0.0, -rate * min(t, 1000) * dt), left=left, right=right)
        r = it.value("odo.offsetrate", t)
        total += r[2] * dt
        if t == 1000:
            assert r[2] == pytest.approx(-rate, rel=1e-3)
            v = it.value("odo.pointvelocity", t)
            assert np.allclose(v, [0.4 * rate, 0.0, 0.0], rtol=1e-3)
    assert total == pytest.approx(-rate * 999 * dt, rel=1e-3)
    assert np.allclose(it.value("odo.pointvelocity", 2000), 0.0, atol=1e-6)


def test_fir_moving_average_is_the_mean_of_the_last_samples():
    it = Interpreter()
    it.execute("new FIRFilter<Vector,double> f\nf.setAverage 5")
    rng = np.random.default_rng(1)
    xs = rng.normal(size=(12, 3))
    for t, x in enumerate(xs):
        it.execute(f"set f.in [3]({float(x[0])!r},{float(x[1])!r},{float(x[2])!r})")
        got = it.value("f.out", t + 1)
        assert np.allclose(got, xs[max(0, t - 4):t + 1].sum(axis=0) / 5)
    assert it.execute("f.printBuffer").splitlines()[0].split()[0] == repr(float(xs[-1][0]))


def test_fir_coefficients_apply_newest_first_with_a_ring_of_samples():
    it = Interpreter()
    c = [0.4, 0.3, 0.2, 0.1]
    it.execute("new FIRFilter<Vector,double> f\nf.setCoefs " + " ".join(map(str, c)))
    xs = np.arange(1.0, 10.0)
    for t, x in enumerate(xs):
        it.execute(f"set f.in [1]({x})")
        got = it.value("f.out", t + 1)[0]
        hist = xs[:t + 1][::-1][:4]
        assert got == pytest.approx(float(np.dot(c[:len(hist)], hist)))


def test_the_measured_com_and_zmp_in_the_controllers_world(it):
    """A CoM measured in the physical world, the controller's world turned by -0.19 rad and shifted in it: back
    where the model has it; a zero ZMP (no load) stays zero; tomodel is that transform."""
    off = (0.03, 0.05, -0.19)
    _feet(it, off)
    model_com = (0.9, 0.02, 0.87)
    x, y, _ = _moved(model_com[0], model_com[1], 0.0, off)
    it.execute(f"set odo.com [3]({x!r},{y!r},0.87)\nset odo.zmp [3](0,0,0)")
    assert np.allclose(it.value("odo.commodel", 1), model_com)
    assert np.allclose(it.value("odo.zmpmodel", 1), 0.0)
    m = it.value("odo.tomodel", 1)
    assert np.allclose(m[:3, :3] @ [x, y, 0.87] + m[:3, 3], model_com)
