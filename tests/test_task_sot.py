"""Task, GainAdaptive and SOT: stacking (eq. 10), the control law (eq. 8-9), strict priorities, convergence,
and the singular cases, on the real Talos model with RobotSimu."""

import math

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from sotshell.control.solver import solve_hierarchy

ROBOT = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lf left_foot
dyn.createOpPoint rf right_foot
dyn.createOpPoint lh left_hand
dyn.createOpPoint rh right_hand
"""

FEET = """
new FeaturePoint6d featureLf
plug dyn.lf featureLf.position
plug dyn.Jlf featureLf.Jq
new FeaturePoint6d featureLfDes
featureLf.initSdes featureLfDes
new FeaturePoint6d featureRf
plug dyn.rf featureRf.position
plug dyn.Jrf featureRf.Jq
new FeaturePoint6d featureRfDes
featureRf.initSdes featureRfDes
new Task taskFeet
taskFeet.add featureLf
taskFeet.add featureRf
set taskFeet.controlGain 100
"""

COM = """
new FeatureGeneric featureCom
plug dyn.com featureCom.errorIN
plug dyn.Jcom featureCom.jacobianIN
new FeatureGeneric featureComDes
set featureComDes.errorIN [3](0.02,0.01,0.85)
set featureCom.sdes featureComDes
new Task taskCom
taskCom.add featureCom
"""

HANDS = """
new FeaturePoint6d featureLH
plug dyn.lh featureLH.position
plug dyn.Jlh featureLH.Jq
set featureLH.reference [4,4]((1,0,0,0.35),(0,1,0,0.3),(0,0,1,0.95),(0,0,0,1))
set featureLH.selec 000111
new Task taskLH
taskLH.add featureLH
new FeaturePoint6d featureRH
plug dyn.rh featureRH.position
plug dyn.Jrh featureRH.Jq
set featureRH.reference [4,4]((1,0,0,0.3),(0,1,0,-0.3),(0,0,1,1.1),(0,0,0,1))
new Task taskRH
taskRH.add featureRH
new FeaturePosture featurePosture
plug OpenHRP.state featurePosture.state
copy OpenHRP.state featurePosture.posture
new Task taskPosture
taskPosture.add featurePosture
"""


@pytest.fixture
def it():
    it = Interpreter(robot="talos")
    it.execute(ROBOT + FEET + COM + HANDS + "new SOT sot\nplug sot.control OpenHRP.control")
    return it


def control(it):
    return it.value("sot.control")


# -- Task ------------------------------------------------------------------------------------------------

def test_task_stacks_its_features(it):
    it.execute("set featureLfDes.position [4,4]((1,0,0,0),(0,1,0,0.1),(0,0,1,0.02),(0,0,0,1))")
    e1, e2 = it.value("featureLf.error"), it.value("featureRf.error")
    J1, J2 = it.value("featureLf.jacobian"), it.value("featureRf.jacobian")
    np.testing.assert_allclose(it.value("taskFeet.error"), np.concatenate([e1, e2]))
    np.testing.assert_allclose(it.value("taskFeet.jacobian"), np.vstack([J1, J2]))
    np.testing.assert_allclose(it.value("taskFeet.task"), -100 * np.concatenate([e1, e2]))
    assert it.value("taskFeet.dim") == 12
    # controlSelec selects joints (columns, applied by the stack), not rows: the task's outputs stay whole
    it.execute("taskFeet.unselec :\ntaskFeet.selec 0:2 6:8")
    assert it.value("taskFeet.controlSelec").indices(38).tolist() == [0, 1, 2, 6, 7, 8]
    np.testing.assert_allclose(it.value("taskFeet.error"), np.concatenate([e1, e2]))
    assert it.value("taskFeet.dim") == 12
    it.execute("taskFeet.unselec 1")
    assert it.value("taskFeet.controlSelec").indices(38).tolist() == [0, 2, 6, 7, 8]
    it.execute("taskFeet.unselec")
    assert it.value("taskFeet.controlSelec").indices(38).tolist() == list(range(38))
    out = it.execute("taskFeet.print")
    assert "featureLf (FeaturePoint6d)" in out and "controlGain = 100" in out


def test_task_feed_forward(it):
    it.execute("set featureComDes.errordotIN [3](0.1,0,-0.2)")
    e = it.value("taskCom.error")
    np.testing.assert_allclose(it.value("taskCom.errorTimeDerivative"), [-0.1, 0, 0.2])
    np.testing.assert_allclose(it.value("taskCom.task"), -e + [0.1, 0, -0.2])
    it.execute("unplug featureComDes.errordotIN")
    np.testing.assert_allclose(it.value("taskCom.task"), -e)


def test_task_commands_check_their_arguments(it):
    with pytest.raises(SotError, match="already has the feature featureLf"):
        it.execute("taskFeet.add featureLf")
    with pytest.raises(SotError, match="is a Task, but a feature is expected"):
        it.execute("taskFeet.add taskCom")
    with pytest.raises(SotError, match="has no feature featureCom"):
        it.execute("taskFeet.remove featureCom")
    it.execute("taskFeet.remove featureRf")
    assert it.value("taskFeet.dim") == 6
    it.execute("taskFeet.clear")
    assert it.value("taskFeet.dim") == 0
    it.execute("taskCom.addFeature featureLH")
    assert it.value("taskCom.dim") == 6


def test_task_features_of_different_widths_and_sizes(it):
    """A task's stacked buffers follow its features' sizes; jacobians of different widths are refused."""
    it.execute("""
