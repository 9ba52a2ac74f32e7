"""The simulated robot (`Device` on MuJoCo): standing, reaching, pushes, the loop, pacing, safety, video."""

from __future__ import annotations

import json
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

ROOT = Path(__file__).resolve().parents[1]
DEMOS = ROOT / "demos"


class Shell:
    """An interpreter whose printed lines (from any thread) are kept in `lines`."""

    def __init__(self, robot: str = "talos", **settings) -> None:
        self.lines: list[str] = []
        self._lock = threading.Lock()
        self.it = Interpreter(robot=robot, sink=self._sink, settings=settings)

    def _sink(self, text: str) -> None:
        with self._lock:
            self.lines.append(text)

    def __call__(self, text: str, filename: str = "t.sot") -> str:
        return self.it.execute(text, filename)

    @property
    def pool(self):
        return self.it.pool

    @property
    def dev(self):
        return self.it.pool.entities["OpenHRP"]

    def text(self) -> str:
        with self._lock:
            return "\n".join(self.lines)

    def close(self) -> None:
        for e in list(self.it.pool.entities.values()):
            e.on_destroy()


@pytest.fixture
def shell():
    made: list[Shell] = []

    def make(robot: str = "talos", **settings) -> Shell:
        s = Shell(robot, **settings)
        made.append(s)
        return s

    yield make
    for s in made:
        s.close()


def stand_graph() -> str:
    """The graph of demos/stand.sot without its `play`: feet, CoM, posture on the device."""
    text = (DEMOS / "stand.sot").read_text()
    return text[text.index("new Device OpenHRP"): text.index("OpenHRP.play")]


def constant_control(sh: Shell, values: str | None = None) -> None:
    """A device driven by a VectorConstant `u` (zero unless given)."""
    nv = sh.pool.entities["OpenHRP"].robot.nv if "OpenHRP" in sh.pool.entities else None
    if nv is None:
        sh("new Device OpenHRP")
        nv = sh.dev.robot.nv
    sh(f"new VectorConstant u\nu.resize {nv}\nplug u.out OpenHRP.control")
    if values:
        sh(f"u.set {values}")


# -- standing ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("robot", ["talos", "g1"])
def test_stand_demo_stays_up_10s(shell, robot):
    sh = shell(robot)
    sh.it.run_file(DEMOS / "stand.sot")
    dev = sh.dev
    s = dev.summary()
    start = float(dev.robot.reference_q[2])
    assert s["ticks"] == 2000 and s["sim_time_s"] == pytest.approx(10.0)
    assert not s["fell"]
    assert abs(s["base_height_min_m"] - start) < 0.02 and abs(s["base_height_final_m"] - start) < 0.02
    assert np.linalg.norm(s["base_xy_final_m"]) < 0.02
    # the measurements agree with a robot standing still on its two feet
    t = sh.pool.time
    weight = dev.robot.mass * 9.81
    fz = dev.signals["forceLLEG"](t)[2] + dev.signals["forceRLEG"](t)[2]
    assert fz == pytest.approx(weight, rel=0.03)
    assert dev.signals["forceLLEG"](t)[2] > 0.3 * weight and dev.signals["forceRLEG"](t)[2] > 0.3 * weight
    np.testing.assert_allclose(dev.signals["attitude"](t), np.eye(3), atol=0.02)
    zmp = dev.signals["zmp"](t)
    feet = [dev.sim.frame_position(f) for f in ("left_foot", "right_foot")]
    assert min(f[1] for f in feet) < zmp[1] < max(f[1] for f in feet)
    assert abs(zmp[0] - np.mean([f[0] for f in feet])) < 0.05
    measured, commanded = dev.signals["robotState"](t), dev.state(t)
    assert np.abs(measured[6:] - commanded[6:]).max() < 0.03  # the servos follow the integrated state
    # standing still: G1 too (it rocked at 3.5 Hz, up to 0.09 rad/s of base pitch rate, before its servos'
    # damping was in the contact solve: robots/g1.toml [servo], [simulator])
    assert np.abs(dev.signals["velocity"](t)).max() < (0.02 if robot == "g1" else 0.05)


