"""Robot models. Lazy: importing this package does not import Pinocchio (slow); names load on first use."""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "RobotDescription": "sotshell.robot.description",
    "load_description": "sotshell.robot.description",
    "example_robot_data_dir": "sotshell.robot.description",
    "available_robots": "sotshell.robot.description",
    "RobotModel": "sotshell.robot.model",
    "load_robot": "sotshell.robot.model",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
