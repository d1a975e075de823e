"""The URDF review's defects: paths round the base (winding of a URDF arm's first joint),
urdfdom's reasons for malformed files, cycles, xacro files, prismatic joints on the command
line (metres, not degrees), and the small ones (/dev/zero, unread quaternions, pose columns)."""
import json
import os
import re

import numpy as np
import pytest

pytest.importorskip("pinocchio")

import rik
from rik import paper
from rik.beyond.urdf import UrdfError, UrdfRobot, arm_start, urdfdom_error
from rik.core.robots import revolute_joints
from rik.core.winding import joint_turns, path_winding

HERE = os.path.dirname(__file__)
RAIL = os.path.join(HERE, "data", "rail.urdf")
POSE = os.path.join(os.path.dirname(HERE), "rik", "data", "panda_loop_pose.csv")
TOL = paper.NEWTON_TOL

# a UR5-like arm (the reviewer's): shoulder pan about z, 0.089 m above the mount
UR5 = """<?xml version="1.0"?>
<robot name="ur5like">
  <link name="world"/><link name="base_link"/><link name="shoulder_link"/>
  <link name="upper_arm_link"/><link name="forearm_link"/><link name="wrist_1_link"/>
  <link name="wrist_2_link"/><link name="wrist_3_link"/><link name="tool0"/>
  <joint name="world_joint" type="fixed"><parent link="world"/><child link="base_link"/>
    <origin xyz="MOUNT_XYZ" rpy="MOUNT_RPY"/></joint>
  <joint name="shoulder_pan_joint" type="revolute"><parent link="base_link"/>
    <child link="shoulder_link"/><origin xyz="0 0 0.089159"/><axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1" velocity="1"/></joint>
  <joint name="shoulder_lift_joint" type="revolute"><parent link="shoulder_link"/>
    <child link="upper_arm_link"/><origin xyz="0 0.13585 0" rpy="0 1.570796325 0"/>
    <axis xyz="0 1 0"/><limit lower="-6.2832" upper="6.2832" effort="1" velocity="1"/></joint>
  <joint name="elbow_joint" type="revolute"><parent link="upper_arm_link"/>
    <child link="forearm_link"/><origin xyz="0 -0.1197 0.425"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="1" velocity="1"/></joint>
  <joint name="wrist_1_joint" type="revolute"><parent link="forearm_link"/>
    <child link="wrist_1_link"/><origin xyz="0 0 0.39225" rpy="0 1.570796325 0"/>
    <axis xyz="0 1 0"/><limit lower="-6.2832" upper="6.2832" effort="1" velocity="1"/></joint>
  <joint name="wrist_2_joint" type="revolute"><parent link="wrist_1_link"/>
    <child link="wrist_2_link"/><origin xyz="0 0.093 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="1" velocity="1"/></joint>
  <joint name="wrist_3_joint" type="revolute"><parent link="wrist_2_link"/>
    <child link="wrist_3_link"/><origin xyz="0 0 0.09465"/><axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="1" velocity="1"/></joint>
  <joint name="ee_fixed_joint" type="fixed"><parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.570796325"/></joint>
</robot>
"""


def _ur5(tmp_path, xyz="0 0 0", rpy="0 0 0"):
    file = tmp_path / "ur5.urdf"
    file.write_text(UR5.replace("MOUNT_XYZ", xyz).replace("MOUNT_RPY", rpy))
    return UrdfRobot.from_urdf(str(file), "tool0"), str(file)


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _circle(centre, normal, radius, n=36, turns=1):
    """n points of a circle round `normal` through `centre` (counter-clockwise about it)."""
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    u = np.cross(normal, [1.0, 0.0, 0.0])
    u = u / np.linalg.norm(u) if np.linalg.norm(u) > 1e-6 else np.array([0.0, 1.0, 0.0])
    v = np.cross(normal, u)
    t = turns * np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.asarray(centre) + radius * (np.outer(np.cos(t), u) + np.outer(np.sin(t), v))


# ---------------------------------------------------------------- 1. winding of a URDF arm
def test_ur5_round_the_base_closes_with_one_turn_of_joint_1(tmp_path):
    robot, _ = _ur5(tmp_path)
    assert robot.winding_axis == ((0.0, 0.0, 0.089159), (0.0, 0.0, 1.0))
    path = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45), close=True)
    st, _ = rik.user_setup(robot, path, arm_start(robot, path))
    loop = rik.solve(robot, path, st.q0, "scheme2")
    assert loop.winding == (1, 0, 0, 0, 0, 0) and loop.closed
    turn = np.rad2deg(loop.q[-1] - loop.q[0])
    assert turn[0] == pytest.approx(360.0, abs=1e-9) and np.all(turn[1:] == 0)
    assert loop.max_node_error < TOL
    # the automatic start leaves joint 1 room for its turn (its limits span two turns)
    assert robot.limit_violation(loop.q)["deg"] == 0.0


def test_the_automatic_start_makes_room_for_the_turn_or_leaves_q0(tmp_path):
    robot, _ = _ur5(tmp_path)
    path = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45), close=True)
    found = arm_start(robot, path)
    # the same posture, shifted by whole turns of joint 1 only, and within the limits over
    # the whole turn q0 .. q0 + 2π
    assert np.allclose(robot.fk(found), path(0.0), atol=1e-6)
    assert found[0] >= robot.lower[0] and found[0] + 2 * np.pi <= robot.upper[0]
    # against the turn (clockwise, k = -1) the room is below q0
    back = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45)[::-1], close=True)
    q = arm_start(robot, back)
    assert q[0] - 2 * np.pi >= robot.lower[0] and q[0] <= robot.upper[0]
    # limits that cannot hold a whole turn: the start is left as Newton found it
    tight = tmp_path / "tight.urdf"
    tight.write_text(UR5.replace("MOUNT_XYZ", "0 0 0").replace("MOUNT_RPY", "0 0 0").replace(
        'lower="-6.2832" upper="6.2832"', 'lower="-3" upper="3"', 1))
    narrow = UrdfRobot.from_urdf(str(tight), "tool0")
    q = arm_start(narrow, path)
    assert -3 <= q[0] <= 3


def _wide7(tmp_path, joint1, **kwargs):
    """A 7-joint arm (yaw, pitch, ... about z and y, straight up at q = 0) whose joint 1 spans
    ±``joint1`` rad, the others ±2.8 rad."""
    axes = ["0 0 1", "0 1 0"] * 3 + ["0 0 1"]
    lengths = (0.1, 0.2, 0.25, 0.25, 0.2, 0.2, 0.1)
    joints = "".join(
        f'<joint name="q{i}" type="revolute"><parent link="{"base" if i == 1 else f"a{i - 1}"}"/>'
        f'<child link="a{i}"/><origin xyz="0 0 {lengths[i - 1]}"/><axis xyz="{axes[i - 1]}"/>'
        f'<limit lower="{-(joint1 if i == 1 else 2.8)}" upper="{joint1 if i == 1 else 2.8}" '
        'effort="1" velocity="1"/></joint>' for i in range(1, 8))
    file = tmp_path / "wide7.urdf"
    file.write_text('<robot name="wide7"><link name="base"/>'
                    + "".join(f'<link name="a{i}"/>' for i in range(1, 8))
                    + f'<link name="flange"/>{joints}<joint name="f" type="fixed">'
                    '<parent link="a7"/><child link="flange"/><origin xyz="0 0 0.08"/>'
                    '</joint></robot>')
    return UrdfRobot.from_urdf(str(file), "flange", **kwargs)


def _round_the_base(radius, z, phase=0.0):
    t = phase + np.linspace(0, 2 * np.pi, 24, endpoint=False)
    return rik.path_from_points(np.c_[radius * np.cos(t), radius * np.sin(t), np.full(24, z)],
                                close=True)


