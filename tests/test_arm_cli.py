"""python -m rik solve with robots from URDF: closed loops for position and pose tasks, and
one-line refusals (status 2, nothing written) for bad URDF, frame and path input."""
import json
import os
import re

import numpy as np
import pytest

from rik import paper

pytest.importorskip("pinocchio")

ROOT = os.path.dirname(os.path.dirname(__file__))
POSITION = os.path.join(ROOT, "rik", "data", "panda_loop.csv")
POSE = os.path.join(ROOT, "rik", "data", "panda_loop_pose.csv")
ARM7 = os.path.join(ROOT, "tests", "data", "arm7.urdf")
RAIL = os.path.join(ROOT, "tests", "data", "rail.urdf")
TOL = paper.NEWTON_TOL  # task units; for a pose sqrt(dp^2 + (rho dtheta)^2)


def _solve(run_cli, *args):
    res = run_cli("solve", *args, "--json")
    assert res.returncode == 0, res.stderr
    return json.loads(res.stdout)


@pytest.mark.parametrize("task, path", [("position", POSITION), ("pose", POSE)])
@pytest.mark.parametrize("method", ["scheme2", "optimal", "scheme1"])
def test_panda_closed_loops(run_cli, task, path, method):
    d = _solve(run_cli, "--robot", "panda", "--task", task, "--path-file", path,
               "--method", method)
    assert d["closure_deg"] == 0.0 and d["q0_deg"] == d["q_end_deg"]
    assert d["max_node_error"] < TOL
    info = d["info"]
    assert info["task"] == task and info["tip"] == "panda_hand_tcp"
    assert info["limit_violation_deg"] == 0.0 and info["limit_violation_m"] is None
    assert info["joints_beyond_limits"] == []
    assert info["max_position_error"] < 1.1 * TOL
    if task == "pose":
        # rho * angle <= the task distance on the nodes; the midpoints stay close to it
        assert info["max_angle_error_deg"] < np.rad2deg(1.1 * TOL / info["length_scale"])


@pytest.mark.parametrize("task, path", [("position", POSITION), ("pose", POSE)])
def test_an_unseen_urdf_arm(run_cli, task, path):
    d = _solve(run_cli, "--urdf", ARM7, "--tip", "tool", "--task", task, "--path-file", path,
               "--method", "optimal")
    assert d["closure_deg"] == 0.0 and d["max_node_error"] < TOL
    assert d["robot"] == "arm7" and len(d["q0_deg"]) == 7


def test_text_summary_names_task_tip_and_limits(run_cli):
    res = run_cli("solve", "--robot", "panda", "--path-file", POSITION, "--method", "pinv")
    assert res.returncode == 0, res.stderr
    for words in ("task  position", "tip  panda_hand_tcp", "limit excess [deg]"):
        assert words in res.stdout
    assert re.search(r"found on x\(0\) by Newton .*, within the joint limits\n", res.stderr)
    # arm_start may start again from within the limits: the note names both origins
    assert ("from the neutral posture of panda (or from inside the limits, should that start "
            "land beyond them)") in res.stderr
    assert "warning" not in res.stderr  # within the limits: nothing to warn of


def test_a_loop_the_arm_cannot_follow_is_named_in_a_warning(run_cli, tmp_path):
    # round the base: the loop closes with joint 1 a whole turn on, which its ±166° forbid
    s = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    rows = [f"{0.5 * np.cos(a):.9f},{0.5 * np.sin(a):.9f},0.4" for a in s]
    (tmp_path / "ring.csv").write_text("x,y,z\n" + "\n".join(rows) + "\n")
    res = run_cli("solve", "--robot", "panda", "--path-file", "ring.csv", "--close",
                  "--method", "scheme2", "--json")
    assert res.returncode == 0, res.stderr
    info = json.loads(res.stdout)["info"]
    assert info["joints_beyond_limits"] == ["panda_joint1"]
    excess = info["limit_violation_deg"]
    assert 360 - 2 * 166 - 1 < excess < 360  # a whole turn, less the range it has
    (line,) = [x for x in res.stderr.splitlines() if "warning" in x]
    assert line == (f"rik: warning: the loop takes panda_joint1 beyond its limits, by up to "
                    f"{excess:.3g}°: the panda cannot follow it")


def _write(tmp_path, name, text):
    (tmp_path / name).write_text(text)
    return name


BAD_POSE_ROWS = {
    "zero quaternion": ("0.4,0,0.4,0,0,0,0", "row 2: the quaternion is zero"),
    "non-unit quaternion": ("0.4,0,0.4,0,0,0.5,0.5", "row 2: the quaternion has norm 0.707107"),
    "missing column": ("0.4,0,0.4,0,0,1", "row 2: expected 7 values, got 6"),
    "NaN": ("0.4,nan,0.4,1,0,0,0", "row 2: y is nan"),
}


