"""The Stabilizer's foot compliance: each loaded sole tilts so that its measured CoP follows the desired one;
the gains are the robot's (robots/*.toml [stabilizer], [walking])."""

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from sotshell.robots.description import load_description

EYE = "[4,4]((1,0,0,{x}),(0,1,0,{y}),(0,0,1,0),(0,0,0,1))"


def stabilizer(robot: str = "g1", kfoot: float = 2.0, phase: int = 0, footroll: float = 1.0) -> Interpreter:
    """A Stabilizer alone, its feet fed by hand; the compliance about both axes (footroll 1) unless told: the law
    under test, whatever the robot walks with (G1 and Talos: the pitch axis only)."""
    it = Interpreter(robot=robot)
    it.execute(f"""new Stabilizer stab
set stab.kfoot {kfoot}
set stab.footroll {footroll}
set stab.footrecovery 1000
set stab.leftfootref {EYE.format(x=0.0, y=0.1)}
set stab.rightfootref {EYE.format(x=0.0, y=-0.1)}
set stab.zmpref [3](0,0,0)
set stab.contactphase {phase}""")
    return it


def wrench(fz: float, cop_x: float, cop_y: float, offset: tuple[float, float, float]) -> str:
    """The ankle sensor's reading (force, torque at the sensor, in the sole's axes) of a vertical load fz
    whose centre of pressure is (cop_x, cop_y) in the sole frame."""
    ox, oy, oz = offset
    r = np.array([cop_x - ox, cop_y - oy, -oz])
    tau = np.cross(r, [0.0, 0.0, fz])
    return f"[6](0,0,{fz},{tau[0]},{tau[1]},{tau[2]})"


def feed(it: Interpreter, left: tuple[float, float, float], right: tuple[float, float, float], ticks: int) -> None:
    feed_from(it, left, right, 1, ticks)


def feed_from(it: Interpreter, left: tuple[float, float, float], right: tuple[float, float, float],
              t0: int, t1: int) -> None:
    """The ankles measure these (Fz, CoP x, y) from tick t0 to t1, the corrected feet read each tick."""
    desc = load_description(it.session.robot)
    lo, ro = desc.ft_sensor("lleg").offset, desc.ft_sensor("rleg").offset
    it.execute(f"set stab.forceLLEG {wrench(*left, lo)}\nset stab.forceRLEG {wrench(*right, ro)}")
    corrected(it, t0, t1)


def test_measured_cops_are_read_from_the_ankle_wrenches():
    it = stabilizer()
    feed(it, (160.0, 0.03, -0.01), (160.0, -0.02, 0.005), 40)
    cop = it.value("stab.copmeasured", 40)
    assert cop == pytest.approx([0.03, -0.01, -0.02, 0.005], abs=1e-4)


def test_a_toe_loaded_foot_turns_toe_up_and_an_edge_loaded_one_lifts_that_edge():
    it = stabilizer()
    feed(it, (160.0, 0.03, 0.0), (160.0, 0.0, 0.02), 100)  # left on its toe, right on its left edge
    roll_l, pitch_l, roll_r, pitch_r = it.value("stab.footangles", 100)
    assert pitch_l < -1e-3 and abs(roll_l) < 1e-6  # toe up: the sole's x axis points up
    assert roll_r > 1e-3 and abs(pitch_r) < 1e-6
    m = it.value("stab.leftfootrefcorrected", 100)
    assert m[2, 0] > 0 and np.allclose(m[:3, 3], [0.0, 0.1, 0.0])  # rotated about the sole frame, not moved
    assert np.allclose(m[:3, :3] @ m[:3, :3].T, np.eye(3))