@pytest.mark.parametrize("robot", ["talos", "g1"])
def test_reach_demo_hands_reach_their_targets(shell, robot):
    """Each `play` of demos/reach.sot: every active hand within 2 cm of its target, measured in MuJoCo."""
    sh = shell(robot)
    text = (DEMOS / "reach.sot").read_text()
    chunks, cur = [], []
    for line in text.splitlines():
        cur.append(line)
        if line.startswith("OpenHRP.play"):
            chunks.append("\n".join(cur))
            cur = []
    assert len(chunks) == 4
    for i, chunk in enumerate(chunks):
        sh(chunk, "reach.sot")
        dev = sh.dev
        sot = sh.pool.entities["sot"]
        both = sh.pool.entities["taskRh"] in sot.stack
        active = [("lh", "left_hand")] + ([("rh", "right_hand")] if both else [])
        assert len(active) == (2 if i == 3 else 1)
        for name, frame in active:
            target = sh.it.value(f"{name}Target.out")[:3, 3]
            start = sh.pool.entities[f"{name}Target"].in2.value[:3, 3]
            assert np.linalg.norm(target - start) > 0.1  # a real move
            err = np.linalg.norm(dev.sim.frame_position(frame) - target)
            assert err < 0.02, f"phase {i + 1}: {frame} is {100 * err:.1f} cm from its target"
        assert not dev.fell
    assert sh.dev.sim.base_height() > 0.9 * float(sh.dev.robot.reference_q[2])


@pytest.mark.parametrize("robot", ["talos", "g1"])
def test_push_demo_robot_stays_up(shell, robot):
    sh = shell(robot)
    sh.it.run_file(DEMOS / "push.sot")
    s = sh.dev.summary()
    assert not s["fell"] and s["ticks"] == 1800
    assert abs(s["base_height_final_m"] - float(sh.dev.robot.reference_q[2])) < 0.02


def test_pushes_move_the_robot(shell):
    """A push is a real force: the base moves while it lasts, and a huge one knocks the robot over."""
    sh = shell()
    constant_control(sh)
    sh("OpenHRP.play 20")
    x0 = sh.dev.sim.base_height(), sh.dev.sim.data.qpos[0]
    sh("OpenHRP.push chest 60 0 0 0.1\nOpenHRP.play 20")
    assert sh.dev.sim.data.qpos[0] > x0[1] + 1e-4
    with pytest.raises(SotError, match="unknown body 'nose'"):
        sh("OpenHRP.push nose 10 0 0 0.1")
    with pytest.raises(SotError, match="positive duration"):
        sh("OpenHRP.push chest 10 0 0 0")


# -- the loop ----------------------------------------------------------------------------------------------

def test_command_during_background_loop_applies_at_next_tick(shell, tmp_path):
    sh = shell()
    constant_control(sh)
    sh(f"new Tracer tr\ntr.add OpenHRP.state q\ntr.open {tmp_path} tr_ .dat\ntr.start")
    joint = 20  # a joint of the left arm (state index: 6 + 14)
    q0 = sh.dev.state.value[joint]
    sh("OpenHRP.start")
    assert sh.dev.running
    time.sleep(0.2)
    with sh.pool.lock:  # what the prompt does: the command runs between two ticks
        t_cmd = sh.pool.time
        sh(f"u.[] {joint} 0.5")
        assert sh.pool.time == t_cmd  # no tick ran inside the command
    time.sleep(0.2)
    sh("OpenHRP.stop")
    assert not sh.dev.running
    out = sh("echo the prompt still works")
    assert out == "the prompt still works"
    sh("tr.close")
    rows = np.loadtxt(tmp_path / "tr_q.dat")
    ticks, q = rows[:, 0].astype(int), rows[:, 1 + joint]
    assert ticks[0] < t_cmd < ticks[-1] - 10
    moved = ticks[np.abs(q - q0) > 1e-12]
    assert moved[0] == t_cmd + 1  # the first tick after the command uses it, not one later
    i = int(np.searchsorted(ticks, t_cmd + 1))
    assert q[i] - q[i - 1] == pytest.approx(0.5 * sh.dev.dt)


