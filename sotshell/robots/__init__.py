"""Robot models. Lazy: importing this package does not import Pinocchio (slow); names load on first use."""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "RobotDescription": "sotshell.robots.description",
    "load_description": "sotshell.robots.description",
    "example_robot_data_dir": "sotshell.robots.description",
    "available_robots": "sotshell.robots.description",
    "RobotModel": "sotshell.robots.model",
    "load_robot": "sotshell.robots.model",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
