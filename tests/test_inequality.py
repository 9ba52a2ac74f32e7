"""The 2010 tasks with inequalities (TaskInequality, TaskJointLimits, TaskUnilateral), the MultiBound value type,
SolverKine / SOTH and the SOT solving them, on the real Talos model with RobotSimu."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from sotshell.errors import ArgError
from sotshell.graph import types
from sotshell.language.multibound import MultiBounds, format_multibound, parse_multibound

ROBOT = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
dyn.createOpPoint lf left_foot
dyn.createOpPoint rf right_foot
dyn.createOpPoint lh left_hand
"""

LIMITS = """
new TaskJointLimits taskLim
plug dyn.position taskLim.position
plug dyn.lowerJl taskLim.referenceInf
plug dyn.upperJl taskLim.referenceSup
set taskLim.dt 0.005
"""

FEET = """
proc holdFoot pose jacobian feature desired task
-> new FeaturePoint6d feature
-> plug pose feature.position
-> plug jacobian feature.Jq
-> new FeaturePoint6d desired
-> feature.initSdes desired
-> new Task task
-> task.add feature
-> set task.controlGain 200
endproc
holdFoot dyn.lf dyn.Jlf featureLf featureLfDes taskLf
holdFoot dyn.rf dyn.Jrf featureRf featureRfDes taskRf
"""

HAND = """
new FeaturePoint6d featureLH
plug dyn.lh featureLH.position
plug dyn.Jlh featureLH.Jq
set featureLH.selec 000111
new Task taskLH
taskLH.add featureLH
"""

FAR_HAND = HAND + """set taskLH.controlGain 2
set featureLH.reference [4,4]((1,0,0,1.6),(0,1,0,0.9),(0,0,1,1.0),(0,0,0,1))
new FeaturePosture featurePosture
plug OpenHRP.state featurePosture.state
copy OpenHRP.state featurePosture.posture
new Task taskPosture
taskPosture.add featurePosture
set taskPosture.controlGain 0.5
"""


def _it(*parts: str) -> Interpreter:
    it = Interpreter(robot="talos")
    for i, p in enumerate(parts):
        it.execute(p, f"<part{i}>")
    return it


def _now(it: Interpreter, sig: str):
    return it.pool.signal(sig).refresh(it.pool.time)


def _stack(*tasks: str) -> str:
    """The lines that push `tasks` into the stack `sot`, the first on top, and plug its control in."""
    return "".join(f"sot.push {t}\n" for t in tasks) + "plug sot.control OpenHRP.control\n"


# -- MultiBound --------------------------------------------------------------------------------------------
def test_multibound_text_form_round_trip():
    text = "[4](1.2,(3.4,--),(--,5.6),(-7.8,9.1))"
    b = parse_multibound(text)
    assert b.single.tolist() == [True, False, False, False]
    assert b.lo.tolist() == [1.2, 3.4, -math.inf, -7.8]
    assert b.hi.tolist() == [1.2, math.inf, 5.6, 9.1]
    assert format_multibound(b) == text
    assert types.MULTIBOUND.parse(" [1]( ( 0 , 1 ) ) ", None) == MultiBounds(np.zeros(1), np.ones(1))


@pytest.mark.parametrize("bad", ["[2](1)", "[1]((1,0))", "(1,2)", "[1]((1;2))", "[2](1,2,3)", "[1]((a,--))"])
def test_multibound_bad_text(bad):
    with pytest.raises(ArgError):
        parse_multibound(bad)


def test_multibound_from_python_values():
    assert types.MULTIBOUND.check([1.0, 2.0]).single.all()
    b = types.MULTIBOUND.check([[0.0, 1.0], [-np.inf, 2.0]])
    assert b.lo.tolist() == [0.0, -np.inf] and b.hi.tolist() == [1.0, 2.0]


