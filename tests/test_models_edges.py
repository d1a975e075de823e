"""Loops, paths, robots, URDF arms and the command line at their edges: exports and
properties by hand, Jacobians against finite differences, exit codes (a fifth mutation
review)."""
import os
import types
import warnings

import numpy as np
import pytest

import rik.cli
from rik import PlanarPendulum, Puma
from rik.beyond.urdf import UrdfRobot, panda
from rik.core.paths import (Circle, Lissajous, PathError, check_path, make_path, path_from_points,
                            read_path_csv)
from rik.core.result import Loop, energy, make_loop, path_arcs, trajectory_length
from rik.core.robots import check_robot, task_distance

HERE = os.path.dirname(__file__)
ARM7 = os.path.join(HERE, "data", "arm7.urdf")
RAIL = os.path.join(HERE, "data", "rail.urdf")


def _loop(q, x=None, revolute=(), winding=()):
    q = np.asarray(q, dtype=float)
    n = len(q)
    x = np.zeros((n, 2)) if x is None else np.asarray(x, dtype=float)
    return Loop(method="m", robot="r", path="p", s=np.linspace(0.0, 1.0, n), q=q, x=x, target=x,
                phase=np.zeros(n, int), length_deg=0.0, closure_deg=0.0, max_node_error=0.0,
                max_mid_error=0.0, seconds=0.0, iterations=0, fk_evals=0, winding=winding,
                revolute=revolute)


# --- Loop -----------------------------------------------------------------------------

def test_closed_means_exactly_equal():
    assert _loop([[0.1, 0.2], [0.3, 0.4], [0.1, 0.2]]).closed
    assert not _loop([[0.1, 0.2], [0.3, 0.4], [0.1, 0.2 + 1e-12]]).closed


def test_to_dict_names_joint_units_for_an_all_revolute_urdf_arm():
    record = _loop(np.zeros((3, 2)), revolute=(True, True)).to_dict()
    assert record["joint_units"] == ["deg", "deg"]
    assert "joint_units" not in _loop(np.zeros((3, 2))).to_dict()


def test_q_deg_and_exports_keep_a_prismatic_joint_in_metres():
    loop = _loop([[0.5, np.pi], [0.25, np.pi / 2], [0.5, np.pi]], revolute=(False, True))
    assert np.allclose(loop.q_deg, [[0.5, 180.0], [0.25, 90.0], [0.5, 180.0]])
    frame = loop.to_frame()
    assert list(frame.columns[:3]) == ["s", "q1_m", "q2_deg"]
    assert np.allclose(frame["q1_m"], [0.5, 0.25, 0.5])


def test_to_frame_names_extra_task_coordinates_from_x4():
    x = np.arange(12.0).reshape(3, 4)
    frame = _loop(np.zeros((3, 3)), x=x).to_frame()
    assert [c for c in frame.columns if c.startswith("x") or c in "yz"] == ["x", "y", "z", "x4"]
    assert np.allclose(frame["x4"], x[:, 3])


def test_to_frame_names_a_pose_rotation_row_by_row():
    x = np.arange(36.0).reshape(3, 12)
    frame = _loop(np.zeros((3, 7)), x=x).to_frame()
    assert np.allclose(frame["r12"], x[:, 4]) and np.allclose(frame["r21"], x[:, 6])
    assert np.allclose(frame["r33"], x[:, 11])


def test_summary_winding_is_zero_per_joint_without_a_winding():
    assert _loop(np.zeros((3, 3))).summary()["winding"] == [0, 0, 0]


def test_energy_on_a_non_uniform_grid():
    # Σ‖Δq‖²/Δs = 1/0.25 + 1/0.75
    assert energy(np.array([0.0, 0.25, 1.0]), np.array([[0.0], [1.0], [0.0]])) == pytest.approx(16 / 3)


def test_trajectory_length_is_euclidean_in_degrees():
    q = np.array([[0.0, 0.0], [0.3, 0.4], [0.3, 0.4]])
    assert trajectory_length(q) == pytest.approx(np.rad2deg(0.5))


def test_path_arcs_sum_the_path_length_between_nodes():
    arcs = path_arcs(PlanarPendulum(), Circle(dim=2), np.array([0.0, 0.5, 1.0]))
    assert np.allclose(arcs, np.pi * 0.9, rtol=2e-3)  # half the circle of radius 0.9 each


