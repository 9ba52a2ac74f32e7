"""dynamic-graph-python's API on sotshell's graph: the Python scripts of the SoT (2011 on) run here.

    sotshell kinetalos.py                               # `import dynamic_graph...` served by sotshell
    sotshell kinetalos.py --param device=mujoco         # on the MuJoCo robot instead of the kinematic one

In a notebook or a test, explicitly::

    import sotshell.dynamic_graph as dg
    dg.install()                                        # `import dynamic_graph` is sotshell's from now on
    dg.configure(device="kinematic", robot="talos")     # optional
    from dynamic_graph import plug
    from dynamic_graph.sot.core import SOT

The graph is the one of an `Interpreter` (`session()`): what a script builds is the same graph a `.sot`
script builds (same entities, same commands, the same tick), and every mistake is a located `SotError` at
the Python line. docs/python.md lists what is supported.
"""

from __future__ import annotations

from typing import Any

from ..graph.signal import Input
from . import _runtime as R
from ._runtime import DynamicGraphError, DynamicGraphTypeError, configure, reset, session
from .classes import wrap as _wrap  # (imported here: its registration in `_runtime` is done before any use)
from .entity import Entity, VerbosityLevel
from .hook import install, installed, uninstall
from .signal_base import SignalBase

__all__ = ["DynamicGraphError", "DynamicGraphTypeError", "Entity", "SignalBase", "VerbosityLevel", "configure",
           "install", "installed", "plug", "reset", "session", "uninstall", "wrap"]


def plug(signal_out: Any, signal_in: Any) -> None:
    """Feed the input `signal_in` from `signal_out` (`plug a.out b.in`); both are signals, else TypeError
    (a located SotError that is a TypeError, as dynamic-graph-python's)."""
    for role, s in (("signalOut", signal_out), ("signalIn", signal_in)):
        if not isinstance(s, SignalBase):
            raise R.located(TypeError(f"plug({role}): expected a signal, got {type(s).__name__} "
                                      f"{getattr(s, 'name', s)!r}"), "plug", DynamicGraphTypeError)
    target = signal_in.obj
    if not isinstance(target, Input):
        raise R.located(ValueError(f"plug: {target.fullname} is an output signal; an input is plugged"), "plug")
    R.run("plug", lambda: target.plug(signal_out.obj))


def wrap(entity: Any) -> Entity:
    """The Python object of an entity of the session (`wrap(session().pool.get('dyn'))`)."""
    return _wrap(entity)


def __getattr__(name: str) -> Any:
    if name in ("entity", "signal_base", "classes"):
        import importlib

        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
