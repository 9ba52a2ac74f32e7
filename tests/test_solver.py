"""The prioritised IK solver (eq. 8-9) against the paper's formula written out naively, on random stacks
and on real Talos Jacobians; the priority property; singular, rank-deficient and conflicting tasks; errors."""

from __future__ import annotations

from importlib import metadata
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sotshell.control.solver import DROP, RTOL, HierarchySolver, solve_hierarchy


def reference(levels, n, damping=1e-6, q0=None):
    """Eq. 8-9 verbatim: SVD pseudo-inverse of J_i P_{i-1}, sigma / (sigma^2 + lambda^2), singular values
    at or below max(RTOL ||J_i||_F, DROP lambda) dropped, and an explicit n x n projector."""
    qd = np.zeros(n) if q0 is None else np.array(q0, dtype=float)
    proj = np.eye(n)
    for lev in levels:
        J, e = np.asarray(lev[0], dtype=float), np.asarray(lev[1], dtype=float)
        lam = lev[2] if len(lev) > 2 else damping
        if J.shape[0] == 0:
            continue
        u, s, vt = np.linalg.svd(J @ proj, full_matrices=False)
        keep = s > max(RTOL * np.linalg.norm(J), DROP * lam)
        sinv = np.zeros_like(s)
        sinv[keep] = s[keep] / (s[keep] ** 2 + lam * lam)
        qd = qd + (vt.T * sinv) @ (u.T @ (e - J @ qd))
        vk = vt[keep]
        proj = proj - vk.T @ vk
    return qd


def random_stack(rng, n, sizes, scale=1.0):
    return [(scale * rng.standard_normal((m, n)), rng.standard_normal(m)) for m in sizes]


def assert_close(q, ref):
    tol = 1e-8 * (1.0 + np.linalg.norm(ref))
    assert np.linalg.norm(q - ref) <= tol, (np.linalg.norm(q - ref), tol)


# ---------------------------------------------------------------- agreement with the formula


@settings(max_examples=120, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(1, 40),
    nlev=st.integers(0, 6),
    damping=st.sampled_from([0.0, 1e-12, 1e-8, 1e-6, 1e-4, 1e-2, 0.3]),
    with_q0=st.booleans(),
)
def test_matches_reference_on_random_stacks(seed, n, nlev, damping, with_q0):
    rng = np.random.default_rng(seed)
    sizes = [int(rng.integers(0, n + 4)) for _ in range(nlev)]
    levels = random_stack(rng, n, sizes, scale=float(rng.choice([0.1, 1.0, 10.0])))
    q0 = rng.standard_normal(n) if with_q0 else None
    solver = HierarchySolver(n)
    q = solver.solve(levels, damping, q0)
    assert q.shape == (n,) and np.isfinite(q).all()
    assert_close(q, reference(levels, n, damping, q0))
    assert len(solver.ranks) == nlev
    assert solver.nullity == n - sum(solver.ranks)


def test_both_paths_are_exercised_and_agree():
    rng = np.random.default_rng(7)
    n = 20
    solver = HierarchySolver(n)
    well = random_stack(rng, n, [4, 3, 30])
    a = rng.standard_normal((3, n))
    dup = [well[0], (np.vstack([a, a]), np.r_[1.0, 2.0, 3.0, 1.0, 2.0, 3.0]), well[2]]  # rank 3 in 6 rows
    p = rng.standard_normal((5, n))
    # the level that would exhaust the null space is rank deficient: the robust path resumes there, and
    # the level below it still gets the directions it left
    short = [well[0], well[1], (np.vstack([p, p, p]), rng.standard_normal(15)), (np.eye(n), np.ones(n))]
    cases = [
        (well, 1e-6, "fast", (4, 3, 13)),
        (well, 0.5, "fast", (4, 3, 13)),  # large damping, but every rank is certified
        (dup, 1e-6, "robust", (4, 3, 13)),
        (short, 1e-6, "robust", (4, 3, 5, 8)),
    ]
    for levels, damping, path, ranks in cases:
        q = solver.solve(levels, damping)
        assert (solver.path, solver.ranks) == (path, ranks)
        assert_close(q, reference(levels, n, damping))


