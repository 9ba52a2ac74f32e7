"""Builtins of the 2010 C++ shell that have no object in sotshell, accepted with a located note."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..graph.commands import Arg, Text, command

if TYPE_CHECKING:
    from .interpreter import Interpreter


@command("debugtrace", Arg("args", Text(), rest=True, default=()),
         help="2010: the C++ debug trace (on|off|open FILE|close); a note here: SOTSHELL_DEBUG=1 shows tracebacks.")
def debugtrace(it: Interpreter, args: list[str]) -> str:
    cmd = it.current_command
    where = f"{cmd.loc}: " if cmd is not None else ""
    what = f" {' '.join(args)}" if args else ""
    return (f"{where}note: debugtrace{what}: sotshell has no C++ debug trace (set SOTSHELL_DEBUG=1 to see where an "
            f"internal error comes from)")
