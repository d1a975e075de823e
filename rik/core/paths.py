"""Closed task-space paths x(s), s in [0, 1], eq. (3).

A *path* is any object with ``name``, ``dim`` (m, the task-space dimension) and a vectorised
``__call__(s)`` that maps s of shape (...) to points of shape (..., m) with x(0) = x(1).

The paper's two paths are :class:`Circle` (Path 1, eq. 20) and :class:`Lissajous` (Path 2,
eq. 21); :func:`read_path_csv` makes a user's closed path from waypoints.
"""
from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import ClassVar

import numpy as np

from .. import paper


class PathError(ValueError):
    """A path that cannot be used: bad file, bad numbers, open path. The message says where."""


# What a path file may hold. No arm reaches 1e12 task units, and there double precision
# cannot resolve the Newton tolerance (1e-3) any more; far beyond it squares overflow.
MAX_COORDINATE = 1e12
MAX_FILE_BYTES = 16 * 2**20  # 16 MiB: about a million waypoints; /dev/zero is refused, not read
# waypoints closer than this fraction of the path's size count as the same point
SAME_POINT_REL = 1e-6
ROUNDING = 8 * np.finfo(float).eps  # a few roundings of a coordinate, relative to it


def path_size(points) -> float:
    """The diagonal of the points' bounding box: the scale that point tolerances refer to."""
    pts = np.asarray(points, dtype=float)
    return float(np.linalg.norm(pts.max(axis=0) - pts.min(axis=0))) if len(pts) else 0.0


@dataclass(frozen=True)
class _PaperPath:
    continuous: ClassVar[bool] = True  # a closed formula: check_path looks for no gap
    center: tuple[float, ...] = paper.PATH_CENTER
    radius: float = paper.PATH_RADIUS
    dim: int = 3

    def __post_init__(self):
        if self.dim not in (2, 3):
            raise ValueError(f"a path lives in 2-D or 3-D, not {self.dim}-D")
        if len(self.center) != 3:
            raise ValueError("the centre needs three coordinates (z is dropped in 2-D)")

    def __call__(self, s):
        s = np.asarray(s, dtype=float)
        xyz = np.stack(self._xyz(s), axis=-1) * self.radius + np.asarray(self.center)
        return xyz[..., : self.dim]


@dataclass(frozen=True)
class Circle(_PaperPath):
    """Path 1, eq. (20): x = xc + R cos 2πs, y = yc + R sin 2πs, z = zc + R cos 2πs.

    >>> Circle(dim=2)([0.0, 0.25]).round(6).tolist()  # x(0) and x(1/4) of the paper's circle
    [[1.9, 1.0], [1.0, 1.9]]
    """

    name: str = "path1"

    def _xyz(self, s):
        c, si = np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)
        return c, si, c


@dataclass(frozen=True)
class Lissajous(_PaperPath):
    """Path 2, eq. (21): x = xc + R sin 2πs, y = yc + R sin πs - R/4 cos 8πs, z = zc + R cos 2πs.

    >>> p = Lissajous(dim=2)
    >>> p(0.0).round(6).tolist(), bool(abs(p(1.0) - p(0.0)).max() < 1e-12)  # closed
    ([1.0, 0.775], True)
    """

    name: str = "path2"

    def _xyz(self, s):
        return (np.sin(2 * np.pi * s), np.sin(np.pi * s) - 0.25 * np.cos(8 * np.pi * s),
                np.cos(2 * np.pi * s))


PATHS = {1: Circle, 2: Lissajous}


@dataclass(frozen=True, eq=False)
class SplinePath:
    """A closed path through waypoints, interpolated by a periodic cubic spline.

    s is the cumulative chord length, scaled to [0, 1], so equal steps in s are roughly
    equal steps along the path. ``points`` holds the distinct waypoints (the closing row
    dropped); x(0) = x(1) = points[0].
    """

    continuous: ClassVar[bool] = True  # a spline: check_path looks for no gap
    points: np.ndarray
    name: str = "user path"
    source: str = ""
    knots: np.ndarray = field(init=False, repr=False)
    _spline: object = field(init=False, repr=False)  # scipy's CubicSpline

    def __post_init__(self):
        pts = np.asarray(self.points, dtype=float)
        closed = np.vstack([pts, pts[:1]])
        chords = np.linalg.norm(np.diff(closed, axis=0), axis=1)
        knots = np.concatenate([[0.0], np.cumsum(chords)]) / chords.sum()
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "knots", knots)
        from scipy.interpolate import CubicSpline  # here: the paper's paths need no scipy

        object.__setattr__(self, "_spline", CubicSpline(knots, closed, bc_type="periodic"))

    @property
    def dim(self) -> int:
        return self.points.shape[1]

    def __call__(self, s):
        s = np.asarray(s, dtype=float)
        return self._spline(np.mod(s, 1.0))


