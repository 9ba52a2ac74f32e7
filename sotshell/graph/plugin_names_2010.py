"""The 2010 plugin names, now in `graph/names_2010.py` with the rest of the 2010 names (kept importable here)."""

from .names_2010 import LAB_CLASSES_2010, LAB_PLUGINS_2010, PLUGIN_NAMES_2010

__all__ = ["LAB_CLASSES_2010", "LAB_PLUGINS_2010", "PLUGIN_NAMES_2010"]