def test_realtime_play_is_paced_and_ends_at_the_right_tick(shell):
    """Real-time play of N ticks lasts at least N periods of the wall clock (a late tick only delays the next
    ones: it never shortens the run), ends at the right tick and counts every tick as paced. (How well it holds
    its period, late ticks and drift, is measured in benchmarks/bench_tick.py: a timed test flakes under load.)"""
    sh = shell()
    sh(stand_graph())
    sh("OpenHRP.play 20")  # warm up (first evaluations)
    sh("OpenHRP.realtime true")
    n, t_before = 200, sh.pool.time
    t0 = time.perf_counter()
    sh(f"OpenHRP.play {n}")
    wall = time.perf_counter() - t0
    s = sh.dev.summary()
    assert sh.pool.time == t_before + n and s["ticks"] == 20 + n
    assert wall >= n * sh.dev.dt
    assert s["paced_ticks"] == n and 0 <= s["late_ticks"] <= n
    assert s["wall_time_s"] >= n * sh.dev.dt  # the summary's wall clock includes the pacing
    assert not s["fell"]


def test_realtime_setting_from_the_command_line(shell):
    sh = shell(realtime=True)
    sh("new Device OpenHRP")
    assert sh.dev.realtime
    assert sh.dev.timestep() == "0.005"


def test_timestep_is_a_multiple_of_the_physics_step(shell):
    sh = shell()
    constant_control(sh)
    sh("OpenHRP.timestep 0.01")
    assert sh.dev.sim.substeps == 4 and sh.dev.dt == pytest.approx(0.01)
    sh("OpenHRP.play 10")
    assert sh.dev.summary()["sim_time_s"] == pytest.approx(0.1)
    with pytest.raises(SotError, match="multiple of the physics step"):
        sh("OpenHRP.timestep 0.003")


# -- safety at the device ----------------------------------------------------------------------------------

def test_nonfinite_control_is_held_and_said_once(shell):
    sh = shell()
    constant_control(sh)
    sh("OpenHRP.play 10")
    s0 = sh.dev.state.value.copy()
    sh("u.[] 20 nan\nu.[] 25 inf")
    sh("OpenHRP.play 100")
    np.testing.assert_array_equal(sh.dev.state.value, s0)  # the joints stay where they were
    assert sh.text().count("nan/inf") == 1
    assert sh.dev.summary()["nonfinite_control_ticks"] == 100
    assert not sh.dev.fell and abs(sh.dev.sim.base_height() - s0[2]) < 0.01
    sh("u.[] 20 0.5\nu.[] 25 0")
    sh("OpenHRP.play 10")
    assert "finite again" in sh.text()
    assert sh.dev.state.value[20] == pytest.approx(s0[20] + 10 * 0.5 * sh.dev.dt)


def test_velocity_and_position_limits_before_the_servos(shell):
    sh = shell()
    constant_control(sh)
    robot = sh.dev.robot
    j = 20
    vmax, upper = robot.velocity_limits[j], robot.upper_limits_state[j]
    sh(f"u.[] {j} 1000")
    s0 = sh.dev.state.value[j]
    sh("OpenHRP.play 1")
    assert sh.dev.state.value[j] - s0 == pytest.approx(vmax * sh.dev.dt)
    ticks = int(np.ceil((upper - s0) / (vmax * sh.dev.dt))) + 20
    sh(f"OpenHRP.play {ticks}")
    assert sh.dev.state.value[j] == upper
    assert sh.dev.sim.data.ctrl[j - 6] == upper
    text = sh.text()
    assert text.count("at its velocity limit") == 1 and text.count("at its position limit") == 1
    s = sh.dev.summary()
    assert s["velocity_limited_ticks"] == ticks + 1 and s["position_limited_ticks"] >= 19


