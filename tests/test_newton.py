"""The Newton algorithm, eq. (6), and its step split, eqs. (14)-(17)."""
import numpy as np
import pytest

import rik
from rik import NewtonError, NewtonOptions, newton
from rik.core.newton import admissible
from rik.core.quality import AnchorDistance, NeighbourCoupling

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
    # the reach is 3, so no configuration comes closer than 0.5 (1e-12: rounding only); the
    # stall rule bounds the gain per step, not the distance from that floor (it stops at 0.69,
    # creeping by the stretched arm's singular direction), but every move passes (17) with the
    # pure Newton step lowering the error, so the residual never exceeds the start's error
    assert 0.5 - 1e-12 <= exc.value.residual < np.linalg.norm(PEND.fk(Q) - [3.5, 0.0])


def test_a_tolerance_below_the_rounding_is_named_as_the_cause():
    # the same reachable goal, once to a tolerance double precision meets, once below it
    assert newton(PEND, Q, GOAL, options=NewtonOptions(tol=1e-13)).error[0] < 1e-13
    with pytest.raises(NewtonError, match=r"at the rounding of the coordinates: the tolerance "
                                          r"1e-18 is below what double precision reaches "
                                          r"here; ask for 2.8e-14 or more") as exc:
        newton(PEND, Q, GOAL, options=NewtonOptions(tol=1e-18))
    assert exc.value.residual < 1e-14
    # far above the rounding: the arm ends stretched towards a goal beyond its reach
    with pytest.raises(NewtonError, match=r"at a posture near a singular one \(σ_min\(J\)/‖J‖ "
                                          r"fell from 0.\d+ at the start to .*\): the goal is out "
                                          r"of reach, or steps of at most"):
        newton(PEND, Q, [3.5, 0.0])


def test_a_stall_names_a_near_singular_posture_only_where_j_is_near_singular():
    from rik.core.newton import NEAR_SINGULAR, _stall_reason

    goal = np.array([1.0, 1.0])
    regular = PEND.jacobian(np.deg2rad([30.0, 40.0, 50.0]))
    assert _stall_reason("stop", 0.1, goal, 1e-3, regular).endswith(
        "stop (goal out of reach, or a local minimum of the error)")
    assert _stall_reason("stop", 0.1, goal, 1e-3) == _stall_reason("stop", 0.1, goal, 1e-3,
                                                                   regular, regular)

    def diagonal(r):  # σ_min / ‖J‖_F = r
        return np.diag([1.0, r / np.sqrt(1 - r * r)])

    # the ratio at the stop just below and just above NEAR_SINGULAR times the start's
    for r, near in ((0.99 * NEAR_SINGULAR * 0.3, True), (1.01 * NEAR_SINGULAR * 0.3, False)):
        words = _stall_reason("stop", 0.1, goal, 1e-3, diagonal(r), diagonal(0.3))
        assert ("near a singular one" in words) == near
    # a small ratio where the run started from one as small (a pose task's ρ-scaled rows) is
    # no singularity
    assert "near a singular" not in _stall_reason("stop", 0.1, goal, 1e-3, diagonal(0.01),
                                                  diagonal(0.012))


def test_iteration_cap_raises():
    with pytest.raises(NewtonError, match="no convergence in 5 iterations"):
        newton(PEND, Q, GOAL, options=NewtonOptions(max_iter=5))


def test_damped_pseudo_inverse_near_a_singular_configuration():
    stretched = np.deg2rad([30.0, 0.0, 0.0])  # all links aligned: J has rank 1
    J = PEND.jacobian(stretched)
    Jp, damped = rik.pseudo_inverse(J, singular_threshold=1e-3, damping=1e-4)
    assert damped and np.isfinite(Jp).all()
    lam = 1e-4 * (J ** 2).sum()  # γ relative to ‖J‖² = 14: the links 3, 2, 1 from each joint
    assert (J ** 2).sum() == pytest.approx(14.0)
    assert np.allclose(Jp, J.T @ np.linalg.inv(J @ J.T + lam * np.eye(2)))
    # the run from a singular start still reaches a reachable goal
    r = newton(PEND, stretched, [1.5, 1.5])
    assert r.error[0] < 1e-3 and r.damped[0] >= 1


