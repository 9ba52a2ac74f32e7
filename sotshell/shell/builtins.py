"""The builtin commands of the shell (`new`, `plug`, `set`, `run`, ...), each declared once with typed
arguments and its properties (`reads_only`, `shadowable`, `creates`...): they are registered in
`shell/registry.py`, which the interpreter's dispatch, `help`, tab completion, `--check` and the remote policy
read. The 2010 shell's own builtins are in `builtins_2010.py`, declared the same way."""

from __future__ import annotations

import time as _time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ArgError, ExitRequest, SotError, did_you_mean
from ..graph.commands import Arg, ClassArg, Double, EntityArg, Int, Literal, PathArg, SignalArg, Text, Word
from ..graph import types
from ..graph.pool import Pool
from ..graph.signal import Input, Output, Signal
from ..tools.writegraph import write_graph
from ..language.literals import Flags, parse_flags
from ..language.parser import decode_source, read_source, split_lines
from . import builtins_2010  # noqa: F401 - (the 2010 shell's builtins, declared there with @builtin)
from .guard import check_destroy
from .reference import signal_lines
from . import registry as R
from .registry import (BUILTINS, POOL_COMMANDS, ImportDirArg, PluginArg, ScriptArg, Shell, builtin, pool_command,
                       resolve)

if TYPE_CHECKING:
    from ..language.parser import Command, Token


def format_value(pool: Pool, sig: Signal, value: Any) -> str:
    """A value as printed: the literal form (`sot`, re-readable; matlab, simple: matrices only), or numpy's
    aligned columns (`dispmat numpy`, the prompt's default); `precision N` rounds to N significant digits."""
    if value is None:
        return "(no value yet)"
    prec = pool.precision
    if isinstance(value, np.ndarray) and value.dtype.kind == "f":
        if pool.matrix_style == "numpy":
            return np.array2string(value, precision=prec or 6, suppress_small=True, max_line_width=100,
                                   threshold=10_000, floatmode="maxprec")
        if prec is not None:  # (rounded to `prec` significant digits, so that repr prints no more)
            value = np.array([float(f"{x:.{prec}g}") for x in value.ravel()]).reshape(value.shape)
    elif isinstance(value, float) and prec is not None:
        value = float(f"{value:.{prec}g}")
    return sig.stype.format(value, pool.matrix_style if pool.matrix_style != "numpy" else "sot")


def parse_signal_value(pool: Pool, sig: Signal, tok: Token) -> Any:
    try:
        return sig.stype.parse(tok.text, pool)
    except ArgError as e:
        raise SotError(f"cannot set {sig.describe()}: {e}", tok.loc) from None


# -- entities --------------------------------------------------------------------------------------------

@builtin("new", Arg("class", ClassArg()), Arg("name", Word()), creates="name",
         help="Create an entity of a registered class.")
def new(it: Shell, class_name: str, name: str) -> str | None:
    from ..graph.names_2010 import LAB_CLASSES_2010

    if class_name in LAB_CLASSES_2010 and not it.pool.factory.has(class_name):
        return _located(it, f"note: HRP-2 experiments: '{class_name}' was a class of the laboratory's own plugins "
                            f"(not of the Stack of Tasks): it is not in sotshell, '{name}' is not created")
    it.pool.create(class_name, name)
    return None


class EntityOrAll(EntityArg):
    """An entity, or `all` (when no entity is named so)."""

    name = "entity|all"

    def parse(self, tok, pool):
        if tok.text == "all" and "all" not in pool.entities:
            return None
        return super().parse(tok, pool)

    def complete(self, prefix, pool):
        return super().complete(prefix, pool) + (["all"] if "all".startswith(prefix) else [])


@builtin("destroy", Arg("entity", EntityOrAll()), destroys="entity",
         help="Delete an entity (its signals are unplugged everywhere); 'destroy all': every entity.")
def destroy(it: Shell, entity) -> None:
    if entity is None:
        return destroy_all(it)
    check_destroy(it.pool, entity)  # not what a running robot's control is computed from
    it.pool.destroy(entity.name)


