"""The exact engine's fast warm start (`HQPSolver._segments`): the levels as equality hierarchies solved by
`HierarchySolver`, the held rows' multipliers from its factorisation, the active sets of the last ticks."""

from __future__ import annotations

import numpy as np
import pytest

from sotshell.control.hqp import HQPSolver

LAMS = (1e-6,) * 5


def _talos_like(seed: int, n: int = 10) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Joint limits (unit rows) > equalities (feet) > one-sided rows (a polygon) > a target out of reach (hand)
    > posture: the shape of talos-limits, small."""
    rng = np.random.default_rng(seed)
    t3 = 50.0 * rng.normal(size=3)
    t4 = 0.3 * rng.normal(size=n)
    return [(np.eye(n), -np.ones(n), np.ones(n)),
            (rng.normal(size=(3, n)), np.zeros(3), np.zeros(3)),
            (rng.normal(size=(2, n)), np.full(2, -np.inf), np.full(2, 0.5)),
            (rng.normal(size=(3, n)), t3, t3),
            (np.eye(n), t4, t4)]


def _tick(base: list, t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, ...]]:
    """The stack at tick t: the rows below the top moved a little (a robot's configuration changing)."""
    lev = [(J + (1e-3 * t * np.sin(np.arange(J.size).reshape(J.shape) + t) if k else 0.0), lo, hi)
           for k, (J, lo, hi) in enumerate(base)]
    return (np.vstack([a[0] for a in lev]), np.concatenate([a[1] for a in lev]),
            np.concatenate([a[2] for a in lev]), tuple(a[0].shape[0] for a in lev))


def _cascade(n: int, J, lo, hi, rows) -> np.ndarray:
    ref = HQPSolver(n)
    ref.reset_aset()
    x = ref.solve(J, lo, hi, rows, LAMS)
    assert ref.path == "cascade"
    return x


@pytest.mark.parametrize("seed", [0, 2, 5, 7])
def test_fast_path_on_a_stable_active_set_is_the_cascade(seed: int) -> None:
    base = _talos_like(seed)
    s = HQPSolver(10)
    early = 0
    for t in range(20):
        J, lo, hi, rows = _tick(base, t)
        x = s.solve(J, lo, hi, rows, LAMS)
        if t == 0:
            assert s.path == "cascade"
            continue
        assert s.path == "fast" and s.levels_path == "segments", (t, s.path, s.levels_path, s.why)
        # a hold that ends before the last level: the second segment starts there
        early += any(b < len(rows) for ivs in s.holds.values() for _, _, b in ivs)
        assert np.abs(x - _cascade(10, J, lo, hi, rows)).max() <= 1e-9
    assert early > 0


@pytest.mark.parametrize("seed", [1, 8, 9, 11])
def test_warm_start_equals_cascade_when_the_active_set_changes(seed: int) -> None:
    """Ticks where the last active set is wrong (rejected, amended or searched) and where it is right: the
    answer is the cascade's every tick."""
    base = _talos_like(seed)
    s = HQPSolver(10)
    paths = set()
    for t in range(30):
        J, lo, hi, rows = _tick(base, t)
        x = s.solve(J, lo, hi, rows, LAMS)
        paths.add(s.path)
        assert np.abs(x - _cascade(10, J, lo, hi, rows)).max() <= 1e-9, (t, s.path)
    assert "fast" in paths and len(paths) > 1


def test_a_multiplier_of_the_wrong_sign_is_caught() -> None:
    """x within the box |x_i| <= 1, then x as close as can be to a target. The target moving from (3, 0.5) to
    (-3, 0.5) keeps the last active set primal-feasible (x_0 held at its upper bound, x_1 inside), only the
    multiplier of the held row says it is wrong."""
    n = 2
    J = np.vstack((np.eye(n), np.eye(n)))
    lo = np.array([-1.0, -1.0, 3.0, 0.5])
    hi = np.array([1.0, 1.0, 3.0, 0.5])
    rows, lams = (2, 2), (1e-6, 1e-6)
    s = HQPSolver(n)
    x = s.solve(J, lo, hi, rows, lams)
    assert np.allclose(x, [1.0, 0.5])
    assert s.holds == {0: [[2, 1, 2]]}
    reasons: list[str] = []
    no = s._no

    def record(why: str) -> None:
        reasons.append(why)
        return no(why)

    s._no = record
    lo2, hi2 = lo.copy(), hi.copy()
    lo2[2] = hi2[2] = -3.0
    x = s.solve(J, lo2, hi2, rows, lams)
    assert np.allclose(x, [-1.0, 0.5], atol=1e-9)
    assert "a held row has a multiplier of the wrong sign" in reasons
    s.reset_aset()
    assert np.abs(x - s.solve(J, lo2, hi2, rows, lams)).max() <= 1e-12


def test_chattering_between_two_active_sets_is_found_two_ticks_back() -> None:
    """A controller that alternates between two problems whose active sets differ: from the third tick on, the
    active set of two ticks back is tried first and is right (one guess, the fast path)."""
    base = _talos_like(0)
    J, lo, hi, rows = _tick(base, 0)
    lo2, hi2 = lo.copy(), hi.copy()
    r3 = slice(sum(rows[:3]), sum(rows[:4]))
    lo2[r3] = hi2[r3] = -lo[r3]  # the target out of reach on the other side
    s = HQPSolver(10)
    for t in range(12):
        a, b = (lo, hi) if t % 2 == 0 else (lo2, hi2)
        x = s.solve(J, a, b, rows, LAMS)
        if t >= 3:
            assert s.path == "fast" and s.guesses == 1, (t, s.path, s.guesses)
        assert np.abs(x - _cascade(10, J, a, b, rows)).max() <= 1e-9


def test_min_norm_2x3_is_the_svds_answer_or_declines() -> None:
    """`_fused_checks`' level below the one that exhausts the null space (2 coordinates, 3 rows): the least-norm
    solution of B c = -g and a unit null vector of B by Gram-Schmidt are the SVD's; a nearly rank-deficient B
    is left to the SVD (None)."""
    from sotshell.control.hqp import _min_norm_2x3

    rng = np.random.default_rng(3)
    for _ in range(20):
        W = rng.normal(size=(2, 4))
        c0, nv = _min_norm_2x3(W.tolist())
        B, g = W[:, 1:], W[:, 0]
        assert np.abs(np.array(c0) - np.linalg.pinv(B) @ -g).max() <= 1e-12
        assert abs(np.linalg.norm(nv) - 1.0) <= 1e-14 and np.abs(B @ nv).max() <= 1e-14
    W = rng.normal(size=(2, 4))
    W[1, 1:] = W[0, 1:] * 2.0 + 1e-9 * rng.normal(size=3)
    assert _min_norm_2x3(W.tolist()) is None
    assert _min_norm_2x3([[1.0, 0.0, 0.0, 0.0], [1.0, 1.0, 0.0, 0.0]]) is None


@pytest.mark.parametrize("seed", [1, 2, 8, 9, 13, 24])
def test_fused_checks_decide_as_the_general_ones(seed: int) -> None:
    """On 6 or 8 degrees of freedom these talos-like stacks end the head one level above the one that exhausts
    the null space, with held rows (`_fused_checks`, as talos-limits): tick by tick the same paths, guesses and
    answers as with the general checks of `_segments`, and the cascade's answer."""
    n = 8 if seed in (1, 2, 9) else 6
    base = _talos_like(seed, n)
    s, g = HQPSolver(n), HQPSolver(n)
    g._fused_layout = lambda *a: None  # (the general checks only)
    fused = s._fused_checks
    calls = []

    def count(*a):
        calls.append(1)
        return fused(*a)

    s._fused_checks = count
    for t in range(20):
        J, lo, hi, rows = _tick(base, t)
        x = s.solve(J, lo, hi, rows, LAMS)
        y = g.solve(J, lo, hi, rows, LAMS)
        assert (s.path, s.guesses, s.why) == (g.path, g.guesses, g.why), t
        assert np.abs(x - y).max() <= 1e-12
        assert np.abs(x - _cascade(n, J, lo, hi, rows)).max() <= 1e-9, (t, s.path)
    assert calls
