"""The optimal closed loop: least energy, eq. (5), on a grid of node points.

    minimise   E(q_1..q_{N-1}) = Σ_{i=0}^{N-1} ‖q_{i+1} − q_i‖²      (q_0 = q(0), q_N = q(0) + 2πk)
    subject to k(q_i) = x(s_i),  i = 1..N-1,

the discrete form of eq. (5) (times Δs). Solved by Newton's method on the KKT conditions
(SQP with the Lagrangian Hessian: the robot's analytic second derivatives, its
``weighted_hessian``, where it has them, as the paper's two robots and URDF arms do; else
differences of its analytic Jacobian). Each node couples only to its neighbours, so a Newton
step costs O(N). It is taken in the null space of the constraints (:func:`reduced_step`): the
linearised constraint J_i dq_i = −c_i fixes dq_i up to a move z_i in the null space of J_i,
and the z_i solve a block-tridiagonal, symmetric positive definite system with blocks of size
n − m — a banded Cholesky factorisation. Where that system is not positive definite the
step is taken on it convexified, shifted by the smallest multiple of the identity that makes
it so (:func:`fallback_step`); where a J_i loses rank (or no shift helps), on the full KKT
matrix [[H, Aᵀ], [A, 0]], unknowns ordered [q_1, λ_1, q_2, λ_2, ...], factorised by banded LU.

The default warm start is cheap (:func:`rik.beyond.optimal.cascade_warm_start`): a coarse
Scheme 2 loop with large Newton steps, whose optimum is refined by doubling the grid
(interpolated) and re-solving.

"Least" is among loops whose nodes lie on the path (to the KKT tolerance). Another method's
loop on the same grid may have a slightly lower energy, since its nodes may each miss the path
by up to the Newton tolerance and so cut corners. The optimum is also a local one: the
SQP converges to the optimum nearest its warm start.
On a path round the base the loop ends at q(0) + 2πk, the same posture (:mod:`rik.core.winding`).
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
from numpy.linalg import LinAlgError  # what scipy.linalg raises too

from ..core.band import check_start
from ..core.options import (MAX_INTERVALS, MAX_LEVELS, MethodOptions, Scheme2Options,
                             NEWTON_FIELDS, OptionError, changed, check_number,
                             check_winding, method_options)
from ..core.result import clock, energy as loop_energy, make_loop, trajectory_length
from ..core.robots import task_error
from ..core.smalllinalg import inverse_and_det
from ..core.solve import register
from ..core.winding import (joint_turns, least_energy_class, loop_winding, winding_classes,
                            winding_offset)

# the warm start's coarse Scheme 2 takes Newton steps up to 10° (the paper's Δ is 0.5°): its
# loop only starts the SQP, and long steps make it a fraction of the tracker's time
COARSE_STEP = float(np.deg2rad(10.0))
# the SQP's line search: the l1 penalty weight over ‖λ‖∞ (above 1: the penalty is exact near a
# KKT point, whose multipliers the iterates' λ approach), and how many second-order
# corrections a rejected full step gets
MERIT_PENALTY = 1.5
SOC_STEPS = 3


class OptimalError(RuntimeError):
    """The SQP iteration did not reach the requested KKT residual."""


@dataclass(frozen=True)
class OptimalOptions(MethodOptions):
    """Options of the optimal loop (``method='optimal'``, beyond the paper).

    Attributes
    ----------
    levels : int
        The grid s = i/N with N = 2**levels (Scheme 2's grid), unless ``intervals`` is given;
        also the levels of the full Scheme 2 loop that starts the SQP when the cheap warm start
        does not lead to an optimum.
    intervals : int or None
        N, the number of intervals of the grid.
    kkt_tol : float
        The SQP stops when the KKT residual max(‖∇E + Jᵀλ‖∞, ‖k(q) − x‖∞) is below it (its
        first part does not depend on the task's unit of length, its second is in that unit:
        for an arm far smaller or larger than the paper's, scale it with ``tol``).
    sqp_max_iter : int
        SQP iteration cap per grid; reaching it raises :class:`OptimalError` (``max_iter`` is
        the Newton setting of the warm start).
    coarse_levels : int
        The cheap warm start's coarse Scheme 2 has 2**coarse_levels intervals.
    coarse_step : float
        ... and takes Newton steps up to this length, radians (10°; the paper's Δ is 0.5°); a
        length not above the Newton step Δ is not read (the steps are then Δ).
    winding : {'best', 'path', 'none'} or tuple of int
        On a path round the base, the loop's winding class, as for
        :class:`rik.core.options.BandOptions` ('best': the class of lowest energy, within the joint
        limits first); the warm
        start's Scheme 2 runs in the same class.
    newton : NewtonOptions
        The tolerance of q(0) on x(0), and the warm start's Newton settings.
    """

    method = "optimal"
    levels: int = 8
    intervals: int | None = None
    kkt_tol: float = 1e-9
    sqp_max_iter: int = 50
    coarse_levels: int = 3
    coarse_step: float = float(COARSE_STEP)
    winding: str | tuple = "best"

    def check(self):
        super().check()
        check_number(self.method, "levels", self.levels, low=1, high=MAX_LEVELS, integer=True)
        if self.intervals is not None:
            check_number(self.method, "intervals", self.intervals, low=2, high=MAX_INTERVALS,
                         integer=True)
        check_number(self.method, "kkt_tol", self.kkt_tol, low=0, low_open=True)
        check_number(self.method, "sqp_max_iter", self.sqp_max_iter, low=1, integer=True)
        check_number(self.method, "coarse_levels", self.coarse_levels, low=1, high=MAX_LEVELS,
                     integer=True)
        check_number(self.method, "coarse_step", self.coarse_step, low=0, low_open=True)
        object.__setattr__(self, "winding", check_winding(self.method, self.winding))

    def ignored(self) -> dict:
        ignored = super().ignored()
        if self.coarse_step <= self.newton.step:
            ignored["coarse_step"] = ("the warm start takes the longer of coarse_step and the "
                                      "Newton step Δ, here Δ")
        return ignored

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


def _weighted_hessian(robot):
    """The robot's ``weighted_hessian``, or None where it has none or where a subclass
    redefines ``jacobian`` below the class that defines it (the hook would then belong to
    other kinematics: differences of the robot's own Jacobian are right)."""
    own = getattr(robot, "weighted_hessian", None)
    if own is None:
        return None
    mro = type(robot).__mro__
    hook = next((c for c in mro if "weighted_hessian" in vars(c)), None)
    jac = next((c for c in mro if "jacobian" in vars(c)), None)
    if hook is not None and jac is not None and not issubclass(hook, jac):
        return None
    return own


def _checked_hessian(robot, own, Q, lam):
    b, n = Q.shape
    H = own(Q, lam)
    if np.shape(H) != (b, n, n):
        raise ValueError(f"{robot.name}: weighted_hessian gave shape {np.shape(H)} for {b} "
                         f"configurations; it must return Σ_j w_j ∇²k_j, of shape {(b, n, n)}")
    return H


def lagrangian_hessian(robot, Q, lam):
    """Σ_j λ_j ∇²k_j at each node (b, n, n): the robot's ``weighted_hessian`` where it has one,
    else from :func:`kinematic_hessian`."""
    own = _weighted_hessian(robot)
    if own is not None:
        return _checked_hessian(robot, own, Q, lam)
    return np.einsum("bj,bjkl->bkl", lam, kinematic_hessian(robot, Q))


def kkt_matrix(Hq, J):
    """The sparse (COO) KKT matrix [[H, Aᵀ], [A, 0]], unknowns ordered [q_1, λ_1, q_2, λ_2, ...].

    H is block-tridiagonal (4I + Σ_j λ_j ∇²k_j on the diagonal, −2I beside it) and A is
    block-diagonal (J_i), so with this ordering every entry lies within n + m of the diagonal.
    """
    import scipy.sparse as sp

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
    from scipy.linalg import solve_banded

    ab = np.zeros((2 * bandwidth + 1, A.shape[0]))
    ab[bandwidth + A.row - A.col, A.col] = A.data
    return solve_banded((bandwidth, bandwidth), ab, rhs, check_finite=False)


def lagrangian_curvature(robot, Q, J, lam, D, h=1e-7):
    """(Σ_j λ_j ∇²k_j) d at each node, for the k directions D (b, n, k) -> (b, n, k).

    With the robot's analytic ``weighted_hessian`` (the paper's two robots and URDF arms have
    one), that
    matrix applied to D. Otherwise the constraint part of the Lagrangian Hessian applied to a
    direction is the directional derivative of Jᵀλ; forward differences of the analytic J
    (given at Q, step ``h``) along the unit directions cost k Jacobian evaluations per node
    instead of the 2n of :func:`kinematic_hessian`.
    """
    own = _weighted_hessian(robot)
    if own is not None:
        return _checked_hessian(robot, own, Q, lam) @ D
    scale = np.sqrt(np.einsum("bnk,bnk->bk", D, D))          # (b, k)
    unit = D / np.where(scale > 0, scale, 1.0)[:, None, :]
    Jd = robot.jacobian(Q[None] + h * np.moveaxis(unit, 2, 0))  # (k, b, m, n)
    # (Jd − J)ᵀλ as a stacked matrix product: numpy's einsum over four axes is twice as slow
    dJTlam = np.moveaxis((np.swapaxes(Jd - J[None], 2, 3) @ lam[:, :, None])[..., 0], 0, 2) / h
    return dJTlam * scale[:, None, :]


def null_space(J, rank_tol=1e-10, previous=None):
    """Per node, J_i⁺ (b, n, m) and a basis Z_i (b, n, n − m) of J_i's null space.

    J⁺ = Jᵀ(JJᵀ)⁻¹ by the closed-form small inverses; Z from Householder reflections of Jᵀ,
    vectorised over the nodes (numpy's batched QR pays a LAPACK call per node), orthonormal;
    for n = 3, m = 2 the normalised cross product of J's rows. None when some J_i has (nearly)
    lost rank: its smallest singular value below ``rank_tol`` times its scale.

    For other sizes, ``previous``, the basis at the SQP's previous iterate, is projected onto
    the new null space instead, Z = (I − J⁺J) Z_prev: two small products instead of the
    reflections (for n = 3, m = 2 it is not used). The SQP step does not depend on the basis,
    only on the space it spans, and the projected one stays close to orthonormal while the
    iterates move little; where it is not (the Gershgorin bound of ZᵀZ's smallest eigenvalue
    below ½), the reflections are used.
    """
    b, m, n = J.shape
    JT = np.swapaxes(J, 1, 2)
    G = J @ JT
    Ginv, det = inverse_and_det(G)
    # det(JJᵀ) = Π σ_k²: a σ below rank_tol · scale makes det fall below this bound
    scale = max(1.0, float(np.abs(G).max()))
    if not det.min() > rank_tol ** 2 * scale ** m:
        return None
    pinv = JT @ Ginv
    if (n, m) == (3, 2):  # one redundant degree in the plane or space: the cross product
        z = np.cross(J[:, 0], J[:, 1])
        return pinv, (z / np.sqrt(np.einsum("bi,bi->b", z, z))[:, None])[:, :, None]
    if previous is not None and previous.shape == (b, n, n - m):
        Z = previous - pinv @ (J @ previous)
        gram = np.swapaxes(Z, 1, 2) @ Z
        diag = np.einsum("bii->bi", gram)
        if (2.0 * diag - np.abs(gram).sum(2)).min() > 0.5:  # Gershgorin: λ_min(ZᵀZ) > ½
            return pinv, Z
    # Householder vectors v_k of Jᵀ (only the columns still to reduce are updated), then
    # Z = H_1 ⋯ H_m [0; I]: the last n − m columns of the orthogonal factor
    A, vs = JT.copy(), []
    for k in range(m):
        v = np.zeros((b, n))
        v[:, k:] = A[:, k:, k]
        v[:, k] += np.copysign(np.sqrt(np.einsum("bi,bi->b", v, v)), v[:, k])
        v /= np.sqrt(np.einsum("bi,bi->b", v, v))[:, None]
        if k + 1 < m:
            A[:, :, k + 1:] -= 2.0 * v[:, :, None] * np.einsum("bi,bij->bj", v, A[:, :, k + 1:])[:, None, :]
        vs.append(v)
    Z = np.zeros((b, n, n - m))
    Z[:, m:, :] = np.eye(n - m)
    for v in reversed(vs):
        Z -= 2.0 * v[:, :, None] * np.einsum("bi,bij->bj", v, Z)[:, None, :]
    return pinv, Z


def _neighbours(v):
    """v_{i−1} + v_{i+1} for node rows v (b, n), with the fixed ends contributing zero."""
    out = np.zeros_like(v)
    out[1:] += v[:-1]
    out[:-1] += v[1:]
    return out


@functools.lru_cache(maxsize=32)
def _band_index(b, d):
    """Where the upper triangle of a block-tridiagonal matrix (b blocks d × d) sits in LAPACK's
    upper band storage (bandwidth 2d − 1): diagonal-block and off-diagonal-block positions."""
    u = 2 * d - 1
    a, c = np.triu_indices(d)
    blk = np.arange(b) * d
    rd, cd = (blk[:, None] + a).ravel(), (blk[:, None] + c).ravel()
    aa, cc = np.meshgrid(np.arange(d), np.arange(d), indexing="ij")
    ro, co = (blk[:-1, None, None] + aa).ravel(), (blk[1:, None, None] + cc).ravel()
    return u, (u + rd - cd, cd), (u + ro - co, co), (a, c)


@functools.lru_cache(maxsize=None)
def _lapack(name):
    from scipy.linalg import lapack

    return getattr(lapack, name)


def banded_cholesky_solve(ab, rhs):
    """x with A x = rhs, A symmetric positive definite in LAPACK's upper band storage ``ab``.

    What ``scipy.linalg.solveh_banded(ab, rhs, check_finite=False)`` computes, by the same
    LAPACK routines (ptsv for a tridiagonal A, else pbsv), called directly: scipy's checks
    and look-ups cost about as much as the factorisation of these small bands. Raises
    LinAlgError when A is not positive definite.
    """
    if ab.shape[1] == 1:  # one unknown (one inner node, one degree of redundancy): f2py's
        a = ab[-1, 0]      # ptsv wrapper refuses an empty off-diagonal
        if not a > 0:
            raise LinAlgError("1th leading minor not positive definite")
        return rhs / a
    if ab.shape[0] == 2:
        *_, x, info = _lapack("dptsv")(ab[1], ab[0, 1:], rhs)
    else:
        _, x, info = _lapack("dpbsv")(ab, rhs, lower=0)
    if info > 0:
        raise LinAlgError(f"{info}th leading minor not positive definite")
    if info < 0:
        raise ValueError(f"illegal value in argument {-info} of LAPACK's band solver")
    return x


def reduced_step(robot, Q, J, lam, g, c, basis, shift=0.0):
    """The SQP step (dQ, λ_new) in the null space of the linearised constraints.

    dq_i = −J_i⁺ c_i + Z_i z_i satisfies J_i dq_i = −c_i; the z_i solve
    Zᵀ H Z z = −Zᵀ (∇E + H Y p), block-tridiagonal with blocks (n − m) × (n − m) and positive
    definite near a minimum: one banded Cholesky solve. The new multipliers follow from the
    first KKT row, λ_i = −J_i⁺ᵀ (∇E + H dq)_i. Raises LinAlgError when Zᵀ H Z (plus
    ``shift`` times the identity, :func:`fallback_step`) is not positive definite.
    """
    pinv, Z = basis
    b, _, d = Z.shape
    Yp = -(pinv @ c[:, :, None])[:, :, 0]
    D = np.concatenate([Z, Yp[:, :, None]], axis=2)
    WD = 4.0 * D + lagrangian_curvature(robot, Q, J, lam, D)   # the node blocks of H applied
    WZ, WY = WD[:, :, :d], WD[:, :, d]
    Zt = np.swapaxes(Z, 1, 2)
    diag = Zt @ WZ
    diag = 0.5 * (diag + np.swapaxes(diag, 1, 2)) + shift * np.eye(d)
    off = -2.0 * (Zt[:-1] @ Z[1:])
    rhs = -(Zt @ (g + WY - 2.0 * _neighbours(Yp))[:, :, None])[:, :, 0]
    u, (rd, cd), (ro, co), (a, cc) = _band_index(b, d)
    ab = np.zeros((u + 1, b * d))
    ab[rd, cd] = diag[:, a, cc].ravel()
    ab[ro, co] = off.ravel()
    z = banded_cholesky_solve(ab, rhs.ravel()).reshape(b, d)
    dQ = Yp + (Z @ z[:, :, None])[:, :, 0]
    Hdq = WY + (WZ @ z[:, :, None])[:, :, 0] - 2.0 * _neighbours(dQ)
    lam_new = -(np.swapaxes(pinv, 1, 2) @ (g + Hdq)[:, :, None])[:, :, 0]
    return dQ, lam_new


# shifts tried, in units of the energy's own curvature 4 (per node), where ZᵀHZ is not positive
# definite: the smallest that makes it so convexifies the step. A shift δ = β − λ_min(ZᵀHZ)
# instead (β a fraction 1e-3, 1e-2, 1e-1 of its largest diagonal entry) bounds the step better
# (at 1e-2: 16 rad at most against 228 over the 381 starts of both paths' scans at 5° steps,
# 33 nodes), but took up to 10 SQP iterations against 5, and at 1e-3 and 1e-1 it lost 2 of
# those starts, all of which this list keeps
CONVEXIFY_SHIFTS = tuple(4.0 * 10.0 ** k for k in range(-4, 7))


def fallback_step(robot, Q, J, lam, g, c, basis, s, iteration):
    """The SQP step where :func:`reduced_step` fails. Where ZᵀHZ is not positive definite (the
    iterate is not near a minimum: a full KKT step would head for a saddle of the Lagrangian,
    uphill for the merit function, and the line search would stall) ZᵀHZ + δI with the
    smallest δ of CONVEXIFY_SHIFTS that makes it positive definite; where a Jacobian has
    lost rank (no ``basis``), the full KKT matrix (:func:`full_kkt_step`)."""
    if basis is not None:
        for shift in CONVEXIFY_SHIFTS:
            try:
                return reduced_step(robot, Q, J, lam, g, c, basis, shift)
            except LinAlgError:
                continue
    try:
        return full_kkt_step(robot, Q, J, lam, g, c)
    except LinAlgError:
        raise OptimalError(singular_kkt_message(J, s[1:-1], iteration)) from None


def full_kkt_step(robot, Q, J, lam, g, c):
    """The SQP step from the full KKT matrix (banded LU): :func:`fallback_step`'s last resort,
    where a Jacobian has lost rank or no shift makes the reduced system positive definite."""
    b, m, n = J.shape
    r_q = g + (np.swapaxes(J, 1, 2) @ lam[:, :, None])[:, :, 0]
    Hq = 4.0 * np.eye(n) + lagrangian_hessian(robot, Q, lam)
    rhs = -np.concatenate([r_q, c], axis=1).ravel()
    step = solve_banded_kkt(kkt_matrix(Hq, J), rhs, n + m).reshape(b, n + m)
    return step[:, :n], lam + step[:, n:]


def singular_kkt_message(J, s, iteration) -> str:
    """Why the SQP's KKT matrix is singular: the nodes (parameters ``s``) where J has lost rank."""
    m = J.shape[1]
    ranks = np.linalg.matrix_rank(J)
    lost = np.flatnonzero(ranks < m)
    if not lost.size:
        return f"the SQP's KKT matrix is singular at iteration {iteration}"
    return (f"the SQP's KKT matrix is singular: the Jacobian has rank {ranks[lost[0]]} < {m} at "
            f"{lost.size} of {len(ranks)} nodes (the first at s = {s[lost[0]]:.4g}), where the "
            f"arm cannot move its tool in every direction of the task; an arm that moves in "
            f"the x-y plane needs the planar task (--task planar; task='planar' for a URDF "
            f"arm)")


def sqp(robot, path, q0, s, Q, tol=1e-9, max_iter=50, progress=None, q_end=None):
    """Newton's method on the KKT conditions of eq. (5) on the uniform grid s (s_i = i/N), from
    interior nodes Q; away from a minimum, where the reduced Hessian is not positive definite,
    with it shifted to be so (:func:`fallback_step`).

    The loop runs from q0 to ``q_end`` (q0 + 2πk on a winding path; q0 by default).

    Returns (Q, kkt_residual, iterations, fk_evals, fallbacks); raises OptimalError when the
    KKT residual max(‖∇E + Jᵀλ‖∞, ‖k(q) − x‖∞) is still above ``tol`` after ``max_iter``
    steps. ``fallbacks`` counts the steps :func:`fallback_step` took (a convexified reduced step
    or the full KKT matrix) where the reduced step could not be taken.
    """
    Q = np.array(Q, dtype=float)
    X = path(s[1:-1])
    b = len(Q)
    q_end = q0 if q_end is None else q_end
    ends = _ends(q0, q_end, b)

    def grad_energy(Q):
        return 2.0 * (2.0 * Q - _neighbours(Q) - ends)

    def constraint(Q):
        return -task_error(robot, X, robot.fk(Q))

    step = s[1] - s[0]  # Δs = 1/N of the uniform grid

    def energy(Q):  # eq. (5) times Δs, Σ‖q_{i+1} − q_i‖²: the scale of grad_energy
        return step * loop_energy(s, np.vstack([q0, Q, q_end]))

    J, g, c = robot.jacobian(Q), grad_energy(Q), constraint(Q)
    E = energy(Q)
    basis = null_space(J)
    # least-squares multipliers to start: λ_i = −J_i⁺ᵀ ∇_i E
    # (least squares too where a J_i has lost rank: J⁺ from the SVD)
    lam = -(np.swapaxes(basis[0] if basis is not None else np.linalg.pinv(J), 1, 2)
            @ g[:, :, None])[:, :, 0]
    fk_evals, kkt, fallbacks, mu = b, np.inf, 0, 0.0
    previous = None  # the basis of the previous iterate
    for it in range(1, max_iter + 1):
        r_q = g + (np.swapaxes(J, 1, 2) @ lam[:, :, None])[:, :, 0]
        kkt = max(np.abs(r_q).max(), np.abs(c).max())
        if kkt < tol:
            if progress:  # converged before max_iter: the run is done
                progress(max_iter, max_iter)
            return Q, float(kkt), it - 1, fk_evals, fallbacks
        if basis is False:
            basis = null_space(J, previous=previous)
        try:
            if basis is None:
                raise LinAlgError("a constraint Jacobian lost rank")
            dQ, lam_new = reduced_step(robot, Q, J, lam, g, c, basis)
        except LinAlgError:
            dQ, lam_new = fallback_step(robot, Q, J, lam, g, c, basis, s, it)
            fallbacks += 1
        # backtracking on the l1 merit function E + μ‖c‖₁ (μ above ‖λ‖∞, the exact-penalty
        # bound; never lowered, so that every step is judged by the same function or a stricter
        # one); a rejected full step first gets up to SOC_STEPS second-order corrections
        # −J⁺c(trial), J⁺ at Q (the remedy for the Maratos effect: the curvature of k(q) makes
        # c grow along a step that is right, and the merit function would cut it short)
        mu = max(mu, MERIT_PENALTY * np.abs(lam_new).max())
        phi0 = E + mu * np.abs(c).sum()
        slope = (g * dQ).sum() - mu * np.abs(c).sum()
        alpha = 1.0
        while True:
            trial = Q + alpha * dQ
            c_trial = constraint(trial)
            E_trial = energy(trial)
            fk_evals += b
            if (E_trial + mu * np.abs(c_trial).sum() <= phi0 + 1e-4 * alpha * min(slope, 0.0)
                    or alpha < 1e-8):
                break
            if alpha == 1.0 and basis is not None:
                accepted = False
                corrected, c_corrected = trial, c_trial
                for _ in range(SOC_STEPS):  # chord steps: J⁺ of the step's start
                    corrected = corrected - (basis[0] @ c_corrected[:, :, None])[:, :, 0]
                    c_corrected = constraint(corrected)
                    E_corrected = energy(corrected)
                    fk_evals += b
                    accepted = (E_corrected + mu * np.abs(c_corrected).sum()
                                <= phi0 + 1e-4 * min(slope, 0.0))
                    if accepted:
                        break
                if accepted:
                    trial, c_trial, E_trial = corrected, c_corrected, E_corrected
                    break
            alpha *= 0.5
        Q, c, E = trial, c_trial, E_trial
        lam = lam + alpha * (lam_new - lam)
        J, g = robot.jacobian(Q), grad_energy(Q)
        # the next basis, when a further step is needed, from this one (None where J lost rank)
        previous = basis[1] if basis else None
        basis = False
        if progress:
            progress(it, max_iter)
    raise OptimalError(f"SQP stopped after {max_iter} iterations with KKT residual {kkt:.2e} "
                       f"(asked for {tol:g})")


def _ends(q0, q_end, b):
    """q(0) and q(s_max) in the rows of the first and last interior nodes (fixed neighbours)."""
    e = np.zeros((b, len(q0)))
    e[0] += q0
    e[-1] += q_end
    return e


def interpolate(s, q, s_new):
    """q at s_new, linear between the nodes (s, q), as :meth:`rik.core.result.Loop.at`."""
    return np.stack([np.interp(s_new, s, q[:, j]) for j in range(q.shape[1])], -1)


def doubling_grids(intervals, coarse_levels):
    """The grids of the warm-start cascade: ``intervals`` halved while even and ≥ 2**coarse_levels.

    >>> doubling_grids(256, 3)
    [8, 16, 32, 64, 128, 256]
    >>> doubling_grids(200, 3)
    [25, 50, 100, 200]
    """
    grids = [int(intervals)]
    while grids[-1] % 2 == 0 and grids[-1] // 2 >= 2 ** coarse_levels:
        grids.append(grids[-1] // 2)
    return grids[::-1]


def cascade_warm_start(robot, path, q0, intervals, options=None, q_end=None):
    """A cheap warm start for the optimal loop on ``intervals`` intervals.

    A coarse Scheme 2 loop (``coarse_levels`` levels, Newton steps up to ``coarse_step``
    instead of the paper's 0.5°; both from :class:`OptimalOptions`) starts the SQP on the
    coarsest grid of :func:`rik.beyond.optimal.doubling_grids`; each optimum, interpolated,
    starts the next grid, up to (not including) the final one. Returns ((s, q), label): nodes
    to interpolate from.

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> (s, q), label = cascade_warm_start(st.robot, st.path, st.q0, 32)
    >>> s.shape, q.shape, label
    ((17,), (17, 3), 'scheme2 (levels=3) refined by grid doubling')
    """
    from ..core.newton import NewtonError
    from ..core.result import LoopError
    from ..core.scheme2 import scheme2

    options = options or OptimalOptions()
    q_end = q0 if q_end is None else q_end
    levels, newton, winding = options.coarse_levels, options.newton, options.winding
    if winding == "best":  # called on its own: the class of q_end, which the SQP keeps
        winding = tuple(joint_turns(robot, q0, q_end).tolist())
    try:
        long_steps = newton.with_(step=max(options.coarse_step, newton.step))
        loop = scheme2(robot, path, q0, Scheme2Options(levels=levels, newton=long_steps,
                                                       winding=winding))
    except (NewtonError, LoopError):  # large steps failed on this path: the configured ones
        loop = scheme2(robot, path, q0, Scheme2Options(levels=levels, newton=newton,
                                                       winding=winding))
    label = f"scheme2 (levels={levels}) refined by grid doubling"
    s_prev, q_prev = loop.s, loop.q
    for N in doubling_grids(intervals, levels)[:-1]:
        s = np.arange(N + 1) / N
        Q = sqp(robot, path, q0, s, interpolate(s_prev, q_prev, s)[1:-1], options.kkt_tol,
                options.sqp_max_iter, q_end=q_end)[0]
        s_prev, q_prev = s, np.vstack([q0, Q, q_end])
    return (s_prev, q_prev), label


def optimal_loop(robot, path, q0, options: OptimalOptions = OptimalOptions(), warm=None,
                 progress=None):
    """The closed loop of least energy, eq. (5), on the grid s = i/N (SQP, O(N) per step).

    N is ``options.n_intervals``. ``warm`` is a :class:`rik.core.result.Loop` to start from
    (interpolated onto the grid); by default the cheap start of
    :func:`rik.beyond.optimal.cascade_warm_start` is computed first; should it not lead to an
    optimum, a full Scheme 2 loop (2**levels intervals, interpolated onto the grid) starts the
    SQP. Where ``warm`` starts every winding class the loop may take (one, off a path round the
    base), the options that set the warm start (``coarse_levels``, ``coarse_step``, the Newton
    settings other than ``tol``) are not read, and refused. The loop's ``seconds`` are end to
    end (the warm start included when computed here); ``info`` holds the warm start's share,
    the KKT residual (it must fall below ``options.kkt_tol``), the SQP iteration count and the
    time of the SQP call on the final grid (``sqp_seconds``, what IPOPT's solve call compares
    with), the energy and ``fallback_steps``, how many of the final grid's SQP steps were not
    the reduced Newton step of a minimum's neighbourhood (:func:`fallback_step`; the warm
    start's coarser grids are not counted).

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = optimal_loop(st.robot, st.path, st.q0, OptimalOptions(levels=5))
    >>> loop.closed, loop.info["kkt_residual"] < 1e-9
    (True, True)
    """
    options = method_options(OptimalOptions, options)
    if warm is not None:
        q0 = check_start(robot, path, q0, options.newton.tol)
        # a class warm does not start computes its own warm start, which reads them
        if options.winding != "best" or len(winding_classes(robot, path, q0)) == 1:
            _refuse_warm_start_settings(options)
    return _optimal_loop(robot, path, q0, options, warm, progress)


def _refuse_warm_start_settings(options):
    unread = [n for n in ("coarse_levels", "coarse_step") if changed(options, n)] + [
        n for n in NEWTON_FIELDS if n != "tol" and changed(options.newton, n)]
    if unread:
        they = "they set" if len(unread) > 1 else "it sets"
        raise OptionError(f"method 'optimal' does not read {', '.join(map(repr, unread))}: "
                          f"{they} the warm start, and warm= gives it")


def _optimal_loop(robot, path, q0, options, warm, progress):
    """:func:`optimal_loop` after its checks of the options."""
    if options.winding == "best":  # the class of lowest energy, on a path round the base
        def run(o, p):  # a warm loop starts the class it is in; the others compute their own
            same = warm is not None and np.array_equal(
                joint_turns(robot, warm.q[0], warm.q[-1]), loop_winding(robot, path, q0, o.winding))
            return _optimal_loop(robot, path, q0, o, warm if same else None, p)

        return least_energy_class(run, robot, path, q0, options, fails=(OptimalError,),
                                  progress=progress)
    t0 = clock()
    q0 = check_start(robot, path, q0, options.newton.tol)
    N = options.n_intervals
    tol, max_iter = options.kkt_tol, options.sqp_max_iter
    s = np.arange(N + 1) / N
    k = loop_winding(robot, path, q0, options.winding)
    q_end = q0 + winding_offset(k)
    turns = None if warm is None else joint_turns(robot, warm.q[0], warm.q[-1])
    if turns is not None and not np.array_equal(turns, k):
        raise ValueError(f"warm is a loop of winding {turns.tolist()}; this loop's class "
                         f"(winding={options.winding!r}) is {k.tolist()}")

    sqp_seconds = []

    def run(ws, wq):
        Q0 = interpolate(ws, wq, s)[1:-1]
        t = clock()
        try:
            return sqp(robot, path, q0, s, Q0, tol, max_iter, progress, q_end=q_end)
        finally:
            sqp_seconds.append(clock() - t)

    if warm is None:
        try:
            (ws, wq), label = cascade_warm_start(robot, path, q0, N, options, q_end)
            warm_seconds = clock() - t0
            result = run(ws, wq)
        except OptimalError:  # the cheap start did not lead to an optimum: the full Scheme 2 start
            from ..core.scheme2 import scheme2

            warm = scheme2(robot, path, q0, Scheme2Options(
                levels=options.levels, newton=options.newton, winding=options.winding))
            (ws, wq), label = (warm.s, warm.q), "scheme2"
            warm_seconds = clock() - t0
            result = run(ws, wq)
    else:
        (ws, wq), label, warm_seconds = (warm.s, warm.q), warm.method, 0.0
        result = run(ws, wq)
    Q, kkt, iterations, fk_evals, fallbacks = result
    q = np.vstack([q0, Q, q_end])
    loop = make_loop(robot, path, s, q, method="optimal", seconds=clock() - t0,
                     iterations=iterations, fk_evals=fk_evals, options=options.as_dict(),
                     winding=k)
    if not loop.max_node_error < options.newton.tol:  # a loose kkt_tol left the nodes off
        raise OptimalError(f"the SQP stopped at a KKT residual of {kkt:.3g} (kkt_tol "
                           f"{tol:g}) with a node {loop.max_node_error:.3g} off the path, "
                           f"not within the tolerance {options.newton.tol:g}; lower kkt_tol")
    loop.info = {"kkt_residual": kkt, "sqp_iterations": iterations, "energy": loop.energy,
                 "warm_start": label, "warm_length_deg": trajectory_length(wq),
                 "warm_seconds": warm_seconds, "sqp_seconds": sqp_seconds[-1],
                 "fallback_steps": fallbacks}
    return loop


register("optimal", optimal_loop, OptimalOptions)