@pytest.mark.parametrize("case", sorted(BAD_POSE_ROWS))
def test_bad_pose_rows_are_refused_with_the_row(run_cli, tmp_path, case):
    row, words = BAD_POSE_ROWS[case]
    with open(POSE) as fh:
        good = fh.read().splitlines()
    text = "\n".join(good[:2] + [row] + good[3:]) + "\n"
    name = _write(tmp_path, "p.csv", text)
    res = run_cli("solve", "--robot", "panda", "--task", "pose", "--path-file", name,
                  "--out", "loop.csv")
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("rik: error: ")
    assert words in res.stderr
    assert not (tmp_path / "loop.csv").exists()


def test_bad_input_is_one_line_status_2(run_cli, tmp_path):
    far = _write(tmp_path, "far.csv", "x,y,z\n2,0,0.4\n0,2,0.4\n-2,0,0.4\n2,0,0.4\n")
    junk = _write(tmp_path, "junk.urdf", "<robot name='x'><link name='a'></robot")
    cases = [
        (["--urdf", "missing.urdf", "--tip", "tool", "--path-file", POSITION], "no such URDF file"),
        (["--urdf", junk, "--tip", "a", "--path-file", POSITION], "not a readable URDF"),
        (["--urdf", ARM7, "--tip", "nope", "--path-file", POSITION], "no frame 'nope'"),
        (["--urdf", RAIL, "--tip", "b2", "--path-file", POSITION], "has 3 joints"),
        (["--urdf", ARM7, "--path-file", POSITION], "--urdf needs --tip"),
        (["--robot", "panda", "--path-file", far], "leaves the panda's reach at s = 0"),
        (["--robot", "panda", "--task", "pose", "--path-file", POSITION], "a pose task needs"),
        (["--robot", "panda"], "needs its path"),
        (["--robot", "pendulum", "--task", "pose"], "apply to robots from URDF"),
    ]
    for args, words in cases:
        res = run_cli("solve", *args, "--method", "pinv", "--out", "loop.csv")
        assert res.returncode == 2, (args, res.stderr)
        assert res.stdout == "" and res.stderr.count("\n") == 1, (args, res.stderr)
        assert words in res.stderr, (args, res.stderr)
        assert not (tmp_path / "loop.csv").exists()


PLANAR4 = os.path.join(ROOT, "tests", "data", "planar4.urdf")  # 4 joints about z, links to 1 m


def _ellipse_file(tmp_path):
    s = np.linspace(0, 1, 65)  # the last row repeats the first: a closed path
    xyz = np.column_stack([0.5 + 0.2 * np.cos(2 * np.pi * s), 0.3 + 0.1 * np.sin(2 * np.pi * s),
                           np.zeros_like(s)])
    out = tmp_path / "ellipse.csv"
    np.savetxt(out, xyz, delimiter=",", header="x,y,z", comments="")
    return str(out)


def test_an_arm_in_a_plane_is_named_by_the_optimal_loop_and_runs_with_the_planar_task(
        run_cli, tmp_path):
    path = _ellipse_file(tmp_path)
    # a position task: the z row of J is zero everywhere, the SQP's KKT matrix singular
    res = run_cli("solve", "--urdf", PLANAR4, "--tip", "tool", "--path-file", path,
                  "--method", "optimal")
    assert res.returncode == 2 and res.stdout == ""
    assert "the Jacobian has rank 2 < 3 at" in res.stderr and "--task planar" in res.stderr
    # the planar task follows x, y (the file's z column goes unread, and a note says so)
    d = _solve(run_cli, "--urdf", PLANAR4, "--tip", "tool", "--task", "planar",
               "--path-file", path, "--method", "optimal")
    assert d["closure_deg"] == 0.0 and d["max_node_error"] < TOL and d["info"]["task"] == "planar"
    res = run_cli("solve", "--urdf", PLANAR4, "--tip", "tool", "--task", "planar",
                  "--path-file", path, "--method", "pinv")
    assert "has a z column; the planar task follows x,y only" in res.stderr


def test_drift_shows_the_other_runs_when_the_optimal_loop_fails(run_cli, tmp_path):
    res = run_cli("drift", "--urdf", PLANAR4, "--tip", "tool", "--path-file",
                  _ellipse_file(tmp_path), "--methods", "pinv,optimal", "--cycles", "1")
    assert res.returncode == 2
    assert [line.split()[0] for line in res.stdout.splitlines()[1:]] == ["pinv"]
    assert ("rik: error: optimal: the SQP's KKT matrix is singular" in res.stderr
            and "(no cycle of it finished)" in res.stderr)


def test_the_start_note_says_within_the_limits_and_names_a_joint_on_one():
    from rik.beyond.urdf import UrdfRobot, paper_urdf
    from rik.cli.arguments import _within_limits

    here = os.path.dirname(__file__)
    arm = UrdfRobot.from_urdf(os.path.join(here, "data", "planar4.urdf"), "tool", "planar")
    assert _within_limits(arm, np.zeros(4)) == ", within the joint limits"
    # a neutral posture already on x(0) is kept as it is, on a limit if it lies on one
    assert _within_limits(arm, [0, 2.5, 0, -2.5]) == (", within the joint limits "
                                                     "(j2, j4 on a limit)")
    assert _within_limits(paper_urdf("pendulum"), np.zeros(3)) == ""  # it has none