# -- the tasks ---------------------------------------------------------------------------------------------
def test_task_joint_limits_bounds_and_signals():
    it = _it(ROBOT, LIMITS, "set taskLim.controlGain 2\nplug dyn.upperVl taskLim.velocityLimit")
    dyn = it.pool.get("dyn")
    q = _now(it, "dyn.position")
    lo, hi = np.array(dyn.robot.lower_limits_state), np.array(dyn.robot.upper_limits_state)
    b = _now(it, "taskLim.task")
    J = _now(it, "taskLim.jacobian")
    assert _now(it, "taskLim.activeSize") == dyn.nv - 6 == J.shape[0] == b.size  # the free-flyer has no limits
    assert np.array_equal(J[:, 6:], np.eye(dyn.nv - 6)) and not J[:, :6].any()
    k = 1.0 / (0.005 * 2)
    v = np.array(dyn.robot.velocity_limits)[6:]
    want_lo = np.minimum(np.maximum((lo[6:] - q[6:]) * k, -v), np.maximum(np.minimum((hi[6:] - q[6:]) * k, v), 0))
    assert np.allclose(b.lo, want_lo)
    assert np.allclose(b.hi, np.maximum(np.minimum((hi[6:] - q[6:]) * k, v), want_lo))
    npos = _now(it, "taskLim.normalizedPosition")
    assert np.allclose(npos, (q[6:] - lo[6:]) / (hi[6:] - lo[6:]))
    assert np.allclose(_now(it, "dyn.lowerVl"), -_now(it, "dyn.upperVl"))


def test_task_inequality_com_box_like_kinesimple():
    it = _it(ROBOT, """
new FeatureGeneric featureCom
plug dyn.com featureCom.errorIN
plug dyn.Jcom featureCom.jacobianIN
new TaskInequality taskComIneq
taskComIneq.add featureCom
set taskComIneq.selec 011
set taskComIneq.referenceInf [3](-0.08,-0.045,0)
set taskComIneq.referenceSup [3](0.11,0.335,0)
set taskComIneq.dt 0.005
set taskComIneq.controlGain 0.5
""")
    com = _now(it, "dyn.com")
    b = _now(it, "taskComIneq.task")
    k = 0.5 / 0.005
    # (flags read right to left, as sot-core's: 011 keeps x and y)
    assert np.allclose(b.lo, (np.array([-0.08, -0.045]) - com[:2]) * k)
    assert np.allclose(b.hi, (np.array([0.11, 0.335]) - com[:2]) * k)
    assert np.array_equal(_now(it, "taskComIneq.jacobian"), _now(it, "dyn.Jcom")[:2])
    assert _now(it, "taskComIneq.size") == 2
    assert np.allclose(_now(it, "taskComIneq.normalizedPosition")[1], (com[1] + 0.045) / 0.38)
    # one side only: the other is open
    it.execute("set taskComIneq.referenceInf [0]()")
    b = _now(it, "taskComIneq.task")
    assert np.isinf(b.lo).all() and b.lo[0] < 0 and np.isfinite(b.hi).all()


def test_task_unilateral_identity_without_features():
    it = _it(ROBOT, """
new TaskUnilateral taskU
plug dyn.position taskU.position
plug dyn.lowerJl taskU.referenceInf
plug dyn.upperJl taskU.referenceSup
set taskU.dt 0.01
""")
    q = _now(it, "dyn.position")
    dyn = it.pool.get("dyn")
    b = _now(it, "taskU.task")
    assert np.array_equal(_now(it, "taskU.jacobian"), np.eye(dyn.nv))
    assert np.allclose(b.hi[6:], (np.array(dyn.robot.upper_limits_state)[6:] - q[6:]) / 0.01)
    assert np.isinf(b.lo[:6]).all()


def test_bad_inputs_are_located_errors():
    it = _it(ROBOT, LIMITS, "new SOT sot\nsot.push taskLim")
    with pytest.raises(SotError, match="taskLim.dt must be a positive period"):
        it.execute("set taskLim.dt 0\nsot.control", "<bad>")
    it.execute("set taskLim.dt 0.005")
    with pytest.raises(SotError, match="position, referenceInf and referenceSup must have one size") as err:
        it.execute("set taskLim.referenceInf [2](0,0)\nsot.control", "<bad>")
    assert "<bad>:2:" in str(err.value)


