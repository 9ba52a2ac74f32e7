"""The number syntax of the SoT language, without numpy: doubles (`nan`, `inf`), integers, booleans, and the
entries of vector and matrix literals. The parser checks literals with it, so `sotshell --check` starts
without importing numpy; `literals` builds the arrays.
"""

from __future__ import annotations

import math
import re

from ..errors import ArgError

_FLOAT_WORDS = {"nan": math.nan, "+nan": math.nan, "-nan": math.nan, "inf": math.inf, "+inf": math.inf,
                "-inf": -math.inf, "infinity": math.inf, "+infinity": math.inf, "-infinity": -math.inf}
_VECTOR_RE = re.compile(r"^\[\s*(\d+)\s*\]\s*\((.*)\)$", re.S)
_MATRIX_RE = re.compile(r"^\[\s*(\d+)\s*,\s*(\d+)\s*\]\s*\((.*)\)$", re.S)
_ROW_RE = re.compile(r"\(([^()]*)\)")


def parse_double(text: str) -> float:
    """A double: `0.64`, `-1e-3`, `nan`, `inf`, `+inf`, `-inf`."""
    word = text.strip().lower()
    if word in _FLOAT_WORDS:
        return _FLOAT_WORDS[word]
    try:
        return float(word)
    except ValueError:
        raise ArgError(f"expected a number, got '{text}'") from None


#: The most digits an integer of a script may have: 18 fit a 64-bit integer, far beyond any size or tick.
MAX_DIGITS = 18


def parse_int(text: str) -> int:
    word = text.strip()
    digits = word.lstrip("+-").lstrip("0")
    if len(digits) > MAX_DIGITS and digits.isdigit():
        raise ArgError(f"integer too large: {len(digits)} digits (at most {MAX_DIGITS})")
    try:
        return int(word)
    except ValueError:
        raise ArgError(f"expected an integer, got '{_short(text)}'") from None


def _short(text: str, n: int = 40) -> str:
    """A word as quoted in a message: at most `n` characters of it."""
    return text if len(text) <= n else text[:n] + "..."


def parse_bool(text: str) -> bool:
    word = text.strip().lower()
    if word in ("true", "1", "on", "yes"):
        return True
    if word in ("false", "0", "off", "no"):
        return False
    raise ArgError(f"expected a boolean (true, false, 1 or 0), got '{text}'")


def _numbers(body: str, what: str) -> list[float]:
    body = body.strip()
    if not body:
        return []
    return [parse_double(part) if part.strip() else _empty(what) for part in body.split(",")]


def _empty(what: str) -> float:
    raise ArgError(f"empty entry in {what}")


def vector_entries(text: str) -> tuple[int, list[float]]:
    """The declared size and the entries of `[n](a,b,...)`; checks that they agree."""
    m = _VECTOR_RE.match(text.strip())
    if not m:
        raise ArgError(f"expected a vector such as [3](0,0,0.64), got '{text}'")
    size = parse_int(m.group(1))
    values = _numbers(m.group(2), "vector")
    if len(values) != size:
        raise ArgError(f"vector literal declares size {size} but has {len(values)} entries")
    return size, values


def matrix_entries(text: str) -> tuple[int, int, list[list[float]]]:
    m = _MATRIX_RE.match(text.strip())
    if not m:
        raise ArgError(f"expected a matrix such as [2,2]((1,0),(0,1)), got '{text}'")
    rows, cols = parse_int(m.group(1)), parse_int(m.group(2))
    body = m.group(3)
    found = _ROW_RE.findall(body)
    if _ROW_RE.sub("", body).replace(",", "").strip():
        raise ArgError(f"malformed matrix literal '{text}': rows must be written (a,b,...)")
    if len(found) != rows:
        raise ArgError(f"matrix literal declares {rows} rows but has {len(found)}")
    values = [_numbers(r, "matrix") for r in found]
    for i, row in enumerate(values):
        if len(row) != cols:
            raise ArgError(f"matrix literal declares {cols} columns but row {i} has {len(row)}")
    return rows, cols, values
