"""`--web`: the robot, the SoT's markers and live plots in a browser, from the start of the session to its end.

    service = WebService(pool, host="127.0.0.1", port=0)
    url = service.start()            # MuJoCo's web viewer on a loopback port, the front page on host:port
    ...                              # scripts run; every robot tick calls service.after_tick(t)
    service.close()

After each tick of a robot entity the pool calls `after_tick(t)` (a pool tick hook, after the entities'
own); at most `rate` times a second of wall-clock time it poses the robot's model, gathers the markers
(`scene.Scene`) and hands both to the viewer's thread (`ViewerHandle.sync`, a marker snapshot) — the
other ticks cost one clock read. When no robot ticks (the scripts are done, the prompt waits), a thread of
the service refreshes the view twice a second, between ticks (it takes the pool's lock without waiting).
Nothing the viewer or a browser does raises into the control loop: a failure is reported once and the view
stops, the robot goes on.
"""

from __future__ import annotations

import os
import socket
import sys
import threading
import time
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np
from mujoco.studio import messages

from .studio import MarkerSnapshot
from ..hosts import is_loopback

if TYPE_CHECKING:
    from ..robots.robot_simu import RobotBase
    from ..graph.pool import Pool
    from .front import FrontServer
    from .scene import Scene

__all__ = ["WebService", "WebError", "is_loopback"]

#: What each display frame sends of the robot's state: its pose and the time.
_POSE = int(mujoco.mjtState.mjSTATE_QPOS) | int(mujoco.mjtState.mjSTATE_TIME)
#: Longest answer of /sot/data, in rows per WebPlot (the page shows the last seconds only).
MAX_ROWS = 4000


class WebError(RuntimeError):
    """The web view cannot start (port taken, bad address, MuJoCo without its web viewer)."""


