"""The control layer's compiled kernels: C sources built on first use with the machine's C compiler, kept in the
disk cache, loaded in every later process.

Why (issue 20): the hierarchy solver's fast path is 18 LAPACK/BLAS calls on matrices of tens of rows; through
their Python wrappers they cost about as much again as their arithmetic. `hierarchy_fast.c` makes the same calls
from C, through the function pointers scipy exports for Cython (its own LAPACK and BLAS: nothing to link, the
routines the Python path calls), so a solve is one call: 1.6 times faster on the benchmark workloads' stacks
(benchmarks/bench_kernel.py, in turns). `hqp_kernel.c` (issue 22) is the HQP's bookkeeping around DAQP in the same
way: the turn of a level to rows of one norm, the unmet check and the warm start's senses, a few microseconds of
arithmetic that cost tens through numpy's and Python's calls.

Why built here and not at install: `pip install` of the project needs no compiler (the issue's constraint), and
numba, measured for the same kernel, compiled for 6-23 s, was no faster than the Python path on one stack and 1.1
times on the other, and took the reach demo to 321-377 MB of its 350. A build takes a quarter of a second with
gcc, once per machine and source (the key: the C source, the flags, the Python version and the compiler); a machine
without a compiler or Python's headers, or ``SOTSHELL_COMPILED=off``, computes with the Python paths, the same
answer to the bit. ``status(name)`` says which, why and what the build cost.
"""

from __future__ import annotations

import hashlib
import importlib.machinery
import importlib.util
import os
import shlex
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

from ...disk_cache import cache_dir

__all__ = ["KERNELS", "hierarchy_fast", "hqp", "kernel", "status"]

HERE = Path(__file__).parent
FLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off")
"""(no multiply and add fused where a compiler would contract them: the C arithmetic stays the Python paths', to the
bit)"""
BUILD_TIMEOUT_S = 120.0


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
}
"""Each kernel: its C source (module `_<name>`) and what hands it scipy's routines once loaded."""

_lock = threading.Lock()
_states: dict[str, dict[str, Any]] = {}


def status(name: str = "hierarchy_fast") -> dict[str, Any]:
    """What a kernel is: {"available", "why" (when not), "path", "built_s" (this process built it: seconds, else
    None), "load_s"}; loads (or builds) it first."""
    kernel(name)
    return dict(_states[name])


def kernel(name: str) -> ModuleType | None:
    """The compiled kernel `name` (one of KERNELS), initialised with scipy's routines; None when it cannot be had
    here (`status(name)` says why)."""
    st = _states.get(name)
    if st is not None:
        return st["module"]
    with _lock:
        if name not in _states:
            _states[name] = _load(name)
    return _states[name]["module"]


def hierarchy_fast() -> ModuleType | None:
    """The compiled fast path of the hierarchy solver (sotshell/control/solver.py)."""
    return kernel("hierarchy_fast")


def hqp() -> ModuleType | None:
    """The HQP's compiled helpers (sotshell/control/hqp.py): the DAQP engine's bookkeeping, the exact engine's
    checks of a warm start."""
    return kernel("hqp")


def _off() -> bool:
    return os.environ.get("SOTSHELL_COMPILED", "").lower() in ("off", "0", "no", "none")


def _compiler() -> list[str] | None:
    cc = os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc"
    cmd = shlex.split(cc)
    if not cmd or shutil.which(cmd[0]) is None:
        for alt in ("cc", "gcc", "clang"):
            if shutil.which(alt):
                return [alt]
        return None
    return cmd


def _key(cc: list[str], source: Path) -> str:
    h = hashlib.sha256(source.read_bytes())
    h.update(repr((FLAGS, sys.version, sys.platform, importlib.machinery.EXTENSION_SUFFIXES[0], cc)).encode())
    return h.hexdigest()[:20]


def _load(name: str) -> dict[str, Any]:
    if _off():
        return {"available": False, "why": "SOTSHELL_COMPILED=off", "module": None}
    source, init = KERNELS[name]
    module = "_" + name
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    cc = _compiler()
    folder = cache_dir()
    path = None
    if folder is not None and cc is not None:
        path = folder / "compiled" / _key(cc, source) / (module + suffix)
        if path.exists():
            got = _loaded(path, module, init, None)
            if got["available"]:
                return got
            # (a cached file that does not load, cut short say: built again)
    if cc is None:
        return {"available": False, "why": "no C compiler (cc, gcc or clang) on the PATH", "module": None}
    include = Path(sysconfig.get_paths()["include"])
    if not (include / "Python.h").exists():
        return {"available": False, "why": f"Python's headers are not installed ({include / 'Python.h'})",
                "module": None}
    # (the disk cache off, or one that cannot be written: built for this process only)
    path = _writable(path.parent if path is not None else None) / (module + suffix)
    t0 = time.perf_counter()
    why = _build(cc, include, source, path)
    if why is not None:
        return {"available": False, "why": why, "module": None}
    return _loaded(path, module, init, time.perf_counter() - t0)


def _loaded(path: Path, module: str, init: Callable[[ModuleType], None], built: float | None) -> dict[str, Any]:
    """The kernel at path imported and handed scipy's routines, or why not."""
    t1 = time.perf_counter()
    try:
        mod = _import(path, module)
        init(mod)
    except Exception as e:  # noqa: BLE001 - a kernel that does not load is not used (said by status())
        return {"available": False, "why": f"{path}: {type(e).__name__}: {e}", "module": None}
    return {"available": True, "module": mod, "path": str(path), "built_s": built, "load_s": time.perf_counter() - t1}


def _writable(folder: Path | None) -> Path:
    """`folder`, made if need be, when it can be written; else a temporary directory of this process's own."""
    if folder is not None:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            if os.access(folder, os.W_OK):
                return folder
        except OSError:
            pass
    return Path(tempfile.mkdtemp(prefix="sotshell-compiled-"))


def _build(cc: list[str], include: Path, source: Path, path: Path) -> str | None:
    """Compile the source into path (written whole or not at all: a sweep's workers may build at once)."""
    try:
        fd, tmp = tempfile.mkstemp(suffix=path.suffix, dir=path.parent)
        os.close(fd)
    except OSError as e:
        return f"cannot write {path.parent}: {e}"
    cmd = [*cc, *FLAGS, f"-I{include}", str(source), "-o", tmp, "-lm"]
    try:
        run = subprocess.run(cmd, capture_output=True, text=True, timeout=BUILD_TIMEOUT_S)
        if run.returncode != 0:
            return f"{' '.join(cmd)} failed: {(run.stderr or run.stdout).strip()[-400:]}"
        os.replace(tmp, path)
        return None
    except (OSError, subprocess.SubprocessError) as e:
        return f"{' '.join(cmd)}: {e}"
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def _import(path: Path, module: str) -> ModuleType:
    loader = importlib.machinery.ExtensionFileLoader(module, str(path))
    spec = importlib.util.spec_from_file_location(module, path, loader=loader)
    assert spec is not None
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod

