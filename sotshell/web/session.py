"""`sotshell --web` on the command line: start the view before the scripts, keep serving after them."""

from __future__ import annotations

import signal
import threading
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .service import WebService

__all__ = ["start_web", "serve_until_stopped"]


def _terminate(signum: int, frame: Any) -> None:
    raise KeyboardInterrupt


def start_web(it: Any, host: str, port: int, out: Any, err: Any) -> WebService | None:
    """Start the view of the interpreter's pool and print its URL; None (the reason printed) if it cannot."""
    try:
        from .service import WebError, WebService
    except ImportError as e:  # MuJoCo older than 4.1: no mujoco.studio
        err.print(f"sotshell: --web needs MuJoCo's web viewer ({e}); pip install 'mujoco>=4.1'",
                  style="bold red", markup=False)
        return None
    if not 0 <= port <= 65535:
        err.print(f"sotshell: --web-port {port}: a port is in 0..65535", style="bold red", markup=False)
        return None
    service = WebService(it.pool, host, port,
                         warn=lambda text: err.print("warning: " + text, style="yellow", markup=False))
    try:
        url = service.start()
    except WebError as e:
        err.print(f"sotshell: --web: {e}", style="bold red", markup=False)
        return None
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminate)  # SIGTERM ends the session as Ctrl-C does: cleanly
    out.print(f"web: {url}  (the robot, the tasks' targets, the plots of WebPlot entities)", markup=False)
    return service


def serve_until_stopped(service: WebService, out: Any) -> None:
    """After the scripts: the page stays until Ctrl-C or SIGTERM."""
    out.print(f"web: the scripts are done; serving {service.url} until Ctrl-C", markup=False)
    stop = threading.Event()
    try:
        while not stop.wait(0.5):
            pass
    except KeyboardInterrupt:
        out.print("web: stopped", markup=False)
