"""The runner: the cells not yet in the result file, in groups, on Dask or here; each row
recorded as it comes back."""
from __future__ import annotations

import collections
import contextlib
import math
import os
import uuid
import warnings
from typing import TYPE_CHECKING

import numpy as np

from ... import __version__
from .cluster import CONNECT_TIMEOUT, _check_workers, check_local_workers, connect, local_cluster
from .errors import SweepError, SweepWarning
from .result_file import _ResultFile
from .rows import (STATUS, VERSION_COLUMN, _failed, _is_number, _Layout, _names, _text, _value,
                   cell_inputs, row_texts, run_cell)

if TYPE_CHECKING:  # pandas is imported where a sweep runs: a command that never sweeps
    import pandas as pd  # need not load it

INLINE = "inline"  # scheduler value: run the cells here, one after another, without Dask
INLINE_HINT = (f"scheduler={INLINE!r}", f"--scheduler {INLINE}")  # in Python, on the command line


@contextlib.contextmanager
def _client(scheduler, workers, connect_timeout):
    if scheduler is None:
        with local_cluster(workers) as client:
            yield client
    elif isinstance(scheduler, str):
        with connect(scheduler, connect_timeout) as client:
            yield client
    else:  # a dask.distributed.Client the caller opened and closes
        yield scheduler


