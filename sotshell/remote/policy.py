"""What a remote client may not do unless the server was started with --allow-code, and the size limits.

Commands that read or write files on the server, or run code there, are refused remotely: every command that
declares a file argument (`run`, `import`, `loadPlugin(s)`, `writegraph`, `pushImportPaths`, a Tracer's `open`
and `plot`, a device's `snapshot` and `record`) and a periodic command (`periodicCall addCmd`, which would run
later, outside this check). Everything else (new, plug, set, get, push, rm, entity commands) is allowed. The
rule reads the command declarations, so a new command with a file argument is covered without a list here.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import SotError
from ..graph.commands import CommandSpec, PathArg
from ..shell.registry import resolve

if TYPE_CHECKING:
    from ..language.parser import Command
    from ..shell.interpreter import Interpreter

MAX_TEXT = 1 << 20  # characters of command text in one request
MAX_VALUES = 1_000_000  # doubles in one written vector
MAX_NAME = 1000  # characters of a signal or source name


def spec_of(it: Interpreter, head: str) -> CommandSpec | None:
    """The declaration the interpreter would dispatch a command `head` to (`registry.resolve`; None: a
    procedure, a signal print, an unknown name)."""
    return resolve(head, it.procs, it.pool.entities).spec


def refusal(it: Interpreter, cmd: Command) -> str | None:
    """Why a remote client may not run `cmd` (None: it may)."""
    spec = spec_of(it, cmd.head.text)
    if spec is None:
        return None
    if any(isinstance(a.type, PathArg) for a in spec.args):
        return f"'{cmd.head.text}' reads or writes files on the server"
    if spec.name in ("periodicCall", "periodicCallBefore") and cmd.args and cmd.args[0].text.lower() == "addcmd":
        return f"'{cmd.head.text} addCmd' would run commands at every tick, outside this check"
    return None


def completion_refused(it: Interpreter, line: str) -> bool:
    """Completing an argument of a command with a file argument would list the server's files."""
    words = line.split()
    if len(words) < 2 and not (words and line.endswith(" ")):
        return False
    spec = spec_of(it, words[0])
    return spec is not None and any(isinstance(a.type, PathArg) for a in spec.args)


def guard(allow_code: bool):  # -> Callable[[Interpreter, Command], None]
    """The check every remotely run command passes (see Interpreter.guarded)."""

    def check(it: Interpreter, cmd: Command) -> None:
        if allow_code:
            return
        why = refusal(it, cmd)
        if why is not None:
            raise SotError(f"refused: {why}; a remote client may do this only if the server was started with "
                           f"--allow-code", cmd.head.loc)

    return check
