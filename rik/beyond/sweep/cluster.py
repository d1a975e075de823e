"""The Dask clusters sweeps run on: a local one started here (forked workers, quiet,
without a dashboard) or an existing one at an address, asked first whether it answers."""
from __future__ import annotations

import contextlib
import logging
import os
import signal
import threading

import numpy as np

from .errors import SweepError

CONNECT_TIMEOUT = 3.0  # seconds to wait for an existing scheduler before giving up


def default_start_method() -> str:
    """How :func:`local_cluster` starts its workers: 'fork' on Linux before Python 3.12, else
    'spawn' (Dask's default).

    A forked worker starts as a copy of this process, with numpy, scipy and rik already
    imported: a cluster starts without every worker importing them again, which on a sweep
    of cheap cells is a large part of the difference between the runner and a plain process
    pool (``python -m rik bench --sweep`` reports the cluster's start). Forking a process that
    has threads is safe only while none of them holds a lock the child needs. At the fork
    Dask's own threads (its event loop, the thread that starts the process, queue feeders)
    and, in a notebook, the kernel's (IOPub, heartbeat, control, history) are running; the
    child uses none of their locks: it starts an event loop of its own and runs the cells.
    The one lock it does share, that of a log file a thread may be writing at that moment,
    is kept free across the fork (``_logging_held_across_forks`` in this module).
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


def _after_fork_in_child():
    global _one_start
    # a worker forked while its cluster starts: the lock of local_cluster's start is held by
    # the parent's thread, never by the child's; the child starts clusters of its own freely
    _one_start = threading.Lock()
    # logging's own hook has given the child new handler locks already; one it has not is
    # still held by this thread (the one that forked), and is released here
    for lock in reversed(_held.pop(threading.get_ident(), [])):
        with contextlib.suppress(RuntimeError):
            lock.release()
    _held.clear()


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
    by default :func:`default_start_method`. ``quiet`` (default) keeps Dask's own log lines
    to critical ones (shutting down after a Ctrl-C logs harmless errors); False shows its
    warnings too. Use it as a context manager, or pass it to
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
    _keep_restarting_workers(getattr(client, "cluster", None))
    if ctrl_c:  # a Ctrl-C during the start: the cluster closes first
        client.close()
        raise KeyboardInterrupt
    return client


def _keep_restarting_workers(cluster):
    """Keep every worker of the local ``cluster`` while its nanny runs, however often it dies.

    Dask's SpecCluster closes a worker's nanny when, some time after the worker left the
    scheduler (``distributed.deploy.lost-worker-timeout``, 15 s), none of that name is there,
    a rule meant for a lost machine. A local nanny restarts its worker, and a worker that
    dies again and again (a cell that kills it, run once more) is often between two lives at
    that moment: its nanny was closed, the cluster was left without it, and a sweep on one
    worker waited for ever. Here a nanny is only forgotten, as Dask would, once it is closing
    by itself (retired, say; ``cluster.scale`` then replaces it); a Dask without these
    methods is left as it is.
    """
    import asyncio

    import dask
    from dask.utils import parse_timedelta
    from distributed.core import Status
    from distributed.deploy.cluster import Cluster
    from distributed.deploy.spec import SpecCluster

    if not (isinstance(cluster, SpecCluster) and "_update_worker_status" in vars(SpecCluster)
            and "_update_worker_status" in vars(Cluster)):
        return

    def update_worker_status(op, msg):
        if op == "remove":
            name = cluster.scheduler_info["workers"][msg]["name"]

            def forget():  # Dask's rule, but for a nanny still running (restarting its worker)
                nanny = cluster.workers.get(name)
                back = any(w["name"] == name for w in cluster.scheduler_info["workers"].values())
                if nanny is not None and not back and nanny.status != Status.running:
                    del cluster.workers[name]  # it closes by itself

            delay = parse_timedelta(dask.config.get("distributed.deploy.lost-worker-timeout"))
            asyncio.get_running_loop().call_later(delay, forget)
        Cluster._update_worker_status(cluster, op, msg)

    cluster._update_worker_status = update_worker_status


def dask_setup(worker):
    """Run by each worker of :func:`local_cluster` as it starts (Dask's preload hook).

    Ctrl-C reaches the whole process group; only the client should act on it (by closing the
    cluster), not every worker with a traceback of its own.
    """
    with contextlib.suppress(ValueError):  # not in the main thread: nothing to do
        signal.signal(signal.SIGINT, signal.SIG_IGN)


# the protocols a client reaches a scheduler on another process or machine over, with the
# packages rik installs (Dask's ucx:// needs UCX; inproc:// is a scheduler of this process,
# whose Client is passed as it is)
PROTOCOLS = ("tcp", "tls", "ws", "wss")


def _check_address(address):
    """SweepError unless ``address`` reads as [protocol://]host:port, a protocol of
    PROTOCOLS and a port from 1 to 65535: said at once, not after a connection's timeout."""
    from distributed.comm.addressing import parse_address, parse_host_port

    protocol, location = parse_address(address)
    if protocol not in PROTOCOLS:
        other = ("; a scheduler of this process is reached through its Client (in Python, "
                 "scheduler=client)" if protocol == "inproc" else "")
        raise SweepError(f"cannot connect to {address}: rik reaches a Dask scheduler over "
                         f"{', '.join(p + '://' for p in PROTOCOLS)}, not {protocol}://{other}")
    try:
        host, port = parse_host_port(location)
    except ValueError as exc:  # Dask's words (an IPv6 address needs brackets, say), then ours
        raise SweepError(f"cannot connect to {address}: {exc}; an address is host:port or "
                         "protocol://host:port, such as tcp://127.0.0.1:8786") from None
    if not host:
        raise SweepError(f"cannot connect to {address}: no host before the port (the "
                         f"scheduler's machine; 127.0.0.1 for this one)")
    if not 1 <= port <= 65535:
        raise SweepError(f"cannot connect to {address}: a port is a number from 1 to 65535, "
                         f"not {port}")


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
    """A Dask client on the running scheduler at ``address``; SweepError if none answers soon.

    Dask's settings are left as they are (the client's own ``timeout`` bounds its connection):
    a change to them would hold for every thread of the process while it lasted, and two
    sweeps connecting at once from two threads could leave it changed.
    """
    from dask.distributed import Client

    _check_address(address)
    _ask_scheduler(address, timeout)
    try:
        client = Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise SweepError(f"no Dask scheduler answers at {address} within {timeout:g} s "
                         f"({type(exc).__name__})") from None
    with client:
        yield client

