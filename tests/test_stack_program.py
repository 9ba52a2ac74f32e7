"""The compiled stack (sotshell/control/stack_program.py): once the graph under a SOT holds for a tick, the stack
runs as one program whose control is the general path's to the bit, through every change of the graph, and
whose errors are the general path's."""

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from tests.test_task_sot import COM, FEET, HANDS, ROBOT, _matrix_literal

STACK = "sot.push taskFeet\nsot.push taskCom\nsot.push taskLH\nsot.push taskPosture"


def _twins():
    """Two interpreters with the same graph: `a` compiles its stack (the default), `b` keeps the general path."""
    out = []
    for compiled in ("true", "false"):
        it = Interpreter(robot="talos")
        it.execute(ROBOT + FEET + COM + HANDS + f"new SOT sot\nsot.compile {compiled}\n"
                   "plug sot.control OpenHRP.control\n" + STACK)
        out.append(it)
    return out


def _both(a, b, script: str) -> None:
    a.execute(script)
    b.execute(script)


def _ticks_agree(a, b, n: int = 3, after: str = "") -> None:
    """n ticks of each: the same control and state, bit for bit (the control read after each tick too: a user's
    read, checked against the state the tick published)."""
    for k in range(n):
        _both(a, b, "OpenHRP.inc")
        np.testing.assert_array_equal(a.value("sot.control"), b.value("sot.control"), err_msg=f"{after} ({k})")
    np.testing.assert_array_equal(a.value("OpenHRP.state"), b.value("OpenHRP.state"), err_msg=after)


def _ticks_fail(a, b) -> list[str]:
    """A tick of each that must fail: the two messages."""
    messages = []
    for it in (a, b):
        with pytest.raises(SotError) as err:
            it.execute("OpenHRP.inc")
        messages.append(str(err.value))
    return messages


def test_the_program_gives_the_general_control_through_every_change():
    a, b = _twins()
    sa, sb = a.pool.entities["sot"], b.pool.entities["sot"]
    _ticks_agree(a, b, 4)
    assert sa.program_ticks >= 2 and sb.program_ticks == 0
    changes = [
        "taskCom.add featureRH",  # a feature more while stacked
        "taskCom.remove featureRH",
        "set featureLH.selec 000011",  # a selection that is no block: the feature's outputs are copied
        "set featureLH.selec 111000",  # the rotation block
        "set featureLH.selec 000111",
        "featureLf.frame current",  # the error of the desired pose seen from the current frame
        "featureLf.frame desired",
        "taskLH.unselec :\ntaskLH.selec 20:30",  # joints masked
        "taskLH.unselec",
        "set featureComDes.errordotIN [3](0.01,0,0)",  # a feed-forward: the law's offset
        "unplug featureComDes.errordotIN",
        "set featureComDes.errorIN [3](0.03,0.0,0.84)",  # a reference moved by a set (no rewiring)
        "new GainAdaptive gain\ngain.set 40 5 10\nplug taskCom.error gain.error\nplug gain.gain taskCom.controlGain",
        "set taskCom.damping 0.01",
        "set featurePosture.posture " + "[38](" + ",".join(["0"] * 38) + ")",
        "sot.addConstraint taskRH",  # a constraint above every task
        "sot.rmConstraint taskRH",
        "sot.up taskLH",
        "sot.rm taskCom",
        "destroy featureLH",  # its task has no feature left: zero rows
    ]
    for change in changes:
        before = sa.program_ticks
        _both(a, b, change)
        _ticks_agree(a, b, 4, after=change)
        assert sa.program_ticks > before, f"no tick by the program after: {change}"
    J = b.value("taskPosture.jacobian")
    before = sa.program_ticks
    _both(a, b, "set taskPosture.jacobian " + _matrix_literal(0.5 * J))  # a task read through its outputs
    _ticks_agree(a, b, 4)
    assert sa.program_ticks > before
    assert "ticks computed by it" in a.execute("sot.compile")


