"""The control layer's compiled kernels: C sources built on first use with the machine's C compiler, kept in the
disk cache, loaded in every later process.

Why (issue 20): the hierarchy solver's fast path is 18 LAPACK/BLAS calls on matrices of tens of rows; through
their Python wrappers they cost about as much again as their arithmetic. `hierarchy_fast.c` makes the same calls
from C, through the function pointers scipy exports for Cython (its own LAPACK and BLAS: nothing to link, the
routines the Python path calls), so a solve is one call: 1.6 times faster on the benchmark workloads' stacks
(benchmarks/bench_kernel.py, in turns). `hqp_kernel.c` (issue 22) is the HQP's bookkeeping around DAQP in the same
way: the turn of a level to rows of one norm, the unmet check and the warm start's senses, a few microseconds of
arithmetic that cost tens through numpy's and Python's calls; `bounds_kernel.c` the bounded tasks' bounds (joint
limits, the support polygon) likewise.

Built and cached by `sotshell.native` (why at first use and not at install: there). Numba, measured for the same
kernel, compiled for 6-23 s, was no faster than the Python path on one stack and 1.1 times on the other, and took
the reach demo to 321-377 MB of its 350. ``status(name)`` says whether a kernel is used, why not and what its
build cost.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

from ... import native

__all__ = ["KERNELS", "bounds", "hierarchy_fast", "hqp", "kernel", "status"]

HERE = Path(__file__).parent


def _init_hierarchy(mod: ModuleType) -> None:
    """Hand the kernel scipy's LAPACK and BLAS routines (the capsules of scipy.linalg.cython_lapack / _blas)."""
    from scipy.linalg import cython_blas, cython_lapack

    lapack, blas = cython_lapack.__pyx_capi__, cython_blas.__pyx_capi__
    mod.init(lapack["dgeqrf"], lapack["dtrtri"], lapack["dormqr"], lapack["dposv"], lapack["dgesv"],
             blas["dsyrk"], blas["dgemv"], blas["dgemm"], blas["dnrm2"])


def _init_hqp(mod: ModuleType) -> None:
    """Hand the kernel scipy's BLAS products and dormqr (those the Python path calls)."""
    from scipy.linalg import cython_blas, cython_lapack

    blas = cython_blas.__pyx_capi__
    mod.init(blas["dsyrk"], blas["dgemv"], blas["dgemm"], cython_lapack.__pyx_capi__["dormqr"])


KERNELS: dict[str, tuple[Path, Callable[[ModuleType], None]]] = {
    "hierarchy_fast": (HERE / "hierarchy_fast.c", _init_hierarchy),
    "hqp": (HERE / "hqp_kernel.c", _init_hqp),
    "bounds": (HERE / "bounds_kernel.c", lambda mod: None),  # (plain arithmetic: no routine to hand it)
}
"""Each kernel: its C source (module `_<name>`) and what hands it scipy's routines once loaded."""

def status(name: str = "hierarchy_fast") -> dict[str, Any]:
    """What a kernel is: {"available", "why" (when not), "path", "built_s" (this process built it: seconds, else
    None), "load_s"}; loads (or builds) it first."""
    return dict(native.loaded(name, *KERNELS[name]))


_modules: dict[str, ModuleType | None] = {}
"""Each kernel's module once loaded (None: not here): `kernel` is read on the tick's hot path, a lookup then."""


def kernel(name: str) -> ModuleType | None:
    """The compiled kernel `name` (one of KERNELS), initialised with scipy's routines; None when it cannot be had
    here (`status(name)` says why)."""
    try:
        return _modules[name]
    except KeyError:
        mod = _modules[name] = native.loaded(name, *KERNELS[name])["module"]  # (loaded once: native's lock)
        return mod


def hierarchy_fast() -> ModuleType | None:
    """The compiled fast path of the hierarchy solver (sotshell/control/solver.py)."""
    return kernel("hierarchy_fast")


def hqp() -> ModuleType | None:
    """The HQP's compiled helpers (sotshell/control/hqp.py): the DAQP engine's bookkeeping, the exact engine's
    checks of a warm start."""
    return kernel("hqp")


def bounds() -> ModuleType | None:
    """The bounded tasks' compiled arithmetic (control/inequality.py's TaskJointLimits, control/support_polygon.py)."""
    return kernel("bounds")
