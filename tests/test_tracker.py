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
