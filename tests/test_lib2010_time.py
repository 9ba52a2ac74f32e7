"""Tracing and time of the 2010 library: TracerRealTime, PeriodicCallEntity, Sequencer, on the
kinematic robot's ticks."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sotshell import Interpreter, SotError

STACK = """
new RobotSimu OpenHRP
new Dynamic dyn
plug OpenHRP.state dyn.position
new FeaturePosture fp
plug OpenHRP.state fp.state
set fp.posture {posture}
new Task tp
tp.add fp
set tp.controlGain 1
new SOT sot
plug sot.control OpenHRP.control
"""


def robot(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position")
    n = it.value("OpenHRP.state").shape[0]
    it.execute(f"new VectorConstant zero\nzero.resize {n}\nplug zero.out OpenHRP.control")


def test_tracer_real_time_keeps_lines_in_memory_until_trace(it: Interpreter, tmp_path: Path) -> None:
    robot(it)
    it.execute(f"new TracerRealTime tr\ntr.bufferSize 1000000\ntr.open {tmp_path} jl_ .dat\ntr.add dyn.com com\n"
               "tr.start\nOpenHRP.play 5")
    f = tmp_path / "jl_com.dat"
    assert f.exists() and f.read_text() == ""  # nothing on disk during the run
    it.execute("tr.stop\ntr.trace")
    lines = f.read_text().splitlines()
    assert [int(ln.split()[0]) for ln in lines] == [1, 2, 3, 4, 5]
    assert np.allclose([float(x) for x in lines[-1].split()[1:]], it.value("dyn.com"))
    it.execute("tr.start\nOpenHRP.play 2\ntr.dump\ntr.close")
    assert len(f.read_text().splitlines()) == 7
    assert it.execute("tr.bufferSize") == "1000000"


def test_tracer_real_time_full_buffer_stops_with_one_warning(it: Interpreter, tmp_path: Path) -> None:
    robot(it)
    out = it.execute(f"new TracerRealTime tr\ntr.bufferSize 200\ntr.open {tmp_path} a_ .dat\ntr.add dyn.com com\n"
                     "tr.start\nOpenHRP.play 20\ntr.close")
    assert out.count("is full") == 1
    text = (tmp_path / "a_com.dat").read_text()
    assert 0 < len(text) <= 200 and len(text.splitlines()) < 20


def test_tracer_real_time_empty_and_trace_without_files(it: Interpreter) -> None:
    robot(it)
    it.execute("new TracerRealTime tr\ntr.add dyn.com\ntr.start\nOpenHRP.play 2")
    with pytest.raises(SotError, match="no file open"):
        it.execute("tr.trace")
    it.execute("tr.empty\ntr.trace")  # nothing left to write: no error


def test_periodic_call_entity_runs_when_triggered(it: Interpreter) -> None:
    robot(it)
    it.execute("new PeriodicCallEntity pce\npce.addCmd echo hello\npce.addSignal dyn.com\n"
               "OpenHRP.periodicCall addSignal pce.trigger")
    out = it.execute("OpenHRP.play 3")
    assert out.count("hello") == 3
    assert it.pool.signal("dyn.com").time == it.pool.time
    it.execute("pce.rmCmd echo hello")
    assert "hello" not in it.execute("OpenHRP.play 2")


def test_sequencer_pushes_and_removes_tasks_at_their_ticks(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP")
    q = it.value("OpenHRP.state")
    target = q.copy()
    target[6:] += 0.1
    it.execute(STACK.split("new RobotSimu OpenHRP\n", 1)[1].format(posture=_v(target)))
    it.execute("new Sequencer seq\nseq.sot sot\nseq.addTask 3 tp\nseq.rmTask 6 tp\n"
               "seq.addCmd 4 set tp.controlGain 2\nOpenHRP.periodicCall addSignal seq.trigger\nseq.play")
    sizes = []
    for _ in range(8):
        it.execute("OpenHRP.inc")
        sizes.append(len(it.pool.get("sot").stack_tasks()))
    assert sizes == [0, 0, 0, 1, 1, 1, 0, 0]  # ticks counted from the first one after play (its tick 0)
    assert it.value("tp.controlGain") == 2.0
    assert "t=3" in it.execute("seq.print")


def test_sequencer_2010_add_form_and_bad_events(it: Interpreter) -> None:
    it.execute("new Sequencer seq\nnew Task t1\nseq.add addToSot 10 t1\nseq.add cmd 12 echo x")
    assert "Add<t1>" in it.execute("seq.print") and "Run: echo x" in it.execute("seq.print")
    with pytest.raises(SotError, match="task is expected"):
        it.execute("new Dynamic notatask\nseq.add addToSot 3 notatask")
    with pytest.raises(SotError):
        it.execute("seq.addCmd 5 endproc")  # a syntax error is found when the event is given


def _v(x: np.ndarray) -> str:
    from sotshell.language.literals import format_vector

    return format_vector(x)


def test_tracer_real_time_record_goes_through_the_buffer_in_order(it: Interpreter, tmp_path: Path) -> None:
    robot(it)
    it.execute(f"new TracerRealTime tr\ntr.open {tmp_path} r_ .dat\ntr.add dyn.com com\ntr.start\nOpenHRP.play 2\n"
               "tr.stop\nOpenHRP.inc\ntr.record\ntr.trace")
    times = [int(ln.split()[0]) for ln in (tmp_path / "r_com.dat").read_text().splitlines()]
    assert times == [1, 2, 3]


def test_periodic_call_entity_2010_triger_and_triger_once(it: Interpreter) -> None:
    robot(it)
    it.execute("new PeriodicCallEntity every\nevery.addCmd echo each\nOpenHRP.periodicCall addSignal every.triger\n"
               "new PeriodicCallEntity once\nOpenHRP.periodicCall addSignal once.trigerOnce\n"
               "once.addCmd echo first")
    out = it.execute("OpenHRP.play 3")
    assert out.count("each") == 3 and out.count("first") == 1  # trigerOnce ran its list, then forgot it
    it.execute("once.addCmd echo second")  # a procedure queueing the next step, as 2010 scripts did
    out = it.execute("OpenHRP.play 2")
    assert out.count("second") == 1


def test_sequencer_2009_add_event_stop_and_verbose(it: Interpreter) -> None:
    it.execute("new RobotSimu OpenHRP")
    target = it.value("OpenHRP.state").copy()
    target[6:] += 0.1
    it.execute(STACK.split("new RobotSimu OpenHRP\n", 1)[1].format(posture=_v(target)))
    it.execute("new Sequencer seq\nseq.sot sot\nseq.stop\nseq.reset\nseq.verbose\nseq.addEvent add 1 tp\n"
               "seq.addEvent rm 3 tp\nseq.addEvent cmd 2 echo half-way\nseq.play")
    sizes, out = [], ""
    for _ in range(5):
        out += it.execute("OpenHRP.inc")
        sizes.append(len(it.pool.get("sot").stack_tasks()))
    assert sizes == [0, 1, 1, 0, 0]
    assert "seq: tick 1: Add<tp>" in out and "seq: tick 3: Remove<tp>" in out and "half-way" in out
    it.execute("seq.verbose 0\nseq.stop")
    assert not it.pool.get("seq").playing
    with pytest.raises(SotError):
        it.execute("seq.addEvent push 4 tp")  # add, rm or cmd


def test_seq_play_gives_one_posture_per_tick_then_holds_the_last(it: Interpreter, tmp_path: Path) -> None:
    (tmp_path / "m.pos").write_text("0.000 1 2 3\n0.005 4 5 6\n\n0.010 7 8 9\n")
    robot(it)
    out = it.execute(f"new SeqPlay sp\nsp.load {tmp_path / 'm.pos'}\nOpenHRP.periodicCall addSignal sp.position")
    assert "3 postures loaded" in out
    seen = []
    for _ in range(5):
        it.execute("OpenHRP.inc")
        seen.append(it.value("sp.position").tolist())
        it.value("sp.position")  # read again at the same time: the same posture, not the next
    assert seen == [[1, 2, 3], [4, 5, 6], [7, 8, 9], [7, 8, 9], [7, 8, 9]]
    it.execute("sp.rewind\nOpenHRP.inc")
    assert it.value("sp.position").tolist() == [1, 2, 3]
    (tmp_path / "bad.pos").write_text("0 1 2 3\n0.005 1 2 x\n")
    with pytest.raises(SotError, match="bad.pos:2: not a line of numbers") as e:
        it.execute(f"sp.load {tmp_path / 'bad.pos'}", "s.sot")
    assert str(e.value.loc).startswith("s.sot:1:")
    assert len(it.pool.get("sp").postures) == 3  # the bad file added nothing
    with pytest.raises(SotError, match="no sequence loaded"):
        it.execute("new SeqPlay empty\nempty.position")
    with pytest.raises(SotError):
        it.execute(f"sp.load {tmp_path / 'missing.pos'}")  # a located message, not a traceback


def test_dshell_runs_the_lines_appended_to_its_file_after_a_tick(it: Interpreter, tmp_path: Path) -> None:
    buf = tmp_path / "script.buffer"
    robot(it)
    out = it.execute(f"new DShell dshell\ndshell.open {buf}\ndshell.latency 0\ndshell.start", "d.sot")
    assert "does not exist yet" in out  # followed anyway, as 2010's continuous stream
    assert it.execute("OpenHRP.inc") == ""
    buf.write_text("echo first\nset zero.out [38](" + ",".join(["0"] * 38) + ")\nnosuch.cmd\necho sec")
    out = it.execute("OpenHRP.inc")
    assert "first" in out and "sec" not in out  # the unfinished last line waits for its end
    assert f"{buf}:3:" in out and "nosuch" in out  # a failing line is reported with its place; the others ran
    with buf.open("a") as f:
        f.write("ond\n")
    assert "second" in it.execute("OpenHRP.inc")
    it.execute("dshell.stop")
    with buf.open("a") as f:
        f.write("echo third\n")
    assert "third" not in it.execute("OpenHRP.inc")
    with pytest.raises(SotError, match="no file to follow"):
        it.execute("new DShell other\nother.start")


def test_a_signal_added_twice_to_periodic_call_is_refreshed_once():
    """dynamic-graph's PeriodicCall kept its signals by name: a second `addSignal` replaced the first (2010 scripts
    add the same trigger from two imported files). A note, and one refresh per tick."""
    it = Interpreter(robot="talos")
    it.execute("new RobotSimu OpenHRP\nnew Dynamic dyn\nplug OpenHRP.state dyn.position\n"
               "OpenHRP.periodicCall addSignal dyn.com")
    out = it.execute("OpenHRP.periodicCall addSignal dyn.com", "twice.sot")
    assert out.startswith("twice.sot:1:1: note: dyn.com is already refreshed each tick")
    assert it.execute("OpenHRP.periodicCall print").count("dyn.com") == 1
