"""The built-in entity classes, registered lazily ('module:Class') so that start-up imports nothing heavy:
a class's module (and Pinocchio or MuJoCo behind it) is imported when the first entity of it is created.

A class's name is its key here; a class that does not set `class_name` itself is given it when it is first
looked up (a new class writes its name once, here). Its other spellings are in `graph/names_2010.py`."""

from __future__ import annotations

from .graph.names_2010 import CLASS_ALIASES, HRP2_MODEL_CLASSES
from .graph.pool import Factory

LIBRARY: dict[str, str] = {
    "VectorConstant": "sotshell.maths.constants:VectorConstant",
    "MatrixConstant": "sotshell.maths.constants:MatrixConstant",
    "Add<vector>": "sotshell.maths.binary:AddVector",
    "Add<matrix>": "sotshell.maths.binary:AddMatrix",
    "Add<double>": "sotshell.maths.binary:AddDouble",
    "Substract<vector>": "sotshell.maths.binary:SubstractVector",
    "Substract<matrix>": "sotshell.maths.binary:SubstractMatrix",
    "Substract<double>": "sotshell.maths.binary:SubstractDouble",
    "Multiply<vector>": "sotshell.maths.binary:MultiplyVector",
    "Multiply<matrix>": "sotshell.maths.binary:MultiplyMatrix",
    "Multiply<double>": "sotshell.maths.binary:MultiplyDouble",
    "Multiply<matrixHomo>": "sotshell.maths.binary:MultiplyMatrixHomo",
    "Multiply<matrix,vector>": "sotshell.maths.binary:MultiplyMatrixVector",
    "Multiply<vector,matrixHomo>": "sotshell.maths.binary:MultiplyVectorMatrixHomo",
    "Selec<vector>": "sotshell.maths.selection:SelecVector",
    "Selec<matrix>": "sotshell.maths.selection:SelecMatrix",
    "Stack<vector>": "sotshell.maths.selection:StackVector",
    "Inverse<matrix>": "sotshell.maths.unary:InverseMatrix",
    "Inverse<matrixHomo>": "sotshell.maths.unary:InverseMatrixHomo",
    "Compose<R+T>": "sotshell.maths.frames:ComposeRT",
    "Compose<RPY+T>": "sotshell.maths.frames:ComposeRPYT",
    "MatrixHomoToPoseUTheta": "sotshell.maths.frames:MatrixHomoToPoseUTheta",
    "MatrixHomoToPoseRollPitchYaw": "sotshell.maths.frames:MatrixHomoToPoseRollPitchYaw",
    "PoseRollPitchYawToMatrixHomo": "sotshell.maths.frames:PoseRollPitchYawToMatrixHomo",
    "MatrixHomoToPose": "sotshell.maths.frames:MatrixHomoToPose",
    "HomoToRotation": "sotshell.maths.frames:HomoToRotation",
    "HomoToTranslation": "sotshell.maths.frames:HomoToTranslation",
    "RPYToMatrix": "sotshell.maths.frames:RPYToMatrix",
    "MatrixToRPY": "sotshell.maths.frames:MatrixToRPY",
    "MatrixToUTheta": "sotshell.maths.frames:MatrixToUTheta",
    "Derivator<vector>": "sotshell.maths.derivator:DerivatorVector",
    "Derivator<double>": "sotshell.maths.derivator:DerivatorDouble",
    "Selector": "sotshell.maths.selector:Selector",
    "Tracer": "sotshell.tools.tracer:Tracer",
    "WebPlot": "sotshell.tools.web_plot:WebPlot",
    # kinematic control
    "Dynamic": "sotshell.robots.dynamic:Dynamic",
    "FeatureGeneric": "sotshell.control.features.generic:FeatureGeneric",
    "FeatureTask": "sotshell.control.features.task_feature:FeatureTask",
    "FeaturePoint6d": "sotshell.control.features.point6d:FeaturePoint6d",
    "FeaturePoint6dRelative": "sotshell.control.features.point6d_relative:FeaturePoint6dRelative",
    "FeatureVisualPoint": "sotshell.control.features.visual_point:FeatureVisualPoint",
    "FeatureJointLimits": "sotshell.control.features.joint_limits:FeatureJointLimits",
    "FeaturePosture": "sotshell.control.features.posture:FeaturePosture",
    "FeatureAngularMomentum": "sotshell.control.features.angular_momentum:FeatureAngularMomentum",
    "Task": "sotshell.control.task:Task",
    "TaskPD": "sotshell.control.task_pd:TaskPD",
    "TaskConti": "sotshell.control.task_conti:TaskConti",
    "GainAdaptive": "sotshell.control.gain_adaptive:GainAdaptive",
    "SOT": "sotshell.control.sot:SOT",
    "SOTH": "sotshell.control.inequality:SOTH",
    "MemoryTaskSOTH": "sotshell.control.memory_soth:MemoryTaskSOTH",
    "SolverKine": "sotshell.control.inequality:SolverKine",
    "TaskInequality": "sotshell.control.inequality:TaskInequality",
    "TaskJointLimits": "sotshell.control.inequality:TaskJointLimits",
    "TaskUnilateral": "sotshell.control.inequality:TaskUnilateral",
    "TaskSupportPolygon": "sotshell.control.support_polygon:TaskSupportPolygon",
    "TaskSelfCollision": "sotshell.control.collision:TaskSelfCollision",
    "RobotSimu": "sotshell.robots.robot_simu:RobotSimu",
    # the simulated robot and walking
    "Device": "sotshell.robots.device:Device",
    "PatternGenerator": "sotshell.walking.pattern_generator:PatternGenerator",
    "Stabilizer": "sotshell.walking.stabilizer:Stabilizer",
    "HipStrategy": "sotshell.walking.hip_strategy:HipStrategy",
    # estimation (sot-dynamic, sot-core)
    "AngleEstimator": "sotshell.robots.estimation.angle_estimator:AngleEstimator",
    "WaistAttitudeFromSensor": "sotshell.robots.estimation.waist_pose:WaistAttitudeFromSensor",
    "WaistPoseFromSensorAndContact": "sotshell.robots.estimation.waist_pose:WaistPoseFromSensorAndContact",
    "ZmprefFromCom": "sotshell.robots.estimation.zmpref_from_com:ZmprefFromCom",
    "Kalman": "sotshell.robots.estimation.kalman:Kalman",
    "ContactOdometry": "sotshell.robots.estimation.contact_odometry:ContactOdometry",
    "ExternalForceObserver": "sotshell.robots.estimation.external_force:ExternalForceObserver",
    # on-line stepping (sot-pattern-generator)
    "StepQueue": "sotshell.walking.stepping.queue:StepQueue",
    "StepObserver": "sotshell.walking.stepping.hands:StepObserver",
    "StepComputerPos": "sotshell.walking.stepping.hands:StepComputerPos",
    "StepComputerForce": "sotshell.walking.stepping.computers_2010:StepComputerForce",
    "StepComputerJoystick": "sotshell.walking.stepping.computers_2010:StepComputerJoystick",
    "PGManager": "sotshell.walking.stepping.online:PGManager",
    "TimeLine": "sotshell.walking.stepping.online:TimeLine",
    "NextStepPgSot": "sotshell.walking.stepping.online:NextStepPgSot",
    "NextStep": "sotshell.walking.stepping.online:NextStep",
    "WhichFootUpper": "sotshell.walking.stepping.which_foot:WhichFootUpper",
    # force-based control (paper IV, eq. 11-14)
    "MatrixDiagonal": "sotshell.maths.diagonal:MatrixDiagonal",
    "ForceCompensation": "sotshell.control.force.compensation:ForceCompensation",
    "MassApparent": "sotshell.control.force.mass_apparent:MassApparent",
    "IntegratorForceExact": "sotshell.control.force.integrator:IntegratorForceExact",
    "IntegratorForce": "sotshell.control.force.integrator:IntegratorForce",
    "WSOT": "sotshell.control.force.wsot:WSOT",
    "Constraint": "sotshell.control.constraint:Constraint",
    # the CORBA server (imports omniORB only when started)
    "ServerCommand": "sotshell.remote.server_command:ServerCommand",
    # ROS 2 over Zenoh (dynamic_graph_bridge's entities; eclipse-zenoh and rosbags: the ros extra)
    "RosPublish": "sotshell.tools.ros.publish:RosPublish",
    "RosSubscribe": "sotshell.tools.ros.subscribe:RosSubscribe",
    "RosJointState": "sotshell.tools.ros.publish:RosJointState",
}