def destroy_all(it: Shell) -> None:
    """Every entity, robots first (their loops stop), then the others, last created first."""
    entities = list(it.pool.entities.values())
    for e in sorted(entities, key=lambda e: e.kind != "device"):
        if e.name in it.pool.entities:
            it.pool.destroy(e.name)


@builtin("reset", destroys="*", shadowable=True,
         help="Start again: destroy every entity, forget procedures and imports, time back to 0.")
def reset(it: Shell) -> None:
    destroy_all(it)
    it.procs.clear()
    it.imported.clear()
    it.pool.time = 0


@builtin("exit", Arg("status", Int(0, 255), default=0), aliases=("quit",), reads_only=True,
         help="Leave sotshell (at the prompt, in a script or a -c line), with an exit status (default 0).")
def exit_(it: Shell, status: int) -> None:
    raise ExitRequest(status)


@builtin("ls", reads_only=True, shadowable=True, help="Every entity, as name (Class): the same as Pool.list.")
def ls(it: Shell) -> str:
    return pool_list(it)


@builtin("show", Arg("signal", SignalArg()), Arg("time", Int(), default=None), reads_only=True, shadowable=True,
         help="Print a signal's value with the time it is of (recomputed at TIME, default now).")
def show(it: Shell, sig: Signal, t: int | None) -> str:
    value = it.read(sig, t)  # (a time after the robot's clock is read at the clock, as for every read)
    return f"{sig.fullname} at t = {sig.time}: {format_value(it.pool, sig, value)}"


@builtin("plug", Arg("source", SignalArg(offer="out")), Arg("input", SignalArg("in")),
         help="Feed an input from a signal (one source per input; a new plug replaces the old one).")
def plug(it: Shell, source: Signal, target: Input) -> None:
    target.plug(source)


@builtin("unplug", Arg("input", SignalArg("in")), help="Remove the source of an input.")
def unplug(it: Shell, target: Input) -> None:
    target.unplug()


@builtin("set", Arg("signal", SignalArg()), Arg("value", Literal(), default=None),
         help="Give a signal a constant value (an input is then autoplugged; an output becomes constant). "
              "An entity input (a feature's sdes) set to nothing is cleared, as 2010's `set p3.sdes` did.")
def set_(it: Shell, sig: Signal, tok: Token | None) -> None:
    if tok is None:
        if isinstance(sig, Input) and sig.stype is types.ENTITY:
            sig.unplug()
            return
        raise ArgError(f"set {sig.fullname}: missing VALUE (a {sig.stype.name}); usage: set SIGNAL VALUE")
    value = parse_signal_value(it.pool, sig, tok)
    try:
        if isinstance(sig, Input):
            sig.set_value(value, it.pool.time)
        elif getattr(sig.entity, "set_output", None) is not None and sig.entity.set_output(sig, value):
            pass  # an output the entity itself sets (a robot's state: its size and values checked there)
        else:
            assert isinstance(sig, Output)
            sig.set_constant(sig.stype.check(value), it.pool.time)
    except ArgError as e:
        raise SotError(f"cannot set {sig.fullname}: {e}", tok.loc) from None


@builtin("get", Arg("signal", SignalArg()), reads_only=True, help="Print the signal's current value (no recompute).")
def get(it: Shell, sig: Signal) -> str:
    return f"{sig.fullname} = {format_value(it.pool, sig, sig.value)}"


@builtin("compute", Arg("signal", SignalArg()), Arg("time", Int(), default=None), reads_only=True,
         help="Recompute the signal at a time (default: now).")
def compute(it: Shell, sig: Signal, t: int | None) -> None:
    it.read(sig, t)


@builtin("freeze", Arg("input", SignalArg("in")), help="Keep the input's current value as a constant and unplug it.")
def freeze(it: Shell, sig: Input) -> None:
    value = sig.refresh(it.pool.time)
    sig.set_value(sig.stype.copy(value), it.pool.time)


