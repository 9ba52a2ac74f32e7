"""The dynamic graph: lazy outputs, one computation per time, typed plugs, loops refused."""

import numpy as np
import pytest

from sotshell.errors import ArgError
from sotshell.graph import Entity, Pool, SignalError, types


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
        return self.sin(t) + 1


class Sum3(Entity):
    class_name = "Sum3"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.a = self.add_input("a", types.VECTOR)
        self.b = self.add_input("b", types.VECTOR)
        self.c = self.add_input("c", types.VECTOR)
        self.out = self.add_output("out", types.VECTOR, lambda t: self.a(t) + self.b(t) + self.c(t),
                                   (self.a, self.b, self.c))


@pytest.fixture
def pool():
    p = Pool()
    for cls in (Counter, Sum3):
        p.factory.register(cls.class_name, cls)
    return p


def test_an_output_read_by_three_consumers_is_computed_once_per_time(pool):
    src = pool.create("Counter", "src")
    consumers = [pool.create("Counter", f"c{i}") for i in range(3)]
    total = pool.create("Sum3", "total")
    src.sin.set_value(np.zeros(2), 0)
    for c, inp in zip(consumers, (total.a, total.b, total.c)):
        c.sin.plug(src.out)
        inp.plug(c.out)
    for t in range(1, 6):
        np.testing.assert_array_equal(total.out(t), [6, 6])
    assert src.calls == 1  # nothing changed after the first time: never recomputed
    src.sin.set_value(np.ones(2), 5)
    for t in range(6, 9):
        total.out(t)
        total.out(t)
    assert src.calls == 2 and all(c.calls == 2 for c in consumers)


def test_always_outputs_recompute_once_per_new_time(pool):
    e = pool.create("Counter", "e")
    e.out.always = True
    e.sin.set_value(np.zeros(1), 0)
    for t in (1, 1, 2, 2, 2, 3):
        e.out(t)
    assert e.calls == 3


def test_refresh_sees_a_change_at_the_same_time(pool):
    e = pool.create("Counter", "e")
    e.sin.set_value(np.zeros(1), 0)
    assert e.out(0)[0] == 1
    e.sin.set_value(np.full(1, 5.0), 0)
    assert e.out(0)[0] == 1  # the per-tick pull is cached
    assert e.out.refresh(0)[0] == 6  # a user's read is not


def test_unplugged_input_is_an_error_naming_it(pool):
    e = pool.create("Counter", "e")
    with pytest.raises(SignalError, match="'e.in' is not plugged"):
        e.out(1)
    assert e.out.time == -1  # a failed computation does not mark the time as done


def test_plug_type_mismatch(pool):
    e = pool.create("Counter", "e")
    other = Entity("o", pool)
    m = other.add_output("m", types.MATRIX, lambda t: np.eye(2))
    with pytest.raises(SignalError, match="types differ"):
        e.sin.plug(m)
    assert e.sin.source is None


def test_plug_loop_refused(pool):
    a, b = pool.create("Counter", "a"), pool.create("Counter", "b")
    a.sin.plug(b.out)
    with pytest.raises(SignalError, match="loop"):
        b.sin.plug(a.out)


def test_destroy_unplugs_readers(pool):
    a, b = pool.create("Counter", "a"), pool.create("Counter", "b")
    b.sin.plug(a.out)
    pool.destroy("a")
    assert b.sin.source is None and "a" not in pool.entities


def test_set_checks_before_it_changes(pool):
    e = pool.create("Counter", "e")
    e.sin.set_value(np.ones(3), 0)
    with pytest.raises(ArgError):
        e.sin.set_value(np.ones((2, 2)), 0)
    np.testing.assert_array_equal(e.sin(0), np.ones(3))


def test_factory_spellings(pool):
    pool.factory.register("Selec<vector>", Counter)
    for name in ("Selec<vector>", "Selec_of_vector", "selec<Vector>"):
        assert pool.factory.lookup(name) is Counter
    with pytest.raises(ArgError, match="did you mean 'Counter'"):
        pool.factory.lookup("Countr")