def test_head_levels_by_neumann_correction_or_lu_agree(monkeypatch):
    """Small damping: one Neumann correction of R^-T edot; large: an LU. Both are the damped solution."""
    import sotshell.control.solver as solver_module

    rng = np.random.default_rng(11)
    n = 30
    levels = random_stack(rng, n, [6, 6, 9, 25])
    for damping, how in ((1e-6, "neumann"), (0.2, "lu")):
        solver = HierarchySolver(n)
        q = solver.solve(levels, damping)
        assert (solver.path, solver.head_solve) == ("fast", how)
        assert_close(q, reference(levels, n, damping))
        if how == "neumann":  # the same as the LU to rounding
            monkeypatch.setattr(solver_module, "NEUMANN_RHO", -1.0)
            lu = HierarchySolver(n)
            q_lu = lu.solve(levels, damping)
            monkeypatch.undo()
            assert lu.head_solve == "lu"
            assert np.linalg.norm(q - q_lu) <= 1e-13 * np.linalg.norm(q_lu)


def test_solve_stacked_is_solve_on_a_stacked_buffer():
    """The one solve entry on a caller's stacked buffer: the same qdot as `solve` on both paths (a rank
    deficient stack goes on by the robust path by itself), J left whole, a value that is not finite named."""
    rng = np.random.default_rng(5)
    n = 25
    levels = random_stack(rng, n, [6, 0, 4, 30])
    rows = tuple(J.shape[0] for J, _ in levels)
    lams = (1e-6,) * len(rows)

    def stacked(lv):
        return np.concatenate([J for J, _ in lv]), np.concatenate([e for _, e in lv])

    solver = HierarchySolver(n)
    q0 = rng.standard_normal(n)
    for start in (None, q0):
        J, e = stacked(levels)
        J_before = J.copy()
        q = solver.solve_stacked(J, e, rows, lams, start)
        assert solver.path == "fast" and solver.ranks == (6, 0, 4, 15)
        np.testing.assert_array_equal(J, J_before)
        np.testing.assert_allclose(q, HierarchySolver(n).solve(levels, 1e-6, start), atol=1e-12)
    a = rng.standard_normal((3, n))
    dup = [levels[0], (np.vstack([a, a]), np.r_[1.0, 2.0, 3.0, 1.0, 2.0, 3.0]), levels[3]]  # rank deficient
    drows = tuple(J.shape[0] for J, _ in dup)
    for start in (None, q0):
        q = solver.solve_stacked(*stacked(dup), drows, lams[:3], start)
        assert solver.path == "robust"
        assert_close(q, reference(dup, n, q0=start))
    J, e = stacked(levels)
    J[7, 0] = np.nan
    with pytest.raises(ValueError, match="level 3: jacobian contains NaN"):
        solver.solve_stacked(J, e, rows, lams)


def test_per_level_damping_matches_reference():
    rng = np.random.default_rng(3)
    n = 15
    base = random_stack(rng, n, [3, 5, 4, 9])
    levels = [(J, e, lam) for (J, e), lam in zip(base, [1e-8, 0.2, 1e-3, 0.05])]
    solver = HierarchySolver(n)
    q = solver.solve(levels, damping=1e-6)
    assert solver.path == "fast"  # each level's rank certified with its own damping
    assert_close(q, reference(levels, n))
    # a third item of None means the stack's damping
    q_none = solver.solve([(J, e, None) for J, e in base], damping=1e-3)
    assert_close(q_none, reference(base, n, 1e-3))


# ---------------------------------------------------------------- the priority property


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    damping=st.sampled_from([1e-12, 1e-10, 1e-8]),
    sizes=st.lists(st.integers(1, 8), min_size=2, max_size=6),
)
def test_lower_tasks_never_change_higher_ones(seed, damping, sizes):
    rng = np.random.default_rng(seed)
    n = 30
    levels = random_stack(rng, n, sizes)
    solver = HierarchySolver(n)
    full = solver.solve(levels, damping)
    extra = random_stack(rng, n, [int(rng.integers(1, 12))])
    for j in range(len(levels)):
        J = levels[j][0]
        tol = 1e-8 * (1.0 + np.linalg.norm(J) * np.linalg.norm(full))
        alone = solver.solve(levels[: j + 1], damping)  # removing every lower task
        assert np.linalg.norm(J @ full - J @ alone) <= tol
        lower = levels[j + 1 :]
        shuffled = levels[: j + 1] + [lower[i] for i in rng.permutation(len(lower))]  # reordering them
        assert np.linalg.norm(J @ solver.solve(shuffled, damping) - J @ full) <= tol
        added = levels[: j + 1] + extra + lower  # adding one
        assert np.linalg.norm(J @ solver.solve(added, damping) - J @ full) <= tol


