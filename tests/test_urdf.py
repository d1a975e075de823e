"""Robots from URDF files: agreement with Pinocchio, with eqs. (18)-(19), with the Panda's DH table."""
import dataclasses
import os

import numpy as np
import pytest

pytest.importorskip("pinocchio")

from rik import PlanarPendulum, Puma
from rik.beyond.urdf import UrdfError, UrdfRobot, panda, paper_urdf, so3_log

HERE = os.path.dirname(__file__)
ARM7 = os.path.join(HERE, "data", "arm7.urdf")
RAIL = os.path.join(HERE, "data", "rail.urdf")

# The Panda's modified DH parameters as Franka publishes them: a_{i-1}, d_i, alpha_{i-1}, limits
PANDA_DH = [(0, 0.333, 0, -2.8973, 2.8973), (0, 0, -np.pi / 2, -1.7628, 1.7628),
            (0, 0.316, np.pi / 2, -2.8973, 2.8973), (0.0825, 0, np.pi / 2, -3.0718, -0.0698),
            (-0.0825, 0.384, -np.pi / 2, -2.8973, 2.8973), (0, 0, np.pi / 2, -0.0175, 3.7525),
            (0.088, 0, np.pi / 2, -2.8973, 2.8973)]
FLANGE_D, TCP_D, HAND_TURN = 0.107, 0.1034, -np.pi / 4


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _trans(x, y, z):
    T = np.eye(4)
    T[:3, 3] = x, y, z
    return T


def panda_tcp_by_dh(q):
    """Rot_x(α) Trans_x(a) Rot_z(q) Trans_z(d) per joint, then the flange, the hand, the TCP."""
    T = np.eye(4)
    for (a, d, alpha, _, _), qi in zip(PANDA_DH, q):
        T = T @ _rx(alpha) @ _trans(a, 0, 0) @ _rz(qi) @ _trans(0, 0, d)
    return T @ _trans(0, 0, FLANGE_D) @ _rz(HAND_TURN) @ _trans(0, 0, TCP_D)


def _random_q(robot, rng, k):
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    up = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    return rng.uniform(lo, up, (k, robot.n_joints))


MODELS = [("panda", None), (ARM7, "tool"), (RAIL, "end")]


def _model(file, tip, task):
    return panda(task) if file == "panda" else UrdfRobot.from_urdf(file, tip, task)


@pytest.mark.parametrize("file, tip", MODELS)
@pytest.mark.parametrize("task", ["position", "pose"])
def test_numpy_kinematics_agree_with_pinocchio(file, tip, task):
    robot = _model(file, tip, task)
    rng = np.random.default_rng(12)
    Q = _random_q(robot, rng, 40)
    X, J = robot.fk(Q), robot.jacobian(Q)       # batched
    worst = 0.0
    for q, x, j in zip(Q, X, J):
        R, p, Jp = robot.pinocchio_tip(q)
        worst = max(worst, np.abs(x[:3] - p).max(), np.abs(j[:3] - Jp[:3]).max())
        if task == "pose":
            worst = max(worst, np.abs(x[3:] - R.ravel()).max(),
                        np.abs(j[3:] - robot.length_scale * Jp[3:]).max())
    assert worst < 1e-10


@pytest.mark.parametrize("file, tip, task", [(f, t, task) for f, t in MODELS
                                              for task in ("position", "pose")]
                         + [("pendulum", None, "planar")])
def test_the_weighted_hessian_is_the_derivative_of_the_jacobian(file, tip, task):
    # the optimal loop's SQP used central differences of the Jacobian before: both agree
    from rik.beyond.optimal import kinematic_hessian
    from rik.beyond.urdf import paper_urdf

    robot = paper_urdf("pendulum") if file == "pendulum" else _model(file, tip, task)
    assert robot.task == task
    rng = np.random.default_rng(5)
    Q = _random_q(robot, rng, 30)
    W = rng.normal(size=(30, robot.task_dim))
    differenced = np.einsum("bj,bjkl->bkl", W, kinematic_hessian(robot, Q))
    assert np.abs(robot.weighted_hessian(Q, W) - differenced).max() < 1e-8
    # one configuration against several weights, broadcast
    H = robot.weighted_hessian(Q[0], W[:3])
    assert H.shape == (3, robot.n_joints, robot.n_joints)
    assert np.allclose(H[2], robot.weighted_hessian(Q[0], W[2]), rtol=0, atol=1e-14)


