"""The clock of a robot: N ticks now (`play`) or ticks in the background (`start` / `stop`), one loop for every
robot (`RobotSimu`, the MuJoCo `Device`).

The loop owns what is the same for every robot: the count of ticks asked for and the message when one fails,
the pacing to the wall clock (a tick's deadline is `start + i·period`; a late tick is counted and the next
ones are paced from when it ended, no burst to catch up), a sweep's time limit (`session.deadline`), the
progress bar, a raised priority while paced, the background thread (each tick under the pool lock, so that a
command typed meanwhile runs between two ticks) and the pacing's figures (`paced_ticks`, `late_ticks`,
`worst_lateness_s`, `run_wall_s`). The robot keeps what is its own: `robot.tick(hold)` (time + 1, the control,
integration or physics, the after-tick listeners) and its period `robot.dt`.
"""

from __future__ import annotations

import contextlib
import os
import sys
import threading
import time as _time
from collections.abc import Iterator
from typing import Any, Protocol

from ..errors import ArgError, TimeLimit


class Ticking(Protocol):
    """What the loop needs of its robot (RobotBase; no import of it: robot_simu imports this module)."""

    name: str
    pool: Any
    dt: float

    def tick(self, hold: bool = False) -> int: ...

#: How often `play` looks at the run's time limit (ticks).
DEADLINE_EVERY = 50


class StopAfterTick(ArgError):
    """Raised by a tick that completed but ends the run (the robot fell): `play` stops, counting that tick."""


class Priority:
    """While a real-time run lasts, the calling thread runs at a higher priority (nice -10 on Linux) when
    the process may raise it (root, CAP_SYS_NICE); otherwise nothing changes. Restored on exit."""

    BOOST = 10

    def __init__(self, on: bool) -> None:
        self.on = on and sys.platform.startswith("linux")
        self._old: int | None = None
        self._tid = 0

    def __enter__(self) -> Priority:
        if self.on:
            try:
                self._tid = threading.get_native_id()
                old = os.getpriority(os.PRIO_PROCESS, self._tid)
                os.setpriority(os.PRIO_PROCESS, self._tid, max(-20, old - self.BOOST))
                self._old = old
            except (OSError, AttributeError):
                self._old = None
        return self

    def __exit__(self, *exc: object) -> None:
        if self._old is not None:
            try:
                os.setpriority(os.PRIO_PROCESS, self._tid, self._old)
            except OSError:
                pass
            self._old = None


