"""`MultiBound` vectors, sot-core's values of the tasks with inequalities, and their text form.

A bound is single (an equality value, ``1.2``) or double with either side optional: ``(-7.8,9.1)``,
``(3.4,--)`` (lower only), ``(--,5.6)`` (upper only). A vector of them reads as sot-core's stream does,
``[3](1.2,(3.4,--),(--,5.6))``. In sotshell a vector of bounds is two arrays, ``lo`` and ``hi`` (-inf / +inf for
an absent side, ``lo == hi`` for a single bound), plus which entries are single: what the HQP solver reads.
"""

from __future__ import annotations

import math
import re

import numpy as np

from ..errors import ArgError
from .numbers import parse_double

__all__ = ["MultiBounds", "format_multibound", "parse_multibound"]


class MultiBounds:
    """A vector of bounds: ``lo <= value <= hi`` per entry; ``single[i]``: the entry is an equality value."""

    __slots__ = ("lo", "hi", "single")

    def __init__(self, lo: np.ndarray, hi: np.ndarray, single: np.ndarray | None = None) -> None:
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.single = np.zeros(self.lo.shape, dtype=bool) if single is None else np.asarray(single, dtype=bool)
        if self.lo.shape != self.hi.shape or self.lo.ndim != 1 or self.single.shape != self.lo.shape:
            raise ArgError(f"bounds of sizes {self.lo.size} and {self.hi.size}")

    @classmethod
    def equal(cls, values: np.ndarray) -> MultiBounds:
        """Single bounds: the equality values of an ordinary task."""
        v = np.asarray(values, dtype=float)
        return cls(v, v.copy(), np.ones(v.shape, dtype=bool))

    @property
    def size(self) -> int:
        return int(self.lo.size)

    def __len__(self) -> int:
        return self.size

    def __eq__(self, other: object) -> bool:
        return isinstance(other, MultiBounds) and np.array_equal(self.lo, other.lo) and \
            np.array_equal(self.hi, other.hi) and np.array_equal(self.single, other.single)

    def copy(self) -> MultiBounds:
        return MultiBounds(self.lo.copy(), self.hi.copy(), self.single.copy())

    def __repr__(self) -> str:
        return f"MultiBounds({format_multibound(self)})"


_NUM = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?inf"
_ITEM = re.compile(rf"\s*(?:\(\s*(--|{_NUM})\s*,\s*(--|{_NUM})\s*\)|({_NUM}))\s*")


def parse_multibound(text: str) -> MultiBounds:
    """``[n](b1,b2,...)``, each b a number (single) or ``(inf,sup)`` with ``--`` for an absent side."""
    t = text.strip()
    m = re.match(r"\[\s*(\d+)\s*\]\s*\(", t)
    if not m or not t.endswith(")"):
        raise ArgError(f"expected bounds such as [2](0.5,(--,1)) (sot-core's MultiBound vector), got '{text}'")
    n = int(m.group(1))
    body = t[m.end():-1]
    lo = np.empty(n)
    hi = np.empty(n)
    single = np.zeros(n, dtype=bool)
    pos, i = 0, 0
    while body.strip() or i < n:
        if i >= n:
            raise ArgError(f"bounds '{text}': more than the {n} entries announced")
        it = _ITEM.match(body, pos)
        if not it:
            raise ArgError(f"bounds '{text}': entry {i + 1} is not a number or (inf,sup) with -- for an absent "
                           f"side")
        a, b, s = it.groups()
        if s is not None:
            lo[i] = hi[i] = parse_double(s)
            single[i] = True
        else:
            lo[i] = -math.inf if a == "--" else parse_double(a)
            hi[i] = math.inf if b == "--" else parse_double(b)
            if lo[i] > hi[i]:
                raise ArgError(f"bounds '{text}': entry {i + 1} has its lower bound above its upper bound")
        pos = it.end()
        i += 1
        if pos >= len(body):
            break
        if body[pos] != ",":
            raise ArgError(f"bounds '{text}': expected ',' after entry {i}")
        pos += 1
    if i != n:
        raise ArgError(f"bounds '{text}': {i} entries but {n} announced")
    return MultiBounds(lo, hi, single)


def _num(x: float) -> str:
    return f"{x:.12g}"


def format_multibound(b: MultiBounds) -> str:
    """sot-core's stream form: ``[n](single,(inf,sup),(--,sup),...)``."""
    parts = []
    for lo, hi, s in zip(b.lo.tolist(), b.hi.tolist(), b.single.tolist()):
        if s:
            parts.append(_num(lo))
        else:
            parts.append(f"({'--' if lo == -math.inf else _num(lo)},{'--' if hi == math.inf else _num(hi)})")
    return f"[{b.size}]({','.join(parts)})"
