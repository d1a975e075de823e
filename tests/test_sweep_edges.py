"""The sweep runner at its edges: which cells it runs, reuses and reports lost, how its result
file reads rows written by hand or by other programs, the local cluster's caps and Ctrl-C, and
the sweep command's own checks. Most run inline or with the cluster stood in for."""
import csv
import os
import warnings
from dataclasses import dataclass

import pytest

from test_sweep import Cell, Named, named_task, rows_of

import rik
from rik.beyond.sweep import SweepError, SweepWarning, run_sweep, runner


def product(cell):
    return {"product": cell.a * cell.b}


GRID = [Cell(a, b) for a in range(3) for b in (0.5, 2.0)]


class _NoCluster(Exception):
    """Raised by a stand-in for local_cluster: no Dask cluster starts in these tests."""


def test_the_lost_cells_error_names_the_first_lost_cell_in_grid_order(monkeypatch):
    # the cluster reports its lost cells in the order it lost them, not in grid order
    def lose(task, cells, todo, columns, record, *rest):
        for k in todo:
            if k not in (1, 4):
                record(k, runner.row_texts(runner.run_cell(task, cells[k]), columns))
        return [(4, "'killed'"), (1, "'dropped'")]

    monkeypatch.setattr(runner, "_run_on_dask", lose)
    with pytest.raises(SweepError) as exc:
        run_sweep(product, GRID, ("product",))
    text = str(exc.value)
    assert text.startswith("2 of 6 cells could not run on the cluster (first: {'a': 0, 'b': 2.0}: "
                           "'dropped'); the others are lost")


def test_a_cancelled_task_is_lost_for_a_reason_in_words():
    from types import SimpleNamespace

    from distributed.client import FutureCancelledError

    gone, up = SimpleNamespace(status="closed"), SimpleNamespace(status="running")
    cancelled = FutureCancelledError("rik-x", "scheduler-connection-lost")
    assert runner._why_lost(cancelled, gone) == "cancelled: the connection to the scheduler was lost"
    assert runner._why_lost(cancelled, up) == ("cancelled by the cluster "
                                               "(scheduler-connection-lost)")
    assert runner._why_lost(MemoryError("full"), up) == "MemoryError('full')"


def test_a_scheduler_that_does_not_answer_is_said_once_and_waited_for(monkeypatch):
    from types import SimpleNamespace

    from rik.beyond.sweep import SweepWarning

    asked = []

    def sync(func, *args, callback_timeout=None, **kwargs):
        asked.append(callback_timeout)
        if len(asked) <= 2:
            raise TimeoutError(f"timed out after {callback_timeout} s.")
        return {"workers": {"w": {"status": "running"}}, "total_threads": 1}

    client = SimpleNamespace(sync=sync, scheduler=SimpleNamespace(
        address="tcp://10.0.0.5:8786", identity=None))
    said = set()
    with pytest.warns(SweepWarning) as seen:
        assert runner._identity(client, 0, said) is None
        runner._warn_if_stuck(client, said)  # silent again: nothing more is said
        assert runner._identity(client, 0, said)["total_threads"] == 1  # it answers again
    assert asked == [runner.ANSWER_SECONDS] * 3
    assert [str(w.message) for w in seen] == [
        "the scheduler at tcp://10.0.0.5:8786 has not answered for 5 s (stopped, or too busy "
        "to answer): the sweep waits for it (Ctrl-C stops it; a rerun computes only the "
        "missing cells)"]
    assert seen[0].filename == __file__  # said at the caller's line, not inside rik


def test_a_finished_sweep_reads_its_file_back_without_checking_it_can_be_written(
        tmp_path, monkeypatch):
    # a complete result file on a read-only share (or one chmod'ed 444) still reads back
    out = tmp_path / "s.csv"
    first = run_sweep(product, GRID, ("product",), out=out, scheduler="inline")

    def refuse(self):
        raise SweepError(f"cannot write the result file {self.path}: Read-only file system")

    monkeypatch.setattr("rik.beyond.sweep.result_file._ResultFile.check_writable", refuse)
    again = run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 6}
    assert list(again["product"]) == list(first["product"])
    with pytest.raises(SweepError, match="Read-only file system"):  # a cell to compute: refused
        run_sweep(product, GRID + [Cell(9, 1.0)], ("product",), out=out, scheduler="inline")


