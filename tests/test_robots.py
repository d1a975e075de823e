"""Kinematics: analytic Jacobians, batching, the paper's initial configurations."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import rik
from rik import paper
from rik.core.setups import TOL_SCALE
from rik.tolerances import TOLERANCES

ROBOTS = [rik.PlanarPendulum(), rik.PlanarPendulum((0.5, 1.2, 0.7)), rik.Puma()]


def numeric_jacobian(robot, q, h=1e-6):
    cols = [(robot.fk(q + h * e) - robot.fk(q - h * e)) / (2 * h) for e in np.eye(robot.n_joints)]
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: f"{r.name}")
@settings(max_examples=50, deadline=None)
@given(data=st.data())
def test_jacobian_matches_central_differences(robot, data):
    q = data.draw(arrays(float, (robot.n_joints,), elements=st.floats(-np.pi, np.pi)))
    # central differences are exact to O(h²) ≈ 1e-12; 1e-7 leaves room for rounding
    assert np.allclose(robot.jacobian(q), numeric_jacobian(robot, q), atol=1e-7)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: f"{r.name}")
@settings(max_examples=50, deadline=None)
@given(data=st.data())
def test_weighted_hessian_is_the_jacobian_of_the_weighted_jacobian(robot, data):
    q = data.draw(arrays(float, (robot.n_joints,), elements=st.floats(-np.pi, np.pi)))
    w = data.draw(arrays(float, (robot.task_dim,), elements=st.floats(-10, 10)))
    h = 1e-6  # central differences of the analytic Jᵀw, column by column: O(h²) exact
    cols = [(robot.jacobian(q + h * e) - robot.jacobian(q - h * e)).T @ w / (2 * h)
            for e in np.eye(robot.n_joints)]
    assert np.allclose(robot.weighted_hessian(q, w), np.stack(cols, axis=-1), atol=1e-6)


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_weighted_hessian_is_batched(robot):
    rng = np.random.default_rng(2)
    q, w = rng.uniform(-3, 3, (4, 5, robot.n_joints)), rng.normal(size=(4, 5, robot.task_dim))
    H = robot.weighted_hessian(q, w)
    assert H.shape == (4, 5, robot.n_joints, robot.n_joints)
    assert np.allclose(H[2, 3], robot.weighted_hessian(q[2, 3], w[2, 3]))
    # one weight vector for every configuration, and one configuration for every weight vector
    assert np.allclose(robot.weighted_hessian(q, w[1, 2])[3, 4], robot.weighted_hessian(q[3, 4], w[1, 2]))
    assert np.allclose(robot.weighted_hessian(q[0, 1], w)[2, 3], robot.weighted_hessian(q[0, 1], w[2, 3]))


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_weighted_hessian_refuses_weights_of_the_wrong_size(robot):
    q = np.zeros((5, robot.n_joints))
    with pytest.raises(ValueError, match=f"need {robot.task_dim} task components"):
        robot.weighted_hessian(q, np.ones(robot.task_dim + 1))
    with pytest.raises(ValueError, match="do not broadcast"):
        robot.weighted_hessian(q, np.ones((4, robot.task_dim)))
    with pytest.raises(ValueError, match="joint angles"):
        robot.weighted_hessian(np.zeros(robot.n_joints + 1), np.ones(robot.task_dim))


@pytest.mark.parametrize("robot", ROBOTS, ids=lambda r: r.name)
def test_batched_evaluation_equals_one_by_one(robot):
    q = np.random.default_rng(1).uniform(-3, 3, (4, 5, robot.n_joints))
    x, J = robot.fk(q), robot.jacobian(q)
    assert x.shape == (4, 5, robot.task_dim) and J.shape == (4, 5, robot.task_dim, robot.n_joints)
    assert np.allclose(x[2, 3], robot.fk(q[2, 3])) and np.allclose(J[1, 4], robot.jacobian(q[1, 4]))
    pts = robot.link_points(q)
    assert np.allclose(pts[..., -1, : robot.task_dim], x)  # the last link point is k(q)


def test_pendulum_closed_form():
    r = rik.PlanarPendulum()
    assert np.allclose(r.fk(np.deg2rad([90.0, 0, 0])), [0, 3])
    assert np.allclose(r.fk(np.deg2rad([0, 90.0, 90.0])), [0, 1])


def test_puma_sixth_joint_does_not_move_the_tool():
    r = rik.Puma()
    q = np.random.default_rng(2).uniform(-3, 3, (10, 6))
    assert np.all(r.jacobian(q)[..., 5] == 0)  # eq. (19) has no q6


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_paper_initial_configurations_lie_on_x0(setups, key):
    st_ = setups[key]
    miss = np.linalg.norm(st_.robot.fk(st_.q0) - st_.path(0.0))
    # q0 is printed to 0.01°; that rounding moves the tool by less than the reproduction's
    # q0_miss, in the printed units (the PUMA's are decimetres: 5e-5 m against a measured
    # 3.3e-5 m), which is below the set-up's own Newton tolerance, the printed 0.001
    scale = TOL_SCALE[key[0]]
    assert miss < scale * TOLERANCES["q0_miss"] < st_.tol == scale * paper.NEWTON_TOL


def test_puma_paths_are_the_printed_ones_scaled_by_a_tenth(setups):
    for p in (1, 2):
        st_ = setups[("puma", p)]
        printed = rik.make_path(p, center=paper.PATH_CENTER, radius=paper.PATH_RADIUS)
        assert np.linalg.norm(printed(0.0)) > st_.robot.reach  # the printed circle is out of reach
        assert np.allclose(st_.path(np.linspace(0, 1, 11)), 0.1 * printed(np.linspace(0, 1, 11)))


def test_bad_configurations_are_refused():
    with pytest.raises(ValueError, match="3 joint angles"):
        rik.PlanarPendulum().fk(np.zeros(4))
    with pytest.raises(ValueError, match="positive link lengths"):
        rik.PlanarPendulum((1, -1, 1))
    with pytest.raises(ValueError, match="unknown robot"):
        rik.make_robot("scara")


def test_a_users_robot_is_checked():
    class NotARobot:
        name = "stick"
        n_joints = 2
        task_dim = 2

    with pytest.raises(TypeError, match="fk, jacobian"):
        rik.solve(NotARobot(), rik.make_path(1, dim=2), [0.0, 0.0], "pinv")
    NotARobot.fk = NotARobot.jacobian = lambda self, q: q
    with pytest.raises(ValueError, match="redundant"):
        rik.solve(NotARobot(), rik.make_path(1, dim=2), [0.0, 0.0], "pinv")


def test_robot_constants_are_class_constants_not_arguments():
    assert (rik.PlanarPendulum.n_joints, rik.PlanarPendulum.task_dim) == (3, 2)
    assert (rik.Puma.n_joints, rik.Puma.task_dim) == (6, 3)
    with pytest.raises(TypeError):
        rik.PlanarPendulum(n_joints=5)
    with pytest.raises(TypeError):
        rik.Puma(name="other")


def test_the_puma_s_reach_is_the_wrist_centre_s_plus_the_tool_by_hand():
    r, p = rik.Puma(), paper.PUMA_PARAMETERS
    by_hand = np.hypot(p["d2"], p["a2"] + p["d4"]) + p["d6"]  # eq. (19): wrist centre, then d6
    assert r.reach == pytest.approx(by_hand, rel=1e-12)
    # attained: the approach along the wrist centre's direction (a stretched arm is shorter)
    q = np.array([-0.9783, -0.4380, 1.5708, 1.5708, 0.0860, -1.6231])
    assert np.linalg.norm(r.fk(q)) == pytest.approx(by_hand, rel=1e-9)
    stretched = np.linalg.norm(r.fk(np.array([0, 0, np.pi / 2, 0, 0, 0])))
    assert stretched == pytest.approx(np.hypot(p["d2"], p["a2"] + p["d4"] + p["d6"]), rel=1e-12)
    assert stretched < r.reach
    samples = np.random.default_rng(0).uniform(-np.pi, np.pi, (20000, 6))
    assert np.linalg.norm(r.fk(samples), axis=1).max() <= r.reach


def test_inner_reach_is_a_bound_and_attained():
    # the PUMA: x² + y² = A² + B² with B = d2 + d6 s4 s5; A = 0 at q2 = 0, q3 = −π/2 (a2 = d4),
    # s4 s5 = −1 at q4 = π/2, q5 = −π/2: the tool is d2 − d6 from the z axis
    r, p = rik.Puma(), paper.PUMA_PARAMETERS
    assert r.inner_reach == pytest.approx(p["d2"] - p["d6"], rel=1e-12)
    q = np.array([0.0, 0.0, -np.pi / 2, np.pi / 2, -np.pi / 2, 0.0])
    assert np.hypot(*r.fk(q)[:2]) == pytest.approx(r.inner_reach, rel=1e-9)
    samples = np.random.default_rng(1).uniform(-np.pi, np.pi, (20000, 6))
    assert np.hypot(*r.fk(samples)[:, :2].T).min() >= r.inner_reach
    assert rik.Puma(d6=0.1).inner_reach == 0.0  # a tool longer than the offset reaches the axis
    # the pendulum: a link longer than the other two together, folded back on them
    arm = rik.PlanarPendulum(a=(1.0, 0.3, 0.3))
    assert arm.inner_reach == pytest.approx(0.4, rel=1e-12)
    assert np.linalg.norm(arm.fk(np.array([0.0, np.pi, 0.0]))) == pytest.approx(0.4, rel=1e-12)
    samples = np.random.default_rng(2).uniform(-np.pi, np.pi, (20000, 3))
    assert np.linalg.norm(arm.fk(samples), axis=1).min() >= arm.inner_reach
    assert rik.PlanarPendulum().inner_reach == 0.0 and rik.PlanarPendulum(
        a=(0.3, 1.0, 0.3)).inner_reach == pytest.approx(0.4, rel=1e-12)
