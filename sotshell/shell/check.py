"""`sotshell --check`: the parse, then a resolver stage that finds what would fail for certain at run time.

Resolved statically, top level first, in order: builtins (the head of a command), their argument counts (from
their declarations), the classes of `new` (the built-in library, or a class that a `loadPlugin` before it
registers; another plugin makes every class possible from there on), the entities a command names (created by
a `new` before it, here or in a file this one runs), the argument counts of the commands of classes the file
creates (and of their sub-commands: `pg.parsecmd :stepseq`, `OpenHRP.periodicCall addCmd`, by name and count),
and `run` / `import` targets (next to the file, in the current directory or on the import path).

Only definite errors are reported. Whatever the resolver cannot follow makes it stop checking the kind of thing
it could have changed: a procedure call or a run file it cannot read may create entities (entity names are then
not checked after it), a plugin it does not know may register classes, a procedure body or a `for` body is
checked only for what does not depend on its parameters. The test suite runs it on every demo and test script:
it reports nothing on a script that runs.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import Loc, SotError, did_you_mean
from ..graph.commands import CommandSpec
from ..graph.plugins import historical_name
from ..graph.pool import Factory
from ..language.parser import Command, ForLoop, ProcDef, Statement, parse_script


@dataclass
class _State:
    """What the resolver knows at a point of the script."""

    factory: Factory
    entities: dict[str, str] = field(default_factory=dict)  # name -> class name
    procs: set[str] = field(default_factory=set)
    entities_known: bool = True  # False once something the resolver cannot follow may have created entities
    classes_known: bool = True  # False once a plugin it cannot follow may have registered classes
    paths_known: bool = True  # False after pushImportPaths with a path it cannot follow
    files: set[str] = field(default_factory=set)  # the files being resolved (a run loop)
    errors: list[SotError] = field(default_factory=list)


#: Beyond this many lines a file is checked for syntax only (in bounded memory): the resolver keeps the parsed
#: statements of the whole file.
RESOLVE_MAX_LINES = 200_000


def new_session_state(factory: Factory | None = None) -> _State:
    """What the resolver knows before a session's first file: the built-in library, no entity yet. Pass the
    same state to `check_script` for each file of `sotshell --check A B C`: the files are one session, as
    `sotshell A B C` runs them (B sees the entities A created)."""
    if factory is None:
        from ..library import register_library

        factory = Factory()
        register_library(factory)
    return _State(factory)


def check_script(text: str, filename: str, factory: Factory | None = None,
                 state: _State | None = None) -> tuple[int, list[SotError]]:
    """The number of lines and every error of the script `text` (syntax errors first, then the resolver's),
    located; with `state`, the file is checked after the files checked before with it (one session)."""
    from ..language.parser import check_script as check_syntax

    n, errors = check_syntax(text, filename)
    if errors or n > RESOLVE_MAX_LINES:
        if state is not None:
            state.entities_known = False  # what this file would have created is not known to the next ones
        return n, errors
    script = parse_script(text, filename)
    st = state if state is not None else new_session_state(factory)
    st.files.add(os.path.abspath(filename))
    first = len(st.errors)
    _resolve(script.statements, filename, st, script.lines)
    return n, st.errors[first:]


def _resolve(statements: Iterable[Statement], filename: str, st: _State, lines: list[str]) -> None:
    from . import builtins as B

    for s in statements:
        if isinstance(s, ProcDef):
            name = s.name.text
            if name in B.BUILTINS and name not in B.SHADOWABLE:
                _error(st, f"cannot define procedure '{name}': it is the name of a builtin", s.loc, lines)
            st.procs.add(name)
            continue
        if isinstance(s, ForLoop):
            _check_loop_body(s, st, lines)
            continue
        _command(s, filename, st, lines, B.BUILTINS, B.POOL_COMMANDS)


def _error(st: _State, message: str, loc: Loc, lines: list[str]) -> None:
    line = lines[loc.line - 1] if 0 < loc.line <= len(lines) else None
    st.errors.append(SotError(message, loc, line))


def _count_error(spec: CommandSpec, n: int, prefix: str = "") -> str | None:
    """The message when n arguments cannot fit spec's declaration, else None."""
    if spec.raw or spec.subcommands is not None:
        return None
    required = sum(1 for a in spec.args if a.required)
    rest = any(a.rest for a in spec.args)
    most = None if rest else len(spec.args)
    if n < required:
        return (f"{prefix}{spec.name} takes {required} argument{'s' if required != 1 else ''}, got {n}; usage: "
                f"{spec.usage(prefix)}")
    if most is not None and n > most:
        return f"{prefix}{spec.name}: too many arguments ({n}, at most {most}); usage: {spec.usage(prefix)}"
    return None


def _command(cmd: Command, filename: str, st: _State, lines: list[str], builtins: dict[str, CommandSpec],
             pool_commands: dict[str, CommandSpec]) -> None:
    head = cmd.head.text
    ename, dot, word = head.partition(".")
    if dot:
        if ename.lower() == "pool":
            spec = pool_commands.get(word) or pool_commands.get(word.lower())
            if spec is None:
                _error(st, f"Pool has no command '{word}'{did_you_mean(word, pool_commands)}", cmd.head.loc, lines)
            return
        cls_name = st.entities.get(ename)
        if cls_name is None:
            if st.entities_known:
                _error(st, f"entity '{ename}' does not exist here (no 'new' of it before this line)"
                           f"{did_you_mean(ename, st.entities)}", cmd.head.loc, lines)
            return
        spec = _entity_command(st, cls_name, word)
        if spec is not None and spec.subcommands is not None:
            _sub_command(st, spec, cmd, f"{ename}.", lines)
        elif spec is not None:
            msg = _count_error(spec, len(cmd.args), f"{ename}.")
            if msg:
                _error(st, msg, cmd.loc, lines)
        return
    if head in st.procs:
        st.entities_known = False  # a procedure may create entities under names given as arguments
        return
    spec = builtins.get(head)
    if spec is None:
        _error(st, f"unknown command '{head}'{did_you_mean(head, list(builtins) + list(st.procs))}; type 'help' "
                   f"for the list", cmd.head.loc, lines)
        return
    msg = _count_error(spec, len(cmd.args))
    if msg:
        _error(st, msg, cmd.loc, lines)
        return
    args = cmd.args
    if head == "new" and len(args) == 2:
        cls, name = args[0].text, args[1].text
        if not st.factory.has(cls):
            if st.classes_known:
                _error(st, str(st.factory.unknown(cls)), args[0].loc, lines)
        st.entities[name] = cls
    elif head == "destroy" and args:
        st.entities.pop(args[0].text, None)
    elif head in ("plug", "unplug", "set", "get", "compute", "freeze", "copy", "signalTime", "setflag", "squeeze"):
        for tok in args if head in ("plug", "copy", "squeeze") else args[:1]:
            name, sdot, _ = tok.text.partition(".")
            if sdot and name.lower() != "pool" and name not in st.entities and st.entities_known:
                _error(st, f"entity '{name}' does not exist here (no 'new' of it before this line)"
                           f"{did_you_mean(name, st.entities)}", tok.loc, lines)
    elif head in ("loadPlugin", "loadPlugins") and args:
        if head == "loadPlugins" or historical_name(args[0].text) is None:
            st.classes_known = False  # a plugin of its own: its classes are not known here
    elif head == "pushImportPaths":
        st.paths_known = False
    elif head in ("run", "import") and args:
        _run_target(args[0].text, args[0].loc, filename, st, lines)
    elif head in ("try", "chrono"):
        st.entities_known = False  # the inner command may fail or not: what it creates is not known


def _sub_command(st: _State, spec: CommandSpec, cmd: Command, prefix: str, lines: list[str]) -> None:
    """A command with sub-commands (`pg.parsecmd :stepseq ...`, `OpenHRP.periodicCall addCmd ...`): the
    sub-command's name and its argument count, from the declarations."""
    table = spec.subcommands
    assert table is not None
    where = prefix + spec.name
    if not cmd.args:
        if not table.optional:
            _error(st, f"{where}: missing the {table.label} ({', '.join(table.names())}); usage: "
                       f"{spec.usage(prefix)}", cmd.loc, lines)
        return
    word = cmd.args[0]
    if "$" in word.text:  # a variable: known at run time
        return
    try:
        sub = table.resolve(word, where)
    except SotError as e:
        _error(st, e.message, word.loc, lines)
        return
    msg = _count_error(sub, len(cmd.args) - 1, where + " ")
    if msg:
        _error(st, msg, word.loc, lines)


def _entity_command(st: _State, cls_name: str, word: str) -> CommandSpec | None:
    """The command `word` of class `cls_name` when the class can be looked up (else None: not checked)."""
    try:
        cls = st.factory.lookup(cls_name)
    except Exception:  # noqa: BLE001 - an unknown or unimportable class: its commands are not checked
        return None
    return cls.commands().get(word)


def _run_target(name: str, loc: Loc, filename: str, st: _State, lines: list[str]) -> None:
    if "$" in name:  # a script variable (`import force-hand-$robot.sot`): the file is known when it runs only
        st.entities_known = False
        return
    candidates = [Path(filename).resolve().parent / name, Path(os.getcwd()) / name]
    if not name.endswith(".sot"):
        candidates += [c.with_name(c.name + ".sot") for c in candidates]
    found = next((c for c in candidates if c.is_file()), None)
    if found is None:
        if st.paths_known:
            _error(st, f"script '{name}' does not exist (looked next to {Path(filename).name} and in the "
                       f"current directory)", loc, lines)
        st.entities_known = False
        return
    key = str(found.resolve())
    if key in st.files:
        return
    st.files.add(key)
    try:
        text = found.read_text()
    except OSError:
        st.entities_known = False
        return
    script = parse_script(text, str(found))
    if script.errors:
        st.errors.extend(script.errors)
        st.entities_known = False
        return
    _resolve(script.statements, str(found), st, script.lines)


def _check_loop_body(loop: ForLoop, st: _State, lines: list[str]) -> None:
    """A `for` body: its head checked when it does not depend on the loop variable."""
    from . import builtins as B

    head = loop.body.head.text
    if loop.var in head or any(loop.var in t.text for t in loop.body.args):
        st.entities_known = False
        return
    _command(loop.body, loop.loc.filename, st, lines, B.BUILTINS, B.POOL_COMMANDS)


def check_files(files: list[str]) -> int:
    """Check each file (parse and resolve) in order, as one session (a file sees the entities, procedures
    and imports of the files before it, as `sotshell A B C` runs them); print every error and how many files
    and lines were checked; 1 if any error."""
    import sys

    from ..language.parser import read_source

    status = 0
    checked = lines = errors = 0
    session = new_session_state()
    for f in files:
        try:
            text = read_source(f)
        except OSError as e:
            print(f"{f}: error: cannot read: {e.strerror}", file=sys.stderr)
            status = 1
            session.entities_known = False
            continue
        except SotError as e:  # (not text: binary, an encoding it cannot read)
            print(e.format(), file=sys.stderr)
            status = 1
            session.entities_known = False
            continue
        if f.endswith(".py"):  # a Python script (docs/python.md): its syntax and its dynamic_graph imports
            from ..dynamic_graph.runner import check_python

            (n, found), session.entities_known = check_python(text, f), False
        else:
            n, found = check_script(text, f, state=session)
        del text
        for err in found:
            print(err.format(), file=sys.stderr)
        checked += 1
        lines += n
        errors += len(found)
        if found:
            status = 1
    files_word = f"{checked} file{'s' if checked != 1 else ''}"
    if status == 0:
        print(f"checked {files_word}, {lines} lines: no error")
    else:
        print(f"checked {files_word}, {lines} lines: {errors} error{'s' if errors != 1 else ''}", file=sys.stderr)
    return status
