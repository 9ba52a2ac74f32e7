"""`sotshell`: run scripts, lines (-c), the interactive prompt (-i or no file), or check syntax (--check).

The program's entry point, above every layer it assembles: it sets the process's BLAS policy
(`sotshell/blas.py`), builds the session (`build_session`: the Session of the command line's choices, the
Interpreter, the CORBA service with the server options), starts the web view, runs the scripts, serves, and
closes the session (`Interpreter.close`).

    sotshell demos/stand.sot --summary out.json
    sotshell --check demos/*.sot
    sotshell plot TRACEDIR -o walk.png
    sotshell sweep demos/walk-push.sot --param force=0:120:20 --param angle=0:315:45 --plot push.png
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path
from typing import Any


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sotshell", description="The Stack of Tasks shell: build a graph of entities "
                                "(features, tasks, the stack, the robot) and drive a simulated humanoid.",
                                epilog="other commands: 'sotshell plot TRACEDIR -o walk.png' plots what a Tracer "
                                "recorded (needs matplotlib: pip install -e '.[plot]'); 'sotshell plot -h' for more.")
    p.add_argument("files", nargs="*", help="scripts to run in order (.sot, or .py: docs/python.md)")
    p.add_argument("-c", dest="lines", action="append", default=[], metavar="LINE",
                   help="run a line (repeatable; after the files)")
    p.add_argument("-i", dest="interactive", action="store_true", help="open the prompt after the files and lines")
    p.add_argument("--check", action="store_true", help="parse and resolve the files (no run); report every error "
                   "(one file alone is a fragment of a session: the entities an earlier script made get a note)")
    p.add_argument("--strict", action="store_true", help="--check: a file alone is a whole session (an entity it "
                   "never creates is an error)")
    p.add_argument("--robot", default=None, help="talos (default), g1, or a path to a robot .toml")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="give the script variable $NAME a value (repeatable)")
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
    p.add_argument("--ros", nargs="?", const="", default=None, metavar="ENDPOINT", help="a ROS 2 node on Zenoh "
                   "(rmw_zenoh) with the run_command service; ENDPOINT: listen there, not loopback (docs/ros.md)")
    corba = p.add_argument_group("CORBA server and remote shell (the paper's II-C; see docs/server.md)")
    corba.add_argument("--serve", action="store_true", help="after the scripts, serve until Ctrl-C or SIGTERM "
                       "(with -i: while the prompt is open)")
    corba.add_argument("--endpoint", metavar="HOST:PORT", help="where to listen (default 127.0.0.1, a free port)")
    corba.add_argument("--ior-file", metavar="FILE", help="write the server's IOR there")
    corba.add_argument("--naming", metavar="URI", help="naming service (corbaloc::HOST:PORT/NameService): the "
                       "server registers as sot; --connect NAME looks NAME up there")
    corba.add_argument("--allow-code", action="store_true", help="let remote clients run, import, load plugins "
                       "and write files (refused otherwise)")
    corba.add_argument("--connect", metavar="URI", help="run the prompt, -c lines and scripts on a remote server")
    corba.add_argument("--timeout", type=float, default=30.0, metavar="S",
                       help="--connect: the longest wait for one answer (default 30 s)")
    return p


def main(argv: list[str] | None = None) -> int:
    """The command line; as the program itself (`argv` None), a process that served over CORBA or still runs
    threads of its own ends with `os._exit` once everything is written (see `_exit_now`). A Ctrl-C that comes
    before a command handles its own (while the libraries load: a second or two) ends it with status 130 and a
    word, not a traceback; this module imports nothing heavy at its top for that reason."""
    _quiet_float_warnings()
    try:
        status = _main(argv)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        status = 130
    if argv is None and _threads_left():
        _exit_now(status)
    return status


def _quiet_float_warnings() -> None:
    """numpy's floating-point RuntimeWarnings ("invalid value encountered in subtract", with a path into sotshell's
    own files) are not shown at the prompt: the graph checks what is not finite itself and says where it comes from
    (a located error naming the signal or the task), so the warning would only add a line of internals to it."""
    import warnings

    warnings.filterwarnings("ignore", category=RuntimeWarning,
                            message=r"(invalid value|overflow|divide by zero|underflow) encountered")


def _threads_left() -> bool:
    """Whether this process made an ORB, or threads other than the main one still run: then the
    interpreter's finalisation could abort it (exit -6). A daemon thread inside C++ (omniORB's workers, MuJoCo,
    Pinocchio) that wakes during finalisation is ended by pthread_exit, whose unwinding through C++ frames
    calls std::terminate; omniORB's static destructors racing its threads do the same."""
    orb = sys.modules.get("sotshell.remote.orb")
    if orb is not None and getattr(orb, "made", False):
        return True
    import threading

    return any(t is not threading.main_thread() and t.is_alive() for t in threading.enumerate())


