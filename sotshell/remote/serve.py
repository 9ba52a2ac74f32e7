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
    service = it.session.service("corba")
    server = service.running()
    if server is None:
        server = service.new_server()
        server.start()
    say(f"serving at {server.uri}")
    return server


def stop_on_sigterm() -> threading.Event:
    """An event that SIGTERM sets: installed before the URI is printed, so that a client or a test that
    stops the server as soon as it reads the URI is heard."""
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    return stop


def wait_until_stopped(stop: threading.Event) -> None:
    """Block until Ctrl-C or SIGTERM (`stop`, from `stop_on_sigterm`)."""
    try:
        while not stop.wait(0.2):
            pass
    except KeyboardInterrupt:
        pass


def exit_on_sigterm() -> None:
    """With the prompt open: SIGTERM ends the session as Ctrl-D would (entities finish, the server stops)."""

    def handler(*_: object) -> None:
        raise SystemExit(0)

    signal.signal(signal.SIGTERM, handler)
