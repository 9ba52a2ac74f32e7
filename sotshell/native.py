"""Compiled kernels built on first use with the machine's C compiler, kept in the disk cache, loaded in every later
process: one mechanism for every layer's kernels (the graph's pull loop, the control layer's solver and HQP).

Why built here and not at install: `pip install` of the project needs no compiler (issue 20's constraint). A build
takes a quarter of a second with gcc, once per machine and source (the key: the C source, the flags, the Python
version and the compiler); a machine without a compiler or Python's headers, or ``SOTSHELL_COMPILED=off``,
computes with the Python paths, the same answers.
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

from .disk_cache import cache_dir

__all__ = ["FLAGS", "load", "loaded"]

FLAGS = ("-O2", "-fPIC", "-shared", "-ffp-contract=off")
"""(no multiply and add fused where a compiler would contract them: the C arithmetic stays the Python paths', to the
bit)"""
BUILD_TIMEOUT_S = 120.0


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
    for header in sorted(source.parent.glob("*.h")):  # (what a source includes from beside it: "buffers.h")
        h.update(header.name.encode() + header.read_bytes())
    h.update(repr((FLAGS, sys.version, sys.platform, importlib.machinery.EXTENSION_SUFFIXES[0], cc)).encode())
    return h.hexdigest()[:20]


_lock = threading.Lock()
_states: dict[str, dict[str, Any]] = {}


def loaded(name: str, source: Path, init: Callable[[ModuleType], None]) -> dict[str, Any]:
    """`load`'s state of kernel `name`, loaded once per process (locked: two threads' first use build it once)."""
    st = _states.get(name)
    if st is None:
        with _lock:
            st = _states.get(name)
            if st is None:
                st = _states[name] = load(name, source, init)
    return st


def load(name: str, source: Path, init: Callable[[ModuleType], None]) -> dict[str, Any]:
    """Kernel `name` (module `_<name>`) from its C source: loaded from the disk cache, else built there (or for
    this process only) and loaded, then handed to `init`. Returns {"available", "why" (when not), "module",
    "path", "built_s" (seconds this process spent building it, else None), "load_s"}."""
    if _off():
        return {"available": False, "why": "SOTSHELL_COMPILED=off", "module": None}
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