def test_an_input_that_is_a_number_in_some_cells_only_is_compared_as_text(tmp_path):
    # name is 1 in one cell and the text '1.0' in another: two cells, not one
    out = tmp_path / "s.csv"
    grid = [Named(1, 1.0), Named("1.0", 1.0), Named("x", 2.0)]
    df = run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")
    assert df.attrs == {"computed": 3, "reused": 0} and list(df["product"]) == [2.0, 2.0, 4.0]
    assert [r[0] for r in rows_of(out)[1:]] == ["1", "1.0", "x"]
    again = run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 3}


def test_a_local_cluster_too_large_for_the_cores_is_refused_however_few_the_cells(
        tmp_path, monkeypatch):
    # the cap on a local cluster's processes is checked as given, before the file is touched;
    # not only after the count is cut down to the cells left to compute
    def no_cluster(workers=None, **kw):
        raise _NoCluster(workers)

    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    monkeypatch.setattr(runner, "local_cluster", no_cluster)
    out = tmp_path / "s.csv"
    with pytest.raises(ValueError, match="9 worker processes on 2 cores"):
        run_sweep(product, GRID[:2], ("product",), out=out, workers=9)
    assert not out.exists()


def test_a_local_cluster_starts_no_more_workers_than_cells_left(tmp_path, monkeypatch):
    started = []

    def no_cluster(workers=None, **kw):
        started.append(workers)
        raise _NoCluster(workers)

    monkeypatch.setattr(runner, "local_cluster", no_cluster)
    out = tmp_path / "s.csv"
    run_sweep(product, GRID[:5], ("product",), out=out, scheduler="inline")
    with pytest.raises(_NoCluster):
        run_sweep(product, GRID, ("product",), out=out, workers=4)
    with pytest.raises(_NoCluster):
        run_sweep(product, GRID[:2], ("product",), workers=4)
    assert started == [1, 2]


def test_the_cells_not_handed_out_include_those_waiting_for_a_retry():
    from rik.beyond.sweep.runner import _Groups

    groups = _Groups(range(10))
    groups.next(1)  # [0]
    groups.finished([0.001])
    group = groups.next(1)  # a group of several cells, which the cluster then fails
    assert len(group) > 1
    groups.retry(group)
    retried = groups.next(1)  # the first of them goes out alone; the scheduler then goes away
    assert retried == group[:1]
    rest = groups.rest()
    assert rest == group[1:] + list(range(group[-1] + 1, 10))
    assert groups.next(1) == [] and groups.rest() == []


def test_a_group_is_bounded_by_the_largest_group_back_not_the_last():
    from rik.beyond.sweep.runner import RAMP, _Groups

    groups = _Groups(range(1000))
    one, two = groups.next(1), groups.next(1)  # nothing measured yet: one cell each
    assert one == [0] and two == [1]
    groups.finished([0.001])
    four = groups.next(1)
    assert len(four) == RAMP
    groups.finished([0.001] * RAMP)  # the group of four is back
    groups.finished([0.001])  # then the second single cell, which took longer to come back
    assert len(groups.next(1)) == RAMP * RAMP


def _interrupting(cell):
    raise KeyboardInterrupt


def test_a_keyboard_interrupt_in_a_cell_on_a_worker_fails_that_cell():
    try:
        version, rows = runner.run_group(_interrupting, GRID[:2], ["product", "status", "reason"])
    except KeyboardInterrupt:  # caught here: let through, it would stop the test session
        pytest.fail("run_group let a cell's KeyboardInterrupt through (it kills the worker)")
    assert [texts for texts, _ in rows] == [["", "failed", "KeyboardInterrupt: "]] * 2
    assert version == rik.__version__  # the rik that computed them, for the client to compare


def test_the_first_of_two_rows_of_one_cell_is_the_one_read_back(tmp_path):
    # pins the current choice: a cell written twice (files joined by hand) keeps its first row
    out = tmp_path / "s.csv"
    run_sweep(product, GRID[:2], ("product",), out=out, scheduler="inline")
    with open(out, "a", newline="") as fh:
        fh.write(f"0,0.5,{rik.__version__},7.0,ok,\n")
    df = run_sweep(product, GRID[:2], ("product",), out=out, scheduler="inline")
    assert df.attrs["reused"] == 2 and list(df["product"]) == [0.0, 0.0]


