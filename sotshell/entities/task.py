"""`Task`: features stacked into one task (paper eq. 3-4 and 10).

    new Task taskCom
    taskCom.add featureCom
    set taskCom.controlGain 1.0

error e = (e_1; e_2; ...) (the features' errors, eq. 10, then the rows chosen by `controlSelec`),
jacobian J = (J_1; J_2; ...), errorTimeDerivative ∂e/∂t = (the features' `errordot`), and the desired task
velocity `task` ė* = −λ·e − ∂e/∂t (eq. 3; the second term feeds a moving reference forward, zero unless a
feature's `errordot` says otherwise). `damping`, when positive, replaces the SOT's damping for this task.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import EntityArg, Text
from ..graph.signal import Output
from ..language.literals import Flags, parse_flags
from .checks import MAX_DAMPING, MAX_GAIN, in_range
from .features.base import Feature, RowSelection, zeros

if TYPE_CHECKING:
    from ..graph.pool import Pool


def parse_rows(text: str) -> Flags:
    """`a:b` (rows a..b, inclusive), `a:` (a and after), `a` (one row), or a flags literal (`000111`)."""
    t = text.strip()
    if ":" in t and not t.startswith("#"):
        return parse_flags("#" + t)
    if t.isdigit() and not (set(t) <= {"0", "1"} and len(t) > 1):
        return parse_flags(f"#{t}:{t}")
    return parse_flags(t)


class Task(Entity):
    """ė*(q) = −λ·e(q) − ∂e/∂t with e, J the stacked errors and Jacobians of the features."""

    class_name = "Task"
    kind = "task"
    doc = "features stacked: error, jacobian, task = −controlGain·error (− errordot feed-forward)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.features: list[Feature] = []
        self.controlGain = self.add_input("controlGain", types.DOUBLE, default=1.0, doc="λ (default 1)",
                                          validator=in_range(0.0, MAX_GAIN, "a gain"))
        self._every_row = Flags.all()  # the default selection (compared by identity: no index work per tick)
        self.controlSelec = self.add_input("controlSelec", types.FLAGS, default=self._every_row,
                                           doc="rows of the stacked error that are used (default all)")
        self.controlSelec.on_change = self._structure_changed
        self.damping = self.add_input("damping", types.DOUBLE, default=0.0,
                                      doc="damping of this task's pseudo-inverse (0: the SOT's)",
                                      validator=in_range(0.0, MAX_DAMPING, "a damping"))
        self.error = self.add_output("error", types.VECTOR, self._compute_error, (),
                                     doc="stacked errors (eq. 10)")
        self.jacobian = self.add_output("jacobian", types.MATRIX, self._compute_jacobian, (),
                                        doc="stacked Jacobians")
        fn = self._compute_errordot
        self.errorTimeDerivative = self.add_output("errorTimeDerivative", types.VECTOR, fn, (),
                                                   doc="stacked ∂e/∂t (feed-forward)")
        self.task = self.add_output("task", types.VECTOR, self._compute_task, (), doc="ė* = −λ·e − ∂e/∂t")
        self.dim = self.add_output("dim", types.INT, lambda t: int(self.error(t).shape[0]), (self.error,),
                                   doc="number of rows")
        self._ebuf = np.zeros(0)
        self._jbuf = np.zeros((0, 0))
        self._dbuf = np.zeros(0)
        self._tbuf = np.zeros(0)
        self._sbuf = np.zeros(0)
        self._feedforward = False
        self._sel = RowSelection()
        self._rebuild()

    # -- structure -----------------------------------------------------------------------------------------
    def _rebuild(self) -> None:
        fs = self.features
        errors = [f.error for f in fs]
        self.error.set_deps(errors + [self.controlSelec])
        self.jacobian.set_deps([f.jacobian for f in fs] + [self.controlSelec])
        self.errorTimeDerivative.set_deps([f.errordot for f in fs] + [self.controlSelec])
        # The task vector reads the features' errors itself (one output less per tick); the feed-forward
        # term is pulled only when a feature has one.
        self._feedforward = any(f.has_feedforward() for f in fs)
        ff = [self.errorTimeDerivative] if self._feedforward else []
        self.task.set_deps(errors + [self.controlSelec, self.controlGain] + ff)
        self._structure_changed()

    # -- what a stack may compute from the features directly ----------------------------------------------
    def stackable(self) -> bool:
        """Whether a stack may assemble this task itself, from its features' jacobians and errors and its
        gain (J = the jacobians stacked, ė* = −λ·(the errors stacked)), instead of pulling `jacobian` and
        `task`: the same numbers without the two copies. True for a plain Task: every row, no feed-forward,
        neither output set to a constant. The stack is told when this changes (`task_changed`)."""
        sel = self.controlSelec
        return (type(self) is Task and bool(self.features) and not self._feedforward
                and sel.source is None and sel.value is self._every_row
                and not self.jacobian._constant and not self.task._constant)

    def _structure_changed(self, _sig: object = None) -> None:
        """Features, selection or constants changed: the stacks holding this task rebuild."""
        for e in list(self.pool.entities.values()):
            hook = getattr(e, "task_changed", None)
            if hook is not None:
                hook(self)

    def output_set(self, sig: Output) -> None:
        self._structure_changed()

    def feature_changed(self, f: Feature) -> None:
        """A feature's feed-forward inputs changed (called by the feature)."""
        if f in self.features:
            self._rebuild()

    def forget(self, other: Entity) -> None:
        """A destroyed feature leaves the task."""
        super().forget(other)
        if other in self.features:
            self.features.remove(other)
            self._rebuild()

    def graph_links(self) -> list[tuple[Entity, str]]:
        return [(f, "feature") for f in self.features if f.name in self.pool.entities]

    def _rows(self, t: int, n: int) -> slice | np.ndarray | None:
        return self._sel.rows(self.controlSelec.value, n)  # controlSelec: a dependency of every output

    # -- outputs -------------------------------------------------------------------------------------------
    def _stack_vectors(self, parts: list[np.ndarray], buf_name: str) -> np.ndarray:
        if len(parts) <= 1:
            return parts[0] if parts else zeros(0)
        buf = getattr(self, buf_name)
        try:
            return np.concatenate(parts, out=buf)
        except ValueError:  # the features' sizes changed (the buffer is resized) or a part is not a vector
            buf = np.empty(sum(p.shape[0] for p in parts))
            setattr(self, buf_name, buf)
            return np.concatenate(parts, out=buf)

    def _stacked_error(self, t: int, buf_name: str) -> np.ndarray:
        fs = self.features
        e = fs[0].error.value if len(fs) == 1 else self._stack_vectors([f.error.value for f in fs], buf_name)
        sel = self.controlSelec.value  # controlSelec: a dependency, pulled
        if sel is self._every_row:
            return e
        idx = self._sel.rows(sel, e.shape[0])
        return e if idx is None else e[idx]

    def _compute_error(self, t: int) -> np.ndarray:
        return self._stacked_error(t, "_ebuf")

    def _compute_errordot(self, t: int) -> np.ndarray:
        e = self._stack_vectors([f.errordot.value for f in self.features], "_dbuf")
        idx = self._rows(t, e.shape[0])
        return e if idx is None else e[idx]

    def _compute_jacobian(self, t: int) -> np.ndarray:
        fs = self.features
        if len(fs) == 1:
            J = fs[0].jacobian.value
        elif not fs:
            return np.zeros((0, 0))
        else:
            parts = [f.jacobian.value for f in fs]
            try:
                J = np.concatenate(parts, axis=0, out=self._jbuf)
            except ValueError:  # sizes changed: check the widths, then a new buffer
                J = self._jbuf = self._new_jacobian_buffer(parts)
                np.concatenate(parts, axis=0, out=J)
        sel = self.controlSelec.value
        if sel is self._every_row:
            return J
        idx = self._sel.rows(sel, J.shape[0])
        return J if idx is None else J[idx]

    def _new_jacobian_buffer(self, parts: list[np.ndarray]) -> np.ndarray:
        fs = self.features
        cols = parts[0].shape[1]
        for f, j in zip(fs, parts):
            if j.ndim != 2 or j.shape[1] != cols:
                raise ArgError(f"{self.name}: the jacobians of its features have different widths: "
                               f"{fs[0].name} {cols} columns, {f.name} {j.shape[1] if j.ndim == 2 else 1}")
        return np.empty((sum(j.shape[0] for j in parts), cols))

    def check_rows(self, t: int) -> None:
        """Raise an ArgError naming the feature whose error and jacobian sizes differ."""
        for f in self.features:
            n_e, n_j = f.error(t).shape[0], f.jacobian(t).shape[0]
            if n_e != n_j:
                raise ArgError(f"{self.name}: feature {f.name} has an error of size {n_e} but a jacobian of "
                               f"{n_j} rows")

    def _compute_task(self, t: int) -> np.ndarray:
        """ė* = −λ·e − ∂e/∂t, from the features' errors (stacked here, not through `error`)."""
        e = self._stacked_error(t, "_sbuf")
        buf = self._tbuf
        if buf.shape != e.shape:
            buf = self._tbuf = np.empty(e.shape)
        np.multiply(e, -self.controlGain.value, out=buf)
        if self._feedforward:
            ed = self.errorTimeDerivative.value
            if ed.shape != e.shape:
                raise ArgError(f"{self.name}: errorTimeDerivative has size {ed.size} but the error has "
                               f"{e.size}")
            buf -= ed
        return buf

    # -- commands ------------------------------------------------------------------------------------------
    @command("add", Arg("feature", EntityArg("feature")), help="Add a feature (its rows after the others).",
             aliases=("addFeature",))
    def add(self, f: Feature) -> None:
        if f in self.features:
            raise ArgError(f"{self.name} already has the feature {f.name}")
        self.features.append(f)
        self._rebuild()

    @command("remove", Arg("feature", EntityArg("feature")), help="Remove a feature.",
             aliases=("removeFeature",))
    def remove(self, f: Feature) -> None:
        if f not in self.features:
            raise ArgError(f"{self.name} has no feature {f.name} (it has: "
                           f"{', '.join(x.name for x in self.features) or 'none'})")
        self.features.remove(f)
        self._rebuild()

    @command("clear", help="Remove every feature.")
    def clear(self) -> None:
        self.features.clear()
        self._rebuild()

    @command("selec", Arg("rows", Text(), rest=True),
             help="Use only these rows of the stacked error: a:b (inclusive), a:, a or flags (union).")
    def selec(self, ranges: list[str]) -> None:
        flags = _union(ranges)
        self.controlSelec.set_value(flags, self.pool.time)

    @command("unselec", Arg("rows", Text(), rest=True, default=()),
             help="Stop using these rows (a:b inclusive, a:, a, flags); no argument: use every row again.")
    def unselec(self, ranges: list[str]) -> None:
        if not ranges:
            self.controlSelec.set_value(self._every_row, self.pool.time)  # (stackable again)
            return
        current = self.controlSelec(self.pool.time)
        self.controlSelec.set_value(current & ~_union(ranges), self.pool.time)

    @command("print", help="Show the task: features, gain, selection and its signals.")
    def _print(self) -> str:
        t = self.pool.time
        lines = [f"{self.name} (Task): {len(self.features)} feature{'s' if len(self.features) != 1 else ''}"]
        for f in self.features:
            lines.append(f"  - {f.name} ({f.class_name})")
        try:
            gain = f"{self.controlGain(t):g}"
        except ArgError as e:
            gain = f"? ({e})"
        lines.append(f"  controlGain = {gain}, controlSelec = {self.controlSelec.value}")
        return "\n".join(lines) + "\n" + self.display()


def _union(ranges: list[str]) -> Flags:
    flags: Flags | None = None
    for r in ranges:
        try:
            f = parse_rows(r)
        except ArgError as e:
            raise ArgError(f"expected rows as a:b, a:, a or flags, got '{r}' ({e})") from None
        flags = f if flags is None else flags | f
    assert flags is not None
    return flags