def test_loop_at_refuses_nan():
    with pytest.raises(ValueError, match="must lie in"):
        _loop(np.zeros((3, 2))).at(np.array([0.5, np.nan]))


def test_max_node_error_counts_the_first_node():
    robot, path = PlanarPendulum(), Circle(dim=2)
    s = np.array([0.0, 0.3, 0.6])
    q = np.array([[np.pi, 0.0, 0.0], [0.0, np.pi / 3, np.pi / 3], [0.0, np.pi / 3, np.pi / 3]])
    loop = make_loop(robot, path, s, q, method="t", check=False)
    errors = task_distance(robot, path(s), robot.fk(q))
    assert errors.argmax() == 0
    assert loop.max_node_error == pytest.approx(errors.max())


# --- paths ----------------------------------------------------------------------------

def test_spline_path_wraps_round_in_s():
    path = path_from_points([[0, 0], [2, 0], [2, 1], [0, 1]], close=True)
    assert np.allclose(path(1.25), path(0.25)) and np.allclose(path(-0.5), path(0.5))


def test_spline_knots_are_cumulative_chord_length():
    # a 2 × 1 rectangle: chords 2, 1, 2, 1 of 6
    path = path_from_points([[0, 0], [2, 0], [2, 1], [0, 1]], close=True)
    assert np.allclose(path(np.array([1 / 3, 0.5, 5 / 6])), [[2, 0], [2, 1], [0, 1]])


def test_lissajous_at_one_eighth():
    p = Lissajous(center=(0.0, 0.0, 0.0), radius=1.0)
    # x = sin(π/4), y = sin(π/8) − cos(π)/4, z = cos(π/4)
    assert np.allclose(p(0.125), [np.sin(np.pi / 4), np.sin(np.pi / 8) + 0.25, np.cos(np.pi / 4)])


