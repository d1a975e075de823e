"""The optimal loop of least energy (eq. 5) by SQP, checked against IPOPT."""
import dataclasses

import numpy as np
import pytest
from conftest import paper_loop

import rik
from rik import paper
from rik.beyond.ipopt import ipopt_loop
from rik.beyond.optimal import (
    OptimalError,
    OptimalOptions,
    full_kkt_step,
    kinematic_hessian,
    kkt_matrix,
    lagrangian_curvature,
    lagrangian_hessian,
    null_space,
    optimal_loop,
    reduced_step,
)
from rik.core.result import trajectory_length
from rik.tolerances import TOLERANCES


@pytest.fixture(scope="module")
def solved():
    out = {}
    for st in rik.paper_setups():
        warm = paper_loop(st.key, "scheme2")  # the loop test_schemes checks
        out[st.key] = (st, warm, optimal_loop(st.robot, st.path, st.q0, warm=warm))
    return out


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_kkt_conditions_hold(solved, key):
    st, warm, best = solved[key]
    assert best.closed and best.n_points == 257
    assert best.info["kkt_residual"] < 1e-9
    x = st.robot.fk(best.q[1:-1])
    assert np.abs(x - st.path(best.s[1:-1])).max() < 1e-9  # on the path, not just within tol
    assert best.energy <= warm.energy  # least energy: never above the loop it started from


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_full_steps_are_kept_near_the_optimum(solved, key):
    # Newton's quadratic convergence survives the line search (second-order corrections)
    _, _, best = solved[key]
    assert best.info["sqp_iterations"] <= TOLERANCES["sqp_iterations_from_scheme2"]
    assert best.info["fallback_steps"] == 0


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_cheap_warm_start_gives_the_same_optimum(solved, key):
    st, _, best = solved[key]
    cheap = optimal_loop(st.robot, st.path, st.q0)  # coarse Scheme 2 refined by grid doubling
    assert "grid doubling" in cheap.info["warm_start"]
    assert cheap.info["kkt_residual"] < 1e-9 and cheap.n_points == best.n_points
    # the claim, the same optimum to 0.01° of length, and the same nodes to 1e-6 rad
    # (the SQP's KKT tolerance 1e-9 leaves the nodes of two runs ~1e-8 apart)
    assert abs(cheap.length_deg - best.length_deg) < 0.01
    assert np.abs(cheap.q - best.q).max() < 1e-6


@pytest.mark.parametrize("key", [("pendulum", 1), ("puma", 2)])
def test_reduced_step_equals_the_full_kkt_step(solved, key):
    st, warm, best = solved[key]
    r = st.robot
    Q = warm.at(best.s)[1:-1]
    J = r.jacobian(Q)
    g = 2.0 * (2.0 * Q - np.vstack([st.q0, Q[:-1]]) - np.vstack([Q[1:], st.q0]))
    c = r.fk(Q) - st.path(best.s[1:-1])
    basis = null_space(J)
    lam = -(np.swapaxes(basis[0], 1, 2) @ g[:, :, None])[:, :, 0]  # the SQP's first multipliers
    dq_r, lam_r = reduced_step(r, Q, J, lam, g, c, basis)
    dq_f, lam_f = full_kkt_step(r, Q, J, lam, g, c)
    assert np.abs(dq_r - dq_f).max() < 1e-6 * max(1.0, np.abs(dq_f).max())
    assert np.abs(lam_r - lam_f).max() < 1e-5 * max(1.0, np.abs(lam_f).max())


def test_null_space_basis_is_orthonormal_and_annihilated():
    r = rik.Puma()
    J = r.jacobian(np.random.default_rng(2).uniform(-1, 1, (5, 6)))
    pinv, Z = null_space(J)
    assert np.abs(J @ Z).max() < 1e-12
    assert np.abs(np.swapaxes(Z, 1, 2) @ Z - np.eye(3)).max() < 1e-12
    assert np.abs(J @ pinv - np.eye(3)).max() < 1e-12


