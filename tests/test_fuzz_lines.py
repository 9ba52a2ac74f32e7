"""Hypothesis drives the fuzzer of benchmarks/fuzz_lines.py (a short run; the long one is the benchmark):
each line runs or fails with a located SotError, never an internal error or an escaping exception, and a
failed single command leaves the graph as it was."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from benchmarks import fuzz_lines as F


@pytest.fixture(scope="module")
def world(tmp_path_factory):
    """The graph, in a temporary working directory (fuzzed lines write files: `writegraph x`, `tr.open y`)."""
    with F.in_directory(tmp_path_factory.mktemp("fuzz")):
        w = _world()
        yield w
        F.close(w[0])  # (a tracer writes its files when closed: here, not where pytest runs)


def _world():
    it = F.fresh()
    slow = {"Device", "OpenHRP"}  # (a MuJoCo simulation per `new`: seconds; the benchmark types them)
    return it, [w for w in F.vocabulary(it) if w not in slow], F.corpus()


def check(it, line: str) -> None:
    res = F.Result()
    F.judge(it, line, res, hang_s=0)
    bad = {k: getattr(res, k) for k in ("escaped", "internal", "mislocated", "changed") if getattr(res, k)}
    assert not bad, (bad, res.examples)


_piece = st.one_of(st.sampled_from(F.WEIRD), st.sampled_from(F.LITERALS),
                   st.text(alphabet=st.characters(codec="utf-8"), max_size=3))


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                    HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_token_soups_and_commands(world, data):
    it, vocab, _ = world
    words = data.draw(st.lists(st.one_of(st.sampled_from(vocab), _piece), min_size=1, max_size=6))
    line = " ".join(words)
    if line.split() and (line.split()[0] in F.UNTYPED or ".play" in line or ".start" in line or ".inc" in line):
        line = "echo " + line
    check(it, line.replace("for ", "echo "))


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                    HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_mutated_demo_lines(world, data):
    it, _, corpus = world
    line = data.draw(st.sampled_from(corpus))
    pos = data.draw(st.integers(0, len(line)))
    cut = data.draw(st.integers(0, 4))
    line = line[:pos] + data.draw(_piece) + line[pos + cut:]
    if line.split() and line.split()[0] in ("for", *F.UNTYPED):
        line = "echo " + line
    check(it, line)


@pytest.fixture
def graph(tmp_path):
    """A graph of its own (the module's one is changed by the lines that succeed: `destroy add`...)."""
    with F.in_directory(tmp_path):
        it = F.fresh()
        yield it
        F.close(it)


def test_the_judge_sees_what_it_counts(graph):
    """The checks could fail: a mislocated error and a graph changed by a failed command are counted."""
    from sotshell import SotError
    from sotshell.errors import Loc

    it = graph
    assert not F.located(SotError("x", Loc("fuzz.sot", 1, 99)), it) and not F.located(SotError("x"), it)
    before = F.fingerprint(it)
    it.execute("set add.in2 [3](0,0,7)")
    assert F.fingerprint(it) != before
    it.execute("set add.in2 [3](1,2,3)")
    assert F.fingerprint(it) == before


@pytest.mark.parametrize("line", ["plug featureComDes.sdes featureLH.sdes", "plug featureLfDes.sdes featureLH.sdes"])
def test_what_the_long_run_found(graph, line):
    """An entity that refuses a plug in its on_change (an unset input as a feature's sdes) leaves the input
    as it was (found by benchmarks/fuzz_lines.py: the plug stayed)."""
    res = F.Result()
    F.judge(graph, line, res, hang_s=0)
    assert res.errors == 1 and res.changed == 0, res.examples