new FeatureGeneric fa
set fa.errorIN [2](1,2)
set fa.jacobianIN [2,3]((1,0,0),(0,1,0))
new FeatureGeneric fb
set fb.errorIN [1](3)
set fb.jacobianIN [1,3]((0,0,1))
new Task t
t.add fa
t.add fb
""")
    np.testing.assert_allclose(it.value("t.task"), [-1, -2, -3])
    np.testing.assert_allclose(it.value("t.jacobian"), np.eye(3))
    it.execute("set fb.errorIN [2](3,4)\nset fb.jacobianIN [2,3]((0,0,1),(1,1,1))")  # sizes change
    np.testing.assert_allclose(it.value("t.task"), [-1, -2, -3, -4])
    assert it.value("t.jacobian").shape == (4, 3)
    it.execute("set fb.jacobianIN [2,2]((0,1),(1,1))")
    with pytest.raises(SotError, match="different widths: fa 3 columns, fb 2"):
        it.value("t.jacobian")


def test_sot_names_the_task_of_a_wrong_size(it):
    """A task whose jacobian does not fit the stack stops the control with a message naming it; the robot's
    time and state stay as they were."""
    it.execute("""
sot.push taskFeet
new FeatureGeneric fw
set fw.errorIN [1](1)
set fw.jacobianIN [1,3]((1,0,0))
new Task taskWide
taskWide.add fw
sot.push taskWide
""")
    state = it.value("OpenHRP.state").copy()
    with pytest.raises(SotError, match="task taskWide has a jacobian of 3 columns but the stack has 38 degrees"):
        it.execute("OpenHRP.inc")
    np.testing.assert_array_equal(it.value("OpenHRP.state"), state)
    it.execute("sot.rm taskWide\nsot.nbJoints 37")
    with pytest.raises(SotError, match=r"task taskFeet has a jacobian of 38 columns .* 37 degrees of freedom "
                                       r"\(nbJoints\)"):
        it.value("sot.control")


def test_gain_adaptive(it):
    it.execute("""
