"""MuJoCo simulation of Talos and G1: same kinematics as Pinocchio, standing, sensors, pushes, pictures."""

from __future__ import annotations

import time

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from sotshell.robots.model import load_robot
from sotshell.robots.sim.simulation import Simulation

ROBOTS = ["talos", "g1"]


@pytest.fixture(scope="module", params=ROBOTS)
def sim(request):
    s = Simulation(load_robot(request.param))
    yield s
    s.close()


def stand(sim: Simulation, seconds: float) -> None:
    for _ in range(round(seconds / sim.tick)):
        sim.step_tick()


def random_q(robot, rng) -> np.ndarray:
    s = np.empty(robot.nv)
    s[:3] = rng.uniform(-1, 1, 3)
    s[3:6] = rng.uniform(-1, 1, 3)
    s[6:] = rng.uniform(robot.lower_limits_state[6:], robot.upper_limits_state[6:])
    return robot.state_to_q(s)


def test_model_matches_description(sim):
    m, robot = sim.model, sim.robot
    d = robot.description
    assert (m.nq, m.nv, m.nu) == (robot.nq, robot.nv, robot.njoints)
    assert m.body_mass.sum() == pytest.approx(robot.mass, rel=1e-9)
    assert m.opt.timestep == pytest.approx(d.simulator.timestep)
    # Talos: implicitfast; G1: discrete (its servos' damping in the contact solve, robots/g1.toml)
    integrator = {"talos": mujoco.mjtIntegrator.mjINT_IMPLICITFAST, "g1": mujoco.mjtIntegrator.mjINT_DISCRETE}
    assert m.opt.integrator == integrator[robot.name]
    cones = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}
    assert m.opt.cone == cones[d.contact.cone]
    assert (m.opt.impratio, m.opt.noslip_iterations) == (d.contact.impratio, d.contact.noslip_iterations)
    # the soles and the floor: G1's stiffer contact impedance (its feet do not creep), Talos's MuJoCo's default
    solimp = d.contact.solimp or (0.9, 0.95, 0.001, 0.5, 2.0)
    np.testing.assert_allclose(m.geom_solimp[[*sim.mj.sole_geoms, sim.mj.floor_geom]], [solimp] * 3)
    assert (d.contact.solimp is None) == (robot.name == "talos")
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], d.servo.kp)
    np.testing.assert_allclose(m.actuator_biasprm[:, 2], -d.servo.kv)
    assert np.all(m.dof_armature[6:] == d.servo.armature)
    # actuators follow Pinocchio's joint order
    assert [m.joint(m.actuator_trnid[i, 0]).name for i in range(m.nu)] == list(robot.actuated_joint_names)
    # no self-collisions: robot geoms never have conaffinity; the soles are condim 6 boxes
    floor = sim.mj.floor_geom
    robot_geoms = [g for g in range(m.ngeom) if g != floor]
    assert np.all(m.geom_conaffinity[robot_geoms] == 0)
    for g in sim.mj.sole_geoms:
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX and m.geom_condim[g] == 6
        np.testing.assert_allclose(2 * m.geom_size[g], d.feet.sole_size)


def test_forward_kinematics_matches_pinocchio(sim):
    """Map q by joint name into qpos: every named frame and every link lands where Pinocchio puts it."""
    robot, m = sim.robot, sim.model
    d = mujoco.MjData(m)
    pd = robot.model.createData()
    rng = np.random.default_rng(7)
    links = [(f.name, i) for i, f in enumerate(robot.model.frames) if f.type == pin.FrameType.BODY]
    for _ in range(3):
        q = random_q(robot, rng)
        sim.mj.q_to_qpos(q, d.qpos)
        mujoco.mj_kinematics(m, d)
        pin.framesForwardKinematics(robot.model, pd, q)
        for alias, site in sim.mj.frame_sites.items():
            ref = pd.oMf[robot.joint_id(alias)]
            assert np.linalg.norm(d.site_xpos[site] - ref.translation) < 1e-6, alias
            np.testing.assert_allclose(d.site_xmat[site].reshape(3, 3), ref.rotation, atol=1e-6)
        for name, fid in links:
            bid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
            assert bid > 0, name
            assert np.linalg.norm(d.xpos[bid] - pd.oMf[fid].translation) < 1e-6, name
        np.testing.assert_allclose(sim.mj.qpos_to_q(d.qpos), q, atol=1e-12)


