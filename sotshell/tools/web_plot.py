"""WebPlot: signals sampled each tick into memory, plotted live in the `--web` page and saved as CSV.

    new WebPlot plots
    plots.add dyn.com com              # panel "com": dyn.com x y z
    plots.add pg.comref com            # the same panel: the CoM against its reference
    plots.add OpenHRP.zmp zmp
    plots.add taskCom.error errors
    plots.csv /tmp/walk.csv            # the samples kept so far: time, then one column per number

A device calls `after_tick(t)` once per tick; the entity then pulls each signal at t and writes one row
(time, every number of every signal) into a ring buffer allocated beforehand: no allocation per tick, and
the oldest rows go once `capacity` rows are kept. The `--web` page reads the new rows from another thread
(a row is complete before the row count says it is there). A vector gives its numbers, a homogeneous
matrix its translation, another matrix its entries row after row, a number itself. A signal that fails to
compute, or changes size, leaves its columns empty (nan) in that row, with one warning.
"""

from __future__ import annotations

import io
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ArgError, SotError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Int, PathArg, SignalArg, Word
from ..graph.signal import Signal

if TYPE_CHECKING:
    from ..graph.pool import Pool

_FAILURES = (ArgError, ValueError, ArithmeticError, np.linalg.LinAlgError, SotError)
_NUMERIC = (types.VECTOR, types.MATRIX, types.HOMO, types.DOUBLE, types.INT, types.BOOL)
DEFAULT_CAPACITY = 60_000  # 5 min at 5 ms


@dataclass
class Series:
    """One plotted signal: its panel, its columns in the buffer and their labels."""

    signal: Signal
    panel: str
    start: int  # first column (after the time column)
    labels: list[str]
    warned: bool = False

    @property
    def width(self) -> int:
        return len(self.labels)


def _numbers(stype: Any, value: Any) -> np.ndarray:
    """The numbers plotted for a value (a view when possible)."""
    if stype is types.HOMO:
        return np.asarray(value)[:3, 3]
    return np.ravel(np.asarray(value, dtype=float))


def _labels(sig: Signal, n: int) -> list[str]:
    if sig.stype is types.HOMO or n == 3:
        return [f"{sig.fullname}.{c}" for c in "xyz"][:n]
    if n == 1:
        return [sig.fullname]
    return [f"{sig.fullname}[{i}]" for i in range(n)]


