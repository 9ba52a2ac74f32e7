"""Script variables: `$name` (or `${name}`) in a word or a string stands for a value given from outside.

    param force 40                      # a default, for a run without it
    OpenHRP.pushdir chest $force $angle 0.2
    echo "pushed with ${force} N"

Why: a sweep (`sotshell sweep SCRIPT --param force=20:200:20`) or `sotshell SCRIPT --param force=60` runs one
script with other numbers, and the old language has no variables of its own. Expansion happens when a
command runs (after a procedure's or a `for` loop's own substitution), word by word, so a value is never
re-parsed into several words and every error keeps the place of the `$` in the script. A name is letters,
digits and `_`, starting with a letter or `_`; a `$` not followed by a name (`$`, `$5`) is kept as it is.
Until variables are given from outside or declared (`strict`), an unknown `$name` is kept as written: scripts
of 2010 kept cmake's placeholders (`loadPlugin dynamic${DYN_LIB_EXT}`), which the plugin loader understands.
"""

from __future__ import annotations

import re
from collections.abc import Mapping

from ..errors import Loc, SotError, did_you_mean
from .parser import Command, Token

_VAR = re.compile(r"\$(?:\{([A-Za-z_]\w*)\}|([A-Za-z_]\w*))")
_NAME = re.compile(r"^[A-Za-z_]\w*$")


def valid_name(name: str) -> bool:
    """Whether `name` may be used as `$name`."""
    return bool(_NAME.match(name))


def expand_text(text: str, variables: Mapping[str, str], loc: Loc, strict: bool = True) -> str:
    """`text` with every `$name` / `${name}` replaced; an unknown name is an error located at its `$`
    (`strict`) or kept as written."""
    if "$" not in text:
        return text

    def repl(m: re.Match[str]) -> str:
        name = m.group(1) or m.group(2)
        value = variables.get(name)
        if value is None and not strict:
            return m.group(0)
        if value is None:
            given = ", ".join(f"${k}" for k in variables) or "none"
            raise SotError(f"undefined variable '${name}'{did_you_mean(name, list(variables))} (defined: {given}; "
                           f"give it with --param {name}=VALUE or 'param {name} DEFAULT' in the script)",
                           Loc(loc.filename, loc.line, loc.column + m.start()))
        return value

    return _VAR.sub(repl, text)


def _token(tok: Token, variables: Mapping[str, str], strict: bool) -> Token:
    if tok.kind not in ("word", "string") or "$" not in tok.text:
        return tok
    return Token(tok.kind, expand_text(tok.text, variables, tok.loc, strict), tok.loc)


def expand(cmd: Command, variables: Mapping[str, str], strict: bool = True) -> Command:
    """The command with its variables replaced (the same object when it has none)."""
    if "$" not in cmd.head.text and not any("$" in t.text for t in cmd.args):
        return cmd
    return Command(_token(cmd.head, variables, strict), tuple(_token(t, variables, strict) for t in cmd.args))