def run_sweep(task, cells, outputs, out=None, scheduler=None, workers=None, progress=None,
              connect_timeout=CONNECT_TIMEOUT, text=()) -> pd.DataFrame:
    """``task(cell)`` for every cell, on Dask, each row appended to ``out`` as it comes back.

    Parameters
    ----------
    task : callable
        A module-level function ``cell -> dict`` with the ``outputs`` (missing ones are NaN) and
        optionally ``status`` (default 'ok') and ``reason`` (default '').
    cells : sequence of frozen dataclasses
        The grid, in order; :func:`cell_inputs` says which values identify each.
    outputs : sequence of str
        The task's output columns.
    out : path, optional
        The result CSV. Cells already in it (same inputs, and the same version of rik: each
        row's ``rik_version``, since another version may compute the cell otherwise) are not
        computed again. The sweep
        holds the file's lock while it runs: another sweep on the same file meanwhile raises
        SweepError (where the system has file locks).
    scheduler : None, str or Client
        None: a LocalCluster with ``workers`` processes (default: one per core); an address
        such as ``"tcp://127.0.0.1:8786"``: an existing cluster; a ``distributed.Client``; or
        ``"inline"``: one by one in this process. A cluster of the caller's (address or
        Client) that has no worker yet gets a :class:`SweepWarning`, and the sweep waits for
        one.
    workers : int, optional
        Worker processes of the LocalCluster (default: one per core; at most
        ``WORKERS_PER_CORE`` per core, and never more than there are cells to compute); only
        with ``scheduler=None``, refused with any other.
    progress : callable, optional
        ``progress(done, total)``, counting cells found in ``out`` as done.
    connect_timeout : float
        Seconds to wait for the scheduler at an address.
    text : sequence of str
        The outputs that hold text; every other output is a number (or empty) in each row of
        ``out``, and a row that has text there makes the file damaged (edited by hand), as
        does one with text or 'nan' in an input that is a number in every cell (an empty
        field there is a NaN input, as the file writes one).

    Returns
    -------
    pandas.DataFrame
        One row per cell in grid order: inputs (the last, ``rik_version``), outputs, status,
        reason. ``attrs`` holds ``computed`` and ``reused`` (how many cells were run now and
        found in ``out``).

    Examples
    --------
    >>> from dataclasses import dataclass
    >>> @dataclass(frozen=True)
    ... class Cell:
    ...     x: float
    >>> def square(cell):
    ...     if cell.x < 0:
    ...         raise ValueError("no square of a negative number here")
    ...     return {"y": cell.x ** 2}
    >>> df = run_sweep(square, [Cell(1.0), Cell(2.0), Cell(-1.0)], ("y",), scheduler="inline")
    >>> df["y"].tolist()[:2], df["status"].tolist()
    ([1.0, 4.0], ['ok', 'ok', 'failed'])
    >>> df.loc[2, "reason"]
    'ValueError: no square of a negative number here'
    """
    import pandas as pd

    outputs, text = _names("outputs", outputs), _names("text", text)
    if not (scheduler is None or isinstance(scheduler, str) or hasattr(scheduler, "submit")):
        raise TypeError(f"scheduler must be None, an address, 'inline' or a dask Client; got "
                        f"{scheduler!r}")
    # workers size a local cluster only: with any other scheduler they would go unread
    (check_local_workers if scheduler is None else _check_workers)(workers)
    if workers is not None and scheduler is not None:
        where = ("'inline' runs the cells here, one after another" if scheduler == INLINE
                 else "a cluster at an address or a Client has its own workers")
        raise ValueError(f"workers sizes the local cluster (scheduler=None); {where}")
    cells = list(cells)
    if not cells:
        empty = pd.DataFrame(columns=list(outputs) + list(STATUS))
        empty.attrs.update(computed=0, reused=0)
        return empty
    inputs = [cell_inputs(c) for c in cells]
    names = list(inputs[0])
    for cell, row in zip(cells, inputs):
        if list(row) != names:
            raise ValueError(f"cells of one sweep share their inputs; {cell!r} has {list(row)}")
    if VERSION_COLUMN in names:
        raise ValueError(f"{VERSION_COLUMN!r} is the column the runner writes rik's version in; "
                         "name the cell's input otherwise")
    # a row is a cell's result under the rik that computed it: another version's is no match
    inputs = [{**row, VERSION_COLUMN: __version__} for row in inputs]
    names.append(VERSION_COLUMN)
    clash = [c for c in outputs if c in names or c in STATUS]
    if clash:
        raise ValueError(f"output {clash[0]!r} has the name of a cell input or of the columns "
                         f"{', '.join((*STATUS, VERSION_COLUMN))} the runner writes; name it "
                         "otherwise")
    out_cols = list(outputs) + list(STATUS)
    keys = [tuple(_text(v) for v in row.values()) for row in inputs]
    unknown = [c for c in text if c not in outputs]
    if unknown:
        raise ValueError(f"text names {unknown[0]!r}, which is not one of the outputs")
    # an input that is a number in every cell is one in every row of this sweep in the file
    # too (a row edited by hand would otherwise match no cell and stay there, unnoticed)
    numeric = [c for c in names if all(_is_number(row[c]) for row in inputs)]
    bools = [c for c in names if all(isinstance(row[c], (bool, np.bool_)) for row in inputs)]
    others = [k for k, c in enumerate(names) if c not in numeric and c != VERSION_COLUMN]
    layout = _Layout(names, out_cols, [c for c in outputs if c not in text], numeric,
                     own={tuple(key[k] for k in others) for key in keys}, input_bools=bools)
    match = [layout.match(key) for key in keys]  # as the file's rows are compared with them
    if len(set(match)) != len(match):
        raise ValueError("two cells of the sweep have the same inputs")
    # the result file is this sweep's alone until it ends (closed, its lock released)
    with contextlib.ExitStack() as stack:
        store = _ResultFile(out, layout) if out is not None else None
        if store is not None:
            stack.callback(store.close)
            store.start()
        done = dict(store.done) if store is not None else {}
        todo = [k for k, key in enumerate(match) if key not in done]
        if store is not None and todo:
            store.check_writable()
        total, reused = len(cells), len(cells) - len(todo)
        if progress:
            progress(reused, total)

        finished = [reused]  # cells of this sweep with a row, for the progress display

        def record(k, texts):
            why = layout.damage(list(keys[k]) + texts)
            if why:  # the task gave text for a number output: its cell fails, with the reason
                texts = row_texts(_failed(TypeError(f"the row {why}; name text outputs in "
                                                    "run_sweep(text=...)")), out_cols)
            done[match[k]] = texts
            if store is not None:
                store.append(keys[k], texts)
            finished[0] += 1
            if progress:
                progress(finished[0], total)

        lost = []
        if todo and scheduler == INLINE:
            for k in todo:
                record(k, row_texts(run_cell(task, cells[k]), out_cols))
        elif todo:
            lost = _run_on_dask(task, cells, todo, out_cols, record, scheduler, workers,
                                connect_timeout)
    if lost:
        k, why = min(lost)  # the first lost cell in grid order
        raise SweepError(f"{len(lost)} of {len(todo)} cells could not run on the cluster "
                         f"(first: {cell_inputs(cells[k])}: {why}); the others are "
                         f"{'in ' + str(out) if out else 'lost'}; rerun to compute the rest")
    rows = [{**row, **{c: (t if c in STATUS else _value(t)) for c, t in zip(out_cols, done[key])}}
            for row, key in zip(inputs, match)]
    df = pd.DataFrame(rows, columns=names + out_cols)
    df.attrs.update(computed=len(todo), reused=reused)
    return df


