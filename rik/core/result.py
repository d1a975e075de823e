"""The one result type every method returns: :class:`Loop`."""
from __future__ import annotations

import contextlib
import errno
import json
import os
import stat
import time
from dataclasses import dataclass, field

import numpy as np

from .band import midpoint_distance
from .robots import task_distance
from .winding import one_turn_class, turn_words


def trajectory_length(q) -> float:
    """Σ_k ‖q(s_{k+1}) − q(s_k)‖ in degrees, the length that Tables 1-2 report."""
    return float(np.rad2deg(np.linalg.norm(np.diff(q, axis=0), axis=1).sum()))


def energy(s, q) -> float:
    """The integral of eq. (5) for a loop linear between its nodes, rad².

    ∫ ⟨∂q/∂s, ∂q/∂s⟩ ds = Σ_k ‖q_{k+1} − q_k‖² / (s_{k+1} − s_k). The optimal loop
    (:mod:`rik.beyond.optimal`) minimises it; on a uniform grid of N segments that is
    Σ‖q_{k+1} − q_k‖² times N.

    >>> import numpy as np
    >>> energy(np.array([0.0, 0.5, 1.0]), np.array([[0.0], [1.0], [0.0]]))
    4.0
    """
    return float(((np.diff(q, axis=0) ** 2).sum(1) / np.diff(s)).sum())


def path_arcs(robot, path, s, samples=16):
    """The path's length between consecutive node parameters s (task distance, sampled)."""
    t = s[:-1, None] + (s[1:] - s[:-1])[:, None] * np.linspace(0.0, 1.0, samples + 1)
    x = path(t)
    return task_distance(robot, x[:, 1:], x[:, :-1]).sum(-1)


class LoopError(RuntimeError):
    """A loop that must not be returned: it leaves the path between its nodes, or has NaN or
    infinite values."""


def check_loop(robot, path, s, q, d_terms, node_errors=None):
    """Refuse a loop whose segments jump (a joint step over the stated bound) or whose
    midpoint distance (eq. 12) exceeds the path's own length over the segment, plus the
    distances of the segment's two nodes from the path (``node_errors``, up to the Newton
    tolerance: on a fine grid a segment is shorter than that): the error names the segment
    (its s range). This is the check, between the nodes, of k(q(s)) = x(s) of eq. (4).

    Bounds: :data:`rik.tolerances.LOOP_BOUNDS`.
    """
    from ..tolerances import LOOP_BOUNDS

    steps = np.rad2deg(np.abs(np.diff(q, axis=0))).max(axis=1)
    arcs = path_arcs(robot, path, s)
    limit = LOOP_BOUNDS["mid_to_arc"] * arcs + LOOP_BOUNDS["mid_floor"] * arcs.sum()
    if node_errors is not None:
        limit = limit + node_errors[:-1] + node_errors[1:]
    bad_step = np.flatnonzero(steps > LOOP_BOUNDS["joint_step_deg"])
    bad_mid = np.flatnonzero(~(d_terms <= limit))
    if bad_step.size:
        i = bad_step[0]
        raise LoopError(f"no valid loop: between s = {s[i]:.4g} and {s[i + 1]:.4g} a joint "
                        f"jumps by {steps[i]:.0f}° (bound {LOOP_BOUNDS['joint_step_deg']:g}°), "
                        "so the arm leaves the path inside that segment")
    if bad_mid.size:
        i = bad_mid[0]
        raise LoopError(f"no valid loop: between s = {s[i]:.4g} and {s[i + 1]:.4g} the "
                        f"interpolated arm is {d_terms[i]:.3g} off the path (eq. 12), more than "
                        f"the path's own length there ({arcs[i]:.3g}) allows (bound "
                        f"{limit[i]:.3g})")


