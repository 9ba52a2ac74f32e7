"""Plugins: Python modules that register entity classes (`loadPlugin` / `unloadPlugin`).

A plugin module defines `register(factory)` or a list `ENTITY_CLASSES`. It is named as an importable module,
a `.py` file, or an entry point of the group `sotshell.plugins`. The names of the old shell's shared libraries
(`sot-core.so`, `dynamic.so`, ...) name the built-in library.
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from pathlib import Path
from types import ModuleType

from ..errors import ArgError
from .names_2010 import HARDWARE_NOTE, LAB_PLUGINS_2010, LIBRARY_PLUGINS
from .pool import Pool

#: The plugin names that name the built-in library (`graph/names_2010.py`).
HISTORICAL = LIBRARY_PLUGINS


def historical_name(name: str, known: frozenset[str] | set[str] | None = None) -> str | None:
    """The stem of an old plugin name (`lib/plugin/sot-core.so` -> `sot-core`) if it is one we know (of `known`,
    by default the libraries' names)."""
    known = HISTORICAL if known is None else known
    stem = Path(name).name
    for suffix in (".so", ".dll", ".dylib", ".la", "${DYN_LIB_EXT}", "$(DYN_LIB_EXT)"):  # cmake templates
        if stem.endswith(suffix):
            stem = stem[: -len(suffix)]
    if stem.startswith("lib"):
        stem = stem[3:] if stem[3:] in known else stem
    return stem if stem in known else None


class PluginRegistry:
    """What each loaded plugin registered, so that `unloadPlugin` can take it back."""

    def __init__(self, pool: Pool) -> None:
        self.pool = pool
        self.loaded: dict[str, list[str]] = pool.factory.plugins  # (put back with the factory's snapshot)

    def load(self, name: str, directory: str | None = None) -> str:
        """Load a plugin; returns a short message of what it added."""
        hist = historical_name(name)
        if hist is not None:
            self.loaded.setdefault(hist, [])
            return ""
        lab = historical_name(name, LAB_PLUGINS_2010)
        if lab is not None:
            self.loaded.setdefault(lab, [])
            return (f"note: {HARDWARE_NOTE} (plugin '{lab}' was the laboratory's own for the "
                    f"HRP-2 experiments: its classes are not in sotshell)")
        if name in self.loaded:
            return f"plugin '{name}' is already loaded"
        module = self._import(name, directory)
        factory = self.pool.factory
        saved = factory.snapshot()
        before = set(factory.names())
        register = getattr(module, "register", None)
        classes = getattr(module, "ENTITY_CLASSES", None)
        try:
            if callable(register):
                register(factory)
            elif classes:
                for cls in classes:
                    factory.register(cls.class_name, cls, plugin=name)
                    for alias in getattr(cls, "aliases", ()):
                        factory.register(alias, cls, plugin=name)
            else:
                raise ArgError(f"plugin '{name}' defines neither register(factory) nor ENTITY_CLASSES")
        except BaseException as e:  # the factory as it was: no half-registered plugin (SystemExit included)
            factory.restore(saved)
            if isinstance(e, ArgError):
                raise
            raise ArgError(f"plugin '{name}': register() failed: {type(e).__name__}: {e}") from None
        added = sorted(set(self.pool.factory.names()) - before, key=str.lower)
        for cls_name in added:
            self.pool.factory.register(cls_name, self.pool.factory.lookup(cls_name), plugin=name)
        self.loaded[name] = added
        return f"plugin '{name}': {len(added)} class{'es' if len(added) != 1 else ''} ({', '.join(added)})"

    def _import(self, name: str, directory: str | None) -> ModuleType:
        path = Path(directory, name) if directory else Path(name)
        if path.suffix == ".py" or path.is_file():
            if not path.is_file():
                raise ArgError(f"plugin file '{path}' does not exist")
            spec = importlib.util.spec_from_file_location(f"sotshell_plugin_{path.stem}", path)
            if spec is None or spec.loader is None:
                raise ArgError(f"cannot load plugin file '{path}'")
            module = importlib.util.module_from_spec(spec)
            try:
                spec.loader.exec_module(module)
            except BaseException as e:  # a broken plugin is a user error (SystemExit, Ctrl-C at import too)
                raise ArgError(f"plugin file '{path}' failed to load: {type(e).__name__}: {e}") from None
            return module
        from importlib.metadata import entry_points

        for ep in entry_points(group="sotshell.plugins"):
            if ep.name == name:
                try:
                    return ep.load()
                except BaseException as e:  # noqa: BLE001 - reported, the shell goes on
                    raise ArgError(f"plugin '{name}' failed to load: {type(e).__name__}: {e}") from None
        if directory:
            sys.path.insert(0, directory)
        try:
            return importlib.import_module(name)
        except ModuleNotFoundError:
            raise ArgError(f"plugin '{name}' not found: not a known library name, a .py file, an importable module "
                           f"or an entry point of 'sotshell.plugins'") from None
        except BaseException as e:  # SystemExit or KeyboardInterrupt raised at import: not the shell's exit
            raise ArgError(f"plugin '{name}' failed to load: {type(e).__name__}: {e}") from None
        finally:
            if directory:
                sys.path.remove(directory)

    def unload(self, name: str) -> str:
        hist = historical_name(name) or historical_name(name, LAB_PLUGINS_2010)
        key = hist if hist is not None else name
        if key not in self.loaded:
            raise ArgError(f"plugin '{name}' is not loaded (loaded: {', '.join(self.loaded) or 'none'})")
        classes = self.loaded[key]
        users = [e for e in self.pool.entities.values() if e.class_name in classes or
                 any(self.pool.factory.has(c) and type(e) is self.pool.factory.lookup(c) for c in classes)]
        if users:
            raise ArgError(f"cannot unload plugin '{name}': entities of its classes exist "
                           f"({', '.join(f'{e.name} ({e.class_name})' for e in users)}); destroy them first")
        for c in classes:
            self.pool.factory.unregister(c)
        del self.loaded[key]
        return f"plugin '{name}' unloaded" + (f" ({', '.join(classes)} removed)" if classes else "")
