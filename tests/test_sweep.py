"""The sweep runner: resume from the result file, failed cells as rows, Dask clusters, the CLI.

The fast tests run the cells in this process (scheduler 'inline', the same file and resume
logic); the ones marked slow start Dask clusters: a LocalCluster, one whose worker is killed
mid-sweep, and an external ``dask scheduler`` with two ``dask worker`` processes.
"""
import csv
import errno
import re
import os
import shutil
import signal
import socket
import stat
import subprocess
import sys
import threading
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rik
from rik import cli
from rik.beyond import placement
from rik.beyond.sweep import SweepError, cell_inputs, robot_digest, run_sweep

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Cell:
    a: int
    b: float


CALLS = []


def counting_task(cell):
    """a·b, counting calls; the call after ``STOP_AFTER`` raises KeyboardInterrupt (a Ctrl-C)."""
    if STOP_AFTER is not None and len(CALLS) == STOP_AFTER:
        raise KeyboardInterrupt
    CALLS.append(cell)
    if cell.a == 2:
        raise ValueError("a = 2 is refused")
    return {"product": cell.a * cell.b, "half": cell.b / 2}


STOP_AFTER = None
GRID = [Cell(a, b) for a in range(4) for b in (0.1, 1 / 3, 2.5)]


def rows_of(path):
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


@pytest.fixture
def counting(monkeypatch):
    CALLS.clear()
    monkeypatch.setattr(sys.modules[__name__], "STOP_AFTER", None)

    def run(out, stop_after=None, progress=None):
        monkeypatch.setattr(sys.modules[__name__], "STOP_AFTER", stop_after)
        CALLS.clear()
        return run_sweep(counting_task, GRID, ("product", "half"), out=out, scheduler="inline",
                         progress=progress)

    return run


def test_an_interrupted_sweep_reruns_only_the_missing_cells(counting, tmp_path):
    out = tmp_path / "sweep.csv"
    with pytest.raises(KeyboardInterrupt):
        counting(out, stop_after=5)
    assert len(rows_of(out)) == 1 + 5  # header and the five finished cells
    df = counting(out)
    assert len(CALLS) == len(GRID) - 5 and CALLS == GRID[5:]
    assert df.attrs == {"computed": len(GRID) - 5, "reused": 5}
    # every cell exactly once in the file, and the same table as a sweep never interrupted
    keys = [tuple(r[:2]) for r in rows_of(out)[1:]]
    assert len(keys) == len(set(keys)) == len(GRID)
    whole = counting(tmp_path / "whole.csv")
    pd.testing.assert_frame_equal(df, whole)
    assert len(counting(out)) == len(GRID) and CALLS == []  # a third run computes nothing


def test_a_file_saved_again_with_numbers_written_otherwise_still_matches_its_cells(
        counting, tmp_path):
    # as a spreadsheet saves it: '0' for 0.0 and 0, '2.50' for 2.5, '3.0' for 3
    out = tmp_path / "s.csv"
    first = counting(out)
    rows = rows_of(out)
    for row in rows[1:]:
        row[0] = f"{int(row[0]):.1f}"
        row[1] = {"2.5": "2.50", "0.1": "1e-1"}.get(row[1], row[1])
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    before = out.read_bytes()
    again = counting(out)
    assert CALLS == [] and again.attrs == {"computed": 0, "reused": len(GRID)}
    assert out.read_bytes() == before  # nothing appended: every cell was found
    pd.testing.assert_frame_equal(again, first)
    # a value that differs is another cell: 1/3 written to six digits is not 1/3
    third = [r[:1] + ["0.333333"] + r[2:] if r[1] == repr(1 / 3) else r for r in rows]
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(third)
    assert counting(out).attrs == {"computed": 4, "reused": len(GRID) - 4}


@dataclass(frozen=True)
class Kinds:
    n: int
    flag: bool
    x: float


def _kinds_task(cell):
    return {"y": float(cell.n % 7) + cell.x}


def test_whole_numbers_stay_exact_and_yes_no_inputs_match_by_their_word(tmp_path):
    big = 2 ** 53
    # the first two differ only in n, which as floats would be one number
    cells = [Kinds(big, True, -0.0), Kinds(big + 1, True, -0.0), Kinds(5, False, 1e16)]
    out = tmp_path / "s.csv"
    first = run_sweep(_kinds_task, cells, ("y",), out=out, scheduler="inline")
    assert first.attrs["computed"] == 3
    rows = rows_of(out)
    for row in rows[1:]:  # as a spreadsheet writes them back
        row[1] = row[1].upper()
        row[2] = {"-0.0": "0", "1e+16": "10000000000000000"}.get(row[2], row[2])
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    again = run_sweep(_kinds_task, cells, ("y",), out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 3} and len(rows_of(out)) == 4
    # a row of this sweep ('TRUE' is its True) with text in a number input is damage
    rows[1][2] = "0.5x"
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    with pytest.raises(SweepError, match="has x = '0.5x', not a number; the file is damaged"):
        run_sweep(_kinds_task, cells, ("y",), out=out, scheduler="inline")
    with pytest.raises(ValueError, match="two cells of the sweep have the same inputs"):
        run_sweep(_kinds_task, [Kinds(big, True, 0.0), Kinds(big, True, -0.0)], ("y",),
                  scheduler="inline")


def test_progress_counts_the_cells_found_in_the_file_as_done(counting, tmp_path):
    out = tmp_path / "s.csv"
    with pytest.raises(KeyboardInterrupt):
        counting(out, stop_after=4)
    seen = []
    counting(out, progress=lambda done, total: seen.append((done, total)))
    assert seen == [(k, len(GRID)) for k in range(4, len(GRID) + 1)]


def test_results_are_in_grid_order_with_exact_numbers(counting, tmp_path):
    df = counting(tmp_path / "s.csv")
    assert list(zip(df["a"], df["b"])) == [(c.a, c.b) for c in GRID]
    ok = df[df["status"] == "ok"]
    assert (ok["product"] == ok["a"] * ok["b"]).all()  # floats survive the file exactly
    again = counting(tmp_path / "s.csv")
    pd.testing.assert_frame_equal(df, again)


def test_a_failing_cell_is_a_row_with_its_reason(counting, tmp_path):
    df = counting(tmp_path / "s.csv")
    failed = df[df["a"] == 2]
    assert len(failed) == 3 and (failed["status"] == "failed").all()
    assert (failed["reason"] == "ValueError: a = 2 is refused").all()
    assert failed["product"].isna().all()
    assert (df[df["a"] != 2]["status"] == "ok").all() and (df[df["a"] != 2]["reason"] == "").all()


def _chatty_task(cell):
    return {"product": cell.a * cell.b, "half": cell.b / 2, "note": "more", "x": 1}


def test_a_result_with_a_value_the_file_has_no_column_for_fails_its_cell(tmp_path):
    df = run_sweep(_chatty_task, GRID[:2], ("product", "half"), out=tmp_path / "s.csv",
                   scheduler="inline")
    assert (df["status"] == "failed").all() and df["product"].isna().all()
    assert (df["reason"] == "TypeError: the task returned 'note', 'x', not among the sweep's "
                            "outputs (product, half); name them in run_sweep(outputs=...)").all()


def test_placement_failures_are_rows_unreachable_and_stalled(tmp_path, monkeypatch):
    arm = rik.PlanarPendulum()
    real_solve = placement.solve

    def stalls_at_03(robot, path, q0, method, **kw):  # an SQP that gives up at one centre
        if np.allclose(path(0.0), [0.3 + 0.9, 0.3]):
            raise rik.OptimalError("SQP stopped after 50 iterations with KKT residual 1e-3")
        return real_solve(robot, path, q0, method, **kw)

    monkeypatch.setattr(placement, "solve", stalls_at_03)
    # (2.5, 0.3): the circle leaves the reach; (0.3, 0.3): the optimal loop's SQP gives up
    df = placement.sweep(arm, 1, [2.5, 0.3, 1.0], [0.3], levels=6, scheduler="inline",
                         out=tmp_path / "p.csv")
    assert list(df["status"]) == ["out of reach", "no loop found", "ok"]
    assert "reach" in df["reason"][0] and df["reason"][1].startswith("OptimalError: SQP stopped")
    assert df["length_deg"][:2].isna().all() and df["length_deg"][2] > 180
    # the failed rows are in the result file too, with their reasons
    assert "no loop found" in (tmp_path / "p.csv").read_text()


def test_a_cut_off_last_row_is_computed_again(counting, tmp_path):
    out = tmp_path / "s.csv"
    counting(out)
    text = out.read_text()
    out.write_text(text[: len(text) - 4])  # the machine died while writing the last row
    df = counting(out)
    assert CALLS == [GRID[-1]] and len(rows_of(out)) == 1 + len(GRID)
    whole = tmp_path / "whole.csv"
    pd.testing.assert_frame_equal(df, counting(whole))
    # the cut-off part is gone, not glued to the row written again: the file is byte for byte
    # that of a sweep never interrupted, and a third run finds every cell
    assert out.read_bytes() == whole.read_bytes()
    assert counting(out).attrs == {"computed": 0, "reused": len(GRID)} and CALLS == []


