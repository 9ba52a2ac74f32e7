"""`SotServer`: the session's CORBA server (paper II-C), a self-contained service with start and stop.

    server = SotServer(interpreter, endpoint="127.0.0.1:0", naming=None, allow_code=False)
    uri = server.start()        # "corbaloc::127.0.0.1:40411/sot", usable by any client as is
    server.stop()

The servant is activated in omniORB's INS POA under the key `sot`, so that the `corbaloc` URI names it; with a
naming service it is bound there as `sot.context/NAME.servant` (the original's context) and as `sot`, NAME
being the entity that holds the remote signals (a ServerCommand, created as `corba` when the server starts without one).
"""

from __future__ import annotations

import socket
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from . import policy
from .orb import endpoint as orb_endpoint
from .orb import free_port, orb
from ..hosts import is_loopback

if TYPE_CHECKING:
    from ..shell.interpreter import Interpreter
    from ..graph.entity import Entity

KEY = b"sot"
SWITCH_INTERVAL = 0.0005  # s
CONTEXT = "sot"
_running: SotServer | None = None  # one per process: omniORB has one ORB and the INS key is one
_running_lock = threading.Lock()


@dataclass
class ClientInfo:
    id: int
    registered: float = field(default_factory=time.monotonic)


def parse_endpoint(text: str | None) -> tuple[str, int]:
    """"HOST:PORT" (PORT 0 or absent: a free one; IPv6 as [::1]:PORT) -> (host, port)."""
    if not text:
        return "127.0.0.1", 0
    host, sep, port = text.rpartition(":")
    if not sep:
        host, port = text, "0"
    host = host.strip("[]") or "127.0.0.1"
    try:
        p = int(port)
    except ValueError:
        raise ValueError(f"expected an endpoint HOST:PORT, got '{text}'") from None
    if not 0 <= p < 65536:
        raise ValueError(f"the port {p} is not in 0..65535")
    return host, p


