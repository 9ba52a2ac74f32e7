"""The one command registry: every builtin and `Pool.` command by name, and `resolve(head)`, what the head of a
line is. Dispatch (`Interpreter._dispatch`), completion (`Interpreter.complete`), `help`, `--check`
(`shell/check.py`) and the remote policy (`remote/policy.py`) all call `resolve`; none has a lookup of its own.

What is known of a command is in its declaration (`@builtin`, `@pool_command`, an entity's `@command`), never in
a list beside it: `reads_only` (it leaves the graph's signals and wiring as they were: the guard of a running
robot does not watch it), `runs_commands` (`run`, `try`: the commands it runs are watched one by one),
`shadowable` (a script's procedure may take its name), `creates` / `destroys` (the argument naming the entity
it makes or removes: `--check` follows them), and each argument's type (a `SignalArg` or an `EntityArg` names
an entity: `--check` checks it; a `PathArg` reads or writes a file: refused to a remote client).

The script finder (`find_script`) is here too: `run`, `import` and `--check` look for a file the same way.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from ..errors import ArgError, did_you_mean
from ..graph.commands import Arg, CommandSpec, PathArg, command

if TYPE_CHECKING:
    from ..graph.plugins import PluginRegistry
    from ..graph.pool import Pool
    from ..graph.session import Session
    from ..graph.signal import Signal
    from ..language.parser import Command

class Shell(Protocol):
    """What a builtin is given (its first argument): the interpreter as the builtins see it. The one shell is
    `shell/interpreter.py`'s `Interpreter`; the builtins need no more of it than this."""

    pool: Pool
    session: Session
    procs: dict[str, Any]
    plugins: PluginRegistry
    variables: dict[str, str]
    strict_variables: bool
    import_paths: list[str]
    imported: set[str]
    prompt: str
    current_command: Command | None

    def read(self, sig: Signal, time: int | None = None) -> Any: ...

    def run_command(self, cmd: Command) -> None: ...

    def _emit(self, text: str) -> None: ...

    def _run_text(self, text: str, filename: str) -> None: ...


#: The builtins and the `Pool.` commands, filled by their declarations (`@builtin`, `@pool_command` in
#: `shell/builtins.py` and `shell/builtins_2010.py`).
BUILTINS: dict[str, CommandSpec] = {}
POOL_COMMANDS: dict[str, CommandSpec] = {}