def _starts_with_room_for_the_turn(robot, path):
    q0 = arm_start(robot, path)
    assert np.allclose(robot.fk(q0), path(0.0), atol=1e-6)
    assert not robot.joints_beyond_limits(q0)
    assert robot.lower[0] <= q0[0] and q0[0] + 2 * np.pi <= robot.upper[0]
    return q0


def test_the_automatic_start_finds_another_posture_when_no_whole_turn_makes_room(tmp_path):
    # joint 1 spans 1.05 turns (±3.3 rad); the path starts behind the base, where Newton from
    # the straight-up neutral posture reaches over the top with joint 1 at 0: no whole turn
    # of it then leaves room for the loop's turn (0 .. 360° goes 171° beyond). Facing the
    # start (joint 1 at -180°) the same turn fits, -180° .. 180°.
    robot = _wide7(tmp_path, 3.3)
    path = _round_the_base(0.6, 0.5, phase=np.pi)
    q0 = _starts_with_room_for_the_turn(robot, path)
    loop = rik.solve(robot, path, q0, "scheme2")
    assert loop.closed and loop.winding[0] == 1 and not robot.joints_beyond_limits(loop.q)


def test_the_second_search_starts_within_its_narrowed_limits(tmp_path):
    # joint 1 spans ±220° and the neutral posture is bent (joint 1 at 0): the loop's turn
    # fits only from joint 1 in [-220°, -140°]. Newton from the neutral posture, 140° outside
    # that window, failed in the narrowed search, and the start left the turn 140° beyond
    robot = _wide7(tmp_path, 3.84, neutral=(0, -0.8, 0, -2.0, 0, 1.5, 0))
    _starts_with_room_for_the_turn(robot, _round_the_base(0.3, 0.3))
    assert robot.neutral[0] == 0.0  # the robot's own neutral posture is left as it was


LIFT_PAN = """<?xml version="1.0"?>
<robot name="liftpan">
  <link name="base"/><link name="torso"/><link name="l1"/><link name="l2"/><link name="l3"/>
  <link name="tip"/>
  <joint name="lift" type="prismatic"><parent link="base"/><child link="torso"/>
    <origin xyz="0.1 0.05 0.3"/><axis xyz="0 0 1"/>
    <limit lower="0" upper="0.4" effort="1" velocity="1"/></joint>
  <joint name="pan" type="continuous"><parent link="torso"/><child link="l1"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/></joint>
  <joint name="pitch1" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="pitch2" type="revolute"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="pitch3" type="revolute"><parent link="l3"/><child link="tip"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>
"""


def test_a_lift_under_the_pan_joint_winds_the_pan_joint(tmp_path):
    # the slide runs along the pan axis, so the axis line stays put: a circle round it turns
    # the pan joint (index 1) once, not the lift
    file = tmp_path / "liftpan.urdf"
    file.write_text(LIFT_PAN)
    robot = UrdfRobot.from_urdf(str(file), "tip")
    assert robot.winding_joint == 1
    origin, direction = robot.winding_axis
    assert np.allclose(direction, [0, 0, 1]) and np.allclose(origin[:2], [0.1, 0.05])
    path = rik.path_from_points(_circle([0.1, 0.05, 0.6], [0, 0, 1], 0.5), close=True)
    assert path_winding(robot, path).tolist() == [0, 1, 0, 0, 0]
    loop = rik.solve(robot, path, arm_start(robot, path), "scheme2")
    assert loop.winding == (0, 1, 0, 0, 0) and loop.closed and loop.max_node_error < TOL
    assert np.rad2deg(loop.q[-1, 1] - loop.q[0, 1]) == pytest.approx(360.0, abs=1e-9)


def test_ur5_round_the_base_on_the_command_line(run_cli, tmp_path):
    _, file = _ur5(tmp_path)
    pts = _circle([0, 0, 0.4], [0, 0, 1], 0.45)
    rows = "\n".join(",".join(f"{v:.9f}" for v in p) for p in np.vstack([pts, pts[:1]]))
    (tmp_path / "round.csv").write_text("x,y,z\n" + rows + "\n")
    for method in ("scheme2", "optimal"):
        res = run_cli("solve", "--urdf", file, "--tip", "tool0", "--path-file", "round.csv",
                      "--method", method, "--json")
        assert res.returncode == 0, res.stderr
        d = json.loads(res.stdout)
        assert d["winding"] == [1, 0, 0, 0, 0, 0] and d["closure_deg"] == 0.0
        assert d["q_end_deg"][0] - d["q0_deg"][0] == pytest.approx(360.0, abs=1e-9)
        assert d["max_node_error"] < TOL


def test_an_offset_tilted_first_axis_is_the_winding_axis(tmp_path):
    # mounted at (0.5, 0.2, 0.1), tilted by 0.3 rad about x: joint 1 is 0.089 m up that axis
    robot, _ = _ur5(tmp_path, xyz="0.5 0.2 0.1", rpy="0.3 0 0")
    direction = _rx(0.3) @ [0, 0, 1]
    origin = np.array([0.5, 0.2, 0.1]) + 0.089159 * direction
    got_origin, got_direction = robot.winding_axis
    assert np.allclose(got_origin, origin, atol=1e-12)
    assert np.allclose(got_direction, direction, atol=1e-12)
    # it is where the kinematics put joint 1, whatever the configuration
    q = np.random.default_rng(3).uniform(-3, 3, (5, 6))
    pts, axes = robot.joint_frames(q)
    assert np.allclose(pts[:, 0], origin, atol=1e-12) and np.allclose(axes[:, 0], direction)
    # a circle round that axis winds once (backwards: -1); one round the world's z axis
    # at the origin does not go round it
    around = _circle(origin + 0.4 * direction, direction, 0.45)
    for pts_, k in ((around, 1), (around[::-1], -1), (_circle([0, 0, 0.4], [0, 0, 1], 0.2), 0)):
        assert path_winding(robot, rik.path_from_points(pts_, close=True)).tolist() == \
            [k, 0, 0, 0, 0, 0]
    path = rik.path_from_points(around, close=True)
    st, _ = rik.user_setup(robot, path, arm_start(robot, path))
    loop = rik.solve(robot, path, st.q0, "scheme2")
    assert loop.winding == (1, 0, 0, 0, 0, 0) and loop.closed and loop.max_node_error < TOL
    assert np.rad2deg(loop.q[-1, 0] - loop.q[0, 0]) == pytest.approx(360.0, abs=1e-9)


def test_an_axis_given_as_minus_z_winds_the_other_way(tmp_path):
    file = tmp_path / "flip.urdf"
    file.write_text(UR5.replace("MOUNT_XYZ", "0 0 0").replace("MOUNT_RPY", "0 0 0")
                    .replace('<axis xyz="0 0 1"/>', '<axis xyz="0 0 -1"/>', 1))
    robot = UrdfRobot.from_urdf(str(file), "tool0")
    assert np.allclose(robot.winding_axis[1], [0, 0, -1])
    path = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45), close=True)
    assert path_winding(robot, path).tolist() == [-1, 0, 0, 0, 0, 0]


def test_a_prismatic_first_joint_demands_no_winding():
    robot = UrdfRobot.from_urdf(RAIL, "end")  # 'slide' first, then six revolute joints
    assert robot.winding_axis is None
    assert robot.revolute.tolist() == [False] + [True] * 6
    # the one reading of a robot's mask: the URDF arm's own, all turning for the paper's arms
    assert revolute_joints(robot).tolist() == robot.revolute.tolist()
    assert revolute_joints(rik.Puma()).tolist() == [True] * 6
    path = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.3), close=True)
    assert path_winding(robot, path).tolist() == [0] * 7
    # whole turns count for turning joints only: 2π metres of slide are no turn
    q0 = np.zeros(7)
    assert joint_turns(robot, q0, q0 + 2 * np.pi).tolist() == [0] + [1] * 6


