"""`sotshell sweep`: parameters, rows, JSON/CSV, a local Dask cluster of 2 workers."""

import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

from sotshell.sweep.output import flatten, make_row, write_rows
from sotshell.sweep.params import ParamError, combinations, parse_param, parse_params

ROOT = Path(__file__).resolve().parents[1]
STAND = ROOT / "tests" / "data" / "sweep-stand.sot"


def test_range_is_inclusive_and_clean():
    p = parse_param("force=0:1:0.1")
    assert p.values[:4] == ("0", "0.1", "0.2", "0.3") and p.values[-1] == "1" and len(p.values) == 11
    assert (p.low, p.high) == (0.0, 1.0)
    assert parse_param("angle=0:315:45").values == ("0", "45", "90", "135", "180", "225", "270", "315")


def test_list_and_robot():
    assert parse_param("robot=talos,g1").values == ("talos", "g1")
    assert parse_param("gain=2").values == ("2",)


@pytest.mark.parametrize("spec, words", [
    ("force", "NAME="), ("=1,2", "NAME="), ("2x=1", "not a variable name"), ("f=", "no value"),
    ("f=1:2", "three numbers"), ("f=3:1:1", "FIRST <= LAST"), ("f=0:1:0", "STEP > 0"), ("f=a:b:c", "of numbers"),
    ("f=1,,2", "empty value")])
def test_bad_params_say_why(spec, words):
    with pytest.raises(ParamError, match=words):
        parse_param(spec)


def test_a_param_given_twice():
    with pytest.raises(ParamError, match="twice"):
        parse_params(["a=1", "a=2"])


def test_grid_and_sample():
    params = parse_params(["a=1,2", "b=0:20:10"])
    grid = combinations(params)
    assert len(grid) == 6 and grid[0] == {"a": "1", "b": "0"} and grid[-1] == {"a": "2", "b": "20"}
    s1 = combinations(params, samples=5, seed=3)
    assert s1 == combinations(params, samples=5, seed=3) and len(s1) == 5
    assert all(r["a"] in ("1", "2") and 0.0 <= float(r["b"]) <= 20.0 for r in s1)
    assert all(float(r["b"]) == int(r["b"]) for r in s1)  # a range of whole numbers draws whole numbers
    c = combinations(parse_params(["c=0:2:0.5", "t=720:1115:5"]), samples=40, seed=3)
    assert all(0.0 <= float(r["c"]) <= 2.0 and 720 <= int(r["t"]) <= 1115 for r in c)
    assert len({r["c"] for r in c}) == 40  # drawn in the range, not on the grid
    assert len({int(r["t"]) % 5 for r in c}) > 1  # nor on a whole range's grid: between its steps too


def test_rows_flatten_the_summary(tmp_path):
    result = {"status": "ok", "error": None, "wall_s": 1.0,
              "summary": {"robot": "g1", "fell": False, "walk": {"distance_m": 1.2}, "tick_us": {"total": 3}}}
    row = make_row(4, {"force": "60", "angle": "22.5", "robot": "g1"}, "g1", result)
    assert row["run"] == 4 and row["force"] == 60 and row["angle"] == 22.5 and row["robot"] == "g1"
    assert row["walk.distance_m"] == 1.2 and "tick_us.total" not in row
    assert flatten({"a": {"b": {"c": 1}}}) == {"a.b.c": 1}
    write_rows(str(tmp_path / "r.csv"), [row], {})
    head, line = (tmp_path / "r.csv").read_text().splitlines()
    assert head.split(",")[:4] == ["run", "force", "angle", "robot"] and line.startswith("4,60,22.5,g1,ok")


def sweep(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "sweep", *args], text=True,
                          capture_output=True, cwd=cwd, timeout=600)


def test_a_sweep_of_four_runs_on_two_workers(tmp_path):
    """Four short MuJoCo runs on a local cluster of 2 workers: three stand, the fourth fails (its $ticks is
    not a number) and is recorded as failed; the rows, the JSON and the picture come out."""
    out = tmp_path / "rows.json"
    png = tmp_path / "map.png"
    r = sweep(str(STAND), "--param", "ticks=20,40,60,x", "--param", "gain=2", "--robot", "g1", "-c", "echo $ticks",
              "--workers", "2", "--timeout", "300", "-o", str(out), "--plot", str(png))
    assert r.returncode == 0, r.stderr + r.stdout
    data = json.loads(out.read_text())
    assert data["sweep"]["workers"] == 2 and data["sweep"]["done"] == 4
    rows = data["rows"]
    assert [row["run"] for row in rows] == [0, 1, 2, 3]
    by_ticks = {row["ticks"] if row["status"] == "ok" else "x": row for row in rows}
    assert set(by_ticks) == {20, 40, 60, "x"}
    assert by_ticks[40]["sim_time_s"] == pytest.approx(0.2) and by_ticks[40]["robot"] == "g1"
    assert by_ticks[20]["fell"] is False and by_ticks[20]["tasks.taskPosture"] is not None
    bad = by_ticks["x"]
    assert bad["status"] == "failed" and "sweep-stand.sot:17:" in bad["error"] and "integer" in bad["error"]
    assert "4 runs on 2 workers" in r.stdout and "3 ok, 1 failed" in r.stdout
    assert png.stat().st_size > 1000


