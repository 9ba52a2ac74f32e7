"""Robot descriptions and Pinocchio models of Talos and G1: state layout, ranks, frames, reference posture."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from sotshell.robots.description import available_robots, example_robot_data_dir, load_description
from sotshell.robots.model import load_robot

ROBOTS = ["talos", "g1"]


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request):
    return load_robot(request.param)


def random_state(robot, rng: np.random.Generator) -> np.ndarray:
    s = np.empty(robot.nv)
    s[:3] = rng.uniform(-1, 1, 3)
    s[3:6] = rng.uniform([-3, -1.5, -3], [3, 1.5, 3])  # pitch inside (-pi/2, pi/2): rpy is then unique
    s[6:] = rng.uniform(robot.lower_limits_state[6:], robot.upper_limits_state[6:])
    return s


# -- descriptions ------------------------------------------------------------------------------------------


def test_both_robots_are_available():
    assert {"talos", "g1"} <= set(available_robots())


def test_example_robot_data_located_from_the_distribution():
    root = example_robot_data_dir()
    assert root.name == "robots"
    assert (root / "talos_data/robots/talos_reduced.urdf").is_file()


def test_talos_description_values():
    d = load_description("talos")
    assert d.urdf.name == "talos_reduced.urdf" and d.mujoco_urdf.name == "talos_reduced_box.urdf"
    assert d.srdf is not None and d.srdf_state == "half_sitting"
    assert (d.servo.kp, d.servo.kv, d.servo.armature) == (30000.0, 300.0, 0.1)
    assert d.simulator.integrator == "implicitfast" and d.simulator.substeps == 2
    assert d.simulator.timestep == pytest.approx(0.0025)
    assert d.contact.condim == 6 and d.feet.sole_size == (0.21, 0.13, 0.02)
    # no friction options in talos.toml: MuJoCo's defaults (its model, and its figures, as before they existed)
    assert (d.contact.cone, d.contact.impratio, d.contact.noslip_iterations, d.contact.solimp) == ("pyramidal", 1.0, 0,
                                                                                                None)
    assert {"left_foot", "right_foot", "left_hand", "right_hand", "chest", "head", "waist"} <= set(
        d.frame_map
    )
    assert {s.name for s in d.ft_sensors} == {"lleg", "rleg", "larm", "rarm"}


def test_description_is_frozen():
    d = load_description("g1")
    with pytest.raises(AttributeError):
        d.name = "other"  # type: ignore[misc]


def test_unknown_robot_name_suggests():
    with pytest.raises(ValueError, match=r"unknown robot 'tallos'.*did you mean 'talos'"):
        load_description("tallos")


def test_missing_file():
    with pytest.raises(ValueError, match="not found"):
        load_description("/nonexistent/robot.toml")


def _user_toml(tmp_path: Path, drop: str = "", replace: tuple[str, str] = ("", "")) -> Path:
    text = (Path(__file__).resolve().parents[1] / "robots" / "talos.toml").read_text()
    lines = [ln for ln in text.splitlines() if not (drop and ln.startswith(drop))]
    text = "\n".join(lines)
    if replace[0]:
        assert replace[0] in text
        text = text.replace(*replace)
    p = tmp_path / "myrobot.toml"
    p.write_text(text)
    return p


def test_user_toml_path_loads(tmp_path):
    d = load_description(str(_user_toml(tmp_path, replace=('name = "talos"', 'name = "mytalos"'))))
    assert d.name == "mytalos" and d.urdf.is_file()


def test_missing_key_is_named(tmp_path):
    with pytest.raises(ValueError, match=r"servo\.kp' is missing"):
        load_description(str(_user_toml(tmp_path, drop="kp =")))


def test_bad_value_is_explained(tmp_path):
    with pytest.raises(ValueError, match=r"substeps x timestep"):
        load_description(str(_user_toml(tmp_path, replace=("substeps = 2", "substeps = 3"))))
    with pytest.raises(ValueError, match=r"contact\.cone: expected one of \('pyramidal', 'elliptic'\), got 'round'"):
        load_description(str(_user_toml(tmp_path, replace=("[contact]\n", '[contact]\ncone = "round"\n'))))
    with pytest.raises(ValueError, match=r"contact\.noslip_iterations: expected an integer >= 0, got -1"):
        load_description(str(_user_toml(tmp_path, replace=("[contact]\n", "[contact]\nnoslip_iterations = -1\n"))))
    with pytest.raises(ValueError, match=r"contact\.impratio': expected a positive number"):
        load_description(str(_user_toml(tmp_path, replace=("[contact]\n", "[contact]\nimpratio = 0\n"))))
    with pytest.raises(ValueError, match=r"contact\.solimp: expected \[dmin, dmax, width, midpoint, power\]"):
        bad = "[contact]\nsolimp = [0.99, 0.9, 0.001, 0.5, 2]\n"  # dmax below dmin
        load_description(str(_user_toml(tmp_path, replace=("[contact]\n", bad))))
    with pytest.raises(ValueError, match=r"contact\.solimp': expected 5 numbers"):
        load_description(str(_user_toml(tmp_path, replace=("[contact]\n", "[contact]\nsolimp = [0.99, 0.999]\n"))))
    with pytest.raises(ValueError, match=r"URDF 'nope.urdf' not found"):
        load_description(
            str(
                _user_toml(
                    tmp_path, replace=('urdf = "talos_data/robots/talos_reduced.urdf"', 'urdf = "nope.urdf"')
                )
            )
        )


# -- models ------------------------------------------------------------------------------------------------


def test_sizes_and_masses():
    talos, g1 = load_robot("talos"), load_robot("g1")
    assert (talos.nq, talos.nv, talos.njoints) == (39, 38, 32)
    assert (g1.nq, g1.nv, g1.njoints) == (36, 35, 29)
    assert talos.mass == pytest.approx(90.27, abs=0.01) and g1.mass == pytest.approx(33.34, abs=0.01)
    assert talos.actuated_joint_names[0] == "leg_left_1_joint"  # Pinocchio order: legs before the torso


def test_load_robot_is_cached():
    assert load_robot("talos") is load_robot("talos")


def test_importing_the_package_does_not_load_pinocchio():
    code = "import sys, sotshell.robots; assert 'pinocchio' not in sys.modules; print('ok')"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=Path(__file__).resolve().parents[1]
    )
    assert out.stdout.strip() == "ok", out.stderr


def test_state_q_round_trip(robot):
    rng = np.random.default_rng(1)
    for _ in range(50):
        s = random_state(robot, rng)
        q = robot.state_to_q(s)
        assert q.shape == (robot.nq,) and np.linalg.norm(q[3:7]) == pytest.approx(1.0)
        np.testing.assert_allclose(robot.q_to_state(q), s, atol=1e-10)
        # the rotation is the roll-pitch-yaw one: R = Rz(yaw) Ry(pitch) Rx(roll)
        rot = pin.Quaternion(q[3:7]).toRotationMatrix()
        expected = pin.utils.rotate("z", s[5]) @ pin.utils.rotate("y", s[4]) @ pin.utils.rotate("x", s[3])
        np.testing.assert_allclose(rot, expected, atol=1e-12)


def test_q_state_round_trip_from_random_configurations(robot):
    for _ in range(20):
        q = pin.randomConfiguration(
            robot.model, robot.lower_limits_q.clip(-5, 5), robot.upper_limits_q.clip(-5, 5)
        )
        q2 = robot.state_to_q(robot.q_to_state(q))
        # same pose (a quaternion and its opposite are the same rotation)
        assert np.linalg.norm(pin.difference(robot.model, q, q2)) < 1e-9


def test_state_conversion_writes_into_out(robot):
    out = np.zeros(robot.nq)
    res = robot.state_to_q(robot.reference_state, out=out)
    assert res is out
    np.testing.assert_allclose(out, robot.reference_q, atol=1e-12)


def test_state_size_errors(robot):
    with pytest.raises(ValueError, match=f"size {robot.nv}"):
        robot.state_to_q(np.zeros(robot.nv - 1))
    with pytest.raises(ValueError, match=f"size {robot.nq}"):
        robot.q_to_state(np.zeros(robot.nv))


def test_rank_zero_is_the_free_flyer(robot):
    fid = robot.joint_id(0)
    assert robot.frame_name(fid) == "root_joint"
    assert robot.model.frames[fid].parentJoint == 1


def test_every_rank_maps_to_its_joint_frame(robot):
    m = robot.model
    for rank in range(m.njoints - 1):
        f = m.frames[robot.joint_id(rank)]
        assert f.parentJoint == rank + 1 and f.name == m.names[rank + 1] and f.type == pin.FrameType.JOINT
        assert robot.rank_of(f.name) == rank
    assert robot.joint_id("6") == robot.joint_id(6)


def test_talos_rank_six_is_the_left_ankle():
    talos = load_robot("talos")
    assert talos.frame_name(talos.joint_id(6)) == "leg_left_6_joint"
    assert talos.frame_name(talos.joint_id(12)) == "leg_right_6_joint"


def test_rank_out_of_range(robot):
    with pytest.raises(ValueError, match="out of range"):
        robot.joint_id(robot.model.njoints - 1)
    with pytest.raises(ValueError, match="out of range"):
        robot.joint_id(-1)


def test_names_resolve(robot):
    m = robot.model
    assert robot.frame_name(robot.joint_id("left_foot")) == "left_sole_link"
    jname = robot.actuated_joint_names[3]
    f = m.frames[robot.joint_id(jname)]
    assert f.name == jname and f.type == pin.FrameType.JOINT
    link = robot.description.root_link
    assert robot.frame_name(robot.joint_id(link)) == link


def test_unknown_name_lists_closest(robot):
    with pytest.raises(ValueError, match=r"unknown joint or frame 'left_fot'.*closest: left_foot"):
        robot.joint_id("left_fot")
    with pytest.raises(ValueError):
        robot.joint_id(1.5)  # type: ignore[arg-type]


def test_reference_posture_soles_on_the_floor(robot):
    d = robot.data
    pin.framesForwardKinematics(robot.model, d, robot.reference_q)
    for name in ("left_foot", "right_foot"):
        m = d.oMf[robot.joint_id(name)]
        assert abs(m.translation[2]) < 1e-6
        assert m.rotation[2, 2] > 1 - 1e-5  # flat on the floor (Talos half-sitting: 1.7 mrad of ankle roll)
    lf = d.oMf[robot.joint_id("left_foot")].translation
    rf = d.oMf[robot.joint_id("right_foot")].translation
    assert lf[1] > 0.05 and rf[1] < -0.05  # left is +y
    com = pin.centerOfMass(robot.model, robot.data, robot.reference_q)
    assert min(lf[0], rf[0]) - 0.1 < com[0] < max(lf[0], rf[0]) + 0.1 and abs(com[1]) < 0.02


def test_talos_reference_is_half_sitting():
    talos = load_robot("talos")
    m = talos.model
    q = talos.reference_q
    assert q[2] == pytest.approx(1.01927, abs=1e-4)
    assert q[m.idx_qs[m.getJointId("leg_left_4_joint")]] == pytest.approx(0.859395)
    assert q[m.idx_qs[m.getJointId("arm_left_4_joint")]] == pytest.approx(-0.525366)


def test_g1_reference_has_bent_knees():
    g1 = load_robot("g1")
    m = g1.model
    assert g1.reference_q[m.idx_qs[m.getJointId("left_knee_joint")]] == pytest.approx(0.6)
    assert 0.6 < g1.reference_q[2] < 0.8
    assert g1.model.existFrame("left_sole_link")  # added by the description


def test_reference_state_and_limits(robot):
    s = robot.reference_state
    assert s.shape == (robot.nv,)
    np.testing.assert_allclose(robot.state_to_q(s), robot.reference_q, atol=1e-12)
    lo, hi, vl = robot.lower_limits_state, robot.upper_limits_state, robot.velocity_limits
    assert lo.shape == hi.shape == vl.shape == (robot.nv,)
    assert np.all(np.isinf(lo[:6])) and np.all(lo[:6] < 0) and np.all(np.isinf(hi[:6])) and np.all(vl[:6] > 0)
    assert np.all(np.isfinite(lo[6:])) and np.all(lo[6:] < hi[6:]) and np.all(vl[6:] > 0)
    assert np.all(lo[6:] <= s[6:]) and np.all(s[6:] <= hi[6:])
    with pytest.raises(ValueError):
        robot.reference_q[0] = 1.0  # shared, read-only


def test_bad_frame_in_user_toml_is_named(tmp_path):
    from sotshell.robots.model import RobotModel

    path = _user_toml(tmp_path, replace=('chest = "torso_2_link"', 'chest = "torso_3_link"'))
    with pytest.raises(ValueError, match=r"frames\.chest = 'torso_3_link' is not a frame.*closest: torso_2"):
        RobotModel(load_description(str(path)))


def test_unit_q_to_state_and_integrate_are_the_checked_conversions(robot):
    """The unchecked conversion of the tick gives the same state as `q_to_state` for what `integrate` returns."""
    rng = np.random.default_rng(8)
    for _ in range(5):
        q = pin.randomConfiguration(robot.model)
        q[:3] = rng.normal(size=3)
        v = rng.normal(scale=0.1, size=robot.nv)
        q2 = robot.integrate(q, v)
        np.testing.assert_allclose(q2, pin.integrate(robot.model, q, v), atol=0)
        np.testing.assert_allclose(robot.unit_q_to_state(q2), robot.q_to_state(q2), atol=1e-14)