def path_from_points(points, *, name="user path", close=False, tol=None, source="") -> SplinePath:
    """Build a closed :class:`SplinePath` from waypoints (rows in order).

    The first and last rows must agree to ``tol`` (a closed path); otherwise the path is
    open and refused, unless ``close=True`` joins the last row back to the first. Consecutive
    rows closer than ``tol`` are refused as repeats. ``tol=None`` is ``SAME_POINT_REL`` times
    the path's size (the diagonal of its bounding box), so a path of any scale is judged alike,
    but not below ``ROUNDING`` times its largest coordinate (differences that small are the
    rounding of the coordinates: a tiny path far from the origin).
    Coordinates beyond ``MAX_COORDINATE`` in magnitude are refused.
    """
    where = f"{source}: " if source else ""
    if tol is not None and (isinstance(tol, bool) or not isinstance(
            tol, (int, float, np.integer, np.floating)) or not (math.isfinite(tol) and tol > 0)):
        raise ValueError(f"tol must be a positive number or None, got {tol!r}")
    pts = np.asarray(points, dtype=float)
    if pts.ndim != 2 or pts.shape[1] not in (2, 3):
        raise PathError(f"{where}waypoints need 2 or 3 columns (x, y[, z]), got shape {pts.shape}")
    bad = np.argwhere(~np.isfinite(pts))
    if len(bad):
        r, c = bad[0]
        raise PathError(f"{where}row {r + 1}: {'xyz'[c]} is {pts[r, c]} (NaN or infinite)")
    huge = np.argwhere(np.abs(pts) > MAX_COORDINATE)
    if len(huge):
        r, c = huge[0]
        raise PathError(f"{where}row {r + 1}: {'xyz'[c]} is {pts[r, c]:g}, beyond the "
                        f"{MAX_COORDINATE:g} that rik accepts for a coordinate")
    if len(pts) < 3:  # before the closing row is taken off: one row is one waypoint, not 0
        raise PathError(f"{where}a closed path needs at least 3 distinct waypoints, got "
                        f"{len(pts)} row{'s' * (len(pts) != 1)}")
    basis = "tol"  # what the tolerance comes from, said when a repeat is refused
    if tol is None:  # relative to the path's size, not below the rounding of its coordinates
        relative, rounding = SAME_POINT_REL * path_size(pts), ROUNDING * float(np.abs(pts).max())
        tol = max(relative, rounding)
        basis = (f"a {SAME_POINT_REL:g} part of the path's size" if relative >= rounding
                 else "the rounding of its coordinates")
    if not np.ptp(pts, axis=0).any():
        raise PathError(f"{where}every row is the same point: a path needs at least 3 "
                        "distinct waypoints")
    gap = float(np.linalg.norm(pts[-1] - pts[0]))
    if gap <= tol:
        pts = pts[:-1]
    elif not close:
        raise PathError(f"{where}the path is open: the last row is {gap:.4g} from the first "
                        f"(tolerance {tol:g}); close it or pass close=True (--close)")
    if len(pts) < 3:
        raise PathError(f"{where}a closed path needs at least 3 distinct waypoints, got {len(pts)}")
    steps = np.linalg.norm(np.diff(np.vstack([pts, pts[:1]]), axis=0), axis=1)
    if (steps <= tol).any():
        r = int(np.argmax(steps <= tol))
        other = r + 2 if r + 1 < len(pts) else 1
        raise PathError(f"{where}rows {r + 1} and {other} repeat the same point (closer than "
                        f"{tol:.3g}, {basis})")
    return SplinePath(pts, name=name, source=source)


