"""sot-core's `MetaTaskPosture` / `MetaTaskKinePosture`: the whole state toward a reference posture
(`feature<name>` is a FeatureGeneric of the Dynamic's position with an identity Jacobian)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import plug
from . import Flags
from ._classes import cls
from .meta_tasks import GenericFeatureTask, setGain


class MetaTaskPosture(GenericFeatureTask):
    """`gotoq(gain, qdes, limb=values...)`: the limbs named (by the state's ranges of `postureRange`,
    HRP-2's layout, as in sot-core) toward their values."""

    postureRange: dict[str, Any] = {
        "rleg": range(6, 12), "rhip": range(6, 9), "rknee": [9], "rankle": range(10, 12),
        "lleg": range(12, 18), "lhip": range(12, 15), "lknee": [15], "lankle": range(16, 18),
        "chest": range(18, 20), "head": range(20, 22),
        "rarm": range(22, 28), "rshoulder": range(22, 25), "relbow": [25], "rwrist": range(26, 28), "rhand": [28],
        "larm": range(29, 35), "lshoulder": range(29, 32), "lelbow": [32], "lwrist": range(33, 35), "lhand": [35],
    }
    nbDof: int | None = None

    def __init__(self, dyn: Any, name: str = "posture") -> None:
        self._make(dyn, name)
        plug(dyn.position, self.feature.errorIN)
        n = len(dyn.position.value)
        self.feature.jacobianIN.value = np.identity(n)
        self.feature.setReference(self.featureDes.name)

    def gotoq(self, gain: Any = None, qdes: Any = None, **limbs: Any) -> None:
        n = len(self.feature.errorIN.value)
        q = np.zeros(n) if qdes is None else np.array(qdes, dtype=float).ravel()
        act = [False] * n
        for limb, values in limbs.items():
            rows = list(self.postureRange[limb])
            for i in rows:
                act[i] = True
            if values is not None and len(np.atleast_1d(values)):
                q[rows] = np.asarray(values, dtype=float).ravel()
        self.ref = q
        if limbs:
            self.feature.selec.value = Flags(act)
        setGain(self.gain, gain)


class MetaTaskKinePosture(MetaTaskPosture):
    def __init__(self, dyn: Any, name: str = "posture") -> None:
        MetaTaskPosture.__init__(self, dyn, name)
        self.task = cls("Task")("task" + name)
        self.plugTask()
