"""The pseudo-inverse tracker of Section 3 against the paper's printed numbers."""
import numpy as np
import pytest
from conftest import paper_loop

import rik
from rik import paper
from rik.tolerances import TOLERANCES


@pytest.fixture(scope="module")
def pinv_loops():
    return {key: paper_loop(key, "pinv") for key in paper.SETUP_KEYS}


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_length_matches_the_table(pinv_loops, key):
    loop = pinv_loops[key]
    # Tables 1-2 print 0.01°; q(0) is rounded to 0.01°: agreement to 0.1° is the claim
    assert abs(loop.length_deg - paper.TABLES[key]["pinv"].length_deg) < TOLERANCES["pinv_length_deg"]
    assert loop.n_points == paper.TABLES[key]["pinv"].n_points == 201


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_final_configuration_matches_section_3(pinv_loops, key):
    q_end = pinv_loops[key].q_deg[-1]
    assert np.abs(q_end - np.array(paper.PINV_FINAL_DEG[key])).max() < TOLERANCES["final_q_deg"]


@pytest.mark.parametrize("key", paper.SETUP_KEYS)
def test_the_tracker_does_not_close_the_loop(pinv_loops, key):
    loop = pinv_loops[key]
    # the gap the paper's printed q(0) and q(1) leave, within the rounding of each joint
    gap = np.linalg.norm(np.subtract(paper.PINV_FINAL_DEG[key], paper.Q0_DEG[key]))
    n = len(paper.Q0_DEG[key])
    assert not loop.closed
    assert abs(loop.closure_deg - gap) < np.sqrt(n) * TOLERANCES["final_q_deg"]
    # every goal reached within the set-up's Newton tolerance (the printed 0.001, robot units)
    assert loop.max_node_error < rik.paper_setup(*key).tol


@pytest.mark.parametrize("gain", [10.0, 0.0])
def test_the_repetitive_motion_predictor_steps_to_its_own_goal(gain):
    # the predictor's closed-form step goes to goal i (plus the pull towards q_ref), so its
    # corrector has almost nothing left: fewer Newton steps in all than goals, where the
    # pseudo-inverse tracker takes several per goal
    st = rik.paper_setup("pendulum", 1)
    rmp = rik.solve(st.robot, st.path, st.q0, "rmp", gain=gain)
    pinv = rik.solve(st.robot, st.path, st.q0, "pinv")
    goals = rmp.n_points - 1
    assert rmp.iterations < goals / 4 and pinv.iterations > 2 * goals


def test_a_tracker_that_fails_names_the_s_of_the_goal_it_missed():
    pts = np.array([[0.1, 0.1, 0.0], [0.0, 0.0, 0.5], [-0.1, 0.1, 0.0], [0.1, -0.1, 0.0]])
    path = rik.path_from_points(pts, close=True)

    class NoInnerReach(rik.Puma):  # so the axis the path crosses is left to Newton to find
        inner_reach = 0.0

    st, _ = rik.user_setup(NoInnerReach(), path)
    with pytest.raises(rik.NewtonError) as info:
        rik.solve(st.robot, path, st.q0, "pinv")
    err = info.value
    assert np.abs(path(err.s) - err.goal).max() < 1e-12
    assert err.s * 200 == pytest.approx(round(err.s * 200), abs=1e-9)  # a node of the grid
