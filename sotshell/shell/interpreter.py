"""The tree-walking interpreter: statements -> builtins, procedures, entity commands and signal prints.

A script stops at its first error with a located message; at the prompt the error is shown and the
session goes on. A failing command leaves the graph as it was (commands check before they change anything).
"""

from __future__ import annotations

import os
import threading
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ArgError, Loc, SotError, did_you_mean
from ..graph.plugins import PluginRegistry
from ..graph.pool import Pool
from ..graph.signal import Signal
from ..language.parser import Command, ForLoop, ProcDef, Statement, Token, parse_script
from ..language.variables import expand
from . import builtins as B


class Interpreter:
    """A SoT shell session: the pool of entities, the procedures, the import path.

    `execute(text)` runs one or many lines and returns what a user would see printed.
    `sink`, when given, receives each printed text as it comes (the command line prints live).
    """

    def __init__(self, robot: str | None = None, *, sink: Callable[[str], None] | None = None,
                 settings: dict[str, Any] | None = None) -> None:
        self.pool = Pool()
        self.pool.settings.update(settings or {})
        self.pool.settings["robot"] = robot or self.pool.settings.get("robot") or "talos"
        self.pool.settings["interpreter"] = self
        self.pool.emit = self._emit
        self.plugins = PluginRegistry(self.pool)
        from ..entities.library import register_library

        register_library(self.pool.factory)
        self.procs: dict[str, ProcDef] = {}
        # `$name` in a script: given by `--param` / a sweep, or a script's own `param name default`
        self.variables: dict[str, str] = _robot_variables(self.pool.settings["robot"])
        self.variables.update({k: str(v) for k, v in (self.pool.settings.get("variables") or {}).items()})
        self.sources: dict[str, list[str]] = {}
        self.import_paths: list[str] = [os.getcwd()]
        self.imported: set[str] = set()
        self.prompt = "sot> "
        self.sink = sink
        self.current_command: Command | None = None
        self._out = threading.local()
        self._depth = 0

    # -- output ------------------------------------------------------------------------------------------
    def _emit(self, text: str) -> None:
        buf = getattr(self._out, "buf", None)
        if buf is not None:
            buf.append(text)
        if self.sink is not None:
            self.sink(text)

    # -- entry points ------------------------------------------------------------------------------------
    def execute(self, text: str, filename: str = "<input>") -> str:
        """Run the lines of `text`; raise SotError at the first error; return the printed output."""
        own = getattr(self._out, "buf", None) is None
        if own:
            self._out.buf = []
        try:
            self._run_text(text, filename)
            return "\n".join(self._out.buf)
        finally:
            if own:
                self._out.buf = None

    def run_file(self, path: str | os.PathLike[str]) -> str:
        p = Path(path)
        if not p.is_file():
            raise SotError(f"script '{path}' does not exist")
        return self.execute(p.read_text(), str(path))

    def value(self, ref: str, time: int | None = None) -> Any:
        """The value of `entity.signal`, recomputed at `time` (default: now); a float or a numpy array."""
        with self.pool.lock:
            try:
                sig = self.pool.signal(ref)
                v = sig.refresh(self.pool.time if time is None else time)
            except Exception as e:
                raise self.as_sot_error(e, None, ref) from None
        return v.copy() if isinstance(v, np.ndarray) else v

    # -- statements --------------------------------------------------------------------------------------
    def _run_text(self, text: str, filename: str) -> None:
        script = parse_script(text, filename)
        self.sources[filename] = script.lines
        if script.errors:
            raise script.errors[0]
        for st in script.statements:
            self.run_statement(st)

    def run_statement(self, st: Statement) -> None:
        if isinstance(st, ProcDef):
            self._define(st)
        elif isinstance(st, ForLoop):
            for i in range(st.start, st.stop + 1):
                self.run_statement(st.body.substitute({st.var: Token("word", str(i), st.loc)}))
        else:
            with self.pool.lock:
                try:
                    st = expand(st, self.variables)
                except SotError as e:
                    raise self.as_sot_error(e, st.loc) from None
                self.run_command(st)

    def _define(self, proc: ProcDef) -> None:
        name = proc.name.text
        if name in B.BUILTINS:
            raise self.error(f"cannot define procedure '{name}': it is the name of a builtin", proc.loc)
        self.procs[name] = proc

    def run_command(self, cmd: Command) -> None:
        """One command, every failure turned into a located SotError."""
        self.current_command = cmd  # `run` / `import` resolve names next to the file that contains them
        try:
            self._dispatch(cmd)
        except Exception as e:
            raise self.as_sot_error(e, cmd.loc, cmd.head.text) from None

    def as_sot_error(self, e: Exception, loc: Loc | None, what: str = "") -> SotError:
        """Any failure of a command or a computation, as the located message a user reads."""
        if isinstance(e, SotError):
            if e.loc is None:
                e.loc = loc
            if e.source_line is None:
                e.source_line = self.source_line(e.loc)
            return e
        if isinstance(e, RecursionError):
            return self.error("too deep: a procedure calls itself without end, or signals form a loop", loc)
        if isinstance(e, (ArgError, ValueError, KeyError, IndexError, ArithmeticError, np.linalg.LinAlgError,
                          OSError)):
            msg = str(e) if not isinstance(e, KeyError) else f"missing {e}"
            if isinstance(e, OSError) and e.filename:
                msg = f"{e.strerror}: '{e.filename}'"
            return self.error(msg, loc)
        # a bug in an entity must not reach the user as a traceback
        if os.environ.get("SOTSHELL_DEBUG"):
            traceback.print_exception(e)
        return self.error(f"internal error{f' in {what!r}' if what else ''}: {type(e).__name__}: {e} "
                          f"(set SOTSHELL_DEBUG=1 to see where)", loc)

    def _dispatch(self, cmd: Command) -> None:
        head = cmd.head.text
        proc = self.procs.get(head)
        if proc is not None:
            return self._call(proc, cmd)
        ename, dot, word = head.partition(".")
        if dot:
            if ename.lower() == "pool":
                spec = B.POOL_COMMANDS.get(word) or B.POOL_COMMANDS.get(word.lower())
                if spec is None:
                    raise self.error(f"Pool has no command '{word}'{did_you_mean(word, B.POOL_COMMANDS)}", cmd.loc)
                return self._emit_result(spec.fn(self, *spec.bind(cmd.args, self.pool, cmd.loc, "Pool.")))
            entity = self.pool.entities.get(ename)
            if entity is None:
                raise self.error(f"entity '{ename}' does not exist{did_you_mean(ename, self.pool.entities)}",
                                 cmd.head.loc)
            spec = entity.commands().get(word)
            if spec is not None:
                args = spec.bind(cmd.args, self.pool, cmd.loc, f"{ename}.")
                return self._emit_result(spec.fn(entity, *args))
            try:
                sig = entity.signal(word)  # the old and new spellings of `in`/`sin`, `out`/`sout` included
            except ArgError:
                sig = None
            if sig is not None:
                return self._print_signal(sig, cmd)
            names = list(entity.commands()) + list(entity.signals)
            raise self.error(f"entity '{ename}' ({entity.class_name}) has no command or signal '{word}'"
                             f"{did_you_mean(word, names)}; see '{ename}.help'", cmd.head.loc)
        spec = B.BUILTINS.get(head)
        if spec is None:
            raise self.error(f"unknown command '{head}'{did_you_mean(head, list(B.BUILTINS) + list(self.procs))}"
                             f"; type 'help' for the list", cmd.head.loc)
        args = spec.bind(cmd.args, self.pool, cmd.loc)
        return self._emit_result(spec.fn(self, *args))

    def _emit_result(self, result: Any) -> None:
        if result is not None and result != "":
            self._emit(str(result))

    def _print_signal(self, sig: Signal, cmd: Command) -> None:
        if len(cmd.args) > 1:
            raise self.error(f"a signal print takes at most one argument (the time), got {len(cmd.args)}",
                             cmd.args[1].loc)
        t = self.pool.time
        if cmd.args:
            try:
                t = int(cmd.args[0].text)
            except ValueError:
                raise self.error(f"expected a time (an integer tick) after {sig.fullname}, got "
                                 f"'{cmd.args[0].text}'", cmd.args[0].loc) from None
        value = sig.refresh(t)
        self._emit(B.format_value(self.pool, sig, value))

    def _call(self, proc: ProcDef, cmd: Command) -> None:
        if len(cmd.args) != len(proc.params):
            raise self.error(f"procedure '{proc.name.text}' takes {len(proc.params)} argument"
                             f"{'s' if len(proc.params) != 1 else ''} ({' '.join(proc.params) or 'none'}), "
                             f"got {len(cmd.args)}", cmd.loc)
        if self._depth > 200:
            raise RecursionError
        mapping = dict(zip(proc.params, cmd.args))
        self._depth += 1
        try:
            for st in proc.body:
                self.run_statement(st.substitute(mapping) if mapping else st)
        finally:
            self._depth -= 1

    # -- errors ------------------------------------------------------------------------------------------
    def source_line(self, loc: Loc | None) -> str | None:
        if loc is None:
            return None
        lines = self.sources.get(loc.filename)
        if lines and 0 < loc.line <= len(lines):
            return lines[loc.line - 1]
        return None

    def error(self, message: str, loc: Loc | None) -> SotError:
        return SotError(message, loc, self.source_line(loc))

    # -- completion (used by the prompt) -----------------------------------------------------------------
    def complete(self, line: str) -> list[str]:
        """Candidates for the last word of `line`."""
        words = line.split()
        if line.endswith(" ") or not words:
            words.append("")
        word = words[-1]
        if len(words) == 1:
            if "." in word:
                ename, _, rest = word.partition(".")
                if ename.lower() == "pool":
                    return [f"{ename}.{c}" for c in B.POOL_COMMANDS if c.startswith(rest)]
                e = self.pool.entities.get(ename)
                if e is None:
                    return []
                names = sorted(set(e.commands()) | set(e.signals))
                return [f"{ename}.{n}" for n in names if n.startswith(rest)]
            cands = list(B.BUILTINS) + list(self.procs) + [n + "." for n in self.pool.entities] + ["Pool."]
            return sorted(c for c in cands if c.startswith(word))
        head = words[0]
        if "." in head:
            ename, _, cmdname = head.partition(".")
            e = self.pool.entities.get(ename)
            spec = e.commands().get(cmdname) if e is not None else None
        else:
            spec = B.BUILTINS.get(head)
        if spec is None:
            return self.pool.complete_signal(word) if "." in word else []
        return spec.complete(len(words) - 2, word, self.pool)


def _robot_variables(robot: str) -> dict[str, str]:
    """`$robot`, and the step plan of the robot's `[walking]` table (`$step_length`, `$step_width`,
    `$side_step_width`): a demo that writes its steps with them walks every robot at its own scale."""
    from ..robot.description import load_description

    out = {"robot": robot}
    try:
        walking = dict(load_description(robot).walking)
    except (ValueError, OSError):  # the robot's own error comes when a robot entity is made
        return out
    for key in ("step_length", "step_width", "side_step_width"):
        if key in walking:
            out[key] = f"{walking[key]:.12g}"
    return out
