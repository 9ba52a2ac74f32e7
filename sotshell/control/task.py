"""`Task`: features stacked into one task (paper eq. 3-4 and 10), and the one place its control law lives.

    new Task taskCom
    taskCom.add featureCom
    set taskCom.controlGain 1.0

error e = (e_1; e_2; ...) (the features' errors, eq. 10), jacobian J = (J_1; J_2; ...), errorTimeDerivative
∂e/∂t = (the features' `errordot`), and the desired task velocity `task` ė* = −λ·e − ∂e/∂t (eq. 3; the second
term feeds a moving reference forward, zero unless a feature's `errordot` says otherwise). `controlSelec`
(flags, default all; commands `selec`/`unselec`) selects JOINTS, as sot-core does: the stack zeroes the
columns of the other joints before inverting, so the task acts only through the joints it names (selecting
rows is the feature's `selec`). `damping`, when positive, replaces the SOT's damping for this task.

The law: `law(t)` gives ė* = scale·e + offset (here −λ and −∂e/∂t); `apply_law` makes the `task` output with
it, and `write_rows(rows, t)` gives the task's rows to the buffer a stack hands it (its features' jacobians and
errors, the level closed with that law and the mask of its joints). So a subclass (TaskPD, TaskConti, a force
task, a plugin's task) changes the law in one place: override `law` (and `law_signals`, the signals it
reads), or `write_rows` and `stack_signals` altogether.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import EntityArg, Text
from ..graph.signal import Output, Signal
from ..language.literals import Flags, parse_flags
from .stacked import StackedRows
from ..graph.checks import MAX_DAMPING, MAX_GAIN, in_range
from .features.base import Feature, zeros

if TYPE_CHECKING:
    from ..graph.pool import Pool


def parse_rows(text: str) -> Flags:
    """`a:b` (a..b, inclusive), `a:` (a and after), `:` (every one), `a` (one), or a flags literal (`000111`)."""
    t = text.strip()
    if t == ":":
        return Flags.all()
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
        self.controlGain = self.add_input("controlGain", types.DOUBLE, default=1.0,
                                          doc="λ (default 1; negative: the task tracks its error as a "
                                              "velocity, e.g. an admittance's)",
                                          validator=in_range(-MAX_GAIN, MAX_GAIN, "a gain"))
        self._every_joint = Flags.all()  # the default selection (compared by identity: no work per tick)
        self.controlSelec = self.add_input("controlSelec", types.FLAGS, default=self._every_joint,
                                           doc="joints (columns of the jacobian) the task may move "
                                               "(default all)")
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
        self._feedforward = False
        self._pairs: tuple[tuple[Output, Output], ...] = ()
        self._outputs_mode = True  # `_from_outputs()`, as of the last `stack_signals`
        self._offbuf = np.zeros(0)
        self._mask_key: tuple[object, int] = (None, -1)
        self._mask: np.ndarray | None = None
        self._rebuild()

    # -- structure -----------------------------------------------------------------------------------------
    def rebuild(self) -> None:  # (Entity's hook: after a rolled-back command)
        self._rebuild()

    def _rebuild(self) -> None:
        fs = self.features
        errors = [f.error for f in fs]
        self._pairs = tuple((f.jacobian, f.error) for f in fs)
        self.error.set_deps(errors)
        self.jacobian.set_deps([f.jacobian for f in fs])
        self.errorTimeDerivative.set_deps([f.errordot for f in fs])
        # The feed-forward term is pulled only when a feature has one.
        self._feedforward = any(f.has_feedforward() for f in fs)
        self.task.set_deps(errors + list(self.law_signals()))
        self._outputs_mode = self._from_outputs()
        self.notify_changed()

    def _feature_changed(self, f: Entity) -> None:
        """A feature's feed-forward inputs changed (the feature notifies its subscribers)."""
        if f in self.features:
            self._rebuild()

    def output_set(self, sig: Output) -> None:
        self._outputs_mode = self._from_outputs()
        self.notify_changed()  # a constant jacobian or task: the stacks read the outputs from now on

    def forget(self, other: Entity) -> None:
        """A destroyed feature leaves the task."""
        super().forget(other)
        if other in self.features:
            self.features.remove(other)
            self._rebuild()

    def graph_links(self) -> list[tuple[Entity, str]]:
        return [(f, "feature") for f in self.features if f.name in self.pool.entities]

    # -- the control law: the one place it is written -----------------------------------------------------
    def law_signals(self) -> Sequence[Signal]:
        """The signals `law` reads besides the error (dependencies of `task` and of a stack's control)."""
        return (self.controlGain, self.errorTimeDerivative) if self._feedforward else (self.controlGain,)

    def law(self, t: int) -> tuple[float, np.ndarray | None]:
        """The control law, ė* = scale·e + offset: (scale, offset or None) at time t, here (−λ, −∂e/∂t). The
        signals of `law_signals` are pulled already: read their `.value`. A subclass with another law
        (TaskPD, TaskConti, a force task) overrides this; the stack and the `task` output both use it."""
        if not self._feedforward:
            return -self.controlGain.value, None
        ed = self.errorTimeDerivative.value
        off = self._offbuf
        if off.shape != ed.shape:
            off = self._offbuf = np.empty(ed.shape)
        return -self.controlGain.value, np.negative(ed, out=off)

    def apply_law(self, e: np.ndarray, out: np.ndarray, t: int) -> None:
        """ė* = `law`(t) applied to the stacked error e, written into out (of e's shape; it may be e itself)."""
        scale, offset = self.law(t)
        np.multiply(e, scale, out=out)
        if offset is not None:
            if offset.shape != e.shape:
                raise ArgError(f"{self.name}: the law's feed-forward term (errorTimeDerivative, errorDot) has size "
                               f"{offset.size} but the error has {e.size}")
            out += offset

    def _from_outputs(self) -> bool:
        """Whether a stack reads this task's `jacobian` and `task` outputs (one of them set to a constant, or
        no feature) rather than its features directly (kept in `_outputs_mode` by `_rebuild`/`output_set`)."""
        return not self._pairs or self.jacobian.is_constant or self.task.is_constant

    def stack_signals(self) -> list[Signal]:
        """The signals `write_rows` reads: what a stack's control depends on for this task."""
        self._outputs_mode = self._from_outputs()
        if self._outputs_mode:
            return [self.jacobian, self.task, self.controlSelec]
        sigs: list[Signal] = [j for j, _ in self._pairs] + [e for _, e in self._pairs]
        return sigs + list(self.law_signals()) + [self.controlSelec]

    def write_rows(self, rows: StackedRows, t: int) -> int:
        """Give this task's level to the stack's buffer (`StackedRows.add_level`): its features' jacobians and
        errors as parts (no copy here), its `law`, and the mask of the joints of `controlSelec`; the signals of
        `stack_signals` are pulled. Returns the row count."""
        if self._outputs_mode:
            Jt = self.jacobian.value
            et = self.task.value
            if Jt.shape[0] != et.shape[0]:
                raise ArgError(f"{self.name}: task vector of size {et.shape[0]} but a jacobian of {Jt.shape[0]} "
                               f"rows")
            js: Sequence[np.ndarray] = (Jt,)
            es: Sequence[np.ndarray] = (et,)
            scale, offset = 1.0, None
        else:
            pairs = self._pairs
            if len(pairs) == 1:
                js = (pairs[0][0].value,)
                es = (pairs[0][1].value,)
            else:
                js = [j.value for j, _ in pairs]
                es = [e.value for _, e in pairs]
            scale, offset = self.law(t)
        if self.controlSelec.value is self._every_joint:
            return rows.add_level(js, es, scale, offset)
        n = rows.n or next((_cols(j) for j in js if j.shape[0]), 0)
        return rows.add_level(js, es, scale, offset, self._joint_mask(n) if n else None)

    def _joint_mask(self, n: int) -> np.ndarray | None:
        """1 for the joints of `controlSelec`, 0 for the others (None: every joint), kept per flags and n."""
        sel = self.controlSelec.value
        if sel is self._every_joint:
            return None
        if self._mask_key[0] is not sel or self._mask_key[1] != n:
            mask = np.zeros(n)
            mask[sel.indices(n)] = 1.0
            self._mask = None if mask.all() else mask
            self._mask_key = (sel, n)
        return self._mask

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

    def _compute_error(self, t: int) -> np.ndarray:
        return self._stack_vectors([f.error.value for f in self.features], "_ebuf")

    def _compute_errordot(self, t: int) -> np.ndarray:
        return self._stack_vectors([f.errordot.value for f in self.features], "_dbuf")

    def _compute_jacobian(self, t: int) -> np.ndarray:
        fs = self.features
        if len(fs) == 1:
            return fs[0].jacobian.value
        if not fs:
            return np.zeros((0, 0))
        parts = [f.jacobian.value for f in fs]
        try:
            return np.concatenate(parts, axis=0, out=self._jbuf)
        except ValueError:  # sizes changed: check the widths, then a new buffer
            J = self._jbuf = self._new_jacobian_buffer(parts)
            return np.concatenate(parts, axis=0, out=J)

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
        """ė* = `apply_law` of the features' errors (stacked here, not through `error`)."""
        fs = self.features
        e = fs[0].error.value if len(fs) == 1 else self._stack_vectors([f.error.value for f in fs], "_ebuf")
        buf = self._tbuf
        if buf.shape != e.shape:
            buf = self._tbuf = np.empty(e.shape)
        self.apply_law(e, buf, t)
        return buf

    # -- commands ------------------------------------------------------------------------------------------
    @command("add", Arg("feature", EntityArg("feature")), help="Add a feature (its rows after the others).",
             aliases=("addFeature",))
    def add(self, f: Feature) -> None:
        if f in self.features:
            raise ArgError(f"{self.name} already has the feature {f.name}")
        self.features.append(f)
        f.subscribe(self._feature_changed)
        self._rebuild()

    @command("remove", Arg("feature", EntityArg("feature")), help="Remove a feature.",
             aliases=("removeFeature",))
    def remove(self, f: Feature) -> None:
        if f not in self.features:
            raise ArgError(f"{self.name} has no feature {f.name} (it has: "
                           f"{', '.join(x.name for x in self.features) or 'none'})")
        self.features.remove(f)
        f.unsubscribe(self._feature_changed)
        self._rebuild()

    @command("clear", help="Remove every feature.")
    def clear(self) -> None:
        for f in self.features:
            f.unsubscribe(self._feature_changed)
        self.features.clear()
        self._rebuild()

    @command("selec", Arg("joints", Text(), rest=True),
             help="Let the task move these joints too (columns of its jacobian): a:b (inclusive), a:, :, a "
                  "or flags (union with the joints already selected).")
    def selec(self, ranges: list[str]) -> None:
        current = self.controlSelec(self.pool.time)
        self.controlSelec.set_value(current | _union(ranges), self.pool.time)

    @command("unselec", Arg("joints", Text(), rest=True, default=()),
             help="Stop the task moving these joints (a:b inclusive, a:, : for every one, a, flags); no "
                  "argument: every joint selected again.")
    def unselec(self, ranges: list[str]) -> None:
        if not ranges:
            self.controlSelec.set_value(self._every_joint, self.pool.time)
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


def _cols(J: np.ndarray) -> int:
    """The number of columns of a jacobian (a task's rows must be a matrix)."""
    if J.ndim != 2:
        raise ArgError(f"expected a jacobian (a matrix), got an array of shape {J.shape}")
    return int(J.shape[1])


def _union(ranges: list[str]) -> Flags:
    flags: Flags | None = None
    for r in ranges:
        try:
            f = parse_rows(r)
        except ArgError as e:
            raise ArgError(f"expected joints as a:b, a:, :, a or flags, got '{r}' ({e})") from None
        flags = f if flags is None else flags | f
    assert flags is not None
    return flags