@dataclass
class Loop:
    """A joint trajectory q(s) through node configurations (linearly interpolated between them).

    Like scipy's OptimizeResult, all fields are attributes. Angles are radians in ``q``; the
    ``*_deg`` fields and the exports are degrees. A prismatic joint (an arm from URDF) is in
    metres throughout: in ``q``, in ``q_deg`` and the exports, where ``joint_units`` says
    which entries are which; ``length_deg`` and ``closure_deg`` count its metres as radians.

    Attributes
    ----------
    method : str
        Which algorithm made it ('pinv', 'scheme1', 'scheme2', ...).
    variant : str or None
        The preset ('described' or 'table'); 'custom' when :func:`rik.core.solve.solve` got
        ``options=``; None for a loop made outside it.
    robot : str
        The robot's name.
    path : str
        The path's name.
    s : ndarray (N,)
        Node parameters, increasing from 0 to 1.
    q : ndarray (N, n)
        Node configurations.
    x : ndarray (N, m)
        k(q) at the nodes.
    target : ndarray (N, m)
        x(s) at the nodes.
    phase : ndarray (N,)
        The phase (Scheme 1) or level (Scheme 2) that added each node; 0 = q(0).
    winding : tuple of int (n,)
        Whole turns k per joint: the loop ends at q(0) + 2πk, the same posture (0 unless the
        path goes round the base; see :mod:`rik.core.winding`).
    revolute : tuple of bool (n,)
        Which joints turn, the rest slide (empty: every joint turns, as on the paper's robots).
    length_deg : float
        Σ‖q_{k+1} − q_k‖, degrees.
    closure_deg : float
        ‖q(1) − q(0) − 2πk‖, degrees (0 for a closed loop).
    max_node_error : float
        max_i ‖k(q_i) − x(s_i)‖.
    max_mid_error : float
        d of eq. (12): the largest midpoint distance between consecutive nodes.
    seconds : float
        CPU time of the solve (this process's: :func:`clock`).
    iterations : int
        Newton iterations summed over all nodes; for the optimal loop, its SQP iterations on
        the final grid; for the repetitive-motion tracker, its corrector's Newton steps only
        (its closed-form predictor steps are not counted).
    fk_evals : int
        Forward-kinematics evaluations.
    options : dict
        The settings that made the loop (:meth:`rik.core.options.MethodOptions.as_dict`);
        ``solve(..., options=loop.options)`` runs with them again, save terms of f, which
        it only names (put the term objects back in its ``"terms"``).
    info : dict
        Method-specific diagnostics (e.g. the optimal loop's KKT residual).
    """

    method: str
    robot: str
    path: str
    s: np.ndarray
    q: np.ndarray
    x: np.ndarray
    target: np.ndarray
    phase: np.ndarray
    length_deg: float
    closure_deg: float
    max_node_error: float
    max_mid_error: float
    seconds: float
    iterations: int
    fk_evals: int
    winding: tuple = ()
    revolute: tuple = ()
    variant: str | None = None
    options: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        # the summary a reader looks for, not every node's array (a URDF arm's loop has
        # thousands of numbers): the arrays are attributes, and to_frame() tabulates them
        closed = ("closed=True" if self.closed
                  else f"closed=False, closure_deg={self.closure_deg:.3g}")
        return (f"Loop(method={self.method!r}, variant={self.variant!r}, robot={self.robot!r}, "
                f"path={self.path!r}, n_points={self.n_points}, "
                f"length_deg={self.length_deg:.6g}, {closed}, "
                f"max_node_error={self.max_node_error:.3g}, "
                f"max_mid_error={self.max_mid_error:.3g}, seconds={self.seconds:.3g})")

    @property
    def n_points(self) -> int:
        return len(self.s)

    @property
    def closed(self) -> bool:
        """q(1) = q(0) + 2πk exactly: the loop returns to its posture (the cyclicity of
        eq. (4))."""
        return bool(np.array_equal(self.q[-1], self.q[0] + 2 * np.pi * np.asarray(self._k())))

    def _k(self):
        return self.winding if len(self.winding) else np.zeros(self.q.shape[1], int)

    @property
    def joint_units(self) -> list:
        """'deg' or 'm' per joint: the units of ``q_deg`` and of the exports."""
        return ["deg" if r else "m" for r in self._revolute()]

    def _revolute(self) -> np.ndarray:
        return np.asarray(self.revolute, bool) if len(self.revolute) else np.ones(
            self.q.shape[1], bool)

    @property
    def q_deg(self) -> np.ndarray:
        """The node configurations in degrees (a prismatic joint in metres, as it is)."""
        return np.where(self._revolute(), np.rad2deg(self.q), self.q)

    @property
    def energy(self) -> float:
        """The integral of eq. (5) for this loop, rad² (:func:`energy`)."""
        return energy(self.s, self.q)

    def at(self, s) -> np.ndarray:
        """q(s) of the loop, radians: linear interpolation between the node configurations.

        s must lie in [0, 1] (ValueError otherwise, NaN included): a path's s wraps round
        (x(1.5) is x(0.5)), but a loop's q(1) may differ from q(0) (an open loop, or whole
        turns of a joint), so q(s) is not extended beyond one cycle.
        """
        s = np.asarray(s, dtype=float)
        outside = ~((s >= 0) & (s <= 1))
        if outside.any():
            raise ValueError(f"Loop.at: s must lie in [0, 1], got {float(s[outside].flat[0])!r}")
        return np.stack([np.interp(s, self.s, self.q[:, j]) for j in range(self.q.shape[1])], -1)

    def summary(self) -> dict:
        """The scalar results (no arrays), JSON-ready."""
        return {
            "robot": self.robot, "path": self.path, "method": self.method,
            "variant": self.variant, "n_points": self.n_points,
            "length_deg": self.length_deg, "closure_deg": self.closure_deg,
            "q0_deg": self.q_deg[0].tolist(), "q_end_deg": self.q_deg[-1].tolist(),
            "winding": [int(v) for v in self._k()],
            "max_node_error": self.max_node_error, "max_mid_error": self.max_mid_error,
            "seconds": self.seconds, "iterations": self.iterations, "fk_evals": self.fk_evals,
        }

    def to_dict(self) -> dict:
        """Summary plus the trajectory (s, q in degrees), JSON-ready; with ``joint_units``
        when the robot says which joints turn (an arm from URDF), and ``rik_version``, the
        rik that wrote it."""
        from .. import __version__  # (rik's __init__ imports this module first)

        record = {**self.summary(), "energy": self.energy, "info": self.info,
                  "options": self.options, "s": self.s.tolist(), "q_deg": self.q_deg.tolist()}
        if len(self.revolute):
            record["joint_units"] = self.joint_units
        record["rik_version"] = __version__
        return record

    def to_json(self, **kw) -> str:
        """:meth:`to_dict` as strict JSON (a NaN or infinity raises ValueError, never printed)."""
        return json.dumps(self.to_dict(), **{"allow_nan": False, **kw})

    def to_frame(self):
        """A pandas DataFrame: s, joint angles q1_deg..qn_deg (degrees; a prismatic joint's
        column q<j>_m, metres), k(q) coordinates, phase.

        The coordinates are x, y, z; a pose point (12 numbers) adds its rotation matrix row by
        row as r11 ... r33; any other task beyond three numbers adds x4, x5, ...
        """
        import pandas as pd

        m = self.x.shape[1]
        cols = {"s": self.s}
        cols.update({f"q{j + 1}_{unit}": self.q_deg[:, j]
                     for j, unit in enumerate(self.joint_units)})
        rotation = [f"r{i + 1}{j + 1}" for i in range(3) for j in range(3)]
        names = (["x", "y", "z"] + rotation if m == 12
                 else ["xyz"[j] if j < 3 else f"x{j + 1}" for j in range(m)])
        cols.update({name: self.x[:, j] for j, name in enumerate(names)})
        cols["phase"] = self.phase
        return pd.DataFrame(cols)

    def to_csv(self, filename) -> None:
        """Write :meth:`to_frame` as CSV with ``write_atomic``: through a temporary file and
        a rename (never half-written), or through the descriptor /dev/stdout names."""
        write_atomic(filename, self.to_frame().to_csv(index=False))