# ---------------------------------------------------------------- 2.-4. malformed files
def _arm(joints=4, swap=None, extra=""):
    """base -> l1 -> ... -> tip through revolute joints j1..j{joints}; swap: (old, new) text."""
    links = ["base"] + [f"l{k}" for k in range(1, joints)] + ["tip"]
    rows = ['<?xml version="1.0"?><robot name="arm">'] + [f'<link name="{n}"/>' for n in links]
    for k in range(1, joints + 1):
        rows.append(f'<joint name="j{k}" type="revolute"><parent link="{links[k - 1]}"/>'
                    f'<child link="{links[k]}"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>'
                    '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>')
    text = "\n".join(rows + [extra, "</robot>"])
    return text.replace(*swap) if swap else text


J3 = '<joint name="j3" type="revolute"><parent link="l2"/>'
MALFORMED = {
    "missing parent link": (_arm(swap=(J3, J3.replace('"l2"', '"ghost"'))),
                            ": not a valid URDF file: parent link [ghost] of joint [j3] not found"),
    "non-numeric origin": (_arm(swap=(J3 + '<child link="l3"/><origin xyz="0 0 0.2"/>',
                                      J3 + '<child link="l3"/><origin xyz="0 abc 0.2"/>')),
                           ": not a valid URDF file: Malformed parent origin element for joint "
                           "[j3] (Unable to parse component [abc] to a double)"),
    "two roots": ('<robot name="x"><link name="base"/><link name="tip"/></robot>',
                  ": not a valid URDF file: Two root links found: [base] and [tip]"),
    "revolute without limit": (
        _arm(swap=(J3 + '<child link="l3"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>'
                   '<limit lower="-2" upper="2" effort="1" velocity="1"/>',
                   J3 + '<child link="l3"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>')),
        ": not a valid URDF file: Joint [j3] is of type REVOLUTE but it does not specify limits"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_urdf_says_what_urdfdom_found(tmp_path, capfd, case):
    text, words = MALFORMED[case]
    file = tmp_path / "bad.urdf"
    file.write_text(text)
    with pytest.raises(UrdfError) as err:
        UrdfRobot.from_urdf(str(file), "tip")
    assert str(err.value) == f"{file}{words}"
    assert capfd.readouterr().err == ""  # urdfdom's lines are caught, not printed


def test_urdfdom_error_drops_colours_source_lines_and_echoes():
    text = ("\x1b[31mError:   Failed to build tree: parent link [ghost] of joint [j3] not found."
            "  This is not valid according to the URDF spec. Every link you refer to ...\n"
            "         at line 262 in /project/urdfdom/urdf_parser/src/model.cpp\n\x1b[0m"
            "\x1b[31mError:   joint xml is not initialized correctly\n\x1b[0m")
    assert urdfdom_error(text) == "parent link [ghost] of joint [j3] not found"
    assert urdfdom_error("Warning: something harmless\n") == ""


def test_a_cycle_without_a_doubly_parented_link_names_its_joints(tmp_path):
    # a stray root 'a', and j1: b -> c, j2: c -> d, j3: d -> b (every link one parent)
    text = ('<robot name="c"><link name="a"/><link name="b"/><link name="c"/><link name="d"/>'
            + "".join(f'<joint name="{j}" type="revolute"><parent link="{p}"/><child link="{c}"/>'
                      '<axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/>'
                      "</joint>" for j, p, c in (("j1", "b", "c"), ("j2", "c", "d"),
                                                 ("j3", "d", "b")))
            + "</robot>")
    file = tmp_path / "cycle.urdf"
    file.write_text(text)
    with pytest.raises(UrdfError) as err:
        UrdfRobot.from_urdf(str(file), "d")
    assert str(err.value) == (f"{file}: joints 'j2', 'j3', 'j1' form a cycle of links "
                              "(c -> d -> b -> c); a URDF is a tree")


XACRO_NS = 'xmlns:xacro="http://www.ros.org/wiki/xacro"'


@pytest.mark.parametrize("text, why", [
    (_arm().replace('<robot name="arm">', f'<robot name="arm" {XACRO_NS}>'
                    '<xacro:include filename="other.xacro"/>'), "(element xacro:include)"),
    (_arm().replace('<robot name="arm">', f'<robot name="arm" {XACRO_NS}>'
                    '<xacro:property name="L" value="0.2"/>'), "(element xacro:property)"),
    (_arm(swap=(J3 + '<child link="l3"/><origin xyz="0 0 0.2"/>',
                J3 + '<child link="l3"/><origin xyz="0 0 ${L}"/>')),
     "(substitution '0 0 ${L}' in <origin> xyz)"),
    (_arm().replace('<robot name="arm">', '<robot name="arm"><xacro:include filename="o"/>'),
     "(xacro: elements without their namespace)"),
])
def test_a_xacro_file_is_refused(tmp_path, text, why):
    file = tmp_path / "arm.urdf"
    file.write_text(text)
    with pytest.raises(UrdfError) as err:
        UrdfRobot.from_urdf(str(file), "tip")
    assert str(err.value) == f"{file} is a xacro file {why}; run xacro first to get the URDF"


# ---------------------------------------------------------------- 5. prismatic joints, CLI
ARM_SLIDE = """<robot name="slider">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
  <link name="l5"/><link name="tcp"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/>
    <limit lower="-1.8" upper="1.8" effort="1" velocity="1"/></joint>
  <joint name="slide" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 0 0.2"/><axis xyz="0 0 1"/>
    <limit lower="0.0" upper="0.25" effort="1" velocity="1"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 0 0.2" rpy="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
  <joint name="spin" type="continuous"><parent link="l4"/><child link="l5"/>
    <origin xyz="0 0 0.25"/><axis xyz="1 0 0"/></joint>
  <joint name="tcp_joint" type="fixed"><parent link="l5"/><child link="tcp"/>
    <origin xyz="0.02 0 0.1"/></joint>
</robot>
"""


def _slider(tmp_path):
    """The arm with its prismatic joint 3, a small circle about its tip at a posture with the
    slide at 0.12 m, and a start on that circle's first point."""
    file = tmp_path / "slider.urdf"
    file.write_text(ARM_SLIDE)
    robot = UrdfRobot.from_urdf(str(file), "tcp")
    centre = robot.fk([0.3, 0.5, 0.12, 0.6, 0.2])
    pts = _circle(centre, [0, 0, 1], 0.04, n=24)
    rows = "\n".join(",".join(f"{v:.12f}" for v in p) for p in np.vstack([pts, pts[:1]]))
    (tmp_path / "circle.csv").write_text("x,y,z\n" + rows + "\n")
    path = rik.path_from_points(pts, close=True)
    return robot, str(file), arm_start(robot, path, guess=[0.3, 0.5, 0.12, 0.6, 0.2])


def test_q0_of_a_prismatic_joint_is_metres_in_and_out(run_cli, tmp_path):
    robot, file, q0 = _slider(tmp_path)
    assert robot.joint_kinds[2] == "prismatic" and 0.0 < q0[2] < 0.25
    given = np.where(robot.revolute, np.rad2deg(q0), q0)  # degrees, and metres for the slide
    text = ",".join(repr(float(v)) for v in given)
    common = ("solve", "--urdf", file, "--tip", "tcp", "--path-file", "circle.csv",
              "--q0", text, "--method", "scheme2")
    res = run_cli(*common, "--json", "--out", "loop.csv")
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    assert d["joint_units"] == ["deg", "deg", "m", "deg", "deg"]
    assert np.allclose(d["q0_deg"], given, rtol=0, atol=1e-12)   # the start given, as given
    assert d["q_end_deg"] == d["q0_deg"] and d["closure_deg"] == 0.0
    assert np.allclose(np.array(d["q_deg"])[:, 2], np.array(d["q_deg"])[0, 2], atol=0.05)
    import pandas as pd

    frame = pd.read_csv(tmp_path / "loop.csv")
    assert list(frame.columns[1:6]) == ["q1_deg", "q2_deg", "q3_m", "q4_deg", "q5_deg"]
    assert np.allclose(frame.iloc[0, 1:6], given, rtol=0, atol=1e-12)
    # the CSV's metres and degrees give the tool's position written beside them
    q = np.where(robot.revolute, np.deg2rad(frame.iloc[:, 1:6]), frame.iloc[:, 1:6])
    assert np.allclose(robot.fk(q), frame[["x", "y", "z"]], atol=1e-9)
    text_out = run_cli(*common)
    assert text_out.returncode == 0, text_out.stderr
    row = next(line for line in text_out.stdout.splitlines() if "q(0) [deg, m]" in line)
    assert f"{q0[2]:.4f} m" in row and f"{np.rad2deg(q0[0]):.2f}" in row


def test_a_loop_of_an_arm_with_a_slide_exports_metres_from_python(tmp_path):
    robot, _, q0 = _slider(tmp_path)
    path = rik.read_path_csv(str(tmp_path / "circle.csv"), dim=3)
    loop = rik.solve(robot, path, q0, "scheme2")
    assert loop.revolute == tuple(robot.revolute) and loop.joint_units[2] == "m"
    assert np.array_equal(loop.q_deg[:, 2], loop.q[:, 2])  # metres, as they are
    assert np.array_equal(loop.q_deg[:, 0], np.rad2deg(loop.q[:, 0]))
    loop.to_csv(tmp_path / "loop.csv")
    import pandas as pd

    frame = pd.read_csv(tmp_path / "loop.csv")
    assert list(frame.columns[1:6]) == ["q1_deg", "q2_deg", "q3_m", "q4_deg", "q5_deg"]
    assert np.allclose(frame["q3_m"], loop.q[:, 2], rtol=0, atol=1e-12)
    d = json.loads(loop.to_json())
    assert d["joint_units"] == ["deg", "deg", "m", "deg", "deg"]
    assert np.allclose(np.array(d["q_deg"])[:, 2], loop.q[:, 2], rtol=0, atol=1e-15)


def test_the_q0_note_and_its_errors_say_degrees_and_metres(run_cli, tmp_path):
    robot, file, _ = _slider(tmp_path)
    res = run_cli("solve", "--urdf", file, "--tip", "tcp", "--path-file", "circle.csv",
                  "--method", "scheme2", "--json")
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    slide = d["q0_deg"][2]
    assert 0.0 <= slide <= 0.25  # metres inside the limits, not degrees
    assert f"{slide:.4f} m" in res.stderr and "[deg, m]" in res.stderr
    res = run_cli("solve", "--urdf", file, "--tip", "tcp", "--path-file", "circle.csv",
                  "--q0", "1,2,3")
    assert res.returncode == 2 and res.stderr == "rik: error: --q0 needs 5 values for this robot, got 3\n"


# ---------------------------------------------------------------- 6. the small ones
def test_a_device_is_not_a_regular_file(run_cli):
    with pytest.raises(UrdfError, match="^/dev/zero: not a regular file"):
        UrdfRobot.from_urdf("/dev/zero", "tip")
    res = run_cli("solve", "--urdf", "/dev/zero", "--tip", "tip", "--path-file", POSE)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.startswith("rik: error: /dev/zero: not a regular file") and \
        res.stderr.count("\n") == 1


def test_a_pose_file_for_a_position_task_says_its_quaternions_go_unread(run_cli):
    res = run_cli("solve", "--robot", "panda", "--path-file", POSE, "--method", "pinv",
                  "--json")
    assert res.returncode == 0, res.stderr
    lines = res.stderr.splitlines()
    assert len(lines) == 2 and lines[0].startswith("rik: no --q0 given")
    assert lines[1] == (f"rik: {POSE} has quaternion columns; the position task reads x,y,z "
                        "only (--task pose follows the orientation too)")
    assert json.loads(res.stdout)["info"]["task"] == "position"


def test_a_pose_loop_file_labels_the_rotation_matrix(run_cli, tmp_path):
    import pandas as pd

    res = run_cli("solve", "--robot", "panda", "--task", "pose", "--path-file", POSE,
                  "--method", "pinv", "--out", "loop.csv")
    assert res.returncode == 0, res.stderr
    frame = pd.read_csv(tmp_path / "loop.csv")
    names = [f"r{i}{j}" for i in (1, 2, 3) for j in (1, 2, 3)]
    assert list(frame.columns) == (["s"] + [f"q{j}_deg" for j in range(1, 8)] + ["x", "y", "z"]
                                   + names + ["phase"])
    robot = rik.beyond.urdf.panda("pose")
    R, p = robot.tip_pose(np.deg2rad(frame[[f"q{j}_deg" for j in range(1, 8)]].to_numpy()))
    assert np.allclose(frame[names].to_numpy().reshape(-1, 3, 3), R, atol=1e-12)
    assert np.allclose(frame[["x", "y", "z"]], p, atol=1e-12)


def test_rik_exports_user_setup_and_the_urdf_error():
    assert rik.user_setup is rik.core.setups.user_setup
    assert rik.UrdfError is UrdfError and issubclass(rik.UrdfError, ValueError)


# ---------------------------------------------------------------- 6. drift of a URDF arm
def test_drift_of_a_winding_arm_shows_the_turns_its_limits_do_not_allow(tmp_path):
    from rik.beyond.drift import repeat_path

    robot, _ = _ur5(tmp_path)
    path = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45), close=True)
    q0 = arm_start(robot, path)
    recs = repeat_path(robot, path, q0, "scheme2", cycles=3)
    # every cycle closes on the same posture (no gap), one turn of joint 1 further on: the
    # first turn fits its limits (±1 turn), the next ones go beyond them by whole turns
    assert max(r["gap_deg"] for r in recs) < 1e-9 and "gap_m" not in recs[0]  # 2π rounded
    over = [r["limit_violation_deg"] for r in recs]
    assert over[0] == 0.0 and over[1] > 0.0 and over[2] == pytest.approx(over[1] + 360.0)
    assert "limit_violation_m" not in recs[0]
    # the joints named are those a cycle's own loop takes beyond their limits
    q = q0
    for rec in recs:
        loop = rik.solve(robot, path, q, "scheme2")
        excess = np.maximum(robot.lower - loop.q, loop.q - robot.upper).max(0)
        assert rec["joints_beyond_limits"] == [robot.joint_names[j]
                                               for j in np.flatnonzero(excess > 1e-6)]
        q = loop.q[-1]
    assert recs[0]["joints_beyond_limits"] == [] and recs[1]["joints_beyond_limits"]


