"""One pull path (issue 10, items 4-5): a user's read walks the same plan as a tick, is one comparison when
nothing changed, works on chains of 10,000 entities, names the signals of a loop; a read after the robot's
clock is refused."""

import numpy as np
import pytest

from sotshell import Interpreter, SotError
from sotshell.graph import Entity, Pool, SignalError, types
from sotshell.graph.signal import Output


class Counter(Entity):
    """out = in + 1, counting how often it computes."""

    class_name = "Counter"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.calls = 0
        self.sin = self.add_input("in", types.VECTOR)
        self.out = self.add_output("out", types.VECTOR, self._f, (self.sin,))

    def _f(self, t):
        self.calls += 1
        return self.sin.value + 1


def chain(n):
    pool = Pool()
    pool.factory.register("Counter", Counter)
    es = [pool.create("Counter", f"c{i}") for i in range(n)]
    es[0].sin.set_value(np.zeros(1), 0)
    for a, b in zip(es, es[1:]):
        b.sin.plug(a.out)
    return pool, es


def test_a_chain_of_10000_entities_is_read_and_a_cached_read_walks_nothing(monkeypatch):
    pool, es = chain(10_000)
    tail = es[-1].out
    assert tail.refresh(0)[0] == 10_000
    walks = []
    real = Output._walk
    monkeypatch.setattr(Output, "_walk", lambda self, t, recheck: walks.append(t) or real(self, t, recheck))
    assert tail.refresh(0)[0] == 10_000 and walks == []  # cached: one comparison, whatever the depth
    es[0].sin.set_value(np.ones(1), 0)  # a change at the same time: seen by the next read
    assert tail.refresh(0)[0] == 10_001 and walks == [0]
    assert all(e.calls == 2 for e in es)
    assert tail(1)[0] == 10_001  # the tick's pull: a new time, nothing changed, nothing recomputed
    assert all(e.calls == 2 for e in es)


def test_interpreter_reads_a_long_chain():
    it = Interpreter()
    lines = ["new VectorConstant src", "src.set [1](1)"]
    prev = "src.out"
    for i in range(2000):
        lines += [f"new Add<vector> a{i}", f"plug {prev} a{i}.in1", f"plug src.out a{i}.in2"]
        prev = f"a{i}.out"
    it.execute("\n".join(lines))
    assert it.value(prev)[0] == 2001
    assert it.execute(prev) == "[1](2001)"


class Loop(Entity):
    """Two outputs an entity makes depend on each other (a bug a plug cannot make)."""

    class_name = "Loop"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.a = self.add_output("a", types.DOUBLE, lambda t: 1.0)
        self.b = self.add_output("b", types.DOUBLE, lambda t: 2.0, (self.a,))
        self.a.set_deps((self.b,))


def test_a_real_loop_is_named():
    pool = Pool()
    pool.factory.register("Loop", Loop)
    e = pool.create("Loop", "l")
    with pytest.raises(SignalError, match=r"signals form a loop: l\.a -> l\.b -> l\.a"):
        e.a(1)


def test_a_plug_that_closes_a_loop_is_refused():
    pool, es = chain(50)
    with pytest.raises(SignalError, match="would make a dependency loop"):
        es[0].sin.plug(es[-1].out)


def test_a_read_after_the_robots_clock_is_read_at_the_clock_and_the_task_stays_live():
    """`t.error 5000`, `compute t.error 4` (2010 scripts compute ahead of a robot that has not moved): read at the
    robot's clock, said in a note; no signal takes a time the robot has not reached."""
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "new FeatureGeneric f\nplug dyn.com f.errorIN\nplug dyn.Jcom f.jacobianIN\n"
               "new Task t\nt.add f\nnew SOT sot\nsot.push t\nplug sot.control OpenHRP.control\nOpenHRP.play 3")
    now = it.value("t.error").copy()
    out = it.execute("t.error 5000", "ahead.sot")
    assert out.startswith("ahead.sot:1:1: note: time 5000 is after the robot's clock (OpenHRP is at 3): t.error "
                          "read at 3")
    np.testing.assert_array_equal(it.value("t.error", 5000), now)
    out = it.execute("compute t.error 4", "ahead.sot")
    assert "note: time 4 is after the robot's clock" in out
    assert it.pool.signal("t.error").time <= 3 and it.pool.time == 3
    e0 = it.value("t.error")
    it.execute("new FeatureGeneric fdes\nset fdes.errorIN [3](0,0,0.5)\nset f.sdes fdes")  # a new target
    np.testing.assert_allclose(it.value("t.error"), e0 - [0, 0, 0.5])  # seen at once, same time
    it.execute("OpenHRP.play 2")
    it.value("t.error")
    assert it.pool.signal("t.error").time == 5  # read at the robot's new time: nothing held it back
    it.execute("t.error 2")  # the past: the value it has


def test_without_a_robot_the_time_read_at_is_the_clock():
    it = Interpreter()
    it.execute("new VectorConstant v\nv.set [1](1)\nnew Add<vector> a\nplug v.out a.in1\nplug v.out a.in2")
    assert it.execute("a.out 5") == "[1](2)"
    assert it.pool.time == 5
    it.execute("v.set [1](3)")
    assert it.execute("a.out") == "[1](6)"  # not frozen at 5


class Buggy(Entity):
    """An entity whose computation has a bug (a KeyError)."""

    class_name = "Buggy"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.out = self.add_output("out", types.DOUBLE, lambda t: {}["missing"])


