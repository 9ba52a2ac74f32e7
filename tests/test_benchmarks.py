"""The benchmark suite runs, on tiny counts, so that it cannot rot: every workload, every engine (or a row
saying it is not installed), the targets reached to the workloads' stated tolerances, every JSON field."""

from __future__ import annotations

import contextlib
import io
import json
import math

import numpy as np
import pytest

from benchmarks import __main__ as bench
from benchmarks.engines import ENGINES, load_engine, missing
from benchmarks.workloads import WORKLOADS, Reference, TaskEvaluator, circle, squat, sway_y
from sotshell.robots.model import load_robot

STEPS, WARMUP = 12, 3
ROW_FIELDS = (
    "engine", "status", "strict", "version", "steps", "warmup", "step_us", "errors_end",
    "max_pos_error_end_m", "max_rot_error_end_rad", "max_pos_error_run_m", "max_rot_error_run_rad",
    "within_tolerance", "reached", "joint_limit_violation_rad", "joint_speed_over_limit_max", "info",
    "ratio_to_sotshell",
)
IK_FIELDS = ("kind", "status", "description", "robot", "nv", "rate_hz", "dt_s", "steps", "warmup",
             "joint_limits", "tasks", "engines", "wall_s")


@pytest.fixture(scope="module")
def result(tmp_path_factory) -> dict:
    """`python -m benchmarks --steps 12 --warmup 3 --json FILE`, every workload, read back from the file."""
    path = tmp_path_factory.mktemp("bench") / "bench.json"
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        rc = bench.main(["--steps", str(STEPS), "--warmup", str(WARMUP), "--json", str(path)])
    assert rc == 0
    res = json.loads(path.read_text())
    res["_printed"] = out.getvalue()
    return res


def test_json_has_machine_versions_and_every_workload(result: dict) -> None:
    assert set(result["workloads"]) == set(WORKLOADS)
    for key in ("date", "platform", "cpu", "cores"):
        assert key in result["machine"]
    for dist in ("python", "numpy", "pin", "mujoco", "pin-pink", "mink", "daqp"):
        assert dist in result["versions"]  # a version or "not installed"
    for name in WORKLOADS:
        assert name in result["_printed"]  # the table names every workload


@pytest.mark.parametrize("name", ["talos-paper-stack", "g1-8-tasks"])
def test_ik_workload_rows(result: dict, name: str) -> None:
    w = result["workloads"][name]
    for key in IK_FIELDS:
        assert key in w, key
    assert (w["steps"], w["warmup"]) == (STEPS, WARMUP)
    assert [r["engine"] for r in w["engines"]] == list(WORKLOADS[name].engines)
    for r in w["engines"]:
        if missing(r["engine"]):
            assert r["status"] == "not installed" and r["ratio_to_sotshell"] is None
            continue
        assert r["status"] == "ok", r.get("detail")
        for key in ROW_FIELDS:
            assert key in r, key
        st = r["step_us"]
        assert 0 < st["min"] <= st["median"] <= st["p95"] <= st["p99"] <= st["max"]
        assert r["reached"], (r["engine"], r["errors_end"])  # within the workload's stated tolerances
        assert all(r["within_tolerance"].values())
        assert r["joint_limit_violation_rad"] <= 1e-9
        assert r["strict"] == ENGINES[r["engine"]].strict
        assert math.isfinite(r["ratio_to_sotshell"])
    sot = next(r for r in w["engines"] if r["engine"] == "sotshell")
    assert sot["ratio_to_sotshell"] == pytest.approx(1.0)


def test_graph_overhead_and_full_tick(result: dict) -> None:
    g = result["workloads"]["graph-overhead"]
    assert g["status"] == "ok" and g["ticks"] == STEPS
    assert g["recompute_ns"]["median"] > 0 and g["cached_read_ns"]["p99"] > 0
    f = result["workloads"]["full-tick"]
    if not bench.REACH.is_file():
        assert f["status"] == "demos/reach.sot not found"
    else:
        assert f["status"] == "ok", f.get("detail")
        assert f["ticks"] == STEPS and f["ticks_per_s"] > 0 and f["real_time_factor"] > 0
        assert f["tick_us"]["median"] <= f["tick_us"]["p99"]


def test_missing_script_is_reported_not_raised(tmp_path) -> None:
    res = bench.run_full_tick(3, tmp_path / "reach.sot")
    assert res["status"].endswith("reach.sot not found")


def test_peer_not_installed_gets_a_row(monkeypatch) -> None:
    monkeypatch.setattr(bench, "missing", lambda name: ["pink"] if name == "pink" else [])
    res = bench.run_ik_workload(WORKLOADS["talos-paper-stack"].sized(2, 0), engines=["pink"])
    (row,) = res["engines"]
    assert row["engine"] == "pink" and row["status"] == "not installed"
    assert "pink" in row["detail"] and row["ratio_to_sotshell"] is None
    from rich.console import Console

    console = Console(file=io.StringIO(), width=200)
    for t in bench.tables({"workloads": {"talos-paper-stack": res}}):
        console.print(t)
    printed = console.file.getvalue()
    assert "not installed" in printed and "missing module(s): pink" in printed


@pytest.mark.parametrize("name", ["talos-paper-stack", "g1-8-tasks"])
def test_engines_solve_the_same_problem(name: str) -> None:
    """Same model, targets and steps: the two strict engines (eq. 8 and DAQP's lexicographic QP) reach the
    same configuration, and so do the two weighted ones (pink, mink) -- the comparison is like for like."""
    w = WORKLOADS[name]
    robot = load_robot(w.robot)
    ref = Reference(w, robot)
    groups = [("sotshell", "daqp"), ("pink", "mink")]
    for pair in groups:
        if any(missing(e) for e in pair):
            continue
        engines = [load_engine(e, w, robot, ref) for e in pair]
        for k in range(20):
            for e in engines:
                e.step(k)
        qa, qb = (e.current_q() for e in engines)
        assert np.abs(qa - qb).max() < 1e-6, pair


def test_references_start_at_the_initial_pose() -> None:
    for offset in (sway_y(0.0, 0.04, 0.5), circle(0.0, 0.02, 0.8, 0, -1.0), squat(0.0, 0.06, 0.5)):
        assert np.allclose(offset, 0.0)
    pts = np.array([circle(t, 0.025, 0.8) for t in np.linspace(0, 1.25, 50)])
    centre = np.array([0.0, 0.025, 0.0])
    assert np.allclose(np.linalg.norm(pts - centre, axis=1), 0.025)
    assert squat(1.0, 0.06, 0.5)[2] == pytest.approx(-0.06)
    w = WORKLOADS["talos-paper-stack"]
    robot = load_robot(w.robot)
    ref = Reference(w, robot)
    ev = TaskEvaluator(ref)
    errors = ev.errors(ref.posture(), 0.0)
    assert all(v < 1e-12 for name, e in errors.items() if name != "posture" for v in e.values())
    assert ev.joint_limit_violation(ref.posture()) == 0.0


def test_full_tick_split_times_the_solver() -> None:
    """bench_tick's split: the solver's time (its one entry, solve_stacked) apart from the rest of the graph."""
    from benchmarks.bench_tick import fast_mode

    out = fast_mode("talos")
    split = out["tick_us"]
    assert out["ticks"] > 0 and not out["fell"]
    assert split["sot_solve"] > 0 and split["graph"] > 0 and split["physics"] > 0
    assert split["sot_solve"] + split["graph"] < split["total"]