def _slider_at(tmp_path, slide):
    """The slider arm on a small circle about its tip with the slide at ``slide`` metres, the
    circle's file, and the start."""
    file = tmp_path / "slider.urdf"
    file.write_text(ARM_SLIDE)
    robot = UrdfRobot.from_urdf(str(file), "tcp")
    guess = [0.3, 0.5, slide, 0.6, 0.2]
    pts = _circle(robot.fk(guess), [0, 0, 1], 0.04, n=24)
    rows = "\n".join(",".join(f"{v:.12f}" for v in p) for p in np.vstack([pts, pts[:1]]))
    (tmp_path / "circle.csv").write_text("x,y,z\n" + rows + "\n")
    path = rik.path_from_points(pts, close=True)
    return robot, str(file), path, arm_start(robot, path, guess=guess)


def test_drift_gap_of_an_arm_with_a_slide_is_degrees_and_metres_apart(tmp_path):
    from rik.beyond.drift import repeat_path

    robot, _, path, q0 = _slider_at(tmp_path, 0.12)
    recs = repeat_path(robot, path, q0, "pinv", cycles=2)
    end = rik.solve(robot, path, q0, "pinv").q[-1]  # where the first cycle ends
    d = end - q0
    rev = robot.revolute
    assert abs(d[2]) > 1e-5  # the slide moves, so reading its metres as radians would show
    assert recs[0]["gap_deg"] == pytest.approx(np.rad2deg(np.linalg.norm(d[rev])), rel=1e-12)
    assert recs[0]["gap_m"] == pytest.approx(abs(d[2]), rel=1e-12)
    with_slide = np.rad2deg(np.linalg.norm(d))
    assert abs(with_slide - recs[0]["gap_deg"]) > 1e-6
    assert recs[0]["limit_violation_deg"] == 0.0 and recs[0]["limit_violation_m"] == 0.0