new GainAdaptive gain
gain.set 4 1 10
plug taskCom.error gain.error
plug gain.gain taskCom.controlGain
""")
    n = np.linalg.norm(it.value("taskCom.error"))
    a, b, c = 3.0, 10 / 3.0, 1.0
    g = a * math.exp(-b * n) + c
    assert it.value("gain.gain") == pytest.approx(g)
    np.testing.assert_allclose(it.value("taskCom.task"), -g * it.value("taskCom.error"))
    it.execute("gain.setConstant 2.5\nunplug gain.error")
    assert it.value("gain.gain") == 2.5
    with pytest.raises(SotError, match="sign"):
        it.execute("gain.set 4 1 -3")


# -- SOT: the control law --------------------------------------------------------------------------------

def test_sot_control_is_the_prioritised_solve(it):
    it.execute("sot.push taskFeet\nsot.push taskCom\nsot.push taskLH\nsot.push taskPosture")
    levels = [(it.value(f"{t}.jacobian"), it.value(f"{t}.task")) for t in
              ("taskFeet", "taskCom", "taskLH", "taskPosture")]
    np.testing.assert_allclose(control(it), solve_hierarchy(levels, 38, 1e-6), atol=1e-12)
    out = it.execute("sot.display")
    assert "1. taskFeet" in out and "4. taskPosture" in out


def _reference_control(it, tasks, damping=1e-6):
    """eq. 8 from the tasks' own `jacobian` and `task` outputs, each jacobian's unselected joints zeroed."""
    levels = []
    for t in tasks:
        J = it.value(f"{t}.jacobian")
        if J.shape[0]:
            mask = np.zeros(J.shape[1])
            mask[it.value(f"{t}.controlSelec").indices(J.shape[1])] = 1.0
            levels.append((J * mask, it.value(f"{t}.task")))
    return solve_hierarchy(levels, 38, damping)


def test_every_task_writes_its_rows_and_the_stack_follows_every_change(it):
    """The stack asks every task for its rows (`write_rows`): through every change (features, joint
    selection, feed-forward, a gain that moves, a constant output, a feature destroyed) the control is that
    of the tasks' own outputs, at the next tick."""
    it.execute("sot.push taskFeet\nsot.push taskCom\nsot.push taskLH\nsot.push taskPosture")
    sot = it.pool.entities["sot"]
    tasks = ["taskFeet", "taskCom", "taskLH", "taskPosture"]

    def check():
        it.execute("OpenHRP.inc")
        qd = control(it).copy()
        np.testing.assert_allclose(qd, _reference_control(it, tasks), atol=1e-12)

    check()
    it.execute("taskCom.add featureRH")  # a feature more, while stacked
    check()
    it.execute("taskCom.remove featureRH")
    check()
    it.execute("taskLH.unselec :\ntaskLH.selec 20:30")  # the arm's joints only
    check()
    it.execute("taskLH.unselec")
    check()
    it.execute("set featureComDes.errordotIN [3](0.01,0,0)")  # a feed-forward
    check()
    it.execute("unplug featureComDes.errordotIN")
    check()
    it.execute("new GainAdaptive gain\ngain.set 40 5 10\nplug taskCom.error gain.error\n"
               "plug gain.gain taskCom.controlGain")  # a gain that moves: pulled every tick
    check()
    J = it.value("taskPosture.jacobian")
    it.execute("set taskPosture.jacobian " + _matrix_literal(0.5 * J))  # a constant output
    check()
    it.execute("destroy featureLH")  # its task has no feature left: zero rows
    check()
    assert sot.solver.path == "fast"


def test_controlSelec_selects_joints_as_sot_core_does():
    """A task with `controlSelec` = joints 0-2 moves only those: q̇ = (J S)⁺ ė with S zeroing the other
    columns (sot-core's SOT), the task's own error and jacobian whole."""
    it = Interpreter()
    J = np.array([[1.0, 0.2, 0.3, 0.5, -0.1, 0.7], [0.0, 1.1, -0.4, 0.2, 0.9, 0.1], [0.3, 0.0, 0.8, -0.6, 0.4, 1.2]])
    e = np.array([0.5, -0.2, 0.3])
    it.execute(f"new FeatureGeneric f\nset f.errorIN [3]({e[0]},{e[1]},{e[2]})\n"
               f"set f.jacobianIN {_matrix_literal(J)}\nnew Task t\nt.add f\nset t.controlGain 2\n"
               "set t.controlSelec 000111\nnew SOT sot\nsot.nbJoints 6\nsot.push t")
    qd = it.value("sot.control")
    expect = np.zeros(6)
    expect[:3] = np.linalg.solve(J[:, :3], -2 * e)
    np.testing.assert_allclose(qd, expect, atol=1e-9)
    assert it.value("t.jacobian").shape == (3, 6) and it.value("t.dim") == 3
    it.execute("t.unselec :\nt.selec 3:")  # ':' every joint; 'a:' a and after
    qd = it.value("sot.control")
    assert np.all(qd[:3] == 0) and np.linalg.norm(J[:, 3:] @ qd[3:] + 2 * e) < 1e-9


