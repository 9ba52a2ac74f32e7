"""The session's CORBA service: what a `ServerCommand` entity or `--serve` asks to start a server.

The command line (`sotshell/cli.py`) registers one on its session (`corba_service(session)`), with its server
options (endpoint, naming service, `--allow-code`, IOR file); a session without one (an `Interpreter` made in
Python) gets one, with no options, when a `ServerCommand` first starts. The service serves the session's
interpreter (`session.shell`): an entity, which must not reach up for the shell, can still start a server
that runs script text. Nothing of omniORB is imported until a server starts.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..graph.session import Session
    from ..shell.interpreter import Interpreter
    from .server import SotServer
    from ..graph.entity import Entity


class CorbaService:
    """Starts the session's CORBA servers; stops them when the session ends."""

    def __init__(self, interpreter: Interpreter) -> None:
        self.interpreter = interpreter
        self.options: dict[str, Any] = {}
        """The command line's server options (`remote.serve.options`); empty when none was given."""
        self.servers: list[SotServer] = []

    def new_server(self, entity: Entity | None = None, endpoint: str | None = None) -> SotServer:
        """A server (not started) for this session, with the command line's options unless `endpoint` is given."""
        from .server import SotServer

        opts = self.options
        server = SotServer(self.interpreter, endpoint=endpoint or opts.get("endpoint"), naming=opts.get("naming"),
                           allow_code=bool(opts.get("allow_code")), ior_file=opts.get("ior_file"), entity=entity)
        self.servers.append(server)
        return server

    def running(self) -> SotServer | None:
        """A server of this session that is serving, if any."""
        return next((s for s in self.servers if s.running), None)

    def close(self) -> None:
        for s in self.servers:
            if s.running:
                s.stop()


def corba_service(session: Session) -> CorbaService:
    """The session's CORBA service, registered now if it has none (it serves `session.shell`)."""
    service = session.services.get("corba")
    if service is None:
        if session.shell is None:
            raise ValueError("no interpreter session to serve")
        service = CorbaService(session.shell)
        session.add_service("corba", service)
    return service
