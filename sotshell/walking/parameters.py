"""The walking engine's parameters: one table with each parameter's spelling, unit, default and bounds.

Why one table: the engine's constructor (its defaults), ``set_parameter`` (its checks), the PatternGenerator's
``parsecmd`` sub-commands (their spellings and help) and the robot files' ``[walking]`` defaults all read the
same row, so a bound or a default is written once.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

__all__ = ["Parameter", "PARAMETERS", "PARAMETER_NAMES", "SUPPORTED_WALKMODES", "validated", "parameter_key"]


class Parameter(NamedTuple):
    """A parameter a script sets: its ``parsecmd`` spelling (jrl-walkgen's), its unit and what it is; its
    default, and the bounds a value must keep (``low``/``high``, ``None``: none; ``strict``: the bound itself is
    refused; ``bound``: how the error message words the range)."""

    spelling: str
    unit: str
    help: str
    default: Any = None
    low: float | None = None
    high: float | None = None
    strict_low: bool = False
    bound: str = ""


#: The engine's parameters by canonical name, each spelling written once: the engine accepts both names
#: (``set_parameter``), and the PatternGenerator's ``parsecmd`` sub-commands are made from this table.
#: (``single_support``'s lower bound is 2 dt, which depends on the period: checked in ``validated``.)
PARAMETERS: dict[str, Parameter] = {
    "single_support": Parameter("singlesupporttime", "s", "duration of a single support (swing), s", 0.8),
    "double_support": Parameter("doublesupporttime", "s", "duration of a double support between steps, s", 0.2,
                                0.0, bound="a time >= 0 s"),
    "step_height": Parameter("stepheight", "m", "swing foot height, m", 0.05, 0.0, 0.5, bound="0 <= h <= 0.5 m"),
    "com_height": Parameter("comheight", "m", "CoM height above the feet for the model and the reference, m",
                            None, 0.0, strict_low=True, bound="a height > 0 m"),
    "omega": Parameter("omega", "deg", "swing foot pitch: toe down after lift-off, toe up before landing, deg", 0.0,
                       -45.0, 45.0, bound="a foot pitch of at most 45 degrees"),
    "walkmode": Parameter("walkmode", "", "0 normal walking, 4 the same (upper body left to the caller)", 0),
    "max_step_length": Parameter("maxsteplength", "m", "longest step accepted (from side by side), m", 0.4,
                                 0.0, strict_low=True, bound="a length > 0 m"),
    "max_step_yaw": Parameter("maxstepyaw", "deg", "largest turn per step, deg", 30.0, 0.0, 90.0, strict_low=True,
                              bound="0 < angle <= 90 degrees"),
    "min_foot_distance": Parameter("minfootdistance", "m", "closest the feet may be (sideways), m", 0.14,
                                   0.0, strict_low=True, bound="a distance > 0 m"),
    "initial_double_support": Parameter("initialdoublesupporttime", "s",
                                        "first double support (the ZMP moves onto the support foot), s", 1.0,
                                        0.0, bound="a time >= 0 s"),
    "final_double_support": Parameter("finaldoublesupporttime", "s", "last double support (ZMP to the middle), s",
                                      1.0, 0.0, bound="a time >= 0 s"),
}

#: accepted parameter names (the ``parsecmd`` spellings included, lower case) -> canonical name
PARAMETER_NAMES: dict[str, str] = {
    **{name: name for name in PARAMETERS},
    **{p.spelling.lower(): name for name, p in PARAMETERS.items()},
    "walk_mode": "walkmode",
}

SUPPORTED_WALKMODES = {0: "normal walking", 4: "normal walking, upper body frozen by the caller"}


def parameter_key(name: str) -> str:
    """The canonical name of ``name`` (canonical or ``parsecmd`` spelling, with or without ``:``)."""
    key = PARAMETER_NAMES.get(str(name).lstrip(":").lower())
    if key is None:
        raise ValueError(f"unknown parameter {name!r}; expected one of {sorted(PARAMETER_NAMES)}")
    return key


def _walkmode(value: Any) -> int:
    try:
        mode = int(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"walkmode: expected an integer, got {value!r}") from exc
    if mode != value and not (isinstance(value, str) and value.strip() == str(mode)):
        raise ValueError(f"walkmode: expected an integer, got {value!r}")
    if mode not in SUPPORTED_WALKMODES:
        raise ValueError(
            f"walkmode {mode} is not supported; expected one of "
            + ", ".join(f"{k} ({v})" for k, v in SUPPORTED_WALKMODES.items())
        )
    return mode


def validated(name: str, value: Any, dt: float) -> Any:
    """The value converted and checked for the canonical ``name`` at the period ``dt``; ValueError naming what
    was expected."""
    if name == "walkmode":
        return _walkmode(value)
    try:
        v = float(value)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a number, got {value!r}") from exc
    if not math.isfinite(v):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    if name == "single_support":
        if v < 2 * dt - 1e-12:
            raise ValueError(f"single_support: expected a time >= 2 dt = {2 * dt:g} s, got {v:g}")
        return v
    p = PARAMETERS[name]
    ok = p.low is None or (v > p.low if p.strict_low else v >= p.low)
    ok = ok and (p.high is None or v <= p.high)
    if not ok:
        raise ValueError(f"{name}: expected {p.bound}, got {v:g}")
    return v