# Dask pays a few milliseconds of scheduling and messaging per task, on the cores the cells
# run on: cheap cells go to the cluster in groups of about this many seconds of work (the
# cost per cell measured on the cells that came back), and the first cells one by one. A
# cell's row reaches the file when its group comes back; a Ctrl-C loses the rows of the
# groups in flight (two per worker thread). ``python -m rik bench --sweep`` measured 0.25,
# 0.5 and 1 s.
GROUP_SECONDS = 0.5
# a group holds at most RAMP times the cells of the largest group that came back, and at most
# MAX_GROUP cells: the cost is estimated from cells already run, and a cheap start (cells out
# of reach) must not send much of a grid in one group
RAMP = 4
MAX_GROUP = 32
SLOTS_SECONDS = 1.0  # how often the runner asks the scheduler how many worker threads it has
# a sweep whose cells have not come back for this long asks whether the cluster can still run
# them: with no worker left (all killed, or dead on a task they could not load), or every one
# paused (its memory full), it would wait, unseen, for one that can
WATCH_SECONDS = 5.0


def run_group(task, cells, columns) -> tuple:
    """(rik_version, [(texts, seconds)]) for the cells of one Dask task, in order: each cell's
    row as the texts the result file holds (:func:`row_texts`), so that any result can be
    sent back, and the version of the rik that computed them (a worker's may not be the
    client's: :func:`_rows_of`).

    A task that raises SystemExit or KeyboardInterrupt fails its cell here, as any other
    exception does: on a worker neither can come from outside (a signal reaches the main
    thread, and the cells run in the executor's), and letting them through would kill the
    worker, again at every retry.
    """
    import time

    rows = []
    for cell in cells:
        t0 = time.perf_counter()
        try:
            result = run_cell(task, cell)
        except (SystemExit, KeyboardInterrupt) as exc:
            result = _failed(exc)
        rows.append((row_texts(result, columns), time.perf_counter() - t0))
    return __version__, rows


def _rows_of(result) -> list:
    """The rows of a group that came back from the cluster (:func:`run_group`); SweepError
    when a worker of another rik computed them: its rows are not this rik's, and the result
    file would hold them as this rik's. (A worker is not asked before: one that is stuck would
    hold up the whole sweep, and one joining later would not be asked.)"""
    if not (isinstance(result, tuple) and len(result) == 2 and isinstance(result[0], str)):
        version = f"an older rik than this one, {__version__} (its rows come without a version)"
    elif result[0] != __version__:
        version = f"rik {result[0]}, not this rik, {__version__}"
    else:
        return result[1]
    raise SweepError(f"a worker of the cluster runs {version}: its rows would not be this "
                     "rik's; give the cluster workers with this rik")


