"""The Newton algorithm of eq. (6) with null-space optimisation, eqs. (14)-(17).

One routine, :func:`newton`, serves every method in rik: the pseudo-inverse tracker (no
quality function), Scheme 1 (one goal at a time) and Scheme 2 (a batch of goals at once).
It is vectorised over a batch of independent goals: every array has a leading batch axis B.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .robots import task_distance, task_error
from .smalllinalg import inverse, inverse_and_det, smallest_eigenvalue


class NewtonError(RuntimeError):
    """A Newton run that did not reach its goal (unreachable point, stall or iteration cap).

    Attributes: ``index`` (row of the batch), ``goal``, ``residual`` (‖x_f − k(q)‖ when it
    stopped), ``q`` (the configuration it stopped at), ``reason``.
    """

    def __init__(self, reason, index, goal, residual, q):
        self.reason, self.index, self.goal, self.residual, self.q = reason, index, goal, residual, q
        goal_txt = ", ".join(f"{g:.6g}" for g in np.atleast_1d(goal))
        super().__init__(f"Newton did not reach goal ({goal_txt}): {reason}; "
                         f"residual {residual:.3g}")


@dataclass(frozen=True)
class NewtonOptions:
    """Settings of :func:`newton`; the defaults are the paper's where it gives them.

    step                Δ, the largest norm of one configuration change, radians (paper: 0.5°).
    tol                 stop when ‖x_f − k(q)‖ < tol, task units (paper: 0.001).
    full_step           take the whole Newton step once it is shorter than Δ (NOTES open
                        point 2: the paper's "Δ = ‖k(q_i) − x_f‖" mixes units; this reading
                        reproduces its pseudo-inverse results).
    decrease            sufficient-decrease factor c of the convergence condition (17): a
                        step that also moves in the null space must achieve the fraction c of
                        the error drop of the pure Newton step of the same length. c = 0 is
                        (17) as printed ("any decrease", which can stall: open point 1).
    n_search            number of candidate splits of the 1-D search of eqs. (16)-(17).
    singular_threshold  below this smallest singular value of J the damped pseudo-inverse
                        Jᵀ(JJᵀ + γI)⁻¹ replaces J#.
    damping             γ of the damped pseudo-inverse.
    max_iter            iteration cap per goal; reaching it raises NewtonError.
    min_step            Δ is halved when no admissible step exists; below this it has stalled.
    """

    step: float = np.deg2rad(0.5)
    tol: float = 1e-3
    full_step: bool = True
    decrease: float = 0.5
    n_search: int = 16
    singular_threshold: float = 1e-3
    damping: float = 1e-4
    max_iter: int = 20000
    min_step: float = 1e-12

    def __post_init__(self):
        checks = [
            (self.step > 0, "step must be positive"),
            (self.tol > 0, "tol must be positive"),
            (0 <= self.decrease < 1, "decrease must lie in [0, 1)"),
            (self.n_search >= 2, "n_search must be at least 2"),
            (self.singular_threshold >= 0, "singular_threshold must be >= 0"),
            (self.damping > 0, "damping must be positive"),
            (self.max_iter >= 1, "max_iter must be at least 1"),
            (0 < self.min_step < self.step, "min_step must lie in (0, step)"),
        ]
        for ok, msg in checks:
            if not ok:
                raise ValueError(f"NewtonOptions: {msg}")

    def with_(self, **changes) -> "NewtonOptions":
        return replace(self, **changes)


@dataclass
class NewtonResult:
    """Outcome of one batched :func:`newton` call.

    q (B, n) final configurations, x (B, m) their images, error (B,) ‖x_f − k(q)‖,
    iterations (B,) steps taken per goal, fk_evals the forward-kinematics evaluations
    (one per configuration, candidates of the 1-D search included), damped (B,) how many
    steps used the damped pseudo-inverse, and path (list of (B, n) iterates) when recorded.
    Every row has converged: a run that does not raises NewtonError instead.
    """

    q: np.ndarray
    x: np.ndarray
    error: np.ndarray
    iterations: np.ndarray
    fk_evals: int
    damped: np.ndarray
    path: list | None = None


def pseudo_inverse(J, singular_threshold=1e-3, damping=1e-4):
    """J# = Jᵀ(JJᵀ)⁻¹ of eq. (6), damped to Jᵀ(JJᵀ + γI)⁻¹ near singular configurations.

    Batched over leading axes. A matrix counts as near-singular when its smallest singular
    value, √λ_min(JJᵀ), is below ``singular_threshold``; γ is ``damping``. Returns
    (J#, damped) with damped a boolean per matrix.

    >>> import numpy as np
    >>> Jp, damped = pseudo_inverse(np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]))
    >>> Jp.round(3).tolist(), bool(damped)
    ([[1.0, 0.0], [0.0, 0.5], [0.0, 0.0]], False)
    """
    Jt = np.swapaxes(J, -1, -2)
    G = J @ Jt
    G_inv, det = inverse_and_det(G)
    m, limit = G.shape[-1], singular_threshold ** 2
    # cheap screen first: λ_min ≥ det(G) / tr(G)^(m−1), so only rows failing it need λ_min
    maybe = det < limit * G.diagonal(0, -2, -1).sum(-1) ** (m - 1)
    damped = np.zeros(det.shape, dtype=bool)
    if maybe.any():
        damped[maybe] = smallest_eigenvalue(G[maybe]) < limit
        if damped.any():
            G_inv[damped] = inverse(G[damped] + damping * np.eye(m))
    return Jt @ G_inv, damped


def _norm(v):
    return np.sqrt((v * v).sum(-1))


def _unit(v, n):
    return v / np.where(n > 0, n, 1.0)[..., None]


def newton(robot, q_start, goals, quality=None, options: NewtonOptions = NewtonOptions(),
           record=False) -> NewtonResult:
    """Solve k(q) = x_f for a batch of goals by the Newton algorithm, eq. (6).

    Each iteration computes the two components of eq. (6),

        Δq¹ = J#(q)(x_f − k(q))              (eq. 14, convergence)
        Δq² = −(I − J#(q)J(q)) ∂f/∂q          (eq. 15, null-space descent of f),

    and a step Δq = ξ₁Δq¹ + ξ₂Δq² of norm Δ (eq. 16). ξ₂ comes from a 1-D search of f over
    ``n_search`` splits between the two directions, restricted to splits that satisfy the
    convergence condition (17) with the sufficient-decrease factor ``options.decrease``.
    Without a quality function (ξ₂ = 0) this is the plain, step-capped pseudo-inverse Newton
    method. The step norm Δ is ``options.step``, or the Newton step's own norm once that is
    shorter (``full_step``); when even the pure Newton step fails (17), Δ is halved and the
    iteration repeated.

    Parameters
    ----------
    robot : a :class:`rik.robots.Robot`.
    q_start : (B, n) or (n,) start configurations, radians.
    goals : (B, m) or (m,) goal points x_f.
    quality : optional object with ``value(q, rows, state)`` -> (K, b) and
        ``gradient(q, rows, state)`` -> (b, n), see :mod:`rik.quality`. ``rows`` are the batch
        rows being evaluated and ``state`` the current (B, n) iterates of the whole batch,
        which lets a goal's f depend on other goals' iterates (Scheme 2, eq. 11).
    options : :class:`NewtonOptions`.
    record : keep every iterate of the batch in ``result.path`` (for figures).

    Raises
    ------
    NewtonError if a goal cannot be reached: the step stalls below ``min_step`` (a point out
    of reach, or a local minimum of the error) or ``max_iter`` iterations pass.

    Examples
    --------
    >>> import numpy as np
    >>> from rik import PlanarPendulum
    >>> r = newton(PlanarPendulum(), np.deg2rad([10.0, 20.0, 30.0]), [1.5, 1.5])
    >>> bool(r.error[0] < 1e-3), int(r.iterations[0]) > 0
    (True, True)
    """
    opt = options
    single = np.ndim(q_start) == 1
    q = np.array(np.atleast_2d(q_start), dtype=float)
    goals = np.atleast_2d(np.asarray(goals, dtype=float))
    if goals.shape[0] == 1 and q.shape[0] > 1:
        goals = np.repeat(goals, q.shape[0], axis=0)
    point_dim = getattr(robot, "point_dim", robot.task_dim)  # a pose point has more numbers than m
    if q.shape[1] != robot.n_joints or goals.shape != (q.shape[0], point_dim):
        raise ValueError(f"newton: q_start {q.shape} and goals {goals.shape} do not fit "
                         f"{robot.name} (n={robot.n_joints}, point size {point_dim})")
    B = q.shape[0]
    x = robot.fk(q)
    err = task_distance(robot, goals, x)
    iters = np.zeros(B, dtype=int)
    damped_count = np.zeros(B, dtype=int)
    delta = np.full(B, opt.step)
    fk_evals = B
    path = [q.copy()] if record else None
    angles = np.linspace(0.0, np.pi / 2, opt.n_search)
    splits = np.cos(angles)[:, None, None], np.sin(angles)[:, None, None]

    active = np.flatnonzero(err >= opt.tol)
    while active.size:
        over = active[iters[active] >= opt.max_iter]
        if over.size:
            i = over[0]
            raise NewtonError(f"no convergence in {opt.max_iter} iterations", i, goals[i], err[i], q[i])
        erra = err[active]
        cand, n1, damped = _candidates(robot, q, active, task_error(robot, goals[active], x[active]), delta[active],
                                       quality, splits, opt)
        D = np.minimum(delta[active], n1) if opt.full_step else delta[active]
        xc = robot.fk(cand)
        fk_evals += cand.shape[0] * cand.shape[1]
        errc = task_distance(robot, goals[active], xc)
        newton_ok = errc[0] < erra  # condition (17) for the pure Newton step
        if quality is None:
            pick = np.zeros(active.size, dtype=int)
        else:
            # (17) with sufficient decrease: a share c of the pure Newton step's error drop
            admissible = errc <= erra - opt.decrease * (erra - errc[0])
            admissible[0] = newton_ok
            f = np.where(admissible, quality.value(cand, active, q), np.inf)
            pick = np.argmin(f, axis=0)
        _move(q, x, err, iters, active, newton_ok, cand, xc, errc, pick)
        damped_count[active] += damped
        moved, stuck = active[newton_ok], active[~newton_ok]
        delta[moved] = opt.step
        delta[stuck] = 0.5 * D[~newton_ok]
        if record:
            path.append(q.copy())
        stalled = stuck[delta[stuck] < opt.min_step]
        if stalled.size:
            i = stalled[0]
            raise NewtonError("the error stopped decreasing (goal out of reach, or a local "
                              "minimum of the error)", i, goals[i], err[i], q[i])
        active = active[err[active] >= opt.tol]

    result = NewtonResult(q=q, x=x, error=err, iterations=iters, fk_evals=fk_evals,
                          damped=damped_count, path=path)
    if single:
        result.q, result.x = q[0], x[0]
    return result


def _candidates(robot, q, active, e, delta, quality, splits, opt):
    """Candidate steps of the active rows: (K, b, n) configurations, ‖Δq¹‖ and damping flags.

    Without f there is one candidate, the capped Newton step along Δq¹ (eq. 14). With f the
    candidates split a step of norm Δ (eq. 16) between the unit vectors of Δq¹ and of the
    descent direction −(I − J#J)∂f/∂q (eq. 15), from pure Newton to pure null-space motion.
    """
    qa = q[active]
    J = robot.jacobian(qa)
    Jp, damped = pseudo_inverse(J, opt.singular_threshold, opt.damping)
    dq1 = (Jp @ e[:, :, None])[:, :, 0]  # eq. (14)
    n1 = _norm(dq1)
    D = np.minimum(delta, n1) if opt.full_step else delta
    u1 = _unit(dq1, n1)
    if quality is None:
        return (qa + D[:, None] * u1)[None], n1, damped
    grad = quality.gradient(qa, active, q)
    dq2 = (Jp @ (J @ grad[:, :, None]))[:, :, 0] - grad  # eq. (15), descent of f
    cos_t, sin_t = splits
    u = cos_t * u1 + sin_t * _unit(dq2, _norm(dq2))
    return qa + D[None, :, None] * _unit(u, _norm(u)), n1, damped


def _move(q, x, err, iters, active, ok, cand, xc, errc, pick):
    """Take the picked candidate in the rows where ``ok``."""
    cols = np.arange(active.size)
    moved = active[ok]
    q[moved] = cand[pick, cols][ok]
    x[moved] = xc[pick, cols][ok]
    err[moved] = errc[pick, cols][ok]
    iters[moved] += 1