def _matrix_literal(m):
    rows = ",".join("(" + ",".join(repr(float(x)) for x in row) + ")" for row in m)
    return f"[{m.shape[0]},{m.shape[1]}]({rows})"


def test_priority_is_strict(it):
    """J_j q̇ of a higher task does not change when lower ones are added, removed or reordered."""
    it.execute("set sot.damping 1e-12\nsot.push taskFeet\nsot.push taskCom")
    J_feet, J_com = it.value("taskFeet.jacobian"), it.value("taskCom.jacobian")
    ref_feet = J_feet @ control(it)
    ref_com = J_com @ control(it)
    for script in ("sot.push taskLH", "sot.push taskRH", "sot.push taskPosture", "sot.down taskLH",
                   "sot.up taskPosture", "sot.rm taskRH", "sot.pop"):
        it.execute(script)
        qd = control(it)
        np.testing.assert_allclose(J_feet @ qd, ref_feet, atol=1e-8)
        np.testing.assert_allclose(J_com @ qd, ref_com, atol=1e-8)
    # and the top task is realised exactly (it is feasible)
    np.testing.assert_allclose(ref_feet, it.value("taskFeet.task"), atol=1e-8)


def test_stack_change_takes_effect_at_the_next_tick(it):
    it.execute("sot.push taskFeet\nOpenHRP.inc")
    t = it.pool.time
    sot = it.pool.entities["sot"]
    before = sot.control(t).copy()
    it.execute("sot.push taskCom")
    np.testing.assert_array_equal(sot.control(t), before)  # the cached value of this tick
    it.execute("OpenHRP.inc")
    assert not np.allclose(sot.control(it.pool.time), before)


def test_convergence_is_exponential(it):
    """A feasible task with gain λ decays as e^{−λt}: 2 s of RobotSimu ticks, within 5 %."""
    it.execute("set taskCom.controlGain 2\nsot.push taskFeet\nsot.push taskCom")
    e0 = it.value("taskCom.error")
    samples = []
    for _ in range(4):
        it.execute("OpenHRP.play 100")
        samples.append((it.pool.time * 0.005, it.value("taskCom.error")))
    for t, e in samples:
        expected = e0 * math.exp(-2 * t)
        assert np.linalg.norm(e - expected) <= 0.05 * np.linalg.norm(expected), (t, e, expected)
    assert np.abs(it.value("featureLf.error")).max() < 1e-5


def test_sot_commands(it):
    with pytest.raises(SotError, match="empty: nothing to pop"):
        it.execute("sot.pop")
    it.execute("sot.push taskFeet\nsot.push taskCom\nsot.push taskLH")
    out = it.execute("sot.push taskCom", "p.sot")  # (sot-core pushed it again at the bottom: a note, the stack kept)
    assert out.startswith("p.sot:1:1: note: task taskCom is already in the stack sot (level 2 of 3): kept there")
    assert [t.name for t in it.pool.entities["sot"].stack] == ["taskFeet", "taskCom", "taskLH"]
    with pytest.raises(SotError, match="not in the stack"):
        it.execute("sot.rm taskRH")
    with pytest.raises(SotError, match="is a FeatureGeneric, but a task"):
        it.execute("sot.push featureCom")
    it.execute("sot.up taskLH")
    assert [t.name for t in it.pool.entities["sot"].stack] == ["taskFeet", "taskLH", "taskCom"]
    it.execute("sot.down taskFeet\nsot.up taskFeet\nsot.up taskFeet")
    assert [t.name for t in it.pool.entities["sot"].stack] == ["taskFeet", "taskLH", "taskCom"]
    it.execute("sot.rm taskLH")
    assert [t.name for t in it.pool.entities["sot"].stack] == ["taskFeet", "taskCom"]
    it.execute("destroy taskCom")
    assert [t.name for t in it.pool.entities["sot"].stack] == ["taskFeet"]
    it.execute("sot.clear")
    assert it.execute("sot.display") == "sot: empty stack"
    assert set(it.execute("Pool.listTask").split()) == {"taskFeet", "taskLH", "taskRH", "taskPosture"}


