"""The floor engine of bench_floor.py is the graph's own control written out by hand: its configuration stays the
sotshell engine's to rounding, step after step, on both equality workloads (and with G1's joint-limit rows
active), so that its time is the floor of the same computation and not another controller's."""

from __future__ import annotations

import json

import numpy as np
import pytest

from benchmarks import bench_floor
from benchmarks.engines import load_engine
from benchmarks.workloads import WORKLOADS, Reference
from sotshell.robots.model import load_robot


def _engines(name: str):
    w = WORKLOADS[name]
    robot = load_robot(w.robot)
    ref = Reference(w, robot)
    return robot, load_engine("sotshell", w, robot, ref), load_engine("flat", w, robot, ref)


@pytest.mark.parametrize("name", ["talos-paper-stack", "g1-8-tasks"])
def test_the_flat_engine_gives_the_graphs_configuration(name: str) -> None:
    _, graph, flat = _engines(name)
    worst = 0.0
    for k in range(150):
        graph.step(k)
        flat.step(k)
        worst = max(worst, float(np.abs(graph.current_q() - flat.current_q()).max()))
    assert worst < 1e-12
    moved = np.abs(flat.current_q() - flat.ref.posture()).max()
    assert moved > 1e-3  # (the references move: the comparison is not of two robots standing still)


def test_the_flat_engine_with_joint_limit_rows_active() -> None:
    """G1 started with the right wrist near its limit: FeatureJointLimits' rows are in the stack, then the task
    takes the joint out of the zone. (A joint that the higher tasks need, started in its zone, makes the stack
    rank-deficient at a dead-beat gain: the robust path's rank decisions then follow rounding, and two
    computations of the same control part, as any two implementations would.)"""
    robot, graph, flat = _engines("g1-8-tasks")
    m = robot.model
    q = flat.ref.posture()
    i = m.joints[m.getJointId("right_wrist_yaw_joint")].idx_q
    lo, hi = m.lowerPositionLimit[i], m.upperPositionLimit[i]
    q[i] = lo + 0.05 * (hi - lo)
    graph.device.set_state(robot.q_to_state(q))
    flat.q = q.copy()
    rows, worst = [], 0.0
    for k in range(60):
        graph.step(k)
        flat.step(k)
        rows.append(flat.limit_rows)
        worst = max(worst, float(np.abs(graph.current_q() - flat.current_q()).max()))
    assert rows[0] >= 1 and rows[-1] == 0  # in the zone, then out of it
    assert worst < 1e-12


def test_bench_floor_writes_its_table_and_json(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(bench_floor, "WORKLOADS", ("talos-paper-stack",))
    monkeypatch.setattr(bench_floor, "ENGINES", ("sotshell", "flat", "daqp"))
    out = tmp_path / "floor.json"
    monkeypatch.setattr("sys.argv", ["bench_floor", "--steps", "20", "--json", str(out)])
    bench_floor.main()
    res = json.loads(out.read_text())
    row = res["rows"][0]
    assert row["workload"] == "talos-paper-stack" and row["steps"] == 20
    assert set(row["median_us"]) == {"sotshell", "flat", "daqp"}
    assert row["flat_vs_graph_max_dq"] < 1e-12
    assert row["flat_solve_alone_us"] > 0
    assert "| talos-paper-stack |" in bench_floor.table(res)
