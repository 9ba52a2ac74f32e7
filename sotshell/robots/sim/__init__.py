"""MuJoCo simulation of the robots.

Importing this package chooses MuJoCo's offscreen GL backend when MUJOCO_GL is unset and no display exists
(EGL, then OSMesa: `gl.py`; it must be set before mujoco is imported); the modules themselves load lazily.
"""

from __future__ import annotations

import importlib
from typing import Any

from .gl import choose_backend

choose_backend()

_EXPORTS = {
    "Simulation": "sotshell.robots.sim.simulation",
    "write_png": "sotshell.robots.sim.simulation",
    "MujocoRobot": "sotshell.robots.sim.mujoco_model",
    "build_mujoco_model": "sotshell.robots.sim.mujoco_model",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
