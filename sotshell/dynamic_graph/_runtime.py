"""The session behind the Python face: one `Interpreter` (its pool, its robot, its notes), the place in the
user's Python file that an error or a note refers to, and Python values turned into the tokens of a
declared command, so that a method call `gain.set(0.1, 0.1, 125e3)` is bound, checked and run exactly
as the line `gain.set 0.1 0.1 125000` would be (one declaration: its help, its errors).

Nothing here is imported by the layers below the shell; the Python face is one more client of the shell's
public API (`Interpreter`, `Pool`, `Entity`, the signals and the declared commands).

This module is the bottom of the package: it imports none of its siblings. The order is `_runtime` <
`flags`, `layout` < `signal_base` < `entity` < `classes` < `sot.core` (and the package's `__init__`, `hook`,
`runner` above them). Where this module must know an object of an upper one (an `Entity` passed as an
argument, a layout to forget at `reset`), the upper module registers it here at its import
(`register_word`, `register_graph_value`, `register_wrap`, `on_reset`): the package's `__init__` imports
them all, so every registration is done before the first use.
"""

from __future__ import annotations

import linecache
import os
import sys
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import Loc, SotError
from ..graph.commands import CommandSpec
from ..language import literals as lit
from ..language.parser import Token

if TYPE_CHECKING:
    from ..shell.interpreter import Interpreter

_SOTSHELL_DIR = str(Path(__file__).resolve().parents[1])
#: Frames that are not the user's code: sotshell's, Python's own and the installed packages' (pytest, runpy).
_NOT_USERS = tuple(dict.fromkeys([_SOTSHELL_DIR + os.sep, "<frozen", sys.prefix, sys.base_prefix, sys.exec_prefix]))

#: The choices of `configure` (and of `sotshell script.py --param device=mujoco`).
DEVICES = ("kinematic", "mujoco")
#: `--param settle=on|off` (the MuJoCo robot standing at rest before the script's state starts: `configure`).
SETTLE_WORDS = {"on": True, "yes": True, "1": True, "true": True, "off": False, "no": False, "0": False,
                "false": False}


class _State:
    interpreter: Interpreter | None = None
    calls: int = 0  # the depth of calls into the graph from Python (their notes go to the Python line)
    device: str = "kinematic"
    settle: bool = True
    robot: str | None = None
    notes_seen: set[str] = set()


STATE = _State()


# -- what the modules above register here (they import this one; this one imports none of them) -----------
#: (Python class, its word in a command): an `Entity` is its name, a `SignalBase` its full name.
_WORDS: list[tuple[type, Callable[[Any], str]]] = []
#: (Python class, the graph's value of it): an `Entity` is its sotshell entity (a signal's value).
_GRAPH_VALUES: list[tuple[type, Callable[[Any], Any]]] = []
#: The Python object of a sotshell entity (`classes.wrap`), a signal's value read from Python.
_WRAP: list[Callable[[Any], Any]] = []
#: What `reset` forgets besides the session (`layout.forget_layouts`).
_ON_RESET: list[Callable[[], None]] = []


def register_word(cls: type, word: Callable[[Any], str]) -> None:
    """Objects of `cls` passed to a command are the word `word(obj)` (registered by the class's module)."""
    _WORDS.append((cls, word))


def register_graph_value(cls: type, value: Callable[[Any], Any]) -> None:
    """Objects of `cls` set as a signal's value are `value(obj)` in the graph (registered by the class's
    module)."""
    _GRAPH_VALUES.append((cls, value))


def register_wrap(wrap: Callable[[Any], Any]) -> None:
    """The function that gives a sotshell entity its Python object (`classes.wrap`)."""
    _WRAP[:] = [wrap]


def on_reset(fn: Callable[[], None]) -> None:
    """Call `fn` at every `reset` (a module's own memory of the session)."""
    if fn not in _ON_RESET:
        _ON_RESET.append(fn)


