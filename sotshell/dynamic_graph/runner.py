"""`sotshell script.py`: a Python script of dynamic-graph-python's API run in the shell's session.

The script runs as `__main__` with the import hook installed (`dynamic_graph.*` is sotshell's), with the
names the session's earlier Python scripts left (one namespace per session, as dynamic-graph-python's
interpreter keeps one), in the session of the interpreter given (its robot, `--summary`, `--viewer`, the
`.sot` files run before it); `--param device=mujoco` drives the MuJoCo robot instead of the kinematic one,
standing at rest on its feet when the script's state starts (`--param settle=off`: the pose given, in the air).
A mistake in the graph is the located SotError at the script's line; a Python error of the script itself
(a NameError, a wrong call) is said the same way, at the script's deepest line in the traceback
(SOTSHELL_DEBUG=1: the traceback too).
"""

from __future__ import annotations

import linecache
import os
import runpy
import sys
import traceback
import weakref
from pathlib import Path
from typing import Any

from ..errors import Loc, SotError
from ..shell.registry import register_script_language
from . import _runtime as R
from . import hook


def run_python(it: Any, path: str | os.PathLike[str], variables: dict[str, str] | None = None) -> dict[str, Any]:
    """Run the Python script `path` in the session of `it`; returns the script's globals (a test may call
    what it defines); raises SotError (located) on failure."""
    p = Path(path)
    if not p.is_file():
        raise SotError(f"script '{path}' does not exist")
    device = (variables or {}).get("device") or it.variables.get("device")
    if device is not None and device not in R.DEVICES:
        raise SotError(f"--param device={device}: expected one of {', '.join(R.DEVICES)}")
    settle = (variables or {}).get("settle") or it.variables.get("settle")
    if settle is not None and settle.lower() not in R.SETTLE_WORDS:
        raise SotError(f"--param settle={settle}: expected on or off")
    R.configure(device=device, interpreter=it, settle=None if settle is None else R.SETTLE_WORDS[settle.lower()])
    was_installed = hook.installed()
    hook.install()
    argv, path0 = sys.argv, sys.path[0] if sys.path else None
    sys.argv = [str(p)]
    sys.path.insert(0, str(p.resolve().parent))
    try:
        ns = _namespace(it)
        got = runpy.run_path(str(p), init_globals=ns, run_name="__main__")
        ns.update({k: v for k, v in got.items() if not k.startswith("__")})
        return got
    except SystemExit as e:
        if e.code not in (None, 0):
            raise SotError(f"{p}: the script exited with status {e.code}") from None
        return {}
    except SotError:
        raise
    except Exception as e:  # noqa: BLE001 - the script's own Python error, said at its line
        raise python_error(e, str(p.resolve())) from None
    finally:
        sys.argv = argv
        if sys.path and sys.path[0] == str(p.resolve().parent) and sys.path[0] != path0:
            sys.path.pop(0)
        if not was_installed:
            hook.uninstall()


_NAMESPACES: weakref.WeakKeyDictionary[Any, dict[str, Any]] = weakref.WeakKeyDictionary()


def _namespace(it: Any) -> dict[str, Any]:
    """The names the session's Python scripts left (one namespace per session, as dynamic-graph-python's
    interpreter keeps one: a prologue's `robot` is the next script's, `sotshell prologue.py appli.py`)."""
    return _NAMESPACES.setdefault(it, {})


def python_error(e: BaseException, script: str) -> SotError:
    """A Python exception of a script as a located SotError: at the deepest line of the user's files (not
    sotshell's) in its traceback."""
    if os.environ.get("SOTSHELL_DEBUG"):
        traceback.print_exception(e)
    frames = [f for f in traceback.extract_tb(e.__traceback__) if not f.filename.startswith(R._NOT_USERS)]
    mine = [f for f in frames if os.path.abspath(f.filename) == script] or frames
    where = mine[-1] if mine else None
    loc = Loc(where.filename, where.lineno or 1, (getattr(where, "colno", None) or 0) + 1) if where else None
    if isinstance(e, SyntaxError) and e.filename:  # the place Python's parser gives
        line = linecache.getline(e.filename, e.lineno or 1)
        return SotError(f"SyntaxError: {e.msg}", Loc(e.filename, e.lineno or 1, e.offset or 1), line or None)
    text = f"{type(e).__name__}: {e}"
    line = linecache.getline(where.filename, where.lineno or 1) if where else ""
    return SotError(text, loc, line or None)


def check_python(text: str, filename: str) -> tuple[int, list[SotError]]:
    """`sotshell --check script.py`: the script's syntax, and every `from dynamic_graph... import NAME` of
    it served by sotshell (a module or a class sotshell lacks is an error at its line). Nothing runs: the
    graph the script makes is known when it runs. Returns (lines, errors)."""
    import ast

    lines = text.count("\n") + (0 if text.endswith("\n") else 1)
    try:
        tree = ast.parse(text, filename)
    except SyntaxError as e:
        return lines, [SotError(f"SyntaxError: {e.msg}", Loc(filename, e.lineno or 1, e.offset or 1),
                                (text.splitlines() or [""])[(e.lineno or 1) - 1] if e.lineno else None)]
    errors: list[SotError] = []
    source = text.splitlines()
    was_installed = hook.installed()
    hook.install()
    try:
        import importlib

        for node in ast.walk(tree):
            mods: list[tuple[str, list[str]]] = []
            if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                mods = [(node.module, [a.name for a in node.names if a.name != "*"])]
            elif isinstance(node, ast.Import):
                mods = [(a.name, []) for a in node.names]
            for mod, names in mods:
                if mod != hook.PREFIX and not mod.startswith(hook.PREFIX + "."):
                    continue
                where = Loc(filename, node.lineno, node.col_offset + 1)
                try:
                    m = importlib.import_module(mod)
                    for name in names:
                        if not hasattr(m, name):
                            try:
                                importlib.import_module(f"{mod}.{name}")
                            except ImportError:
                                raise ImportError(f"cannot import {name!r} from {mod!r}") from None
                except ImportError as e:
                    errors.append(SotError(f"ImportError: {e}", where, source[node.lineno - 1]))
    finally:
        if not was_installed:
            hook.uninstall()
    return lines, errors


register_script_language(".py", run_python, check_python)  # `run x.py`, `sotshell x.py`, `--check x.py`
