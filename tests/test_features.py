"""Features: each error and Jacobian against finite differences of the error along q (Pinocchio's tangent,
the space of the SOT's control), uθ against pin.log3, on the real Talos model."""

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError

GRAPH = """
new Dynamic dyn
dyn.createOpPoint rf right_foot
dyn.createOpPoint lf left_foot
dyn.createOpPoint lh left_hand
dyn.createOpPoint rh right_hand
dyn.createOpPoint head head
"""


@pytest.fixture
def it():
    it = Interpreter(robot="talos")
    it.execute(GRAPH)
    return it


@pytest.fixture(scope="module")
def robot():
    from sotshell.robots.model import load_robot

    return load_robot("talos")


def random_q(robot, seed):
    rng = np.random.default_rng(seed)
    m = robot.model
    q = pin.randomConfiguration(m)
    q[:3] = rng.normal(scale=0.3, size=3)
    # keep the joints away from their limits (the finite differences must not leave the box)
    mid = 0.5 * (m.lowerPositionLimit[7:] + m.upperPositionLimit[7:])
    q[7:] = mid + 0.8 * (q[7:] - mid)
    return q


def put(it, robot, q):
    it.pool.signal("dyn.position").set_value(robot.q_to_state(q), it.pool.time)


def check_jacobian(it, robot, feature, q, before=None, h=1e-6, rtol=1e-6):
    """J of `feature` at q against the central difference of its error along each tangent direction."""

    def err(qq):
        put(it, robot, qq)
        if before is not None:
            before(qq)
        return it.value(f"{feature}.error")

    e0 = err(q)
    J = it.value(f"{feature}.jacobian")
    assert J.shape == (e0.size, robot.nv)
    fd = np.empty_like(J)
    for i in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[i] = h
        plus, minus = pin.integrate(robot.model, q, dv), pin.integrate(robot.model, q, -dv)
        fd[:, i] = (err(plus) - err(minus)) / (2 * h)
    err(q)
    scale = max(1.0, np.abs(J).max())
    assert np.abs(J - fd).max() <= rtol * scale, np.abs(J - fd).max()
    return e0, J


# -- FeatureGeneric ----------------------------------------------------------------------------------------

def test_generic_com_error_and_jacobian(it, robot):
    it.execute("""
new FeatureGeneric featureCom
plug dyn.com featureCom.errorIN
plug dyn.Jcom featureCom.jacobianIN
new FeatureGeneric featureComDes
set featureComDes.errorIN [3](0,-0,0.64)
set featureCom.sdes featureComDes
""")
    q = random_q(robot, 0)
    e, _ = check_jacobian(it, robot, "featureCom", q)
    com = pin.centerOfMass(robot.model, robot.model.createData(), q)
    np.testing.assert_allclose(e, com - [0, 0, 0.64], atol=1e-12)
    it.execute("set featureCom.selec 011")
    e2, J2 = check_jacobian(it, robot, "featureCom", q)
    np.testing.assert_allclose(e2, e[:2])
    assert it.value("featureCom.dim") == 2


def test_generic_without_desired_has_zero_reference(it, robot):
    it.execute("""
new FeatureGeneric f
set f.errorIN [3](1,2,3)
set f.jacobianIN [3,2]((1,0),(0,1),(1,1))
set f.selec 101
""")
    np.testing.assert_array_equal(it.value("f.error"), [1, 3])
    np.testing.assert_array_equal(it.value("f.jacobian"), [[1, 0], [1, 1]])


def test_generic_desired_change_triggers_recompute(it):
    it.execute("""
new FeatureGeneric f
set f.errorIN [2](1,1)
new FeatureGeneric fd
set fd.errorIN [2](0,0)
set f.sdes fd
""")
    np.testing.assert_array_equal(it.value("f.error"), [1, 1])
    it.execute("set fd.errorIN [2](0.5,2)")
    np.testing.assert_array_equal(it.value("f.error"), [0.5, -1])
    it.execute("new VectorConstant c\nc.set [2](1,1)\nplug c.out fd.errorIN")
    np.testing.assert_array_equal(it.value("f.error"), [0, 0])
    it.execute("c.set [2](0,3)")
    np.testing.assert_array_equal(it.value("f.error"), [1, -2])


def test_generic_errordot_is_minus_the_reference_velocity(it):
    it.execute("""
new FeatureGeneric f
set f.errorIN [3](1,1,1)
new FeatureGeneric fd
set fd.errorIN [3](0,0,0)
set f.sdes fd
""")
    np.testing.assert_array_equal(it.value("f.errordot"), [0, 0, 0])
    it.execute("set fd.errordotIN [3](0.1,0.2,0.3)")
    np.testing.assert_allclose(it.value("f.errordot"), [-0.1, -0.2, -0.3])
    it.execute("set f.selec 110")
    np.testing.assert_allclose(it.value("f.errordot"), [-0.2, -0.3])