def test_a_run_over_its_time_limit_is_recorded_as_timed_out(tmp_path):
    out = tmp_path / "rows.csv"
    # (10 million ticks, 14 simulated hours, cannot end within 8 s; 100000 once did in CI: G1 standing on its posture
    # task ticks in about 80 us here, and the run ended "ok" before its limit)
    r = sweep(str(STAND), "--param", "ticks=20,10000000", "--robot", "g1", "--workers", "1", "--timeout", "8",
              "-o", str(out), "-q")
    assert r.returncode == 0, r.stderr + r.stdout
    with out.open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert [(r["ticks"], r["status"]) for r in rows] == [("20", "ok"), ("10000000", "timed out")]
    assert "time limit" in rows[1]["error"] and rows[0]["error"] == ""


def test_sweep_argument_errors():
    r = sweep(str(STAND), "--param", "ticks=1:2")
    assert r.returncode == 2 and "three numbers" in r.stderr
    r = sweep("no/such.sot", "--param", "a=1")
    assert r.returncode == 2 and "does not exist" in r.stderr


def test_the_command_line_gives_variables(tmp_path):
    f = tmp_path / "v.sot"
    f.write_text("param b 5\necho $a and $b\n")
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", str(f), "--param", "a=1", "--param", "b=2"],
                       text=True, capture_output=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "1 and 2", r.stderr
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", str(f)], text=True, capture_output=True,
                       timeout=120)
    assert r.returncode == 1 and f"{f}:2:6: error: undefined variable '$a'" in r.stderr


def test_the_benchmark_reads_the_force_a_robot_falls_from():
    from benchmarks.bench_sweep import falls_from

    rows = [{"robot": "g1", "stabilizer": "start", "angle": a, "force": f, "status": s}
            for a, f, s in [(0, 15, "ok"), (0, 30, "fell"), (0, 60, "fell"), (90, 15, "ok"), (90, 30, "ok")]]
    assert falls_from(rows) == {"g1": {"start": {"0": 30.0, "90": None}}}


def test_the_picture_of_a_heat_map(tmp_path):
    from sotshell.sweep.plot import plot_sweep

    rows = [{"run": i, "a": a, "b": b, "status": "fell" if a * b > 2 else "ok", "x": a + b}
            for i, (a, b) in enumerate((a, b) for a in (1, 2, 3) for b in (0.5, 1.0))]
    assert "heat map of survived" in plot_sweep(rows, ["a", "b"], str(tmp_path / "h.png"))
    assert "heat map of x" in plot_sweep(rows, ["a", "b"], str(tmp_path / "x.png"), metric="x")
    assert (tmp_path / "h.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="numeric"):
        plot_sweep([{"run": 0, "c": "u", "status": "ok"}, {"run": 1, "c": "v", "status": "ok"}], ["c"],
                   str(tmp_path / "n.png"))


def _interrupted_sweep(after_s: float, *extra: str, alive: bool = False) -> subprocess.CompletedProcess:
    """A sweep of two endless runs (G1 standing a million ticks) started as `sotshell sweep` starts, sent SIGINT
    after ``after_s`` s (``alive``: checking it still runs then); its status and output. SIGINT as a terminal
    gives it: a suite started in the background by a shell without job control ignores SIGINT, and a child
    would inherit that."""
    import signal
    import time

    p = subprocess.Popen([sys.executable, "-c", "import sys; from sotshell.cli import main; sys.exit(main())",
                          "sweep", str(STAND), "--param", "ticks=1000000,1000001", "--robot", "g1", "--workers", "1",
                          *extra], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        time.sleep(after_s)
        if alive:
            assert p.poll() is None
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=120)
    finally:
        if p.poll() is None:
            p.kill()
    return subprocess.CompletedProcess(p.args, p.returncode, stdout, stderr)


def test_ctrl_c_cancels_the_sweep_and_keeps_the_rows(tmp_path):
    """SIGINT while long runs go: the sweep stops (status 130), says so, and writes what it has."""
    out = tmp_path / "rows.json"
    # the cluster up, a run under way (a run of a million ticks takes minutes)
    r = _interrupted_sweep(20, "-o", str(out), alive=True)
    assert r.returncode == 130, r.stderr
    assert "interrupted: 0 of 2 runs done" in r.stderr
    data = json.loads(out.read_text())
    assert data["sweep"]["interrupted"] is True and data["rows"] == []


@pytest.mark.parametrize("after_s", [0.3, 1.0, 2.0, 3.0, 4.5])
def test_ctrl_c_while_it_starts_is_a_word_not_a_traceback(after_s):
    """SIGINT while the libraries load or the local cluster starts (the first seconds): status 130 and a word,
    never a Python traceback (a half-started cluster is closed and forgotten, so that distributed's own exit
    handler does not close it again and assert)."""
    r = _interrupted_sweep(after_s)
    assert r.returncode == 130, r.stderr
    assert "Traceback" not in r.stderr + r.stdout and "interrupted" in r.stderr, r.stderr


def test_a_sweep_run_closes_its_session(tmp_path):
    """A run's Interpreter is closed as the command line closes its own (`Interpreter.close`): the services
    its session holds (a server, a viewer) are closed, each run's."""
    from sotshell.sweep.runner import run_one

    script = tmp_path / "probe.sot"
    plugin = ROOT / "tests" / "data" / "session_probe.py"
    script.write_text(f"loadPlugin {plugin}\nnew SessionProbe p\np.marker $marker\n")
    for i in range(2):
        marker = tmp_path / f"closed{i}"
        result = run_one(str(script), {"marker": str(marker)})
        assert result["status"] == "ok", result
        assert marker.read_text() == "closed\n"
