"""Choosing q(0): the self-motion manifold over x(0) and the start that gives the shortest loop.

The paper takes q(0) as given and proposes optimising it (Section 4). Every configuration with
k(q) = x(0) is a valid start; they form the self-motion manifold of x(0), of dimension n − m.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import minimize

from ..core.band import joint_angles
from ..core.newton import NewtonOptions, newton
from ..core.options import OptionError
from ..core.solve import options_for, solve
from .sweep import path_digest, robot_digest, run_sweep

OUTPUTS = ("length_deg", "max_mid_error")  # each start's loop: its length and d of eq. (12)


def project(robot, x, q, tol=1e-9):
    """The configuration on k(q) = x reached from q by plain Newton (a retraction)."""
    return newton(robot, q, x, None, NewtonOptions(tol=tol)).q


def null_space_basis(robot, q):
    """Orthonormal basis (n, n − rank) of the null space of J(q)."""
    J = robot.jacobian(q)
    _, S, Vt = np.linalg.svd(J)
    rank = int((S > 1e-10 * S.max()).sum())
    return Vt[rank:].T


def null_direction(robot, q) -> np.ndarray:
    """The unit vector spanning the null space of J(q), or a ValueError that says why there is
    not exactly one (n − m ≠ 1, or J singular at q)."""
    basis = null_space_basis(robot, q)
    n, m = robot.n_joints, robot.task_dim
    if basis.shape[1] != 1 or n - m != 1:
        why = (f"the {robot.name} has n − m = {n} − {m} = {n - m}" if n - m != 1 else
               f"J is singular at q = {np.round(np.rad2deg(q), 4).tolist()}° (rank "
               f"{n - basis.shape[1]} < {m}): start from a configuration off the singularity")
        raise ValueError(f"the self-motion manifold is traced where it is a curve, with exactly "
                         f"one degree of redundancy: {why}")
    return basis[:, 0]


def _check_step(who, name, value, high=90.0):
    if (isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating))
            or not 0 < value <= high):
        raise ValueError(f"{who}: {name} must be a number of degrees in (0, {high:g}], "
                         f"got {value!r}")


def self_motion_curve(robot, x, q, step_deg=2.0, max_points=2000):
    """Trace the one-dimensional self-motion manifold through q (n − m = 1) until it closes.

    The trace starts at the projection of q onto k(q) = x (:func:`project`: q itself to
    rounding when it is on it) and steps ``step_deg`` along the null-space direction, each step
    projected back onto k(q) = x. It follows the connected piece of the manifold through q:
    where the manifold has more than one (the paper's pendulum when ‖x‖ < a1, one per sign of
    the elbow), the others are not visited. Returns the configurations (N, n) in order;
    raises RuntimeError when the curve has not closed after ``max_points`` points.
    """
    _check_step("self_motion_curve", "step_deg", step_deg)
    if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) \
            or max_points < 4:
        raise ValueError(f"self_motion_curve: max_points must be a whole number >= 4, got "
                         f"{max_points!r}")
    x = np.asarray(x, dtype=float)
    h = np.deg2rad(step_deg)
    pts = [project(robot, x, joint_angles(q, robot, name="q"))]
    direction = null_direction(robot, pts[0])
    for _ in range(max_points):
        d = null_direction(robot, pts[-1])
        nxt = project(robot, x, pts[-1] + h * d * np.sign(d @ direction))
        direction = nxt - pts[-1]
        if len(pts) > 3 and np.linalg.norm(np.angle(np.exp(1j * (nxt - pts[0])))) < h:
            return np.array(pts)
        pts.append(nxt)
    raise RuntimeError(f"the self-motion curve did not close within {max_points} points of "
                       f"{step_deg:g}°")


def loop_length_from(robot, path, q0, method="optimal", **changes) -> float:
    """Length (degrees) of the loop that ``method`` makes from q0, or NaN if it fails."""
    try:
        return solve(robot, path, q0, method, **changes).length_deg
    except OptionError:
        raise  # the same options fail from every start: not a property of this q0
    except (RuntimeError, ValueError):
        return float("nan")


def optimise_start(robot, path, q0, method="optimal", spread_deg=5.0, max_evals=60, **changes):
    """The q(0) on the self-motion manifold of x(0) whose loop is shortest (a local optimum).

    Nelder–Mead over coordinates α of the null space of J at q0 (initial simplex of
    ``spread_deg``), each trial start projected back onto x(0). Returns (best q0, best length,
    length from q0 projected onto x(0)).
    """
    x0 = path(0.0)
    q0 = joint_angles(q0, robot)
    basis = null_space_basis(robot, q0)

    def start(alpha):
        return project(robot, x0, q0 + basis @ alpha)

    def cost(alpha):
        length = loop_length_from(robot, path, start(alpha), method, **changes)
        return length if np.isfinite(length) else 1e6

    k = basis.shape[1]
    first = cost(np.zeros(k))
    simplex = np.vstack([np.zeros(k), np.deg2rad(spread_deg) * np.eye(k)])
    res = minimize(cost, np.zeros(k), method="Nelder-Mead",
                   options={"initial_simplex": simplex, "xatol": 1e-4, "fatol": 1e-3,
                            "maxfev": max_evals * k})
    return start(res.x), float(res.fun), float(first)


def starts_along(curve, n):
    """``n`` starts spread evenly (by index) along a closed traced curve, the first at curve[0]
    (at most one per point of the curve: more would repeat starts)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"need a whole number of starts >= 1, got {n!r}")
    if n > len(curve):
        raise ValueError(f"the curve has {len(curve)} points; ask for at most that many starts")
    idx = np.floor(np.linspace(0, len(curve), n, endpoint=False)).astype(int)
    return np.asarray(curve)[idx]