def test_constraint(it):
    """A constraint keeps J q̇ = 0 for its Jacobian whatever the tasks ask."""
    it.execute("sot.addConstraint taskFeet\nsot.push taskCom\nsot.push taskLH")
    qd = control(it)
    np.testing.assert_allclose(it.value("taskFeet.jacobian") @ qd, 0, atol=1e-9)
    assert np.linalg.norm(qd) > 1e-3
    it.execute("sot.clearConstraint")
    assert np.abs(it.value("taskFeet.jacobian") @ control(it)).max() > 1e-6


# -- singular and degenerate cases -----------------------------------------------------------------------

def test_empty_stack_gives_zero_of_the_right_size(it):
    qd = control(it)
    assert qd.shape == (38,) and not qd.any()
    it2 = Interpreter(robot="talos")
    it2.execute("new SOT sot\nsot.nbJoints 12")
    np.testing.assert_array_equal(it2.value("sot.control"), np.zeros(12))
    it2.execute("new VectorConstant s\ns.resize 7\nnew SOT sot2\nplug s.out sot2.state")
    np.testing.assert_array_equal(it2.value("sot2.control"), np.zeros(7))
    with pytest.raises(SotError, match="expected an integer >= 1"):
        it2.execute("sot.nbJoints 0")


def test_zero_row_task_is_ignored(it):
    it.execute("set featureCom.selec 0\nsot.push taskFeet\nsot.push taskCom\nsot.push taskLH")
    assert it.value("taskCom.dim") == 0
    qd = control(it)
    assert np.all(np.isfinite(qd))
    it.execute("sot.rm taskCom")
    np.testing.assert_allclose(control(it), qd, atol=1e-12)


def test_conflicting_tasks_stay_finite_and_the_top_one_wins(it):
    it.execute("""
new FeatureGeneric featureCom2
plug dyn.com featureCom2.errorIN
plug dyn.Jcom featureCom2.jacobianIN
new FeatureGeneric featureCom2Des
set featureCom2Des.errorIN [3](-0.3,0.2,0.5)
set featureCom2.sdes featureCom2Des
new Task taskCom2
taskCom2.add featureCom2
set sot.damping 1e-12
sot.push taskCom
sot.push taskCom2
""")
    qd = control(it)
    assert np.all(np.isfinite(qd))
    np.testing.assert_allclose(it.value("taskCom.jacobian") @ qd, it.value("taskCom.task"), atol=1e-8)
    # the same two tasks in one level (an over-determined, inconsistent system): a least-squares compromise
    it.execute("sot.clear\ntaskCom.add featureCom2\nsot.push taskCom")
    assert np.all(np.isfinite(control(it)))


@pytest.mark.parametrize("damping", ["0", "1e-6", "0.05"])
def test_stretched_arm_asked_further_stays_finite(it, damping):
    """The hand asked 2.5 m away: the body stretches to a singular posture; q̇ stays finite at every tick
    (and, with a realistic damping, bounded, the feet held)."""
    it.execute(f"""
set featureLH.reference [4,4]((1,0,0,2.5),(0,1,0,1.5),(0,0,1,1.0),(0,0,0,1))
set taskLH.controlGain 5
set sot.damping {damping}
sot.push taskFeet
sot.push taskLH
""")
    peak, feet = 0.0, 0.0
    for _ in range(40):
        it.execute("OpenHRP.play 10")
        qd = control(it)
        assert np.all(np.isfinite(qd)) and np.all(np.isfinite(it.value("OpenHRP.state")))
        peak = max(peak, np.abs(qd).max())
        feet = max(feet, np.abs(it.value("featureLf.error")).max())
    hand = it.value("dyn.lh")[:3, 3]
    assert np.linalg.norm(hand - [2.5, 1.5, 1.0]) > 0.8  # out of reach: it cannot get there
    if damping == "0.05":
        assert peak < 100 and feet < 0.02


