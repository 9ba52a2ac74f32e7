"""`sotshell SCRIPTS --serve`: after the scripts, serve until Ctrl-C or SIGTERM (or, with -i, until the prompt
is left); the URI is printed as `serving at corbaloc::HOST:PORT/sot`."""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..shell.interpreter import Interpreter
    from .server import SotServer


def options(args: object) -> dict[str, object]:
    """The server options of the command line, kept by the session's CORBA service."""
    return {"endpoint": getattr(args, "endpoint", None), "naming": getattr(args, "naming", None),
            "allow_code": bool(getattr(args, "allow_code", False)), "ior_file": getattr(args, "ior_file", None)}


def start(it: Interpreter, say: Callable[[str], None]) -> SotServer:
    """The session's server: the one a script already started (a ServerCommand), or a new one."""
    from .service import corba_service

    service = corba_service(it.session)
    server = service.running()
    if server is None:
        server = service.new_server()
        server.start()
    say(f"serving at {server.uri}")
    return server


def catch_sigterm(interactive: bool) -> threading.Event:
    """From now on (before the URI is printed, so that a client's SIGTERM is never lost), SIGTERM ends the
    session: it sets the event returned (waiting) or leaves the prompt as Ctrl-D would (interactive)."""
    stop = threading.Event()

    def handler(*_: object) -> None:
        stop.set()
        if interactive:
            raise SystemExit(0)

    signal.signal(signal.SIGTERM, handler)
    return stop


def wait_until_stopped(stop: threading.Event) -> None:
    """Block until Ctrl-C or SIGTERM (see catch_sigterm)."""
    try:
        while not stop.wait(0.2):
            pass
    except KeyboardInterrupt:
        pass