def test_batches_beyond_one_chunk_match_row_by_row():
    robot = panda("pose")
    Q = _random_q(robot, np.random.default_rng(3), 2500)
    X, J = robot.fk(Q), robot.jacobian(Q)
    for i in (0, 1023, 1024, 2499):
        assert np.array_equal(X[i], robot.fk(Q[i]))
        assert np.array_equal(J[i], robot.jacobian(Q[i]))


def test_chain_joints_and_locked_branches():
    arm = UrdfRobot.from_urdf(ARM7, "tool", "position")
    assert arm.joint_names == ("a1", "a2", "a3", "a4", "a5", "a6", "a7")
    assert arm.lower[6] == -np.inf and arm.upper[6] == np.inf   # the continuous joint
    assert arm.model.nq == 8                                      # Pinocchio: cos, sin for a7
    q = np.array([0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 2.5])
    assert np.allclose(arm.from_pinocchio_q(arm.pinocchio_q(q)), q, atol=1e-15)
    rail = UrdfRobot.from_urdf(RAIL, "end", "position")
    assert rail.joint_kinds[0] == "prismatic"
    robot = panda()
    assert robot.n_joints == 7 and "panda_finger_joint1" not in robot.joint_names


def test_panda_urdf_against_the_dh_table():
    robot = panda("pose")
    assert np.allclose(robot.lower, [r[3] for r in PANDA_DH]) and np.allclose(
        robot.upper, [r[4] for r in PANDA_DH])
    Q = _random_q(robot, np.random.default_rng(7), 50)
    R, p = robot.tip_pose(Q)
    for q, Ri, pi in zip(Q, R, p):
        T = panda_tcp_by_dh(q)
        assert np.abs(Ri - T[:3, :3]).max() < 1e-12 and np.abs(pi - T[:3, 3]).max() < 1e-12


def test_paper_urdf_files_agree_with_eqs_18_and_19():
    rng = np.random.default_rng(18)
    for name, model in (("pendulum", PlanarPendulum()), ("puma", Puma())):
        robot = paper_urdf(name)
        Q = rng.uniform(-np.pi, np.pi, (200, model.n_joints))
        assert np.abs(robot.fk(Q) - model.fk(Q)).max() < 1e-12
        assert np.abs(robot.jacobian(Q) - model.jacobian(Q)).max() < 1e-12


def test_pose_error_is_the_log_map_and_the_jacobian_linearises_it():
    robot = panda("pose")
    rng = np.random.default_rng(5)
    q = _random_q(robot, rng, 1)[0]
    x = robot.fk(q)
    assert np.abs(robot.task_error(x, x)).max() < 1e-15
    dq = 1e-6 * rng.standard_normal(7)
    # e(goal, k(q + dq)) with goal = k(q): −J dq to first order
    e = robot.task_error(x, robot.fk(q + dq))
    assert np.abs(e + robot.jacobian(q) @ dq).max() < 1e-10
    pos, ang = robot.position_angle_errors(x, robot.fk(q + dq))
    assert pos > 0 and ang > 0
    # the rotation vector of a known rotation
    c, s = np.cos(0.3), np.sin(0.3)
    assert np.allclose(so3_log(np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])), [0, 0, 0.3])


def test_limit_violation_in_degrees_and_metres():
    robot = panda()
    q = np.array(robot.neutral)
    assert robot.limit_violation(q) == {"deg": 0.0, "m": None}
    q[3] = 0.1  # upper limit of joint 4 is −0.0698
    assert np.isclose(robot.limit_violation(q)["deg"], np.rad2deg(0.1698))
    rail = UrdfRobot.from_urdf(RAIL, "end", "position")
    assert np.isclose(rail.limit_violation([0.7, 0, 0, 0, 0, 0, 0])["m"], 0.2)


def test_joints_beyond_limits_are_named_beyond_the_slack():
    from rik.beyond.urdf import LIMIT_SLACK

    robot = panda()
    q = np.tile(robot.neutral, (3, 1))
    assert robot.joints_beyond_limits(q) == ()
    q[1, 3] = robot.upper[3] + 0.5 * LIMIT_SLACK  # rounding at the limit: not beyond it
    assert robot.joints_beyond_limits(q) == () and robot.limit_violation(q)["deg"] == 0.0
    q[2, 3], q[0, 0] = robot.upper[3] + 2 * LIMIT_SLACK, robot.lower[0] - 0.1
    assert robot.joints_beyond_limits(q) == ("panda_joint1", "panda_joint4")  # chain order


