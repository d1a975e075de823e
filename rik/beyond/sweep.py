"""One runner for every sweep in rik: one call of ``task`` per grid cell, on Dask, resumable.

A *sweep* maps a module-level function ``task(cell) -> dict`` over *cells*, small frozen
dataclasses that carry everything a cell needs (robot, path, settings) and say which of their
values identify them (:func:`cell_inputs`). The cells run on ``dask.distributed``: by default
a :class:`~distributed.LocalCluster` of one single-threaded worker process per core, or an
existing cluster given by its scheduler's address. Dask pays a few milliseconds per task, so
cheap cells travel in groups: one Dask task runs about ``GROUP_SECONDS`` of cells, at most
``MAX_GROUP`` (their cost measured on the cells that came back; the first cells go one by
one). Every finished cell is appended to the result file (CSV: the cell's inputs, the task's
outputs, ``status`` and ``reason``) as its group comes back, so a rerun with the same file
computes only the cells that are not in it yet. A task that fails gives a row with its reason
instead of stopping the sweep; a worker that dies has its groups rescheduled by Dask, and the
cells of a group the cluster gives up on run again one at a time, each alone on the cluster,
so that only a cell that kills its worker every time is lost (and named).

Dask is an optional dependency (``pip install rik[sweep]``); ``scheduler="inline"`` runs the
cells one by one in this process, without it.
"""
from __future__ import annotations

import collections
import contextlib
import csv
import dataclasses
import io
import logging
import math
import os
import signal
import stat
import threading
import uuid
import weakref
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pandas is imported where a sweep runs: a command that never sweeps
    import pandas as pd  # need not load it

INLINE = "inline"  # scheduler value: run the cells here, one after another, without Dask
CONNECT_TIMEOUT = 3.0  # seconds to wait for an existing scheduler before giving up
STATUS = ("status", "reason")


class SweepError(RuntimeError):
    """A sweep that cannot run or finish: no scheduler, another sweep's file, lost cells."""


def _names(what, names) -> list:
    """Column names given as a sequence of strings (a single string is not split into letters)."""
    if isinstance(names, str) or not all(isinstance(n, str) for n in names):
        raise TypeError(f"{what} must be a sequence of column names, e.g. ('length_deg',); got "
                        f"{names!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"{what} names a column twice: {list(names)}")
    return list(names)


def cell_inputs(cell) -> dict:
    """The values that identify ``cell`` in the result file (column name -> scalar).

    A cell class may define ``inputs()``; otherwise every dataclass field must be a scalar
    (str, int, float, bool) and all of them are used.
    """
    if hasattr(cell, "inputs"):
        return dict(cell.inputs())
    if not dataclasses.is_dataclass(cell) or isinstance(cell, type):
        raise TypeError(f"a sweep cell is a dataclass instance (or has inputs()), not {cell!r}")
    values = {f.name: getattr(cell, f.name) for f in dataclasses.fields(cell)}
    bad = [k for k, v in values.items() if not isinstance(v, (str, int, float, bool, np.number))]
    if bad:
        raise TypeError(f"{type(cell).__name__}: field {bad[0]!r} is not a scalar; "
                        "define inputs() to say which values identify the cell")
    return values


def _text(value) -> str:
    """How a value is written to the result file (floats exactly, NaN as an empty field)."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        return "" if math.isnan(value) else repr(float(value))
    # one line per row: a reason's line breaks would make the file hard to read back
    return "" if value is None else " ".join(str(value).splitlines())


def _value(text: str):
    """An output read back from the file: a float where it is a number, else the text."""
    if text == "":
        return float("nan")
    try:
        return float(text)
    except ValueError:
        return text


def run_cell(task, cell) -> dict:
    """``task(cell)`` with ``status``/``reason`` filled in; an exception becomes a failed row."""
    try:
        out = dict(task(cell))
    except Exception as exc:  # noqa: BLE001 - a failing cell is a row, not an abort
        return _failed(exc)
    out.setdefault("status", "ok")
    out.setdefault("reason", "")
    return out


def _failed(exc) -> dict:
    return {"status": "failed", "reason": f"{type(exc).__name__}: {exc}"}


def row_texts(result, columns) -> list:
    """A task's result as the texts of its row in the result file, in ``columns`` order; a
    result with a value the row has no column for fails its cell (it would be lost unseen)."""
    extra = [k for k in result if k not in columns]
    if extra:
        return row_texts(_failed(TypeError(
            f"the task returned {', '.join(map(repr, extra))}, not among the sweep's outputs "
            f"({', '.join(c for c in columns if c not in STATUS)}); name "
            f"{'it' if len(extra) == 1 else 'them'} in run_sweep(outputs=...)")), columns)
    try:
        return [_text(result.get(c, float("nan"))) for c in columns]
    except Exception as exc:  # noqa: BLE001 - an output that cannot be written fails its cell
        return row_texts(_failed(exc), columns)


def _number_key(text: str) -> str:
    """A number's text as cells and rows are matched by: a whole number as its digits (exact,
    however large: 6, 6.0 and 6e0 alike), any other by its float; other text as it is."""
    if text == "" or "_" in text:  # NaN, or no number ('1_0' is 10 to int and float)
        return text
    try:
        return str(int(text))
    except ValueError:
        pass
    try:
        value = float(text)
    except (ValueError, OverflowError):
        return text
    if value.is_integer():  # a whole float is an exact integer: 1e+16 is 10000000000000000
        return str(int(value))  # (and -0.0 is 0)
    return repr(value)


def _is_number(value) -> bool:
    """Whether a cell's input is a number (written as one by :func:`_text`; a bool is not)."""
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))


