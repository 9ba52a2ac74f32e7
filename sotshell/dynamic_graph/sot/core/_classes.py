"""The entity classes the helpers build with (made from the session's factory at first use)."""

from __future__ import annotations

from typing import Any


def cls(name: str) -> Any:
    from ...classes import py_class

    return py_class(name)