class _Groups:
    """The cells still to submit, cut into groups of about GROUP_SECONDS of work each.

    A cell's cost is the larger of the mean over all cells that came back and the mean over
    the last group (a sweep whose cells get dearer is not judged by its cheap start). A group
    holds at most 1/(2 · slots) of the cells not yet submitted, so that the last groups of a
    sweep are small and the workers finish together (guided self-scheduling). The cells of a
    group the cluster failed come back (:meth:`retry`) and go out one at a time, before the
    rest; the runner runs each alone on the cluster, so that a cell that kills its worker is
    lost alone, not with its group or a cell that shared its worker.
    """

    def __init__(self, todo):
        self.todo, self.start = list(todo), 0
        self.singles = collections.deque()
        self.cells, self.seconds, self.last = 0, 0.0, 0.0
        self.largest = 0  # the largest group that came back

    def finished(self, seconds):
        """A group came back: the seconds each of its cells took."""
        self.cells += len(seconds)
        self.seconds += sum(seconds)
        self.last = sum(seconds) / len(seconds)
        self.largest = max(self.largest, len(seconds))

    def retry(self, group):
        """The cells of a failed group, to run again one at a time."""
        self.singles.extend(group)

    def rest(self) -> list:
        """Every cell not handed out yet; none is handed out after this."""
        rest = list(self.singles) + self.todo[self.start:]
        self.singles.clear()
        self.start = len(self.todo)
        return rest

    def next(self, slots) -> list:
        """The next group (a list of cell indices; empty when none is left)."""
        if self.singles:
            return [self.singles.popleft()]
        left = len(self.todo) - self.start
        if not left:
            return []
        size = 1  # nothing measured yet: one cell, whatever it costs
        if self.cells:
            per_cell = max(self.seconds / self.cells, self.last, 1e-6)
            size = min(int(GROUP_SECONDS / per_cell), RAMP * self.largest, MAX_GROUP,
                       left // (2 * slots))
        size = max(1, size)
        group = self.todo[self.start:self.start + size]
        self.start += size
        return group


def _batches(pending, idle, every=None):
    """The batches of ``pending`` (an ``as_completed``) as they come, as its ``batches()``
    yields them, calling ``idle()`` whenever none has come for ``every`` seconds (default
    WATCH_SECONDS)."""
    import time

    every = WATCH_SECONDS if every is None else every
    quiet = time.monotonic()
    while True:
        batch = pending.next_batch(block=False)
        if batch:
            quiet = time.monotonic()
            yield batch
        elif pending.is_empty():
            return
        else:  # as Dask's own wait for the next result: woken as one comes, or in 0.1 s
            with pending.thread_condition:
                pending.thread_condition.wait(timeout=0.1)
            if time.monotonic() - quiet > every:
                idle()
                quiet = time.monotonic()


CONNECTION_LOST = "the connection to the scheduler was lost"


def _why_lost(why, client) -> str:
    """The reason a task of the sweep was lost: a cancelled one's in words (Dask's exception
    reads 'FutureCancelledError()'), any other exception as its repr."""
    from concurrent.futures import CancelledError

    if not isinstance(why, CancelledError):
        return repr(why)
    if client.status != "running":
        return f"cancelled: {CONNECTION_LOST}"
    reason = getattr(why, "reason", None)
    return f"cancelled by the cluster ({reason})" if reason else "cancelled by the cluster"


NO_WORKERS = "has no workers now (they left, or died on a task)"


# how long the runner waits for the scheduler to answer a question about its workers: Dask's
# client.scheduler_info() waits for ever, and a scheduler that stopped (SIGSTOP, a machine
# swapping) held the sweep without a word
ANSWER_SECONDS = 5.0
SILENT = "the scheduler does not answer"  # what the sweep has said, once


# rik's own folder: a warning of the sweep names the first line outside it, the user's call
_RIK = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))) + os.sep


def _caller_level() -> int:
    """The ``stacklevel`` that names the first frame outside rik (the call of run_sweep, or
    of rik.beyond.placement.sweep, say), for a warning issued by the caller of this."""
    import sys

    frame, level = sys._getframe(2), 2
    while frame is not None and os.path.abspath(frame.f_code.co_filename).startswith(_RIK):
        frame, level = frame.f_back, level + 1
    return level


def _identity(client, n_workers, said):
    """The scheduler's identity (``client.scheduler_info(n_workers)``), or None when it does not
    answer within ANSWER_SECONDS: then a SweepWarning, once per sweep (``said``), and the
    sweep waits for it as for a worker."""
    try:
        return client.sync(client.scheduler.identity, n_workers=n_workers,
                           callback_timeout=ANSWER_SECONDS)
    except TimeoutError:
        if SILENT not in said:
            said.add(SILENT)
            address = getattr(client.scheduler, "address", None) or "the scheduler"
            warnings.warn(f"the scheduler at {address} has not answered for {ANSWER_SECONDS:g} s "
                          "(stopped, or too busy to answer): the sweep waits for it (Ctrl-C "
                          "stops it; a rerun computes only the missing cells)", SweepWarning,
                          stacklevel=_caller_level())
        return None


def _warn_if_stuck(client, said):
    """SweepWarning, once per state in ``said`` (a set), when the cluster has no worker or only
    paused ones: the sweep's cells wait for one that can run them (a worker that cannot import
    rik dies on its first task); or when the scheduler does not answer (:func:`_identity`)."""
    info = _identity(client, -1, said)
    if info is None:
        return
    workers = info.get("workers", {})
    if not workers:
        state = NO_WORKERS
    elif all(w.get("status") == "paused" for w in workers.values()):
        state = "has only paused workers (their memory is full)"
    else:
        return
    if state not in said:
        said.add(state)
        address = getattr(client.scheduler, "address", None) or "the scheduler"
        warnings.warn(f"the cluster at {address} {state}: the sweep waits until one can run its "
                      "cells (Ctrl-C stops it; a rerun computes only the missing cells)",
                      SweepWarning, stacklevel=_caller_level())


def _warn_if_no_workers(client, said):
    """SweepWarning if the cluster has no worker: its cells wait, unseen, for one to join
    (workers not started yet, or started on another scheduler's address); noted in ``said``,
    so that :func:`_warn_if_stuck` does not say it again."""
    info = _identity(client, 0, said)
    if info is not None and not info.get("total_threads"):
        said.add(NO_WORKERS)
        address = getattr(client.scheduler, "address", None) or "the scheduler"
        warnings.warn(f"the cluster at {address} has no workers yet: the sweep waits until "
                      "one joins (Ctrl-C stops it)", SweepWarning, stacklevel=_caller_level())


