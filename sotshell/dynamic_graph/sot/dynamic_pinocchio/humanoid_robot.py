"""sot-dynamic-pinocchio's robot helpers: `AbstractRobot`, `AbstractHumanoidRobot` and `HumanoidRobot`.

    robot = HumanoidRobot('TALOS', model, data, initialConfig, OperationalPointsMap)
    robot.dynamic            # <name>_dynamic: sotshell's Dynamic (a model of other joints read by name)
    robot.device             # <name>_device: the kinematic RobotSimu, or the MuJoCo Device (configure)
    robot.OperationalPointsMap['right-wrist']

Written from what sot-dynamic-pinocchio's classes build: the Dynamic on the model, the device of the
model's size at the initial configuration with its state plugged into the Dynamic's position, zero
velocity and acceleration, one op-point per entry of `OperationalPoints` (`left-wrist`, `right-wrist`,
`left-ankle`, `right-ankle`, `gaze`, and for HumanoidRobot `waist`, `chest`) mapped to joints by
`OperationalPointsMap`. On MuJoCo the device's `set` settles the robot on its feet and starts the state
from where it stands (`RobotMethods.set`, `Device.settle`). A URDF given by a ROS package path
(`package://talos_description/...`) is read from example-robot-data's copy, with a note.
"""

from __future__ import annotations

import abc
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np
import pinocchio

from ... import plug
from ... import _runtime as R
from ..core._classes import cls


class AbstractRobot(abc.ABC):
    """The entities of a robot: `dynamic`, `device`, op-points, additional frames."""

    def _initialize(self) -> None:
        self.OperationalPoints: list[str] = []
        self.AdditionalFrames: list[Any] = []
        self.frames: dict[str, Any] = {}
        self.enableVelocityDerivator = False
        self.enableAccelerationDerivator = False
        self.enableZmpComputation = False
        self.tracer: Any = None
        self.tracerSize = 2**20
        self.autoRecomputedSignals: list[str] = []
        self.tracedSignals = {"dynamic": ["com", "zmp", "position", "velocity", "acceleration"],
                              "device": ["control", "state"]}

    def __init__(self, name: str, tracer: Any = None) -> None:
        self._initialize()
        self.name = name
        if tracer:
            self.tracer = tracer

    # -- the model ---------------------------------------------------------------------------------------
    def loadModelFromString(self, urdfString: str, rootJointType: Any = pinocchio.JointModelFreeFlyer,
                            removeMimicJoints: bool = True) -> None:
        if rootJointType is None:
            self.pinocchioModel = pinocchio.buildModelFromXML(urdfString)
        else:
            self.pinocchioModel = pinocchio.buildModelFromXML(urdfString, rootJointType())
        self.pinocchioData = pinocchio.Data(self.pinocchioModel)
        if removeMimicJoints:
            self._removeMimicJoints(ET.fromstring(urdfString))
        self._storeRootJointType(rootJointType)

    def loadModelFromUrdf(self, urdfPath: str, urdfDir: Any = None,
                          rootJointType: Any = pinocchio.JointModelFreeFlyer, removeMimicJoints: bool = True) -> None:
        """A URDF file, or a ROS package path (`package://PKG/...`: example-robot-data's copy of PKG)."""
        from ...rospkg_stand_in import resolve

        urdf = resolve(urdfPath)
        if rootJointType is None:
            self.pinocchioModel = pinocchio.buildModelFromUrdf(urdf)
        else:
            self.pinocchioModel = pinocchio.buildModelFromUrdf(urdf, rootJointType())
        self.pinocchioData = pinocchio.Data(self.pinocchioModel)
        if removeMimicJoints:
            self._removeMimicJoints(ET.parse(urdf).getroot())
        self._storeRootJointType(rootJointType)

    def _removeMimicJoints(self, root: Any) -> None:
        mimic = [e.attrib["name"] for e in root.iter("joint")
                 if "name" in e.attrib and any(c.tag == "mimic" for c in e)]
        self.removeJoints(mimic)

    def _storeRootJointType(self, rootJointType: Any) -> None:
        if rootJointType == pinocchio.JointModelFreeFlyer:
            self.rootJointType = "freeflyer"
        elif rootJointType == pinocchio.JointModelPlanar:
            self.rootJointType = "planar"
        elif rootJointType is None:
            self.rootJointType = "fixed"
        else:
            raise TypeError("rootJointType should be JointModelFreeFlyer, JointModelPlanar or None")

    def removeJoints(self, joints: list[str]) -> None:
        ids = [self.pinocchioModel.getJointId(j) for j in joints if self.pinocchioModel.existJointName(j)]
        if ids:
            q = pinocchio.neutral(self.pinocchioModel)
            self.pinocchioModel = pinocchio.buildReducedModel(self.pinocchioModel, ids, q)
            self.pinocchioData = pinocchio.Data(self.pinocchioModel)

    def setJointValueInConfig(self, q: Any, jointNames: list[str], jointValues: list[float]) -> None:
        model = self.pinocchioModel
        for jn, jv in zip(jointNames, jointValues):
            if not model.existJointName(jn):
                raise R.located(ValueError(f"setJointValueInConfig: no joint {jn!r} in the model"))
            q[model.joints[model.getJointId(jn)].idx_q] = jv

    @abc.abstractmethod
    def defineHalfSitting(self, q: Any) -> None:
        """Write the half-sitting joint values into the Pinocchio configuration q."""

    # -- the entities --------------------------------------------------------------------------------------
    def initializeOpPoints(self) -> None:
        for op in self.OperationalPoints:
            self.dynamic.createOpPoint(op, self.OperationalPointsMap[op])

    def createFrame(self, frameName: str, transformation: Any, operationalPoint: str) -> Any:
        frame = cls("OpPointModifier")(frameName)
        frame.setTransformation(transformation)
        plug(self.dynamic.signal(operationalPoint), frame.positionIN)
        plug(self.dynamic.signal("J" + operationalPoint), frame.jacobianIN)
        frame.position.recompute(frame.position.time + 1)
        frame.jacobian.recompute(frame.jacobian.time + 1)
        return frame

    def _make_device(self) -> None:
        if getattr(self, "device", None) is None:
            self.device = cls("RobotSimu")(self.name + "_device")

    def _plug_state(self) -> None:
        self.device.set(self.halfSitting)
        plug(self.device.state, self.dynamic.position)
        n = self.dynamic.getDimension()
        if self.enableVelocityDerivator:
            self.velocityDerivator = cls("Derivator_of_Vector")("velocityDerivator")
            self.velocityDerivator.dt.value = self.timeStep
            plug(self.device.state, self.velocityDerivator.sin)
            plug(self.velocityDerivator.sout, self.dynamic.velocity)
        else:
            self.dynamic.velocity.value = np.zeros(n)
        if self.enableAccelerationDerivator:
            self.accelerationDerivator = cls("Derivator_of_Vector")("accelerationDerivator")
            self.accelerationDerivator.dt.value = self.timeStep
            plug(self.velocityDerivator.sout, self.accelerationDerivator.sin)
            plug(self.accelerationDerivator.sout, self.dynamic.acceleration)
        else:
            self.dynamic.acceleration.value = np.zeros(n)

    def initializeRobot(self) -> None:
        """The device at half-sitting, plugged into the Dynamic (after `dynamic` is made)."""
        if not hasattr(self, "dynamic"):
            raise R.located(RuntimeError("Dynamic robot model must be initialized first"))
        self._make_device()
        self.timeStep = self.device.getTimeStep()
        q = pinocchio.neutral(self.pinocchioModel)
        self.defineHalfSitting(q)
        self.halfSitting = np.concatenate([q[:3], np.zeros(3), q[7:]])
        self._plug_state()

    def getActuatedJoints(self) -> range:
        nv = self.dynamic.getDimension()
        return {"freeflyer": range(6, nv), "planar": range(3, nv)}.get(getattr(self, "rootJointType", "freeflyer"),
                                                                       range(0, nv))

    def reset(self, posture: Any = None) -> None:
        """The device back to `posture` (default: half-sitting)."""
        self.device.set(self.halfSitting if posture is None else posture)

    # -- tracing ---------------------------------------------------------------------------------------
    def initializeTracer(self) -> None:
        if not self.tracer:
            self.tracer = cls("TracerRealTime")("trace")
            self.tracer.setBufferSize(self.tracerSize)
            self.tracer.open("/tmp/", "dg_", ".dat")

    def addTrace(self, entityName: str, signalName: str) -> None:
        if self.tracer:
            self.tracer.add(f"{entityName}.{signalName}", f"{entityName}-{signalName}".replace("/", "_"))

    def startTracer(self) -> None:
        if self.tracer:
            self.tracer.start()

    def stopTracer(self) -> None:
        if self.tracer:
            self.tracer.stop()
            self.tracer.close()
            self.tracer = None


