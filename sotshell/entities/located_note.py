"""A located note: what a 2010 command that sotshell accepts does here instead (`file:line:col: note: ...`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..graph.pool import Pool


def note(pool: Pool, text: str) -> None:
    """Print `text` as a note located at the command being run (the interpreter's current command)."""
    pool.session.note(text)
