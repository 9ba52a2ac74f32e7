"""DShell (sot-core 2010, `distant-shell`): run the lines another program appends to a file.

    new DShell dshell
    dshell.open /tmp/script.buffer    # the file to follow (a missing one is read once it appears)
    dshell.latency 50                 # at most one read every 50 ms of wall time (default 10)
    dshell.start                      # from now on, after each tick: run the new complete lines

sot-core read the file in a thread of its own; here the new lines are read after a tick, like the Sequencer's
events, so a command never runs in the middle of one. A line that fails is reported with its file and line
number and the following ones still run. The lines already in the file when it is opened run too, as sot-core's
continuous stream read them from its start. `stop` stops reading (`dshell.start` again goes on from there).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ArgError, SotError
from ..graph import Arg, Entity, command
from ..graph.commands import Int, PathArg

if TYPE_CHECKING:
    from ..graph.pool import Pool

LATENCY_DEFAULT_MS = 10


class DShell(Entity):
    """Follows a file and runs each complete line appended to it, after a tick."""

    class_name = "DShell"
    doc = "runs the lines appended to a file (open FILE, latency MS, start, stop), after each tick"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.path: Path | None = None
        self.latency_ms = LATENCY_DEFAULT_MS
        self.running = False
        self._offset = 0  # bytes of the file already read
        self._pending = b""  # the start of a line whose end has not been written yet
        self._line = 0
        self._last_read = -float("inf")

    @command("open", Arg("file", PathArg()), help="Follow FILE (read from its start; it may not exist yet).")
    def open_file(self, file: str) -> None:
        self.path = Path(file)
        self._offset, self._pending, self._line = 0, b"", 0
        if not self.path.exists():
            self.pool.session.note(f"{self.name}.open: '{file}' does not exist yet; it is read once it appears")

    @command("latency", Arg("ms", Int(0, 3_600_000)), help="The least wall time between two reads (ms).")
    def set_latency(self, ms: int) -> None:
        self.latency_ms = ms

    @command("start", help="Read the file after each tick from now on.")
    def start(self) -> None:
        if self.path is None:
            raise ArgError(f"{self.name}: no file to follow (use '{self.name}.open FILE' first)")
        if self.pool.session.compile_line is None:
            raise ArgError(f"{self.name}: running lines needs the interpreter (this pool has none)")
        self.running = True

    @command("stop", help="Stop reading the file.")
    def stop(self) -> None:
        self.running = False

    def after_tick(self, t: int) -> None:
        now = time.perf_counter()
        if not self.running or self.path is None or (now - self._last_read) * 1000.0 < self.latency_ms:
            return
        self._last_read = now
        for number, line in self._new_lines():
            where = f"{self.path}:{number}"
            try:
                self.pool.session.compile_line(line, where)()
            except SotError as e:
                self.pool.warn(f"{self.name}: {where}: {e.message}")

    def _new_lines(self) -> list[tuple[int, str]]:
        """The complete lines written since the last read (an unfinished last line waits for its end)."""
        try:
            with self.path.open("rb") as f:
                f.seek(self._offset)
                data = f.read()
        except OSError:
            return []  # not there (yet), or unreadable now: tried again after a later tick
        self._offset += len(data)
        chunks = (self._pending + data).split(b"\n")
        self._pending = chunks.pop()
        out = []
        for raw in chunks:
            self._line += 1
            text = raw.decode("utf-8", errors="replace").strip()
            if text and not text.startswith("#"):
                out.append((self._line, text))
        return out

    def display(self) -> str:
        state = "reading" if self.running else "stopped"
        return super().display() + f"\n  file {self.path or '(none)'}, latency {self.latency_ms} ms, {state}"
