"""Video of a simulated run: `.mp4` through imageio-ffmpeg, `.gif` through Pillow.

Why a thread: offscreen rendering of the robot's meshes (150 k triangles for Talos) costs about 35 ms a
frame with MUJOCO_GL=osmesa, seven times a 5 ms control tick. The control loop therefore only copies the
configuration (`qpos`, a few hundred bytes) when a frame is due, on the simulated clock (a 30 fps video of
5 ms ticks takes a frame every 6 or 7 ticks); a render thread with its own copy of the model and its own
`MjData` draws those configurations in order and feeds the encoder. The run is not slowed by more than the
CPU the thread takes, frames show exactly the states they were taken at, and `close()` waits for the last
frames. MuJoCo's rendering and the encoders release the GIL while they work, and the thread runs at a lower
priority (with its GL worker threads and the ffmpeg process) so that a real-time loop keeps its period.
"""

from __future__ import annotations

import copy
import os
import queue
import sys
import threading
import time
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from .gl import gl_problem, other_hint

__all__ = ["Recorder", "RecordError", "writer_problem"]

#: Frames per second of each format by default (GIF frame delays are multiples of 10 ms: 20 fps is exact).
DEFAULT_FPS = {".mp4": 30.0, ".gif": 20.0}
DEFAULT_SIZE = {".mp4": (640, 480), ".gif": (480, 360)}
#: A GIF is encoded at the end, from frames kept in memory (one byte a pixel): at most this many.
GIF_MAX_FRAMES = 1500


def _lower_priority() -> None:
    """Make the calling thread (and what it starts) yield to the control loop: nice +10 where Linux allows
    per-thread priorities; elsewhere nothing."""
    if not sys.platform.startswith("linux"):
        return
    try:
        tid = threading.get_native_id()
        os.setpriority(os.PRIO_PROCESS, tid, min(19, os.getpriority(os.PRIO_PROCESS, tid) + 10))
    except (OSError, AttributeError):
        pass


class RecordError(ValueError):
    """A recording that cannot start or failed (unknown format, no encoder, no GL backend)."""


def writer_problem(path: str | Path) -> str | None:
    """Why `path` cannot be recorded here (format, missing encoder, missing folder), or None."""
    p = Path(path)
    ext = p.suffix.lower()
    if ext not in DEFAULT_FPS:
        return f"cannot record '{p}': give a .mp4 or a .gif file name"
    if not p.parent.is_dir():
        return f"cannot record '{p}': folder '{p.parent}' does not exist"
    if ext == ".mp4":
        try:
            import imageio_ffmpeg

            imageio_ffmpeg.get_ffmpeg_exe()
        except ImportError:
            return "recording .mp4 needs imageio-ffmpeg (pip install imageio-ffmpeg), or record a .gif"
        except RuntimeError as e:
            return f"recording .mp4 needs ffmpeg: {e}"
    else:
        try:
            import PIL.Image  # noqa: F401
        except ImportError:
            return "recording .gif needs Pillow (pip install pillow), or record a .mp4 with imageio-ffmpeg"
    return None


class _Mp4:
    def __init__(self, path: Path, size: tuple[int, int], fps: float) -> None:
        import imageio_ffmpeg

        self._gen = imageio_ffmpeg.write_frames(str(path), size, fps=fps, quality=7, macro_block_size=2,
                                                ffmpeg_log_level="error")
        self._gen.send(None)

    def add(self, frame: np.ndarray) -> None:
        self._gen.send(np.ascontiguousarray(frame))

    def close(self) -> None:
        self._gen.close()


class _Gif:
    def __init__(self, path: Path, size: tuple[int, int], fps: float) -> None:
        self.path = path
        self.duration_ms = max(10, round(100.0 / fps) * 10)
        self.frames: list[Any] = []
        self.dropped = 0

    def add(self, frame: np.ndarray) -> None:
        from PIL import Image

        if len(self.frames) >= GIF_MAX_FRAMES:
            self.dropped += 1
            return
        self.frames.append(Image.fromarray(frame).convert("P", palette=Image.Palette.ADAPTIVE, colors=255))

    def close(self) -> None:
        if self.frames:
            self.frames[0].save(self.path, save_all=True, append_images=self.frames[1:],
                                duration=self.duration_ms, loop=0, optimize=False)
        self.frames = []