def test_feasible_top_task_is_met_exactly():
    rng = np.random.default_rng(11)
    n = 38
    levels = random_stack(rng, n, [6, 6, 3, 3]) + [
        (np.hstack([np.zeros((32, 6)), np.eye(32)]), rng.standard_normal(32))
    ]
    for damping in (0.0, 1e-12, 1e-8):
        q = HierarchySolver(n).solve(levels, damping)
        for J, e in levels[:4]:  # 18 independent rows: all of them are feasible together
            assert np.abs(J @ q - e).max() < 1e-10


def test_conflicting_tasks_the_higher_wins():
    n = 4
    x = np.array([[1.0, 0.0, 0.0, 0.0]])
    solver = HierarchySolver(n)
    q = solver.solve([(x, np.array([1.0])), (x, np.array([-1.0]))], 1e-8)
    assert np.isclose(q[0], 1.0) and solver.ranks == (1, 0)
    # partly conflicting: the lower one asks x + y = -2 and gets what is left (y), the higher x stays 1
    xy = np.array([[1.0, 1.0, 0.0, 0.0]])
    q = solver.solve([(x, np.array([1.0])), (xy, np.array([-2.0]))], 1e-8)
    assert np.isclose(q[0], 1.0) and np.isclose(q[0] + q[1], -2.0) and np.allclose(q[2:], 0.0)


# ---------------------------------------------------------------- rank deficiency and singularities


def test_duplicated_rows_lose_no_null_space():
    rng = np.random.default_rng(5)
    n = 12
    a, b = rng.standard_normal((3, n)), rng.standard_normal(3)
    posture = (np.eye(n), rng.standard_normal(n))
    solver = HierarchySolver(n)
    levels = [(np.vstack([a, a]), np.r_[b, b]), posture]
    q = solver.solve(levels, 1e-10)
    assert solver.ranks == (3, n - 3) and solver.nullity == 0
    assert np.abs(a @ q - b).max() < 1e-10  # consistent duplicates: met exactly
    # the posture gets everything in the null space of a: its projection there is exact
    pa = np.eye(n) - np.linalg.pinv(a) @ a
    assert np.abs(pa @ q - pa @ posture[1]).max() < 1e-10
    assert_close(q, reference(levels, n, 1e-10))
    # inconsistent duplicates: the least-squares compromise, the mean of the two requests
    d = rng.standard_normal(3)
    q = solver.solve([(np.vstack([a, a]), np.r_[b, b + d])], 1e-10)
    assert np.abs(a @ q - (b + d / 2)).max() < 1e-10


def test_a_task_inside_a_higher_ones_row_space_gets_nothing():
    rng = np.random.default_rng(8)
    n = 10
    a = rng.standard_normal((4, n))
    combo = rng.standard_normal((2, 4)) @ a  # rows in the span of a: no room left for them
    solver = HierarchySolver(n)
    levels = [(a, rng.standard_normal(4)), (combo, rng.standard_normal(2)), (np.eye(n), np.ones(n))]
    q = solver.solve(levels, 1e-8)
    assert solver.ranks == (4, 0, n - 4) and solver.path == "robust"
    assert_close(q, reference(levels, n, 1e-8))


def planar_arm_jacobian(q):
    """End-effector (x, y) Jacobian of a planar 3-link arm with unit links."""
    c = np.cumsum(q)
    jac = np.zeros((2, 3))
    for i in range(3):
        jac[0, i] = -np.sin(c[i:]).sum()
        jac[1, i] = np.cos(c[i:]).sum()
    return jac