def _exit_now(status: int) -> None:
    """The session has written its summary, traces and output: what Python's exit does first (join the
    threads that are not daemons, run the exit handlers, the ORB's destruction among them), a flush, then the
    exit without the interpreter's finalisation."""
    import atexit
    import threading

    try:
        shutdown = getattr(threading, "_shutdown", None)
        if shutdown is not None:
            shutdown()
        atexit._run_exitfuncs()
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:  # noqa: BLE001 - a closed pipe: nothing more can be said anyway
                pass
        os._exit(status)


def _main(argv: list[str] | None) -> int:
    from .blas import one_blas_thread
    from .dynamic_graph import runner  # noqa: F401  (registers the `.py` script language: docs/python.md)

    one_blas_thread()
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] == "plot" and not Path("plot").is_file():
        from .shell.plot_command import main as plot_main

        return plot_main(argv[1:])
    if argv and argv[0] == "sweep" and not Path("sweep").is_file():
        from .sweep.cli import main as sweep_main

        return sweep_main(argv[1:])
    if argv and argv[0] == "bench" and not Path("bench").is_file():
        import runpy

        sys.argv = ["benchmarks", *argv[1:]]
        runpy.run_module("benchmarks", run_name="__main__")
        return 0
    args = _parser().parse_args(argv)
    if args.version:
        from . import __version__

        print(f"sotshell {__version__}")
        return 0
    if args.check:
        if not args.files:
            print("sotshell --check: give the files to check", file=sys.stderr)
            return 2
        from .shell.check import check_files

        return check_files(args.files, strict=args.strict)
    if args.connect:
        return connect_session(args)
    return run_session(args)


def connect_session(args: argparse.Namespace) -> int:
    """--connect: the same prompt, lines and scripts, run by a remote server."""
    from .remote.shell import main as remote_main

    out, err = _consoles()
    return remote_main(args.connect, args.files, args.lines, args.interactive, args.timeout, args.naming, out, err)


def build_session(args: argparse.Namespace, variables: dict[str, str], sink: Any) -> Any:
    """The session of the command line: its choices in a Session, the Interpreter that runs it, and the CORBA
    service (`--serve`, a script's `ServerCommand`) with the server options."""
    from .graph.session import Session
    from .remote.serve import options
    from .remote.service import corba_service
    from .shell.interpreter import Interpreter
    from .shell.progress import tick_progress

    session = Session(viewer=args.viewer, realtime=args.realtime, record=args.record)
    if sys.stdout.isatty():
        session.progress = tick_progress
    it = Interpreter(robot=args.robot, sink=sink, session=session, variables=variables)
    corba_service(it.session).options.update(options(args))  # read by `ServerCommand.start` too
    return it


def _consoles() -> tuple[Any, Any]:
    """The command line's stdout and stderr consoles: text printed as written (no highlighting, no emoji codes:
    `echo a :warning: b` and a located error's line stay what the user typed), long lines not cut."""
    from rich.console import Console

    return (Console(highlight=False, soft_wrap=True, emoji=False),
            Console(stderr=True, highlight=False, soft_wrap=True, emoji=False))


