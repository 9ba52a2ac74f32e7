"""`Constraint` (sot-core, 2010): a stack of Jacobians that the SOT keeps above every task (J q̇ = 0).

    new Constraint contact
    contact.addJacobian dyn.Jlleg        # (also `add`)
    contact.addJacobian dyn.Jrleg
    sot.addConstraint contact            # the feet do not move, whatever the tasks ask

Its output `jacobian` stacks the Jacobians added, in order. In the SOT it is a level of its own, solved first
with a zero right-hand side, as a task in `addConstraint` is (sot-core expressed the free-flyer's velocity from
the joints, K = −pinv(Jc_ff) Jc_act; the strict hierarchy gives the same motion where that K exists).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import SignalArg
from ..graph.signal import Signal

if TYPE_CHECKING:
    from ..graph.pool import Pool
    from .stacked import StackedRows

_NONE = np.zeros((0, 0))
_NONE.flags.writeable = False


class Constraint(Entity):
    """Jacobians J_c stacked: the SOT keeps J_c q̇ = 0 above its tasks (`sot.addConstraint`)."""

    class_name = "Constraint"
    kind = "task"  # what `sot.addConstraint` takes
    doc = "a stack of jacobians kept at J q̇ = 0 above every task: addJacobian SIG, rmJacobian SIG, clear"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.sources: list[Signal] = []
        self.damping = self.add_input("damping", types.DOUBLE, default=0.0,
                                      doc="damping of the constraint's level (0: the SOT's)")
        self.jacobian = self.add_output("jacobian", types.MATRIX, self._stack, (),
                                        doc="the jacobians added, stacked in order")
        self._zeros = np.zeros(0)

    def _stack(self, t: int) -> np.ndarray:
        mats = [s.value for s in self.sources]
        if not mats:
            return _NONE
        cols = {m.shape[1] for m in mats}
        if len(cols) != 1:
            raise ArgError(f"{self.name}: the jacobians have different widths ({', '.join(map(str, cols))})")
        return np.vstack(mats)

    def _changed(self) -> None:
        self.jacobian.set_deps(tuple(self.sources))
        self.notify_changed()

    @command("addJacobian", Arg("signal", SignalArg()), aliases=("add",), help="Stack one more jacobian.")
    def add_jacobian(self, sig: Signal) -> None:
        if sig.stype is not types.MATRIX:
            raise ArgError(f"{sig.fullname} is a {sig.stype.name}, not a matrix (a jacobian)")
        if sig in self.sources:
            raise ArgError(f"{sig.fullname} is already in {self.name}")
        self.sources.append(sig)
        self._changed()

    @command("rmJacobian", Arg("signal", SignalArg()), aliases=("rm",), help="Remove a jacobian.")
    def rm_jacobian(self, sig: Signal) -> None:
        if sig not in self.sources:
            raise ArgError(f"{sig.fullname} is not in {self.name}")
        self.sources.remove(sig)
        self._changed()

    @command("clear", aliases=("clearJacobian",), help="Remove every jacobian.")
    def clear(self) -> None:
        self.sources.clear()
        self._changed()

    # -- what the SOT asks of a level -------------------------------------------------------------------------
    def stack_signals(self) -> list[Signal]:
        """The signals `write_rows` reads."""
        return [self.jacobian]

    def write_rows(self, rows: StackedRows, t: int) -> int:
        """The stacked jacobians as one level (its right-hand side is zero: the SOT writes it)."""
        J = self.jacobian.value
        if self._zeros.shape[0] != J.shape[0]:
            self._zeros = np.zeros(J.shape[0])
        return rows.add_level((J,), (self._zeros,), 1.0)

    def forget(self, entity: Entity) -> None:
        kept = [s for s in self.sources if s.entity is not entity]
        if len(kept) != len(self.sources):
            self.sources = kept
            self._changed()

    def display(self) -> str:
        return super().display() + "\n  " + (", ".join(s.fullname for s in self.sources) or "no jacobian")
