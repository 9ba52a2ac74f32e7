"""The 2010 maths templates against their formulas (sot-core's binary-op / unary-op of 2010), rotations
checked with SciPy, an implementation independent of the Pinocchio code under test."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from sotshell import Interpreter, SotError
from sotshell.language.literals import format_matrix, format_vector


def vec(v) -> str:
    return format_vector(np.asarray(v, dtype=float))


def mat(m) -> str:
    return format_matrix(np.asarray(m, dtype=float))


def homo(r: np.ndarray, p) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = p
    return m


RNG = np.random.default_rng(7)
R1 = Rotation.from_rotvec([0.3, -0.5, 0.8]).as_matrix()
R2 = Rotation.from_rotvec([-1.1, 0.2, 0.4]).as_matrix()


def wxyz(r: np.ndarray) -> np.ndarray:
    x, y, z, w = Rotation.from_matrix(r).as_quat()
    q = np.array([w, x, y, z])
    return q if q[0] >= 0 else -q


def test_multiply_vector_matrix_is_matrix_times_vector(it: Interpreter) -> None:
    m = RNG.normal(size=(3, 4))
    v = RNG.normal(size=4)
    it.execute(f"new Multiply<vector,matrix> mvm\nset mvm.in1 {vec(v)}\nset mvm.in2 {mat(m)}")
    assert np.allclose(it.value("mvm.out"), m @ v)
    it.execute("set mvm.in1 [2](1,2)")
    with pytest.raises(SotError, match="cannot multiply"):
        it.value("mvm.out")


def test_multiply_vector_double_and_dirty_memory(it: Interpreter) -> None:
    it.execute("new Multiply<vector,double> k\nset k.in1 [3](1,-2,3)\nset k.in2 2.5\n"
               "new DirtyMemory dm\nplug k.out dm.in")
    assert np.allclose(it.value("k.out"), [2.5, -5, 7.5])
    assert np.allclose(it.value("dm.out"), [2.5, -5, 7.5])


def test_rotation_product_inverse_and_twist(it: Interpreter) -> None:
    it.execute(f"new Multiply<matrixrotation> rr\nset rr.in1 {mat(R1)}\nset rr.in2 {mat(R2)}\n"
               f"new Inverse<matrixrotation> ri\nplug rr.out ri.in")
    assert np.allclose(it.value("rr.out"), R1 @ R2)
    assert np.allclose(it.value("ri.out") @ R1 @ R2, np.eye(3))
    p = np.array([0.1, -0.2, 0.3])
    it.execute(f"new HomoToTwist tw\nset tw.in {mat(homo(R1, p))}")
    v = it.value("tw.out")
    skew = np.array([[0, -p[2], p[1]], [p[2], 0, -p[0]], [-p[1], p[0], 0]])
    assert np.allclose(v[:3, :3], R1) and np.allclose(v[3:, 3:], R1) and np.allclose(v[:3, 3:], skew @ R1)
    assert np.allclose(v[3:, :3], 0)
    with pytest.raises(SotError, match="not a rotation"):
        it.execute("set rr.in1 [3,3]((1,0,0),(0,2,0),(0,0,1))")


def test_quaternions_follow_sot_core_w_first(it: Interpreter) -> None:
    it.execute(f"new MatrixToQuaternion q1\nset q1.in {mat(R1)}\nnew MatrixToQuaternion q2\nset q2.in {mat(R2)}\n"
               "new Multiply<quaternion> qq\nplug q1.out qq.in1\nplug q2.out qq.in2\n"
               "new Inverse<unitquat> qi\nplug q1.out qi.in\n"
               "new Multiply<quaternion> unit\nplug q1.out unit.in1\nplug qi.out unit.in2\n"
               f"new MatrixHomoToPoseQuaternion pq\nset pq.in {mat(homo(R2, [1, 2, 3]))}")
    assert np.allclose(it.value("q1.out"), wxyz(R1))
    prod = it.value("qq.out")
    assert np.allclose(prod if prod[0] >= 0 else -prod, wxyz(R1 @ R2))  # the Hamilton product composes
    assert np.allclose(it.value("unit.out"), [1, 0, 0, 0])
    assert np.allclose(it.value("pq.out"), np.concatenate(([1, 2, 3], wxyz(R2))))


def test_angular_velocity_from_quaternion_derivative(it: Interpreter) -> None:
    """The 2010 recipe: ω ≈ 2·(dq/dt) ⊗ q*, for a rotation at 0.4 rad/s about z."""
    it.execute("new MatrixToQuaternion q\nnew Derivator<VectorQuaternion> dq\nplug q.out dq.in\n"
               "new Inverse<unitquat> qs\nplug q.out qs.in\nnew Multiply<quaternion> w\nplug dq.out w.in1\n"
               "plug qs.out w.in2\nnew Multiply<vector,double> w2\nplug w.out w2.in1\nset w2.in2 2")
    for t in range(3):
        r = Rotation.from_rotvec([0, 0, 0.4 * 0.005 * t]).as_matrix()
        it.execute(f"set q.in {mat(r)}")
        out = it.value("w2.out", t)
    assert np.allclose(out[1:], [0, 0, 0.4], atol=1e-6)


def test_vector_to_rotation_is_the_product_of_axis_rotations(it: Interpreter) -> None:
    it.execute("new VectorToRotation v\nv.size 2\nv.axis 0 Z\nv.axis 1 Y\nset v.in [2](0.5,-0.3)")
    expected = Rotation.from_euler("z", 0.5).as_matrix() @ Rotation.from_euler("y", -0.3).as_matrix()
    assert np.allclose(it.value("v.out"), expected)
    assert it.execute("v.axis 1") == "axis[1] = Y"
    with pytest.raises(SotError, match="no angle 2"):
        it.execute("v.axis 2 X")


def test_pose_conversions(it: Interpreter) -> None:
    ut = np.array([0.2, -0.4, 0.7])
    it.execute(f"new PoseUThetaToMatrixHomo pu\nset pu.in {vec([1, 2, 3, *ut])}\n"
               "new PoseRollPitchYawToPoseUTheta pr\nset pr.in [6](1,2,3,0.1,0.2,0.3)\n"
               "new ComposeVector<RPY+T> cv\nset cv.in1 [3](0.1,0.2,0.3)\nset cv.in2 [3](1,2,3)")
    m = it.value("pu.out")
    assert np.allclose(m[:3, :3], Rotation.from_rotvec(ut).as_matrix()) and np.allclose(m[:3, 3], [1, 2, 3])
    r = Rotation.from_euler("xyz", [0.1, 0.2, 0.3])  # extrinsic x, y, z = Rz Ry Rx
    assert np.allclose(it.value("pr.out"), [1, 2, 3, *r.as_rotvec()])
    assert np.allclose(it.value("cv.out"), [1, 2, 3, 0.1, 0.2, 0.3])


def test_endomorphism_basis(it: Interpreter) -> None:
    p = np.array([0.3, -0.1, 0.2])
    it.execute(f"new EndomorphismBasis eb\nset eb.in1 {mat(homo(R1, p))}\nset eb.in2 {mat(R2)}")
    out = it.value("eb.out")
    assert np.allclose(out[:3, :3], R2 @ R1 @ R2.T) and np.allclose(out[:3, 3], R2 @ p)


def test_weight_dir_and_nullificator(it: Interpreter) -> None:
    it.execute("new WeightDir wd\nset wd.in1 [2](3,4)\nset wd.in2 [2](0,2)\n"
               "new Nullificator nu\nset nu.in1 [4](0.5,-0.5,0.05,-2)\nset nu.in2 [4](0.1,0.1,0.1,1)")
    assert np.allclose(it.value("wd.out"), [0, 5])
    assert np.allclose(it.value("nu.out"), [0.4, -0.4, 0, -1])


def test_fir_filter_and_temporal_convolution_over_ticks(it: Interpreter) -> None:
    it.execute("new FIRFilter<Vector,double> f\nf.setCoefs 0.5 0.3 0.2\n"
               "new ConvolutionTemporal c\nset c.in2 [2,2]((1,1),(1,-1))")
    outs, conv = [], []
    for t, x in enumerate([1.0, 2.0, 4.0, 8.0]):
        it.execute(f"set f.in [2]({x},{-x})\nset c.in1 [2]({x},{x})")
        outs.append(it.value("f.out", t + 1))
        conv.append(it.value("c.out", t + 1))
    assert np.allclose(outs[0], [0.5, -0.5])
    assert np.allclose(outs[3], [0.5 * 8 + 0.3 * 4 + 0.2 * 2, -(0.5 * 8 + 0.3 * 4 + 0.2 * 2)])
    assert np.allclose(conv[3], [8 + 4, 8 - 4])
    assert it.execute("f.setCoefs") == "0.5 0.3 0.2"


def test_derivator_dt_above_one_is_the_2010_rate(it: Interpreter) -> None:
    """2010 scripts wrote `set d.dt 200` (sot-core multiplied by dt): the same derivative as dt = 0.005."""
    it.execute("new Derivator<Vector> a\nset a.dt 200\nnew Derivator<vector> b\nset b.dt 0.005")
    for t, x in enumerate([0.0, 0.01, 0.03]):
        it.execute(f"set a.in [1]({x})\nset b.in [1]({x})")
        va, vb = it.value("a.out", t + 1), it.value("b.out", t + 1)
    assert np.allclose(va, [4.0]) and np.allclose(vb, [4.0])


def test_further_2010_operators(it: Interpreter) -> None:
    ut = np.array([0.4, -0.1, 0.9])
    p = np.array([0.2, 0.1, -0.3])
    m1, m2 = homo(R1, p), homo(R2, [1.0, 0.0, 0.5])
    w = np.array([1.0, -2.0, 0.5])
    skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    it.execute(f"new UThetaToQuaternion uq\nset uq.in {vec(ut)}\nnew QuaternionToMatrix qm\nplug uq.out qm.in\n"
               f"new SkewSymToVector sv\nset sv.in {mat(skew)}\n"
               f"new HomoToTwist v1\nset v1.in {mat(m1)}\nnew HomoToTwist v2\nset v2.in {mat(m2)}\n"
               "new Multiply<matrixtwist> vv\nplug v1.out vv.in1\nplug v2.out vv.in2\n"
               "new Inverse<matrixtwist> vi\nplug v1.out vi.in\n"
               f"new HomoToMatrix hm\nset hm.in {mat(m1)}\nnew MatrixToHomo mh\nplug hm.out mh.in\n"
               "new WeightAdd<vector> wa\nwa.gain1 2\nwa.gain2 -1\nset wa.in1 [2](1,1)\nset wa.in2 [2](3,5)\n"
               "new VirtualSpring vs\nvs.spring 10\nset vs.in1 [2](1,1)\nset vs.in2 [2](1,0)\n"
               "new Selec<matrix,column> sc\nset sc.in [3,3]((1,2,3),(4,5,6),(7,8,9))\nsc.iselec 1 3\nsc.jselec 2")
    assert np.allclose(it.value("uq.out"), wxyz(Rotation.from_rotvec(ut).as_matrix()))
    assert np.allclose(it.value("qm.out"), Rotation.from_rotvec(ut).as_matrix())
    assert np.allclose(it.value("sv.out"), w)
    v1, v2 = it.value("v1.out"), it.value("v2.out")
    assert np.allclose(it.value("vv.out"), v1 @ v2)
    assert np.allclose(it.value("vi.out") @ v1, np.eye(6))
    assert np.allclose(it.value("mh.out"), m1)
    assert np.allclose(it.value("wa.out"), [-1, -3])
    assert np.allclose(it.value("vs.out"), [0, -10])  # back onto the x axis
    assert np.allclose(it.value("sc.out"), [6, 9])
    assert it.execute("vs.spring") == "spring = 10"


def test_derivator_matrix(it: Interpreter) -> None:
    it.execute("new Derivator<Matrix> d\nset d.dt 200")
    for t, k in enumerate([0.0, 1.0, 3.0]):
        it.execute(f"set d.in [2,2](({k},0),(0,{2 * k}))")
        out = it.value("d.out", t + 1)
    assert np.allclose(out, [[400, 0], [0, 800]])  # (3 - 1) per tick at 200 Hz
    it.execute("set d.in [1,1]((5))")
    assert np.allclose(it.value("d.out", 10), [[0]])  # a new shape: nothing to differentiate against
