"""`StackedRows`: the buffer a stack of tasks hands its tasks, each adding its rows (J, ė*) after the others.

A task gives its level in one call, `add_level(jparts, eparts, scale, offset, mask)`: its rows as parts
(references to its features' values, no copy) and its law, ė* = scale·e + offset on those rows, the Jacobian
columns where `mask` is 0 zeroed (the joints the task may not move). `assemble()` then copies every part once into one
buffer (one concatenation for all the Jacobians, one for all the errors, one product when every level has the
same scale) and the solver works there (`HierarchySolver.solve_stacked`). The buffer keeps its memory from tick
to tick; `reset()` starts the next tick.

A level may also carry bounds, lo ≤ J q̇ ≤ hi on its rows (`add_level(..., bounds=(lo, hi))`, each of the level's
size, ±inf where a row is unbounded): the interface an inequality (HQP) solver reads. The strict-priority solver
of eq. 8-9 solves equalities only and never looks at them; `assemble_bounds()` gives them stacked like the rows
(or None when no level has any), and `bounded_levels()` which levels have some.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


class WidthError(ValueError):
    """A level's Jacobian has another number of columns than the rows before it (or than nv)."""

    def __init__(self, level: int, cols: int, n: int) -> None:
        super().__init__(f"a jacobian of {cols} columns but the stack has {n} degrees of freedom")
        self.level = level
        self.cols = cols
        self.n = n


class RowsError(ValueError):
    """A level's jacobians have more or fewer rows than its errors."""

    def __init__(self, level: int) -> None:
        super().__init__("its jacobian and its error have different numbers of rows")
        self.level = level


def apply_laws(jb: np.ndarray, eb: np.ndarray, levels: Sequence[tuple[int, float, np.ndarray | None,
               np.ndarray | None]], scales: Sequence[float], plain: bool) -> None:
    """Each level's law on the rows stacked in (jb, eb), top first: ė* = scale·e + offset on its `m` rows, its
    Jacobian's columns multiplied by its mask (levels: (m, scale, offset, mask)); one product when every level has
    the same scale. The one place of it for `StackedRows.assemble` and the compiled stack (control/stack_program.py),
    so both give the solver the same bits. Raises ValueError for an offset of a wrong size (the level in args[1])."""
    s0 = scales[0]
    uniform = scales.count(s0) == len(scales)
    if uniform and s0 != 1.0:
        if s0 == 0.0:
            eb[:] = 0.0  # (constraints only: J q̇ = 0 whatever the error holds)
        else:
            eb *= s0
    if uniform and plain:
        return
    r0 = 0
    for k, (m, scale, offset, mask) in enumerate(levels):
        r1 = r0 + m
        if m:
            if not uniform and scale != 1.0:
                seg = eb[r0:r1]
                if scale == 0.0:
                    seg[:] = 0.0
                else:
                    seg *= scale
            if offset is not None:
                if offset.shape != (m,):
                    raise ValueError(f"a law offset of size {offset.size} for {m} rows", k)
                seg = eb[r0:r1]
                seg += offset
            if mask is not None:
                seg = jb[r0:r1]
                seg *= mask
        r0 = r1