def test_a_projected_null_space_basis_spans_the_new_null_space():
    r = rik.Puma()
    rng = np.random.default_rng(2)
    Q = rng.uniform(-1, 1, (5, 6))
    _, Z0 = null_space(r.jacobian(Q))
    J = r.jacobian(Q + 0.01 * rng.normal(size=Q.shape))  # the next iterate, nearby
    pinv, Z = null_space(J, previous=Z0)
    assert np.abs(J @ Z).max() < 1e-12  # in the new null space
    gram = np.swapaxes(Z, 1, 2) @ Z
    assert not np.allclose(gram, np.eye(3), atol=1e-6)  # projected, not recomputed ...
    assert np.linalg.eigvalsh(gram).min() > 0.5  # ... and far from losing rank
    # a basis that no longer fits (here: the range space's Jᵀ, of the same shape as the null
    # space's since m = n − m = 3 for the PUMA) gives the reflections' basis
    far = np.swapaxes(J, 1, 2)
    assert np.array_equal(null_space(J, previous=far)[1], null_space(J)[1])


@pytest.mark.parametrize("key", [("puma", 1), ("puma", 2)])
def test_the_projected_bases_give_the_optimum_of_the_reflections(solved, key, monkeypatch):
    from rik.beyond import optimal

    st, warm, best = solved[key]
    used = []
    project = optimal.null_space

    def counting(J, rank_tol=1e-10, previous=None):
        used.append(previous is not None)
        return project(J, rank_tol, previous)

    monkeypatch.setattr(optimal, "null_space", counting)
    with_projection = optimal_loop(st.robot, st.path, st.q0, OptimalOptions(), warm=warm)
    assert sum(used) >= 2  # the projection served the later iterates
    monkeypatch.setattr(optimal, "null_space", lambda J, rank_tol=1e-10, previous=None:
                        project(J, rank_tol))
    reflections = optimal_loop(st.robot, st.path, st.q0, OptimalOptions(), warm=warm)
    assert with_projection.iterations == reflections.iterations
    assert np.abs(with_projection.q - reflections.q).max() < 1e-9


class WithoutHessian:
    """A robot that hides its ``weighted_hessian``: the SQP must fall back on differences."""

    def __init__(self, robot):
        self._robot = robot

    def __getattr__(self, name):
        if name == "weighted_hessian":
            raise AttributeError(name)
        return getattr(self._robot, name)


@pytest.mark.parametrize("robot", [rik.Puma(), WithoutHessian(rik.Puma()), rik.PlanarPendulum(),
                                   WithoutHessian(rik.PlanarPendulum())],
                         ids=["puma", "puma-differences", "pendulum", "pendulum-differences"])
def test_lagrangian_curvature_matches_the_kinematic_hessian(robot):
    rng = np.random.default_rng(3)
    n, m = robot.n_joints, robot.task_dim
    Q, lam, D = rng.uniform(-1, 1, (4, n)), rng.normal(size=(4, m)), rng.normal(size=(4, n, 2))
    H = np.einsum("bj,bjkl->bkl", lam, kinematic_hessian(robot, Q))
    assert np.allclose(lagrangian_curvature(robot, Q, robot.jacobian(Q), lam, D), H @ D, atol=1e-6)


@dataclasses.dataclass(frozen=True)
class Geared(rik.PlanarPendulum):
    """The pendulum behind a 2:1 gear, k(q) = pendulum(2q): it inherits a weighted_hessian
    that belongs to other kinematics."""

    def fk(self, q):
        return super().fk(2 * np.asarray(q, dtype=float))

    def jacobian(self, q):
        return 2 * super().jacobian(2 * np.asarray(q, dtype=float))


