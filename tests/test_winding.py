"""Paths that go round the base: the loop returns to the same posture, q(0) + 2πk, and a loop
that would leave the path between nodes is an error naming the segment."""
import json

import numpy as np
import pytest

import rik
from rik import paper
from rik.core import scheme2 as scheme2_module

T = np.linspace(0.0, 2 * np.pi, 25)[:-1]
CLOSED = ("scheme1", "scheme2", "optimal")


def around(robot):
    if robot.name == "pendulum":
        pts = np.c_[2.0 * np.cos(T), 2.0 * np.sin(T)]
    else:  # a horizontal circle round the PUMA's first axis, within its reach
        pts = np.c_[0.45 * np.cos(T), 0.45 * np.sin(T), np.full(len(T), 0.2)]
    path = rik.path_from_points(pts, close=True, name="around")
    st, _ = rik.core.setups.user_setup(robot, path)
    return st


@pytest.fixture(scope="module", params=["pendulum", "puma"])
def case(request):
    st = around(rik.make_robot(request.param))
    grids = {"scheme1": {"grid": 64}, "scheme2": {"levels": 6}, "optimal": {"levels": 6},
             "pinv": {"grid": 64}}
    return st, {m: rik.solve(st.robot, st.path, st.q0, m, **kw) for m, kw in grids.items()}


def test_the_path_demands_one_turn_of_joint_1(case):
    st, loops = case
    assert rik.path_winding(st.robot, st.path).tolist() == [1] + [0] * (st.robot.n_joints - 1)
    # the tracker, which nothing constrains, turns joint 1 once too
    assert loops["pinv"].winding[0] == 1


@pytest.mark.parametrize("method", CLOSED)
def test_closed_loops_return_to_the_posture_with_small_steps(case, method):
    st, loops = case
    loop = loops[method]
    assert loop.winding[0] == 1 and loop.closed and loop.closure_deg == 0.0
    assert np.isclose(loop.q[-1, 0] - loop.q[0, 0], 2 * np.pi)
    steps = np.rad2deg(np.abs(np.diff(loop.q, axis=0))).max()
    assert steps < 30.0  # 65 nodes round a full turn: a few degrees each, nothing like 180°
    # on the path between the nodes as on the paper's set-ups (tests/test_schemes.py): no
    # segment unwinds (one that did would leave the path by up to twice the reach)
    assert loop.max_node_error < paper.NEWTON_TOL and loop.max_mid_error < 3 * paper.NEWTON_TOL
    assert json.loads(loop.to_json())["winding"][0] == 1


def test_drift_of_a_winding_loop_is_zero_in_posture(case):
    st, _ = case
    recs = rik.repeat_path(st.robot, st.path, st.q0, "scheme2", cycles=2, levels=5)
    assert [r["gap_deg"] for r in recs] == pytest.approx([0.0, 0.0], abs=1e-9)


def test_a_loop_forced_back_to_q0_is_refused_naming_the_segment(monkeypatch):
    st = around(rik.PlanarPendulum())
    monkeypatch.setattr(scheme2_module, "loop_winding", lambda robot, path, q0: np.zeros(3, int))
    with pytest.raises(rik.LoopError, match=r"no valid loop: between s = [\d.]+ and [\d.]+"):
        rik.solve(st.robot, st.path, st.q0, "scheme2", levels=6)


def test_the_paper_paths_do_not_wind(setups):
    for st in setups.values():
        assert not rik.path_winding(st.robot, st.path).any()


class _NoAxis(rik.PlanarPendulum):
    """The pendulum as a user's robot that does not state its first joint's axis."""

    winding_axis = None


def test_a_robot_without_winding_axis_on_a_path_round_the_base_is_told_what_to_give():
    st = around(_NoAxis())
    with pytest.raises(rik.LoopError, match=r"jumps by \d+°.*give the robot a winding_axis"):
        rik.solve(st.robot, st.path, st.q0, "scheme2", levels=6)


def test_a_robot_with_winding_axis_gets_no_such_hint(monkeypatch):
    st = around(rik.PlanarPendulum())
    monkeypatch.setattr(scheme2_module, "loop_winding", lambda robot, path, q0: np.zeros(3, int))
    with pytest.raises(rik.LoopError) as err:
        rik.solve(st.robot, st.path, st.q0, "scheme2", levels=6)
    assert "winding_axis" not in str(err.value)
