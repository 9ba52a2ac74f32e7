"""The servant of `SOT_Server_Command`: each IDL operation, on the session's interpreter.

Runs in omniORB's threads. Every request is checked (sizes, UTF-8) before it touches the graph; graph work
takes the pool lock only for the computation itself (a command, a signal read), so a tick waits at most for
that, never for the network: replies are marshalled after the lock is released. A failing command is a text
answer (its located message), never an exception that could take the server down; signal calls raise the
IDL's SignalError, requests over the limits or refused commands its Refused.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from ..errors import ArgError, SotError
from . import policy
from .codec import Malformed, decode, encode
from .stubs import load

if TYPE_CHECKING:
    from ..graph.entity import Entity
    from ..shell.interpreter import Interpreter

CorbaServer, CorbaServer__POA = load()

REMOTE = "<remote>"


def _reason(text: str) -> str:
    """An exception's `reason` is an IDL string: Latin-1, no NUL (a name a client sent may hold anything)."""
    return text.encode("latin-1", "backslashreplace").decode("latin-1").replace("\x00", "\\x00")


def signal_error(text: str) -> Exception:
    return CorbaServer.SignalError(_reason(text))


def refused(text: str) -> Exception:
    return CorbaServer.Refused(_reason(text))


class Serving(Protocol):
    """What a servant needs of the server that activated it (`server.SotServer`): named here so that the
    servant, below the server, does not import it."""

    interpreter: Interpreter
    allow_code: bool
    entity: Entity | None

    guard: Callable[[Interpreter, Any], None]

    def period(self) -> float: ...

    def register_client(self, client_id: int) -> int: ...

    def unregister_client(self, client_id: int) -> None: ...


class Servant(CorbaServer__POA.SOT_Server_Command):
    def __init__(self, server: Serving) -> None:
        self.server = server
        self.it = server.interpreter
        self.calls = 0
        self._count = threading.Lock()

    # -- helpers -----------------------------------------------------------------------------------------
    def _text(self, chars: str, what: str = "command text") -> str:
        self._counted()
        if len(chars) > policy.MAX_TEXT:
            raise refused(f"the {what} has {len(chars)} bytes, more than the limit of "
                                      f"{policy.MAX_TEXT} bytes")
        return decode(chars, what)

    def _name(self, chars: str) -> str:
        self._counted()
        if len(chars) > policy.MAX_NAME:
            raise refused(f"a signal name of {len(chars)} bytes is over the limit of {policy.MAX_NAME}")
        try:
            return decode(chars, "signal name")
        except Malformed as e:
            raise signal_error(str(e)) from None

    def _counted(self) -> None:
        with self._count:
            self.calls += 1

    def _execute(self, text: str, source: str) -> tuple[bool, str]:
        """Run `text` as the prompt would; (ok, what it printed or the located error)."""
        it = self.it
        out: list[str] = []
        try:
            with it.guarded(self.server.guard) as out:
                it.execute(text, source)
            return True, "\n".join(out)
        except SotError as e:
            # the source line from this request's own text (another request may have replaced it.sources)
            if e.loc is not None and e.loc.filename == source:
                lines = text.splitlines()
                e.source_line = lines[e.loc.line - 1] if 0 < e.loc.line <= len(lines) else None
            return False, "\n".join([*out, e.format()])
        except Exception as e:  # noqa: BLE001 - the server answers, whatever happened
            return False, f"{source}: error: internal error: {type(e).__name__}: {e}"

    def _run(self, chars: str, source: str) -> tuple[bool, str]:
        try:
            text = self._text(chars)
        except Malformed as e:
            return False, f"{source}: error: {e}"
        return self._execute(text, source)

    # -- the paper's operations --------------------------------------------------------------------------
    def run(self, cmd: str) -> None:
        self._run(cmd, REMOTE)

    def runAndRead(self, cmd: str) -> str:
        return encode(self._run(cmd, REMOTE)[1])

    def readVector(self, signalName: str) -> list[float]:
        return self._read(self._name(signalName))[0]

    def createOutputVectorSignal(self, signalNameCorba: str) -> int:
        name = self._name(signalNameCorba)
        return self._signals(lambda s: s.create_output(name))

    def createInputVectorSignal(self, signalNameCorba: str) -> int:
        name = self._name(signalNameCorba)
        return self._signals(lambda s: s.create_input(name))

    def readInputVectorSignal(self, signalRank: int) -> list[float]:
        self._counted()
        pool = self.it.pool
        rec = self._signals(lambda s: s.latest(signalRank, pool.time, self.server.period()))
        return rec.tolist()

    def writeOutputVectorSignal(self, signalRank: int, value: list[float]) -> None:
        self._counted()
        if len(value) > policy.MAX_VALUES:
            raise refused(f"{len(value)} values, more than the limit of {policy.MAX_VALUES}")
        self._signals(lambda s: s.write(signalRank, value))

    # -- the original's later additions ------------------------------------------------------------------
    def readSeqInputVectorSignal(self, signalRank: int) -> list[list[float]]:
        self._counted()
        return [r.tolist() for r in self._signals(lambda s: s.since_last_read(signalRank))]

    def registerClient(self, clientId: int) -> int:
        self._counted()
        return self.server.register_client(clientId)

    def unregisterClient(self, clientId: int) -> None:
        self._counted()
        self.server.unregister_client(clientId)

    # -- sotshell's ---------------------------------------------------------------------------------------
    def runLocated(self, cmd: str, sourceName: str) -> tuple[bool, str]:
        source = self._name(sourceName) if sourceName else REMOTE
        ok, text = self._run(cmd, source)
        return ok, encode(text)

    def readSignal(self, signalName: str) -> tuple[list[float], list[int]]:
        return self._read(self._name(signalName))

    def complete(self, line: str) -> list[str]:
        try:
            text = self._text(line, "line")
        except Malformed:
            return []
        if not self.server.allow_code and policy.completion_refused(self.it, text):
            return []
        with self.it.pool.lock:
            try:
                cands = self.it.complete(text)
            except Exception:  # noqa: BLE001 - completion never fails the prompt
                cands = []
        return [encode(c) for c in cands[:1000]]

    # -- signals -----------------------------------------------------------------------------------------
    def _signals(self, fn: Any) -> Any:
        entity = self.server.entity
        if entity is None:
            raise signal_error("the server has no entity to hold remote signals")
        with self.it.pool.lock:
            try:
                return fn(entity.remote)
            except (ArgError, SotError, ValueError, TypeError, ArithmeticError) as e:
                raise signal_error(str(e) if not isinstance(e, SotError) else e.message) from None

    def _read(self, name: str) -> tuple[list[float], list[int]]:
        try:
            v = self.it.value(name)
        except SotError as e:
            raise signal_error(e.message) from None
        try:
            arr = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise signal_error(f"'{name}' is not numeric (a {type(v).__name__})") from None
        return arr.ravel().tolist(), list(arr.shape)

