"""The entity classes by the names and in the modules where the originals live.

    from dynamic_graph.sot.core import SOT, Task, FeaturePoint6d     # sot-core's wrap
    from dynamic_graph.sot.core.math_small_entities import Selec_of_vector, Multiply_of_matrixHomo
    from dynamic_graph.sot.dynamic_pinocchio import DynamicPinocchio
    from dynamic_graph.tracer_real_time import TracerRealTime

A Python class is made once per sotshell class (`py_class`) from the factory of the session: its
commands, signals and help are the sotshell class's. The originals' Python names map to sotshell's
factory names (`Selec_of_vector` -> `Selec<vector>`, `Compose_R_and_T` -> `Compose<R+T>`, `DynamicPinocchio`
-> `Dynamic`); `RobotSimu` and sot-core's `Device` are the robot `configure(device=...)` chose (the
kinematic RobotSimu, or the MuJoCo Device). A class not in sotshell (yet) is refused at the import with
the closest names.
"""

from __future__ import annotations

import re
import types as pytypes
from collections.abc import Callable
from typing import Any

from . import _runtime as R
from .entity import METHODS, Entity

#: The originals' Python names whose sotshell name is not found by the rules of `sot_name`.
NAMES: dict[str, str] = {
    "DynamicPinocchio": "Dynamic",
    "Dynamic": "Dynamic",
    "OpPointModifier": "OpPointModifior",
    "Compose_R_and_T": "Compose<R+T>",
    "Compose_RPY_and_T": "Compose<RPY+T>",
    "ComposeVector_RPY_T": "ComposeVector<RPY+T>",
    "Selec_column_of_matrix": "Selec<matrix,column>",
    "Multiply_matrix_vector": "Multiply<matrix,vector>",
    "Multiply_double_vector": "Multiply<vector,double>",
    "Multiply_vector_matrix": "Multiply<vector,matrix>",
    "Multiply_of_matrixrotation": "Multiply<matrixrotation>",
    "Multiply_of_matrixtwist": "Multiply<matrixtwist>",
    "Derivator_of_Vector": "Derivator<vector>",
    "Derivator_of_Matrix": "Derivator<Matrix>",
    "Derivator_of_Double": "Derivator<double>",
    "Inverse_of_unitquat": "Inverse<unitquat>",
    "GripperControlPlugin": "GripperControl",
    "FIRFilter_Vector_double": "FIRFilter<Vector,double>",
}

#: Robot classes: the robot `configure(device=...)` chose.
ROBOT_NAMES = ("RobotSimu", "Device")

