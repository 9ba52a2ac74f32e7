"""`StackedRows`: the buffer a stack of tasks hands its tasks, each writing its rows (J, ė*) after the others.

The SOT resets it once per tick; each task asks `take(m, n)` for its m rows of an n-column Jacobian and writes
into the two views it gets (no copy of its own, no list of parts); the solver then works on `J[:top]`,
`e[:top]` (`HierarchySolver.solve_stacked`). The buffer grows (doubling) and keeps its memory from tick to tick.
"""

from __future__ import annotations

import numpy as np


class WidthError(ValueError):
    """A task's Jacobian has another number of columns than the rows written before it (or than nv)."""

    def __init__(self, cols: int, n: int) -> None:
        super().__init__(f"a jacobian of {cols} columns but the stack has {n} degrees of freedom")
        self.cols = cols
        self.n = n


class StackedRows:
    """Levels stacked top first: `J` (capacity x n), `e` (capacity); rows `[0, top)` are written."""

    __slots__ = ("J", "e", "n", "top")

    def __init__(self) -> None:
        self.J = np.empty((0, 0))
        self.e = np.empty(0)
        self.n = 0  # 0: not known yet (the first task that writes rows sets it)
        self.top = 0

    def reset(self, n: int = 0) -> None:
        """Empty the stack; `n` the number of columns when the caller knows it (else the first task's)."""
        self.top = 0
        self.n = n

    def take(self, m: int, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The next m rows: views (m x n, m) to write J and ė* into. Raises WidthError for a wrong n."""
        top = self.top
        end = top + m
        if n != self.n:
            if m == 0:
                return self.J[top:top], self.e[top:top]
            if self.n:
                raise WidthError(n, self.n)
            self.n = n
        J = self.J
        if end > J.shape[0] or J.shape[1] != n:
            rows = max(end, 2 * J.shape[0]) if J.shape[1] == n else end
            new = np.empty((rows, n))
            e = np.empty(rows)
            if top:
                new[:top] = J[:top]
                e[:top] = self.e[:top]
            self.J, self.e, J = new, e, new
        self.top = end
        return J[top:end], self.e[top:end]

    def rows(self) -> tuple[np.ndarray, np.ndarray]:
        """J and ė* as written (views)."""
        return self.J[: self.top], self.e[: self.top]