@pytest.mark.parametrize("bend_deg, damped", [(0.01, True), (0.5, False), (1.0, False)])
def test_damping_starts_near_a_singular_configuration_at_the_default_threshold(bend_deg, damped):
    # the smallest singular value of J at q = (30°, bend, 0) is 0.0104·bend/° (to 1 % up to
    # 1°) and ‖J‖ = √14 = 3.74: 1.04e-4 at 0.01°, below the default threshold 1e-3·‖J‖ =
    # 3.7e-3 although det(JJᵀ) = 1.5e-7 > 0; 5.2e-3 at 0.5° and 1.04e-2 at 1°, above it
    q = np.deg2rad([30.0, bend_deg, 0.0])
    J = PEND.jacobian(q)
    sigma = np.linalg.svd(J, compute_uv=False)[-1]
    assert np.isclose(sigma, 0.0104 * bend_deg, rtol=0.01)
    assert np.isclose(np.linalg.norm(J), np.sqrt(14.0), rtol=1e-3)
    assert (sigma < NewtonOptions().singular_threshold * np.linalg.norm(J)) == damped
    # a goal 2e-3 from k(q) along J's range: one Newton step, damped or not, reaches it
    u = np.linalg.svd(J)[0][:, 0]
    out = newton(PEND, q, PEND.fk(q) + 2e-3 * u)
    assert out.iterations[0] == 1 and out.error[0] < 1e-3
    assert out.damped[0] == int(damped)


def test_condition_17_separates_c_from_half_of_it():
    # e = 1 and the Newton step's e_0 = 0.5: with c = 0.5 a candidate must beat
    # 1 − 0.5·(1 − 0.5) = 0.75 (c/2 would let anything below 0.875 pass); all exact in binary
    got = admissible(np.array(1.0), np.array([0.5, 0.74, 0.75, 0.8, 0.875]), 0.5)
    assert got.tolist() == [True, True, False, False, False]
    # with c = 0.25 the bar is 1 − 0.25·0.5 = 0.875
    got = admissible(np.array(1.0), np.array([0.5, 0.74, 0.75, 0.8, 0.875]), 0.25)
    assert got.tolist() == [True, True, True, True, False]
    # batched over goals: e = (1, 2), e_0 = (0.6, 1.0); bars 0.8 and 1.5 with c = 0.5
    got = admissible(np.array([1.0, 2.0]), np.array([[0.6, 1.0], [0.79, 1.49], [0.85, 1.6]]), 0.5)
    assert got.tolist() == [[True, True], [True, True], [False, False]]


def test_condition_17_refuses_every_candidate_when_the_newton_step_raises_the_error():
    # e_0 = 1.05 > e = 1: the bar e − c(e − e_0) = 1.025 would admit 0.9 and 0.95, but with
    # c > 0 the Newton step must itself lower the error, so nothing moves (Δ is halved)
    assert admissible(np.array(1.0), np.array([1.05, 0.9, 0.95]), 0.5).tolist() == [False] * 3
    # c = 0 is (17) as printed: each candidate on its own
    assert admissible(np.array(1.0), np.array([1.05, 0.9, 0.95]), 0.0).tolist() == [
        False, True, True]


def _central_difference(f, Q, rows, state, h=1e-6):
    cols = []
    for j in range(Q.shape[-1]):
        e = np.zeros(Q.shape[-1])
        e[j] = h
        cols.append((f.value((Q + e)[None], rows, state) - f.value((Q - e)[None], rows, state))[0]
                    / (2 * h))
    return np.stack(cols, axis=-1)


def _qualities():
    rng = np.random.default_rng(7)
    anchors = rng.uniform(-2, 2, (6, 2, 3))
    state = rng.uniform(-2, 2, (6, 3))
    left, right = np.array([-1, 0, 1, 2, 3, 4]), np.array([1, 2, 3, 4, 5, -1])
    out = []
    for squared in (False, True):
        out.append((AnchorDistance(anchors, squared), anchors, state))
        f = NeighbourCoupling(left, right, anchors[:, 0], anchors[:, 1], squared)
        # the anchors of eq. (11): the neighbours' current iterates, or the fixed ends
        a = np.stack([np.where((left >= 0)[:, None], state[np.maximum(left, 0)], anchors[:, 0]),
                      np.where((right >= 0)[:, None], state[np.maximum(right, 0)], anchors[:, 1])],
                     axis=1)
        out.append((f, a, state))
    return out


@pytest.mark.parametrize("f, anchors, state", _qualities(),
                         ids=["eq10", "eq11", "eq10-squared", "eq11-squared"])
