"""Issue 9: no silent wrong loops, no tracebacks, no harmed files (items 2-8).

Each test reproduces one finding of the issue on the code before the fix; the property-based
test at the end draws random smooth closed paths, round the base too (item 1, whose own tests
are in tests/test_winding.py).
"""
import collections
import errno
import json
import os
import re
import stat
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, note, settings
from hypothesis import strategies as st

import rik
from rik.beyond.drift import repeat_path
from rik.core import result as result_module
from rik.core.newton import NewtonError, NewtonOptions, newton, pseudo_inverse
from rik.core.paths import MAX_FILE_BYTES, PathError, check_path, path_from_points, read_path_csv
from rik.core.result import LoopError, make_loop, write_atomic
from rik.core.robots import check_robot
from rik.core.setups import ReachError, check_reach, start_on_path, user_setup
from rik.tolerances import TOLERANCES

PEND = rik.PlanarPendulum()
GOOD = "x,y\n1.5,1\n1,1.5\n0.5,1\n1,0.5\n1.5,1\n"


def circle_rows(cx, cy, r, n=8):
    t = 2 * np.pi * np.arange(n + 1) / n
    return "x,y\n" + "".join(f"{float(cx + r * np.cos(a))!r},{float(cy + r * np.sin(a))!r}\n" for a in t)


def one_error_line(res):
    """The CLI's promise: status 2, one line on stderr, no traceback, no warning."""
    lines = res.stderr.strip().splitlines()
    assert res.returncode == 2, (res.returncode, res.stderr)
    assert len(lines) == 1 and lines[0].startswith("rik: error: "), res.stderr
    assert "Traceback" not in res.stderr and "Warning" not in res.stderr
    return lines[0]


class Curve:
    """A path given as a plain callable (the API's path protocol)."""

    def __init__(self, f, dim=2, name="curve"):
        self.f, self.dim, self.name = f, dim, name

    def __call__(self, s):
        return self.f(np.asarray(s, dtype=float))


# --- item 2: NaN and infinity are errors ---------------------------------------------------

def test_nan_goal_is_not_converged():
    # before: err >= tol is False for NaN, so a NaN goal "solved" in 0 iterations
    with pytest.raises(ValueError, match="the goal of row 0 has a NaN or infinite value"):
        newton(PEND, np.deg2rad([10.0, 20.0, 30.0]), [np.nan, 1.0])


def test_non_finite_start_is_refused():
    with pytest.raises(ValueError, match="start configuration of row 0 has a NaN or infinite"):
        newton(PEND, [0.1, np.inf, 0.3], [1.5, 1.5])


class NanBeyond:
    """The pendulum, but its model returns NaN once joint 1 passes 0.5 rad."""

    name, n_joints, task_dim, reach = "nanbot", 3, 2, 3.0

    def fk(self, q):
        x = PEND.fk(q)
        return np.where((np.asarray(q)[..., :1] > 0.5), np.nan, x)

    def jacobian(self, q):
        return PEND.jacobian(q)


def test_nan_iterate_is_an_error():
    q = np.deg2rad([0.0, 60.0, 60.0])
    goal = PEND.fk(np.array([1.2, 0.4, 0.4]))  # reached only through joint 1 > 0.5
    with pytest.raises(NewtonError, match="Newton step led to a NaN or infinite point"):
        newton(NanBeyond(), q, goal)


@pytest.mark.parametrize("command", ["solve", "drift"])
@pytest.mark.parametrize("gain", ["inf", "nan", "-1"])
def test_cli_refuses_a_non_finite_gain(run_cli, command, gain):
    # before: --method rmp --gain inf printed NaN angles (and NaN in the JSON) with status 0
    res = run_cli(command, "--robot", "pendulum", "--path", "1", "--gain", gain, "--json",
                  *(["--method", "rmp"] if command == "solve" else ["--methods", "rmp"]))
    assert "argument --gain" in one_error_line(res) and res.stdout == ""


def test_a_path_returning_nan_is_refused():
    # before: Scheme 2 collapsed to a 2-node loop that passed the accuracy check
    circle = rik.make_path(1, dim=2)
    holey = Curve(lambda s: np.where((s > 0.3)[..., None] & (s < 0.4)[..., None], np.nan, circle(s)))
    with pytest.raises(PathError, match=r"NaN or infinite point at s = 0\.305"):
        check_path(PEND, holey)


