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
}


def register_library(factory: Factory) -> None:
    for name, target in LIBRARY.items():
        factory.register(name, target, plugin="builtin")
