"""python -m rik: results on stdout, one-line errors with exit status 2."""
import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import paper_loop

import rik
from rik import paper

GOOD = "x,y\n1.5,1\n1,1.5\n0.5,1\n1,0.5\n1.5,1\n"


def test_puma_pinv_json_prints_the_librarys_loop(run_cli):
    res = run_cli("solve", "--robot", "puma", "--path", "1", "--method", "pinv", "--json")
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    for key in ["robot", "path", "method", "n_points", "length_deg", "closure_deg", "q0_deg",
                "q_end_deg", "max_node_error", "max_mid_error", "seconds", "s", "q_deg"]:
        assert key in d
    # the very loop whose numbers test_tracker checks against the paper (one place for the claim)
    ours = paper_loop(("puma", 1), "pinv")
    assert d["length_deg"] == pytest.approx(ours.length_deg, abs=1e-9)
    assert np.abs(np.array(d["q_deg"]) - ours.q_deg).max() < 1e-9


def test_out_writes_csv_and_text_summary(run_cli, tmp_path):
    res = run_cli("solve", "--robot", "pendulum", "--path", "2", "--method", "pinv",
                  "--out", "loop.csv")
    assert res.returncode == 0, res.stderr
    assert "length [deg]" in res.stdout
    header = (tmp_path / "loop.csv").read_text().splitlines()[0]
    assert header == "s,q1_deg,q2_deg,q3_deg,x,y,phase"


def test_user_path_without_q0_finds_one_and_says_so(run_cli, tmp_path):
    (tmp_path / "p.csv").write_text(GOOD)
    res = run_cli("solve", "--robot", "pendulum", "--path-file", "p.csv", "--method", "pinv",
                  "--json")
    assert res.returncode == 0, res.stderr
    assert "found on x(0) by Newton" in res.stderr
    d = json.loads(res.stdout)  # stdout is only the JSON
    assert d["n_points"] == 201 and d["max_node_error"] < paper.NEWTON_TOL