def _two_line_failure(cell):
    raise ValueError("first line\nsecond line")


def test_a_reason_with_a_line_break_is_one_line_of_the_file(tmp_path):
    out = tmp_path / "s.csv"
    df = run_sweep(_two_line_failure, GRID[:2], ("product",), out=out, scheduler="inline")
    assert list(df["reason"]) == ["ValueError: first line second line"] * 2
    assert out.read_text().count("\n") == 3  # the header and one line per cell


def test_a_number_with_an_underscore_is_not_the_number_of_a_cell(tmp_path):
    # '1_0' is 10 to Python's int and float, but no number a file of rik's (or a spreadsheet)
    # holds: the row is not taken as the cell a = 10's
    out = tmp_path / "s.csv"
    grid = [Cell(10, 0.5)]
    run_sweep(product, grid, ("product",), out=out, scheduler="inline")
    rows = rows_of(out)
    rows[1][0] = "1_0"
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    assert run_sweep(product, grid, ("product",), out=out, scheduler="inline").attrs == {
        "computed": 1, "reused": 0}


def test_an_output_written_nan_by_another_program_reads_back_as_nan(tmp_path):
    # 'nan' is refused in a number input only: there it would match no cell
    import math

    out = tmp_path / "s.csv"
    run_sweep(product, GRID[2:4], ("product",), out=out, scheduler="inline")
    rows = rows_of(out)
    rows[1][3] = "nan"  # the product (after a, b and rik_version)
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    df = run_sweep(product, GRID[2:4], ("product",), out=out, scheduler="inline")
    assert df.attrs["reused"] == 2 and math.isnan(df["product"][0]) and df["product"][1] == 2.0


@dataclass(frozen=True)
class Flagged:
    flag: bool
    b: float


def test_a_yes_no_input_written_with_spaces_around_still_matches(tmp_path):
    out = tmp_path / "s.csv"
    grid = [Flagged(True, 1.0), Flagged(False, 2.0)]
    run_sweep(lambda c: {"y": c.b}, grid, ("y",), out=out, scheduler="inline")
    rows = rows_of(out)
    rows[1][0], rows[2][0] = " TRUE", "false "
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    again = run_sweep(lambda c: {"y": c.b}, grid, ("y",), out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 2} and list(again["y"]) == [1.0, 2.0]


@pytest.mark.parametrize("workers", [0, -1])
def test_workers_below_one_are_refused_whatever_the_scheduler(workers):
    with pytest.raises(ValueError, match="workers must be a whole number of processes, at least 1"):
        run_sweep(product, GRID, ("product",), scheduler="inline", workers=workers)


def test_a_local_cluster_may_start_up_to_the_cap_of_processes_per_core(monkeypatch):
    from rik.beyond.sweep import WORKERS_PER_CORE, check_local_workers

    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    check_local_workers(2 * WORKERS_PER_CORE)  # at the cap: allowed
    with pytest.raises(ValueError, match="a local cluster starts at most"):
        check_local_workers(2 * WORKERS_PER_CORE + 1)


class _FakeComm:
    def __init__(self, reply):
        self.reply = reply

    async def write(self, msg):
        pass

    async def read(self):
        return self.reply

    def abort(self):
        pass


@pytest.mark.parametrize("reply", [{"address": "tcp://127.0.0.1:1"}, {"workers": {}},
                                   {"type": "Worker", "id": "w"}])
def test_a_reply_without_the_scheduler_s_workers_and_address_is_not_a_scheduler(
        monkeypatch, reply):
    import distributed.comm

    from rik.beyond.sweep.cluster import _ask_scheduler

    async def fake_connect(address, timeout=None, **kw):
        return _FakeComm(reply)

    monkeypatch.setattr(distributed.comm, "connect", fake_connect)
    with pytest.raises(SweepError, match="answers, but not as a Dask scheduler .*another reply"):
        _ask_scheduler("tcp://127.0.0.1:1", 1.0)