def test_user_setup_finds_no_q0_on_a_nan_start():
    # before: user_setup returned the neutral posture as a q(0) "found on x(0)"
    nan_start = Curve(lambda s: np.full(np.shape(s) + (2,), np.nan))
    with pytest.raises(PathError, match="NaN or infinite point at s = 0"):
        user_setup(PEND, nan_start)
    with pytest.raises(ValueError, match="NaN or infinite"):
        start_on_path(PEND, nan_start)


def test_no_nan_reaches_a_loop_or_its_json(setups):
    pset = setups[("pendulum", 1)]
    s = np.linspace(0, 1, 5)
    q = np.repeat(pset.q0[None], 5, axis=0)
    q[2] = np.nan
    with pytest.raises(LoopError, match="NaN or infinite configuration"):
        make_loop(pset.robot, pset.path, s, q, method="test")
    loop = make_loop(pset.robot, pset.path, s, np.repeat(pset.q0[None], 5, axis=0), method="test",
                     check=False)
    loop.info["bad"] = float("nan")
    with pytest.raises(ValueError, match="JSON"):
        loop.to_json()


# --- item 3: paths through the API are checked -----------------------------------------------

def test_open_path_through_the_api_is_refused():
    # before: rik.solve reported a closed loop whose last node was 1.8 units off the path
    spiral = Curve(lambda s: np.stack([1 + (0.5 + 0.5 * s) * np.cos(2 * np.pi * s),
                                       (0.5 + 0.5 * s) * np.sin(2 * np.pi * s)], -1))
    with pytest.raises(PathError, match=r"the path is open: x\(1\) is 0\.5 from x\(0\)"):
        check_path(PEND, spiral)


def test_check_path_accepts_the_papers_paths(setups):
    for setup in setups.values():
        check_path(setup.robot, setup.path, tol=1e-3)
        check_reach(setup.robot, setup.path)


def test_check_path_names_a_wrong_shape_or_dimension():
    with pytest.raises(PathError, match="3-D but the pendulum's task space is 2-D"):
        check_path(PEND, rik.make_path(1, dim=3))
    flat = Curve(lambda s: np.cos(2 * np.pi * s))
    with pytest.raises(PathError, match=r"points of shape \(\) for the pendulum"):
        check_path(PEND, flat)
    scalar_only = Curve(lambda s: [float(s), 0.0])
    with pytest.raises(PathError, match="the path failed on an array of 201 values"):
        check_path(PEND, scalar_only)


# --- item 4: the reach between samples -------------------------------------------------------

def hairpin(scale):
    """Out along y = -0.05, back along y = +0.05: the spline bulges past the hairpin's tip."""
    h, n = 0.05, 1000
    out = np.c_[np.linspace(1.0, 2.99, n), np.full(n, -h)]
    back = np.c_[np.linspace(2.99, 1.0, n), np.full(n, h)]
    t = np.linspace(0, np.pi, 20)[1:-1]
    turn = np.c_[1.0 - h * np.sin(t), -h * np.cos(t)]
    return path_from_points(scale * np.vstack([out, back, turn]), close=True)


def test_reach_is_checked_between_the_samples():
    probe = hairpin(1.0)
    bulge = np.linalg.norm(probe(np.linspace(0, 1, 400001)), axis=1).max()
    path = hairpin(3.0003 / bulge)  # the spline's farthest point: 3.0003, beyond the reach 3
    on_grid = np.linalg.norm(path(np.arange(201) / 200), axis=1).max()
    waypoints = np.linalg.norm(path.points, axis=1).max()
    assert on_grid < PEND.reach and waypoints < PEND.reach  # the old check saw nothing
    with pytest.raises(ReachError, match=r"is 3\.000\d* from the base, the arm reaches 3\b"):
        check_reach(PEND, path)


def test_boundary_message_shows_the_digits_that_differ():
    # before: "(2.121, 2.121) is 3 from the base, the arm reaches 3"
    r = 3.00004
    far = path_from_points([[r, 0], [0, r], [-r, 0], [0, -r]], close=True)
    with pytest.raises(ReachError) as exc:
        check_reach(PEND, far)
    dist, reach = re.search(r"is (\S+) from the base, the arm reaches (\S+)$", str(exc.value)).groups()
    assert (dist, reach) == ("3.00004", "3")