class AbstractHumanoidRobot(AbstractRobot):
    def _initialize(self) -> None:
        AbstractRobot._initialize(self)
        self.OperationalPoints.extend(["left-wrist", "right-wrist", "left-ankle", "right-ankle", "gaze"])


class HumanoidRobot(AbstractHumanoidRobot):
    """A humanoid from a Pinocchio model and an initial configuration (the SoT layout: xyz, roll-pitch-yaw,
    joints), with op-points named by `OperationalPointsMap`."""

    def __init__(self, name: str, pinocchio_model: Any, pinocchio_data: Any, initialConfig: Any,
                 OperationalPointsMap: dict[str, str] | None = None, tracer: Any = None) -> None:
        AbstractHumanoidRobot.__init__(self, name, tracer)
        self.OperationalPoints.append("waist")
        self.OperationalPoints.append("chest")
        self.OperationalPointsMap = OperationalPointsMap
        self.pinocchioModel = pinocchio_model
        self.pinocchioData = pinocchio_data
        self.dynamic = cls("DynamicPinocchio")(self.name + "_dynamic")
        self.dynamic.setModel(pinocchio_model)
        self.dynamic.setData(pinocchio_data)
        self.dimension = self.dynamic.getDimension()
        self._make_device()
        self.timeStep = self.device.getTimeStep()
        self.halfSitting = initialConfig
        self._plug_state()
        if self.OperationalPointsMap is not None:
            self.initializeOpPoints()

    def defineHalfSitting(self, q: Any) -> None:
        """The initial configuration given is the half-sitting one."""