# -- the stacks --------------------------------------------------------------------------------------------
def _run(it: Interpreter, ticks: int) -> float:
    """Tick and return the largest joint-limit violation seen (rad)."""
    dev, dyn = it.pool.get("OpenHRP"), it.pool.get("dyn")
    lo, hi = np.array(dyn.robot.lower_limits_state), np.array(dyn.robot.upper_limits_state)
    worst = 0.0
    for _ in range(ticks):
        dev.tick()
        s = dev.state.value
        worst = max(worst, float(np.max(lo - s)), float(np.max(s - hi)))
    return worst


def test_sot_with_joint_limits_keeps_them_against_an_unreachable_hand():
    it = _it(ROBOT, LIMITS, FEET, FAR_HAND, """
new SOT sot
""", _stack("taskLim", "taskLf", "taskRf", "taskLH", "taskPosture"))
    sot = it.pool.get("sot")
    lf0 = _now(it, "dyn.lf").copy()
    worst = _run(it, 300)
    assert worst <= 1e-9
    assert sot._hqp is not None and sot.solver is None  # the HQP solved it, not the equality solver
    assert np.abs(_now(it, "dyn.lf") - lf0).max() < 1e-3  # the feet (below the limits) held
    held = (np.abs(sot._hqp.states_of_last()[:32]) == 2).sum()
    assert held >= 1  # the arm is stopped by its limits


def test_equality_only_sot_keeps_the_equality_solver():
    it = _it(ROBOT, FEET, "new SOT sot", _stack("taskLf", "taskRf"))
    it.pool.get("OpenHRP").tick()
    sot = it.pool.get("sot")
    assert sot.solver is not None and getattr(sot, "_hqp", None) is None


def test_solver_kine_commands():
    it = _it(ROBOT, LIMITS, FEET, FAR_HAND, """
new SolverKine sot
sot.setSize 38
set sot.damping 1e-6
""", _stack("taskLim", "taskLf", "taskRf", "taskLH", "taskPosture"))
    sot = it.pool.get("sot")
    assert it.execute("sot.getSize").strip() == "38"
    it.execute("sot.down taskLim\nsot.up taskLim\nsot.rm taskPosture")
    assert [t.name for t in sot.stack] == ["taskLim", "taskLf", "taskRf", "taskLH"]
    _run(it, 50)
    it.execute("sot.setEngine hybrid")
    _run(it, 20)
    assert sot._hqp.engine == "hybrid" and sot._hqp.path in ("fast", "daqp, seeded", "daqp", "daqp, backing off")
    with pytest.raises(SotError, match="hybrid"):
        it.execute("sot.setEngine fastest", "<bad>")
    out = it.execute("sot.decompo 0")
    assert "row 0:" in out
    it.execute("sot.resetAset")
    assert sot._hqp._layout is None
    notes: list[str] = []
    it.pool.session.note = notes.append  # type: ignore[method-assign]
    it.execute("sot.debugOnce")
    it.pool.get("OpenHRP").tick()
    assert notes and "solve at t" in notes[0]
    it.execute("sot.setControlFreeFloating false")
    assert _now(it, "sot.control").shape == (32,)
    it.execute("sot.clear")
    assert sot.stack == []


def test_soth_and_com_inequality_below_feet():
    """kinesimple's layout: feet, then the CoM kept in a box by a TaskInequality, then the far hand: the CoM
    stays in its box (within the tolerance of one tick) while the hand pulls."""
    it = _it(ROBOT, LIMITS, FEET, FAR_HAND, """
new FeatureGeneric featureCom
plug dyn.com featureCom.errorIN
plug dyn.Jcom featureCom.jacobianIN
new TaskInequality taskComIneq
taskComIneq.add featureCom
set taskComIneq.selec 011
set taskComIneq.dt 0.005
new SOTH sot
""", _stack("taskLim", "taskLf", "taskRf", "taskComIneq", "taskLH", "taskPosture"))
    com0 = _now(it, "dyn.com").copy()
    it.execute(f"set taskComIneq.referenceInf [3]({com0[0] - 0.03},{com0[1] - 0.03},0)\n"
               f"set taskComIneq.referenceSup [3]({com0[0] + 0.03},{com0[1] + 0.03},0)")
    worst = _run(it, 300)
    com = _now(it, "dyn.com")
    assert worst <= 1e-9
    assert np.all(np.abs(com[:2] - com0[:2]) <= 0.03 + 1e-4)
    assert np.abs(com[:2] - com0[:2]).max() > 0.01  # the hand did pull the CoM to its box


