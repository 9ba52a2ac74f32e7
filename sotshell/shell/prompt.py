"""The interactive prompt: line editing, history in ~/.sotshell_history, tab completion from the command
declarations, rich-coloured errors. Ctrl-C cancels the line, Ctrl-D leaves. One loop (`prompt_loop`) serves the
local prompt and the remote one (`sotshell --connect`), which only give it how to run a block and complete."""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ExitRequest, SotError

if TYPE_CHECKING:
    from rich.console import Console

    from .interpreter import Interpreter


class Block:
    """Lines typed (or piped) one at a time, grouped into what runs at once: a line alone, or a whole
    procedure from `proc` to its `endproc` (nested ones included), which cannot be parsed line by line."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.depth = 0
        self.first = 0

    @property
    def open(self) -> bool:
        return self.depth > 0

    def feed(self, line: str, n: int) -> str | None:
        """Add line number `n`; the text to run when it completes a block, else None (more to come)."""
        words = line.split()
        while words and words[0] == "->":
            words.pop(0)
        head = words[0] if words else ""
        if not self.lines:
            self.first = n
        if head == "proc" and len(words) > 1:
            self.depth += 1
        elif head == "endproc" and self.depth:
            self.depth -= 1
        self.lines.append(line.rstrip("\n"))
        if self.depth:
            return None
        text, self.lines = "\n".join(self.lines), []
        return text


def history_path() -> Path:
    return Path(os.environ.get("SOTSHELL_HISTORY", Path.home() / ".sotshell_history"))


def prompt_loop(run: Callable[[str, str], bool], complete: Callable[[str], list[str]],
                prompt: Callable[[], str], banner: str, out: Console, err: Console) -> bool:
    """The one prompt loop, of the local prompt and of `--connect`'s: lines typed at a terminal (line editing,
    history, Tab completion from `complete`) or piped in, grouped into blocks (a procedure from `proc` to its
    `endproc`), each run by `run(text, name)` (which shows its own error and says whether it succeeded; an
    ExitRequest ends the loop). False when a piped block failed (the exit status says so)."""
    if not sys.stdin.isatty():
        return _read_stdin(run, err)
    from prompt_toolkit import PromptSession
    from prompt_toolkit.completion import Completer, Completion
    from prompt_toolkit.history import FileHistory
    from prompt_toolkit.patch_stdout import patch_stdout

    class _Completer(Completer):
        def get_completions(self, document, complete_event):
            text = document.text_before_cursor
            word = text.split()[-1] if text.strip() and not text.endswith(" ") else ""
            for cand in complete(text):
                yield Completion(cand, start_position=-len(word))

    try:
        history = FileHistory(str(history_path()))
    except OSError:
        history = None
    session: PromptSession = PromptSession(history=history, completer=_Completer(), complete_while_typing=False)
    out.print(banner, style="dim")
    n = 0
    block = Block()
    with patch_stdout(raw=True):  # what the background loop prints appears above the prompt line
        while True:
            text_prompt = prompt()
            try:
                line = session.prompt(text_prompt if not block.open else "." * (len(text_prompt) - 1) + " ")
            except KeyboardInterrupt:
                block = Block()  # Ctrl-C drops a procedure being typed too
                continue
            except EOFError:
                break
            n += 1
            text = block.feed(line, n)
            if text is not None and text.strip():
                try:
                    run(text, f"<stdin:{block.first}>")
                except ExitRequest:
                    break
    return True


def interact(it: Interpreter, out: Console, err: Console) -> bool:
    """The local prompt, or lines piped in; False when a piped line failed (the exit status says so)."""
    if sys.stdin.isatty() and it.pool.matrix_style == "sot":  # a person reads: aligned columns
        it.pool.matrix_style = "numpy"  # (dispmat sot: the literal form)
    return prompt_loop(lambda text, name: _run_line(it, text, name, err), it.complete, lambda: it.prompt,
                       "sotshell — the Stack of Tasks shell. 'help' lists the commands, Ctrl-D leaves.", out, err)


def _run_line(it: Interpreter, line: str, name: str, err: Console) -> bool:
    """Run one line; False when it failed (the error is shown)."""
    if not line.strip():
        return True
    try:
        it.execute(line, name)
    except SotError as e:
        err.print(e.format(), style="bold red", markup=False)
        return False
    except KeyboardInterrupt:
        err.print("interrupted", style="yellow")
        return False
    return True


def _read_stdin(run: Callable[[str, str], bool], err: Console) -> bool:
    """Lines piped in: each block runs like a typed one (an error is shown and the next line runs); False if
    one failed."""
    ok = True
    block = Block()
    for n, line in enumerate(sys.stdin, 1):
        text = block.feed(line, n)
        if text is not None and text.strip():
            try:
                ok = run(text, f"<stdin:{block.first}>") and ok
            except ExitRequest:
                return ok
    if block.open:
        err.print(f"<stdin:{block.first}>: error: procedure not closed: 'endproc' is missing at the end of the "
                  f"input", style="bold red", markup=False)
        ok = False
    return ok
