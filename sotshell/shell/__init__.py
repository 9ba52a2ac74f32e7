"""The interpreter, its builtins, the command registry, --check and the interactive prompt.

Importing the package declares the builtins (`builtins.py`, `builtins_2010.py`), so that the registry's tables
(`registry.py`) are full whichever module of the shell is used first."""

from . import builtins as _builtins  # noqa: F401 - (its import registers every builtin, the 2010 ones included)
