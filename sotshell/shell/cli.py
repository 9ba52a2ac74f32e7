"""`sotshell`: run scripts, lines (-c), the interactive prompt (-i or no file), or check syntax (--check).

    sotshell demos/stand.sot --summary out.json
    sotshell --check demos/*.sot
    sotshell plot TRACEDIR -o walk.png
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sotshell", description="The Stack of Tasks shell: build a graph of entities "
                                "(features, tasks, the stack, the robot) and drive a simulated humanoid.")
    p.add_argument("files", nargs="*", help="scripts to run in order (.sot)")
    p.add_argument("-c", dest="lines", action="append", default=[], metavar="LINE",
                   help="run a line (repeatable; after the files)")
    p.add_argument("-i", dest="interactive", action="store_true", help="open the prompt after the files and lines")
    p.add_argument("--check", action="store_true", help="parse the files without running them; report every error")
    p.add_argument("--robot", default=None, help="talos (default), g1, or a path to a robot .toml")
    p.add_argument("--viewer", action="store_true", help="open MuJoCo's interactive viewer (needs a display)")
    p.add_argument("--realtime", action="store_true", help="pace the control loop to the wall clock")
    p.add_argument("--summary", metavar="FILE.json", help="write a run summary at exit")
    p.add_argument("--record", metavar="FILE.mp4|.gif", help="record a video of the simulated robot")
    p.add_argument("--web", action="store_true",
                   help="show the robot, the tasks' markers and live plots (WebPlot) in a browser; after the "
                        "scripts, keep serving until Ctrl-C")
    p.add_argument("--web-port", type=int, default=0, metavar="N", help="the page's port (default: a free one)")
    p.add_argument("--web-host", default="127.0.0.1", metavar="ADDR",
                   help="the page's address (default 127.0.0.1; another one lets anyone who reaches it watch)")
    p.add_argument("--version", action="store_true", help="print the version and exit")
    return p


def check_files(files: list[str]) -> int:
    """Parse only (no entity library, no Pinocchio): print every syntax error; 1 if any."""
    from ..language.parser import parse_script

    status = 0
    for f in files:
        try:
            text = Path(f).read_text()
        except OSError as e:
            print(f"{f}: error: cannot read: {e.strerror}", file=sys.stderr)
            status = 1
            continue
        script = parse_script(text, f)
        for err in script.errors:
            print(err.format(), file=sys.stderr)
        if script.errors:
            status = 1
    return status


def _summary(it: Any, wall: float) -> dict[str, Any]:
    """What the run did: the devices' own figures, and each task's final error norm."""
    import numpy as np

    from ..errors import SotError

    data: dict[str, Any] = {"robot": it.pool.settings.get("robot"), "ticks": it.pool.time, "wall_time_s": wall}
    for e in it.pool.entities.values():
        fn = getattr(e, "summary", None)
        if callable(fn):
            data.update(fn())
    tasks: dict[str, float | None] = {}
    for e in it.pool.entities.values():
        for t in getattr(e, "stack_tasks", lambda: [])():
            try:
                err = it.value(f"{t.name}.error")
                tasks[t.name] = float(np.linalg.norm(err))
            except SotError:
                tasks[t.name] = None
    data["tasks"] = tasks
    return data


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "plot" and not Path("plot").is_file():
        from .plot_command import main as plot_main

        return plot_main(argv[1:])
    if argv and argv[0] == "bench" and not Path("bench").is_file():
        import runpy

        sys.argv = ["benchmarks", *argv[1:]]
        runpy.run_module("benchmarks", run_name="__main__")
        return 0
    args = _parser().parse_args(argv)
    if args.version:
        from .. import __version__

        print(f"sotshell {__version__}")
        return 0
    if args.check:
        if not args.files:
            print("sotshell --check: give the files to check", file=sys.stderr)
            return 2
        return check_files(args.files)
    return run_session(args)


def run_session(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..errors import SotError
    from .interpreter import Interpreter

    out = Console(highlight=False, soft_wrap=True)
    err = Console(stderr=True, highlight=False, soft_wrap=True)
    settings = {"viewer": args.viewer, "realtime": args.realtime, "record": args.record,
                "progress": sys.stdout.isatty()}
    it = Interpreter(robot=args.robot, sink=lambda text: out.print(text, markup=False), settings=settings)
    start = time.perf_counter()
    status = 0
    web = None
    try:
        if args.web:
            from ..web.session import start_web

            web = start_web(it, args.web_host, args.web_port, out, err)
            if web is None:
                return 1
        for f in args.files:
            try:
                it.run_file(f)
            except SotError as e:
                err.print(e.format(), style="bold red", markup=False)
                status = 1
                break
        if status == 0:
            for i, line in enumerate(args.lines, 1):
                try:
                    it.execute(line, f"<-c {i}>")
                except SotError as e:
                    err.print(e.format(), style="bold red", markup=False)
                    status = 1
                    break
        if args.interactive or (not args.files and not args.lines):
            from .prompt import interact

            interact(it, out, err)
        elif web is not None:
            from ..web.session import serve_until_stopped

            serve_until_stopped(web, out)
    except KeyboardInterrupt:
        err.print("interrupted", style="yellow")
        status = 130
    finally:
        for e in list(it.pool.entities.values()):
            try:
                e.finish()
            except Exception as exc:  # the run's own result must not be hidden by a failure to close
                err.print(f"warning: finishing {e.name}: {exc}", style="yellow")
        if args.summary:
            try:
                data = _summary(it, time.perf_counter() - start)
                Path(args.summary).write_text(json.dumps(data, indent=2, default=_jsonable) + "\n")
            except OSError as e:
                err.print(f"error: cannot write the summary '{args.summary}': {e.strerror}", style="bold red")
                status = status or 1
        for e in list(it.pool.entities.values()):
            try:
                e.on_destroy()
            except Exception as exc:  # closing must not hide the run's own result
                err.print(f"warning: closing {e.name}: {exc}", style="yellow")
        if web is not None:
            web.close()
    return status


def _jsonable(x: Any) -> Any:
    import numpy as np

    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return str(x)


if __name__ == "__main__":
    sys.exit(main())