#: The modules of the originals and the classes each one holds (the class-per-module layout of
#: sot-core's Python package; `dynamic_graph.sot.core` itself holds every class).
MODULES: dict[str, tuple[str, ...]] = {
    "sot.core.sot": ("SOT",),
    "sot.core.task": ("Task",),
    "sot.core.task_pd": ("TaskPD",),
    "sot.core.task_conti": ("TaskConti",),
    "sot.core.constraint": ("Constraint",),
    "sot.core.gain_adaptive": ("GainAdaptive",),
    "sot.core.feature_generic": ("FeatureGeneric",),
    "sot.core.feature_point6d": ("FeaturePoint6d",),
    "sot.core.feature_point6d_relative": ("FeaturePoint6dRelative",),
    "sot.core.feature_posture": ("FeaturePosture",),
    "sot.core.feature_joint_limits": ("FeatureJointLimits",),
    "sot.core.feature_visual_point": ("FeatureVisualPoint",),
    "sot.core.feature_task": ("FeatureTask",),
    "sot.core.op_point_modifier": ("OpPointModifier",),
    "sot.core.robot_simu": ("RobotSimu",),
    "sot.core.device": ("Device",),
    "sot.core.derivator": ("Derivator_of_Vector", "Derivator_of_Matrix", "Derivator_of_Double"),
    "sot.core.matrix_constant": ("MatrixConstant",),
    "sot.core.vector_constant": ("VectorConstant",),
    "sot.core.selector": ("Selector",),
    "sot.core.joint_limitator": ("JointLimitator",),
    "sot.core.clamp_workspace": ("ClampWorkspace",),
    "sot.core.gripper_control": ("GripperControlPlugin",),
    "sot.core.neck_limitation": ("NeckLimitation",),
    "sot.core.math_small_entities": (
        "Add_of_double", "Add_of_matrix", "Add_of_vector", "Compose_R_and_T", "Compose_RPY_and_T",
        "ConvolutionTemporal", "HomoToMatrix", "HomoToRotation", "HomoToTwist", "Inverse_of_matrix",
        "Inverse_of_matrixHomo", "Inverse_of_matrixrotation", "Inverse_of_matrixtwist", "Inverse_of_unitquat",
        "MatrixDiagonal", "MatrixHomoToPose", "MatrixHomoToPoseQuaternion", "MatrixHomoToPoseRollPitchYaw",
        "MatrixHomoToPoseUTheta", "MatrixToHomo", "MatrixToQuaternion", "MatrixToRPY", "MatrixToUTheta",
        "Multiply_double_vector", "Multiply_matrix_vector", "Multiply_of_double", "Multiply_of_matrix",
        "Multiply_of_matrixHomo", "Multiply_of_matrixrotation", "Multiply_of_matrixtwist",
        "Multiply_of_quaternion", "Multiply_of_vector", "PoseRollPitchYawToMatrixHomo",
        "PoseRollPitchYawToPoseUTheta", "PoseUThetaToMatrixHomo", "QuaternionToMatrix", "RPYToMatrix",
        "Selec_column_of_matrix", "Selec_of_matrix", "Selec_of_vector", "SkewSymToVector", "Stack_of_vector",
        "Substract_of_double", "Substract_of_matrix", "Substract_of_vector", "UThetaToQuaternion",
        "Derivator_of_Matrix", "Derivator_of_Vector", "MatrixConstant", "VectorConstant",
        "WeightAdd_of_vector", "WeightDir", "Nullificator", "EndomorphismBasis", "ComposeVector_RPY_T"),
    "sot.dynamic_pinocchio.dynamic": ("DynamicPinocchio",),
    "sot.dynamics": ("Dynamic", "AngleEstimator", "WaistAttitudeFromSensor", "WaistPoseFromSensorAndContact",
                     "ZmprefFromCom"),
    "sot.dynamics.dynamic": ("Dynamic",),
    "sot.dynamics.angle_estimator": ("AngleEstimator",),
    "sot.dynamics.zmp_from_forces": (),
    "sot.dyninv": (),  # sot-dyninv's classes, once the HQP entities are in sotshell's library
    "sot.pattern_generator": ("PatternGenerator", "StepQueue", "StepComputerPos", "StepObserver", "PGManager",
                              "NextStep", "WhichFootUpper"),
    "tracer": ("Tracer",),
    "tracer_real_time": ("TracerRealTime",),
    "sot.tools": ("Sequencer", "SeqPlay", "PeriodicCallEntity"),
    "sot.tools.seqplay": ("SeqPlay",),
}
#: Packages that are only folders of the modules above (made empty when imported).
PACKAGES = ("sot", "sot.tools", "sot.dynamics", "sot.dyninv", "sot.pattern_generator")

_CLASSES: dict[str, type[Entity]] = {}


def sot_name(py_name: str) -> str | None:
    """The sotshell factory name of an original Python class name, or None."""
    factory = R.session().pool.factory
    if py_name in ROBOT_NAMES:
        return "Device" if R.STATE.device == "mujoco" else "RobotSimu"
    candidates = [NAMES.get(py_name, py_name)]
    m = re.fullmatch(r"(\w+?)_of_(\w+)", py_name)
    if m:
        candidates.append(f"{m.group(1)}<{m.group(2)}>")
    for c in candidates:
        if factory.has(c):
            return c
    return None


