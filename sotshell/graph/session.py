"""The session: what the shell gives the entities it creates, typed (no dictionary of settings).

The shell (`Interpreter`) makes one `Session` and its `Pool` carries it (`entity.pool.session`); nothing
below the shell imports it. It holds the command line's choices (the robot, pacing,
viewer, video), the control period the robot ticks at, the output and progress sinks, the way to run a line
of script (what `periodicCall addCmd` needs, handed over as a callback), and the services a session
runs beside the graph.

Services: a server, a viewer, a logger, anything that lives as long as the session and may want to hear
of every tick::

    class WebViewer:
        def after_tick(self, t: int) -> None: ...      # optional: called after every tick
        def close(self) -> None: ...                     # optional: called when the session ends

    pool.session.add_service("web", WebViewer(...))
    pool.session.service("web")                          # -> the viewer
    pool.session.add_after_tick(fn)                      # a plain listener: fn(t) after every tick

The robot calls `tick_listeners()` after each tick, once its new state is published and the entities'
own `after_tick` hooks have run. A listener must be cheap (it runs on the control thread, with the pool's
lock held) and must not raise; an exception it raises stops that tick's remaining listeners and is reported
as the tick's error.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from types import TracebackType
from typing import Any, Protocol

DEFAULT_PERIOD = 0.005
"""The control period (s) before a robot says otherwise: 5 ms, HRP-2's."""


class Progress(Protocol):
    """A progress bar around a run of ticks (`with bar: ... bar.update(done)`)."""

    def __enter__(self) -> Progress: ...

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None: ...

    def update(self, done: int) -> None: ...


class NoProgress:
    """The progress sink that shows nothing (tests, scripts piped to a file)."""

    def __enter__(self) -> NoProgress:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        return None

    def update(self, done: int) -> None:
        return None


def no_progress(total: int, label: str, dt: float) -> Progress:
    return NoProgress()


def _print(text: str) -> None:
    print(text)


@dataclass
class Session:
    """A shell session as its entities see it."""

    robot: str = "talos"
    """The robot model: `talos`, `g1` or a path to a robot `.toml` (`--robot`)."""
    realtime: bool = False
    """Pace the robot's loop to the wall clock (`--realtime`)."""
    viewer: bool = False
    """Open MuJoCo's viewer when a simulated robot is created (`--viewer`)."""
    record: str | None = None
    """Record a video of the simulated robot to this file (`--record`)."""
    control_period: float = DEFAULT_PERIOD
    """The period of the robot's ticks (s): written by the robot entity (its `timestep`), read by the entities
    that integrate over time (pattern generator, stabilizer)."""
    emit: Callable[[str], None] = _print
    """Where entities print (the interpreter collects it)."""
    progress: Callable[[int, str, float], Progress] = no_progress
    """`progress(total_ticks, label, dt)`: the bar of a long `play` (the CLI shows one on a terminal)."""
    compile_line: Callable[[str, str], Callable[[], None]] | None = None
    """`compile_line(text, name)`: a line of script made into a callable that runs it (raises SotError);
    None when no interpreter drives the pool (periodic commands are then refused)."""
    deadline: float | None = None
    """A `time.perf_counter()` instant after which a robot's `play` stops with TimeLimit (a sweep's limit on
    one run); None: no limit."""
    where: Callable[[], str | None] = lambda: None
    """`where()`: the location (`file:line:col`) of the command being run, None between commands; what a
    located note (`file:line:col: note: ...`) of an entity is placed at."""
    procedures: Callable[[], list[str]] = list
    """`procedures()`: the names of the shell's procedures (`proc`), for completion and help."""
    services: dict[str, Any] = field(default_factory=dict)
    shell: Any = None
    """The interpreter that runs this session's script text (what a server an entity starts serves: see
    `remote/service.py`); None when no interpreter drives the pool."""
    _listeners: list[Callable[[int], None]] = field(default_factory=list)
    _tick_cache: list[Callable[[int], None]] | None = None

    def note(self, text: str) -> None:
        """Print `text` as a note located at the command being run."""
        loc = self.where()
        self.emit(f"{loc}: note: {text}" if loc else f"note: {text}")

    # -- services ------------------------------------------------------------------------------------------
    def add_service(self, name: str, service: Any) -> None:
        """Run `service` beside the graph for the rest of the session; its `after_tick(t)`, if it has one,
        is called after every tick, its `close()` when the session ends."""
        if name in self.services:
            raise ValueError(f"a service named '{name}' is already running")
        self.services[name] = service
        self._tick_cache = None

    def service(self, name: str) -> Any:
        """The service registered under `name` (KeyError if none)."""
        return self.services[name]

    def remove_service(self, name: str) -> Any:
        self._tick_cache = None
        return self.services.pop(name)

    def add_after_tick(self, fn: Callable[[int], None]) -> None:
        """Call `fn(t)` after every tick (after the entities' own `after_tick`)."""
        self._listeners.append(fn)
        self._tick_cache = None

    def remove_after_tick(self, fn: Callable[[int], None]) -> None:
        """Stop calling `fn` (nothing if it is not called)."""
        if fn in self._listeners:
            self._listeners.remove(fn)
        self._tick_cache = None

    def tick_listeners(self) -> list[Callable[[int], None]]:
        """The listeners and the services' `after_tick`, in the order they were added (kept between ticks)."""
        got = self._tick_cache
        if got is None:
            hooks = [getattr(s, "after_tick", None) for s in self.services.values()]
            got = self._tick_cache = list(self._listeners) + [h for h in hooks if callable(h)]
        return got

    def close(self) -> None:
        """The session ends: close every service that can be closed (the last one first)."""
        for name in reversed(list(self.services)):
            close = getattr(self.services[name], "close", None)
            if callable(close):
                close()