def test_a_bug_inside_an_entity_is_an_internal_error_naming_entity_and_signal():
    it = Interpreter()
    it.pool.factory.register("Buggy", Buggy)
    it.execute("new Buggy b")
    with pytest.raises(SotError, match=r"internal error in entity 'b' \(Buggy\), computing b\.out: KeyError") as e:
        it.execute("b.out")
    assert e.value.loc is not None and e.value.loc.line == 1
    assert it.pool.signal("b.out").time == -1  # nothing marked as done


def test_value_reads_again_from_its_cache_and_sees_every_change():
    """Interpreter.value: a read-only snapshot, the same one while nothing changed; a set, a plug, a tick,
    an entity destroyed and made again under the same name are each seen by the next read."""
    it = Interpreter()
    it.execute("new VectorConstant a\na.set [2](1,2)\nnew VectorConstant b\nb.set [2](5,5)\n"
               "new Add<vector> s\nplug a.out s.in1\nplug b.out s.in2")
    v = it.value("s.out")
    np.testing.assert_array_equal(v, [6, 7])
    with pytest.raises(ValueError):
        v[0] = 0  # read-only: the snapshot is the caller's to keep, not to write
    assert it.value("s.out") is v  # nothing changed: the same snapshot, no recomputation
    it.execute("b.set [2](0,0)")
    np.testing.assert_array_equal(it.value("s.out"), [1, 2])
    np.testing.assert_array_equal(v, [6, 7])  # the earlier snapshot is unchanged
    it.execute("plug a.out s.in2")
    np.testing.assert_array_equal(it.value("s.out"), [2, 4])
    it.execute("destroy s\nnew Add<vector> s\nset s.in1 [2](10,10)\nset s.in2 [2](1,1)")
    np.testing.assert_array_equal(it.value("s.out"), [11, 11])
    with pytest.raises(SotError, match="does not exist"):
        it.execute("destroy s") or it.value("s.out")


def test_value_sees_each_tick_of_the_robot():
    it = Interpreter(robot="talos")
    it.execute("new RobotSimu r\nr.resize 3\nr.set [3](0,0,0)\nnew VectorConstant u\nu.set [3](1,0,0)\n"
               "plug u.out r.control")
    assert it.value("r.state")[0] == 0
    it.execute("r.inc")
    assert it.value("r.state")[0] == pytest.approx(0.005)
    it.execute("r.inc")
    assert it.value("r.state")[0] == pytest.approx(0.010)


class _Flaky(Entity):
    """out = in·2, raising what it is told to (a bug's KeyError, a user's ValueError) when in[0] < 0."""

    class_name = "Flaky"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.sin = self.add_input("in", types.VECTOR)
        self.k = self.add_input("k", types.DOUBLE, default=2.0)
        self.out = self.add_output("out", types.VECTOR, self._f, (self.sin, self.k))
        self.always_out = self.add_output("tick", types.INT, self._tick, (), always=True)
        self.n = 0

    def _f(self, t):
        v = self.sin.value
        if v[0] < -1:
            raise KeyError("a bug")
        if v[0] < 0:
            raise ValueError("negative")
        return v * self.k.value

    def _tick(self, t):
        self.n += 1
        return self.n


def _pull_log(native: bool) -> list:
    """A graph read tick by tick with changes between, through the compiled loop or the Python one: every value,
    time and version read, and every error (its type, message and blamed signal)."""
    from sotshell.graph import signal

    saved = signal._native[0]
    if native:
        signal._load_native()
        if signal._native[0] is None:
            pytest.skip("the compiled loop is not available here (no C compiler, or SOTSHELL_COMPILED=off)")
    else:
        signal._native[0] = None
    try:
        pool = Pool()
        pool.factory.register("Counter", Counter)
        pool.factory.register("Flaky", _Flaky)
        a, b, c = pool.create("Counter", "a"), pool.create("Flaky", "b"), pool.create("Counter", "c")
        a.sin.set_value(np.zeros(2), 0)
        b.sin.plug(a.out)
        c.sin.plug(b.sin)  # an input plugged into an input
        log = []
        steps = [None, ("a", np.zeros(2)), ("k", 3.0), ("a", np.full(2, -1.5)), ("a", np.full(2, -3.0)),
                 ("a", np.ones(2)), None, ("unplug", None), ("a", np.ones(2))]
        for t, step in enumerate(steps, start=1):
            if step is not None:
                what, v = step
                if what == "a":
                    a.sin.set_value(v, t)
                elif what == "k":
                    b.k.set_value(v, t)
                else:
                    c.sin.unplug()
            for sig in (b.out, c.out, b.always_out):
                try:
                    val = sig(t)
                    log.append((t, sig.fullname, np.array(val).tolist(), sig.time, sig.version > 0))
                except Exception as e:  # noqa: BLE001 - the errors are what is compared
                    log.append((t, sig.fullname, type(e).__name__, str(e), getattr(e, "sot_signal", None),
                                sig.time))
        return log
    finally:
        signal._native[0] = saved


def test_the_compiled_pull_loop_is_the_python_loop():
    """graph/pull_walk.c against Output._walk's own loop on one scenario: the same values, times and counts of
    computation, the same errors (a bug's EntityBug naming its signal, a user's error blamed on it, an unset
    input), the time of a failed output put back."""
    with_c, without = _pull_log(True), _pull_log(False)
    assert with_c == without
    kinds = {row[2] for row in without if isinstance(row[2], str)}
    assert {"EntityBug", "ValueError", "SignalError"} <= kinds, kinds