def test_footroll_weights_the_roll_axis_and_zero_leaves_it_flat():
    """footroll 0 (Talos's): an edge-loaded sole stays flat across, a toe-loaded one still turns toe up; 0.5: the
    roll goes half as fast as with 1."""
    rolls = []
    for weight in (0.0, 0.5, 1.0):
        it = stabilizer()
        it.execute(f"set stab.footroll {weight}")
        feed(it, (160.0, 0.03, 0.0), (160.0, 0.0, 0.02), 50)  # left on its toe, right on its left edge
        _, pitch_l, roll_r, _ = it.value("stab.footangles", 50)
        assert pitch_l < -1e-3
        rolls.append(roll_r)
    assert rolls[0] == 0.0 and rolls[2] > 1e-3
    assert rolls[1] == pytest.approx(0.5 * rolls[2], rel=1e-9)


def test_double_support_only_corrects_along_the_foot_and_the_angle_is_bounded():
    it = stabilizer(kfoot=50.0)
    it.execute("set stab.maxfootangle 0.05")
    feed(it, (160.0, 0.0, 0.03), (160.0, 0.05, 0.0), 400)
    roll_l, pitch_l, roll_r, pitch_r = it.value("stab.footangles", 400)
    assert roll_l > 0  # the side of a foot still follows the centre of the sole
    assert pitch_r == pytest.approx(-0.05)


def test_an_unloaded_or_swinging_foot_is_left_flat():
    it = stabilizer(phase=1)  # left support: the right foot swings
    feed(it, (320.0, 0.03, 0.0), (0.0, 0.0, 0.0), 50)
    _, pitch_l, roll_r, pitch_r = it.value("stab.footangles", 50)
    assert pitch_l < 0 and roll_r == 0.0 and pitch_r == 0.0


def test_off_without_gain_or_sensors_and_when_stopped():
    it = stabilizer(kfoot=0.0)
    feed(it, (160.0, 0.03, 0.0), (160.0, 0.03, 0.0), 20)
    assert np.all(it.value("stab.footangles", 20) == 0.0)
    it = stabilizer(kfoot=2.0)
    it.execute("stab.stop")
    feed(it, (160.0, 0.03, 0.0), (160.0, 0.03, 0.0), 20)
    assert np.all(it.value("stab.footangles", 20) == 0.0)
    assert np.allclose(it.value("stab.leftfootrefcorrected", 20)[:3, 3], [0.0, 0.1, 0.0])


def test_negative_gain_is_refused():
    with pytest.raises(SotError, match="kfoot"):
        stabilizer().execute("set stab.kfoot -1")


def test_the_robots_gains_and_step_plan():
    g1 = Interpreter(robot="g1")
    g1.execute("new Stabilizer stab")
    assert g1.value("stab.kfoot") == 0.5 and g1.value("stab.kdcm") == 0.0
    assert g1.variables["step_length"] == "0.15" and g1.variables["step_width"] == "0.237"
    talos = Interpreter(robot="talos")
    talos.execute("new Stabilizer stab")
    assert talos.value("stab.kfoot") == 0.3 and talos.value("stab.kdcm") == 0.5
    # both robots' soles comply about the pitch axis only (G1 since stop 46: about the roll axis it rolled over its
    # stance sole's outer edge when pushed toward it)
    assert talos.value("stab.footroll") == 0.0 and g1.value("stab.footroll") == 0.0
    assert talos.variables["step_width"] == "0.17"


def test_a_walking_table_with_an_unknown_key_is_refused(tmp_path):
    src = load_description("g1").source.read_text().replace("step_height = 0.06", "step_hieght = 0.06")
    f = tmp_path / "g1x.toml"
    f.write_text(src)
    with pytest.raises(ValueError, match="walking: unknown step_hieght"):
        load_description(str(f))


def tilted(robot: str = "talos", roll: float = 0.04, phase: int = -1) -> Interpreter:
    """A stabilizer whose base is rolled by `roll` (the robot rocked onto a sole's edge), the feet 0.2 m apart."""
    it = stabilizer(robot=robot, kfoot=0.0, phase=phase)
    c, s = np.cos(roll), np.sin(roll)
    it.execute(f"set stab.attitude [3,3]((1,0,0),(0,{c},{-s}),(0,{s},{c}))\n"
               "set stab.landingrecovery 0.1\nset stab.landingdeadband 0")
    return it


