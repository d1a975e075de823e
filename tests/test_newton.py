"""The Newton algorithm, eq. (6), and its step split, eqs. (14)-(17)."""
import numpy as np
import pytest

import rik
from rik import NewtonError, NewtonOptions, newton
from rik.core.quality import AnchorDistance

PEND = rik.PlanarPendulum()
Q = np.deg2rad([10.0, 40.0, 60.0])
GOAL = np.array([0.5, 2.0])


def test_plain_newton_converges_with_capped_steps():
    r = newton(PEND, Q, GOAL, record=True)
    assert r.error[0] < 1e-3
    steps = np.linalg.norm(np.diff(np.array(r.path)[:, 0], axis=0), axis=1)
    assert steps.max() <= np.deg2rad(0.5) + 1e-15  # Δ caps every step
    assert len(steps) == r.iterations[0] and r.fk_evals == 1 + r.iterations[0]


def test_full_step_once_shorter_than_the_cap():
    # a goal very close to k(q): one full Newton step, no 0.5° creeping
    near = PEND.fk(Q) + np.array([1e-3, 0.0])
    r = newton(PEND, Q, near, options=NewtonOptions(tol=1e-6))
    assert r.iterations[0] <= 3


def test_batch_rows_are_independent():
    rng = np.random.default_rng(3)
    qs = rng.uniform(-1, 1, (6, 3)) + np.deg2rad([0, 60, 60])
    goals = np.array([[0.5, 2.0], [1.0, 1.0], [2.0, 0.5], [-1.0, 1.5], [0.2, -2.2], [1.5, 1.5]])
    f = AnchorDistance(np.stack([qs, qs + 0.3], axis=1))
    batch = newton(PEND, qs, goals, quality=f)
    for i in range(len(qs)):
        one = newton(PEND, qs[i:i + 1], goals[i:i + 1],
                     quality=AnchorDistance(f.anchors[i:i + 1]))
        assert np.allclose(one.q[0], batch.q[i], atol=1e-12)
        assert one.iterations[0] == batch.iterations[i]


def test_null_space_optimisation_lowers_f_and_still_converges():
    anchor = np.deg2rad([0.0, 90.0, 0.0])
    f = AnchorDistance(anchor[None, None, :])
    plain = newton(PEND, Q, GOAL)
    opt = newton(PEND, Q, GOAL, quality=f)
    assert opt.error[0] < 1e-3
    dist = lambda q: np.linalg.norm(q - anchor)  # noqa: E731
    assert dist(opt.q) < dist(plain.q) - 0.3  # 0.89 against 1.38 rad here


def test_step_norm_is_delta_with_optimisation():
    f = AnchorDistance(np.deg2rad([[[0.0, 90.0, 0.0]]]))
    r = newton(PEND, Q, GOAL, quality=f, record=True)
    steps = np.linalg.norm(np.diff(np.array(r.path)[:, 0], axis=0), axis=1)
    assert np.all(steps <= np.deg2rad(0.5) + 1e-12)  # eq. (16): ‖ξ₁Δq¹ + ξ₂Δq²‖ = Δ
    assert np.isclose(steps[0], np.deg2rad(0.5))


def test_unreachable_goal_raises_and_names_the_goal():
    with pytest.raises(NewtonError, match=r"goal \(3.5, 0\).*residual") as exc:
        newton(PEND, Q, [3.5, 0.0])
    assert exc.value.residual > 0.4  # it stopped about 0.5 short of the goal


def test_iteration_cap_raises():
    with pytest.raises(NewtonError, match="no convergence in 5 iterations"):
        newton(PEND, Q, GOAL, options=NewtonOptions(max_iter=5))


def test_damped_pseudo_inverse_near_a_singular_configuration():
    stretched = np.deg2rad([30.0, 0.0, 0.0])  # all links aligned: J has rank 1
    J = PEND.jacobian(stretched)
    Jp, damped = rik.pseudo_inverse(J, singular_threshold=1e-3, damping=1e-4)
    assert damped and np.isfinite(Jp).all()
    lam = 1e-4
    assert np.allclose(Jp, J.T @ np.linalg.inv(J @ J.T + lam * np.eye(2)))
    # the run from a singular start still reaches a reachable goal
    r = newton(PEND, stretched, [1.5, 1.5])
    assert r.error[0] < 1e-3 and r.damped[0] >= 1


def test_pseudo_inverse_is_moore_penrose_off_singularities():
    J = rik.Puma().jacobian(np.deg2rad([10, 50, -60, 30, 40, 0.0]))
    Jp, damped = rik.pseudo_inverse(J)
    assert not damped and np.allclose(Jp, np.linalg.pinv(J))


def test_options_are_checked():
    with pytest.raises(ValueError, match="decrease"):
        NewtonOptions(decrease=1.0)
    with pytest.raises(ValueError, match="step"):
        NewtonOptions(step=0)
