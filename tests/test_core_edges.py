"""The core at its edges: the options' bounds, Newton's caps, screen and NaN, the closed-form
small linear algebra against numpy.linalg, the coupled batch, progress, winding ties."""
import numpy as np
import pytest

import rik
from rik import NewtonError, NewtonOptions, newton
from rik.core import smalllinalg
from rik.core.band import StartError, check_start, coupled_quality
from rik.core.newton import pseudo_inverse
from rik.core.options import MAX_LEVELS, MAX_SEARCH, OptionError, Scheme2Options

PEND = rik.PlanarPendulum()
Q = np.deg2rad([10.0, 40.0, 60.0])
GOAL = np.array([0.5, 2.0])


# --- options: bounds and refusals ------------------------------------------------------------

def test_n_search_needs_two_candidates():
    assert NewtonOptions(n_search=2).n_search == 2
    with pytest.raises(OptionError, match="n_search must be >= 2"):
        NewtonOptions(n_search=1)


def test_min_step_equal_to_step_is_refused():
    with pytest.raises(OptionError, match="min_step must be smaller than step"):
        NewtonOptions(step=0.01, min_step=0.01)


def test_upper_bounds_are_inclusive():
    assert NewtonOptions(n_search=MAX_SEARCH).n_search == MAX_SEARCH
    assert NewtonOptions(singular_threshold=0.999).singular_threshold == 0.999
    with pytest.raises(OptionError, match=r"singular_threshold is a fraction of ‖J‖ and must lie "
                                          r"in \(0, 1\), got 1"):
        NewtonOptions(singular_threshold=1)
    assert Scheme2Options(levels=MAX_LEVELS).levels == MAX_LEVELS


def test_an_empty_winding_class_is_refused():
    with pytest.raises(OptionError, match="winding must be"):
        Scheme2Options(winding=())


# --- the damped pseudo-inverse's screen ------------------------------------------------------------------

def test_small_trace_does_not_pass_the_screen():
    # σ_min = 3e-4 < 1e-3·‖J‖ = 3.16e-4 while tr(JJᵀ) = 0.1: the screen det ≥ thr²·tr^m (from
    # λ_min ≥ det/tr^(m−1)) must not be loosened to det ≥ thr²·tr^(m+1)
    J = np.array([[np.sqrt(0.1), 0.0, 0.0], [0.0, 3e-4, 0.0]])
    _, damped = pseudo_inverse(J)
    assert bool(damped)
    _, damped = pseudo_inverse(np.array([[np.sqrt(0.1), 0.0, 0.0], [0.0, 3.2e-4, 0.0]]))
    assert not bool(damped)


def test_the_damped_pseudo_inverse_does_not_depend_on_the_unit_of_length():
    # a batch of regular, near-singular (0.01° from stretched) and singular Jacobians: scaled
    # by c, J# scales by 1/c and the same rows are damped (an absolute threshold damped every
    # row of a millimetre arm, and a damping γ in length² swamped its JJᵀ)
    qs = np.deg2rad([[30.0, 40.0, 50.0], [30.0, 0.01, 0.0], [30.0, 0.0, 0.0]])
    J = PEND.jacobian(qs)
    Jp, damped = pseudo_inverse(J)
    assert damped.tolist() == [False, True, True]
    for c in (1e-3, 1e3):
        Jc, dc = pseudo_inverse(c * J)
        assert dc.tolist() == damped.tolist()
        assert np.abs(Jc * c - Jp).max() < 1e-12 * np.abs(Jp).max()  # rounding only


def test_a_zero_jacobian_is_damped_to_a_zero_inverse():
    Jp, damped = pseudo_inverse(np.zeros((2, 2, 3)))
    assert damped.tolist() == [True, True] and np.array_equal(Jp, np.zeros((2, 3, 2)))


@pytest.mark.parametrize("method", ["pinv", "scheme1", "scheme2", "rmp"])
def test_an_arm_a_thousand_times_smaller_gives_the_same_loop(method):
    # the paper's pendulum and Path 1, links, path and tolerance times 1e-3: the loop was up to
    # 0.58° off (pinv: 44 196 Newton iterations instead of 596), every J# damped
    st = rik.paper_setup("pendulum", 1)
    q0 = rik.core.setups.start_on_path(st.robot, st.path, guess=st.q0)
    small = rik.PlanarPendulum(tuple(1e-3 * a for a in st.robot.a))
    path = rik.make_path(1, center=(1e-3, 1e-3, 0.0), radius=0.9e-3, dim=2)
    one = rik.solve(st.robot, st.path, q0, method, tol=1e-3)
    other = rik.solve(small, path, q0, method, tol=1e-6)
    assert other.iterations == one.iterations
    assert np.abs(other.q - one.q).max() < 1e-10


# --- the Newton iteration: caps, step rules, NaN --------------------------------------------------

def test_max_iter_allows_exactly_max_iter_steps():
    n = int(newton(PEND, Q, GOAL).iterations[0])
    assert newton(PEND, Q, GOAL, options=NewtonOptions(max_iter=n)).iterations[0] == n
    with pytest.raises(NewtonError, match=f"no convergence in {n - 1} iterations"):
        newton(PEND, Q, GOAL, options=NewtonOptions(max_iter=n - 1))


