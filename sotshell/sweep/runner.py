"""One run of a sweep, as a Dask worker executes it: a fresh `Interpreter` in the worker's process.

Why in-process: the robot models (Pinocchio's, and MuJoCo's compiled one: robots/sim/model_cache.py) are
kept per process, so only the first run of a worker pays for loading them; a fresh Interpreter and a fresh
simulation per run keep runs isolated from each other. Runs of one worker process take turns (a lock), so a
worker with several threads never shares the cached models between two runs at once. Nothing a script does
escapes as an exception: a fall, an error, a time limit are the run's result.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path
from typing import Any

# statuses of a run, as rows, tables and pictures name them
OK, FELL, FAILED, TIMED_OUT = "ok", "fell", "failed", "timed out"

_ONE_AT_A_TIME = threading.Lock()


def run_one(script: str, variables: dict[str, str], robot: str | None = None, lines: tuple[str, ...] = (),
            timeout: float | None = None) -> dict[str, Any]:
    """Run `script` (then `lines`) with the script variables `variables`; return {status, error, wall_s,
    summary} where summary is what `sotshell --summary` writes."""
    with _ONE_AT_A_TIME:
        return _run(script, variables, robot, lines, timeout)


def _run(script: str, variables: dict[str, str], robot: str | None, lines: tuple[str, ...],
         timeout: float | None) -> dict[str, Any]:
    from ..blas import one_blas_thread
    from ..errors import SotError, TimeLimit
    from ..graph.session import Session
    from ..shell.summary import run_summary
    from ..shell.interpreter import Interpreter

    one_blas_thread()  # (a worker process is an entry point: the command line's BLAS policy)
    start = time.perf_counter()
    session = Session(deadline=start + timeout if timeout is not None else None)
    status, error = OK, None
    it = None
    summary: dict[str, Any] = {}
    try:
        it = Interpreter(robot=robot, sink=None, session=session, variables=variables)
        it.run_file(Path(script))
        for i, line in enumerate(lines, 1):
            it.execute(line, f"<-c {i}>")
    except TimeLimit as e:
        status, error = TIMED_OUT, e.format()
    except SotError as e:
        status, error = FAILED, e.format()
    except Exception as e:  # noqa: BLE001 - a broken run is a result, the sweep goes on
        status, error = FAILED, f"internal error: {type(e).__name__}: {e}"
    finally:
        if it is not None:
            it.finish()
            try:
                summary = run_summary(it, time.perf_counter() - start)
            except Exception as e:  # noqa: BLE001
                summary = {}
                error = error or f"summary: {type(e).__name__}: {e}"
            it.close()  # the entities' threads and simulators, the session's services: as the command line
    if summary.get("fell") and status != TIMED_OUT:
        status = FELL  # a fall stops `play` with an error: it is the run's outcome, not a failure
    if timeout is not None and status == OK and time.perf_counter() - start > timeout:
        status = TIMED_OUT
    return {"status": status, "error": error, "wall_s": time.perf_counter() - start, "summary": summary}
