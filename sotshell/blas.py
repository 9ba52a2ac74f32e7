"""The process's BLAS policy: numpy's and scipy's BLAS/LAPACK on one thread, set by a program's entry point
(`sotshell/cli.py`, a sweep's worker, the benchmarks) rather than by an entity.

A tick's matrices are small (tens of rows): OpenBLAS's threads cost more than they give, and on a loaded
machine a tick waits milliseconds for a BLAS thread that has no core (demos/force.sot: a tick of 7 ms instead
of 1.3 ms at a load of 3 on two cores). SOTSHELL_BLAS_THREADS=n sets another count (0: leave the libraries'
own). Without threadpoolctl nothing changes. A program that drives an `Interpreter` itself calls
`one_blas_thread()` once for the same policy.
"""

from __future__ import annotations

import os

_blas_limit: list = []  # the process's BLAS thread limit, once set (threadpoolctl keeps it while referenced)


def one_blas_thread() -> None:
    """Limit BLAS/LAPACK to SOTSHELL_BLAS_THREADS (default 1) threads, process-wide; once. (The limit covers
    the libraries loaded when it is set: numpy's and scipy's, which it loads.)"""
    if _blas_limit:
        return
    try:
        n = int(os.environ.get("SOTSHELL_BLAS_THREADS", "1"))
    except ValueError:
        n = 1
    _blas_limit.append(None)
    if n <= 0:
        return
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return
    import scipy.linalg  # noqa: F401  (its own OpenBLAS: loaded now, so that the limit covers it too)

    _blas_limit[0] = threadpool_limits(limits=n, user_api="blas")