def test_q0_with_a_negative_first_angle(run_cli):
    res = run_cli("solve", "--robot", "pendulum", "--path", "1", "--method", "pinv",
                  "--q0", "-18.96,37.93,70.54", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["q0_deg"] == [-18.96, 37.93, 70.54]


def test_a_q0_off_the_path_names_the_command_s_remedy_not_a_python_one(run_cli):
    for command in (["solve", "--method", "pinv"], ["drift", "--methods", "pinv", "--cycles", "1"]):
        res = run_cli(*command, "--robot", "pendulum", "--path", "1", "--q0", "0,0,0")
        assert res.returncode == 2 and res.stdout == ""
        assert "k(q0) misses x(0)" in res.stderr
        assert "without --q0 a start on x(0) is found" in res.stderr
        assert "start_on_path" not in res.stderr


def test_a_tolerance_too_coarse_for_the_path_names_the_command_s_remedy(run_cli):
    for command in (["solve", "--method", "pinv"], ["drift", "--methods", "pinv", "--cycles", "1"]):
        res = run_cli(*command, "--robot", "pendulum", "--set", "tol=0.5")
        assert res.returncode == 2 and res.stdout == ""
        assert "less than 10 times the Newton tolerance 0.5" in res.stderr
        assert res.stderr.strip().endswith("scale the path up (or give a smaller --set tol=...)")
        assert "in Python" not in res.stderr


BAD = {
    "missing file": (["--path-file", "missing.csv"], "cannot read"),
    "unreadable file": (["--path-file", "binary.csv"], "not a text CSV"),
    "a folder": (["--path-file", "folder.csv"], "cannot read"),
    "non-numeric": (["--path-file", "words.csv"], "row 2: not a number"),
    "NaN": (["--path-file", "nan.csv"], "row 3: y is nan"),
    "infinite": (["--path-file", "inf.csv"], "row 1: x is inf"),
    "too few rows": (["--path-file", "short.csv"], "at least 3 distinct"),
    "open path": (["--path-file", "open.csv"], "the path is open"),
    "out of reach": (["--path-file", "far.csv"], r"reach at s = .*near row"),
    "q0 wrong length": (["--path", "1", "--q0", "1,2"], "needs 3 angles"),
    "q0 not numbers": (["--path", "1", "--q0", "a,b,c"], "comma-separated"),
    # the options of a Python method are not the command line's
    "gain without rmp": (["--path", "1", "--gain", "1"],
                         r"--gain is an option of the method rmp \(--method rmp\)$"),
    # a space inside a number was deleted (37.9 3 ran as 37.93), '1_0' read as 10
    "q0 space inside": (["--path", "1", "--q0", "-18.96,37.9 3,70.54"], "comma-separated"),
    "q0 digit grouping": (["--path", "1", "--q0", "-18.96,37_93,70.54"], "comma-separated"),
    "q0 off x(0)": (["--path", "1", "--q0", "0,0,0"], r"misses x\(0\)"),
    "unknown method": (["--path", "1", "--method", "magic"], "invalid choice: 'magic'"),
    # '--path 1' is the default's value: refused all the same
    "path and path file": (["--path", "1", "--path-file", "nan.csv"], "not allowed with"),
    "abbreviated option": (["--path", "1", "--q", "1,2,3"], "unrecognized arguments: --q"),
}
FILES = {
    "words.csv": "x,y\n1.5,1\n1,abc\n0.5,1\n1.5,1\n",
    "nan.csv": "x,y\n1.5,1\n1,1.5\n0.5,nan\n1.5,1\n",
    "inf.csv": "x,y\ninf,1\n1,1.5\n0.5,1\n1.5,1\n",
    "short.csv": "x,y\n1.5,1\n1,1.5\n1.5,1\n",
    "open.csv": "x,y\n1.5,1\n1,1.5\n0.5,1\n1,0.5\n",
    "far.csv": "x,y\n1.5,1\n1,1.5\n0.5,1\n4,4\n1.5,1\n",
}


@pytest.mark.parametrize("case", BAD, ids=list(BAD))
def test_bad_input_gives_one_line_and_status_2(run_cli, tmp_path, case):
    for name, text in FILES.items():
        (tmp_path / name).write_text(text)
    (tmp_path / "binary.csv").write_bytes(b"\xff\xfe\x00\x81garbage")
    (tmp_path / "folder.csv").mkdir()
    args, message = BAD[case]
    method = [] if "--method" in args else ["--method", "scheme2"]  # an option is given once
    res = run_cli("solve", "--robot", "pendulum", *method, *args, "--out", "o.csv")
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rik: error: "), res.stderr
    assert "Traceback" not in res.stderr

    assert re.search(message, lines[0]), lines[0]
    assert not (tmp_path / "o.csv").exists() and res.stdout == ""


def test_unknown_robot(run_cli):
    res = run_cli("solve", "--robot", "scara")
    assert res.returncode == 2 and res.stderr.count("\n") == 1 and "scara" in res.stderr


@pytest.mark.parametrize("method", ["pinv", "scheme2"])
def test_puma_point_out_of_reach_near_its_base_axis(run_cli, tmp_path, method):
    # within the PUMA's distance bound, but on its base axis, which the shoulder offset d2
    # keeps the tool d2 − d6 from: refused before any Newton run (it used to stall there)
    (tmp_path / "p.csv").write_text("x,y,z\n0.1,0.1,0\n0,0,0.5\n-0.1,0.1,0\n0.1,-0.1,0\n0.1,0.1,0\n")
    res = run_cli("solve", "--robot", "puma", "--path-file", "p.csv", "--method", method,
                  "--out", "o.csv")
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert re.match(r"rik: error: the path comes too near the z axis for the puma at s = 0\.3\d*, "
                    r"near row 2: .* the arm keeps at least 0\.0185 away$", res.stderr)
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("method, s", [("pinv", "0.005"), ("scheme2", "0.5")])
def test_a_newton_run_that_fails_is_one_line_naming_the_node_point(run_cli, tmp_path, method, s):
    res = run_cli("solve", "--robot", "pendulum", "--path", "1", "--method", method,
                  "--set", "max_iter=1", "--out", "o.csv")
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.startswith(f"rik: error: node point s = {s}: Newton did not reach goal (")
    assert "no convergence in 1 iteration; residual" in res.stderr
    assert not (tmp_path / "o.csv").exists()


@pytest.mark.parametrize("args, message", [
    (["drift", "--robot", "pendulum", "--methods", "pinv", "--gain", "2"],
     "--gain is an option of the method rmp"),
    (["bench", "--sweep", "--scaling"], "run them one at a time"),
    # a preset named for methods it has no reading of, as solve refuses it
    (["drift", "--robot", "pendulum", "--methods", "optimal,rmp", "--variant", "table"],
     "--variant table: the preset has no reading of methods optimal, rmp"),
    (["drift", "--robot", "pendulum", "--methods", "pink", "--variant", "table"],
     "the preset has no reading of method pink"),
    (["drift", "--robot", "pendulum", "--methods", "pinv,pinv"], "--methods names pinv twice"),
    (["drift", "--robot", "pendulum", "--methods", "pinv,"], "--methods has an empty value"),
    (["drift", "--robot", "pendulum", "--methods", "pink", "--posture-cost", "0,,1"],
     "--posture-cost has an empty value: '0,,1'"),
    (["sweep", "placement", "--robot", "pendulum", "--grid", ""],
     "--grid for sweep placement must be NxM"),
    (["sweep", "placement", "--robot", "pendulum", "--scheduler", " "],
     "--scheduler needs an address"),
    (["drift", "--robot", "pendulum", "--methods", "pink", "--posture-cost", "1,1.0"],
     "--posture-cost names a cost twice: '1,1.0'"),
    # drift's --set goes to every method of the run: one that does not read it is named
    (["drift", "--robot", "pendulum", "--set", "levels=5"],
     "method 'pinv' does not read option 'levels'"),
    (["drift", "--robot", "pendulum", "--methods", "scheme2,pink", "--set", "levels=5"],
     "method 'pink' does not read option 'levels'; it reads grid, max_steps, tol"),
    (["drift", "--robot", "pendulum", "--methods", "pink", "--set", "posture_cost=1"],
     "give pink's costs as --posture-cost"),
    (["drift", "--robot", "pendulum", "--methods", "rmp", "--gain", "1", "--set", "gain=2"],
     "give the gain once"),
    (["drift", "--robot", "pendulum", "--methods", "scheme2", "--set", "terms=x"],
     "the terms of f are Python objects"),
    (["drift", "--robot", "pendulum", "--methods", "scheme1", "--variant", "table",
      "--set", "squared=true"], "(the preset 'table' sets start='q0', optimise=False)"),
])
def test_options_a_command_would_ignore_are_refused(args, message, capsys):
    from rik import cli

    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_a_placement_grid_of_one_point_per_axis_is_the_middle(capsys):
    from rik import cli
    from rik.beyond.sweep import robot_digest

    assert cli.main(["sweep", "placement", "--robot", "pendulum", "--grid", "1x1",
                     "--levels", "3", "--scheduler", "inline"]) == 0
    rows = capsys.readouterr().out.strip().splitlines()
    digest = robot_digest(rik.PlanarPendulum())
    assert len(rows) == 2 and rows[1].startswith(f"pendulum,{digest},1,0.0,0.0,")


def test_a_z_column_for_the_planar_pendulum_is_noted(run_cli, tmp_path):
    (tmp_path / "t.csv").write_text("x,y,z\n1.9,1.0,0\n1.5,1.2,5\n1.7,0.8,7\n1.9,1.0,0\n")
    res = run_cli("solve", "--robot", "pendulum", "--path-file", "t.csv", "--method", "pinv")
    assert res.returncode == 0, res.stderr
    assert ("rik: t.csv has a z column; the pendulum is planar and follows x,y only"
            in res.stderr.splitlines())
    (tmp_path / "p.csv").write_text("x,y\n1.9,1.0\n1.5,1.2\n1.7,0.8\n1.9,1.0\n")
    plain = run_cli("solve", "--robot", "pendulum", "--path-file", "p.csv", "--method", "pinv")
    assert plain.returncode == 0 and "z column" not in plain.stderr


def test_cycle_numbers_in_a_warning_are_spans():
    from rik.cli.solve import _spans

    assert _spans([1, 2, 3, 5, 7, 8]) == "1-3, 5, 7-8" and _spans([4]) == "4"
    assert _spans(range(1, 10_001)) == "1-10000"


def test_out_to_stdout_into_a_closed_pipe_ends_quietly(tmp_path):
    import subprocess
    import sys

    # the CSV (about 20 kB) fills a pipe nobody reads, whose reader is gone
    proc = subprocess.Popen([sys.executable, "-m", "rik", "solve", "--robot", "pendulum",
                             "--method", "pinv", "--out", "/dev/stdout"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, cwd=tmp_path)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=600) == 1 and "error" not in err, err


def test_the_readme_s_own_path_example_does_what_the_readme_says(run_cli, tmp_path):
    # README.md, "Your own path": the example file's rows, the nodes of each scheme and the
    # start configuration the first command prints are stated there; they are checked here
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    readme = (root / "README.md").read_text()
    section = readme[readme.index("### Your own path"):readme.index("### A real arm")]
    example = root / "book" / "data" / "ellipse.csv"
    rows = int(re.search(r"ellipse\.csv` \(a wavy ellipse, (\d+) rows\)", section).group(1))
    assert len(example.read_text().splitlines()) - 1 == rows  # rows below the header
    nodes1 = int(re.search(r"Scheme 1 \(sequential\): (\d+) nodes", section).group(1))
    nodes2 = int(re.search(r"Scheme 2 \(parallel\): (\d+) nodes", section).group(1))
    printed = re.search(r"first command prints q0 = \(([-\d., ]+)\)°", section).group(1)
    given = re.search(r'--q0 "([-\d.,]+)"', section).group(1)
    assert given.split(",") == printed.split(", ")  # the second command starts from it

    first = run_cli("solve", "--robot", "pendulum", "--path-file", str(example), "--method",
                    "scheme1", "--json")
    assert first.returncode == 0, first.stderr
    d = json.loads(first.stdout)
    assert d["n_points"] == nodes1
    assert [f"{v:.2f}" for v in d["q0_deg"]] == printed.split(", ")
    assert "q0" in first.stderr  # found by Newton, and said so
    second = run_cli("solve", "--robot", "pendulum", "--path-file", str(example), "--method",
                     "scheme2", "--q0", given, "--json")
    assert second.returncode == 0, second.stderr
    assert json.loads(second.stdout)["n_points"] == nodes2


def test_solve_help_names_the_default_method_and_every_column_of_out(capsys):
    from rik.cli import main

    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: scheme2)" in text  # the method run without --method
    assert "x,y,z,qx,qy,qz,qw" in text.rsplit("--path-file FILE.csv", 1)[1]  # a pose file's header
    out = text.rsplit("--out FILE.csv", 1)[1]
    assert "phase" in out and "r11..r33" in out  # the columns --out writes besides q and k(q)
    for option in ("--method", "--variant"):  # every option says what it does
        assert not re.search(rf"{option} {{[a-z0-9,]+}} --", text)


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ELLIPSE = os.path.join(ROOT, "book", "data", "ellipse.csv")
POSITION = os.path.join(ROOT, "rik", "data", "panda_loop.csv")