def test_fall_is_detected_and_stops_play(shell):
    sh = shell()
    sh(stand_graph())
    sh("OpenHRP.play 10\nOpenHRP.push chest 1500 0 0 0.2")
    with pytest.raises(SotError) as info:
        sh("echo pushing\nOpenHRP.play 2000", "fall.sot")
    msg = info.value.format()
    assert "fall.sot:2:1" in msg and "OpenHRP.play stopped after" in msg and "the robot fell at tick" in msg
    s = sh.dev.summary()
    assert s["fell"] and 10 < s["fall_tick"] < 10 + 400
    assert s["base_height_min_m"] < sh.dev.robot.description.fall_height
    assert sh.pool.time == s["fall_tick"]  # play stopped right at the tick of the fall
    assert sh("OpenHRP.fallen") == "1"


def test_fall_stops_the_background_loop(shell):
    sh = shell()
    constant_control(sh)
    sh("OpenHRP.push chest 3000 0 0 0.1\nOpenHRP.start")
    deadline = time.perf_counter() + 5.0
    while sh.dev.running and time.perf_counter() < deadline:
        time.sleep(0.05)
    assert not sh.dev.running
    assert "fell" in (sh.dev.last_error or "") and "OpenHRP stopped: the robot fell" in sh.text()
    sh("OpenHRP.stop")
    assert sh("echo ok") == "ok"


def test_error_inside_a_tick_is_located_and_leaves_time_and_state(shell):
    sh = shell()
    sh("new Device OpenHRP")
    with pytest.raises(SotError) as info:
        sh("OpenHRP.play 5", "run.sot")
    assert "run.sot:1:1" in info.value.format() and "control is not plugged" in info.value.message
    sh("new VectorConstant u\nu.resize 3\nplug u.out OpenHRP.control")
    s0 = sh.dev.state.value.copy()
    with pytest.raises(SotError, match="control has size 3 but the state has size 38"):
        sh("OpenHRP.play 5")
    assert sh.pool.time == 0
    np.testing.assert_array_equal(sh.dev.state.value, s0)
    # the same error in the background loop: it holds (the robot stays in its servos) with one warning
    # naming it, goes on ticking, and recovers when the control is right
    sh("OpenHRP.start")
    deadline = time.perf_counter() + 2.0
    while sh.pool.time < 5 and time.perf_counter() < deadline:
        time.sleep(0.01)
    assert sh.dev.running and "control has size 3" in (sh.dev.hold_reason or "")
    assert sh.text().count("holding the last finite command") == 1 and "Traceback" not in sh.text()
    sh("u.resize 38")
    t = sh.pool.time
    while sh.pool.time < t + 3 and time.perf_counter() < deadline + 2:
        time.sleep(0.01)
    assert sh.dev.hold_reason is None and "computes again" in sh.text()
    sh("OpenHRP.stop")
    assert not sh.dev.fell


def test_set_places_the_robot_at_rest_on_the_floor(shell):
    sh = shell()
    constant_control(sh)
    sh("OpenHRP.play 50")
    state = np.array(sh.dev.robot.reference_state)
    state[2] += 0.3  # in the air: the robot is put down, soles on the floor
    state[0] += 1.0
    state[5] = 0.5  # turned
    vec = "[38](" + ",".join(repr(float(x)) for x in state) + ")"
    sh(f"OpenHRP.set {vec}")
    np.testing.assert_array_equal(sh.dev.state.value, state)
    sim = sh.dev.sim
    assert sim.base_height() == pytest.approx(sh.dev.robot.reference_q[2], abs=2e-3)
    assert sim.data.qpos[0] == pytest.approx(1.0) and np.all(sim.measured_v() == 0)
    t = sh.pool.time
    assert sh.dev.signals["robotState"](t)[5] == pytest.approx(0.5, abs=1e-9)
    sh("OpenHRP.play 200")
    assert not sh.dev.fell and abs(sim.base_height() - sh.dev.robot.reference_q[2]) < 0.01
    with pytest.raises(SotError, match="size 38"):
        sh("OpenHRP.set [3](0,0,0)")