def test_each_finished_cell_is_on_disk_before_the_next_one_runs(counting, tmp_path):
    # a row on disk is a cell never computed again: one held in a buffer would be lost (and
    # computed again) if the machine died during a later cell
    out = tmp_path / "s.csv"
    seen = []

    def task(cell):
        seen.append([tuple(r[:2]) for r in rows_of(out)[1:]] if out.exists() else [])
        return counting_task(cell)

    run_sweep(task, GRID, ("product", "half"), out=out, scheduler="inline")
    written = [(str(c.a), repr(c.b)) for c in GRID]
    assert [tuple(r[:2]) for r in rows_of(out)[1:]] == written
    assert seen == [written[:k] for k in range(len(GRID))]


def test_a_file_of_another_sweep_is_refused(counting, tmp_path):
    out = tmp_path / "s.csv"
    out.write_text("x,y,length_deg,status,reason\n1,2,3,ok,\n")
    with pytest.raises(SweepError, match="holds another sweep"):
        counting(out)
    assert out.read_text() == "x,y,length_deg,status,reason\n1,2,3,ok,\n"
    out.unlink()  # refused, the file was not left locked: the sweep now has it to itself
    assert counting(out).attrs == {"computed": len(GRID), "reused": 0}


@pytest.mark.parametrize("existing", [False, True])
def test_a_second_sweep_on_a_file_in_use_is_refused_and_each_cell_is_written_once(
        counting, tmp_path, monkeypatch, existing):
    out = tmp_path / "s.csv"
    if existing:  # a file with a few cells already, as after a Ctrl-C
        with pytest.raises(KeyboardInterrupt):
            counting(out, stop_after=3)
        monkeypatch.setattr(sys.modules[__name__], "STOP_AFTER", None)
    refused = []

    def task(cell):  # the same sweep started again while this one runs, on the same file
        if not refused:
            with pytest.raises(SweepError, match="another sweep is writing") as err:
                run_sweep(counting_task, GRID, ("product", "half"), out=out, scheduler="inline")
            refused.append(str(err.value))
        return counting_task(cell)

    CALLS.clear()
    run_sweep(task, GRID, ("product", "half"), out=out, scheduler="inline")
    assert len(refused) == 1 and str(out) in refused[0]
    assert len(CALLS) == len(GRID) - 3 * existing  # the refused sweep computed nothing
    keys = [tuple(r[:2]) for r in rows_of(out)[1:]]
    assert rows_of(out)[0] == ["a", "b", "rik_version", "product", "half", "status", "reason"]
    assert len(keys) == len(set(keys)) == len(GRID)  # each cell once, under one header
    # the sweep over, its lock is released: a rerun finds every cell in the file
    assert counting(out).attrs == {"computed": 0, "reused": len(GRID)}


def test_a_new_file_is_left_absent_when_its_sweep_stops_before_a_cell_finishes(
        counting, tmp_path):
    out = tmp_path / "s.csv"
    with pytest.raises(KeyboardInterrupt):
        counting(out, stop_after=0)
    assert not out.exists()
    assert counting(out).attrs == {"computed": len(GRID), "reused": 0}


def _every_cell_found_while_the_child_lives(counting, out, pid, w):
    """A rerun of the sweep finds every cell in ``out`` (so the file is not locked) while the
    forked child ``pid`` still lives; then the child is let go (a byte on its pipe ``w``)."""
    try:
        assert counting(out).attrs == {"computed": 0, "reused": len(GRID)}
    finally:
        os.write(w, b"x")
        os.close(w)
        os.waitpid(pid, 0)


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_a_process_forked_during_a_sweep_does_not_keep_its_file_locked(counting, tmp_path):
    out = tmp_path / "s.csv"
    child = []

    def task(cell):  # as a local cluster forks its workers while the file is locked
        if not child:
            r, w = os.pipe()
            up_r, up_w = os.pipe()
            pid = os.fork()
            if pid == 0:  # the child lives on until the test has run the sweep again
                os.close(w)  # (or until the test's process ends)
                os.write(up_w, b"u")  # up: its at-fork handlers have run (as a worker's
                os.read(r, 1)  # have before it computes a cell)
                os._exit(0)
            os.close(r)
            os.close(up_w)
            os.read(up_r, 1)
            os.close(up_r)
            child.append((pid, w))
        return counting_task(cell)

    run_sweep(task, GRID, ("product", "half"), out=out, scheduler="inline")
    _every_cell_found_while_the_child_lives(counting, out, *child[0])


class _ChildLeaves(BaseException):  # not a failed cell: run_cell lets it through
    pass


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_a_forked_child_that_leaves_through_the_sweep_leaves_the_parent_s_file_alone(
        counting, tmp_path):
    out = tmp_path / "s.csv"
    status = []

    def task(cell):
        if not status:
            pid = os.fork()
            if pid == 0:  # the child unwinds through run_sweep, which closes the file there
                raise _ChildLeaves
            status.append(os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1]))
        return counting_task(cell)

    try:
        run_sweep(task, GRID, ("product", "half"), out=out, scheduler="inline")
    except BaseException as exc:
        if isinstance(exc, _ChildLeaves):  # in the child: the parent's new file (still empty)
            os._exit(0 if out.exists() else 3)  # must be there, under the parent's lock
        raise
    assert status == [0]
    assert len(rows_of(out)) == 1 + len(GRID)
    assert counting(out).attrs == {"computed": 0, "reused": len(GRID)}


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_a_fork_from_another_thread_while_a_sweep_releases_its_file_leaves_no_lock_behind(
        counting, tmp_path, monkeypatch):
    from rik.beyond.sweep import result_file as sweep

    out = tmp_path / "s.csv"
    releasing, forked, child, state = threading.Event(), threading.Event(), [], {}
    release, names = sweep._ResultFile._release, sweep._ResultFile._names

    def slow_release(self, remove=False):
        state["releasing"] = True
        try:
            return release(self, remove)
        finally:
            state["releasing"] = False

    def slow_names(self, fh):  # the release checks the file's name: a fork comes meanwhile
        if state.get("releasing"):
            releasing.set()
            forked.wait(0.5)  # (it waits for the release to end, and comes only after it)
        return names(self, fh)

    def fork():
        releasing.wait(30)
        r, w = os.pipe()
        pid = os.fork()
        if pid == 0:  # lives on until the test has run the sweep again (or its process ends)
            os.close(w)
            os.read(r, 1)
            os._exit(0)
        os.close(r)
        child.append((pid, w))
        forked.set()

    monkeypatch.setattr(sweep._ResultFile, "_release", slow_release)
    monkeypatch.setattr(sweep._ResultFile, "_names", slow_names)
    forker = threading.Thread(target=fork)
    forker.start()
    counting(out)
    forker.join(30)
    monkeypatch.undo()
    _every_cell_found_while_the_child_lives(counting, out, *child[0])


