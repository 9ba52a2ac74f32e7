"""OpPointModifior (sot-core 2010; later spelled OpPointModifier): an operational point moved by a fixed
transform T in its own frame, a tool tip at the end of a hand.

    new OpPointModifior tool
    tool.transfo [4,4]((1,0,0,0),(0,1,0,0),(0,0,1,0.1),(0,0,0,1))   # 10 cm along the hand's z
    plug dyn.rh tool.positionIN
    plug dyn.Jrh tool.jacobianIN
    plug tool.position feature.position
    plug tool.jacobian feature.Jq

position = positionIN · T; jacobian = Ad(T⁻¹) · jacobianIN, the Jacobian of the new frame in its own axes
(sotshell's op-point Jacobians are local, so this is the exact Jacobian of `position`, checked by finite
differences in the tests). `transfoSignal e.sig` copies the current value of a signal as T.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Matrix, SignalArg
from ..graph.signal import Signal
from ..language import literals as lit

if TYPE_CHECKING:
    from ..graph.pool import Pool


class OpPointModifier(Entity):
    """position = positionIN · T and jacobian = Ad(T⁻¹) · jacobianIN for a fixed transform T."""

    class_name = "OpPointModifior"
    aliases = ("OpPointModifier",)
    doc = "an op-point displaced by a fixed transform T: position = positionIN*T, jacobian = Ad(T^-1)*jacobianIN"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self._set(np.eye(4))
        self.positionIN = self.add_input("positionIN", types.HOMO, doc="the op-point's pose (4x4)")
        self.jacobianIN = self.add_input("jacobianIN", types.MATRIX, doc="its Jacobian (6 x nv, local frame)")
        self.position = self.add_output("position", types.HOMO, self._position, (self.positionIN,),
                                        doc="positionIN * T")
        self.jacobian = self.add_output("jacobian", types.MATRIX, self._jacobian, (self.jacobianIN,),
                                        doc="Ad(T^-1) * jacobianIN")

    def _set(self, m: np.ndarray) -> None:
        self.transformation = np.array(m, dtype=float)
        self._ad_inv = pin.SE3(self.transformation).inverse().action

    def _position(self, t: int) -> np.ndarray:
        return self.positionIN.value @ self.transformation

    def _jacobian(self, t: int) -> np.ndarray:
        j = self.jacobianIN.value
        if j.shape[0] != 6:
            raise ArgError(f"{self.name}.jacobianIN must have 6 rows (an op-point Jacobian), got {j.shape[0]}")
        return self._ad_inv @ j

    def _change(self, m: np.ndarray) -> None:
        try:
            m = lit.check_homogeneous(np.asarray(m, dtype=float))
        except ArgError as e:
            raise ArgError(f"{self.name}: the transform must be a rigid transform: {e}") from None
        self._set(m)
        self.invalidate()

    @command("transfo", Arg("transform", Matrix(), help="a 4x4 rigid transform"),
             help="Set the fixed transform T (in the op-point's frame).")
    def transfo(self, m: np.ndarray) -> None:
        self._change(m)

    @command("transfoSignal", Arg("signal", SignalArg()), help="Set T to the current value of a matrixHomo signal.")
    def transfo_signal(self, sig: Signal) -> None:
        if sig.stype is not types.HOMO:
            raise ArgError(f"{sig.fullname} is a {sig.stype.name} signal; a matrixHomo is expected")
        self._change(sig.refresh(self.pool.time))

    @command("getTransfo", help="Show the transform T.")
    def get_transfo(self) -> str:
        return "Transformation:\n" + lit.format_matrix(self.transformation, self.pool.matrix_style)