def test_drift_limit_excess_of_a_slide_driven_past_its_limit_is_in_metres(tmp_path):
    from rik.beyond.drift import repeat_path

    # the slide's upper limit is 0.25 m; the circle about a tip with it at 0.249 m drives it
    # beyond
    robot, _, path, q0 = _slider_at(tmp_path, 0.249)
    for method in ("pinv", "scheme2"):
        rec = repeat_path(robot, path, q0, method, cycles=1)[0]
        q = rik.solve(robot, path, q0, method).q
        assert rec["limit_violation_m"] == pytest.approx(q[:, 2].max() - 0.25, rel=1e-12)
        assert 0.005 < rec["limit_violation_m"] < 0.05 and rec["limit_violation_deg"] == 0.0


def test_drift_of_an_arm_with_a_slide_on_the_command_line(run_cli, tmp_path):
    robot, file, path, q0 = _slider_at(tmp_path, 0.12)
    given = ",".join(repr(float(v)) for v in np.where(robot.revolute, np.rad2deg(q0), q0))
    common = ("drift", "--urdf", file, "--tip", "tcp", "--path-file", "circle.csv",
              "--q0", given, "--methods", "pinv,scheme2")
    res = run_cli(*common, "--cycles", "3", "--json")
    assert res.returncode == 0, res.stderr
    recs = json.loads(res.stdout)
    from rik.beyond.drift import repeat_path

    # the CLI's records are the library's, from the same start read back from degrees
    ref = repeat_path(robot, path, q0, "pinv", cycles=3)
    for got, want in zip([r for r in recs if r["method"] == "pinv"], ref):
        for key in ("gap_deg", "gap_m", "limit_violation_deg", "limit_violation_m"):
            assert got[key] == pytest.approx(want[key], rel=1e-6, abs=1e-12), key
    assert all(r["gap_m"] == 0.0 and r["gap_deg"] == 0.0 for r in recs
               if r["method"] == "scheme2")
    table = run_cli(*common, "--cycles", "2")
    assert table.returncode == 0, table.stderr
    lines = table.stdout.splitlines()
    head = lines[0].split()
    assert head[:6] == ["method", "posture", "cycle", "gap", "[deg]", "gap"]
    assert " gap [m] " in lines[0] and "limit excess [deg]" in lines[0]
    assert lines[0].endswith("seconds") and "limit excess [m]" in lines[0]
    assert len({len(line) for line in lines}) == 1  # every row lines up under the header
    assert "warning" not in table.stderr  # within its limits


def test_drift_warns_of_cycles_beyond_the_limits(run_cli, tmp_path):
    from rik.beyond.drift import repeat_path

    robot, file, path, q0 = _slider_at(tmp_path, 0.249)  # drives the slide past 0.25 m
    given = ",".join(repr(float(v)) for v in np.where(robot.revolute, np.rad2deg(q0), q0))
    res = run_cli("drift", "--urdf", file, "--tip", "tcp", "--path-file", "circle.csv",
                  "--q0", given, "--methods", "pinv", "--cycles", "2")
    assert res.returncode == 0, res.stderr
    recs = repeat_path(robot, path, q0, "pinv", cycles=2)
    assert all(r["joints_beyond_limits"] == [robot.joint_names[2]] for r in recs)
    worst = max(r["limit_violation_m"] for r in recs)
    (line,) = [x for x in res.stderr.splitlines() if "warning" in x]
    assert line == (f"rik: warning: pinv (cycles 1-2) takes {robot.joint_names[2]} beyond its "
                    f"limits, by up to {worst:.3g} m: the slider cannot follow it")


def test_pink_round_the_base_counts_the_turn_as_the_tracker_does(tmp_path):
    from rik.beyond.pink_ik import pink_loop

    robot, _ = _ur5(tmp_path)
    path = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45), close=True)
    q0 = arm_start(robot, path)
    loop, pinv = pink_loop(robot, path, q0), rik.solve(robot, path, q0, "pinv")
    # both trackers turn joint 1 once and drift; the closure is that drift, not the turn
    assert loop.winding == pinv.winding == (1, 0, 0, 0, 0, 0)
    gap = loop.q[-1] - loop.q[0] - 2 * np.pi * np.array(loop.winding)
    assert loop.closure_deg == pytest.approx(np.rad2deg(np.linalg.norm(gap)), rel=1e-12)
    assert 1.0 < loop.closure_deg < 90.0


def test_pink_stopped_by_a_joint_limit_says_which(tmp_path):
    from rik.beyond.pink_ik import pink_loop

    robot, _ = _ur5(tmp_path)
    path = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45), close=True)
    q0 = arm_start(robot, path)
    q0[0] += 2 * np.pi  # the same posture a turn on: joint 1 has less than a turn left
    assert q0[0] + 2 * np.pi > robot.upper[0]
    with pytest.raises(rik.LoopError, match=r"pink keeps the joints within their limits; at "
                                            r"a limit: shoulder_pan_joint \(upper, from "
                                            r"s = 0\.\d+\)"):
        pink_loop(robot, path, q0)


# ---------------------------------------------------------------- 7. a pose task round the base
def _ur5_7(tmp_path):
    """The UR5-like arm with a seventh joint at the flange (about x), redundant for a pose."""
    text = UR5.replace("MOUNT_XYZ", "0 0 0").replace("MOUNT_RPY", "0 0 0")
    text = text.replace('<link name="tool0"/>', '<link name="flange"/><link name="tool0"/>')
    text = text.replace(
        '<joint name="ee_fixed_joint" type="fixed"><parent link="wrist_3_link"/>',
        '<joint name="flange_joint" type="revolute"><parent link="wrist_3_link"/>'
        '<child link="flange"/><origin xyz="0 0.05 0"/><axis xyz="1 0 0"/>'
        '<limit lower="-6.2832" upper="6.2832" effort="1" velocity="1"/></joint>'
        '<joint name="ee_fixed_joint" type="fixed"><parent link="flange"/>')
    file = tmp_path / "ur5_7.urdf"
    file.write_text(text)
    return UrdfRobot.from_urdf(str(file), "tool0", "pose")


def _pose_round_the_base(quat=None, turns=1, n=36):
    """A ring of poses round the base with the tool's orientation fixed (by default pointing
    down), ``turns`` times round (negative: clockwise)."""
    from scipy.spatial.transform import Rotation

    from rik.beyond.posepath import pose_path_from_rows

    quat = Rotation.from_euler("x", np.pi).as_quat() if quat is None else quat
    pts = _circle([0, 0, 0.3], [0, 0, 1], 0.45, n=n * abs(turns), turns=turns)
    return pose_path_from_rows([list(p) + list(quat) for p in pts], close=True)


def _turning_back(robot, q0, w):
    """The last joint (the one nearest the tool), and the turns it makes against the pan's w:
    −w, or +w where its axis at q0 points down."""
    j = robot.n_joints - 1
    return j, -w * (-1 if robot.joint_frames(q0)[1][j, 2] < 0 else 1)