class _Layout:
    """The columns of a sweep's rows: inputs, then outputs; which of them are numbers.

    ``numbers`` names the outputs that hold a number (or nothing, or NaN) in each row.
    ``input_numbers`` names the inputs that are a number in every cell of this sweep: in a
    row of this sweep (its other inputs, the text ones, those of one of its cells: ``own``)
    each holds one as :func:`_text` writes it (never 'nan'; empty for NaN). A row of another
    sweep kept in the same file may hold anything there.
    """

    def __init__(self, inputs, outputs, numbers=(), input_numbers=(), own=(), input_bools=()):
        self.columns, self.n_in = list(inputs) + list(outputs), len(inputs)
        self.numbers = [self.columns.index(c) for c in numbers]
        self.input_numbers = [self.columns.index(c) for c in input_numbers]
        self.input_bools = [self.columns.index(c) for c in input_bools]
        self.others = [j for j in range(self.n_in) if j not in self.input_numbers]
        # the other inputs' texts of this sweep's cells, as rows are matched (match)
        words = [k for k, j in enumerate(self.others) if j in self.input_bools]
        self.own = {tuple(t.strip().lower() if k in words else t for k, t in enumerate(o))
                    for o in own}

    def match(self, key) -> tuple:
        """The inputs of a row (texts) as a cell's are compared with them: a number input by its
        value and a yes/no one by its word, so that a file saved again by a spreadsheet ('0'
        for 0.0, 'TRUE' for True) still matches."""
        key = list(key)
        for j in self.input_numbers:
            key[j] = _number_key(key[j])
        for j in self.input_bools:
            key[j] = key[j].strip().lower()
        return tuple(key)

    def damage(self, row) -> str:
        """What is wrong with a row of texts ('' when nothing): its length, or text where a
        number belongs."""
        if len(row) != len(self.columns):
            return f"has {len(row)} fields, not {len(self.columns)}"
        # with no text input, a row of this sweep cannot be told from another's: none is
        key = self.match(row[: self.n_in])
        mine = bool(self.others) and tuple(key[j] for j in self.others) in self.own
        for j in self.numbers + (self.input_numbers if mine else []):
            value = _value(row[j])
            if not isinstance(value, float) or (j < self.n_in
                                                and row[j].strip().lower() == "nan"):
                return f"has {self.columns[j]} = {row[j]!r}, not a number"
        return ""


# the result files this process's sweeps hold locked: a forked child closes its copies as
# it starts, before any code of its own (a worker of a local cluster, forked while the file
# is locked, would otherwise keep the lock for as long as it lives; closing a copy leaves the
# parent's lock as it is). A fork waits while a sweep opens and registers its file, or
# closes it, so that no child gets a copy that is not registered; re-entrant, for a fork
# from a signal handler of the thread that holds it
_tracked = weakref.WeakSet()
_tracking = threading.RLock()
_fork_waits = set()  # threads whose fork has (or is taking) _tracking