# -- seeing it ---------------------------------------------------------------------------------------------

def test_snapshot_renders_offscreen(shell, tmp_path, renderer):
    sh = shell()
    sh("new Device OpenHRP")
    out = sh(f"OpenHRP.snapshot {tmp_path}/robot.png 160 120")
    assert "wrote" in out
    data = (tmp_path / "robot.png").read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000
    with pytest.raises(SotError, match=r"\.png"):
        sh(f"OpenHRP.snapshot {tmp_path}/robot.jpg")


def test_record_mp4(shell, tmp_path, renderer):
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    sh = shell()
    constant_control(sh)
    f = tmp_path / "run.mp4"
    assert "recording" in sh(f"OpenHRP.record {f} 30 160 120")
    sh("OpenHRP.play 100")  # 0.5 s: 15 frames at 30 fps
    report = sh("OpenHRP.stoprecord")
    assert "15 frames" in report, report
    frames, secs = imageio_ffmpeg.count_frames_and_secs(str(f))
    assert frames == 15 and secs == pytest.approx(0.5, abs=0.05)
    with pytest.raises(SotError, match="nothing is being recorded"):
        sh("OpenHRP.stoprecord")


def test_record_gif_from_the_command_line_setting(shell, tmp_path, renderer):
    image = pytest.importorskip("PIL.Image")
    f = tmp_path / "run.gif"
    sh = shell(record=str(f))
    constant_control(sh)
    sh("OpenHRP.play 50")  # 0.25 s at 20 fps: 5 frames
    sh.close()
    assert "wrote" in sh.text() and "5 frames" in sh.text()
    with image.open(f) as im:
        assert im.n_frames == 5 and im.size == (480, 360)


def test_recording_formats_and_missing_encoders(shell, tmp_path, monkeypatch):
    from sotshell.robots.sim.recorder import writer_problem

    assert "mp4 or a .gif" in writer_problem(tmp_path / "x.avi")
    assert "does not exist" in writer_problem(tmp_path / "no" / "x.mp4")
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    monkeypatch.setitem(sys.modules, "PIL", None)
    assert "pip install imageio-ffmpeg" in writer_problem(tmp_path / "x.mp4")
    assert "pip install pillow" in writer_problem(tmp_path / "x.gif")
    sh = shell()
    sh("new Device OpenHRP")
    with pytest.raises(SotError, match="imageio-ffmpeg"):
        sh(f"OpenHRP.record {tmp_path}/x.mp4")


def test_viewer_without_display_warns_and_goes_on(shell, monkeypatch):
    from sotshell.robots.sim.viewer import viewer_problem

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    if sys.platform != "darwin":
        assert "no display" in viewer_problem()
    sh = shell(viewer=True)
    constant_control(sh)
    assert "warning: OpenHRP: no viewer:" in sh.text()
    assert sh.dev.viewer is None
    sh("OpenHRP.play 5")
    assert sh.pool.time == 5


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="X11 display names")
def test_viewer_with_an_unreachable_display_says_why(monkeypatch):
    from sotshell.robots.sim.viewer import open_viewer, viewer_problem

    monkeypatch.setenv("MUJOCO_GL", "egl")
    monkeypatch.setenv("DISPLAY", ":99")
    assert "MUJOCO_GL=egl" in viewer_problem()
    monkeypatch.delenv("MUJOCO_GL")
    monkeypatch.setenv("DISPLAY", "unreachable.invalid:97")
    assert "cannot open a window on display unreachable.invalid:97" in viewer_problem()
    viewer, why = open_viewer(None, None)  # refused before the model is looked at
    assert viewer is None and "cannot open a window" in why


