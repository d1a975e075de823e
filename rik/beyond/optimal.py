"""The optimal closed loop: least energy, eq. (5), on a grid of node points.

    minimise   E(q_1..q_{N-1}) = Σ_{i=0}^{N-1} ‖q_{i+1} − q_i‖²      (q_0 = q_N = q(0))
    subject to k(q_i) = x(s_i),  i = 1..N-1,

the discrete form of eq. (5) (times Δs). Solved by Newton's method on the KKT conditions
(SQP with the exact Lagrangian Hessian). With the unknowns ordered node by node,
[q_i, λ_i], the KKT matrix is banded (each node couples only to its neighbours): it is
assembled as a scipy.sparse matrix and factorised in band storage, in O(N).
"""
from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from scipy.linalg import solve_banded

from dataclasses import dataclass

from ..core.band import check_start
from ..core.options import MethodOptions, Scheme2Options, check_number
from ..core.result import energy as loop_energy
from ..core.result import make_loop
from ..core.robots import task_error
from ..core.solve import register
from ..core.winding import path_winding, winding_offset


class OptimalError(RuntimeError):
    """The SQP iteration did not reach the requested KKT residual."""


@dataclass(frozen=True)
class OptimalOptions(MethodOptions):
    """Options of the optimal loop (``method='optimal'``, beyond the paper).

    Attributes
    ----------
    levels : int
        The grid s = i/N with N = 2**levels (Scheme 2's grid), unless ``intervals`` is given.
    intervals : int or None
        N, the number of intervals of the grid.
    kkt_tol : float
        The SQP stops when the KKT residual max(‖∇E + Jᵀλ‖∞, ‖k(q) − x‖∞) is below it.
    sqp_max_iter : int
        SQP iteration cap; reaching it raises :class:`OptimalError` (``max_iter`` is the Newton
        setting of the warm start).
    newton : NewtonOptions
        The tolerance of q(0) on x(0), and the warm start's Newton settings.
    """

    method = "optimal"
    levels: int = 8
    intervals: int | None = None
    kkt_tol: float = 1e-9
    sqp_max_iter: int = 50

    def __post_init__(self):
        super().__post_init__()
        check_number(self.method, "levels", self.levels, low=1, high=16, integer=True)
        if self.intervals is not None:
            check_number(self.method, "intervals", self.intervals, low=2, integer=True)
        check_number(self.method, "kkt_tol", self.kkt_tol, low=0, low_open=True)
        check_number(self.method, "sqp_max_iter", self.sqp_max_iter, low=1, integer=True)

    @property
    def n_intervals(self) -> int:
        return int(self.intervals or 2 ** self.levels)


def kinematic_hessian(robot, q, h=1e-5):
    """∂²k_j/∂q∂q at each q (b, n) -> (b, m, n, n), by central differences of the analytic J."""
    n = q.shape[-1]
    steps = h * np.eye(n)
    Jp = robot.jacobian(q[None, :, :] + steps[:, None, :])
    Jm = robot.jacobian(q[None, :, :] - steps[:, None, :])
    d = (Jp - Jm) / (2 * h)          # (n_dir, b, m, n): d[k] = ∂J/∂q_k
    H = np.moveaxis(d, 0, -1)        # (b, m, n, n_dir)
    return 0.5 * (H + np.swapaxes(H, -1, -2))


def kkt_matrix(Hq, J):
    """The sparse (COO) KKT matrix [[H, Aᵀ], [A, 0]], unknowns ordered [q_1, λ_1, q_2, λ_2, ...].

    H is block-tridiagonal (4I + Σ_j λ_j ∇²k_j on the diagonal, −2I beside it) and A is
    block-diagonal (J_i), so with this ordering every entry lies within n + m of the diagonal.
    """
    b, m, n = J.shape
    B = n + m
    off = np.arange(b) * B
    rows, cols, vals = [], [], []
    # H_ii (the Lagrangian Hessian of node i)
    a, c = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    rows.append((off[:, None, None] + a).ravel())
    cols.append((off[:, None, None] + c).ravel())
    vals.append(Hq.ravel())
    # −2I between neighbouring nodes, both ways
    a = np.arange(n)
    r = (off[:-1, None] + a).ravel()
    cc = (off[1:, None] + a).ravel()
    rows += [r, cc]
    cols += [cc, r]
    vals += [np.full(r.size, -2.0), np.full(r.size, -2.0)]
    # J_iᵀ and J_i inside each node block
    j, k = np.meshgrid(np.arange(m), np.arange(n), indexing="ij")
    jr = (off[:, None, None] + n + j).ravel()
    kc = (off[:, None, None] + k).ravel()
    rows += [kc, jr]
    cols += [jr, kc]
    vals += [J.ravel(), J.ravel()]
    size = b * B
    return sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                         shape=(size, size))


