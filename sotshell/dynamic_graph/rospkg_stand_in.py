"""`rospkg` for the scripts that find their robot through ROS (served only under the hook, only when no
real rospkg is installed): a ROS package of a robot is example-robot-data's copy, said in a note.

    rospkg.RosPack().get_path('talos_description')   -> .../example-robot-data/robots/talos_data
    resolve('package://talos_description/robots/talos_full_v2.urdf')
"""

from __future__ import annotations

import types as pytypes
from pathlib import Path

from . import _runtime as R

#: ROS package names -> example-robot-data folders (robots/<folder>).
PACKAGES: dict[str, str] = {
    "talos_description": "talos_data",
    "talos_data": "talos_data",
    "talos-data": "talos_data",
    "g1_description": "g1_description",
    "example-robot-data": "",
    "example_robot_data": "",
}


class ResourceNotFound(Exception):
    """rospkg's exception for a package it cannot find."""


def package_path(name: str) -> str:
    """The folder of the ROS package `name` among example-robot-data's robots."""
    from ..robots.description import example_robot_data_dir

    robots = example_robot_data_dir()
    folder = PACKAGES.get(name, name)
    path = robots / folder if folder else robots
    if not path.is_dir():
        known = sorted(p.name for p in robots.iterdir() if p.is_dir())
        raise ResourceNotFound(f"ROS package {name!r}: not among example-robot-data's robots ({', '.join(known)})")
    R.note_once(f"rospkg-{name}", f"ROS package {name}: example-robot-data's copy ({path})")
    return str(path)


def resolve(url: str) -> str:
    """`package://PKG/rel/path` -> the file in example-robot-data's copy of PKG; another path unchanged."""
    if not url.startswith("package://"):
        return url
    pkg, _, rel = url[len("package://"):].partition("/")
    return str(Path(package_path(pkg)) / rel)


class RosPack:
    def get_path(self, name: str) -> str:
        return package_path(name)

    def list(self) -> list[str]:
        return sorted(PACKAGES)


def module() -> pytypes.ModuleType:
    mod = pytypes.ModuleType("rospkg", __doc__)
    mod.RosPack = RosPack  # type: ignore[attr-defined]
    mod.ResourceNotFound = ResourceNotFound  # type: ignore[attr-defined]
    mod.__sotshell__ = True  # type: ignore[attr-defined]
    return mod
