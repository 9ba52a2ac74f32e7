"""Script variables: `$name` / `${name}` replaced when a command runs, `param` defaults, `--param`."""

import pytest

from sotshell import Interpreter, SotError
from sotshell.errors import Loc
from sotshell.language.parser import parse
from sotshell.language.variables import expand, expand_text, valid_name


def test_expand_words_and_strings_keep_their_place():
    (cmd,) = parse('echo $a x${b}y "with $a" plain\n')
    out = expand(cmd, {"a": "12", "b": "-3"})
    assert [t.text for t in out.args] == ["12", "x-3y", "with 12", "plain"]
    assert [t.kind for t in out.args] == ["word", "word", "string", "word"]
    assert [t.loc for t in out.args] == [t.loc for t in cmd.args]


def test_a_command_without_variables_is_left_as_it_is():
    (cmd,) = parse("set a.b [3](1,2,3)\n")
    assert expand(cmd, {"a": "1"}) is cmd


def test_undefined_variable_is_located_at_its_dollar():
    with pytest.raises(SotError) as e:
        expand_text("x$forse", {"force": "1"}, Loc("f.sot", 3, 10))
    assert e.value.loc == Loc("f.sot", 3, 11)
    assert "undefined variable '$forse'" in e.value.message and "did you mean 'force'" in e.value.message


def test_a_dollar_without_a_name_is_kept():
    assert expand_text("$ 5$ $5", {}, Loc()) == "$ 5$ $5"


def test_valid_names():
    assert valid_name("force") and valid_name("_x2")
    assert not valid_name("2x") and not valid_name("a-b") and not valid_name("")


def test_param_gives_a_default_that_outside_values_override():
    it = Interpreter(variables={"a": "7"})
    out = it.execute("param a 1\nparam b 2\necho $a $b\n")
    assert out == "7 2"
    assert it.variables["a"] == "7" and it.variables["b"] == "2"
    assert it.variables["robot"] == "talos" and it.variables["step_length"] == "0.2"  # the robot's own
    assert it.variables["single_support"] == "0.8" and it.variables["double_support"] == "0.2"  # its timing


def test_a_plan_of_other_timing_walks_at_that_timing():
    """walk.sot takes the robot's timing from $single_support and $double_support: a sweep's --param changes the
    pattern generator's (pg.getParameters says so) before the steps are given."""
    from pathlib import Path

    demos = Path(__file__).resolve().parent.parent / "demos"
    it = Interpreter(robot="g1", variables={"single_support": "0.6", "double_support": "0.3"})
    text = (demos / "walk.sot").read_text().split("OpenHRP.play")[0]
    it.execute(text.replace("import walk-graph.sot", (demos / "walk-graph.sot").read_text()))
    params = it.execute("pg.getParameters")
    assert "0.6" in params and "0.3" in params
    assert it.pool.get("pg").engine._params["single_support"] == 0.6
    assert it.pool.get("pg").engine._params["double_support"] == 0.3


def test_variables_in_procedures_and_loops():
    it = Interpreter(variables={"n": "3"})
    out = it.execute("proc say x\n-> echo x $n\nendproc\nfor i=1:2 say i\n")
    assert out == "1 3\n2 3"


def test_variables_build_entities_and_values():
    it = Interpreter(variables={"name": "v", "value": "[2](1,2)"})
    it.execute("new Add<vector> $name\nset ${name}.in1 $value\nset v.in2 $value\n")
    assert it.value("v.out").tolist() == [2.0, 4.0]


def test_undefined_variable_in_a_script_is_an_error_with_its_line():
    it = Interpreter(variables={"given": "1"})
    with pytest.raises(SotError) as e:
        it.execute("echo ok\necho $missing\n", "s.sot")
    assert str(e.value).startswith("s.sot:2:6: error: undefined variable '$missing'")
    assert e.value.source_line == "echo $missing"


def test_without_any_variable_a_dollar_is_text_as_in_2010_scripts():
    it = Interpreter()
    assert it.execute("echo dynamic${DYN_LIB_EXT} $HOME_DIR") == "dynamic${DYN_LIB_EXT} $HOME_DIR"


def test_param_rejects_a_bad_name():
    with pytest.raises(SotError) as e:
        Interpreter().execute("param 2x 1\n", "s.sot")
    assert "not a variable name" in str(e.value)
