"""sotshell: an interpreter for the Stack of Tasks scripting language.

    from sotshell import Interpreter, SotError
    it = Interpreter()
    it.execute("new VectorConstant v")
"""

from .errors import SotError

__version__ = "0.1.0"
__all__ = ["Interpreter", "SotError", "__version__"]


def __getattr__(name: str):
    if name == "Interpreter":
        from .shell.interpreter import Interpreter

        return Interpreter
    raise AttributeError(name)
