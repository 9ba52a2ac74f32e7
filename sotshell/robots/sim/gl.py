"""Which OpenGL backend MuJoCo renders offscreen with, chosen before mujoco is imported.

A headless machine has EGL (Mesa's libEGL, or a GPU driver's) or OSMesa, or neither. MuJoCo binds its GL
backend when it is imported, from MUJOCO_GL, so the choice is made here, once, from the libraries present:
EGL first (it is installed far more often and renders faster), then OSMesa. When neither is present, nothing
is forced (mujoco still imports and simulates) and `gl_problem()` says what to install, naming both.
A MUJOCO_GL given by the user is kept as it is.
"""

from __future__ import annotations

import ctypes.util
import os

#: The headless backends, in the order they are tried, with the library each needs and its Debian package.
HEADLESS = (("egl", "EGL", "libegl1"), ("osmesa", "OSMesa", "libosmesa6"))

_chosen: dict[str, str | None] = {}


def _has_library(lib: str) -> bool:
    return ctypes.util.find_library(lib) is not None


def choose_backend(environ: dict[str, str] | os._Environ = os.environ) -> str | None:
    """Set MUJOCO_GL for a headless machine (no DISPLAY / WAYLAND_DISPLAY) when it is unset; return the backend
    in force (None: MuJoCo's default, a window system's GL)."""
    given = environ.get("MUJOCO_GL")
    if given:
        return given
    if environ.get("DISPLAY") or environ.get("WAYLAND_DISPLAY"):
        return None
    for backend, lib, _pkg in HEADLESS:
        if _has_library(lib):
            environ["MUJOCO_GL"] = backend
            return backend
    return None


def gl_problem() -> str | None:
    """Why offscreen pictures cannot be made here (in words naming what to install), or None when a backend's
    library is present. Cached: the answer cannot change once mujoco is imported."""
    if "problem" not in _chosen:
        _chosen["problem"] = _problem()
    return _chosen["problem"]


def _problem() -> str | None:
    backend = os.environ.get("MUJOCO_GL", "")
    libs = {b: (lib, pkg) for b, lib, pkg in HEADLESS}
    if backend in libs:
        lib, pkg = libs[backend]
        if _has_library(lib):
            return None
        return (f"MUJOCO_GL={backend} but lib{lib} is not installed (Debian: apt-get install {pkg}); "
                f"{other_hint(backend)}")
    if backend or os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None  # a window system's GL: tried when a picture is asked for
    return no_backend_message()


def other_hint(backend: str) -> str:
    """What else could render: the other headless backend."""
    rest = [(b, pkg) for b, _lib, pkg in HEADLESS if b != backend]
    return " or ".join(f"MUJOCO_GL={b} ({pkg})" for b, pkg in rest) + " may work instead"


def no_backend_message() -> str:
    """The one message for a headless machine with no GL library: it names both ways."""
    return ("no headless OpenGL for MuJoCo's pictures: neither libEGL nor libOSMesa is installed; install one "
            "(Debian: apt-get install libegl1 for MUJOCO_GL=egl, or libosmesa6 for MUJOCO_GL=osmesa)")
