"""The joint-limit term: zero inside the margins, its gradient the derivative of its value."""
import numpy as np
import pytest

pytest.importorskip("pinocchio")

from test_urdf import RAIL

from rik.beyond.limits import JointLimitTerm
from rik.beyond.urdf import UrdfRobot, panda


def test_zero_inside_and_weight_at_the_limit():
    robot = panda()
    term = JointLimitTerm(robot, margin=np.deg2rad(10), weight=3.0)
    assert term.value(robot.neutral) == 0.0
    q = robot.neutral.copy()
    q[3] = robot.upper[3]
    assert np.isclose(term.value(q), 3.0)


@pytest.mark.parametrize("robot", [panda(), UrdfRobot.from_urdf(RAIL, "end")])
def test_gradient_is_the_central_difference_of_the_value(robot):
    term = JointLimitTerm(robot, margin=0.3, weight=2.0, prismatic_margin=0.1)
    rng = np.random.default_rng(4)
    lo, up = robot.lower - 0.2, robot.upper + 0.2
    Q = rng.uniform(lo, up, (50, robot.n_joints))
    G = term.gradient(Q)
    h = 1e-6
    for j in range(robot.n_joints):
        e = np.zeros(robot.n_joints)
        e[j] = h
        fd = (term.value(Q + e) - term.value(Q - e)) / (2 * h)
        assert np.abs(fd - G[:, j]).max() < 1e-6
    assert (G != 0).any()


def test_the_start_keeps_off_the_limits_where_plain_newton_does_not():
    import os

    from test_urdf import ARM7

    from rik.beyond.posepath import read_arm_path_csv
    from rik.beyond.urdf import arm_start
    from rik.core.setups import start_on_path

    robot = UrdfRobot.from_urdf(ARM7, "tool", "pose")
    path = read_arm_path_csv(os.path.join(os.path.dirname(ARM7), "..", "..", "rik", "data",
                                          "panda_loop_pose.csv"), "pose")
    plain = start_on_path(robot, path)
    kept = arm_start(robot, path)
    assert robot.limit_violation(plain)["deg"] > 10.0
    assert robot.limit_violation(kept)["deg"] == 0.0
    assert np.abs(robot.task_error(path(0.0), robot.fk(kept))).max() < 1e-6


def test_the_margin_is_capped_at_half_the_range():
    # a margin wider than half the range would push from mid-range: capped, f is 0 there and
    # the weight at a limit
    from rik.beyond.limits import JointLimitTerm

    class Arm:
        lower, upper, joint_kinds = np.array([-0.1, -0.1]), np.array([0.1, 0.1]), ("revolute",) * 2

    term = JointLimitTerm(Arm(), margin=0.5, weight=2.0)
    assert np.allclose(term.margin, 0.1)
    assert float(term.value(np.zeros(2))) == 0.0
    assert float(term.value(np.array([0.0, 0.1]))) == pytest.approx(2.0, abs=1e-12)
