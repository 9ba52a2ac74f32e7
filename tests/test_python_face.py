"""The Python face (sotshell/dynamic_graph): dynamic-graph-python's API on sotshell's graph.

The first groups are the assertions of the originals' own Python unit tests, written again here from what
they assert (the tests of dynamic-graph-python, of sot-core's Python package and of sot-dynamic-pinocchio's
humanoid_robot; the classes and files only the original machine has replaced by sotshell's: a C++ test
entity by an entity with a double input and output, the Talos URDF by example-robot-data's). Then the API
itself: signals as attributes, commands as methods with the originals' conventions, located errors, the
import hook that is active only where asked.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

ROOT = Path(__file__).resolve().parents[1]
HERE = str(Path(__file__).resolve())


@pytest.fixture
def dg():
    """A fresh session with `import dynamic_graph` served by sotshell; removed after the test."""
    import sotshell.dynamic_graph as dg

    dg.reset()
    dg.configure(device="kinematic", interpreter=Interpreter(sink=print))
    dg.install()
    try:
        yield dg
    finally:
        dg.uninstall()
        dg.reset()


def _line_of(text: str) -> int:
    """The line of this file that contains `text` (where a located error must point)."""
    for i, line in enumerate(Path(HERE).read_text().splitlines(), 1):
        if text in line and "_line_of" not in line:
            return i
    raise AssertionError(text)


# -- dynamic-graph-python: tests/test_bindings.py -------------------------------------------------------
def test_plug_accepts_signals_and_refuses_an_entity_with_a_type_error(dg):
    from dynamic_graph.sot.core.math_small_entities import Add_of_double

    first = Add_of_double("first_entity")
    second = Add_of_double("second_entity")
    dg.plug(first.signal("sout"), second.signal("sin1"))
    assert second.sin1.getPlugged() == first.sout
    with pytest.raises(TypeError) as cm_in:
        dg.plug(first.signal("sout"), second)  # plug-an-entity-in
    assert isinstance(cm_in.value, SotError)
    assert cm_in.value.loc.filename == HERE and cm_in.value.loc.line == _line_of("# plug-an-entity-in")
    assert "signalIn" in cm_in.value.message and "Add_of_double" in cm_in.value.message
    with pytest.raises(TypeError) as cm_out:
        dg.plug(first, second.signal("sin2"))
    assert "signalOut" in cm_out.value.message
    assert not second.sin2.isPlugged()  # the refused plug left the input as it was


def test_reading_an_unplugged_input_raises_a_runtime_error_naming_it(dg):
    from dynamic_graph.sot.core.math_small_entities import Add_of_double

    ent = Add_of_double("test_dg_exc")
    with pytest.raises(RuntimeError) as cm:
        ent.sout.recompute(0)
    assert "test_dg_exc.in1" in str(cm.value) and "not plugged" in str(cm.value)  # (sin1's later spelling)
    other = Add_of_double("another_entity")
    other.sin1.value = 1.0
    other.sin2.value = 2.0
    dg.plug(other.signal("sout"), ent.signal("sin1"))
    dg.plug(other.signal("sout"), ent.signal("sin2"))
    ent.sout.recompute(0)  # plugged: no error
    assert ent.sout.value == 6.0


# -- dynamic-graph-python: tests/test_custom_entity.py --------------------------------------------------
def test_an_entity_computes_each_time_its_input_is_set_and_keeps_its_logger_settings(dg):
    from dynamic_graph.entity import VerbosityLevel
    from dynamic_graph.sot.core.math_small_entities import Multiply_of_double

    ent = Multiply_of_double("a_custom_entity")
    assert len(ent.signals()) == 3
    ent.setTimeSample(0.001)
    assert ent.getTimeSample() == 0.001
    ent.setStreamPrintPeriod(0.002)
    assert ent.getStreamPrintPeriod() == 0.002
    ent.sin2.value = 2.0
    for level in (VerbosityLevel.VERBOSITY_INFO_WARNING_ERROR, VerbosityLevel.VERBOSITY_WARNING_ERROR,
                  VerbosityLevel.VERBOSITY_ERROR, VerbosityLevel.VERBOSITY_NONE, VerbosityLevel.VERBOSITY_ALL):
        ent.setLoggerVerbosityLevel(level)
        assert ent.getLoggerVerbosityLevel() == level
        for i in range(5):
            ent.sin1.value = i
            ent.sout.recompute(i)
            assert ent.sout.value == 2.0 * i


# -- dynamic-graph-python: the interpreter's tests (a script that runs, one with a NameError, one with a
# SyntaxError: the two fail with a located message at their line) ----------------------------------------
def _script(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "script.py"
    p.write_text(textwrap.dedent(text))
    return p


def test_a_script_runs_in_the_session(tmp_path):
    from sotshell.dynamic_graph.runner import run_python

    p = _script(tmp_path, """\
        import os, re
        paths = re.split(":", os.environ.get("PKG_CONFIG_PATH", ""))
        from dynamic_graph.sot.core import VectorConstant
        v = VectorConstant("v")
        v.sout.value = (1.0, 2.0)
        """)
    it = Interpreter()
    run_python(it, p)
    assert list(it.value("v.sout")) == [1.0, 2.0]
    assert importlib.util.find_spec("dynamic_graph") is None or "sotshell" not in str(
        importlib.util.find_spec("dynamic_graph").origin)  # the hook is gone after the script


def test_a_name_error_is_located_at_its_line(tmp_path):
    from sotshell.dynamic_graph.runner import run_python

    p = _script(tmp_path, """\
        import os

        pkgConfigPath = os.environ.get("PKG_CONFIG_PATH")
        if pkgConfigPath is None:
            pkgConfigPath = ""
        pathList = re.split(":", pkgConfigPath)
        """)
    with pytest.raises(SotError) as e:
        run_python(Interpreter(), p)
    assert (e.value.loc.filename, e.value.loc.line) == (str(p), 6)
    assert "NameError" in e.value.message and "'re'" in e.value.message
    assert "re.split" in e.value.format()


def test_a_new_session_starts_with_a_clean_namespace_and_a_session_keeps_its_own(tmp_path):
    from sotshell.dynamic_graph.runner import run_python

    p = _script(tmp_path, """\
        import numpy  # noqa
        if "var" in locals() or "var" in globals():
            raise ValueError("Not cleaned")
        var = "This string should have been deleted."
        """)
    for _ in range(3):  # a restarted interpreter: the variable is gone
        run_python(Interpreter(), p)
    it = Interpreter()
    run_python(it, p)
    with pytest.raises(SotError) as e:  # the same session: its namespace is the one the script left
        run_python(it, p)
    assert "ValueError: Not cleaned" in e.value.message and e.value.loc.line == 3


def test_the_same_error_each_time_a_file_is_run(tmp_path):
    from sotshell.dynamic_graph.runner import run_python

    p = _script(tmp_path, "import os\nx = re.split(':', '')\n")
    messages = set()
    for _ in range(5):
        with pytest.raises(SotError) as e:
            run_python(Interpreter(), p)
        messages.add(str(e.value))
    assert messages == {f"{p}:2:5: error: NameError: name 're' is not defined"}


def test_a_syntax_error_is_located(tmp_path):
    from sotshell.dynamic_graph.runner import run_python

    p = _script(tmp_path, "x = 1\nhello world\n")
    with pytest.raises(SotError) as e:
        run_python(Interpreter(), p)
    assert "SyntaxError" in e.value.message
    assert (e.value.loc.filename, e.value.loc.line) == (str(p), 2)


# -- sot-core: tests/python/test-matrix-util.py -----------------------------------------------------------
def test_matrix_util(dg):
    import dynamic_graph.sot.core.matrix_util as mod

    mat = ((1, 2), (3, 4))
    assert mod.matrixToTuple(np.matrix(mat)) == mat
    assert mod.matrixToTuple(np.array(mat)) == mat
    vec = (1, 2, 3, 4)
    assert mod.vectorToTuple(np.matrix(vec)) == vec
    assert mod.vectorToTuple(np.array(vec)) == vec
    for rpy, tr in [((0, 0, 0), mod.matrixToTuple(np.identity(4))),
                    ((np.pi, 0, 0), ((1, 0, 0, 0), (0, -1, 0, 0), (0, 0, -1, 0), (0, 0, 0, 1))),
                    ((0, np.pi, 0), ((-1, 0, 0, 0), (0, 1, 0, 0), (0, 0, -1, 0), (0, 0, 0, 1))),
                    ((0, 0, np.pi), ((-1, 0, 0, 0), (0, -1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)))]:
        np.testing.assert_allclose(tr, mod.rpy2tr(*rpy), atol=1e-15)
    for m, rpy in [(mod.matrixToTuple(np.identity(4)), (0, 0, 0, 0, 0, 0)),
                   (mod.matrixToTuple(-np.identity(4)), (0, 0, 0, -np.pi, 0, -np.pi))]:
        np.testing.assert_allclose(rpy, mod.matrixToRPY(m))
        np.testing.assert_allclose(rpy, mod.matrixToRPY(mod.RPYToMatrix(rpy)))


# -- sot-core: tests/python/test-imports.py (the modules sotshell has) -----------------------------------
IMPORTS = ["dynamic_graph.sot.core.math_small_entities", "dynamic_graph.sot.core.matrix_util",
           "dynamic_graph.sot.core.meta_task_6d", "dynamic_graph.sot.core.meta_task_posture",
           "dynamic_graph.sot.core.meta_tasks_kine", "dynamic_graph.sot.core.meta_tasks",
           "dynamic_graph.sot.core.feature_position", "dynamic_graph.sot.core.feature_position_relative",
           "dynamic_graph.sot.core.meta_tasks_kine_relative"]


@pytest.mark.parametrize("module", IMPORTS)
def test_imports(dg, module):
    importlib.import_module(module)


# -- sot-core: tests/python/test-op-point-modifier.py ------------------------------------------------------
GAZE = np.array(((1.0, 0.0, 0.0, 0.025), (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.648), (0.0, 0.0, 0.0, 1.0)))
JGAZE = np.array(((1.0, 0.0, 0.0, 0.0, 0.648, 0.0), (0.0, 1.0, 0.0, -0.648, 0.0, 0.025),
                  (0.0, 0.0, 1.0, 0.0, -0.025, 0.0), (0.0, 0.0, 0.0, 1.0, 0.0, 0.0),
                  (0.0, 0.0, 0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 0.0, 0.0, 1.0)))


def _op(name, T, position, jacobian, t):
    from dynamic_graph.sot.core.op_point_modifier import OpPointModifier

    op = OpPointModifier(name)
    op.setTransformation(T)
    op.positionIN.value = position
    op.jacobianIN.value = jacobian
    op.position.recompute(t)
    op.jacobian.recompute(t)
    assert (op.getTransformation() == T).all()
    return op


def test_op_point_modifier_identity(dg):
    op = _op("op", np.eye(4), np.eye(4), np.eye(6), 0)
    assert (op.position.value == np.eye(4)).all()
    assert (op.jacobian.value == np.eye(6)).all()


@pytest.mark.parametrize("rotation, translation, twist", [
    (np.eye(3), (11.0, 22.0, 33.0),
     [[1, 0, 0, 0, 33, -22], [0, 1, 0, -33, 0, 11], [0, 0, 1, 22, -11, 0],
      [0, 0, 0, 1, 0, 0], [0, 0, 0, 0, 1, 0], [0, 0, 0, 0, 0, 1]]),
    (((0, 0, 1), (0, -1, 0), (1, 0, 0)), (0.0, 0.0, 0.0),
     [[0, 0, 1, 0, 0, 0], [0, -1, 0, 0, 0, 0], [1, 0, 0, 0, 0, 0],
      [0, 0, 0, 0, 0, 1], [0, 0, 0, 0, -1, 0], [0, 0, 0, 1, 0, 0]]),
    (((0, 0, 1), (0, -1, 0), (1, 0, 0)), (11.0, 22.0, 33.0),
     [[0, 0, 1, 22, -11, 0], [0, -1, 0, 33, 0, -11], [1, 0, 0, 0, 33, -22],
      [0, 0, 0, 0, 0, 1], [0, 0, 0, 0, -1, 0], [0, 0, 0, 1, 0, 0]]),
], ids=["translation", "rotation", "rotation_translation"])
def test_op_point_modifier_moves_the_pose_and_the_jacobian(dg, rotation, translation, twist):
    T = np.eye(4)
    T[:3, :3] = rotation
    T[:3, 3] = translation
    op = _op("op2", T, GAZE, JGAZE, 1)
    assert (op.position.value == GAZE.dot(T)).all()  # w_M_s = w_M_g * g_M_s
    np.testing.assert_allclose(op.jacobian.value, np.array(twist, dtype=float).dot(JGAZE), atol=1e-12)


# -- sot-dynamic-pinocchio: tests/python/humanoid_robot.py ---------------------------------------------------
def _talos_urdf() -> Path:
    from sotshell.robots.description import example_robot_data_dir

    return example_robot_data_dir() / "talos_data" / "robots" / "talos_full_v2.urdf"


def _robot_class():
    from dynamic_graph.sot.dynamic_pinocchio.humanoid_robot import AbstractHumanoidRobot

    class Robot(AbstractHumanoidRobot):
        def __init__(self, name, urdfString=None, urdfFile=None):
            if urdfString is not None:
                self.loadModelFromString(urdfString)
            elif urdfFile is not None:
                self.loadModelFromUrdf(urdfFile)
            else:
                raise RuntimeError("You should provide either a URDF file or a URDF string")
            AbstractHumanoidRobot.__init__(self, name, None)

        def defineHalfSitting(self, q):
            pass

    return Robot


def test_a_robot_class_without_half_sitting_cannot_be_made(dg):
    from dynamic_graph.sot.dynamic_pinocchio.humanoid_robot import AbstractHumanoidRobot

    class NonInstanciableRobot(AbstractHumanoidRobot):
        pass

    with pytest.raises(TypeError):
        NonInstanciableRobot("non_instanciable_robot")


def test_build_robot_from_string_gives_the_models_joint_limits(dg, capsys):
    from dynamic_graph.sot.dynamic_pinocchio import DynamicPinocchio

    robot = _robot_class()("test_build_robot_from_string", urdfString=_talos_urdf().read_text())
    assert robot.pinocchioModel.nv == 38  # the full Talos without its 12 mimic joints
    robot.dynamic = DynamicPinocchio("talos_dynamic")
    robot.dynamic.setModel(robot.pinocchioModel)
    robot.dynamic.setData(robot.pinocchioData)
    robot.dynamic.add_signals()
    robot.dynamic.lowerJl.recompute(0)
    loc = np.array(robot.dynamic.lowerJl.value)
    pin_lower = np.array(robot.pinocchioModel.lowerPositionLimit[1:])
    # sotshell runs the session's Talos (talos_reduced): the joints' limits are that model's, which differ a
    # little from talos_full_v2's (said in a note); the free-flyer's are -inf where Pinocchio says -max double
    from sotshell.robots.model import load_robot

    own = load_robot("talos").model
    assert (loc[6:] == own.lowerPositionLimit[7:]).all()
    assert np.abs(loc[6:] - pin_lower[6:]).max() < 0.27
    assert np.isneginf(loc[:6]).all()
    assert "its joint limits differ from the model given for 21 joints" in capsys.readouterr().out


def test_build_robot_from_a_ros_package_path(dg, capsys):
    robot = _robot_class()("test_build_robot_from_urdf",
                           urdfFile="package://talos_description/robots/talos_full_v2.urdf")
    assert robot.pinocchioModel.nv == 38
    assert robot.rootJointType == "freeflyer"


# -- the API: signals ---------------------------------------------------------------------------------
def test_signals_are_attributes_with_value_time_recompute_and_names(dg):
    from dynamic_graph.sot.core import VectorConstant
    from dynamic_graph.sot.core.math_small_entities import Add_of_vector

    a = VectorConstant("a")
    a.sout.value = (1.0, 2.0, 3.0)  # a tuple
    b = VectorConstant("b")
    b.sout.value = np.array([10.0, 20.0, 30.0])  # numpy
    add = Add_of_vector("add")
    dg.plug(a.sout, add.sin1)
    dg.plug(b.sout, add.sin2)
    assert add.sout.time == -1
    add.sout.recompute(0)
    assert add.sout.time == 0
    np.testing.assert_array_equal(add.sout.value, [11.0, 22.0, 33.0])
    got = add.sout.value
    got[0] = 99.0  # the caller's copy
    assert add.sout.value[0] == 11.0
    assert add.sout.name == "Add<vector>(add)::output(vector)::out"  # (sout: the same signal)
    assert add.sin1.name == "Add<vector>(add)::input(vector)::in1"
    assert add.name == "add" and add.className == "Add<vector>"
    assert add.hasSignal("sin1") and not add.hasSignal("nothing")
    assert add.sin1.isPlugged()
    add.sin1.unplug()
    assert not add.sin1.isPlugged()
    add.sin1.value = [1.0, 1.0, 1.0]
    np.testing.assert_array_equal(add.sout.value, [11.0, 21.0, 31.0])
    assert add.signal("in1") == add.sin1  # the two spellings of one signal
    with pytest.raises(SotError):
        add.sout.time = 7
    assert add.sout.time == 0


def test_a_wrong_value_is_a_located_error_and_changes_nothing(dg):
    from dynamic_graph.sot.core import VectorConstant

    a = VectorConstant("a")
    a.sout.value = (1.0, 2.0)
    with pytest.raises(SotError) as e:
        a.sout.value = ((1.0, 2.0), (3.0, 4.0))  # a-matrix-into-a-vector
    assert e.value.loc.filename == HERE and e.value.loc.line == _line_of("# a-matrix-into-a-vector")
    assert "vector" in e.value.message
    np.testing.assert_array_equal(a.sout.value, [1.0, 2.0])


# -- the API: commands with the originals' conventions ----------------------------------------------------
def _reach_graph():
    from dynamic_graph import plug
    from dynamic_graph.sot.core import SOT, FeaturePoint6d, GainAdaptive, RobotSimu, Task
    from dynamic_graph.sot.dynamic_pinocchio import DynamicPinocchio

    robot = RobotSimu("robot")
    dyn = DynamicPinocchio("dyn")
    plug(robot.state, dyn.position)
    dyn.createOpPoint("rh", "right_hand")
    feature = FeaturePoint6d("featureRh")
    desired = FeaturePoint6d("featureRhDes")
    plug(dyn.rh, feature.position)
    plug(dyn.Jrh, feature.Jq)
    feature.setReference(desired.name)
    feature.frame("desired")
    task = Task("taskRh")
    task.add(feature.name)
    gain = GainAdaptive("gainRh")
    gain.setConstant(5)
    plug(task.error, gain.error)
    plug(gain.gain, task.controlGain)
    sot = SOT("sot")
    sot.setSize(dyn.getDimension())
    sot.push(task.name)
    plug(sot.control, robot.control)
    return robot, dyn, feature, desired, task, gain, sot


def test_commands_are_methods_with_the_originals_arguments(dg):
    robot, dyn, feature, desired, task, gain, sot = _reach_graph()
    assert dyn.getDimension() == 38
    assert feature.frame() == "desired"
    feature.keep()  # the desired pose is the current one
    np.testing.assert_array_equal(desired.position.value, dyn.rh.value)
    target = dyn.rh.value
    target[:3, 3] += (0.05, -0.05, 0.05)
    desired.position.value = target
    for _ in range(400):
        robot.increment(0.005)
    np.testing.assert_allclose(dyn.rh.value[:3, 3], target[:3, 3], atol=1e-5)  # e^(-5·2 s) of 8.7 cm
    assert robot.state.time == 400 and sot.control.time == 400
    gain.set(0.1, 0.1, 125e3)
    gain.setByPoint(4.9, 0.9, 0.01, 0.9)
    task.error.recompute(robot.state.time)
    # gain(e) = 4·exp(−b‖e‖) + 0.9 with b = −ln(0.9)/0.01: at ‖e‖ = 0.01 it is 4·0.9 + 0.9
    e = float(np.linalg.norm(task.error.value))
    np.testing.assert_allclose(gain.gain.value, 4.0 * 0.9 ** (e / 0.01) + 0.9, rtol=1e-12)
    assert "push" in sot.commands() and "push TASK" in sot.help("push")


def test_an_entity_made_again_by_name_is_the_same_one(dg):
    from dynamic_graph.sot.core import Task

    a = Task("t")
    b = Task("t")
    assert a == b and a.sot is b.sot


def test_a_wrong_command_argument_is_located_at_the_python_line(dg):
    robot, dyn, feature, desired, task, gain, sot = _reach_graph()
    with pytest.raises(SotError) as e:
        sot.push("noSuchTask")  # push-unknown
    assert e.value.loc.filename == HERE and e.value.loc.line == _line_of("# push-unknown")
    assert "noSuchTask" in e.value.message
    assert "sot.push" in e.value.format()  # the source line, with a caret
    with pytest.raises(SotError) as e:
        feature.frame("sideways")
    assert "desired or current" in e.value.message
    with pytest.raises(SotError) as e:
        gain.set(1.0, 2.0)
    assert "missing TAN0" in e.value.message
    with pytest.raises(AttributeError) as a:
        sot.pusch(task.name)
    assert "did you mean 'push'" in str(a.value)


def test_a_class_sotshell_lacks_is_an_import_error_with_the_closest_name(dg):
    with pytest.raises(ImportError) as e:
        from dynamic_graph.sot.core import FeaturePoint6dd  # noqa: F401
    assert "did you mean 'FeaturePoint6d'" in str(e.value)


def test_flags_read_a_string_as_sot_core_does_its_first_character_row_0(dg):
    from dynamic_graph.sot.core import Flags

    f = Flags("110")
    assert [f(i) for i in range(4)] == [True, True, False, False]
    assert [Flags([False, True])(i) for i in range(2)] == [False, True]
    robot, dyn, feature, *_ = _reach_graph()
    feature.keep()
    feature.selec.value = "111000"  # the translation's rows, 0 to 2
    feature.error.recompute(0)
    assert feature.error.value.shape == (3,)
    it = dg.session()
    assert it.execute("featureRh.selec").strip() == "111"  # the .sot language's own reading: rows 0 to 2


def test_a_graph_from_sot_lines_is_reachable_from_python(dg):
    it = dg.session()
    it.execute("new VectorConstant v\nv.set [2](4,5)")
    v = dg.wrap(it.pool.get("v"))
    np.testing.assert_array_equal(v.sout.value, [4.0, 5.0])


def test_the_hook_serves_only_while_installed(dg):
    import dynamic_graph

    assert dynamic_graph.__name__ == "sotshell.dynamic_graph"
    dg.uninstall()
    assert "dynamic_graph" not in sys.modules
    spec = importlib.util.find_spec("dynamic_graph")
    assert spec is None or "sotshell" not in str(spec.origin)
    dg.install()
    from dynamic_graph import plug

    assert plug is dg.plug


def test_the_mujoco_device_is_chosen_by_configure(dg):
    dg.configure(device="mujoco")
    from dynamic_graph.sot.core import RobotSimu

    robot = RobotSimu("robot")
    assert robot.className == "Device"
    assert robot.getTimeStep() == pytest.approx(0.005)


def test_a_tracer_records_what_a_device_refreshes_after_each_tick(dg, tmp_path, capsys):
    from dynamic_graph.tracer_real_time import TracerRealTime

    robot, dyn, feature, desired, task, gain, sot = _reach_graph()
    feature.keep()
    trace = TracerRealTime("trace")
    trace.setBufferSize(2**20)
    trace.open(str(tmp_path), "dg_", ".dat")
    trace.add("dyn.com", "com")
    robot.after.addDownsampledSignal("trace.triger", 100)  # downsampled-signal
    trace.start()
    for _ in range(5):
        robot.increment(0.005)
    trace.dump()
    trace.stop()
    trace.close()
    rows = (tmp_path / "dg_com.dat").read_text().split("\n")
    assert [int(r.split()[0]) for r in rows if r] == [1, 2, 3, 4, 5]
    assert f"{HERE}:{_line_of('# downsampled-signal')}" in capsys.readouterr().out  # the note, at its line


def test_feature_position_and_a_relative_task_hold_what_they_keep(dg):
    from dynamic_graph import plug
    from dynamic_graph.sot.core import SOT, RobotSimu, Task
    from dynamic_graph.sot.core.feature_position import FeaturePosition
    from dynamic_graph.sot.core.meta_tasks_kine_relative import MetaTaskKine6dRel, gotoNdRel
    from dynamic_graph.sot.dynamic_pinocchio import DynamicPinocchio

    robot = RobotSimu("robot")
    dyn = DynamicPinocchio("dyn")
    plug(robot.state, dyn.position)
    dyn.createOpPoint("lf", "left_foot")
    feet = FeaturePosition("featureLf", dyn.lf, dyn.Jlf, dyn.lf.value)
    assert feet.getFrame() == "current" and set(feet.signalMap) == {"position", "reference", "Jq", "error", "selec"}
    feet.error.recompute(0)
    assert np.abs(feet.error.value).max() < 1e-12
    taskFeet = Task("taskLf")
    taskFeet.add(feet.name)
    rel = MetaTaskKine6dRel("hands", dyn, "rh", "lh", "right_hand", "left_hand")
    rel.keep()
    rel.feature.error.recompute(0)
    assert np.abs(rel.feature.error.value).max() < 1e-12  # kept: the relative pose is its own target
    # the right hand 5 cm further along the world's y from the left one than now, the rest as it is
    rh, lh = dyn.rh.value, dyn.lh.value
    target = rh.copy()
    target[1, 3] -= 0.05
    gotoNdRel(rel, target, lh, "111", 10)
    sot = SOT("sot")
    sot.push(taskFeet.name)
    sot.push(rel.task.name)
    plug(sot.control, robot.control)
    robot.play(600)
    # the right hand's position in the left hand's frame is the target's in the left hand's frame of then
    relative = np.linalg.inv(dyn.lh.value) @ dyn.rh.value
    wanted = np.linalg.inv(lh) @ target
    np.testing.assert_allclose(relative[:3, 3], wanted[:3, 3], atol=1e-4)
    assert np.linalg.norm(relative[:3, 3] - (np.linalg.inv(lh) @ rh)[:3, 3]) > 0.04  # it moved there


def test_sot_dyninv_classes_and_what_kinesimple_writes_of_them(dg, tmp_path):
    """sot-dyninv's classes from `dynamic_graph.sot.dyninv`, and three things its kinesimple.py writes: a
    `selec` signal that is also a command of sotshell's (the signal as the attribute, the command when
    called), an entity signal set by the entity's name (`feature.sdes.value = 'featureComDes'`), and a
    TracerRealTime's `dump` (its buffers written)."""
    from dynamic_graph.sot.core import FeatureGeneric
    from dynamic_graph.sot.dyninv import SolverKine, TaskInequality, TaskJointLimits
    from dynamic_graph.tracer_real_time import TracerRealTime

    ti, jl = TaskInequality("ti"), TaskJointLimits("jl")
    ti.selec.value = "110"  # sot-core 4's reading: rows 0 and 1
    sel = dg.session().pool.get("ti").selec.value
    assert [sel(i) for i in range(3)] == [True, True, False]
    jl.selec.value = "0000001100"
    assert [i for i in range(10) if jl.selec.value(i)] == [6, 7]
    assert callable(jl.selec) and jl.selec.command.__name__ == "selec"  # (sotshell's command, when called)
    assert SolverKine("solver").className == "SolverKine"
    f, des = FeatureGeneric("f"), FeatureGeneric("fdes")
    f.sdes.value = "fdes"
    assert dg.session().pool.get("f").sdes.value is dg.session().pool.get("fdes")
    with pytest.raises(SotError, match="entity 'nothing' does not exist"):
        f.sdes.value = "nothing"
    des.errorIN.value = (1.0, 2.0)
    tr = TracerRealTime("tr")
    tr.open(str(tmp_path) + "/", "t_", ".dat")
    tr.add("fdes.errorIN", "e")
    tr.start()
    dg.session().execute("tr.record")
    assert (tmp_path / "t_e.dat").read_text() == ""  # in memory until dumped
    tr.dump()
    assert [float(x) for x in (tmp_path / "t_e.dat").read_text().split()] == [0.0, 1.0, 2.0]