def read_csv_rows(filename) -> list[list[str]]:
    """The non-blank rows of a path file, read safely: UTF-8 with or without a byte-order mark
    (Excel's "CSV UTF-8"), at most ``MAX_FILE_BYTES``, no NUL bytes, CSV errors named by line.
    """
    name = str(filename)
    try:
        with open(filename, "rb") as fh:
            raw = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise PathError(f"{name}: cannot read the file ({exc.strerror or exc})") from None
    if len(raw) > MAX_FILE_BYTES:
        raise PathError(f"{name}: larger than {MAX_FILE_BYTES // 2**20} MiB, the most rik reads "
                        "as a path file")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise PathError(f"{name}: not a text CSV file (UTF-8)") from None
    if "\0" in text:
        raise PathError(f"{name}: not a text CSV file (it holds NUL bytes)")
    reader, rows = csv.reader(text.splitlines()), []
    try:
        rows.extend(reader)
    except csv.Error as exc:  # e.g. a cell longer than the csv module's field limit
        raise PathError(f"{name}: line {reader.line_num}: not readable as CSV ({exc})") from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if not rows:
        raise PathError(f"{name}: the file is empty")
    return rows


def parse_number(text) -> float:
    """``float(text)`` for a number as a file or a command line writes it: spaces around it
    are allowed, but not Python's digit grouping ('1_5' is 15 to float) nor a space inside
    ('37.9 3'): both are typos far more often than numbers. ValueError otherwise."""
    s = str(text).strip()
    if "_" in s or any(c.isspace() for c in s):
        raise ValueError(f"not a number: {text!r}")
    return float(s)


def numeric_rows(name, rows, width) -> list[list[float]]:
    """The data rows below the header as numbers, each of ``width`` values; errors name the row."""
    data = []
    for i, row in enumerate(rows[1:], start=1):
        if len(row) != width:
            raise PathError(f"{name}: row {i}: expected {width} values, got {len(row)}")
        try:
            data.append([parse_number(v) for v in row])
        except ValueError:
            raise PathError(f"{name}: row {i}: not a number in {','.join(row)!r}") from None
    if not data:
        raise PathError(f"{name}: no waypoints below the header")
    return data


def read_path_csv(filename, *, dim=None, close=False, tol=None) -> SplinePath:
    """Read waypoints from a CSV file with a header row naming columns x, y and optionally z.

    Rows are the waypoints in order along the path; the first and last row must coincide
    (within ``tol``, see :func:`rik.core.paths.path_from_points`) unless ``close=True``. ``dim=2`` drops a z
    column (as the paper does for the planar pendulum); ``dim=3`` requires one. Errors name
    the file and the data row (row 1 is the first row below the header). The file is UTF-8,
    with or without a byte-order mark (Excel's "CSV UTF-8"), and at most ``MAX_FILE_BYTES``.
    """
    return path_from_csv_rows(str(filename), read_csv_rows(filename), dim=dim, close=close,
                              tol=tol)


def path_from_csv_rows(name, rows, *, dim=None, close=False, tol=None) -> SplinePath:
    """:func:`read_path_csv` on the rows of a file already read (:func:`read_csv_rows`)."""
    if dim is not None and (isinstance(dim, bool) or dim not in (2, 3)):
        raise PathError(f"{name}: dim must be 2 (x, y) or 3 (x, y, z), got {dim!r}")
    header = [h.strip().lower() for h in rows[0]]
    if header[:2] != ["x", "y"] or header[2:] not in ([], ["z"]):
        hint = ("; a pose path is for an arm from URDF with the pose task (--urdf ... --task "
                "pose; in Python rik.beyond.posepath.read_arm_path_csv(file, 'pose'))"
                if header == ["x", "y", "z", "qx", "qy", "qz", "qw"] else "")
        raise PathError(f"{name}: the header must be 'x,y' or 'x,y,z', got "
                        f"{','.join(rows[0])!r}{hint}")
    width = len(header)
    points = np.array(numeric_rows(name, rows, width))
    if dim is not None:
        if dim > width:
            raise PathError(f"{name}: a {dim}-D task needs columns x, y, z; the file has "
                            f"{','.join(header)}")
        points = points[:, :dim]
    label = FilePath(name).stem
    return path_from_points(points, name=label, close=close, tol=tol, source=name)


def path_number(number):
    """The paper's path number as an int (1 or 2 stay themselves; 1.5, True or '1' give None)."""
    if isinstance(number, bool) or not isinstance(number, (int, np.integer)):
        return None
    return int(number)


