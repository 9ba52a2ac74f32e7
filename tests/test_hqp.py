"""The HQP solver (sotshell.control.hqp): strict hierarchies of equalities and bounds against a level-by-level
reference solved with a general QP (DAQP's plain QP), cold (the cascade) and warm (the last active set)."""

from __future__ import annotations

import numpy as np
import pytest

from benchmarks.hqp_problems import random_hierarchy, reference, slack
from sotshell.control.hqp import EQUALITY, INSIDE, HQPSolver
from sotshell.control.solver import HierarchySolver, LevelError

SEEDS = range(8)


def _norms(levels, x):
    return [float(np.linalg.norm(slack(J, lo, hi, x))) for J, lo, hi in levels]


@pytest.fixture(scope="module")
def problems():
    out = []
    for seed in SEEDS:
        levels = random_hierarchy(seed)
        out.append((levels, *reference(levels)))
    return out


def _check_against_reference(levels, xref, ref_norms, x):
    mine = _norms(levels, x)
    for k, (a, b) in enumerate(zip(mine, ref_norms)):
        assert abs(a - b) <= 1e-8 * max(1.0, b), f"level {k + 1}: |w| {a} against the reference's {b}"
    # every row the reference keeps within its interval is within it here too
    for (J, lo, hi), kept in zip(levels, [np.abs(slack(J, lo, hi, xref)) <= 1e-10 for J, lo, hi in levels]):
        w = slack(J, lo, hi, x)
        assert np.abs(w[kept]).max(initial=0.0) <= 1e-9


def test_problems_have_active_bounds_and_conflicts(problems):
    """The random hierarchies are not trivial: lower levels conflict, bounds are held."""
    conflicted = sum(1 for _, _, norms in problems if norms[-1] > 1.0)
    assert conflicted >= len(problems) // 2
    s = HQPSolver(40)
    s.solve_levels(problems[0][0], damping=0.0)
    assert (np.abs(s.states) == 2).sum() >= 3  # rows held at a bound for the levels below
    assert (np.abs(s.states) == 1).sum() >= 3  # bounds violated at their own level (non-zero slack)


@pytest.mark.parametrize("i", range(len(SEEDS)))
def test_random_hierarchy_cold_and_warm(problems, i):
    levels, xref, ref_norms = problems[i]
    s = HQPSolver(40)
    x = s.solve_levels(levels, damping=0.0)
    assert s.path == "cascade"
    _check_against_reference(levels, xref, ref_norms, x)
    x2 = s.solve_levels(levels, damping=0.0)
    assert s.path == "fast", s.why
    _check_against_reference(levels, xref, ref_norms, x2)


@pytest.mark.parametrize("i", range(4))
def test_warm_start_after_a_small_change(problems, i):
    """The next tick: bounds and targets moved a little; the answer is still the reference's."""
    levels, _, _ = problems[i]
    s = HQPSolver(40)
    s.solve_levels(levels, damping=0.0)
    rng = np.random.default_rng(100 + i)
    moved = [(J + 1e-4 * rng.normal(size=J.shape), lo + 1e-3, hi + 1e-3) for J, lo, hi in levels]
    xref, norms = reference(moved)
    x = s.solve_levels(moved, damping=0.0)
    _check_against_reference(moved, xref, norms, x)


def test_damped_paths_agree(problems):
    """With today's damping, the fast path gives the cascade's answer (they anchor the damping of a held row
    at different points: a difference of the order of the damping squared)."""
    for levels, _, _ in problems[:4]:
        s = HQPSolver(40)
        x1 = s.solve_levels(levels, damping=1e-6)
        x2 = s.solve_levels(levels, damping=1e-6)
        assert s.path == "fast", s.why
        assert np.abs(x1 - x2).max() <= 1e-8


def test_equalities_only_is_the_equality_solver():
    rng = np.random.default_rng(3)
    n = 20
    eqs = [(rng.normal(size=(m, n)), rng.normal(size=m)) for m in (6, 5, 4, 12)]
    want = HierarchySolver(n).solve(eqs, damping=1e-6)
    got = HQPSolver(n).solve_levels([(J, e, e) for J, e in eqs], damping=1e-6)
    assert np.abs(got - want).max() <= 1e-9


