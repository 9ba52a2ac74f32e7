"""sot-core's `FeaturePositionRelative`: the pose of an "other" frame in a "base" frame as a feature (a
FeaturePoint6dRelative and its desired one), its positions given as signals or as constant poses."""

from __future__ import annotations

from typing import Any

import numpy as np

from ... import plug
from ...signal_base import SignalBase
from . import Flags
from ._classes import cls
from .feature_position import WrappedFeature


class FeaturePositionRelative(WrappedFeature):
    def __init__(self, name: str, basePosition: Any = None, otherPosition: Any = None, baseReference: Any = None,
                 otherReference: Any = None, JqBase: Any = None, JqOther: Any = None) -> None:
        rel = cls("FeaturePoint6dRelative")
        self._feature = rel(name)
        self._reference = rel(name + "_ref")
        eye = np.eye(4)
        for source, target in ((basePosition, self._feature.positionRef), (otherPosition, self._feature.position),
                               (baseReference, self._reference.positionRef),
                               (otherReference, self._reference.position)):
            if isinstance(source, SignalBase):
                plug(source, target)
            else:
                target.value = eye if source is None else source
        for source, target in ((JqBase, self._feature.JqRef), (JqOther, self._feature.Jq)):
            if source is not None:
                plug(source, target)
        self._feature.setReference(self._reference.name)
        self._feature.selec.value = Flags("111111")
        self._feature.frame("current")
        self.basePosition = self._feature.positionRef
        self.otherPosition = self._feature.position
        self.baseReference = self._reference.positionRef
        self.otherReference = self._reference.position
        self.JqBase = self._feature.JqRef
        self.JqOther = self._feature.Jq
        self.error = self._feature.error
        self.jacobian = self._feature.jacobian
        self.selec = self._feature.selec
        self.signalMap = {"basePosition": self.basePosition, "otherPosition": self.otherPosition,
                          "baseReference": self.baseReference, "otherReference": self.otherReference,
                          "JqBase": self.JqBase, "JqOther": self.JqOther, "error": self.error,
                          "jacobian": self.jacobian, "selec": self.selec}