@pytest.mark.parametrize("method", ["scheme2", "optimal"])
def test_a_failure_from_the_start_rik_found_names_that_start(run_cli, method):
    # its note is held back so that a failure is one line: the line then said "another start
    # may reach it" without saying which start failed
    res = run_cli("solve", "--robot", "pendulum", "--path-file", ELLIPSE, "--method", method,
                  "--set", "max_iter=2")
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.endswith("no convergence in 2 iterations; residual 1.18; from q0 = "
                               "(-27.71, 49.34, 63.49)°, the start rik found (give another "
                               "with --q0)\n")
    given = run_cli("solve", "--robot", "pendulum", "--path-file", ELLIPSE, "--method", method,
                    "--set", "max_iter=2", "--q0=-27.71,49.34,63.49")
    assert given.returncode == 2 and given.stderr.endswith("; residual 1.18\n"), given.stderr
    paper = run_cli("solve", "--robot", "pendulum", "--path", "1", "--method", method,
                    "--set", "max_iter=1")
    assert paper.returncode == 2 and "the start rik found" not in paper.stderr, paper.stderr


@pytest.mark.parametrize("out", ["ellipse.csv", "./ellipse.csv", "link.csv"])
def test_out_is_the_path_file(run_cli, tmp_path, out):
    shutil.copy(ELLIPSE, tmp_path / "ellipse.csv")
    os.symlink("ellipse.csv", tmp_path / "link.csv")
    before = (tmp_path / "ellipse.csv").read_bytes()
    res = run_cli("solve", "--robot", "pendulum", "--path-file", "ellipse.csv",
                  "--method", "pinv", "--out", out)
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and "is the --path-file it reads" in res.stderr
    assert (tmp_path / "ellipse.csv").read_bytes() == before