def test_path_file_errors_count_rows_from_the_first_below_the_header(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("x,y\n1,a\n0,1\n1,1\n1,a\n")
    with pytest.raises(PathError, match="row 1: not a number"):
        read_path_csv(f)


def test_make_path_refuses_zero_radius():
    with pytest.raises(ValueError, match="radius"):
        make_path(1, radius=0)


def test_check_path_refuses_a_path_under_ten_tolerances_across():
    robot = PlanarPendulum()
    small = Circle(center=(1.0, 1.0, 0.0), radius=0.003, dim=2)  # 0.0085 across
    with pytest.raises(PathError, match="across"):
        check_path(robot, small, tol=1e-3)
    check_path(robot, Circle(center=(1.0, 1.0, 0.0), radius=0.005, dim=2), tol=1e-3)


# --- robots ---------------------------------------------------------------------------

def _fd_jacobian(fk, q, h=1e-6):
    cols = [(fk(q + h * e) - fk(q - h * e)) / (2 * h) for e in np.eye(len(q))]
    return np.stack(cols, -1)


@pytest.mark.parametrize("robot", [Puma(), PlanarPendulum()], ids=["puma", "pendulum"])
def test_jacobian_matches_differences_at_random_configurations(robot):
    rng = np.random.default_rng(5)
    for q in rng.uniform(-np.pi, np.pi, (20, robot.n_joints)):
        assert np.allclose(robot.jacobian(q), _fd_jacobian(robot.fk, q), atol=1e-8)


def test_pendulum_refuses_a_zero_link():
    with pytest.raises(ValueError, match="positive link lengths"):
        PlanarPendulum(a=(1.0, 0.0, 1.0))


def test_check_robot_refuses_a_square_arm():
    arm = types.SimpleNamespace(name="sq", n_joints=2, task_dim=2, fk=lambda q: np.asarray(q),
                                jacobian=lambda q: np.broadcast_to(np.eye(2), np.shape(q)[:-1] + (2, 2)))
    with pytest.raises(ValueError, match="redundant"):
        check_robot(arm)


# --- URDF -----------------------------------------------------------------------------

def test_joints_beyond_limits_ignores_rounding_at_a_limit():
    rail = UrdfRobot.from_urdf(RAIL, "end", "position")
    q = np.clip(np.zeros(rail.n_joints), rail.lower, rail.upper)
    q[0] = rail.upper[0] + 1e-9
    assert rail.joints_beyond_limits(q) == ()
    q[0] = rail.upper[0] + 1e-3
    assert rail.joints_beyond_limits(q) == ("slide",)


def test_limit_violation_keeps_metres_and_degrees_apart():
    rail = UrdfRobot.from_urdf(RAIL, "end", "position")
    q = np.zeros(rail.n_joints)
    q[1] = rail.upper[1] + 0.3  # a revolute joint 0.3 rad over, the slide inside
    got = rail.limit_violation(q)
    assert got["m"] == 0.0 and got["deg"] == pytest.approx(np.rad2deg(0.3))


def test_pinocchio_q_round_trip_of_a_continuous_joint():
    arm = UrdfRobot.from_urdf(ARM7, "tool", "position")
    q = np.linspace(0.2, 1.0, arm.n_joints)
    assert np.allclose(arm.from_pinocchio_q(arm.pinocchio_q(q)), q)


def test_pose_jacobian_is_the_linearisation_of_task_error():
    arm = panda("pose", length_scale=0.5)
    assert arm.length_scale == 0.5
    q, h = np.asarray(arm.neutral, dtype=float) + 0.1, 1e-6
    cols = [arm.task_error(arm.fk(q + h * e), arm.fk(q - h * e)) / (2 * h) for e in np.eye(arm.n_joints)]
    assert np.allclose(arm.jacobian(q), np.stack(cols, -1), atol=1e-6)


# --- CLI ------------------------------------------------------------------------------

def test_cli_interrupt_exits_130(monkeypatch, capsys):
    def stop():
        raise KeyboardInterrupt
    monkeypatch.setattr(rik.cli, "build_parser", stop)
    assert rik.cli.main([]) == 130
    assert "interrupted" in capsys.readouterr().err


def test_cli_numerical_warning_is_an_error(monkeypatch, capsys):
    args = types.SimpleNamespace(func=lambda a: warnings.warn("overflow in x", RuntimeWarning))
    parser = types.SimpleNamespace(parse_args=lambda argv: args)
    monkeypatch.setattr(rik.cli, "build_parser", lambda: parser)
    monkeypatch.setattr(rik.cli, "_check_args", lambda a: None)
    assert rik.cli.main([]) == 2
    assert "numerical failure" in capsys.readouterr().err


def test_cli_closed_stdout_exits_2(monkeypatch, capsys):
    monkeypatch.setattr("sys.stdout", None)
    assert rik.cli.main([]) == 2
    assert "standard output is closed" in capsys.readouterr().err


# --- second batch ---------------------------------------------------------------------

def test_write_atomic_through_proc_pid_fd(tmp_path):
    from rik.core.result import write_atomic

    r, w = os.pipe()
    try:
        write_atomic(f"/proc/{os.getpid()}/fd/{w}", "hi\n")
        assert os.read(r, 100) == b"hi\n"
    finally:
        os.close(r), os.close(w)


def test_write_atomic_to_dev_stdout_keeps_what_was_printed_first():
    import subprocess
    import sys

    code = ("import sys; from rik.core.result import write_atomic; sys.stdout.write('a'); "
            "write_atomic('/dev/stdout', 'b\\n')")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}  # stdout buffers
    env["PYTHONPATH"] = os.path.dirname(HERE)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout == "ab\n"


def test_revolute_joints_of_an_empty_mask_is_every_joint():
    from rik.core.robots import revolute_joints

    arm = types.SimpleNamespace(n_joints=3, revolute=())
    assert revolute_joints(arm).tolist() == [True, True, True]


def test_path_file_header_is_case_insensitive(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text(" X , Y \n0,0\n1,0\n1,1\n0,0\n")
    assert read_path_csv(f).points.shape == (3, 2)


def test_paper_urdf_pendulum_starts_from_the_paper_neutral():
    from rik.beyond.urdf import paper_urdf

    assert np.allclose(paper_urdf("pendulum").neutral, PlanarPendulum().neutral)


def test_rmp_gain_pulls_the_loop_closed():
    from rik import paper_setup
    from rik.core.options import RmpOptions
    from rik.core.rmp import rmp_tracker

    st = paper_setup("pendulum", 1)
    closure = [rmp_tracker(st.robot, st.path, st.q0, RmpOptions(gain=g)).closure_deg
               for g in (0.0, 5.0, 20.0)]
    assert closure[2] < closure[1] < closure[0] and closure[2] < 1.0  # 34.6°, 4.4°, 0.27°
