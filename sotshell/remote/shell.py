"""`sotshell --connect URI`: the prompt, `-c` lines and script files run by a remote server.

The prompt is the local one (history, Tab completion, here answered by the server). A script file is parsed
here first (a syntax error stops it before anything is sent, as locally), then sent one statement at a time,
padded with blank lines so that the server locates an error at the file's own line and column; the exit status
is that of a local run (1 at the first error). A server that goes away is a message, not a hang: every call is
bounded by --timeout.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import TYPE_CHECKING

from .client import Client, RemoteError

if TYPE_CHECKING:
    from rich.console import Console


def _show(ok: bool, text: str, source: str, out: Console, err: Console) -> None:
    """What the server answered: printed output on stdout, the located error (the answer's end) on stderr."""
    if ok:
        if text:
            out.print(text, markup=False)
        return
    cut = text.rfind(f"\n{source}:")
    printed, error = (text[:cut], text[cut + 1:]) if cut >= 0 else ("", text)
    if printed:
        out.print(printed, markup=False)
    err.print(error, style="bold red", markup=False)


def run_text(client: Client, text: str, source: str, out: Console, err: Console) -> bool:
    ok, answer = client.run_located(text, source)
    _show(ok, answer, source, out, err)
    return ok


def run_file(client: Client, path: str, out: Console, err: Console) -> bool:
    from ..language.parser import parse_script

    try:
        text = Path(path).read_text()
    except OSError as e:
        err.print(f"error: script '{path}': {e.strerror}", style="bold red", markup=False)
        return False
    script = parse_script(text, path)
    if script.errors:
        err.print(script.errors[0].format(), style="bold red", markup=False)
        return False
    lines = text.splitlines()
    starts = [st.loc.line for st in script.statements]
    for i, start in enumerate(starts):
        end = starts[i + 1] - 1 if i + 1 < len(starts) else len(lines)
        chunk = "\n" * (start - 1) + "\n".join(lines[start - 1:end])
        if not run_text(client, chunk, path, out, err):
            return False
    return True


def interact(client: Client, out: Console, err: Console) -> None:
    from ..shell.prompt import history_path

    if not sys.stdin.isatty():
        for n, line in enumerate(sys.stdin, 1):
            if line.strip():
                _line(client, line, f"<stdin:{n}>", out, err)
        return
    from prompt_toolkit import PromptSession
    from prompt_toolkit.completion import Completer, Completion
    from prompt_toolkit.history import FileHistory

    class _Completer(Completer):
        def get_completions(self, document, complete_event):
            text = document.text_before_cursor
            word = text.split()[-1] if text.strip() and not text.endswith(" ") else ""
            try:
                cands = client.complete(text)
            except RemoteError:
                cands = []
            for cand in cands:
                yield Completion(cand, start_position=-len(word))

    try:
        history = FileHistory(str(history_path()))
    except OSError:
        history = None
    session: PromptSession = PromptSession(history=history, completer=_Completer(), complete_while_typing=False)
    out.print(f"sotshell — connected to {client.uri}. 'help' lists the commands, Ctrl-D leaves.", style="dim")
    n = 0
    while True:
        try:
            line = session.prompt("sot> ")
        except KeyboardInterrupt:
            continue
        except EOFError:
            break
        n += 1
        if line.strip():
            _line(client, line, f"<stdin:{n}>", out, err)


def _line(client: Client, line: str, source: str, out: Console, err: Console) -> None:
    try:
        run_text(client, line, source, out, err)
    except RemoteError as e:
        err.print(f"error: {e}", style="bold red", markup=False)


def main(uri: str, files: list[str], lines: list[str], interactive: bool, timeout: float, naming: str | None,
         out: Console, err: Console) -> int:
    """The --connect session; its exit status."""
    from .client import connect

    try:
        client = connect(uri, timeout=timeout, naming=naming)
    except RemoteError as e:
        err.print(f"error: cannot connect to {uri}: {e}", style="bold red", markup=False)
        return 1
    try:
        for f in files:
            if not run_file(client, f, out, err):
                return 1
        for i, line in enumerate(lines, 1):
            if not run_text(client, line, f"<-c {i}>", out, err):
                return 1
        if interactive or (not files and not lines):
            interact(client, out, err)
    except RemoteError as e:
        err.print(f"error: {e}", style="bold red", markup=False)
        return 1
    finally:
        client.close()
    return 0
