"""Selections, inverses, frame changes, derivators and the Selector, through the real interpreter.

Rotations are checked against Pinocchio and SciPy (an implementation independent of the one under test)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from sotshell import Interpreter, SotError
from sotshell.language.literals import format_matrix, format_vector


@pytest.fixture
def it() -> Interpreter:
    return Interpreter()


def vec(v) -> str:
    return format_vector(np.asarray(v, dtype=float))


def mat(m) -> str:
    return format_matrix(np.asarray(m, dtype=float))


def random_homo(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    r = Rotation.from_rotvec(rng.uniform(-2.0, 2.0, 3)).as_matrix()
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = rng.uniform(-1.0, 1.0, 3)
    return m


def error_of(it: Interpreter, script: str) -> SotError:
    with pytest.raises(SotError) as info:
        it.execute(script, "t.sot")
    return info.value


# -- Selec<vector>, Selec<matrix>, Stack<vector> --------------------------------------------------------

@pytest.mark.parametrize("cls,sin,sout", [("Selec<vector>", "in", "out"), ("Selec_of_vector", "sin", "sout"),
                                          ("selec<Vector>", "sin", "out")])
def test_selec_vector_half_open_in_every_spelling(it, cls, sin, sout):
    x = np.arange(10.0) * 1.5
    it.execute(f"new VectorConstant v\nv.set {vec(x)}\nnew {cls} s\nplug v.out s.{sin}\ns.selec 2 7")
    assert np.array_equal(it.value(f"s.{sout}"), x[2:7])
    assert it.execute(f"s.{sout}") == vec(x[2:7])
    it.execute("s.selec 4 4")
    assert it.value("s.out").shape == (0,)


def test_selec_vector_passes_everything_until_a_range_is_given(it):
    it.execute("new Selec<vector> s\nset s.in [3](1,2,3)")
    assert np.array_equal(it.value("s.out"), [1, 2, 3])


def test_selec_vector_follows_its_source_and_is_not_a_view(it):
    it.execute("new VectorConstant v\nv.set [4](1,2,3,4)\nnew Selec<vector> s\nplug v.out s.in\ns.selec 1 3")
    first = it.pool.signal("s.out").refresh(0)
    it.execute("v.[] 1 20")
    assert np.array_equal(it.value("s.out"), [20, 3])
    assert first is not it.pool.signal("v.out").value  # the entity's own buffer, never the source's storage


def test_selec_vector_range_out_of_the_input_is_located(it):
    e = error_of(it, "new VectorConstant v\nv.resize 3\nnew Selec<vector> s\nplug v.out s.in\n"
                     "s.selec 1 5\ns.out")
    assert (e.filename, e.line, e.column) == ("t.sot", 6, 1)
    assert "[1,5)" in e.message and "size 3" in e.message


def test_selec_vector_reversed_range_is_refused_and_leaves_the_selection(it):
    it.execute("new Selec<vector> s\nset s.in [4](1,2,3,4)\ns.selec 1 3")
    e = error_of(it, "s.selec 3 1")
    assert e.line == 1 and "MAX (1) is below MIN (3)" in e.message
    assert np.array_equal(it.value("s.out"), [2, 3])
    e = error_of(it, "s.selec -1 2")
    assert "integer >= 0" in e.message and e.column == 9


def test_selec_matrix_rows_and_columns(it):
    m = np.arange(20.0).reshape(4, 5)
    it.execute(f"new Selec<matrix> s\nset s.in {mat(m)}")
    assert np.array_equal(it.value("s.out"), m)
    it.execute("s.iselec 1 3")
    assert np.array_equal(it.value("s.out"), m[1:3])
    it.execute("s.jselec 2 5")
    assert np.array_equal(it.value("s.sout"), m[1:3, 2:5])
    e = error_of(it, "s.jselec 0 6\ns.out")
    assert e.line == 2 and "columns" in e.message and "size 5" in e.message


def test_selec_matrix_takes_a_block_of_a_homogeneous_matrix(it):
    m = random_homo(1)
    it.execute(f"new Compose<R+T> c\nset c.in1 {mat(m[:3, :3])}\nset c.in2 {vec(m[:3, 3])}\n"
               "new Selec<matrix> s\nplug c.out s.in\ns.iselec 0 3\ns.jselec 3 4")
    assert np.allclose(it.value("s.out"), m[:3, 3:4])


def test_stack_vector(it):
    a, b = np.array([1.0, 2, 3, 4]), np.array([10.0, 20, 30])
    it.execute(f"new Stack<vector> st\nset st.in1 {vec(a)}\nset st.sin2 {vec(b)}")
    assert np.array_equal(it.value("st.out"), np.concatenate([a, b]))
    it.execute("st.selec1 1 3\nst.selec2 2 3")
    assert np.array_equal(it.value("st.out"), [2, 3, 30])
    it.execute("st.selec1 0 0")
    assert np.array_equal(it.value("st.out"), [30])
    e = error_of(it, "st.selec2 0 4\nst.out")
    assert e.line == 2 and "in2" in e.message


# -- Inverse<matrix>, Inverse<matrixHomo> ----------------------------------------------------------------

def test_inverse_matrix(it):
    m = np.array([[2.0, 1.0, 0.0], [0.0, 3.0, 1.0], [1.0, 0.0, 4.0]])
    it.execute(f"new Inverse<matrix> inv\nset inv.in {mat(m)}")
    assert np.allclose(it.value("inv.out") @ m, np.eye(3))
    assert np.allclose(it.value("inv.out"), np.linalg.solve(m, np.eye(3)))


@pytest.mark.parametrize("m,why", [([[1, 2], [2, 4]], "singular (rank 1)"),
                                   ([[0, 0], [0, 0]], "singular (rank 0)"),
                                   ([[1, 2, 3], [4, 5, 6]], "square"),
                                   ([[1, 1], [1, 1 + 1e-15]], "singular")])  # numpy would "invert" this one
def test_inverse_matrix_refuses_what_has_no_inverse(it, m, why):
    e = error_of(it, f"new Inverse<matrix> inv\nset inv.in {mat(m)}\n\ninv.out")
    assert (e.line, e.column) == (4, 1)
    assert why in e.message and "inv" in e.message
    with pytest.raises(SotError, match="singular|square"):
        it.value("inv.out")


def test_inverse_matrix_homo_against_numpy(it):
    m = random_homo(2)
    it.execute(f"new Inverse<matrixHomo> inv\nset inv.in {mat(m)}")
    out = it.value("inv.out")
    assert np.allclose(out, np.linalg.inv(m))
    assert np.allclose(out @ m, np.eye(4))
    assert it.pool.signal("inv.out").stype.name == "matrixHomo"


def test_inverse_matrix_homo_refuses_a_singular_matrix_when_set(it):
    e = error_of(it, "new Inverse<matrixhomo> inv\nset inv.in [4,4]((1,0,0,0),(0,1,0,0),(0,0,0,0),(0,0,0,1))")
    assert e.line == 2 and e.column == 12 and "rigid" in e.message


# -- frames ----------------------------------------------------------------------------------------------

def test_compose_rt_builds_the_transform(it):
    m = random_homo(3)
    it.execute(f"new Compose<R+T> c\nset c.in1 {mat(m[:3, :3])}\nset c.sin2 {vec(m[:3, 3])}")
    assert np.allclose(it.value("c.sout"), m)
    assert it.pool.signal("c.out").stype.name == "matrixHomo"


def test_compose_rt_refuses_what_is_not_a_rotation_or_a_translation(it):
    it.execute("new Compose<R+T> c")
    e = error_of(it, "set c.in1 [3,3]((1,0,0),(0,2,0),(0,0,1))")
    assert (e.line, e.column) == (1, 11) and "not a rotation" in e.message
    e = error_of(it, "set c.in1 [3,3]((1,0,0),(0,1,0),(0,0,-1))")
    assert "determinant 1" in e.message
    e = error_of(it, "set c.in2 [2](1,2)")
    assert "size 3" in e.message and "size 2" in e.message


def test_compose_rt_checks_a_plugged_rotation(it):
    e = error_of(it, "new MatrixConstant m\nm.resize 4 4\nm.eye\nnew Compose<R+T> c\nplug m.out c.in1\n"
                     "set c.in2 [3](0,0,0)\nc.out")
    assert (e.line, e.column) == (7, 1) and "3x3" in e.message and "4x4" in e.message


def test_compose_rpy_t_matches_scipy(it):
    rpy, p = np.array([0.3, -0.5, 1.2]), np.array([0.1, 0.2, 0.3])
    it.execute(f"new Compose<RPY+T> c\nset c.in1 {vec(rpy)}\nset c.in2 {vec(p)}")
    out = it.value("c.out")
    # SciPy's extrinsic x, y, z is R = Rz(yaw) Ry(pitch) Rx(roll)
    assert np.allclose(out[:3, :3], Rotation.from_euler("xyz", rpy).as_matrix())
    assert np.allclose(out[:3, 3], p) and np.allclose(out[3], [0, 0, 0, 1])


def test_matrix_homo_to_pose_utheta_is_log3(it):
    m = random_homo(4)
    it.execute(f"new MatrixHomoToPoseUTheta p\nset p.in {mat(m)}")
    out = it.value("p.out")
    assert out.shape == (6,)
    assert np.allclose(out[:3], m[:3, 3])
    assert np.allclose(out[3:], pin.log3(m[:3, :3]))
    assert np.allclose(out[3:], Rotation.from_matrix(m[:3, :3]).as_rotvec())
    assert np.allclose(pin.exp3(out[3:]), m[:3, :3])


def test_matrix_homo_to_pose_rpy_and_back(it):
    m = random_homo(5)
    it.execute(f"new MatrixHomoToPoseRollPitchYaw a\nset a.in {mat(m)}\n"
               "new PoseRollPitchYawToMatrixHomo b\nplug a.out b.in")
    pose = it.value("a.out")
    assert np.allclose(pose[:3], m[:3, 3])
    assert np.allclose(pose[3:], Rotation.from_matrix(m[:3, :3]).as_euler("xyz"))
    assert np.allclose(it.value("b.out"), m)


def test_pose_rpy_to_matrix_homo_wants_six_entries(it):
    e = error_of(it, "new VectorConstant v\nv.resize 5\nnew PoseRollPitchYawToMatrixHomo b\n"
                     "plug v.out b.in\nb.out")
    assert (e.line, e.column) == (5, 1) and "size 6" in e.message and "size 5" in e.message


def test_homo_to_rotation_translation_pose(it):
    m = random_homo(6)
    it.execute(f"new HomoToRotation r\nset r.in {mat(m)}\nnew HomoToTranslation t\nset t.in {mat(m)}\n"
               f"new MatrixHomoToPose p\nset p.in {mat(m)}")
    assert np.array_equal(it.value("r.out"), m[:3, :3])
    assert it.pool.signal("r.out").stype.name == "matrix"
    assert np.array_equal(it.value("t.out"), m[:3, 3])
    assert np.array_equal(it.value("p.out"), m[:3, 3])


def test_rpy_to_matrix_to_rpy_and_utheta(it):
    rpy = np.array([-0.4, 0.9, 2.5])
    it.execute(f"new RPYToMatrix r\nset r.in {vec(rpy)}\nnew MatrixToRPY back\nplug r.out back.in\n"
               "new MatrixToUTheta ut\nplug r.out ut.in")
    rot = Rotation.from_euler("xyz", rpy)
    assert np.allclose(it.value("r.out"), rot.as_matrix())
    assert np.allclose(it.value("back.out"), rpy)
    assert np.allclose(it.value("ut.out"), rot.as_rotvec())


def test_matrix_to_rpy_refuses_a_non_rotation(it):
    e = error_of(it, "new MatrixConstant m\nm.resize 3 3\nnew MatrixToRPY r\nplug m.out r.in\nr.out")
    assert (e.line, e.column) == (5, 1) and "not a rotation" in e.message


@settings(max_examples=40, deadline=None)
@given(st.tuples(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1)))
def test_rpy_round_trip_through_the_graph(rpy):
    it = Interpreter()
    it.execute(f"new RPYToMatrix r\nset r.in {vec(rpy)}\nnew MatrixToRPY back\nplug r.out back.in\n"
               f"new Compose<RPY+T> c\nset c.in1 {vec(rpy)}\nset c.in2 [3](0,0,0)\n"
               "new MatrixHomoToPoseRollPitchYaw p\nplug c.out p.in")
    assert np.allclose(it.value("back.out"), rpy, atol=1e-9)
    assert np.allclose(it.value("p.out")[3:], rpy, atol=1e-9)
    assert np.allclose(it.value("r.out"), Rotation.from_euler("xyz", rpy).as_matrix(), atol=1e-12)


# -- derivators ------------------------------------------------------------------------------------------

def test_derivator_vector_over_several_times(it):
    it.execute("new VectorConstant v\nv.set [2](1,5)\nnew Derivator<vector> d\nplug v.out d.in")
    assert np.array_equal(it.value("d.out"), [0, 0])  # first time: nothing to differentiate against
    samples = {1: [1.5, 5.0], 2: [2.5, 4.0], 3: [2.5, 4.0], 5: [3.5, 3.0]}
    prev_t, prev = 0, np.array([1.0, 5.0])
    for t, x in samples.items():
        it.pool.time = t
        it.execute(f"v.set {vec(x)}")
        expected = (np.array(x) - prev) / ((t - prev_t) * 0.005)
        assert np.allclose(it.value("d.out"), expected), t
        prev_t, prev = t, np.array(x)
    it.pool.time = 6  # a constant input: the derivative is 0 even though no input changed
    assert np.array_equal(it.value("d.out"), [0, 0])


def test_derivator_recomputes_at_the_same_time_against_the_previous_time(it):
    it.execute("new VectorConstant v\nv.set [1](1)\nnew Derivator<vector> d\nplug v.out d.in\n"
               "set d.dt 0.1\nd.out")
    it.pool.time = 1
    it.execute("v.set [1](2)")
    assert np.allclose(it.value("d.out"), [10.0])
    it.execute("v.set [1](3)")  # same time, corrected input: still differentiated against time 0
    assert np.allclose(it.value("d.out"), [20.0])


def test_derivator_restarts_when_the_size_changes(it):
    it.execute("new VectorConstant v\nv.set [2](1,2)\nnew Derivator<vector> d\nplug v.out d.in\nd.out")
    it.pool.time = 1
    it.execute("v.set [3](1,2,3)")
    assert np.array_equal(it.value("d.out"), [0, 0, 0])
    it.pool.time = 2
    it.execute("v.set [3](1,2,4)")
    assert np.allclose(it.value("d.out"), [0, 0, 200])


def test_derivator_double_and_dt(it):
    it.execute("new Derivator<double> d\nset d.in 1.0\nset d.dt 0.5")
    assert it.value("d.out") == 0.0
    it.pool.time = 1
    it.execute("set d.in 2.0")
    assert it.value("d.out") == pytest.approx(2.0)
    it.pool.time = 3
    it.execute("set d.in 0.0")
    assert it.value("d.out") == pytest.approx(-2.0)  # (0 - 2) / (2 ticks * 0.5)
    e = error_of(it, "set d.dt 0")
    assert "positive" in e.message and e.column == 10
    assert it.value("d.dt") == 0.5


def test_derivator_dt_default(it):
    it.execute("new Derivator<vector> d")
    assert it.value("d.dt") == 0.005


# -- Selector --------------------------------------------------------------------------------------------

def test_selector_picks_the_input_named_by_selec(it):
    a, b = random_homo(7), random_homo(8)
    it.execute(f"new Selector sel\nsel.reset 2 2\nsel.create matrixHomo foot 0\nset sel.foot0 {mat(a)}\n"
               f"set sel.foot1 {mat(b)}\nset sel.selec 0\nsel.create vector v")
    assert np.allclose(it.value("sel.foot"), a)
    it.execute("set sel.selec 1")
    assert np.allclose(it.value("sel.foot"), b)
    assert it.pool.signal("sel.foot").stype.name == "matrixHomo"
    assert "v0" in it.pool.entities["sel"].signals and "v1" in it.pool.entities["sel"].signals


def test_selector_follows_a_plugged_index_and_the_selected_source(it):
    it.execute("new VectorConstant a\na.set [1](1)\nnew VectorConstant b\nb.set [1](2)\n"
               "new Selector sel\nsel.reset 2 1\nsel.create vector x\nplug a.out sel.x0\nplug b.out sel.x1\n"
               "set sel.selec 1")
    assert it.value("sel.x")[0] == 2
    it.execute("b.set [1](7)")  # same time: the selected source changed
    assert it.value("sel.x")[0] == 7
    it.execute("set sel.selec 0")
    assert it.value("sel.x")[0] == 1


def test_selector_switch_reaches_a_reader_pulled_each_tick(it):
    """A reader of the Selector pulled tick after tick (its plan made once) follows every switch."""
    it.execute("new VectorConstant a\na.set [1](1)\nnew VectorConstant b\nb.set [1](2)\n"
               "new Selector sel\nsel.reset 2 1\nsel.create vector x\nplug a.out sel.x0\nplug b.out sel.x1\n"
               "set sel.selec 0\nnew Add<vector> sum\nplug sel.x sum.in1\nset sum.in2 [1](10)")
    out = it.pool.signal("sum.out")
    got = []
    for t, k in enumerate((0, 0, 1, 1, 0, 1), start=1):
        it.pool.signal("sel.selec").set_value(k, t)
        got.append(float(out(t)[0]))
    assert got == [11.0, 11.0, 12.0, 12.0, 11.0, 12.0]


def test_selector_needs_only_the_selected_input(it):
    it.execute("new Selector sel\nsel.reset 3 1\nsel.create double x\nset sel.x2 4.5\nset sel.selec 2")
    assert it.value("sel.x") == 4.5
    e = error_of(it, "set sel.selec 0\nsel.x")
    assert e.line == 2 and "sel.x0" in e.message and "not plugged" in e.message


def test_selector_index_out_of_range(it):
    it.execute("new Selector sel\nsel.reset 2 1\nsel.create vector x\nset sel.x0 [1](1)\nset sel.selec 2")
    e = error_of(it, "sel.x")
    assert "selec is 2" in e.message and "x0..x1" in e.message


def test_selector_commands_check_before_they_change(it):
    e = error_of(it, "new Selector sel\nsel.create vector x")
    assert e.line == 2 and "reset" in e.message
    it.execute("sel.reset 2 1\nsel.create vector x")
    e = error_of(it, "sel.create vector y")
    assert "all 1 signal groups are used" in e.message
    e = error_of(it, "sel.create vector y 3")
    assert "out of range" in e.message
    it.execute("sel.reset 2 2")
    it.execute("sel.create vector x 0")
    e = error_of(it, "sel.create matrix x1 1")  # would clash with the input x1 of group 0
    assert "already has a signal 'x1'" in e.message
    assert sorted(it.pool.entities["sel"].signals) == ["selec", "x", "x0", "x1"]
    e = error_of(it, "sel.create quaternion q")
    assert "vector" in e.message and e.column == 12


def test_selector_reset_and_replace_remove_old_signals_and_their_plugs(it):
    it.execute("new Selector sel\nsel.reset 2 1\nsel.create vector x 0\nset sel.x0 [1](1)\nset sel.selec 0\n"
               "new Selec<vector> s\nplug sel.x s.in")
    assert it.value("s.out")[0] == 1
    it.execute("sel.create matrix m 0")  # group 0 replaced
    assert sorted(it.pool.entities["sel"].signals) == ["m", "m0", "m1", "selec"]
    assert it.pool.signal("s.in").source is None
    it.execute("sel.reset 4 1")
    assert sorted(it.pool.entities["sel"].signals) == ["selec"]
    assert "types available" in it.execute("sel.typeList")


# -- Add, Substract, Multiply ------------------------------------------------------------------------------

def _binary(it, cls, a, b):
    it.execute(f"new {cls} op\nset op.in1 {a}\nset op.in2 {b}")
    return it.value("op.out")


@pytest.mark.parametrize("cls,a,b,expected", [
    ("Add<vector>", "[3](1,2,3)", "[3](10,20,30)", [11, 22, 33]),
    ("Substract<vector>", "[3](1,2,3)", "[3](10,20,30)", [-9, -18, -27]),
    ("Multiply<vector>", "[3](1,2,3)", "[3](10,20,30)", [10, 40, 90]),
    ("Add<double>", "1.5", "2", 3.5),
    ("Substract<double>", "1.5", "2", -0.5),
    ("Multiply<double>", "1.5", "2", 3.0),
])
def test_binary_operators(it, cls, a, b, expected):
    np.testing.assert_allclose(_binary(it, cls, a, b), expected)


def test_matrix_products_and_their_buffer(it):
    a = np.arange(6.0).reshape(2, 3)
    b = np.arange(12.0).reshape(3, 4) / 3
    lit = format_matrix
    np.testing.assert_allclose(_binary(it, "Multiply<matrix>", lit(a), lit(b)), a @ b)
    first = it.value("op.out")
    it.execute(f"set op.in1 {lit(2 * a)}")
    np.testing.assert_allclose(it.value("op.out"), 2 * a @ b)
    np.testing.assert_allclose(first, a @ b)  # a value read through the API is a copy, not the buffer
    with pytest.raises(SotError, match="cannot multiply a 2x3 matrix by a 2x3"):
        it.execute(f"set op.in2 {lit(a)}\nop.out")


def test_multiply_homogeneous_and_a_point(it):
    m1, m2 = pin.SE3.Random(), pin.SE3.Random()

    def lit(m: pin.SE3) -> str:
        return format_matrix(m.homogeneous)

    np.testing.assert_allclose(_binary(it, "Multiply<matrixHomo>", lit(m1), lit(m2)), (m1 * m2).homogeneous,
                               atol=1e-12)
    it.execute(f"new Multiply<vector,matrixHomo> pt\nset pt.in1 [3](0.1,0.2,0.3)\nset pt.in2 {lit(m1)}")
    np.testing.assert_allclose(it.value("pt.out"), m1.act(np.array([0.1, 0.2, 0.3])), atol=1e-12)
    with pytest.raises(SotError, match="must be a 3-D point"):
        it.execute("set pt.in1 [2](1,2)\npt.out")


def test_vector_binaries_follow_their_operands_sizes_and_refuse_a_mismatch_later(it):
    # the elementwise operators skip the shape check while their operands are the arrays they last checked:
    # a new array (of another size) is checked again, whether it still fits or not
    it.execute("new VectorConstant a\na.set [3](1,2,3)\nnew VectorConstant b\nb.set [3](10,20,30)\n"
               "new Substract<vector> d\nplug a.out d.in1\nplug b.out d.in2")
    assert np.allclose(it.value("d.out"), [-9, -18, -27])
    it.execute("a.set [2](1,2)\nb.set [2](5,5)")
    assert np.allclose(it.value("d.out"), [-4, -3])
    it.execute("b.set [3](1,1,1)")
    with pytest.raises(SotError) as info:
        it.execute("d.out", "ops.sot")
    assert "in1 has shape (2,) but in2 has (3,)" in info.value.message
    it.execute("a.set [3](2,2,2)")
    assert np.allclose(it.value("d.out"), [1, 1, 1])


def test_vector_size_mismatch_is_located(it):
    with pytest.raises(SotError) as info:
        it.execute("new Add<vector> add\nset add.in1 [3](1,2,3)\nset add.in2 [2](1,2)\nadd.out", "ops.sot")
    assert (info.value.line, info.value.column) == (4, 1)
    assert "in1 has shape (3,) but in2 has (2,)" in info.value.message
