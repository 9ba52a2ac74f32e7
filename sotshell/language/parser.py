"""Script text -> statements (commands, procedures, for loops), each with its file, line and column.

The grammar (`grammar/sot.lark`) reads lines; this module assembles procedures from the `->` body lines,
and, after a syntax error, resynchronises at the next line so that `--check` reports every mistake of a file.
"""

from __future__ import annotations

import contextvars
import re
import threading
from dataclasses import dataclass, field, replace
from pathlib import Path

from lark import Lark, Token as LarkToken, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from ..errors import ArgError, Loc, SotError
from .numbers import matrix_entries, parse_int, vector_entries


def grammar_path() -> Path:
    """`grammar/sot.lark` in a checkout, or its copy inside the installed package."""
    here = Path(__file__).resolve()
    for candidate in (here.parents[2] / "grammar" / "sot.lark", here.parent / "sot.lark"):
        if candidate.is_file():
            return candidate
    raise FileNotFoundError("the SoT grammar sot.lark was not found next to the sotshell package")


@dataclass(frozen=True, slots=True)
class Token:
    """One word of a command: kind is word, string, vector, matrix or flags; `text` as written
    (strings without their quotes)."""

    kind: str
    text: str
    loc: Loc


@dataclass(frozen=True, slots=True)
class Command:
    """`head arg arg ...` — a builtin, a procedure call, or `entity.command` / `entity.signal`."""

    head: Token
    args: tuple[Token, ...]

    @property
    def loc(self) -> Loc:
        return self.head.loc

    def substitute(self, mapping: dict[str, Token]) -> Command:
        """Replace every token equal to a key (or whose part before the first '.' equals it)."""
        return Command(_subst(self.head, mapping), tuple(_subst(t, mapping) for t in self.args))

    def __str__(self) -> str:
        return " ".join([self.head.text, *(f'"{t.text}"' if t.kind == "string" else t.text for t in self.args)])


@dataclass(frozen=True, slots=True)
class ProcDef:
    name: Token
    params: tuple[str, ...]
    body: tuple[Statement, ...]

    @property
    def loc(self) -> Loc:
        return self.name.loc

    def substitute(self, mapping: dict[str, Token]) -> ProcDef:
        inner = {k: v for k, v in mapping.items() if k not in self.params}
        return replace(self, body=tuple(s.substitute(inner) for s in self.body))


@dataclass(frozen=True, slots=True)
class ForLoop:
    var: str
    start: int
    stop: int
    body: Command
    loc: Loc

    def substitute(self, mapping: dict[str, Token]) -> ForLoop:
        inner = {k: v for k, v in mapping.items() if k != self.var}
        return replace(self, body=self.body.substitute(inner))


Statement = Command | ProcDef | ForLoop


@dataclass(slots=True)
class Script:
    filename: str
    lines: list[str]
    statements: list[Statement] = field(default_factory=list)
    errors: list[SotError] = field(default_factory=list)


def _subst(tok: Token, mapping: dict[str, Token]) -> Token:
    if tok.kind not in ("word", "string"):
        return tok
    new = mapping.get(tok.text)
    if new is not None:
        return Token(new.kind, new.text, tok.loc)
    head, dot, rest = tok.text.partition(".")
    if dot and head in mapping:
        return Token(tok.kind, mapping[head].text + "." + rest, tok.loc)
    return tok


# ---------------------------------------------------------------------------------------------------------
# Lines, as the grammar gives them.

@dataclass(slots=True)
class _Line:
    kind: str  # cmd | head | end | for
    depth: int
    payload: object
    loc: Loc


#: The deepest nesting of procedure definitions (each level is a recursion of the assembler).
MAX_PROC_DEPTH = 100
_STRING_ESCAPES = re.compile(r"\\(.)")
_KIND = {"WORD": "word", "STRING": "string", "VECTOR": "vector", "MATRIX": "matrix", "RANGEFLAGS": "flags",
         "PROC": "word", "ENDPROC": "word", "FOR": "word", "ARROW": "word"}
