"""`dynamic_graph.sot.core`: every entity class of sotshell by its sot-core name (`SOT`, `Task`,
`FeaturePoint6d`, `GainAdaptive`, ...; the robot `RobotSimu` / `Device`), and `Flags`."""

from __future__ import annotations

from ...classes import module_classes
from ...flags import Flags  # noqa: F401  (sot-core's place of it)


__getattr__ = module_classes(globals())  # every entity class by its original name