def test_a_generic_or_posture_feature_s_chosen_rows_are_written_by_its_kernel():
    """A CoM's x and y (`selec 011`, the 2010 scripts' way) and some joints of a posture: their rows copied by the
    features' kernels (no output pulled), the general path's control to the bit, through a change of the rows."""
    from sotshell.control.features.base import FullRows

    a, b = _twins()
    sa = a.pool.entities["sot"]
    for change in ("set featureCom.selec 011", "set featurePosture.selec 1111111111110000000000", "",
                   "set featureCom.selec 101", "set featurePosture.selec 111"):
        if change:
            _both(a, b, change)
        before = sa.program_ticks
        _ticks_agree(a, b, 4, after=change)
        assert sa.program_ticks > before, change
        kinds = {k.feature.name: type(k) for k in sa._program.kernels}
        assert issubclass(kinds["featureCom"], FullRows) and issubclass(kinds["featurePosture"], FullRows), kinds
    rows = {k.feature.name: k.rows for k in sa._program.kernels}
    assert rows["featureCom"] == 2 and rows["featurePosture"] == 3, rows
    np.testing.assert_array_equal(a.value("featureCom.error"), b.value("featureCom.error"))


def test_the_angular_momentum_s_rows_by_its_kernel_as_it_turns_on_and_off():
    """FeatureAngularMomentum (no row while `active` is 0, as the walk's before its first step): its kernel writes
    A_G's chosen rows while active and none otherwise; each change of `active` makes the program again; the
    general path's control to the bit all along."""
    a, b = _twins()
    _both(a, b, "new FeatureAngularMomentum featureMomentum\nplug dyn.Jmomenta featureMomentum.Jmomenta\n"
                "set featureMomentum.selec 110\nset featureMomentum.active 0\nnew Task taskMomentum\n"
                "taskMomentum.add featureMomentum\nset taskMomentum.controlGain 1\nsot.push taskMomentum")
    sa = a.pool.entities["sot"]
    for active, rows in ((0, 0), (1, 2), (0, 0), (1, 2)):
        _both(a, b, f"set featureMomentum.active {active}")
        before = sa.program_ticks
        _ticks_agree(a, b, 4, after=f"active {active}")
        assert sa.program_ticks > before
        k = next(k for k in sa._program.kernels if k.feature.name == "featureMomentum")
        assert type(k).__name__ == "_MomentumRows" and k.rows == rows, (type(k), k.rows)


def test_the_angular_momentum_s_feed_forward_waits_while_it_has_no_row():
    """A FeatureAngularMomentum given an errordotIN (a momentum to follow, 3 rows) while inactive has no row and no
    ∂e/∂t (stop 46 said "errordotIN has size 3 but the feature has 0 rows" and the tick failed); active, its chosen
    rows follow −errordotIN: the general path's control to the bit, through the toggles, and the rows' momentum
    A_G q̇ the asked one (the task's gain on a zero error: the feed-forward alone)."""
    a, b = _twins()
    _both(a, b, "new FeatureAngularMomentum featureMomentum\nplug dyn.Jmomenta featureMomentum.Jmomenta\n"
                "set featureMomentum.selec 110\nset featureMomentum.active 0\n"
                "set featureMomentum.errordotIN [3](0.0,-0.02,0.03)\nnew Task taskMomentum\n"
                "taskMomentum.add featureMomentum\nset taskMomentum.controlGain 1\nsot.push taskMomentum")
    for active in (0, 1, 0, 1):
        _both(a, b, f"set featureMomentum.active {active}")
        _ticks_agree(a, b, 3, after=f"active {active}")
        assert a.value("featureMomentum.errordot").shape == ((2,) if active else (0,))
    np.testing.assert_allclose(a.value("featureMomentum.errordot"), [-0.02, 0.03])


def test_reads_between_ticks_see_what_the_graph_computes():
    """The program computes no feature output: a read of one (a tracer, `get`) is computed from the same
    inputs, and gives what the general path's tick left."""
    a, b = _twins()
    _ticks_agree(a, b, 5)
    assert a.pool.entities["sot"].program_ticks >= 3
    for sig in ("featureLf.error", "featureLf.jacobian", "featureCom.error", "featureLH.error", "taskFeet.task",
                "taskPosture.error"):
        np.testing.assert_array_equal(a.value(sig), b.value(sig))