# -- report ------------------------------------------------------------------------------------------------

def test_summary_through_the_command_line(tmp_path, capsys):
    from sotshell.shell.cli import main

    out = tmp_path / "s.json"
    rc = main(["-c", "new Device OpenHRP", "-c", "new VectorConstant u", "-c", "u.resize 38",
               "-c", "plug u.out OpenHRP.control", "-c", "OpenHRP.play 40", "--summary", str(out)])
    assert rc == 0
    data = json.loads(out.read_text())
    for key in ("robot", "ticks", "sim_time_s", "wall_time_s", "realtime_factor", "fell", "base_height_min_m",
                "base_xy_final_m", "late_ticks", "tick_us"):
        assert key in data, key
    assert data["robot"] == "talos" and data["ticks"] == 40 and data["sim_time_s"] == pytest.approx(0.2)
    assert data["fell"] is False and data["late_ticks"] == 0
    assert data["realtime_factor"] > 1 and 0 < data["tick_us"]["physics"] < data["tick_us"]["total"]


def test_progress_bar_only_on_a_terminal():
    from sotshell.shell.progress import MIN_TICKS, TickProgress, tick_progress

    assert not tick_progress(10 * MIN_TICKS, "play", 0.005).enabled  # pytest: no tty
    it = Interpreter(settings={"progress": False})
    assert not it.session.progress(10 * MIN_TICKS, "play", 0.005).__enter__().update(1)  # shows nothing
    with TickProgress(50, "play", 0.005, enabled=True) as bar:  # the bar itself runs
        for i in range(50):
            bar.update(i + 1)
    assert bar._progress is None


def test_measurements_after_a_tick_are_those_of_its_physics():
    """robotState read after a tick is the simulator after that tick's physics, even when the control read it
    earlier in the same tick (a stabilizer does): the value does not depend on who pulls it first."""
    it = Interpreter()
    it.execute("new Device OpenHRP\nnew Dynamic dynMeasured\nplug OpenHRP.robotState dynMeasured.position\n"
               "new FeatureGeneric f\nplug dynMeasured.com f.errorIN\nplug dynMeasured.Jcom f.jacobianIN\n"
               "new Task t\nt.add f\nset t.controlGain 0\nnew SOT sot\nsot.push t\nplug sot.control OpenHRP.control")
    dev = it.pool.entities["OpenHRP"]
    dev.sim.push("chest", np.array([0.0, 300.0, 0.0]), 0.05)  # something moves during every tick
    for _ in range(5):
        it.execute("OpenHRP.inc")
        q_now = dev.robot.q_to_state(dev.sim.measured_q())
        pulled = it.pool.signal("OpenHRP.robotState")(it.pool.time)  # as an entity's after_tick reads it
        np.testing.assert_allclose(pulled, q_now, atol=1e-12)


