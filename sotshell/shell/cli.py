"""The old place of the command line (`python -m sotshell.shell.cli`): the entry point is `sotshell/cli.py`,
above every layer it assembles. This module only forwards to it (no code of its own)."""

from __future__ import annotations

import sys

from ..cli import main

__all__ = ["main"]

if __name__ == "__main__":
    sys.exit(main())
