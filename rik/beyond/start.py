"""Choosing q(0): the self-motion manifold over x(0) and the start that gives the shortest loop.

The paper takes q(0) as given and proposes optimising it (Section 4). Every configuration with
k(q) = x(0) is a valid start; they form the self-motion manifold of x(0), of dimension n − m.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from ..core.newton import NewtonOptions, newton
from .parallel import parallel_map
from ..core.solve import solve


def project(robot, x, q, tol=1e-9):
    """The configuration on k(q) = x reached from q by plain Newton (a retraction)."""
    return newton(robot, q, x, None, NewtonOptions(tol=tol)).q


def null_space_basis(robot, q):
    """Orthonormal basis (n, n − rank) of the null space of J(q)."""
    J = robot.jacobian(q)
    _, S, Vt = np.linalg.svd(J)
    rank = int((S > 1e-10 * S.max()).sum())
    return Vt[rank:].T


def self_motion_curve(robot, x, q, step_deg=2.0, max_points=2000):
    """Trace the one-dimensional self-motion manifold through q (n − m = 1) until it closes.

    Steps of ``step_deg`` along the null-space direction, each projected back onto k(q) = x.
    Returns the configurations (N, n) in order, starting at q; raises RuntimeError when the
    curve has not closed after ``max_points`` points.
    """
    h = np.deg2rad(step_deg)
    pts = [np.asarray(q, dtype=float)]
    direction = null_space_basis(robot, pts[0])[:, 0]
    for _ in range(max_points):
        basis = null_space_basis(robot, pts[-1])
        if basis.shape[1] != 1:
            raise ValueError("self_motion_curve needs exactly one degree of redundancy")
        d = basis[:, 0] * np.sign(basis[:, 0] @ direction)
        nxt = project(robot, x, pts[-1] + h * d)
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
    except (RuntimeError, ValueError):
        return float("nan")


def optimise_start(robot, path, q0, method="optimal", spread_deg=5.0, max_evals=60, **changes):
    """The q(0) on the self-motion manifold of x(0) whose loop is shortest (a local optimum).

    Nelder–Mead over coordinates α of the null space of J at q0 (initial simplex of
    ``spread_deg``), each trial start projected back onto x(0). Returns (best q0, best length,
    length from the given q0).
    """
    x0 = path(0.0)
    q0 = np.asarray(q0, dtype=float)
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


def _optimal_length(job):
    robot, path, q0, levels = job
    return loop_length_from(robot, path, q0, "optimal", levels=levels)


def manifold_lengths(robot, path, curve, levels=5, workers=None, progress=None) -> np.ndarray:
    """Optimal-loop length (degrees; NaN on failure) from each start in ``curve``, on all cores."""
    jobs = [(robot, path, q, levels) for q in curve]
    return np.array(parallel_map(_optimal_length, jobs, workers, progress))
