"""`dynamic_graph.sot.talos`: sot-talos's `Talos` robot class, on sotshell.

Written from what sot-talos's class builds: Talos's op-points (`OperationalPointsMap`: the wrists'
arm_*_7_joint, the ankles' leg_*_6_joint, the gaze head_2_joint, the waist, the chest torso_2_joint), the
model from its ROS package (`package://talos_data/urdf/talos_reduced_v2.urdf`: example-robot-data's
talos_reduced, with a note) with the mimic joints removed, the Dynamic on it, and `initializeRobot`: the
device at the half-sitting posture (the subclass's `defineHalfSitting`) plugged into the Dynamic.
The parameter server of the real robot (`fromRosParam`) is not there: the URDF is read from the package.
"""

from __future__ import annotations

from typing import Any

import pinocchio

from ... import _runtime as R
from ..core._classes import cls
from ..dynamic_pinocchio.humanoid_robot import AbstractHumanoidRobot


class Talos(AbstractHumanoidRobot):
    """Talos: its op-points, its model, its Dynamic and its device."""

    defaultFilename = "package://talos_data/urdf/talos_reduced_v2.urdf"

    def __init__(self, name: str, device: Any = None, tracer: Any = None, fromRosParam: bool = False) -> None:
        self.OperationalPointsMap = {
            "left-wrist": "arm_left_7_joint", "right-wrist": "arm_right_7_joint",
            "left-ankle": "leg_left_6_joint", "right-ankle": "leg_right_6_joint",
            "gaze": "head_2_joint", "waist": "root_joint", "chest": "torso_2_joint",
        }
        if fromRosParam:
            R.note_once("fromRosParam", f"{name}: no ROS parameter server here; the model is read from "
                        f"{self.defaultFilename}")
        self.loadModelFromUrdf(self.defaultFilename, rootJointType=pinocchio.JointModelFreeFlyer,
                               removeMimicJoints=True)
        if device is not None:
            self.device = device
        AbstractHumanoidRobot.__init__(self, name, tracer)
        self.OperationalPoints.append("waist")
        self.OperationalPoints.append("chest")
        self.dynamic = cls("DynamicPinocchio")(self.name + "_dynamic")
        self.dynamic.setModel(self.pinocchioModel)
        self.dynamic.setData(self.pinocchioData)
        self.dimension = self.dynamic.getDimension()
        self.initializeRobot()
        self.initializeOpPoints()
