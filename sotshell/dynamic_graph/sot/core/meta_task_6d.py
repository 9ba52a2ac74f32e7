"""sot-core's `MetaTask6d`: an op-point of the Dynamic, its FeaturePoint6d and desired one, an adaptive gain,
a task, and an OpPointModifier that a tool transform (`opmodif`) switches in.

Written from what sot-core's helper builds: entities `feature<name>`, `feature<name>_ref`, `task<name>`,
`gain<name>` (set 0.1 0.1 125e3), `opmodif<name>`; the feature's rows all selected, its frame 'current'.
"""

from __future__ import annotations

import warnings
from typing import Any

from ... import plug
from . import Flags
from ._classes import cls


def toFlags(arr: Any) -> Flags:
    """Deprecated in sot-core: `Flags(arr)`."""
    warnings.warn("toFlags is deprecated: use Flags directly", DeprecationWarning, stacklevel=2)
    return Flags(arr)


class MetaTask6d:
    name = ""
    opPoint = ""

    def __init__(self, name: str, dyn: Any, opPoint: str, opPointRef: str = "right-wrist") -> None:
        self.name = name
        self.defineDynEntities(dyn)
        self.createOpPoint(opPoint, opPointRef)
        self.createOpPointModif()
        self.createFeatures()
        self.createTask()
        self.createGain()
        self.plugEverything()

    def opPointExist(self, opPoint: str) -> bool:
        return self.dyn.hasSignal(opPoint) and self.dyn.hasSignal("J" + opPoint)

    def defineDynEntities(self, dyn: Any) -> None:
        self.dyn = dyn

    def createOpPoint(self, opPoint: str, opPointRef: str = "right-wrist") -> None:
        self.opPoint = opPoint
        self._ensure_op_point(opPoint, opPointRef)

    def createOpPointModif(self) -> None:
        self.opPointModif = self._modifier("opmodif" + self.name, self.opPoint)

    def createFeatures(self) -> None:
        self._features("FeaturePoint6d", "feature")

    # (shared with MetaTaskKine6dRel, which makes the same entities for its second op-point)
    def _ensure_op_point(self, opPoint: str, opPointRef: str) -> None:
        if not self.opPointExist(opPoint):
            self.dyn.createOpPoint(opPoint, opPointRef)

    def _modifier(self, name: str, opPoint: str) -> Any:
        """An OpPointModifier `name` fed by the op-point's pose and Jacobian, switched off until a tool is set."""
        modif = cls("OpPointModifier")(name)
        plug(self.dyn.signal(opPoint), modif.signal("positionIN"))
        plug(self.dyn.signal("J" + opPoint), modif.signal("jacobianIN"))
        modif.activ = False
        return modif

    def _features(self, class_name: str, prefix: str) -> None:
        """The feature and its desired twin (`<prefix><name>`, `<prefix><name>_ref`), every row, frame current."""
        feature = cls(class_name)
        self.feature = feature(prefix + self.name)
        self.featureDes = feature(prefix + self.name + "_ref")
        self.feature.selec.value = Flags("111111")
        self.feature.frame("current")

    def createTask(self) -> None:
        self.task = cls("Task")("task" + self.name)

    def createGain(self) -> None:
        self.gain = cls("GainAdaptive")("gain" + self.name)
        self.gain.set(0.1, 0.1, 125e3)

    def plugEverything(self) -> None:
        self.feature.setReference(self.featureDes.name)
        plug(self.dyn.signal(self.opPoint), self.feature.signal("position"))
        plug(self.dyn.signal("J" + self.opPoint), self.feature.signal("Jq"))
        self.task.add(self.feature.name)
        plug(self.task.error, self.gain.error)
        plug(self.gain.gain, self.task.controlGain)

    def keep(self) -> None:
        """The desired pose becomes the current one."""
        self.feature.position.recompute(self.dyn.position.time)
        self.feature.keep()

    @property
    def ref(self) -> Any:
        return self.featureDes.position.value

    @ref.setter
    def ref(self, m: Any) -> None:
        self.featureDes.position.value = m

    @property
    def opmodif(self) -> Any:
        if not self.opPointModif.activ:
            return False
        return self.opPointModif.getTransformation()

    @opmodif.setter
    def opmodif(self, m: Any) -> None:
        if isinstance(m, bool) and not m:
            plug(self.dyn.signal(self.opPoint), self.feature.signal("position"))
            plug(self.dyn.signal("J" + self.opPoint), self.feature.signal("Jq"))
            self.opPointModif.activ = False
            return
        if not self.opPointModif.activ:
            plug(self.opPointModif.signal("position"), self.feature.position)
            plug(self.opPointModif.signal("jacobian"), self.feature.Jq)
        self.opPointModif.setTransformation(m)
        self.opPointModif.activ = True
