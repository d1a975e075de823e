"""Pose paths: closed, smooth and periodic in orientation; rows checked."""
import os

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from rik import PathError
from rik.beyond.posepath import pose_path_from_rows, read_arm_path_csv


def _rows(n=8):
    t = 2 * np.pi * np.arange(n + 1) / n
    p = np.stack([0.4 + 0.1 * np.cos(t), 0.1 * np.sin(t), 0.4 + 0 * t], 1)
    q = Rotation.from_rotvec(np.stack([0.3 * np.cos(t), 0.2 * np.sin(t), 0.1 + 0 * t], 1)).as_quat()
    return np.hstack([p, q])


def test_pose_path_passes_through_the_waypoints_and_closes():
    rows = _rows()
    path = pose_path_from_rows(rows)
    for k, row in zip(path.knots[:-1], rows[:-1]):
        R = path.rotation(k)
        assert np.allclose(path.position(k), row[:3], atol=1e-12)
        assert np.allclose(R, Rotation.from_quat(row[3:]).as_matrix(), atol=1e-12)
    x = path(np.array([0.0, 1.0]))
    assert x.shape == (2, 12) and np.allclose(x[0], x[1], atol=1e-12)
    # R(s) is a rotation everywhere and periodic with a continuous derivative at s = 0
    s = np.linspace(0, 1, 101)
    R = path.rotation(s)
    assert np.abs(R @ np.swapaxes(R, 1, 2) - np.eye(3)).max() < 1e-12
    h = 1e-6
    d_before = (path.rotation(1.0) - path.rotation(1.0 - h)) / h
    d_after = (path.rotation(h) - path.rotation(0.0)) / h
    assert np.abs(d_before - d_after).max() < 1e-4


def test_quaternion_sign_does_not_matter():
    rows = _rows()
    flipped = rows.copy()
    flipped[3:5, 3:] *= -1
    a, b = pose_path_from_rows(rows), pose_path_from_rows(flipped)
    s = np.linspace(0, 1, 33)
    assert np.abs(a(s) - b(s)).max() < 1e-12


def test_open_and_bad_pose_paths_are_refused():
    rows = _rows()
    with pytest.raises(PathError, match="the path is open"):
        pose_path_from_rows(rows[:-1])
    assert pose_path_from_rows(rows[:-1], close=True).knots.size == rows.shape[0]
    bad = rows.copy()
    bad[2, 3:] = 0
    with pytest.raises(PathError, match="row 3: the quaternion is zero"):
        pose_path_from_rows(bad)
    far = rows.copy()
    far[3, 3:] = Rotation.from_rotvec([0, np.pi * 0.99, 0]).as_quat()
    far[4, 3:] = Rotation.from_rotvec([0, -np.pi * 0.99, 0]).as_quat()
    with pytest.raises(PathError, match="from the mean orientation"):
        pose_path_from_rows(far)


def test_a_pose_coordinate_beyond_the_limit_names_its_row():
    huge = _rows()
    huge[3, 0] = 1e300  # as a position path refuses it, by row, before any square overflows
    with pytest.raises(PathError, match="row 4: x is 1e\\+300, beyond the 1e\\+12"):
        pose_path_from_rows(huge)


DATA = os.path.join(os.path.dirname(__file__), "..", "rik", "data")


def _pipe(file):
    """A pipe holding the file's text, as /dev/fd/N: it can be read once, like /dev/stdin."""
    with open(os.path.join(DATA, file), "rb") as fh:
        data = fh.read()
    r, w = os.pipe()
    os.write(w, data)  # a few kB: within the pipe's buffer
    os.close(w)
    return r


@pytest.mark.parametrize("file, task", [("panda_loop.csv", "position"), ("panda_loop.csv", "planar"),
                                        ("panda_loop_pose.csv", "position"),
                                        ("panda_loop_pose.csv", "pose")])
def test_an_arm_path_file_is_read_once_so_a_pipe_works(file, task):
    r = _pipe(file)
    try:
        piped = read_arm_path_csv(f"/dev/fd/{r}", task)
    finally:
        os.close(r)
    plain = read_arm_path_csv(os.path.join(DATA, file), task)
    s = np.linspace(0, 1, 17)
    assert np.array_equal(piped(s), plain(s))


@pytest.mark.parametrize("file, note", [("panda_loop.csv", False), ("panda_loop_pose.csv", True)])
def test_the_cli_solves_a_urdf_arm_path_piped_to_dev_stdin(file, note, tmp_path):
    import subprocess
    import sys

    pytest.importorskip("pinocchio")
    with open(os.path.join(DATA, file)) as fh:
        text = fh.read()
    done = subprocess.run([sys.executable, "-m", "rik", "solve", "--robot", "panda", "--path-file",
                           "/dev/stdin", "--method", "pinv"], input=text, capture_output=True,
                          text=True, cwd=tmp_path, timeout=600)
    assert done.returncode == 0, done.stderr
    assert "max position error" in done.stdout
    assert ("has quaternion columns" in done.stderr) == note