def test_a_second_ctrl_c_while_a_local_cluster_starts_interrupts_it_at_once():
    import signal
    import threading
    import time

    from rik.beyond.sweep.cluster import _ctrl_c_held

    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        pytest.skip("needs Python's own Ctrl-C handler in the main thread")

    def ctrl_c():
        os.kill(os.getpid(), signal.SIGINT)
        for _ in range(100):  # the handler runs between two bytecodes of the main thread
            time.sleep(0.001)

    with pytest.raises(KeyboardInterrupt):
        with _ctrl_c_held() as held:
            ctrl_c()
            assert held == [signal.SIGINT]  # the first is held
            ctrl_c()  # the second is not
            pytest.fail("the second Ctrl-C was held too")
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def _sweep_args(**given):
    import argparse

    args = dict(kind="placement", robot="pendulum", path=None, grid=None, levels=None,
                out=None, scheduler=None, workers=None)
    return argparse.Namespace(**{**args, **given})


def test_a_grid_of_exactly_the_largest_number_of_cells_is_taken():
    from rik.cli.arguments import UsageError
    from rik.cli.sweep import MAX_SWEEP_CELLS, _check_sweep_args

    side = int(MAX_SWEEP_CELLS ** 0.5)
    assert side * side == MAX_SWEEP_CELLS
    args = _sweep_args(grid=f"{side}x{side}")
    _check_sweep_args(args)
    assert args.grid == (side, side) and args.levels == 6
    with pytest.raises(UsageError, match="split the grid"):
        _check_sweep_args(_sweep_args(grid=f"{side + 1}x{side}"))


def test_sweep_readings_runs_the_set_ups_of_the_robot_and_the_path_asked_for(monkeypatch):
    from rik import paper
    from rik.cli.sweep import _run_readings

    asked = []
    monkeypatch.setattr("rik.report.readings.reading_effects",
                        lambda keys, **run: asked.append(keys) or "table")
    for robot, path in [("pendulum", 1), ("puma", None), (None, 2), (None, None)]:
        assert _run_readings(_sweep_args(kind="readings", robot=robot, path=path), {}) == "table"
        assert asked.pop() == [k for k in paper.SETUP_KEYS
                               if robot in (None, k[0]) and path in (None, k[1])]
    assert len(paper.SETUP_KEYS) > 2


def test_a_sweep_warning_takes_the_progress_line_off_first(capsys):
    import warnings

    from rik.beyond.sweep import SweepWarning
    from rik.cli.sweep import _sweep_warnings_on_one_line

    calls = []

    class Line:
        def clear(self):
            calls.append("clear")

    with _sweep_warnings_on_one_line(Line()):
        warnings.warn("the cluster has no workers yet", SweepWarning, stacklevel=1)
    assert calls == ["clear"]
    assert capsys.readouterr().err == "rik: warning: the cluster has no workers yet\n"


def test_the_cli_summary_names_the_shortest_loop_of_the_map(tmp_path, capsys):
    import pandas as pd

    from rik import cli

    out = tmp_path / "map.csv"
    assert cli.main(["sweep", "placement", "--robot", "pendulum", "--grid", "3x1", "--levels",
                     "3", "--scheduler", "inline", "--out", str(out)]) == 0
    df = pd.read_csv(out)
    ok = df[df["status"] == "ok"]
    assert ok["length_deg"].nunique() > 1  # else any cell would be the shortest
    best = ok.loc[ok["length_deg"].idxmin()]
    lines = capsys.readouterr().out.splitlines()
    line = next(s for s in lines if "shortest" in s)
    assert line.split("shortest [deg]  ")[1] == (f"{best['length_deg']:.2f} at x = {best['x']:.3g}, "
                                                 f"y = {best['y']:.3g}")
    # the worst of the loops' d of eq. (12), which a coarse grid makes large
    assert ok["max_mid_error"].nunique() > 1
    line = next(s for s in lines if "largest d" in s)
    assert line == f"largest d, eq. (12)  {ok['max_mid_error'].max():.3g}"


def test_sweep_start_takes_as_many_starts_as_the_curve_has_points(monkeypatch):
    from rik.beyond.start import self_motion_curve
    from rik.cli.arguments import UsageError
    from rik.cli.sweep import _run_start
    from rik.core.setups import paper_setup

    st = paper_setup("pendulum", 1)
    n = len(self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=2.0))
    scanned = []
    monkeypatch.setattr("rik.beyond.start.start_scan",
                        lambda robot, path, starts, levels, **run: scanned.append(len(starts)))
    _run_start(_sweep_args(kind="start", grid=(n,), levels=5), {})
    assert scanned == [n]
    with pytest.raises(UsageError, match=f"has {n} points; ask for at most that many"):
        _run_start(_sweep_args(kind="start", grid=(n + 1,), levels=5), {})