def test_out_is_the_urdf(run_cli, tmp_path):
    urdf = tmp_path / "arm.urdf"
    shutil.copy(os.path.join(ROOT, "tests", "data", "arm7.urdf"), urdf)
    before = urdf.read_bytes()
    res = run_cli("solve", "--urdf", "arm.urdf", "--tip", "tool", "--path-file", POSITION,
                  "--method", "pinv", "--out", "arm.urdf")
    assert res.returncode == 2, res.stderr
    assert "is the --urdf it reads" in res.stderr and urdf.read_bytes() == before


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")
@pytest.mark.parametrize("json", [[], ["--json"]])
def test_out_on_a_full_disk_is_one_line(run_cli, json):
    res = run_cli("solve", "--robot", "pendulum", "--path-file", ELLIPSE, "--method", "pinv",
                  "--out", "/dev/full", *json)
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.startswith("rik: error: --out /dev/full: cannot write the file")


SOLVE = ["solve", "--robot", "pendulum", "--path", "1", "--method", "pinv", "--json"]


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full here")
@pytest.mark.parametrize("args", [SOLVE, ["sweep", "placement", "--robot", "pendulum", "--grid",
                                          "2x1", "--levels", "2", "--scheduler", "inline"]])
def test_stdout_on_a_full_disk(args):
    with open("/dev/full", "w") as full:
        res = subprocess.run([sys.executable, "-m", "rik", *args], stdout=full,
                             stderr=subprocess.PIPE, text=True, timeout=300)
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr, res.stderr
    assert res.stderr.startswith("rik: error: cannot write the standard output (No space")


