"""RobotSimu: the kinematic robot and the control loop (ticks, play, start/stop, periodicCall, after_tick)."""

import time

import numpy as np
import pinocchio as pin
import pytest

from sotshell import Interpreter, SotError
from sotshell.graph import Entity


@pytest.fixture
def it():
    it = Interpreter(robot="talos")
    it.execute("""
new RobotSimu OpenHRP
new VectorConstant u
u.resize 38
plug u.out OpenHRP.control
""")
    return it


@pytest.fixture(scope="module")
def robot():
    from sotshell.robots.model import load_robot

    return load_robot("talos")


def test_initial_state_is_the_reference_posture(it, robot):
    np.testing.assert_array_equal(it.value("OpenHRP.state"), robot.reference_state)
    assert it.execute("OpenHRP.timestep") == "0.005"


def test_a_tick_integrates_on_the_configuration_space(it, robot):
    u = np.random.default_rng(0).normal(size=38)
    it.pool.entities["u"].out.publish(u, 0)
    s0 = it.value("OpenHRP.state")
    it.execute("OpenHRP.inc")
    assert it.pool.time == 1
    q = pin.integrate(robot.model, robot.state_to_q(s0), u * 0.005)
    np.testing.assert_allclose(it.value("OpenHRP.state"), robot.q_to_state(q), atol=1e-12)
    assert it.pool.signal("OpenHRP.state").time == 1


def test_free_flyer_velocity_is_in_the_base_frame(it, robot):
    s = np.array(robot.reference_state)
    s[5] = np.pi / 2  # yaw 90°: the base's x axis is the world's y axis
    it.execute("OpenHRP.set " + "[38](" + ",".join(repr(float(x)) for x in s) + ")")
    u = np.zeros(38)
    u[0] = 1.0  # forward in the base frame
    it.pool.entities["u"].out.publish(u, 0)
    it.execute("OpenHRP.play 200")
    st = it.value("OpenHRP.state")
    np.testing.assert_allclose(st[:3], s[:3] + [0, 1.0, 0], atol=1e-9)
    assert it.pool.time == 200


def test_play_counts_ticks_and_timestep(it, robot):
    it.execute("OpenHRP.timestep 0.01\nu.fill 0.1\nOpenHRP.play 10")
    assert it.pool.time == 10
    st = it.value("OpenHRP.state")
    np.testing.assert_allclose(st[6:], robot.reference_state[6:] + 10 * 0.01 * 0.1)  # joints: plain sums
    with pytest.raises(SotError, match="expected a period between"):
        it.execute("OpenHRP.timestep -1")


def test_an_error_in_a_tick_stops_play_and_keeps_the_state(it):
    it.execute("OpenHRP.play 3")
    s = it.value("OpenHRP.state")
    it.execute("u.resize 5")
    with pytest.raises(SotError) as info:
        it.execute("OpenHRP.play 100", "t.sot")
    msg = str(info.value)
    assert "t.sot:1:1" in msg and "stopped after 0 of 100 ticks" in msg and "control has size 5" in msg
    assert it.pool.time == 3
    np.testing.assert_array_equal(it.value("OpenHRP.state"), s)
    it.execute("unplug OpenHRP.control")
    with pytest.raises(SotError, match="not plugged"):
        it.execute("OpenHRP.inc")
    assert it.pool.time == 3
    it.execute("new VectorConstant bad\nbad.resize 38\nbad.fill nan\nplug bad.out OpenHRP.control")
    with pytest.raises(SotError, match="nan"):
        it.execute("OpenHRP.inc")
    it.execute("bad.fill -inf")
    with pytest.raises(SotError, match="control contains nan or inf"):
        it.execute("OpenHRP.inc")
    assert it.pool.time == 3


def test_set_and_resize(it):
    with pytest.raises(SotError, match="size 38"):
        it.execute("OpenHRP.set [3](1,2,3)")
    it.execute("OpenHRP.resize 4\nOpenHRP.set [4](1,2,3,4)\nu.resize 4\nu.fill 1\nOpenHRP.inc")
    np.testing.assert_allclose(it.value("OpenHRP.state"), [1.005, 2.005, 3.005, 4.005])  # plain Euler
    it.execute("OpenHRP.resize 38")
    assert it.value("OpenHRP.state")[2] > 1.0  # back to the reference posture


def test_periodic_call(it):
    it.execute("""
new Dynamic dyn
plug OpenHRP.state dyn.position
OpenHRP.periodicCall addSignal dyn.com
OpenHRP.periodicCall addCmd "echo tick"
""")
    out = it.execute("OpenHRP.play 3")
    assert out.split("\n") == ["tick"] * 3
    assert it.pool.signal("dyn.com").time == 3
    listing = it.execute("OpenHRP.periodicCall print")
    assert "signal dyn.com" in listing and "cmd echo tick" in listing
    it.execute('OpenHRP.periodicCall rmCmd "echo tick"')
    assert it.execute("OpenHRP.play 2") == ""
    it.execute("OpenHRP.periodicCall rmSignal dyn.com\nOpenHRP.periodicCall clear")
    with pytest.raises(SotError, match="not refreshed"):
        it.execute("OpenHRP.periodicCall rmSignal dyn.com")
    with pytest.raises(SotError, match="no signal 'nope'"):
        it.execute("OpenHRP.periodicCall addSignal dyn.nope")
    it.execute('OpenHRP.periodicCall addCmd "nosuchcommand 1"')
    with pytest.raises(SotError, match="periodic command 'nosuchcommand 1'.*unknown command"):
        it.execute("OpenHRP.play 1")