class _ResultFile:
    """The append-only CSV of one sweep: header once, one flushed row per finished cell.

    From :meth:`start` to :meth:`close` the sweep holds the file's lock (an exclusive
    ``flock``): a second sweep on the same file meanwhile is refused (it would compute the
    same cells again and write each twice, and two new files' headers could interleave).
    Where the system has no such locks (Windows, some network file systems), and for what is
    not a regular file, the file is used without one.
    """

    def __init__(self, path, layout):
        self.path, self.layout = Path(path), layout
        if str(path) == "":
            raise SweepError("the result file's name is empty")
        if self.path.is_dir():
            raise SweepError(f"the result file {str(path)!r} is a folder, not a file")
        self.columns, self.n_in = layout.columns, layout.n_in
        self.done = {}  # inputs as compared (_Layout.match) -> output texts
        self._fh = None
        self._lock, self._created = None, False  # a file object: closed if dropped unclosed

    def start(self):
        """Take the file's lock and read the cells it holds (call :meth:`close` after)."""
        self._take_lock()
        if self.path.exists() and self.path.stat().st_size:
            self._read()

    def _take_lock(self):
        try:
            import fcntl
        except ImportError:  # no advisory locks on this system: the file is used without one
            return
        for _ in range(10):  # again if the file was removed or replaced while it was locked
            with _tracking:
                self._lock = self._open_for_lock()
                if self._lock is None:  # cannot be opened: check_writable or _read says why
                    return
                _tracked.add(self)
            try:
                fcntl.flock(self._lock.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                self._release()
                raise SweepError(f"another sweep is writing {self.path} now; wait until it "
                                 "ends (a rerun then computes only the cells it has not), or "
                                 "choose another file") from None
            except OSError:  # a file system without locks: as if there were none
                self._release(remove=True)
                return
            if self._names(self._lock):
                return
            self._release()  # the sweep before this one removed the empty file it had made

    def _open(self, flags):
        """The file as an unbuffered file object on a descriptor opened with ``flags``, never
        waiting (a FIFO's open would wait for its other end); ValueError for what is not a
        regular file (a FIFO, a device). The descriptor is a file object's at once: one left
        behind by a Ctrl-C is closed with it."""
        fh = open(self.path, "rb", buffering=0,  # noqa: SIM115 -- closed by _release
                  opener=lambda path, _: os.open(path, flags | os.O_NONBLOCK, 0o666))
        if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):
            fh.close()
            raise ValueError(f"{self.path} is not a regular file")
        return fh

    def _open_for_lock(self):
        """The file to lock (created if new), or None where it cannot be opened or is not a
        regular file: check_writable or the reading then say what is wrong, as without a
        lock."""
        try:
            return self._open(os.O_RDWR)
        except FileNotFoundError:
            pass
        except PermissionError:  # a file that can only be read takes the lock all the same
            with contextlib.suppress(OSError, ValueError):
                return self._open(os.O_RDONLY)
            return None
        except (OSError, ValueError):
            return None
        try:  # a new file, created now so that it can be locked; removed if left empty
            fh = self._open(os.O_RDWR | os.O_CREAT | os.O_EXCL)
        except FileExistsError:  # another sweep created it a moment ago (or a dangling link)
            with contextlib.suppress(OSError, ValueError):
                return self._open(os.O_RDWR)
            return None
        except (OSError, ValueError):  # a folder that cannot be written (or is missing)
            return None
        self._created = True
        return fh

    def _names(self, fh) -> bool:
        """Whether the file's name still names the file ``fh`` is open on."""
        try:
            return os.path.samestat(os.fstat(fh.fileno()), os.stat(self.path))
        except OSError:
            return False

    def _release(self, remove=False):
        """Release the lock; with ``remove``, the file this sweep created if it is empty."""
        with _tracking:  # no fork while the descriptor is being closed: a child would keep it
            fh = self._lock
            if fh is None:
                return
            try:
                if (remove and self._created and self._names(fh)
                        and os.fstat(fh.fileno()).st_size == 0):
                    self.path.unlink()
            except OSError:
                pass
            finally:
                try:
                    fh.close()  # first: after a Ctrl-C here the garbage collector closes it
                finally:
                    self._lock, self._created = None, False
                    _tracked.discard(self)

    def _forget_in_child(self):
        """In a forked child: close its copy of the lock, which stays the parent's."""
        fh, self._lock = self._lock, None
        if fh is not None:
            fh.close()

    def _read(self):
        raw = self.path.read_bytes()
        try:
            text = raw.decode("utf-8-sig")  # a BOM from a spreadsheet is not part of a name
        except UnicodeDecodeError:
            raise SweepError(f"{self.path} is not a text file (not UTF-8), so not a result "
                             "file of rik's; choose another file") from None
        header = self._header()
        if "\n" not in text:  # no whole line: this sweep's header cut off mid-write, or not ours
            if not header.startswith(text):
                raise SweepError(f"{self.path} is not a result file of this sweep (it does not "
                                 f"start with the header {header.strip()}); choose another file")
            self.path.write_bytes(b"")
            return
        first = next(csv.reader([text[: text.index("\n")]]), [])
        if first != self.columns:  # checked before anything is changed in the file
            raise SweepError(f"{self.path} holds another sweep (columns {', '.join(first)}; "
                             f"this one writes {', '.join(self.columns)}); choose another file")
        cut = not text.endswith("\n")  # the last row was cut off mid-write
        rows = list(csv.reader(io.StringIO(text[: text.rfind("\n") + 1], newline="")))
        for n, row in enumerate(rows[1:], 2):
            if not row:  # a blank line, as an editor may leave at the end
                continue
            why = self.layout.damage(row)
            if why:
                raise SweepError(f"{self.path}: line {n} {why}; the file is damaged")
            self.done.setdefault(self.layout.match(row[: self.n_in]), row[self.n_in:])
        if cut:  # only once every whole row has been read: a refused file is left as it was
            self.path.write_bytes(raw[: raw.rfind(b"\n") + 1])

    def _header(self) -> str:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(self.columns)
        return buf.getvalue()

    def check_writable(self):
        """Refuse, before any cell runs, a file that cannot be written; leave nothing behind."""
        try:
            if self.path.exists():
                open(self.path, "a").close()  # noqa: SIM115 -- appending nothing changes nothing
            else:
                open(self.path, "x").close()  # noqa: SIM115
                self.path.unlink()
        except OSError as exc:
            raise SweepError(f"cannot write the result file {self.path}: "
                             f"{exc.strerror or exc}") from None

    def open(self):
        """Open the file for appending, with the header first if it is new."""
        if self._fh is None:
            new = not self.path.exists() or self.path.stat().st_size == 0
            self._fh = open(self.path, "a", newline="")  # noqa: SIM115 -- open across appends
            if new:
                self._fh.write(self._header())

    def append(self, key, outputs):
        self.open()
        csv.writer(self._fh, lineterminator="\n").writerow(list(key) + outputs)
        self._fh.flush()  # a row on disk is a cell that is never computed again
        self.done[self.layout.match(key)] = outputs

    def close(self):
        """Close the file and release its lock; a file this sweep created and left empty (no
        cell finished) is removed."""
        try:
            if self._fh is not None:
                fh, self._fh = self._fh, None
                fh.close()
        finally:
            self._release(remove=True)


