"""MuJoCo simulation of the robots.

Importing this package sets MUJOCO_GL=osmesa when it is unset and no display exists (it must be set before
mujoco is imported); the modules themselves load lazily.
"""

from __future__ import annotations

import importlib
import os
from typing import Any

if "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
    os.environ["MUJOCO_GL"] = "osmesa"

_EXPORTS = {
    "Simulation": "sotshell.sim.simulation",
    "write_png": "sotshell.sim.simulation",
    "MujocoRobot": "sotshell.sim.mujoco_model",
    "build_mujoco_model": "sotshell.sim.mujoco_model",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