# -- settle: the robot standing at rest, the state read from it ------------------------------------------
def test_settle_starts_the_state_from_the_robot_standing_at_rest(shell, robot="talos"):
    """`settle` runs the physics, the servos holding the state's joints, until the robot is at rest on its
    feet; the clock does not move; the state is then the measured configuration, and the servos keep their
    offset from it (their sag under the load), so that a zero control leaves the robot where it stood."""
    sh = shell(robot)
    constant_control(sh)
    dev = sh.dev
    unsettled = dev.state.value.copy()
    said = sh("OpenHRP.settle")
    assert "came to rest on its feet" in said and "the clock stays at 0" in said
    assert sh.pool.time == 0 and dev.ticks == 0
    state, measured = sh.it.value("OpenHRP.state"), sh.it.value("OpenHRP.robotState")
    # the state is the measured configuration (a joint that sagged past its limit: at the limit)
    lower, upper = dev.robot.lower_limits_state, dev.robot.upper_limits_state
    assert np.abs(state - np.clip(measured, lower, upper)).max() < 1e-12
    assert np.abs(sh.it.value("OpenHRP.velocity")).max() < 1e-5  # at rest
    settled = dev.summary()["settle"]
    assert settled["physics_s"] > 0 and settled["servo_offset_max_rad"] > 1e-5  # the servos sag a little
    assert np.abs(state - unsettled).max() > 1e-5  # the robot moved as it settled (the soles, the servos)
    # bumpless: a second of zero control, and the robot has not moved
    sh("OpenHRP.play 200")
    assert np.abs(sh.it.value("OpenHRP.robotState") - measured).max() < 2e-5
    assert not dev.fell and dev.figures.position_limited_ticks == 0


def test_settle_without_the_offset_would_sag_the_robot_again(shell):
    """What the servo offset is for: the same settled state sent as the servos' targets without it (a
    `set` there, which places the robot at rest with targets = the joints) has the robot sag again."""
    sh = shell("talos")
    constant_control(sh)
    sh("OpenHRP.settle")
    measured = sh.it.value("OpenHRP.robotState").copy()
    sh("OpenHRP.play 200")
    bumpless = np.abs(sh.it.value("OpenHRP.robotState") - measured).max()
    sh2 = shell("talos")
    constant_control(sh2)
    sh2("OpenHRP.settle")
    dev2 = sh2.dev
    dev2.sim.servo_offset = None  # the targets are the settled joints themselves
    dev2.sim.set_targets(dev2.robot.state_to_q(dev2.state.value))
    sh2("OpenHRP.play 200")
    sagged = np.abs(sh2.it.value("OpenHRP.robotState") - measured).max()
    assert sagged > 20 * bumpless and sagged > 5e-4  # (2 mrad and more at the loaded joints)


def test_set_after_settle_is_a_pose_in_the_air_again_and_settle_errors_are_located(shell):
    sh = shell("talos")
    constant_control(sh)
    dev = sh.dev
    start = dev.state.value.copy()
    sh("OpenHRP.settle")
    assert dev.sim.servo_offset is not None and dev.settled is not None
    sh.it.execute(f"OpenHRP.set [{start.size}]({','.join(repr(float(x)) for x in start)})")
    assert dev.sim.servo_offset is None and dev.settled is None and "settle" not in dev.summary()
    with pytest.raises(SotError, match=r"OpenHRP.settle: the longest wait is a positive number of seconds"):
        sh("OpenHRP.settle 0")
    with pytest.raises(SotError, match=r"OpenHRP.settle: the robot still moves .* the state is as it was") as e:
        sh("OpenHRP.settle 0.01")
    assert e.value.loc is not None and e.value.loc.line == 1
    assert np.array_equal(dev.state.value, start) and dev.settled is None


def test_settle_says_a_robot_that_does_not_come_to_rest_in_the_time_given(shell):
    """A robot still moving when the wait is over (G1 dropped onto its feet, 50 ms): `settle` refuses,
    located, and leaves the state as it was; given its time (G1 stands still on its servos: robots/g1.toml's
    contact and integrator) it comes to rest."""
    sh = shell("g1")
    constant_control(sh)
    start = sh.dev.state.value.copy()
    with pytest.raises(SotError, match=r"OpenHRP.settle: the robot still moves at .* after 0.05 s"):
        sh("OpenHRP.settle 0.05")
    assert np.array_equal(sh.dev.state.value, start) and sh.dev.settled is None
    assert np.abs(sh.it.value("OpenHRP.robotState") - start).max() < 1e-9  # at rest at the state again
    sh("OpenHRP.settle")
    assert sh.dev.settled is not None and sh.dev.settled["physics_s"] < 5.0