class ValueReader(Entity):
    """out = in + 1, reading the input's value as the entities of the tick do (its dependencies are pulled
    before the computation)."""

    class_name = "ValueReader"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.sin = self.add_input("in", types.VECTOR)
        self.out = self.add_output("out", types.VECTOR, lambda t: self.sin.value + 1, (self.sin,))


def test_an_input_plugged_into_an_input_reads_through_to_the_output(pool):
    """out -> in -> in: the middle input was set at this very time, then plugged; the value read is the
    output's, at that time and later."""
    pool.factory.register(ValueReader.class_name, ValueReader)
    src = pool.create("Counter", "src")
    mid = pool.create("Counter", "mid")
    end = pool.create("ValueReader", "end")
    src.sin.set_value(np.zeros(2), 0)
    mid.sin.set_value(np.full(2, 10.0), 3)
    end.sin.plug(mid.sin)
    mid.sin.plug(src.out)  # mid.sin keeps the time of its `set` (3); its source is what counts
    np.testing.assert_allclose(end.out(3), [2.0, 2.0])
    src.sin.set_value(np.ones(2), 4)
    np.testing.assert_allclose(end.out(4), [3.0, 3.0])


def test_a_pull_follows_the_wiring_changed_after_its_plan_was_made(pool):
    """The plan of a pulled output (its dependencies in order) is made again after a plug, an unplug or a
    plugged input set to a constant; a new plug is a change even when its source's value is older than the
    reader's."""
    a = pool.create("Counter", "a")
    b = pool.create("Counter", "b")
    pool.factory.register(ValueReader.class_name, ValueReader)
    end = pool.create("ValueReader", "end")
    a.sin.set_value(np.zeros(1), 0)
    b.sin.set_value(np.full(1, 5.0), 0)
    end.sin.plug(a.out)
    assert end.out(1)[0] == 2.0  # a.out = 1
    end.sin.plug(b.out)
    assert end.out(2)[0] == 7.0
    b.sin.plug(a.out)
    assert end.out(3)[0] == 3.0  # b.out = a.out + 1 = 2
    b.sin.set_value(np.full(1, -1.0), 3)
    assert end.out(4)[0] == 1.0
    end.sin.unplug()
    with pytest.raises(SignalError, match="not plugged"):
        end.out(5)
    end.sin.plug(a.out)
    assert end.out(6)[0] == 2.0 and a.calls == 1  # a computed once: its input never changed


def test_a_chain_longer_than_the_recursion_limit_is_pulled(pool):
    import sys

    n = sys.getrecursionlimit() + 500
    chain = [pool.create("Counter", f"c{i}") for i in range(n)]
    chain[0].sin.set_value(np.zeros(1), 0)
    for prev, nxt in zip(chain, chain[1:]):
        nxt.sin.plug(prev.out)
    assert chain[-1].out(1)[0] == n
    chain[0].sin.set_value(np.ones(1), 1)
    assert chain[-1].out(2)[0] == n + 1


def test_the_plan_compares_constant_inputs_and_pulls_the_others(pool):
    """In a plan an input holding a constant is only compared: a new `set` is a change, nothing else is; an
    input that had no value when the plan was made is pulled (it raises while it has none)."""
    s3 = pool.create("Sum3", "s3")
    src = pool.create("Counter", "src")
    src.sin.set_value(np.zeros(1), 0)
    s3.a.plug(src.out)
    s3.b.set_value(np.ones(1), 0)
    with pytest.raises(SignalError, match="'s3.c' is not plugged"):
        s3.out(1)  # the plan is made with c unset
    s3.c.set_value(np.full(1, 2.0), 1)  # (a set on an unplugged input: the wiring is the same)
    assert s3.out(2)[0] == 4.0
    computed = s3.out.version
    assert s3.out(3)[0] == 4.0 and s3.out.version == computed  # nothing changed: not recomputed
    s3.b.set_value(np.full(1, 5.0), 3)
    assert s3.out(4)[0] == 8.0
