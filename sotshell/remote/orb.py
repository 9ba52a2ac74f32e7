"""The process's omniORB: its shared libraries loaded globally, then one ORB for servers and clients alike.

`cmeel-omniorbpy` (PyPI) ships omniORB under `site-packages/cmeel.prefix`; `import omniORB` only works once
`libomnithread`, `libomniORB4` and `libomniDynamic4` are loaded with RTLD_GLOBAL (the extension modules do not
find them otherwise). omniORB allows one ORB per process, initialised with its endpoints: the first server or
client of the process chooses where it listens (a client alone: a free loopback port).
"""

from __future__ import annotations

import atexit
import ctypes
import os
import socket
import sys
import sysconfig
import threading
from pathlib import Path
from types import ModuleType
from typing import Any

_LIBS = ("libomnithread.so", "libomniORB4.so", "libomniDynamic4.so")
MAX_MESSAGE = 16 << 20  # bytes of one GIOP message: 1e6 doubles and the 10 MB texts a server must refuse itself

_lock = threading.Lock()
_orb: Any = None
_endpoint: str | None = None
made = False  # whether this process ever made an ORB (its threads outlive a destroy's return on some paths)


class OrbMissing(RuntimeError):
    """omniORB is not installed (the `corba` extra)."""


def prefix() -> Path:
    """The cmeel prefix holding omniORB (bin/omniidl, bin/omniNames, lib/...)."""
    for base in (sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"], *sys.path):
        p = Path(base) / "cmeel.prefix"
        if (p / "lib" / _LIBS[1]).exists():
            return p
    raise OrbMissing("omniORB is not installed: pip install -e '.[corba]' (it brings cmeel-omniorbpy)")


def load_omniorb() -> ModuleType:
    """`omniORB`, its libraries loaded first."""
    if "omniORB.CORBA" in sys.modules:
        return sys.modules["omniORB"]
    lib = prefix() / "lib"
    for name in _LIBS:
        ctypes.CDLL(str(lib / name), mode=ctypes.RTLD_GLOBAL)
    site = lib / f"python{sys.version_info[0]}.{sys.version_info[1]}" / "site-packages"
    if site.is_dir() and str(site) not in sys.path:  # (cmeel's .pth adds it; an embedded Python may not)
        sys.path.append(str(site))
    import omniORB
    import omniORB.CORBA  # noqa: F401

    return omniORB


def free_port(host: str) -> int:
    """A TCP port free on `host` now (the ORB is given a definite port, so that its URI can be printed)."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        s.bind((host, 0))
        return int(s.getsockname()[1])


def orb(endpoint: str | None = None) -> Any:
    """The ORB of this process, created at the first call. `endpoint` ("HOST:PORT") is where it listens;
    without one, a free loopback port (a server started later with the default endpoint uses it). Asking for
    another endpoint once the ORB exists is an error: omniORB has one ORB per process."""
    global _orb, _endpoint, made
    with _lock:
        if _orb is not None:
            if endpoint is not None and endpoint != _endpoint:
                raise RuntimeError(f"this process's ORB already listens on {_endpoint}; it cannot listen on "
                                   f"{endpoint} too (one ORB per process)")
            return _orb
        load_omniorb()
        from omniORB import CORBA

        if endpoint is None:
            endpoint = f"127.0.0.1:{free_port('127.0.0.1')}"
        args = ["sotshell", "-ORBgiopMaxMsgSize", str(MAX_MESSAGE), "-ORBendPoint", f"giop:tcp:{endpoint}",
                "-ORBclientConnectTimeOutPeriod", "3000",
                # idle connections are closed after a minute: a client that went away is forgotten
                "-ORBinConScanPeriod", "60", "-ORBoutConScanPeriod", "60"]
        if os.environ.get("SOTSHELL_ORB_TRACE"):
            args += ["-ORBtraceLevel", os.environ["SOTSHELL_ORB_TRACE"]]
        _orb = CORBA.ORB_init(args, CORBA.ORB_ID)
        _endpoint = endpoint
        made = True
        atexit.register(shutdown)  # before the interpreter's finalisation, which omniORB's threads may race
        _orb.resolve_initial_references("RootPOA")._get_the_POAManager().activate()
        return _orb


def endpoint() -> str | None:
    """Where this process's ORB listens ("HOST:PORT"), None before it exists."""
    return _endpoint


def shutdown() -> None:
    """Destroy the process's ORB, if one was made: what a process that served must do before it exits
    (omniORB's threads otherwise race the interpreter's finalisation, which can abort the process)."""
    global _orb, _endpoint
    with _lock:
        orb, _orb, _endpoint = _orb, None, None
    if orb is not None:
        try:
            orb.destroy()
        except Exception:  # noqa: BLE001 - exiting anyway: a failure to destroy must not hide the status
            pass