def test_generic_size_errors(it):
    it.execute("""
new FeatureGeneric f
set f.errorIN [3](1,1,1)
set f.jacobianIN [2,2]((1,0),(0,1))
new FeatureGeneric fd
set fd.errorIN [2](0,0)
""")
    with pytest.raises(SotError, match="jacobianIN has 2 rows but errorIN has size 3"):
        it.value("f.jacobian")
    it.execute("set f.sdes fd")
    with pytest.raises(SotError, match="size 3 but its desired fd.errorIN has size 2"):
        it.value("f.error")
    it.execute("new FeaturePoint6d p")
    with pytest.raises(SotError, match="must be a FeatureGeneric"):
        it.execute("set f.sdes p")
    with pytest.raises(SotError, match="itself"):
        it.execute("set f.sdes f")


# -- FeaturePoint6d ----------------------------------------------------------------------------------------

@pytest.mark.parametrize("frame", ["desired", "current"])
def test_point6d_against_finite_differences_and_log3(it, robot, frame):
    it.execute(f"""
new FeaturePoint6d f
plug dyn.lh f.position
plug dyn.Jlh f.Jq
f.frame {frame}
""")
    ref = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.9), np.array([0.4, 0.2, 1.0]))
    it.pool.signal("f.reference").set_value(ref.homogeneous, 0)
    for seed in (1, 2):
        q = random_q(robot, seed)
        e, _ = check_jacobian(it, robot, "f", q)
        d = robot.model.createData()
        pin.framesForwardKinematics(robot.model, d, q)
        omc = d.oMf[robot.joint_id("left_hand")]
        # sot-core's errors: desired, dMc = oMd⁻¹·oMc; current, cMd = oMc⁻¹·oMd (the desired pose seen from c)
        m = ref.actInv(omc) if frame == "desired" else omc.actInv(ref)
        np.testing.assert_allclose(e[3:], pin.log3(m.rotation), atol=1e-12)
        np.testing.assert_allclose(e[:3], m.translation, atol=1e-12)
    assert it.execute("f.frame") == frame


def test_point6d_with_a_desired_feature_and_initsdes(it, robot):
    it.execute("""
new FeaturePoint6d f
plug dyn.rh f.position
plug dyn.Jrh f.Jq
new FeaturePoint6d fdes
""")
    q0 = random_q(robot, 3)
    put(it, robot, q0)
    it.execute("f.initSdes fdes")
    np.testing.assert_allclose(it.value("f.error"), np.zeros(6), atol=1e-12)
    q = random_q(robot, 4)
    check_jacobian(it, robot, "f", q)
    it.execute("set f.selec 111000")  # the rotation only
    e, J = check_jacobian(it, robot, "f", q)
    assert e.shape == (3,) and J.shape == (3, robot.nv)


def test_point6d_translation_only_is_the_world_position_difference(it, robot):
    it.execute("""
new FeaturePoint6d f
plug dyn.lh f.position
plug dyn.Jlh f.Jq
set f.reference [4,4]((1,0,0,0.3),(0,1,0,0.2),(0,0,1,1),(0,0,0,1))
set f.selec 000111
""")
    q = random_q(robot, 5)
    e, J = check_jacobian(it, robot, "f", q)
    put(it, robot, q)
    np.testing.assert_allclose(e, it.value("dyn.lh")[:3, 3] - [0.3, 0.2, 1.0], atol=1e-12)
    d = robot.model.createData()
    pin.computeJointJacobians(robot.model, d, q)
    pin.updateFramePlacements(robot.model, d)
    Jw = pin.getFrameJacobian(robot.model, d, robot.joint_id("left_hand"), pin.LOCAL_WORLD_ALIGNED)
    np.testing.assert_allclose(J, Jw[:3], atol=1e-12)