def test_quality_value_and_gradient_are_eqs_10_11_and_its_central_difference(f, anchors, state):
    rng = np.random.default_rng(8)
    Q = rng.uniform(-2, 2, (6, 3))
    rows = np.arange(6)
    d = np.linalg.norm(Q[:, None] - anchors, axis=-1)
    assert d.min() > 0.1  # away from the anchors, where ‖q − q_a‖ is not differentiable
    want = (d ** 2 if f.squared else d).sum(-1)
    assert np.allclose(f.value(Q[None], rows, state)[0], want, rtol=1e-14, atol=0)
    G = f.gradient(Q, rows, state)
    # h = 1e-6: truncation ~h²/d² < 1e-10 and rounding ~1e-16·f/h ~ 1e-9 with f of order 10
    assert np.abs(_central_difference(f, Q, rows, state) - G).max() < 1e-6
    if not f.squared:  # a sum of two unit vectors
        assert (np.linalg.norm(G, axis=-1) <= 2 + 1e-12).all()


def test_pseudo_inverse_is_moore_penrose_off_singularities():
    J = rik.Puma().jacobian(np.deg2rad([10, 50, -60, 30, 40, 0.0]))
    Jp, damped = rik.pseudo_inverse(J)
    assert not damped and np.allclose(Jp, np.linalg.pinv(J))


def test_options_are_checked():
    with pytest.raises(ValueError, match="decrease"):
        NewtonOptions(decrease=1.0)
    with pytest.raises(ValueError, match="step"):
        NewtonOptions(step=0)


def test_damped_pseudo_inverse_of_an_exactly_singular_pose_jacobian():
    # a 6 x 7 Jacobian whose JJᵀ is exactly singular (four aligned z axes, as in a straight
    # arm's pose task): m > 3 leaves the closed forms, and numpy's inverse raised
    # LinAlgError("Singular matrix") instead of handing the row to the damped inverse
    J = np.zeros((6, 7))
    J[5, [0, 2, 4, 6]] = 1.0  # the z rotations, all about one axis
    J[0, [1, 3, 5]] = [0.5, 0.3, 0.1]  # y rotations move the tip along x ...
    J[4, [1, 3, 5]] = 1.0  # ... and turn it about y: rank 3, JJᵀ singular
    Jp, damped = rik.pseudo_inverse(J)
    assert damped and np.isfinite(Jp).all()
    gamma = NewtonOptions().damping * (J ** 2).sum()  # Jᵀ(JJᵀ + γ‖J‖²I)⁻¹
    assert np.allclose(Jp, J.T @ np.linalg.inv(J @ J.T + gamma * np.eye(6)))
    # in a batch, the regular rows keep the exact J# = Jᵀ(JJᵀ)⁻¹
    regular = np.eye(6, 7)
    Jp2, damped2 = rik.pseudo_inverse(np.stack([regular, J]))
    assert damped2.tolist() == [False, True]
    assert np.allclose(Jp2[0], np.linalg.pinv(regular)) and np.isfinite(Jp2).all()


def test_pose_start_from_a_straight_arm(tmp_path):
    pytest.importorskip("pinocchio")
    from rik.beyond.posepath import read_arm_path_csv
    links = "".join(f'<link name="a{i}"/>' for i in range(1, 8))
    axes = ["0 0 1", "0 1 0"] * 3 + ["0 0 1"]
    joints = "".join(
        f'<joint name="q{i}" type="revolute"><parent link="{"base" if i == 1 else f"a{i - 1}"}"/>'
        f'<child link="a{i}"/><origin xyz="0 0 0.2"/><axis xyz="{axes[i - 1]}"/>'
        f'<limit lower="-2.8" upper="2.8" effort="1" velocity="1"/></joint>' for i in range(1, 8))
    urdf = tmp_path / "straight7.urdf"
    urdf.write_text(f'<robot name="straight7"><link name="base"/>{links}<link name="flange"/>'
                    f'{joints}<joint name="f" type="fixed"><parent link="a7"/>'
                    f'<child link="flange"/><origin xyz="0 0 0.08"/></joint></robot>')
    arm = rik.UrdfRobot.from_urdf(str(urdf), "flange", "pose")  # neutral q = 0: straight up
    J = arm.jacobian(arm.neutral)
    assert np.linalg.matrix_rank(J @ J.T) < 6
    csv = tmp_path / "pose.csv"
    t = np.linspace(0, 2 * np.pi, 13)
    rows = [f"0.5,{0.15 * np.cos(a):.6f},{0.6 + 0.15 * np.sin(a):.6f},0,0.7071068,0,0.7071068"
            for a in t]
    csv.write_text("x,y,z,qx,qy,qz,qw\n" + "\n".join(rows) + "\n")
    path = read_arm_path_csv(str(csv), "pose")
    st, found = rik.user_setup(arm, path)  # raised LinAlgError: Singular matrix
    assert found and np.linalg.norm(arm.task_error(path(0.0), arm.fk(st.q0))) < 1e-3