def default_start_method() -> str:
    """How :func:`local_cluster` starts its workers: 'fork' on Linux before Python 3.12, else
    'spawn' (Dask's default).

    A forked worker starts as a copy of this process, with numpy, scipy and rik already
    imported: a cluster starts in well under 0.1 s instead of about 1 s of imports in every
    worker, which on a sweep of cheap cells is a large part of the difference between the
    runner and a plain process pool (``python -m rik bench --sweep``). Forking a process that
    has threads is safe only while none of them holds a lock the child needs. At the fork
    Dask's own threads (its event loop, the thread that starts the process, queue feeders)
    and, in a notebook, the kernel's (IOPub, heartbeat, control, history) are running; the
    child uses none of their locks: it starts an event loop of its own and runs the cells.
    The one lock it does share, that of a log file a thread may be writing at that moment,
    is kept free across the fork (:func:`_logging_held_across_forks`).
    On macOS forking such a process is unsafe, and Python 3.12 warns about it: there the
    workers are spawned. A worker that Dask restarts later (after a crash) is spawned too.
    """
    import sys

    return "fork" if sys.platform == "linux" and sys.version_info < (3, 12) else "spawn"


def _logging_handlers() -> list:
    """Every handler attached to a logger of this process (root and named loggers)."""
    for _ in range(10):  # another thread may be creating a logger meanwhile
        try:
            named = list(logging.Logger.manager.loggerDict.values())
            break
        except RuntimeError:  # the dictionary changed size while it was copied
            continue
    else:
        named = []
    loggers = [logging.getLogger()] + [lg for lg in named if isinstance(lg, logging.Logger)]
    return list({id(h): h for lg in loggers for h in lg.handlers}.values())