@pytest.mark.parametrize("args, words", [
    (("/no/such.urdf", "tool"), "no such URDF file"),
    ((os.path.join(HERE, "data", "rail.urdf"), "nope"), "no frame 'nope'"),
    ((os.path.join(HERE, "data", "rail.urdf"), "b2", "position"), "has 3 joints"),
    ((os.path.join(HERE, "data", "rail.urdf"), "b4", "pose"), "has 5 joints"),
    ((os.path.join(HERE, "data", "rail.urdf"), "end", "orbit"), "unknown task"),
])
def test_bad_urdf_input_is_refused(args, words):
    with pytest.raises(UrdfError, match=words):
        UrdfRobot.from_urdf(*args)


def test_unparsable_urdf_is_refused(tmp_path):
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'></robot")
    with pytest.raises(UrdfError, match="not a readable URDF"):
        UrdfRobot.from_urdf(str(bad), "a")


def _chain_urdf(n=5, joint_extra=None, axis="0 0 1", limits=(-3, 3), extra=""):
    """A serial arm of n revolute joints j0..j{n-1} to a tip; joint_extra[k] goes into joint k."""
    rows, prev = ['<robot name="arm">', '<link name="base"/>'], "base"
    for k in range(n):
        more = (joint_extra or {}).get(k, "")
        rows += [f'<link name="l{k}"/>',
                 f'<joint name="j{k}" type="revolute"><parent link="{prev}"/>'
                 f'<child link="l{k}"/><origin xyz="0 0 0.3"/>'
                 f'<axis xyz="{axis if k == 0 else "0 1 0"}"/>'
                 f'<limit lower="{limits[0]}" upper="{limits[1]}" effort="1" velocity="1"/>'
                 f'{more}</joint>']
        prev = f"l{k}"
    rows += ['<link name="tip"/>', f'<joint name="jt" type="fixed"><parent link="{prev}"/>'
             '<child link="tip"/><origin xyz="0 0 0.2"/></joint>', extra, "</robot>"]
    return "\n".join(rows)


@pytest.mark.parametrize("text, words", [
    # a link with two parents: Pinocchio would crash on the reduced model (a segfault)
    (_chain_urdf(extra='<joint name="jloop" type="revolute"><parent link="l0"/>'
                       '<child link="l3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" '
                       'effort="1" velocity="1"/></joint>'),
     "link 'l3' has two parent joints \\('j3' and 'jloop'\\), a closed chain"),
    (_chain_urdf(joint_extra={2: '<mimic joint="j1"/>'}), "joint 'j2' on the chain .* mimics"),
    (_chain_urdf(axis="0 0 0"), "joint 'j0' on the chain .* has a zero axis"),
    (_chain_urdf().replace('<axis xyz="0 0 1"/>', "<axis/>"), "has a zero axis"),  # as urdfdom
    # urdfdom refuses it first (rik's own check names it for a file urdfdom reads)
    (_chain_urdf(limits=("nan", 3)), r"limit element for joint \[j0\] .*lower value \(nan\)"),
    (_chain_urdf(limits=(3, -3)), "lower limit 3 above its upper limit -3"),
])
def test_urdf_a_serial_chain_cannot_hold_is_refused_by_name(tmp_path, text, words):
    file = tmp_path / "arm.urdf"
    file.write_text(text)
    with pytest.raises(UrdfError, match=words):
        UrdfRobot.from_urdf(str(file), "tip", "position")


def test_a_mimic_joint_off_the_chain_is_locked_not_refused(tmp_path):
    finger = ('<link name="f"/><joint name="jf" type="revolute"><parent link="l4"/>'
              '<child link="f"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" '
              'velocity="1"/><mimic joint="j4"/></joint>')
    file = tmp_path / "arm.urdf"
    file.write_text(_chain_urdf(extra=finger))
    robot = UrdfRobot.from_urdf(str(file), "tip", "position")
    assert robot.joint_names == tuple(f"j{k}" for k in range(5))


def test_a_folder_is_not_a_urdf_file(tmp_path):
    with pytest.raises(UrdfError, match="a folder, not a URDF file"):
        UrdfRobot.from_urdf(str(tmp_path), "tip")