def test_a_point_at_the_reach_up_to_rounding_is_accepted():
    rim = rik.make_path(1, center=(0.0, 0.0, 0.0), radius=3.0, dim=2)
    assert (np.linalg.norm(rim(np.arange(1001) / 1000), axis=1) > 3.0).sum() > 100  # by 4e-16
    check_reach(PEND, rim)


# --- item 5: --out never harms a file --------------------------------------------------------

def solve_out(run_cli, out, *extra):
    return run_cli("solve", "--robot", "pendulum", "--path", "1", "--method", "pinv",
                   "--out", str(out), *extra)


@pytest.mark.parametrize("case", ["missing folder", "a folder", "disk full", "read-only"])
def test_out_failures_are_one_line(run_cli, tmp_path, case):
    if case == "missing folder":
        out, why = tmp_path / "nowhere" / "o.csv", "No such file or directory"
    elif case == "a folder":
        out, why = tmp_path, "is a folder"
    elif case == "disk full":
        if not os.path.exists("/dev/full"):
            pytest.skip("no /dev/full here")
        out, why = "/dev/full", "No space left on device"
    else:
        out, why = "/proc/version", ""  # read-only even for root
    line = one_error_line(solve_out(run_cli, out))
    assert line.startswith(f"rik: error: --out {out}: cannot write the file") and why in line
    assert not list(tmp_path.glob(".rik-*"))


def test_out_in_a_read_only_folder(run_cli, tmp_path):
    if os.geteuid() == 0:  # root writes through permission bits; sysfs refuses it a new file
        if not os.path.isdir("/sys") or os.path.exists("/sys/o.csv"):
            pytest.skip("running as root, and no /sys to refuse a new file")
        line = one_error_line(solve_out(run_cli, "/sys/o.csv"))
        assert "Permission denied" in line or "Read-only file system" in line, line
        assert not os.path.exists("/sys/o.csv")
        return
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        assert "Permission denied" in one_error_line(solve_out(run_cli, folder / "o.csv"))
    finally:
        folder.chmod(0o755)


def test_out_writes_through_a_device_and_never_replaces_it(run_cli):
    res = solve_out(run_cli, "/dev/null")
    assert res.returncode == 0, res.stderr
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)


@pytest.mark.parametrize("append", [True, False])
def test_out_to_stdout_writes_through_a_redirected_file(tmp_path, append):
    import subprocess
    import sys

    log = tmp_path / "log.txt"
    log.write_text("keep\n")
    with open(log, "a" if append else "w") as fh:  # the shell's >> and >
        res = subprocess.run([sys.executable, "-m", "rik", "solve", "--robot", "pendulum",
                              "--method", "pinv", "--out", "/dev/stdout"], stdout=fh,
                             stderr=subprocess.PIPE, text=True, cwd=tmp_path, timeout=600)
    assert res.returncode == 0, res.stderr
    lines = log.read_text().splitlines()
    head = ["keep"] if append else []
    # the file is the one redirected to, its lines kept, then the CSV, then the summary
    assert lines[:len(head) + 1] == head + ["s,q1_deg,q2_deg,q3_deg,x,y,phase"]
    table = [k for k, line in enumerate(lines) if line.strip().startswith("robot  pendulum")]
    assert len(table) == 1
    rows = lines[len(head) + 1:table[0]]
    assert len(rows) > 100 and all(len(row.split(",")) == 7 for row in rows)  # pinv's nodes
    assert lines[-1].split() == ["written", "/dev/stdout"]


def test_out_to_stdout_writes_through_a_pipe(run_cli):
    res = run_cli("solve", "--robot", "pendulum", "--method", "pinv", "--out", "/dev/stdout",
                  "--json")
    assert res.returncode == 0, res.stderr
    csv, _, record = res.stdout.rpartition("\n{")
    assert csv.splitlines()[0] == "s,q1_deg,q2_deg,q3_deg,x,y,phase"
    assert len(csv.splitlines()) == 1 + json.loads("{" + record)["n_points"]


def test_out_through_a_symlink_keeps_the_link(run_cli, tmp_path):
    (tmp_path / "target.csv").write_text("old\n")
    (tmp_path / "link.csv").symlink_to("target.csv")
    res = solve_out(run_cli, "link.csv")
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "link.csv").is_symlink()
    assert (tmp_path / "target.csv").read_text().startswith("s,q1_deg,q2_deg,q3_deg")


