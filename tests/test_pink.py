"""pink side by side: the same path and start, its drift with and without a posture task."""
import os

import numpy as np

import pytest

pytest.importorskip("pink")

import rik
from rik import paper
from rik.beyond.drift import repeat_path
from rik.beyond.pink_ik import as_urdf_robot, pink_loop
from rik.beyond.posepath import read_arm_path_csv
from rik.beyond.urdf import arm_start, panda

ROOT = os.path.dirname(os.path.dirname(__file__))


@pytest.fixture(scope="module")
def panda_setup():
    robot = panda()
    path = read_arm_path_csv(os.path.join(ROOT, "rik", "data", "panda_loop.csv"))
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


@pytest.mark.parametrize("changes, words", [
    ({"levels": 3}, "method 'pink' does not read option levels"),
    ({"gain": 3, "delta": 1}, "does not read options delta, gain"),
    ({"variant": "table"}, "method 'pink' has no variant 'table'"),
    ({"posture_cost": -1.0}, "posture_cost must be >= 0"),
    ({"posture_cost": float("nan")}, "posture_cost must be finite"),
    ({"grid": "x"}, "grid must be a number"),
    ({"grid": 1}, "grid must be >= 2"),
    ({"tol": 0.0}, "tol must be > 0"),
])
def test_pink_refuses_what_it_does_not_read_by_name(changes, words):
    from rik.core.options import OptionError

    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(OptionError, match=words):
        repeat_path(st.robot, st.path, st.q0, "pink", cycles=1, **changes)


@pytest.mark.parametrize("cost", [None, 0.0])
def test_pink_refuses_a_q_ref_without_a_posture_task_to_read_it(cost):
    # it ran and ignored it, as the repetitive-motion tracker with gain 0 does not
    from rik.beyond.pink_ik import pink_loop
    from rik.core.options import OptionError

    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(OptionError, match="does not read 'q_ref': with posture_cost"):
        pink_loop(st.robot, st.path, st.q0, cost, grid=8, q_ref=st.q0)


def test_pink_takes_every_option_it_reads():
    from rik.beyond.pink_ik import PINK_OPTIONS

    st = rik.paper_setup("pendulum", 1)
    values = {"grid": 16, "tol": 1e-3, "max_steps": 5}
    assert set(values) == PINK_OPTIONS  # pink_loop's own keyword options, less the posture's
    (rec,) = repeat_path(st.robot, st.path, st.q0, "pink", cycles=1, **values)
    assert rec["method"] == "pink" and np.isfinite(rec["gap_deg"])


def _ring(tmp_path, name, centre, radius, z, quaternion=None, n=24):
    """A closed ring file round the z axis through ``centre`` (last row = first row)."""
    a = np.linspace(0, 2 * np.pi, n + 1)
    head = "x,y,z" + (",qx,qy,qz,qw" if quaternion else "")
    tail = "".join(f",{v:g}" for v in quaternion) if quaternion else ""
    rows = [f"{centre[0] + radius * np.cos(t):.6f},{centre[1] + radius * np.sin(t):.6f},{z}"
            + tail for t in a]
    (tmp_path / name).write_text(head + "\n" + "\n".join(rows) + "\n")
    return name


def test_an_infeasible_qp_is_a_one_line_refusal(run_cli, tmp_path):
    # the tool held down on a ring far round the 7-joint arm: pink's QP runs out of room
    ring = _ring(tmp_path, "ring.csv", (0.1, -0.2), 0.4, 0.6, quaternion=(1, 0, 0, 0))
    res = run_cli("drift", "--urdf", os.path.join(ROOT, "tests", "data", "arm7.urdf"),
                  "--tip", "tool", "--task", "pose", "--path-file", ring, "--cycles", "1",
                  "--methods", "pink")
    assert res.returncode == 2 and "Traceback" not in res.stderr, res.stderr
    (line,) = res.stderr.strip().splitlines()
    assert line.startswith("rik: error: pink's QP has no solution on the way to the goal at s = ")
    assert "at a limit: " in line