@pytest.mark.parametrize("turns", [1, -1])
def test_a_pose_loop_round_the_base_turns_a_wrist_joint_back(tmp_path, turns):
    from rik.core.winding import loop_winding

    robot, path = _ur5_7(tmp_path), _pose_round_the_base(turns=turns)
    q0 = arm_start(robot, path)
    # the pan joint turns once; the tool must not, so a joint after it turns back once (the
    # path alone says only the pan joint's turn)
    assert rik.path_winding(robot, path).tolist() == [turns] + [0] * 6
    j, back = _turning_back(robot, q0, turns)
    k = loop_winding(robot, path, q0)
    assert k[0] == turns and k[j] == back and abs(back) == 1
    assert np.count_nonzero(k) == 2 and k.sum() % 2 == 0  # an orientation that does not wind
    for method in ("scheme1", "scheme2", "optimal"):
        loop = rik.solve(robot, path, q0, method, winding="path")  # the class with the turns
        assert loop.winding == tuple(k) and loop.closed and loop.closure_deg == 0.0, method
        assert np.array_equal(loop.q[-1], q0 + 2 * np.pi * k)
        assert loop.max_node_error < TOL, method  # (its check refuses a loop that leaves
        assert robot.limit_violation(loop.q)["deg"] == 0.0, method  # the path between nodes)


def test_pose_loops_round_the_base_close_for_any_fixed_orientation(tmp_path):
    from scipy.spatial.transform import Rotation

    robot = _ur5_7(tmp_path)
    rng = np.random.default_rng(7)
    for _ in range(8):
        quat = Rotation.random(random_state=rng.integers(10**9)).as_quat()
        turns = int(rng.choice([1, -1]))
        path = _pose_round_the_base(quat, turns)
        q0 = arm_start(robot, path)
        loop = rik.solve(robot, path, q0, "scheme2", winding="path")  # the class with the turns
        j, back = _turning_back(robot, q0, turns)
        assert loop.winding[0] == turns and loop.winding[j] == back and loop.closed
        assert loop.max_node_error < TOL


def test_pose_loops_round_the_base_of_a_panda_free_to_turn(tmp_path):
    from rik.beyond.urdf import PANDA_READY, data_file

    # the Panda's joints cannot make a whole turn; with their limits opened up they can
    text = open(data_file("panda.urdf")).read()
    wide = re.sub(r'lower="[-0-9.e]+" upper="[-0-9.e]+"', 'lower="-12.566" upper="12.566"', text)
    (tmp_path / "panda_wide.urdf").write_text(wide)
    robot = UrdfRobot.from_urdf(str(tmp_path / "panda_wide.urdf"), "panda_hand_tcp", "pose",
                                neutral=PANDA_READY)
    for turns in (1, -1):
        path = _pose_round_the_base(turns=turns)
        q0 = arm_start(robot, path)
        loop = rik.solve(robot, path, q0, "scheme2")
        j, back = _turning_back(robot, q0, turns)
        assert loop.winding == (turns, 0, 0, 0, 0, 0, back) and loop.closed
        assert loop.max_node_error < TOL


def _ur5_rail(tmp_path):
    """The UR5-like arm on a vertical rail (the practitioner's), for a pose task."""
    rail = ('<joint name="rail" type="prismatic"><parent link="world"/><child link="base_link"/>'
            '<axis xyz="0 0 1"/><limit lower="0" upper="0.4" effort="1" velocity="1"/></joint>')
    text = re.sub(r'<joint name="world_joint".*?</joint>', rail, UR5, flags=re.S)
    (tmp_path / "ur5_rail.urdf").write_text(text)
    return UrdfRobot.from_urdf(str(tmp_path / "ur5_rail.urdf"), "tool0", "pose")


def _ring_of_poses(quat, radius=0.5, n=48):
    from rik.beyond.posepath import pose_path_from_rows

    return pose_path_from_rows([list(p) + list(quat) for p in
                                _circle([0, 0, 0.3], [0, 0, 1], radius, n=n)], close=True)


def test_best_turns_back_the_wrist_about_the_vertical_where_the_last_one_cannot(tmp_path):
    from scipy.spatial.transform import Rotation

    from rik.core.winding import loop_winding, turning_back_joints

    # tool pointing exactly down: the last wrist joint's axis is horizontal, square to the
    # pan's, and no loop turns it back; the wrist joint before it, about the vertical, does
    robot = _ur5_rail(tmp_path)
    path = _ring_of_poses(Rotation.from_euler("x", np.pi).as_quat())
    q0 = arm_start(robot, path)
    axes_z = robot.joint_frames(q0)[1][:, 2]
    assert abs(axes_z[6]) < 1e-6 and abs(axes_z[5]) == pytest.approx(1.0)
    wrist = -int(np.sign(axes_z[5]))
    assert turning_back_joints(robot, q0) == [(6, 1 if axes_z[6] >= 0 else -1), (5, -wrist)]
    assert loop_winding(robot, path, q0)[6] != 0  # 'path': the joint nearest the tool
    with pytest.raises(rik.LoopError):
        rik.solve(robot, path, q0, "scheme2", winding="path")
    seen = []
    loop = rik.solve(robot, path, q0, "scheme2", progress=lambda d, t: seen.append((d, t)))
    k = (0, 1, 0, 0, 0, wrist, 0)
    assert loop.winding == k and loop.closed and loop.closure_deg == 0.0
    assert loop.max_node_error < TOL and loop.options["winding"] == "best"
    # the start left room for that joint's turn too, not only for the last joint's
    assert robot.limit_violation(loop.q)["deg"] == 0.0
    # the class without a turn fails part way; the search's progress still ends at its total
    assert seen[-1][0] == seen[-1][1] and [d for d, _ in seen] == sorted(d for d, _ in seen)
    tried = loop.info["winding_classes"]
    assert [c["winding"] for c in tried] == ["path", list(k), "none"]
    assert "error" in tried[0] and tried[1]["energy"] == loop.energy and "error" in tried[2]
    # the class named itself gives the same loop, and a loop's options run it again
    named = rik.solve(robot, path, q0, "scheme2", winding=k)
    assert named.winding == k and np.array_equal(named.q, loop.q)
    again = rik.solve(robot, path, q0, "scheme2", options=named.options)
    assert np.array_equal(again.q, loop.q)
    # tilted 10° about y the tool's wrist axis is no longer square: the last joint's class
    # closes, and the vertical wrist's does not
    tilted = _ring_of_poses(Rotation.from_euler("yx", [10, 180], degrees=True).as_quat())
    q0 = arm_start(robot, tilted)
    loop = rik.solve(robot, tilted, q0, "scheme2")
    assert loop.winding[6] != 0 and loop.closed
    assert [("error" in c) for c in loop.info["winding_classes"]] == [False, True, True]


def test_best_keeps_the_class_of_lower_energy_among_the_joints_that_turn_back(tmp_path):
    robot, path = _ur5_7(tmp_path), _pose_round_the_base()
    q0 = arm_start(robot, path)
    last = rik.solve(robot, path, q0, "scheme2", winding="path")
    best = rik.solve(robot, path, q0, "scheme2")
    # tool down on this arm: the wrist joint about the vertical turns back at a fraction of
    # the energy of the flange's joint, nearest the tool
    assert last.winding[6] != 0 and best.winding[6] == 0 and best.winding[4] != 0
    assert best.energy < 0.5 * last.energy and best.closed
    energies = [c.get("energy") for c in best.info["winding_classes"]]
    assert energies[0] == pytest.approx(last.energy) and best.energy == min(
        e for e in energies if e is not None)
    assert robot.limit_violation(best.q)["deg"] == 0.0
    # clockwise, that wrist joint's class goes beyond a joint's limits (the flange's, moved a
    # turn on to leave room for its own turn in the other class): the class within them is
    # kept, at over twice the energy
    path = _pose_round_the_base(turns=-1)
    q0 = arm_start(robot, path)
    best = rik.solve(robot, path, q0, "scheme2")
    path_class, wrist, _ = best.info["winding_classes"]
    assert wrist["beyond_limits"] and wrist["energy"] < 0.5 * path_class["energy"]
    assert not path_class["beyond_limits"] and best.energy == path_class["energy"]
    assert robot.limit_violation(best.q)["deg"] == 0.0