@pytest.mark.parametrize("column, text", [(1, "1_0.0"), (3, "2_0.0")])  # b; the product
def test_a_number_with_an_underscore_in_a_row_of_the_sweep_is_damage(tmp_path, column, text):
    # in a number input of one of this sweep's rows (matched by its text input) or in a number
    # output, '1_0.0' is text, as 'zz' is: the file is damaged, the row not silently kept
    out = tmp_path / "s.csv"
    grid = [Named("left", 10.0), Named("right", 2.0)]
    run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")
    rows = rows_of(out)
    rows[1][column] = text
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    name = {1: "b", 3: "product"}[column]
    with pytest.raises(SweepError, match=f"line 2 has {name} = '{text}', not a number; the file is "
                                         "damaged"):
        run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")


def test_a_cut_off_last_row_is_dropped_in_place_not_by_writing_the_file_again(
        tmp_path, monkeypatch):
    # a file written anew is empty for a moment: a kill then would lose every row before
    import pathlib

    out = tmp_path / "s.csv"
    run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    whole = out.read_bytes()
    out.write_bytes(whole[:-3])

    def rewrite(self, data):
        raise AssertionError(f"{self} written anew")

    monkeypatch.setattr(pathlib.Path, "write_bytes", rewrite)
    df = run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert df.attrs == {"computed": 1, "reused": 5} and out.read_bytes() == whole
    with open(out, "wb") as fh:  # the header cut off: dropped whole, in place too
        fh.write(whole[:5])
    df = run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert df.attrs == {"computed": 6, "reused": 0} and out.read_bytes() == whole


@pytest.mark.parametrize("keep", [2, -3])  # the header cut off, the last row cut off
def test_a_cut_off_row_that_cannot_be_dropped_is_a_one_line_error(tmp_path, monkeypatch, keep):
    out = tmp_path / "s.csv"
    run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    cut = out.read_bytes()[:keep]
    out.write_bytes(cut)

    def refuse(path, size):
        raise PermissionError(13, "Permission denied", str(path))

    monkeypatch.setattr(os, "truncate", refuse)  # a file that may only be read
    with pytest.raises(SweepError, match=r"^cannot drop the row cut off at the end of .*s\.csv: "
                                         r"Permission denied$"):
        run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert out.read_bytes() == cut


def test_a_result_file_is_utf_8_whatever_the_locale(tmp_path):
    import subprocess
    import sys

    # a reason with °, Δ and − (as rik's own reasons have), written where the locale is ASCII
    script = ("from dataclasses import dataclass\n"
              "from rik.beyond.sweep import run_sweep\n"
              "@dataclass\n"
              "class Cell:\n"
              "    k: int\n"
              "def fail(cell):\n"
              "    raise ValueError('off by 2\\u00b0 (\\u0394 \\u22121)')\n"
              "for _ in range(2):\n"
              "    df = run_sweep(fail, [Cell(1), Cell(2)], ('length',), out='s.csv', scheduler='inline')\n"
              "print(df.attrs['reused'], df['reason'][0].encode('ascii', 'replace').decode())\n")
    env = dict(os.environ, LC_ALL="C", LANG="C", PYTHONCOERCECLOCALE="0", PYTHONUTF8="0",
               PYTHONIOENCODING="utf-8")
    res = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, text=True,
                         capture_output=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout == "2 ValueError: off by 2? (? ?1)\n"
    assert "off by 2° (Δ −1)" in (tmp_path / "s.csv").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", ["/dev/stdout", "map.csv"])
