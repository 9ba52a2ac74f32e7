"""Selector (sot-core / sot-pattern-generator): an index signal picks which of several inputs goes out.

    sel.reset 2 1                     # 2 values to choose from, 1 group of signals
    sel.create matrixHomo footref 0   # inputs footref0, footref1 and output footref (group 0)
    plug pg.SupportFoot sel.selec     # footref = footref<selec>

`reset nbValues nbSignals` removes every created signal; `create type name [id]` makes group `id` (by default
the first free one): `nbValues` inputs `name0`, `name1`, ... and the output `name`, of the given type.
Every output follows the one input `selec` (an int). Only the selected input is pulled, so the inputs that are
not selected need no source (a foot that is not the support foot may be left unplugged).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..errors import ArgError
from ..graph import Arg, Entity, command, types
from ..graph.commands import Choice, Size, Word
from ..graph.signal import Input, Output

if TYPE_CHECKING:
    from ..graph.pool import Pool

_TYPES = {"vector": types.VECTOR, "matrix": types.MATRIX, "matrixHomo": types.HOMO, "double": types.DOUBLE}


@dataclass
class _Group:
    """One created signal: its output and the inputs it chooses from."""

    type_name: str
    out: Output | None  # set right after the inputs, as its function needs the group
    inputs: list[Input]

    @property
    def names(self) -> list[str]:
        return [*((self.out.name,) if self.out is not None else ()), *(i.name for i in self.inputs)]


class Selector(Entity):
    """out `name` = input `name<selec>`, for each created signal `name` (`reset`, then `create`)."""

    class_name = "Selector"
    doc = "each created output NAME is the input NAME<k> with k = selec (reset nbValues nbSignals; create)"

    def __init__(self, name: str, pool: Pool) -> None:
        super().__init__(name, pool)
        self.selec = self.add_input("selec", types.INT, doc="which input goes out: 0 .. nbValues-1")
        self.nb_values = 0
        self.groups: list[_Group | None] = []

    # -- commands ----------------------------------------------------------------------------------------
    @command("reset", Arg("nbValues", Size(), help="how many inputs each output chooses from"),
             Arg("nbSignals", Size(), help="how many outputs (groups) may be created"),
             help="Remove every created signal and make room for nbSignals groups of nbValues inputs each.")
    def reset(self, nb_values: int, nb_signals: int) -> None:
        for g in self.groups:
            if g is not None:
                self._remove(g)
        self.nb_values = nb_values
        self.groups = [None] * nb_signals

    @command("create", Arg("type", Choice(*_TYPES)), Arg("name", Word()),
             Arg("id", Size(), default=None, help="the group (default: the first free one)"),
             help="Create the inputs NAME0..NAME<nbValues-1> and the output NAME (= the input number selec).")
    def create(self, type_name: str, name: str, sig_id: int | None = None) -> None:
        if not self.groups or self.nb_values == 0:
            raise ArgError(f"{self.name}: no room for signals yet: "
                           f"use '{self.name}.reset nbValues nbSignals' first")
        slot = self._slot(sig_id)
        old = self.groups[slot]
        if "." in name or not name:
            raise ArgError(f"'{name}' is not a valid signal name (no '.' allowed)")
        replaced = set(old.names) if old is not None else set()
        wanted = [name, *(f"{name}{i}" for i in range(self.nb_values))]
        for w in wanted:
            if w in self.signals and w not in replaced:
                raise ArgError(f"{self.name} already has a signal '{w}'; choose another name")
        # every check passed: now change things
        if old is not None:
            self._remove(old)
        stype = _TYPES[type_name]
        inputs = [self.add_input(f"{name}{i}", stype, doc=f"value {i} of {name}")
                  for i in range(self.nb_values)]
        group = _Group(type_name, None, inputs)
        group.out = self.add_output(name, stype, self._selection(group), (self.selec,), doc=f"{name}<selec>")
        self.groups[slot] = group

    @command("typeList", help="The types a created signal may have.")
    def type_list(self) -> str:
        return "types available: " + ", ".join(_TYPES)

    # -- internals ---------------------------------------------------------------------------------------
    def _slot(self, sig_id: int | None) -> int:
        n = len(self.groups)
        if sig_id is not None:
            if sig_id >= n:
                raise ArgError(f"{self.name}: signal id {sig_id} is out of range: reset made room for {n} "
                               f"(ids 0..{n - 1})")
            return sig_id
        for i, g in enumerate(self.groups):
            if g is None:
                return i
        raise ArgError(f"{self.name}: all {n} signal groups are used; give an id to replace one, or reset")

    def _remove(self, g: _Group) -> None:
        for s in g.names:
            if s in self.signals:
                self.remove_signal(s)

    def _selection(self, g: _Group) -> Any:
        """The output's function: read `selec`, then the one input it names (made its dependency)."""
        inputs = g.inputs
        selec = self.selec

        def compute(t: int) -> Any:
            out = g.out
            k = selec(t)
            if not 0 <= k < len(inputs):
                raise ArgError(f"{self.name}.selec is {k}, but {out.name} chooses among {len(inputs)} inputs "
                               f"({inputs[0].name}..{inputs[-1].name})")
            src = inputs[k]
            if len(out.deps) < 2 or out.deps[1] is not src:
                # only the selected input is a dependency: the others need not be plugged, and a change of
                # the selected one (even at the same time) still triggers a recomputation
                out.set_deps((selec, src))  # (the plans of the outputs that read it are made again)
            return src(t)

        return compute

    def display(self) -> str:
        lines = [super().display(), f"  {self.nb_values} values, {len(self.groups)} groups"]
        for i, g in enumerate(self.groups):
            lines.append(f"  group {i}: " + ("(free)" if g is None else f"{g.type_name} {g.out.name}"))
        return "\n".join(lines)
