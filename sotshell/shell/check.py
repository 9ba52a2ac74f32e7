"""`sotshell --check`: the parse, then a resolver stage that finds what would fail for certain at run time.

Resolved statically, top level first, in order: builtins (the head of a command), their argument counts (from
their declarations), the classes of `new` (the built-in library, or a class that a `loadPlugin` before it
registers; another plugin makes every class possible from there on), the entities a command names (created by
a `new` before it, here or in a file this one runs), the argument counts of the commands of classes the file
creates (and of their sub-commands: `pg.parsecmd :stepseq`, `OpenHRP.periodicCall addCmd`, by name and count),
and `run` / `import` targets (next to the file, in the current directory or on the import path).

One file checked alone (`sotshell --check FILE`) is read as a fragment of a session, as 2010 scripts are
written (`simu`, then `dyn`, then `traces`...): the entities it uses and never creates are taken as made by an
earlier script, with one note naming them; a name used before its own `new` in the file, or close to a name
the file creates (a typo), is still an error. Several files are checked as one session, in which an entity no
file creates is an error; `--strict` checks one file that way too.

What the resolver knows of a command it reads from the command's declaration (`shell/registry.py`): the
argument types (`SignalArg`, `EntityArg`: an entity named; `ClassArg`: a class made; `ScriptArg`: a script
to resolve with this one; `PluginArg`: classes it may register; `ImportDirArg`: a place scripts may then be
found), `creates` / `destroys`, `runs_commands`. No command is known here by its name.

Only definite errors are reported. Whatever the resolver cannot follow makes it stop checking the kind of thing
it could have changed: a procedure call or a run file it cannot read may create entities (entity names are then
not checked after it), a plugin it does not know may register classes, a procedure body or a `for` body is
checked only for what does not depend on its parameters. The test suite runs it on every demo and test script:
it reports nothing on a script that runs.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import ArgError, Loc, SotError, did_you_mean
from ..graph.commands import ClassArg, CommandSpec, EntityArg, SignalArg
from ..graph.plugins import historical_name
from ..graph.pool import Factory
from ..language.parser import Command, ForLoop, ProcDef, Statement, parse_script
from . import registry as R


@dataclass
class _State:
    """What the resolver knows at a point of the script."""

    factory: Factory
    entities: dict[str, str | None] = field(default_factory=dict)  # name -> class name (None: not known)
    procs: set[str] = field(default_factory=set)
    entities_known: bool = True  # False once something the resolver cannot follow may have created entities
    classes_known: bool = True  # False once a plugin it cannot follow may have registered classes
    paths_known: bool = True  # False after pushImportPaths with a path it cannot follow
    files: set[str] = field(default_factory=set)  # the files being resolved (a run loop)
    errors: list[SotError] = field(default_factory=list)
    #: a fragment of a session (`sotshell --check FILE` of one file): an entity it uses and never creates
    #: is taken as made by an earlier script (one note), unless it is made later in the file or is close to
    #: a name the file creates (a typo): those stay errors
    fragment: bool = False
    assumed: dict[str, tuple[Loc, list[str]]] = field(default_factory=dict)  # name -> its first use (fragment)
    made: dict[str, Loc] = field(default_factory=dict)  # name -> its `new` in this file (fragment)
    notes: list[SotError] = field(default_factory=list)


class CheckNote(SotError):
    """What `--check` says without it being an error (a fragment's entities made by an earlier script)."""

    def __str__(self) -> str:
        return f"{self.loc}: note: {self.message}" if self.loc else f"note: {self.message}"


class _Scope(Mapping):
    """The entities the resolver knows, as `registry.resolve` reads them: name -> its class (None when the
    class cannot be looked up: its commands are not checked)."""

    def __init__(self, st: _State) -> None:
        self.st = st

    def __getitem__(self, name: str) -> Any:
        cls_name = self.st.entities[name]
        if cls_name is None:
            return None
        try:
            return self.st.factory.lookup(cls_name)
        except Exception:  # noqa: BLE001 - an unknown or unimportable class: its commands are not checked
            return None

    def __iter__(self) -> Iterator[str]:
        return iter(self.st.entities)

    def __len__(self) -> int:
        return len(self.st.entities)

    def __contains__(self, name: object) -> bool:
        return name in self.st.entities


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
                 state: _State | None = None, fragment: bool = False) -> tuple[int, list[SotError]]:
    """The number of lines and every error of the script `text` (syntax errors first, then the resolver's),
    located; with `state`, the file is checked after the files checked before with it (one session).
    `fragment`: the file is a piece of a session whose earlier scripts are not given (see `_State.fragment`;
    the note it gets is in `state.notes`)."""
    from ..language.parser import check_script as check_syntax

    n, errors = check_syntax(text, filename)
    if errors or n > RESOLVE_MAX_LINES:
        if state is not None:
            state.entities_known = False  # what this file would have created is not known to the next ones
        return n, errors
    script = parse_script(text, filename)
    st = state if state is not None else new_session_state(factory)
    st.files.add(os.path.abspath(filename))
    st.fragment, st.assumed, st.made = fragment, {}, {}
    first = len(st.errors)
    _resolve(script.statements, filename, st, script.lines)
    if fragment:
        _fragment_note(st, filename)
        st.errors[first:] = sorted(st.errors[first:], key=lambda e: (e.loc.filename != filename, e.loc.line,
                                                                      e.loc.column))
    return n, st.errors[first:]


