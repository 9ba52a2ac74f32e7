"""`ServerCommand` (the original's class): the entity of the CORBA server, holder of the remote signals.

    new ServerCommand coshell
    coshell.start                     # serve (endpoint, naming, --allow-code: from the command line)
    coshell.clients
    OpenHRP.periodicCall addSignal coshell.synchro    # old scripts: records are taken each tick anyway

Scripts of 2010 create one and call `start` (or `initAndStart`); `sotshell --serve` creates one named `corba`.
Remote input signals are recorded after every tick of the robot (`after_tick`), and when `synchro` is pulled.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Int, Word
from .signals import RemoteSignals

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from .server import SotServer

#: The remote signals of the 2010 teleoperation sessions (sot-openhrp-scripts' teleoperation/initConnec*): out of
#: the server into the graph, the head and gripper targets, the connection flag, the hands' forces and velocities;
#: into the server, the hands' poses, velocities and forces, and the free-flyer's pose.
REMOTE_OUTPUTS_2010 = ("headSOUT", "connectSOUT", "forceRSOUT", "forceLSOUT", "gripSOUT", "velRSOUT", "velLSOUT")
REMOTE_INPUTS_2010 = ("posRSIN", "posLSIN", "velRSIN", "velLSIN", "forceRSIN", "forceLSIN", "ffpositionSIN")


class ServerCommand(Entity):
    """The CORBA server's entity: start/stop, clients, and the remote vector signals."""

    class_name = "ServerCommand"
    doc = "the CORBA server (paper II-C): start, stop, clients; remote vector signals live here"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.server: SotServer | None = None
        self.remote = RemoteSignals(self)
        self.synchro = self.add_output("synchro", types.INT, self._synchro, always=True,
                                       doc="pulled each tick by old scripts: records the remote inputs")
        # The remote signals the 2010 sessions' ServerCommand had from the start (REMOTE_OUTPUTS_2010 and
        # REMOTE_INPUTS_2010), so that a script plugs them before a client connects; a client's create call of the
        # same name gets them.
        for out in REMOTE_OUTPUTS_2010:
            self.remote.create_output(out)
        for inp in REMOTE_INPUTS_2010:
            self.remote.create_input(inp)

    def _synchro(self, t: int) -> int:
        self.remote.record(t, self.pool.session.control_period)
        return t

    def after_tick(self, t: int) -> None:
        if self.remote.inputs:
            self.remote.record(t, self.pool.session.control_period)

    # -- commands ----------------------------------------------------------------------------------------
    @command("start", Arg("endpoint", Word(), default=None, help="HOST:PORT (default: that of the command line, "
                                                                 "or loopback and a free port)"),
             help="Start serving; prints the corbaloc URI clients use.")
    def start(self, endpoint: str | None = None) -> str:
        if self.server is not None and self.server.running:
            return f"{self.name}: already serving at {self.server.uri}"
        from .service import corba_service

        try:
            service = corba_service(self.pool.session)
        except ValueError as e:
            raise ArgError(f"{self.name}.start: {e}") from None
        server = service.new_server(entity=self, endpoint=endpoint)
        try:
            with self.pool.unlocked():  # (the ORB may take a moment; a running loop keeps ticking)
                uri = server.start()
        except (RuntimeError, ValueError, OSError) as e:
            raise ArgError(f"{self.name}.start: {e}") from None
        except Exception as e:  # noqa: BLE001 - CORBA's exceptions (no port, a bad address)
            raise ArgError(f"{self.name}.start: the ORB refused: {type(e).__name__} {e}") from None
        return f"{self.name}: serving at {uri}"

    @command("initAndStart", Arg("context", Word(), default=None, help="ignored: the naming context is 'sot'"),
             help="The original's name for start.", aliases=("initCorba",))
    def init_and_start(self, context: str | None = None) -> str:
        return self.start()

    @command("stop", reads_only=True, help="Stop serving (the remote signals stay in the graph).")
    def stop(self) -> None:
        if self.server is not None:
            self.server.stop()

    @command("clients", help="The server's state and its registered clients.")
    def clients(self) -> str:
        return self.server.describe() if self.server is not None else f"{self.name}: not serving"

    @command("ping", Arg("client", Int(), default=None),
             help="Whether the server runs (or whether client ID is registered).")
    def ping(self, client: int | None = None) -> str:
        if self.server is None or not self.server.running:
            return f"{self.name}: not serving"
        if client is None:
            return f"{self.name}: serving at {self.server.uri}"
        if client in self.server.clients:
            return f"client {client}: registered"
        raise ArgError(f"{self.name}.ping: no client {client} is registered "
                       f"({', '.join(map(str, self.server.clients)) or 'none'})")

    @command("buffer", Arg("signal", Word()), Arg("n", Int(1)),
             help="How many records a remote input signal keeps (default 1000).")
    def buffer(self, signal: str, n: int) -> None:
        self.remote.set_buffer(signal, n)

    @command("uri", help="The URI clients connect to.")
    def uri(self) -> str:
        if self.server is None or not self.server.running:
            raise ArgError(f"{self.name} is not serving ({self.name}.start)")
        return self.server.uri or ""

    def on_destroy(self) -> None:
        if self.server is not None:
            self.server.stop()

    def display(self) -> str:
        return super().display() + "\n  " + (self.server.describe() if self.server else "not serving")
