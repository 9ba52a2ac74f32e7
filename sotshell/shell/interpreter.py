"""The tree-walking interpreter: statements -> builtins, procedures, entity commands and signal prints.

A script stops at its first error with a located message; at the prompt the error is shown and the
session goes on. A failing command leaves the graph as it was (commands check before they change anything).
"""

from __future__ import annotations

import contextlib
import os
import threading
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ArgError, ExitRequest, Loc, SotError, did_you_mean
from ..graph.plugins import PluginRegistry
from ..graph.pool import Pool
from ..graph.session import Session
from ..graph.signal import CHANGES, EntityBug, Signal
from ..language.parser import Command, ForLoop, ProcDef, Statement, Token, parse_script, read_source
from ..language.variables import expand
from . import builtins as B
from . import registry as R
from .guard import run_watched
from .registry import BUILTINS, heads, may_define, resolve


#: With a sink (the command line prints as it goes), what `execute` keeps of the printed text to return it:
#: its last characters, up to this many (a `for` loop of 10^8 echoes would otherwise keep them all).
MAX_KEPT_OUTPUT = 1 << 20


class Interpreter:
    """A SoT shell session: the pool of entities, the procedures, the import path.

    `execute(text)` runs one or many lines and returns what a user would see printed.
    `sink`, when given, receives each printed text as it comes (the command line prints live); `execute` then
    returns only the last MAX_KEPT_OUTPUT characters of it.
    """

    def __init__(self, robot: str | None = None, *, sink: Callable[[str], None] | None = None,
                 settings: dict[str, Any] | None = None, session: Session | None = None,
                 variables: dict[str, Any] | None = None) -> None:
        """`session` (or, the same given as a dictionary, `settings`: realtime, viewer, record, progress)
        carries the command line's choices to the entities; `robot` names the model; `variables` are the
        script variables (`$name`: `--param`, a sweep)."""
        session = session if session is not None else Session()
        opts = dict(settings or {})
        for key in ("realtime", "viewer", "record"):
            if key in opts:
                setattr(session, key, opts[key])
        if opts.get("progress"):
            from .progress import tick_progress

            session.progress = tick_progress
        session.robot = robot or opts.get("robot") or session.robot or "talos"
        session.emit = self._emit
        session.compile_line = self._compile_line
        session.where = self._where
        session.procedures = lambda: list(self.procs)
        session.shell = self  # (what a server started by an entity serves: the services come from above)
        self.session = session
        self.pool = Pool(session)
        self.pool.emit = self._emit
        self.plugins = PluginRegistry(self.pool)
        from ..library import register_library

        register_library(self.pool.factory)
        self.procs: dict[str, ProcDef] = {}
        # `$name` in a script: given by `--param` / a sweep, or a script's own `param name default`
        self.variables: dict[str, str] = _robot_variables(self.session.robot)
        self.variables.update({k: str(v) for k, v in (variables or {}).items()})
        # an unknown `$name` is an error once variables were given or declared (`param`); before, it is text,
        # as in the 2010 language (its scripts kept cmake's placeholders: `loadPlugin dynamic${DYN_LIB_EXT}`)
        self.strict_variables = bool(variables)
        self.sources: dict[str, list[str]] = {}
        self.import_paths: list[str] = [os.getcwd()]
        self.imported: set[str] = set()
        self.prompt = "sot> "
        self.sink = sink
        self.current_command: Command | None = None
        self._out = threading.local()
        self._depth = 0
        # `value`'s reads: ref -> (CHANGES[0], pool.time, value) when it was read (an entity or a signal made
        # or removed counts as a change: `Pool.names_changed`)
        self._reads: dict[str, tuple[int, int, Any]] = {}
        self._closed = False

    # -- output ------------------------------------------------------------------------------------------
    def _emit(self, text: str) -> None:
        out = self._out
        buf = getattr(out, "buf", None)
        printed = self.sink is not None and not getattr(out, "quiet", False)
        if buf is not None:
            buf.append(text)
            if printed:  # printed already: keep only the end of it (a long loop's output)
                out.size += len(text)
                if out.size > MAX_KEPT_OUTPUT:
                    self._trim(buf)
        if printed:
            self.sink(text)

    def _trim(self, buf: list[str]) -> None:
        """Drop the oldest printed texts, so that what `execute` returns stays under MAX_KEPT_OUTPUT."""
        size = self._out.size
        drop = 0
        while drop < len(buf) - 1 and size > MAX_KEPT_OUTPUT // 2:
            size -= len(buf[drop])
            drop += 1
        del buf[:drop]
        self._out.size = size

    # -- entry points ------------------------------------------------------------------------------------
    def execute(self, text: str, filename: str = "<input>") -> str:
        """Run the lines of `text`; raise SotError at the first error; return the printed output."""
        own = getattr(self._out, "buf", None) is None
        if own:
            self._out.buf = []
            self._out.size = 0
        try:
            self._run_text(text, filename)
            return "\n".join(self._out.buf)
        finally:
            if own:
                self._out.buf = None

    @contextlib.contextmanager
    def guarded(self, guard: Callable[[Interpreter, Command], None]) -> Iterator[list[str]]:
        """Within this block, this thread's commands pass `guard(self, cmd)` first (it raises to refuse one,
        procedure bodies and `try` included) and print only into the list yielded, not to the sink (even
        what was printed before an error): what a remote client runs."""
        out = self._out
        old = getattr(out, "guard", None), getattr(out, "quiet", False), getattr(out, "buf", None)
        out.guard, out.quiet, out.buf = guard, True, []
        try:
            yield out.buf
        finally:
            out.guard, out.quiet, out.buf = old

    # -- the end of a session ------------------------------------------------------------------------------
    def finish(self, warn: Callable[[str], None] | None = None) -> None:
        """The session ends: each entity completes what is in flight (a background loop, a video) before the
        run summary is read. A failure is said to `warn` (or dropped): it must not hide the run's result."""
        for e in list(self.pool.entities.values()):
            try:
                e.finish()
            except Exception as exc:  # noqa: BLE001 - the run's own result must not be hidden
                if warn is not None:
                    warn(f"finishing {e.name}: {exc}")

    def close(self, warn: Callable[[str], None] | None = None) -> None:
        """Release what the session holds: each entity's threads, files and simulators (`on_destroy`), then
        the session's services (a server, a viewer). The one end of a session, the command line's and a
        sweep run's; a second call does nothing."""
        if self._closed:
            return
        self._closed = True
        for e in list(self.pool.entities.values()):
            try:
                e.on_destroy()
            except Exception as exc:  # noqa: BLE001 - closing must not hide the run's own result
                if warn is not None:
                    warn(f"closing {e.name}: {exc}")
        try:
            self.session.close()
        except Exception as exc:  # noqa: BLE001
            if warn is not None:
                warn(f"closing the session's services: {exc}")

    def run_file(self, path: str | os.PathLike[str]) -> str:
        p = Path(path)
        if not p.is_file():
            raise SotError(f"script '{path}' does not exist")
        return self.execute(read_source(p), str(path))

    def value(self, ref: str, time: int | None = None) -> Any:
        """The value of `entity.signal`, recomputed at `time` (default: now); a float or a numpy array.

        An array is a read-only snapshot, the caller's to keep: no later tick or command changes it (copy it
        to modify it). Read again while nothing changed (the same clock, no set, plug, tick or entity made
        since), the same snapshot is returned without the lock: a name lookup and two comparisons. A tick
        moves the clock first and a command counts its first change before anything else, so a snapshot
        returned that way is the value at the time of the call even while a background loop runs."""
        hit = self._reads.get(ref)
        if hit is not None and hit[0] == CHANGES[0] and hit[1] == self.pool.time and (time is None or time == hit[1]):
            return hit[2]
        return self._read_value(ref, time)

    def _read_value(self, ref: str, time: int | None) -> Any:
        """`value` under the lock: the read, its snapshot, kept for the next read at the same time."""
        pool = self.pool
        with pool.lock:
            try:
                sig = pool.signal(ref)
                v = self.read(sig, time)
            except Exception as e:
                raise self.as_sot_error(e, None, ref) from None
            if isinstance(v, np.ndarray):
                v = v.copy()
                v.flags.writeable = False
            if time is None or time == pool.time:
                self._reads[ref] = (CHANGES[0], pool.time, v)
        return v

    def _where(self) -> str | None:
        cmd = self.current_command
        return str(cmd.loc) if cmd is not None else None

    def read(self, sig: Signal, time: int | None = None) -> Any:
        """A user's read of `sig` at `time` (default: now), the one path of `value`, printing `e.sig [t]` and
        `compute`. A time after the robot's clock is read at the clock, said in a note: a signal computed ahead
        would keep that time and ignore its inputs until the robot reached it (2010 scripts `compute` signals
        ahead of a robot that has not moved yet). Without a robot, the time read at is the clock: it moves
        forward to that time."""
        pool = self.pool
        t = pool.time if time is None else time
        if t > pool.time:
            robots = [e.name for e in pool.entities.values() if e.kind == "device"]
            if robots:
                pool.session.note(f"time {t} is after the robot's clock ({robots[0]} is at {pool.time}): "
                                  f"{sig.fullname} read at {pool.time} (a signal computed ahead would ignore its "
                                  f"inputs until the robot got there)")
                return sig.refresh(pool.time)
            before, pool.time = pool.time, t
            try:
                return sig.refresh(t)
            except BaseException:  # a failed read leaves the clock where it was
                pool.time = before
                raise
        return sig.refresh(t)

    def _compile_line(self, line: str, name: str) -> Callable[[], None]:
        """A line of script as a callable that runs it (the robot's periodic commands): parsed once, now."""
        from ..language.parser import parse

        statements = parse(line, name)
        self.sources[name] = [line]

        def run() -> None:
            for st in statements:
                self.run_statement(st)

        return run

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
                    st = expand(st, self.variables, self.strict_variables)
                except SotError as e:
                    raise self.as_sot_error(e, st.loc) from None
                self.run_command(st)

    def _define(self, proc: ProcDef) -> None:
        name = proc.name.text
        if name in BUILTINS:
            if not may_define(name):
                raise self.error(f"cannot define procedure '{name}': it is the name of a builtin", proc.loc)
            if name not in self.procs:
                self._emit(f"{proc.name.loc}: note: procedure '{name}' hides the builtin '{name}' (a sotshell "
                           f"addition the 2010 shell did not have)")
        self.procs[name] = proc

    def run_command(self, cmd: Command) -> None:
        """One command, every failure turned into a located SotError."""
        self.current_command = cmd  # `run` / `import` resolve names next to the file that contains them
        try:
            guard = getattr(self._out, "guard", None)
            if guard is not None:
                guard(self, cmd)
            self._dispatch(cmd)
        except ExitRequest:
            raise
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
            return self.error("too deep: a procedure calls itself without end", loc)
        if isinstance(e, EntityBug):  # a bug in an entity's computation: named, not dressed as a mistake
            if os.environ.get("SOTSHELL_DEBUG"):
                traceback.print_exception(e.error)
            return self.error(f"{e} (set SOTSHELL_DEBUG=1 to see where)", loc)
        if isinstance(e, (ArgError, ValueError, ArithmeticError, np.linalg.LinAlgError, OSError)):
            msg = str(e)
            if isinstance(e, OSError) and e.filename:
                msg = f"{e.strerror}: '{e.filename}'"
            return self.error(msg, loc)
        # a bug in an entity must not reach the user as a traceback
        if os.environ.get("SOTSHELL_DEBUG"):
            traceback.print_exception(e)
        return self.error(f"internal error{f' in {what!r}' if what else ''}: {type(e).__name__}: {e} "
                          f"(set SOTSHELL_DEBUG=1 to see where)", loc)

    def _dispatch(self, cmd: Command) -> None:
        r = resolve(cmd.head.text, self.procs, self.pool.entities)
        if r.kind == R.PROCEDURE:
            return self._call(self.procs[r.head], cmd)
        if not r.known:
            head = r.head
            if r.kind == R.NO_BUILTIN and head.endswith("()") and head[:-2] in self.procs:  # 2010 failed here too
                raise self.error(f"unknown command '{head}': a name is looked up whole, parentheses included "
                                 f"(2010's shell: 'Unknown function'); 'proc {head}' defines '{head}', and the "
                                 f"procedure here is '{head[:-2]}': call '{head[:-2]}'", cmd.head.loc)
            raise self.error(r.problem, cmd.head.loc)
        spec = r.spec
        if r.kind == R.POOL:
            assert spec is not None
            return self._emit_result(spec.fn(self, *spec.bind(cmd.args, self.pool, cmd.loc, "Pool.")))
        if r.kind == R.SIGNAL:
            entity = self.pool.entities[r.entity]
            try:
                sig = entity.signal(r.member)  # the old and new spellings of `in`/`sin`, `out`/`sout` included
            except ArgError:
                names = list(entity.commands()) + list(entity.signals)
                raise self.error(f"entity '{r.entity}' ({entity.class_name}) has no command or signal "
                                 f"'{r.member}'{did_you_mean(r.member, names)}; see '{r.entity}.help'",
                                 cmd.head.loc) from None
            return self._print_signal(sig, cmd)
        assert spec is not None
        if r.kind == R.COMMAND:
            entity = self.pool.entities[r.entity]
            args = spec.bind(cmd.args, self.pool, cmd.loc, f"{r.entity}.")
            return self._emit_result(run_watched(self.pool, spec, lambda: spec.fn(entity, *args)))
        args = spec.bind(cmd.args, self.pool, cmd.loc)
        return self._emit_result(run_watched(self.pool, spec, lambda: spec.fn(self, *args)))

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
        value = self.read(sig, t)
        self._emit(B.format_value(self.pool, sig, value))

    def _call(self, proc: ProcDef, cmd: Command) -> None:
        if not proc.params and len(cmd.args) == 1 and cmd.args[0].text == "()":
            cmd = Command(cmd.head, ())  # `resettr ()`: 2010 read a procedure's parameters only, ignoring the rest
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
        """Candidates for the last word of `line`: a head (`registry.heads`), or an argument of the command
        the head resolves to (from its declaration)."""
        words = line.split()
        if line.endswith(" ") or not words:
            words.append("")
        word = words[-1]
        if len(words) == 1:
            return heads(word, self.procs, self.pool.entities)
        spec = resolve(words[0], self.procs, self.pool.entities).spec
        if spec is None:
            return self.pool.complete_signal(word) if "." in word else []
        return spec.complete(len(words) - 2, word, self.pool, words[1:-1])


def _robot_variables(robot: str) -> dict[str, str]:
    """`$robot`, and the step plan of the robot's `[walking]` table (`$step_length`, `$step_width`,
    `$side_step_width`, and its timing `$single_support`, `$double_support`, else the pattern generator's
    defaults): a demo that writes its steps with them walks every robot at its own scale, and a sweep can
    change them (`--param single_support=0.6`)."""
    from ..robots.description import load_description
    from ..walking.parameters import PARAMETERS

    out = {"robot": robot}
    try:
        walking = dict(load_description(robot).walking)
    except (ValueError, OSError):  # the robot's own error comes when a robot entity is made
        return out
    for key in ("step_length", "step_width", "side_step_width"):
        if key in walking:
            out[key] = f"{walking[key]:.12g}"
    for key in ("single_support", "double_support"):
        out[key] = f"{walking.get(key, PARAMETERS[key].default):.12g}"
    return out
