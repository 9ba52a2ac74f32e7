"""The control loop with the `--web` page open: demos/walk.sot's real-time factor and real-time pacing.

Four configurations, each a fresh interpreter in this process, in this order: without the web view (the
baseline), with the view and no browser connected, with the view streaming its state to a websocket client
(what a browser on another machine costs this one), and with the view and a headless Chromium showing the
page on this same machine (its software rendering competes with the loop for the cores). In each: the walk
of demos/walk.sot in fast mode (the device's real-time factor: simulated time over the ticks' wall time),
then the robot standing in real-time mode (`OpenHRP.realtime true`) for 30 s (--quick: 10 s): the share of
ticks that met their 5 ms deadline. With the view: how many display frames were sent and what each cost
the control thread (posing the model, the markers, handing them over). Targets: real-time factor >= 5 and
>= 99.9 % of ticks on time with the page open.

    python benchmarks/bench_web.py [--json FILE] [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from benchmarks.machine import machine, versions  # noqa: E402

DEMO = ROOT / "demos" / "walk.sot"
TARGET_RTF = 5.0
TARGET_ON_TIME = 0.999


def _walk_parts() -> tuple[str, str]:
    """demos/walk.sot as (the graph: its import, the walk: the rest)."""
    text = DEMO.read_text()
    m = re.search(r"^import walk-graph\.sot$", text, re.M)
    assert m is not None
    return text[: m.end()], text[m.end():]


def one(mode: str, realtime_s: float) -> dict[str, Any]:
    """mode: 'off' (no view), 'view' (the view, no browser), 'stream' (a websocket client reads the view's
    state stream), 'page' (the view and Chromium on it)."""
    from sotshell import Interpreter

    graph, walk = _walk_parts()
    it = Interpreter()
    service = browser = None
    reader: _StateReader | None = None
    out: dict[str, Any] = {"mode": mode}
    try:
        if mode != "off":
            from sotshell.web.service import WebService

            service = WebService(it.pool)
            url = service.start()
        it.execute(graph, str(DEMO))
        dev = it.pool.entities["OpenHRP"]
        if mode == "page":
            from sotshell.web.chromium import Chromium
            from sotshell.web.look import SCENE_READY

            it.execute("OpenHRP.play 1")  # the model goes to the viewer
            browser = Chromium(960, 540, timeout=240)
            browser.goto(url)
            t0 = time.monotonic()
            while not any(SCENE_READY in c for c in browser.console):
                if time.monotonic() - t0 > 300:
                    raise TimeoutError("the page did not show the robot within 300 s")
                browser.pump(0.5)
            out["page_ready_s"] = round(time.monotonic() - t0, 1)
        if mode == "stream":
            it.execute("OpenHRP.play 1")
            reader = _StateReader(service.port)
        frames0 = service.frames if service else 0
        cost0 = service.frame_s if service else 0.0
        ticks0, wall0 = dev.ticks, dev.figures.wall_s
        it.execute(walk, str(DEMO))
        ticks, wall = dev.ticks - ticks0, dev.figures.wall_s - wall0
        out["walk_ticks"] = ticks
        out["walk_realtime_factor"] = round(ticks * dev.dt / wall, 2)
        out["walk_tick_us"] = round(1e6 * wall / ticks, 1)
        if service is not None:
            n = service.frames - frames0
            out["display_frames"] = n
            out["display_hz"] = round(n / wall, 1)
            out["frame_cost_us"] = round(1e6 * (service.frame_s - cost0) / max(n, 1), 1)
            out["view_share_of_tick_time"] = round((service.frame_s - cost0) / wall, 4)
        late0, paced0 = dev.loop.late_ticks, dev.loop.paced_ticks
        n_rt = int(round(realtime_s / dev.dt))
        it.execute(f"OpenHRP.realtime true\nOpenHRP.play {n_rt}")
        late, paced = dev.loop.late_ticks - late0, dev.loop.paced_ticks - paced0
        out["realtime_ticks"] = paced
        out["realtime_late"] = late
        out["realtime_on_time"] = round(1 - late / max(paced, 1), 5)
        out["realtime_worst_late_ms"] = round(1e3 * dev.loop.worst_lateness_s, 2)
        if service is not None:
            out["failed"] = service.status()["failed"]
        if reader is not None:
            out["state_messages"] = reader.messages
            out["state_mb"] = round(reader.bytes / 1e6, 2)
    finally:
        if reader is not None:
            reader.close()
        if browser is not None:
            browser.close()
        if service is not None:
            service.close()
        for e in list(it.pool.entities.values()):
            e.on_destroy()
    return out


class _StateReader:
    """A spectator without a renderer: reads the page's /state websocket (through the front port)."""

    def __init__(self, port: int) -> None:
        import threading

        from websockets.sync.client import connect

        self.messages = 0
        self.bytes = 0
        self._ws = connect(f"ws://127.0.0.1:{port}/state?sid=bench", max_size=None, open_timeout=30).__enter__()
        self._thread = threading.Thread(target=self._read, daemon=True)
        self._thread.start()

    def _read(self) -> None:
        try:
            for msg in self._ws:
                self.messages += 1
                self.bytes += len(msg)
        except Exception:  # noqa: BLE001 - closed
            pass

    def close(self) -> None:
        self._ws.close()
        self._thread.join(timeout=5)