def test_a_result_file_that_is_the_standard_output_is_refused(tmp_path, name):
    import subprocess
    import sys

    # `--out /dev/stdout > map.csv` or `--out map.csv > map.csv`: the summary printed at the
    # end would overwrite the file's first rows
    with open(tmp_path / "map.csv", "w") as fh:
        res = subprocess.run([sys.executable, "-m", "rik", "sweep", "placement", "--robot",
                              "pendulum", "--grid", "2x1", "--levels", "2", "--scheduler",
                              "inline", "--out", name], stdout=fh, stderr=subprocess.PIPE,
                             text=True, cwd=tmp_path, timeout=300)
    assert res.returncode == 2
    assert res.stderr == (f"rik: error: the result file {name} is where this process prints "
                          "(its standard output or error); give another file's name, or no "
                          "file to have the rows printed\n")
    assert (tmp_path / "map.csv").read_text() == ""


def test_a_dangling_link_as_result_file_creates_its_target(tmp_path):
    out, target = tmp_path / "link.csv", tmp_path / "rows" / "s.csv"
    target.parent.mkdir()
    out.symlink_to(target)
    df = run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert out.is_symlink() and len(rows_of(target)) == 1 + len(GRID)
    again = run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 6}
    assert list(again["product"]) == list(df["product"])


def test_the_cli_summary_says_when_the_file_was_only_read(tmp_path, capsys):
    from rik import cli

    out = tmp_path / "map.csv"
    args = ["sweep", "placement", "--robot", "pendulum", "--grid", "2x1", "--levels", "2",
            "--scheduler", "inline", "--out", str(out)]
    assert cli.main(args) == 0
    assert capsys.readouterr().out.splitlines()[-1].split(None, 1) == ["written", str(out)]
    assert cli.main(args) == 0  # every cell is in the file already
    assert capsys.readouterr().out.splitlines()[-1].strip() == f"read, unchanged  {out}"


def test_connecting_to_a_scheduler_leaves_dask_s_settings_as_they_were(monkeypatch):
    # a setting changed for the connection holds for every thread meanwhile, and two sweeps
    # connecting at once from two threads could each restore the other's value for good
    import dask
    import dask.distributed as distributed
    from dask.distributed import LocalCluster

    from rik.beyond.sweep import connect

    key = "distributed.comm.timeouts.connect"
    before, seen = dask.config.get(key), []
    make = distributed.Client

    def client(*args, **kwargs):
        seen.append(dask.config.get(key))  # what another thread sees while rik connects
        return make(*args, **kwargs)

    monkeypatch.setattr(distributed, "Client", client)
    with LocalCluster(n_workers=0, processes=False, host="127.0.0.1", protocol="tcp",
                      dashboard_address=None) as cluster:
        with connect(cluster.scheduler_address, timeout=2.5) as c:
            assert c.scheduler_info()["address"] == cluster.scheduler_address
    assert seen == [before] and dask.config.get(key) == before


def test_a_file_of_other_columns_some_of_the_sweep_s_is_another_sweep_s_not_an_old_one(tmp_path):
    # a path file (x, y) given as a placement map's result file: its columns are some of the
    # map's, but the ones it lacks are not those a later rik added (the digests, the version)
    from rik.beyond import placement

    out = tmp_path / "circle.csv"
    out.write_text("x,y\n1.0,0.0\n0.0,1.0\n")
    with pytest.raises(SweepError) as err:
        placement.sweep(rik.PlanarPendulum(), 1, [0.0], [0.0], levels=2, out=out,
                        scheduler="inline")
    assert str(err.value).startswith(f"{out} holds another sweep (columns x, y; this one "
                                     "writes robot, robot_digest, path, x, y, z, radius,")
    assert out.read_text() == "x,y\n1.0,0.0\n0.0,1.0\n"


@pytest.mark.skipif(os.geteuid() != 0, reason="making a link another user's needs root")
def test_a_dangling_link_of_another_user_s_is_not_followed(tmp_path):
    # in a shared folder someone may plant a link to a file of theirs choosing: the kernel's
    # protected_symlinks would refuse to follow it, and rik does not resolve it itself
    out, target = tmp_path / "map.csv", tmp_path / "planted.csv"
    out.symlink_to(target)
    os.lchown(out, 1000, 1000)
    with pytest.raises(SweepError):
        run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert not target.exists()