def corrected(it: Interpreter, t0: int, t1: int) -> tuple[np.ndarray, np.ndarray]:
    for t in range(t0, t1 + 1):
        left = it.value("stab.leftfootrefcorrected", t)
        right = it.value("stab.rightfootrefcorrected", t)
    return left, right


def test_the_swing_foot_lands_on_the_floor_the_tilted_robot_stands_on():
    """Rolled 0.04 rad on the right sole (its left side up), the left swing foot is brought down and turned about
    the stance sole so that it meets the real floor; the stance foot is left alone. After touch-down the landed
    foot lets the tilt go with `landingrecovery` (the double support rights the robot)."""
    it = tilted()
    left, right = corrected(it, 1, 400)  # 2 s: 20 time constants
    assert left[:3, 3] == pytest.approx([0.0, 0.2 * np.cos(0.04) - 0.1, -0.2 * np.sin(0.04)], abs=1e-6)
    rx = np.array([[1, 0, 0], [0, np.cos(0.04), np.sin(0.04)], [0, -np.sin(0.04), np.cos(0.04)]])
    assert left[:3, :3] == pytest.approx(rx, abs=1e-6)  # the sole parallel to the real floor
    assert np.array_equal(right, np.array(EYE_M(0.0, -0.1)))
    # fades in from lift-off: after one time constant, about 63 % of it
    it = tilted()
    left, _ = corrected(it, 1, 20)
    assert left[2, 3] / (-0.2 * np.sin(0.04)) == pytest.approx(1 - np.exp(-1.0), abs=0.03)
    # touch-down (double support): released, 37 % left after one time constant
    it = tilted()
    corrected(it, 1, 400)
    it.execute("set stab.contactphase 0")
    left, _ = corrected(it, 401, 420)
    assert left[2, 3] / (-0.2 * np.sin(0.04)) == pytest.approx(np.exp(-1.0), abs=0.03)
    left, _ = corrected(it, 421, 800)
    assert np.array_equal(left, np.array(EYE_M(0.0, 0.1)))


def test_the_landing_tilt_is_off_at_zero_when_stopped_and_refuses_a_negative_weight():
    it = tilted()
    it.execute("set stab.landingtilt 0")
    left, _ = corrected(it, 1, 100)
    assert np.array_equal(left, np.array(EYE_M(0.0, 0.1)))
    it = tilted()
    it.execute("stab.stop")
    left, _ = corrected(it, 1, 100)
    assert np.array_equal(left, np.array(EYE_M(0.0, 0.1)))
    it = tilted()
    left, _ = corrected(it, 1, 100)
    assert left[2, 3] < -1e-3
    it.execute("stab.stop")  # stopped while tilted: the references at once
    left, _ = corrected(it, 101, 101)
    assert np.array_equal(left, np.array(EYE_M(0.0, 0.1)))
    it = tilted()
    it.execute("set stab.landingtilt 0.5")
    left, _ = corrected(it, 1, 400)
    assert left[2, 3] == pytest.approx(-0.2 * np.sin(0.02), abs=1e-6)
    it = tilted()
    it.execute("set stab.landingdeadband 0.03")  # only the tilt beyond the walk's own rocking is undone
    left, _ = corrected(it, 1, 400)
    assert left[2, 3] == pytest.approx(-0.2 * np.sin(0.01), abs=1e-6)
    it.execute("set stab.landingdeadband 0.05")
    left, _ = corrected(it, 401, 800)
    assert left == pytest.approx(np.array(EYE_M(0.0, 0.1)), abs=1e-10)
    with pytest.raises(SotError, match="landingtilt"):
        it.execute("set stab.landingtilt -1")
    with pytest.raises(SotError, match="landingrecovery"):
        it.execute("set stab.landingrecovery 0")
    assert dict(load_description("talos").stabilizer)["landingtilt"] == 1.0  # the robot's gains
    assert dict(load_description("talos").stabilizer)["landingdeadband"] == 0.01


