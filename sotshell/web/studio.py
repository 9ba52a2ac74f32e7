"""MuJoCo Studio's web viewer (`mujoco.studio`, MuJoCo >= 4.1) serving the robot on a loopback port.

The viewer runs on its own thread (`launch_web`'s daemon thread: it serialises the scene and streams it to
the browsers, which render it with WebGL); the control loop hands it the model once and then, at a display
rate, the state (`ViewerHandle.sync`) and the markers (a `MarkerSnapshot`, latest wins). `SotViewerPlugin`
is the viewer-side plugin (Studio's plugin API) that turns the markers into the viewer's extra geoms, drawn
with the robot each frame, and points the camera at the robot when a model arrives.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import threading
from typing import Any

import mujoco
import numpy as np
from mujoco.studio import launch_thread, messages, plugin, viewer_protocol, web_viewer

__all__ = ["MarkerSnapshot", "MARKER_DTYPE", "StudioViewer", "start_studio"]

#: One marker: a MuJoCo geom type, its size, position, orientation (row-major 3x3) and colour.
MARKER_DTYPE = np.dtype([("type", np.int32), ("size", np.float64, 3), ("pos", np.float64, 3),
                         ("mat", np.float64, 9), ("rgba", np.float32, 4)])


@dataclasses.dataclass(frozen=True, eq=False)
class MarkerSnapshot(messages.Snapshot):
    """The markers of the latest display frame (an array of MARKER_DTYPE), sent sim -> viewer."""

    markers: np.ndarray


@dataclasses.dataclass(frozen=True, eq=False)
class CameraEvent(messages.Event):
    """Point the viewer's camera at `lookat` (a new robot came on)."""

    lookat: tuple[float, float, float]
    distance: float
    light: bool = False  # no shadows, reflections or haze: for software rendering (a headless browser)


class SotViewerPlugin(plugin.ViewerPlugin):
    """Viewer side: markers -> `viewer.extra_geoms`; the camera looks at the robot."""

    def __init__(self) -> None:
        self._geoms: list[mujoco.MjvGeom] = []

    @messages.handler
    def on_camera(self, event: CameraEvent) -> None:
        cam = self.viewer.camera
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = event.lookat
        cam.distance = event.distance
        cam.azimuth = 140.0
        cam.elevation = -18.0
        if event.light:
            flags = self.viewer.render_flags.flags
            for flag in (mujoco.mjtRndFlag.mjRND_SHADOW, mujoco.mjtRndFlag.mjRND_REFLECTION,
                         mujoco.mjtRndFlag.mjRND_HAZE):
                flags[int(flag)] = 0
            self.viewer.render_flags.flags = flags

    @messages.handler
    def on_markers(self, snap: MarkerSnapshot) -> None:
        m = snap.markers
        geoms = self._geoms
        while len(geoms) < len(m):
            geoms.append(mujoco.MjvGeom())
        for g, row in zip(geoms, m):
            mujoco.mjv_initGeom(g, int(row["type"]), row["size"], row["pos"], row["mat"], row["rgba"])
        self.viewer.extra_geoms[:] = geoms[: len(m)]


class StudioViewer(web_viewer.WebViewer):
    """Studio's WebViewer, quiet: sotshell prints its own URL (the front page), not Studio's banner, and
    not a line each time the robot's model is sent."""

    @messages.handler(priority=messages.Priority.INTERNAL)
    def _on_post_model(self, event: messages.PostModelEvent) -> None:
        del event
        self._update_model()


def start_studio(timeout: float = 60.0) -> tuple[Any, int]:
    """Start the web viewer on a free loopback port: (its ViewerHandle, the port). Raises RuntimeError."""
    ready = threading.Event()
    port: list[int] = []
    plug = SotViewerPlugin()
    config = viewer_protocol.ViewerConfig(gfx="web", http_port=0, private=True, title="sotshell")

    def target(endpoint: Any) -> None:
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # Studio's banner (the main thread waits meanwhile)
                viewer = StudioViewer(config, endpoint, plugins=[plug])
            port.append(viewer.port)
        finally:
            ready.set()
        viewer_protocol.run_viewer_loop(viewer)

    handle = launch_thread.launch_thread(target)
    if not ready.wait(timeout) or not port:
        why = f"no answer within {timeout:g} s" if not ready.is_set() else "it failed"
        try:
            handle.close()
        except Exception as e:  # noqa: BLE001 - the reason the viewer did not start
            why = f"{type(e).__name__}: {e}"
        raise RuntimeError(f"MuJoCo's web viewer did not start: {why}")
    return handle, port[0]