def test_a_pose_file_read_as_a_plain_path_is_told_where_pose_paths_are_read(tmp_path):
    import rik

    file = tmp_path / "pose.csv"
    file.write_text("x,y,z,qx,qy,qz,qw\n0.5,0,0.5,0,0,0,1\n0.5,0.1,0.5,0,0,0,1\n"
                    "0.5,0.1,0.6,0,0,0,1\n0.5,0,0.5,0,0,0,1\n")
    with pytest.raises(rik.PathError, match=r"read_arm_path_csv\(file, 'pose'\)"):
        rik.read_path_csv(file)
    other = tmp_path / "other.csv"  # another header gets no such hint
    other.write_text("x,y,label\n0,0,a\n1,0,b\n0,1,c\n0,0,a\n")
    with pytest.raises(rik.PathError) as err:
        rik.read_path_csv(other)
    assert "read_arm_path_csv" not in str(err.value)


@pytest.mark.parametrize("size", [1e-3, 1.0, 1e3])
def test_an_arm_path_file_is_judged_closed_relative_to_its_size_as_any_path_file(tmp_path,
                                                                                   size):
    import rik

    s = np.linspace(0.0, 1.0, 13)
    pts = np.c_[0.5 + np.cos(2 * np.pi * s), np.sin(2 * np.pi * s), np.zeros_like(s)] * size
    for gap, closed in ((0.3e-6, True), (3e-6, False)):  # of the path's size (~2·size)
        rows = pts.copy()
        rows[-1, 0] += gap * size
        f = tmp_path / f"p{size:g}-{gap:g}.csv"
        f.write_text("x,y,z\n" + "\n".join(",".join(f"{v:.17g}" for v in r) for r in rows))
        for read in (rik.read_path_csv, read_arm_path_csv):
            if closed:
                read(f)
            else:
                with pytest.raises(PathError, match="the path is open"):
                    read(f)
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (len(s), 1))
    rows = np.c_[pts, quat]
    rows[-1, 0] += 0.3e-6 * size
    pose_path_from_rows(rows)  # closed within the same relative tolerance in position
    rows[-1, 0] += 3e-6 * size
    with pytest.raises(PathError, match="the path is open"):
        pose_path_from_rows(rows)


def test_a_pose_path_that_keeps_its_point_still_is_closed_to_rounding():
    s = np.linspace(0.0, 1.0, 13)
    quat = Rotation.from_euler("z", np.deg2rad(60) * np.sin(2 * np.pi * s)[:, None]).as_quat()
    rows = np.c_[np.tile([0.5, 0.0, 0.3], (13, 1)), quat]
    rows[-1, 0] = np.nextafter(0.5, 1.0)  # one rounding off the first row
    path = pose_path_from_rows(rows)
    assert np.allclose(path(np.array([0.0, 0.5]))[:, :3], [0.5, 0.0, 0.3])
    rows[-1, 0] = 0.5 + 1e-9  # far beyond rounding: open
    with pytest.raises(PathError, match="the path is open"):
        pose_path_from_rows(rows)


def test_a_tiny_path_far_from_the_origin_is_read_alike_as_a_position_and_a_pose_path():
    import rik

    s = np.linspace(0.0, 1.0, 13)
    pts = 1e3 + 1e-9 * np.c_[np.cos(2 * np.pi * s), np.sin(2 * np.pi * s), np.zeros_like(s)]
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (13, 1))
    pts[-1, 0] += 1.5e-12  # about 13 roundings of 1e3: the same point
    rik.path_from_points(pts)
    pose_path_from_rows(np.c_[pts, quat])
    twice = pts.copy()
    twice[5] = twice[4] + 1e-12  # two rows the same point, to rounding: the reason says so
    with pytest.raises(PathError, match="repeat the same point .*the rounding of its coord"):
        rik.path_from_points(twice)
    pts[-1, 0] += 1e-10  # a tenth of the path's size: open, read either way
    with pytest.raises(PathError, match="the path is open"):
        rik.path_from_points(pts)
    with pytest.raises(PathError, match="the path is open"):
        pose_path_from_rows(np.c_[pts, quat])