def _descriptor_of(filename):
    """The file descriptor of this process that ``filename`` names (/dev/stdout, /dev/fd/3,
    /proc/self/fd/1, or a link to one of them), else None."""
    import re

    path = os.path.abspath(os.fspath(filename))
    for _ in range(40):  # as many links as the kernel follows
        found = re.fullmatch(r"/(?:dev/fd|proc/(?:self|(\d+))/fd)/(\d+)", path)
        if found and found.group(1) in (None, str(os.getpid())):
            return int(found.group(2))
        if not os.path.islink(path):
            return None
        path = os.path.normpath(os.path.join(os.path.dirname(path), os.readlink(path)))
    return None


def write_atomic(filename, text: str) -> None:
    """Write text to filename so that a reader never sees a partial file and nothing is harmed.

    * A regular file (or a new name) is written as a temporary file in the same folder,
      flushed to disk and renamed over the target: a failure (disk full, no permission)
      leaves the old file as it was and no temporary file behind. On Linux the temporary
      file has no name until it is complete, so that even a process killed outright
      (SIGKILL) while writing leaves nothing behind (but in the moment between naming it
      and renaming it over the target). A file this user may not
      write (read-only) is refused as ``open`` would refuse it, not replaced. The new file
      gets the mode an existing file had, else the one the umask gives (0666 & ~umask), as
      ``open`` would.
    * A symbolic link is followed: its target is replaced as above and the link stays.
    * A name for one of this process's open descriptors (/dev/stdout, /dev/fd/N) is written
      through that descriptor, whatever it is open on: a pipe, a terminal, or a file the
      shell redirected (``>`` or ``>>``), whose other contents stay.
    * Anything else that exists (a device such as /dev/null, a FIFO) is written through in
      place, never replaced by a regular file.
    * A folder, or a name in a missing folder, raises OSError (IsADirectoryError,
      FileNotFoundError, ...) before anything is written.
    """
    if not os.fspath(filename):  # as open('') refuses it (realpath would name the folder)
        raise FileNotFoundError(errno.ENOENT, "No such file or directory", "")
    fd = _descriptor_of(filename)
    if fd is not None:
        import sys

        for stream in (sys.stdout, sys.stderr):  # what this process printed comes first
            with contextlib.suppress(AttributeError, OSError, ValueError):
                if stream.fileno() == fd:
                    stream.flush()
        data = text.encode()
        while data:
            data = data[os.write(fd, data):]
        return
    target = os.path.realpath(os.fspath(filename))
    try:
        info = os.stat(target)
    except FileNotFoundError:
        info = None
    if info is not None and stat.S_ISDIR(info.st_mode):
        raise IsADirectoryError(errno.EISDIR, "is a folder", os.fspath(filename))
    if info is not None and not stat.S_ISREG(info.st_mode):
        with open(target, "w", newline="", encoding="utf-8") as fh:  # a device or FIFO
            fh.write(text)
        return
    if info is not None and not os.access(target, os.W_OK):
        # a file one may not write (chmod a-w): open() would refuse it, so a rename over it
        # (the folder is writable) must not replace it
        raise PermissionError(errno.EACCES, "Permission denied", os.fspath(filename))
    # a new file's mode is the one the umask gives: the kernel applies it as the file is made
    # (reading the umask would mean setting it, for every thread of the process, a moment)
    mode = stat.S_IMODE(info.st_mode) if info is not None else None
    try:
        try:
            _write_and_replace(target, text, mode, unnamed=True)
        except _LinkRefused:  # a file system, or a policy, without links: a named file
            _write_and_replace(target, text, mode, unnamed=False)
    except OSError as exc:  # the folder is missing or not writable, ...: name the file asked for
        raise type(exc)(exc.errno, exc.strerror, os.fspath(filename)) from None