def make_path(number: int, *, center=paper.PATH_CENTER, radius=paper.PATH_RADIUS, dim=3):
    """The paper's Path 1 (eq. 20) or Path 2 (eq. 21)."""
    cls = PATHS.get(path_number(number))
    if cls is None:
        raise ValueError(f"unknown path {number!r}; the paper has paths 1 and 2")
    if (isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer, np.floating))
            or not (radius > 0 and math.isfinite(radius))):
        raise ValueError(f"the radius must be a positive number, got {radius!r}")
    if isinstance(center, str) or not hasattr(center, "__len__") or len(center) != 3 or not all(
            isinstance(c, (int, float, np.integer, np.floating)) and not isinstance(c, bool)
            and math.isfinite(c) for c in center):
        raise ValueError(f"the centre must be three finite numbers (x, y, z), got {center!r}")
    return cls(center=tuple(float(c) for c in center), radius=float(radius), dim=dim)


# a path smaller than this many Newton tolerances is met by q(0) alone
MIN_SIZE_IN_TOL = 10


def check_path(robot, path, samples=200, tol=None) -> None:
    """Refuse a path rik cannot use: wrong dimension, NaN, infinite or huge points, open (not
    the closed path of eq. (3), x(0) = x(1)), tiny, or with a gap (a discontinuity: a step
    that does not shrink as its interval is halved, longer than a tenth of ``tol``).

    Samples x(s) at s = j/``samples``; the path is closed when ‖x(1) − x(0)‖ is below 1e-9 of
    its size (plus an absolute 1e-12). With the Newton tolerance ``tol``, a path less than
    ``MIN_SIZE_IN_TOL`` tolerances across is refused: every node would "meet" it at q(0).

    >>> from rik import PlanarPendulum
    >>> check_path(PlanarPendulum(), Circle(dim=2))  # the paper's Path 1: accepted
    >>> check_path(PlanarPendulum(), lambda s: np.stack([s, s], -1))
    Traceback (most recent call last):
    ...
    rik.core.paths.PathError: the path is open: x(1) is 1.41 from x(0); a closed path returns to its start
    """
    if not callable(path):  # points, say: the methods evaluate x(s) wherever they need it
        raise PathError(f"the path must be a callable x(s), got {type(path).__name__}; for "
                        "waypoints use rik.path_from_points(points, close=True)")
    width = getattr(robot, "point_dim", robot.task_dim)
    dim = getattr(path, "dim", None)
    if dim is not None and dim != width:
        raise PathError(f"the path is {dim}-D but the {robot.name}'s task space is {width}-D")
    s = np.arange(samples + 1) / samples
    try:
        with np.errstate(all="ignore"):  # a non-finite sample is reported below, by s
            raw = path(s)
    except Exception as exc:  # a user's callable: say which call failed, keep the cause
        raise PathError(f"the path failed on an array of {samples + 1} values of s: "
                        f"{exc!r}") from exc
    if not isinstance(raw, np.ndarray):  # the methods index and slice what it returns
        raise PathError(f"the path must return a numpy array for an array of s, got "
                        f"{type(raw).__name__}")
    if raw.dtype.kind not in "iuf":  # complex numbers would lose their imaginary part
        raise PathError(f"the path must return real numbers, got an array of {raw.dtype}")
    x = raw.astype(float)
    if x.shape != (samples + 1, width):
        raise PathError(f"the path gives points of shape {x.shape[1:]} for the {robot.name}, "
                        f"whose task points have {width} coordinates")
    one = np.asarray(path(0.5))
    if one.shape != (width,):  # the methods also ask for one point at a time
        raise PathError(f"the path gives shape {one.shape} for one s; a point has {width} "
                        "coordinates")
    bad = np.flatnonzero(~np.isfinite(x).all(-1))
    if bad.size:
        raise PathError(f"the path has a NaN or infinite point at s = {s[bad[0]]:.4g}")
    huge = np.flatnonzero(np.abs(x).max(-1) > MAX_COORDINATE)
    if huge.size:  # beyond it distances overflow, and no arm reaches there
        raise PathError(f"the path has a coordinate beyond {MAX_COORDINATE:g} at s = "
                        f"{s[huge[0]]:.4g}")
    size = float(np.ptp(x, axis=0).max())
    gap = float(np.linalg.norm(x[-1] - x[0]))
    if gap > 1e-9 * size + 1e-12:
        raise PathError(f"the path is open: x(1) is {gap:.3g} from x(0); a closed path "
                        "returns to its start")
    extent = float(np.linalg.norm(np.ptp(x, axis=0)))
    if tol is not None and extent < MIN_SIZE_IN_TOL * tol:
        remedy = "(or, in Python, pass a smaller tol)"
        err = PathError(f"the path is {extent:.3g} across, less than {MIN_SIZE_IN_TOL} times "
                        f"the Newton tolerance {tol:g}: q(0) alone would meet it; scale the "
                        f"path up {remedy}")
        err.hint = (remedy, "(or give a smaller --set tol=...)")  # the command line's remedy
        raise err
    # a path of rik's own (a formula, a spline) is continuous; a callable is examined
    jump = None if getattr(path, "continuous", False) is True else _jump(path, size, tol)
    if jump is not None:
        raise PathError(f"the path jumps at s = {jump[0]:.6g}, by {jump[1]:.3g} however close "
                        "two values of s are taken; the tool cannot follow a path with a gap")


