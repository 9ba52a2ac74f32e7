"""The page's one port: MuJoCo's viewer page with sotshell's plot panel, the plot data, and the viewer behind.

The front server (stdlib `http.server`, a thread per connection) listens where `--web-host`/`--web-port`
say. It serves

* `/` : the web viewer's own page (fetched once from the viewer) with the plot panel added (`panel.js`);
* `/sot/panel.js`, `/sot/data?layout=L&since=N,N...` (new samples as JSON), `/sot/NAME.csv` (a WebPlot's
  samples), `/sot/status` (JSON: the time, the robot, the plots);
* everything else (the viewer's client, its model, the `/ui` and `/state` websockets) relayed byte for byte
  to the viewer, which listens on a loopback port of its own; but not `/drop` (files dropped on the page,
  which the viewer would load as a model): the page watches the robot, it does not change it.

So one port carries the whole page (an `ssh -L` of it is enough) and the viewer itself never listens
beyond loopback.
"""

from __future__ import annotations

import json
import socket
import threading
import urllib.request
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path
from typing import Any, Protocol
from urllib.parse import parse_qs, unquote, urlsplit

class PageData(Protocol):
    """What the front server reads of the web service (`service.WebService`) for the page: named here so that
    the front, below the service that starts it, does not import it."""

    def has_model(self) -> bool: ...

    def data(self, layout: int, since: str) -> dict[str, Any]: ...

    def status(self) -> dict[str, Any]: ...

    def csv(self, name: str) -> str | None: ...


__all__ = ["FrontServer"]

_PANEL_JS = Path(__file__).with_name("panel.js")
_ISOLATION = (("Cross-Origin-Opener-Policy", "same-origin"), ("Cross-Origin-Embedder-Policy", "require-corp"))
#: The page until a robot is there (the viewer's client cannot load the empty scene it starts with).
_WAITING = (b'<!doctype html><html><head><meta charset="utf-8"><meta http-equiv="refresh" content="1">'
            b'<title>sotshell</title></head><body style="background:#1a1a2e;color:#ccc;font:16px sans-serif">'
            b'<p>sotshell: waiting for a robot (new Device / new RobotSimu)&hellip;</p></body></html>')


class _Handler(BaseHTTPRequestHandler):
    server: FrontServer
    protocol_version = "HTTP/1.1"

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - the stdlib's name
        pass  # requests are not logged on the terminal of the shell

    # -- sotshell's own answers ----------------------------------------------------------------------------
    def _send(self, code: int, body: bytes, ctype: str, extra: tuple[tuple[str, str], ...] = ()) -> None:
        self.send_response(code)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("Connection", "close")
        for k, v in (*_ISOLATION, *extra):
            self.send_header(k, v)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)
        self.close_connection = True

    def do_GET(self) -> None:  # noqa: N802 - the stdlib's name
        url = urlsplit(self.path)
        path = unquote(url.path)
        service = self.server.service
        try:
            if path in ("/", "/index.html"):
                page = self.server.page() if service.has_model() else _WAITING
                self._send(200, page, "text/html; charset=utf-8")
            elif path == "/sot/panel.js":
                self._send(200, _PANEL_JS.read_bytes(), "text/javascript")
            elif path == "/sot/data":
                q = parse_qs(url.query)
                body = service.data(int(q.get("layout", ["-1"])[0]), q.get("since", [""])[0])
                self._send(200, json.dumps(body, allow_nan=False).encode(), "application/json")
            elif path == "/sot/status":
                self._send(200, json.dumps(service.status()).encode(), "application/json")
            elif path.startswith("/sot/") and path.endswith(".csv"):
                text = service.csv(path[len("/sot/"):-len(".csv")])
                if text is None:
                    self._send(404, b"no such WebPlot\n", "text/plain")
                else:
                    name = path.rsplit("/", 1)[-1]
                    self._send(200, text.encode(), "text/csv",
                               (("Content-Disposition", f'attachment; filename="{name}"'),))
            elif path.startswith("/sot/"):
                self._send(404, b"not found\n", "text/plain")
            elif path == "/drop":  # the viewer loads files dropped on its page: not on a robot being watched
                self._send(403, b"dropping files on the page is turned off by sotshell\n", "text/plain")
            else:
                self._relay()
        except (BrokenPipeError, ConnectionResetError):
            self.close_connection = True
        except ValueError as e:
            self._send(400, f"bad request: {e}\n".encode(), "text/plain")

    do_HEAD = do_GET

    def do_POST(self) -> None:  # noqa: N802 - the stdlib's name
        self._relay()

    # -- everything else: relayed to the viewer --------------------------------------------------------------
    def _relay(self) -> None:
        """Send the request on to the viewer and splice both directions until either side closes (the
        viewer closes after each plain HTTP answer; a websocket lasts as long as the page)."""
        self.close_connection = True
        try:
            up = socket.create_connection(("127.0.0.1", self.server.upstream_port), timeout=10)
        except OSError:
            self._send(502, b"the viewer is not running\n", "text/plain")
            return
        up.settimeout(None)
        head = [f"{self.command} {self.path} {self.request_version}\r\n"]
        head += [f"{k}: {v}\r\n" for k, v in self.headers.items()]
        head.append("\r\n")
        client = self.connection
        try:
            up.sendall("".join(head).encode("latin-1"))
            t = threading.Thread(target=_pump_reader, args=(self.rfile, up), daemon=True)
            t.start()
            _pump(up, client)
        except OSError:
            pass
        finally:
            for s in (up, client):
                try:
                    s.shutdown(socket.SHUT_RDWR)
                except OSError:
                    pass
            up.close()


def _pump(src: socket.socket, dst: socket.socket) -> None:
    while True:
        data = src.recv(65536)
        if not data:
            return
        dst.sendall(data)


def _pump_reader(src: Any, dst: socket.socket) -> None:
    """Client -> viewer, from the handler's buffered reader (it may hold bytes read past the headers)."""
    try:
        while True:
            data = src.read1(65536)
            if not data:
                break
            dst.sendall(data)
    except (OSError, ValueError):
        pass
    try:
        dst.shutdown(socket.SHUT_WR)
    except OSError:
        pass


class FrontServer(ThreadingHTTPServer):
    """The page's port; `serve_forever` runs on a daemon thread (`start`), `stop` ends it."""

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, host: str, port: int, upstream_port: int, service: PageData) -> None:
        self.address_family = socket.AF_INET6 if ":" in host else socket.AF_INET
        super().__init__((host, port), _Handler)
        self.upstream_port = upstream_port
        self.service = service
        self._page: bytes | None = None
        self._thread: threading.Thread | None = None

    def page(self) -> bytes:
        """The viewer's page with the panel: the panel's script goes last in the body."""
        if self._page is None:
            with urllib.request.urlopen(f"http://127.0.0.1:{self.upstream_port}/index.html", timeout=10) as r:
                html = r.read().decode("utf-8")
            tag = '<script src="/sot/panel.js"></script>\n'
            i = html.rfind("</body>")
            html = html[:i] + tag + html[i:] if i >= 0 else html + tag
            html = html.replace("<title>MuJoCo Web Viewer</title>", "<title>sotshell</title>")
            self._page = html.encode("utf-8")
        return self._page

    def start(self) -> None:
        self._thread = threading.Thread(target=self.serve_forever, kwargs={"poll_interval": 0.2},
                                        name="sotshell-web", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        if self._thread is not None:
            self.shutdown()
            self._thread.join(timeout=5)
            self._thread = None
        self.server_close()
