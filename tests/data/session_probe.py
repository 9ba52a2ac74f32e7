"""A plugin whose entity registers a session service that writes a file when the session closes it: what a
test of `Interpreter.close()` (the command line's, a sweep run's) looks at."""

from pathlib import Path

from sotshell.graph import Arg, Entity, command
from sotshell.graph.commands import Text


class _Closer:
    def __init__(self) -> None:
        self.path: str | None = None

    def close(self) -> None:
        if self.path:
            Path(self.path).write_text("closed\n")


class SessionProbe(Entity):
    class_name = "SessionProbe"
    doc = "writes its marker file when the session's services are closed"

    def __init__(self, name, pool):
        super().__init__(name, pool)
        self.closer = _Closer()
        pool.session.add_service(f"probe-{name}", self.closer)

    @command("marker", Arg("path", Text()), help="The file written when the session closes.")
    def marker(self, path: str) -> None:
        self.closer.path = path


ENTITY_CLASSES = [SessionProbe]
