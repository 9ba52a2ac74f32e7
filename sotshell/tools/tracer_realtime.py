"""TracerRealTime (dynamic-graph): a Tracer that records into memory during the run and writes the files
only when told, so that a real-time loop never waits on a disk.

    new TracerRealTime tr
    tr.bufferSize 1048576        # bytes kept per traced signal (default 1 MiB); no argument: show it
    tr.open /tmp/ jl_ .dat       # the files are created now, written at `trace` (`dump`) and `close`
    tr.add dyn.com com
    tr.start                     # each tick appends "time v1 v2 ..." to the signal's buffer
    tr.trace                     # write every buffer to its file and empty it (also spelled `dump`)
    tr.empty                     # throw the buffers away

With the suffix `.mcap` (`tr.open /tmp/ jl_ .mcap`) the buffers hold each tick's message (its CDR bytes,
counted against bufferSize) and `trace` writes them into the tracer's rosbag2, every signal's messages merged
in time order.

As in 2010, a buffer that is full stops taking lines (the tracer says so once, the loop goes on); unlike 2010,
`close` writes what the buffers hold before closing (2010 closed the files and lost it).
"""

from __future__ import annotations

import heapq
from typing import TYPE_CHECKING, Any

from ..errors import ArgError
from ..graph import Arg, command
from ..graph.commands import Int, PathArg, SignalArg, Word
from ..graph.signal import Signal
from .tracer import Tracer, _Trace

if TYPE_CHECKING:
    from ..graph.pool import Pool

BUFFER_SIZE_DEFAULT = 1 << 20


class _Buffer:
    """The lines of one traced signal not yet written, and their size in bytes."""

    __slots__ = ("lines", "size", "full")

    def __init__(self) -> None:
        self.lines: list[Any] = []  # text lines, or (stamp ns, CDR bytes) for a rosbag2 recording
        self.size = 0
        self.full = False


