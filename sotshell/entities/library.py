"""The built-in entity classes, registered lazily ('module:Class') so that start-up imports nothing heavy:
a class's module (and Pinocchio or MuJoCo behind it) is imported when the first entity of it is created."""

from __future__ import annotations

from ..graph.pool import Factory

_M = "sotshell.entities."

LIBRARY: dict[str, str] = {
    "VectorConstant": _M + "maths.constants:VectorConstant",
    "MatrixConstant": _M + "maths.constants:MatrixConstant",
    "Add<vector>": _M + "maths.binary:AddVector",
    "Add<matrix>": _M + "maths.binary:AddMatrix",
    "Add<double>": _M + "maths.binary:AddDouble",
    "Substract<vector>": _M + "maths.binary:SubstractVector",
    "Substract<matrix>": _M + "maths.binary:SubstractMatrix",
    "Substract<double>": _M + "maths.binary:SubstractDouble",
    "Multiply<vector>": _M + "maths.binary:MultiplyVector",
    "Multiply<matrix>": _M + "maths.binary:MultiplyMatrix",
    "Multiply<double>": _M + "maths.binary:MultiplyDouble",
    "Multiply<matrixHomo>": _M + "maths.binary:MultiplyMatrixHomo",
    "Multiply<matrix,vector>": _M + "maths.binary:MultiplyMatrixVector",
    "Multiply<vector,matrixHomo>": _M + "maths.binary:MultiplyVectorMatrixHomo",
    "Selec<vector>": _M + "maths.selection:SelecVector",
    "Selec<matrix>": _M + "maths.selection:SelecMatrix",
    "Stack<vector>": _M + "maths.selection:StackVector",
    "Inverse<matrix>": _M + "maths.unary:InverseMatrix",
    "Inverse<matrixHomo>": _M + "maths.unary:InverseMatrixHomo",
    "Compose<R+T>": _M + "maths.frames:ComposeRT",
    "Compose<RPY+T>": _M + "maths.frames:ComposeRPYT",
    "MatrixHomoToPoseUTheta": _M + "maths.frames:MatrixHomoToPoseUTheta",
    "MatrixHomoToPoseRollPitchYaw": _M + "maths.frames:MatrixHomoToPoseRollPitchYaw",
    "PoseRollPitchYawToMatrixHomo": _M + "maths.frames:PoseRollPitchYawToMatrixHomo",
    "MatrixHomoToPose": _M + "maths.frames:MatrixHomoToPose",
    "HomoToRotation": _M + "maths.frames:HomoToRotation",
    "HomoToTranslation": _M + "maths.frames:HomoToTranslation",
    "RPYToMatrix": _M + "maths.frames:RPYToMatrix",
    "MatrixToRPY": _M + "maths.frames:MatrixToRPY",
    "MatrixToUTheta": _M + "maths.frames:MatrixToUTheta",
    "Derivator<vector>": _M + "maths.derivator:DerivatorVector",
    "Derivator<double>": _M + "maths.derivator:DerivatorDouble",
    "Selector": _M + "maths.selector:Selector",
    "Tracer": _M + "tracer:Tracer",
    "WebPlot": _M + "web_plot:WebPlot",
    # kinematic control
    "Dynamic": _M + "dynamic:Dynamic",
    "FeatureGeneric": _M + "features.generic:FeatureGeneric",
    "FeatureTask": _M + "features.task_feature:FeatureTask",
    "FeaturePoint6d": _M + "features.point6d:FeaturePoint6d",
    "FeaturePoint6dRelative": _M + "features.point6d_relative:FeaturePoint6dRelative",
    "FeatureVisualPoint": _M + "features.visual_point:FeatureVisualPoint",
    "FeatureJointLimits": _M + "features.joint_limits:FeatureJointLimits",
    "FeaturePosture": _M + "features.posture:FeaturePosture",
    "Task": _M + "task:Task",
    "TaskPD": _M + "task_pd:TaskPD",
    "TaskConti": _M + "task_conti:TaskConti",
    "GainAdaptive": _M + "gain_adaptive:GainAdaptive",
    "SOT": _M + "sot:SOT",
    "RobotSimu": _M + "robot_simu:RobotSimu",
    # the simulated robot and walking
    "Device": _M + "device:Device",
    "PatternGenerator": _M + "pattern_generator:PatternGenerator",
    "Stabilizer": _M + "stabilizer:Stabilizer",
    # estimation (sot-dynamic, sot-core)
    "AngleEstimator": _M + "estimation.angle_estimator:AngleEstimator",
    "WaistAttitudeFromSensor": _M + "estimation.waist_pose:WaistAttitudeFromSensor",
    "WaistPoseFromSensorAndContact": _M + "estimation.waist_pose:WaistPoseFromSensorAndContact",
    "ZmprefFromCom": _M + "estimation.zmpref_from_com:ZmprefFromCom",
    "Kalman": _M + "estimation.kalman:Kalman",
    # on-line stepping (sot-pattern-generator)
    "StepQueue": _M + "stepping.queue:StepQueue",
    "StepObserver": _M + "stepping.hands:StepObserver",
    "StepComputerPos": _M + "stepping.hands:StepComputerPos",
    "PGManager": _M + "stepping.online:PGManager",
    "TimeLine": _M + "stepping.online:TimeLine",
    "NextStepPgSot": _M + "stepping.online:NextStepPgSot",
    "NextStep": _M + "stepping.online:NextStep",
    "WhichFootUpper": _M + "stepping.which_foot:WhichFootUpper",
    # force-based control (paper IV, eq. 11-14)
    "MatrixDiagonal": _M + "maths.diagonal:MatrixDiagonal",
    "ForceCompensation": _M + "force.compensation:ForceCompensation",
    "MassApparent": _M + "force.mass_apparent:MassApparent",
    "IntegratorForceExact": _M + "force.integrator:IntegratorForceExact",
    "IntegratorForce": _M + "force.integrator:IntegratorForce",
    "WSOT": _M + "force.wsot:WSOT",
    "Constraint": _M + "constraint:Constraint",
    # the CORBA server (imports omniORB only when started)
    "ServerCommand": "sotshell.remote.server_command:ServerCommand",
}

# Other spellings in old scripts.
ALIASES: dict[str, str] = {
    "Selec_of_vector": "Selec<vector>",
    "Sot": "SOT",
    "SotQr": "SOT",
    "DynamicHrp2": "Dynamic",
    "Dynamic_hrp2": "Dynamic",
    "OpenHRP": "Device",
    "StepTimeLine": "TimeLine",
}


def register_library(factory: Factory) -> None:
    from .library_2010 import ALIASES_2010, DYNAMIC_ALIASES_2010, LIBRARY_2010

    for name, target in {**LIBRARY, **LIBRARY_2010}.items():
        factory.register(name, target, plugin="builtin")
    for alias, name in ALIASES.items():
        factory.register(alias, LIBRARY[name], plugin="builtin")
    for alias, name in ALIASES_2010.items():
        factory.register(alias, LIBRARY_2010[name], plugin="builtin")
    for alias in DYNAMIC_ALIASES_2010:
        factory.register(alias, LIBRARY["Dynamic"], plugin="builtin")
