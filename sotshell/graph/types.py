"""Signal value types: how a literal becomes a value, how a value is checked, how it is printed."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ArgError
from ..language import literals as lit


class SignalType:
    """One value type of the graph (double, vector, matrixHomo, ...)."""

    name = "any"

    def parse(self, text: str, pool: Any) -> Any:
        """A literal of the script (its text) as a value of this type."""
        raise NotImplementedError

    def check(self, value: Any) -> Any:
        """A Python value given by code (the API, a copy); returns it converted or raises ArgError."""
        return value

    def format(self, value: Any, style: str = "sot") -> str:
        return str(value)

    def accepts(self, other: SignalType) -> bool:
        """Whether an output of type `other` may be plugged into an input of this type."""
        return other is self

    def copy(self, value: Any) -> Any:
        return value

    def __repr__(self) -> str:
        return self.name


class _Double(SignalType):
    name = "double"

    def parse(self, text, pool):
        return lit.parse_double(text)

    def check(self, value):
        arr = np.asarray(value, dtype=float)
        if arr.size != 1:
            raise ArgError(f"expected a double, got an array of shape {arr.shape}")
        return float(arr.reshape(()))

    def format(self, value, style="sot"):
        return lit.format_double(value)

    def accepts(self, other):
        return other in (DOUBLE, INT, BOOL)


class _Int(SignalType):
    name = "int"

    def parse(self, text, pool):
        return lit.parse_int(text)

    def check(self, value):
        if isinstance(value, (bool, np.bool_)):
            return int(value)
        f = float(value)
        if f != int(f):
            raise ArgError(f"expected an integer, got {value}")
        return int(f)

    def format(self, value, style="sot"):
        return str(value)

    def accepts(self, other):
        return other in (INT, BOOL)


class _Bool(SignalType):
    name = "bool"

    def parse(self, text, pool):
        return lit.parse_bool(text)

    def check(self, value):
        return bool(value)

    def format(self, value, style="sot"):
        return "true" if value else "false"

    def accepts(self, other):
        return other in (BOOL, INT)


class _Vector(SignalType):
    name = "vector"

    def parse(self, text, pool):
        return lit.parse_vector(text)

    def check(self, value):
        arr = np.array(value, dtype=float)
        if arr.ndim == 0:
            arr = arr.reshape(1)
        if arr.ndim != 1:
            raise ArgError(f"expected a vector, got an array of shape {arr.shape}")
        return arr

    def format(self, value, style="sot"):
        return lit.format_vector(value)

    def copy(self, value):
        return np.array(value, dtype=float)


class _Matrix(SignalType):
    name = "matrix"

    def parse(self, text, pool):
        return lit.parse_matrix(text)

    def check(self, value):
        arr = np.array(value, dtype=float)
        if arr.ndim != 2:
            raise ArgError(f"expected a matrix, got an array of shape {arr.shape}")
        return arr

    def format(self, value, style="sot"):
        return lit.format_matrix(value, style)

    def accepts(self, other):
        return other in (MATRIX, HOMO)

    def copy(self, value):
        return np.array(value, dtype=float)


class _Homo(_Matrix):
    name = "matrixHomo"

    def parse(self, text, pool):
        return lit.parse_homogeneous(text)

    def check(self, value):
        return lit.check_homogeneous(super().check(value))

    def accepts(self, other):
        return other is HOMO


class _Flags(SignalType):
    name = "flags"

    def parse(self, text, pool):
        return lit.parse_flags(text)

    def check(self, value):
        if isinstance(value, lit.Flags):
            return value
        if isinstance(value, str):
            return lit.parse_flags(value)
        raise ArgError(f"expected flags, got {value!r}")


class _Entity(SignalType):
    name = "entity"

    def parse(self, text, pool):
        return pool.get(text)

    def check(self, value):
        from .entity import Entity

        if not isinstance(value, Entity):
            raise ArgError(f"expected an entity, got {value!r}")
        return value

    def format(self, value, style="sot"):
        return value.name if value is not None else "none"


class _String(SignalType):
    name = "string"

    def parse(self, text, pool):
        return text

    def check(self, value):
        return str(value)

    def format(self, value, style="sot"):
        return f'"{value}"' if any(c.isspace() for c in value) or not value else value


class _MultiBound(SignalType):
    """sot-core's vector of MultiBound (the `task` of a task with inequalities): [n](1.2,(0,--),(--,1))."""

    name = "vectorMultiBound"

    def parse(self, text, pool):
        from ..language.multibound import parse_multibound

        return parse_multibound(text)

    def check(self, value):
        from ..language.multibound import MultiBounds

        if isinstance(value, MultiBounds):
            return value
        if isinstance(value, str):
            return self.parse(value, None)
        arr = np.asarray(value, dtype=float)
        if arr.ndim == 1:  # plain values: single bounds (equalities)
            return MultiBounds.equal(arr)
        if arr.ndim == 2 and arr.shape[1] == 2:  # rows (inf, sup)
            return MultiBounds(arr[:, 0], arr[:, 1])
        raise ArgError(f"expected bounds (a vector of MultiBound), got an array of shape {arr.shape}")

    def format(self, value, style="sot"):
        from ..language.multibound import format_multibound

        return format_multibound(value)

    def copy(self, value):
        return value.copy()


DOUBLE = _Double()
INT = _Int()
BOOL = _Bool()
VECTOR = _Vector()
MATRIX = _Matrix()
HOMO = _Homo()
FLAGS = _Flags()
ENTITY = _Entity()
STRING = _String()
MULTIBOUND = _MultiBound()