def graph_value(value: Any) -> Any:
    """A Python object of the face as the graph's value (an `Entity`: its sotshell entity), else as it is."""
    for cls, fn in _GRAPH_VALUES:
        if isinstance(value, cls):
            return fn(value)
    return value


def wrap_entity(entity: Any) -> Any:
    """The Python object of a sotshell entity (as `classes.wrap` makes it)."""
    if not _WRAP:
        raise RuntimeError("sotshell.dynamic_graph: no entity wrapper registered (import sotshell.dynamic_graph)")
    return _WRAP[0](entity)


class DynamicGraphError(SotError, RuntimeError):
    """A located SotError that is also the RuntimeError dynamic-graph-python raised (scripts that catch
    RuntimeError keep working)."""


class DynamicGraphTypeError(SotError, TypeError):
    """A located SotError that is also the TypeError of dynamic-graph-python's `plug` given a non-signal."""


def configure(device: str | None = None, robot: str | None = None,
              interpreter: Interpreter | None = None, settle: bool | None = None) -> Interpreter:
    """Choose what the Python face drives: `device` 'kinematic' (sot-core's integrating device, sotshell's
    RobotSimu, the default) or 'mujoco' (the simulated robot, sotshell's Device); `robot` talos, g1 or a
    robot .toml; or an existing `interpreter` (the one `sotshell script.py` made). Returns the session.

    `settle` (on by default): on MuJoCo, the state a script gives its device (`device.set`, which
    HumanoidRobot and initializeRobot call) is where the robot stands at rest on its feet, as a real robot's
    device starts from its sensors: the device's `settle` after its `set` (see `Device.settle`). The
    Python scripts were written for a robot already standing when they start; off, the device starts
    from the pose given, in the air, as a `.sot` script's `set` does."""
    if device is not None:
        if device not in DEVICES:
            raise ValueError(f"device must be one of {', '.join(DEVICES)}, got {device!r}")
        STATE.device = device
    if settle is not None:
        STATE.settle = bool(settle)
    if robot is not None:
        STATE.robot = robot
    if interpreter is not None:
        if interpreter is not STATE.interpreter:
            STATE.notes_seen = set()  # another session: its notes are said again
        STATE.interpreter = interpreter
        _hook_notes(interpreter)
    elif robot is not None and STATE.interpreter is not None:
        STATE.interpreter = None  # another robot: a new session at the next use
    return session()


def session() -> Interpreter:
    """The interpreter the Python face builds its graph in (made at the first use)."""
    it = STATE.interpreter
    if it is None:
        from ..shell.interpreter import Interpreter

        it = Interpreter(robot=STATE.robot, sink=print)  # (a notebook's: notes and prints are shown)
        STATE.interpreter = it
        _hook_notes(it)
    return it


def reset() -> None:
    """Forget the session (a new one is made at the next use): between tests, or a notebook's restart."""
    it = STATE.interpreter
    STATE.interpreter = None
    STATE.notes_seen = set()
    STATE.device = "kinematic"
    STATE.settle = True
    for forget in _ON_RESET:
        forget()
    if it is not None:
        for e in list(it.pool.entities.values()):
            try:
                e.on_destroy()
            except Exception:  # noqa: BLE001 - closing must not hide what the caller does next
                pass
        it.session.close()


def _hook_notes(it: Interpreter) -> None:
    """Notes of entities (`session.note`) are placed at the Python line that caused them."""
    where = it.session.where
    if getattr(where, "python_face", False):
        return

    def py_where() -> str | None:
        got = None if STATE.calls else where()  # (in a call from Python, the interpreter's is an earlier one)
        if got is None:
            loc = caller_loc()
            got = str(loc) if loc is not None else where()
        return got

    py_where.python_face = True  # type: ignore[attr-defined]
    it.session.where = py_where


def note_once(key: str, text: str) -> None:
    """A note located at the user's line, said once per session."""
    if key in STATE.notes_seen:
        return
    STATE.notes_seen.add(key)
    session().session.note(text)


