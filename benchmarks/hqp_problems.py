"""Random hierarchies of equalities and bounds, the level-by-level reference, and DAQP's hierarchical mode.

`random_hierarchy(seed)`: 5 levels on 40 variables (by default), every level a mix of equalities and one- or
two-sided bounds; the top level is feasible (its bounds hold at a random point), the levels below conflict
with it and with each other (more rows than the freedom left), so that bounds are active and slacks non-zero.

`reference(levels)`: the lexicographic optimum solved level by level with a general QP (DAQP's plain QP, in
the variables (x, w) of a level: min |w|^2 under the level's rows softened by w and the optimum of every
level above as hard constraints). It gives the optimal slack of every level: what `HQPSolver` must match.

`daqp_hierarchical(levels)`: the same problem in one call of DAQP's hierarchical mode (`break_points`: the row
where each level ends; `sense` 8, soft, for every row), as a peer to time.
"""

from __future__ import annotations

import numpy as np

INF = 1e30  # DAQP's infinity

Level = tuple[np.ndarray, np.ndarray, np.ndarray]


def random_hierarchy(seed: int, n: int = 40, p: int = 5) -> list[Level]:
    """A random strict hierarchy of p levels of bounded rows on n variables (see the module's text)."""
    rng = np.random.default_rng(seed)
    xf = rng.normal(size=n)
    levels: list[Level] = []
    sizes = rng.integers(10, 22, size=p)
    for k in range(p):
        m = int(sizes[k])
        J = rng.normal(size=(m, n))
        if k == 0:  # feasible: bounds around a random point, some tight
            v = J @ xf
            lo = v - rng.uniform(0.0, 1.0, m)
            hi = v + rng.uniform(0.0, 1.0, m)
            kind = rng.integers(0, 4, m)  # 0 both, 1 lower only, 2 upper only, 3 equality
            lo[kind == 2] = -np.inf
            hi[kind == 1] = np.inf
            lo[kind == 3] = hi[kind == 3] = v[kind == 3]
        else:
            c = rng.normal(scale=3.0, size=m)
            w = rng.uniform(0.0, 1.5, m)
            lo, hi = c - w, c + w
            kind = rng.integers(0, 4, m)
            lo[kind == 2] = -np.inf
            hi[kind == 1] = np.inf
            lo[kind == 3] = hi[kind == 3] = c[kind == 3]
        levels.append((J, lo, hi))
    return levels


def slack(J: np.ndarray, lo: np.ndarray, hi: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Distance of each row to its interval, signed."""
    v = J @ x
    return v - np.clip(v, lo, hi)


def reference(levels: list[Level], tol: float = 1e-9) -> tuple[np.ndarray, list[float]]:
    """The lexicographic optimum level by level by DAQP's plain QP: (x, |w_k| for each level).

    The rows of the levels above whose optimal slack was not zero (and every equality) are fixed: the
    variables are x = x_prev + Z u, Z a basis of their null space (by SVD). Level k is then a QP in (u, w)
    (r + m_k variables; a row of the levels above a rounding outside its interval where x is is
    allowed to stay there): cost 1/2 |w|^2 + 1/2 eps |u|^2 (eps = 1e-12 keeps the Hessian definite: it moves
    the optimal |w| by about eps |u|^2), rows lo_k <= J_k x - w <= hi_k, and every other row of the levels
    above within its interval."""
    import daqp

    n = levels[0][0].shape[1]
    eps = 1e-3
    box_J: list[np.ndarray] = []
    box_lo: list[np.ndarray] = []
    box_hi: list[np.ndarray] = []
    x = np.zeros(n)
    Z = np.eye(n)
    norms: list[float] = []
    for J, lo, hi in levels:
        m = J.shape[0]
        r = Z.shape[1]
        if r:
            H = np.diag(np.concatenate((np.full(r, eps), np.ones(m))))
            A_rows = [np.hstack((J @ Z, -np.eye(m)))]
            v0 = J @ x
            bl = [np.where(np.isfinite(lo), lo - v0, -INF)]
            bu = [np.where(np.isfinite(hi), hi - v0, INF)]
            if box_J:
                Bj = np.vstack(box_J)
                blo, bhi = np.concatenate(box_lo), np.concatenate(box_hi)
                BZ = Bj @ Z
                live = np.linalg.norm(BZ, axis=1) > 1e-9  # (the others are constants now)
                Bj, BZ, blo, bhi = Bj[live], BZ[live], blo[live], bhi[live]
                A_rows.append(np.hstack((BZ, np.zeros((Bj.shape[0], m)))))
                vb = Bj @ x
                bl.append(np.where(blo > -INF, np.minimum(blo - vb, 0.0) - 1e-12, -INF))
                bu.append(np.where(bhi < INF, np.maximum(bhi - vb, 0.0) + 1e-12, INF))
            A = np.vstack(A_rows)
            bu_, bl_ = np.concatenate(bu), np.concatenate(bl)
            # proximal point iterations: min 1/2 |w|^2 + 1/2 eps |u - u_prev|^2 converges to a minimiser of
            # |w|^2 (its |w| is unique) with a well-conditioned Hessian at every step
            f = np.zeros(r + m)
            prev = np.zeros(r + m)
            for _ in range(2000):
                f[:r] = -eps * prev[:r]
                for ptol in (1e-11, 1e-9, 1e-7, 1e-6):  # (DAQP may call a tight tolerance infeasible)
                    sol, _, flag, _ = daqp.solve(H, f, A, bu_, bl_, primal_tol=ptol, iter_limit=100000)
                    if flag >= 0:
                        break
                if flag < 0:
                    raise RuntimeError(f"reference QP failed (exitflag {flag})")
                sol = np.asarray(sol)
                if np.max(np.abs(sol - prev)) < 1e-14:
                    break
                prev = sol
            x = x + Z @ np.asarray(sol[:r])
        w = slack(J, lo, hi, x)
        norms.append(float(np.linalg.norm(w)))
        fix = (np.abs(w) > tol) | (lo == hi)
        if fix.any() and r:
            _, sv, vt = np.linalg.svd(J[fix] @ Z, full_matrices=True)
            rank = int(np.count_nonzero(sv > 1e-10 * max(sv[0], 1e-300)))
            Z = Z @ vt[rank:].T
        box = ~fix
        if box.any():
            box_J.append(J[box])
            box_lo.append(np.where(np.isfinite(lo[box]), lo[box], -INF))
            box_hi.append(np.where(np.isfinite(hi[box]), hi[box], INF))
    return x, norms


class DaqpHierarchical:
    """DAQP's hierarchical mode on a stacked hierarchy: one `daqp.solve` with `break_points` (level ends)."""

    def __init__(self, levels: list[Level]) -> None:
        self.A = np.ascontiguousarray(np.vstack([J for J, _, _ in levels]))
        self.bl = np.concatenate([np.where(np.isfinite(lo), lo, -INF) for _, lo, _ in levels])
        self.bu = np.concatenate([np.where(np.isfinite(hi), hi, INF) for _, _, hi in levels])
        self.sense = np.full(self.A.shape[0], 8, dtype=np.int32)
        self.break_points = np.cumsum([J.shape[0] for J, _, _ in levels]).astype(np.int32)

    def solve(self) -> np.ndarray:
        import daqp

        x, _, flag, _ = daqp.solve(None, None, self.A, self.bu, self.bl, self.sense, self.break_points)
        if flag < 0:
            raise RuntimeError(f"DAQP hierarchical failed (exitflag {flag})")
        return np.asarray(x)