# -- the support polygon and self-collision ----------------------------------------------------------------
POLYGON = """
new TaskSupportPolygon taskPolygon
plug dyn.com taskPolygon.com
plug dyn.Jcom taskPolygon.Jcom
plug dyn.lf taskPolygon.leftFoot
plug dyn.rf taskPolygon.rightFoot
set taskPolygon.margin 0.02
set taskPolygon.dt 0.005
"""


def test_convex_hull_of_two_soles():
    from sotshell.control.support_polygon import convex_hull, edges

    a = np.array([[0.1, 0.2], [-0.1, 0.2], [-0.1, 0.1], [0.1, 0.1]])
    hull = convex_hull(np.vstack((a, a - [0.0, 0.3])))
    assert len(hull) == 4 and np.allclose(sorted(hull[:, 1]), [-0.2, -0.2, 0.2, 0.2])
    n, d = edges(hull)
    assert np.all(d - n @ [0.0, 0.0] > 0)  # the middle is inside every edge
    assert np.allclose(np.linalg.norm(n, axis=1), 1.0)


def test_support_polygon_from_the_feet_in_contact():
    it = _it(ROBOT, POLYGON)
    com = _now(it, "dyn.com")
    dist = _now(it, "taskPolygon.distance")
    assert 0.05 < dist < 0.2  # the CoM between the feet, well inside
    b = _now(it, "taskPolygon.task")
    J = _now(it, "taskPolygon.jacobian")
    poly = _now(it, "taskPolygon.polygon")
    k = poly.shape[0]
    assert b.size == J.shape[0] == 8 and k >= 4 and np.isinf(b.hi[k:]).all() and not J[k:].any()
    assert np.isinf(b.lo).all() and (b.hi[:k] > 0).all()
    # the bound of the nearest edge: (d - margin - n.c) * gain/dt, with n.Jc the row
    from sotshell.control.support_polygon import edges

    n, d = edges(poly)
    i = int(np.argmin(d - n @ com[:2]))
    assert np.isclose(b.hi[i], (d[i] - 0.02 - n[i] @ com[:2]) / 0.005)
    assert np.allclose(J[i], n[i] @ _now(it, "dyn.Jcom")[:2])
    # one foot only: its sole alone, the CoM (between the feet) outside
    it.execute("set taskPolygon.contact [2](1,0)")
    assert _now(it, "taskPolygon.polygon").shape == (4, 2)
    assert _now(it, "taskPolygon.distance") < 0


def test_a_hand_driven_into_the_chest_stays_out_under_the_joint_limits():
    """The hand's target at the chest's origin, a dead-beat gain, the chest and feet held: under the joint
    position and velocity limits the collision row keeps the hand out of the chest, to within a millimetre of
    the 3 cm safety distance (first-order rows over a 5 ms tick)."""
    it = _it(ROBOT, FEET, LIMITS, """
plug dyn.upperVl taskLim.velocityLimit
dyn.createOpPoint chest torso_2_link
holdFoot dyn.chest dyn.Jchest featureCh featureChDes taskCh
new TaskSelfCollision taskCollision
plug dyn.position taskCollision.position
taskCollision.addPair left_hand chest
set taskCollision.dt 0.005
set taskCollision.safetyDistance 0.03
""", HAND, """set taskLH.controlGain 200
new SOT sot
""", _stack("taskLim", "taskCollision", "taskLf", "taskRf", "taskCh", "taskLH"))
    x, y, z = (float(v) for v in _now(it, "dyn.chest")[:3, 3])
    it.execute(f"set featureLH.reference [4,4]((1,0,0,{x!r}),(0,1,0,{y!r}),(0,0,1,{z!r}),(0,0,0,1))")
    d = []
    for _ in range(200):
        it.execute("OpenHRP.inc")
        d.append(_now(it, "taskCollision.distances")[0])
    assert d[0] > 0.1  # it starts far
    assert min(d) > 0.029 and d[-1] < 0.035  # it came to the safety distance and stayed out