def test_a_subclass_that_redefines_the_jacobian_gets_differences():
    robot, rng = Geared(), np.random.default_rng(5)
    Q, lam = rng.uniform(-1, 1, (4, 3)), rng.normal(size=(4, 2))
    differences = np.einsum("bj,bjkl->bkl", lam, kinematic_hessian(robot, Q))
    assert np.allclose(lagrangian_hessian(robot, Q, lam), differences, atol=1e-6)
    assert not np.allclose(robot.weighted_hessian(Q, lam), differences, atol=1e-2)  # the inherited one


def test_a_weighted_hessian_of_the_wrong_shape_is_an_error():
    class Stacked(WithoutHessian):  # returns the m Hessians, not their weighted sum
        def weighted_hessian(self, q, w):
            return kinematic_hessian(self._robot, q)

    Q, lam = np.zeros((4, 6)), np.ones((4, 3))
    with pytest.raises(ValueError, match=r"weighted_hessian gave shape \(4, 3, 6, 6\)"):
        lagrangian_hessian(Stacked(rik.Puma()), Q, lam)


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_analytic_hessians_give_the_optimum_of_differences(solved, key):
    st, warm, best = solved[key]
    differences = optimal_loop(WithoutHessian(st.robot), st.path, st.q0, warm=warm)
    assert differences.iterations == best.iterations
    assert np.abs(differences.q - best.q).max() < 1e-9


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_agrees_with_ipopt(solved, key):
    st, warm, best = solved[key]
    q, info = ipopt_loop(st.robot, st.path, st.q0, warm)
    assert info["status"] == "Solve_Succeeded"
    # the claim: the same optimum to 0.01° of length (we see 1e-7°)
    assert abs(trajectory_length(q) - best.length_deg) < 0.01
    # the same nodes to 1e-6 rad, as for two SQP runs above: both solvers stop at KKT
    # tolerances that leave the nodes at most ~2e-8 apart (the PUMA's Path 2; 1e-13 elsewhere)
    assert np.abs(q - best.q).max() < 1e-6


def test_kkt_matrix_is_banded_and_symmetric(solved):
    st, warm, best = solved[("puma", 1)]
    Q = best.q[1:-1]
    lam = np.random.default_rng(0).normal(size=(len(Q), 3))
    H = 4 * np.eye(6) + np.einsum("bj,bjkl->bkl", lam, kinematic_hessian(st.robot, Q))
    A = kkt_matrix(H, st.robot.jacobian(Q)).tocsr()
    assert abs(A - A.T).max() < 1e-12
    coo = A.tocoo()
    assert np.abs(coo.row - coo.col).max() <= 6 + 3  # within n + m of the diagonal: O(N) solve


def test_kinematic_hessian_matches_second_differences():
    r = rik.Puma()
    q = np.random.default_rng(4).uniform(-1, 1, (3, 6))
    H = kinematic_hessian(r, q)
    h = 1e-4
    i, j = 1, 3
    ei, ej = np.eye(6)[i] * h, np.eye(6)[j] * h
    second = (r.fk(q + ei + ej) - r.fk(q + ei - ej) - r.fk(q - ei + ej) + r.fk(q - ei - ej)) / (4 * h * h)
    assert np.allclose(H[:, :, i, j], second, atol=1e-6)


def test_solve_optimal_on_a_users_path(tmp_path):
    s = np.linspace(0, 1, 13)
    pts = np.c_[1.2 + 0.5 * np.cos(2 * np.pi * s), 1.0 + 0.3 * np.sin(2 * np.pi * s)]
    f = tmp_path / "e.csv"
    f.write_text("x,y\n" + "\n".join(f"{x:.6f},{y:.6f}" for x, y in pts) + "\n")
    path = rik.read_path_csv(f)
    st, _ = rik.core.setups.user_setup(rik.PlanarPendulum(), path)
    best = rik.solve(st.robot, path, st.q0, "optimal")
    assert best.closed and best.info["kkt_residual"] < 1e-9


