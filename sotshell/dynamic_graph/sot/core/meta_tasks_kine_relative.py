"""sot-core's `MetaTaskKine6dRel`: a 6-D task of one op-point ("other") relative to another ("base"),
with `goto6dRel` and `gotoNdRel` (the two targets given as poses, points or x y z roll pitch yaw)."""

from __future__ import annotations

from typing import Any

from ... import plug
from . import Flags
from .meta_task_6d import MetaTask6d, toFlags  # noqa: F401
from .meta_tasks import _reset_jacobian, generic6dReference, setGain


class MetaTaskKine6dRel(MetaTask6d):
    opPointBase = ""

    def __init__(self, name: str, dyn: Any, opPoint: str, opPointBase: str, opPointRef: str = "right-wrist",
                 opPointRefBase: str = "left-wrist") -> None:
        self.name = name
        self.defineDynEntities(dyn)
        self.createOpPoint(opPoint, opPointRef)
        self.createOpPointBase(opPointBase, opPointRefBase)
        self.createOpPointModif()
        self.createOpPointModifBase()
        self.createFeatures()
        self.createTask()
        self.createGain()
        self.plugEverything()

    def createOpPointBase(self, opPointBase: str, opPointRefBase: str = "left-wrist") -> None:
        self.opPointBase = opPointBase
        self._ensure_op_point(opPointBase, opPointRefBase)

    def createOpPointModifBase(self) -> None:
        self.opPointModifBase = self._modifier("opmodifBase" + self.name, self.opPointBase)

    def createFeatures(self) -> None:
        self._features("FeaturePoint6dRelative", "featureRel")

    def plugEverything(self) -> None:
        self.feature.setReference(self.featureDes.name)
        plug(self.dyn.signal(self.opPoint), self.feature.signal("position"))
        plug(self.dyn.signal("J" + self.opPoint), self.feature.signal("Jq"))
        plug(self.dyn.signal(self.opPointBase), self.feature.signal("positionRef"))
        plug(self.dyn.signal("J" + self.opPointBase), self.feature.signal("JqRef"))
        self.task.add(self.feature.name)
        plug(self.task.error, self.gain.error)
        plug(self.gain.gain, self.task.controlGain)

    def keep(self) -> None:
        self.feature.position.recompute(self.dyn.position.time)
        self.feature.keep()

    @property
    def opmodifBase(self) -> Any:
        if not self.opPointModifBase.activ:
            return False
        return self.opPointModifBase.getTransformation()

    @opmodifBase.setter
    def opmodifBase(self, m: Any) -> None:
        if isinstance(m, bool) and not m:
            plug(self.dyn.signal(self.opPointBase), self.feature.signal("positionRef"))
            plug(self.dyn.signal("J" + self.opPointBase), self.feature.signal("JqRef"))
            self.opPointModifBase.activ = False
            return
        if not self.opPointModifBase.activ:
            plug(self.opPointModifBase.signal("position"), self.feature.positionRef)
            plug(self.opPointModifBase.signal("jacobian"), self.feature.JqRef)
        self.opPointModifBase.setTransformation(m)
        self.opPointModifBase.activ = True


def goto6dRel(task: Any, position: Any, positionRef: Any, gain: Any = None, resetJacobian: bool = True) -> None:
    task.featureDes.position.value = generic6dReference(position)
    task.featureDes.positionRef.value = generic6dReference(positionRef)
    task.feature.selec.value = Flags("111111")
    setGain(task.gain, gain)
    _reset_jacobian(task, resetJacobian)


def gotoNdRel(task: Any, position: Any, positionRef: Any, selec: Any = None, gain: Any = None,
              resetJacobian: bool = True) -> None:
    if selec is not None:
        task.feature.selec.value = selec if isinstance(selec, Flags) else Flags(selec)
    task.featureDes.position.value = generic6dReference(position)
    task.featureDes.positionRef.value = generic6dReference(positionRef)
    setGain(task.gain, gain)
    _reset_jacobian(task, resetJacobian)