def run(quick: bool = False) -> dict[str, Any]:
    os.environ.setdefault("SOTSHELL_WEB_LIGHT", "1")  # the browser here renders in software
    realtime_s = 10.0 if quick else 30.0
    runs = [one(mode, realtime_s) for mode in ("off", "view", "stream", "page")]
    page = runs[-1]
    return {
        "benchmark": "web",
        "demo": str(DEMO.relative_to(ROOT)),
        "quick": quick,
        "realtime_s": realtime_s,
        "targets": {"realtime_factor": TARGET_RTF, "on_time": TARGET_ON_TIME},
        "meets_rtf": page["walk_realtime_factor"] >= TARGET_RTF,
        "meets_on_time": page["realtime_on_time"] >= TARGET_ON_TIME,
        "runs": runs,
        "machine": machine(),
        "versions": versions("numpy", "pin", "mujoco", "mujoco-studio", "websockets"),
        "chromium": _chromium_version(),
    }


def _chromium_version() -> str:
    import subprocess

    from sotshell.web.chromium import chromium_path

    exe = chromium_path()
    if exe is None:
        return "not installed"
    try:
        return subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def table(res: dict[str, Any]) -> str:
    rows = ["| configuration | walk real-time factor | tick (µs) | display frames (Hz) | cost per frame (µs) | "
            f"real-time {res['realtime_s']:g} s: on time (late) | worst lateness (ms) |",
            "|---|---|---|---|---|---|---|"]
    names = {"off": "no view", "view": "view, no browser", "stream": "view + a client reading its stream",
             "page": "view + Chromium on the page, same machine"}
    for r in res["runs"]:
        frames = f"{r['display_frames']} ({r['display_hz']:g})" if "display_frames" in r else "–"
        cost = f"{r['frame_cost_us']:g}" if "frame_cost_us" in r else "–"
        rows.append(f"| {names[r['mode']]} | {r['walk_realtime_factor']:g} | {r['walk_tick_us']:g} | {frames} | {cost} "
                    f"| {100 * r['realtime_on_time']:.2f} % ({r['realtime_late']} of {r['realtime_ticks']}) "
                    f"| {r['realtime_worst_late_ms']:g} |")
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", help="write the results (with machine and versions) to this file")
    ap.add_argument("--quick", action="store_true", help="10 s of real-time mode instead of 30")
    args = ap.parse_args()
    res = run(args.quick)
    m = res["machine"]
    print(f"{m['date']} on {m['cpu']} ({m['cores']} cores); {res['chromium']}")
    print(table(res))
    print(f"with the page open: real-time factor {'met' if res['meets_rtf'] else 'NOT met'} (>= {TARGET_RTF:g}), "
          f"on time {'met' if res['meets_on_time'] else 'NOT met'} (>= {100 * TARGET_ON_TIME:g} %)")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
        Path(args.json).with_suffix(".txt").write_text(table(res) + "\n")


if __name__ == "__main__":
    main()