def test_self_collision_distance_and_its_jacobian():
    it = _it(ROBOT, """
new TaskSelfCollision taskCollision
plug dyn.position taskCollision.position
taskCollision.addPair left_hand chest
taskCollision.addPair arm_left_4_link base_link
set taskCollision.dt 0.005
""")
    task = it.pool.get("taskCollision")
    d0 = _now(it, "taskCollision.distances").copy()
    J = _now(it, "taskCollision.jacobian").copy()
    assert d0.shape == (2,) and (d0 > 0.05).all()
    # the distances' rate along a motion is the rows' product (hulls: smooth where the witnesses are unique)
    rng = np.random.default_rng(0)
    v = rng.normal(size=J.shape[1]) * 0.1
    s0 = _now(it, "dyn.position").copy()
    eps = 1e-4
    import pinocchio as pin

    robot = task.robot
    q = pin.integrate(robot.model, robot.state_to_q(s0), v * eps)
    it.pool.signal("taskCollision.position").set_value(robot.q_to_state(q), it.pool.time)
    d1 = _now(it, "taskCollision.distances")
    assert np.allclose((d1 - d0) / eps, J @ v, rtol=1e-2, atol=1e-3)
    b = _now(it, "taskCollision.task")
    # the one-tick bound, capped at the approach speed (0.5 m/s by default; inf: the bound alone)
    assert np.allclose(b.lo, np.maximum(-(d1 - 0.05) / 0.005, -0.5)) and np.isinf(b.hi).all()
    it.execute("set taskCollision.maxApproachSpeed inf")
    assert np.allclose(_now(it, "taskCollision.task").lo, -(d1 - 0.05) / 0.005)
    with pytest.raises(SotError, match="maxApproachSpeed must be > 0"):
        it.execute("set taskCollision.maxApproachSpeed 0\ntaskCollision.task", "<bad>")
    assert "left_hand - chest" in it.execute("taskCollision.listPairs")
    with pytest.raises(SotError, match="did you mean"):
        it.execute("taskCollision.addPair left_hnd chest", "<bad>")


@pytest.mark.parametrize("engine", ["daqp", "exact", "hybrid"])
def test_no_tick_passes_a_joint_limit(engine):
    """talos-limits (the hand driven out of reach pins arm joints on their limits): at every tick every joint
    is within its limits, not even by the solver's tolerance (DAQP's bounds are given tightened by it)."""
    from benchmarks.engines.sotshell_engine import SotshellEngine
    from benchmarks.workloads import TALOS_LIMITS, Reference
    from sotshell.robots.model import load_robot

    robot = load_robot("talos")
    eng = SotshellEngine(TALOS_LIMITS, robot, Reference(TALOS_LIMITS, robot))
    eng.pool.get("sot").hqp_engine = engine
    lo, hi = robot.model.lowerPositionLimit[7:], robot.model.upperPositionLimit[7:]
    vmax = robot.model.velocityLimit[6:]
    worst = speed = -math.inf
    on_limit = 0
    q_prev = eng.current_q()
    for k in range(150 if engine == "exact" else 400):
        eng.step(k)
        q = eng.current_q()
        worst = max(worst, float(np.max(np.maximum(q[7:] - hi, lo - q[7:]))))
        speed = max(speed, float(np.max(np.abs(q[7:] - q_prev[7:]) / TALOS_LIMITS.dt - vmax)))
        on_limit = max(on_limit, int(np.count_nonzero(np.minimum(hi - q[7:], q[7:] - lo) < 1e-6)))
        q_prev = q
    assert worst <= 0.0, f"a joint {worst:.3g} rad past its limit"
    assert speed <= 1e-9
    assert on_limit >= 1  # (the test means something: joints do reach their limits)


