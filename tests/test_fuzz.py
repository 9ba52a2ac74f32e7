"""Random and mutated command lines only ever raise SotError, and leave the pool consistent."""

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sotshell import Interpreter, SotError
from sotshell.graph.signal import Input

SETUP = """\
new VectorConstant a
a.set [3](1,2,3)
new VectorConstant b
b.set [3](4,5,6)
new Add<vector> s
plug a.out s.in1
plug b.out s.in2
new MatrixConstant m
m.resize 3 3
proc p x
-> echo x
endproc
"""

WORDS = ["new", "destroy", "plug", "unplug", "set", "get", "compute", "freeze", "copy", "squeeze", "signalTime",
         "setflag", "echo", "try", "chrono", "help", "dispmat", "factory", "p", "for", "proc", "endproc", "->",
         "a", "b", "s", "m", "a.out", "b.out", "s.in1", "s.in2", "s.out", "m.out", "a.resize", "m.[]", "s.help",
         "Pool.list", "pool.listTask", "VectorConstant", "Add<vector>", "Selec<vector>", "[3](1,2,3)", "[2](1,2)",
         "[3](1,2)", "[2,2]((1,0),(0,1))", "1", "-1", "0.5", "nan", "inf", "#2:5", "...1", "0011", '"quoted text"',
         "x", "i=1:3", "a.set", "s.signalDep", "s.print", "list", "matlab", "run", "import", "loadPlugin",
         "unloadPlugin", "sot-core.so", "a.[]", "m.eye", "10000000000000000000000"]

CORPUS = SETUP.splitlines() + ["s.out", "get s.in1", "set s.in1 [3](0,0,0)", "for i=1:3 echo i",
                               "squeeze s.in1 s.in2 s.out", "setflag s.in1 &011", "m.[] 0 0 1.5"]


def consistent(it: Interpreter) -> None:
    for name, e in it.pool.entities.items():
        assert e.name == name
        for s in e.signals.values():
            assert s.entity is e
            if isinstance(s, Input) and s.source is not None:
                owner = s.source.entity
                assert it.pool.entities.get(owner.name) is owner, f"{s.fullname} reads a destroyed entity"


def run_line(it: Interpreter, line: str) -> None:
    try:
        it.execute(line, "fuzz.sot")
    except SotError as e:
        assert e.loc is not None and e.loc.line >= 1
        assert "internal error" not in e.message, e.message
    consistent(it)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.lists(st.sampled_from(WORDS), min_size=1, max_size=5).map(" ".join), min_size=1, max_size=6))
def test_random_lines_only_raise_sot_errors(lines):
    it = Interpreter()
    it.execute(SETUP)
    for line in lines:
        run_line(it, line)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(CORPUS), st.integers(0, 200), st.text(alphabet='ab.[](),#":-> 0123456789\t\n', max_size=4),
       st.integers(0, 3))
def test_mutated_lines_only_raise_sot_errors(line, pos, insert, cut):
    it = Interpreter()
    it.execute(SETUP)
    pos = pos % (len(line) + 1)
    mutated = line[:pos] + insert + line[pos + cut:]
    run_line(it, mutated)