class StackedRows:
    """Levels stacked top first: given by `add_level`, copied by `assemble`."""

    __slots__ = ("J", "e", "n", "jparts", "eparts", "levels", "_scales", "_counts", "_total", "_plain", "_bounds",
                 "_lo", "_hi")

    def __init__(self) -> None:
        self.J = np.empty((0, 0))
        self.e = np.empty(0)
        self.n = 0  # 0: not known yet (the first part with rows sets it)
        self.jparts: list[np.ndarray] = []
        self.eparts: list[np.ndarray] = []
        self.levels: list[tuple[int, float, np.ndarray | None, np.ndarray | None]] = []
        self._scales: list[float] = []
        self._counts: list[int] = []
        self._total = 0
        self._plain = True  # no level with an offset or a mask
        self._bounds: list[tuple[np.ndarray, np.ndarray] | None] = []  # per level; empty: no level has any
        self._lo = np.empty(0)
        self._hi = np.empty(0)

    def reset(self, n: int = 0) -> None:
        """Empty the stack; `n` the number of columns when the caller knows it (else the first part's)."""
        self.n = n
        self.jparts.clear()
        self.eparts.clear()
        self.levels.clear()
        self._scales.clear()
        self._counts.clear()
        self._total = 0
        self._plain = True
        if self._bounds:
            self._bounds.clear()

    def add_level(self, jparts: Sequence[np.ndarray], eparts: Sequence[np.ndarray], scale: float,
                  offset: np.ndarray | None = None, mask: np.ndarray | None = None,
                  bounds: tuple[np.ndarray, np.ndarray] | None = None) -> int:
        """One level: its rows as parts (the jacobians J_k, m_k x n, and the errors e_k, kept by reference until
        `assemble`), its law ė* = scale·e + offset, its Jacobian's columns multiplied by `mask` (None: all
        kept), and optionally `bounds` (lo, hi): lo ≤ J q̇ ≤ hi on its rows, for an inequality solver. Returns
        its number of rows (the errors' sizes; the jacobians must have as many rows)."""
        m = 0
        for e in eparts:
            m += e.shape[0]
        if bounds is not None or self._bounds:
            if not self._bounds:
                self._bounds.extend([None] * len(self.levels))
            if bounds is not None:
                lo, hi = bounds
                if np.shape(lo) != (m,) or np.shape(hi) != (m,):
                    raise ValueError(f"bounds of sizes {np.size(lo)} and {np.size(hi)} for a level of {m} rows",
                                     len(self.levels))
            self._bounds.append(bounds)
        self.jparts.extend(jparts)
        self.eparts.extend(eparts)
        self.levels.append((m, scale, offset, mask))
        self._scales.append(scale)
        self._counts.append(m)
        self._total += m
        if offset is not None or mask is not None:
            self._plain = False
        return m

    def set_constraint(self) -> None:
        """The last level asks J q̇ = 0 (a constraint of the stack): its law becomes scale 0, no offset."""
        m, _, _, mask = self.levels[-1]
        self.levels[-1] = (m, 0.0, None, mask)
        self._scales[-1] = 0.0

    def row_counts(self) -> tuple[int, ...]:
        return tuple(self._counts)

    def bounded_levels(self) -> tuple[int, ...]:
        """The indices of the levels given bounds (empty: an equality-only stack, the usual case)."""
        return tuple(i for i, b in enumerate(self._bounds) if b is not None)

    def assemble_bounds(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(lo, hi) stacked like the rows of `assemble` (−inf, +inf on the rows of a level without bounds), or
        None when no level has any. Views of buffers kept from tick to tick."""
        if not self._bounds:
            return None
        total = self._total
        if self._lo.shape[0] < total:
            self._lo = np.empty(total)
            self._hi = np.empty(total)
        lo, hi = self._lo[:total], self._hi[:total]
        r0 = 0
        for m, b in zip(self._counts, self._bounds):
            if b is None:
                lo[r0 : r0 + m] = -np.inf
                hi[r0 : r0 + m] = np.inf
            else:
                lo[r0 : r0 + m] = b[0]
                hi[r0 : r0 + m] = b[1]
            r0 += m
        return lo, hi

    def assemble(self) -> tuple[np.ndarray, np.ndarray]:
        """Copy the parts into one buffer and apply each level's law: (J, ė*), views of the buffer. Raises
        WidthError naming the first level whose Jacobian does not fit, ValueError for an offset of a wrong
        size (with the level's index in `args[1]`)."""
        jparts = self.jparts
        total = self._total
        if not total:
            return np.empty((0, self.n)), np.empty(0)
        n = self.n or (jparts[0].shape[1] if jparts[0].ndim == 2 else 0)
        J = self.J
        if J.shape[0] < total or J.shape[1] != n:
            J = self.J = np.empty((max(total, 2 * J.shape[0]) if J.shape[1] == n else total, n))
            self.e = np.empty(J.shape[0])
        jb = J[:total]
        eb = self.e[:total]
        try:
            np.concatenate(jparts, out=jb)
        except ValueError:
            jparts = [J for J in jparts if J.shape[0]]  # (a part without rows may have no width either)
            try:
                np.concatenate(jparts, out=jb)
            except ValueError:
                self._width_error(n)
                raise
        np.concatenate(self.eparts, out=eb)
        apply_laws(jb, eb, self.levels, self._scales, self._plain)
        self.n = n
        return jb, eb

    def _width_error(self, n: int) -> None:
        """Raise the WidthError naming the first level with a part of another width than n (or RowsError for
        jacobians that have more or fewer rows than their errors)."""
        parts = iter(self.jparts)
        for k, (m, *_rest) in enumerate(self.levels):
            rows = 0
            while rows < m:
                J = next(parts, None)
                if J is None:
                    raise RowsError(k)
                cols = J.shape[1] if J.ndim == 2 else 1
                if J.shape[0] and cols != n:
                    raise WidthError(k, cols, n)
                rows += J.shape[0]
            if rows != m:
                raise RowsError(k)