def test_an_error_under_the_program_is_the_general_paths_and_the_program_comes_back():
    a, b = _twins()
    sa = a.pool.entities["sot"]
    _ticks_agree(a, b, 4)
    _both(a, b, "unplug featureRH.Jq")  # (featureRH is in no task: add it to one, with a wrong Jacobian)
    _both(a, b, "set featureRH.Jq [2,2]((1,0),(0,1))\ntaskCom.add featureRH")
    messages = _ticks_fail(a, b)
    assert messages[0] == messages[1] and "featureRH.Jq" in messages[0]
    np.testing.assert_array_equal(a.value("OpenHRP.state"), b.value("OpenHRP.state"))
    _both(a, b, "plug dyn.Jrh featureRH.Jq")
    before = sa.program_ticks
    _ticks_agree(a, b, 4)
    assert sa.program_ticks > before
    # a wrong size that a `set` brings (no rewiring): the program's own check hands the tick to the general path
    _both(a, b, "set featureComDes.errorIN [2](0.0,0.8)")
    messages = _ticks_fail(a, b)
    assert messages[0] == messages[1] and "featureComDes.errorIN" in messages[0]


def _benchmark_pair(name: str):
    """A benchmark workload's script (benchmarks/scripts/) twice: compiled (`sotshell`) and on the general path
    (`sotshell-general`), with their SOTs."""
    from benchmarks.engines import load_engine
    from benchmarks.workloads import WORKLOADS, Reference
    from sotshell.robots.model import load_robot

    w = WORKLOADS[name]
    robot = load_robot(w.robot)
    ref = Reference(w, robot)
    a, b = load_engine("sotshell", w, robot, ref), load_engine("sotshell-general", w, robot, ref)
    return a, b, [next(e for e in x.pool.entities.values() if e.class_name == "SOT") for x in (a, b)]


def _steps_agree(a, b, sots, steps: int) -> None:
    """`steps` steps of each engine: the same configuration to the bit, and the first SOT's ticks by its program
    (all but the first few), the second's none."""
    for k in range(steps):
        a.step(k)
        b.step(k)
    np.testing.assert_array_equal(a.current_q(), b.current_q())
    assert sots[0].program_ticks >= steps - 10 and sots[1].program_ticks == 0


def test_the_g1_benchmark_stack_with_its_joint_limit_rows():
    """G1's eight tasks (benchmarks/scripts/g1-8-tasks.sot): joint-limit rows that come and go (a feature
    without a kernel, its outputs copied), pelvis and torso orientation blocks, the hands; 300 ticks compiled
    and not, bit for bit."""
    _steps_agree(*_benchmark_pair("g1-8-tasks"), 300)


def test_a_stack_with_inequalities_compiles_too():
    """talos-limits (benchmarks/scripts/talos-limits.sot): joint position and velocity bounds, the CoM in the
    support polygon, above the feet, a hand out of reach and the posture, solved by the HQP: the program writes the
    bounded tasks' rows and bounds by their own kernels (from their inputs: no output of theirs pulled), the others'
    by their features' kernels; 200 ticks compiled and not, bit for bit."""
    from sotshell.control.row_kernel import BoundKernel

    a, b, sots = _benchmark_pair("talos-limits")
    assert sots[0]._bounded
    _steps_agree(a, b, sots, 200)
    program = sots[0]._program
    kinds = {lv.task.name: type(lv.kernels[0]) for lv in program.levels if lv.bounded}
    assert set(kinds) == {"taskLimits", "taskPolygon"} and all(issubclass(k, BoundKernel) for k in kinds.values())
    deps = {f"{d.entity.name}.{d.name}" for d in sots[0].control.deps}
    assert not deps & {"taskLimits.task", "taskLimits.jacobian", "taskPolygon.task", "taskPolygon.polygon"}


def _bounded_twins():
    """talos-limits' script twice: `a` compiles its stack, `b` keeps the general path."""
    from pathlib import Path

    script = (Path(__file__).parents[1] / "benchmarks" / "scripts" / "talos-limits.sot").read_text()
    out = []
    for compiled in ("true", "false"):
        it = Interpreter(robot="talos")
        it.execute(script + f"\nsot.compile {compiled}\nset refLeftHand.in2 [3](0.9,0.8,0.9)")
        out.append(it)
    return out