class _LinkRefused(Exception):
    """The unnamed file could not be given a name (linkat refused)."""


def _write_and_replace(target, text, mode, unnamed):
    """Write ``text`` to a new file beside ``target``, flush it to disk and rename it over
    ``target``; with ``unnamed``, the file has no name until it is complete (Linux)."""
    folder = os.path.dirname(target)
    fd, tmp = _new_file(folder, mode, unnamed)
    mine, names = os.fstat(fd), [tmp] if tmp else []
    try:
        with os.fdopen(fd, "w", newline="", encoding="utf-8") as fh:
            if mode is not None:
                os.fchmod(fh.fileno(), mode)
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
            if tmp is None:  # named only now, complete: a kill before leaves nothing behind
                tmp = _link_unnamed(fh.fileno(), folder, names)
        os.replace(tmp, target)
    except BaseException:
        for name in names:  # each name this file may have been given, if it still has it
            with contextlib.suppress(OSError):
                if os.path.samestat(os.lstat(name), mine):
                    os.unlink(name)
        raise


def _new_file(folder, mode, unnamed):
    """(descriptor, None) of a new file in ``folder`` that has no name yet (Linux's
    O_TMPFILE: if the process is killed, it vanishes), else (descriptor, name) of a new
    hidden file there. It is made as ``open`` makes a new file (0666 & ~umask) where the
    target is new, else 0600 (then given the target's ``mode``): an existing file's new text
    is never readable by more users than its old one, even for a moment."""
    create = 0o600 if mode is not None else 0o666
    if unnamed and hasattr(os, "O_TMPFILE") and os.path.isdir("/proc/self/fd"):
        try:
            return os.open(folder, os.O_TMPFILE | os.O_WRONLY, create), None
        except OSError as exc:  # a file system without it: a named file, as below
            if exc.errno not in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL):
                raise
    for _ in range(100):
        name = os.path.join(folder, f".rik-{os.urandom(6).hex()}.tmp")
        try:
            return os.open(name, os.O_CREAT | os.O_EXCL | os.O_WRONLY, create), name
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", folder)


