"""The runs of a sweep on Dask's distributed scheduler: an embedded LocalCluster, or a running cluster.

    with Engine(workers=2) as engine:                  # or Engine(scheduler="tcp://host:8786")
        for index, result in engine.map(runs):          # as they complete
            ...

Why Dask: the same sweep runs on this machine's cores or on a cluster of many machines (`dask scheduler` and
`dask worker tcp://host:8786` on each, with sotshell installed and the scripts at the same path). A local
cluster has one single-threaded worker process per core and listens on loopback only.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from .runner import run_one


CLOSE_TIMEOUT_S = 10.0
"""How long closing the client and the local cluster may wait (a worker still in a run is then killed), so that
a Ctrl-C never leaves the sweep waiting on a run it dropped."""


class EngineError(RuntimeError):
    """Dask is missing, or the scheduler cannot be reached (the message says what to do)."""


@dataclass(frozen=True)
class Run:
    """What one run needs: the script, its variables, the robot, lines to append, the time limit."""

    script: str
    variables: dict[str, str]
    robot: str | None = None
    lines: tuple[str, ...] = ()
    timeout: float | None = None


def _distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise EngineError("sotshell sweep runs on Dask: pip install -e '.[sweep]' (dask, distributed)") from None
    return distributed


def _after_ctrl_c() -> None:
    """A Ctrl-C tears the local cluster down half-started or mid-run: a nanny whose worker process was still
    starting fails its start task ("Nanny failed to start") with nobody left to await it, and asyncio reports each
    such task as it is collected at exit ("Task exception was never retrieved", with a traceback; seen once in six
    CI runs of the interrupted start). The sweep has said it was interrupted: those reports are dropped."""
    logging.getLogger("asyncio").setLevel(logging.CRITICAL)


def _close_unfinished_clusters(distributed: Any) -> None:
    """Close the local clusters a Ctrl-C interrupted in their start, and forget them: else distributed's own exit
    handler closes them again and prints a traceback (its workers still starting: `AssertionError: Status.init`)."""
    _after_ctrl_c()
    instances = getattr(getattr(distributed, "SpecCluster", None), "_instances", None)
    if instances is None:
        return
    for cluster in list(instances):
        try:
            cluster.close(timeout=CLOSE_TIMEOUT_S)
        except BaseException:  # noqa: BLE001, S110 - half-started: whatever it raises, it is being dropped
            pass
        instances.discard(cluster)


class Engine:
    """A Dask client on a local cluster (started here, closed on exit) or on the scheduler given."""

    def __init__(self, scheduler: str | None = None, workers: int | None = None) -> None:
        self.scheduler = scheduler
        self.workers = workers or os.cpu_count() or 1
        self.cluster: Any = None
        self.client: Any = None
        self._futures: list[Any] = []

    def __enter__(self) -> Engine:
        distributed = _distributed()
        try:
            if self.scheduler:
                self.client = distributed.Client(self.scheduler, timeout="10s")
            else:
                # (the workers' own log lines silenced below CRITICAL: a run's failure is the sweep's result, said
                # with its run; what Dask logs is its teardown, e.g. a worker whose scheduler a Ctrl-C closed first
                # logs "Failed to communicate with scheduler during heartbeat" with a traceback, seen once in a full
                # run of the test suite)
                self.cluster = distributed.LocalCluster(
                    n_workers=self.workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                    dashboard_address="127.0.0.1:0", silence_logs=logging.CRITICAL)
                self.client = distributed.Client(self.cluster)
        except (OSError, TimeoutError) as e:
            self.close()
            raise EngineError(f"cannot reach the Dask scheduler {self.scheduler or '(local)'}: {e}") from None
        except KeyboardInterrupt:  # Ctrl-C while the cluster starts: it was never handed back to be closed
            self.close()
            _close_unfinished_clusters(distributed)
            raise
        return self

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        if exc_type is not None and issubclass(exc_type, KeyboardInterrupt):
            _after_ctrl_c()
        self.close()

    @property
    def n_workers(self) -> int:
        return len(self.client.scheduler_info().get("workers", {})) if self.client is not None else 0

    def map(self, runs: list[Run]) -> Iterator[tuple[int, dict[str, Any]]]:
        """Submit every run; yield (its index, its result) as each completes. A run whose task itself broke
        (a worker that died) is a failed result too."""
        distributed = _distributed()
        self._futures = [self.client.submit(run_one, r.script, r.variables, r.robot, r.lines, r.timeout,
                                            pure=False, key=f"sotshell-run-{i}-{os.getpid()}-{id(self)}")
                         for i, r in enumerate(runs)]
        index = {f.key: i for i, f in enumerate(self._futures)}
        for fut in distributed.as_completed(self._futures):
            i = index[fut.key]
            try:
                result = fut.result()
            except Exception as e:  # noqa: BLE001 - the worker lost the task: a result, not a crash
                result = {"status": "failed", "error": f"the run's task failed on its worker: "
                                                         f"{type(e).__name__}: {e}", "wall_s": None, "summary": {}}
            fut.release()
            yield i, result

    def cancel(self) -> None:
        """Drop every run not yet done (Ctrl-C)."""
        _after_ctrl_c()
        if self.client is not None and self._futures:
            try:
                self.client.cancel(self._futures, force=True)
            except Exception:  # noqa: BLE001, S110 - cancelling on the way out must not raise
                pass

    def close(self) -> None:
        for thing in (self.client, self.cluster):
            if thing is not None:
                try:
                    thing.close(timeout=CLOSE_TIMEOUT_S)
                except Exception:  # noqa: BLE001, S110 - closing must not hide the sweep's result
                    pass
        self.client = self.cluster = None