# While a local cluster forks its workers, a fork waits (at most this long per handler) until
# no thread of this process is writing a log record
HOLD_SECONDS = 2.0
_starting = [0]  # local clusters starting now, in any thread
_starting_lock = threading.Lock()
_held = {}  # thread ident -> the handler locks that thread took before its fork


def _before_fork():
    _fork_waits.add(threading.get_ident())  # first: a Ctrl-C may end the wait below
    _tracking.acquire()  # no sweep is halfway through locking its result file at the fork
    if not _starting[0]:
        return
    taken = []
    # a handler that passes records on (a MemoryHandler's target) takes its target's lock
    # inside its own: take them in that order too; a wait is bounded all the same (an
    # unknown forwarding, a handler stuck on a full pipe), and a handler that stays busy is
    # passed over
    handlers = sorted(_logging_handlers(), key=lambda h: getattr(h, "target", None) is None)
    for handler in handlers:
        lock = getattr(handler, "lock", None)
        if lock is not None and lock.acquire(timeout=HOLD_SECONDS):
            taken.append(lock)
    _held[threading.get_ident()] = taken


def _after_fork_in_parent():
    for lock in reversed(_held.pop(threading.get_ident(), [])):
        lock.release()
    if threading.get_ident() in _fork_waits:
        _fork_waits.discard(threading.get_ident())
        with contextlib.suppress(RuntimeError):  # not taken: its wait was interrupted
            _tracking.release()


def _after_fork_in_child():
    global _one_start, _tracking
    # a worker forked while its cluster starts: the lock of local_cluster's start is held by
    # the parent's thread, never by the child's; the child starts clusters of its own freely
    _one_start = threading.Lock()
    # logging's own hook has given the child new handler locks already; one it has not is
    # still held by this thread (the one that forked), and is released here
    for lock in reversed(_held.pop(threading.get_ident(), [])):
        with contextlib.suppress(RuntimeError):
            lock.release()
    _held.clear()
    _tracking = threading.RLock()  # held by the parent's thread at the fork
    _fork_waits.clear()
    for store in list(_tracked):  # the parent's sweeps' result files: their locks stay theirs
        store._forget_in_child()


@contextlib.contextmanager
def _logging_held_across_forks():
    """While the block runs, every fork of this process first takes the logging handlers'
    locks (each for at most HOLD_SECONDS) and releases them after.

    Python's logging gives a forked child fresh handler locks, but not the locks of the files
    those handlers write to: a worker forked while another thread was in the middle of
    writing a record (two nannies start their workers from two threads, and pytest's file
    handler takes every record) hangs at its first log line. :func:`local_cluster` starts its
    workers inside this block; other forks of the process are left alone.
    """
    with _starting_lock:
        _starting[0] += 1
    try:
        yield
    finally:
        with _starting_lock:
            _starting[0] -= 1


if hasattr(os, "register_at_fork"):
    os.register_at_fork(before=_before_fork, after_in_parent=_after_fork_in_parent,
                        after_in_child=_after_fork_in_child)


_one_start = threading.Lock()

# How often a starting nanny looks for its worker's "I am up" message. Dask's nanny looks
# every 50 ms (distributed.nanny.WorkerProcess._init_msg_interval), a sleep that was ~35 ms
# of a local cluster's ~90 ms start on 2 cores (``python -m rik bench --sweep``)
START_POLL_SECONDS = 0.005


