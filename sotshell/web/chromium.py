"""A headless Chromium driven over the DevTools protocol: load a page, read its state, take a screenshot.

The tests and the README's picture look at the `--web` page in a real browser with this (Debian's
`chromium`, `apt-get install chromium`). The browser listens for DevTools on loopback only, runs with a
fresh profile that is removed afterwards, and is stopped on `close()` (or leaving the `with` block).
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path
from typing import Any

__all__ = ["Chromium", "chromium_path", "ChromiumError"]

#: The flags every run uses: no sandbox (root in CI), no GPU, nothing fetched from the network.
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-unsafe-swiftshader", "--use-angle=swiftshader", "--mute-audio")


class ChromiumError(RuntimeError):
    """The browser could not be started or did not answer."""


def chromium_path() -> str | None:
    """The Chromium executable ($SOTSHELL_CHROMIUM, else chromium / chromium-browser on PATH), or None."""
    env = os.environ.get("SOTSHELL_CHROMIUM")
    if env:
        return env if Path(env).is_file() else None
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


class Chromium:
    """One headless browser with one page, driven over the DevTools protocol (a websocket on loopback)."""

    def __init__(self, width: int = 1280, height: int = 720, timeout: float = 30.0) -> None:
        from websockets.sync.client import connect

        exe = chromium_path()
        if exe is None:
            raise ChromiumError("Chromium is not installed (apt-get install chromium, or set SOTSHELL_CHROMIUM)")
        self._profile = tempfile.mkdtemp(prefix="sotshell-chromium-")
        self._proc = subprocess.Popen(
            [exe, *FLAGS, f"--user-data-dir={self._profile}", "--remote-debugging-address=127.0.0.1",
             "--remote-debugging-port=0", f"--window-size={width},{height}", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        self._id = 0
        self._stack = contextlib.ExitStack()
        self.console: list[str] = []
        try:
            port = self._devtools_port(timeout)
            pages = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=5).read())
            page = next(p for p in pages if p.get("type") == "page")
            self._ws = self._stack.enter_context(
                connect(page["webSocketDebuggerUrl"], max_size=None, open_timeout=timeout))
            self.call("Page.enable")
            self.call("Runtime.enable")
            self.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                      mobile=False)
        except Exception:
            self.close()
            raise

    def _devtools_port(self, timeout: float) -> int:
        """Chromium prints `DevTools listening on ws://127.0.0.1:PORT/...` on stderr once it is up."""
        assert self._proc.stderr is not None
        end = time.monotonic() + timeout
        seen = []
        while time.monotonic() < end:
            line = self._proc.stderr.readline()
            if not line:
                if self._proc.poll() is not None:
                    break
                continue
            seen.append(line)
            m = re.search(r"DevTools listening on ws://[^:]+:(\d+)/", line)
            if m:
                # keep draining stderr so that the browser never blocks on a full pipe
                import threading

                threading.Thread(target=self._drain, daemon=True).start()
                return int(m.group(1))
        raise ChromiumError("Chromium did not start: " + "".join(seen[-5:]).strip())

    def _drain(self) -> None:
        stream = self._proc.stderr
        try:
            while stream is not None and stream.readline():
                pass
        except (OSError, ValueError):
            pass

    def call(self, method: str, timeout: float = 120.0, **params: Any) -> dict[str, Any]:
        """Send one DevTools command and wait for its answer (events meanwhile are skipped)."""
        self._id += 1
        my_id = self._id
        self._ws.send(json.dumps({"id": my_id, "method": method, "params": params}))
        end = time.monotonic() + timeout
        while True:
            left = end - time.monotonic()
            if left <= 0:
                raise ChromiumError(f"{method}: no answer within {timeout:g} s")
            try:
                msg = json.loads(self._ws.recv(timeout=left))
            except TimeoutError:
                continue
            if "method" in msg:
                self._event(msg)
            if msg.get("id") == my_id:
                if "error" in msg:
                    raise ChromiumError(f"{method}: {msg['error'].get('message')}")
                return msg.get("result", {})

    def _event(self, msg: dict[str, Any]) -> None:
        """Keep what the page printed (console, uncaught errors): `console` shows it when a check fails."""
        p = msg.get("params", {})
        if msg["method"] == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            self.console.append(f"{p.get('type')}: {text}")
        elif msg["method"] == "Runtime.exceptionThrown":
            self.console.append("exception: " + str(p.get("exceptionDetails", {}).get("text")))
        del self.console[:-200]

    def pump(self, seconds: float) -> None:
        """Wait, reading the page's events meanwhile."""
        end = time.monotonic() + seconds
        while (left := end - time.monotonic()) > 0:
            try:
                msg = json.loads(self._ws.recv(timeout=left))
            except TimeoutError:
                return
            if "method" in msg:
                self._event(msg)

    def goto(self, url: str) -> None:
        self.call("Page.navigate", url=url)

    def evaluate(self, expression: str) -> Any:
        """The value of a JavaScript expression in the page (JSON-able values only)."""
        res = self.call("Runtime.evaluate", expression=expression, returnByValue=True, awaitPromise=True)
        if "exceptionDetails" in res:
            raise ChromiumError(f"{expression}: {res['exceptionDetails'].get('text')}")
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str, timeout: float = 60.0, poll: float = 0.25) -> Any:
        """Wait until a JavaScript expression is truthy; its value."""
        end = time.monotonic() + timeout
        value = None
        while time.monotonic() < end:
            try:
                value = self.evaluate(expression)
            except ChromiumError:
                value = None
            if value:
                return value
            time.sleep(poll)
        raise ChromiumError(f"timed out after {timeout:g} s waiting for {expression} (last value {value!r})")

    def screenshot(self, path: str | Path | None = None) -> bytes:
        """A PNG of the page as shown; written to `path` when given."""
        png = base64.b64decode(self.call("Page.captureScreenshot", format="png")["data"])
        if path is not None:
            Path(path).write_bytes(png)
        return png

    def close(self) -> None:
        try:
            self._stack.close()
        except Exception:  # noqa: BLE001 - the browser may be gone already
            pass
        if self._proc.poll() is None:
            self._proc.terminate()
            try:
                self._proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self._proc.kill()
                self._proc.wait(timeout=10)
        shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> Chromium:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