def test_daqp_bounds_gathered_with_open_sides_as_they_are():
    """The DAQP layout's usual case gathers DAQP's bounds in one take per side and leaves the open sides at ±inf:
    the bounds are those the general copy gives (which writes DAQP's own ±1e30), and DAQP's answer is the same
    bit for bit with either (a DAQP that read inf otherwise than its infinity would fail this)."""
    import daqp

    from benchmarks.engines.sotshell_engine import SotshellEngine
    from benchmarks.workloads import TALOS_LIMITS, Reference
    from sotshell.robots.model import load_robot

    robot = load_robot("talos")
    eng = SotshellEngine(TALOS_LIMITS, robot, Reference(TALOS_LIMITS, robot))
    sot = eng.pool.get("sot")
    sot.hqp_engine = "daqp"
    for k in range(150):
        eng.step(k)
    solver, J, lo, hi = sot._hqp, sot._hqp_J, sot._hqp_lo, sot._hqp_hi
    lay = solver._daqp_layout
    assert lay is not None and lay.gather is not None
    assert np.isinf(hi).any() or np.isinf(lo).any()  # (open sides there are)
    bu, bl = (b.copy() for b in lay.bounds(lo, hi))
    assert np.isinf(bu).any() or np.isinf(bl).any()
    gather, lay.gather = lay.gather, None  # the general copy, row range by row range, clipped to ±1e30
    bu_ref, bl_ref = (b.copy() for b in lay.bounds(lo, hi))
    lay.gather = gather
    assert np.array_equal(np.clip(bu, -1e30, 1e30), bu_ref) and np.array_equal(np.clip(bl, -1e30, 1e30), bl_ref)
    A = lay.A_of(J)
    x_inf = daqp.solve(None, None, A, bu, bl, lay.sense, lay.breaks)
    x_big = daqp.solve(None, None, A, bu_ref, bl_ref, lay.sense, lay.breaks)
    assert x_inf[2] == x_big[2] and x_inf[2] > 0
    assert np.array_equal(np.asarray(x_inf[0]), np.asarray(x_big[0]))


def test_daqp_warm_start_from_the_last_working_set():
    """talos-limits' HQP (joint limits hard, feet, CoM in the polygon, a hand out of reach, posture) solved by DAQP
    from the last tick's working set and from scratch, on the same rows tick after tick: the same optimum to
    DAQP's tolerances, in fewer iterations (7585 against 9390 when written, with the hand's level turned to rows
    of one norm; 5738 against 9166 before, when the stack followed DAQP's own metric there); `reset_aset` forgets
    the working set, and a working set that cannot be right (every row marked active) still ends at the optimum."""
    from benchmarks.bench_hqp import talos_limits_stack
    from sotshell.control.hqp import HQPSolver

    seen, stack_solver = talos_limits_stack(120)
    assert stack_solver.engine == "daqp" and stack_solver.warm
    warm, cold = HQPSolver(38, engine="daqp"), HQPSolver(38, engine="daqp")
    cold.warm = False
    it_warm = it_cold = 0
    worst = 0.0
    for J, lo, hi, rows, lams in seen:
        a = warm.solve(J, lo, hi, rows, lams)
        it_warm += warm.iterations
        b = cold.solve(J, lo, hi, rows, lams)
        it_cold += cold.iterations
        worst = max(worst, float(np.max(np.abs(a - b))))
    assert worst < 1e-6, worst  # (DAQP's primal tolerance)
    assert it_warm < 0.9 * it_cold, (it_warm, it_cold)
    assert warm._daqp_layout.lam is not None
    warm.reset_aset()
    assert warm._daqp_layout.lam is None
    # every row marked active (more rows than variables): DAQP drops what does not hold
    lay = warm._daqp_layout
    lay.lam = np.ones_like(lay.sense, dtype=float)
    c = warm.solve(J, lo, hi, rows, lams)
    assert np.max(np.abs(c - cold.solve(J, lo, hi, rows, lams))) < 1e-6