def test_so3_log_matches_scipy_over_the_whole_range():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(11)
    rv = rng.standard_normal((5000, 3))
    rv *= (rng.uniform(0, np.pi - 1e-6, 5000) / np.linalg.norm(rv, axis=1))[:, None]
    rv[:3] *= 1e-10          # tiny angles
    rv[3:6] *= (np.pi - 0.05) / np.linalg.norm(rv[3:6], axis=1)[:, None]  # near pi
    got = so3_log(Rotation.from_rotvec(rv).as_matrix())
    assert np.abs(got - rv).max() < 1e-9


def test_a_joint_with_no_range_is_refused_as_locked(tmp_path):
    with open(ARM7) as fh:
        text = fh.read()
    one = '<limit lower="-2.96" upper="2.96"'
    assert one in text
    file = tmp_path / "arm7.urdf"
    file.write_text(text.replace(one, '<limit lower="0" upper="0"', 1))  # joint a1
    with pytest.raises(UrdfError, match=f"^{file}: joint 'a1' on the chain to 'tool' has no range "
                                        r"\(lower = upper = 0\); give the range it moves in "
                                        r'\(or type="continuous" if it turns without end\), or '
                                        'make it type="fixed" if it does not move$'):
        UrdfRobot.from_urdf(str(file), "tool", "position")
    # a limit of effort and velocity only: URDF's lower and upper default to 0
    file.write_text(text.replace(one, "<limit", 1))
    with pytest.raises(UrdfError, match="joint 'a1' on the chain to 'tool' has no range: its "
                                        "<limit> gives no lower or upper, which URDF reads as 0; "
                                        "give the range it moves in"):
        UrdfRobot.from_urdf(str(file), "tool", "position")


def test_a_joint_limit_term_refuses_a_joint_with_no_range():
    from rik.beyond.limits import JointLimitTerm

    class Arm:  # a robot built elsewhere, its joint 1 without range
        lower, upper = np.array([-1.0, 0.5, -np.inf]), np.array([1.0, 0.5, np.inf])
        joint_kinds = ("revolute", "prismatic", "revolute")

    with pytest.raises(ValueError, match="joint 1 has no range .* needs lower < upper"):
        JointLimitTerm(Arm())


@pytest.mark.parametrize("args, words", [
    ((ARM7, None, "position"), "the tip must be a frame name \\(a non-empty str\\), got None"),
    ((ARM7, 3), "the tip must be a frame name \\(a non-empty str\\), got 3"),
    ((ARM7, ""), "the tip must be a frame name \\(a non-empty str\\), got ''"),
    ((ARM7, "tool", None), "unknown task None"),
    ((ARM7, "tool", ["pose"]), "unknown task \\['pose'\\]"),
    ((None, "tool"), "the URDF file must be a path \\(a str or os.PathLike\\), got None"),
    ((3, "tool"), "the URDF file must be a path \\(a str or os.PathLike\\), got 3"),
])
def test_arguments_of_the_wrong_type_raise_urdf_error(args, words):
    with pytest.raises(UrdfError, match=words):
        UrdfRobot.from_urdf(*args)


def test_a_pathlib_path_names_a_urdf_file():
    import pathlib

    assert UrdfRobot.from_urdf(pathlib.Path(ARM7), "tool").n_joints == 7


def test_user_setup_checks_a_urdf_arm_s_reach_from_its_first_joint():
    import rik
    from rik.core.setups import ReachError

    here = os.path.dirname(__file__)
    arm = UrdfRobot.from_urdf(os.path.join(here, "data", "planar4.urdf"), "tool", "planar")
    assert arm.reach_bound == pytest.approx(1.0)  # links of 0.4, 0.3, 0.2 and 0.1 m

    def ellipse(s, x_radius):
        s = np.asarray(s, dtype=float)
        return np.stack([0.6 - x_radius * np.cos(2 * np.pi * s), 0.2 * np.sin(2 * np.pi * s)], -1)

    rik.user_setup(arm, lambda s: ellipse(s, 0.35))  # within reach: 0.95 m at most
    with pytest.raises(ReachError, match=r"planar4's reach at s = 0.421: .* from the first "
                                         r"joint, the arm reaches at most 1 m"):
        rik.user_setup(arm, lambda s: ellipse(s, 0.45))
    # a spline through waypoints within reach (0.99 m at most) that bulges beyond it between
    # two of them (to 1.019 m near s = 0.065, 1.028 m near 0.344): found with no samples but
    # its two ends
    from rik.beyond.urdf import check_arm_reach

    points = np.array([[0.98, 0], [0.7, 0.7], [0, 0.98], [-0.3, 0.3], [0.98, 0]])
    with pytest.raises(ReachError, match=r"at s = 0.0648\d*, near row 1: .* is 1.019 m"):
        check_arm_reach(arm, rik.path_from_points(points), n=1)


