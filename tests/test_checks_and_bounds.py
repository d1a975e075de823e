"""The bounds and checks at their edges: which Newton stalls are named near-singular, the
inner reach and the start tolerance a robot is asked for, the SQP's convexified steps, the
placement grid, the self-motion curve, the drift's cycles, the sweep's version column, and a
URDF arm's start; each pins a boundary the other tests leave open (an inclusive bound, a
check on the second of two arguments, a count)."""
import numpy as np
import pytest

import rik
from rik.core.newton import NewtonError, newton
from rik.core.setups import ReachError, check_reach


def test_a_min_step_stall_at_a_near_singular_posture_is_named_so():
    # this PUMA run stops in the min_step branch (no step shorter than Δ
    # lowers the error), not after 50 low-gain steps, with σ_min/‖J‖ 1e-9 of its start value
    q = np.array([-0.013747587771044041, 1.003131650744575, -0.5537709633573229,
                  0.3173436502212112, 0.7062023058956727, 0.23750954785524048])
    goal = [-0.009704599901610997, -0.007232095046477114, 0.427297309233525]
    with pytest.raises(NewtonError, match=r"^Newton did not reach goal .*the error stopped "
                                          r"decreasing at a posture near a singular one"):
        newton(rik.Puma(), q, goal)


def test_a_stall_is_named_near_singular_from_a_tenfold_fall():
    # NEAR_SINGULAR is "fell tenfold": a 20-fold fall is named, a 5-fold one not
    from rik.core.newton import _stall_reason

    def diagonal(r):  # σ_min / ‖J‖_F = r
        return np.diag([1.0, r / np.sqrt(1 - r * r)])

    goal = np.array([1.0, 1.0])
    assert "near a singular one" in _stall_reason("stop", 0.1, goal, 1e-3, diagonal(0.3 / 20),
                                                  diagonal(0.3))
    assert "near a singular one" not in _stall_reason("stop", 0.1, goal, 1e-3,
                                                      diagonal(0.3 / 5), diagonal(0.3))


def test_an_inner_reach_is_checked_for_a_robot_that_states_no_reach():
    # check_reach returns early only where the robot states neither bound
    class NoOuter(rik.PlanarPendulum):
        reach = None

    arm = NoOuter(a=(1.0, 0.3, 0.3))
    hole = rik.make_path(1, center=(0.0, 0.0, 0.0), radius=0.2, dim=2)
    with pytest.raises(ReachError, match="too near the base for the pendulum"):
        check_reach(arm, hole)


def test_a_circle_at_the_inner_reach_up_to_rounding_is_accepted():
    # the inner reach's twin of test_robust's rim: the folded arm reaches
    # 0.4 from the base (test_robots), and samples of the circle of radius 0.4 fall below it
    # by rounding alone
    arm = rik.PlanarPendulum(a=(1.0, 0.3, 0.3))
    ring = rik.make_path(1, center=(0.0, 0.0, 0.0), radius=arm.inner_reach, dim=2)
    d = np.linalg.norm(ring(np.arange(1001) / 1000), axis=1)
    assert (d < arm.inner_reach).sum() > 10 and d.min() > arm.inner_reach * (1 - 1e-12)
    check_reach(arm, ring)
    closer = rik.make_path(1, center=(0.0, 0.0, 0.0), radius=arm.inner_reach * (1 - 1e-6),
                           dim=2)
    with pytest.raises(ReachError, match="too near the base"):
        check_reach(arm, closer)


def test_the_z_axis_is_checked_between_the_samples():
    # a spline passing the PUMA's z axis 1e-4 inside d2 - d6 between two samples
    # of s; its 3-D distance from the base has no critical point there, only x² + y² has
    puma = rik.Puma()
    pts = np.array([[-0.4, 0.03, 0.0], [-0.24, 0.03, 0.05], [0.16, 0.03, 0.15],
                    [0.4, 0.03, 0.2], [0.4, 0.5, 0.3], [-0.4, 0.5, 0.1]])
    probe = rik.path_from_points(pts, close=True)
    nearest = np.hypot(*probe(np.linspace(0, 1, 4_000_001))[:, :2].T).min()
    path = rik.path_from_points(pts * (puma.inner_reach * (1 - 1e-4) / nearest), close=True)
    s = np.concatenate([np.arange(1001) / 1000, path.knots])
    assert np.hypot(*path(s)[:, :2].T).min() > puma.inner_reach  # the samples see nothing
    with pytest.raises(ReachError, match="too near the z axis for the puma"):
        check_reach(puma, path)


