"""A progress bar for long `play` runs: ticks done, simulated time, speed against real time.

Shown only when stdout is a terminal (the CLI sets `Session.progress` to `tick_progress`) and the run is long
enough to be worth it; otherwise every call is a no-op, so scripts piped to a file or run by tests print
nothing extra. The bar is transient (it disappears when the run ends) and is refreshed by rich's own
thread at 10 Hz, so one `update` per tick costs a comparison.
"""

from __future__ import annotations

import sys
import time
from types import TracebackType
from typing import Any

#: Runs shorter than this many ticks (5 s simulated at 5 ms) show no bar.
MIN_TICKS = 1000
#: Push the count to rich every this many ticks (rich redraws on its own clock).
_EVERY = 10


class TickProgress:
    """Context manager around a run of `total` ticks of period `dt`; `update(done)` after each tick."""

    def __init__(self, total: int, label: str, dt: float, enabled: bool) -> None:
        self.total = total
        self.label = label
        self.dt = dt
        self.enabled = enabled
        self._progress: Any = None
        self._task: Any = None
        self._start = 0.0

    def __enter__(self) -> TickProgress:
        if not self.enabled:
            return self
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

        self._progress = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(bar_width=24),
            MofNCompleteColumn(),
            TextColumn("ticks {task.fields[sim]} {task.fields[speed]}"),
            TimeRemainingColumn(),
            transient=True,
        )
        self._progress.start()
        self._task = self._progress.add_task(self.label, total=self.total, sim="", speed="")
        self._start = time.perf_counter()
        return self

    def update(self, done: int) -> None:
        """`done` ticks are over (cheap: rich is told every few ticks only)."""
        if self._progress is None or (done % _EVERY and done != self.total):
            return
        wall = time.perf_counter() - self._start
        sim = done * self.dt
        speed = f"({sim / wall:.1f}x real time)" if wall > 0 else ""
        self._progress.update(self._task, completed=done, sim=f"{sim:.1f} s", speed=speed)

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None


def tick_progress(total: int, label: str, dt: float) -> TickProgress:
    """The bar for a run of `total` ticks (the CLI's `Session.progress`): enabled when the run is long and
    stdout is a terminal."""
    enabled = total >= MIN_TICKS and sys.stdout.isatty()
    return TickProgress(total, label, dt, enabled)