@builtin("copy", Arg("source", SignalArg()), Arg("input", SignalArg("in")), help="Copy a value once.")
def copy(it: Shell, src: Signal, dst: Input) -> None:
    if not dst.stype.accepts(src.stype):
        raise ArgError(f"cannot copy {src.describe()} into {dst.describe()}: types differ")
    dst.set_value(src.stype.copy(src.refresh(it.pool.time)), it.pool.time)


@builtin("squeeze", Arg("input", SignalArg("in")), Arg("x_input", SignalArg("in")), Arg("x_output", SignalArg()),
         help="Insert an entity between an input and its current source.")
def squeeze(it: Shell, main_in: Input, x_in: Input, x_out: Signal) -> None:
    src = main_in.source
    if src is None:
        raise ArgError(f"{main_in.fullname} has no source to squeeze an entity in front of")
    if not x_in.stype.accepts(src.stype) or not main_in.stype.accepts(x_out.stype):
        raise ArgError(f"cannot squeeze {x_out.entity.name}: {src.describe()} -> {x_in.describe()} / "
                       f"{x_out.describe()} -> {main_in.describe()} types differ")
    old_source = x_in.source
    old_value = x_in.value if old_source is None and x_in.is_set else None
    x_in.plug(src)
    try:
        main_in.plug(x_out)  # refused when x_out depends on main_in: a loop
    except ArgError:  # leave x_in as it was: its old source or constant, or unset
        if old_source is not None:
            x_in.plug(old_source)
        elif old_value is not None:
            x_in.set_value(old_value, it.pool.time)
        else:
            x_in.unplug()
        raise


@builtin("signalTime", Arg("signal", SignalArg()), reads_only=True,
         help="Print the time of the signal's last evaluation.")
def signal_time(it: Shell, sig: Signal) -> str:
    return str(sig.time)


@builtin("setflag", Arg("signal", SignalArg()), Arg("flags", Word()),
         help="Set flags: a literal, or '&F' / '|F' combined with the current value (F: a 0/1 literal, or an index "
              "or range as 2010 read it: '|29', '&2:5', '|!3:').")
def setflag(it: Shell, sig: Signal, expr: str) -> None:
    if sig.stype.name != "flags":
        raise ArgError(f"{sig.describe()} does not hold flags")
    if expr[:1] in "&|":
        current = sig.refresh(it.pool.time) if (not isinstance(sig, Input) or sig.is_set) else Flags.all()
        rest = expr[1:]
        # (2010's Flags read an index or a Matlab range after & and |, `setflag gripdes.selec |29`: anything but a
        # literal of 0s and 1s is read so, as `#29`)
        if rest and not rest.startswith(("#", "...")) and set(rest) - {"0", "1"}:
            rest = "#" + rest
        other = parse_flags(rest)
        value = current & other if expr[0] == "&" else current | other
    else:
        value = parse_flags(expr)
    if isinstance(sig, Input):
        sig.set_value(value, it.pool.time)
    else:
        sig.set_constant(value, it.pool.time)


# -- scripts and plugins ---------------------------------------------------------------------------------

def _run_path(it: Shell, path: Path) -> None:
    language = R.script_language(path)  # (a `.py` script of dynamic-graph-python's API: docs/python.md)
    if language is not None:
        language.run(it, path)
        return
    it._run_text(read_source(path), str(path))


def _caller_file(it: Shell) -> str | None:
    """The file whose command names the script (`run` / `import` look next to it first)."""
    cmd = it.current_command
    return cmd.loc.filename if cmd is not None else None


_RUN = ScriptArg()
_IMPORT = ScriptArg(with_cwd=False)


@builtin("run", Arg("file", _RUN), runs_commands=True, help="Execute a script file.")
def run(it: Shell, name: str) -> None:
    _run_path(it, _RUN.find(name, _caller_file(it), it.import_paths))


@builtin("import", Arg("name", _IMPORT), runs_commands=True, help="Run a script from the import path, at most once.")
def import_(it: Shell, name: str) -> None:
    path = _IMPORT.find(name, _caller_file(it), it.import_paths).resolve()
    if str(path) in it.imported:
        return
    it.imported.add(str(path))
    _run_path(it, path)


