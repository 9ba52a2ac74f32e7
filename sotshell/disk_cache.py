"""The directory of sotshell's disk cache (compiled MuJoCo models, compiled kernels): one rule for all of them.

``SOTSHELL_CACHE`` names the directory (default ``$XDG_CACHE_HOME/sotshell`` or ``~/.cache/sotshell``);
``SOTSHELL_CACHE=off`` turns the disk cache off.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir"]


def cache_dir() -> Path | None:
    """Where sotshell keeps what it compiled (None: the disk cache is off)."""
    env = os.environ.get("SOTSHELL_CACHE", "")
    if env.lower() in ("off", "0", "no", "none"):
        return None
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "sotshell"
