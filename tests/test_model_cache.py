"""The compiled MuJoCo model kept in the process and on disk (sotshell/robots/sim/model_cache.py)."""

from __future__ import annotations

import os

import mujoco
import numpy as np
import pytest

from sotshell.robots.model import load_robot
from sotshell.robots.sim import model_cache
from sotshell.robots.sim.mujoco_model import _compile, urdf_for_mujoco, build_mujoco_model


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty disk cache and an empty process cache."""
    monkeypatch.setenv("SOTSHELL_CACHE", str(tmp_path))
    monkeypatch.setattr(model_cache, "_models", {})
    return tmp_path


def _servo_run(model: mujoco.MjModel, ticks: int = 300) -> np.ndarray:
    """The robot dropped on the floor under its position servos (targets: a bent posture): its qpos, qvel."""
    data = mujoco.MjData(model)
    mujoco.mj_resetData(model, data)
    data.qpos[2] += 1.2
    data.ctrl[:] = 0.2 * np.sin(np.arange(model.nu))
    for _ in range(ticks):
        mujoco.mj_step(model, data, 2)
    return np.concatenate([data.qpos, data.qvel, data.sensordata])


def test_the_model_loaded_from_disk_is_the_compiled_one_to_the_bit(cache):
    robot = load_robot("talos")
    compiled = _compile(robot, urdf_for_mujoco(robot))
    first = build_mujoco_model(robot).model  # compiled and written
    files = list(cache.glob("mujoco-talos-*.mjb"))
    assert len(files) == 1
    model_cache._models.clear()
    loaded = build_mujoco_model(robot).model  # read back from the file
    for a, b in ((compiled, first), (compiled, loaded)):
        for field in ("body_mass", "body_inertia", "geom_size", "geom_friction", "actuator_gainprm", "dof_armature",
                      "mesh_vert", "sensor_adr", "jnt_range"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), field
    assert np.array_equal(_servo_run(compiled), _servo_run(loaded))


def test_each_caller_gets_a_model_of_its_own(cache):
    robot = load_robot("talos")
    a, b = build_mujoco_model(robot).model, build_mujoco_model(robot).model
    a.geom_friction[0, 0] = 7.0
    a.opt.timestep = 0.01
    assert b.geom_friction[0, 0] != 7.0 and b.opt.timestep != 0.01
    assert build_mujoco_model(robot).model.geom_friction[0, 0] != 7.0


def test_a_changed_input_changes_the_key(cache, tmp_path):
    robot = load_robot("talos")
    urdf = urdf_for_mujoco(robot)
    key = model_cache.model_key(urdf, "parts")
    assert model_cache.model_key(urdf, "parts") == key
    assert model_cache.model_key(urdf, "other parts") != key
    assert model_cache.model_key(urdf.replace("<robot", "<robot ", 1), "parts") != key
    mesh = tmp_path / "m.stl"
    mesh.write_bytes(b"solid")
    text = f'<robot><mesh filename="{mesh}"/></robot>'
    k1 = model_cache.model_key(text, "")
    mesh.write_bytes(b"solid, longer")  # (another size: another mesh)
    assert model_cache.model_key(text, "") != k1


def test_a_broken_file_is_compiled_again_and_rewritten(cache, monkeypatch, tmp_path):
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    robot = load_robot("talos")
    build_mujoco_model(robot)
    (path,) = cache.glob("mujoco-talos-*.mjb")
    good = path.stat().st_size
    path.write_bytes(b"not a model")
    model_cache._models.clear()
    model = build_mujoco_model(robot).model
    assert model.nu == robot.njoints
    assert path.stat().st_size == good
    assert not (work / "MUJOCO_LOG.TXT").exists()  # (MuJoCo's warning about the file kept from its log)


def test_off_or_unwritable_the_model_is_compiled_as_before(cache, monkeypatch, tmp_path):
    robot = load_robot("talos")
    monkeypatch.setenv("SOTSHELL_CACHE", "off")
    assert model_cache.cache_dir() is None
    assert build_mujoco_model(robot).model.nu == robot.njoints
    assert not list(cache.glob("*.mjb"))
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    monkeypatch.setenv("SOTSHELL_CACHE", str(blocker / "below"))  # (a directory under a file: cannot be made)
    model_cache._models.clear()
    assert build_mujoco_model(robot).model.nu == robot.njoints


def test_only_the_newest_files_of_a_robot_stay(cache):
    for k in range(model_cache.KEEP + 2):
        stale = cache / f"mujoco-talos-{k:020d}.mjb"
        stale.write_bytes(b"old")
        os.utime(stale, (1000.0 + k, 1000.0 + k))
    other = cache / f"mujoco-g1-{0:020d}.mjb"
    other.write_bytes(b"another robot's")
    build_mujoco_model(load_robot("talos"))
    talos = sorted(p.name for p in cache.glob("mujoco-talos-*.mjb"))
    assert len(talos) == model_cache.KEEP
    assert f"mujoco-talos-{model_cache.KEEP + 1:020d}.mjb" in talos  # the newest old ones, and the new one
    assert other.exists()
