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
    p.add_argument("--check", action="store_true", help="parse and resolve the files (no run); report every error")
    p.add_argument("--robot", default=None, help="talos (default), g1, or a path to a robot .toml")
    p.add_argument("--viewer", action="store_true", help="open MuJoCo's interactive viewer (needs a display)")
    p.add_argument("--realtime", action="store_true", help="pace the control loop to the wall clock")
    p.add_argument("--summary", metavar="FILE.json", help="write a run summary at exit")
    p.add_argument("--record", metavar="FILE.mp4|.gif", help="record a video of the simulated robot")
    p.add_argument("--version", action="store_true", help="print the version and exit")
    return p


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
        from .check import check_files

        return check_files(args.files)
    return run_session(args)


def run_session(args: argparse.Namespace) -> int:
    from rich.console import Console

    from ..errors import SotError
    from ..graph.session import Session
    from .interpreter import Interpreter
    from .progress import tick_progress
    from .summary import run_summary

    out = Console(highlight=False, soft_wrap=True)
    err = Console(stderr=True, highlight=False, soft_wrap=True)
    session = Session(viewer=args.viewer, realtime=args.realtime, record=args.record)
    if sys.stdout.isatty():
        session.progress = tick_progress
    it = Interpreter(robot=args.robot, sink=lambda text: out.print(text, markup=False), session=session)
    start = time.perf_counter()
    status = 0
    try:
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
                data = run_summary(it, time.perf_counter() - start)
                Path(args.summary).write_text(json.dumps(data, indent=2, default=_jsonable) + "\n")
            except OSError as e:
                err.print(f"error: cannot write the summary '{args.summary}': {e.strerror}", style="bold red")
                status = status or 1
        for e in list(it.pool.entities.values()):
            try:
                e.on_destroy()
            except Exception as exc:  # closing must not hide the run's own result
                err.print(f"warning: closing {e.name}: {exc}", style="yellow")
        try:
            it.session.close()
        except Exception as exc:
            err.print(f"warning: closing the session's services: {exc}", style="yellow")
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
