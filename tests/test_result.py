"""The Loop result type and its exports."""
import json
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rik
from rik.core.result import write_atomic


@pytest.fixture(scope="module")
def loop():
    st = rik.paper_setup("pendulum", 1)
    return rik.solve(st.robot, st.path, st.q0, "scheme2", levels=4)


def test_measures(loop):
    d = np.linalg.norm(np.diff(loop.q, axis=0), axis=1)
    assert np.isclose(loop.length_deg, np.rad2deg(d.sum()))
    assert loop.closed and loop.closure_deg == 0.0
    assert loop.n_points == 17 and list(loop.phase[:3]) == [0, 4, 3]


def test_frame_and_csv_roundtrip(loop, tmp_path):
    df = loop.to_frame()
    assert list(df.columns) == ["s", "q1_deg", "q2_deg", "q3_deg", "x", "y", "phase"]
    out = tmp_path / "loop.csv"
    loop.to_csv(out)
    back = pd.read_csv(out)
    assert np.allclose(back[["q1_deg", "q2_deg", "q3_deg"]].to_numpy(), loop.q_deg)
    assert [p.name for p in tmp_path.iterdir()] == ["loop.csv"]  # no temporary left behind


def test_json_has_the_documented_fields(loop):
    d = json.loads(loop.to_json())
    for key in ["robot", "path", "method", "n_points", "length_deg", "closure_deg", "q0_deg",
                "q_end_deg", "max_node_error", "max_mid_error", "seconds", "s", "q_deg"]:
        assert key in d
    assert d["n_points"] == len(d["s"]) == len(d["q_deg"])
    assert "joint_units" not in d  # the paper's robots only turn: every entry is degrees


def test_a_fine_grid_is_not_refused_for_node_errors_within_the_tolerance():
    # on 4,097 points a segment of the PUMA's path (about 0.17 mm) is shorter than the Newton
    # tolerance (1 mm): the midpoint bound of check_loop adds the segment's node errors
    st = rik.paper_setup("puma", 1)
    loop = rik.solve(st.robot, st.path, st.q0, "scheme2", levels=12)
    chords = np.linalg.norm(np.diff(st.path(loop.s), axis=0), axis=1)
    assert loop.closed and loop.n_points == 4097
    assert loop.max_mid_error > chords.max()  # the bound without node errors would refuse it
    assert loop.max_node_error < rik.paper.NEWTON_TOL
    assert loop.max_mid_error < 2 * rik.paper.NEWTON_TOL


def test_loop_at_refuses_s_beyond_one_cycle():
    st = rik.paper_setup("pendulum", 1)
    loop = st.solve("pinv")  # open: q(1) is not q(0), so q(1.5) would be a guess
    assert np.allclose(loop.at([0.0, 1.0]), loop.q[[0, -1]])
    for bad in (1.5, -0.1, np.nan):
        with pytest.raises(ValueError, match=r"Loop.at: s must lie in \[0, 1\], got "):
            loop.at([0.5, bad])


def _as_user(fn):
    """fn() as an unprivileged user (root may write any file): its outcome, as text."""
    if os.geteuid() != 0:
        return fn()
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the child: drop root, run, report
        os.close(r)
        try:
            try:
                os.setgid(65534)
                os.setuid(65534)
            except OSError:  # a user namespace without that user (rootless containers)
                out = "no other user"
            else:
                out = fn()
        except BaseException as exc:  # noqa: BLE001
            out = f"{type(exc).__name__}"
        os.write(w, out.encode())
        os._exit(0)
    os.close(w)
    with os.fdopen(r) as fh:
        out = fh.read()
    os.waitpid(pid, 0)
    if out == "no other user":
        pytest.skip("root cannot become another user here")
    return out


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_read_only_file_is_not_replaced():
    # pytest's folders are its user's alone: the other user works in a folder of /tmp
    folder = Path(tempfile.mkdtemp(prefix="rik-ro-", dir="/tmp" if os.path.isdir("/tmp")
                                   else None))
    try:
        folder.chmod(0o777)
        target = folder / "keep.csv"
        target.write_text("precious\n")
        target.chmod(0o444)
        if os.geteuid() == 0:
            try:
                os.chown(target, 65534, 65534)
            except OSError:  # a user namespace without that user (rootless containers)
                pytest.skip("root cannot give a file to another user here")

        def write():
            try:
                write_atomic(target, "s,q1_deg\n0.0,1.0\n")
            except PermissionError:
                return "refused"
            return "written"

        assert _as_user(write) == "refused"
        assert target.read_text() == "precious\n"
        assert sorted(p.name for p in folder.iterdir()) == ["keep.csv"]  # no temporary file
    finally:
        shutil.rmtree(folder)


def test_a_loop_prints_as_a_summary_not_its_arrays():
    st = rik.paper_setup("pendulum", 1)
    loop = st.solve("pinv")
    text = repr(loop)
    assert text.startswith("Loop(method='pinv', variant='described', robot='pendulum'")
    assert f"n_points={loop.n_points}" in text and "closed=False, closure_deg=" in text
    assert "\n" not in text and "array" not in text
    assert "closed=True," in repr(st.solve("scheme2", levels=4))


def test_d_of_eq_12_is_the_largest_midpoint_distance_by_hand():
    # nodes q = (0,0,0), (π/2,0,0), (0,π,0) of the pendulum (links 1) on a path that stays at
    # the origin: the midpoint configurations (π/4,0,0) and (π/4,π/2,0) put the tip at
    # distance 3 (stretched) and √5 from it; d is the larger, not their mean, and k is taken
    # of the midpoint configuration, not the mean of the nodes' images (2.12 and 1.58)
    from rik.core.band import midpoint_distance
    from rik.core.result import make_loop

    arm = rik.PlanarPendulum()
    origin = lambda s: np.zeros(np.shape(s) + (2,))
    q = np.array([[0.0, 0.0, 0.0], [np.pi / 2, 0.0, 0.0], [0.0, np.pi, 0.0]])
    terms = midpoint_distance(arm, origin, np.array([0.0, 0.5]), np.array([0.5, 1.0]),
                              q[:-1], q[1:])
    assert terms == pytest.approx([3.0, 5 ** 0.5], rel=1e-12)
    loop = make_loop(arm, origin, [0.0, 0.5, 1.0], q, method="by hand", check=False)
    assert loop.max_mid_error == pytest.approx(3.0, rel=1e-12)


def test_a_loop_whose_joint_steps_more_than_half_a_turn_is_refused():
    from rik.core.result import LoopError, check_loop

    pendulum = rik.paper_setup("pendulum", 1)
    s = np.array([0.0, 0.5, 1.0])
    d = np.zeros(2)  # no midpoint error: only the joint step is judged
    for step_deg, refused in ((170.0, False), (200.0, True)):
        q = np.array([pendulum.q0, pendulum.q0 + [np.deg2rad(step_deg), 0, 0], pendulum.q0])
        if refused:
            with pytest.raises(LoopError, match="a joint jumps by 200°"):
                check_loop(pendulum.robot, pendulum.path, s, q, d)
        else:
            check_loop(pendulum.robot, pendulum.path, s, q, d)