class TickLoop:
    """`play(n)`, `start()`, `stop()` of one robot, with the pacing's figures."""

    def __init__(self, robot: Ticking) -> None:
        self.robot = robot
        self.thread: threading.Thread | None = None
        self._stop = threading.Event()
        self.last_error: str | None = None  # why the background loop stopped, if a tick failed
        self.paced_ticks = 0  # ticks run against the wall clock
        self.late_ticks = 0  # of those, the ticks that ended after their deadline
        self.worst_lateness_s = 0.0
        self.run_wall_s = 0.0  # the wall clock while playing or running, pacing included
        self._counts_at_start = (0, 0)

    # -- play: N ticks now -----------------------------------------------------------------------------------
    def play(self, n: int, realtime: bool) -> None:
        """Run n ticks (paced to the wall clock when `realtime`); ArgError naming the tick it stopped at."""
        robot = self.robot
        pool = robot.pool
        name = robot.name
        period = robot.dt
        bar = pool.session.progress(n, f"{name}.play", period)
        late0 = self.late_ticks
        time_limit = pool.session.deadline  # a sweep's limit on one run
        with bar, Priority(realtime), self._wall():
            start = _time.perf_counter()
            for i in range(n):
                if time_limit is not None and i % DEADLINE_EVERY == 0 and _time.perf_counter() > time_limit:
                    raise TimeLimit(f"{name}.play: the run's time limit passed after {i} of {n} ticks")
                try:
                    robot.tick()
                except StopAfterTick as e:
                    raise ArgError(f"{name}.play stopped after {i + 1} of {n} ticks: {e}") from None
                except ArgError as e:
                    raise ArgError(f"{name}.play stopped after {i} of {n} ticks: {e}") from None
                bar.update(i + 1)
                if realtime:
                    late = _time.perf_counter() - (start + (i + 1) * period)
                    self.paced_ticks += 1
                    if late > 0:  # missed its deadline: count it, and pace the next ones from now
                        self._count_late(late)
                        start += late
                    else:
                        pool.sleep_unlocked(-late)
        self._report_late(self.late_ticks - late0, n, "play")

    # -- the background loop -------------------------------------------------------------------------------
    @property
    def running(self) -> bool:
        return self.thread is not None and self.thread.is_alive()

    def start(self) -> None:
        self._stop.clear()
        self.last_error = None
        self._counts_at_start = (self.late_ticks, self.paced_ticks)
        self.thread = threading.Thread(target=self._run, name=f"{self.robot.name}-loop", daemon=True)
        self.thread.start()

    def stop(self) -> None:
        """Stop the background loop at its next tick (and say how many of its ticks were late)."""
        th = self.thread
        if th is None:
            return
        self._stop.set()
        if th is not threading.current_thread():
            th.join(timeout=5.0)
        self.thread = None
        late0, paced0 = self._counts_at_start
        self._report_late(self.late_ticks - late0, self.paced_ticks - paced0, "stop")

    def _run(self) -> None:
        """One tick per period, each under the pool lock; an error stops the loop with a message."""
        robot = self.robot
        lock = robot.pool.lock
        with Priority(True), self._wall():
            period = robot.dt
            nxt = _time.perf_counter()
            while not self._stop.is_set():
                nxt += period
                delay = nxt - _time.perf_counter()
                if delay > 0 and self._stop.wait(delay):
                    break
                if not lock.acquire(timeout=0.05):
                    continue
                try:
                    if self._stop.is_set():
                        break
                    robot.tick(hold=True)
                    nxt = self._paced(nxt, period)
                except ArgError as e:
                    self._failed(str(e))
                    break
                except Exception as e:  # noqa: BLE001 - a bug must not kill the thread silently
                    self._failed(f"internal error: {type(e).__name__}: {e}")
                    break
                finally:
                    lock.release()

    def _paced(self, deadline: float, period: float) -> float:
        """After a tick of the background loop, its deadline for the next one: a tick that ended after its own
        deadline is counted, and the loop goes on from now rather than burst to catch up."""
        self.paced_ticks += 1
        now = _time.perf_counter()
        late = now - (deadline + period)
        if late > 0:
            self._count_late(late)
            return now - period
        return deadline

    def _failed(self, message: str) -> None:
        self.last_error = message
        self._stop.set()
        try:
            self.robot.pool.warn(f"{self.robot.name} stopped: {message}")
        except Exception:  # noqa: BLE001 - the loop must end cleanly whatever the sink does
            pass

    # -- figures -------------------------------------------------------------------------------------------
    def _count_late(self, late: float) -> None:
        self.late_ticks += 1
        if late > self.worst_lateness_s:
            self.worst_lateness_s = late

    def _report_late(self, late: int, ticks: int, what: str) -> None:
        """Real-time pacing: say how many ticks missed their deadline (nothing when none did)."""
        if late:
            self.robot.pool.emit(f"{self.robot.name}.{what}: {late} of {ticks} ticks late (worst "
                                 f"{1e3 * self.worst_lateness_s:.1f} ms so far)")

    def reset_figures(self) -> None:
        """Count from zero (a benchmark's measured part)."""
        self.paced_ticks = self.late_ticks = 0
        self.worst_lateness_s = self.run_wall_s = 0.0

    @contextlib.contextmanager
    def _wall(self) -> Iterator[None]:
        """Count the wall-clock time of a `play` or of a background run, pacing sleeps included (the summary's
        wall time; the ticks' own time is the Device's `compute_time_s`)."""
        t0 = _time.perf_counter()
        try:
            yield
        finally:
            self.run_wall_s += _time.perf_counter() - t0