class Recorder:
    """Frames of `sim` at `fps` (simulated time) into `path`: `capture(t_s)` after each tick, then `close()`.

    `sim` is a `sotshell.robots.sim.simulation.Simulation` (its model, data, root body and robot size are read).
    """

    def __init__(self, sim: Any, path: str | Path, fps: float | None = None,
                 width: int | None = None, height: int | None = None) -> None:
        problem = writer_problem(path) or gl_problem()
        if problem is not None:
            raise RecordError(problem)
        self.path = Path(path)
        ext = self.path.suffix.lower()
        self.fps = float(fps) if fps else DEFAULT_FPS[ext]
        if not (1.0 <= self.fps <= 120.0):
            raise RecordError(f"expected a frame rate between 1 and 120 fps, got {self.fps:g}")
        w, h = DEFAULT_SIZE[ext]
        self.width, self.height = int(width or w), int(height or h)
        if not (16 <= self.width <= 1920 and 16 <= self.height <= 1080) or self.width % 2 or self.height % 2:
            raise RecordError(f"expected an even video size between 16x16 and 1920x1080, got "
                              f"{self.width}x{self.height}")
        self.sim = sim
        self.frames_taken = 0
        self.frames_written = 0
        self.render_s = 0.0
        self.capture_s = 0.0
        self.error: str | None = None
        self._period = 1.0 / self.fps
        self._next: float | None = None
        # The render thread's own model (cheap lean rendering settings, no effect on snapshots) and data.
        self._model = copy.copy(sim.model)
        self._model.vis.quality.offsamples = 0
        self._root = int(sim.mj.root_body)
        self._size = float(sim.robot.reference_q[2])
        self._queue: queue.Queue[np.ndarray | None] = queue.Queue()
        self._ready = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"record-{self.path.name}", daemon=True)
        self._thread.start()
        self._ready.wait(timeout=60.0)
        if self.error is not None:
            self._thread.join(timeout=5.0)
            raise RecordError(self.error)

    # -- the control thread's side ------------------------------------------------------------------------
    def capture(self, t_s: float) -> bool:
        """Queue the current configuration if a frame is due at simulated time `t_s` (seconds)."""
        if self._next is None:
            self._next = t_s
        if t_s + 1e-9 < self._next or self.error is not None:
            return False
        t0 = time.perf_counter()
        self._queue.put(self.sim.data.qpos.copy())
        self._next += self._period
        if self._next <= t_s:  # a jump of the clock (a reset): start the frame grid again from here
            self._next = t_s + self._period
        self.frames_taken += 1
        self.capture_s += time.perf_counter() - t0
        return True

    @property
    def pending(self) -> int:
        """Frames taken but not yet rendered."""
        return self._queue.qsize()

    def close(self) -> str:
        """Render what is left, finish the file; a one-line report."""
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()
        if self.error is not None:
            return f"recording {self.path} failed: {self.error}"
        dur = self.frames_written / self.fps
        per = 1000.0 * self.render_s / self.frames_written if self.frames_written else 0.0
        note = f" (only the first {GIF_MAX_FRAMES} frames of a GIF are kept)" if self._dropped else ""
        return (f"wrote {self.path}: {self.frames_written} frames, {dur:.1f} s at {self.fps:g} fps, "
                f"{self.width}x{self.height}; rendering {per:.0f} ms a frame{note}")

    # -- the render thread -----------------------------------------------------------------------------------
    _dropped = 0

    def _run(self) -> None:
        _lower_priority()  # before the GL context: its worker threads and the encoder inherit it
        try:
            data = mujoco.MjData(self._model)
            renderer = mujoco.Renderer(self._model, self.height, self.width)
            ext = self.path.suffix.lower()
            size = (self.width, self.height)
            kind = _Mp4 if ext == ".mp4" else _Gif
            writer: _Mp4 | _Gif = kind(self.path, size, self.fps)
        except Exception as e:  # noqa: BLE001 - reported to the caller, in words
            backend = os.environ.get("MUJOCO_GL", "glfw")
            self.error = f"cannot start rendering with MUJOCO_GL={backend} ({type(e).__name__}: {e}); " \
                         f"{other_hint(backend)}"
            self._ready.set()
            return
        self._ready.set()
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.distance = 3.2 * self._size
        cam.azimuth, cam.elevation = 150.0, -15.0
        rnd = mujoco.mjtRndFlag
        flags = (rnd.mjRND_SHADOW, rnd.mjRND_REFLECTION, rnd.mjRND_SKYBOX)
        try:
            while True:
                qpos = self._queue.get()
                if qpos is None:
                    break
                full = isinstance(writer, _Gif) and len(writer.frames) >= GIF_MAX_FRAMES
                if self.error is not None or full:
                    if isinstance(writer, _Gif):
                        writer.dropped += 1
                    continue
                t0 = time.perf_counter()
                data.qpos[:] = qpos
                mujoco.mj_kinematics(self._model, data)
                mujoco.mj_camlight(self._model, data)
                cam.lookat[:] = data.xpos[self._root]
                cam.lookat[2] = min(cam.lookat[2], 0.7 * self._size)
                renderer.update_scene(data, camera=cam)
                for f in flags:
                    renderer.scene.flags[f] = 0
                writer.add(renderer.render())
                self.frames_written += 1
                self.render_s += time.perf_counter() - t0
        except Exception as e:  # noqa: BLE001 - the run goes on; close() reports it
            self.error = f"{type(e).__name__}: {e}"
        finally:
            try:
                writer.close()
            except Exception as e:  # noqa: BLE001
                self.error = self.error or f"cannot finish the file: {type(e).__name__}: {e}"
            if isinstance(writer, _Gif):
                self._dropped = writer.dropped
            renderer.close()