_FOR_RE = re.compile(r"^([^=\s]+)=([+-]?\d+):([+-]?\d+)$")
_LITERAL_CHECKS = {"vector": vector_entries, "matrix": matrix_entries}


#: The state of one parse (the file name, the number of lines before the text in its file): each call of
#: `_parse_lines` sets its own, so that parses in several threads (the prompt, a CORBA servant's) never
#: locate a token in another one's file. The Lark parser itself keeps no state between calls.
_PARSE: contextvars.ContextVar[tuple[str, int]] = contextvars.ContextVar("sotshell_parse", default=("<input>", 0))


class _LineBuilder(Transformer):
    """Runs inside the LALR parser (no tree is built): one method per grammar rule. It holds no state: where
    the text comes from is the current parse's (`_PARSE`)."""

    def _loc(self, t: LarkToken) -> Loc:
        filename, offset = _PARSE.get()
        return Loc(filename, t.line + offset, t.column)

    def _tok(self, t: LarkToken) -> Token:
        kind = _KIND[t.type]
        text = str(t)
        if kind == "string":
            text = _STRING_ESCAPES.sub(r"\1", text[1:-1])
        elif kind in _LITERAL_CHECKS:  # a size that does not match the entries is a syntax error
            try:
                _LITERAL_CHECKS[kind](text)
            except ArgError as e:
                raise SotError(str(e), self._loc(t)) from None
        return Token(kind, text, self._loc(t))

    def start(self, items: list) -> list[_Line]:
        return items

    def command(self, items: list) -> _Line:
        head = self._tok(items[0])
        return _Line("cmd", 0, Command(head, tuple(self._tok(t) for t in items[1:])), head.loc)

    def proc_head(self, items: list) -> _Line:
        name = self._tok(items[1])
        params = tuple(str(t) for t in items[2:])
        return _Line("head", 0, (name, params), self._loc(items[0]))

    def proc_end(self, items: list) -> _Line:
        return _Line("end", 0, None, self._loc(items[0]))

    def body_line(self, items: list) -> _Line:
        inner: _Line = items[1]
        inner.depth += 1  # the body keeps the location of its own first token
        return inner

    def for_loop(self, items: list) -> _Line:
        loc = self._loc(items[0])
        spec = str(items[1])
        m = _FOR_RE.match(spec)
        if not m:
            raise SotError(f"expected 'for VAR=FIRST:LAST command', got 'for {spec[:60]}'", self._loc(items[1]))
        try:
            first, last = parse_int(m.group(2)), parse_int(m.group(3))
        except ArgError as e:
            raise SotError(f"for loop bounds: {e}", self._loc(items[1])) from None
        return _Line("for", 0, ForLoop(m.group(1), first, last, items[2].payload, loc), loc)


_PARSER: Lark | None = None
_PARSER_MADE = threading.Lock()


def _parser() -> Lark:
    """The one LALR parser, made at the first parse (by one thread)."""
    global _PARSER
    if _PARSER is None:
        with _PARSER_MADE:
            if _PARSER is None:
                _PARSER = Lark(grammar_path().read_text(), parser="lalr", lexer="contextual",
                               transformer=_LineBuilder(), maybe_placeholders=False, cache=False)
    return _PARSER


def _describe(e: UnexpectedInput, src: str) -> str:
    """The syntax error `e` of the line `src`, in the words of the language rather than of the parser."""
    if isinstance(e, UnexpectedCharacters):
        rest = src[e.column - 1:]
        if rest.startswith('"'):
            return "unterminated string: a double-quoted string must end on the same line"
        if rest.startswith("["):
            word = rest.split()[0] if rest.split() else rest
            return f"malformed vector or matrix literal '{word}' (expected [3](1,2,3) or [2,2]((1,0),(0,1)))"
        ch = rest[:1]
        return f"unexpected character '{ch}'" if ch.isprintable() else f"unexpected character U+{ord(ch):04X}"
    if isinstance(e, UnexpectedToken):
        tok = e.token
        if tok.type == "$END":
            return "unexpected end of file"
        if tok.type == "_NL":
            return "incomplete line"
        if tok.type in ("VECTOR", "MATRIX", "STRING", "RANGEFLAGS"):
            return f"a line must start with a command name, not '{tok}'"
        return f"unexpected '{tok}'"
    return "syntax error"