def _link_unnamed(fd, folder, names) -> str:
    """Give the unnamed file open on ``fd`` a hidden name in ``folder`` and return it; each
    name is added to ``names`` before it is tried. _LinkRefused where no link can be made."""
    # linkat(..., AT_SYMLINK_FOLLOW) links the file /proc/self/fd/N stands for; Python calls
    # it only when given a dir_fd (else link(2), which would link the /proc entry itself).
    # O_PATH: a folder one may enter and write but not list (a drop box) is opened too
    try:
        where = os.open(folder, getattr(os, "O_PATH", os.O_RDONLY) | os.O_DIRECTORY)
    except OSError as exc:
        raise _LinkRefused from exc
    try:
        for _ in range(100):
            name = f".rik-{os.urandom(6).hex()}.tmp"
            names.append(os.path.join(folder, name))
            try:
                os.link(f"/proc/self/fd/{fd}", name, dst_dir_fd=where, follow_symlinks=True)
                return names[-1]
            except FileExistsError:
                continue
            except OSError as exc:
                raise _LinkRefused from exc
    finally:
        os.close(where)
    raise FileExistsError(errno.EEXIST, "no free temporary name", folder)


def clock() -> float:
    """The clock every method reads its :attr:`Loop.seconds` from: this process's CPU time
    (``time.process_time``), not the wall's, so that what else runs on the machine meanwhile
    (the other chapters of a book built in parallel, a sweep's workers) does not count in it.
    What the process's other threads compute meanwhile does count: a solve in one of several
    threads that compute at once (a Dask worker with ``--nthreads`` above one) reports their
    time too. (A thread's own clock would miss the work that numerical libraries hand to their
    helper threads.)
    """
    return time.process_time()


def make_loop(robot, path, s, q, *, method, phase=None, seconds=0.0, iterations=0, fk_evals=0,
              variant=None, options=None, winding=None, check=True) -> Loop:
    """Assemble a :class:`Loop` and compute its measures from the nodes.

    With ``check`` a loop that leaves the path between its nodes raises :class:`LoopError`
    (:func:`check_loop`).
    """
    s, q = np.asarray(s, dtype=float), np.asarray(q, dtype=float)
    k = np.zeros(q.shape[1], int) if winding is None else np.asarray(winding, int)
    x = robot.fk(q)
    target = path(s)
    d_terms = midpoint_distance(robot, path, s[:-1], s[1:], q[:-1], q[1:])
    if not (np.isfinite(q).all() and np.isfinite(x).all()):
        raise LoopError(f"{method}: the loop has a NaN or infinite configuration")
    if check:
        try:
            check_loop(robot, path, s, q, d_terms, task_distance(robot, target, x))
        except LoopError as exc:
            if (options or {}).get("start") == "q0" and k.any():
                # every node's run starts at q(0): those near s = 1 cannot turn on to q(0) + 2πk
                err = LoopError(f"{exc}; with start='q0' every node's Newton run starts at "
                                "q(0), so the nodes near s = 1 stay near q(0) instead of the "
                                f"loop's end q(0) + 2π·{tuple(int(v) for v in k)}: on a path "
                                "round the base use start='trajectory'")
                err.hint = ("start='trajectory'", "--set start=trajectory")  # the CLI's
                raise err from None
            # the arm leaves the path between nodes (a jump, or a midpoint off the path)
            turn = one_turn_class(robot, options or {}, k)
            if turn is None:
                raise
            # a loop held to q(0) while the path goes round the winding joint turns it back
            # in one segment: a class that turns it once lets the loop end a turn further on
            joint, cli = turn_words(robot, turn)
            py = (f"the option winding={turn}, -1 for the other way round; or give the robot "
                  "a winding_axis: rik.core.winding")
            err = LoopError(f"{exc}; if the path goes round the axis of {joint}, a loop that "
                            f"turns {joint} once can close without leaving it ({py})")
            err.hint = (py, f"{cli}, -1 for the other way round")  # the command line's
            raise err from None
    return Loop(
        method=method, robot=robot.name, path=getattr(path, "name", "path"), s=s, q=q, x=x,
        target=target, phase=np.zeros(len(s), int) if phase is None else np.asarray(phase),
        length_deg=trajectory_length(q),
        closure_deg=float(np.rad2deg(np.linalg.norm(q[-1] - q[0] - 2 * np.pi * k))),
        max_node_error=float(task_distance(robot, target, x).max()),
        max_mid_error=float(d_terms.max()),
        seconds=float(seconds), iterations=int(iterations), fk_evals=int(fk_evals),
        winding=tuple(int(v) for v in k), variant=variant, options=dict(options or {}),
        revolute=tuple(bool(r) for r in getattr(robot, "revolute", ())),
    )
