"""Checks of the values entities read, with the message a user reads when one is wrong."""

from __future__ import annotations

import numpy as np

from ..errors import ArgError


def check_size(v: np.ndarray, n: int, who: str, empty_ok: bool = False) -> np.ndarray:
    """`v` if it has `n` entries (or none, when `empty_ok`: a value not given), else an ArgError that says
    what was expected and what came."""
    if v.shape != (n,) and not (empty_ok and v.size == 0):
        raise ArgError(f"{who} must be a vector of size {n}, got one of size {v.size}")
    return v
