"""What a newcomer's machine needs: the offscreen renderer chosen from what is installed (EGL, then OSMesa, or
a message naming both), a failed --record reported by the exit status, and honest wall times."""

from __future__ import annotations

import ctypes.util
import json

import pytest

from sotshell.shell.cli import main
from sotshell.robots.sim import gl


def test_the_headless_backend_is_the_first_whose_library_is_installed():
    env: dict[str, str] = {}
    chosen = gl.choose_backend(env)
    present = [b for b, lib, _ in gl.HEADLESS if ctypes.util.find_library(lib)]
    assert chosen == (present[0] if present else None)
    assert env.get("MUJOCO_GL") == chosen
    assert gl.HEADLESS[0][0] == "egl"  # EGL first, then OSMesa


def test_a_given_backend_or_a_display_is_left_alone():
    env = {"MUJOCO_GL": "osmesa"}
    assert gl.choose_backend(env) == "osmesa" and env == {"MUJOCO_GL": "osmesa"}
    env = {"DISPLAY": ":0"}
    assert gl.choose_backend(env) is None and "MUJOCO_GL" not in env


def test_without_any_backend_the_message_names_both():
    msg = gl.no_backend_message()
    assert "MUJOCO_GL=egl" in msg and "MUJOCO_GL=osmesa" in msg and "libosmesa6" in msg and "libegl1" in msg
    assert "MUJOCO_GL=egl" in gl.other_hint("osmesa") and "MUJOCO_GL=osmesa" in gl.other_hint("egl")


def test_a_record_that_cannot_be_made_exits_non_zero(tmp_path, capsys):
    control = ["-c", "new Device OpenHRP", "-c", "new VectorConstant u", "-c", "u.resize 38",
               "-c", "plug u.out OpenHRP.control", "-c", "OpenHRP.play 4"]
    assert main([*control, "--record", str(tmp_path / "run.avi")]) == 1
    assert "mp4 or a .gif" in capsys.readouterr().err
    assert main(["-c", "echo no robot", "--record", str(tmp_path / "run.gif")]) == 1
    assert "no video was written" in capsys.readouterr().err


def test_a_paced_summary_reports_the_wall_clock_and_the_compute_time_apart(tmp_path):
    out = tmp_path / "s.json"
    rc = main(["-c", "new Device OpenHRP", "-c", "new VectorConstant u", "-c", "u.resize 38",
               "-c", "plug u.out OpenHRP.control", "-c", "OpenHRP.play 60", "--realtime", "--summary", str(out)])
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["sim_time_s"] == pytest.approx(0.3)
    assert data["wall_time_s"] >= 0.29  # 60 ticks paced at 5 ms take 0.3 s of wall clock
    assert data["realtime_factor"] == pytest.approx(data["sim_time_s"] / data["wall_time_s"])
    assert data["realtime_factor"] < 1.05
    assert data["compute_time_s"] < data["wall_time_s"]
    assert data["compute_realtime_factor"] > data["realtime_factor"]
    assert data["session_wall_time_s"] >= data["wall_time_s"]
