"""Value literals of the SoT language: numbers, booleans, vectors, matrices, flags.

`get` prints values in the same form that `set` reads, so what one prints can be pasted into the other.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..errors import ArgError
from .numbers import matrix_entries, parse_bool, parse_double, parse_int, vector_entries

__all__ = ["Flags", "check_homogeneous", "format_double", "format_matrix", "format_vector", "matrix_entries",
           "parse_bool", "parse_double", "parse_flags", "parse_homogeneous", "parse_int", "parse_matrix",
           "parse_vector", "vector_entries"]

def parse_vector(text: str) -> np.ndarray:
    """A vector `[3](0,-0,0.64)`; a plain number is read as a vector of size 1."""
    stripped = text.strip()
    if not stripped.startswith("["):
        try:
            return np.array([parse_double(stripped)])
        except ArgError:
            raise ArgError(f"expected a vector such as [3](0,0,0.64), got '{text}'") from None
    return np.array(vector_entries(stripped)[1], dtype=float)


def parse_matrix(text: str) -> np.ndarray:
    rows, cols, values = matrix_entries(text)
    return np.array(values, dtype=float).reshape(rows, cols)


_LAST_ROW = np.array([0.0, 0.0, 0.0, 1.0])
_EYE3 = np.eye(3)


def check_homogeneous(m: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """A 4x4 rigid transform: orthonormal rotation of determinant 1 and last row (0,0,0,1).

    Cheap (a few microseconds): references are set every tick by some scripts."""
    if m.shape != (4, 4):
        raise ArgError(f"a homogeneous matrix is 4x4, got {m.shape[0]}x{m.shape[1]}" if m.ndim == 2
                       else f"a homogeneous matrix is 4x4, got an array of shape {m.shape}")
    if np.abs(m[3] - _LAST_ROW).max() > tol:
        raise ArgError("not a rigid transform: the last row of a homogeneous matrix must be (0,0,0,1)")
    r = m[:3, :3]
    (a, b, c), (d, e, f), (g, h, i) = r.tolist()
    det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g)
    if not np.abs(r @ r.T - _EYE3).max() <= tol or det < 0:
        raise ArgError("not a rigid transform: the rotation part is not orthonormal with determinant 1")
    return m


def parse_homogeneous(text: str) -> np.ndarray:
    return check_homogeneous(parse_matrix(text))


class Flags:
    """A set of bits where the rightmost character of a literal is bit 0.

    Bits at or above `width` all equal `ext`, so `...1` (every bit set) is `Flags(1, 1, True)`.
    Used to select rows of features and tasks (`selec`, `controlSelec`).
    """

    __slots__ = ("bits", "width", "ext", "_cache")

    def __init__(self, bits: int = 0, width: int = 0, ext: bool = True) -> None:
        self.width = width
        self.bits = bits & ((1 << width) - 1)
        self.ext = ext
        self._cache: dict[int, np.ndarray] = {}

    @classmethod
    def all(cls) -> Flags:
        return cls(0, 0, True)

    def __call__(self, i: int) -> bool:
        return bool(self.bits >> i & 1) if i < self.width else self.ext

    def _expand(self, width: int) -> int:
        extra = ((1 << width) - 1) ^ ((1 << self.width) - 1) if self.ext and width > self.width else 0
        return self.bits | extra

    def _combine(self, other: Flags, op) -> Flags:
        w = max(self.width, other.width)
        return Flags(op(self._expand(w), other._expand(w)), w, bool(op(int(self.ext), int(other.ext))))

    def __and__(self, other: Flags) -> Flags:
        return self._combine(other, lambda a, b: a & b)

    def __or__(self, other: Flags) -> Flags:
        return self._combine(other, lambda a, b: a | b)

    def __invert__(self) -> Flags:
        return Flags(~self.bits, self.width, not self.ext)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Flags):
            return NotImplemented
        w = max(self.width, other.width)
        return self.ext == other.ext and self._expand(w) == other._expand(w)

    def __hash__(self) -> int:
        return hash(str(self))

    def indices(self, n: int) -> np.ndarray:
        """The selected rows among the first n (cached: called every tick)."""
        idx = self._cache.get(n)
        if idx is None:
            idx = np.array([i for i in range(n) if self(i)], dtype=np.intp)
            self._cache[n] = idx
        return idx

    def count(self, n: int) -> int:
        return len(self.indices(n))

    def __str__(self) -> str:
        # (one conversion to a string: a per-bit shift is quadratic in the width of `#0:999999`)
        digits = format(self.bits, "b").zfill(self.width) if self.width else ""
        digits = digits.lstrip("1" if self.ext else "0")  # leading digits equal to the extension say nothing
        if self.ext:
            return "...1" + digits
        return digits or "0"

    __repr__ = __str__


#: The most bits a flags literal may name (rows of a task: far more than any has).
MAX_FLAG_BITS = 1_000_000
_FLAG_RANGE = re.compile(r"^#(!?)(\d+)(:?)(\d*)$")


def parse_flags(text: str) -> Flags:
    """`000111`, `...1`, `#2:5` (bits 2..5), `#3:` (3 and above), `#!0:2` (all but 0..2), `#22` (bit 22
    alone: 2010's single-bit flag, `setflag gripdes.selec #22`)."""
    t = text.strip()
    m = _FLAG_RANGE.match(t)
    if m:
        neg, a, b = m.group(1) == "!", parse_int(m.group(2)), m.group(4)
        if not m.group(3):  # `#N`: the one bit N
            b = m.group(2)
        if max(a, parse_int(b) if b else 0) >= MAX_FLAG_BITS:
            raise ArgError(f"flags range '{text}': bits are numbered 0 to {MAX_FLAG_BITS - 1:,}")
        if b == "":
            f = Flags(0, a, True)
        else:
            hi = parse_int(b)
            if hi < a:
                raise ArgError(f"flags range '{text}': the end {hi} is before the start {a}")
            f = Flags(((1 << (hi + 1)) - 1) ^ ((1 << a) - 1), hi + 1, False)
        return ~f if neg else f
    ext = False
    if t.startswith("..."):
        t = t[3:]
        if not t or t[0] not in "01":
            raise ArgError(f"expected flags such as ...1 after '...', got '{text}'")
        ext = t[0] == "1"
    if not t or any(c not in "01" for c in t):
        raise ArgError(f"expected flags (digits 0/1, '...1', '#a:b' or '#!a:b'), got '{text}'")
    return Flags(int(t, 2), len(t), ext)


def format_double(x: float) -> str:
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    r = repr(float(x))
    return r[:-2] if r.endswith(".0") else r


def format_vector(v: np.ndarray) -> str:
    return f"[{len(v)}](" + ",".join(format_double(x) for x in v) + ")"


def format_matrix(m: np.ndarray, style: str = "sot") -> str:
    if style == "matlab":
        return "[" + ";".join(" ".join(format_double(x) for x in row) for row in m) + "]"
    if style == "simple":
        return "\n".join(" ".join(f"{x: .6g}" for x in row) for row in m)
    rows = ",".join("(" + ",".join(format_double(x) for x in row) + ")" for row in m)
    return f"[{m.shape[0]},{m.shape[1]}]({rows})"