def test_stdout_closed():
    res = subprocess.run([sys.executable, "-m", "rik", *SOLVE], stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True, timeout=300,
                         preexec_fn=lambda: os.close(1))
    assert res.returncode == 2, res.stderr
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr, res.stderr
    assert "standard output is closed" in res.stderr


@pytest.mark.parametrize("repeat", ["0", "101"])
def test_bench_repeat_has_bounds(repeat, capsys):
    from rik.cli import main

    assert main(["bench", "--repeat", repeat]) == 2
    assert capsys.readouterr().err == f"rik: error: --repeat must lie in 1..100, got {repeat}\n"


def test_a_joint_angle_that_rounds_to_zero_prints_without_a_sign():
    from rik.cli.arguments import _format_q

    q = np.deg2rad([-0.001, 12.5, -3.0])
    assert _format_q(rik.PlanarPendulum(), q) == "0.00, 12.50, -3.00"


def test_the_wheel_holds_every_module_and_the_urdf_files(tmp_path):
    # pyproject.toml once listed its packages by hand and left rik.beyond.urdf out: the wheel,
    # built from a copy of the sources (nothing written into the checkout), has every .py file
    # under rik/ and the URDF files that rik.beyond.urdf reads
    import importlib.util
    import zipfile
    from pathlib import Path

    if importlib.util.find_spec("setuptools") is None:
        pytest.skip("needs setuptools to build the wheel")
    root = Path(__file__).resolve().parents[1]
    src = tmp_path / "src"
    shutil.copytree(root / "rik", src / "rik", ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(root / name, src / name)
    res = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                          "--no-build-isolation", "--no-index", "-q", str(src), "-w",
                          str(tmp_path / "wheel")], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    (wheel,) = (tmp_path / "wheel").glob("rik-*.whl")
    assert wheel.name.startswith(f"rik-{rik.__version__}-")
    held = set(zipfile.ZipFile(wheel).namelist())
    wanted = {p.relative_to(root).as_posix() for p in (root / "rik").rglob("*.py")
              if "__pycache__" not in p.parts}
    wanted |= {p.relative_to(root).as_posix() for p in (root / "rik" / "data").glob("*.urdf")}
    assert "rik/beyond/urdf/robot.py" in wanted and "rik/data/panda.urdf" in wanted
    assert sorted(wanted - held) == []


def test_set_changes_one_option_of_the_method_as_solve_s_keywords_do(run_cli):
    res = run_cli("solve", "--robot", "pendulum", "--path", "1", "--set", "levels=3",
                  "--set", "decrease=0.25", "--set", "start=q0", "--json")
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    st = rik.paper_setup("pendulum", 1)
    ours = st.solve("scheme2", levels=3, decrease=0.25, start="q0")
    assert d["n_points"] == 9 and d["options"]["newton"]["decrease"] == 0.25
    assert np.abs(np.array(d["q_deg"]) - ours.q_deg).max() < 1e-9


