"""The import hook: `import dynamic_graph...` served by sotshell, only where asked.

`install()` (done by `sotshell script.py`, or by a notebook: `import sotshell.dynamic_graph as dg;
dg.install()`) puts a finder first on `sys.meta_path` for the names `dynamic_graph` and `dynamic_graph.*`:
each is sotshell's module of the same path under `sotshell.dynamic_graph` (the helpers: matrix_util,
meta_tasks_kine, humanoid_robot, ...) or a module of entity classes (`classes.MODULES`). `uninstall()`
removes the finder and those modules, so a real dynamic-graph installation is never shadowed outside.

Under the hook, two things of the ROS/Pinocchio 2 world the scripts assume are given too, each with a note:
`rospkg` (when it is not installed) finds a ROS package among example-robot-data's robots
(`package://talos_description` -> its talos_data), and pinocchio's `RobotWrapper(urdf, dirs, root)` (the
constructor of Pinocchio 2, since renamed `BuildFromURDF`) with `initDisplay` / `display` (no Gepetto
viewer here: nothing is shown; `--viewer` shows the MuJoCo robot).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import importlib.util
import sys
import types as pytypes
from pathlib import Path
from typing import Any

from . import _runtime as R

PREFIX = "dynamic_graph"
_HERE = "sotshell.dynamic_graph"


class _Loader(importlib.abc.Loader):
    """Gives the module already made (sotshell's own, or one of entity classes) under the alias name."""

    def __init__(self, module: pytypes.ModuleType) -> None:
        self.module = module
        self.spec = getattr(module, "__spec__", None)  # a sotshell module's own spec, kept as it was

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> pytypes.ModuleType:
        return self.module

    def exec_module(self, module: pytypes.ModuleType) -> None:
        if self.spec is not None:  # (the import machinery set the alias's spec on it)
            module.__spec__ = self.spec


class DynamicGraphFinder(importlib.abc.MetaPathFinder):
    """Serves `dynamic_graph.*` (and `rospkg` when absent) from sotshell."""

    def find_spec(self, fullname: str, path: Any = None, target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if fullname == "rospkg":
            return self._rospkg()
        if fullname != PREFIX and not fullname.startswith(PREFIX + "."):
            return None
        module = _module_for(fullname[len(PREFIX) + 1:] if fullname != PREFIX else "")
        if module is None:
            return None
        is_pkg = hasattr(module, "__path__")
        spec = importlib.machinery.ModuleSpec(fullname, _Loader(module), is_package=is_pkg)
        if is_pkg:
            spec.submodule_search_locations = []
        return spec

    def _rospkg(self) -> importlib.machinery.ModuleSpec | None:
        for finder in sys.meta_path:
            if finder is self or not hasattr(finder, "find_spec"):
                continue
            try:
                if finder.find_spec("rospkg", None) is not None:
                    return None  # a real rospkg: left alone
            except Exception:  # noqa: BLE001 - a broken finder is not ours to report
                continue
        from . import rospkg_stand_in

        return importlib.machinery.ModuleSpec("rospkg", _Loader(rospkg_stand_in.module()))


def _module_for(path: str) -> pytypes.ModuleType | None:
    """sotshell's module for `dynamic_graph.<path>`."""
    from .classes import MODULES, PACKAGES, class_module

    real = f"{_HERE}.{path}" if path else _HERE
    real = real.replace(".dynamics_pinocchio", ".dynamic_pinocchio")
    try:
        return importlib.import_module(real)
    except ModuleNotFoundError as e:
        if e.name is None or not real.startswith(e.name):
            raise  # a module that the real one imports is missing: its own error
    key = path.replace("dynamics_pinocchio", "dynamic_pinocchio")
    if key in MODULES:
        return class_module(f"{PREFIX}.{path}", MODULES[key])
    if key in PACKAGES:
        mod = class_module(f"{PREFIX}.{path}", ())
        mod.__path__ = []  # type: ignore[attr-defined]
        return mod
    return None


_FINDER = DynamicGraphFinder()
_PATCHED: list[tuple[Any, str, Any]] = []


def installed() -> bool:
    return _FINDER in sys.meta_path


def install() -> None:
    """Serve `dynamic_graph.*` from sotshell in this process (until `uninstall`)."""
    if installed():
        return
    _drop_modules()
    sys.meta_path.insert(0, _FINDER)
    _patch_pinocchio()


def uninstall() -> None:
    """Stop serving: the finder and the modules it served go."""
    if _FINDER in sys.meta_path:
        sys.meta_path.remove(_FINDER)
    _drop_modules()
    while _PATCHED:
        obj, attr, old = _PATCHED.pop()
        if old is _MISSING:
            delattr(obj, attr)
        else:
            setattr(obj, attr, old)


_MISSING = object()


def _drop_modules() -> None:
    for name in [n for n in sys.modules if n == PREFIX or n.startswith(PREFIX + ".")]:
        del sys.modules[name]
    mod = sys.modules.get("rospkg")
    if mod is not None and getattr(mod, "__sotshell__", False):
        del sys.modules["rospkg"]


def _patch(obj: Any, attr: str, value: Any) -> None:
    _PATCHED.append((obj, attr, obj.__dict__.get(attr, _MISSING)))
    setattr(obj, attr, value)


def _patch_pinocchio() -> None:
    """Pinocchio 2's `RobotWrapper(filename, package_dirs, root_joint)` and its Gepetto display."""
    try:
        from pinocchio.robot_wrapper import RobotWrapper
    except ImportError:  # pragma: no cover - pinocchio is a dependency of sotshell
        return
    original = RobotWrapper.__init__

    def __init__(self: Any, model: Any = None, *args: Any, **kw: Any) -> None:
        if isinstance(model, (str, Path)):
            R.note_once("robotwrapper", "RobotWrapper(urdf, package_dirs, root_joint): Pinocchio 2's constructor, "
                        "read as RobotWrapper.BuildFromURDF (example-robot-data's meshes found too)")
            dirs = list(args[0]) if args and args[0] is not None else list(kw.pop("package_dirs", None) or [])
            rest = args[1:]
            from ..robots.description import example_robot_data_dir

            from .rospkg_stand_in import resolve

            share = example_robot_data_dir().parent.parent
            dirs.append(str(share))
            self.initFromURDF(resolve(str(model)), dirs, *rest, **kw)
            return
        original(self, model, *args, **kw)

    def initDisplay(self: Any, *args: Any, **kw: Any) -> None:
        R.note_once("display", "RobotWrapper.initDisplay / display: no Gepetto viewer here, nothing is shown "
                    "(sotshell --viewer shows the MuJoCo robot)")

    def display(self: Any, q: Any) -> None:
        initDisplay(self)

    _patch(RobotWrapper, "__init__", __init__)
    for name, fn in (("initDisplay", initDisplay), ("display", display), ("loadDisplayModel", initDisplay)):
        if name not in RobotWrapper.__dict__ or name == "display":
            _patch(RobotWrapper, name, fn)