def EYE_M(x: float, y: float) -> list[list[float]]:  # noqa: N802 (the EYE literal's matrix)
    return [[1.0, 0.0, 0.0, x], [0.0, 1.0, 0.0, y], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]


def descending(robot: str = "talos", speed: float = 0.1) -> Interpreter:
    """A stabilizer whose left foot has just landed (a tick of right stance, then a double support), the ZMP
    reference on the left sole, the landing tilt off."""
    it = stabilizer(robot=robot, kfoot=0.0, phase=-1)
    it.execute(f"set stab.landingtilt 0\nset stab.landingdescent {speed}\nset stab.landingrecovery 0.1\n"
               f"set stab.zmpref [3](0,0.1,0)")
    feed(it, (0.0, 0.0, 0.0), (800.0, 0.0, 0.0), 1)
    it.execute("set stab.contactphase 0")
    return it


def test_a_landed_foot_that_carries_nothing_goes_down_until_it_touches():
    """In the double support after its swing, a left foot that carries nothing while the ZMP reference gives it
    the weight (above the real floor) goes down at `landingdescent` after 20 ms, `landingdepth` at most; once it
    carries weight its offset goes with `landingrecovery`. A foot that carries its share, a bounce of a tick, a
    ZMP reference on the other foot, the foot that did not swing, or a stopped stabilizer: nothing moves."""
    it = descending()
    feed_from(it, (0.0, 0.0, 0.0), (800.0, 0.0, 0.0), 2, 25)  # 4 ticks (20 ms) of nothing, then 21 ticks down
    left, right = corrected(it, 25, 25)
    assert left[2, 3] == pytest.approx(-0.1 * 0.005 * 21, abs=1e-9)
    assert np.array_equal(right, np.array(EYE_M(0.0, -0.1)))
    assert np.array_equal(left[:3, :3], np.eye(3)) and left[:2, 3] == pytest.approx([0.0, 0.1])
    feed_from(it, (400.0, 0.0, 0.0), (400.0, 0.0, 0.0), 26, 45)  # touched: let go, 37 % after 0.1 s
    left, _ = corrected(it, 45, 45)
    assert left[2, 3] == pytest.approx(-0.1 * 0.005 * 21 * (1 - 0.05) ** 20, abs=1e-9)
    left, _ = corrected(it, 46, 700)
    assert np.array_equal(left, np.array(EYE_M(0.0, 0.1)))
    it = descending()
    feed_from(it, (0.0, 0.0, 0.0), (800.0, 0.0, 0.0), 2, 400)  # never touching: 2 cm at most
    assert corrected(it, 400, 400)[0][2, 3] == pytest.approx(-0.02)
    for loads, zmp in ((((400.0, 0, 0), (400.0, 0, 0)), "0.1"), (((0.0, 0, 0), (800.0, 0, 0)), "-0.1")):
        it = descending()
        it.execute(f"set stab.zmpref [3](0,{zmp},0)")
        feed_from(it, *loads, 2, 100)
        left, right = corrected(it, 100, 100)
        assert np.array_equal(left, np.array(EYE_M(0.0, 0.1))) and np.array_equal(right, np.array(EYE_M(0.0, -0.1)))
    it = descending()  # the right foot did not swing: unloaded, it stays (it lifts next)
    it.execute("set stab.zmpref [3](0,-0.1,0)")
    feed_from(it, (800.0, 0.0, 0.0), (0.0, 0.0, 0.0), 2, 100)
    assert np.array_equal(corrected(it, 100, 100)[1], np.array(EYE_M(0.0, -0.1)))
    it = descending()
    feed_from(it, (0.0, 0.0, 0.0), (800.0, 0.0, 0.0), 2, 4)  # a bounce of 3 ticks
    feed_from(it, (400.0, 0.0, 0.0), (400.0, 0.0, 0.0), 5, 50)
    assert np.array_equal(corrected(it, 50, 50)[0], np.array(EYE_M(0.0, 0.1)))
    it = descending()
    feed_from(it, (0.0, 0.0, 0.0), (800.0, 0.0, 0.0), 2, 40)
    it.execute("stab.stop")
    assert np.array_equal(corrected(it, 41, 41)[0], np.array(EYE_M(0.0, 0.1)))
    with pytest.raises(SotError, match="landingdescent"):
        it.execute("set stab.landingdescent -1")
    assert dict(load_description("talos").stabilizer)["landingdescent"] == 0.1  # the robot's gains