SIGNAL_FORK = """
import dataclasses, os, sys
from rik.beyond.sweep import result_file, run_sweep
@dataclasses.dataclass(frozen=True)
class C:
    k: int
opened = result_file._ResultFile._open
def open_and_fork(self, flags):  # as a signal handler of this thread that forks, right then
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    os.waitpid(pid, 0)
    return opened(self, flags)
result_file._ResultFile._open = open_and_fork
df = run_sweep(lambda c: {"y": c.k}, [C(1), C(2)], ("y",), out=sys.argv[1],
               scheduler="inline")
print(len(df))
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_a_fork_by_the_thread_that_is_locking_its_file_does_not_wait_on_itself(tmp_path):
    res = subprocess.run([sys.executable, "-c", SIGNAL_FORK, str(tmp_path / "s.csv")],
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 0 and res.stdout.strip() == "2", res.stderr[-2000:]


def test_a_new_result_file_gets_the_usual_permissions(counting, tmp_path):
    out = tmp_path / "s.csv"
    umask = os.umask(0o022)
    try:
        counting(out)
    finally:
        os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o644  # not executable


def test_a_new_file_on_a_file_system_without_locks_is_still_left_absent_when_no_cell_ends(
        counting, tmp_path, monkeypatch):
    import errno
    import fcntl

    def no_locks(fd, operation):
        raise OSError(errno.ENOLCK, "No locks available")

    monkeypatch.setattr(fcntl, "flock", no_locks)
    out = tmp_path / "s.csv"
    with pytest.raises(KeyboardInterrupt):
        counting(out, stop_after=0)
    assert not out.exists()
    assert counting(out).attrs == {"computed": len(GRID), "reused": 0}


def test_cell_inputs_need_scalars_or_an_inputs_method():
    assert cell_inputs(Cell(1, 0.5)) == {"a": 1, "b": 0.5}
    job = placement.Placement(rik.PlanarPendulum(), 1, (1.0, 2.0, 0.0), 0.9, 4)
    assert cell_inputs(job) == {"robot": "pendulum",
                                "robot_digest": robot_digest(rik.PlanarPendulum()), "path": 1,
                                "x": 1.0, "y": 2.0, "z": 0.0, "radius": 0.9, "levels": 4}

    @dataclass(frozen=True)
    class Heavy:
        robot: object

    with pytest.raises(TypeError, match="not a scalar"):
        cell_inputs(Heavy(rik.PlanarPendulum()))


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


HANG_GUARD = 30  # seconds: a call that should give up after a 1 s connect timeout and has
# not returned by then hangs (a guard against a hung test, not a measurement of speed)


def raised_before_hanging(call, guard=HANG_GUARD):
    """The exception ``call()`` raised, run in a thread; fails the test if it has not returned
    within ``guard`` seconds (the thread is a daemon and cannot keep the tests alive)."""
    done = {}

    def run():
        try:
            call()
        except BaseException as exc:  # noqa: BLE001 (handed to the test)
            done["exc"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout=guard)
    assert not thread.is_alive(), f"still running after {guard} s: a hang"
    return done.get("exc")


def test_an_unreachable_scheduler_is_a_clear_error_not_a_hang(tmp_path):
    address = f"tcp://127.0.0.1:{free_port()}"  # nothing listens there
    exc = raised_before_hanging(lambda: run_sweep(
        placement.loop_at, placement.cells(rik.PlanarPendulum(), 1, [1.0], [1.0]),
        ("length_deg",), out=tmp_path / "p.csv", scheduler=address, connect_timeout=1))
    assert isinstance(exc, SweepError) and f"no Dask scheduler answers at {address}" in str(exc)
    assert not (tmp_path / "p.csv").exists()


def test_cli_unreachable_scheduler_is_one_line_and_status_2(tmp_path, capsys):
    address = f"tcp://127.0.0.1:{free_port()}"
    out = tmp_path / "map.csv"
    code = cli.main(["sweep", "placement", "--robot", "pendulum", "--grid", "2x2",
                     "--scheduler", address, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and err[0].startswith("rik: error: no Dask scheduler")
    assert not out.exists()


def test_a_cluster_without_workers_is_said_in_one_line_and_the_sweep_waits_for_one(
        tmp_path, capsys, monkeypatch):
    from dask.distributed import LocalCluster

    from rik.beyond.sweep import runner

    asked = threading.Event()  # the sweep has asked the scheduler for its workers
    check = runner._warn_if_no_workers

    def checked(*args):
        try:
            check(*args)
        finally:
            asked.set()

    monkeypatch.setattr(runner, "_warn_if_no_workers", checked)
    out = tmp_path / "map.csv"
    with LocalCluster(n_workers=0, processes=False, host="127.0.0.1", protocol="tcp",
                      dashboard_address=None) as cluster:
        def join_later():  # a worker joins once the sweep has found none (not after a sleep:
            assert asked.wait(120)  # a loaded machine may take longer than it to ask)
            cluster.scale(1)

        joiner = threading.Thread(target=join_later, daemon=True)
        joiner.start()
        code = cli.main(["sweep", "placement", "--robot", "pendulum", "--grid", "2x2",
                         "--scheduler", cluster.scheduler_address, "--out", str(out)])
        joiner.join(timeout=60)
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 0 and len(rows_of(out)) == 5
    assert err == [f"rik: warning: the cluster at {cluster.scheduler_address} has no workers "
                   "yet: the sweep waits until one joins (Ctrl-C stops it)"]


def test_a_cluster_without_workers_under_warnings_as_errors_is_one_line(tmp_path, capsys):
    import warnings

    from dask.distributed import LocalCluster

    from rik.beyond.sweep import SweepWarning

    with LocalCluster(n_workers=0, processes=False, host="127.0.0.1", protocol="tcp",
                      dashboard_address=None) as cluster, warnings.catch_warnings():
        warnings.simplefilter("error", SweepWarning)  # as python -W error does
        code = cli.main(["sweep", "placement", "--robot", "pendulum", "--grid", "2x2",
                         "--scheduler", cluster.scheduler_address, "--out",
                         str(tmp_path / "map.csv")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith(f"rik: error: the cluster at {cluster.scheduler_address} has no "
                             "workers yet")
    assert not (tmp_path / "map.csv").exists()


@pytest.mark.parametrize("args,message", [
    (["placement", "--robot", "pendulum", "--grid", "8"], "must be NxM"),
    (["placement", "--robot", "pendulum", "--grid", "0x3"], "must be NxM"),
    (["start", "--robot", "pendulum", "--grid", "4x4"], "must be N"),
    (["placement"], "needs --robot"),
    (["start", "--robot", "puma"], "one degree of redundancy"),
    (["readings", "--grid", "3"], "--grid does not apply"),
    (["placement", "--robot", "pendulum", "--workers", "0"], "--workers must be at least 1"),
    (["placement", "--robot", "pendulum", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"],
     "has its own workers"),
    (["placement", "--robot", "pendulum", "--out", "/no/such/dir/map.csv"],
     "cannot write the file (No such file or directory)"),
    (["placement", "--robot", "pendulum", "--levels", "17"], "between 1 and 16"),
    (["placement", "--robot", "pendulum", "--grid", "1001x1000"], "split the grid"),
    (["placement", "--robot", "pendulum", "--workers", "2", "--scheduler", "inline"],
     "runs the cells here"),
    (["start", "--robot", "pendulum", "--grid", "100000"], "ask for at most"),
    (["placement", "--robot", "pendulum", "--workers", "100000"],
     "a local cluster starts at most"),
    (["placement", "--robot", "pendulum", "--workers", "100000", "--scheduler", "tcp://h:1"],
     "has its own workers"),
    (["placement", "--robot", "pendulum", "--out", "."], "cannot write the file (is a folder)"),
])
def test_cli_sweep_usage_errors(args, message, capsys):
    assert cli.main(["sweep", *args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("rik: error:") and message in err[0]


def test_cli_inline_sweep_resumes_from_its_file(tmp_path, capsys):
    out = tmp_path / "map.csv"
    args = ["sweep", "placement", "--robot", "pendulum", "--grid", "3x1", "--levels", "3",
            "--scheduler", "inline", "--out", str(out)]
    assert cli.main(args) == 0
    first = capsys.readouterr().out
    assert "computed now  3" in first and f"written  {out}" in first
    assert len(rows_of(out)) == 4
    assert cli.main(args) == 0
    again = capsys.readouterr().out
    assert "computed now  0" in again and "taken from file  3" in again


# ---------------------------------------------------------------- Dask clusters (slow)

def wait_for(condition, timeout=120.0, what="condition"):
    t0 = time.monotonic()
    while not condition():
        if time.monotonic() - t0 > timeout:
            raise TimeoutError(f"no {what} within {timeout} s")
        time.sleep(0.1)


def read_map(path):
    """A result file as a frame in grid order (rows are written in completion order)."""
    return pd.read_csv(path).sort_values(["y", "x"], ignore_index=True)


@pytest.fixture(scope="module")
def default_map(tmp_path_factory):
    """`python -m rik sweep placement --robot pendulum --path 1 --grid 8x8 --out map.csv`."""
    cwd = tmp_path_factory.mktemp("default")
    run = subprocess.run([sys.executable, "-m", "rik", "sweep", "placement", "--robot",
                          "pendulum", "--path", "1", "--grid", "8x8", "--out", "map.csv"],
                         capture_output=True, text=True, cwd=cwd, timeout=600, check=False)
    return run, cwd / "map.csv"


@pytest.mark.slow
def test_cli_placement_map_on_the_default_local_cluster(default_map):
    run, out = default_map
    assert run.returncode == 0, run.stderr
    assert run.stderr == ""  # Dask keeps quiet, and no progress line off a terminal
    assert "cells  64" in run.stdout and "computed now  64" in run.stdout
    df = read_map(out)
    assert len(df) == 64 and not df.duplicated(["x", "y"]).any()
    assert set(df["status"]) <= {"ok", "out of reach", "no loop found"}
    assert (df["status"] == "ok").sum() > 20 and (df["status"] == "out of reach").sum() > 20
    # a cell of the map is the loop computed here from the same placement
    row = df[df["status"] == "ok"].iloc[0]
    here = placement.loop_at(placement.Placement(rik.PlanarPendulum(), 1,
                                                 (row["x"], row["y"], 0.0), 0.9, 6))
    assert here["length_deg"] == row["length_deg"]


@pytest.fixture
def external_cluster(tmp_path):
    """A `dask scheduler` and two `dask worker` processes on 127.0.0.1, always torn down."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])}
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = []
    try:
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", str(port), "--dashboard-address", f"127.0.0.1:{free_port()}",
             "--no-show"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        for _ in range(2):
            procs.append(subprocess.Popen(
                [sys.executable, "-m", "distributed.cli.dask_worker", address, "--host",
                 "127.0.0.1", "--nthreads", "1", "--nworkers", "1", "--no-dashboard"],
                env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        from dask.distributed import Client

        wait_for(lambda: _answers(port), what="scheduler")
        with Client(address, timeout="30s") as client:
            client.wait_for_workers(2, timeout=120)
        yield address
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def _answers(port):
    with socket.socket() as s:
        return s.connect_ex(("127.0.0.1", port)) == 0


@pytest.mark.slow
def test_an_external_scheduler_gives_the_same_map(default_map, external_cluster, tmp_path):
    run = subprocess.run([sys.executable, "-m", "rik", "sweep", "placement", "--robot",
                          "pendulum", "--path", "1", "--grid", "8x8", "--out", "map.csv",
                          "--scheduler", external_cluster],
                         capture_output=True, text=True, cwd=tmp_path, timeout=600,
                         check=False)
    assert run.returncode == 0, run.stderr
    pd.testing.assert_frame_equal(read_map(tmp_path / "map.csv"), read_map(default_map[1]))


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_loses_no_cell(tmp_path):
    from rik.beyond.sweep import local_cluster

    out = tmp_path / "map.csv"
    grid = np.linspace(-1.5, 1.5, 6)
    killed = {}
    with local_cluster(2) as client:
        client.wait_for_workers(2)
        pids = client.run(os.getpid)

        def kill_one():  # once some cells are in, kill a worker process (SIGKILL: no goodbye)
            wait_for(lambda: out.exists() and len(rows_of(out)) > 3, what="first rows")
            killed["rows"] = len(rows_of(out)) - 1
            victim = min(pids.values())
            os.kill(victim, signal.SIGKILL)
            killed["pid"] = victim

        killer = threading.Thread(target=kill_one, daemon=True)
        killer.start()
        df = placement.sweep(rik.PlanarPendulum(), 1, grid, grid, levels=6, scheduler=client,
                             out=out)
        killer.join(timeout=60)
        assert killed["pid"] not in client.run(os.getpid).values()  # the nanny started another
    assert 0 < killed["rows"] < 36  # the kill came mid-sweep
    header, *rows = rows_of(out)
    x, y = header.index("x"), header.index("y")
    keys = [(r[x], r[y]) for r in rows]
    assert len(rows) == 36 and len(set(keys)) == 36  # every cell exactly once
    assert len(df) == 36 and df.attrs["computed"] == 36
    assert set(df["status"]) <= {"ok", "out of reach", "no loop found"}  # none lost or failed
    # the cells are those an undisturbed run computes (a sample, to keep the test short)
    for k in (0, 14, 21, 35):
        job = placement.cells(rik.PlanarPendulum(), 1, grid, grid, levels=6)[k]
        assert np.array_equal(placement.loop_at(job)["length_deg"], df["length_deg"][k],
                              equal_nan=True)


@pytest.mark.slow
def test_the_sweep_bench_record_compares_the_same_map():
    from rik.bench import format_sweep, sweep_bench

    (rec,) = sweep_bench(n=3, workers=2, levels=3, repeat=2)
    assert rec["cells"] == 9 and rec["repeat"] == 2 and rec["same_map"] is True
    assert rec["runner_cpu_seconds"] > 0 and rec["pool_cpu_seconds"] > 0
    assert rec["runner_seconds"] > rec["runner_startup_seconds"] > 0 and rec["pool_seconds"] > 0
    assert rec["ratio"] == rec["runner_seconds"] / rec["pool_seconds"]
    assert rec["cpu_ratio"] == rec["runner_cpu_seconds"] / rec["pool_cpu_seconds"]
    assert len(rec["paired_ratios"]) == 2 and all(x > 0 for x in rec["paired_ratios"])
    for name in ("pool", "runner"):
        # the cells' own CPU time is part of what the processes used, and the overhead is
        # what the wall time holds beyond it, shared over the workers
        assert 0 < rec[f"{name}_cell_cpu_seconds"] < rec[f"{name}_cpu_seconds"]
        assert 0 < rec[f"{name}_overhead_seconds"] < rec[f"{name}_seconds"]
    # the ratio on the same work: both overheads added to one share of the cells' time
    cells = [rec["pool_cell_cpu_seconds"], rec["runner_cell_cpu_seconds"]]
    assert min(cells) / 2 <= rec["work_seconds"] <= max(cells) / 2
    assert rec["same_work_ratio"] == pytest.approx(
        (rec["work_seconds"] + rec["runner_overhead_seconds"])
        / (rec["work_seconds"] + rec["pool_overhead_seconds"]), rel=1e-12)
    text = format_sweep([rec])
    assert "runner / pool <= 1" in text and "added to the cells' CPU time" in text
    assert f"on the same work ({rec['work_seconds']:.2f} s" in text


def _sweep_record(ratio, same_work_ratio):
    """A sweep bench record with the given ratios (the other fields plausible, unread here)."""
    return {"cells": 225, "workers": 2, "repeat": 5, "pool_seconds": 4.6,
            "runner_seconds": 4.6 * ratio, "runner_startup_seconds": 0.06, "same_map": True,
            "pool_cpu_seconds": 8.9, "runner_cpu_seconds": 9.0, "cpu_ratio": 9.0 / 8.9,
            "pool_cell_cpu_seconds": 8.6, "runner_cell_cpu_seconds": 8.5,
            "pool_overhead_seconds": 0.23, "runner_overhead_seconds": 0.37,
            "dask_import_seconds": 0.2, "paired_ratios": [ratio], "work_seconds": 4.28,
            "ratio": ratio, "same_work_ratio": same_work_ratio, "load_before": [0.5] * 3,
            "load_after": [1.2] * 3}


@pytest.mark.parametrize("ratio, shown, verdict", [
    (1.0004, "1.0004", "not met"), (0.99996, "0.99996", "met"), (1.0, "1.000", "met"),
    (1.0449, "1.045", "not met"), (0.988, "0.988", "met")])
def test_the_sweep_verdict_shows_a_ratio_near_the_target_with_the_digits_that_decide_it(
        ratio, shown, verdict):
    from rik.bench import format_sweep

    last = format_sweep([_sweep_record(ratio, ratio)]).splitlines()[-1]
    assert last.startswith(f"runner / pool <= 1: {verdict} ({shown}, median of 5;")
    assert f"runner / pool {shown}" in format_sweep([_sweep_record(1.0, ratio)])


def _group_sizes(n_cells, slots, seconds_per_cell):
    """The groups _Groups cuts n_cells into, each coming back before the next is cut."""
    from rik.beyond.sweep.runner import _Groups

    groups, cut = _Groups(range(n_cells)), []
    while group := groups.next(slots):
        cut.append(group)
        groups.finished([seconds_per_cell(k) for k in group])
    return cut


def test_groups_cover_every_cell_once_in_order_and_start_one_by_one():
    from rik.beyond.sweep.runner import GROUP_SECONDS

    cut = _group_sizes(225, 2, lambda k: 0.026)
    assert [k for g in cut for k in g] == list(range(225))
    sizes = [len(g) for g in cut]
    assert sizes[0] == 1 and sizes[-1] == 1  # nothing measured yet; the end balanced
    assert max(sizes) <= GROUP_SECONDS / 0.026  # about GROUP_SECONDS of work at most
    assert len(cut) < 225 / 4  # far fewer Dask tasks than cells


def test_groups_stay_short_when_cells_get_dearer_after_a_cheap_start():
    from rik.beyond.sweep.runner import GROUP_SECONDS, MAX_GROUP

    # 600 cells out of reach (0.3 ms), then 3,000 at 60 ms: a 60 x 60 map on 16 threads
    cost = lambda k: 3e-4 if k < 600 else 0.06  # noqa: E731
    cut = _group_sizes(3600, 16, cost)
    seconds = [sum(map(cost, g)) for g in cut]
    assert max(len(g) for g in cut) == MAX_GROUP
    assert max(seconds) <= MAX_GROUP * 0.06
    # once a dear group has come back, the groups hold about GROUP_SECONDS of work
    first_dear = next(i for i, g in enumerate(cut) if g[-1] >= 600)
    assert max(seconds[first_dear + 1:]) <= 1.2 * GROUP_SECONDS


def test_a_failed_group_comes_back_one_cell_at_a_time_before_the_rest():
    from rik.beyond.sweep.runner import _Groups

    groups = _Groups(range(100))
    first = groups.next(2)
    groups.finished([0.001])
    group = groups.next(2)
    assert len(group) > 1
    groups.retry(group)
    assert [groups.next(2) for _ in group] == [[k] for k in group]
    assert groups.next(2)[0] == group[-1] + 1  # then the cells not handed out yet
    rest = groups.rest()
    assert groups.next(2) == [] and rest[-1] == 99 and first == [0]


def test_groups_grow_by_at_most_the_ramp_and_leave_work_for_every_worker():
    from rik.beyond.sweep.runner import RAMP

    # the first cells cost nothing (out of reach), the rest 50 ms: no giant group at the start
    cut = _group_sizes(400, 2, lambda k: 1e-4 if k < 20 else 0.05)
    largest, start = 0, 0
    for g in cut:
        assert len(g) <= max(1, RAMP * largest)
        assert len(g) <= max(1, (400 - start) // 4)  # at most a quarter of what is left
        largest, start = max(largest, len(g)), start + len(g)
    # expensive cells (seconds each) go one by one
    assert {len(g) for g in _group_sizes(30, 2, lambda k: 2.0)} == {1}


def dying_task(cell):
    """a·b after a short wait; the cell a = 13 kills its worker process (no exception, no row)."""
    if cell.a == 13:
        os._exit(3)
    time.sleep(0.005)
    return {"product": cell.a * cell.b, "half": cell.b / 2}


@pytest.mark.slow
def test_a_cell_that_kills_its_worker_is_lost_alone_and_named(tmp_path):
    from rik.beyond.sweep import local_cluster

    import dask
    # distributed's settings loaded first: a dask.config.set of one of them before that would,
    # on its exit, remove them all from this process (the tests after it then fail)
    import distributed  # noqa: F401

    grid = [Cell(a, 1.0) for a in range(60)]
    out = tmp_path / "s.csv"
    # Dask gives up on a task after it killed 2 workers here (default: 4), so that the test
    # restarts (spawns) fewer; the runner retries a failed cell alone once more
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        with local_cluster(2) as client:
            client.wait_for_workers(2)
            with pytest.raises(SweepError,
                               match=r"1 of 60 cells .*\(first: \{'a': 13, 'b': 1.0\}"):
                run_sweep(dying_task, grid, ("product", "half"), out=out, scheduler=client)
    keys = [int(r[0]) for r in rows_of(out)[1:]]
    assert sorted(keys) == [a for a in range(60) if a != 13]  # every other cell, once


def dying_first_task(cell):
    """a·b; the first cell (a = 0) kills its worker process."""
    if cell.a == 0:
        os._exit(3)
    return {"product": cell.a * cell.b, "half": cell.b / 2}


def _first_cell_kills_the_only_worker(tmp_path, hang):
    """Six cells on a 1-worker local cluster, the first killing its worker every time: the
    sweep ends with that cell named and every other cell in the file once (``hang`` is the
    message should it not end)."""
    outcome = {}

    def sweep():
        try:
            run_sweep(dying_first_task, [Cell(a, 1.0) for a in range(6)], ("product", "half"),
                      out=tmp_path / "s.csv", workers=1)
        except SweepError as exc:
            outcome["error"] = str(exc)

    runner = threading.Thread(target=sweep, daemon=True)
    runner.start()
    runner.join(timeout=120)
    assert not runner.is_alive(), hang
    assert re.search(r"1 of 6 cells .*\(first: \{'a': 0, 'b': 1.0\}", outcome["error"])
    # every other cell once (in the order they came back: after the restarts, not the grid's)
    assert sorted(int(r[0]) for r in rows_of(tmp_path / "s.csv")[1:]) == [1, 2, 3, 4, 5]


@pytest.mark.slow
# a restart slower than WATCH_SECONDS is said (the cluster has no worker then): true, expected
@pytest.mark.filterwarnings("ignore::rik.beyond.sweep.SweepWarning")
def test_a_first_cell_that_kills_the_only_worker_of_a_fresh_cluster_is_named_not_a_hang(tmp_path):
    # the cell runs as soon as the cluster is up: its nanny must be ready to restart the worker
    _first_cell_kills_the_only_worker(
        tmp_path, "the sweep hangs after its first cell killed the worker")


@pytest.mark.slow
# a restart slower than WATCH_SECONDS is said (the cluster has no worker then): true, expected
@pytest.mark.filterwarnings("ignore::rik.beyond.sweep.SweepWarning")
def test_a_worker_that_dies_again_and_again_is_not_dropped_from_the_local_cluster(tmp_path):
    # Dask closes a nanny whose worker is not back when its lost-worker timeout (15 s) comes:
    # a worker that a retried cell kills again and again is then often being restarted, and
    # a sweep on one worker waited for ever (seen on a loaded machine). With the timeout at
    # 0.1 s it comes in every restart: the sweep still ends, with the culprit named
    import dask
    import distributed  # noqa: F401  (its settings loaded before they are changed)

    with dask.config.set({"distributed.deploy.lost-worker-timeout": "0.1s"}):
        _first_cell_kills_the_only_worker(
            tmp_path, "the sweep hangs: the cluster dropped its only worker")


def test_a_local_cluster_of_more_processes_than_a_few_per_core_is_refused_before_it_starts(
        counting, monkeypatch):
    from rik.beyond import sweep

    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    with pytest.raises(ValueError, match=r"9 worker processes on 2 cores: .* at most 8 "):
        sweep.local_cluster(9)
    with pytest.raises(ValueError, match="start a Dask cluster and give its scheduler's address"):
        run_sweep(counting_task, GRID, ("product", "half"), workers=9)
    assert CALLS == []
    assert cli.main(["bench", "--sweep", "--workers", "9"]) == 2
    # no local cluster: workers would go unread, and are refused by name
    with pytest.raises(ValueError, match=r"workers sizes the local cluster \(scheduler=None\); "
                                         "'inline' runs the cells here"):
        run_sweep(counting_task, GRID, ("product", "half"), scheduler="inline", workers=2)
    with pytest.raises(ValueError, match="a cluster at an address or a Client has its own"):
        run_sweep(counting_task, GRID, ("product", "half"), scheduler="tcp://127.0.0.1:1",
                  workers=2)
    assert CALLS == []


@pytest.mark.slow
def test_a_local_cluster_starts_no_more_workers_than_cells_to_compute(monkeypatch, tmp_path):
    from rik.beyond.sweep import runner as sweep

    started = []
    real = sweep.local_cluster

    def recording(workers=None, **kw):
        started.append(workers)
        return real(workers, **kw)

    monkeypatch.setattr(sweep, "local_cluster", recording)
    out = tmp_path / "s.csv"
    run_sweep(counting_task, GRID[:9], ("product", "half"), out=out, scheduler="inline")
    df = run_sweep(counting_task, GRID, ("product", "half"), out=out, workers=4)
    assert started == [3] and df.attrs == {"computed": 3, "reused": 9}


@pytest.mark.slow
def test_a_local_cluster_s_workers_are_single_threaded_and_deaf_to_ctrl_c():
    from rik.beyond.sweep import local_cluster

    with local_cluster(2) as client:
        client.wait_for_workers(2)
        workers = client.scheduler_info(n_workers=-1)["workers"].values()
        assert [(w["status"], w["nthreads"]) for w in workers] == [("running", 1)] * 2
        ignored = client.run(lambda: signal.getsignal(signal.SIGINT) == signal.SIG_IGN)
        assert list(ignored.values()) == [True, True]
        # a worker forked while its cluster started is free to start one of its own
        locked = client.run(lambda: sys.modules["rik.beyond.sweep.cluster"]._one_start.locked())
        assert list(locked.values()) == [False, False]


def test_nannies_poll_their_starting_workers_quickly_during_a_start_only(monkeypatch):
    from distributed.nanny import WorkerProcess

    from rik.beyond.sweep import cluster as sweep

    dask_s = WorkerProcess.__dict__["_init_msg_interval"]
    assert dask_s == 0.05  # Dask's own pace, which this setting is measured against
    with pytest.raises(RuntimeError), sweep._nannies_poll_quickly():
        assert WorkerProcess._init_msg_interval == sweep.START_POLL_SECONDS == 0.005
        raise RuntimeError  # a start that fails restores Dask's pace too
    assert WorkerProcess.__dict__["_init_msg_interval"] == dask_s
    # a Dask without the setting is left without it
    monkeypatch.delattr(WorkerProcess, "_init_msg_interval")
    with sweep._nannies_poll_quickly():
        assert not hasattr(WorkerProcess, "_init_msg_interval")
    assert not hasattr(WorkerProcess, "_init_msg_interval")


def test_a_local_cluster_starts_its_nannies_with_the_quick_poll(monkeypatch):
    from distributed.nanny import WorkerProcess

    from rik.beyond.sweep import cluster as sweep

    seen = []

    class Client:  # records the pace the nannies would poll at, starts nothing
        def __init__(self, **kw):
            seen.append(WorkerProcess._init_msg_interval)

    monkeypatch.setattr("dask.distributed.Client", Client)
    sweep.local_cluster(1)
    assert seen == [sweep.START_POLL_SECONDS]
    assert WorkerProcess._init_msg_interval == 0.05


CTRL_C_AT_START = """
import os, signal, sys, time
from rik.beyond.sweep import local_cluster
sent = []
def ctrl_c():  # once, while the cluster forks its first worker: in the middle of its start
    if not sent:
        sent.append(os.kill(os.getpid(), signal.SIGINT))
os.register_at_fork(after_in_parent=ctrl_c)
t = time.monotonic()
try:
    with local_cluster(2):
        print("the cluster was handed over")
except KeyboardInterrupt:
    print(f"interrupted in {time.monotonic() - t:.1f} s", file=sys.stderr)
from distributed.core import Status
from distributed.deploy.spec import SpecCluster
print(signal.getsignal(signal.SIGINT) is signal.default_int_handler,
      [c.status for c in SpecCluster._instances] == [Status.closed])
"""


@pytest.mark.slow
def test_ctrl_c_while_a_local_cluster_starts_closes_it_without_tracebacks():
    # before: the start went on in the background with Dask's settings undone (a worker
    # spawned instead of forked failed with a SemLock error) and, at exit, Dask's clean-up
    # of a cluster still starting raised AssertionError: Status.init
    done = subprocess.run([sys.executable, "-c", CTRL_C_AT_START], capture_output=True,
                          text=True, timeout=120, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert done.returncode == 0, done.stderr
    assert re.fullmatch(r"interrupted in \d+\.\d s\n", done.stderr), done.stderr
    # Python's own Ctrl-C handler is back, and the cluster is closed, not left starting
    assert done.stdout == "True True\n"


def _slow_task(cell):
    time.sleep(0.01)
    return {"product": cell.a * cell.b, "half": cell.b / 2}


@pytest.mark.slow
# the sweep may start before the worker has joined: it is told so (SweepWarning), and waits
@pytest.mark.filterwarnings("ignore::rik.beyond.sweep.SweepWarning")
def test_a_scheduler_that_goes_away_ends_the_sweep_with_an_error_not_a_hang(tmp_path):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(
        [str(ROOT / "tests"), str(ROOT)]
        + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p])}
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
         "--port", str(port), "--dashboard-address", f"127.0.0.1:{free_port()}", "--no-show"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    worker = subprocess.Popen(
        [sys.executable, "-m", "distributed.cli.dask_worker", address, "--host", "127.0.0.1",
         "--nthreads", "1", "--nworkers", "1", "--no-dashboard"],
        env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    out = tmp_path / "s.csv"
    grid = [Cell(a, 1.0) for a in range(1000)]
    outcome = {}

    def sweep():
        try:
            run_sweep(_slow_task, grid, ("product", "half"), out=out, scheduler=address,
                      connect_timeout=30)
        except SweepError as exc:
            outcome["error"] = str(exc)

    try:
        wait_for(lambda: _answers(port), what="scheduler")
        runner = threading.Thread(target=sweep, daemon=True)
        runner.start()
        wait_for(lambda: out.exists() and len(rows_of(out)) > 30, what="first rows")
        scheduler.kill()
        runner.join(timeout=90)
        assert not runner.is_alive(), "the sweep hangs after its scheduler went away"
    finally:
        for p in (scheduler, worker):
            p.kill()
            p.wait()
    assert "cells could not run on the cluster" in outcome["error"]
    # the reason in words, not Dask's bare 'FutureCancelledError()'
    assert "the connection to the scheduler was lost); the others are in" in outcome["error"]
    done = len(rows_of(out)) - 1
    assert 30 <= done < 1000 and f"{1000 - done} of 1000 cells" in outcome["error"]


def awkward_task(cell):
    """a·b; for a = 3 a result that pickle refuses, for a = 5 a task that calls sys.exit."""
    if cell.a == 3:
        return {"product": threading.Lock(), "half": cell.b / 2}
    if cell.a == 5:
        sys.exit(5)
    return {"product": cell.a * cell.b, "half": cell.b / 2}


@pytest.mark.slow
def test_an_unpicklable_result_and_sys_exit_are_rows_not_hangs_or_dead_workers(tmp_path):
    from rik.beyond.sweep import local_cluster

    grid = [Cell(a, 1.0) for a in range(8)]
    with local_cluster(2) as client:
        client.wait_for_workers(2)
        pids = set(client.run(os.getpid).values())
        done = {}
        runner = threading.Thread(target=lambda: done.update(df=run_sweep(
            awkward_task, grid, ("product", "half"), out=tmp_path / "s.csv", scheduler=client)),
            daemon=True)
        runner.start()
        runner.join(timeout=60)
        assert not runner.is_alive(), "the sweep hangs on a result it cannot send back"
        assert set(client.run(os.getpid).values()) == pids  # no worker died
    df = done["df"]
    assert df.loc[5, "status"] == "failed" and df.loc[5, "reason"] == "SystemExit: 5"
    # a lock where a number belongs: its cell fails (a rerun would read the file as damaged)
    assert df.loc[3, "status"] == "failed" and "not a number" in df.loc[3, "reason"]
    assert list(df.loc[[0, 1, 2, 4, 6, 7], "product"]) == [0.0, 1.0, 2.0, 4.0, 6.0, 7.0]


def test_a_file_of_another_kind_is_refused_and_left_as_it_was(counting, tmp_path):
    for text in ("my,precious\n1,2\n3,4", "important text without a line break"):
        other = tmp_path / "other.csv"
        other.write_text(text)
        with pytest.raises(SweepError, match="another sweep|not a result file"):
            counting(other)
        assert other.read_text() == text and CALLS == []
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81")
    with pytest.raises(SweepError, match="not UTF-8"):
        counting(binary)
    assert binary.read_bytes() == b"\xff\xfe\x00\x81"


def test_a_header_cut_mid_write_a_bom_and_a_blank_line_are_read(counting, tmp_path):
    out = tmp_path / "s.csv"
    out.write_text("a,b,rik_ver")  # the sweep was killed while it wrote its header
    counting(out)
    assert len(CALLS) == len(GRID) and rows_of(out)[0] == ["a", "b", "rik_version", "product",
                                                           "half", "status", "reason"]
    out.write_bytes(b"\xef\xbb\xbf" + out.read_bytes() + b"\n")  # as a spreadsheet saves it
    df = counting(out)
    assert CALLS == [] and df.attrs["reused"] == len(GRID)


def test_a_result_file_that_cannot_be_written_is_refused_before_any_cell(counting, tmp_path):
    (tmp_path / "a_file").write_text("")
    with pytest.raises(SweepError, match="cannot write the result file"):
        counting(tmp_path / "a_file" / "s.csv")
    assert CALLS == []


def _serve(reply):
    """A TCP server on a free port of 127.0.0.1 that sends ``reply`` (or nothing) and stays."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(4)

    def accept():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            if reply:
                conn.sendall(reply)

    threading.Thread(target=accept, daemon=True).start()
    return server, f"tcp://127.0.0.1:{server.getsockname()[1]}"


@pytest.mark.parametrize("reply, message", [
    (b"SSH-2.0-OpenSSH_9.6\r\n", "answers, but not as a Dask scheduler"),
    (b"", "no Dask scheduler answers at .* within 1 s"),  # a server that never speaks
])
def test_a_server_that_is_not_a_dask_scheduler_is_an_error_not_a_hang(reply, message):
    server, address = _serve(reply)
    try:  # the deadline is the connect timeout + 1 s
        exc = raised_before_hanging(lambda: run_sweep(
            counting_task, GRID, ("product", "half"), scheduler=address, connect_timeout=1))
    finally:
        server.close()
    assert isinstance(exc, SweepError) and re.search(message, str(exc)), exc


def test_text_where_a_number_belongs_is_a_damaged_file(counting, tmp_path):
    out = tmp_path / "s.csv"
    counting(out)
    rows = rows_of(out)
    rows[3][3] = "abc"  # a product edited by hand (after a, b and rik_version)
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    with pytest.raises(SweepError, match="line 4 has product = 'abc', not a number"):
        counting(out)
    # refused as it was: the cut-off last row is dropped only from a file that is read
    with open(out, "a") as fh:
        fh.write("3,0.1,0.3")
    before = out.read_bytes()
    with pytest.raises(SweepError, match="line 4 has product"):
        counting(out)
    assert out.read_bytes() == before
    with pytest.raises(ValueError, match="not one of the outputs"):
        run_sweep(counting_task, GRID, ("product",), scheduler="inline", text=("records",))


@dataclass(frozen=True)
class Named:
    name: str
    b: float


def named_task(cell):
    return {"product": 2 * cell.b}


@pytest.mark.parametrize("text", ["zz", "nan"])
def test_text_or_nan_in_a_numeric_input_is_a_damaged_file(tmp_path, text):
    out = tmp_path / "s.csv"
    grid = [Named("left", 1.0), Named("right", 2.0), Named("left", 3.0)]
    run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")
    rows = rows_of(out)
    rows[2][1] = text  # b of a row of this sweep, edited by hand: it would match no cell
    with open(out, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    before = out.read_bytes()
    with pytest.raises(SweepError, match=f"s.csv: line 3 has b = '{text}', not a number"):
        run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")
    assert out.read_bytes() == before


def test_rows_of_another_sweep_may_hold_text_where_this_one_has_numbers(tmp_path):
    out = tmp_path / "s.csv"
    # one file, two sweeps: 'name' is text in the first and a number in the second
    first = [Named("auto", 1.0), Named("x", 2.0)]
    run_sweep(named_task, first, ("product",), out=out, scheduler="inline")
    second = [Named(1, 1.0), Named(2.5, 2.0)]
    df = run_sweep(named_task, second, ("product",), out=out, scheduler="inline")
    assert df.attrs == {"computed": 2, "reused": 0} and list(df["product"]) == [2.0, 4.0]
    again = run_sweep(named_task, first, ("product",), out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 2}


def test_text_inputs_and_the_nan_input_of_a_cell_are_read_back(tmp_path):
    out = tmp_path / "s.csv"
    # a column of names, one with a name that reads as a number, and a cell whose b is NaN
    grid = [Named("left", 1.0), Named("1.5", 2.0), Named("right", float("nan"))]
    run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")
    assert [r[:2] for r in rows_of(out)[1:]] == [["left", "1.0"], ["1.5", "2.0"], ["right", ""]]
    again = run_sweep(named_task, grid, ("product",), out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 3}
    assert list(again["product"][:2]) == [2.0, 4.0] and np.isnan(again["product"][2])


def text_task(cell):
    return {"product": cell.a * cell.b, "half": f"{cell.b / 2:.3f} (a note)"}


def test_a_text_output_is_declared_and_text_where_a_number_belongs_fails_its_cell(tmp_path):
    out = tmp_path / "s.csv"
    df = run_sweep(text_task, GRID, ("product", "half"), out=out, scheduler="inline",
                   text=("half",))
    assert (df["status"] == "ok").all() and df.loc[0, "half"] == "0.050 (a note)"
    again = run_sweep(text_task, GRID, ("product", "half"), out=out, scheduler="inline",
                      text=("half",))
    assert again.attrs["reused"] == len(GRID)  # the file it wrote reads back
    undeclared = run_sweep(text_task, GRID, ("product", "half"), scheduler="inline")
    assert (undeclared["status"] == "failed").all()
    assert "half = '0.050 (a note)', not a number" in undeclared.loc[0, "reason"]


@pytest.mark.parametrize("address, message", [
    ("localhost", "cannot connect to localhost: missing port number in address 'localhost'; an "
                  "address is host:port or protocol://"),
    ("tcp://::1:8786", "ipv6 needs brackets"),  # Dask's own hint kept
    ("tcp://127.0.0.1:x", "an address is host:port or protocol://host:port"),
    ("tls://127.0.0.1:1", "cannot connect to tls://127.0.0.1:1"),  # no TLS configured here
    ("tcp://127.0.0.1:99999", "a port is a number from 1 to 65535, not 99999"),
    (":8786", "no host before the port"),
    ("inproc://x", r"over tcp://, tls://, ws://, wss://, not inproc://; a scheduler of this "
                   r"process is reached through its Client \(in Python, scheduler=client\)"),
    ("ucx://127.0.0.1:8786", "over tcp://, tls://, ws://, wss://, not ucx://$"),
])
def test_an_address_dask_cannot_use_is_named(address, message):
    with pytest.raises(SweepError, match=message):
        run_sweep(counting_task, GRID, ("product", "half"), scheduler=address, connect_timeout=1)


FORK_WHILE_LOGGING = r"""
import logging, os, threading, time
from rik.beyond.sweep.cluster import _logging_held_across_forks
guard = _logging_held_across_forks()  # as while a local cluster starts its workers
guard.__enter__()
handler = logging.FileHandler(os.devnull)
logging.getLogger().addHandler(handler)
logging.getLogger().setLevel(logging.INFO)
busy = True
def noise():
    while busy:
        logging.getLogger("noise").info("x" * 200)
for _ in range(2):
    threading.Thread(target=noise, daemon=True).start()
hung = 0
for _ in range(100):
    pid = os.fork()
    if pid == 0:  # the child's first log line, as a forked Dask worker's
        logging.getLogger("child").info("started")
        handler.flush()
        os._exit(0)
    deadline = time.time() + 2
    while not os.waitpid(pid, os.WNOHANG)[0]:
        if time.time() > deadline:
            hung += 1
            os.kill(pid, 9)
            os.waitpid(pid, 0)
            break
        time.sleep(0.001)
busy = False
print(hung)
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_a_process_forked_while_threads_log_does_not_hang():
    # without rik's at-fork hook about a third of these children hang on the log file's own
    # lock, held by a logging thread at the fork (seen as a LocalCluster that never started)
    res = subprocess.run([sys.executable, "-c", FORK_WHILE_LOGGING], capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert int(res.stdout) == 0


# a fork must not wait forever on a handler: one that forwards to another handler (lock order
# against root's), several threads forking at once, and a handler stuck on a full pipe
FORK_HAZARDS = r"""
import logging, logging.handlers, os, sys, threading, time
from rik.beyond.sweep.cluster import _logging_held_across_forks
guard = _logging_held_across_forks()  # kept: the guard ends when it is collected
guard.__enter__()
case = sys.argv[1]
def fork_once():
    pid = os.fork()
    if pid == 0:
        os._exit(0)
    os.waitpid(pid, 0)
def forever(log, text):
    while True:
        log.info(text)
logging.getLogger().setLevel(logging.INFO)
if case == "memory":
    target = logging.FileHandler(os.devnull)
    logging.getLogger().addHandler(target)
    logging.getLogger("buffered").addHandler(
        logging.handlers.MemoryHandler(capacity=1, target=target))
    for _ in range(2):
        threading.Thread(target=forever, args=(logging.getLogger("buffered"), "x" * 100),
                         daemon=True).start()
    for _ in range(100):
        fork_once()
elif case == "threads":
    sys.setswitchinterval(1e-5)
    for name in "abc":
        logging.getLogger(name).addHandler(logging.FileHandler(os.devnull))
    forkers = [threading.Thread(target=lambda: [fork_once() for _ in range(200)])
               for _ in range(4)]
    for t in forkers:
        t.start()
    for t in forkers:
        t.join()
    logger = threading.Thread(target=lambda: [logging.getLogger(n).info("x") for n in "abc"])
    logger.start()
    logger.join(5)
    assert not logger.is_alive(), "a handler lock was left held"
elif case == "own-lock":  # a lock logging's own at-fork hook does not renew: rik's frees it
    class OwnLock(logging.Handler):
        def createLock(self):
            self.lock = threading.Lock()
        def emit(self, record):
            pass
    handler = OwnLock()
    logging.getLogger("own").addHandler(handler)
    for _ in range(3):
        pid = os.fork()
        if pid == 0:
            os._exit(0 if handler.lock.acquire(timeout=2) else 1)
        _, status = os.waitpid(pid, 0)
        assert os.waitstatus_to_exitcode(status) == 0, "the child found the handler locked"
    assert handler.lock.acquire(timeout=2), "the parent's handler lock was left held"
else:  # a handler stuck writing to a pipe nobody reads
    r, w = os.pipe()
    logging.getLogger("stuck").addHandler(logging.StreamHandler(os.fdopen(w, "w")))
    threading.Thread(target=forever, args=(logging.getLogger("stuck"), "x" * 4096),
                     daemon=True).start()
    time.sleep(0.5)  # until the pipe is full
    for _ in range(3):
        fork_once()
print("ok", flush=True)  # os._exit flushes nothing: without this, "ok" is lost unless the
os._exit(0)              # environment says PYTHONUNBUFFERED
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
@pytest.mark.parametrize("case", ["memory", "threads", "stuck", "own-lock"])
def test_a_fork_never_waits_forever_on_a_logging_handler(case):
    res = subprocess.run([sys.executable, "-c", FORK_HAZARDS, case], capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0 and res.stdout.strip() == "ok", res.stderr[-2000:]


def _start_method_and_profile():
    import multiprocessing

    import dask

    return multiprocessing.get_start_method(), dask.config.get("distributed.worker.profile.enabled")


@pytest.mark.slow
def test_two_local_clusters_started_at_once_get_their_own_settings_and_leave_none_behind():
    import dask
    import distributed  # noqa: F401 -- its settings loaded before they are read below

    from rik.beyond.sweep import local_cluster

    before = dask.config.get("distributed.worker.multiprocessing-method")
    seen = {}

    def start(method):
        with local_cluster(1, start_method=method) as client:
            client.wait_for_workers(1)
            seen[method] = list(client.run(_start_method_and_profile).values())

    threads = [threading.Thread(target=start, args=(m,)) for m in ("fork", "spawn")]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=120)
    assert seen == {"fork": [("fork", False)], "spawn": [("spawn", False)]}
    assert dask.config.get("distributed.worker.multiprocessing-method") == before
    assert dask.config.get("distributed.worker.profile.enabled") is True  # Dask's default


@pytest.fixture
def disk_full_after(monkeypatch):
    """The result file's disk fills up after ``rows`` more rows (an OSError, ENOSPC)."""
    from rik.beyond.sweep.result_file import _ResultFile

    budget = [0]
    opened = _ResultFile.open

    class FillingUp:
        def __init__(self, fh):
            self.fh = fh

        def write(self, text):
            if budget[0] <= 0:
                raise OSError(errno.ENOSPC, "No space left on device")
            budget[0] -= 1
            return self.fh.write(text)

        def __getattr__(self, name):
            return getattr(self.fh, name)

    def open_filling_up(self):
        if self._fh is None:
            opened(self)
            self._fh = FillingUp(self._fh)

    def fill_after(rows):
        budget[0] = rows
        monkeypatch.setattr(_ResultFile, "open", open_filling_up)

    return fill_after


def test_a_disk_that_fills_up_mid_sweep_is_one_error_and_a_rerun_computes_the_rest(
        counting, disk_full_after, tmp_path, monkeypatch):
    out = tmp_path / "sweep.csv"
    disk_full_after(5)
    with pytest.raises(SweepError, match=r"cannot write the result file .*sweep.csv: No space "
                                         r"left on device; the rows written before are in it"):
        counting(out)
    assert len(rows_of(out)) == 1 + 5  # the header and the rows the disk took
    monkeypatch.undo()  # room again: the rerun computes only the cells not in the file
    df = counting(out)
    assert len(CALLS) == len(GRID) - 5 and df.attrs["reused"] == 5
    assert len(rows_of(out)) == 1 + len(GRID)


def test_a_disk_that_fills_up_is_one_line_on_the_command_line(disk_full_after, tmp_path,
                                                                capsys):
    out = tmp_path / "map.csv"
    disk_full_after(0)
    code = cli.main(["sweep", "placement", "--robot", "pendulum", "--grid", "1x1", "--levels",
                     "2", "--scheduler", "inline", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert err.startswith(f"rik: error: cannot write the result file {out}: No space left")


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_a_result_file_that_is_not_a_regular_file_is_refused_at_once(kind, tmp_path):
    if kind == "fifo":
        out = tmp_path / "pipe"
        os.mkfifo(out)  # nobody reads it: opening it to write would wait for ever
    else:
        out = Path(os.devnull)
    exc = raised_before_hanging(lambda: run_sweep(counting_task, GRID, ("product", "half"),
                                                  out=out, scheduler="inline"))
    assert isinstance(exc, SweepError)
    assert f"the result file {out} is not a regular file" in str(exc)


def test_a_sweep_refuses_settings_no_cell_could_run_before_any_cell_runs():
    # a bad levels made every cell a failed row with the same reason; a z for the planar
    # pendulum was written into every row and read by none
    from rik.beyond import placement, start

    arm = rik.PlanarPendulum()
    with pytest.raises(rik.OptionError, match="levels must be >= 1"):
        placement.sweep(arm, 1, [0.0], [0.0], levels=0, scheduler="inline")
    with pytest.raises(ValueError, match="the pendulum's task is the plane"):
        placement.sweep(arm, 1, [0.0], [0.0], z=0.5, levels=3, scheduler="inline")
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(rik.OptionError, match="levels must be >= 1"):
        start.start_scan(st.robot, st.path, [st.q0], levels=0, scheduler="inline")


def test_the_book_s_map_centres_keep_every_circle_within_reach_along_the_axes():
    from rik.beyond import placement

    arm = rik.PlanarPendulum()
    grid = placement.centres(arm, placement.MAP_SIDE)
    assert len(grid) == placement.MAP_SIDE and grid[-1] + rik.paper.PATH_RADIUS == arm.reach
    assert np.allclose(grid, -grid[::-1]) and placement.centres(arm, 1).tolist() == [0.0]


# ---------------------------------------------------------------- workers that cannot help
# (a review of sweeps on external clusters): a worker without rik, or with another rik, and a
# cluster whose every worker died mid-sweep
class _Cluster:
    """A `dask scheduler` on 127.0.0.1 and workers started on demand (each in ``cwd``, so that
    the repository is not on its path unless ``pythonpath`` puts it there); all torn down."""

    def __init__(self, cwd):
        self.cwd, self.procs, self.port = cwd, [], free_port()
        self.address = f"tcp://127.0.0.1:{self.port}"
        # the scheduler unpickles the tasks too: it needs this rik, and the tests' own cells
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(map(str, (ROOT / "tests", ROOT)))}
        self.procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
             "--port", str(self.port), "--no-dashboard", "--no-show"], cwd=cwd, env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        wait_for(lambda: _answers(self.port), what="scheduler")

    def worker(self, pythonpath, wait=True):
        env = {**os.environ, "PYTHONPATH": os.pathsep.join(map(str, pythonpath))}
        proc = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", self.address, "--host",
             "127.0.0.1", "--nthreads", "1", "--no-nanny", "--no-dashboard"], cwd=self.cwd,
            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.procs.append(proc)
        if wait:
            from dask.distributed import Client

            with Client(self.address, timeout="30s") as client:
                client.wait_for_workers(len(self.procs) - 1, timeout=120)
        return proc

    def sweep(self, out, cells=400):
        """run_sweep of _slow_task over ``cells`` cells on this cluster, in a thread started
        now: (the thread, its outcome, which gets 'df' or 'error')."""
        outcome = {}

        def run():
            try:
                outcome["df"] = run_sweep(_slow_task, [Cell(a, 1.0) for a in range(cells)],
                                          ("product", "half"), out=out, scheduler=self.address,
                                          connect_timeout=30)
            except BaseException as exc:  # noqa: B902 (reported by the test)
                outcome["error"] = exc

        thread = threading.Thread(target=run, daemon=True)
        thread.start()
        return thread, outcome

    def close(self):
        for p in self.procs:
            p.kill()
            p.wait()


@pytest.mark.slow
def test_a_worker_with_another_rik_stops_the_sweep_with_no_row(tmp_path):
    # another rik's rows went into the file as this rik's (its version column is the
    # client's), and reruns reused them
    other = tmp_path / "other"
    shutil.copytree(ROOT / "rik", other / "rik", ignore=shutil.ignore_patterns("__pycache__"))
    init = other / "rik" / "__init__.py"
    init.write_text(init.read_text().replace(f'__version__ = "{rik.__version__}"',
                                             '__version__ = "9.9.9"'))
    cluster = _Cluster(tmp_path)
    try:
        cluster.worker([other])
        run = subprocess.run([sys.executable, "-m", "rik", "sweep", "placement", "--robot",
                              "pendulum", "--path", "1", "--grid", "4x4", "--out", "map.csv",
                              "--scheduler", cluster.address], capture_output=True, text=True,
                             cwd=tmp_path, timeout=300)
    finally:
        cluster.close()
    assert run.returncode == 2 and run.stderr.count("\n") == 1, run.stderr
    assert run.stderr.startswith("rik: error: a worker of the cluster runs rik 9.9.9, not this "
                                 f"rik, {rik.__version__}: its rows would not be this rik's")
    assert not (tmp_path / "map.csv").exists() or len(rows_of(tmp_path / "map.csv")) <= 1


@pytest.mark.slow
@pytest.mark.parametrize("how", ["killed", "without rik"])
def test_a_cluster_whose_workers_all_died_is_said_and_the_sweep_goes_on_when_one_joins(
        tmp_path, monkeypatch, how):
    # all workers killed, or one that cannot import rik (it dies on its first task): the
    # sweep waited without a word
    from rik.beyond.sweep import SweepWarning, runner

    monkeypatch.setattr(runner, "WATCH_SECONDS", 0.5)
    out = tmp_path / "s.csv"
    cluster = _Cluster(tmp_path)
    path = [ROOT / "tests", ROOT]
    broken = tmp_path / "broken"
    (broken / "rik").mkdir(parents=True)
    (broken / "rik" / "__init__.py").write_text("raise ImportError('no rik here')\n")
    try:
        first = cluster.worker(path if how == "killed" else [ROOT / "tests", broken])
        with pytest.warns(SweepWarning, match="has no workers now") as seen:
            thread, outcome = cluster.sweep(out)
            if how == "killed":
                wait_for(lambda: out.exists() and len(rows_of(out)) > 20, what="first rows")
                first.kill()
            wait_for(lambda: any("no workers now" in str(w.message) for w in seen),
                     timeout=60, what="the warning")
            rows = len(rows_of(out))
            time.sleep(1.0)
            assert len(rows_of(out)) == rows  # nothing ran meanwhile
            cluster.worker(path, wait=False)
            thread.join(timeout=240)
    finally:
        cluster.close()
    assert not thread.is_alive() and "error" not in outcome, outcome.get("error")
    assert outcome["df"]["product"].tolist() == [float(a) for a in range(400)]
    written = rows_of(out)[1:]
    assert len(written) == 400 and len({tuple(r[:2]) for r in written}) == 400


@pytest.mark.slow
def test_a_scheduler_that_stops_answering_is_said_and_the_sweep_goes_on_when_it_does(
        tmp_path, monkeypatch):
    # a stopped scheduler (SIGSTOP) held the sweep without a word: Dask's
    # client.scheduler_info() waits for ever
    from rik.beyond.sweep import SweepWarning, runner

    monkeypatch.setattr(runner, "ANSWER_SECONDS", 1.0)
    monkeypatch.setattr(runner, "WATCH_SECONDS", 1.0)
    out = tmp_path / "s.csv"
    cluster = _Cluster(tmp_path)
    scheduler = cluster.procs[0]
    try:
        cluster.worker([ROOT / "tests", ROOT])
        with pytest.warns(SweepWarning, match="has not answered for 1 s") as seen:
            thread, outcome = cluster.sweep(out)
            wait_for(lambda: out.exists() and len(rows_of(out)) > 20, what="first rows")
            scheduler.send_signal(signal.SIGSTOP)
            try:
                wait_for(lambda: any("has not answered" in str(w.message) for w in seen),
                         timeout=60, what="the warning")
            finally:
                scheduler.send_signal(signal.SIGCONT)
            thread.join(timeout=240)
    finally:
        cluster.close()
    assert not thread.is_alive() and "error" not in outcome, outcome.get("error")
    assert sum("has not answered" in str(w.message) for w in seen) == 1  # said once
    assert outcome["df"]["product"].tolist() == [float(a) for a in range(400)]
    assert len({tuple(r[:2]) for r in rows_of(out)[1:]}) == len(rows_of(out)) - 1 == 400