def run_session(args: argparse.Namespace) -> int:
    from .errors import ExitRequest, SotError
    from .shell.summary import run_summary

    out, err = _consoles()
    problem = _robot_problem(args.robot)
    if problem is not None:  # said at start, not at the first script line that needs the robot
        err.print(f"sotshell: error: --robot {args.robot}: {problem}", style="bold red", markup=False)
        return 2
    variables: dict[str, str] = {}
    for p in args.param:
        name, eq, value = p.partition("=")
        if not eq or not name.strip():
            err.print(f"sotshell: error: --param '{p}': expected NAME=VALUE", style="bold red", markup=False)
            return 2
        variables[name.strip()] = value
    it = build_session(args, variables, lambda text: out.print(text, markup=False))
    start = time.perf_counter()
    status = 0
    web = None
    try:
        if args.web:
            from .web.session import start_web

            web = start_web(it, args.web_host, args.web_port, out, err)
            if web is None:
                return 1
        if args.ros is not None:  # the ROS 2 node and its run_command service (remote/ros_command.py)
            from .remote.ros_command import cli_start

            if not cli_start(it, args.ros, args.allow_code, out, err):
                return 1
        from .shell.registry import script_language

        for f in args.files:
            try:
                language = script_language(f)  # (a `.py` script: the Python face, docs/python.md)
                if language is not None:
                    language.run(it, f, variables)
                else:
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
        if status == 0 and args.serve:
            status = _serve(it, args, out, err)
        elif args.interactive or (not args.files and not args.lines):
            from .shell.prompt import interact

            if not interact(it, out, err):  # lines piped in, some of which failed
                status = status or 1
        elif web is not None:
            from .web.session import serve_until_stopped

            serve_until_stopped(web, out)
    except ExitRequest as e:  # `exit` / `quit` in a script, a -c line or at the prompt
        status = status or e.status
    except KeyboardInterrupt:
        err.print("interrupted", style="yellow")
        status = 130
    finally:
        def warn(text: str) -> None:
            err.print(f"warning: {text}", style="yellow", markup=False)

        it.finish(warn)
        if args.summary:
            try:
                data = run_summary(it, time.perf_counter() - start)
                Path(args.summary).write_text(json.dumps(data, indent=2, default=_jsonable) + "\n")
            except OSError as e:
                err.print(f"error: cannot write the summary '{args.summary}': {e.strerror}", style="bold red")
                status = status or 1
        if args.record:
            problem = _record_problem(it, args.record)
            if problem is not None:
                err.print(f"error: --record {args.record}: {problem}", style="bold red", markup=False)
                status = status or 1
        it.close(warn)
        if web is not None:
            web.close()
        if args.serve or args.endpoint or args.naming:  # the ORB of a session that served ends with it
            orb = sys.modules.get("sotshell.remote.orb")
            if orb is not None:
                orb.shutdown()
    return status


def _serve(it: Any, args: argparse.Namespace, out: Any, err: Any) -> int:
    """--serve: start the server (or keep the one a script started), then wait or give the prompt."""
    from .remote import serve

    stop = serve.catch_sigterm(args.interactive)
    try:
        serve.start(it, lambda text: out.print(text, markup=False))
    except Exception as e:  # noqa: BLE001 - no port, a bad address, omniORB missing: said, not a traceback
        err.print(f"error: cannot serve: {e}", style="bold red", markup=False)
        return 1
    sys.stdout.flush()
    if args.interactive:
        from .shell.prompt import interact

        interact(it, out, err)
    else:
        serve.wait_until_stopped(stop)
    return 0


def _robot_problem(robot: str | None) -> str | None:
    """Why `--robot` names no robot (its description cannot be read), or None."""
    if robot is None:
        return None
    from .robots.description import load_description, robots_dir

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
