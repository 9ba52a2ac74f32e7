"""The README's picture of the `--web` page: headless Chromium on demos/walk-web.sot, in the middle of the walk.

    python docs/make_web_screenshot.py [docs/images/web-walk.png] [--at 9.0]

The graph is built and the page opened first (loading the viewer and the robot's model takes a while in a
software-rendering browser), then the walk runs up to `--at` seconds and holds there while the page, which
a software renderer draws slowly, catches up; it is captured, and the walk goes on to its end.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

DEMO = ROOT / "demos" / "walk-web.sot"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("png", nargs="?", default=str(ROOT / "docs" / "images" / "web-walk.png"))
    ap.add_argument("--at", type=float, default=9.0, help="seconds of simulated time into the script")
    ap.add_argument("--size", default="1280x720")
    args = ap.parse_args()

    from sotshell import Interpreter
    from sotshell.web.chromium import Chromium
    from sotshell.web.look import SCENE_READY
    from sotshell.web.service import WebService

    text = DEMO.read_text()
    cut = text.index("OpenHRP.play 100")
    it = Interpreter()
    service = WebService(it.pool)
    url = service.start()
    it.execute(text[:cut], str(DEMO))
    it.execute("OpenHRP.play 1")
    w, h = (int(x) for x in args.size.split("x"))
    try:
        with Chromium(w, h, timeout=300) as b:
            b.goto(url)
            end = time.monotonic() + 300
            while not any(SCENE_READY in c for c in b.console):
                if time.monotonic() > end:
                    raise TimeoutError("the page did not show the robot")
                b.pump(0.5)
            b.pump(3.0)
            rest = text[cut:].splitlines()
            last = max(i for i, ln in enumerate(rest) if ln.startswith("OpenHRP.play"))
            it.execute("\n".join(rest[:last]), str(DEMO))  # up to the walk's long play
            hold = int(round(args.at / 0.005)) - it.pool.time
            it.execute(f"OpenHRP.play {hold}")
            t = it.pool.time * 0.005
            b.wait_for(f"window.sotPlots && window.sotPlots.time >= {t - 0.001}", timeout=300)
            b.pump(8.0)  # the viewer's last frames
            shot = b.screenshot(args.png)
            total = int(rest[last].split()[1])
            it.execute(f"OpenHRP.play {total - hold}")
        print(f"{args.png}: {len(shot)} bytes, at t = {t:.2f} s")
    finally:
        service.close()
        for e in list(it.pool.entities.values()):
            e.on_destroy()
    return 0


if __name__ == "__main__":
    sys.exit(main())
