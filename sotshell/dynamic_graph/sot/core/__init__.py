"""`dynamic_graph.sot.core`: every entity class of sotshell by its sot-core name (`SOT`, `Task`,
`FeaturePoint6d`, `GainAdaptive`, ...; the robot `RobotSimu` / `Device`), and `Flags`."""

from __future__ import annotations

from typing import Any

from ...flags import Flags  # noqa: F401  (sot-core's place of it)


def __getattr__(name: str) -> Any:
    if name.startswith("__"):
        raise AttributeError(name)
    from ...classes import py_class

    try:
        cls = py_class(name)
    except ImportError as e:
        if name[:1].isupper():  # `from ... import Name`: the message that names the closest class
            raise
        raise AttributeError(str(e)) from None
    globals()[name] = cls
    return cls