def test_a_row_cut_off_inside_a_character_is_dropped_as_any_cut_row(tmp_path):
    # a failed cell's reason may hold ° (rik's own reasons do): a full disk can stop a write
    # between the two bytes of that character
    def fail_in_degrees(cell):
        raise ValueError("off by 2°")

    out = tmp_path / "s.csv"
    run_sweep(fail_in_degrees, GRID, ("product",), out=out, scheduler="inline")
    whole = out.read_bytes()
    cut = whole.rindex("°".encode()) + 1  # after the first of its two bytes
    out.write_bytes(whole[:cut])
    df = run_sweep(fail_in_degrees, GRID, ("product",), out=out, scheduler="inline")
    assert df.attrs == {"computed": 1, "reused": 5} and out.read_bytes() == whole


@pytest.mark.parametrize("data", [b"\xff\xfe", b"\x00\x01\x02", b"robot\xff"])
def test_a_short_file_that_is_not_text_is_refused_and_left_as_it_was(tmp_path, data):
    # a file without a whole line is taken for a header cut off only where it is text
    out = tmp_path / "s.csv"
    out.write_bytes(data)
    with pytest.raises(SweepError, match="is not a text file|is not a result file"):
        run_sweep(product, GRID, ("product",), out=out, scheduler="inline")
    assert out.read_bytes() == data


# ---------------------------------------------------------------- a cluster of the caller's
# (a review of sweeps on external clusters: a worker without rik, or with another rik, and a
# cluster left with no worker that can run)
class _Client:
    """What the runner asks of a dask Client here: the scheduler's identity, through sync()."""

    def __init__(self, workers=None):
        self.workers = workers or {}
        self.scheduler = type("Rpc", (), {"address": "tcp://10.0.0.1:8786",
                                          "identity": None})()

    def sync(self, func, *args, callback_timeout=None, **kwargs):
        return {"workers": self.workers}


def test_rows_from_a_worker_of_another_rik_or_an_older_one_stop_the_sweep():
    rows = [(["1.0", "ok", ""], 0.1)]
    assert runner._rows_of((rik.__version__, rows)) is rows
    with pytest.raises(SweepError, match=r"^a worker of the cluster runs rik 0.3.9, not this rik, "
                                         rf"{rik.__version__}: its rows would not be this rik's"):
        runner._rows_of(("0.3.9", rows))
    # a rik before the version came with the rows: its groups were lists (one row is a tuple)
    for old in (rows, rows * 2, []):
        with pytest.raises(SweepError, match=r"^a worker of the cluster runs an older rik than "
                                             rf"this one, {rik.__version__} \(its rows come "
                                             r"without a version\)"):
            runner._rows_of(old)


def test_a_cluster_left_without_a_worker_that_can_run_is_said_once_per_state():
    said = set()
    with pytest.warns(SweepWarning, match=r"^the cluster at tcp://10.0.0.1:8786 has no workers "
                                          r"now \(they left, or died on a task\): the sweep "
                                          "waits until one can run its cells"):
        runner._warn_if_stuck(_Client(workers={}), said)
    paused = {"a": {"status": "paused"}, "b": {"status": "paused"}}
    with pytest.warns(SweepWarning, match="has only paused workers"):
        runner._warn_if_stuck(_Client(workers=paused), said)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # said already: not again; a running worker: nothing
        runner._warn_if_stuck(_Client(workers={}), said)
        runner._warn_if_stuck(_Client(workers={**paused, "c": {"status": "running"}}), set())
    # a sweep that began with no worker said so ("no workers yet"): not "now" again
    began = set()
    with pytest.warns(SweepWarning, match="has no workers yet"):
        runner._warn_if_no_workers(_Client(), began)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        runner._warn_if_stuck(_Client(), began)


def test_the_batches_call_idle_while_none_comes_and_end_with_the_futures():
    import queue
    import threading

    class Pending:  # an as_completed: its queue, futures and condition
        def __init__(self):
            self.queue, self.futures = queue.Queue(), {"f": 1}
            self.thread_condition = threading.Condition()

        def next_batch(self, block):
            assert block is False
            batch = []
            while not self.queue.empty():
                batch.append(self.queue.get())
            return batch

        def is_empty(self):
            return not self.futures and self.queue.empty()

    pending, idle = Pending(), []

    def on_idle():  # at the third call, the last result comes, and the futures are done
        idle.append(1)
        if len(idle) == 3:
            pending.queue.put("result")
            pending.futures.clear()

    assert list(runner._batches(pending, on_idle, every=0.05)) == [["result"]]
    assert len(idle) == 3