def test_the_feet_heights_part_on_their_loads_in_a_double_support():
    """Foot force difference control (`forcedifference`, G1's 0.05 m/s): in a double support whose ZMP reference
    is between the soles, the foot that carries more than the plan gives it goes up and the other down, each by
    half of gain x dt x (the loads' difference over their sum, less the plan's) a tick, within `landingdepth`;
    loads as planned, a single support or a stopped stabilizer: the offset goes back with
    `forcedifferencerecovery`. Off (Talos: 0), nothing moves."""
    it = stabilizer(kfoot=0.0)
    it.execute("set stab.landingtilt 0\nset stab.landingdescent 0\nset stab.forcedifferencerecovery 1000")
    assert dict(load_description("g1").stabilizer)["forcedifference"] == 0.05  # the robot's gain
    feed(it, (600.0, 0.0, 0.0), (200.0, 0.0, 0.0), 11)  # the left foot carries 3/4, the plan 1/2
    left, right = corrected(it, 11, 11)
    step = 0.05 * 0.005 * 0.5  # a tick: gain x dt x ((600 - 200) / 800 - 0) ...
    rec = 1.0 - 0.005 / 1000  # ... less the decay of the offset
    z = sum(step * rec ** k for k in range(11))  # (left - right, half on each foot)
    assert left[2, 3] == pytest.approx(0.5 * z, rel=1e-9) and right[2, 3] == pytest.approx(-0.5 * z, rel=1e-9)
    assert np.array_equal(left[:3, :3], np.eye(3)) and left[:2, 3] == pytest.approx([0.0, 0.1])
    feed_from(it, (600.0, 0.0, 0.0), (200.0, 0.0, 0.0), 12, 2000)  # never levelled: 2 cm apart at most
    left, right = corrected(it, 2000, 2000)
    assert left[2, 3] - right[2, 3] == pytest.approx(0.02)
    it.execute("set stab.contactphase 1\nset stab.forcedifferencerecovery 0.1")  # a single support: let go
    left, right = corrected(it, 2001, 3000)
    assert left[2, 3] == 0.0 and right[2, 3] == 0.0
    it = stabilizer(kfoot=0.0)
    it.execute("set stab.landingtilt 0\nset stab.landingdescent 0\nset stab.zmpref [3](0,0.05,0)")
    feed(it, (600.0, 0.0, 0.0), (200.0, 0.0, 0.0), 100)  # the plan gives the left foot 3/4 too: nothing
    assert np.array_equal(corrected(it, 100, 100)[0], np.array(EYE_M(0.0, 0.1)))
    talos = stabilizer(robot="talos", kfoot=0.0)
    talos.execute("set stab.landingtilt 0\nset stab.landingdescent 0")
    feed(talos, (600.0, 0.0, 0.0), (200.0, 0.0, 0.0), 100)
    assert np.array_equal(corrected(talos, 100, 100)[0], np.array(EYE_M(0.0, 0.1)))
    with pytest.raises(SotError, match="forcedifference"):
        it.execute("set stab.forcedifference -1")