def solve_banded_kkt(A, rhs, bandwidth):
    """Solve the KKT system by banded LU (LAPACK gbsv): O(N · bandwidth²) for N nodes."""
    ab = np.zeros((2 * bandwidth + 1, A.shape[0]))
    ab[bandwidth + A.row - A.col, A.col] = A.data
    return solve_banded((bandwidth, bandwidth), ab, rhs, check_finite=False)


def optimal_loop(robot, path, q0, options: OptimalOptions = OptimalOptions(), warm=None,
                 progress=None):
    """The closed loop of least energy, eq. (5), on the grid s = i/N (SQP, O(N) per step).

    N is ``options.n_intervals``. ``warm`` is a :class:`rik.core.result.Loop` to start from
    (interpolated onto the grid); by default a Scheme 2 loop on the same grid is computed
    first, and its time counted. The KKT residual must fall below ``options.kkt_tol``; the
    returned Loop's ``info`` holds it, the SQP iteration count and the energy. On a path that
    goes round the base the loop ends at q(0) + 2πk (:mod:`rik.core.winding`).

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = optimal_loop(st.robot, st.path, st.q0, OptimalOptions(levels=5))
    >>> loop.closed, loop.info["kkt_residual"] < 1e-9
    (True, True)
    """
    t0 = time.perf_counter()
    q0 = check_start(robot, path, q0, options.newton.tol)
    N = options.n_intervals
    tol, max_iter = options.kkt_tol, options.sqp_max_iter
    s = np.arange(N + 1) / N
    k = path_winding(robot, path)
    q_end = q0 + winding_offset(k)
    warm_seconds = 0.0
    if warm is None:
        from ..core.scheme2 import scheme2

        warm = scheme2(robot, path, q0, Scheme2Options(levels=options.levels,
                                                       newton=options.newton))
        warm_seconds = warm.seconds
        t0 = time.perf_counter()
    Q = warm.at(s)[1:-1].copy()
    X = path(s[1:-1])
    b, n, m = N - 1, robot.n_joints, robot.task_dim

    def objective(Q):  # eq. (5) times Δs = 1/N: Σ‖q_{i+1} − q_i‖²
        return loop_energy(s, np.vstack([q0, Q, q_end])) / N

    def grad_energy(Q):
        full = np.vstack([q0, Q, q_end])
        return 2.0 * (2.0 * full[1:-1] - full[:-2] - full[2:])

    def merit(Q, mu):
        c = -task_error(robot, X, robot.fk(Q))
        return objective(Q) + mu * np.abs(c).sum()

    J = robot.jacobian(Q)
    g = grad_energy(Q)
    # least-squares multipliers to start: λ_i = −(J_i J_iᵀ)⁻¹ J_i ∇_i E
    lam = -np.linalg.solve(J @ np.swapaxes(J, 1, 2), (J @ g[:, :, None]))[:, :, 0]
    fk_evals, kkt = b, np.inf
    for it in range(1, max_iter + 1):
        c = -task_error(robot, X, robot.fk(Q))
        r_q = g + (np.swapaxes(J, 1, 2) @ lam[:, :, None])[:, :, 0]
        kkt = max(np.abs(r_q).max(), np.abs(c).max())
        if kkt < tol:
            break
        Hq = 4.0 * np.eye(n) + np.einsum("bj,bjkl->bkl", lam, kinematic_hessian(robot, Q))
        rhs = -np.concatenate([r_q, c], axis=1).ravel()
        step = solve_banded_kkt(kkt_matrix(Hq, J), rhs, n + m).reshape(b, n + m)
        dQ, lam_new = step[:, :n], lam + step[:, n:]
        # backtracking on the l1 merit function E + μ‖c‖₁
        mu = 2.0 * np.abs(lam_new).max() + 1.0
        phi0 = merit(Q, mu)
        slope = (g * dQ).sum() - mu * np.abs(c).sum()
        alpha = 1.0
        while alpha > 1e-8:
            trial = Q + alpha * dQ
            fk_evals += b
            if merit(trial, mu) <= phi0 + 1e-4 * alpha * min(slope, 0.0):
                break
            alpha *= 0.5
        Q = Q + alpha * dQ
        lam = lam + alpha * (lam_new - lam)
        J = robot.jacobian(Q)
        g = grad_energy(Q)
        fk_evals += b
        if progress:
            progress(it, max_iter)
    else:
        raise OptimalError(f"SQP stopped after {max_iter} iterations with KKT residual {kkt:.2e} "
                           f"(asked for {tol:g})")
    q = np.vstack([q0, Q, q_end])
    loop = make_loop(robot, path, s, q, method="optimal", seconds=time.perf_counter() - t0,
                     iterations=it - 1, fk_evals=fk_evals, options=options.as_dict(), winding=k)
    loop.info = {"kkt_residual": float(kkt), "sqp_iterations": it - 1, "energy": loop.energy,
                 "warm_start": warm.method, "warm_length_deg": warm.length_deg,
                 "warm_seconds": warm_seconds}
    return loop


register("optimal", optimal_loop, OptimalOptions)