@pytest.mark.parametrize("winding, message", [
    ((1, 0, 0, 0, 0, 0), "winding [1, 0, 0, 0, 0, 0] gives 6 turns; the ur5like has 7 joints"),
    ((1, 1, 0, 0, 0, 0, 0), "winding [1, 1, 0, 0, 0, 0, 0] turns rail, which slides"),
    ((True, 0, 0, 0, 0, 0, 0), "winding must be one of best, path, none or whole turns"),
    ((1.0, 0, 0, 0, 0, 0, 0), "winding must be one of best, path, none or whole turns"),
    ((2**70, 0, 0, 0, 0, 0, 0), "winding must be one of best, path, none or whole turns"),
    ("round", "winding must be one of best, path, none or whole turns"),
])
def test_a_winding_class_named_is_checked(tmp_path, winding, message):
    from scipy.spatial.transform import Rotation

    robot = _ur5_rail(tmp_path)
    path = _ring_of_poses(Rotation.from_euler("x", np.pi).as_quat())
    with pytest.raises(rik.OptionError, match=re.escape(message)):
        rik.solve(robot, path, arm_start(robot, path), "scheme2", winding=winding)


def test_a_pose_loop_twice_round_turns_back_twice(tmp_path):
    robot, path = _ur5_7(tmp_path), _pose_round_the_base(turns=2)
    q0 = arm_start(robot, path)
    loop = rik.solve(robot, path, q0, "scheme2", winding="path")
    j, back = _turning_back(robot, q0, 2)
    assert loop.winding[0] == 2 and loop.winding[j] == back and abs(back) == 2 and loop.closed
    # two turns each do not fit the ±1 turn of the UR5's limits: the excess says so
    assert robot.limit_violation(loop.q)["deg"] > 0


def test_loop_winding_adds_no_turns_for_a_position_task_or_a_path_clear_of_the_base(tmp_path):
    from scipy.spatial.transform import Rotation

    from rik.beyond.posepath import pose_path_from_rows
    from rik.core.winding import loop_winding

    position, _ = _ur5(tmp_path)
    ring = rik.path_from_points(_circle([0, 0, 0.4], [0, 0, 1], 0.45), close=True)
    assert loop_winding(position, ring, arm_start(position, ring)).tolist() == [1] + [0] * 5
    robot = _ur5_7(tmp_path)
    down = Rotation.from_euler("x", np.pi).as_quat()
    aside = pose_path_from_rows([list(p) + list(down) for p in
                                 _circle([0.4, 0.1, 0.3], [0, 0, 1], 0.05, n=12)], close=True)
    assert loop_winding(robot, aside, arm_start(robot, aside)).tolist() == [0] * 7


# ---------------------------------------------------------------- starts within the limits
PANDA_URDF = os.path.join(HERE, "..", "rik", "data", "panda.urdf")
DATA = os.path.join(HERE, "..", "rik", "data")


@pytest.mark.parametrize("tip, task, file", [
    ("panda_hand_tcp", "position", "panda_loop.csv"),
    ("panda_leftfinger", "position", "panda_loop.csv"),   # a finger's slide on the chain
    ("panda_hand_tcp", "pose", "panda_loop_pose.csv"),
])
def test_the_automatic_start_of_a_urdf_arm_is_within_its_limits(tip, task, file):
    from rik.beyond.posepath import read_arm_path_csv
    from rik.core.robots import task_distance

    # from the URDF alone the neutral posture is Pinocchio's zero, clipped: joint 4 at its limit
    robot = UrdfRobot.from_urdf(PANDA_URDF, tip, task)
    assert robot.neutral[3] == robot.upper[3]
    path = read_arm_path_csv(os.path.join(DATA, file), task)
    q0 = arm_start(robot, path)
    assert robot.joints_beyond_limits(q0) == () and robot.limit_violation(q0)["deg"] == 0.0
    assert task_distance(robot, path(0.0), robot.fk(q0)) < 1e-6
    # Python's set-up takes the same start as the command line
    setup, found = rik.user_setup(robot, path)
    assert found and np.array_equal(setup.q0, q0)


def test_a_start_that_stays_beyond_the_limits_is_said_so(run_cli, tmp_path):
    # every joint of the 7-joint arm held within ±0.05 rad: the path's first point, away from
    # the tool's place at zero, cannot be reached within them
    text = open(os.path.join(HERE, "data", "arm7.urdf")).read()
    narrow = re.sub(r'lower="[^"]*" upper="[^"]*"', 'lower="-0.05" upper="0.05"', text)
    (tmp_path / "narrow.urdf").write_text(narrow)
    robot = UrdfRobot.from_urdf(str(tmp_path / "narrow.urdf"), "tool")
    centre = robot.fk(np.full(robot.n_joints, 0.3))
    pts = _circle(centre, [0, 0, 1], 0.05, n=24)
    rows = "\n".join(",".join(f"{v:.12f}" for v in p) for p in np.vstack([pts, pts[:1]]))
    (tmp_path / "c.csv").write_text("x,y,z\n" + rows + "\n")
    q0 = arm_start(robot, rik.path_from_points(pts, close=True))
    beyond = robot.joints_beyond_limits(q0)
    assert beyond
    res = run_cli("solve", "--urdf", "narrow.urdf", "--tip", "tool", "--path-file", "c.csv",
                  "--method", "pinv")
    assert res.returncode == 0, res.stderr
    note = res.stderr.splitlines()[0]
    assert "within the joint limits" not in note
    assert note.endswith(f"; it is beyond the limits of {', '.join(beyond)}, and no start "
                         "within them was found (give one with --q0)")


def test_drift_s_slide_gap_after_the_second_cycle_is_to_the_first_q0(tmp_path):
    from rik.beyond.drift import repeat_path

    robot, _, path, q0 = _slider_at(tmp_path, 0.12)
    records = repeat_path(robot, path, q0, "pinv", cycles=2)
    end1 = rik.solve(robot, path, q0, "pinv").q[-1]
    end2 = rik.solve(robot, path, end1, "pinv").q[-1]  # the second cycle, from where it ended
    want = abs(end2[2] - q0[2])
    assert want != pytest.approx(abs(end2[2] - end1[2]), rel=0.1)  # the two readings differ
    assert records[1]["gap_m"] == pytest.approx(want, rel=1e-12)


def test_urdf_files_read_from_many_threads_at_once_keep_stderr_and_their_reasons(tmp_path):
    # Pinocchio's diagnostics are caught by redirecting file descriptor 2, the process's:
    # two overlapping captures would each restore the other's copy, leaving fd 2 on a
    # deleted file (every later error lost) and a failure's reason caught by the other read
    from concurrent.futures import ThreadPoolExecutor

    text, words = MALFORMED["missing parent link"]
    bad = tmp_path / "bad.urdf"
    bad.write_text(text)
    good = rik.beyond.urdf.data_file("panda.urdf")
    stderr = os.fstat(2)

    def read(k):
        if k % 4:
            return UrdfRobot.from_urdf(good, "panda_link8").n_joints
        with pytest.raises(UrdfError) as err:
            UrdfRobot.from_urdf(str(bad), "tip")
        return str(err.value)

    with ThreadPoolExecutor(8) as pool:
        got = list(pool.map(read, range(64)))
    assert got == [f"{bad}{words}" if k % 4 == 0 else 7 for k in range(64)]
    assert os.path.samestat(os.fstat(2), stderr)