@pytest.mark.parametrize("unnamed", [True, False])  # Linux's O_TMPFILE, or a named file
@pytest.mark.parametrize("umask", [0o022, 0o077])
def test_out_gets_the_mode_the_umask_gives(tmp_path, umask, unnamed):
    # before: mkstemp's 0600 whatever the umask
    code = (f"import os; os.umask({umask}); "
            + ("" if unnamed else "os.__dict__.pop('O_TMPFILE', None); ")
            + "from rik.core.result import write_atomic; write_atomic('o.csv', 'a\\n'); "
            "print(oct(os.umask(0)))")
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, check=True,
                         capture_output=True, text=True)
    assert stat.S_IMODE(os.stat(tmp_path / "o.csv").st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["o.csv"]
    assert res.stdout == f"{oct(umask)}\n"  # the process's umask as it was


def test_writing_a_new_file_never_changes_the_umask(tmp_path, monkeypatch):
    # the umask is the process's, shared by its threads: setting it even for a moment (to
    # read it) could leave another thread's files world-writable
    def refuse(mask):
        raise AssertionError("os.umask called")

    monkeypatch.setattr(os, "umask", refuse)
    write_atomic(tmp_path / "o.csv", "a\n")
    monkeypatch.delattr(os, "O_TMPFILE", raising=False)
    write_atomic(tmp_path / "p.csv", "b\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["o.csv", "p.csv"]


def test_out_keeps_an_existing_files_mode(tmp_path):
    f = tmp_path / "o.csv"
    f.write_text("old\n")
    f.chmod(0o640)
    write_atomic(f, "new\n")
    assert f.read_text() == "new\n" and stat.S_IMODE(f.stat().st_mode) == 0o640


def test_a_failed_write_leaves_the_old_file_and_no_partial_one(tmp_path, monkeypatch):
    f = tmp_path / "o.csv"
    f.write_text("old\n")

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(result_module.os, "fsync", full)
    with pytest.raises(OSError, match="No space left"):
        write_atomic(f, "new\n" * 1000)
    assert f.read_text() == "old\n" and os.listdir(tmp_path) == ["o.csv"]


# --- item 6: bounded reads, closed pipes, bounded cycles ------------------------------------

def test_a_huge_csv_cell_is_one_line(run_cli, tmp_path):
    (tmp_path / "big.csv").write_text("x,y\n" + "1" * 140_000 + ",1\n")
    line = one_error_line(run_cli("solve", "--robot", "pendulum", "--path-file", "big.csv"))
    assert "big.csv: line 2: not readable as CSV" in line


def test_path_file_reads_are_bounded(tmp_path):
    big = tmp_path / "big.csv"
    with open(big, "wb") as fh:
        fh.write(b"x,y\n")
        fh.seek(MAX_FILE_BYTES + 10)
        fh.write(b"\n")
    with pytest.raises(PathError, match="larger than 16 MiB"):
        read_path_csv(big)


def test_dev_zero_is_refused_not_read_forever(run_cli):
    line = one_error_line(run_cli("solve", "--robot", "pendulum", "--path-file", "/dev/zero"))
    assert "larger than 16 MiB" in line


def test_a_closed_pipe_ends_quietly(tmp_path):
    # `| head -1` that has already left: the reader's end is closed before rik prints
    proc = subprocess.Popen([sys.executable, "-m", "rik", "drift", "--robot", "pendulum",
                             "--methods", "pinv", "--cycles", "3"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=600)
    assert err == "" and proc.returncode == 1, err


def test_drift_cycles_are_bounded(run_cli):
    line = one_error_line(run_cli("drift", "--robot", "pendulum", "--cycles", "1000000000"))
    assert "--cycles must lie in 1..10000" in line
    with pytest.raises(ValueError, match="from 1 to 10000"):
        repeat_path(PEND, rik.make_path(1, dim=2), None, "pinv", 10**9)


# --- item 7: no numpy warnings; huge coordinates named ---------------------------------------

def test_exactly_singular_jacobian_gives_no_warning():
    # the pytest configuration turns RuntimeWarning into an error: this call had one
    J = PEND.jacobian(np.zeros(3))  # stretched along x: first row exactly zero
    Jp, damped = pseudo_inverse(J)
    assert bool(damped) and np.isfinite(Jp).all()


def test_huge_coordinates_are_named(run_cli, tmp_path):
    # before: scipy's "`x` must contain only finite values" and an overflow warning
    (tmp_path / "huge.csv").write_text("x,y\n1,1\n1e300,0\n0,1\n1,1\n")
    line = one_error_line(run_cli("solve", "--robot", "pendulum", "--path-file", "huge.csv"))
    assert "huge.csv: row 2: x is 1e+300, beyond the 1e+12" in line


def test_huge_coordinates_from_a_callable_are_named():
    far = Curve(lambda s: np.stack([1e300 * np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)], -1))
    with pytest.raises(PathError, match="a coordinate beyond 1e[+]12 at s = 0"):
        check_path(PEND, far)


# --- item 8: clear and true messages ----------------------------------------------------------

@pytest.mark.parametrize("method", ["pinv", "scheme1", "scheme2"])
def test_a_stretched_start_is_not_out_of_reach(run_cli, tmp_path, method):
    # before: Schemes 1 and 2 failed at s = 0.5 "out of reach" from q0 = 0 (exactly singular J:
    # the error lies outside J's range, J#e = 0, a saddle of the error), the tracker succeeded
    (tmp_path / "p.csv").write_text(circle_rows(2.0, 0.0, 1.0))
    res = run_cli("solve", "--robot", "pendulum", "--path-file", "p.csv", "--q0", "0,0,0",
                  "--method", method, "--json")
    assert res.returncode == 0 and res.stderr == "", res.stderr
    loop = json.loads(res.stdout)
    assert loop["max_node_error"] < 1e-3 and loop["n_points"] > 2


def test_newton_leaves_the_stretched_saddle():
    r = newton(PEND, np.zeros(3), [1.0, 0.0])
    assert r.error[0] < 1e-3


def test_an_unreachable_goal_is_reported_as_such_early():
    # before: "no convergence in 20000 iterations" after 4 s of creeping to the error's floor
    with pytest.raises(NewtonError, match="the error stopped decreasing") as exc:
        newton(PEND, np.array(PEND.neutral), [3.5, 0.0])
    # the floor: the reach is 3, so the goal stays at least 0.5 away (1e-12: rounding only).
    # The stall rule bounds the gain per step, not the distance from that floor (here it stops
    # at 0.63, the stretched arm creeping along its singular direction); what bounds the
    # residual from above is (17): every move lowers the error, so it ends below the start's
    assert (0.5 - 1e-12 <= exc.value.residual
            < np.linalg.norm(PEND.fk(np.array(PEND.neutral)) - [3.5, 0.0]))


def test_a_tiny_path_is_judged_by_its_own_size():
    # before: "rows 1 and 2 repeat the same point" for a circle of radius 1e-6
    t = 2 * np.pi * np.arange(9) / 8
    tiny = path_from_points(np.c_[1.5 + 1e-6 * np.cos(t), 1e-6 * np.sin(t)])
    assert len(tiny.points) == 8
    with pytest.raises(PathError, match="less than 10 times the Newton tolerance"):
        check_path(PEND, tiny, tol=1e-3)
    check_path(PEND, tiny, tol=1e-8)


def test_a_path_of_one_point_repeated_says_so(tmp_path):
    (tmp_path / "p.csv").write_text("x,y\n1,1\n1,1\n1,1\n1,1\n")
    with pytest.raises(PathError, match="every row is the same point: a path needs at least 3 "
                                        "distinct waypoints"):
        read_path_csv(tmp_path / "p.csv")


def test_excel_csv_utf8_with_a_bom_is_read(tmp_path):
    (tmp_path / "p.csv").write_bytes(b"\xef\xbb\xbf" + GOOD.encode())
    assert len(read_path_csv(tmp_path / "p.csv").points) == 4


CLI_SILENT = {
    "empty --q0": (["--q0", ""], "--q0 needs a value"),
    "empty --out": (["--out", ""], "--out needs a value"),
    "--close with a paper path": (["--close"], "--close joins the ends of a --path-file"),
    "an empty field in --q0": (["--q0", "-18.96,,37.93,70.54"], "--q0 has an empty field"),
    # Python's float() reads '1_0' as 10
    "an underscore in --q0": (["--q0", "-18.96,3_7.93,70.54"], "--q0 must be comma-separated"),
}


@pytest.mark.parametrize("case", CLI_SILENT, ids=list(CLI_SILENT))
def test_cli_options_are_never_silently_ignored(run_cli, case):
    args, message = CLI_SILENT[case]
    res = run_cli("solve", "--robot", "pendulum", "--path", "1", "--method", "pinv", *args)
    assert message in one_error_line(res)


def test_a_non_redundant_arm_is_named_in_words():
    class Planar2:
        name, n_joints, task_dim = "two-link", 2, 2
        fk = jacobian = None

    with pytest.raises(ValueError, match=r"needs a redundant arm, with more joints \(2\) than task"):
        check_robot(Planar2())


# --- the promise: one line, no traceback, no warning ------------------------------------------

HOSTILE = {
    "gain inf": ["solve", "--method", "rmp", "--gain", "inf"],
    "q0 with inf": ["solve", "--q0", "inf,0,0"],
    "huge": ["solve", "--path-file", "huge.csv"],
    "bom-less binary": ["solve", "--path-file", "bin.csv"],
    "nul bytes": ["solve", "--path-file", "nul.csv"],
    "tiny": ["solve", "--path-file", "tiny.csv"],
    "open": ["solve", "--path-file", "open.csv"],
    "unreachable start": ["solve", "--path-file", "far.csv"],
    "out is a folder": ["solve", "--out", "."],
    "cycles": ["drift", "--cycles", "0"],
}


@pytest.mark.parametrize("case", HOSTILE, ids=list(HOSTILE))
def test_no_traceback_and_no_warning_for_hostile_input(run_cli, tmp_path, case):
    (tmp_path / "huge.csv").write_text("x,y\n1,1\n-1e300,1e300\n0,1\n1,1\n")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x81garbage")
    (tmp_path / "nul.csv").write_bytes(b"x,y\n1,1\x00\n")
    (tmp_path / "tiny.csv").write_text(circle_rows(1.5, 0.0, 1e-6))
    (tmp_path / "open.csv").write_text("x,y\n1,0\n0,1\n-1,0\n")
    (tmp_path / "far.csv").write_text(circle_rows(3.5, 0.0, 0.2))
    cmd, *args = HOSTILE[case]
    one_error_line(run_cli(cmd, "--robot", "pendulum", *args))
    assert not list(tmp_path.glob(".rik-*"))


# --- property: random smooth closed paths, every method ---------------------------------------

ROBOTS = {"pendulum": rik.PlanarPendulum(), "puma": rik.Puma()}
# small grids keep each example to a second or two: 2**5 intervals (Scheme 2, optimal), 64 steps
METHOD_OPTIONS = {"pinv": {"grid": 64}, "rmp": {"grid": 64}, "scheme1": {"grid": 64},
                  "scheme2": {"levels": 5}, "optimal": {"levels": 5}}
CLOSED = ("scheme1", "scheme2", "optimal")
REGIONS = ["inside", "near reach", "across", "around"]
PROPERTY = settings(max_examples=12, deadline=None, derandomize=True, database=None,
                    phases=[Phase.explicit, Phase.generate],  # no shrinking: each run costs
                    suppress_health_check=[HealthCheck.too_slow])


class Ellipse:
    """x(s) = c + a cos 2πs u + b sin 2πs v + e (cos 4πs u + sin 4πs v), plus a z wave in 3-D."""

    def __init__(self, c, a, b, angle, e, z_wave, dim):
        self.c, self.a, self.b, self.e, self.z_wave, self.dim = c, a, b, e, z_wave, dim
        self.u = np.array([np.cos(angle), np.sin(angle)])
        self.v = np.array([-np.sin(angle), np.cos(angle)])
        self.name = "random ellipse"

    def __call__(self, s):
        t = 2 * np.pi * np.asarray(s, dtype=float)[..., None]
        xy = (self.c[:2] + self.a * np.cos(t) * self.u + self.b * np.sin(t) * self.v
              + self.e * (np.cos(2 * t) * self.u + np.sin(2 * t) * self.v))
        if self.dim == 2:
            return xy
        z = self.c[2] + self.z_wave * np.cos(t + 1.0)
        return np.concatenate([xy, z], axis=-1)

    def __repr__(self):
        return (f"Ellipse(c={self.c.round(4).tolist()}, a={self.a:.4f}, b={self.b:.4f}, "
                f"e={self.e:.4f}, u={self.u.round(3).tolist()}, z_wave={self.z_wave:.4f})")


@st.composite
def closed_paths(draw, robot, region):
    """A smooth closed path for ``robot`` in one region, sizes relative to its reach.

    inside: well within the reach and away from the base; near reach: its farthest point at
    0.9-1.02 of the reach (out-of-reach ones must be refused); across: a flat ellipse passing
    over the base, the base outside it; around: an ellipse round the base (joint 1 winds once;
    the loop must return to q(0) + 2π there, :mod:`rik.core.winding`). In the first three the
    base lies outside the curve's xy-projection: no winding.
    """
    R, m = robot.reach, robot.task_dim
    f = lambda lo, hi: draw(st.floats(lo, hi, allow_nan=False))  # noqa: E731
    phi, angle = f(0, 2 * np.pi), f(0, 2 * np.pi)
    radial = np.array([np.cos(phi), np.sin(phi)])
    sign = draw(st.sampled_from([1.0, -1.0]))
    if region in ("inside", "near reach"):
        rho = f(0.35, 0.7) * R
        if region == "inside":
            extent = f(0.05, 0.9) * min(rho, 0.9 * R - rho)
        else:
            extent = min(f(0.9, 1.02) * R - rho, 0.95 * rho)
        e = f(0.0, 0.2) * extent
        a = extent - e
        b = sign * f(0.1, 1.0) * a
        centre = rho * radial
    elif region == "across":
        h = f(0.15, 0.35) * R
        b = sign * f(0.2, 0.8) * h
        a = f(1.1, 2.5) * h
        a = min(a, np.sqrt(max((0.9 * R) ** 2 - (h + abs(b)) ** 2, (1.1 * h) ** 2)))
        e, angle = 0.0, phi + np.pi / 2  # the long axis runs across the base
        centre = h * radial
    else:  # around
        rho = f(0.0, 0.25) * R
        a = f(rho + 0.15 * R, 0.85 * R - rho)
        b, e = sign * a * f(0.7, 1.0), 0.0
        centre = rho * radial
    z0, z_wave = (f(-0.3, 0.3) * R, f(0.0, 0.15) * R) if m == 3 else (0.0, 0.0)
    c = np.array([*centre, z0][:m])
    return Ellipse(c, a, b, angle, e, z_wave, m)


def run_every_method(robot, path):
    """Every method on the path: a clear rik error, or a loop within the stated bounds; the
    methods that gave a loop."""
    tol = NewtonOptions().tol
    try:
        check_path(robot, path, tol=tol)
        check_reach(robot, path)
        q0 = start_on_path(robot, path)
    except (ValueError, RuntimeError) as exc:
        assert_clear_error(exc)
        return []
    made = []  # the methods that gave a loop
    for method, options in METHOD_OPTIONS.items():
        note(f"{method} on {path!r}")
        try:
            loop = rik.solve(robot, path, q0, method, **options)
        except (ValueError, RuntimeError) as exc:
            assert_clear_error(exc)
            continue
        assert_good_loop(robot, loop, method, tol)
        made.append(method)
    return made


def assert_clear_error(exc):
    assert type(exc).__module__.startswith("rik."), f"not rik's own error: {exc!r}"
    assert str(exc).strip(), f"an error without a message: {exc!r}"


def assert_good_loop(robot, loop, method, tol):
    assert np.isfinite(loop.q).all() and np.isfinite(loop.x).all()
    assert loop.max_node_error < tol, (method, loop.max_node_error)
    if method in CLOSED:
        winding = np.asarray(loop.winding if len(loop.winding) else np.zeros(robot.n_joints))
        assert np.allclose(loop.q[-1] - loop.q[0], 2 * np.pi * winding, atol=1e-9), method
    d_bound = TOLERANCES["loop_mid_error_rel"] * robot.reach
    assert loop.max_mid_error <= d_bound, (method, loop.max_mid_error, d_bound)
    step = np.rad2deg(np.abs(np.diff(loop.q, axis=0)).max())
    assert step <= TOLERANCES["loop_joint_step_deg"], (method, step)


@pytest.mark.slow
@pytest.mark.parametrize("robot", ROBOTS, ids=list(ROBOTS))
def test_random_closed_paths_give_a_clear_error_or_a_good_loop(robot):
    robot, loops = ROBOTS[robot], collections.Counter()

    @PROPERTY
    @given(data=st.data())
    def every_method(data):
        region = data.draw(st.sampled_from(REGIONS), label="region")
        loops.update(run_every_method(robot, data.draw(closed_paths(robot, region), label="path")))

    every_method()
    # the property holds vacuously if every path is refused: each method must also make loops
    assert all(loops[m] >= PROPERTY.max_examples // 2 for m in METHOD_OPTIONS), loops


@pytest.mark.skipif(not hasattr(os, "O_TMPFILE"), reason="no unnamed files on this system")
def test_a_write_killed_outright_leaves_the_old_file_and_nothing_beside_it(tmp_path):
    import subprocess
    import sys

    # SIGKILL while the new text is flushed to disk (the longest step): no handler runs
    (tmp_path / "loop.csv").write_text("old\n")
    code = ("import os, signal\n"
            "from rik.core import result\n"
            "os.fsync = lambda fd: os.kill(os.getpid(), signal.SIGKILL)\n"
            "result.write_atomic('loop.csv', 'new\\n' * 100000)\n")
    res = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, timeout=300)
    assert res.returncode == -9
    assert [p.name for p in tmp_path.iterdir()] == ["loop.csv"]
    assert (tmp_path / "loop.csv").read_text() == "old\n"


def _created_modes(monkeypatch):
    """The modes write_atomic's os.open calls create files with (flags with O_CREAT or
    O_TMPFILE)."""
    real, modes = os.open, []

    def spy(path, flags, mode=0o777, **kw):
        tmpfile = getattr(os, "O_TMPFILE", 0)  # its bits include O_DIRECTORY's
        if flags & os.O_CREAT or (tmpfile and flags & tmpfile == tmpfile):
            modes.append(mode)
        return real(path, flags, mode, **kw)

    monkeypatch.setattr(os, "open", spy)
    return modes


@pytest.mark.parametrize("unnamed", [True, False])
def test_the_new_text_of_a_private_file_is_never_readable_by_others(tmp_path, monkeypatch,
                                                                     unnamed):
    # the copy is made 0600, then given the file's mode: made 0666 & ~umask, another user
    # could open it (and keep reading) before its mode was narrowed
    f = tmp_path / "o.csv"
    f.write_text("old\n")
    f.chmod(0o600)
    if not unnamed:
        monkeypatch.delattr(os, "O_TMPFILE", raising=False)
    modes = _created_modes(monkeypatch)
    write_atomic(f, "secret\n")
    assert modes == [0o600] and stat.S_IMODE(f.stat().st_mode) == 0o600
    assert f.read_text() == "secret\n"
    write_atomic(tmp_path / "new.csv", "x\n")  # a new file: as open() makes it
    assert modes[1:] == [0o666]


@pytest.mark.skipif(not hasattr(os, "O_TMPFILE"), reason="no unnamed files on this system")
def test_a_refused_link_falls_back_to_a_named_file(tmp_path, monkeypatch):
    # a file system or a security policy may allow O_TMPFILE but not linkat
    def refuse(*args, **kwargs):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(os, "link", refuse)
    write_atomic(tmp_path / "o.csv", "a\n")
    assert [p.name for p in tmp_path.iterdir()] == ["o.csv"]
    assert (tmp_path / "o.csv").read_text() == "a\n"


@pytest.mark.skipif(not hasattr(os, "O_PATH"), reason="no O_PATH on this system")
def test_a_folder_that_may_be_written_but_not_listed_takes_the_file(tmp_path, monkeypatch):
    # a drop box (mode 0333): opening the folder to read it is refused, O_PATH is not
    real = os.open
    box = str(tmp_path)

    def no_listing(path, flags, *args, **kw):
        listing = flags & os.O_DIRECTORY and flags & os.O_TMPFILE != os.O_TMPFILE
        if path == box and listing and not flags & os.O_PATH:
            raise PermissionError(13, "Permission denied", path)
        return real(path, flags, *args, **kw)

    monkeypatch.setattr(os, "open", no_listing)
    write_atomic(tmp_path / "o.csv", "a\n")
    assert [p.name for p in tmp_path.iterdir()] == ["o.csv"]


@pytest.mark.skipif(not hasattr(os, "O_TMPFILE"), reason="no unnamed files on this system")
def test_a_ctrl_c_just_after_the_file_is_named_leaves_nothing_beside_it(tmp_path, monkeypatch):
    (tmp_path / "o.csv").write_text("old\n")
    real = os.link

    def link_then_interrupt(*args, **kwargs):
        real(*args, **kwargs)
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "link", link_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_atomic(tmp_path / "o.csv", "new\n")
    assert [p.name for p in tmp_path.iterdir()] == ["o.csv"]
    assert (tmp_path / "o.csv").read_text() == "old\n"