# The classes of the 2010 libraries (sot-core, sot-dynamic, sot-pattern-generator, dynamic-graph) added for
# old scripts.
LIBRARY_2010: dict[str, str] = {
    # tracing and time
    "TracerRealTime": "sotshell.tools.tracer_realtime:TracerRealTime",
    "PeriodicCallEntity": "sotshell.tools.periodic_call_entity:PeriodicCallEntity",
    "Sequencer": "sotshell.tools.sequencer:Sequencer",
    "SeqPlay": "sotshell.tools.seq_play:SeqPlay",
    "DShell": "sotshell.tools.distant_shell:DShell",
    # maths
    "Multiply<vector,matrix>": "sotshell.maths.products:MultiplyVectorMatrix",
    "Multiply<vector,double>": "sotshell.maths.products:MultiplyVectorDouble",
    "Multiply<matrixrotation>": "sotshell.maths.products:MultiplyMatrixRotation",
    "WeightDir": "sotshell.maths.products:WeightDir",
    "Nullificator": "sotshell.maths.products:Nullificator",
    "Multiply<quaternion>": "sotshell.maths.quaternion:MultiplyQuaternion",
    "MatrixToQuaternion": "sotshell.maths.quaternion:MatrixToQuaternion",
    "MatrixHomoToPoseQuaternion": "sotshell.maths.quaternion:MatrixHomoToPoseQuaternion",
    "Inverse<unitquat>": "sotshell.maths.quaternion:InverseUnitQuat",
    "Derivator<VectorQuaternion>": "sotshell.maths.quaternion:DerivatorVectorQuaternion",
    "Derivator<Matrix>": "sotshell.maths.derivator_matrix:DerivatorMatrix",
    "Inverse<matrixrotation>": "sotshell.maths.rotations:InverseMatrixRotation",
    "HomoToTwist": "sotshell.maths.rotations:HomoToTwist",
    "PoseUThetaToMatrixHomo": "sotshell.maths.rotations:PoseUThetaToMatrixHomo",
    "PoseRollPitchYawToPoseUTheta": "sotshell.maths.rotations:PoseRollPitchYawToPoseUTheta",
    "EndomorphismBasis": "sotshell.maths.rotations:EndomorphismBasis",
    "ComposeVector<RPY+T>": "sotshell.maths.rotations:ComposeVectorRPYT",
    "VectorToRotation": "sotshell.maths.rotations:VectorToRotation",
    "FIRFilter<Vector,double>": "sotshell.maths.filters:FIRFilterVectorDouble",
    "ConvolutionTemporal": "sotshell.maths.filters:ConvolutionTemporal",
    "DirtyMemory": "sotshell.maths.filters:DirtyMemory",
    # further 2010 operators of binary-op / unary-op that the sessions' scripts use
    "QuaternionToMatrix": "sotshell.maths.quaternion:QuaternionToMatrix",
    "UThetaToQuaternion": "sotshell.maths.quaternion:UThetaToQuaternion",
    "SkewSymToVector": "sotshell.maths.rotations:SkewSymToVector",
    "HomoToMatrix": "sotshell.maths.rotations:HomoToMatrix",
    "MatrixToHomo": "sotshell.maths.rotations:MatrixToHomo",
    "Inverse<matrixtwist>": "sotshell.maths.rotations:InverseMatrixTwist",
    "Multiply<matrixtwist>": "sotshell.maths.rotations:MultiplyMatrixTwist",
    "WeightAdd<vector>": "sotshell.maths.products:WeightAddVector",
    "VirtualSpring": "sotshell.maths.products:VirtualSpring",
    "Selec<matrix,column>": "sotshell.maths.selec_column:SelecMatrixColumn",
    # control entities
    "OpPointModifior": "sotshell.control.op_point_modifier:OpPointModifier",
    "JointLimitator": "sotshell.control.joint_limitator:JointLimitator",
    "NeckLimitation": "sotshell.control.neck_limitation:NeckLimitation",
    "ClampWorkspace": "sotshell.control.clamp_workspace:ClampWorkspace",
    "CoMFreezer": "sotshell.walking.com_freezer:CoMFreezer",
    "GripperControl": "sotshell.control.gripper_control:GripperControl",
}

#: The other spellings of these classes, as registered (`graph/names_2010.py` holds them: CLASS_ALIASES, one
#: table), split by the library their class is in.
ALIASES: dict[str, str] = {a: n for a, n in CLASS_ALIASES.items() if n in LIBRARY}
ALIASES_2010: dict[str, str] = {a: n for a, n in CLASS_ALIASES.items() if n in LIBRARY_2010}
DYNAMIC_ALIASES_2010 = HRP2_MODEL_CLASSES


def register_library(factory: Factory) -> None:
    """Every class of the library, lazily, and each of its other spellings."""
    classes = {**LIBRARY, **LIBRARY_2010}
    for name, target in classes.items():
        factory.register(name, target, plugin="builtin")
    for alias, name in CLASS_ALIASES.items():
        factory.register(alias, classes[name], plugin="builtin", own_name=name)
    for alias in HRP2_MODEL_CLASSES:
        factory.register(alias, LIBRARY["Dynamic"], plugin="builtin", own_name="Dynamic")