def test_joint_limits_hold_against_a_task():
    """Bounds on the variables at the top, a task below asking too much: held at the bound, the rest free."""
    n = 6
    lim = (np.eye(n), -np.ones(n), np.ones(n))
    task = (np.ones((1, n)), np.array([10.0]), np.array([10.0]))
    s = HQPSolver(n)
    x = s.solve_levels([lim, task], damping=0.0)
    assert np.allclose(x, 1.0)
    assert (s.states[:n] == 2).all() and s.states[n] == EQUALITY
    # a reachable target: met exactly, within the limits (from the last active set or searched again)
    x = s.solve_levels([lim, (np.ones((1, n)), np.array([3.0]), np.array([3.0]))], damping=0.0)
    assert abs(x.sum() - 3.0) <= 1e-9 and np.abs(x).max() <= 1.0 + 1e-12
    s.reset_aset()
    x = s.solve_levels([lim, (np.ones((1, n)), np.array([3.0]), np.array([3.0]))], damping=0.0)
    assert np.allclose(x, 0.5) and (s.states[:n] == INSIDE).all()


def test_one_sided_bounds_and_open_sides():
    n = 3
    top = (np.array([[1.0, 0, 0]]), np.array([0.5]), np.array([np.inf]))  # x0 >= 0.5
    below = (np.eye(n), np.zeros(n), np.zeros(n))  # x = 0
    x = HQPSolver(n).solve_levels([top, below], damping=0.0)
    assert np.allclose(x, [0.5, 0.0, 0.0])


def test_reset_aset_searches_again(problems):
    s = HQPSolver(40)
    s.solve_levels(problems[0][0], damping=0.0)
    s.reset_aset()
    s.solve_levels(problems[0][0], damping=0.0)
    assert s.path == "cascade"


def test_bad_levels_are_named():
    s = HQPSolver(2)
    with pytest.raises(LevelError, match="level 2: row 0: lower bound 1 above upper bound 0"):
        s.solve_levels([(np.eye(2), -np.ones(2), np.ones(2)), (np.eye(2)[:1], np.ones(1), np.zeros(1))])
    with pytest.raises(LevelError, match="level 1: jacobian contains NaN"):
        s.solve_levels([(np.full((1, 2), np.nan), np.zeros(1), np.zeros(1))])


def test_daqp_engine_meets_levels_it_cannot_meet_as_the_hierarchy_measures_them():
    """engine="daqp" on random hierarchies (levels of equalities and bounds that conflict): DAQP alone measures a
    level it cannot meet in rows of unit norm (2e-3 to 8e-2 relative off the reference's |w| on these seeds);
    with the levels' slacks as variables of their own (and a level of equalities turned to rows of one norm)
    every level is the reference's to 1e-6 (4e-8 at most when written), and a second solve too."""
    for seed in (0, 3, 7, 11):
        levels = random_hierarchy(seed)
        _, norms = reference(levels)
        J = np.vstack([lv[0] for lv in levels])
        lo = np.concatenate([lv[1] for lv in levels])
        hi = np.concatenate([lv[2] for lv in levels])
        rows = tuple(lv[0].shape[0] for lv in levels)
        plain, daqp = HQPSolver(40, engine="daqp"), HQPSolver(40, engine="daqp")
        plain.turn_levels = False
        off = max(abs(a - b) / max(1.0, b) for a, b in zip(_norms(levels, plain.solve(J, lo, hi, rows, (0.0,) * 5)),
                                                          norms))
        assert off > 1e-3, (seed, off)
        for _ in range(2):
            x = daqp.solve(J, lo, hi, rows, (0.0,) * 5)
            err = max(abs(a - b) / max(1.0, b) for a, b in zip(_norms(levels, x), norms))
            assert err < 1e-6, (seed, err)
        assert daqp._daqp_layout.slacked


def test_hybrid_engine_is_the_reference_without_the_search(problems):
    """engine="hybrid": the exact engine's warm start, and where it fails DAQP's answer, the active set read off
    it and checked on the same tick. On the random hierarchies (a first solve: no warm start) and a second solve,
    every level the reference's to 1e-8 (relative), and the search from scratch never run."""
    for levels, _, norms in problems:
        s = HQPSolver(40, engine="hybrid")
        for _ in range(2):
            x = s.solve_levels([(J, lo, hi, 0.0) for J, lo, hi in levels])
            assert s.path in ("fast", "daqp, seeded", "daqp", "daqp, backing off"), s.path
            got = _norms(levels, x)
            assert max(abs(a - b) / max(1.0, b) for a, b in zip(got, norms)) < 1e-8
        assert s.path == "fast"  # (the second solve: the first one's set)


