"""demos/reach-far.sot on MuJoCo, its run summary: the hand asked 1.5 m ahead and to the side (out of reach) with
joint limits at the top of the stack, the CoM in the feet's support polygon and the hand kept out of the torso."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "demos" / "reach-far.sot"


def _summary(robot: str, tmp_path: Path) -> dict:
    out = tmp_path / f"reach-far-{robot}.json"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-m", "sotshell.shell.cli", "--robot", robot, str(DEMO), "--summary",
                        str(out)], capture_output=True, text=True, env=env, timeout=900)
    assert r.returncode == 0, r.stdout + r.stderr
    return json.loads(out.read_text())


def _check(s: dict) -> None:
    assert s["ticks"] == 1600 and not s["fell"]
    # the commanded joints never went beyond a limit (the device would have held them: it counts such ticks)
    assert s["position_limited_ticks"] == 0 and s["velocity_limited_ticks"] == 0
    assert s["support_polygon_min_margin_m"] >= 0.01  # the CoM at least 1 cm inside the polygon, always
    assert s["self_collision_min_distance_m"] >= s["self_collision_safety_distance_m"]
    tasks = s["tasks"]
    assert tasks["taskFeet"] < 5e-3 and tasks["taskWaist"] < 1e-6
    assert tasks["taskLh"] > 0.3  # out of reach: the hand stops short of its target


def test_reach_far_talos(tmp_path):
    _check(_summary("talos", tmp_path))


@pytest.mark.slow
def test_reach_far_g1(tmp_path):
    _check(_summary("g1", tmp_path))