def _parse_lines(text: str, filename: str, line_offset: int = 0) -> list[_Line]:
    token = _PARSE.set((filename, line_offset))
    try:
        return _parser().parse(text)
    finally:
        _PARSE.reset(token)


def _lines_with_recovery(text: str, filename: str, text_lines: list[str], errors: list[SotError],
                         offset: int = 0) -> list[_Line]:
    """Parse the whole text in one go; on an error, parse line by line to find every error. `offset`: the
    number of lines before `text` in its file."""
    try:
        return _parse_lines(text, filename, offset)
    except (UnexpectedInput, SotError):
        pass
    result: list[_Line] = []
    for i, src in enumerate(text_lines, offset):
        if not src.strip():
            continue
        try:
            result.extend(_parse_lines(src + "\n", filename, i))
        except SotError as e:
            errors.append(SotError(e.message, e.loc, src))
        except (UnexpectedCharacters, UnexpectedToken, UnexpectedEOF) as e:
            col = getattr(e, "column", 1) or 1
            if isinstance(e, UnexpectedToken) and e.token.type in ("_NL", "$END"):
                col = len(src.rstrip()) + 1
            errors.append(SotError(_describe(e, src), Loc(filename, i + 1, col), src))
    return result


#: The longest line the language reads, in characters (docs/language.md). 2010's shell read lines into a
#: 16,384-byte buffer (dynamic-graph's `run`: a longer line ended the script silently); 32 Ki is twice
#: that, and a line of that many words still parses in a fraction of a second (Lark's cost is per token).
MAX_LINE_CHARS = 32_768


def _without_long_lines(text_lines: list[str], filename: str, errors: list[SotError], offset: int = 0
                        ) -> list[str] | None:
    """`text_lines` with each line longer than MAX_LINE_CHARS blanked (a located error for it), or None
    when there is none (the common case: one length test per line)."""
    if not any(len(ln) > MAX_LINE_CHARS for ln in text_lines):
        return None
    out = []
    for i, ln in enumerate(text_lines, offset + 1):
        if len(ln) > MAX_LINE_CHARS:
            errors.append(SotError(f"line too long: {len(ln):,} characters, the limit is {MAX_LINE_CHARS:,} "
                                   f"(one command per line; a value this large belongs in a file)",
                                   Loc(filename, i, MAX_LINE_CHARS + 1), ln[:200]))
            ln = ""
        out.append(ln)
    return out


#: A top-level command line as `check_script` keeps it: what it says is no longer needed, only that it is one.
_PLAIN = _Line("cmd", 0, None, Loc())


def check_script(text: str, filename: str = "<input>", chunk: int = 5000) -> tuple[int, list[SotError]]:
    """The number of lines and every syntax error of a script, as `parse_script` finds them, in bounded
    memory: the text is parsed `chunk` lines at a time and only what assembling procedures needs is kept
    (`sotshell --check` of a file of millions of lines)."""
    if text.startswith("\ufeff"):
        text = text[1:]
    text_lines = split_lines(text)
    errors: list[SotError] = []
    kept: list[_Line] = []
    for start in range(0, len(text_lines), chunk):
        part = text_lines[start:start + chunk]
        part = _without_long_lines(part, filename, errors, start) or part
        for ln in _lines_with_recovery("\n".join(part) + "\n", filename, part, errors, start):
            if ln.kind == "cmd" or ln.kind == "for":
                ln = _PLAIN if ln.depth == 0 else _Line("cmd", ln.depth, None, ln.loc)
            kept.append(ln)
    _assemble(kept, text_lines, errors)
    errors.sort(key=lambda e: (e.loc.line, e.loc.column))
    return len(text_lines), errors