@pytest.mark.parametrize("frame", ["desired", "current"])
@pytest.mark.parametrize("selec", ["000111", "111000", "100101", "111111"])
@pytest.mark.parametrize("cls", ["FeaturePoint6d", "FeaturePoint6dRelative"])
def test_pose_selected_rows_are_those_of_the_full_feature(it, robot, cls, frame, selec):
    """A position or orientation block is computed on its own (3 rows): same values as the full feature."""
    rel = cls == "FeaturePoint6dRelative"
    for name in ("f", "full"):
        it.execute(f"new {cls} {name}\nplug dyn.lh {name}.position\nplug dyn.Jlh {name}.Jq\n{name}.frame {frame}")
        if rel:
            it.execute(f"plug dyn.rh {name}.positionRef\nplug dyn.Jrh {name}.JqRef")
    ref = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.2, 0.9), np.array([0.4, 0.2, 1.0]))
    if rel:
        it.execute("new FeaturePoint6dRelative fdes\nset f.sdes fdes\nset full.sdes fdes")
        it.pool.signal("fdes.position").set_value(ref.homogeneous, 0)
        it.pool.signal("fdes.positionRef").set_value(np.eye(4), 0)
    else:
        for name in ("f", "full"):
            it.pool.signal(f"{name}.reference").set_value(ref.homogeneous, 0)
    it.execute(f"set f.selec {selec}")
    rows = [i for i in range(6) if selec[5 - i] == "1"]
    for seed in (6, 7):
        q = random_q(robot, seed)
        e, J = check_jacobian(it, robot, "f", q)
        put(it, robot, q)
        np.testing.assert_allclose(e, it.value("full.error")[rows], atol=1e-12)
        np.testing.assert_allclose(J, it.value("full.jacobian")[rows], atol=1e-12)
        assert it.value("f.dim") == len(rows)


# -- FeaturePoint6dRelative --------------------------------------------------------------------------------

@pytest.mark.parametrize("frame", ["desired", "current"])
def test_relative_against_finite_differences(it, robot, frame):
    it.execute(f"""
new FeaturePoint6dRelative featureTwofeet
plug dyn.Jrf featureTwofeet.Jq
plug dyn.Jlf featureTwofeet.JqRef
plug dyn.rf featureTwofeet.position
plug dyn.lf featureTwofeet.positionRef
new FeaturePoint6dRelative featureTwofeetDes
featureTwofeet.frame {frame}
""")
    q0 = random_q(robot, 6)
    put(it, robot, q0)
    it.execute("featureTwofeet.initSdes featureTwofeetDes")
    np.testing.assert_allclose(it.value("featureTwofeet.error"), np.zeros(6), atol=1e-12)
    q = random_q(robot, 7)
    e, _ = check_jacobian(it, robot, "featureTwofeet", q)
    d = robot.model.createData()
    pin.framesForwardKinematics(robot.model, d, q0)
    lf, rf = robot.joint_id("left_foot"), robot.joint_id("right_foot")
    rel0 = d.oMf[lf].actInv(d.oMf[rf])
    pin.framesForwardKinematics(robot.model, d, q)
    rel = d.oMf[lf].actInv(d.oMf[rf])
    # sot-core's Merr = pMpref·pMpref_des⁻¹ with p = rf (position), pref = lf (positionRef), whatever the frame
    merr = rel.inverse() * rel0
    np.testing.assert_allclose(e[3:], pin.log3(merr.rotation), atol=1e-12)
    np.testing.assert_allclose(e[:3], merr.translation, atol=1e-12)


def test_relative_moving_the_whole_robot_changes_nothing(it, robot):
    it.execute("""
new FeaturePoint6dRelative f
plug dyn.Jrh f.Jq
plug dyn.Jlh f.JqRef
plug dyn.rh f.position
plug dyn.lh f.positionRef
""")
    q = random_q(robot, 8)
    put(it, robot, q)
    e0, J = it.value("f.error"), it.value("f.jacobian")
    np.testing.assert_allclose(J[:, :6], 0, atol=1e-12)  # the free-flyer moves both frames alike
    q2 = q.copy()
    q2[:3] += [1.0, -2.0, 0.5]
    put(it, robot, q2)
    np.testing.assert_allclose(it.value("f.error"), e0, atol=1e-12)


# -- FeatureVisualPoint ------------------------------------------------------------------------------------

def test_visual_point_interaction_matrix(it, robot):
    it.execute("""
new FeatureVisualPoint fv
plug dyn.Jhead fv.Jq
new FeatureVisualPoint fvdes
set fvdes.xy [2](0.05,-0.02)
set fv.sdes fvdes
""")
    q = random_q(robot, 9)
    d = robot.model.createData()
    hid = robot.joint_id("head")
    pin.framesForwardKinematics(robot.model, d, q)
    point = d.oMf[hid].act(np.array([0.2, -0.1, 1.5]))  # a fixed point in front of the camera

    def project(qq):
        pin.framesForwardKinematics(robot.model, d, qq)
        pc = d.oMf[hid].actInv(point)
        it.pool.signal("fv.xy").set_value(pc[:2] / pc[2], 0)
        it.pool.signal("fv.Z").set_value(pc[2], 0)

    e, _ = check_jacobian(it, robot, "fv", q, before=project)
    np.testing.assert_allclose(e, np.array([0.2, -0.1]) / 1.5 - [0.05, -0.02], atol=1e-12)
    with pytest.raises(SotError, match="size 2"):
        it.execute("set fv.xy [3](1,2,3)\nfv.error")