@dataclass(frozen=True)
class Start:
    """One cell of a start scan: the optimal loop of ``path`` from the start ``q0`` (radians)."""

    robot: object
    path: object
    index: int
    q0: tuple
    levels: int
    digests: tuple = ()  # (robot_digest, path_digest) of rik.beyond.sweep (computed if empty)

    def inputs(self) -> dict:
        # the digests, not the names alone, say which robot and path a row of the file is for
        robot, path = self.digests or (robot_digest(self.robot), path_digest(self.path))
        q = {f"q{j + 1}_deg": float(v) for j, v in enumerate(np.rad2deg(self.q0))}
        return {"robot": self.robot.name, "robot_digest": robot,
                "path": getattr(self.path, "name", "path"), "path_digest": path,
                "start": self.index, **q, "levels": self.levels}


def loop_from_start(cell: Start) -> dict:
    """The optimal loop's length and d of eq. (12) from one start, or NaN with the reason it
    failed."""
    try:
        loop = solve(cell.robot, cell.path, np.array(cell.q0), "optimal", levels=cell.levels)
    except OptionError:
        raise  # the same options fail from every start: not a property of this cell
    except (RuntimeError, ValueError) as exc:  # Newton or SQP failures, a start off the path
        return {"length_deg": np.nan, "max_mid_error": np.nan, "status": "no loop found",
                "reason": f"{type(exc).__name__}: {exc}"}
    return {"length_deg": loop.length_deg, "max_mid_error": loop.max_mid_error}


def start_scan(robot, path, curve, levels=5, out=None, scheduler=None, workers=None,
               progress=None) -> pd.DataFrame:
    """The optimal loop from each start in ``curve``, one sweep cell each (:mod:`rik.beyond.sweep`).

    Returns columns robot, robot_digest, path, path_digest (the digests tell robots and paths
    of one name apart in a result file), start (index along ``curve``), q1_deg …, levels,
    rik_version (of the rik that computed the row), length_deg (NaN on failure),
    max_mid_error (the loop's d of eq. (12)), status and reason.

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> curve = self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=60.0)
    >>> start_scan(st.robot, st.path, curve[:2], levels=3, scheduler="inline")["status"].tolist()
    ['ok', 'ok']
    """
    options_for("optimal", levels=levels)  # a bad setting fails here, not in every cell
    digests = (robot_digest(robot), path_digest(path))
    cells = [Start(robot, path, k, tuple(map(float, q)), levels, digests)
             for k, q in enumerate(curve)]
    return run_sweep(loop_from_start, cells, OUTPUTS, out=out, scheduler=scheduler,
                     workers=workers, progress=progress)


def manifold_lengths(robot, path, curve, levels=5, out=None, scheduler=None, workers=None,
                     progress=None) -> np.ndarray:
    """Optimal-loop length (degrees; NaN on failure) from each start in ``curve``.

    The lengths of :func:`start_scan` (by default on a local Dask cluster on all cores).
    """
    df = start_scan(robot, path, curve, levels, out, scheduler, workers, progress)
    return df["length_deg"].to_numpy(dtype=float)


def manifold_minimum(robot, x, q, f, span_deg=3.0, step_deg=0.01):
    """The minimum of ``f`` on the self-motion manifold of x near q (n − m = 1).

    Projects q onto k(q) = x, traces the manifold from there in both directions over
    ``span_deg`` of arc in steps of ``step_deg`` and returns (q_min, f_min, arc_deg), where
    arc_deg is the signed arc length from the projection of q to the minimiser. Used to check
    where a Newton run with null-space optimisation stops relative to the best configuration
    it could have reached.
    """
    _check_step("manifold_minimum", "step_deg", step_deg)
    _check_step("manifold_minimum", "span_deg", span_deg, high=360.0)
    if span_deg < step_deg:
        raise ValueError(f"manifold_minimum: span_deg ({span_deg:g}) must be at least one step "
                         f"({step_deg:g}), or nothing is traced")
    q = project(robot, x, joint_angles(q, robot, name="q"))
    h = np.deg2rad(step_deg)
    d0 = null_direction(robot, q)
    pts, arcs = [q], [0.0]
    for sign in (1.0, -1.0):
        cur, direction = q, sign * d0
        for k in range(1, int(round(span_deg / step_deg)) + 1):
            basis = null_direction(robot, cur)
            nxt = project(robot, x, cur + h * basis * np.sign(basis @ direction))
            direction, cur = nxt - cur, nxt
            pts.append(cur)
            arcs.append(sign * k * step_deg)
    values = np.array([f(p) for p in pts])
    i = int(np.argmin(values))
    return pts[i], float(values[i]), float(arcs[i])
