"""Tracer (dynamic-graph): record signals to text files, one file per signal and one line per tick.

    new Tracer tr
    tr.open /tmp/ dg_ .dat       # files /tmp/dg_<name>.dat (dir, prefix, suffix: all optional)
    tr.add dyn.com com           # -> /tmp/dg_com.dat, lines "time x y z"
    tr.start                     # from now on every tick is recorded
    tr.plot com.png              # with matplotlib: every traced signal over time
    tr.open /tmp/ dg_ .mcap      # instead: one rosbag2 (MCAP storage) /tmp/dg_tr/dg_tr.mcap, a topic per
                                 # signal (tools/ros/bag.py), what Foxglove, PlotJuggler and ros2 bag open

A device calls `after_tick(t)` on every entity that has it, once per tick; the tracer then pulls each signal
at t and writes `t v1 v2 ...` (a matrix row after row). Writes are buffered and flushed on `stop` and
`close`. A signal that fails to compute during a tick is skipped with one warning, so the control loop goes
on; `record` (one line per signal for the current time, started or not) reports the failure instead.
Old scripts that trigger the tracer through `OpenHRP.periodicCall addSignal tr.triger` work too.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Choice, PathArg, SignalArg, Word
from ..graph.signal import Signal
from ..graph.types import SignalType

if TYPE_CHECKING:
    from ..graph.pool import Pool

_BUFFER = 1 << 16
_FAILURES = (ArgError, ValueError, ArithmeticError, np.linalg.LinAlgError)


def _formatter(stype: SignalType) -> Callable[[Any], str]:
    """How a value of this type follows the time on a line: each number after a blank, in its shortest
    exact form (an empty vector adds nothing)."""
    if stype in (types.VECTOR, types.MATRIX, types.HOMO):
        def numbers(v: Any) -> str:
            text = " ".join(map(repr, np.ravel(v).tolist()))
            return " " + text if text else ""
        return numbers
    if stype is types.DOUBLE:
        return lambda v: " " + repr(float(v))
    if stype in (types.INT, types.BOOL):
        return lambda v: " " + str(int(v))
    return lambda v: " " + stype.format(v)


class _Trace:
    """One traced signal: the file it goes to and how its values are written."""

    __slots__ = ("signal", "name", "fmt", "path", "file", "warned", "channel")

    def __init__(self, signal: Signal, name: str) -> None:
        self.signal = signal
        self.name = name
        self.fmt = _formatter(signal.stype)
        self.path: Path | None = None
        self.file: IO[str] | None = None
        self.warned = False
        self.channel: Any = None  # its topic in the recording when the tracer writes a rosbag2 (.mcap)


class Tracer(Entity):
    """Signals to text files, a line `time values...` per tick (`add`, `open`, `start`, `stop`, `close`)."""

    class_name = "Tracer"
    doc = "record signals to text files, one per signal, a line 'time v1 v2 ...' per tick"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.traces: list[_Trace] = []
        self.started = False
        self.is_open = False
        self.rootdir = ""
        self.prefix = ""
        self.suffix = ".dat"
        self._last_t: int | None = None
        self.bag: Any = None  # the rosbag2 being written (tools/ros/bag.py) when the suffix is .mcap
        self.bag_compression = "none"
        self.triger = self.add_output("triger", types.INT, self._trigger, always=True,
                                      doc="pulling it records the current time (for periodicCall addSignal)")

    # -- the hot path: called by the device after each tick ----------------------------------------------
    def after_tick(self, t: int) -> None:
        """Record every traced signal at time t, when recording (at most one line per time)."""
        if not self._recording() or t == self._last_t:
            return
        self._last_t = t
        entities = self.pool.entities
        for tr in self.traces:
            sig = tr.signal
            if sig.entity.signals.get(sig.name) is not sig or entities.get(sig.entity.name) is not sig.entity:
                self._warn_once(tr, "its entity or signal was destroyed")
                continue
            if not self._takes(tr):
                continue
            try:
                v = sig(t)
                if tr.channel is not None:
                    ns = self.bag.stamp(t)
                    self._write_message(tr, ns, tr.channel.encode(v, ns))
                    continue
            except _FAILURES as e:
                self._warn_once(tr, str(e))
                continue
            self._write(tr, f"{t}{tr.fmt(v)}\n")

    # what a tracer of another kind (TracerRealTime: into memory) changes in the tick above
    def _recording(self) -> bool:
        """Whether the tick records at all: started, with the files open."""
        return self.started and self.is_open

    def _takes(self, tr: _Trace) -> bool:
        """Whether `tr` takes a line this tick (checked before its signal is computed)."""
        return True

    def _write(self, tr: _Trace, line: str) -> None:
        tr.file.write(line)

    def _write_message(self, tr: _Trace, ns: int, data: bytes) -> None:
        """One message of a rosbag2 recording (its CDR bytes, stamped `ns`)."""
        self.bag.write(tr.channel, ns, data)

    def _trigger(self, t: int) -> int:
        self.after_tick(t)
        return t

    def _warn_once(self, tr: _Trace, why: str) -> None:
        if not tr.warned:
            tr.warned = True
            self.pool.warn(f"{self.name}: {tr.signal.fullname} is not recorded: {why}")

    # -- commands ----------------------------------------------------------------------------------------
    @command("add", Arg("signal", SignalArg()), Arg("name", Word(), default=None,
                                                    help="the file's name part (default entity-signal)"),
             help="Trace a signal, into the file <dir>/<prefix><name><suffix>.")
    def add(self, sig: Signal, name: str | None = None) -> None:
        name = name or f"{sig.entity.name}-{sig.name}"
        if any(tr.name == name for tr in self.traces):
            raise ArgError(f"{self.name} already traces a signal under the name '{name}'; give another name")
        tr = _Trace(sig, name)
        if self.is_open and self.bag is not None:
            self._add_channel(tr)
        elif self.is_open:
            tr.path, tr.file = self._open_file(name)
        self.traces.append(tr)

    @command("open", Arg("dir", PathArg(), default=""), Arg("prefix", Word(), default=""),
             Arg("suffix", Word(), default=".dat"),
             help="Open a file per traced signal, now and when added: <dir>/<prefix><name><suffix>; with the "
                  "suffix .mcap, one rosbag2 <dir>/<prefix><tracer>/ (MCAP), a topic per signal.")
    def open(self, rootdir: str = "", prefix: str = "", suffix: str = ".dat") -> None:
        if suffix.lower() == ".mcap":
            self._open_bag(rootdir, prefix, suffix)
            return
        old = (self.rootdir, self.prefix, self.suffix)
        self.rootdir, self.prefix, self.suffix = rootdir, prefix, suffix
        opened: list[tuple[Path, IO[str]]] = []
        try:
            if rootdir:
                os.makedirs(rootdir, exist_ok=True)
            for tr in self.traces:
                opened.append(self._open_file(tr.name))
        except OSError:
            for _, f in opened:
                f.close()
            self.rootdir, self.prefix, self.suffix = old
            raise
        self._close_files()
        for tr, (path, f) in zip(self.traces, opened):
            tr.path, tr.file = path, f
        self.is_open = True
        self._last_t = None

    @command("compression", Arg("mode", Choice("none", "zstd"), default=None),
             help="How the next .mcap recording's chunks are stored: none (default) or zstd (about a quarter of "
                  "the size; each full chunk is compressed in the tick that fills it). No argument: show it.")
    def compression(self, mode: str | None = None) -> str | None:
        if mode is None:
            return self.bag_compression
        self.bag_compression = mode
        return None

    @command("start", help="Record at every tick from now on.")
    def start(self) -> None:
        self.started = True
        if not self.is_open:
            self.pool.warn(f"{self.name} is started but no file is open: nothing is recorded until "
                           f"'{self.name}.open DIR PREFIX SUFFIX'")

    @command("stop", help="Stop recording (the files stay open; start goes on in them).")
    def stop(self) -> None:
        self.started = False
        self.flush()

    @command("close", help="Write out and close the files (a later open starts new ones).")
    def close(self) -> None:
        self._close_files()
        self.is_open = False

    @command("clear", help="Close the files and forget every traced signal.")
    def clear(self) -> None:
        self._close_files()
        self.traces.clear()

    @command("record", help="Write a line per traced signal for the current time (started or not).")
    def record(self) -> None:
        if not self.is_open:
            raise ArgError(f"{self.name} has no file open: use '{self.name}.open DIR PREFIX SUFFIX' first")
        self._record_now()

    def _record_now(self) -> None:
        """`record`: every traced signal at the current time, once per time, all computed (and encoded)
        before anything is written, so that a value that fails leaves no trace written at all."""
        t = self.pool.time
        if t == self._last_t:
            return
        values = [tr.signal.refresh(t) for tr in self.traces]
        items: list[str | tuple[int, bytes]]
        if self.bag is not None:
            ns = self.bag.stamp(t)
            try:
                items = [(ns, tr.channel.encode(v, ns)) for tr, v in zip(self.traces, values)]
            except ValueError as e:
                raise ArgError(f"{self.name}.record: {e}") from None
        else:
            items = [f"{t}{tr.fmt(v)}\n" for tr, v in zip(self.traces, values)]
        for tr, item in zip(self.traces, items):
            self._recorded(tr, item)
        self._last_t = t

    def _recorded(self, tr: _Trace, item: str | tuple[int, bytes]) -> None:
        """`record`'s write of one trace's line (text) or message (its stamp and CDR bytes)."""
        if isinstance(item, str):
            tr.file.write(item)
        else:
            self._write_message(tr, *item)

    @command("plot", Arg("file", PathArg(), default=None, help="default <dir>/<prefix><tracer>.png"),
             help="Plot every traced signal over time into a PNG (needs matplotlib).")
    def plot(self, path: str | None = None) -> str:
        try:
            from matplotlib.backends.backend_agg import FigureCanvasAgg
            from matplotlib.figure import Figure
        except ImportError:
            raise ArgError("plotting needs matplotlib, which is not installed: "
                           "pip install -e '.[plot]' in a clone (or pip install matplotlib)") from None
        if self.bag is not None:
            raise ArgError(f"{self.name} records a rosbag2 ({self.bag.file}): close it ('{self.name}.close'), "
                           f"then 'sotshell plot {self.bag.path}', or open it in Foxglove or PlotJuggler")
        recorded = [tr for tr in self.traces if tr.path is not None]
        if not recorded:
            raise ArgError(f"{self.name} has recorded nothing: open, add signals and start (or record) first")
        self.flush()
        target = Path(path) if path else self._path(self.name, ".png")
        fig = Figure(figsize=(8, 2.2 * len(recorded) + 0.6), layout="constrained")
        FigureCanvasAgg(fig)
        axes = fig.subplots(len(recorded), 1, sharex=True, squeeze=False)[:, 0]
        for ax, tr in zip(axes, recorded):
            times, values = _read_trace(tr.path)
            if values.shape[1]:
                ax.plot(times, values, linewidth=1)
            if 1 < values.shape[1] <= 12:
                ax.legend([str(i) for i in range(values.shape[1])], fontsize=7, ncol=6, loc="best")
            ax.set_title(f"{tr.signal.fullname} ({tr.name})", fontsize=9)
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("time (ticks)")
        if target.parent != Path(""):
            target.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(target, dpi=100)
        n = len(recorded)
        return f"{self.name}: plot of {n} signal{'s' if n != 1 else ''} written to {target}"

    # -- files -------------------------------------------------------------------------------------------
    def _path(self, name: str, suffix: str) -> Path:
        file = self.prefix + name + suffix
        return Path(self.rootdir) / file if self.rootdir else Path(file)

    def _open_file(self, name: str) -> tuple[Path, IO[str]]:
        path = self._path(name, self.suffix)
        return path, open(path, "w", buffering=_BUFFER, encoding="utf-8")  # noqa: SIM115 (closed by close)

    def flush(self) -> None:
        """Write out what is buffered (the files stay open)."""
        for tr in self.traces:
            if tr.file is not None:
                tr.file.flush()

    def _close_files(self) -> None:
        for tr in self.traces:
            if tr.file is not None:
                tr.file.close()
                tr.file = None
            tr.channel = None
        if self.bag is not None:
            bag, self.bag = self.bag, None
            bag.close()

    # -- a rosbag2 recording (MCAP storage) --------------------------------------------------------------
    def _open_bag(self, rootdir: str, prefix: str, suffix: str) -> None:
        """`open DIR PREFIX .mcap`: one rosbag2 directory <dir>/<prefix><tracer>/ for every traced signal."""
        from .ros.bag import BagError, BagWriter

        path = Path(rootdir) / (prefix + self.name) if rootdir else Path(prefix + self.name)
        if self.bag is not None and self.bag.path == path:
            self._close_files()  # the same recording again: the one being written is finished first
            self.is_open = False
        try:
            bag = BagWriter(path, self.pool.session.control_period, self.bag_compression)
        except ImportError:
            raise ArgError("MCAP recordings need rosbags: pip install -e '.[ros]' in a clone "
                           "(or pip install rosbags mcap)") from None
        except BagError as e:
            raise ArgError(str(e)) from None
        self._close_files()
        self.rootdir, self.prefix, self.suffix = rootdir, prefix, suffix
        self.bag = bag
        try:
            for tr in self.traces:
                self._add_channel(tr)
        except ValueError as e:
            self._close_files()
            self.is_open = False
            raise ArgError(f"{self.name}: {e}") from None
        self.is_open = True
        self._last_t = None

    def _add_channel(self, tr: _Trace) -> None:
        try:
            tr.channel = self.bag.channel(tr.name, tr.signal)
        except ValueError as e:
            raise ArgError(f"{self.name} cannot record {tr.signal.fullname} in a rosbag2: {e}") from None
        tr.path = self.bag.file

    def on_destroy(self) -> None:
        self._close_files()

    def display(self) -> str:
        lines = [super().display(), f"  mode {'play' if self.started else 'pause'}, files "
                                    f"{'open' if self.is_open else 'closed'}; traced:"]
        for tr in self.traces:
            where = f" -> {tr.path}" if tr.path is not None else ""
            lines.append(f"    {tr.signal.fullname} as {tr.name}{where}")
        return "\n".join(lines)


def _read_trace(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """The times and values of one trace file (rows of another width, after a resize, padded with nan)."""
    times: list[float] = []
    rows: list[list[float]] = []
    with open(path, encoding="utf-8") as f:
        for line in f:
            parts = line.split()
            try:
                nums = [float(p) for p in parts]
            except ValueError:
                continue
            if nums:
                times.append(nums[0])
                rows.append(nums[1:])
    width = max((len(r) for r in rows), default=0)
    values = np.full((len(rows), width), np.nan)
    for i, r in enumerate(rows):
        values[i, :len(r)] = r
    return np.array(times), values
