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


#: Files the ROS packages hold elsewhere or under another name than example-robot-data's copies.
FILES: dict[str, str] = {
    "urdf/talos_reduced_v2.urdf": "robots/talos_reduced.urdf",
    "urdf/talos_reduced.urdf": "robots/talos_reduced.urdf",
    "urdf/talos_full_v2.urdf": "robots/talos_full_v2.urdf",
    "robots/talos_full_collision.urdf": "robots/talos_full_v2.urdf",
    "robots/talos_reduced_v2.urdf": "robots/talos_reduced.urdf",
}


def resolve(url: str) -> str:
    """`package://PKG/rel/path` -> the file in example-robot-data's copy of PKG (a ROS package's other
    spelling of a Talos URDF: its copy there, said in a note); another path unchanged."""
    if not url.startswith("package://"):
        return url
    pkg, _, rel = url[len("package://"):].partition("/")
    path = Path(package_path(pkg)) / rel
    if not path.exists() and rel in FILES:
        other = Path(package_path(pkg)) / FILES[rel]
        R.note_once(f"rosfile-{url}", f"{url}: example-robot-data has it as {FILES[rel]}")
        return str(other)
    return str(path)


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
