"""Repeating the path: the tracker drifts, the loops do not, the repetitive-motion tracker settles."""
import numpy as np
import pytest

import rik
from rik.beyond.drift import repeat_path, wrapped_gap_deg


@pytest.fixture(scope="module")
def records():
    st = rik.paper_setup("pendulum", 1)
    return {m: repeat_path(st.robot, st.path, st.q0, m, cycles=6)
            for m in ("pinv", "rmp", "scheme2", "optimal")}


def test_pseudo_inverse_gap_grows(records):
    gaps = [r["gap_deg"] for r in records["pinv"]]
    assert gaps[0] > 30 and max(gaps[1:]) > 3 * gaps[0]  # 34° after one cycle, then far more


@pytest.mark.parametrize("method", ["scheme2", "optimal"])
def test_closed_loops_do_not_drift(records, method):
    # every cycle is solved again from where the last ended: a loop that did not close, or
    # whose solve depended on more than its start, would show a gap here
    assert all(r["gap_deg"] == 0.0 for r in records[method])
    assert len({r["length_deg"] for r in records[method]}) == 1


def test_repetitive_motion_tracker_settles_near_q0(records):
    gaps = [r["gap_deg"] for r in records["rmp"]]
    assert gaps[-1] < 2.0 and abs(gaps[-1] - gaps[-2]) < 1e-3  # a limit cycle about 1° away
    assert gaps[-1] > 0  # but it never closes exactly


def test_wrapped_gap():
    assert np.isclose(wrapped_gap_deg(np.deg2rad([350.0, 0]), [0.0, 0.0]), 10.0)


def test_cycles_must_be_positive():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(ValueError, match="cycles"):
        repeat_path(st.robot, st.path, st.q0, "pinv", cycles=0)


def test_cli_drift_json(run_cli):
    import json

    res = run_cli("drift", "--robot", "pendulum", "--path", "1", "--cycles", "3",
                  "--methods", "pinv,scheme2", "--json")
    assert res.returncode == 0, res.stderr
    recs = json.loads(res.stdout)
    assert {"method", "cycle", "gap_deg", "length_deg"} <= set(recs[0])
    assert [r["cycle"] for r in recs if r["method"] == "scheme2"] == [1, 2, 3]
    bad = run_cli("drift", "--robot", "pendulum", "--methods", "magic")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1
