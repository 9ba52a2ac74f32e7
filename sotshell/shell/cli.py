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
                                "(features, tasks, the stack, the robot) and drive a simulated humanoid.",
                                epilog="other commands: 'sotshell plot TRACEDIR -o walk.png' plots what a Tracer "
                                "recorded (needs matplotlib: pip install -e '.[plot]'); 'sotshell plot -h' for more.")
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
    p.add_argument("--version", action="store_true", help="print the version and exit")
    return p


def check_files(files: list[str]) -> int:
    """Parse only (no entity library, no Pinocchio): print every syntax error; 1 if any."""
    from ..errors import SotError
    from ..language.parser import check_script, read_source

    status = 0
    checked = lines = errors = 0
    for f in files:
        try:
            text = read_source(f)
        except OSError as e:
            print(f"{f}: error: cannot read: {e.strerror}", file=sys.stderr)
            status = 1
            continue
        except SotError as e:
            print(e.format(), file=sys.stderr)
            status = 1
            continue
        n, found = check_script(text, f)
        del text
        for err in found:
            print(err.format(), file=sys.stderr)
        checked += 1
        lines += n
        errors += len(found)
        if found:
            status = 1
    files_word = f"{checked} file{'s' if checked != 1 else ''}"
    if status == 0:
        print(f"checked {files_word}, {lines} lines: no error")
    else:
        print(f"checked {files_word}, {lines} lines: {errors} error{'s' if errors != 1 else ''}", file=sys.stderr)
    return status


def _summary(it: Any, wall: float) -> dict[str, Any]:
    """What the run did: the devices' own figures, and each task's final error norm."""
    import numpy as np

    from ..errors import SotError

    data: dict[str, Any] = {"robot": it.pool.settings.get("robot"), "ticks": it.pool.time,
                            "session_wall_time_s": wall}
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

    from ..errors import ExitRequest, SotError
    from .interpreter import Interpreter

    out = Console(highlight=False, soft_wrap=True)
    err = Console(stderr=True, highlight=False, soft_wrap=True)
    problem = _robot_problem(args.robot)
    if problem is not None:  # said at start, not at the first script line that needs the robot
        err.print(f"sotshell: error: --robot {args.robot}: {problem}", style="bold red", markup=False)
        return 2
    settings = {"viewer": args.viewer, "realtime": args.realtime, "record": args.record,
                "progress": sys.stdout.isatty()}
    it = Interpreter(robot=args.robot, sink=lambda text: out.print(text, markup=False), settings=settings)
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

            if not interact(it, out, err):  # lines piped in, some of which failed
                status = status or 1
    except ExitRequest as e:  # `exit` / `quit` in a script, a -c line or at the prompt
        status = status or e.status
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
        if args.record:
            problem = _record_problem(it, args.record)
            if problem is not None:
                err.print(f"error: --record {args.record}: {problem}", style="bold red", markup=False)
                status = status or 1
        for e in list(it.pool.entities.values()):
            try:
                e.on_destroy()
            except Exception as exc:  # closing must not hide the run's own result
                err.print(f"warning: closing {e.name}: {exc}", style="yellow")
    return status


def _robot_problem(robot: str | None) -> str | None:
    """Why `--robot` names no robot (its description cannot be read), or None."""
    if robot is None:
        return None
    from ..robot.description import load_description, robots_dir

    try:
        load_description(robot)
    except (ValueError, OSError) as e:
        known = sorted(p.stem for p in robots_dir().glob("*.toml"))
        return f"{e} (known robots: {', '.join(known)}, or the path of a robot .toml)"
    return None


def _record_problem(it: Any, path: str) -> str | None:
    """Why `--record PATH` left no video (a failed start or render, no simulated robot), or None."""
    for e in it.pool.entities.values():
        problem = getattr(e, "record_problem", None)
        if problem:
            return problem
    p = Path(path)
    if not p.is_file() or p.stat().st_size == 0:
        return "no video was written (only a simulated robot, `new Device NAME`, is recorded)"
    return None


def _jsonable(x: Any) -> Any:
    import numpy as np

    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return str(x)


if __name__ == "__main__":
    sys.exit(main())