@pytest.mark.parametrize("full_step", [True, False])
def test_each_step_with_null_space_optimisation_evaluates_k_at_every_candidate(full_step):
    # eq. (16)'s n_search candidates are each an evaluation of k, besides the one at the start;
    # the record holds every round of candidates, a step refused by (17) included
    options = NewtonOptions(full_step=full_step)
    f = AnchorDistance(np.stack([Q, Q + 0.3])[None])
    r = newton(PEND, Q, GOAL, quality=f, options=options, record=True)
    rounds = len(r.path) - 1
    assert rounds >= r.iterations[0] > 10
    assert r.fk_evals == 1 + options.n_search * rounds


class Wavy:
    """A 2-joint arm with a 1-D task, k(q) = q1 + a sin(w q1): its slope 1 + a w cos(w q1)
    dips to 1 − a w once every 2π/w of q1; q2 does not move the tip."""

    name, n_joints, task_dim = "wavy", 2, 1

    def __init__(self, a, w):
        self.a, self.w = a, w

    def fk(self, q):
        q = np.asarray(q, dtype=float)
        return (q[..., 0] + self.a * np.sin(self.w * q[..., 0]))[..., None]

    def jacobian(self, q):
        q = np.asarray(q, dtype=float)
        slope = 1 + self.a * self.w * np.cos(self.w * q[..., 0])
        return np.stack([slope, 0 * slope], -1)[..., None, :]


def test_a_stall_is_50_low_gain_steps_in_a_row_not_50_in_all():
    # from 0 to 20 at Δ = 0.5° a step: near each dip of the slope (to 0.005) a step gains
    # less than STALL_GAIN of the error, a few steps in a row, hundreds of times in the run
    from rik.core.newton import STALL_GAIN, STALL_WINDOW

    arm, goal = Wavy(0.995 / 20, 20.0), np.array([20.0])
    r = newton(arm, np.zeros(2), goal, options=NewtonOptions(max_iter=5000), record=True)
    assert r.error[0] < NewtonOptions().tol
    e = np.abs(goal[0] - arm.fk(np.array(r.path)[:, 0])[:, 0])
    low = e[1:] > e[:-1] * (1 - STALL_GAIN)
    longest = max(len(run) for run in "".join("x" if v else " " for v in low).split(" "))
    assert low.sum() > STALL_WINDOW > longest > 0


def test_a_refused_full_step_halves_its_own_length_not_the_cap():
    # a slope that swings between 0.1 and 1.9 over 0.003 rad: near the goal the full Newton
    # step, shorter than Δ, overshoots and (17) refuses it; Δ is then half that step's length,
    # as the reference step of the paper's order (newton_step) takes it
    from rik.core.newton import newton_step

    arm, goal = Wavy(0.9 / 2000, 2000.0), np.array([0.05])
    o = NewtonOptions(tol=1e-9)
    batch = newton(arm, np.zeros(2), goal, options=o, record=True)
    q, delta, shortened_refused = np.zeros(2), o.step, 0
    for t in range(1, len(batch.path)):
        q, moved, length = newton_step(arm, q, goal, None, delta, o)
        shortened_refused += (not moved) and length < delta
        delta = o.step if moved else 0.5 * length
        assert np.allclose(q, batch.path[t][0], atol=1e-12), t
    assert shortened_refused >= 1 and batch.error[0] < o.tol


class LinearArm:
    """k(q) = Aq: the least ‖q − a‖ on k(q) = x is a + A#(x − k(a)), exactly."""

    name, n_joints, task_dim = "linear", 3, 2
    A = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 2.0]])

    def fk(self, q):
        return np.asarray(q) @ self.A.T

    def jacobian(self, q):
        return np.broadcast_to(self.A, np.shape(q)[:-1] + (2, 3)).copy()


