"""`dynamic_graph.sot.dynamic_pinocchio` (also spelled `dynamics_pinocchio`): the Dynamic on a Pinocchio
model (`DynamicPinocchio`: sotshell's Dynamic) and `fromSotToPinocchio`."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ...classes import module_classes


def fromSotToPinocchio(q_sot: Any, freeflyer: bool = True) -> np.ndarray:
    """A SoT state (x, y, z, roll, pitch, yaw, joints) -> Pinocchio's configuration (x, y, z, quaternion
    x y z w, joints), a 1-D array (sot-dynamic-pinocchio returned a 1 x nq np.matrix)."""
    s = np.asarray(q_sot, dtype=float).ravel()
    if not freeflyer:
        return s.copy()
    q = np.empty(s.size + 1)
    q[:3] = s[:3]
    q[3:7] = pin.Quaternion(pin.rpy.rpyToMatrix(s[3], s[4], s[5])).coeffs()
    q[7:] = s[6:]
    return q


__getattr__ = module_classes(globals())  # every entity class by its original name