def test_talos_limits_problems_are_solved_to_the_strict_optimum():
    """talos-limits' own HQPs (limits > feet > CoM in the polygon > a hand out of reach > posture), as its stack
    solved them: the exact engine's answer is the level-by-level reference's optimum on every level (1e-8), and so
    is DAQP's (the stacks' default) to its tolerance (1e-6 a row where a level is met, 1e-6 relative where not):
    the hand's level, which cannot be met, is solved with its rows turned to rows of one norm. Without that
    (`turn_levels` off) DAQP meets the levels above the hand as well, but ends the hand above its strict optimum
    (2.6 % when written): DAQP measures a least squares in rows of unit norm."""
    from benchmarks.bench_hqp import _levels, talos_limits_problems
    from benchmarks.hqp_problems import reference, slack
    from sotshell.control.hqp import HQPSolver

    problems = talos_limits_problems(60)
    exact, daqp, plain = (HQPSolver(38, engine=e) for e in ("exact", "daqp", "daqp"))
    plain.turn_levels = False
    worst_plain_hand = 0.0
    for i, (J, lo, hi, rows, lams) in enumerate(problems):
        x = exact.solve(J, lo, hi, rows, lams)
        d = daqp.solve(J, lo, hi, rows, lams)
        p = plain.solve(J, lo, hi, rows, lams)
        if i % 12 != 11:
            continue
        levels = _levels(J, lo, hi, rows)
        ref = reference(levels)[1]
        assert ref[3] > 100.0  # (the hand is out of reach: its level cannot be met)
        for k, ((Jk, lk, hk), n) in enumerate(zip(levels, ref)):
            assert abs(float(np.linalg.norm(slack(Jk, lk, hk, x))) - n) <= 1e-8 * max(1.0, n), (i, k)
            for y in (d, p) if k < 3 else (d,):
                w = slack(Jk, lk, hk, y)
                if n < 1e-6:  # (met: each row within DAQP's tolerance)
                    assert float(np.abs(w).max()) <= 1e-6, (i, k)
                else:
                    assert abs(float(np.linalg.norm(w)) - n) <= 1e-6 * n, (i, k, float(np.linalg.norm(w)), n)
        worst_plain_hand = max(worst_plain_hand, float(np.linalg.norm(slack(*levels[3], p))) / ref[3] - 1.0)
    assert 2 in daqp._daqp_layout.turned and not plain._daqp_layout.turned  # (the hand: 3rd below the top)
    assert worst_plain_hand > 1e-3, worst_plain_hand


def test_soth_fill_memory_signal_writes_each_task_rows_and_residuals():
    """sot-core 2010's SOTH.fillMemorySignal: one <task>_memSOTH per task of the stack (pushed before or after
    the flag), its JK the task's rows as solved and diff the control's residuals: ė* − JK·u on an equality task
    (the posture, left free at the bottom: not met, so not zero), min(JK·u − lo, hi − JK·u) >= 0 on the bounds."""
    it = _it(ROBOT, LIMITS, FEET, FAR_HAND, "new SOTH sot\nsot.push taskLim\n")
    assert it.execute("sot.fillMemorySignal") == "fillMemorySignal = false"
    it.execute("sot.fillMemorySignal 1")
    assert it.execute("sot.fillMemorySignal") == "fillMemorySignal = true"
    assert "taskLim_memSOTH" in it.pool.entities and "taskLf_memSOTH" not in it.pool.entities
    it.execute(_stack("taskLf", "taskRf", "taskLH", "taskPosture"))  # made at the push while the flag is on
    _run(it, 20)
    t = it.pool.time
    u = _now(it, "sot.control")  # (read now: the control of the state the last tick published, as every value read)
    lim_jk, lim_diff = (_now(it, f"taskLim_memSOTH.{s}") for s in ("JK", "diff"))
    assert lim_jk.shape == (u.size - 6, u.size) and (lim_diff >= -1e-9).all()
    b = it.pool.get("taskLim").bounds(t)
    assert np.allclose(lim_diff, np.minimum(lim_jk @ u - b[1], b[2] - lim_jk @ u))
    for task, rows in (("taskLf", 6), ("taskLH", 3), ("taskPosture", u.size - 6)):
        jk, diff = (_now(it, f"{task}_memSOTH.{s}") for s in ("JK", "diff"))
        assert jk.shape == (rows, u.size) and diff.shape == (rows,)
        assert np.allclose(jk, it.pool.signal(f"{task}.jacobian").refresh(t))
        assert np.allclose(diff, it.pool.signal(f"{task}.task").refresh(t) - jk @ u)
    assert np.abs(_now(it, "taskLf_memSOTH.diff")).max() < 1e-6  # the feet, on top, are met
    assert np.abs(_now(it, "taskPosture_memSOTH.diff")).max() > 1e-3  # the posture, below the far hand, is not
    assert it.pool.signal("taskLH_memSOTH.JK").time == t
    it.execute("sot.fillMemorySignal 0")
    _run(it, 1)
    assert it.pool.signal("taskLH_memSOTH.JK").time == t  # no longer written