def _fragment_note(st: _State, filename: str) -> None:
    """A fragment's entities used and never made: one note naming them, except a name close to one the file
    creates (a typo: an error at its first use)."""
    earlier: list[str] = []
    for name, (loc, its_lines) in st.assumed.items():
        if name in st.made:  # (said at its `new`)
            continue
        close = _close_name(name, st.made)
        if close:
            _error(st, f"entity '{name}' does not exist here (no 'new' of it in this file){close}", loc,
                   its_lines)
        else:
            earlier.append(name)
    if earlier:
        loc, its_lines = st.assumed[earlier[0]]
        st.notes.append(CheckNote(f"uses {', '.join(earlier)} made by an earlier script; check the session: "
                                  f"`sotshell --check EARLIER.sot ... {Path(filename).name}`", loc,
                                  its_lines[loc.line - 1] if 0 < loc.line <= len(its_lines) else None))


def _close_name(name: str, made: Mapping[str, Loc]) -> str:
    """` (did you mean 'x'?)` when `name` is a likely typo of a name the file creates: close to it, and not the
    same stem with another number (`dyn` and `dyn2` are two entities)."""
    hint = did_you_mean(name, made)
    if not hint:
        return ""
    other = hint.split("'")[1]
    if other.rstrip("0123456789_") == name.rstrip("0123456789_"):
        return ""
    return hint


def _resolve(statements: Iterable[Statement], filename: str, st: _State, lines: list[str]) -> None:
    for s in statements:
        if isinstance(s, ProcDef):
            name = s.name.text
            if not R.may_define(name):
                _error(st, f"cannot define procedure '{name}': it is the name of a builtin", s.loc, lines)
            st.procs.add(name)
            continue
        if isinstance(s, ForLoop):
            _check_loop_body(s, st, lines)
            continue
        _command(s, filename, st, lines)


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


def _command(cmd: Command, filename: str, st: _State, lines: list[str]) -> None:
    """One command, resolved as the interpreter would (`registry.resolve`), then what its declaration says:
    its argument count, the entities its arguments name (`SignalArg`, `EntityArg`), the class it makes
    (`ClassArg`), the entity it creates or destroys (`creates`, `destroys`), the script it runs."""
    r = R.resolve(cmd.head.text, st.procs, _Scope(st))
    if r.kind == R.PROCEDURE:
        st.entities_known = False  # a procedure may create entities under names given as arguments
        return
    if r.kind in (R.NO_POOL_COMMAND, R.NO_BUILTIN):
        _error(st, r.problem, cmd.head.loc, lines)
        return
    if r.kind == R.NO_ENTITY:
        _unknown_entity(st, r.entity, cmd.head.loc, lines)
        return
    spec = r.spec
    if spec is None or r.kind == R.POOL:  # a signal print, a Pool command
        return
    prefix = f"{r.entity}." if r.kind == R.COMMAND else ""
    if spec.subcommands is not None:
        _sub_command(st, spec, cmd, prefix, lines)
        return
    msg = _count_error(spec, len(cmd.args), prefix)
    if msg:
        _error(st, msg, cmd.loc, lines)
        return
    if spec.raw:
        if spec.runs_commands:
            st.entities_known = False  # `try`: the inner command may fail or not: what it creates is not known
        return
    _arguments(st, spec, cmd, filename, lines)