class WebPlot(Entity):
    """Signals to live time plots (`--web`) and CSV: `add SIG [PANEL]`, `rm`, `every`, `capacity`, `csv`."""

    class_name = "WebPlot"
    doc = "live time plots of signals in the --web page (and CSV): add SIG [PANEL], every N, csv FILE"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.series: list[Series] = []
        self.every = 1
        self.capacity = DEFAULT_CAPACITY
        self.buffer = np.full((self.capacity, 1), np.nan)
        self.count = 0  # rows written since the start (the row of sample k is k % capacity)
        self.layout = 0  # changes with the series: readers start over
        self._last_t: int | None = None
        self._lock = threading.Lock()  # layout changes against readers (never taken by the tick)

    # -- the hot path --------------------------------------------------------------------------------------
    def after_tick(self, t: int) -> None:
        """One row: the time, then each signal's numbers at t (every `every` ticks)."""
        if not self.series or t == self._last_t or t % self.every:
            return
        self._last_t = t
        row = self.buffer[self.count % self.capacity]
        row[0] = t * self.pool.session.control_period
        entities = self.pool.entities
        for s in self.series:
            sig = s.signal
            cols = row[1 + s.start: 1 + s.start + s.width]
            if entities.get(sig.entity.name) is not sig.entity:
                cols[:] = np.nan
                self._warn_once(s, "its entity was destroyed")
                continue
            try:
                v = _numbers(sig.stype, sig(t))
                cols[:] = v
            except _FAILURES as e:
                cols[:] = np.nan
                self._warn_once(s, str(e))
        self.count += 1

    def _warn_once(self, s: Series, why: str) -> None:
        if not s.warned:
            s.warned = True
            self.pool.warn(f"{self.name}: {s.signal.fullname} is not plotted: {why}")

    # -- what readers take (another thread) -----------------------------------------------------------------
    def rows_since(self, since: int, limit: int) -> tuple[int, np.ndarray]:
        """(the row count now, a copy of the rows from max(since, count - limit, count - capacity) on)."""
        with self._lock:
            buf, cap, n = self.buffer, self.capacity, self.count
            first = max(since, n - limit, n - cap, 0)
            idx = np.arange(first, n) % cap
            return n, buf[idx].copy()

    def columns(self) -> list[tuple[str, str]]:
        """(panel, label) of each column after the time."""
        return [(s.panel, lab) for s in self.series for lab in s.labels]

    def csv_text(self) -> str:
        _, rows = self.rows_since(0, self.capacity)
        out = io.StringIO()
        out.write(",".join(["time", *(lab for _, lab in self.columns())]) + "\n")
        np.savetxt(out, rows, delimiter=",", fmt="%.9g")
        return out.getvalue().replace("nan", "")

    # -- commands ------------------------------------------------------------------------------------------
    @command("add", Arg("signal", SignalArg()),
             Arg("panel", Word(), default=None, help="the plot it goes on (default: its own)"),
             help="Plot a signal (a vector, a homogeneous matrix's translation, a number); the samples start over.")
    def add(self, sig: Signal, panel: str | None = None) -> None:
        if sig.stype not in _NUMERIC:
            raise ArgError(f"{self.name}.add: {sig.fullname} is a {sig.stype.name} signal; only numbers, vectors "
                           f"and matrices are plotted")
        if any(s.signal is sig for s in self.series):
            raise ArgError(f"{self.name} already plots {sig.fullname}")
        try:
            n = int(_numbers(sig.stype, sig(self.pool.time)).size)
        except _FAILURES as e:
            msg = getattr(e, "message", None) or str(e)
            raise ArgError(f"{self.name}.add: {sig.fullname} cannot be computed now ({msg}); plug what it needs "
                           f"first") from None
        if n == 0:
            raise ArgError(f"{self.name}.add: {sig.fullname} is empty")
        start = sum(s.width for s in self.series)
        self._relayout([*self.series, Series(sig, panel or sig.fullname, start, _labels(sig, n))])

    @command("rm", Arg("signal", SignalArg()), help="Stop plotting a signal.")
    def rm(self, sig: Signal) -> None:
        keep = [s for s in self.series if s.signal is not sig]
        if len(keep) == len(self.series):
            raise ArgError(f"{self.name} does not plot {sig.fullname} (see {self.name}.list)")
        self._relayout(keep)

    @command("clear", help="Forget every signal and sample.")
    def clear(self) -> None:
        self._relayout([])

    @command("every", Arg("ticks", Int(1)), help="Sample every N ticks (default 1: every tick).")
    def set_every(self, n: int) -> None:
        self.every = n

    @command("capacity", Arg("rows", Int(10)), help="Keep the last N samples (default 60000); forgets them.")
    def set_capacity(self, n: int) -> None:
        self.capacity = n
        self._relayout(self.series)

    @command("list", help="The plotted signals by panel, and how many samples are kept.")
    def list_series(self) -> str:
        lines = [f"{self.name}: {len(self.series)} signal(s), {min(self.count, self.capacity)} sample(s) kept"]
        lines += [f"  {s.panel}: {s.signal.fullname} ({s.width} number(s))" for s in self.series]
        return "\n".join(lines)

    @command("csv", Arg("file", PathArg()), help="Write the samples kept to a CSV file (time, then each number).")
    def csv(self, path: str) -> str:
        try:
            with open(path, "w") as f:
                f.write(self.csv_text())
        except OSError as e:
            raise ArgError(f"{self.name}.csv: cannot write '{path}': {e.strerror}") from None
        return f"{min(self.count, self.capacity)} samples written to {path}"

    def _relayout(self, series: list[Series]) -> None:
        start = 0
        for s in series:
            s.start = start
            start += s.width
        with self._lock:
            self.series = series
            self.buffer = np.full((self.capacity, 1 + start), np.nan)
            self.count = 0
            self._last_t = None
            self.layout += 1

    def display(self) -> str:
        return super().display() + "\n" + self.list_series()