@pytest.mark.parametrize("bend", [0.0, 1e-9, 1e-6, 1e-4])
@pytest.mark.parametrize("damping", [1e-6, 1e-4, 1e-2])
def test_stretched_arm_with_huge_request_stays_finite_and_bounded(bend, damping):
    jac = planar_arm_jacobian(np.array([0.0, bend, bend]))  # straight arm along y: x is (almost) lost
    edot = np.array([1e6, 1e6])
    solver = HierarchySolver(3)
    q = solver.solve([(jac, edot)], damping)
    assert np.isfinite(q).all()
    # the damped inverse never amplifies by more than 1 / (2 lambda) (plus the well-conditioned direction)
    assert np.linalg.norm(q) <= np.linalg.norm(edot) / (2 * damping) + np.linalg.norm(edot)
    # sigma_min ~ bend is known only to eps * sigma_max: the comparison is as good as the conditioning
    ref = reference([(jac, edot)], 3, damping)
    sig = np.linalg.svd(jac, compute_uv=False)
    kappa = sig[0] / max(sig[-1], 1e-300)
    assert np.linalg.norm(q - ref) <= (1e-8 + 100 * np.finfo(float).eps * kappa) * (1.0 + np.linalg.norm(ref))
    # an exactly singular direction (far below the damping) is dropped: the rank says so
    if bend == 0.0:
        assert solver.ranks == (1,)


def test_singular_level_leaves_its_lost_direction_to_lower_levels():
    jac = planar_arm_jacobian(np.zeros(3))  # rank 1
    posture = (np.eye(3), np.array([0.3, -0.2, 0.1]))
    solver = HierarchySolver(3)
    q = solver.solve([(jac, np.array([5.0, 1.0])), posture], 1e-6)
    assert solver.ranks == (1, 2)
    assert np.isclose((jac @ q)[1], 1.0)  # the feasible part of the task is met
    assert_close(q, reference([(jac, np.array([5.0, 1.0])), posture], 3, 1e-6))


# ---------------------------------------------------------------- a real robot


@pytest.fixture(scope="module")
def talos_stack():
    pin = pytest.importorskip("pinocchio")
    robots = None
    for f in metadata.files("example-robot-data") or []:
        if str(f).endswith("talos_data/robots/talos_reduced.urdf"):
            robots = Path(str(f.locate())).parents[2]
    assert robots is not None, "talos_reduced.urdf not in example-robot-data"
    model = pin.buildModelFromUrdf(
        str(robots / "talos_data/robots/talos_reduced.urdf"), pin.JointModelFreeFlyer()
    )
    pin.loadReferenceConfigurations(model, str(robots / "talos_data/srdf/talos.srdf"), False)
    q = model.referenceConfigurations["half_sitting"]
    data = model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jf = [
        pin.getFrameJacobian(model, data, model.getFrameId(f), pin.LOCAL)
        for f in ("right_sole_link", "left_sole_link")
    ]
    hand = pin.getFrameJacobian(
        model, data, model.getFrameId("gripper_left_base_link"), pin.LOCAL_WORLD_ALIGNED
    )[:3]
    jacs = [
        jf[0],
        jf[1],
        pin.jacobianCenterOfMass(model, data, q),
        hand,
        np.hstack([np.zeros((32, 6)), np.eye(32)]),
    ]
    rng = np.random.default_rng(0)
    return [(J.copy(), 0.1 * rng.standard_normal(J.shape[0])) for J in jacs], model.nv


def test_talos_paper_stack_takes_the_fast_path(talos_stack):
    levels, n = talos_stack
    solver = HierarchySolver(n)
    for damping in (0.0, 1e-8, 1e-6, 1e-4):
        q = solver.solve(levels, damping)
        assert solver.path == "fast" and solver.ranks == (6, 6, 3, 3, 20) and solver.nullity == 0
        # LAPACK and BLAS calls, whatever the number of levels (the Neumann correction's product, or the LU of a
        # large damping; the products counted since they are scipy's BLAS, as the compiled kernel's)
        assert solver.head_solve == ("neumann" if damping <= 1e-6 else "lu")
        assert solver.lapack_calls <= 18
        assert_close(q, reference(levels, n, damping))
    q = solver.solve(levels, 1e-8)
    for J, e in levels[:4]:  # feet, CoM, hand: 18 independent rows, all met
        assert np.abs(J @ q - e).max() < 1e-8
    # the same task twice (a script pushing it twice) goes the robust way and still agrees
    twice = levels[:3] + [levels[2]] + levels[3:]
    q2 = solver.solve(twice, 1e-6)
    assert solver.path == "robust" and solver.ranks == (6, 6, 3, 0, 3, 20)
    assert_close(q2, solver.solve(levels, 1e-6))


