"""The CORBA server of the paper (II-C) and its clients, on omniORB (`idl/sot-server.idl`).

    sotshell demos/stand.sot --serve            # the server (prints corbaloc::127.0.0.1:PORT/sot)
    sotshell --connect corbaloc::127.0.0.1:PORT/sot     # a remote prompt
    from sotshell.remote import connect         # a Python client

Modules, one purpose each: `orb` (omniORB's libraries and the process's ORB), `stubs` (Python stubs generated
from the IDL, cached), `codec` (text over char sequences), `policy` (what remote clients may not do, limits),
`signals` (remote vector signals), `servant` (the IDL operations), `server` (SotServer: start/stop),
`server_command` (the ServerCommand entity), `client` (the Python client), `shell` (`--connect`).
"""

from __future__ import annotations

from typing import Any

__all__ = ["connect", "Client", "RemoteError", "CommandFailed", "SotServer"]


def __getattr__(name: str) -> Any:  # omniORB is loaded only when one of these is used
    if name in ("connect", "Client", "RemoteError", "CommandFailed"):
        from . import client

        return getattr(client, name)
    if name == "SotServer":
        from .server import SotServer

        return SotServer
    raise AttributeError(name)