def test_bad_sizes_are_reported_with_the_task(it):
    it.execute("""
new FeatureGeneric fbad
set fbad.errorIN [2](1,1)
set fbad.jacobianIN [2,5]((1,0,0,0,0),(0,1,0,0,0))
new Task taskBad
taskBad.add fbad
sot.push taskFeet
sot.push taskBad
""")
    with pytest.raises(SotError, match="task taskBad has a jacobian of 5 columns"):
        control(it)


def test_writegraph_shows_the_stack(it, tmp_path):
    it.execute("sot.push taskFeet\nsot.push taskCom")
    path = tmp_path / "g.dot"
    it.execute(f"writegraph {path}")
    dot = path.read_text()
    assert '"cluster_sot0"' in dot and 'label="sot (stack)"' in dot
    assert '"featureCom" -> "taskCom" [style=dashed' in dot
    assert '"featureComDes" -> "featureCom"' in dot
    assert '"sot" -> "OpenHRP" [label="control -> control"]' in dot


def test_q0_is_the_starting_velocity(it):
    q0 = np.linspace(-0.1, 0.1, 38)
    it.pool.signal("sot.q0").set_value(q0, 0)
    np.testing.assert_allclose(control(it), q0)  # an empty stack: q̇ = q0
    it.execute("set sot.damping 1e-12\nsot.push taskCom")
    qd = control(it)
    np.testing.assert_allclose(it.value("taskCom.jacobian") @ qd, it.value("taskCom.task"), atol=1e-9)
    J = it.value("taskCom.jacobian")
    # the part of q0 in the null space of the task is kept
    null = np.eye(38) - np.linalg.pinv(J) @ J
    np.testing.assert_allclose(null @ qd, null @ q0, atol=1e-9)
    with pytest.raises(SotError, match="q0 has size 3"):
        it.execute("set sot.q0 [3](1,2,3)\nsot.control")


def test_benchmark_stack_runs_with_one_kinematics_pass_per_iteration():
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from benchmarks.bench_control import run

    res = run(20, 10)
    assert res["kinematics_passes_per_iteration"] == 1.0
    assert res["median_us"] > 0 and res["tasks"][0].startswith("taskFeet (12 rows)")


def test_a_destroyed_feature_leaves_its_task(it):
    rows = it.value("taskCom.error").shape[0]
    it.execute("new FeatureGeneric extra\nset extra.errorIN [2](1,2)\nset extra.jacobianIN "
               "[2,38](" + ",".join(["(" + ",".join(["0"] * 38) + ")"] * 2) + ")\ntaskCom.add extra")
    assert it.value("taskCom.error").shape[0] == rows + 2
    it.execute("destroy extra")
    assert it.value("taskCom.error").shape[0] == rows
    assert "extra" not in [f.name for f in it.pool.entities["taskCom"].features]


def test_constraint_commands_and_recompute_each_time(it):
    it.execute("sot.addConstraint taskFeet\nsot.push taskCom")
    assert it.execute("sot.printConstraint") == "sot: constraint taskFeet"
    qd = control(it)
    np.testing.assert_allclose(it.value("taskFeet.jacobian") @ qd, 0, atol=1e-9)  # J q̇ = 0
    it.execute("sot.rmConstraint taskFeet")
    assert it.execute("sot.printConstraint") == "sot: no constraint"
    out = it.execute("sot.rmConstraint taskFeet", "c.sot")  # sot-core 2010 ignored it: a note, not a stop
    assert out.startswith("c.sot:1:1: note: taskFeet is not a constraint of sot (none)")
    assert it.execute("sot.recomputeEachTime") == "false"
    it.execute("sot.recomputeEachTime true")
    assert it.pool.signal("sot.control").always