# -- FeatureJointLimits ------------------------------------------------------------------------------------

def test_joint_limits(it, robot):
    it.execute("""
new RobotSimu OpenHRP
new FeatureJointLimits fjl
plug dyn.upperJl fjl.upperJl
plug dyn.lowerJl fjl.lowerJl
fjl.setThreshold 0.1
""")
    m = robot.model
    lo, up = m.lowerPositionLimit[7:], m.upperPositionLimit[7:]
    q = np.array(robot.reference_q)
    w = up - lo
    q[7 + 0] = up[0] - 0.05 * w[0]  # near the upper limit: active
    q[7 + 3] = lo[3] + 0.02 * w[3]  # near the lower limit: active
    q[7 + 14] = lo[14] + 0.5 * w[14]  # in the middle: inactive

    def plug_state(qq):
        it.pool.signal("fjl.joint").set_value(robot.q_to_state(qq), 0)

    e, J = check_jacobian(it, robot, "fjl", q, before=plug_state)
    # only the active rows: one per joint near a limit, with its one non-zero column
    cols = [int(np.flatnonzero(row)[0]) for row in J]
    assert len(cols) == e.size and all(np.count_nonzero(row) == 1 for row in J)
    assert 6 in cols and 9 in cols and 6 + 14 not in cols
    assert min(cols) >= 6  # the free-flyer has no limits
    n0 = 2 * (q[7] - lo[0]) / w[0] - 1
    assert e[cols.index(6)] == pytest.approx(n0 - 0.8) and e[cols.index(6)] > 0
    assert e[cols.index(9)] < 0
    assert J[cols.index(6), 6] == pytest.approx(2 / w[0])
    it.execute("fjl.actuate")
    assert it.value("fjl.dim") == e.size
    it.execute("set fjl.selec #7:")  # the joint near its upper limit (row 6) left out: not active
    e7, J7 = it.value("fjl.error"), it.value("fjl.jacobian")
    assert e7.size == e.size - 1 and not J7[:, 6].any() and J7[:, 9].any()
    it.execute("fjl.actuate")
    mid = np.array(robot.reference_q)
    mid[7:] = lo + 0.5 * w  # every joint in the middle of its range: no row at all
    plug_state(mid)
    assert it.value("fjl.dim") == 0 and it.value("fjl.jacobian").shape == (0, robot.nv)
    with pytest.raises(SotError, match=r"\[0, 0.5\)"):
        it.execute("fjl.setThreshold 0.7")


# -- FeaturePosture ----------------------------------------------------------------------------------------

def test_posture(it, robot):
    it.execute("""
new FeaturePosture fp
plug dyn.position fp.state
""")
    q = random_q(robot, 10)
    posture = np.array(robot.reference_state)
    it.pool.signal("fp.posture").set_value(posture, 0)

    def plug_state(qq):
        it.pool.signal("fp.state").set_value(robot.q_to_state(qq), 0)

    e, J = check_jacobian(it, robot, "fp", q, before=plug_state)
    np.testing.assert_allclose(e, q[7:] - posture[6:], atol=1e-12)
    np.testing.assert_array_equal(J[:, :6], 0)
    np.testing.assert_array_equal(J[:, 6:], np.eye(robot.nv - 6))
    it.pool.signal("fp.posture").set_value(posture[6:], 0)  # the joints only: the same
    np.testing.assert_allclose(it.value("fp.error"), q[7:] - posture[6:], atol=1e-12)
    it.execute("set fp.selec 0110")
    np.testing.assert_allclose(it.value("fp.error"), (q[7:] - posture[6:])[1:3], atol=1e-12)
    np.testing.assert_array_equal(it.value("fp.jacobian"), np.eye(robot.nv)[7:9])
    with pytest.raises(SotError, match="posture has size 3"):
        it.execute("set fp.posture [3](1,2,3)\nfp.error")


def test_features_are_listed_and_linked(it):
    it.execute("""
new FeatureGeneric a
new FeatureGeneric ad
set a.sdes ad
""")
    assert set(it.execute("Pool.listFeature").split()) == {"a", "ad"}
    assert it.pool.entities["a"].graph_links()[0][0].name == "ad"
    it.execute("destroy ad")
    assert it.pool.entities["a"].desired() is None
    assert "desired: none" in it.execute("a.print")
