"""The remote prompt as a ROS 2 service over Zenoh: `/run_command` (dynamic_graph_bridge's RunCommand:
request `input`; response `result`, `standardoutput`, `standarderror`), on the session's ROS 2 node.

    sotshell demos/ros.sot --ros                   # the node; the service with it
    sotshell demos/ros.sot --ros --allow-code      # and remote clients may run files and periodic code

The text runs as the CORBA server's `runAndRead` does (`policy.py`, the same rule): through the session's
interpreter, each command checked first, so that a command that reads or writes files or runs code later is
refused unless the session was started with `--allow-code`. On success `result` and `standardoutput` hold
what the commands printed; on failure `standarderror` holds the located message (`<run_command>:1:5: error:
...`) and `standardoutput` what was printed before it.

On the wire (rmw_zenoh): a Zenoh queryable on `<domain>/run_command/dynamic_graph_bridge_msgs::srv::dds_::
RunCommand_/*` (any type hash: a client built on another definition still reaches it), its liveliness token
`SS` with the service's RIHS01 hash (computed as rosidl does, `wire.service_hash`), CDR
request and reply (rosbags), the reply's attachment echoing the request's sequence number and GID.
"""

from __future__ import annotations

import time
from functools import lru_cache
from typing import TYPE_CHECKING, Any

from ..errors import SotError
from ..tools.ros import messages as M
from ..tools.ros import wire
from ..tools.ros.node import undeclare
from . import policy

if TYPE_CHECKING:
    from ..shell.interpreter import Interpreter
    from ..tools.ros.node import RosNode

SERVICE = "/run_command"
SRV_TYPE = "dynamic_graph_bridge_msgs/srv/RunCommand"
SOURCE = "<run_command>"
_REQUEST = "dynamic_graph_bridge_msgs/msg/RunCommand_Request"
_RESPONSE = "dynamic_graph_bridge_msgs/msg/RunCommand_Response"


@lru_cache(maxsize=1)
def service_types() -> tuple[str, str]:
    """Registers the request and response types in the typestore (CDR depends on the fields, not on the
    names); returns their names there."""
    from rosbags.typesys import get_types_from_msg

    ts = M.typestore()
    found = {**get_types_from_msg("string input\n", _REQUEST),
             **get_types_from_msg("string result\nstring standardoutput\nstring standarderror\n", _RESPONSE)}
    ts.register(found)
    return _REQUEST, _RESPONSE


@lru_cache(maxsize=1)
def service_hash() -> str:
    """RIHS01 of the service type, computed as rosidl does for a service (`wire.service_hash`: the request,
    the response and the event message, checked against the published hashes of AddTwoInts and Trigger)."""
    return wire.service_hash(SRV_TYPE, "string input\n", "string result\nstring standardoutput\nstring standarderror\n")


def run(it: Interpreter, text: str, allow_code: bool) -> tuple[str, str, str]:
    """(result, standardoutput, standarderror) of running `text` as a remote client."""
    out: list[str] = []
    try:
        with it.guarded(policy.guard(allow_code)) as out:
            it.execute(text, SOURCE)
        printed = "\n".join(out)
        return printed, printed, ""
    except SotError as e:
        if e.loc is not None and e.loc.filename == SOURCE:
            lines = text.splitlines()
            e.source_line = lines[e.loc.line - 1] if 0 < e.loc.line <= len(lines) else None
        return "", "\n".join(out), e.format()
    except Exception as e:  # noqa: BLE001 - the service answers, whatever happened
        return "", "\n".join(out), f"{SOURCE}: error: internal error: {type(e).__name__}: {e}"


class RunCommandService:
    """`/run_command` on a node: a Zenoh queryable answering RunCommand requests with the interpreter."""

    def __init__(self, it: Interpreter, node: RosNode, allow_code: bool = False) -> None:
        self.it = it
        self.allow_code = allow_code
        self.calls = 0
        req, resp = service_types()
        self._req, self._resp = req, resp
        dds = wire.dds_type(SRV_TYPE)
        self.key = wire.topic_key(node.domain, SERVICE, dds, "*")
        self.token_key = node.endpoint_token(wire.SERVICE, SERVICE, dds, service_hash())
        self.gid = wire.gid(self.token_key)
        self._queryable = node.session.declare_queryable(self.key, self._on_query, complete=True)
        self._token = node.session.liveliness().declare_token(self.token_key)
        node.add_endpoint(self)
        self._node = node

    def _on_query(self, query: Any) -> None:
        """Zenoh's thread: decode, run, reply (a request that does not decode is answered with the error)."""
        self.calls += 1
        seq, gid_ = 0, self.gid
        att = query.attachment
        if att is not None:
            try:
                seq, _, gid_ = wire.read_attachment(att.to_bytes())
            except ValueError:
                pass
        payload = query.payload
        try:
            raw = payload.to_bytes() if payload is not None else b""
            if len(raw) > policy.MAX_TEXT + 64:
                raise ValueError(f"the request has {len(raw)} bytes, more than the limit of {policy.MAX_TEXT}")
            text = M.deserialize(raw, self._req).input
            result = run(self.it, text, self.allow_code)
        except Exception as e:  # noqa: BLE001 - a malformed request gets an answer, not a dead service
            result = ("", "", f"{SOURCE}: error: the request is not a RunCommand request: {e}")
        reply = M.msg(self._resp)(result=result[0], standardoutput=result[1], standarderror=result[2])
        query.reply(query.key_expr, M.serialize(reply), attachment=wire.attachment(seq, time.time_ns(), gid_))

    def close(self) -> None:
        undeclare(self._token, self._queryable)
        self._node.forget(self)


def start(it: Interpreter, allow_code: bool = False, listen: list[str] | None = None,
          connect: list[str] | None = None) -> RunCommandService:
    """The session's node (made with these endpoints if it does not exist yet) and `/run_command` on it."""
    from ..tools.ros.node import SERVICE_NAME, RosNode

    services = it.session.services
    node = services.get(SERVICE_NAME)
    if node is None or node.closed:
        if node is not None:
            it.session.remove_service(SERVICE_NAME)
        node = RosNode(listen=listen, connect=connect, warn=it.pool.warn)
        it.session.add_service(SERVICE_NAME, node)
    return RunCommandService(it, node, allow_code)


def cli_start(it: Interpreter, endpoint: str, allow_code: bool, out: Any, err: Any) -> bool:
    """`--ros [ENDPOINT]`: the node (listening on ENDPOINT instead of loopback, warned) and `/run_command`;
    `out`, `err`: the command line's consoles. False (said on err) when it cannot start."""
    try:
        service = start(it, allow_code, listen=[endpoint] if endpoint else None)
    except ImportError as e:
        why = f"--ros needs eclipse-zenoh, rosbags and xxhash (pip install -e '.[ros]'): {e}"
    except Exception as e:  # noqa: BLE001 - zenoh's own errors (a bad endpoint, a bad config file)
        why = f"--ros: {type(e).__name__}: {e}"
    else:
        node = service._node
        out.print(f"ROS 2 node /{node.name} on Zenoh (domain {node.domain}, zid {node.zid}), service {SERVICE}"
                  f"{' (--allow-code)' if allow_code else ''}", markup=False)
        return True
    err.print(f"sotshell: error: {why}", style="bold red", markup=False)
    return False