def _pose_rows():
    from scipy.spatial.transform import Rotation

    base = Rotation.from_euler("xyz", [1.0, -0.6, 2.0])  # a mean orientation far from identity
    rots = base * Rotation.from_rotvec([[0, 0, 0], [0.3, 0, 0], [0, 0.4, 0.1], [0, 0, -0.5]])
    pos = np.array([[0.4, 0, 0.5], [0.5, 0.1, 0.5], [0.4, 0.2, 0.6], [0.3, 0.1, 0.5]])
    return pos, rots


def test_a_pose_path_passes_through_its_waypoints_at_its_knots():
    from rik.beyond.posepath import pose_path_from_rows

    pos, rots = _pose_rows()
    rows = np.hstack([pos, rots.as_quat()])
    path = pose_path_from_rows(np.vstack([rows, rows[:1]]))
    x = path(path.knots)
    np.testing.assert_allclose(x[:-1, :3], pos, atol=1e-12)
    np.testing.assert_allclose(x[:-1, 3:].reshape(-1, 3, 3), rots.as_matrix(), atol=1e-12)
    np.testing.assert_allclose(x[-1], x[0], atol=1e-12)


def test_a_pose_path_s_knots_weigh_each_turn_by_rho():
    from rik.beyond.posepath import pose_path_from_rows

    pos, rots = _pose_rows()
    rows = np.hstack([pos, rots.as_quat()])
    rho = 0.25
    path = pose_path_from_rows(rows, close=True, length_scale=rho)
    nxt = [1, 2, 3, 0]
    angle = [np.arccos(np.clip((np.trace(rots[j].as_matrix().T @ rots[i].as_matrix()) - 1) / 2,
                               -1, 1)) for i, j in zip(range(4), nxt)]
    steps = np.hypot(np.linalg.norm(pos[nxt] - pos, axis=1), rho * np.array(angle))
    np.testing.assert_allclose(path.knots, np.r_[0, np.cumsum(steps)] / steps.sum(), atol=1e-12)


def test_a_waypoint_too_far_from_the_mean_orientation_is_refused():
    from scipy.spatial.transform import Rotation

    from rik.beyond.posepath import pose_path_from_rows
    from rik.core.paths import PathError

    angles = np.deg2rad([0, 0, 0, 0, 0, 0, 0, 0, 175])
    quat = Rotation.from_rotvec(np.outer(angles, [0, 0, 1])).as_quat()
    pos = np.c_[np.cos(np.arange(9)), np.sin(np.arange(9)), np.zeros(9)] * 0.1
    with pytest.raises(PathError, match="from the mean orientation"):
        pose_path_from_rows(np.hstack([pos, quat]), close=True)


def test_a_last_row_at_the_first_point_but_turned_leaves_the_pose_path_open():
    from scipy.spatial.transform import Rotation

    from rik.beyond.posepath import pose_path_from_rows
    from rik.core.paths import PathError

    pos, rots = _pose_rows()
    rows = np.hstack([pos, rots.as_quat()])
    last = np.r_[pos[0], (rots[0] * Rotation.from_rotvec([0, 0, 0.5])).as_quat()]
    with pytest.raises(PathError, match="the path is open"):
        pose_path_from_rows(np.vstack([rows, last]))


def test_a_quaternion_shorter_than_unit_is_refused_as_a_longer_one_is():
    from rik.beyond.posepath import pose_path_from_rows
    from rik.core.paths import PathError

    pos, rots = _pose_rows()
    for factor in (0.99, 1.01):
        quat = rots.as_quat()
        quat[2] *= factor
        with pytest.raises(PathError, match=r"row 3: the quaternion has norm"):
            pose_path_from_rows(np.hstack([pos, quat]), close=True)


def test_a_pose_path_may_keep_its_point_still_while_the_tool_turns():
    from rik.beyond.posepath import pose_path_from_rows

    pos, rots = _pose_rows()
    pos[2] = pos[1]  # rows 2 and 3: the same point, another orientation
    path = pose_path_from_rows(np.hstack([pos, rots.as_quat()]), close=True)
    assert path.knots[2] > path.knots[1]  # the turn alone advances s


def test_a_position_task_ignores_a_pose_file_s_quaternions(tmp_path):
    from rik.beyond.posepath import read_arm_path_csv

    pos, rots = _pose_rows()
    quat = rots.as_quat()
    quat[1] = np.nan  # not read by a position task
    f = tmp_path / "loop.csv"
    f.write_text("x,y,z,qx,qy,qz,qw\n" + "\n".join(",".join(f"{v:.17g}" for v in r)
                                                    for r in np.hstack([pos, quat])) + "\n")
    path = read_arm_path_csv(f, "position", close=True)
    np.testing.assert_allclose(path(0.0)[:3], pos[0], atol=1e-12)