@contextlib.contextmanager
def _nannies_poll_quickly():
    """While the block runs, Dask's nannies poll their starting workers every
    START_POLL_SECONDS instead of every 50 ms; the setting is Dask's own class attribute,
    restored after (a worker Dask restarts later is polled at its pace: its start takes a
    second or more). A Dask without the attribute is left as it is."""
    from distributed.nanny import WorkerProcess

    name = "_init_msg_interval"
    old = WorkerProcess.__dict__.get(name)
    if not isinstance(old, (int, float)):
        yield
        return
    setattr(WorkerProcess, name, min(old, START_POLL_SECONDS))
    try:
        yield
    finally:
        setattr(WorkerProcess, name, old)


@contextlib.contextmanager
def _ctrl_c_held():
    """While the block runs, a Ctrl-C is held (yields the list it lands in), a second one not.

    A Ctrl-C while a local cluster starts left the start running on Dask's event loop, out
    of this thread's hands: its settings undone half-way (a worker spawned, not forked, and
    failing) and, at exit, tracebacks from Dask's own clean-up of a cluster still starting.
    Held, it is acted on once the start is over (a second Ctrl-C interrupts a start that
    hangs). Only in the main thread, and only where Ctrl-C raises KeyboardInterrupt (Python's
    own handler): a handler of the program's own is left alone.
    """
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        yield []
        return
    held = []

    def hold(signum, frame):
        if held:
            raise KeyboardInterrupt
        held.append(signum)

    signal.signal(signal.SIGINT, hold)
    try:
        yield held
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)


# A local cluster's processes share this machine's cores: beyond a few per core they only
# add start-up time and memory (each ~100 MB), and a slip of the finger (500 for 5) would
# take minutes to start; a larger cluster is one at an address (run_sweep(scheduler=...))
WORKERS_PER_CORE = 4


def _check_workers(workers):
    if workers is not None and (isinstance(workers, bool)
                                or not isinstance(workers, (int, np.integer)) or workers < 1):
        raise ValueError(f"workers must be a whole number of processes, at least 1; got "
                         f"{workers!r}")


def check_local_workers(workers):
    """ValueError unless ``workers`` (None: one per core) is a number of processes a local
    cluster on this machine may start: a whole number from 1 to WORKERS_PER_CORE per core."""
    _check_workers(workers)
    if workers is None:
        return
    cores = os.cpu_count() or 1
    if workers > WORKERS_PER_CORE * cores:
        raise ValueError(f"{workers} worker processes on {cores} cores: a local cluster starts "
                         f"at most {WORKERS_PER_CORE * cores} ({WORKERS_PER_CORE} per core); "
                         "for more, start a Dask cluster and give its scheduler's address")


def local_cluster(workers=None, quiet=True, start_method=None):
    """A Dask client with its own LocalCluster: ``workers`` single-threaded processes (default:
    one per core), listening on 127.0.0.1 only, without a dashboard.

    ``start_method`` ('fork', 'spawn' or 'forkserver') says how the worker processes start;
    by default :func:`default_start_method`. Use it as a context manager, or pass it to
    several sweeps (``scheduler=client``) and call ``client.close()`` at the end; closing the
    client stops the cluster's processes. A script that starts a local cluster must guard its
    top level with ``if __name__ == "__main__":``: spawned workers import the main module, and
    a worker that Dask restarts after a crash is always spawned (forking this process at an
    arbitrary moment, with its threads holding locks, is not safe). A Ctrl-C while the
    cluster starts takes effect when the start is over: the cluster is closed and
    KeyboardInterrupt raised (a second Ctrl-C raises it at once).
    """
    import dask
    from dask.distributed import Client

    check_local_workers(workers)
    n = workers or os.cpu_count() or 1
    method = start_method or default_start_method()
    # shutting down after a Ctrl-C logs harmless errors; lost cells are reported by run_sweep
    level = logging.CRITICAL if quiet else logging.WARNING
    # no dashboard; the scheduler's small HTTP server on a free port of 127.0.0.1
    http = {"dashboard": False, "dashboard_address": "127.0.0.1:0"}
    # Each process of the cluster wakes up for its own monitors, on the cores the cells run
    # on (``python -m rik bench --sweep`` measures the difference): the workers' statistical
    # profiler samples the task's stack 100 times a second, for a dashboard there is none of;
    # the event loops' responsiveness check runs every 20 ms, the system monitor (CPU and
    # memory figures for the dashboard) every 0.5 s: once a second and every 5 s here. No
    # memory limit (memory_limit=0), as in a plain process pool: the memory manager polls
    # each worker's size ten times a second, in the worker and in its nanny.
    settings = {"distributed.worker.profile.enabled": False,
                "distributed.admin.tick.interval": "1s",
                "distributed.admin.system-monitor.interval": "5s",
                "distributed.worker.multiprocessing-method": method}
    # one start at a time: dask.config.set changes the process's settings, and two starts in
    # two threads would undo each other's (a start method not honoured, settings left behind)
    with _one_start, dask.config.set(settings), _logging_held_across_forks(), \
            _nannies_poll_quickly(), _ctrl_c_held() as ctrl_c:
        client = Client(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                        dashboard_address=None, scheduler_kwargs=http, silence_logs=level,
                        memory_limit=0, preload=[__name__])
    if ctrl_c:  # a Ctrl-C during the start: the cluster closes first
        client.close()
        raise KeyboardInterrupt
    return client


