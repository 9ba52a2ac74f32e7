"""The interactive prompt: line editing, history in ~/.sotshell_history, tab completion from the command
declarations, rich-coloured errors. Ctrl-C cancels the line, Ctrl-D leaves."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import SotError

if TYPE_CHECKING:
    from rich.console import Console

    from .interpreter import Interpreter


def history_path() -> Path:
    return Path(os.environ.get("SOTSHELL_HISTORY", Path.home() / ".sotshell_history"))


def interact(it: Interpreter, out: Console, err: Console) -> None:
    if not sys.stdin.isatty():
        _read_stdin(it, err)
        return
    from prompt_toolkit import PromptSession
    from prompt_toolkit.completion import Completer, Completion
    from prompt_toolkit.history import FileHistory

    class _Completer(Completer):
        def get_completions(self, document, complete_event):
            text = document.text_before_cursor
            word = text.split()[-1] if text.strip() and not text.endswith(" ") else ""
            for cand in it.complete(text):
                yield Completion(cand, start_position=-len(word))

    try:
        history = FileHistory(str(history_path()))
    except OSError:
        history = None
    session: PromptSession = PromptSession(history=history, completer=_Completer(), complete_while_typing=False)
    out.print("sotshell — the Stack of Tasks shell. 'help' lists the commands, Ctrl-D leaves.", style="dim")
    n = 0
    while True:
        try:
            line = session.prompt(it.prompt)
        except KeyboardInterrupt:
            continue
        except EOFError:
            break
        n += 1
        _run_line(it, line, f"<stdin:{n}>", err)


def _run_line(it: Interpreter, line: str, name: str, err: Console) -> None:
    if not line.strip():
        return
    try:
        it.execute(line, name)
    except SotError as e:
        err.print(e.format(), style="bold red", markup=False)
    except KeyboardInterrupt:
        err.print("interrupted", style="yellow")


def _read_stdin(it: Interpreter, err: Console) -> None:
    """Lines piped in: each runs like a typed line (an error is shown and the next line runs)."""
    for n, line in enumerate(sys.stdin, 1):
        _run_line(it, line, f"<stdin:{n}>", err)