@builtin("pushImportPaths", Arg("dir", ImportDirArg()), reads_only=True,
         help="Add a directory in front of the import path.")
def push_import_paths(it: Shell, d: str) -> None:
    if not Path(d).is_dir():
        raise ArgError(f"'{d}' is not a directory")
    it.import_paths.insert(0, str(Path(d).resolve()))


@builtin("popImportPaths", reads_only=True, help="Remove the directory added last to the import path.")
def pop_import_paths(it: Shell) -> None:
    if len(it.import_paths) <= 1:
        raise ArgError("the import path has no pushed directory to pop")
    it.import_paths.pop(0)


@builtin("loadPlugin", Arg("name", PluginArg()), Arg("dir", PathArg(), default=None),
         help="Load a plugin: a Python module or .py file providing entity classes (old .so names: built in).")
def load_plugin(it: Shell, name: str, directory: str | None) -> str:
    return _located(it, it.plugins.load(name, directory))


def _located(it: Shell, message: str) -> str:
    """A plugin's note, at the command that loaded it."""
    cmd = it.current_command
    return f"{cmd.loc}: {message}" if message.startswith("note:") and cmd is not None else message


@builtin("unloadPlugin", Arg("name", Word()), help="Unload a plugin (refused while entities of its classes exist).")
def unload_plugin(it: Shell, name: str) -> str:
    return it.plugins.unload(name)


#: The largest list of plugins `loadPlugins` reads.
MAX_LIST_BYTES = 1 << 20


@builtin("loadPlugins", Arg("listfile", PluginArg(listed=True)), Arg("dir", PathArg(), default=None),
         help="Load every plugin named in a file (one per line).")
def load_plugins(it: Shell, listfile: str, directory: str | None) -> str:
    p = Path(listfile)
    if not p.is_file():  # (a device such as /dev/full or /dev/zero would be read forever)
        raise ArgError(f"'{listfile}' is not a file (loadPlugins reads a list of plugin names, one a line)")
    with p.open("rb") as f:
        data = f.read(MAX_LIST_BYTES + 1)
    if len(data) > MAX_LIST_BYTES:
        raise ArgError(f"'{listfile}' is larger than {MAX_LIST_BYTES // 1024} KB: not a list of plugin names")
    names = [ln.split("#")[0].strip() for ln in split_lines(decode_source(data, listfile))]
    return "\n".join(m for m in (_located(it, it.plugins.load(n, directory)) for n in names if n) if m)


@builtin("displayPlugins", reads_only=True, help="List the loaded plugins.")
def display_plugins(it: Shell) -> str:
    return "\n".join(f"{n}: {', '.join(c) if c else 'built in'}" for n, c in it.plugins.loaded.items()) \
        or "no plugin loaded (the built-in library is always there)"


@builtin("clearPlugin", Arg("class", ClassArg()), help="Remove a class from the factory.")
def clear_plugin(it: Shell, class_name: str) -> None:
    cls = it.pool.factory.lookup(class_name)
    users = [e.name for e in it.pool.entities.values() if type(e) is cls]
    if users:
        raise ArgError(f"cannot remove class '{class_name}': entities of it exist ({', '.join(users)})")
    it.pool.factory.unregister(class_name)


@builtin("factory", Arg("what", Word(), default="list"), reads_only=True, shadowable=True,
         help="factory list: the registered classes.")
def factory(it: Shell, what: str) -> str:
    if what != "list":
        raise ArgError(f"factory knows 'list', not '{what}'")
    return "\n".join(it.pool.factory.names())


# -- output and control ----------------------------------------------------------------------------------

@builtin("param", Arg("name", Word()), Arg("default", Text()), shadowable=True,
         help="Declare the script variable $name with a default value (--param name=VALUE or a sweep overrides it).")