class WebService:
    """The web view of one pool: MuJoCo Studio's viewer behind a front page with the plots."""

    def __init__(self, pool: Pool, host: str = "127.0.0.1", port: int = 0, rate: float = 30.0,
                 warn: Callable[[str], None] | None = None) -> None:
        self.pool = pool
        self.host = host
        self.port = port
        self.period = 1.0 / rate
        #: shadows, reflections and haze off in the page: light to draw for a software renderer
        self.light = os.environ.get("SOTSHELL_WEB_LIGHT", "") not in ("", "0")
        self.warn = warn or (lambda text: print("warning: " + text, file=sys.stderr, flush=True))
        self.frames = 0  # display frames handed to the viewer
        self.frame_s = 0.0  # control-thread time spent on them
        self._handle: Any = None
        self._front: FrontServer | None = None
        self._scene: Scene | None = None
        self._building: RobotBase | None = None
        self._built: tuple[RobotBase, Any] | None = None
        self._next = 0.0
        self._next_sync = 0.0
        self._last = 0.0
        self._failed: str | None = None
        self._stop = threading.Event()
        self._idle: threading.Thread | None = None
        self._empty_model = -1  # the size of the viewer's model before the robot's (its empty scene)
        self._model_shown = False
        self._layout_key: tuple[Any, ...] = ()
        self._layout = 0

    # -- start and stop --------------------------------------------------------------------------------------
    def start(self) -> str:
        """Start the viewer and the front page; the page's URL. Raises WebError with the reason."""
        from .studio import start_studio
        from .front import FrontServer

        try:
            front = FrontServer(self.host, self.port, 0, self)
        except (OSError, OverflowError) as e:
            why = getattr(e, "strerror", None) or str(e)
            raise WebError(f"cannot listen on {self.host}:{self.port}: {why}") from None
        try:
            self._handle, front.upstream_port = start_studio()
        except RuntimeError as e:
            front.server_close()
            raise WebError(str(e)) from None
        self._front = front
        self.port = front.server_address[1]
        self._empty_model = self._model_size()
        if not is_loopback(self.host):
            self.warn(f"the web page listens on {self.host}, not on loopback: anyone who can reach port "
                      f"{self.port} sees the robot and its signals (no password, no encryption)")
        front.start()
        self.pool.session.add_after_tick(self.after_tick)
        self._idle = threading.Thread(target=self._idle_loop, name="sotshell-web-idle", daemon=True)
        self._idle.start()
        return self.url

    @property
    def url(self) -> str:
        host = self.host
        if host in ("0.0.0.0", "::", ""):
            host = socket.gethostname()
        elif ":" in host:
            host = f"[{host}]"
        return f"http://{host}:{self.port}/"

    @property
    def running(self) -> bool:
        return self._handle is not None and self._failed is None

    def close(self) -> None:
        """Stop the page and the viewer (the browsers see the session end)."""
        self._stop.set()
        self.pool.session.remove_after_tick(self.after_tick)
        if self._idle is not None:
            self._idle.join(timeout=2)
        if self._front is not None:
            self._front.stop()
            self._front = None
        h, self._handle = self._handle, None
        if h is not None:
            try:
                h.close()
            except Exception:  # noqa: BLE001 - a viewer that failed was reported when it failed
                pass

    # -- the display frames ------------------------------------------------------------------------------------
    def after_tick(self, t: int) -> None:
        """The pool's tick hook: a display frame when one is due (never raises)."""
        now = time.perf_counter()
        if now < self._next or self._failed is not None:
            return
        self._next = now + self.period
        self._frame(t, now)

    def _idle_loop(self) -> None:
        lock = self.pool.lock
        while not self._stop.wait(0.5):
            if self._failed is not None:
                return
            if time.perf_counter() - self._last < 0.5 or not lock.acquire(blocking=False):
                continue
            try:
                self._frame(self.pool.time, time.perf_counter())
            finally:
                lock.release()

    def _frame(self, t: int, now: float) -> None:
        self._last = now
        try:
            h = self._handle
            if h is None:
                return
            scene = self._current_scene()
            if scene is None:
                return
            markers = scene.frame(self.pool, t)
            if now >= self._next_sync:
                # once a second the whole exchange: the viewer's events are read, whether it still runs
                self._next_sync = now + 1.0
                if not h.is_running():
                    self._fail("the viewer's thread ended")
                    return
                h.sync(scene.model, scene.data)
            else:  # the other frames: the pose alone (latest wins), without the handle's bookkeeping
                state = np.empty(scene.state_size)
                mujoco.mj_getState(scene.model, scene.data, state, _POSE)
                h.send_to_viewer(messages.StateSnapshot(state=state, state_sig=_POSE))
            h.send_to_viewer(MarkerSnapshot(markers))
            self.frames += 1
        except Exception as e:  # noqa: BLE001 - the view must never stop the robot
            self._fail(f"{type(e).__name__}: {e}")
        finally:
            self.frame_s += time.perf_counter() - now

    def _fail(self, why: str) -> None:
        if self._failed is None:
            self._failed = why
            self.warn(f"the web view stopped ({why}); the robot goes on")

    def _current_scene(self) -> Scene | None:
        """The scene of the pool's robot (the first robot entity), made when the robot changes."""
        from .scene import Scene

        robot = next((e for e in self.pool.entities.values() if e.kind == "device"), None)
        scene = self._scene
        if robot is None:
            return None
        if scene is not None and scene.robot is robot:
            return scene
        sim = getattr(robot, "sim", None)
        if sim is not None:
            mj = sim.mj
        else:  # a kinematic robot: its MuJoCo model is built on a thread, shown once ready
            built = self._built
            if built is None or built[0] is not robot:
                if self._building is not robot:
                    self._building = robot
                    threading.Thread(target=self._build, args=(robot,), daemon=True).start()
                return None
            mj = built[1]
            if mj is None:
                return None
        scene = Scene(robot, mj)
        self._scene = scene
        self._handle.set_model(scene.model, data=scene.data)
        from .studio import CameraEvent

        base = scene.data.qpos[mj.root_qpos: mj.root_qpos + 3]
        self._handle.send_to_viewer(CameraEvent(lookat=(float(base[0]) + 0.3, float(base[1]), 0.7),
                                                distance=3.6, light=self.light))
        return scene

    def _build(self, robot: RobotBase) -> None:
        from .scene import Scene

        try:
            mj = Scene.mujoco_robot(robot)
        except Exception as e:  # noqa: BLE001 - reported, the robot goes on
            self.warn(f"the web view cannot show {robot.name}: {type(e).__name__}: {e}")
            mj = None
        self._built = (robot, mj)

    def _model_size(self) -> int:
        import json
        import urllib.request

        assert self._front is not None
        url = f"http://127.0.0.1:{self._front.upstream_port}/model?total_bytes"
        try:
            with urllib.request.urlopen(url, timeout=10) as r:
                return int(json.loads(r.read())["total_bytes"])
        except (OSError, ValueError, KeyError):
            return -1

    def has_model(self) -> bool:
        """Whether the viewer serves the robot's model (not yet its empty scene): the page can load."""
        if not self._model_shown and self._scene is not None:
            self._model_shown = self._model_size() not in (-1, self._empty_model)
        return self._model_shown

    # -- the plots' data (the front server's threads) ---------------------------------------------------------
    def _plots(self) -> list[Any]:
        from ..tools.web_plot import WebPlot

        return [e for e in list(self.pool.entities.values()) if isinstance(e, WebPlot)]

    def data(self, layout: int, since: str) -> dict[str, Any]:
        """New samples of every WebPlot: all columns again when `layout` is not the current one."""
        plots = self._plots()
        key = tuple((p.name, p.layout) for p in plots)
        if key != self._layout_key:
            self._layout_key = key
            self._layout += 1
        fresh = layout != self._layout
        marks = [int(x) for x in since.split(",") if x.strip()] if since and not fresh else []
        out: list[dict[str, Any]] = []
        for i, p in enumerate(plots):
            first = marks[i] if i < len(marks) else 0
            count, rows = p.rows_since(first, MAX_ROWS)
            cells = np.round(rows, 6).astype(object)
            cells[~np.isfinite(rows)] = None
            entry: dict[str, Any] = {"name": p.name, "count": count, "rows": cells.tolist()}
            if fresh:
                entry["columns"] = [list(c) for c in p.columns()]
            out.append(entry)
        return {"layout": self._layout, "time": self.pool.time * _period(self.pool), "plots": out}

    def csv(self, name: str) -> str | None:
        p = next((p for p in self._plots() if p.name == name), None)
        return None if p is None else p.csv_text()

    def status(self) -> dict[str, Any]:
        scene = self._scene
        return {"time": self.pool.time * _period(self.pool), "frames": self.frames,
                "robot": None if scene is None else scene.robot.name,
                "plots": {p.name: p.count for p in self._plots()}, "failed": self._failed}


def _period(pool: Pool) -> float:
    return pool.session.control_period