def test_the_automatic_start_draws_starts_within_the_limits_when_the_first_ones_stay_beyond(
        monkeypatch):
    import rik.beyond.urdf as urdf
    from rik.beyond.posepath import read_arm_path_csv
    from rik.core.robots import task_distance

    here = os.path.join(os.path.dirname(__file__), "data")
    arm = UrdfRobot.from_urdf(os.path.join(here, "spatial7.urdf"), "tool", "pose")  # j3 ±0.3
    path = read_arm_path_csv(os.path.join(here, "spatial7_pose.csv"), "pose",
                             length_scale=arm.length_scale)
    q0 = urdf.arm_start(arm, path)
    assert arm.joints_beyond_limits(q0) == ()
    assert task_distance(arm, path(0.0), arm.fk(q0)) < 1e-6
    monkeypatch.setattr(urdf.start, "START_SAMPLES", 0)  # the neutral posture and mid-range alone
    assert arm.joints_beyond_limits(urdf.arm_start(arm, path)) == ("j6",)


def test_a_pose_path_s_bulge_and_a_path_at_the_reach_are_judged_from_the_first_joint(tmp_path):
    import rik
    from rik.beyond.posepath import read_arm_path_csv
    from rik.beyond.urdf import check_arm_reach
    from rik.core.setups import ReachError, check_reach

    # the spatial7's first joint sits 0.3 m above the base: the centre of its reach
    arm = UrdfRobot.from_urdf(os.path.join(os.path.dirname(__file__), "data", "spatial7.urdf"),
                              "tool", "pose")
    reach, centre = arm.reach_bound, arm.base_point()
    assert reach == pytest.approx(1.08198039) and np.allclose(centre, [0.0, 0.0, 0.3])
    # waypoints within 0.99 of the reach around that point, whose spline bulges beyond it
    xy = reach * np.array([[0.98, 0], [0.7, 0.7], [0, 0.98], [-0.3, 0.3], [0.98, 0]])
    rows = ["x,y,z,qx,qy,qz,qw"] + [f"{x:.12g},{y:.12g},0.3,0,0,0,1" for x, y in xy]
    (tmp_path / "bulge.csv").write_text("\n".join(rows) + "\n")
    path = read_arm_path_csv(tmp_path / "bulge.csv", "pose", length_scale=arm.length_scale)
    with pytest.raises(ReachError, match=r"at s = 0.0648\d*, near row 1: .* is 1.102 m from "
                                         r"the first joint, the arm reaches at most 1.082 m"):
        check_arm_reach(arm, path, n=1)
    # a circle on the rim of the pendulum's reach is within it, from its URDF file as in eq. (18)
    rim = rik.make_path(1, center=(0, 0, 0), radius=3.0, dim=2)
    check_reach(rik.PlanarPendulum(), rim)
    check_reach(paper_urdf("pendulum"), rim)
    # check_reach hands its number of samples on to the arm's own check, where it takes one
    seen = []
    arm.check_reach = lambda p, n: seen.append(n) or check_arm_reach(arm, p, n)
    with pytest.raises(ReachError, match="near row 1"):
        check_reach(arm, path, n=1)
    assert seen == [1]
    arm.check_reach = lambda p: seen.append("path only")  # a check written for the path alone
    check_reach(arm, path, n=1)
    arm.check_reach = lambda p, *, n=3: seen.append(n)  # n by keyword only
    check_reach(arm, path, n=1)
    arm.check_reach = max  # a callable without a signature to read: given the path only
    with pytest.raises(TypeError, match="object is not iterable"):  # max(path), not max(path, n)
        check_reach(arm, path, n=1)
    assert seen == [1, "path only", 1]


def test_a_planar_arm_too_short_for_a_position_task_is_told_of_the_planar_task():
    planar4 = os.path.join(os.path.dirname(__file__), "data", "planar4.urdf")
    # three joints of the x-y plane: no redundancy in x, y, z, one in x, y
    with pytest.raises(UrdfError, match=r"has 3 joints; a position task of dimension 3 needs "
                                        r"more \(a redundant arm\); this arm moves its tip in "
                                        r"the x-y plane only: .*--task planar"):
        UrdfRobot.from_urdf(planar4, "l3", "position")
    assert UrdfRobot.from_urdf(planar4, "l3", "planar").n_joints == 3
    # a spatial arm that is too short is not told so
    with pytest.raises(UrdfError, match=r"needs more \(a redundant arm\)$"):
        UrdfRobot.from_urdf(os.path.join(os.path.dirname(__file__), "data", "spatial7.urdf"),
                            "l3", "position")


