"""The parameters of a sweep: `--param name=a:b:step` (a range), `--param name=v1,v2` (a list), as a grid
or a random sample.

A value is text, the way a script variable holds it (`$force` is replaced by the text); ranges give
numbers written without float noise (0.1 + 0.2 is "0.3"). `robot` is reserved: it picks the robot of each run.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..language.variables import valid_name

ROBOT = "robot"


class ParamError(ValueError):
    """A `--param` the sweep cannot read (the message says which and why)."""


@dataclass(frozen=True)
class ParamSpec:
    """One swept parameter: its grid values, and for a range its bounds (a random sample draws in them;
    `whole`: a range of whole numbers, whose draws are whole numbers too, as a tick count must be)."""

    name: str
    values: tuple[str, ...]
    low: float | None = None
    high: float | None = None
    whole: bool = False

    @property
    def is_range(self) -> bool:
        return self.low is not None


def number_text(x: float) -> str:
    """A float as a script would write it: 12 significant digits at most, integers without a point."""
    text = f"{x:.12g}"
    return "0" if text == "-0" else text


def parse_param(spec: str) -> ParamSpec:
    """`name=a:b:step` (a to b inclusive), `name=v1,v2,...` or `name=v`."""
    name, eq, rest = spec.partition("=")
    name = name.strip()
    if not eq or not name:
        raise ParamError(f"--param '{spec}': expected NAME=FIRST:LAST:STEP or NAME=V1,V2,...")
    if not valid_name(name):
        raise ParamError(f"--param '{spec}': '{name}' is not a variable name (letters, digits and _, "
                         f"not starting with a digit)")
    rest = rest.strip()
    if not rest:
        raise ParamError(f"--param '{spec}': no value after '='")
    if ":" in rest and "," not in rest and name != ROBOT:
        parts = rest.split(":")
        if len(parts) != 3:
            raise ParamError(f"--param '{spec}': a range is FIRST:LAST:STEP (three numbers)")
        try:
            a, b, step = (float(p) for p in parts)
        except ValueError:
            raise ParamError(f"--param '{spec}': a range is FIRST:LAST:STEP, of numbers") from None
        if not all(math.isfinite(v) for v in (a, b, step)) or step <= 0 or b < a:
            raise ParamError(f"--param '{spec}': a range needs FIRST <= LAST and a STEP > 0")
        n = int(math.floor((b - a) / step + 1e-9)) + 1
        if n > 100_000:
            raise ParamError(f"--param '{spec}': {n} values are too many for one parameter")
        whole = all(v == int(v) for v in (a, b, step))
        return ParamSpec(name, tuple(number_text(a + i * step) for i in range(n)), a, b, whole)
    values = tuple(v.strip() for v in rest.split(","))
    if any(not v for v in values):
        raise ParamError(f"--param '{spec}': an empty value in the list")
    return ParamSpec(name, values)


def parse_params(specs: list[str]) -> list[ParamSpec]:
    out = [parse_param(s) for s in specs]
    names = [p.name for p in out]
    for n in names:
        if names.count(n) > 1:
            raise ParamError(f"--param {n} is given twice")
    return out


def combinations(params: list[ParamSpec], samples: int | None = None, seed: int | None = None) -> list[dict[str, str]]:
    """Every combination (the grid), or `samples` random ones: a range is drawn uniformly between its
    bounds (a range of whole numbers, `pushtick=720:1115:5`, draws whole numbers: a script's integer argument
    takes no 812.37), a list value is picked at random (`seed` makes the draw repeatable)."""
    if samples is None:
        names = [p.name for p in params]
        return [dict(zip(names, combo)) for combo in itertools.product(*(p.values for p in params))]
    if samples < 1:
        raise ParamError(f"--samples must be at least 1, got {samples}")
    rng = np.random.default_rng(seed)
    runs: list[dict[str, str]] = []
    for _ in range(samples):
        run: dict[str, str] = {}
        for p in params:
            if p.is_range and p.whole:
                run[p.name] = number_text(float(rng.integers(int(p.low), int(p.high), endpoint=True)))
            elif p.is_range:
                run[p.name] = number_text(float(rng.uniform(p.low, p.high)))
            else:
                run[p.name] = p.values[int(rng.integers(len(p.values)))]
        runs.append(run)
    return runs