def test_periodic_call_before_runs_before_the_control(it):
    it.execute('OpenHRP.periodicCallBefore addCmd "u.fill 2"\nOpenHRP.inc')
    assert it.value("OpenHRP.state")[6] == pytest.approx(0.01)  # the control of this very tick is 2


class Recorder(Entity):
    class_name = "Recorder"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.times = []

    def after_tick(self, t):
        self.times.append((t, self.pool.signal("OpenHRP.state").time))


def test_after_tick_is_called_on_every_entity_that_has_it(it):
    it.pool.factory.register("Recorder", Recorder)
    it.execute("new Recorder rec\nOpenHRP.play 4")
    assert it.pool.entities["rec"].times == [(1, 1), (2, 2), (3, 3), (4, 4)]


def test_start_stop_in_the_background(it):
    it.execute("u.fill 0.2\nOpenHRP.start")
    try:
        time.sleep(0.1)
        # the prompt stays usable while it runs
        assert it.execute("echo still here") == "still here"
        with pytest.raises(SotError, match="the loop is running"):
            it.execute("OpenHRP.play 1")
        time.sleep(0.1)
    finally:
        it.execute("OpenHRP.stop")
    n = it.pool.time
    assert 5 <= n <= 60  # about 40 ticks of 5 ms in 0.2 s (fewer on a busy machine)
    time.sleep(0.03)
    assert it.pool.time == n  # stopped
    assert it.value("OpenHRP.state")[6] == pytest.approx(n * 0.005 * 0.2)


def test_background_loop_holds_a_fault_and_recovers_by_itself(it):
    """A loop started on a control of the wrong size does not die: it holds (the state stays), says which
    signal is wrong, keeps ticking, and follows the control as soon as it is right again."""
    warnings, printed = [], []
    it.pool.warn = warnings.append
    it.sink = printed.append
    it.execute("u.resize 3\nOpenHRP.start")
    sim = it.pool.entities["OpenHRP"]
    s0 = it.value("OpenHRP.state")
    try:
        deadline = time.time() + 2
        while it.pool.time < 5 and time.time() < deadline:
            time.sleep(0.01)
        assert sim.running and it.pool.time >= 5 and sim.held_ticks >= 5
        assert "control has size 3" in warnings[0] and "holding" in warnings[0] and len(warnings) == 1
        np.testing.assert_array_equal(it.value("OpenHRP.state"), s0)
        it.execute("u.resize 38\nu.[] 6 0.2")
        t_fix = it.pool.time
        while it.pool.time < t_fix + 5 and time.time() < deadline + 2:
            time.sleep(0.01)
        assert sim.hold_reason is None and any("computes again" in p for p in printed)
        assert it.value("OpenHRP.state")[6] > s0[6]
    finally:
        it.execute("OpenHRP.stop")


def test_destroy_stops_the_loop(it):
    it.execute("OpenHRP.start")
    sim = it.pool.entities["OpenHRP"]
    it.execute("destroy OpenHRP")
    assert not sim.running


def test_realtime_play_is_paced_by_the_same_loop_as_the_device(it):
    """RobotSimu's realtime play runs on the tick loop the Device uses: at least N periods of wall clock, the
    right end tick, every tick counted as paced (late ones among them)."""
    from sotshell.robots.tick_loop import TickLoop

    sim = it.pool.entities["OpenHRP"]
    assert isinstance(sim.loop, TickLoop)
    it.execute("OpenHRP.realtime true\nu.fill 0.1")
    t0 = time.perf_counter()
    it.execute("OpenHRP.play 40")
    assert time.perf_counter() - t0 >= 40 * 0.005
    assert it.pool.time == 40 and sim.loop.paced_ticks == 40 and 0 <= sim.loop.late_ticks <= 40
    assert sim.loop.run_wall_s >= 40 * 0.005


def test_ctrl_c_during_play_leaves_the_robot_at_its_last_whole_tick(it):
    """Ctrl-C (KeyboardInterrupt) in the middle of a play ends it after the last whole tick: the clock and the
    state agree, the lock is free, and the robot plays on afterwards."""

    class Interrupting:
        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return None

        def update(self, done):
            if done == 7:
                raise KeyboardInterrupt

    it.session.progress = lambda total, label, dt: Interrupting()
    it.execute("u.fill 0.1")
    with pytest.raises(KeyboardInterrupt):
        it.execute("OpenHRP.play 20")
    assert it.pool.time == 7 and it.pool.signal("OpenHRP.state").time == 7
    assert it.pool.lock.acquire(blocking=False)
    it.pool.lock.release()
    it.session.progress = lambda total, label, dt: _NoBar()
    it.execute("OpenHRP.play 3")
    assert it.pool.time == 10


class _NoBar:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return None

    def update(self, done):
        return None
