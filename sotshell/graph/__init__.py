"""The dynamic graph: typed, time-stamped signals, entities with declared commands, the pool and plugins.

Nothing robotic lives here; features, tasks and the stack are entity classes built on top.
"""

from .commands import Arg, ArgType, CommandSpec, command
from .entity import Entity
from .pool import Factory, Pool
from .signal import Input, Output, Signal, SignalError
from . import types

__all__ = ["Arg", "ArgType", "CommandSpec", "command", "Entity", "Factory", "Pool", "Input", "Output", "Signal",
           "SignalError", "types"]
