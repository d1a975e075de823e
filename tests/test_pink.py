"""pink side by side: the same path and start, its drift with and without a posture task."""
import os

import pytest

pytest.importorskip("pink")

import rik
from rik.beyond.drift import repeat_path
from rik.beyond.pink_ik import as_urdf_robot, pink_loop
from rik.beyond.posepath import read_arm_path_csv
from rik.beyond.urdf import arm_start, panda

ROOT = os.path.dirname(os.path.dirname(__file__))


@pytest.fixture(scope="module")
def panda_setup():
    robot = panda()
    path = read_arm_path_csv(os.path.join(ROOT, "book", "data", "panda_loop.csv"))
    return robot, path, arm_start(robot, path)


def test_pink_tracks_the_path_to_the_tolerance_and_drifts(panda_setup):
    robot, path, q0 = panda_setup
    rec = repeat_path(robot, path, q0, "pink", cycles=3)
    assert all(r["max_error"] < 1e-3 for r in rec)
    gaps = [r["gap_deg"] for r in rec]
    assert gaps[0] > 1.0 and gaps[2] > gaps[0]          # no posture task: the gap grows


def test_a_posture_task_nearly_closes_the_loop_but_does_not(panda_setup):
    robot, path, q0 = panda_setup
    free = pink_loop(robot, path, q0)
    held = pink_loop(robot, path, q0, posture_cost=1e-3)
    assert held.closure_deg < 0.1 * free.closure_deg and held.closure_deg > 0
    assert held.info["posture_cost"] == 1e-3 and held.info["goals_missed"] == 0
    # its loop is longer than the least-energy closed loop on the same path and start
    best = rik.solve(robot, path, q0, "optimal")
    assert held.length_deg > best.length_deg


def test_pink_on_the_paper_robots_through_their_urdf_files():
    st = rik.paper_setup("pendulum", 1)
    robot = as_urdf_robot(st.robot)
    assert robot.name == "pendulum-urdf" and robot.task == "planar"
    loop = pink_loop(robot, st.path, st.q0, grid=50)
    assert loop.max_node_error < 1e-3 and loop.n_points == 51
    assert loop.closure_deg > 1.0   # like rik's pseudo-inverse tracker, it does not close


def test_posture_cost_belongs_to_pink():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(ValueError, match="method 'pink' only"):
        repeat_path(st.robot, st.path, st.q0, "pinv", cycles=1, posture_cost=0.1)


def test_drift_command_with_pink(run_cli):
    import json

    res = run_cli("drift", "--robot", "pendulum", "--path", "1", "--methods", "pink,scheme2",
                  "--posture-cost", "0,0.01", "--cycles", "2", "--json")
    assert res.returncode == 0, res.stderr
    recs = json.loads(res.stdout)
    assert [(r["method"], r.get("posture_cost")) for r in recs] == [
        ("pink", 0.0), ("pink", 0.0), ("pink", 0.01), ("pink", 0.01),
        ("scheme2", None), ("scheme2", None)]
    assert recs[-1]["gap_deg"] == 0.0 and recs[0]["gap_deg"] > 10
    bad = run_cli("drift", "--robot", "pendulum", "--methods", "pinv", "--posture-cost", "0.1")
    assert bad.returncode == 2 and "--posture-cost is an option of the method pink" in bad.stderr