def sole_clearance(sim: Simulation) -> list[float]:
    """Signed distances of the sole boxes to the floor (MuJoCo's own collision distance)."""
    fromto = np.zeros(6)
    return [
        mujoco.mj_geomDistance(sim.model, sim.data, g, sim.mj.floor_geom, 1.0, fromto)
        for g in sim.mj.sole_geoms
    ]


def test_reset_puts_soles_on_the_floor(sim):
    sim.reset()
    assert sim.time == 0.0
    assert min(sole_clearance(sim)) == pytest.approx(0.0, abs=1e-6)
    assert max(sole_clearance(sim)) < 5e-4  # both feet down (Talos' half-sitting soles are 1.7 mrad off flat)
    for name in ("left_foot", "right_foot"):
        assert abs(sim.frame_position(name)[2]) < 5e-4
    np.testing.assert_allclose(sim.data.ctrl, sim.robot.reference_q[7:])
    q = sim.measured_q()
    np.testing.assert_allclose(np.delete(q, 2), np.delete(sim.robot.reference_q, 2), atol=1e-12)
    assert q[2] == pytest.approx(sim.robot.reference_q[2], abs=5e-4)
    assert np.all(sim.measured_v() == 0)


def test_reset_other_posture_lowest_sole_on_floor(sim):
    robot = sim.robot
    q = robot.reference_q.copy()
    q[2] += 0.3  # floating in the air: reset puts it down
    sim.reset(q)
    assert min(sole_clearance(sim)) == pytest.approx(0.0, abs=1e-6)
    sim.reset()


def test_stands_with_reference_targets(sim):
    seconds = 5.0 if sim.robot.name == "talos" else 3.0
    sim.reset()
    start = sim.base_height()
    stand(sim, seconds)
    assert sim.time == pytest.approx(seconds)
    assert abs(sim.base_height() - start) < 0.02
    assert not sim.has_fallen()
    q = sim.measured_q()
    assert np.max(np.abs(q[7:] - sim.robot.reference_q[7:])) < 0.03
    assert np.linalg.norm(q[:2] - sim.robot.reference_q[:2]) < 0.01
    # both stand still (G1 rocked at 3.5 Hz, up to 0.09 rad/s of base pitch rate, under implicitfast: its
    # servos' damping was not in the contact solve, robots/g1.toml [servo])
    assert np.max(np.abs(sim.measured_v())) < 0.01


def test_feet_carry_the_weight_and_zmp_between_feet(sim):
    sim.reset()
    stand(sim, 1.0)
    weight = sim.robot.mass * 9.81
    lleg, rleg = sim.wrench("lleg"), sim.wrench("rleg")
    assert lleg.shape == (6,)
    assert lleg[2] > 0.1 * weight and rleg[2] > 0.1 * weight
    assert lleg[2] + rleg[2] == pytest.approx(weight, rel=0.05)
    assert abs(lleg[0] + rleg[0]) < 0.02 * weight and abs(lleg[1] + rleg[1]) < 0.02 * weight
    zmp = sim.zmp()
    lf, rf = sim.frame_position("left_foot"), sim.frame_position("right_foot")
    half = sim.robot.description.feet.length / 2
    assert zmp[2] == 0.0
    assert rf[1] < zmp[1] < lf[1]
    assert min(lf[0], rf[0]) - half < zmp[0] < max(lf[0], rf[0]) + half
    # the ZMP is the centre of pressure of the contact forces (computed independently from the contacts)
    m, d = sim.model, sim.data
    f6 = np.zeros(6)
    num, den = np.zeros(2), 0.0
    for i in range(d.ncon):
        c = d.contact[i]
        mujoco.mj_contactForce(m, d, i, f6)
        fz = f6[0] * c.frame[2]  # normal force along world z (the contact normal is vertical on the floor)
        num += fz * c.pos[:2]
        den += fz
    np.testing.assert_allclose(zmp[:2], num / den, atol=3e-3)


