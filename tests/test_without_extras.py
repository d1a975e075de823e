"""rik installed without its extras (``pip install .``): what needs Dask, CasADi or Pinocchio
says so in one line, naming the extra, and the rest runs (a review of installs outside the
checkout). The packages are hidden from a subprocess (``sys.modules[name] = None`` makes
their import fail), so these tests run in the full environment too."""
import os
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run_without(modules, args, cwd):
    hide = "; ".join(f"sys.modules[{m!r}] = None" for m in modules)
    code = f"import sys; {hide}; from rik.cli import main; sys.exit(main({list(args)!r}))"
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=cwd, timeout=600)


NO_DASK = ("dask", "dask.distributed", "distributed")


def _python(code):
    """The script ``code`` run by this interpreter in a process of its own."""
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)


@pytest.mark.parametrize("args", [
    ["sweep", "placement", "--robot", "pendulum", "--path", "1", "--grid", "2x2"],
    ["sweep", "placement", "--robot", "pendulum", "--path", "1", "--grid", "2x2",
     "--scheduler", "tcp://127.0.0.1:1"],
    ["sweep", "start", "--robot", "pendulum", "--path", "1", "--grid", "3"],
])
def test_a_sweep_without_dask_is_one_line_naming_the_extra_and_inline(tmp_path, args):
    # the runner imported dask.distributed before its own check: a ModuleNotFoundError traceback
    done = _run_without(NO_DASK, args + ["--out", "map.csv"], tmp_path)
    assert done.returncode == 2, done.stderr
    assert done.stderr == ("rik: error: sweeps on Dask need dask and distributed (pip install "
                           "'rik[sweep]'); or use --scheduler inline, which runs the cells "
                           "here, one by one\n")
    assert not (tmp_path / "map.csv").exists() or (tmp_path / "map.csv").stat().st_size == 0


def test_a_sweep_inline_needs_no_dask(tmp_path):
    done = _run_without(NO_DASK, ["sweep", "placement", "--robot", "pendulum", "--path", "1",
                                  "--grid", "2x2", "--scheduler", "inline", "--out", "map.csv"],
                        tmp_path)
    assert done.returncode == 0, done.stderr
    assert len((tmp_path / "map.csv").read_text().splitlines()) == 5  # a header, 4 cells


def test_the_sweep_bench_without_dask_says_what_it_needs(tmp_path):
    done = _run_without(NO_DASK, ["bench", "--sweep"], tmp_path)
    assert (done.returncode, done.stderr) == (
        2, "rik: error: the sweep bench times the sweep runner on Dask, which is not installed "
           "(pip install 'rik[sweep]')\n")


def test_in_python_a_sweep_without_dask_is_a_sweep_error():
    code = ("import sys; sys.modules['dask'] = sys.modules['dask.distributed'] = None\n"
            "from dataclasses import dataclass\n"
            "from rik.beyond.sweep import SweepError, run_sweep\n"
            "@dataclass\n"
            "class Cell:\n"
            "    x: int\n"
            "try:\n"
            "    run_sweep(lambda c: {'y': c.x}, [Cell(1), Cell(2)], ('y',))\n"
            "except SweepError as exc:\n"
            "    print(exc)\n")
    done = _python(code)
    assert done.stdout == ("sweeps on Dask need dask and distributed (pip install 'rik[sweep]'); "
                           "or use scheduler='inline', which runs the cells here, one by one\n")


def test_the_bench_names_the_parts_it_left_out(monkeypatch, capsys):
    # without CasADi the IPOPT rows, without Pinocchio the Panda's, were left out unsaid
    from importlib import util

    from rik import bench
    from rik.cli import bench as cli_bench

    monkeypatch.setattr(bench, "run_bench", lambda repeat, progress: [])
    monkeypatch.setattr(bench, "format_table", lambda records: "table")
    monkeypatch.setattr(util, "find_spec", lambda name: None)
    monkeypatch.setattr(cli_bench, "find_spec", lambda name: None)

    class Args:
        sweep = scaling = json = False
        workers = repeat = None

    cli_bench.cmd_bench(Args())
    out, err = capsys.readouterr()
    assert out == "table\n"
    assert err == ("rik: note: IPOPT (the optimal loop's comparison) not timed: casadi is not "
                   "installed (pip install 'rik[check]')\n"
                   "rik: note: the Panda from its URDF file not timed: pinocchio is not "
                   "installed (pip install 'rik[urdf]')\n")


def test_the_panda_s_paths_ship_in_the_package():
    # they were in book/data, outside the wheel: `--robot panda` had no path once installed
    from importlib import resources

    from rik.beyond.urdf import data_file

    for name in ("panda_loop.csv", "panda_loop_pose.csv"):
        assert resources.files("rik").joinpath("data", name).is_file()
        assert data_file(name) == os.path.join(ROOT, "rik", "data", name)
    with open(os.path.join(ROOT, "pyproject.toml")) as fh:
        assert 'rik = ["data/*.urdf", "data/*.csv"]' in fh.read()


def test_ipopt_without_casadi_names_the_extra():
    code = ("import sys; sys.modules['casadi'] = None\n"
            "import rik\n"
            "from rik.beyond.ipopt import ipopt_loop\n"
            "st = rik.paper_setup('pendulum', 1)\n"
            "try:\n"
            "    ipopt_loop(st.robot, st.path, st.q0, st.solve('scheme2'))\n"
            "except ModuleNotFoundError as exc:\n"
            "    print(exc, exc.name)\n")
    done = _python(code)
    assert done.stdout == "the IPOPT comparison needs CasADi: pip install 'rik[check]' casadi\n"


def test_the_panda_s_bench_without_pinocchio_is_left_out_not_an_error():
    # with the paths shipped in the package, panda() was reached, and its UrdfError ended the
    # whole bench after minutes
    code = ("import sys; sys.modules['pinocchio'] = None\n"
            "from rik.beyond.arm_bench import panda_records\n"
            "print(panda_records(repeat=1))\n")
    done = _python(code)
    assert (done.stdout, done.stderr) == ("[]\n", "")