def test_iteration_cap_is_reported():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(OptimalError, match="KKT residual"):
        optimal_loop(st.robot, st.path, st.q0, OptimalOptions(levels=5, sqp_max_iter=1))


@pytest.mark.parametrize("width", [1, 3])  # the pendulum's blocks (tridiagonal) and the PUMA's
def test_banded_cholesky_solve_is_solveh_banded(width):
    from scipy.linalg import solveh_banded

    from rik.beyond.optimal import banded_cholesky_solve

    rng = np.random.default_rng(width)
    size, u = 60, 2 * width - 1
    ab = rng.normal(size=(u + 1, size))
    ab[u] = 4.0 * (u + 1) + np.abs(ab[u])  # diagonally dominant: positive definite
    rhs = rng.normal(size=size)
    kept = ab.copy(), rhs.copy()
    x = banded_cholesky_solve(ab, rhs)
    assert np.array_equal(x, solveh_banded(ab, rhs, check_finite=False))
    assert np.array_equal(ab, kept[0]) and np.array_equal(rhs, kept[1])  # inputs untouched
    ab[u, 5] = -1.0  # not positive definite: the SQP falls back to the full KKT step
    with pytest.raises(np.linalg.LinAlgError, match="not positive definite"):
        banded_cholesky_solve(ab, rhs)


@pytest.mark.parametrize("robot", ["pendulum", "puma"])
@pytest.mark.parametrize("grid", [{"levels": 1}, {"intervals": 2}, {"intervals": 3}])
def test_the_coarsest_grids_the_options_accept_give_a_loop(robot, grid):
    # one inner node: its reduced system is 1 x 1 on the pendulum (LAPACK's tridiagonal
    # wrapper refused an empty off-diagonal)
    st = rik.paper_setup(robot, 1)
    loop = st.solve("optimal", **grid)
    assert loop.closed and loop.n_points == rik.OptimalOptions(**grid).n_intervals + 1
    assert loop.max_node_error <= st.tol and loop.info["kkt_residual"] < 1e-9


def test_a_loose_kkt_tol_cannot_return_nodes_off_the_path():
    st = rik.paper_setup("pendulum", 2)
    with pytest.raises(OptimalError, match=r"with a node 0\.1\d* off the path, not within "
                                           r"the tolerance 0\.001; lower kkt_tol"):
        st.solve("optimal", levels=5, kkt_tol=1.0)
    loop = st.solve("optimal", levels=5, kkt_tol=1e-3)  # loose, but its nodes are on the path
    assert loop.max_node_error < st.tol


def test_an_optimal_node_exactly_at_the_tolerance_is_not_within_it(monkeypatch):
    # Newton stops only below the tolerance (err < tol); the optimal loop accepted err == tol
    import rik.beyond.optimal as optimal

    made = optimal.make_loop

    def at_tol(*args, **kwargs):
        loop = made(*args, **kwargs)
        loop.max_node_error = 1e-3
        return loop

    monkeypatch.setattr(optimal, "make_loop", at_tol)
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(OptimalError, match=r"with a node 0\.001 off the path, not within"):
        st.solve("optimal", levels=3)


def test_the_optimal_loop_s_progress_ends_complete():
    # the SQP converges long before its iteration cap: its progress still ends at done = total
    st = rik.paper_setup("pendulum", 1)
    calls = []
    rik.solve(st.robot, st.path, st.q0, "optimal", levels=4,
              progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1][0] == calls[-1][1] and all(d <= t for d, t in calls)


def test_a_warm_loop_given_refuses_the_settings_of_the_warm_start_it_replaces(solved):
    # they were accepted and ignored: the same optimum whatever they said
    st, warm, _ = solved[("pendulum", 1)]
    for changes in ({"coarse_levels": 2}, {"coarse_step": 0.5}, {"newton": {"decrease": 0.9}}):
        with pytest.raises(rik.OptionError, match="sets the warm start, and warm= gives it"):
            optimal_loop(st.robot, st.path, st.q0, OptimalOptions.from_dict(changes), warm=warm)
    # what the SQP itself reads is taken: the tolerance of q(0) on x(0), the KKT residual
    loop = optimal_loop(st.robot, st.path, st.q0, {"kkt_tol": 1e-8, "tol": 5e-4}, warm=warm)
    assert loop.info["kkt_residual"] < 1e-8


