"""sot-core's `FeaturePosition`: a rigid body's pose as a feature, made of a FeaturePoint6d and its desired
one (`<name>_ref`), with the signals as members: position, reference, Jq, error, errordot, selec."""

from __future__ import annotations

from typing import Any

from ... import plug
from . import Flags
from ._classes import cls


class WrappedFeature:
    """What sot-core's feature helpers share: a feature entity (`_feature`) and its desired one, its signals as
    members (`signalMap`), and the feature's name, frame and `keep` passed through."""

    _feature: Any
    signalMap: dict[str, Any]

    @property
    def name(self) -> str:
        return self._feature.name

    @property
    def sot(self) -> Any:
        """The feature entity behind (what a task adds: `task.add(featurePosition.name)`)."""
        return self._feature.sot

    def signal(self, name: str) -> Any:
        if name not in self.signalMap:
            from ... import _runtime as R

            raise R.located(ValueError(f"{self.name}: no signal '{name}' (it has {', '.join(self.signalMap)})"))
        return self.signalMap[name]

    def signals(self) -> list[Any]:
        return list(self.signalMap.values())

    def commands(self) -> tuple[str, ...]:
        return ("frame", "getFrame", "keep")

    def frame(self, f: str) -> Any:
        return self._feature.frame(f)

    def getFrame(self) -> Any:
        return self._feature.frame()

    def keep(self) -> None:
        self._feature.keep()


class FeaturePosition(WrappedFeature):
    """`FeaturePosition(name, signalPosition, signalJacobian, referencePosition)`: every row selected, the
    error in the current frame (sot-core's defaults)."""

    def __init__(self, name: str, signalPosition: Any = None, signalJacobian: Any = None,
                 referencePosition: Any = None) -> None:
        point = cls("FeaturePoint6d")
        self._feature = point(name)
        self._reference = point(name + "_ref")
        if referencePosition is not None:
            self._reference.position.value = referencePosition
        if signalPosition is not None:
            plug(signalPosition, self._feature.position)
        if signalJacobian is not None:
            plug(signalJacobian, self._feature.Jq)
        self._feature.setReference(self._reference.name)
        self._feature.selec.value = Flags("111111")
        self._feature.frame("current")
        self.position = self._feature.position
        self.reference = self._reference.position
        self.Jq = self._feature.Jq
        self.error = self._feature.error
        self.errordot = self._feature.errordot
        self.selec = self._feature.selec
        self.signalMap = {"position": self.position, "reference": self.reference, "Jq": self.Jq,
                          "error": self.error, "selec": self.selec}