def test_the_bounded_tasks_kernels_follow_every_set_and_name_the_general_paths_errors():
    """The joint limits' and the polygon's kernels through the changes a `set` makes without rewiring (fewer joints
    bounded, other velocity limits, a foot lifted from the polygon, another margin, another gain),
    bit for bit with the general path; a wrong dt and a wrong limits' size fail with the general path's messages,
    leave the state as it was, and the program comes back when they are mended."""
    a, b = _bounded_twins()
    sa = a.pool.entities["sot"]
    _ticks_agree(a, b, 4)
    assert sa.program_ticks >= 2
    nv = a.value("OpenHRP.state").size
    vl = f"[{nv}]({','.join(['0.3'] * nv)})"
    for change in ["set taskLimits.selec 11111111111111111111111111111111000000",
                   f"set taskLimits.velocityLimit {vl}",
                   "set taskPolygon.contact [2](1,0)",
                   "set taskPolygon.margin 0.05",
                   "set taskPolygon.contact [2](1,1)",
                   "set taskLimits.controlGain 2"]:
        _both(a, b, change)
        before = sa.program_ticks
        _ticks_agree(a, b, 4, after=change)
        assert sa.program_ticks > before, change
    assert a.pool.entities["taskPolygon"].min_distance == b.pool.entities["taskPolygon"].min_distance
    # the outputs the program no longer pulls, read between ticks: what the general path's tick left
    for sig in ("taskLimits.jacobian", "taskPolygon.jacobian", "taskPolygon.polygon", "taskPolygon.distance"):
        np.testing.assert_array_equal(a.value(sig), b.value(sig), err_msg=sig)
    for name in ("taskLimits", "taskPolygon"):
        ba, bb = (it.pool.entities[name].task.refresh(it.pool.time) for it in (a, b))
        np.testing.assert_array_equal(ba.lo, bb.lo)
        np.testing.assert_array_equal(ba.hi, bb.hi)
    for wrong, mend, named in [("set taskPolygon.dt 0", "set taskPolygon.dt 0.005", "taskPolygon.dt"),
                               ("set taskLimits.dt -1", "set taskLimits.dt 0.005", "taskLimits.dt"),
                               ("unplug taskLimits.referenceSup\nset taskLimits.referenceSup [3](1,2,3)",
                                "plug dyn.upperJl taskLimits.referenceSup", "taskLimits")]:
        state = a.value("OpenHRP.state").copy()
        _both(a, b, wrong)
        messages = _ticks_fail(a, b)
        assert messages[0] == messages[1] and named in messages[0], wrong
        np.testing.assert_array_equal(a.value("OpenHRP.state"), state)
        _both(a, b, mend)
        before = sa.program_ticks
        _ticks_agree(a, b, 4, after=mend)
        assert sa.program_ticks > before, mend


def test_a_plugin_pose_feature_with_its_own_full_error_keeps_it():
    """A subclass of FeaturePoint6d that overrides the feature hooks `full_error` / `full_jacobian` gets no kernel
    (its rows are its own) and its outputs go through its hooks, on every row as before."""
    from sotshell.control.features.point6d import FeaturePoint6d

    class Doubled(FeaturePoint6d):
        class_name = "Doubled"

        def full_error(self, t, des):
            return 2.0 * super().full_error(t, des)

        def full_jacobian(self, t, des):
            return 2.0 * super().full_jacobian(t, des)

    it = Interpreter(robot="talos")
    it.pool.factory.register("Doubled", Doubled)
    reference = "[4,4]((1,0,0,0.3),(0,1,0,0.3),(0,0,1,0.9),(0,0,0,1))"
    it.execute(ROBOT + f"new Doubled featureD\nplug dyn.lh featureD.position\nplug dyn.Jlh featureD.Jq\n"
               f"set featureD.reference {reference}\nnew FeaturePoint6d featureP\nplug dyn.lh featureP.position\n"
               f"plug dyn.Jlh featureP.Jq\nset featureP.reference {reference}")
    f, plain = it.pool.entities["featureD"], it.pool.entities["featureP"]
    assert f.row_kernel(38) is None and plain.row_kernel(38) is not None
    t = it.pool.time
    np.testing.assert_array_equal(f.error(t), 2.0 * plain.error(t))
    np.testing.assert_array_equal(f.jacobian(t), 2.0 * plain.jacobian(t))