def test_joints_beyond_limits_names_a_wrong_shape():
    arm = panda()
    with pytest.raises(ValueError, match=r"configurations of 7 joints .*got shape \(5,\)"):
        arm.joints_beyond_limits(np.zeros(5))
    assert arm.joints_beyond_limits(np.zeros((2, 7))) == ("panda_joint4",)


def test_the_planar_task_refuses_an_arm_that_moves_its_tip_along_z(tmp_path):
    # a spatial arm (a pitch joint after the base's yaw) would leave the tip's z free
    file = tmp_path / "spatial4.urdf"  # 4 joints: z, y, z, z
    file.write_text(
        '<robot name="spatial4"><link name="base"/><link name="l1"/><link name="l2"/>'
        '<link name="l3"/><link name="l4"/><link name="l5"/>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>'
        '<origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/>'
        '<origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>'
        '<origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>'
        '<limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        '<joint name="j5" type="fixed"><parent link="l4"/><child link="l5"/>'
        '<origin xyz="0.1 0 0"/></joint></robot>')
    with pytest.raises(UrdfError, match="also moves its tip along z; the planar task"):
        UrdfRobot.from_urdf(str(file), "l5", "planar")
    assert UrdfRobot.from_urdf(str(file), "l5", "position").n_joints == 4  # x, y, z: fine
    planar4 = os.path.join(os.path.dirname(__file__), "data", "planar4.urdf")
    assert UrdfRobot.from_urdf(planar4, "tool", "planar").task == "planar"


@pytest.mark.parametrize("kwargs, words", [
    ({"length_scale": "1"}, "length scale must be a positive number"),
    ({"length_scale": True}, "length scale must be a positive number"),
    ({"neutral": "abcd"}, "neutral needs 7 joint angles .*real numbers"),
    ({"neutral": [np.nan] * 7}, "neutral needs 7 joint angles .*finite"),
    ({"neutral": [0.0] * 6}, "neutral needs 7 joint angles .*got 6"),
])
def test_from_urdf_names_a_bad_length_scale_or_neutral_posture(kwargs, words):
    with pytest.raises(UrdfError, match=words):
        UrdfRobot.from_urdf(ARM7, "tool", "position", **kwargs)


@pytest.mark.parametrize("rpy, axis", [("3.14159 0 0", "0 0 1"),  # upside down, pi to 6 digits
                                       ("1.5708 0 0", "0 1 0")])  # y turned onto z, 4 digits
def test_the_planar_task_takes_a_planar_arm_whose_urdf_rounds_its_angles(tmp_path, rpy, axis):
    # the angles in the URDF's own digits: each axis is off ±z by a few µrad
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i - 1}"/><child link="l{i}"/>'
        f'<origin xyz="{0 if i == 1 else 0.3} 0 0" rpy="{rpy if i == 1 else "0 0 0"}"/>'
        f'<axis xyz="{axis}"/><limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>'
        for i in range(1, 4))
    file = tmp_path / "rounded3.urdf"
    file.write_text('<robot name="rounded3">' + "".join(f'<link name="l{i}"/>' for i in range(4))
                    + '<link name="tip"/>' + joints + '<joint name="t" type="fixed"><parent '
                    'link="l3"/><child link="tip"/><origin xyz="0.3 0 0"/></joint></robot>')
    arm = UrdfRobot.from_urdf(str(file), "tip", "planar")  # was: 'also moves its tip along z'
    assert arm.task == "planar" and arm.n_joints == 3


def test_a_placement_cell_of_a_urdf_arm_starts_as_its_own_start_search_says():
    # the placement map starts a URDF arm where solve's user_setup does: off its limits
    from rik.beyond.placement import Placement, loop_at

    arm = paper_urdf("pendulum")
    asked, own = [], arm.start_on
    arm.start_on = lambda path: asked.append(path) or own(path)
    row = loop_at(Placement(arm, 1, (1.0, 1.0, 0.0), 0.3, 4))
    assert row["status"] == "ok" and len(asked) == 1