# ---------------------------------------------------------------- edges of the interface


def test_empty_stack_zero_rows_and_q0():
    n = 5
    q0 = np.arange(5.0)
    solver = HierarchySolver(n)
    assert np.array_equal(solver.solve([], 1e-6), np.zeros(n)) and solver.ranks == ()
    assert np.array_equal(solver.solve([], 1e-6, q0), q0)
    empty = (np.zeros((0, n)), np.zeros(0))
    assert np.array_equal(solver.solve([empty, empty], 1e-6, q0), q0) and solver.ranks == (0, 0)
    rng = np.random.default_rng(2)
    levels = random_stack(rng, n, [2, 2])
    with_gap = [levels[0], empty, levels[1]]
    assert np.allclose(solver.solve(with_gap, 1e-6), solver.solve(levels, 1e-6), atol=1e-14)
    assert solver.solve(with_gap, 1e-6) is not None and solver.ranks == (2, 0, 2)


def test_q0_is_the_starting_velocity():
    rng = np.random.default_rng(4)
    n = 9
    J, e = rng.standard_normal((3, n)), rng.standard_normal(3)
    q0 = rng.standard_normal(n)
    q = HierarchySolver(n).solve([(J, e)], 1e-10, q0)
    assert np.abs(J @ q - e).max() < 1e-10
    proj = np.eye(n) - np.linalg.pinv(J) @ J
    assert np.abs(proj @ (q - q0)).max() < 1e-10  # q0's null-space part is kept
    assert np.allclose(solve_hierarchy([(J, e)], n, 1e-10, q0), q, atol=1e-14)


def test_out_buffer_and_fresh_results():
    rng = np.random.default_rng(6)
    n = 7
    solver = HierarchySolver(n)
    a, b = random_stack(rng, n, [3]), random_stack(rng, n, [2, 4])
    qa = solver.solve(a, 1e-6)
    qb = solver.solve(b, 1e-6)
    assert np.allclose(qa, reference(a, n)) and np.allclose(qb, reference(b, n))  # not overwritten
    out = np.empty(n)
    assert solver.solve(a, 1e-6, out=out) is out and np.allclose(out, qa)
    assert np.allclose(solve_hierarchy(b, n, 1e-6), qb)
    with pytest.raises(ValueError, match=r"out has shape \(6,\) but expected \(7,\)"):
        solver.solve(a, 1e-6, out=np.empty(6))


def test_workspace_follows_changing_stacks():
    rng = np.random.default_rng(9)
    n = 25
    solver = HierarchySolver(n)
    stacks = [random_stack(rng, n, s) for s in ([3], [6, 6, 3, 3, 20], [30], [1] * 10, [6, 6, 3, 3, 20])]
    for _ in range(2):
        for levels in stacks:
            assert_close(solver.solve(levels, 1e-6), reference(levels, n))


def test_zero_jacobians_are_rank_zero_levels():
    rng = np.random.default_rng(12)
    n = 6
    J, e = rng.standard_normal((2, n)), rng.standard_normal(2)
    zero = (np.zeros((3, n)), np.ones(3))  # an inactive task still asking for motion: nothing to give
    solver = HierarchySolver(n)
    for damping in (0.0, 1e-6):
        q = solver.solve([zero, (J, e), zero], damping)
        assert solver.ranks == (0, 2, 0)
        assert np.allclose(q, solver.solve([(J, e)], damping), atol=1e-14)
    assert np.array_equal(solver.solve([zero], 0.0), np.zeros(n)) and solver.ranks == (0,)