def builtin(name: str, *args: Arg, pool: bool = False, **kw: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Declare a builtin command (as `@command` does for an entity's: the same keywords, `reads_only`,
    `shadowable`, `creates`... included) and register it; `pool=True` also makes it a `Pool.` command."""
    declare = command(name, *args, **kw)

    def register(fn: Callable[..., Any]) -> Callable[..., Any]:
        fn = declare(fn)
        spec: CommandSpec = fn.__sot_command__  # type: ignore[attr-defined]
        for key in (spec.name, *spec.aliases):
            BUILTINS[key] = spec
        if pool:
            POOL_COMMANDS[spec.name] = POOL_COMMANDS[spec.name.lower()] = spec
        return fn

    return register


def pool_command(name: str, *args: Arg, **kw: Any) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Declare a `Pool.NAME` command (looked up as written or in lower case). Pool commands only read."""
    kw.setdefault("reads_only", True)
    declare = command(name, *args, **kw)

    def register(fn: Callable[..., Any]) -> Callable[..., Any]:
        fn = declare(fn)
        spec: CommandSpec = fn.__sot_command__  # type: ignore[attr-defined]
        POOL_COMMANDS[spec.name] = POOL_COMMANDS[spec.name.lower()] = spec
        return fn

    return register


# what a head is
PROCEDURE = "procedure"
POOL = "pool command"
COMMAND = "entity command"
SIGNAL = "signal print"  # ENTITY.WORD where WORD is no command: a signal (or a mistake) the caller looks up
BUILTIN = "builtin"
NO_ENTITY = "unknown entity"
NO_POOL_COMMAND = "unknown pool command"
NO_BUILTIN = "unknown command"


@dataclass(frozen=True)
class Resolved:
    """What the head of a line is, and what runs it: `spec` for a builtin, a Pool or an entity command;
    `entity` / `member` for ENTITY.WORD; `problem` (the message, with the closest name) when unknown."""

    kind: str
    head: str
    spec: CommandSpec | None = None
    entity: str = ""
    member: str = ""
    problem: str = ""

    @property
    def known(self) -> bool:
        return self.kind not in (NO_ENTITY, NO_POOL_COMMAND, NO_BUILTIN)


def resolve(head: str, procs: Collection[str], entities: Mapping[str, Any]) -> Resolved:
    """What `head` names, in a scope of procedure names and entities (name -> anything with `commands()`: an
    entity, its class, or None when its class is not known, as `--check` may have it): a procedure, a
    `Pool.` command, an entity's command, an entity's signal (a print), or a builtin; or what is unknown.

    The order is the language's: a procedure first (it may hide a builtin sotshell added), then ENTITY.WORD,
    then the builtins."""
    if head in procs:
        return Resolved(PROCEDURE, head)
    ename, dot, word = head.partition(".")
    if dot:
        if ename.lower() == "pool":
            spec = POOL_COMMANDS.get(word) or POOL_COMMANDS.get(word.lower())
            if spec is None:
                return Resolved(NO_POOL_COMMAND, head, entity=ename, member=word,
                                problem=f"Pool has no command '{word}'{did_you_mean(word, POOL_COMMANDS)}")
            return Resolved(POOL, head, spec, ename, word)
        if ename not in entities:
            return Resolved(NO_ENTITY, head, entity=ename, member=word,
                            problem=f"entity '{ename}' does not exist{did_you_mean(ename, entities)}")
        holder = entities[ename]
        spec = holder.commands().get(word) if holder is not None else None
        if spec is not None:
            return Resolved(COMMAND, head, spec, ename, word)
        return Resolved(SIGNAL, head, None, ename, word)
    spec = BUILTINS.get(head)
    if spec is None:
        return Resolved(NO_BUILTIN, head, problem=f"unknown command '{head}'"
                                                  f"{did_you_mean(head, [*BUILTINS, *procs])}; type 'help' for "
                                                  f"the list")
    return Resolved(BUILTIN, head, spec)


def heads(prefix: str, procs: Collection[str], entities: Mapping[str, Any]) -> list[str]:
    """Every head that starts with `prefix` (the first word of a line at the prompt): builtins, procedures,
    `ENTITY.` and `Pool.`; after a dot, the entity's (or the pool's) commands, and an entity's signals."""
    if "." in prefix:
        ename, _, rest = prefix.partition(".")
        if ename.lower() == "pool":
            return [f"{ename}.{c}" for c in POOL_COMMANDS if c.startswith(rest)]
        e = entities.get(ename)
        if e is None:
            return []
        names = set(e.commands()) | set(getattr(e, "signals", ()))
        return [f"{ename}.{n}" for n in sorted(names) if n.startswith(rest)]
    cands = [*BUILTINS, *procs, *(n + "." for n in entities), "Pool."]
    return sorted(c for c in cands if c.startswith(prefix))


def is_watched(spec: CommandSpec) -> bool:
    """Whether a command may change the graph in a way a running robot's guard must check (see guard.py)."""
    return not (spec.reads_only or spec.runs_commands or spec.creates or spec.destroys)


def may_define(name: str) -> bool:
    """Whether a script's procedure may take the name `name` (a builtin the 2010 shell did not have may be
    hidden, with a note; `plug`, `set`, `run`... are the language)."""
    spec = BUILTINS.get(name)
    return spec is None or spec.shadowable


# -- scripts ---------------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class ScriptLanguage:
    """A script language other than `.sot`, served by a layer above the shell (the Python face,
    docs/python.md): `run(shell, path, variables)` runs a file of it in the session, `check(text, filename)`
    returns (lines, errors) for `--check`. The layer registers it (`register_script_language`) when it is
    imported; the entry point imports it, so the shell never imports upward."""

    run: Callable[..., Any]
    check: Callable[[str, str], tuple[int, list[Any]]]


#: By file suffix (".py"): what `run`, `import`, the command line and `--check` do with such a file.
SCRIPT_LANGUAGES: dict[str, ScriptLanguage] = {}


def register_script_language(suffix: str, run: Callable[..., Any],
                             check: Callable[[str, str], tuple[int, list[Any]]]) -> None:
    SCRIPT_LANGUAGES[suffix] = ScriptLanguage(run, check)


def script_language(path: str | os.PathLike[str]) -> ScriptLanguage | None:
    """The registered language of `path` by its suffix; None for a `.sot` script (or any other)."""
    return SCRIPT_LANGUAGES.get(Path(path).suffix)


def script_dirs(filename: str | None, import_paths: list[str], *, with_cwd: bool = True) -> list[str]:
    """Where a script named by a command of `filename` is looked for, in order: the directory of that file,
    the current directory (not for `import`), then the import path (`pushImportPaths`; it starts with the
    directory sotshell was started in)."""
    here = [str(Path(filename).resolve().parent)] if filename and not filename.startswith("<") else []
    return list(dict.fromkeys(here + ([os.getcwd()] if with_cwd else []) + import_paths))


class ScriptArg(PathArg):
    """A script a command runs (`run`, `import`): `find` is the one rule of those commands and of `--check`,
    which resolves the script as part of the file that names it."""

    def __init__(self, with_cwd: bool = True) -> None:
        self.with_cwd = with_cwd  # (`import` does not look in the current directory before the import path)

    def find(self, name: str, filename: str | None, import_paths: list[str]) -> Path:
        return find_script(name, script_dirs(filename, import_paths, with_cwd=self.with_cwd))


class PluginArg(PathArg):
    """A plugin to load (a module, a `.py` file, a 2010 library name; `listed`: a file naming plugins): after
    one that is not the built-in library, `--check` no longer knows which classes exist."""

    def __init__(self, listed: bool = False) -> None:
        self.listed = listed


class ImportDirArg(PathArg):
    """A directory put on the import path: `--check` no longer knows where a script is found after it."""


def find_script(name: str, dirs: list[str]) -> Path:
    """The file `run NAME` / `import NAME` runs: NAME (or NAME.sot) in the first of `dirs` that has it (an
    absolute NAME: itself). Raises ArgError saying where it looked."""
    try:
        p = Path(name).expanduser()
    except RuntimeError:  # `~nosuchuser/x`: no such home directory
        raise ArgError(f"script '{name}': no home directory for '{name.split('/')[0]}'") from None
    candidates = [p] if p.is_absolute() else [Path(d) / p for d in dirs]
    if not name.endswith(".sot"):
        candidates += [c.with_name(c.name + ".sot") for c in candidates]
    for c in candidates:
        if c.is_file():
            return c
    looked = ", ".join(dict.fromkeys(str(c.parent) for c in candidates))
    raise ArgError(f"script '{name}' not found (looked in {looked})")