def test_a_urdf_arm_s_digest_tells_its_limits_and_length_scale_apart():
    from dataclasses import replace

    from rik.beyond.sweep import robot_digest

    arm = panda("pose")
    assert robot_digest(arm) == robot_digest(panda("pose"))
    assert robot_digest(arm) != robot_digest(panda("pose", length_scale=1.0))
    assert robot_digest(arm) != robot_digest(replace(arm, upper=arm.upper - 0.1))


def test_a_pose_s_angle_error_is_in_radians_whatever_the_length_scale():
    from rik.beyond.urdf import panda

    robot = panda("pose")
    goal = robot.fk(robot.neutral)
    c, s = np.cos(0.3), np.sin(0.3)
    x = goal.copy()
    x[3:] = (np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]]) @ goal[3:].reshape(3, 3)).ravel()
    pos, angle = robot.position_angle_errors(goal, x)
    assert pos == 0 and angle == pytest.approx(0.3, abs=1e-12)  # 0.3 rad about z


def test_the_reach_bound_of_an_arm_on_a_rail_by_hand():
    # the distances between consecutive joint origins of tests/data/rail.urdf, plus the
    # slide's stroke: the larger of its limits' magnitudes (0.5 m), not their span (1 m)
    arm = UrdfRobot.from_urdf(RAIL, "end")
    by_hand = (0.1 + 0.3 + 0.3 + np.hypot(0.2, 0.05) + np.hypot(0.1, 0.05) + 0.1) + 0.5
    assert arm.reach_bound == pytest.approx(by_hand, rel=1e-12)


def test_a_joint_a_ten_thousandth_beyond_its_limit_counts_in_degrees_and_by_name():
    robot = panda()
    q = np.array(robot.neutral)
    q[3] = robot.upper[3] + 1e-4
    assert robot.limit_violation(q)["deg"] == pytest.approx(np.rad2deg(1e-4), abs=1e-9)
    assert robot.joints_beyond_limits(q) == ("panda_joint4",)


def test_the_reach_is_measured_from_the_first_joint_s_origin_not_the_base_s():
    from rik import make_path
    from rik.beyond.urdf import panda
    from rik.beyond.urdf.reach import check_arm_reach

    arm = panda()
    centre = arm.base_point() + np.array([0.0, 0.0, 0.85 * arm.reach_bound])
    ring = make_path(1, center=tuple(centre), radius=0.05)
    d = np.linalg.norm(ring(np.linspace(0, 1, 2001)), axis=1)
    assert d.min() > arm.reach_bound  # out of reach from the base frame's origin: 0.333 m below
    check_arm_reach(arm, ring)  # within reach from the first joint: accepted


def test_a_reach_peak_between_the_samples_and_the_knots_is_found():
    from rik.beyond.urdf import panda
    from rik.beyond.urdf.reach import check_arm_reach
    from rik.core.paths import path_from_points
    from rik.core.setups import ReachError

    arm = panda()
    c, reach = arm.base_point(), arm.reach_bound
    t = np.deg2rad([0, 20, 40, 200])  # the long piece bulges out between its knots

    def path(scale):
        pts = c + scale * reach * np.c_[np.cos(t), np.sin(t), 0 * t]
        return path_from_points(np.vstack([pts, pts[:1]]))

    s = np.linspace(0, 1, 200_001)
    peak = np.linalg.norm(path(1.0)(s) - c, axis=1).max() / reach
    p = path(1.002 / peak)  # the peak 0.2 % beyond the reach, the waypoints within it
    dist = np.linalg.norm(p(np.r_[np.arange(7) / 6, p.knots]) - c, axis=1)
    assert dist.max() < reach < np.linalg.norm(p(s) - c, axis=1).max()
    with pytest.raises(ReachError, match="leaves the panda's reach"):
        check_arm_reach(arm, p, n=6)


@pytest.mark.parametrize("a", [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0.3, -0.5, 0.2), (0, 0.6, -0.8)])
def test_rotation_onto_z_is_a_rotation_taking_z_onto_the_axis(a):
    from rik.beyond.urdf.rotations import _rotation_onto_z

    a = np.asarray(a, dtype=float)
    C = _rotation_onto_z(a)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(C) == pytest.approx(1.0)
    np.testing.assert_allclose(C @ [0, 0, 1], a / np.linalg.norm(a), atol=1e-12)