def dask_setup(worker):
    """Run by each worker of :func:`local_cluster` as it starts (Dask's preload hook).

    Ctrl-C reaches the whole process group; only the client should act on it (by closing the
    cluster), not every worker with a traceback of its own.
    """
    with contextlib.suppress(ValueError):  # not in the main thread: nothing to do
        signal.signal(signal.SIGINT, signal.SIG_IGN)


def _ask_scheduler(address, timeout):
    """SweepError unless a Dask scheduler answers at ``address`` within ``timeout`` seconds.

    Dask's client bounds the connection, not the talk after it: a server of another kind (a
    dashboard's HTTP port, say) would keep it waiting. This asks for the identity over a
    connection of its own, in a thread with its own event loop (a notebook runs one already),
    and gives up at the deadline.
    """
    import asyncio
    import threading

    from distributed.comm import connect as open_comm
    from distributed.security import Security

    # the TLS settings of Dask's configuration, as the client itself will use them
    tls = Security().get_connection_args("client")

    async def identity():
        comm = await open_comm(address, timeout=timeout, **tls)
        try:
            await comm.write({"op": "identity", "reply": True})
            return await comm.read()
        finally:
            comm.abort()

    outcome = {}

    def ask():
        try:
            outcome["reply"] = asyncio.run(asyncio.wait_for(identity(), timeout))
        except BaseException as exc:  # noqa: BLE001 - reported below, in the caller's thread
            outcome["error"] = exc

    thread = threading.Thread(target=ask, name="rik-ask-scheduler", daemon=True)
    thread.start()
    thread.join(timeout + 1.0)
    error, reply = outcome.get("error"), outcome.get("reply")
    if isinstance(error, (TypeError, ValueError)):  # before any connection: the address
        raise SweepError(f"cannot connect to {address}: {error}") from None
    if "reply" not in outcome and (error is None or isinstance(error, (OSError, TimeoutError))):
        why = f" ({type(error).__name__})" if error is not None else ""
        raise SweepError(f"no Dask scheduler answers at {address} within {timeout:g} s{why}")
    if not (isinstance(reply, dict) and "workers" in reply and "address" in reply):
        raise SweepError(f"{address} answers, but not as a Dask scheduler (it sent "
                         f"{'something that is not a Dask message' if error else 'another reply'})")


@contextlib.contextmanager
def connect(address, timeout=CONNECT_TIMEOUT):
    """A Dask client on the running scheduler at ``address``; SweepError if none answers soon."""
    import dask
    from dask.distributed import Client

    _ask_scheduler(address, timeout)
    with dask.config.set({"distributed.comm.timeouts.connect": f"{timeout}s"}):
        try:
            client = Client(address, timeout=f"{timeout}s")
        except (OSError, TimeoutError, ValueError) as exc:
            raise SweepError(f"no Dask scheduler answers at {address} within {timeout:g} s "
                             f"({type(exc).__name__})") from None
    with client:
        yield client


