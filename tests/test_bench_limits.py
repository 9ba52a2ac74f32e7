"""The talos-limits benchmark (benchmarks/bench_limits.py) on a few steps: every engine runs on the same rows;
the strict ones keep the joint limits and the CoM's margin in the polygon at every step."""

from __future__ import annotations

import pytest

from benchmarks.bench_limits import run_limits, table
from benchmarks.engines import missing
from benchmarks.workloads import POLYGON_MARGIN, TALOS_LIMITS


@pytest.fixture(scope="module")
def res() -> dict:
    return run_limits(TALOS_LIMITS.sized(30, 5))


def test_every_engine_runs(res):
    assert [r["engine"] for r in res["engines"]] == list(TALOS_LIMITS.engines)
    for r in res["engines"]:
        assert r["status"] == ("not installed" if missing(r["engine"]) else "ok"), r.get("detail")
    assert "talos-limits" in table(res)


def test_strict_engines_keep_limits_feet_and_polygon(res):
    for r in res["engines"]:
        if r["status"] != "ok" or not r["strict"]:
            continue
        assert r["joint_limit_violation_max_rad"] <= 1e-9, r["engine"]
        assert r["joint_speed_over_limit_max_rad_s"] <= 1e-6, r["engine"]
        assert r["feet_error_max_m"] <= 2e-3, r["engine"]
        assert r["polygon_margin_min_m"] >= POLYGON_MARGIN - 1e-3, r["engine"]
        assert r["hand_error_end_m"] > 0.3  # out of reach


def test_sotshell_and_daqp_agree_on_the_hand(res):
    rows = {r["engine"]: r for r in res["engines"] if r["status"] == "ok"}
    if "daqp" in rows:
        assert abs(rows["sotshell"]["hand_error_end_m"] - rows["daqp"]["hand_error_end_m"]) < 0.05