def test_a_later_cycle_that_fails_says_which(run_cli, tmp_path):
    # round the Panda's base: cycle 1 ends with joint 1 at its limit, and cycle 2 starts there
    ring = _ring(tmp_path, "ring.csv", (0.0, 0.0), 0.5, 0.4)
    once = run_cli("drift", "--robot", "panda", "--path-file", ring, "--cycles", "1",
                   "--methods", "pink")
    assert once.returncode == 0, once.stderr
    res = run_cli("drift", "--robot", "panda", "--path-file", ring, "--cycles", "2",
                  "--methods", "pink")
    assert res.returncode == 2
    (line,) = [x for x in res.stderr.splitlines() if x.startswith("rik: error:")]
    assert line.startswith("rik: error: pink at posture cost 0: cycle 2 (from where cycle 1 "
                           "ended): no valid loop: ")
    # the cycle that finished is not lost with the one that failed: it is the same row as alone
    assert line.endswith("(its 1 finished cycle is shown)")
    def rows(out):  # all but the seconds, which vary from run to run
        return [line.rsplit(None, 1)[0] for line in out.splitlines()]

    assert rows(res.stdout) == rows(once.stdout)


def test_drift_warns_of_goals_pink_misses(run_cli):
    import json

    common = ("drift", "--robot", "pendulum", "--methods", "pink", "--posture-cost", "0,1",
              "--cycles", "2")
    res = run_cli(*common, "--json")
    assert res.returncode == 0, res.stderr
    recs = json.loads(res.stdout)
    free, held = recs[:2], recs[2:]
    # without a posture task pink reaches every goal; a strong one pulls it off the path
    assert all(r["goals_missed"] == 0 and r["max_error"] < 1e-3 for r in free)
    assert all(r["goals_missed"] > 0 and r["max_error"] > 0.1 for r in held)
    (line,) = [x for x in res.stderr.splitlines() if "warning" in x]
    assert line == ("rik: warning: pink at posture cost 1 misses goals of the path by more than "
                    f"the tolerance (cycles 1-2; up to {max(r['goals_missed'] for r in held)} "
                    f"of them, max error {max(r['max_error'] for r in held):.3g})")


def test_pink_refuses_an_arm_it_has_no_urdf_file_of():
    # a pendulum with other links has the paper's name, but not its URDF file: pink would
    # follow the path with the paper's arm and return that arm's loop
    short = rik.PlanarPendulum(a=(0.6, 0.6, 0.6))
    with pytest.raises(ValueError, match="pink needs an arm from a URDF file"):
        as_urdf_robot(short)
    assert as_urdf_robot(rik.PlanarPendulum()).name == "pendulum-urdf"


@pytest.mark.parametrize("links", [[1.0, 1.0, 1.0], np.ones(3), np.full(3, 0.6)])
def test_pink_reads_a_pendulum_s_links_as_numbers_whatever_holds_them(links):
    # the printed links as a list or an array are the paper's pendulum (pink runs its URDF
    # file); other links are refused by name, not with numpy's "truth value is ambiguous"
    pendulum = rik.PlanarPendulum(a=links)
    if np.array_equal(links, rik.PlanarPendulum().a):
        assert as_urdf_robot(pendulum).name == "pendulum-urdf"
    else:
        with pytest.raises(ValueError, match="pink needs an arm from a URDF file"):
            as_urdf_robot(pendulum)


def test_pink_s_drift_checks_q0_on_the_path_as_the_other_methods_do(panda_setup):
    from rik.core.band import StartError

    robot, path, q0 = panda_setup
    off = np.array(q0, dtype=float)
    off[1] += 0.2
    for method in ("pinv", "pink"):
        with pytest.raises(StartError, match="q0 is not on the start of the path"):
            repeat_path(robot, path, off, method, cycles=1)