# -- where in the user's file ----------------------------------------------------------------------------
def caller_loc() -> Loc | None:
    """The line of the user's code that called into the Python face: the first frame outside sotshell
    (the script, a test, a notebook cell); its column where Python knows it (3.11+)."""
    f = sys._getframe(1)
    while f is not None:
        name = f.f_code.co_filename
        if not name.startswith(_NOT_USERS):
            col = 1
            try:
                positions = list(f.f_code.co_positions())
                idx = f.f_lasti // 2
                if 0 <= idx < len(positions) and positions[idx][2] is not None:
                    col = positions[idx][2] + 1
            except (AttributeError, ValueError):
                pass
            return Loc(name, f.f_lineno, col)
        f = f.f_back
    return None


def _source_line(loc: Loc | None) -> str | None:
    if loc is None:
        return None
    line = linecache.getline(loc.filename, loc.line)
    return line if line else None


#: The place given to the tokens of a command called from Python: found only if an error needs it (walking the
#: stack for every call would cost more than the call).
PYTHON_CALL = Loc("<python call>", 1, 1)


def located(e: BaseException, what: str = "", error: type[SotError] = DynamicGraphError) -> SotError:
    """Any failure of a call into the graph as the located SotError a user reads: at the user's Python
    line, with its source line, worded as the shell words it."""
    loc = caller_loc()
    it = session()
    if (isinstance(e, SotError) and e.loc is not None and e.loc is not PYTHON_CALL
            and not e.loc.filename.endswith(".py")):
        loc = e.loc  # an error inside a .sot line the Python code ran: keep that place
    err = it.as_sot_error(e if not isinstance(e, SotError) else SotError(e.message), loc, what)
    out = error(err.message, err.loc, err.source_line or _source_line(err.loc))
    return out


def run(what: str, fn: Callable[[], Any]) -> Any:
    """Run `fn` under the pool's lock as a command of the shell; every failure becomes a located error."""
    from ..shell.guard import run_watched
    from ..shell.registry import resolve

    it = session()
    with it.pool.lock:
        STATE.calls += 1
        try:
            # the command's declaration says whether it is watched (a signal's read has none: not watched)
            spec = resolve(what.split(" ", 1)[0], (), it.pool.entities).spec
            return fn() if spec is None else run_watched(it.pool, spec, fn)
        except SotError as e:
            raise located(e, what) from None
        except Exception as e:  # noqa: BLE001 - turned into the located message, never a traceback
            raise located(e, what) from None
        finally:
            STATE.calls -= 1


# -- Python values -> the tokens of a declared command -----------------------------------------------------
def token_text(value: Any) -> str:
    """A Python argument as the word a script would write for it."""
    for cls, word in _WORDS:  # an Entity: its name; a SignalBase: its full name
        if isinstance(value, cls):
            return word(value)
    if isinstance(value, lit.Flags):
        return flags_text(value)
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return lit.format_double(float(value))
    if isinstance(value, str):
        return value
    if isinstance(value, os.PathLike):
        return os.fspath(value)
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1:
        return lit.format_vector(arr)
    if arr.ndim == 2:
        return lit.format_matrix(arr, "sot")
    raise TypeError(f"cannot pass {value!r} to a command")


def flags_text(f: lit.Flags) -> str:
    bits = "".join("1" if f(i) else "0" for i in reversed(range(f.width)))
    return ("...1" if f.ext else "") + bits if bits or f.ext else "0"


def call_command(entity: Any, spec: CommandSpec, args: Sequence[Any], prefix: str) -> Any:
    """Bind Python arguments to a declared command (as the tokens a script would give) and run it."""
    it = session()
    loc = PYTHON_CALL
    try:
        tokens = [Token("word", token_text(a), loc) for a in args]
    except TypeError as e:
        raise located(e, prefix + spec.name, DynamicGraphTypeError) from None
    with it.pool.lock:
        try:
            values = spec.bind(tokens, it.pool, loc, prefix)
        except SotError as e:
            raise located(e, prefix + spec.name) from None
    return run(prefix + spec.name, lambda: spec.fn(entity, *values))
