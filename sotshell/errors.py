"""The one exception a user ever sees: a message with the place it refers to."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class Loc:
    """A place in a script: file name, 1-based line and column."""

    filename: str = "<input>"
    line: int = 1
    column: int = 1

    def __str__(self) -> str:
        return f"{self.filename}:{self.line}:{self.column}"


class SotError(Exception):
    """A user mistake or a failed command, located in the script that caused it.

    `message` is the bare sentence; `str(err)` is `file:line:col: error: message`;
    `format()` adds the source line and a caret under the column.
    """

    def __init__(self, message: str, loc: Loc | None = None, source_line: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.loc = loc
        self.source_line = source_line

    @property
    def filename(self) -> str | None:
        return self.loc.filename if self.loc else None

    @property
    def line(self) -> int | None:
        return self.loc.line if self.loc else None

    @property
    def column(self) -> int | None:
        return self.loc.column if self.loc else None

    def __str__(self) -> str:
        return f"{self.loc}: error: {self.message}" if self.loc else f"error: {self.message}"

    def format(self) -> str:
        """The message as a compiler prints it: location, sentence, source line, caret."""
        text = str(self)
        if self.source_line is not None and self.loc is not None:
            src = self.source_line.rstrip("\n").expandtabs(1)
            text += f"\n  {src}\n  {' ' * (self.loc.column - 1)}^"
        return text


class TimeLimit(SotError):
    """A run went past the wall-clock deadline it was given (`Session.deadline`, a perf_counter time:
    `sotshell sweep --timeout`): the sweep records it as timed out rather than failed."""


class ArgError(ValueError):
    """A value that does not fit what a command or signal expects (turned into a SotError where it is located)."""


def did_you_mean(name: str, candidates) -> str:
    """` (did you mean 'x'?)` for the closest candidate, or nothing."""
    import difflib

    cands = list(candidates)
    close = difflib.get_close_matches(name, cands, n=1, cutoff=0.6)
    if not close:
        lowered = {c.lower(): c for c in cands}
        close = [lowered[name.lower()]] if name.lower() in lowered else []
    return f" (did you mean '{close[0]}'?)" if close else ""


class ExitRequest(Exception):
    """`exit` / `quit`: the session ends (not an error; it passes through the interpreter's error handling)."""

    def __init__(self, status: int = 0) -> None:
        super().__init__(status)
        self.status = status
