"""Commands declared once, with typed arguments: parsing, help, completion and errors all come from here.

    @command("push", Arg("task", EntityArg("Task")), help="Put a task on top of the stack.")
    def push(self, task): ...
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ..errors import ArgError, Loc, SotError, did_you_mean
from ..language import literals as lit

if TYPE_CHECKING:
    from ..language.parser import Token
    from .pool import Pool

_REQUIRED = object()


class ArgType:
    """How one argument is read from a token, shown in help, and completed at the prompt."""

    name = "value"

    def parse(self, tok: Token, pool: Pool) -> Any:
        return tok.text

    def complete(self, prefix: str, pool: Pool) -> list[str]:
        return []

    def __repr__(self) -> str:
        return self.name


class Word(ArgType):
    name = "word"


class Text(ArgType):
    """Any text, quoted or not."""

    name = "text"


class Literal(ArgType):
    """A value whose type only the command knows (the value of `set`, read by the target signal's type):
    the token itself is passed on."""

    name = "value"

    def parse(self, tok, pool):
        return tok


class PathArg(ArgType):
    name = "file"

    def complete(self, prefix: str, pool: Pool) -> list[str]:
        import glob

        return sorted(glob.glob(prefix + "*"))[:50]


class Double(ArgType):
    name = "double"

    def parse(self, tok, pool):
        return lit.parse_double(tok.text)


#: The largest size (of a vector, a matrix side, a robot's state) a command accepts: far above any robot's,
#: far below what would exhaust memory.
MAX_SIZE = 100_000


class Int(ArgType):
    name = "int"

    def __init__(self, minimum: int | None = None, maximum: int | None = None) -> None:
        self.minimum = minimum
        self.maximum = maximum

    def parse(self, tok, pool):
        v = lit.parse_int(tok.text)
        if self.minimum is not None and v < self.minimum:
            raise ArgError(f"expected an integer >= {self.minimum}, got {v}")
        if self.maximum is not None and v > self.maximum:
            raise ArgError(f"expected an integer <= {self.maximum:,}, got {v if v < 10**30 else 'a larger one'}")
        return v


class Size(Int):
    """A size or an index: 0 (or `minimum`) to MAX_SIZE."""

    name = "size"

    def __init__(self, minimum: int = 0) -> None:
        super().__init__(minimum, MAX_SIZE)


class Bool(ArgType):
    name = "bool"

    def parse(self, tok, pool):
        return lit.parse_bool(tok.text)

    def complete(self, prefix, pool):
        return [w for w in ("true", "false") if w.startswith(prefix)]


class Vector(ArgType):
    name = "vector"

    def parse(self, tok, pool):
        return lit.parse_vector(tok.text)


class Matrix(ArgType):
    name = "matrix"

    def parse(self, tok, pool):
        return lit.parse_matrix(tok.text)


class FlagsArg(ArgType):
    name = "flags"

    def parse(self, tok, pool):
        return lit.parse_flags(tok.text)


class Choice(ArgType):
    def __init__(self, *options: str) -> None:
        self.options = options
        self.name = "|".join(options)

    def parse(self, tok, pool):
        word = tok.text
        for o in self.options:
            if word.lower() == o.lower():
                return o
        ops = self.options
        which = f"{ops[0]} or {ops[1]}" if len(ops) == 2 else f"one of {', '.join(ops)}"
        raise ArgError(f"expected {which}, got '{word}'{did_you_mean(word, ops)}")

    def complete(self, prefix, pool):
        return [o for o in self.options if o.startswith(prefix)]


class EntityArg(ArgType):
    """An existing entity, optionally of given classes (by class name or by `kind`: 'feature', 'task')."""

    def __init__(self, *kinds: str) -> None:
        self.kinds = kinds
        self.name = "|".join(kinds) if kinds else "entity"

    def _fits(self, e: Any) -> bool:
        return not self.kinds or any(e.is_a(k) for k in self.kinds)

    def parse(self, tok, pool):
        e = pool.get(tok.text)
        if not self._fits(e):
            raise ArgError(f"entity '{e.name}' is a {e.class_name}, but a {' or '.join(self.kinds)} is expected here")
        return e

    def complete(self, prefix, pool):
        return [n for n, e in pool.entities.items() if n.startswith(prefix) and self._fits(e)]


class SignalArg(ArgType):
    """`entity.signal`; direction 'in' or 'out' restricts it."""

    def __init__(self, direction: str | None = None, offer: str | None = None) -> None:
        self.direction = direction
        self.offer = offer or direction  # what Tab offers (a plug's source: outputs, though an input may be one)
        self.name = {"in": "entity.input", "out": "entity.output"}.get(direction or "", "entity.signal")

    def parse(self, tok, pool):
        return pool.signal(tok.text, self.direction)

    def complete(self, prefix, pool):
        return pool.complete_signal(prefix, self.offer)


class ClassArg(ArgType):
    name = "class"

    def parse(self, tok, pool):
        from .plugin_names_2010 import LAB_CLASSES_2010

        if not pool.factory.has(tok.text) and tok.text not in LAB_CLASSES_2010:  # (`new` notes a lab class)
            raise pool.factory.unknown(tok.text)
        return tok.text

    def complete(self, prefix, pool):
        return [c for c in pool.factory.names() if c.startswith(prefix)]


@dataclass(frozen=True)
class Arg:
    """One declared argument; `rest=True` takes every remaining token (as a list)."""

    name: str
    type: ArgType = field(default_factory=Word)
    default: Any = _REQUIRED
    help: str = ""
    rest: bool = False

    @property
    def required(self) -> bool:
        return self.default is _REQUIRED and not self.rest

    def usage(self) -> str:
        n = self.name.upper()
        if self.rest:
            return f"[{n}...]" if self.default is not _REQUIRED else f"{n}..."
        return n if self.required else f"[{n}]"


@dataclass
class CommandSpec:
    """A command: its name, its arguments, its help line and the function that runs it."""

    name: str
    args: tuple[Arg, ...]
    help: str
    fn: Callable[..., Any]
    aliases: tuple[str, ...] = ()
    raw: bool = False  # gets the tokens themselves (try, chrono: a whole command as arguments)
    subcommands: SubCommands | None = None  # the first word names one of these (periodicCall addCmd ...)
    #: it leaves the graph's signals and wiring as they were (it reads, prints, or sets the shell's own
    #: settings): a running robot's guard does not watch it
    reads_only: bool = False
    #: it runs other commands (`run`, `try`): each of them is watched on its own
    runs_commands: bool = False
    #: a script's procedure may take its name (a builtin sotshell added: the 2010 shell had no such name)
    shadowable: bool = False
    #: the name of the argument that names the entity it creates (`new NAME`), or None
    creates: str | None = None
    #: the name of the argument that names the entity it destroys (`destroy ENTITY`; "*": every entity)
    destroys: str | None = None

    def usage(self, prefix: str = "") -> str:
        if self.subcommands is not None:
            return f"{prefix}{self.name} {self.subcommands.usage()}"
        return " ".join([prefix + self.name, *(a.usage() for a in self.args)])

    def describe(self, prefix: str = "") -> str:
        lines = [f"{self.usage(prefix)}\n    {self.help}"]
        for a in self.args:
            default = "" if a.default is _REQUIRED or a.default is None else f" (default {a.default})"
            lines.append(f"    {a.name.upper()}: {a.type.name}{default}{' — ' + a.help if a.help else ''}")
        if self.subcommands is not None:
            lines += self.subcommands.describe(prefix + self.name + " ")
        return "\n".join(lines)

    def bind(self, tokens: Sequence[Token], pool: Pool, loc: Loc, prefix: str = "") -> list[Any]:
        """Token list -> argument values; every mistake is located at the token that caused it. A command
        with sub-commands binds to [the sub-command's spec, its own argument values]."""
        if self.raw:
            return [list(tokens)]
        if self.subcommands is not None:
            return self.subcommands.bind(self, tokens, pool, loc, prefix)
        values: list[Any] = []
        n_req = sum(1 for x in self.args if x.required)
        if len(tokens) < n_req:  # said first: a missing argument, not what is wrong with the ones given
            missing = [x for x in self.args if x.required][len(tokens)]
            raise SotError(f"{prefix}{self.name} takes {n_req} argument{'s' if n_req != 1 else ''}, got "
                           f"{len(tokens)}: missing {missing.name.upper()}; usage: {self.usage(prefix)}", loc)
        i = 0
        for a in self.args:
            if a.rest:
                rest = tokens[i:]
                if not rest and a.default is _REQUIRED:
                    raise SotError(f"{prefix}{self.name}: missing {a.name.upper()}; usage: {self.usage(prefix)}", loc)
                values.append([self._one(a, t, pool, prefix) for t in rest])
                i = len(tokens)
                continue
            if i >= len(tokens):
                if a.required:
                    n_req = sum(1 for x in self.args if x.required)
                    raise SotError(f"{prefix}{self.name} takes {n_req} argument{'s' if n_req != 1 else ''}, got "
                                   f"{len(tokens)}: missing {a.name.upper()}; usage: {self.usage(prefix)}", loc)
                values.append(a.default)
                continue
            values.append(self._one(a, tokens[i], pool, prefix))
            i += 1
        if i < len(tokens):
            extra = tokens[i]
            raise SotError(f"{prefix}{self.name}: too many arguments ('{extra.text}' and after); "
                           f"usage: {self.usage(prefix)}", extra.loc)
        return values

    def _one(self, a: Arg, tok: Token, pool: Pool, prefix: str) -> Any:
        try:
            return a.type.parse(tok, pool)
        except SotError as e:
            if e.loc is None:
                e.loc = tok.loc
            raise
        except (ArgError, ValueError) as e:
            raise SotError(f"{prefix}{self.name}: argument {a.name.upper()}: {e}", tok.loc) from None

    def complete(self, index: int, prefix: str, pool: Pool, previous: Sequence[str] = ()) -> list[str]:
        """Candidates for argument `index` (from 0) starting with `prefix`; `previous`: the words before it
        (a sub-command's name is the first)."""
        if self.subcommands is not None:
            return self.subcommands.complete(index, prefix, pool, previous)
        if not self.args:
            return []
        a = self.args[min(index, len(self.args) - 1)]
        if index >= len(self.args) and not a.rest:
            return []
        return a.type.complete(prefix, pool)


class SubCommands:
    """The sub-commands of a command whose first word names one (`OpenHRP.periodicCall addCmd "..."`,
    `pg.parsecmd :stepseq ...`), each declared like a command (`subcommand`), so usage, help, completion
    and located errors come from the declarations.

        PERIODIC = SubCommands()

        @subcommand(PERIODIC, "addSignal", Arg("signal", SignalArg()), help="Refresh SIGNAL each tick.")
        def add_signal(calls, sig): ...

        @command("periodicCall", subcommands=PERIODIC, help="...")
        def periodic_call(self, spec, args, word):
            return spec.fn(self.after, *args)

    The command's function gets the sub-command's spec, its argument values and the token that named it
    (for a located error of its own). `sigil`: every name starts with it (`:stepseq`; a word without it is
    told so); `ignore_case`: `:StepSeq` names `:stepseq`; `optional`: no word at all is allowed (the function
    then gets None, [], None: `pg.parsecmd` alone lists its commands); `label`: what a sub-command is called
    in messages; `epilog`: text that help shows after the list.
    """

    def __init__(self, sigil: str = "", ignore_case: bool = False, optional: bool = False,
                 label: str = "sub-command", epilog: str = "") -> None:
        self.specs: dict[str, CommandSpec] = {}
        self.sigil = sigil
        self.ignore_case = ignore_case
        self.optional = optional
        self.label = label
        self.epilog = epilog
        self._folded: dict[str, CommandSpec] = {}

    def add(self, spec: CommandSpec) -> None:
        for name in (spec.name, *spec.aliases):
            if self.sigil and not name.startswith(self.sigil):
                raise ValueError(f"sub-command '{name}' must start with '{self.sigil}'")
            self.specs[name] = spec
            self._folded[name.lower()] = spec

    def extend(self, other: SubCommands) -> None:
        """Add every sub-command of `other` (a table declared elsewhere: the 2010 options of parsecmd)."""
        for name, spec in other.specs.items():
            if name == spec.name:
                self.add(spec)

    def get(self, word: str) -> CommandSpec | None:
        spec = self.specs.get(word)
        if spec is None and self.ignore_case:
            spec = self._folded.get(word.lower())
        return spec

    def names(self) -> list[str]:
        """The sub-commands' own names (not their aliases), in the order they were declared."""
        return [n for n, spec in self.specs.items() if n == spec.name]

    def usage(self) -> str:
        names = self.names()
        return f"{'|'.join(names)} ..." if len(names) <= 8 else f"{self.sigil or ''}{self.label.upper()} ..."

    def describe(self, prefix: str) -> list[str]:
        lines = [f"    {self.specs[n].usage(prefix):44} {self.specs[n].help}" for n in self.names()]
        return lines + ([self.epilog] if self.epilog else [])

    def bind(self, parent: CommandSpec, tokens: Sequence[Token], pool: Pool, loc: Loc,
             prefix: str = "") -> list[Any]:
        where = f"{prefix}{parent.name}"
        if not tokens:
            if self.optional:
                return [None, [], None]
            raise SotError(f"{where}: missing the {self.label} ({', '.join(self.names())}); usage: "
                           f"{parent.usage(prefix)}", loc)
        word = tokens[0]
        spec = self.resolve(word, where)
        return [spec, spec.bind(tokens[1:], pool, word.loc, where + " "), word]

    def resolve(self, word: Token, where: str) -> CommandSpec:
        """The sub-command `word` names (`where`: the command, `pg.parsecmd`), or the located error of an
        unknown one, with the closest name (what `--check` reports too)."""
        spec = self.get(word.text)
        if spec is None:
            names = self.names()
            if self.sigil and not word.text.startswith(self.sigil):
                example = f" (e.g. {names[0]})" if names else ""
                raise SotError(f"{where}: a {self.label} starts with '{self.sigil}'{example}, got '{word.text}'"
                               f"{did_you_mean(self.sigil + word.text, names)}", word.loc)
            listing = f" (it has: {', '.join(names)})" if len(names) <= 8 else f"; 'help {where}' lists them"
            raise SotError(f"{where} has no {self.label} '{word.text}'{did_you_mean(word.text, names)}{listing}",
                           word.loc)
        return spec

    def complete(self, index: int, prefix: str, pool: Pool, previous: Sequence[str] = ()) -> list[str]:
        if index == 0:
            fold = self.ignore_case
            return [n for n in self.names() if (n.lower().startswith(prefix.lower()) if fold
                                                  else n.startswith(prefix))]
        spec = self.get(previous[0]) if previous else None
        return spec.complete(index - 1, prefix, pool, previous[1:]) if spec is not None else []


def subcommand(table: SubCommands, name: str, *args: Arg, help: str = "",
               aliases: Sequence[str] = ()) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Declare a function as a sub-command of `table` (see `SubCommands`)."""

    def wrap(fn: Callable[..., Any]) -> Callable[..., Any]:
        doc = help or (inspect.getdoc(fn) or "").split("\n")[0]
        table.add(CommandSpec(name, tuple(args), doc, fn, tuple(aliases)))
        return fn

    return wrap


def command(name: str | None = None, *args: Arg, help: str = "", aliases: Sequence[str] = (),
            raw: bool = False, subcommands: SubCommands | None = None, reads_only: bool = False,
            runs_commands: bool = False, shadowable: bool = False, creates: str | None = None,
            destroys: str | None = None) -> Callable[[Callable[..., Any]], Callable[..., Any]]:
    """Declare a method (or a builtin function) as a command with typed arguments (or sub-commands), and
    what else is known of it (see `CommandSpec`: reads_only, runs_commands, shadowable, creates, destroys)."""
    for role, arg in (("creates", creates), ("destroys", destroys)):
        if arg not in (None, "*") and arg not in {a.name for a in args}:
            raise ValueError(f"command {name}: {role}={arg!r} names no argument")

    def wrap(fn: Callable[..., Any]) -> Callable[..., Any]:
        doc = help or (inspect.getdoc(fn) or "").split("\n")[0]
        fn.__sot_command__ = CommandSpec(name or fn.__name__, tuple(args), doc, fn, tuple(aliases), raw,
                                         subcommands, reads_only, runs_commands, shadowable, creates, destroys)
        return fn

    return wrap


def collect_commands(cls: type) -> dict[str, CommandSpec]:
    """Every command declared on a class and its bases (a subclass may redefine one)."""
    found: dict[str, CommandSpec] = {}
    for klass in reversed(cls.__mro__):
        for attr in vars(klass).values():
            spec = getattr(attr, "__sot_command__", None)
            if spec is not None:
                found[spec.name] = spec
                for al in spec.aliases:
                    found[al] = spec
    return found