def test_hybrid_engine_backs_off_to_daqp_where_its_sets_keep_failing():
    """Joint bounds over a posture whose targets sit 5e-8 inside a bound, other joints each solve (the active set
    read off DAQP's answer then holds them at the bound: found wrong on the tick itself): DAQP answers, and alone
    for the next 1, 3, 7, ... solves (`HYBRID_BACKOFF` at most); the solve after a back-off makes its guesses
    (`HYBRID_RETRY_GUESSES`: the set read off the last back-off tick's answer, then amended), and, wrong, DAQP answers
    without a check of its own set; every answer the clipped target to DAQP's tolerance; `reset_aset` forgets the
    back-off."""
    from sotshell.control.hqp import HYBRID_BACKOFF, HYBRID_RETRY_GUESSES

    rng = np.random.default_rng(2)
    n, rows = 8, (8, 8)
    J = np.vstack((np.eye(n), np.eye(n)))
    hyb = HQPSolver(n, engine="hybrid")
    paths, retries = [], []
    for _ in range(60):
        retry = hyb._retry
        hi = 0.1 + rng.random(n)
        lo = -hi
        target = 2.0 * rng.standard_normal(n)
        near = rng.random(n) < 0.5
        target[near] = hi[near] - 5e-8
        x = hyb.solve(J, np.concatenate((lo, target)), np.concatenate((hi, target)), rows, (0.0, 0.0))
        paths.append(hyb.path)
        assert np.allclose(x, np.clip(target, lo, hi), atol=1e-6), hyb.path
        assert hyb._daqp_only <= HYBRID_BACKOFF
        if retry:
            retries.append((hyb.guesses, hyb.path))
    assert "daqp" in paths and "daqp, backing off" in paths
    assert retries and all(1 <= g <= HYBRID_RETRY_GUESSES and p in ("fast", "daqp") for g, p in retries), retries
    assert any(p == "daqp" for _, p in retries)
    hyb.reset_aset()
    assert hyb._daqp_only == 0 and hyb._backoffs == 0 and not hyb._retry


def test_hybrid_engine_backs_off_where_its_active_set_moves_every_tick():
    """Joint bounds over a posture whose targets change every solve, some beyond a bound (the active set moves on every
    tick, as a hand reaching through the limits moves it): the warm start fails and the set read off DAQP's answer is
    right, tick after tick; after `HYBRID_CHURN` such ticks in a row the engine backs off to DAQP alone instead of
    failing its guesses again (stop 46's engine never did: 1-1.2 ms a tick on talos-limits' first 130 ticks); every
    answer the clipped target; once the set holds again (the same target), `HYBRID_CALM` fast ticks shorten the
    next back-off by one step."""
    from sotshell.control.hqp import HYBRID_CALM, HYBRID_CHURN

    rng = np.random.default_rng(5)
    n, rows = 8, (8, 8)
    J = np.vstack((np.eye(n), np.eye(n)))
    hyb = HQPSolver(n, engine="hybrid")
    hi = 0.2 + rng.random(n)
    lo = -hi
    paths, run = [], 0
    for _ in range(40):
        target = 2.0 * rng.standard_normal(n)
        x = hyb.solve(J, np.concatenate((lo, target)), np.concatenate((hi, target)), rows, (0.0, 0.0))
        assert np.allclose(x, np.clip(target, lo, hi), atol=1e-6), hyb.path
        paths.append(hyb.path)
        run = run + 1 if hyb.path == "daqp, seeded" and hyb.guesses > 1 else 0
        assert run <= HYBRID_CHURN, paths
    assert paths.count("daqp, backing off") > paths.count("daqp, seeded"), paths
    backoffs = hyb._backoffs
    assert backoffs >= 2
    target = np.clip(2.0 * rng.standard_normal(n), lo, hi)  # one target from now on: the set holds
    for _ in range(2 ** backoffs + 2 * HYBRID_CALM + 2):
        hyb.solve(J, np.concatenate((lo, target)), np.concatenate((hi, target)), rows, (0.0, 0.0))
    assert hyb.path == "fast" and hyb._backoffs == backoffs - 2


def test_the_solver_loads_its_libraries_when_it_is_made():
    """scipy.optimize (nnls, for a held row's multipliers where a level has no freedom left) and daqp are imported
    when an HQPSolver is made, not on the tick that first needs them (reach-far stalled 130-146 ms on one tick
    mid-run): in a fresh interpreter, neither is loaded by importing the solver, both are after making one."""
    import subprocess
    import sys

    code = ("import sys; import sotshell.control.hqp as H\n"
            "before = [m in sys.modules for m in ('scipy.optimize', 'daqp')]\n"
            "H.HQPSolver(3, engine='exact'); exact = [m in sys.modules for m in ('scipy.optimize', 'daqp')]\n"
            "H.HQPSolver(3, engine='hybrid'); print(before, exact, 'daqp' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.stdout.split() == ["[False,", "False]", "[True,", "False]", "True"], out.stdout + out.stderr