@pytest.mark.parametrize("path, tol", [("1", 1e-5), ("1", 1e-9), ("2", 1e-8)])
def test_a_tolerance_below_the_printed_q0_s_miss_moves_q0_onto_the_path_and_says_so(run_cli,
                                                                                     path, tol):
    res = run_cli("solve", "--robot", "pendulum", "--path", path, "--method", "pinv",
                  "--set", f"tol={tol:g}", "--json")
    assert res.returncode == 0, res.stderr
    assert res.stderr.startswith("rik: the paper's q0, printed rounded, misses x(0) by ")
    assert len(res.stderr.strip().splitlines()) == 1
    d = json.loads(res.stdout)
    assert d["options"]["newton"]["tol"] == tol and d["max_node_error"] < tol
    st = rik.paper_setup("pendulum", int(path))
    assert np.abs(np.array(d["q0_deg"]) - np.rad2deg(st.q0)).max() < 0.05  # moved, not replaced


def test_a_tolerance_below_the_found_start_s_moves_it_onto_the_path_too(run_cli, tmp_path):
    (tmp_path / "p.csv").write_text(GOOD)
    res = run_cli("solve", "--robot", "pendulum", "--path-file", "p.csv", "--method", "pinv",
                  "--set", "tol=1e-12", "--json")  # the found start: on x(0) to ~4e-10
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    assert d["max_node_error"] < 1e-12 and "found on x(0) by Newton" in res.stderr


