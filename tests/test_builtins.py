"""One test (at least) per builtin, through the real parser and interpreter."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

DATA = Path(__file__).parent / "data"

GRAPH = """\
new VectorConstant a
a.set [3](1,2,3)
new VectorConstant b
b.set [3](10,20,30)
new Add<vector> s
plug a.out s.in1
plug b.out s.in2
"""


def test_new_and_destroy(it):
    it.execute("new VectorConstant v")
    assert "v" in it.pool.entities
    it.execute("destroy v")
    assert "v" not in it.pool.entities


def test_new_errors(it, err):
    e = err("new Ad<vector> q")
    assert str(e) == "t.sot:1:5: error: new: argument CLASS: unknown entity class 'Ad<vector>' (did you mean " \
                     "'Add<vector>'?) (see 'factory list')"
    it.execute("new VectorConstant v")
    e = err("new VectorConstant v")
    assert "already exists" in e.message and (e.line, e.column) == (1, 1)
    e = err("new VectorConstant")
    assert e.message == "new takes 2 arguments, got 1: missing NAME; usage: new CLASS NAME"


def test_plug_unplug_and_signal_print(it):
    out = it.execute(GRAPH + "s.out\n")
    assert out == "[3](11,22,33)"
    it.execute("unplug s.in2")
    with pytest.raises(SotError, match="'s.in2' is not plugged"):
        it.execute("s.out")


def test_plug_errors_are_located(it, err):
    it.execute(GRAPH)
    e = err("plug a.out q.in")
    assert (e.line, e.column) == (1, 12) and "entity 'q' does not exist" in e.message
    e = err("plug s.out a.out")
    assert "input signal is expected" in e.message
    it.execute("new MatrixConstant m")
    e = err("plug m.out s.in1")
    assert "types differ" in e.message
    assert it.pool.signal("s.in1").source.fullname == "a.out"  # the graph is as it was


def test_set_get_round_trip(it):
    it.execute(GRAPH)
    it.execute("set s.in1 [3](0.5,-0,1e-12)")
    printed = it.execute("get s.in1")
    name, _, literal = printed.partition(" = ")
    assert name == "s.in1"
    it.execute(f"set s.in2 {literal}")
    np.testing.assert_array_equal(it.value("s.in2"), [0.5, 0, 1e-12])


def test_set_errors(it, err):
    it.execute(GRAPH)
    e = err("set s.in1 [3](1,2)")
    assert (e.line, e.column) == (1, 11) and "declares size 3 but has 2" in e.message
    e = err("set s.in1 hello")
    assert "cannot set s.in1 (in, vector)" in e.message
    e = err("set s.nope 1")
    assert "has no signal 'nope'" in e.message


def test_set_output_makes_it_constant(it):
    it.execute(GRAPH + "set s.out [3](7,7,7)\nb.set [3](0,0,0)\n")
    np.testing.assert_array_equal(it.value("s.out"), [7, 7, 7])


def test_compute_and_signal_time(it):
    it.execute(GRAPH)
    it.execute("compute s.out 5")
    assert it.execute("signalTime s.out") == "5"
    assert it.execute("get s.out") == "s.out = [3](11,22,33)"


def test_signal_print_at_a_time(it):
    it.execute(GRAPH)
    assert it.execute("s.out 3") == "[3](11,22,33)"
    assert it.execute("signalTime s.out") == "3"


def test_freeze_and_copy(it):
    it.execute(GRAPH + "freeze s.in1\n")
    assert it.pool.signal("s.in1").source is None
    it.execute("a.set [3](0,0,0)")
    np.testing.assert_array_equal(it.value("s.out"), [11, 22, 33])
    it.execute("copy b.out s.in1")
    np.testing.assert_array_equal(it.value("s.out"), [20, 40, 60])


def test_squeeze_inserts_an_entity(it):
    it.execute(GRAPH + "new VectorConstant z\nz.set [3](1,1,1)\nnew Add<vector> x\nplug z.out x.in2\n"
               "squeeze s.in1 x.in1 x.out\n")
    assert it.pool.signal("s.in1").source.fullname == "x.out"
    assert it.pool.signal("x.in1").source.fullname == "a.out"
    np.testing.assert_array_equal(it.value("s.out"), [12, 23, 34])


def test_setflag(it):
    it.execute("new Selec<vector> sel")  # no flags signal: error
    it.pool.factory.register("FlagHolder", _flag_holder())
    it.execute("new FlagHolder f\nsetflag f.flags 0011\nsetflag f.flags |0100\n")
    assert str(it.value("f.flags")) == "111"
    it.execute("setflag f.flags &0110")
    assert str(it.value("f.flags")) == "110"
    # 2010's forms after & and |: an index or a range, not a literal (sot-openhrp-scripts' grip: `|29`)
    it.execute("setflag f.flags #22\nsetflag f.flags |29")
    assert it.value("f.flags").indices(36).tolist() == [22, 29]
    it.execute("setflag f.flags &20:25")
    assert it.value("f.flags").indices(36).tolist() == [22]


def _flag_holder():
    from sotshell.graph import Entity, types
    from sotshell.language.literals import Flags

    class FlagHolder(Entity):
        class_name = "FlagHolder"

        def __init__(self, name, pool):
            super().__init__(name, pool)
            self.flags = self.add_input("flags", types.FLAGS, default=Flags.all())

    return FlagHolder


def test_run_and_import(it, tmp_path):
    (tmp_path / "lib.sot").write_text("echo imported\nnew VectorConstant fromlib\n")
    (tmp_path / "main.sot").write_text(f"import {tmp_path / 'lib.sot'}\nimport {tmp_path / 'lib.sot'}\necho main\n")
    out = it.run_file(tmp_path / "main.sot")
    assert out == "imported\nmain"  # imported once
    it.execute(f"pushImportPaths {tmp_path}")
    it.execute("import lib")  # already imported: nothing
    (tmp_path / "other.sot").write_text("echo other\n")
    assert it.execute("import other") == "other"
    assert it.execute("run other.sot") == "other"
    it.execute("popImportPaths")


def test_run_missing_file_and_errors_inside(it, err, tmp_path):
    e = err("run nowhere.sot")
    assert "script 'nowhere.sot' not found" in e.message
    (tmp_path / "bad.sot").write_text("echo ok\nnew Nope x\n")
    e = err(f"run {tmp_path / 'bad.sot'}")
    assert e.filename.endswith("bad.sot") and e.line == 2


def test_load_plugin_file_and_unload(it, err):
    out = it.execute(f"loadPlugin {DATA / 'myplugin.py'}")
    assert "Doubler" in out
    it.execute("new VectorConstant a\na.set [2](1,2)\nnew Doubler d\nplug a.out d.in\n")
    np.testing.assert_array_equal(it.value("d.out"), [2, 4])
    e = err(f"unloadPlugin {DATA / 'myplugin.py'}")
    assert "entities of its classes exist (d (Doubler))" in e.message
    it.execute("destroy d")
    it.execute(f"unloadPlugin {DATA / 'myplugin.py'}")
    assert not it.pool.factory.has("Doubler")


def test_historical_plugins_are_built_in(it):
    it.execute("loadPlugin shell-functions.so\nloadPlugin sot-core.so\nloadPlugin feature-generic.so\n"
               "loadPlugin lib/plugin/dynamic.so\n")
    assert "sot-core" in it.execute("displayPlugins")


def test_load_plugin_unknown(err):
    assert "plugin 'nosuch_plugin_xyz' not found" in err("loadPlugin nosuch_plugin_xyz").message


def test_load_plugins_list(it, tmp_path):
    (tmp_path / "list.txt").write_text(f"sot-core.so\n{DATA / 'myplugin.py'}\n")
    it.execute(f"loadPlugins {tmp_path / 'list.txt'}")
    assert it.pool.factory.has("Doubler")


def test_clear_plugin_and_factory(it, err):
    assert "Add<vector>" in it.execute("factory list").splitlines()
    it.execute("clearPlugin Substract<double>")
    assert not it.pool.factory.has("Substract<double>")
    assert "unknown entity class" in err("new Substract<double> x").message


def test_help(it):
    assert "plug SOURCE INPUT" in it.execute("help")
    assert it.execute("help plug").startswith("plug SOURCE INPUT")
    it.execute("new VectorConstant v")
    assert "v.resize SIZE" in it.execute("help v")
    assert "v.resize SIZE" in it.execute("v.help")
    assert "resize" in it.execute("help VectorConstant")
    assert it.execute("help v.resize") == it.execute("v.help resize")  # an entity's command
    assert it.execute("help v.resize").startswith("v.resize SIZE")
    with pytest.raises(SotError, match="has no command 'resise'"):
        it.execute("help v.resise")


def test_help_of_sub_commands_comes_from_their_declarations(it):
    """`help pg.parsecmd` and `help OpenHRP.periodicCall` list each declared sub-command with its usage."""
    it.execute("new RobotSimu OpenHRP\nnew PatternGenerator pg")
    text = it.execute("help pg.parsecmd")
    for line in ("pg.parsecmd :stepseq [STEPS...]", "pg.parsecmd :singlesupporttime SECONDS",
                 "pg.parsecmd :arc X Y DEG S", "pg.parsecmd :SetZMPFrame FRAME", "the first triple only names"):
        assert line in text
    assert text == it.execute("pg.parsecmd")  # no argument: the same list
    assert "OpenHRP.periodicCall addCmd COMMAND..." in it.execute("help OpenHRP.periodicCall")


def test_echo_try_chrono_sleep_prompt(it):
    assert it.execute('echo a "b c"') == "a b c"
    out = it.execute("try new Nope x\necho after")
    assert "unknown entity class 'Nope'" in out and out.endswith("after")
    assert it.execute("chrono echo hi").splitlines()[0] == "hi"
    assert it.execute("chrono echo hi").splitlines()[1].endswith(" ms")
    it.execute("sleep 0.01")
    it.execute("prompt robot>")
    assert it.prompt == "robot> "


def test_dispmat(it, err):
    it.execute("new MatrixConstant m\nm.resize 2 2\nm.eye\ndispmat matlab")
    assert it.execute("m.out") == "[1 0;0 1]"
    assert "dispmat knows" in err("dispmat fancy").message


def test_pool_commands(it):
    it.execute(GRAPH)
    assert it.execute("Pool.list").splitlines() == ["a (VectorConstant)", "b (VectorConstant)", "s (Add<vector>)"]
    assert it.execute("pool.list") == it.execute("Pool.list")
    assert it.execute("Pool.listFeature") == "" and it.execute("Pool.listTask") == ""
    assert "list" in it.execute("Pool.help")


def test_entity_builtins(it, err):
    it.execute(GRAPH)
    assert "in1 (vector) <- a.out" in it.execute("s.print")
    assert "vector     s.out" in it.execute("s.signals")
    tree = it.execute("s.signalDep out")
    assert tree.splitlines()[0] == "s.out (out, vector)" and "a.out" in tree
    assert len(it.execute("s.signalDep out 1").splitlines()) == 3
    e = err("s.nothing")
    assert "has no command or signal 'nothing'" in e.message


def test_writegraph_dot(it, tmp_path):
    it.execute(GRAPH)
    it.execute(f"writegraph {tmp_path / 'g.dot'}")
    dot = (tmp_path / "g.dot").read_text()
    assert '"a" -> "s" [label="out -> in1"]' in dot and dot.startswith("digraph")


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz is not installed (apt-get install graphviz)")
def test_writegraph_svg(it, tmp_path):
    it.execute(GRAPH + f"writegraph {tmp_path / 'g.svg'}")
    assert "<svg" in (tmp_path / "g.svg").read_text()


def test_unknown_names_suggest(err, it):
    it.execute("new VectorConstant taskCom")
    e = err("echo x\ntaskCon.print", "walk.sot")
    assert str(e) == "walk.sot:2:1: error: entity 'taskCon' does not exist (did you mean 'taskCom'?)"
    assert e.format().splitlines()[1:] == ["  taskCon.print", "  ^"]
    assert "did you mean 'plug'" in err("plgu a b").message


def test_script_stops_at_first_error_and_graph_unchanged(it, err):
    e = err("new VectorConstant a\nnew Nope b\nnew VectorConstant c\n")
    assert e.line == 2
    assert list(it.pool.entities) == ["a"]


def test_proc_parameters_and_nesting(it):
    out = it.execute("proc pair a b\n-> echo a b\n-> proc inner c\n-> -> echo c a\n-> endproc\n-> inner b\nendproc\n"
                     "pair x y\ninner z\n")
    assert out.splitlines() == ["x y", "y x", "z x"]  # inner was defined with a = x


def test_proc_substitutes_entity_prefixes(it):
    it.execute("proc mk v\n-> new VectorConstant v\n-> v.resize 2\nendproc\nmk alpha\n")
    np.testing.assert_array_equal(it.value("alpha.out"), [0, 0])


def test_proc_arity_and_recursion(it, err):
    it.execute("proc p a\n-> echo a\nendproc\nproc loop\n-> loop\nendproc")
    assert "takes 1 argument (a), got 2" in err("p 1 2").message
    assert "too deep" in err("loop").message


def test_for_loop(it):
    assert it.execute("for i=1:3 echo i").splitlines() == ["1", "2", "3"]
    it.execute("proc mk n\n-> echo made n\nendproc")
    assert it.execute("for k=1:2 mk k").splitlines() == ["made 1", "made 2"]


def test_value_api_and_error_attributes(it):
    it.execute(GRAPH)
    assert isinstance(it.value("s.out"), np.ndarray)
    with pytest.raises(SotError) as info:
        it.execute("echo fine\nset s.in1 [2](1)", "api.sot")
    assert (info.value.filename, info.value.line, info.value.column) == ("api.sot", 2, 11)


def test_new_interpreters_are_independent():
    a, b = Interpreter(), Interpreter()
    a.execute("new VectorConstant x")
    assert "x" not in b.pool.entities


def test_a_refused_squeeze_leaves_both_inputs_as_they_were(it, err):
    it.execute(GRAPH)
    e = err("squeeze s.in1 s.in2 s.out")  # s.out into s.in1 would read itself: refused
    assert "loop" in e.message
    assert it.pool.signal("s.in1").source.fullname == "a.out"
    assert it.pool.signal("s.in2").source.fullname == "b.out"
    np.testing.assert_array_equal(it.value("s.out"), [11, 22, 33])


def test_load_plugin_from_an_entry_point(it, tmp_path, monkeypatch):
    """A plugin installed by another distribution, named by its entry point in the group sotshell.plugins."""
    (tmp_path / "fakeplug_mod.py").write_text((DATA / "myplugin.py").read_text())
    info = tmp_path / "fakeplug-1.0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fakeplug\nVersion: 1.0\n")
    (info / "entry_points.txt").write_text("[sotshell.plugins]\nfakeplug = fakeplug_mod\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert "Doubler" in it.execute("loadPlugin fakeplug")
    it.execute("new Doubler d")
    assert it.pool.entities["d"].class_name == "Doubler"


def test_help_explains_a_command_or_signal_of_an_entity_or_class() -> None:
    it = Interpreter()
    it.execute("new RobotSimu OpenHRP")
    assert it.execute("help OpenHRP.play").startswith("OpenHRP.play [TICKS]")
    assert it.execute("help RobotSimu.play").startswith("RobotSimu.play [TICKS]")
    assert it.execute("help OpenHRP.state").startswith("OpenHRP.state: out vector")
    with pytest.raises(SotError, match=r"no command 'plya' \(did you mean 'play'\?\)"):
        it.execute("help OpenHRP.plya")
    with pytest.raises(SotError, match="no entity or class named 'OpenHPR'"):
        it.execute("help OpenHPR.play")


def test_show_at_a_future_time_reads_at_the_clock_like_every_read():
    """`show SIGNAL T` reads through `Interpreter.read`: a time after the robot's clock is read at the clock, in a
    note (a signal computed there would ignore its inputs until the robot got there: a new CoM target would not
    be followed)."""
    text = (Path(__file__).resolve().parents[1] / "demos" / "stand.sot").read_text()
    graph = text[text.index("new Device OpenHRP"): text.index("OpenHRP.play")]
    it = Interpreter(robot="talos")
    it.execute(graph.replace("new Device OpenHRP", "new RobotSimu OpenHRP") + "OpenHRP.play 2\n", "g.sot")
    out = it.execute("show taskCom.error 50000", "s.sot")
    assert "s.sot:1:1: note: time 50000 is after the robot's clock (OpenHRP is at 2)" in out
    assert "taskCom.error at t = 2:" in out
    assert "at t = 2:" in it.execute("show taskCom.error 2")
    com0 = it.value("dyn.com").copy()
    target = com0 + np.array([0.03, 0.0, 0.0])
    it.execute(f"set featureComDes.errorIN [3]({','.join(f'{x:.9g}' for x in target)})\nOpenHRP.play 1000")
    moved = it.value("dyn.com")[0] - com0[0]
    assert abs(moved - 0.03) < 0.003, moved  # the new target is followed (30 mm)