def test_solve_hierarchy_keeps_one_solver_per_size():
    rng = np.random.default_rng(13)
    for n in (4, 9, 4, 9):
        levels = random_stack(rng, n, [2, n])
        assert_close(solve_hierarchy(levels, n, 1e-6), reference(levels, n, 1e-6))


def test_integer_and_list_inputs_are_accepted():
    q = HierarchySolver(3).solve([([[1, 0, 0], [0, 1, 0]], [2, 3])], 0.0)
    assert np.allclose(q, [2.0, 3.0, 0.0])


def test_wrong_shapes_name_the_level():
    n = 38
    rng = np.random.default_rng(1)
    good = (rng.standard_normal((6, n)), np.zeros(6))
    solver = HierarchySolver(n)
    with pytest.raises(ValueError, match=r"^level 2: jacobian is 3x37 but expected 3 rows x 38 columns$"):
        solver.solve([good, (np.zeros((3, 37)), np.zeros(3))])
    with pytest.raises(
        ValueError, match=r"^level 1: task vector has shape \(4,\) but the jacobian has 6 rows"
    ):
        solver.solve([(good[0], np.zeros(4))])
    with pytest.raises(ValueError, match=r"^level 3: jacobian is 38 but expected 1 rows x 38 columns$"):
        solver.solve([good, good, (np.zeros(n), np.zeros(1))])
    with pytest.raises(ValueError, match=r"q0 has shape \(37,\) but expected \(38,\)"):
        solver.solve([good], q0=np.zeros(37))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_inputs_name_the_level(bad):
    n = 8
    rng = np.random.default_rng(0)
    levels = random_stack(rng, n, [3, 3, 2, 4])
    solver = HierarchySolver(n)
    broken = [(J.copy(), e.copy()) for J, e in levels]
    broken[2][0][1, 4] = bad
    with pytest.raises(ValueError, match=r"^level 3: jacobian contains NaN or inf$"):
        solver.solve(broken)
    broken = [(J.copy(), e.copy()) for J, e in levels]
    broken[0][1][2] = bad
    with pytest.raises(ValueError, match=r"^level 1: task vector contains NaN or inf$"):
        solver.solve(broken)
    # even a level below an exhausted null space (one that could not act) is checked
    broken = [(np.eye(n), np.zeros(n)), (np.full((2, n), bad), np.zeros(2))]
    with pytest.raises(ValueError, match=r"^level 2: jacobian contains NaN or inf$"):
        solver.solve(broken)
    with pytest.raises(ValueError, match="q0 contains NaN or inf"):
        solver.solve(levels, q0=np.full(n, bad))
    with pytest.raises(ValueError, match="damping must be finite"):
        solver.solve(levels, damping=bad)
    with pytest.raises(ValueError, match=r"level 2: damping must be finite"):
        solver.solve([levels[0], (*levels[1], bad)])


def test_negative_damping_and_bad_n_are_refused():
    with pytest.raises(ValueError, match="damping must be finite and >= 0"):
        HierarchySolver(3).solve([(np.eye(3), np.zeros(3))], damping=-1e-3)
    with pytest.raises(ValueError, match="n must be a positive integer"):
        HierarchySolver(0)


def test_exactly_zero_rows_are_dropped_and_keep_the_fast_path():
    """A joint-limit level with its inactive rows all zero: the same answer as without those rows, solved by
    the fast path (and again on the next tick without a failed attempt first)."""
    rng = np.random.default_rng(7)
    n = 35
    limits = np.zeros((29, n))
    limits[3, 9] = 2.0
    levels = [(rng.normal(size=(12, n)), rng.normal(size=12)), (limits, rng.normal(size=29)),
              (rng.normal(size=(9, n)), rng.normal(size=9)), (np.eye(n)[6:], rng.normal(size=29))]
    pruned = [levels[0], (limits[[3]], levels[1][1][[3]]), levels[2], levels[3]]
    s = HierarchySolver(n)
    for _ in range(2):
        qd = s.solve(levels, 1e-6).copy()
        assert s.path == "fast"
    np.testing.assert_allclose(qd, HierarchySolver(n).solve(pruned, 1e-6), atol=1e-12)
    np.testing.assert_allclose(qd, reference(pruned, n, 1e-6), atol=1e-8)