def _assemble(lines: list[_Line], text_lines: list[str], errors: list[SotError]) -> list[Statement]:
    """Group `proc` / `->` body lines / `endproc` into procedures (nested at any depth)."""
    pos = 0

    def err(message: str, loc: Loc) -> None:
        errors.append(SotError(message, loc, text_lines[loc.line - 1] if loc.line <= len(text_lines) else None))

    def block(depth: int) -> list[Statement]:
        nonlocal pos
        out: list[Statement] = []
        while pos < len(lines):
            ln = lines[pos]
            if ln.depth < depth:
                return out
            if ln.kind == "head" and depth >= MAX_PROC_DEPTH:
                err(f"procedures nested deeper than {MAX_PROC_DEPTH} levels", ln.loc)
                while pos < len(lines) and lines[pos].depth >= depth:  # the rest of this procedure
                    pos += 1
                return out
            if ln.depth > depth:
                err("'->' body line outside a procedure (a procedure starts with 'proc NAME')" if depth == 0
                    else "'->' body line nested deeper than its procedure", ln.loc)
                pos += 1
                continue
            if ln.kind == "end":
                if depth == 0:
                    err("'endproc' without a 'proc' before it", ln.loc)
                    pos += 1
                    continue
                return out
            pos += 1
            if ln.kind == "head":
                name, params = ln.payload
                body = block(depth + 1)
                if pos < len(lines) and lines[pos].kind == "end" and lines[pos].depth == depth:
                    pos += 1
                else:
                    err(f"procedure '{name.text}' has no 'endproc'", name.loc)
                out.append(ProcDef(name, params, tuple(body)))
            else:
                out.append(ln.payload)
        return out

    return block(0)


def decode_source(data: bytes, filename: str) -> str:
    """The text of a script file: UTF-8 (a byte order mark skipped); a file in another encoding, or not text
    at all, is a located error that says so, at the first byte that is not UTF-8 text."""
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise SotError("the file is UTF-16 text; save it as UTF-8", Loc(filename, 1, 1))
    nul = data.find(b"\x00")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        pos = e.start
        nul = -1 if nul < 0 or nul > pos else nul
        raise SotError(f"the file is not UTF-8 text (byte 0x{data[pos]:02x}; Latin-1? save it as UTF-8)",
                       _byte_loc(data, pos if nul < 0 else nul, filename)) from None
    if nul >= 0:
        raise SotError("the file is not text (it contains a NUL byte)", _byte_loc(data, nul, filename))
    return text


def _byte_loc(data: bytes, pos: int, filename: str) -> Loc:
    line_start = data.rfind(b"\n", 0, pos) + 1
    column = len(data[line_start:pos].decode("utf-8", "replace")) + 1
    return Loc(filename, data.count(b"\n", 0, pos) + 1, column)


def read_source(path: str | Path, filename: str | None = None) -> str:
    """`decode_source` of a file's bytes."""
    return decode_source(Path(path).read_bytes(), str(path) if filename is None else filename)


def split_lines(text: str) -> list[str]:
    """The lines of a script as the grammar reads them: ended by a newline (LF or CR LF) only. Python's
    `splitlines` would also end a line at \v, \f, \x1c-\x1e, \x85, U+2028 and U+2029, characters that
    the grammar refuses inside a line: splitting there would run half a line as a command."""
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    return [ln[:-1] if ln.endswith("\r") else ln for ln in lines]


def parse_script(text: str, filename: str = "<input>") -> Script:
    """Parse a whole script, collecting every syntax error (see `Script.errors`). A UTF-8 byte order mark
    at the start is not part of the first line."""
    if text.startswith("\ufeff"):
        text = text[1:]
    text_lines = split_lines(text)
    script = Script(filename, text_lines)
    short = _without_long_lines(text_lines, filename, script.errors)
    if short is not None:
        text = "\n".join(short)
    if not text.endswith("\n"):
        text += "\n"
    lines = _lines_with_recovery(text, filename, short or text_lines, script.errors)
    script.statements = _assemble(lines, text_lines, script.errors)
    script.errors.sort(key=lambda e: (e.loc.line, e.loc.column))
    return script


def parse(text: str, filename: str = "<input>") -> list[Statement]:
    """Parse a script; raise the first syntax error."""
    script = parse_script(text, filename)
    if script.errors:
        raise script.errors[0]
    return script.statements