def param(it: Shell, name: str, default: str) -> None:
    from ..language.variables import valid_name

    if not valid_name(name):
        raise ArgError(f"param: '{name}' is not a variable name (letters, digits and _, not starting with a digit)")
    it.variables.setdefault(name, default)
    it.strict_variables = True  # a script that declares its variables wants a typo in one to be an error


@builtin("echo", Arg("words", Text(), rest=True, default=()), reads_only=True, help="Print the words.")
def echo(it: Shell, words: list[str]) -> str:
    return " ".join(words)


def _inner_command(builtin: str, tokens: list[Token]) -> Command:
    """The command that `try` / `chrono` take as their arguments."""
    from ..language.parser import Command

    if not tokens:
        raise ArgError(f"{builtin} needs a command after it")
    return Command(tokens[0], tuple(tokens[1:]))


@builtin("try", raw=True, runs_commands=True, help="Run a command; on error print it and go on.")
def try_(it: Shell, tokens: list[Token]) -> None:
    inner = _inner_command("try", tokens)
    try:
        it.run_command(inner)
    except SotError as e:
        it._emit(e.format())


@builtin("chrono", raw=True, runs_commands=True, help="Run a command and print how long it took.")
def chrono(it: Shell, tokens: list[Token]) -> str:
    inner = _inner_command("chrono", tokens)
    t0 = _time.perf_counter()
    it.run_command(inner)
    return f"{(_time.perf_counter() - t0) * 1e3:.3f} ms"


@builtin("sleep", Arg("seconds", Double()), reads_only=True, help="Wait (a running loop keeps going).")
def sleep(it: Shell, seconds: float) -> None:
    if seconds < 0:
        raise ArgError(f"cannot sleep a negative time ({seconds})")
    it.pool.sleep_unlocked(seconds)  # a background loop keeps ticking meanwhile


@builtin("prompt", Arg("text", Text()), reads_only=True, help="Change the prompt.")
def prompt(it: Shell, text: str) -> None:
    it.prompt = text if text.endswith(" ") else text + " "


_STYLES = ("sot", "matlab", "simple", "numpy")


@builtin("dispmat", Arg("style", Word()), reads_only=True,
         help="Print style: sot (literals), matlab or simple (matrices), numpy (aligned columns; the prompt's).")
def dispmat(it: Shell, style: str) -> None:
    if style not in _STYLES:
        hint = did_you_mean(style, _STYLES)
        raise ArgError(f"dispmat knows {', '.join(_STYLES)}, not '{style}'{hint}")
    it.pool.matrix_style = style


@builtin("precision", Arg("digits", Int(0, 17), default=None), reads_only=True, shadowable=True,
         help="Digits of printed values: significant ones in the literal form, decimals with dispmat numpy "
              "(1-17; 0: all); no argument: show it.")
def precision(it: Shell, digits: int | None) -> str | None:
    if digits is None:
        return str(it.pool.precision or "all")
    it.pool.precision = digits or None
    return None


@builtin("writegraph", Arg("file", PathArg()), pool=True, reads_only=True, shadowable=True,
         help="Write the graph as Graphviz dot (.svg/.png render it).")
def writegraph(it: Shell, path: str) -> str:
    return write_graph(it.pool, path)


class HelpTopic(Word):
    """What `help` explains: a builtin, a procedure, an entity or a class (Tab completes them)."""

    name = "name"

    def complete(self, prefix: str, pool: Pool) -> list[str]:
        head, dot, member = prefix.partition(".")
        if dot:  # help ENTITY.<Tab>, help CLASS.<Tab>: the commands (and an entity's signals)
            ent = pool.entities.get(head)
            if ent is not None:
                names = set(ent.commands()) | set(ent.signals)
            elif pool.factory.has(head):
                names = set(pool.factory.lookup(head).commands())
            else:
                return []
            return sorted(f"{head}.{n}" for n in names if n.startswith(member))
        names = [*BUILTINS, *pool.entities, *pool.factory.names(), *pool.session.procedures()]
        return sorted({n for n in names if n.startswith(prefix)})


@builtin("help", Arg("name", HelpTopic(), default=None), reads_only=True,
         help="List the builtins, or explain a builtin, class, entity, ENTITY.COMMAND (pg.parsecmd) or ENTITY.SIGNAL.")
