"""sot-core's `meta_tasks`: the CoM task's entities (`MetaTaskCom`) and the helpers that give a task a
target and a gain (`gotoNd`, `goto6d`, `setGain`, `generic6dReference`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import plug
from . import Flags
from ._classes import cls
from .matrix_util import rpy2tr
from .meta_task_6d import toFlags  # noqa: F401  (sot-core exports it from here too)


class GenericFeatureTask:
    """What sot-core's CoM and posture helpers share: `feature<name>` and `featureDes<name>` (FeatureGeneric),
    `gain<name>` (GainAdaptive), the desired value as `ref`, and `plugTask` once the subclass made `task`."""

    task: Any

    def _make(self, dyn: Any, name: str) -> None:
        self.dyn = dyn
        self.name = name
        self.feature = cls("FeatureGeneric")("feature" + name)
        self.featureDes = cls("FeatureGeneric")("featureDes" + name)
        self.gain = cls("GainAdaptive")("gain" + name)

    def plugTask(self) -> None:
        self.task.add(self.feature.name)
        plug(self.task.error, self.gain.error)
        plug(self.gain.gain, self.task.controlGain)

    @property
    def ref(self) -> Any:
        return self.featureDes.errorIN.value

    @ref.setter
    def ref(self, v: Any) -> None:
        self.featureDes.errorIN.value = v


class MetaTaskCom(GenericFeatureTask):
    """`feature<name>` (errorIN: the CoM, jacobianIN: Jcom), `featureDes<name>`, `gain<name>`."""

    def __init__(self, dyn: Any, name: str = "com") -> None:
        self._make(dyn, name)
        plug(dyn.com, self.feature.errorIN)
        plug(dyn.Jcom, self.feature.jacobianIN)
        self.feature.setReference(self.featureDes.name)


def setGain(gain: Any, val: Any) -> None:
    """A number: constant; (g,): constant; (g0, ginf, tan0): `set`; (g0, ginf, xref, p): `setByPoint`."""
    if val is None:
        return
    if isinstance(val, (int, float)):
        gain.setConstant(val)
    elif len(val) == 1:
        gain.setConstant(val[0])
    elif len(val) == 3:
        gain.set(val[0], val[1], val[2])
    elif len(val) == 4:
        gain.setByPoint(val[0], val[1], val[2], val[3])


def generic6dReference(p: Any) -> np.ndarray:
    """A target as a 4x4 pose: a point (3), a pose (4x4), or x y z roll pitch yaw (6)."""
    m = np.eye(4)
    if isinstance(p, (np.ndarray, tuple, list)) and np.size(p) == 3:
        m[0:3, 3] = np.asarray(p, dtype=float).ravel()
    elif np.shape(p) == (4, 4):
        m = np.array(p, dtype=float)
    elif len(p) == 6:
        m = np.array(rpy2tr(*p[3:6]), dtype=float)
        m[0:3, 3] = p[0:3]
    else:
        raise ValueError(f"expected a point (3), a pose (4x4) or x y z roll pitch yaw (6), got {p!r}")
    return m


def _reset_jacobian(task: Any, reset: bool) -> None:
    if reset and "resetJacobianDerivative" in task.task.commands():
        task.task.resetJacobianDerivative()


def goto6d(task: Any, position: Any, gain: Any = None, resetJacobian: bool = True) -> None:
    """Every row of the task's feature toward the pose `position`."""
    task.featureDes.position.value = generic6dReference(position)
    task.feature.selec.value = Flags("111111")
    setGain(task.gain, gain)
    _reset_jacobian(task, resetJacobian)


def gotoNd(task: Any, position: Any, selec: Any = None, gain: Any = None, resetJacobian: bool = True) -> None:
    """The rows `selec` of the task's feature toward `position` (its first character is row 0, as in
    sot-core: '111' the translation)."""
    m = generic6dReference(position)
    if selec is not None:
        task.feature.selec.value = selec if isinstance(selec, Flags) else Flags(selec)
    task.featureDes.position.value = m
    setGain(task.gain, gain)
    _reset_jacobian(task, resetJacobian)