def test_wrist_sensors_read_the_hands_weight(sim):
    sim.reset()
    stand(sim, 0.2)
    for name in ("larm", "rarm"):
        w = sim.wrench(name)
        site = sim.mj.ft_sites[name]
        world = sim.data.site_xmat[site].reshape(3, 3) @ w[:3]
        body = sim.model.site_bodyid[site]
        hand = sim.model.body_subtreemass[body] * 9.81
        # the hand pulls the wrist down with its weight
        assert world[2] == pytest.approx(-hand, rel=0.05, abs=0.05)
    with pytest.raises(ValueError, match="unknown force sensor 'head'"):
        sim.wrench("head")


def test_zmp_is_zero_when_airborne(sim):
    q = sim.robot.reference_q.copy()
    sim.reset(q)
    sim.data.qpos[sim.mj.root_qpos + 2] += 1.0  # lift it, one step of free fall
    sim.step_tick()
    assert np.all(sim.zmp() == 0.0)
    sim.reset()


def test_attitude_and_imu(sim):
    robot = sim.robot
    s = robot.reference_state.copy()
    s[3:6] = [0.1, -0.05, 0.7]
    sim.reset(robot.state_to_q(s))
    rot = sim.attitude()
    np.testing.assert_allclose(rot, pin.rpy.rpyToMatrix(*s[3:6]), atol=1e-9)
    out = np.zeros((3, 3))
    assert sim.attitude(out=out) is out
    sim.reset()
    stand(sim, 1.0)  # G1 sways on its ankles at 5 Hz for a while after the reset
    # standing still: the accelerometer reads the floor's support, +g along the upright base's z axis
    np.testing.assert_allclose(sim.accelerometer(), [0.0, 0.0, 9.81], atol=0.1)
    np.testing.assert_allclose(sim.gyro(), 0.0, atol=1e-2)
    np.testing.assert_allclose(sim.attitude(), np.eye(3), atol=5e-3)


def test_measured_velocity_in_pinocchio_convention(sim):
    """Pinocchio's free-flyer velocity is in the base frame (MuJoCo's linear part is in the world frame)."""
    robot = sim.robot
    s = robot.reference_state.copy()
    s[5] = 1.0  # yawed, so that world and base frames differ
    sim.reset(robot.state_to_q(s))
    sim.push("chest", np.array([60.0, 40.0, 0.0]), 0.1)
    for _ in range(10):
        sim.step_tick()
    q0, v0 = sim.measured_q(), sim.measured_v()
    h = sim.model.opt.timestep
    mujoco.mj_step(sim.model, sim.data)
    q1, v1 = sim.measured_q(), sim.measured_v()
    # the step integrates the new velocity: p1 = p0 + h R1 v_lin, R1 = R0 exp(h w), joints q1 = q0 + h v
    r0, r1 = (pin.Quaternion(q[3:7]).toRotationMatrix() for q in (q0, q1))
    assert np.linalg.norm(v1[:3]) > 1e-3 and np.linalg.norm(v0[:3]) > 1e-3
    np.testing.assert_allclose(r1.T @ (q1[:3] - q0[:3]) / h, v1[:3], atol=1e-9)
    np.testing.assert_allclose(pin.log3(r0.T @ r1) / h, v1[3:6], atol=1e-7)
    np.testing.assert_allclose((q1[7:] - q0[7:]) / h, v1[6:], atol=1e-9)
    sim.reset()