def test_so3_log_has_the_sign_of_every_axis():
    from scipy.spatial.transform import Rotation

    from rik.beyond.urdf import so3_log

    rv = np.array([[0.2, -0.5, 0.7], [-1.0, 0.3, 0.4], [0.0, 2.5, 0.0], [0.1, 0.0, -2.9]])
    np.testing.assert_allclose(so3_log(Rotation.from_rotvec(rv).as_matrix()), rv, atol=1e-12)


def _root(joints):
    import xml.etree.ElementTree as ET

    return ET.fromstring(f'<robot name="r"><link name="a"/><link name="b"/>{joints}</robot>')


def test_an_axis_element_without_xyz_is_a_zero_axis():
    from rik.beyond.urdf.reading import _check_joints

    root = _root('<joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis/>'
                 '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>')
    assert _check_joints("f.urdf", root) == {"j": "has a zero axis"}


def test_a_continuous_joint_that_mimics_another_is_one_rik_cannot_plan():
    from rik.beyond.urdf.reading import _check_joints

    root = _root('<joint name="j" type="continuous"><parent link="a"/><child link="b"/>'
                 '<axis xyz="0 0 1"/><mimic joint="k"/></joint>')
    assert _check_joints("f.urdf", root) == {"j": "mimics another joint; rik plans independent joints"}


def test_a_roslaunch_substitution_marks_a_xacro_file():
    from rik.beyond.urdf import UrdfError
    from rik.beyond.urdf.reading import _check_not_xacro

    root = _root('<joint name="j" type="fixed"><parent link="a"/><child link="b"/>'
                 '<origin xyz="$(arg x) 0 0"/></joint>')
    with pytest.raises(UrdfError, match=r"is a xacro file \(substitution '\$\(arg x\) 0 0'"):
        _check_not_xacro("f.urdf", root)


# --- rik.beyond.urdf.start: room for the turns of a loop round the base ---------------------

@dataclasses.dataclass(frozen=True)
class _OneJoint:
    """A stand-in arm of one joint: only its limits and neutral posture are read here."""
    lower: np.ndarray
    upper: np.ndarray
    neutral: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(1))


def test_a_clockwise_turn_is_given_room_below_the_start(monkeypatch):
    # k = -1: the loop covers q0 - 2π .. q0, so a start 0.5 rad above a lower limit of -1 is
    # moved a whole turn up (to 0.5 + 2π, within the upper limit 7), where the loop fits
    from rik.beyond.urdf import start

    monkeypatch.setattr(start, "_turns", lambda robot, path, q0, every=True: np.array([-1]))
    arm = _OneJoint(np.array([-1.0]), np.array([7.0]))
    np.testing.assert_allclose(start._room_for_the_turns(arm, None, np.array([0.5])),
                               [0.5 + 2 * np.pi])


@pytest.mark.parametrize("low, high, excess", [(-4.0, 0.5, 1.0), (-1.0, 3.5, 0.5), (-2, 2, 0)])
def test_a_turn_beyond_either_limit_is_an_excess(monkeypatch, low, high, excess):
    from rik.beyond.urdf import start

    monkeypatch.setattr(start, "_turn_spans", lambda robot, path, q0: [(0, low, high)])
    arm = _OneJoint(np.array([-3.0]), np.array([3.0]))
    assert start._turns_excess(arm, None, np.zeros(1)) == pytest.approx(excess)


def test_the_limits_are_narrowed_on_the_side_each_turn_goes(monkeypatch):
    # an anticlockwise turn from q0 = 1 covers 1 .. 1 + 2π: a start within the narrowed limits
    # leaves that room, so the upper limit comes down by 2π and the lower one stays
    from rik.beyond.urdf import start

    monkeypatch.setattr(start, "_turn_spans", lambda robot, path, q0: [(0, 1.0, 1.0 + 2 * np.pi)])
    arm = _OneJoint(np.array([-10.0]), np.array([10.0]), np.array([5.0]))
    narrowed = start._narrowed_for_the_turns(arm, None, np.array([1.0]))
    np.testing.assert_allclose([narrowed.lower[0], narrowed.upper[0]], [-10, 10 - 2 * np.pi])
    np.testing.assert_allclose(narrowed.neutral, [10 - 2 * np.pi])  # brought within them
    small = _OneJoint(np.array([0.0]), np.array([6.0]))  # a range shorter than the turn
    assert start._narrowed_for_the_turns(small, None, np.array([1.0])) is None