class NanAt:
    """The pendulum with a kinematics that returns NaN (a broken model)."""

    name, n_joints, task_dim = "nan-pendulum", 3, 2

    def fk(self, q):
        return np.full(np.shape(q)[:-1] + (2,), np.nan)

    def jacobian(self, q):
        return PEND.jacobian(q)


def test_a_nan_error_at_the_start_is_not_converged():
    with pytest.raises(NewtonError, match="not finite"):
        newton(NanAt(), Q, GOAL)


def test_check_start_refuses_a_nan_image_of_q0():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(StartError, match="not on the start"):
        check_start(NanAt(), st.path, st.q0, 1e-3)


# --- small linear algebra against numpy.linalg ----------------------------------------------------

def _symmetric(rng, batch, m, definite=True):
    A = rng.normal(size=(batch, m, m))
    return A @ np.swapaxes(A, -1, -2) + 0.1 * np.eye(m) if definite else A + np.swapaxes(A, -1, -2)


@pytest.mark.parametrize("m", [2, 3])
@pytest.mark.parametrize("definite", [True, False])
def test_closed_forms_match_numpy(m, definite):
    G = _symmetric(np.random.default_rng(m), 50, m, definite)
    inv, det = smalllinalg.inverse_and_det(G)
    assert np.allclose(inv, np.linalg.inv(G), rtol=1e-8, atol=1e-8)
    assert np.allclose(det, np.linalg.det(G))
    assert np.allclose(smalllinalg.smallest_eigenvalue(G), np.linalg.eigvalsh(G)[:, 0], atol=1e-9)


def test_fallback_inverts_a_negative_determinant_beside_a_singular_matrix():
    G = np.stack([np.diag([1.0, 1.0, 1.0, 0.0]), np.diag([-1.0, 2.0, 3.0, 4.0])])
    inv, det = smalllinalg.inverse_and_det(G)
    assert np.isnan(inv[0]).all() and np.allclose(inv[1], np.linalg.inv(G[1]))
    assert det[0] == 0.0 and np.isclose(det[1], -24.0)


# --- the coupled batch, the tracker's progress, the path's size ---------------------------------

def test_coupled_nodes_must_run_as_one_batch():
    fixed = np.zeros((2, 3))
    quality = coupled_quality([-1, 0], [1, -1], fixed, fixed, Scheme2Options())
    quality(np.array([0, 1]))
    with pytest.raises(ValueError, match="one batch"):
        quality(np.array([0]))


def test_tracker_reports_its_last_goal_on_any_grid():
    st = rik.paper_setup("pendulum", 1)
    seen = []
    rik.solve(st.robot, st.path, st.q0, "pinv", grid=7, progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (7, 7)


def test_solve_refuses_a_path_a_few_tolerances_across():
    tiny = rik.make_path(1, center=(2.0, 0.5, 0.0), radius=0.003, dim=2)
    q0 = rik.core.setups.start_on_path(PEND, tiny)
    with pytest.raises(rik.core.paths.PathError, match="Newton tolerance"):
        rik.solve(PEND, tiny, q0, "scheme2", levels=2, tol=1e-3)


class Line:
    """One sliding joint along a line: x = q, the smallest arm (n = m = 1)."""

    name, n_joints, task_dim = "line", 1, 1

    def fk(self, q):
        return np.asarray(q, dtype=float)[..., :1].copy()

    def jacobian(self, q):
        return np.ones(np.shape(q)[:-1] + (1, 1))


def test_a_stall_is_called_after_exactly_stall_window_low_gain_moves():
    from rik.core.newton import STALL_GAIN, STALL_WINDOW

    step = NewtonOptions().step  # 1000 away, a step of Δ gains Δ/1000 < STALL_GAIN of the error
    assert step / 1000 < STALL_GAIN
    with pytest.raises(NewtonError, match="stopped decreasing") as info:
        newton(Line(), [0.0], [1000.0])
    assert np.isclose(info.value.q[0], STALL_WINDOW * step, rtol=1e-9)


# --- winding classes on stand-in arms ---------------------------------------------------------

class Axes:
    """A stand-in arm: joint axes fixed in the task frame, some joints sliding."""

    name = "axes"
    winding_axis = ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0))

    def __init__(self, axes, revolute):
        self.axes, self.revolute = np.array(axes, dtype=float), list(revolute)
        self.n_joints = len(revolute)

    def joint_frames(self, q):
        return np.zeros((self.n_joints, 3)), self.axes


def test_turning_back_skips_a_sliding_joint():
    from rik.core.winding import turning_back_joints

    arm = Axes([[0, 0, 1], [0, 0, -1], [0, 0, 1]], [True, True, False])
    assert turning_back_joints(arm, np.zeros(3)) == [(1, -1)]


def test_turning_back_tie_goes_to_the_joint_nearest_the_tool():
    from rik.core.winding import turning_back_joints

    arm = Axes([[0, 0, 1], [0, 0, 1], [0, 0, 1], [1, 0, 0]], [True] * 4)
    assert turning_back_joints(arm, np.zeros(4)) == [(3, 1), (2, 1)]




def test_scheme2_all_at_once_reports_its_one_step_of_progress():
    st = rik.paper_setup("pendulum", 1)
    for schedule, calls in (("all", [(1, 1)]), ("levels", [(1, 3), (2, 3), (3, 3)])):
        seen = []
        rik.solve(st.robot, st.path, st.q0, "scheme2", levels=3, schedule=schedule,
                  progress=lambda d, t, seen=seen: seen.append((d, t)))
        assert seen == calls
