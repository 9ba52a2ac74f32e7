"""Look at a `--web` page in headless Chromium: wait for the robot to be drawn, count the plot's samples,
take a screenshot. The tests use it, and so does the README's picture:

    sotshell demos/walk-web.sot --web --web-port 8700 &
    python -m sotshell.web.look http://127.0.0.1:8700/ docs/images/web-walk.png --after 14
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from .chromium import Chromium

__all__ = ["Look", "look"]

#: What the viewer's client prints once the model is parsed and its scene built.
SCENE_READY = "scene initialized"


@dataclass
class Look:
    png: bytes
    points_before: int  # samples the plot panel had received ...
    points_after: int  # ... and `watch_s` seconds later
    watch_s: float
    console: list[str] = field(default_factory=list)


def look(url: str, width: int = 1280, height: int = 720, timeout: float = 150.0, after: float = 2.0,
         watch_s: float = 2.0) -> Look:
    """Open `url`, wait until the model is on screen (then `after` seconds more), count the panel's samples
    over `watch_s` seconds and take a screenshot."""
    with Chromium(width, height, timeout=timeout) as b:
        b.goto(url)
        end = time.monotonic() + timeout
        while not any(SCENE_READY in c for c in b.console):
            if time.monotonic() > end:
                raise TimeoutError(f"the page did not show the model within {timeout:g} s; its console:\n  "
                                   + "\n  ".join(b.console[-15:]))
            b.pump(0.5)
        b.pump(after)
        count = "window.sotPlots ? window.sotPlots.points : -1"
        before = int(b.evaluate(count))
        t0 = time.monotonic()
        b.pump(watch_s)
        now = int(b.evaluate(count))
        while now <= before and time.monotonic() < end:  # a page starved of CPU answers late
            b.pump(1.0)
            now = int(b.evaluate(count))
        watch_s = time.monotonic() - t0
        png = b.call("Page.captureScreenshot", timeout=timeout, format="png")["data"]
        import base64

        return Look(base64.b64decode(png), before, now, watch_s, list(b.console))


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m sotshell.web.look", description=__doc__.split("\n\n")[0])
    p.add_argument("url")
    p.add_argument("png")
    p.add_argument("--after", type=float, default=2.0, help="seconds to wait once the model is shown")
    p.add_argument("--size", default="1280x720")
    args = p.parse_args(argv)
    w, h = (int(x) for x in args.size.split("x"))
    got = look(args.url, w, h, after=args.after)
    Path(args.png).write_bytes(got.png)
    print(f"{args.png}: {len(got.png)} bytes; plot samples {got.points_before} -> {got.points_after} "
          f"over {got.watch_s:g} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
