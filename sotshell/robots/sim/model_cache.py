"""The compiled MuJoCo model of a robot, kept in the process and on disk (MuJoCo's binary format, MJB).

Why: compiling a robot from its URDF and meshes (`mujoco_model.build_mujoco_model`) takes 0.3 s (Talos) to
0.6 s (G1) and a transient 130-250 MB for the meshes' processing, and every `sotshell` start, every run of a
sweep (a new session each) and every test that makes a robot paid it. Loading the MJB takes 0.07-0.17 s and
no transient; a copy of a model already in the process 25-50 ms. The loaded model is the compiled one, field
for field (MuJoCo writes and reads every array of `mjModel`), so the physics is the same to the bit.

The key is everything the model is made from: MuJoCo's version, the code that builds it (mujoco_model.py),
the URDF text as MuJoCo reads it, the description's parts that go into the model (servos, simulator, contact,
soles, sensors, frames) and each mesh file's size and modification time. A changed input makes a new key, so
a stale model is never read. The cache is a convenience: a directory that cannot be written, a file that
cannot be read or does not load, and the model is compiled as before (and the file written again when it
can be). ``SOTSHELL_CACHE`` names the directory (default ``$XDG_CACHE_HOME/sotshell`` or
``~/.cache/sotshell``); ``SOTSHELL_CACHE=off`` turns the disk cache off.
"""

from __future__ import annotations

import copy
import hashlib
import os
import re
import tempfile
from collections.abc import Callable
from pathlib import Path

import mujoco

from ...disk_cache import cache_dir

__all__ = ["cache_dir", "cached_model", "model_key"]

_MESH_RE = re.compile(r"filename=\"([^\"]+)\"")
KEY_CHARS = 20  # of the key's hex digest in a file's name
KEEP = 3  # the newest MJB files kept per robot name (each fresh install of the meshes makes a new key)
_BUILDER = Path(__file__).with_name("mujoco_model.py")
_models: dict[str, mujoco.MjModel] = {}  # key -> the model compiled or loaded in this process (copied out)


def model_key(urdf_text: str, parts: str) -> str:
    """The hex digest naming a compiled model: MuJoCo's version, the builder's code, the URDF text, the
    description's model parts (``parts``, a repr) and the meshes the URDF names (size, modification time)."""
    h = hashlib.sha256()
    for piece in (mujoco.__version__, _BUILDER.read_bytes(), urdf_text, parts):
        h.update(piece.encode() if isinstance(piece, str) else piece)
        h.update(b"\0")
    for name in sorted(set(_MESH_RE.findall(urdf_text))):
        try:
            st = os.stat(name)
            h.update(f"{name}:{st.st_size}:{st.st_mtime_ns}\0".encode())
        except OSError:  # (a mesh MuJoCo will not find: its compile says so; the key still differs)
            h.update(f"{name}:missing\0".encode())
    return h.hexdigest()


def cached_model(name: str, key: str, compile_model: Callable[[], mujoco.MjModel]) -> mujoco.MjModel:
    """The model of ``key``: a copy of the one this process already has, else the MJB file on disk, else
    ``compile_model()`` (then written to disk, atomically, for the next process). Each caller gets a model of
    its own: a session may change its copy without touching another's."""
    model = _models.get(key)
    if model is None:
        folder = cache_dir()
        path = folder / f"mujoco-{name}-{key[:KEY_CHARS]}.mjb" if folder is not None else None
        if path is not None and path.is_file():
            model = _load(path)
        if model is None:
            model = compile_model()
            if path is not None:
                _save(model, path, name)
        _models[key] = model
    return copy.copy(model)


def _load(path: Path) -> mujoco.MjModel | None:
    """The model in an MJB file, None when it does not load (a foreign or damaged file: compiled again and
    rewritten). MuJoCo's warning about such a file is kept from its log (MUJOCO_LOG.TXT in the working
    directory): the cache handles it."""
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(lambda _message: None)
    try:
        return mujoco.MjModel.from_binary_path(str(path))
    except Exception:
        return None
    finally:
        mujoco.set_mju_user_warning(previous)


def _mtime(path: Path) -> float:
    try:
        return path.stat().st_mtime
    except OSError:
        return 0.0


def _save(model: mujoco.MjModel, path: Path, name: str) -> None:
    """Write the MJB next to its final name, then rename it (two processes of a sweep may write at once: a
    reader sees a whole file or none); only the newest KEEP files of the robot stay. Failures leave no file
    and are not errors: the cache is optional."""
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.stem, suffix=".tmp", dir=path.parent)
        os.close(fd)
        mujoco.mj_saveModel(model, tmp, None)
        os.replace(tmp, path)
        tmp = None
        prefix = f"mujoco-{name}-"
        old = sorted((p for p in path.parent.iterdir() if p.suffix == ".mjb" and p.name.startswith(prefix)
                      and len(p.stem) == len(prefix) + KEY_CHARS), key=_mtime, reverse=True)
        for stale in old[KEEP:]:
            stale.unlink(missing_ok=True)
    except Exception:
        pass
    finally:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
