"""`sotshell --connect URI`: the prompt, `-c` lines and script files run by a remote server.

The prompt is the local one (history, Tab completion, here answered by the server). A script file is parsed
here first (a syntax error stops it before anything is sent, as locally), then sent one statement at a time,
padded with blank lines so that the server locates an error at the file's own line and column; the exit status
is that of a local run (1 at the first error). A server that goes away is a message, not a hang: every call is
bounded by --timeout.
"""

from __future__ import annotations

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
    """The prompt (the shell's own loop, `shell.prompt.prompt_loop`), its lines run and completed remotely."""
    from ..shell.prompt import prompt_loop

    def complete(text: str) -> list[str]:
        try:
            return client.complete(text)
        except RemoteError:
            return []

    prompt_loop(lambda text, source: _line(client, text, source, out, err), complete, lambda: "sot> ",
                f"sotshell — connected to {client.uri}. 'help' lists the commands, Ctrl-D leaves.", out, err)


def _line(client: Client, line: str, source: str, out: Console, err: Console) -> bool:
    try:
        return run_text(client, line, source, out, err)
    except RemoteError as e:
        err.print(f"error: {e}", style="bold red", markup=False)
        return False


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