# The groups go as Dask tasks, not as calls to an actor per worker: on 2 cores a call straight
# to a worker's actor cost ~2.5 ms of CPU against ~10 ms for a task (the scheduler is not in
# the way), and took the 15 x 15 bench's same-work ratio from ~1.04 to ~1.02, but an actor's
# calls run one at a time per worker and Dask does not run them again when the worker dies:
# the runner would be a pool of its own on Dask, and still not level with the plain pool
# (the cluster's start and close alone cost it ~0.08 s more)
def _run_on_dask(task, cells, todo, columns, record, scheduler, workers, connect_timeout):
    """Submit the missing cells in groups, record each cell as its group comes back; return
    the cells the cluster lost, with the reasons."""
    import time

    try:
        from dask.distributed import as_completed
    except ImportError:  # before any cluster or connection: none of them can work
        err = SweepError(f"sweeps on Dask need dask and distributed (pip install 'rik[sweep]'); "
                         f"or use {INLINE_HINT[0]}, which runs the cells here, one by one")
        err.hint = INLINE_HINT  # the command line's spelling
        raise err from None

    lost = []
    tag = uuid.uuid4().hex[:8]
    # a partial or a callable object has no __name__; the key only labels the tasks
    name = getattr(task, "__name__", type(task).__name__)
    groups = _Groups(todo)
    if scheduler is None:  # a local cluster starts no process that would find no cell to run
        workers = min(workers or os.cpu_count() or 1, len(todo))
    with _client(scheduler, workers, connect_timeout) as client:
        said = set()  # what the sweep has said of the cluster's workers
        if scheduler is not None:  # a cluster of the caller's: its workers may be elsewhere
            _warn_if_no_workers(client, said)
        known = {"slots": 1, "at": -math.inf}

        def slots():  # worker threads of the cluster (an external one may still be starting)
            if time.monotonic() - known["at"] > SLOTS_SECONDS:
                info = _identity(client, 0, said)
                if info is not None:  # (else the last count, and the sweep waits for it)
                    known["slots"] = max(1, int(info.get("total_threads", 1)))
                known["at"] = time.monotonic()
            return known["slots"]

        futures = {}  # future -> the cells of its group
        alone = set()  # futures of retried cells, each the only task of this sweep running

        def submit():  # two groups per worker thread in flight: none waits for the client
            if client.status != "running":  # the scheduler went away: nothing more can run
                return
            n = slots()
            while len(futures) < 2 * n and not alone:
                if groups.singles and futures:  # a retried cell runs alone: once the groups
                    return  # in flight are back, no other cell shares a worker with it
                retried = bool(groups.singles)
                group = groups.next(n)
                if not group:
                    return
                key = f"rik-{name}-{tag}-{group[0]}-{len(group)}"
                fut = client.submit(run_group, task, [cells[k] for k in group], columns,
                                    key=key, pure=False)
                futures[fut] = group
                pending.add(fut)
                if retried:
                    alone.add(fut)

        pending = as_completed([], with_results=True, raise_errors=False, loop=client.loop)
        try:
            submit()
            for batch in _batches(pending, lambda: _warn_if_stuck(client, said)):
                for fut, result in batch:
                    group = futures.pop(fut)
                    if fut.status == "finished":
                        result = _rows_of(result)
                        groups.finished([seconds for _, seconds in result])
                        for k, (row, _) in zip(group, result, strict=True):
                            record(k, row)
                    elif client.status == "running" and fut not in alone:
                        # run_group turns a cell's exception into a row, so the cluster failed
                        # or dropped the task itself (after Dask's own retries): a cell killed
                        # its worker, or the task shared a worker with one that did. Its cells
                        # run again one at a time, alone, so that only the culprit is lost
                        groups.retry(group)
                    else:  # a cell that the cluster failed while it ran alone, or no scheduler
                        why = result[1] if isinstance(result, tuple) else result
                        lost += [(k, _why_lost(why, client)) for k in group]
                    alone.discard(fut)
                    fut.release()
                submit()
            lost += [(k, f"not run: {CONNECTION_LOST}") for k in groups.rest()]
        finally:
            for fut in futures:  # interrupted: leave nothing queued on a shared cluster
                fut.cancel()
    return lost