def _arguments(st: _State, spec: CommandSpec, cmd: Command, filename: str, lines: list[str]) -> None:
    """What the declared argument types of a command (count already checked) say about its tokens."""
    pairs = []
    for i, a in enumerate(spec.args):
        if a.rest:
            pairs += [(a, t) for t in cmd.args[i:]]
            break
        if i < len(cmd.args):
            pairs.append((a, cmd.args[i]))
    by_name = {a.name: t for a, t in pairs}
    for a, tok in pairs:
        text = tok.text
        if "$" in text or a.name in (spec.creates, spec.destroys):
            continue
        if isinstance(a.type, SignalArg):
            name, dot, _ = text.partition(".")
            if dot and name.lower() != "pool" and name not in st.entities:
                _unknown_entity(st, name, tok.loc, lines)
        elif isinstance(a.type, EntityArg):
            if text not in st.entities:
                _unknown_entity(st, text, tok.loc, lines)
        elif isinstance(a.type, ClassArg):
            if not st.factory.has(text) and st.classes_known:
                _error(st, str(st.factory.unknown(text)), tok.loc, lines)
        elif isinstance(a.type, R.ScriptArg):
            _run_target(text, tok.loc, filename, st, lines, a.type)
        elif isinstance(a.type, R.PluginArg):
            if a.type.listed or historical_name(text) is None:
                st.classes_known = False  # a plugin of its own: its classes are not known here
        elif isinstance(a.type, R.ImportDirArg):
            st.paths_known = False
    if spec.creates is not None and spec.creates in by_name:
        cls = next((t.text for a, t in pairs if isinstance(a.type, ClassArg)), None)
        name = by_name[spec.creates].text
        _made(st, name, by_name[spec.creates].loc, lines)
        st.entities[name] = cls
    if spec.destroys is not None and spec.destroys in by_name:
        st.entities.pop(by_name[spec.destroys].text, None)


def _unknown_entity(st: _State, name: str, loc: Loc, lines: list[str]) -> None:
    """An entity used where none of that name was made before: an error, or, in a fragment, an entity taken
    as made by an earlier script (decided at the end of the file)."""
    if not st.entities_known:
        return
    if st.fragment:
        st.assumed.setdefault(name, (loc, lines))
        st.entities[name] = None  # (its class is not known: its commands are not checked)
        return
    _error(st, f"entity '{name}' does not exist here (no 'new' of it before this line)"
               f"{did_you_mean(name, st.entities)}", loc, lines)


def _made(st: _State, name: str, loc: Loc, lines: list[str]) -> None:
    """`new CLASS NAME` in a fragment: a name it used before is an error (used before its own `new`)."""
    if not st.fragment:
        return
    st.made.setdefault(name, loc)
    used = st.assumed.get(name)
    if used is not None:
        _error(st, f"entity '{name}' is used here before its 'new' (line {loc.line})", used[0], used[1])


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


def _run_target(name: str, loc: Loc, filename: str, st: _State, lines: list[str], arg: R.ScriptArg) -> None:
    """The script `run` / `import` names, found as they find it (`ScriptArg.find`: next to the file, in the
    current directory, on the import path as it starts), then resolved as part of this one."""
    if "$" in name:  # a script variable (`import force-hand-$robot.sot`): the file is known when it runs only
        st.entities_known = False
        return
    try:
        found = arg.find(name, filename, [os.getcwd()])
    except ArgError as e:
        if st.paths_known:
            _error(st, str(e).replace("not found", "does not exist", 1), loc, lines)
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
    head = loop.body.head.text
    if loop.var in head or any(loop.var in t.text for t in loop.body.args):
        st.entities_known = False
        return
    _command(loop.body, loop.loc.filename, st, lines)


def check_files(files: list[str], strict: bool = False) -> int:
    """Check each file (parse and resolve) in order, as one session (a file sees the entities, procedures
    and imports of the files before it, as `sotshell A B C` runs them); print every error and how many files
    and lines were checked; 1 if any error.

    One file alone is taken as it is written in a session: a fragment whose entities an earlier script may
    have made (one note names them, exit 0; a name used before its own `new`, or close to one the file
    creates, stays an error). Several files are the session: an entity none of them makes is an error.
    `strict`: one file is a whole session too."""
    import sys

    from ..language.parser import read_source

    status = 0
    checked = lines = errors = notes = 0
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
        language = R.script_language(f)  # (a Python script, docs/python.md: its syntax and its imports)
        if language is not None:
            (n, found), session.entities_known = language.check(text, f), False
        else:
            n, found = check_script(text, f, state=session, fragment=len(files) == 1 and not strict)
        del text
        said = [*found, *session.notes]
        if session.notes:  # (one file: the note in line order among its errors)
            said.sort(key=lambda e: (e.loc.filename != f, e.loc.line, e.loc.column) if e.loc else (True, 0, 0))
        for err in said:
            print(err.format(), file=sys.stderr)
        notes += len(session.notes)
        session.notes.clear()
        checked += 1
        lines += n
        errors += len(found)
        if found:
            status = 1
    files_word = f"{checked} file{'s' if checked != 1 else ''}"
    if status == 0:
        print(f"checked {files_word}, {lines} lines: no error" + (f" ({notes} note{'s' if notes != 1 else ''})"
                                                                   if notes else ""))
    else:
        print(f"checked {files_word}, {lines} lines: {errors} error{'s' if errors != 1 else ''}", file=sys.stderr)
    return status
