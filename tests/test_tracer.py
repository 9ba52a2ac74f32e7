"""The Tracer: one file per signal, a line `time values...` per tick, through the real interpreter.

Time is advanced by hand (`it.pool.time += 1`, then `after_tick(t)` as a device does, or `tr.record`)."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from sotshell import Interpreter, SotError


@pytest.fixture
def it() -> Interpreter:
    return Interpreter()


def rows(path) -> list[list[float]]:
    return [[float(x) for x in line.split()] for line in path.read_text().splitlines()]


def graph(it: Interpreter, d) -> None:
    it.execute("new VectorConstant v\nv.set [3](1,2,3)\n"
               "new Compose<RPY+T> c\nset c.in1 [3](0,0,0.5)\nset c.in2 [3](1,2,3)\n"
               f"new Tracer tr\ntr.add v.out vec\ntr.add c.out homo\ntr.open {d} run_ .dat")


def test_after_tick_writes_a_line_per_tick_per_signal(it, tmp_path):
    graph(it, tmp_path)
    tr = it.pool.entities["tr"]
    it.execute("tr.start")
    for t in range(1, 4):
        it.pool.time = t
        it.execute(f"v.[] 0 {t * 10}")
        tr.after_tick(t)
    tr.after_tick(3)  # the same time again: no second line
    it.execute("tr.stop")
    assert rows(tmp_path / "run_vec.dat") == [[1, 10, 2, 3], [2, 20, 2, 3], [3, 30, 2, 3]]
    homo = rows(tmp_path / "run_homo.dat")
    assert [r[0] for r in homo] == [1, 2, 3]
    m = np.array(homo[0][1:]).reshape(4, 4)  # row after row
    assert np.allclose(m, it.value("c.out"))
    assert m[0, 3] == 1 and m[2, 3] == 3


def test_values_are_written_exactly(it, tmp_path):
    it.execute(f"new VectorConstant v\nv.set [3](0.1,-1e-300,nan)\nnew Tracer tr\ntr.add v.out\n"
               f"tr.open {tmp_path}\ntr.record\ntr.close")
    line = (tmp_path / "v-out.dat").read_text()
    assert line == "0 0.1 -1e-300 nan\n"


def test_nothing_is_recorded_before_start_or_after_stop(it, tmp_path):
    graph(it, tmp_path)
    tr = it.pool.entities["tr"]
    it.pool.time = 1
    tr.after_tick(1)
    it.execute("tr.start")
    it.pool.time = 2
    tr.after_tick(2)
    it.execute("tr.stop")
    it.pool.time = 3
    tr.after_tick(3)
    it.execute("tr.start")
    it.pool.time = 4
    tr.after_tick(4)
    it.execute("tr.close")
    assert [r[0] for r in rows(tmp_path / "run_vec.dat")] == [2, 4]
    it.pool.time = 5
    tr.after_tick(5)  # closed: nothing, and no error
    assert [r[0] for r in rows(tmp_path / "run_vec.dat")] == [2, 4]


def test_record_writes_the_current_time_once(it, tmp_path):
    graph(it, tmp_path)
    it.execute("tr.record\ntr.record")
    it.pool.time += 1
    it.execute("v.[] 2 -4\ntr.record\ntr.close")
    assert rows(tmp_path / "run_vec.dat") == [[0, 1, 2, 3], [1, 1, 2, -4]]


def test_buffered_until_stop(it, tmp_path):
    graph(it, tmp_path)
    tr = it.pool.entities["tr"]
    it.execute("tr.start")
    it.pool.time = 1
    tr.after_tick(1)
    assert (tmp_path / "run_vec.dat").read_text() == ""  # still in the buffer
    it.execute("tr.stop")
    assert rows(tmp_path / "run_vec.dat") == [[1, 1, 2, 3]]


def test_triger_records_like_periodic_call(it, tmp_path):
    graph(it, tmp_path)
    it.execute("tr.start")
    for t in (1, 2):
        it.pool.time = t
        it.value("tr.triger")
    it.execute("tr.close")
    assert [r[0] for r in rows(tmp_path / "run_vec.dat")] == [1, 2]


def test_add_after_open_opens_its_file_and_names_must_differ(it, tmp_path):
    graph(it, tmp_path)
    it.execute("new VectorConstant w\nw.set [1](7)\ntr.add w.out\ntr.record\ntr.close")
    assert rows(tmp_path / "run_w-out.dat") == [[0, 7]]
    with pytest.raises(SotError) as e:
        it.execute("tr.add w.out vec", "x.sot")
    assert e.value.line == 1 and "'vec'" in e.value.message


def test_open_makes_the_directory_and_close_clear(it, tmp_path):
    d = tmp_path / "a" / "b"
    it.execute(f"new VectorConstant v\nv.set [1](1)\nnew Tracer tr\ntr.add v.out x\n"
               f"tr.open {d} p_ .txt\ntr.record")
    it.execute("tr.clear")
    assert rows(d / "p_x.txt") == [[0, 1]]  # clear closed (and so wrote out) the file
    assert it.pool.entities["tr"].traces == []
    assert "x" not in it.execute("tr.print").split("traced:")[1]


def test_record_without_open_is_a_located_error(it):
    with pytest.raises(SotError) as e:
        it.execute("new Tracer tr\n\ntr.record", "s.sot")
    assert (e.value.line, e.value.column) == (3, 1) and "tr.open" in e.value.message


def test_open_in_a_place_that_cannot_be_written_is_an_error(it, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    it.execute(f"new VectorConstant v\nnew Tracer tr\ntr.add v.out\ntr.open {tmp_path}")
    with pytest.raises(SotError) as e:
        it.execute(f"tr.open {blocker}/sub")
    assert e.value.line == 1
    it.execute("tr.record\ntr.close")  # the old files are still the ones in use
    assert (tmp_path / "v-out.dat").read_text() == "0\n"  # an empty vector: the time alone


def test_record_reports_a_signal_that_cannot_be_computed_and_writes_nothing(it, tmp_path):
    it.execute(f"new VectorConstant v\nnew Selec<vector> s\nnew Tracer tr\ntr.add v.out\ntr.add s.out\n"
               f"tr.open {tmp_path}")
    with pytest.raises(SotError, match="not plugged"):
        it.execute("tr.record")
    it.execute("tr.close")
    assert (tmp_path / "v-out.dat").read_text() == ""


def test_after_tick_skips_a_failing_signal_with_one_warning(it, tmp_path):
    printed: list[str] = []
    it.sink = printed.append
    it.execute(f"new VectorConstant v\nv.set [1](1)\nnew Selec<vector> s\nnew Tracer tr\n"
               f"tr.add s.out\ntr.add v.out\ntr.open {tmp_path}\ntr.start")
    tr = it.pool.entities["tr"]
    for t in (1, 2, 3):
        it.pool.time = t
        tr.after_tick(t)
    warnings = [p for p in printed if "s.out" in p]
    assert len(warnings) == 1 and "warning" in warnings[0]
    it.execute("destroy v")
    it.pool.time = 4
    tr.after_tick(4)
    it.execute("tr.close")
    assert [r[0] for r in rows(tmp_path / "v-out.dat")] == [1, 2, 3]
    assert (tmp_path / "s-out.dat").read_text() == ""
    assert any("destroyed" in p for p in printed)


def test_destroy_writes_the_files_out(it, tmp_path):
    graph(it, tmp_path)
    it.execute("tr.record\ndestroy tr")
    assert rows(tmp_path / "run_vec.dat") == [[0, 1, 2, 3]]


def test_start_without_open_warns(it):
    out = it.execute("new Tracer tr\ntr.start")
    assert "warning" in out and "tr.open" in out


def test_plot_without_matplotlib_says_how_to_install_it(it, tmp_path, monkeypatch):
    for mod in ("matplotlib", "matplotlib.figure", "matplotlib.backends", "matplotlib.backends.backend_agg"):
        monkeypatch.setitem(sys.modules, mod, None)  # as if it were not installed: importing it fails
    graph(it, tmp_path)
    with pytest.raises(SotError) as e:
        it.execute("tr.record\ntr.plot out.png", "p.sot")
    assert e.value.line == 2 and "pip install -e '.[plot]'" in e.value.message


def test_plot_writes_a_png(it, tmp_path):
    pytest.importorskip("matplotlib")
    graph(it, tmp_path)
    it.execute("tr.start")
    tr = it.pool.entities["tr"]
    for t in range(1, 6):
        it.pool.time = t
        it.execute(f"v.[] 1 {t * t}")
        tr.after_tick(t)
    out = it.execute(f"tr.plot {tmp_path}/plot.png")
    assert "2 signals" in out
    assert (tmp_path / "plot.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    it.execute("tr.plot")
    assert (tmp_path / "run_tr.png").is_file()