def test_the_tolerance_a_robot_s_own_start_is_asked_for():
    # START_TOL for a loose tol; for a tol near the rounding of x(0),
    # half of it (a tenth would be below the rounding 64·eps·190 = 2.7e-12, twice that above tol)
    from rik.core.setups import START_TOL, robot_start, start_on_path

    seen = []

    class Own(rik.PlanarPendulum):
        def start_on(self, path, tol=None):
            seen.append(tol)
            return start_on_path(self, path)

    robot_start(Own(), rik.make_path(1, dim=2), tol=1e-3)
    big = Own(a=(300.0, 200.0, 100.0))
    robot_start(big, rik.make_path(1, center=(100.0, 100.0, 0.0), radius=90.0, dim=2),
                tol=3e-13)
    assert seen[0] == START_TOL
    assert seen[1] == pytest.approx(1.5e-13, rel=1e-9, abs=0)


def test_the_start_q0_hint_is_given_for_a_winding_loop_only():
    # a loop on a path that does not wind, whose nodes jump by a turn, is refused
    # by check_loop alone: start='q0' is not the cause, and the refusal must not say it is
    from rik.core.result import make_loop

    st = rik.paper_setup("pendulum", 1)
    loop = st.solve("scheme2", levels=3)
    q = loop.q.copy()
    q[len(q) // 2:, 0] += 2 * np.pi
    with pytest.raises(rik.LoopError) as exc:
        make_loop(st.robot, st.path, loop.s, q, method="scheme2", options={"start": "q0"})
    assert str(exc.value).endswith("so the arm leaves the path inside that segment")
    assert "start='q0'" not in str(exc.value)


def test_every_fallback_step_of_the_final_grid_is_counted_and_a_small_shift_keeps_pace(
        monkeypatch):
    # with the plain reduced step refused at every iterate, each SQP step is
    # a convexified one: fallback_steps counts them all, and the smallest shift 4e-4 (of the
    # energy's curvature 4) is small enough to keep Newton's 4 iterations and its loop (a first
    # shift of 0.4 stalls: 50 iterations, KKT residual 6e-5)
    from rik.beyond import optimal

    st = rik.paper_setup("pendulum", 2)
    plain = rik.solve(st.robot, st.path, st.q0, "optimal", levels=5)
    assert plain.info["fallback_steps"] == 0
    reduced = optimal.reduced_step

    def convexified_only(*args, **kwargs):
        if (args[7] if len(args) > 7 else kwargs.get("shift", 0.0)) == 0.0:
            raise np.linalg.LinAlgError("not positive definite")
        return reduced(*args, **kwargs)

    monkeypatch.setattr(optimal, "reduced_step", convexified_only)
    loop = rik.solve(st.robot, st.path, st.q0, "optimal", levels=5)
    n = plain.info["sqp_iterations"]
    assert loop.info["fallback_steps"] == loop.info["sqp_iterations"] == n
    assert np.abs(loop.q - plain.q).max() < 1e-8


def test_a_circle_of_the_reach_s_radius_fits_at_the_base_only():
    # span = reach - radius = 0 is a fit (the rim, test_robust): one centre, 0; more centres
    # would all be that one (and the sweep then met two cells with the same inputs)
    from rik.beyond.placement import centres

    assert centres(rik.PlanarPendulum(), 1, radius=3.0).tolist() == [0.0]
    with pytest.raises(ValueError, match="only centred at the base: ask for 1 centre, not 3"):
        centres(rik.PlanarPendulum(), 3, radius=3.0)


def test_a_grid_without_y_values_or_with_nested_ys_is_refused():
    # the checks on xs hold for ys as well
    from rik.beyond.placement import cells

    arm = rik.PlanarPendulum()
    with pytest.raises(ValueError, match=r"the grid has no cells: 1 x and 0 y values"):
        cells(arm, 1, [0.0], [])
    with pytest.raises(ValueError, match=r"flat sequences of centres, got shapes \(1,\) and "
                                         r"\(1, 1\)"):
        cells(arm, 1, [0.0], [[0.0]])


def test_the_step_and_span_bounds_are_inclusive():
    # step_deg = 90 and span_deg = 360 are allowed (the bounds
    # say (0, 90] and (0, 360]), a span of exactly one step traces one, and 4 points are a
    # max_points the trace accepts (it then says the curve did not close)
    from rik.beyond.start import manifold_minimum, self_motion_curve

    st = rik.paper_setup("pendulum", 1)
    x0 = st.path(0.0)
    curve = self_motion_curve(st.robot, x0, st.q0, step_deg=90.0)
    assert len(curve) == 9 and np.abs(st.robot.fk(curve) - x0).max() < 1e-8
    with pytest.raises(RuntimeError, match="did not close within 4 points of 10°"):
        self_motion_curve(st.robot, x0, st.q0, step_deg=10.0, max_points=4)
    f = lambda q: float(q[0])  # noqa: E731
    manifold_minimum(st.robot, x0, st.q0, f, span_deg=360.0, step_deg=90.0)
    manifold_minimum(st.robot, x0, st.q0, f, span_deg=1.0, step_deg=1.0)


def test_manifold_minimum_names_a_bad_q():
    # q is read by joint_angles, as self_motion_curve reads it
    from rik.beyond.start import manifold_minimum

    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(ValueError, match="q needs 3 joint angles for the pendulum"):
        manifold_minimum(st.robot, st.path(0.0), [0.1, 0.2], lambda q: q[0])


def test_as_many_cycles_as_max_cycles_are_allowed():
    # "a whole number from 1 to MAX_CYCLES": a closed loop repeats each cycle's
    # record without solving again, so 10 000 cycles of Scheme 2 are cheap
    from rik.beyond.drift import MAX_CYCLES, repeat_path

    st = rik.paper_setup("pendulum", 1)
    records = repeat_path(st.robot, st.path, st.q0, "scheme2", cycles=MAX_CYCLES, levels=3)
    assert len(records) == MAX_CYCLES and records[-1]["cycle"] == MAX_CYCLES


def test_a_urdf_arm_s_start_is_found_to_the_tolerance_asked():
    # UrdfRobot.start_on takes tol and hands it on to arm_start: for
    # tol = 1e-9 the start lies within a tenth of it (to START_TOL = 1e-6 alone, Newton stops
    # at 4.3e-9 off x(0))
    from rik.beyond.urdf import paper_urdf

    arm = paper_urdf("pendulum")
    path = rik.make_path(1, dim=2)
    st, found = rik.user_setup(arm, path, tol=1e-9)
    assert found and np.linalg.norm(arm.fk(st.q0) - path(0.0)) < 1e-10


def test_the_second_start_search_keeps_the_tolerance(tmp_path):
    # the search with joint 1's limits narrowed for the loop's turn (taken here,
    # test_urdf_review) finds its start to the same tol as the first
    from test_urdf_review import _round_the_base, _wide7

    from rik.beyond.urdf.start import arm_start

    robot = _wide7(tmp_path, 3.3)
    path = _round_the_base(0.6, 0.5, phase=np.pi)
    q0 = arm_start(robot, path, tol=1e-11)
    assert robot.lower[0] <= q0[0] and q0[0] + 2 * np.pi <= robot.upper[0]  # the second start
    assert np.linalg.norm(robot.fk(q0) - path(0.0)) < 1e-11


def _half(cell):
    return {"y": 0.5 * cell.b, "rik_version": 0.0}


def test_an_input_or_an_output_named_rik_version_is_refused():
    # the runner writes that column itself
    import dataclasses

    from rik.beyond.sweep import run_sweep

    @dataclasses.dataclass
    class Versioned:
        rik_version: str
        b: float

    @dataclasses.dataclass
    class Plain:
        b: float

    with pytest.raises(ValueError, match="'rik_version' is the column the runner writes rik's "
                                         "version in; name the cell's input otherwise"):
        run_sweep(_half, [Versioned("mine", 1.0)], ("y",), scheduler="inline")
    with pytest.raises(ValueError, match=r"output 'rik_version' has the name of a cell input or "
                                         r"of the columns status, reason, rik_version"):
        run_sweep(_half, [Plain(1.0)], ("y", "rik_version"), scheduler="inline")


def test_a_singular_kkt_matrix_is_an_optimal_error_naming_the_node(monkeypatch):
    # where the full KKT matrix cannot be factored either, fallback_step raises
    # OptimalError naming the first node whose Jacobian lost rank, not a bare LinAlgError
    from rik.beyond import optimal

    def singular(*args):
        raise np.linalg.LinAlgError("singular matrix")

    monkeypatch.setattr(optimal, "full_kkt_step", singular)
    J = np.stack([np.eye(2, 3), np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])])  # node 2: rank 1
    s = np.array([0.0, 0.25, 0.5, 1.0])
    with pytest.raises(rik.OptimalError, match=r"the Jacobian has rank 1 < 2 at 1 of 2 nodes "
                                                r"\(the first at s = 0\.5\)"):
        optimal.fallback_step(None, None, J, None, None, None, None, s, 3)


def test_max_points_must_be_a_whole_number():
    # 4.5 points is refused by name (it reached range() as a TypeError)
    from rik.beyond.start import self_motion_curve

    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(ValueError, match="max_points must be a whole number >= 4, got 4.5"):
        self_motion_curve(st.robot, st.path(0.0), st.q0, max_points=4.5)
    assert len(self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=30.0,
                                 max_points=np.int64(100))) > 4


def test_a_start_on_whose_signature_cannot_be_read_is_given_the_path_only(monkeypatch):
    # inspect.signature raises ValueError for a callable without one (a builtin,
    # say): robot_start then calls start_on(path), as the code says
    import inspect

    from rik.core.setups import robot_start, start_on_path

    seen = []

    class Own(rik.PlanarPendulum):
        def start_on(self, path, tol=None):
            seen.append(tol)
            return start_on_path(self, path)

    def unreadable(obj, *args, **kwargs):
        raise ValueError(f"no signature found for {obj!r}")

    with monkeypatch.context() as m:
        m.setattr(inspect, "signature", unreadable)
        robot_start(Own(), rik.make_path(1, dim=2), tol=1e-8)
    assert seen == [None]