@pytest.mark.parametrize("args, message", [
    (["--set", "grid=20"], "method 'scheme2' does not read option 'grid'"),
    (["--set", "levels"], "--set levels: give NAME=VALUE"),
    (["--set", "=3"], "--set =3: give NAME=VALUE"),
    (["--set", "levels=3", "--set", "levels=4"], "--set levels is given twice"),
    (["--set", "levels=[3]"], "scheme2: levels must be a number, got [3]"),
    (["--set", "levels={}"], "a value is a number, true, false, text or a list of numbers"),
    (["--set", "winding=[1,true,0]"], "a value is a number, true, false, text or a list"),
    (["--set", "winding=[1,0]"], "winding [1, 0] gives 2 turns; the pendulum has 3 joints"),
    (["--set", "levels=four"], "levels must be a number, got 'four'"),
    (["--set", "newton.tol=1e-4"], "name a Newton setting directly, e.g. --set tol=1e-4"),
    (["--set", "newton.foo=1"], "--set newton.foo=1: 'foo' is not a Newton setting; they are"),
    (["--set", "optimise=False", "--method", "pinv"], "'pinv' does not read option 'optimise'"),
    (["--method", "rmp", "--gain", "2", "--set", "gain=3"], "--gain or --set gain=..., not both"),
    (["--set", "levels=3", "--method", "pinv"], "method 'pinv' does not read option 'levels'"),
    (["--set", "terms=1"], "--set terms: the terms of f are Python objects"),
    (["--set", "terms=1", "--method", "pinv"], "method 'pinv' does not read option 'terms'"),
])
def test_set_is_refused_by_name_where_wrong(args, message, capsys):
    from rik import cli

    assert cli.main(["solve", "--robot", "pendulum", "--path", "1", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_set_reads_python_s_true_and_false_as_json_s(run_cli):
    res = run_cli("solve", "--robot", "pendulum", "--path", "1", "--set", "levels=3",
                  "--set", "optimise=False", "--set", "start=q0", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["options"]["optimise"] is False


def test_set_names_a_winding_class_by_its_turns(run_cli):
    res = run_cli("solve", "--robot", "pendulum", "--path", "1", "--set", "levels=3",
                  "--set", "winding=[0,0,0]", "--json")
    assert res.returncode == 0, res.stderr
    d = json.loads(res.stdout)
    assert d["options"]["winding"] == [0, 0, 0] and d["winding"] == [0, 0, 0]
    # a turn of joint 1 on a path that does not go round the base: that class is run, and
    # its loop, forced a turn on, leaves the path
    res = run_cli("solve", "--robot", "pendulum", "--path", "1", "--set", "levels=3",
                  "--set", "winding=[1,0,0]")
    assert res.returncode == 2 and "no valid loop" in res.stderr


def test_a_tolerance_no_newton_run_can_meet_is_named_as_the_cause(capsys):
    from rik import cli

    assert cli.main(["solve", "--robot", "puma", "--path", "1", "--method", "pinv",
                     "--set", "tol=1e-300"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("--set tol=1e-300: Newton cannot move the paper's q0 onto x(0) "
                              "within that tolerance: it stops ") in err[0]
    assert err[0].endswith("away; give a larger tol")


def test_drift_set_runs_every_method_with_the_option_solve_runs_with(capsys):
    from rik import cli

    def lengths(command, *sets):
        assert cli.main([command, "--robot", "pendulum", "--path", "2", *sets, "--json"]) == 0
        out = json.loads(capsys.readouterr().out)
        return out["length_deg"] if command == "solve" else [r["length_deg"] for r in out]

    drift = ["--methods", "scheme1,scheme2", "--cycles", "1"]
    default = lengths("drift", *drift)
    changed = lengths("drift", *drift, "--set", "tol=1e-6", "--set", "decrease=0.25")
    solved = [lengths("solve", "--method", m, "--set", "tol=1e-6", "--set", "decrease=0.25")
              for m in ("scheme1", "scheme2")]
    assert changed == solved and changed != default


@pytest.mark.parametrize("command, args, name", [
    ("solve", ["--robot", "pendulum", "--out", "a.csv", "--out", "b.csv"], "--out"),
    ("solve", ["--robot", "pendulum", "--q0", "-20,30,40", "--q0=1,2,3"], "--q0"),
    ("solve", ["--robot", "pendulum", "--method", "pinv", "--method=scheme1"], "--method"),
    ("solve", ["--robot", "pendulum", "--robot", "puma"], "--robot"),
    ("drift", ["--robot", "pendulum", "--cycles", "2", "--cycles", "3"], "--cycles"),
    ("sweep", ["placement", "--robot", "pendulum", "--grid", "2x2", "--grid", "3x3"], "--grid"),
])
def test_an_option_given_twice_is_refused_not_overridden(command, args, name, tmp_path,
                                                         monkeypatch, capsys):
    from rik.cli import main

    monkeypatch.chdir(tmp_path)
    assert main([command, *args]) == 2
    assert capsys.readouterr().err.strip() == f"rik: error: {name} is given twice; give it once"
    assert not list(tmp_path.iterdir())  # nothing was computed or written


def test_a_posture_cost_of_zero_is_pink_without_a_posture_task():
    from rik.cli.drift import _posture_costs

    assert _posture_costs("0,1e-2") == [0.0, 0.01]
    assert _posture_costs(None) == [0.0]


def test_runs_that_all_fail_differently_at_once_each_keep_their_line(monkeypatch, capsys):
    import rik.beyond.drift as drift
    from rik import cli

    def fails(robot, path, q0, method, *args, **kwargs):
        raise rik.LoopError(f"made up for {method}")

    monkeypatch.setattr(drift, "repeat_path", fails)
    code = cli.main(["drift", "--robot", "pendulum", "--methods", "pinv,rmp", "--cycles", "1"])
    err = capsys.readouterr().err
    assert code == 2
    assert [ln for ln in err.splitlines() if ln.startswith("rik: error:")] == [
        "rik: error: pinv: made up for pinv (no cycle of it finished)",
        "rik: error: rmp: made up for rmp (no cycle of it finished)"]


def test_a_posture_cost_without_pink_is_refused(capsys):
    from rik import cli

    code = cli.main(["drift", "--robot", "pendulum", "--methods", "pinv", "--posture-cost", "0.01"])
    assert code == 2
    assert "--posture-cost is an option of the method pink" in capsys.readouterr().err


def test_a_q0_the_user_gave_is_not_moved_onto_x0_for_a_tighter_tol(capsys):
    from rik import cli

    st = rik.paper_setup("pendulum", 1)
    q0 = ",".join(f"{v:.2f}" for v in np.rad2deg(st.q0))  # as printed: off x(0) by ~1e-4
    miss = np.linalg.norm(st.robot.fk(np.deg2rad([float(v) for v in q0.split(",")])) - st.path(0))
    assert 1e-7 < miss < 1e-3
    code = cli.main(["solve", "--robot", "pendulum", "--path", "1", "--method", "pinv",
                     "--q0", q0, "--set", "tol=1e-7", "--json"])
    assert code == 2
    assert "q0 is not on the start of the path" in capsys.readouterr().err


def test_a_gain_of_zero_is_a_gain():
    from rik.cli.parser import build_parser

    args = build_parser().parse_args(["solve", "--robot", "pendulum", "--method", "rmp",
                                      "--gain", "0"])
    assert args.gain == 0.0


def test_drift_takes_as_many_cycles_as_it_allows():
    from rik.beyond.drift import MAX_CYCLES
    from rik.cli.arguments import UsageError
    from rik.cli.parser import _check_args, build_parser

    parser = build_parser()
    args = parser.parse_args(["drift", "--robot", "pendulum", "--cycles", str(MAX_CYCLES)])
    _check_args(args)
    assert args.cycles == MAX_CYCLES
    with pytest.raises(UsageError, match=f"--cycles must lie in 1..{MAX_CYCLES}"):
        _check_args(parser.parse_args(["drift", "--robot", "pendulum", "--cycles",
                                       str(MAX_CYCLES + 1)]))


def test_workers_up_to_the_cap_per_core_are_taken_on_the_command_line(monkeypatch):
    from rik.beyond.sweep import WORKERS_PER_CORE
    from rik.cli.arguments import UsageError, _check_local_workers

    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    _check_local_workers(2 * WORKERS_PER_CORE)
    with pytest.raises(UsageError, match="a local cluster starts at most"):
        _check_local_workers(2 * WORKERS_PER_CORE + 1)


def test_one_fifo_named_twice_is_not_one_regular_file(tmp_path):
    from rik.cli.arguments import _same_regular_file

    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    assert not _same_regular_file(fifo, fifo)
    assert not _same_regular_file(os.devnull, os.devnull)
    (tmp_path / "f.csv").write_text("x,y\n")
    assert _same_regular_file(tmp_path / "f.csv", tmp_path / "." / "f.csv")


def test_version_and_the_installed_script_name_themselves(run_cli, tmp_path):
    # pip installs a `rik` script, whose usage said "python -m rik"; there was no --version,
    # and a loop's JSON did not say which rik computed it
    import subprocess

    res = run_cli("--version")
    assert (res.returncode, res.stdout) == (0, f"rik {rik.__version__}\n")
    record = run_cli("solve", "--robot", "pendulum", "--path", "1", "--method", "pinv", "--json")
    assert json.loads(record.stdout)["rik_version"] == rik.__version__  # the rik that wrote it
    script = os.path.join(os.path.dirname(sys.executable), "rik")
    if not os.path.exists(script):
        pytest.skip("no rik script beside this interpreter (rik not installed by pip)")
    done = subprocess.run([script, "--help"], capture_output=True, text=True, cwd=tmp_path,
                          timeout=120)
    assert done.returncode == 0 and done.stdout.startswith("usage: rik [-h] [--version] ")
    assert run_cli("--help").stdout.startswith("usage: python -m rik [-h] [--version] ")


def test_drift_failing_from_the_start_rik_found_names_that_start(run_cli):
    res = run_cli("drift", "--robot", "pendulum", "--path-file", ELLIPSE, "--methods",
                  "scheme2", "--set", "max_iter=2")
    assert res.returncode == 2 and res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.endswith("; residual 1.18; from q0 = (-27.71, 49.34, 63.49)°, the start "
                               "rik found (give another with --q0)\n")


def test_the_turn_hint_names_no_class_where_one_turn_alone_cannot_help():
    from types import SimpleNamespace

    from rik.cli.solve import _turn_hint

    loop = SimpleNamespace(options={"winding": "best"}, winding=(0, 0, 0))
    arm = dict(winding_axis=None, n_joints=3, winding_joint=1, joint_names=("x", "pan", "w"),
               revolute=(False, True, True), task="position")
    assert "--set winding=[0,1,0]" in _turn_hint(SimpleNamespace(**arm), loop)
    # a pose loop that turns the pan joint must turn the tool back too; an arm of slides has
    # no joint to turn (its winding_joint is a slide); a loop that turns already
    assert _turn_hint(SimpleNamespace(**{**arm, "task": "pose"}), loop) == ""
    assert _turn_hint(SimpleNamespace(**{**arm, "revolute": (False,) * 3}), loop) == ""
    assert _turn_hint(SimpleNamespace(**arm), SimpleNamespace(**{**vars(loop),
                                                                "winding": (0, 1, 0)})) == ""
    assert _turn_hint(SimpleNamespace(**arm), SimpleNamespace(options={}, winding=())) == ""