def help_(it: Shell, name: str | None) -> str:
    if name is None:
        lines = ["builtins:"]
        for key, spec in sorted(BUILTINS.items(), key=lambda kv: kv[0].lower()):
            if key != spec.name:  # an alias (quit): listed with its command
                continue
            lines.append(f"  {spec.usage() if not spec.raw else spec.name + ' COMMAND...':44} {spec.help}")
        lines += ["  proc NAME [PARAMS...] / -> body / endproc   define a procedure",
                  "  for VAR=FIRST:LAST COMMAND...              repeat a command",
                  ", ".join(f"Pool.{spec.usage()}" for k, spec in POOL_COMMANDS.items() if k == spec.name),
                  "Type 'help NAME' for a builtin, a class or an entity, and 'ENTITY.help'."]
        return "\n".join(lines)
    r = resolve(name, it.procs, it.pool.entities)  # what a line of that head would run
    if r.kind == R.PROCEDURE:
        p = it.procs[name]
        return f"procedure {name} {' '.join(p.params)} (defined at {p.loc})"
    if r.spec is not None:  # a builtin, Pool.COMMAND, ENTITY.COMMAND
        return r.spec.describe({R.POOL: "Pool.", R.COMMAND: f"{r.entity}."}.get(r.kind, ""))
    if name in it.pool.entities:
        return it.pool.entities[name]._help(None)
    head, dot, member = name.partition(".")
    if dot and member:  # help ENTITY.COMMAND, help CLASS.COMMAND, help ENTITY.SIGNAL
        return _help_member(it, head, member)
    if it.pool.factory.has(name):
        cls = it.pool.factory.lookup(name)
        lines = [f"class {name}{': ' + cls.doc if cls.doc else ''}", "commands:"]
        seen = set()
        for _key, spec in sorted(cls.commands().items()):
            if spec.name in seen:
                continue
            seen.add(spec.name)
            lines.append(f"  {spec.usage('.'):44} {spec.help}")
        return "\n".join(lines + signal_lines(it.pool.factory, name, it.session.robot))
    cands = list(BUILTINS) + list(it.pool.entities) + it.pool.factory.names()
    raise ArgError(f"no builtin, entity or class named '{name}'{did_you_mean(name, cands)}")


def _help_member(it: Shell, head: str, member: str) -> str:
    """A command of an entity or a class, or a signal of an entity, explained."""
    ent = it.pool.entities.get(head)
    if ent is not None:
        if member in ent.signals and member not in ent.commands():
            s = ent.signals[member]
            return f"{s.fullname}: {s.kind()} {s.stype.name}{' - ' + s.doc if s.doc else ''}"
        return ent._help(member)
    if it.pool.factory.has(head):
        cmds = it.pool.factory.lookup(head).commands()
        if member in cmds:
            return cmds[member].describe(f"{head}.")
        raise ArgError(f"class {head} has no command '{member}'{did_you_mean(member, cmds)}")
    cands = list(it.pool.entities) + it.pool.factory.names()
    raise ArgError(f"no entity or class named '{head}'{did_you_mean(head, cands)}")


# -- Pool.* ----------------------------------------------------------------------------------------------

@pool_command("list", help="Every entity, as name (Class).")
def pool_list(it: Shell) -> str:
    return "\n".join(f"{e.name} ({e.class_name})" for e in it.pool.entities.values())


@pool_command("listFeature", help="The features.")
def pool_list_feature(it: Shell) -> str:
    return "\n".join(e.name for e in it.pool.of_kind("feature"))


@pool_command("listTask", help="The tasks.")
def pool_list_task(it: Shell) -> str:
    return "\n".join(e.name for e in it.pool.of_kind("task"))


@pool_command("help", help="The commands of the pool.")
def pool_help(it: Shell) -> str:
    return "\n".join(f"Pool.{s.usage():30} {s.help}" for k, s in POOL_COMMANDS.items() if k == s.name)


