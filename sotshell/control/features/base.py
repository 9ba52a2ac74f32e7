"""The common base of the features (paper eq. 5-7): s, its desired value s*, and the Jacobian L·M·Jq.

A feature gives `error` e = selected rows of (s − s*), `jacobian` J = ∂e/∂q (same rows; columns are the
tangent velocity of `Dynamic`, see sotshell/robots/dynamic.py), `dim` (the number of selected rows) and
`errordot` = ∂e/∂t, the part of ė that does not come from q̇ (a moving reference: for most features
−ṡ*, read from the `errordotIN` input of the desired feature; zero when nothing is given). `Task` uses it
as a feed-forward term.

The desired value s* is another feature of the same class given by the `sdes` input
(`set featureCom.sdes featureComDes`); without one, s* = 0 (for poses: the world frame). When `sdes` changes
the outputs' dependencies are rebuilt, so a change of any signal of the desired feature triggers a
recomputation. `selec` (flags, default all) picks rows: flag i is row i of the full feature.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ...errors import ArgError
from ...graph import Entity, types
from ...graph.signal import Input, Signal
from ...language.literals import Flags

from ..row_kernel import RowKernel, Stale, inputs_of, keeps_methods

if TYPE_CHECKING:
    from ...graph.pool import Pool

#: The "not given" value of optional vector inputs (an empty vector means zero / absent).
EMPTY = np.zeros(0)
EMPTY.flags.writeable = False

_ZEROS: dict[int, np.ndarray] = {}


def zeros(n: int) -> np.ndarray:
    """A read-only zero vector of size n, made once per size (the feed-forward or task vector of nothing)."""
    z = _ZEROS.get(n)
    if z is None:
        z = _ZEROS[n] = np.zeros(n)
        z.flags.writeable = False
    return z


class Feature(Entity):
    """Base of every feature. A subclass declares its inputs, then calls `declare_outputs(...)`, and
    implements `full_error(t, des)` and `full_jacobian(t, des)` (all rows, before `selec`; `des` is the
    desired feature or None); it may override `desired_signals`, `reference_signals`, `has_feedforward` and
    set `jacobian_uses_error`. These are the hooks of a feature; everything else here is the machinery."""

    kind = "feature"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.sdes = self.add_input("sdes", types.ENTITY, validator=self._check_sdes,
                                   doc=f"the desired feature (a {self.class_name}); none: s* = 0")
        self.sdes.on_change = self._sdes_changed
        self._des: Feature | None = None
        self._every_row = Flags.all()  # the default selection (compared by identity: no index work per tick)
        self.selec = self.add_input("selec", types.FLAGS, default=self._every_row,
                                    doc="which rows are used (flag i = row i; default all)")
        self.errordotIN = self.add_input("errordotIN", types.VECTOR, default=EMPTY,
                                         doc="∂s/∂t not due to q (on a desired feature: ṡ*); default 0")
        self.errordotIN.on_change = self._feedforward_changed
        self._sel = RowSelection()
        self._ebuf = np.zeros(0)
        self._jbuf = np.zeros((0, 0))
        self._full_n = 0

    # -- the hooks of a feature class --------------------------------------------------------------------
    def declare_outputs(self, error_deps: Sequence[Signal], jacobian_deps: Sequence[Signal]) -> None:
        """Declare `error`, `jacobian`, `dim`, `errordot` with the feature's own dependencies: the signals
        `full_error` and `full_jacobian` read (called once, at the end of the subclass's `__init__`)."""
        self._error_deps = tuple(error_deps)
        self._jacobian_deps = tuple(jacobian_deps)
        self.error = self.add_output("error", types.VECTOR, self._compute_error, (),
                                     doc="e = selected rows of (s − s*)")
        self.jacobian = self.add_output("jacobian", types.MATRIX, self._compute_jacobian, (),
                                        doc="J = ∂e/∂q (selected rows x nv)")
        self.dim = self.add_output("dim", types.INT, self._compute_dim, (), doc="number of selected rows")
        self.errordot = self.add_output("errordot", types.VECTOR, self._compute_errordot, (),
                                        doc="∂e/∂t (feed-forward of a moving reference; default 0)")
        self._rebuild_deps()

    def full_error(self, t: int, des: Feature | None) -> np.ndarray:
        """e = s − s* over every row (before `selec`), when `error` is computed; the dependencies declared
        by `declare_outputs` (and `desired_signals` of `des`) are pulled already: read their `.value`."""
        raise NotImplementedError(f"{type(self).__name__} does not define full_error")

    def full_jacobian(self, t: int, des: Feature | None) -> np.ndarray:
        """J = ∂e/∂q over every row (before `selec`), when `jacobian` is computed (after `error` when
        `jacobian_uses_error`)."""
        raise NotImplementedError(f"{type(self).__name__} does not define full_jacobian")

    _outputs = declare_outputs  # (the earlier name, for plugins written against it)

    def desired_signals(self, des: Feature) -> tuple[Signal, ...]:
        """The signals of the desired feature that s* is computed from."""
        return ()

    def reference_signals(self) -> tuple[Signal, ...]:
        """The signals s* is computed from when there is no desired feature."""
        return ()

    #: Whether `full_jacobian` reads what `full_error` computed (poses: the rotation between current and
    #: desired): the jacobian then depends on the error output, which is computed first.
    jacobian_uses_error = False

    def row_kernel(self, n: int) -> RowKernel | None:
        """This feature's rows, for its configuration now, as a kernel a compiled stack of n columns calls
        (control/row_kernel.py); None (here): the stack reads its `error` and `jacobian` outputs instead."""
        return None

    def _copies_full_rows(self, cls: type) -> bool:
        """Whether this feature's rows can be `FullRows` of a compiled stack: cls's own outputs and hooks (a subclass
        that overrides one computes something else), whatever rows `selec` chooses (`FullRows.of` takes them)."""
        return keeps_methods(self, cls, "_compute_error", "_compute_jacobian", "full_error", "full_jacobian")

    def kernel_inputs(self) -> tuple[Signal, ...]:
        """What the `error` and `jacobian` outputs read, the feature's own outputs left out: what a compiled stack
        depends on for this feature (it computes the rows from them, or pulls the outputs)."""
        return self.inputs_of(self.error, self.jacobian)

    def inputs_of(self, *outputs: Signal) -> tuple[Signal, ...]:
        """What these outputs of the feature read, its own outputs replaced by what they read in turn."""
        return inputs_of(self, *outputs)

    # -- sdes ----------------------------------------------------------------------------------------------
    def _check_sdes(self, value: Any) -> Any:
        if value is self:
            raise ArgError(f"{self.name}.sdes cannot be the feature itself")
        if not isinstance(value, Feature):
            raise ArgError(f"{self.name}.sdes must be a feature, got '{value.name}' ({value.class_name})")
        if not isinstance(value, type(self)) and not isinstance(self, type(value)):
            raise ArgError(f"{self.name}.sdes must be a {self.class_name}, got '{value.name}' "
                           f"({value.class_name})")
        des, seen = value, set()
        while des is not None and id(des) not in seen:  # a loop of desired features has no s*
            if des is self:
                raise ArgError(f"{self.name}.sdes cannot be '{value.name}': its desired feature leads back to "
                               f"{self.name} (a loop of desired features)")
            seen.add(id(des))
            des = des._des
        return value

    def desired(self) -> Feature | None:
        """The desired feature, or None (s* = 0)."""
        return self._des

    def _sdes_changed(self, _sig: Input) -> None:
        if self.sdes.source is not None:  # an ENTITY signal plugged: take its value once
            self.sdes.value = self.sdes.source(self.pool.time)
        if self._des is not None:
            self._des.unsubscribe(self._desired_changed)
        self._des = self.sdes.value if self.sdes.is_set else None
        if self._des is not None:
            self._des.subscribe(self._desired_changed)
        self._rebuild_deps()
        self._feedforward_changed()

    def has_feedforward(self) -> bool:
        """Whether ∂e/∂t may be non-zero (an errordotIN given here or on the desired feature)."""
        des = self._des
        return _given(self.errordotIN) or (des is not None and _given(des.errordotIN))

    def _feedforward_changed(self, _sig: Input | None = None) -> None:
        """errordotIN (here or on the desired feature) changed: the subscribers (the tasks holding this
        feature, the features using it as sdes) make their dependencies again."""
        self.notify_changed()

    def _desired_changed(self, des: Entity) -> None:
        if des is self._des:
            self._feedforward_changed()

    def rebuild(self) -> None:  # (Entity's hook: after a rolled-back command)
        self._rebuild_deps()

    def _rebuild_deps(self) -> None:
        des = self._des
        dsig = self.desired_signals(des) if des is not None else self.reference_signals()
        base = (self.selec,)
        self.error.set_deps(self._error_deps + dsig + base)
        if self.jacobian_uses_error:  # the error depends on selec already
            self.jacobian.set_deps((self.error,) + self._jacobian_deps)
        else:
            self.jacobian.set_deps(self._jacobian_deps + base)
        self.dim.set_deps((self.error,))
        ed = (self.errordotIN,) + ((des.errordotIN,) if des is not None else ())
        self.errordot.set_deps(ed + (self.error,))
        for s in (self.error, self.jacobian, self.dim, self.errordot):
            s.invalidate()

    def graph_links(self) -> list[tuple[Entity, str]]:
        des = self.desired()
        return [(des, "sdes")] if des is not None and des.name in self.pool.entities else []

    # -- selection -----------------------------------------------------------------------------------------
    def _rows(self, t: int, n: int) -> slice | np.ndarray | None:
        """The selected rows among n (see `row_selector`)."""
        return self._sel.rows(self.selec.value, n)  # selec: pulled with the dependencies of every output

    # -- outputs -------------------------------------------------------------------------------------------
    def _compute_error(self, t: int) -> np.ndarray:
        full = self.full_error(t, self._des)
        self._full_n = full.shape[0]
        if self.selec.value is self._every_row:
            return full
        idx = self._rows(t, self._full_n)
        if idx is None:
            return full
        if type(idx) is slice:
            return full[idx]
        buf = self._ebuf
        if buf.shape[0] != len(idx):
            buf = self._ebuf = np.empty(len(idx))
        return np.take(full, idx, out=buf)

    def _compute_jacobian(self, t: int) -> np.ndarray:
        full = self.full_jacobian(t, self._des)
        if self.selec.value is self._every_row:
            return full
        idx = self._rows(t, full.shape[0])
        if idx is None:
            return full
        if type(idx) is slice:
            return full[idx]
        buf = self._jbuf
        if buf.shape != (len(idx), full.shape[1]):
            buf = self._jbuf = np.empty((len(idx), full.shape[1]))
        return np.take(full, idx, axis=0, out=buf)

    def _compute_dim(self, t: int) -> int:
        return int(self.error(t).shape[0])

    def _compute_errordot(self, t: int) -> np.ndarray:
        return self.errordot_rows(t, self.error(t).shape[0], self._full_n)

    def errordot_rows(self, t: int, n: int, full_n: int) -> np.ndarray:
        """∂e/∂t on the n selected rows of the feature's full_n (zeros when no errordotIN is given): the
        `errordot` output, for a reader that knows the sizes without the error (a compiled stack's kernel)."""
        own = self.errordotIN(t)
        des = self._des
        ref = des.errordotIN(t) if des is not None else EMPTY
        if own.size == 0 and ref.size == 0:
            return zeros(n)
        ed = np.zeros(full_n)
        for v, sign, who in ((own, 1.0, self), (ref, -1.0, des)):
            if v.size == 0:
                continue
            if v.shape != (full_n,):
                raise ArgError(f"{who.name}.errordotIN has size {v.size} but the feature {self.name} has "
                               f"{full_n} rows")
            ed += sign * v
        idx = self._rows(t, full_n)
        return ed if idx is None else ed[idx]

    def display(self) -> str:
        des = self.desired()
        return super().display() + f"\n  desired: {des.name if des is not None else 'none (s* = 0)'}"


def _given(sig: Input) -> bool:
    """An optional vector input with a source or a non-empty constant."""
    return sig.source is not None or (sig.value is not None and np.size(sig.value) > 0)


def row_selector(flags: Flags, n: int) -> slice | np.ndarray | None:
    """Rows of `flags` among n: None when all are selected, a slice when they are one block, else indices."""
    idx = flags.indices(n)
    if len(idx) == n:
        return None
    if len(idx) == 0:
        return slice(0, 0)
    if idx[-1] - idx[0] + 1 == len(idx):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


class RowSelection:
    """`row_selector` of the last flags and size, kept until either changes (flags compared by identity:
    `Flags.__eq__` is slow, and a new value is a new object), so a tick costs no index computation."""

    __slots__ = ("_flags", "_n", "_idx")

    def __init__(self) -> None:
        self._flags: Flags | None = None
        self._n = -1
        self._idx: slice | np.ndarray | None = None

    def rows(self, flags: Flags, n: int) -> slice | np.ndarray | None:
        if flags is not self._flags or n != self._n:
            self._idx = row_selector(flags, n)
            self._flags, self._n = flags, n
        return self._idx


class FullRows(RowKernel):
    """A feature's rows in a compiled stack: its `full_error` and `full_jacobian` (the hooks its outputs call), the
    rows of its `selec` (every row, the default; a block; other rows) copied into the stack's rows, as its task's
    level copies its outputs (FeatureGeneric, FeaturePosture: a CoM's x and y, some joints of a posture); ∂e/∂t by
    `errordot_rows`. Stale when the selection, the desired feature or a size changed."""

    __slots__ = ("des", "flags", "full", "idx")

    def __init__(self, f: Feature, rows: int, full: int | None = None, errordot_of: type = Feature) -> None:
        """`rows` of the feature's `full` (default: rows, every row selected), those its selec chooses now; ∂e/∂t
        computed here when the feature computes it as `errordot_of` does."""
        full = rows if full is None else full
        super().__init__(f, rows)
        self.flags = f.selec.value
        self.full = full
        self.idx = f._rows(f.pool.time, full) if self.flags is not f._every_row else None
        self.errordot_from(full, errordot_of)
        self.des = f._des

    @classmethod
    def of(cls, f: Feature, full: int, *args: Any) -> FullRows | None:
        """The kernel of the rows f's selec chooses among `full` now; None when it chooses none."""
        idx = f._rows(f.pool.time, full) if f.selec.value is not f._every_row else None
        rows = full if idx is None else len(range(full)[idx]) if type(idx) is slice else len(idx)
        return cls(f, rows, full, *args) if rows else None

    def holds(self) -> bool:
        """Whether the configuration the kernel was made for still holds (a subclass adds its own)."""
        f: Feature = self.feature  # type: ignore[assignment]
        return f.selec.value is self.flags and f._des is self.des

    def write(self, t: int) -> None:
        if not self.holds():
            raise Stale
        f: Feature = self.feature  # type: ignore[assignment]
        e = f.full_error(t, self.des)  # (raises for an input of a wrong size: the general path says it)
        J = f.full_jacobian(t, self.des)
        idx = self.idx
        if idx is None:
            if e.shape != self.e.shape or J.shape != self.J.shape:
                raise Stale
            self.e[...] = e
            self.J[...] = J
            return
        if e.shape != (self.full,) or J.shape != (self.full, self.J.shape[1]):
            raise Stale
        if type(idx) is slice:
            self.e[...] = e[idx]
            self.J[...] = J[idx]
        else:
            np.take(e, idx, out=self.e)
            np.take(J, idx, axis=0, out=self.J)