@contextlib.contextmanager
def _client(scheduler, workers, connect_timeout):
    if scheduler is None:
        try:
            with local_cluster(workers) as client:
                yield client
        except ImportError:
            raise SweepError("sweeps on Dask need dask and distributed "
                             "(pip install rik[sweep]); or use scheduler='inline'") from None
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
        The result CSV. Cells already in it (same inputs) are not computed again. The sweep
        holds the file's lock while it runs: another sweep on the same file meanwhile raises
        SweepError (where the system has file locks).
    scheduler : None, str or Client
        None: a LocalCluster with ``workers`` processes (default: one per core); an address
        such as ``"tcp://127.0.0.1:8786"``: an existing cluster; a ``distributed.Client``; or
        ``"inline"``: one by one in this process.
    workers : int, optional
        Worker processes of the LocalCluster (default: one per core; at most
        ``WORKERS_PER_CORE`` per core, and never more than there are cells to compute).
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
        One row per cell in grid order: inputs, outputs, status, reason. ``attrs`` holds
        ``computed`` and ``reused`` (how many cells were run now and found in ``out``).
    """
    import pandas as pd

    outputs, text = _names("outputs", outputs), _names("text", text)
    # workers size a local cluster only: elsewhere they are only checked to be a number
    (check_local_workers if scheduler is None else _check_workers)(workers)
    if not (scheduler is None or isinstance(scheduler, str) or hasattr(scheduler, "submit")):
        raise TypeError(f"scheduler must be None, an address, 'inline' or a dask Client; got "
                        f"{scheduler!r}")
    cells = list(cells)
    if not cells:
        empty = pd.DataFrame(columns=list(outputs) + list(STATUS))
        empty.attrs.update(computed=0, reused=0)
        return empty
    inputs = [cell_inputs(c) for c in cells]
    names = list(inputs[0]) if inputs else []
    for cell, row in zip(cells, inputs):
        if list(row) != names:
            raise ValueError(f"cells of one sweep share their inputs; {cell!r} has {list(row)}")
    clash = [c for c in outputs if c in names or c in STATUS]
    if clash:
        raise ValueError(f"output {clash[0]!r} has the name of a cell input or of the columns "
                         f"{', '.join(STATUS)} the runner writes; name it otherwise")
    out_cols = list(outputs) + list(STATUS)
    keys = [tuple(_text(v) for v in row.values()) for row in inputs]
    unknown = [c for c in text if c not in outputs]
    if unknown:
        raise ValueError(f"text names {unknown[0]!r}, which is not one of the outputs")
    # an input that is a number in every cell is one in every row of this sweep in the file
    # too (a row edited by hand would otherwise match no cell and stay there, unnoticed)
    numeric = [c for c in names if all(_is_number(row[c]) for row in inputs)]
    bools = [c for c in names if all(isinstance(row[c], (bool, np.bool_)) for row in inputs)]
    others = [k for k, c in enumerate(names) if c not in numeric]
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
                         f"(first: {inputs[k]}: {why}); the others are "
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


def run_group(task, cells, columns) -> list:
    """[(texts, seconds)] for the cells of one Dask task, in order: each cell's row as the
    texts the result file holds (:func:`row_texts`), so that any result can be sent back.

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
    return rows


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

    from dask.distributed import as_completed

    lost = []
    tag = uuid.uuid4().hex[:8]
    # a partial or a callable object has no __name__; the key only labels the tasks
    name = getattr(task, "__name__", type(task).__name__)
    groups = _Groups(todo)
    if scheduler is None:  # a local cluster starts no process that would find no cell to run
        workers = min(workers or os.cpu_count() or 1, len(todo))
    with _client(scheduler, workers, connect_timeout) as client:
        known = {"slots": 1, "at": -math.inf}

        def slots():  # worker threads of the cluster (an external one may still be starting)
            if time.monotonic() - known["at"] > SLOTS_SECONDS:
                info = client.scheduler_info(n_workers=0)
                known.update(slots=max(1, int(info.get("total_threads", 1))),
                             at=time.monotonic())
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
            for batch in pending.batches():
                for fut, result in batch:
                    group = futures.pop(fut)
                    if fut.status == "finished":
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
                        lost += [(k, repr(why)) for k in group]
                    alone.discard(fut)
                    fut.release()
                submit()
            lost += [(k, "not run: the connection to the scheduler was lost")
                     for k in groups.rest()]
        finally:
            for fut in futures:  # interrupted: leave nothing queued on a shared cluster
                fut.cancel()
    return lost
