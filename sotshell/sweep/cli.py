"""`sotshell sweep`: run a script many times over a grid or a random sample of its variables, on Dask.

    sotshell sweep demos/walk-push.sot --param force=0:120:20 --param angle=0:315:45 --param robot=talos,g1 \\
        -o push.json --plot push.png

Each run is a fresh interpreter in a Dask worker; its row holds the parameters and its `--summary` figures.
Status 0 when the sweep ran (falls and failed runs are results), 1 if it could not run, 130 on Ctrl-C (the rows
done so far are still written).
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path
from typing import Any

from .engine import Engine, EngineError, Run
from .output import counts, make_row, table, write_rows
from .params import ROBOT, ParamError, combinations, parse_params


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="sotshell sweep", description="Run a script over a grid or a random sample of "
                                "its $variables on Dask; one row per run (the parameters and the --summary figures).")
    p.add_argument("script", help="the .sot script; its $name words are the parameters")
    p.add_argument("--param", action="append", default=[], metavar="NAME=A:B:STEP|NAME=V1,V2",
                   help="a swept variable: a range (A to B inclusive) or a list; 'robot' picks the robot")
    p.add_argument("-c", dest="lines", action="append", default=[], metavar="LINE",
                   help="a line run after the script, in every run ($name works there too)")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="N random combinations instead of the grid (a range drawn uniformly between its bounds, "
                        "whole numbers for a range of whole numbers; a list value picked at random)")
    p.add_argument("--seed", type=int, default=None, help="the random sample's seed")
    p.add_argument("--robot", default=None, help="the robot when no 'robot' parameter is swept (default talos)")
    p.add_argument("--scheduler", default=None, metavar="tcp://HOST:8786",
                   help="a running Dask scheduler (default: a local cluster on this machine's cores)")
    p.add_argument("--workers", type=int, default=None, metavar="N", help="workers of the local cluster")
    p.add_argument("--timeout", type=float, default=None, metavar="S",
                   help="wall-clock seconds a run may take (then it is recorded as timed out)")
    p.add_argument("-o", "--output", default=None, metavar="ROWS.json|.csv", help="write the rows")
    p.add_argument("--plot", default=None, metavar="MAP.png", help="draw a polar map (a direction parameter) or a "
                   "heat map")
    p.add_argument("--metric", default=None, help="the figure the heat map shows (a row column, e.g. "
                   "walk.max_foot_slip_m; default: survived)")
    p.add_argument("--title", default=None, help="the picture's title")
    p.add_argument("-q", "--quiet", action="store_true", help="no table at the end")
    return p


def build_runs(args: argparse.Namespace) -> tuple[list[Run], list[str]]:
    """The runs the arguments ask for, and the parameter names."""
    params = parse_params(args.param)
    script = Path(args.script)
    if not script.is_file():
        raise ParamError(f"script '{args.script}' does not exist")
    if args.timeout is not None and not args.timeout > 0:
        raise ParamError(f"--timeout must be a positive number of seconds, got {args.timeout}")
    runs = []
    for variables in combinations(params, args.samples, args.seed):
        robot = variables.get(ROBOT, args.robot)
        if robot is not None:
            variables = {**variables, ROBOT: robot}
        runs.append(Run(str(script.resolve()), variables, robot, tuple(args.lines), args.timeout))
    names = [p.name for p in params]
    return runs, names


def main(argv: list[str]) -> int:
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    args = _parser().parse_args(argv)
    err = Console(stderr=True, highlight=False, soft_wrap=True, emoji=False)
    out = Console(highlight=False, soft_wrap=True, emoji=False)
    try:
        runs, names = build_runs(args)
    except ParamError as e:
        err.print(f"sotshell sweep: error: {e}", style="bold red", markup=False)
        return 2
    if args.workers is not None and args.workers < 1:
        err.print("sotshell sweep: error: --workers must be at least 1", style="bold red")
        return 2
    rows: list[dict[str, Any]] = []
    status = 0
    start = time.perf_counter()
    engine = Engine(args.scheduler, args.workers)
    n_workers = 0
    try:
        with engine:
            n_workers = engine.n_workers
            progress = Progress(TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("{task.description}"), TimeElapsedColumn(), console=err,
                                transient=False, disable=not err.is_terminal)
            with progress:
                task = progress.add_task("", total=len(runs))
                try:
                    for i, result in engine.map(runs):
                        rows.append(make_row(i, runs[i].variables, runs[i].robot, result))
                        c = counts(rows)
                        progress.update(task, advance=1, description=" ".join(f"{k} {v}" for k, v in c.items()))
                except KeyboardInterrupt:
                    engine.cancel()
                    status = 130
    except EngineError as e:
        err.print(f"sotshell sweep: error: {e}", style="bold red", markup=False)
        return 1
    except KeyboardInterrupt:
        status = 130
    wall = time.perf_counter() - start
    rows.sort(key=lambda r: r["run"])
    if status == 130:
        err.print(f"interrupted: {len(rows)} of {len(runs)} runs done", style="yellow")
    if not args.quiet and rows:
        out.print(table(rows, names))
    sim = sum(float(r.get("sim_time_s") or 0.0) for r in rows)
    c = counts(rows)
    out.print(f"{len(rows)} runs on {n_workers} worker{'s' if n_workers != 1 else ''} in {wall:.1f} s "
              f"({', '.join(f'{v} {k}' for k, v in c.items())}); {sim:.1f} s simulated, "
              f"{sim / wall if wall > 0 else 0.0:.2f} simulated s per wall s")
    meta = {"script": args.script, "params": args.param, "samples": args.samples, "seed": args.seed,
            "lines": args.lines, "timeout_s": args.timeout, "scheduler": args.scheduler or "local",
            "workers": n_workers, "runs": len(runs), "done": len(rows), "wall_s": wall, "sim_s": sim,
            "interrupted": status == 130, "machine": platform.node(), "python": platform.python_version()}
    if args.output:
        try:
            write_rows(args.output, rows, meta)
            out.print(f"wrote {args.output}")
        except OSError as e:
            err.print(f"sotshell sweep: error: cannot write '{args.output}': {e.strerror}", style="bold red")
            status = status or 1
    if args.plot and rows:
        from .plot import plot_sweep

        try:
            what = plot_sweep(rows, names, args.plot, args.metric, args.title)
            out.print(f"wrote {args.plot}: {what}")
        except (ValueError, OSError) as e:
            err.print(f"sotshell sweep: error: --plot: {e}", style="bold red", markup=False)
            status = status or 1
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