class SotServer:
    """The CORBA server of an interpreter session (see the module's docstring)."""

    def __init__(self, interpreter: Interpreter, *, endpoint: str | None = None, naming: str | None = None,
                 allow_code: bool = False, ior_file: str | None = None, entity: Entity | None = None,
                 warn: Callable[[str], None] | None = None) -> None:
        self.interpreter = interpreter
        self.host, self.port = parse_endpoint(endpoint)
        self.naming = naming
        self.allow_code = allow_code
        self.ior_file = ior_file
        self.entity = entity
        self.warn = warn or interpreter.pool.warn
        self.guard = policy.guard(allow_code)
        self.clients: dict[int, ClientInfo] = {}
        self._next_client = 1
        self.uri: str | None = None
        self.ior: str | None = None
        self.servant: Any = None
        self._poa: Any = None
        self._bound: Any = None  # [(naming context, name)] once bound

    @property
    def running(self) -> bool:
        return self.servant is not None

    def period(self) -> float:
        return self.interpreter.session.control_period

    # -- start / stop ------------------------------------------------------------------------------------
    def start(self) -> str:
        """Listen, activate the servant, write the IOR file, register in the naming service; the URI."""
        global _running
        if self.running:
            return self.uri  # type: ignore[return-value]
        with _running_lock:
            if _running is not None and _running is not self:
                raise RuntimeError(f"a server already runs in this process ({_running.uri}); stop it first")
            if not is_loopback(self.host):
                self.warn(f"the CORBA server listens on {self.host}, not on loopback: anyone who can reach "
                          f"port {self.port or '(chosen)'} can drive the robot")
            current = orb_endpoint()  # the ORB may listen already (a client, a server stopped before)
            if current is not None and self.port == 0 and parse_endpoint(current)[0] == self.host:
                self.port = parse_endpoint(current)[1]
            if self.port == 0:
                self.port = free_port(self.host)
            every = self.host in ("0.0.0.0", "::")  # every interface: omniORB's empty host; the URI names this host
            host = "" if every else f"[{self.host}]" if ":" in self.host else self.host
            the_orb = orb(f"{host}:{self.port}")
            host = socket.getfqdn() if every else host
            # A thread waiting for the GIL gets it after at most the switch interval (5 ms by default, a whole
            # tick): with requests served in omniORB's threads, the control loop would wait that long.
            if sys.getswitchinterval() > SWITCH_INTERVAL:
                sys.setswitchinterval(SWITCH_INTERVAL)
            if self.entity is None:
                self.entity = self._make_entity()
            self.entity.server = self
            from .servant import Servant

            self._poa = the_orb.resolve_initial_references("omniINSPOA")
            self._poa._get_the_POAManager().activate()
            self.servant = Servant(self)
            for _ in range(50):  # a servant stopped just before may still finish its calls
                try:
                    self._poa.activate_object_with_id(KEY, self.servant)
                    break
                except Exception as e:  # noqa: BLE001 - ObjectAlreadyActive while the old one drains
                    if type(e).__name__ not in ("ObjectAlreadyActive", "ServantAlreadyActive"):
                        raise
                    time.sleep(0.02)
            ref = self._poa.id_to_reference(KEY)
            self.ior = the_orb.object_to_string(ref)
            self.uri = f"corbaloc::{host}:{self.port}/sot"
            _running = self
        try:
            if self.ior_file:
                Path(self.ior_file).write_text(self.ior + "\n")
            if self.naming:
                self._bind(the_orb, ref)
        except Exception:
            self.stop()
            raise
        return self.uri

    def stop(self) -> None:
        """Unregister and deactivate; calls in flight finish; the ORB stays for a later start."""
        global _running
        bound, self._bound = self._bound or [], None
        for ctx, name in bound:
            try:
                ctx.unbind(name)
            except Exception:  # noqa: BLE001 - the naming service may be gone; stopping goes on
                pass
        if self.servant is not None:
            try:
                self._poa.deactivate_object(KEY)
            except Exception:  # noqa: BLE001 - already deactivated
                pass
            self.servant = None
        with _running_lock:
            if _running is self:
                _running = None
        if self.entity is not None and getattr(self.entity, "server", None) is self:
            self.entity.server = None

    # -- clients -----------------------------------------------------------------------------------------
    def register_client(self, client_id: int) -> int:
        if client_id >= 0 and client_id in self.clients:
            return client_id
        cid = self._next_client
        self._next_client += 1
        self.clients[cid] = ClientInfo(cid)
        return cid

    def unregister_client(self, client_id: int) -> None:
        self.clients.pop(client_id, None)

    def describe(self) -> str:
        if not self.running:
            return "not serving"
        calls = self.servant.calls if self.servant is not None else 0
        lines = [f"serving at {self.uri} ({calls} calls so far, {'code allowed' if self.allow_code else 'no code'}"
                 f"{', naming: ' + self.naming if self.naming else ''})"]
        now = time.monotonic()
        lines.append(f"{len(self.clients)} registered client{'s' if len(self.clients) != 1 else ''}")
        for c in self.clients.values():
            lines.append(f"  client {c.id}: registered {now - c.registered:.1f} s ago")
        return "\n".join(lines)

    # -- helpers -----------------------------------------------------------------------------------------
    def _make_entity(self) -> Entity:
        pool = self.interpreter.pool
        name = "corba"
        n = 1
        while name in pool.entities and not pool.entities[name].is_a("ServerCommand"):
            n += 1
            name = f"corba{n}"
        with pool.lock:
            return pool.entities.get(name) or pool.create("ServerCommand", name)

    def _bind(self, the_orb: Any, ref: Any) -> None:
        import CosNaming

        try:
            root = the_orb.string_to_object(self.naming)._narrow(CosNaming.NamingContext)
            if root is None:
                raise RuntimeError("it is not a naming context")
            ctx_name = [CosNaming.NameComponent(CONTEXT, "context")]
            try:
                ctx = root.bind_new_context(ctx_name)
            except CosNaming.NamingContext.AlreadyBound:
                ctx = root.resolve(ctx_name)._narrow(CosNaming.NamingContext)
            name = [CosNaming.NameComponent(self.entity.name, "servant")]
            ctx.rebind(name, ref)
            top = [CosNaming.NameComponent(CONTEXT, "")]  # and plainly `sot` at the root: corbaname::H:P#sot
            root.rebind(top, ref)
        except Exception as e:  # noqa: BLE001 - CORBA's own exceptions: say where and why
            raise RuntimeError(f"cannot register in the naming service {self.naming}: {type(e).__name__} {e}") \
                from None
        self._bound = [(ctx, name), (root, top)]