def test_a_null_space_step_of_rounding_is_no_step():
    from rik.core.newton import GRAD_RTOL, NULL_RTOL, gradient_floor, null_space_step

    J = LinearArm.A
    Jp = np.linalg.pinv(J)
    in_rows = J.T @ np.array([0.3, -0.7])  # ∂f/∂q in the range of Jᵀ: its projection is rounding
    assert 0 < np.linalg.norm(Jp @ J @ in_rows - in_rows) < NULL_RTOL * np.linalg.norm(in_rows)
    assert null_space_step(J, Jp, in_rows).tolist() == [0.0, 0.0, 0.0]
    # at the midpoint of two anchors the gradient's two unit vectors cancel to rounding
    f = AnchorDistance(np.array([[[0.0, 0.0, 0.0], [0.2, 0.4, -0.2]]]))
    mid = np.array([[0.1, 0.2, -0.1]])
    assert f.gradient_scale(mid, np.array([0]), None).tolist() == [2.0]
    two = AnchorDistance(np.array([[[0.0] * 3, [0.2, 0.4, -0.2]]] * 2), squared=True)
    assert two.gradient_scale(np.zeros((2, 3)), np.array([0, 1]), None) == pytest.approx(
        [2 * np.sqrt(0.24)] * 2)  # 2‖q − q_a‖ per anchor; the one q meets adds 0
    floor = gradient_floor(f, mid, np.array([0]), None)
    assert floor.tolist() == [2 * GRAD_RTOL]
    g = 1e-16 * np.array([1.0, 2.0, -1.0])  # such rounding, in the null space
    assert null_space_step(J, Jp, g).any() and not null_space_step(J, Jp, g, floor[0]).any()
    g = np.array([1.0, 2.0, 0.0])  # a real direction is kept, whole
    assert np.array_equal(null_space_step(J, Jp, g, floor[0]), Jp @ J @ g - g)
    nan = null_space_step(J, Jp, np.array([np.nan, 0.0, 0.0]), floor[0])
    assert np.isnan(nan).all()  # a broken gradient is not taken for rounding


class Shifted:
    """f + C: the same gradient, so the same run, whatever C."""

    def __init__(self, base, c):
        self.base, self.c = base, c

    def value(self, q, rows, state):
        return self.base.value(q, rows, state) + self.c

    def gradient(self, q, rows, state):
        return self.base.gradient(q, rows, state)

    def gradient_scale(self, q, rows, state):
        return self.base.gradient_scale(q, rows, state)


@pytest.mark.parametrize("c", [1e10, -1.0])
def test_a_constant_added_to_f_changes_no_node(c):
    st = rik.paper_setup("pendulum", 1)
    qa = st.q0
    qb = newton(st.robot, qa, st.path(0.5), AnchorDistance(np.array([[qa, qa]]))).q
    f = AnchorDistance(np.array([[qa, qb]]))
    start, goal = 0.5 * (qa + qb), st.path(0.25)
    if c < 0:  # the excess length, 0 on the segment between the anchors
        c = -float(f.value(start[None, None], np.array([0]), None)[0, 0])
    plain = newton(st.robot, start, goal, f)
    shifted = newton(st.robot, start, goal, Shifted(f, c))
    assert np.abs(plain.q - shifted.q).max() < 1e-12
    assert shifted.iterations[0] == plain.iterations[0]


def test_a_gradient_that_is_not_finite_stops_newton():
    st = rik.paper_setup("pendulum", 1)

    class Broken(AnchorDistance):
        def gradient(self, q, rows, state):
            return np.full_like(q, np.nan)

    with pytest.raises(NewtonError, match="NaN or infinite point"):
        newton(st.robot, st.q0, st.path(0.25), Broken(np.array([[st.q0, st.q0]])))


def test_newton_on_a_linear_arm_finds_the_least_distance_exactly():
    # f = ‖q − a‖ pulls along the Newton step, whose projection on the null space is rounding:
    # scaled up to a unit step it sent every step 0.43° into noise, 262 iterations, 4e-8° off
    arm, a = LinearArm(), np.array([0.4, 0.3, -0.3])
    goal = arm.fk(a) + np.array([0.5, -0.4])
    r = newton(arm, a, goal, AnchorDistance(np.array([[a, a]])), NewtonOptions(tol=1e-9))
    exact = a + np.linalg.pinv(arm.A) @ (goal - arm.fk(a))
    assert np.abs(r.q - exact).max() < 1e-12
    assert r.iterations[0] < 150


def test_a_node_started_between_its_anchors_does_not_follow_rounding():
    # at q_ini of eq. (8) on the segment between the anchors of eq. (10), ∂f/∂q vanishes to
    # rounding: a change of an anchor by 1e-15 rad moved the node by 0.037° before
    st = rik.paper_setup("pendulum", 1)
    qa = st.q0
    qb = newton(st.robot, qa, st.path(0.5), AnchorDistance(np.array([[qa, qa]]))).q
    nodes = []
    for eps in (0.0, 1e-15, -1e-15, 3e-15):
        anchors = np.array([[qa, qb + [0.0, 0.0, eps]]])
        nodes.append(newton(st.robot, 0.5 * (qa + qb), st.path(0.25), AnchorDistance(anchors)).q)
    assert np.abs(np.ptp(np.array(nodes), axis=0)).max() < 1e-12