def test_a_warm_loop_of_one_class_leaves_the_warm_start_settings_to_the_other_classes():
    # round the base, 'best' also computes the class without the turn, from a warm start of
    # its own that reads coarse_levels: refusing it there refused an option that was read
    from rik.core.setups import start_on_path

    arm = rik.PlanarPendulum()
    ring = rik.make_path(1, center=(0.0, 0.0, 0.0), radius=1.5, dim=2)
    q0 = start_on_path(arm, ring)
    warm = rik.solve(arm, ring, q0, "scheme2", levels=5, winding="path")
    loop = optimal_loop(arm, ring, q0, OptimalOptions(levels=5, coarse_levels=2), warm=warm)
    assert [c["winding"] for c in loop.info["winding_classes"]] == ["path", "none"]
    with pytest.raises(rik.OptionError, match="'coarse_levels': it sets the warm start"):
        optimal_loop(arm, ring, q0, OptimalOptions(levels=5, coarse_levels=2, winding="path"),
                     warm=warm)


def test_the_sqp_convexifies_a_step_away_from_a_minimum(monkeypatch):
    # six of the 78 starts of the book's Path 2 scan (15° apart, 33 nodes) stalled at a KKT
    # residual of 0.04-0.06 however many iterations: ZᵀHZ was not positive definite, the full
    # KKT step went uphill for the merit function and the line search cut it to nothing. Start
    # 17: an independent SLSQP finds a loop of 351.2° there
    from rik.beyond import optimal
    from rik.beyond.start import self_motion_curve

    st = rik.paper_setup("pendulum", 2)
    q0 = self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=15.0)[17]
    shifts = []
    reduced = optimal.reduced_step

    def spy(*args, **kwargs):
        shifts.append(args[7] if len(args) > 7 else kwargs.get("shift", 0.0))
        return reduced(*args, **kwargs)

    monkeypatch.setattr(optimal, "reduced_step", spy)
    loop = rik.solve(st.robot, st.path, q0, "optimal", levels=5)
    assert any(s > 0 for s in shifts)  # a convexified step was taken on the way
    assert loop.info["kkt_residual"] < 1e-9 and loop.length_deg == pytest.approx(351.2, abs=0.05)
    band = rik.solve(st.robot, st.path, q0, "scheme2", levels=5)
    assert loop.energy < band.energy  # least energy: below the elastic band's loop
    assert np.abs(st.robot.fk(loop.q) - st.path(loop.s)).max() < 1e-9


def test_fallback_step_takes_the_smallest_shift_that_makes_the_step_positive_definite(
        monkeypatch):
    from rik.beyond import optimal

    tried = []

    def reduced(robot, Q, J, lam, g, c, basis, shift=0.0):
        tried.append(shift)
        if shift < optimal.CONVEXIFY_SHIFTS[2]:
            raise np.linalg.LinAlgError("not positive definite")
        return "step", shift

    monkeypatch.setattr(optimal, "reduced_step", reduced)
    assert optimal.fallback_step(None, None, None, None, None, None, ("pinv", "Z"), None, 1) == (
        "step", optimal.CONVEXIFY_SHIFTS[2])
    assert tried == list(optimal.CONVEXIFY_SHIFTS[:3])
    # no basis (a Jacobian lost rank): the full KKT matrix
    monkeypatch.setattr(optimal, "full_kkt_step", lambda *a: "full")
    assert optimal.fallback_step(None, None, None, None, None, None, None, None, 1) == "full"
