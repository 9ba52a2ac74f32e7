"""MuJoCo's interactive viewer (`mujoco.viewer.launch_passive`) on a running simulation, where a display is.

The viewer window runs in its own thread and shows the simulation's `MjData`; the control loop calls `sync()`
after its ticks (rate-limited to the screen's pace, so fast runs are not slowed down). Where no window can
be opened (no display, a headless GL backend, macOS without `mjpython`), `viewer_problem()` says why in a
sentence, and the caller warns instead of failing: the run goes on without a window.
"""

from __future__ import annotations

import os
import queue
import sys
import threading
import time
import warnings
from typing import Any

import mujoco

__all__ = ["Viewer", "viewer_problem", "open_viewer"]

#: Longest wait for the viewer's window to come up before giving up.
_OPEN_TIMEOUT_S = 15.0
#: Wall-clock pace of `sync` (frames per second shown).
_SYNC_HZ = 60.0


def viewer_problem() -> str | None:
    """Why the interactive viewer cannot open on this machine, or None when it can (as far as can be told
    before trying)."""
    if sys.platform == "darwin":
        from mujoco import viewer as mv

        if getattr(mv, "_MJPYTHON", None) is None:
            return "on macOS the MuJoCo viewer needs the shell to run under `mjpython` (mjpython -m sotshell)"
        return None
    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        return ("no display: DISPLAY and WAYLAND_DISPLAY are unset (run on a desktop or with ssh -X; "
                "use OpenHRP.snapshot FILE.png or --record FILE.mp4 for pictures without one)")
    backend = os.environ.get("MUJOCO_GL", "")
    if backend in ("osmesa", "egl"):
        return (f"MUJOCO_GL={backend} selects headless rendering; unset it (or set MUJOCO_GL=glfw) to open "
                "the viewer window")
    try:
        import glfw
    except ImportError as e:  # pragma: no cover - glfw comes with mujoco's wheels
        return f"the glfw package is missing ({e}); pip install glfw"
    with warnings.catch_warnings():  # GLFW's own warning repeats what the message below says
        warnings.simplefilter("ignore")
        started = glfw.init()
    if not started:
        shown = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        return f"GLFW cannot open a window on display {shown}"
    return None


class Viewer:
    """A passive viewer window showing `data`; `sync()` refreshes it at most `_SYNC_HZ` times a second."""

    def __init__(self, handle: Any) -> None:
        self.handle = handle
        self._next = 0.0
        self.closed_by_user = False

    @property
    def running(self) -> bool:
        return self.handle is not None and self.handle.is_running()

    def sync(self, force: bool = False) -> bool:
        """Show the current state if it is time to; False once the window was closed."""
        h = self.handle
        if h is None:
            return False
        now = time.perf_counter()
        if not force and now < self._next:
            return True
        self._next = now + 1.0 / _SYNC_HZ
        if not h.is_running():
            self.closed_by_user = True
            self.handle = None
            return False
        h.sync()
        return True

    def close(self) -> None:
        h, self.handle = self.handle, None
        if h is not None:
            try:
                h.close()
            except Exception:  # noqa: BLE001 - a window already gone is closed
                pass


def open_viewer(model: mujoco.MjModel, data: mujoco.MjData) -> tuple[Viewer | None, str | None]:
    """(the viewer, None), or (None, why it could not open). Never raises for a missing display."""
    problem = viewer_problem()
    if problem is not None:
        return None, problem
    from mujoco import viewer as mv

    # launch_passive waits for its window thread forever if GLFW fails inside it: wait here with a limit.
    result: queue.Queue[Any] = queue.Queue(1)

    def launch() -> None:
        try:
            result.put(mv.launch_passive(model, data, show_left_ui=False, show_right_ui=False))
        except Exception as e:  # noqa: BLE001 - reported to the caller as a reason
            result.put(e)

    threading.Thread(target=launch, name="viewer-launch", daemon=True).start()
    try:
        got = result.get(timeout=_OPEN_TIMEOUT_S)
    except queue.Empty:
        return None, f"the viewer window did not open within {_OPEN_TIMEOUT_S:g} s"
    if isinstance(got, Exception):
        return None, f"the viewer failed to open: {type(got).__name__}: {got}"
    return Viewer(got), None