def test_a_urdf_read_inside_another_read_of_the_same_thread_does_not_wait_on_it(monkeypatch):
    # a read from a signal handler that interrupted a read (or any nested read) in the same
    # thread: the capture is re-entrant, and the nested one restores fd 2 in stack order
    import threading

    from rik.beyond.urdf import reading

    good = rik.beyond.urdf.data_file("panda.urdf")
    stderr, nested, inner = os.fstat(2), [], []
    real = reading._captured_stderr.__enter__

    def enter_then_read(self):
        entered = real(self)
        if not nested:  # the outer read only
            nested.append(True)
            inner.append(UrdfRobot.from_urdf(good, "panda_link8").n_joints)
        return entered

    monkeypatch.setattr(reading._captured_stderr, "__enter__", enter_then_read)
    done = []
    worker = threading.Thread(
        target=lambda: done.append(UrdfRobot.from_urdf(good, "panda_link8").n_joints),
        daemon=True)
    worker.start()
    worker.join(60)
    assert done == [7] and inner == [7]
    assert os.path.samestat(os.fstat(2), stderr)


def test_a_capture_left_held_by_another_thread_delays_a_read_but_never_hangs_it(monkeypatch):
    # a Ctrl-C between a with block's start and its body can leave the lock taken
    import threading

    from rik.beyond.urdf import reading

    monkeypatch.setattr(reading, "CAPTURE_WAIT", 0.2)
    taken, done = threading.Event(), threading.Event()

    def hold():  # the lock, taken and kept until the read below is over (then released, so
        with reading._STDERR_CAPTURE:  # that the other tests of this process find it free)
            taken.set()
            done.wait(60)

    holder = threading.Thread(target=hold, daemon=True)
    holder.start()
    assert taken.wait(10)
    try:
        robot = UrdfRobot.from_urdf(rik.beyond.urdf.data_file("panda.urdf"), "panda_link8")
    finally:
        done.set()
        holder.join(10)
    assert robot.n_joints == 7


# ---------------------------------------------------------------- other robots' files
# (a review of rik on UR5, Kinova, Baxter, Talos, Tiago, PR2, Z1 and Bravo7 files)
FLANGE = ('<link name="flange"/><joint name="{joint}" type="fixed"><parent link="tip"/>'
          '<child link="flange"/><origin xyz="0 0.05 0.1" rpy="0.3 0 0"/></joint>')


def test_a_tip_named_like_its_fixed_joint_is_the_link(tmp_path):
    # the Z1's "gripperStator" is a fixed joint's name and its child link's: Pinocchio's
    # getFrameId refused it ("Several frames match the filter"), a ValueError not a UrdfError
    robots = []
    for joint in ("flange", "flange_joint"):
        file = tmp_path / f"{joint}.urdf"
        file.write_text(_arm(extra=FLANGE.format(joint=joint)))
        robots.append(UrdfRobot.from_urdf(str(file), "flange", "position"))
    q = np.random.default_rng(3).uniform(-1, 1, (4, robots[0].n_joints))
    assert np.array_equal(robots[0].fk(q), robots[1].fk(q))
    R, p, J = robots[0].pinocchio_tip(q[0])
    assert np.allclose(robots[0].fk(q[0]), p, atol=1e-14)
    # pink looks the tip up by name in the robot's model: the joint's frame is renamed there
    assert robots[0].model.getFrameId("flange") == robots[1].model.getFrameId("flange")
    if __import__("importlib").util.find_spec("pink") is not None:
        from rik.beyond.pink_ik import pink_loop

        x0 = robots[0].fk(np.full(4, 0.3))
        t = np.linspace(0, 2 * np.pi, 25)[:-1]
        path = rik.path_from_points(x0 + 0.03 * np.c_[np.cos(t) - 1, np.sin(t), 0 * t],
                                    close=True)
        loops = [pink_loop(r, path, arm_start(r, path), grid=10) for r in robots]
        assert np.array_equal(loops[0].q, loops[1].q)


def test_a_name_of_several_frames_none_of_them_a_link_is_refused_by_name():
    pin = pytest.importorskip("pinocchio")
    from rik.beyond.urdf.robot import _tip_frame

    model = pin.Model()
    for kind in (pin.FrameType.OP_FRAME, pin.FrameType.SENSOR):  # Pinocchio keeps one per kind
        model.addFrame(pin.Frame("marker", 0, 0, pin.SE3.Identity(), kind))
    with pytest.raises(UrdfError, match=r"^arm.urdf: 2 frames are named 'marker' \(OP_FRAME, "
                                        r"SENSOR\); rik cannot tell which is the tip"):
        _tip_frame(pin, model, "marker", "arm.urdf")


def test_an_unknown_tip_names_the_nearest_frames_and_says_how_many_links_are_unlisted(tmp_path):
    # PR2's 82 links were cut at 40, alphabetically, with no word that more exist
    from rik.beyond.urdf.robot import LISTED_NAMES

    file = tmp_path / "long.urdf"
    joints = LISTED_NAMES + 5
    file.write_text(_arm(joints=joints))
    with pytest.raises(UrdfError) as err:
        UrdfRobot.from_urdf(str(file), "l4_", "position")
    text = str(err.value)
    assert text.startswith(f"{file}: no frame 'l4_' (nearest: 'l4', ")
    links = joints + 1  # base, l1 ... l{joints - 1}, tip
    assert f"; its {links} links: 'base', 'l1', 'l10', " in text
    assert text.endswith(f", and {links - LISTED_NAMES} more; and {joints} other frames")
    file.write_text(_arm(joints=1))  # base -> tip through j1: "1 other frame"
    with pytest.raises(UrdfError, match=r"no frame 'nope'; its 2 links: 'base', 'tip'; and 1 "
                                        "other frame$"):
        UrdfRobot.from_urdf(str(file), "nope", "position")


def test_a_floating_mount_is_named_as_the_file_names_it(tmp_path):
    file = tmp_path / "floating.urdf"
    file.write_text(_arm(swap=('<link name="base"/>', '<link name="world"/><link name="base"/>'
                               '<joint name="mount" type="floating"><parent link="world"/>'
                               '<child link="base"/></joint>')))
    with pytest.raises(UrdfError, match="joint 'mount' \\(type=\"floating\"\\) is not a revolute, "
                                        "continuous or prismatic joint; rik plans arms on a fixed "
                                        'base: a joint that mounts the arm is type="fixed"$'):
        UrdfRobot.from_urdf(str(file), "tip", "position")


def test_an_arm_on_a_track_beyond_its_limits_is_told_which_turn_to_try(run_cli, tmp_path):
    # a slide across the pan axis (a track): rik plans no whole turn, and the loop round the
    # base sent the track 1.3 m beyond its ±0.1 m; a turn of the pan joint keeps within them
    track = ('<joint name="track" type="prismatic"><parent link="world"/><child link="base_link"/>'
             '<axis xyz="1 0 0"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>')
    (tmp_path / "track.urdf").write_text(
        re.sub(r'<joint name="world_joint".*?</joint>', track, UR5, flags=re.S))
    rows = _circle([0, 0, 0.4], [0, 0, 1], 0.45)
    (tmp_path / "ring.csv").write_text(
        "x,y,z\n" + "".join(f"{x!r},{y!r},{z!r}\n" for x, y, z in np.vstack([rows, rows[:1]]).tolist()))
    args = ["solve", "--urdf", "track.urdf", "--tip", "tool0", "--path-file", "ring.csv",
            "--method", "scheme2"]
    plain = run_cli(*args)
    assert plain.returncode == 0, plain.stderr
    warning = plain.stderr.splitlines()[-1]
    assert warning.startswith("rik: warning: the loop takes track beyond its limits, by up to ")
    assert warning.endswith("; if the path goes round the axis of shoulder_pan_joint, a loop that "
                            "turns shoulder_pan_joint once may keep within them (--set "
                            "winding=[0,1,0,0,0,0,0]; -1 for the other way round)")
    turned = run_cli(*args, "--set", "winding=[0,1,0,0,0,0,0]", "--json")
    assert turned.returncode == 0 and "warning" not in turned.stderr, turned.stderr
    assert json.loads(turned.stdout)["info"]["joints_beyond_limits"] == []
    pinv = run_cli(*args[:-1], "pinv")  # a tracker has no winding class to name
    assert "beyond its limits" in pinv.stderr and "--set winding" not in pinv.stderr