def module_classes(namespace: dict[str, Any]) -> Callable[[str], Any]:
    """A module's `__getattr__` serving every entity class by its original name (`from dynamic_graph.sot.core
    import Task`), made on first use and kept in the module's `namespace` (its `globals()`)."""

    def __getattr__(name: str) -> Any:
        if name.startswith("__"):
            raise AttributeError(name)
        try:
            cls = py_class(name)
        except ImportError as e:
            if name[:1].isupper():  # `from ... import Name`: the message that names the closest class
                raise
            raise AttributeError(str(e)) from None
        namespace[name] = cls
        return cls

    return __getattr__


def py_class(py_name: str) -> type[Entity]:
    """The Python class of an original class name (made once; ImportError when sotshell lacks it)."""
    got = _CLASSES.get(py_name)
    if got is not None:
        return got
    name = sot_name(py_name)
    if name is None:
        from ..errors import did_you_mean

        raise ImportError(f"sotshell has no entity class {py_name!r}"
                          f"{did_you_mean(py_name, R.session().pool.factory.names())}")
    sot_cls = R.session().pool.factory.lookup(name)
    bases = tuple(m for what, m in METHODS if sot_cls.is_a(what)) or (Entity,)
    attrs: dict[str, Any] = {"sot_class": name, "__doc__": sot_cls.doc or sot_cls.__doc__,
                             "__module__": "dynamic_graph.sot.core"}
    if py_name in ROBOT_NAMES:
        attrs["resolved_class"] = classmethod(lambda cls: sot_name(py_name))
    # one class may carry several method mixins (FeaturePoint6d: its own and a feature's): keep the MRO valid
    bases = _minimal(bases)
    cls = type(py_name, bases, attrs)
    _CLASSES[py_name] = cls
    return cls


def _minimal(bases: tuple[type[Entity], ...]) -> tuple[type[Entity], ...]:
    """The method classes without repeats and without a base of another one (a valid MRO)."""
    bases = tuple(dict.fromkeys(bases))
    return tuple(b for b in bases if not any(o is not b and issubclass(o, b) for o in bases))


def wrap(entity: Any) -> Entity:
    """The Python object of a sotshell entity (its class's Python class)."""
    cls = next((c for c in _CLASSES.values() if c.sot_class == entity.class_name), None)
    if cls is None:
        bases = _minimal(tuple(m for what, m in METHODS if type(entity).is_a(what)) or (Entity,))
        cls = type(re.sub(r"\W", "_", entity.class_name), bases, {"sot_class": entity.class_name})
    return cls._wrap(entity)


R.register_wrap(wrap)  # (a signal's entity value, in `signal_base` below this module)


def forget_classes() -> None:
    """A new session: the classes are made again from its factory at the next import."""
    _CLASSES.clear()


def class_module(fullname: str, names: tuple[str, ...], everything: bool = False) -> pytypes.ModuleType:
    """A module holding classes by their original names; `everything`: any class of the factory too
    (sot-core's `dynamic_graph.sot.core`)."""
    mod = pytypes.ModuleType(fullname, f"sotshell's {fullname}: {', '.join(names) or 'entity classes'}")

    def __getattr__(attr: str) -> Any:
        if attr.startswith("__"):
            raise AttributeError(attr)
        if attr in names or everything or R.session().pool.factory.has(NAMES.get(attr, attr)):
            try:
                cls = py_class(attr)
            except ImportError as e:
                if attr[:1].isupper():  # `from ... import Name`: the message that names the closest class
                    raise
                raise AttributeError(str(e)) from None
            setattr(mod, attr, cls)
            return cls
        raise AttributeError(f"module {fullname!r} has no attribute {attr!r}")

    mod.__getattr__ = __getattr__  # type: ignore[attr-defined]
    mod.__all__ = list(names)  # type: ignore[attr-defined]
    return mod
