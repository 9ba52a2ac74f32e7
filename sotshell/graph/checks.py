"""Checks of the values entities read, with the message a user reads when one is wrong."""

from __future__ import annotations

import math

import numpy as np

from ..errors import ArgError


def check_size(v: np.ndarray, n: int, who: str, empty_ok: bool = False) -> np.ndarray:
    """`v` if it has `n` entries (or none, when `empty_ok`: a value not given), else an ArgError that says
    what was expected and what came."""
    if v.shape != (n,) and not (empty_ok and v.size == 0):
        raise ArgError(f"{who} must be a vector of size {n}, got one of size {v.size}")
    return v


def check_homo(m: np.ndarray, who: str) -> np.ndarray:
    """`m` if it is 4x4 (a homogeneous matrix, as an estimator reads a pose), else an ArgError saying what came."""
    if m.shape != (4, 4):
        raise ArgError(f"{who} must be a 4x4 homogeneous matrix, got a {m.shape[0]}x{m.shape[1]} matrix")
    return m


def in_range(lo: float, hi: float, what: str):
    """A validator of a double input: finite, within [lo, hi] (a gain, a damping), else an ArgError."""
    def check(x: float) -> float:
        if not (lo <= x <= hi):
            raise ArgError(f"expected {what} between {lo:g} and {hi:g}, got {x:g}")
        return x

    return check


def positive(what: str, strict: bool = True):
    """A validator of a double input: finite and > 0 (`strict`: a period, a time constant) or >= 0 (a gain
    that may be off), else an ArgError naming `what`."""
    def check(v: float) -> float:
        if not math.isfinite(v) or v < 0.0 or (strict and v == 0.0):
            raise ArgError(f"{what}: expected a {'positive' if strict else 'non-negative'} number, got {v}")
        return v

    return check


def finite(what: str):
    """A validator of a vector or matrix input: no nan or inf."""
    def check(v: np.ndarray) -> np.ndarray:
        if not np.isfinite(v).all():
            raise ArgError(f"{what} must be finite, got nan or inf")
        return v

    return check


#: A task's gain λ (1/s): beyond this, one 5 ms tick would overshoot the error by orders of magnitude.
MAX_GAIN = 1e4
#: The damping of a pseudo-inverse: beyond this, a task hardly moves at all.
MAX_DAMPING = 1e3
