"""The Python client: `connect(uri)` and the IDL's operations under Python names, values as numpy arrays.

    from sotshell.remote import connect
    sot = connect("corbaloc::127.0.0.1:40411/sot")
    if sot.value("pg.inprocess") == 0:
        sot.run("sot.rm taskLegs")
    target = sot.create_output_vector_signal("handTarget")
    sot.write_output_vector_signal(target, [0.3, 0.2, 1.0])

Every call is bounded by `timeout` seconds; a server that went away, or never answers, is a RemoteError with
what happened and where, never a hang.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .orb import load_omniorb, orb
from .codec import decode, encode


class RemoteError(Exception):
    """The server refused a request, a signal call failed, or the server cannot be reached."""


class CommandFailed(RemoteError):
    """A command run remotely failed; the message is its located error (`<remote>:1:5: error: ...`)."""


def resolve(uri: str, naming: str | None = None) -> Any:
    """A URI (corbaloc::, corbaname::, IOR:, file:PATH) or a name in the naming service `naming` (`sot`; an
    entity's name such as `corba`, looked up as sot.context/corba.servant; or a path `a.kind/b.kind`)."""
    the_orb = orb()
    if "::" not in uri and not uri.startswith(("IOR:", "corbaloc:", "corbaname:", "file:")):
        ns = naming or "corbaloc::127.0.0.1:2809/NameService"
        name = uri if "/" in uri or uri == "sot" else f"sot.context/{uri}.servant"
        base = ns.replace("corbaloc:", "corbaname:", 1).rsplit("/", 1)[0] if ns.startswith("corbaloc:") else ns
        uri = f"{base}#{name}"
    if uri.startswith("file:"):
        uri = open(uri[5:]).read().strip()
    return the_orb.string_to_object(uri)


class Client:
    """A connection to a sotshell server (see `connect`)."""

    def __init__(self, uri: str, timeout: float = 5.0, naming: str | None = None) -> None:
        omniORB = load_omniorb()
        from omniORB import CORBA

        from .stubs import load

        self._CORBA = CORBA
        self._cs = load()[0]
        self.uri = uri
        self.timeout = timeout
        try:
            obj = resolve(uri, naming)
        except CORBA.Exception as e:
            raise RemoteError(f"cannot resolve '{uri}': {self._why(e)}") from None
        except OSError as e:
            raise RemoteError(f"cannot read '{uri}': {e.strerror}") from None
        if obj is None:
            raise RemoteError(f"'{uri}' names no object")
        ms = max(1, int(timeout * 1000))
        omniORB.setClientCallTimeout(obj, ms)
        omniORB.setClientConnectTimeout(ms)  # (process-wide)
        self._server = obj._unchecked_narrow(self._cs.SOT_Server_Command)
        omniORB.setClientCallTimeout(self._server, ms)
        self._client_id: int | None = None
        if self._call("connect", self._server._non_existent):
            raise RemoteError(f"connect on {uri}: the server runs but serves nothing under this name")

    # -- plumbing ----------------------------------------------------------------------------------------
    def _why(self, e: Exception) -> str:
        CORBA = self._CORBA
        if isinstance(e, CORBA.TIMEOUT):
            return f"no answer within {self.timeout:g} s"
        if isinstance(e, (CORBA.TRANSIENT, CORBA.COMM_FAILURE)):
            return "the server is not running or went away (connection refused or closed)"
        if isinstance(e, CORBA.OBJECT_NOT_EXIST):
            return "the server runs but serves nothing under this name (stopped?)"
        if isinstance(e, CORBA.MARSHAL):
            return "the request or its answer is too large or malformed"
        return f"{type(e).__name__}: {e}"

    def _call(self, what: str, fn: Any) -> Any:
        cs = self._cs
        try:
            return fn()
        except (cs.SignalError, cs.Refused) as e:
            raise RemoteError(f"{what}: {e.reason}") from None
        except self._CORBA.Exception as e:
            raise RemoteError(f"{what} on {self.uri}: {self._why(e)}") from None

    # -- commands ----------------------------------------------------------------------------------------
    def run(self, cmd: str) -> None:
        """Run script text; raise CommandFailed with the located message if it fails."""
        ok, text = self._call("run", lambda: self._server.runLocated(encode(cmd), ""))
        if not ok:
            raise CommandFailed(decode(text))

    def run_and_read(self, cmd: str) -> str:
        """Run script text; what it printed, or (as the paper's runAndRead) its located error message."""
        return decode(self._call("runAndRead", lambda: self._server.runAndRead(encode(cmd))))

    def run_located(self, cmd: str, source: str) -> tuple[bool, str]:
        """Run text as lines of `source` (errors located there): (ok, what it printed or the error)."""
        ok, text = self._call("run", lambda: self._server.runLocated(encode(cmd), encode(source)))
        return bool(ok), decode(text)

    def complete(self, line: str) -> list[str]:
        return [decode(c) for c in self._call("complete", lambda: self._server.complete(encode(line)))]

    # -- signals -----------------------------------------------------------------------------------------
    def read_vector(self, name: str) -> np.ndarray:
        """`entity.signal` recomputed now, flat (a matrix row after row)."""
        return np.array(self._call(f"readVector {name}", lambda: self._server.readVector(encode(name))), dtype=float)

    def value(self, name: str) -> Any:
        """`entity.signal` recomputed now, shaped: a vector, a matrix, or a float for a double."""
        values, shape = self._call(f"value {name}", lambda: self._server.readSignal(encode(name)))
        arr = np.array(values, dtype=float).reshape(shape)
        return np.float64(arr) if arr.ndim == 0 else arr

    def create_output_vector_signal(self, name: str) -> int:
        return int(self._call(f"createOutputVectorSignal {name}",
                              lambda: self._server.createOutputVectorSignal(encode(name))))

    def create_input_vector_signal(self, name: str) -> int:
        return int(self._call(f"createInputVectorSignal {name}",
                              lambda: self._server.createInputVectorSignal(encode(name))))

    def read_input_vector_signal(self, rank: int) -> np.ndarray:
        """The latest record: [time stamp in seconds, values...]."""
        return np.array(self._call("readInputVectorSignal", lambda: self._server.readInputVectorSignal(rank)))

    def read_seq_input_vector_signal(self, rank: int) -> np.ndarray:
        """Every record since the last such read, oldest first: one row [stamp, values...] each."""
        rows = self._call("readSeqInputVectorSignal", lambda: self._server.readSeqInputVectorSignal(rank))
        return np.array(rows, dtype=float) if rows else np.empty((0, 0))

    def write_output_vector_signal(self, rank: int, values: Any) -> None:
        v = [float(x) for x in np.ravel(np.asarray(values, dtype=float))]
        self._call("writeOutputVectorSignal", lambda: self._server.writeOutputVectorSignal(rank, v))

    # -- clients -----------------------------------------------------------------------------------------
    def register_client(self) -> int:
        self._client_id = int(self._call("registerClient",
                                         lambda: self._server.registerClient(
                                             -1 if self._client_id is None else self._client_id)))
        return self._client_id

    def unregister_client(self) -> None:
        if self._client_id is not None:
            cid, self._client_id = self._client_id, None
            self._call("unregisterClient", lambda: self._server.unregisterClient(cid))

    def close(self) -> None:
        """Unregister (if registered) and drop the reference; the server is not affected."""
        try:
            self.unregister_client()
        except RemoteError:
            pass
        self._server = None

    def __enter__(self) -> Client:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def connect(uri: str, timeout: float = 5.0, naming: str | None = None) -> Client:
    """A client of the server at `uri` (corbaloc::HOST:PORT/sot, an IOR, file:PATH of an IOR, or a name in
    the naming service `naming`); every call answers within `timeout` seconds or raises RemoteError."""
    return Client(uri, timeout, naming)
