"""Builtins of the 2010 C++ shell (dynamic-graph's shell-functions) that sotshell did not have: `debugtrace` and
`synchro` (accepted with a located note: sotshell has neither a C++ debug trace nor signal periods), `beep`,
and `completion FILE` (the completion list of the current graph, written to a file)."""

from __future__ import annotations

from pathlib import Path

from ..graph.commands import Arg, PathArg, SignalArg, Text
from ..graph.signal import Signal
from .registry import Shell, builtin


def _note(it: Shell, text: str) -> str:
    cmd = it.current_command
    where = f"{cmd.loc}: " if cmd is not None else ""
    return f"{where}note: {text}"


@builtin("debugtrace", Arg("args", Text(), rest=True, default=()), reads_only=True,
         help="2010: open/close the C++ debug trace (true|false [FILE]); a note here: SOTSHELL_DEBUG=1 shows "
              "tracebacks.")
def debugtrace(it: Shell, args: list[str]) -> str:
    what = f" {' '.join(args)}" if args else ""
    return _note(it, f"debugtrace{what}: sotshell has no C++ debug trace (set SOTSHELL_DEBUG=1 to see where an "
                     f"internal error comes from)")


@builtin("synchro", Arg("signal", SignalArg()), Arg("period", Text(), rest=True, default=()), reads_only=True,
         help="2010: recompute a signal every PERIOD ticks; a note here: signals are computed when read.")
def synchro(it: Shell, sig: Signal, args: list[str]) -> str:
    return _note(it, f"synchro {sig.fullname}{' ' + ' '.join(args) if args else ''}: sotshell computes a signal "
                     f"when it is read, at most once a tick (period 1)")


@builtin("beep", reads_only=True, help="Ring the terminal's bell.")
def beep(it: Shell) -> str:
    return "\aBeep!"


@builtin("completion", Arg("file", PathArg()), reads_only=True,
         help="Write the completion list of the current graph to a file.")
def completion(it: Shell, path: str) -> str:
    names: list[str] = []
    for name, e in it.pool.entities.items():
        names.append(name)
        names += [f"{name}.{s}" for s in e.signals]
        names += [f"{name}.{c}" for c in e.commands()]
    Path(path).write_text("\n".join(sorted(set(names))) + "\n")
    return f"{len(names)} names written to {path}"

