"""The classes of the 2010 libraries (sot-core, sot-dynamic, sot-pattern-generator, dynamic-graph) added for
old scripts, registered lazily like the rest of the built-in library (see library.py)."""

from __future__ import annotations

_M = "sotshell.entities."

LIBRARY_2010: dict[str, str] = {
    # tracing and time
    "TracerRealTime": _M + "tracer_realtime:TracerRealTime",
    "PeriodicCallEntity": _M + "periodic_call_entity:PeriodicCallEntity",
    "Sequencer": _M + "sequencer:Sequencer",
    # maths
    "Multiply<vector,matrix>": _M + "maths.products:MultiplyVectorMatrix",
    "Multiply<vector,double>": _M + "maths.products:MultiplyVectorDouble",
    "Multiply<matrixrotation>": _M + "maths.products:MultiplyMatrixRotation",
    "WeightDir": _M + "maths.products:WeightDir",
    "Nullificator": _M + "maths.products:Nullificator",
    "Multiply<quaternion>": _M + "maths.quaternion:MultiplyQuaternion",
    "MatrixToQuaternion": _M + "maths.quaternion:MatrixToQuaternion",
    "MatrixHomoToPoseQuaternion": _M + "maths.quaternion:MatrixHomoToPoseQuaternion",
    "Inverse<unitquat>": _M + "maths.quaternion:InverseUnitQuat",
    "Derivator<VectorQuaternion>": _M + "maths.quaternion:DerivatorVectorQuaternion",
    "Derivator<Matrix>": _M + "maths.derivator_matrix:DerivatorMatrix",
    "Inverse<matrixrotation>": _M + "maths.rotations:InverseMatrixRotation",
    "HomoToTwist": _M + "maths.rotations:HomoToTwist",
    "PoseUThetaToMatrixHomo": _M + "maths.rotations:PoseUThetaToMatrixHomo",
    "PoseRollPitchYawToPoseUTheta": _M + "maths.rotations:PoseRollPitchYawToPoseUTheta",
    "EndomorphismBasis": _M + "maths.rotations:EndomorphismBasis",
    "ComposeVector<RPY+T>": _M + "maths.rotations:ComposeVectorRPYT",
    "VectorToRotation": _M + "maths.rotations:VectorToRotation",
    "FIRFilter<Vector,double>": _M + "maths.filters:FIRFilterVectorDouble",
    "ConvolutionTemporal": _M + "maths.filters:ConvolutionTemporal",
    "DirtyMemory": _M + "maths.filters:DirtyMemory",
    # further 2010 operators of binary-op / unary-op that the sessions' scripts use
    "QuaternionToMatrix": _M + "maths.quaternion:QuaternionToMatrix",
    "UThetaToQuaternion": _M + "maths.quaternion:UThetaToQuaternion",
    "SkewSymToVector": _M + "maths.rotations:SkewSymToVector",
    "HomoToMatrix": _M + "maths.rotations:HomoToMatrix",
    "MatrixToHomo": _M + "maths.rotations:MatrixToHomo",
    "Inverse<matrixtwist>": _M + "maths.rotations:InverseMatrixTwist",
    "Multiply<matrixtwist>": _M + "maths.rotations:MultiplyMatrixTwist",
    "WeightAdd<vector>": _M + "maths.products:WeightAddVector",
    "VirtualSpring": _M + "maths.products:VirtualSpring",
    "Selec<matrix,column>": _M + "maths.selec_column:SelecMatrixColumn",
    # control entities
    "OpPointModifior": _M + "op_point_modifier:OpPointModifier",
    "JointLimitator": _M + "joint_limitator:JointLimitator",
    "NeckLimitation": _M + "neck_limitation:NeckLimitation",
    "ClampWorkspace": _M + "clamp_workspace:ClampWorkspace",
    "CoMFreezer": _M + "com_freezer:CoMFreezer",
    "GripperControl": _M + "gripper_control:GripperControl",
}

# Other spellings: the later ones, the C++ type names, the HRP-2 model classes (the robot file's model).
ALIASES_2010: dict[str, str] = {
    "OpPointModifier": "OpPointModifior",
    "Derivator<sotVectorQuaternion>": "Derivator<VectorQuaternion>",
    "Derivator<quaternion>": "Derivator<VectorQuaternion>",
    "FIRFilter<vector,double>": "FIRFilter<Vector,double>",
    "Multiply<matrixrot>": "Multiply<matrixrotation>",
    "Inverse<matrixrot>": "Inverse<matrixrotation>",
    "GripperControlPlugin": "GripperControl",
}

# DynamicHrp2_10-style model classes: the Dynamic of the robot file (the 2010 HRP-2 variants had their own).
DYNAMIC_ALIASES_2010 = ("DynamicHrp2_10", "DynamicHrp2_10_old", "Dynamic_hrp2_10", "DynamicHrp2_14")