@pytest.mark.parametrize("follow", ["pink_loop", "repeat_path"])
def test_pink_checks_the_path_the_start_and_the_reach_as_solve_does(panda_setup, follow):
    from rik.core.band import StartError
    from rik.core.paths import PathError
    from rik.core.setups import ReachError

    robot, path, q0 = panda_setup

    def run(p, q):
        if follow == "pink_loop":
            return pink_loop(robot, p, q, grid=20)
        return repeat_path(robot, p, q, "pink", cycles=1, grid=20)

    off = np.array(q0, dtype=float)
    off[1] += 0.2
    for p, q, error, words in [
        (path, off, StartError, "q0 is not on the start of the path"),
        (lambda s: path(0.75 * np.asarray(s)), q0, PathError, "the path is open"),
        (lambda s: path(s) + np.array([2.0, 0.0, 0.0]), q0, ReachError, "leaves the panda's reach"),
    ]:
        with pytest.raises(error, match=words):
            run(p, q)
        for cls in (PathError, ReachError):  # the solve of the same inputs raises the same
            if error is cls:
                with pytest.raises(cls):
                    rik.solve(robot, p, q, "pinv", grid=20)


def test_pink_refuses_a_start_beyond_the_joint_limits_it_enforces(panda_setup):
    from rik.core.band import StartError

    robot, path, q0 = panda_setup
    beyond = np.array(q0, dtype=float)
    beyond[6] = robot.upper[6] + 0.3  # the hand's spin: the tool point stays on x(0)
    assert np.linalg.norm(robot.fk(beyond) - path(0.0)) < 1e-9
    with pytest.raises(StartError, match="cannot start beyond them: q0 takes panda_joint7"):
        pink_loop(robot, path, beyond, grid=20)


def test_pink_follows_a_pose_path_in_orientation_too():
    # the target's rotation is x(s)[3:] row by row: read as its transpose, pink aims at the
    # wrong orientation and misses most goals
    robot = panda("pose")
    path = read_arm_path_csv(os.path.join(ROOT, "rik", "data", "panda_loop_pose.csv"), "pose")
    loop = pink_loop(robot, path, arm_start(robot, path), grid=20)
    assert loop.info["goals_missed"] == 0
    assert loop.max_node_error < paper.NEWTON_TOL


def test_pink_s_orientation_cost_is_the_pose_distance_s_rho(monkeypatch):
    # the module docstring: orientation cost rho per radian (rho: the robot's length_scale)
    import pink.tasks

    made = []

    class Recorded(pink.tasks.FrameTask):
        def __init__(self, *args, **kwargs):
            made.append(kwargs)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(pink.tasks, "FrameTask", Recorded)
    robot = panda("pose")
    path = read_arm_path_csv(os.path.join(ROOT, "rik", "data", "panda_loop_pose.csv"), "pose")
    pink_loop(robot, path, arm_start(robot, path), grid=4)
    assert made == [{"position_cost": 1.0, "orientation_cost": robot.length_scale}]
    assert robot.length_scale == 0.1


def test_pink_s_posture_task_pulls_towards_q_ref_not_towards_the_start():
    # from another posture on x(0), 28 degrees from q(0), a posture task towards q_ref = q(0)
    # brings the arm back to q(0) within the cycle; towards its own start it would stay away
    from rik.beyond.pink_ik import pink_cycle
    from rik.beyond.urdf import paper_urdf
    from rik.core.setups import start_on_path

    st, arm = rik.paper_setup("pendulum", 1), paper_urdf("pendulum")
    start = start_on_path(arm, st.path, guess=st.q0 + np.array([0.2, -0.4, 0.2]))
    assert np.rad2deg(np.linalg.norm(start - st.q0)) > 20
    loop = pink_cycle(arm, st.path, start, posture_cost=1e-2, q_ref=st.q0)
    assert loop.info["goals_missed"] == 0
    assert np.rad2deg(np.linalg.norm(loop.q[-1] - st.q0)) < 0.1


@pytest.mark.parametrize("turn", [1, -1])
def test_pink_s_loop_round_the_base_winds_the_way_the_path_goes(turn):
    # a circle round the pendulum's base, anticlockwise (turn 1) or clockwise: the first joint
    # makes the turn the path makes, and the closure counts that turn as closed
    from rik.beyond.urdf import paper_urdf
    from rik.core.paths import path_from_points
    from rik.core.setups import start_on_path

    arm = paper_urdf("pendulum")
    t = turn * np.linspace(0, 2 * np.pi, 13)
    path = path_from_points(1.2 * np.c_[np.cos(t), np.sin(t)])
    loop = pink_loop(arm, path, start_on_path(arm, path), grid=60)
    assert loop.winding == (turn, 0, 0)
    assert loop.info["goals_missed"] == 0
