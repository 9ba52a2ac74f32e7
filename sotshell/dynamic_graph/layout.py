"""A Pinocchio model given by a script (`dynamic.setModel(model)`, `HumanoidRobot(name, model, ...)`) and
the session's robot model.

sotshell's Dynamic and robots run the model of the session's robot (robots/*.toml: Talos is
example-robot-data's talos_reduced, nv 38, which the MuJoCo robot simulates too). A script's model with the
same joints is that model. A model with more joints, all of the session's among them (sot-talos's full
Talos, nv 50: the grippers' finger joints), is read through the joint names: a state of its size
(`initialConfig`, `device.set`) keeps the session's joints, the others are not moved; said in a note. A
model that lacks one of the session's joints is refused (run `--robot` with a robot .toml of that URDF).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ArgError
from . import _runtime as R


@dataclass(frozen=True)
class ModelLayout:
    """Where the session's state entries are in the state of a script's model."""

    given_nv: int
    index: np.ndarray  # session state entry i = given state entry index[i]
    dropped: tuple[str, ...]

    def to_session(self, state: np.ndarray) -> np.ndarray:
        return np.asarray(state, dtype=float)[self.index]


_LAYOUTS: dict[int, ModelLayout] = {}


def forget_layouts() -> None:
    """A new session: no script model is known."""
    _LAYOUTS.clear()


R.on_reset(forget_layouts)  # (`_runtime.reset`, below this module, does not import it)


def adopt_model(model: Any, dynamic: Any) -> None:
    """`setModel(model)` on the Dynamic `dynamic` (see the module's doc)."""
    robot = dynamic.robot
    names = list(model.names)
    if model.nv == robot.nv and names[2:] == list(robot.actuated_joint_names):
        _LAYOUTS.pop(id(dynamic.pool), None)
        _note_differences(model, dynamic)
        return
    if len(names) < 2 or names[1] != "root_joint" or model.nq != model.nv + 1:
        raise ArgError(f"{dynamic.name}.setModel: the model given has no free-flyer as its first joint "
                       f"(build it with pin.JointModelFreeFlyer())")
    joints = names[2:]
    where = {n: i for i, n in enumerate(joints)}
    missing = [n for n in robot.actuated_joint_names if n not in where]
    if missing or any(model.joints[model.getJointId(n)].nv != 1 for n in joints):
        raise ArgError(f"{dynamic.name}.setModel: the model given (nv {model.nv}) is not {robot.name}'s: it lacks "
                       f"{', '.join(missing[:4]) or 'only 1-DoF joints'}{' ...' if len(missing) > 4 else ''}; "
                       f"run sotshell with --robot and a robot .toml of that URDF")
    index = np.array(list(range(6)) + [6 + where[n] for n in robot.actuated_joint_names])
    dropped = tuple(n for n in joints if n not in set(robot.actuated_joint_names))
    _LAYOUTS[id(dynamic.pool)] = ModelLayout(model.nv, index, dropped)
    _note_differences(model, dynamic)
    R.note_once("layout", f"{dynamic.name}.setModel: the model given ({model.name or 'a robot'}, nv {model.nv}) "
                f"runs as the session's {robot.name} (nv {robot.nv}): its {len(dropped)} other joints "
                f"({', '.join(dropped[:3])}{', ...' if len(dropped) > 3 else ''}) are not moved; a state of size "
                f"{model.nv} is read through the joint names")


def _note_differences(model: Any, dynamic: Any) -> None:
    """Say which of the given model's joint limits and which mass differ from the session's model (the one
    sotshell runs)."""
    import pinocchio as pin

    robot = dynamic.robot
    own = robot.model
    differ = []
    for n in robot.actuated_joint_names:
        i, j = model.joints[model.getJointId(n)].idx_q, own.joints[own.getJointId(n)].idx_q
        if (abs(model.lowerPositionLimit[i] - own.lowerPositionLimit[j]) > 1e-9
                or abs(model.upperPositionLimit[i] - own.upperPositionLimit[j]) > 1e-9):
            differ.append(n)
    mass, own_mass = float(pin.computeTotalMass(model)), float(robot.mass)
    if differ or abs(mass - own_mass) > 1e-6:
        R.note_once("model-differences", f"{dynamic.name}.setModel: sotshell runs the session's {robot.name} "
                    f"model: its joint limits differ from the model given for {len(differ)} joints"
                    f"{' (' + ', '.join(differ[:3]) + (', ...' if len(differ) > 3 else '') + ')' if differ else ''}"
                    f", its mass is {own_mass:.2f} kg (the model given: {mass:.2f} kg)")


def to_session_state(pool: Any, state: np.ndarray) -> np.ndarray:
    """A state given in the layout of the script's model, in the session's layout (else as it is)."""
    layout = _LAYOUTS.get(id(pool))
    if layout is not None and state.ndim == 1 and state.size == layout.given_nv:
        return layout.to_session(state)
    return state


def on_the_floor(robot: Any, state: np.ndarray) -> np.ndarray:
    """For the simulated robot: a state whose soles are not on the floor (z = 0) is moved up or down onto
    it, said in a note (a kinematic script's base height, HRP-2's 0.6487 m in sot-talos's kinetalos.py, puts
    Talos's feet 0.37 m into the floor)."""
    model = robot.robot
    feet = model.description.feet
    q = model.state_to_q(state)
    z = [model.frame_placement(q, f).translation[2] for f in (feet.left, feet.right)]
    dz = float(np.mean(z))
    if abs(dz) <= 1e-3:
        return state
    out = np.array(state, dtype=float)
    out[2] -= dz
    R.note_once(f"floor-{robot.name}", f"{robot.name}.set: the soles would be {abs(dz):.3f} m "
                f"{'under' if dz < 0 else 'above'} the floor of the simulation; the base is moved to "
                f"z = {out[2]:.4f} m so that they stand on it")
    return out