# A gap is looked for on a fine grid (JUMP_GRID steps: every stretch of the path, slow or
# fast), then in its JUMP_CANDIDATES longest steps by halving each JUMP_HALVINGS times, keeping
# the half that holds the longer step. A continuous path's step shrinks as its interval does
# (even a steep one, like s**(1/4): by 2**-2.5 over ten halvings); a gap's stays. rik's own
# paths (formulas and splines, ``continuous = True``) are not examined. A gap is a
# step that, after the halvings, is longer than JUMP_TOL_SHARE of the Newton tolerance (or
# JUMP_SHARE of the path's size, without one) and no shorter than half of what it was ten
# halvings before.
JUMP_GRID, JUMP_CANDIDATES, JUMP_HALVINGS = 12800, 5, 24
JUMP_TOL_SHARE, JUMP_SHARE = 0.1, 1e-6


def _jump(path, size, tol=None):
    """(s, gap) of a discontinuity of ``path``, or None."""
    s = np.arange(JUMP_GRID + 1) / JUMP_GRID
    x = np.asarray(path(s), dtype=float).reshape(len(s), -1)
    steps = np.linalg.norm(np.diff(x, axis=0), axis=1)
    least = JUMP_TOL_SHARE * tol if tol is not None else JUMP_SHARE * size
    pick = np.argpartition(steps, -JUMP_CANDIDATES)[-JUMP_CANDIDATES:]
    pick = pick[steps[pick] > least]
    if not pick.size:
        return None
    a, b, xa, xb = s[pick], s[pick + 1], x[pick], x[pick + 1]
    before = None
    for k in range(JUMP_HALVINGS):  # all candidates at once: one call of the path per halving
        m = 0.5 * (a + b)
        xm = np.asarray(path(m), dtype=float).reshape(len(m), -1)
        left = np.linalg.norm(xm - xa, axis=1) >= np.linalg.norm(xb - xm, axis=1)
        b, xb = np.where(left, m, b), np.where(left[:, None], xm, xb)
        a, xa = np.where(left, a, m), np.where(left[:, None], xa, xm)
        if k == JUMP_HALVINGS - 11:
            before = np.linalg.norm(xb - xa, axis=1)
    gap = np.linalg.norm(xb - xa, axis=1)
    found = np.flatnonzero((gap > least) & (gap >= 0.5 * before))
    if not found.size:
        return None
    i = found[np.argmax(gap[found])]
    return float(0.5 * (a[i] + b[i])), float(gap[i])


class FinitePath:
    """``path``, with every point it gives checked: a NaN or infinite one is a PathError
    naming s. :func:`check_path` samples a grid; the methods ask for points at their own
    nodes, where a path may fail that passed it. Other attributes are the path's own."""

    def __init__(self, path):
        self._path = path

    def __getattr__(self, name):
        if name.startswith("__") or name == "_path":  # pickling and copying look these up
            raise AttributeError(name)
        return getattr(self._path, name)

    def __call__(self, s):
        x = self._path(s)
        finite = np.isfinite(np.asarray(x, dtype=float))
        if not finite.all():
            at = np.asarray(s, dtype=float).ravel()  # s may come as a grid (a batch of segments)
            rows = np.asarray(x, dtype=float).reshape(len(at), -1)
            bad = np.flatnonzero(~finite.reshape(len(at), -1).all(-1))[0]
            raise PathError(f"the path is not finite at s = {at[bad]:.6g} ({rows[bad].tolist()})")
        return x
