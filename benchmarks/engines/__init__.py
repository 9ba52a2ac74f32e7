"""Benchmark engines: one whole-body IK controller each, driven step by step on a workload.

An engine is built (not timed) from a workload, the robot model and the shared references; then each
`step(k)` (timed) sets the references at t_{k+1} = (k + 1) dt, computes the control and integrates it;
`current_q()` gives the Pinocchio configuration reached (for the shared error evaluator, not timed).
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import Any, Protocol

import numpy as np

__all__ = ["ENGINES", "Engine", "EngineInfo", "load_engine", "missing"]


class Engine(Protocol):
    """What the runner needs from an engine."""

    name: str
    strict: bool

    def step(self, k: int) -> None: ...

    def current_q(self) -> np.ndarray: ...

    def info(self) -> dict[str, Any]: ...


class EngineInfo:
    """Where an engine lives and what it needs: a distribution (for versions) and importable modules."""

    def __init__(self, name: str, target: str, dist: str, modules: tuple[str, ...], strict: bool) -> None:
        self.name = name
        self.target = target
        self.dist = dist
        self.modules = modules
        self.strict = strict


ENGINES: dict[str, EngineInfo] = {
    "sotshell": EngineInfo(
        "sotshell", "benchmarks.engines.sotshell_engine:SotshellEngine", "sotshell", ("sotshell",), True
    ),
    # the same scripts through the stack's general path (`sot.compile false`; bench_floor.py, not in the default runs)
    "sotshell-general": EngineInfo(
        "sotshell-general", "benchmarks.engines.sotshell_engine:SotshellGeneralEngine", "sotshell", ("sotshell",), True
    ),
    # ... and with the solver's fast path in Python, not its compiled kernel (bench_floor.py, not in the default runs)
    "sotshell-python-solve": EngineInfo(
        "sotshell-python-solve", "benchmarks.engines.sotshell_engine:SotshellPythonSolveEngine", "sotshell",
        ("sotshell",), True
    ),
    # ... and with the HQP engine "daqp" (DAQP alone, the default until stop 47; talos-limits)
    "sotshell-daqp": EngineInfo(
        "sotshell-daqp", "benchmarks.engines.sotshell_engine:SotshellDaqpEngine", "sotshell", ("sotshell",), True
    ),
    # the floor: the scripts' control written out by hand, no graph (bench_floor.py; not in the default runs)
    "flat": EngineInfo("flat", "benchmarks.engines.flat_engine:FlatEngine", "sotshell", ("sotshell",), True),
    "daqp": EngineInfo("daqp", "benchmarks.peers.daqp_engine:DaqpEngine", "daqp", ("daqp",), True),
    # DAQP started from the last solve's working set, as sotshell's HQP stack starts it (talos-limits)
    "daqp-warm": EngineInfo("daqp-warm", "benchmarks.peers.daqp_engine:DaqpWarmEngine", "daqp", ("daqp",), True),
    # ... and its unmet levels of equalities turned to rows of one norm: the strict optimum, as sotshell's
    # (talos-limits)
    "daqp-one-norm": EngineInfo("daqp-one-norm", "benchmarks.peers.daqp_engine:DaqpOneNormEngine", "daqp",
                                ("daqp",), True),
    "pink": EngineInfo(
        "pink", "benchmarks.peers.pink_engine:PinkEngine", "pin-pink", ("pink", "qpsolvers"), False
    ),
    "mink": EngineInfo(
        "mink", "benchmarks.peers.mink_engine:MinkEngine", "mink", ("mink", "qpsolvers"), False
    ),
}


def missing(name: str) -> list[str]:
    """The modules an engine needs that are not installed (empty: it can run)."""
    return [m for m in ENGINES[name].modules if importlib.util.find_spec(m) is None]


def load_engine(name: str, workload, robot, ref) -> Engine:
    """Build an engine for a workload (import its module on first use)."""
    module, _, cls = ENGINES[name].target.partition(":")
    return getattr(importlib.import_module(module), cls)(workload, robot, ref)