def test_push_moves_the_base_then_stops(sim):
    sim.reset()
    stand(sim, 0.3)
    base0 = sim.measured_q()[:3]
    sim.push("chest", np.array([40.0, 0.0, 0.0]), 0.2)
    bid = sim.body_id("chest")
    assert np.all(sim.data.xfrc_applied[bid, :3] == [40.0, 0.0, 0.0])
    moved = 0.0
    for _ in range(round(0.2 / sim.tick)):
        sim.step_tick()
        moved = max(moved, sim.measured_q()[0] - base0[0])
    assert np.all(sim.data.xfrc_applied[bid] == 0.0)  # cleared after 0.2 s
    for _ in range(100):
        sim.step_tick()
        moved = max(moved, sim.measured_q()[0] - base0[0])
    assert moved > 2e-3  # pushed forward by millimetres
    assert not sim.has_fallen()


def test_hard_push_fallen_robot_lies_on_the_floor(sim):
    sim.reset()
    sim.push("chest", [300.0, 0.0, 0.0], 0.3)
    stand(sim, 3.0)
    assert sim.has_fallen()
    assert 0.0 < sim.base_height() < sim.robot.description.fall_height  # on the floor, not through it
    sim.reset()


def test_push_errors(sim):
    with pytest.raises(ValueError, match=r"unknown body 'chset'.*chest"):
        sim.push("chset", [1.0, 0.0, 0.0], 0.1)
    with pytest.raises(ValueError, match="3 components"):
        sim.push("chest", [1.0, 0.0], 0.1)
    with pytest.raises(ValueError, match="positive duration"):
        sim.push("chest", [1.0, 0.0, 0.0], 0.0)
    link = sim.robot.description.root_link
    assert sim.body_id(link) == sim.mj.root_body


def test_set_targets_clips_to_joint_limits(sim):
    robot = sim.robot
    q = robot.reference_q.copy()
    q[7:] = robot.upper_limits_q[7:] + 1.0
    sim.set_targets(q)
    np.testing.assert_allclose(sim.data.ctrl, robot.upper_limits_q[7:])
    q[7:] = robot.lower_limits_q[7:] - 1.0
    sim.set_targets(q)
    np.testing.assert_allclose(sim.data.ctrl, robot.lower_limits_q[7:])
    with pytest.raises(ValueError, match=f"size {robot.nq}"):
        sim.set_targets(np.zeros(robot.nv))
    sim.reset()


def test_servo_tracks_a_new_target(sim):
    """Lift an arm joint: the measured joint follows the target within the servo's stiffness."""
    robot = sim.robot
    sim.reset()
    k = next(i for i, n in enumerate(robot.actuated_joint_names) if "elbow" in n or "arm_left_4" in n)
    q = robot.reference_q.copy()
    q[7 + k] = np.clip(q[7 + k] - 0.3, robot.lower_limits_q[7 + k], robot.upper_limits_q[7 + k])
    sim.set_targets(q)
    stand(sim, 0.5)
    assert sim.measured_q()[7 + k] == pytest.approx(q[7 + k], abs=0.01)
    sim.reset()


def test_tick_time(sim):
    """Report the physics cost of one tick (standing); a loose bound catches a mis-configured model."""
    sim.reset()
    stand(sim, 0.1)
    n = 400
    t0 = time.perf_counter()
    for _ in range(n):
        sim.step_tick()
    per_tick = (time.perf_counter() - t0) / n
    print(f"\n{sim.robot.name}: step_tick {per_tick * 1e6:.0f} us")
    assert per_tick < 2e-3


def test_snapshot_writes_a_png(sim, tmp_path, renderer):
    sim.reset()
    path = sim.snapshot(tmp_path / "robot.png", width=320, height=240)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 1000
    img = sim.render(320, 240)
    assert img.shape == (240, 320, 3) and img.std() > 5  # not a blank picture
    with pytest.raises(ValueError, match="does not exist"):
        sim.snapshot(tmp_path / "missing" / "x.png")