class TracerRealTime(Tracer):
    """Signals recorded into memory each tick (`bufferSize` bytes per signal), written by `trace`/`close`."""

    class_name = "TracerRealTime"
    doc = "a Tracer that records into memory (bufferSize per signal) and writes the files at trace/dump/close"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.buffer_size = BUFFER_SIZE_DEFAULT
        self._buffers: dict[str, _Buffer] = {}

    def _buffer(self, tr: _Trace) -> _Buffer:
        buf = self._buffers.get(tr.name)
        if buf is None:
            buf = self._buffers[tr.name] = _Buffer()
        return buf

    # -- each tick: into memory ----------------------------------------------------------------------------
    def _recording(self) -> bool:
        return self.started  # (no file needs to be open: the lines go to memory)

    def _takes(self, tr: _Trace) -> bool:
        return not self._buffer(tr).full

    def _write(self, tr: _Trace, line: str) -> None:
        self._keep(tr, line, len(line))

    def _write_message(self, tr: _Trace, ns: int, data: bytes) -> None:
        self._keep(tr, (ns, data), len(data))

    def _keep(self, tr: _Trace, item: Any, size: int) -> None:
        buf = self._buffer(tr)
        if buf.size + size > self.buffer_size:
            buf.full = True
            self.pool.warn(f"{self.name}: the buffer of {tr.name} is full ({self.buffer_size} bytes): its later "
                           f"ticks are not recorded until '{self.name}.trace' or '{self.name}.empty'")
            return
        buf.lines.append(item)
        buf.size += size

    # -- commands ------------------------------------------------------------------------------------------
    @command("bufferSize", Arg("bytes", Int(1), default=None),
             help="Set the memory kept per traced signal, in bytes (no argument: show it).")
    def buffer_size_cmd(self, size: int | None = None) -> str | None:
        if size is None:
            return str(self.buffer_size)
        self.buffer_size = size
        return None

    @command("start", help="Record at every tick from now on, into memory.")
    def start(self) -> None:
        self.started = True

    @command("stop", help="Stop recording (the buffers are kept; trace writes them).")
    def stop(self) -> None:
        self.started = False

    @command("trace", help="Write every buffer to its file and empty it (the files stay open).",
             aliases=("dump",))
    def trace(self) -> str | None:
        if not self.is_open:
            if any(b.lines for b in self._buffers.values()):
                raise ArgError(f"{self.name} has no file open to write its buffers to: "
                               f"'{self.name}.open DIR PREFIX SUFFIX' first")
            return None
        if self.bag is not None:
            self._trace_bag()
            return None
        for tr in self.traces:
            buf = self._buffers.get(tr.name)
            if buf is None or tr.file is None:
                continue
            tr.file.writelines(buf.lines)
            tr.file.flush()
            buf.lines.clear()
            buf.size = 0
            buf.full = False
        return None

    def _trace_bag(self) -> None:
        """Every buffer's messages into the rosbag2, merged in time order (stable: a tick's messages in the
        order of the traces), then emptied."""
        runs = []
        lines = 0  # text lines kept before the recording was opened: they have no place in it
        for tr in self.traces:
            buf = self._buffers.get(tr.name)
            if buf is not None and tr.channel is not None and buf.lines:
                ch = tr.channel
                runs.append([(m[0], ch, m[1]) for m in buf.lines if isinstance(m, tuple)])
                lines += sum(1 for m in buf.lines if not isinstance(m, tuple))
        if lines:
            self.pool.warn(f"{self.name}: {lines} lines recorded before the rosbag2 was opened are not in it")
        self.bag.write_many(heapq.merge(*runs, key=lambda m: m[0]))
        for buf in self._buffers.values():
            buf.lines.clear()
            buf.size = 0
            buf.full = False

    @command("record", help="Record a line per traced signal for the current time, into the buffers.")
    def record(self) -> None:
        self._record_now()

    def _recorded(self, tr: _Trace, item: str | tuple[int, bytes]) -> None:
        """A recorded line or message kept when its buffer has room (a full buffer skips it, unsaid)."""
        size = len(item) if isinstance(item, str) else len(item[1])
        buf = self._buffer(tr)
        if not buf.full and buf.size + size <= self.buffer_size:
            buf.lines.append(item)
            buf.size += size

    @command("empty", help="Throw away what the buffers hold.")
    def empty(self) -> None:
        self._buffers.clear()

    @command("close", help="Write the buffers out, then close the files.")
    def close(self) -> None:
        if self.is_open:
            self.trace()
        super().close()

    @command("clear", help="Close the files (the buffers written first) and forget every traced signal.")
    def clear(self) -> None:
        if self.is_open:
            self.trace()
        super().clear()
        self._buffers.clear()

    @command("add", Arg("signal", SignalArg()), Arg("name", Word(), default=None,
                                                    help="the file's name part (default entity-signal)"),
             help="Trace a signal, into memory then the file <dir>/<prefix><name><suffix>.")
    def add(self, sig: Signal, name: str | None = None) -> None:
        super().add(sig, name)

    @command("open", Arg("dir", PathArg(), default=""), Arg("prefix", Word(), default=""),
             Arg("suffix", Word(), default=".dat"),
             help="Create a file per traced signal (written at trace/dump/close): <dir>/<prefix><name><suffix>.")
    def open(self, rootdir: str = "", prefix: str = "", suffix: str = ".dat") -> None:
        if self.is_open:
            self.trace()  # what was recorded goes to the files it was meant for
        super().open(rootdir, prefix, suffix)

    def on_destroy(self) -> None:
        if self.is_open:
            self.trace()
        super().on_destroy()

    def finish(self) -> None:
        """The session ends: what the buffers hold reaches the files."""
        if self.is_open:
            self.trace()

    def display(self) -> str:
        lines = [super().display(), f"  buffers ({self.buffer_size} bytes per signal):"]
        for tr in self.traces:
            buf = self._buffers.get(tr.name)
            used = buf.size if buf else 0
            lines.append(f"    {tr.name}: {used}/{self.buffer_size} bytes{' (FULL)' if buf and buf.full else ''}")
        return "\n".join(lines)
