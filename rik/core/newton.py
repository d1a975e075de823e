"""The Newton algorithm of eq. (6) with null-space optimisation, eqs. (14)-(17).

One routine, :func:`newton`, serves every method in rik: the pseudo-inverse tracker (no
quality function), Scheme 1 (one goal at a time) and Scheme 2 (a batch of goals at once). It is
vectorised over a batch of independent goals: every array has a leading batch axis B.

Each equation has one function, batched over leading axes, which both :func:`newton` and the
readable single-goal step :func:`newton_step` call:

=============  ==========================================================
eq. (6)        :func:`pseudo_inverse` (J#) and :func:`newton` (the iteration)
eq. (14)       :func:`range_step`, Δq¹ = J#(x_f − k(q))
eq. (15)       :func:`null_space_step`, Δq² = −(I − J#J) ∂f/∂q
eq. (16)       :func:`split_steps`, candidates ξ₁Δq¹ + ξ₂Δq² of norm Δ
eq. (17)       :func:`admissible`, the convergence condition with sufficient decrease
=============  ==========================================================
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .options import NewtonOptions
from .robots import task_distance, task_error
from .smalllinalg import inverse, inverse_and_det, smallest_eigenvalue

__all__ = ["NewtonError", "NewtonOptions", "NewtonResult", "newton", "newton_step",
           "pseudo_inverse", "range_step", "null_space_step", "split_steps", "admissible"]

# A run whose pure Newton step gains less than STALL_GAIN of the error, STALL_WINDOW moves in
# a row, sits on a positive floor of the error (a goal out of reach): say so early instead of
# creeping towards the floor until max_iter. A converging run gains far more per step.
STALL_GAIN = 1e-4
STALL_WINDOW = 50
# Δq² of eq. (15) is rounding, not a direction (and is taken as zero):
# - where it is shorter than NULL_RTOL ‖∂f/∂q‖: the rounding of the projection (∂f/∂q lies in
#   the range of Jᵀ: a linear arm, or f pulling along the Newton step), or
# - where it is shorter than GRAD_RTOL times the parts ∂f/∂q sums (the quality function's
#   gradient_scale): the rounding of ∂f/∂q itself, whose parts cancel (at the start of eq. (8),
#   on the segment between the anchors of eq. (10), it is two opposite unit vectors).
# Scaled up to a unit step, that noise would choose the null-space motion, and so the node.
NULL_RTOL, GRAD_RTOL = 1e-10, 1e-13


class NewtonError(RuntimeError):
    """A Newton run that did not reach its goal (unreachable point, stall or iteration cap).

    Attributes
    ----------
    reason : str
    index : int
        Row of the batch.
    goal : ndarray
    residual : float
        ‖x_f − k(q)‖ when it stopped.
    q : ndarray
        The configuration it stopped at.
    """

    def __init__(self, reason, index, goal, residual, q):
        self.reason, self.index, self.goal, self.residual, self.q = reason, index, goal, residual, q
        goal_txt = ", ".join(f"{g:.6g}" for g in np.atleast_1d(goal))
        super().__init__(f"Newton did not reach goal ({goal_txt}): {reason}; "
                         f"residual {residual:.3g}")


@dataclass
class NewtonResult:
    """Outcome of one batched :func:`newton` call.

    Attributes
    ----------
    q : ndarray (B, n)
        Final configurations.
    x : ndarray (B, m)
        Their images k(q).
    error : ndarray (B,)
        ‖x_f − k(q)‖.
    iterations : ndarray (B,)
        Steps taken per goal.
    fk_evals : int
        Forward-kinematics evaluations (one per configuration, 1-D search candidates included).
    damped : ndarray (B,)
        How many steps used the damped pseudo-inverse.
    path : list of ndarray (B, n) or None
        Every iterate of the batch, when recorded.

    Every row has converged: a run that does not raises :class:`NewtonError` instead.
    """

    q: np.ndarray
    x: np.ndarray
    error: np.ndarray
    iterations: np.ndarray
    fk_evals: int
    damped: np.ndarray
    path: list | None = None


def pseudo_inverse(J, singular_threshold=NewtonOptions.singular_threshold,
                   damping=NewtonOptions.damping):
    """J# = Jᵀ(JJᵀ)⁻¹ of eq. (6), damped to Jᵀ(JJᵀ + γ‖J‖²I)⁻¹ near singular configurations.

    Batched over leading axes. A matrix counts as near-singular when its smallest singular
    value, √λ_min(JJᵀ), is below ``singular_threshold`` times its size ‖J‖, the Frobenius norm
    √tr(JJᵀ); γ is ``damping``. Both are relative to ‖J‖, so neither depends on the task's unit
    of length: an arm and the same arm drawn a thousand times smaller get the same steps (an
    absolute threshold damped every step of a small arm). A zero J is damped (its J# is 0).
    The defaults are those of :class:`NewtonOptions`.

    Returns
    -------
    (J#, damped) : J# of shape (..., n, m) and a boolean per matrix.

    Examples
    --------
    >>> import numpy as np
    >>> Jp, damped = pseudo_inverse(np.array([[1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]))
    >>> Jp.round(3).tolist(), bool(damped)
    ([[1.0, 0.0], [0.0, 0.5], [0.0, 0.0]], False)
    """
    Jt = np.swapaxes(J, -1, -2)
    G = J @ Jt
    m, limit = G.shape[-1], singular_threshold ** 2
    size = G.diagonal(0, -2, -1).sum(-1)  # ‖J‖² = tr(JJᵀ)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        G_inv, det = inverse_and_det(G)
        # cheap screen first: λ_min ≥ det(G) / tr(G)^(m−1), so λ_min ≥ limit·tr(G) holds where
        # det(G) ≥ limit·tr(G)^m; only rows failing it need λ_min (a zero J fails: det = 0)
        maybe = ~((det >= limit * size ** m) & (det > 0))
    damped = np.zeros(det.shape, dtype=bool)
    if maybe.any():
        damped[maybe] = ~((smallest_eigenvalue(G[maybe]) >= limit * size[maybe])
                          & (size[maybe] > 0))
        if damped.any():
            gamma = damping * np.where(size[damped] > 0, size[damped], 1.0)
            G_inv[damped] = inverse(G[damped] + gamma[..., None, None] * np.eye(m))
    return Jt @ G_inv, damped


def _norm(v):
    return np.sqrt((v * v).sum(-1))


def _unit(v, n):
    return v / np.where(n > 0, n, 1.0)[..., None]


def range_step(Jp, e):
    """Δq¹ = J#(q)(x_f − k(q)), the convergence component of eq. (6): eq. (14).

    ``Jp`` (..., n, m) and ``e`` = x_f − k(q) (..., m) -> (..., n).

    >>> import numpy as np
    >>> J = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    >>> dq = range_step(np.linalg.pinv(J), np.array([0.2, -0.1]))
    >>> bool(np.allclose(J @ dq, [0.2, -0.1]))  # the linearised task error, removed
    True
    """
    return (Jp @ e[..., :, None])[..., 0]


def null_space_step(J, Jp, grad, floor=0.0):
    """Δq² = −(I − J#J) ∂f/∂q, the null-space component of eq. (6): eq. (15).

    The sign makes Δq² a descent direction of f (rik always minimises f; open point 3). A Δq²
    no longer than ``floor`` (per row: :func:`gradient_floor`) or than ``NULL_RTOL`` ‖∂f/∂q‖
    is rounding, not a direction, and is returned as zero: :func:`split_steps` would
    otherwise scale that noise up to a step. A NaN stays NaN (the step then fails).
    ``J`` (..., m, n), ``Jp`` (..., n, m), ``grad`` (..., n) -> (..., n).

    >>> import numpy as np
    >>> J = np.array([[1.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    >>> grad = np.array([1.0, 2.0, -1.0])
    >>> dq = null_space_step(J, np.linalg.pinv(J), grad)
    >>> bool(np.allclose(J @ dq, 0)), bool(dq @ grad < 0)  # moves no task, lowers f
    (True, True)
    >>> null_space_step(J, np.linalg.pinv(J), np.array([1.0, 2.0, 1.0])).tolist()  # in J's rows
    [0.0, 0.0, 0.0]
    """
    dq2 = (Jp @ (J @ grad[..., :, None]))[..., 0] - grad
    n2 = _norm(dq2)
    rounding = (n2 <= NULL_RTOL * _norm(grad)) | (n2 <= floor)  # False for NaN: kept
    return np.where(rounding[..., None], 0.0, dq2)


def gradient_floor(quality, q, rows, state):
    """The length of Δq² below which it is the rounding of ∂f/∂q: ``GRAD_RTOL`` times the size
    of the parts the gradient sums (``quality.gradient_scale``; 0 for a quality function
    without one). For :func:`null_space_step`; ``q`` (b, n) -> (b,)."""
    scale = getattr(quality, "gradient_scale", None)
    return 0.0 if scale is None else GRAD_RTOL * scale(q, rows, state)


def split_steps(dq1, dq2, length, n_search):
    """Candidate steps ξ₁Δq¹ + ξ₂Δq² with ‖ξ₁Δq¹ + ξ₂Δq²‖ = Δ: eq. (16).

    The ``n_search`` candidates turn from the unit vector of Δq¹ (pure Newton, the first) to
    that of Δq² (pure null-space motion, the last) in equal angles, each scaled to ``length``.
    ``dq1``, ``dq2`` (..., n), ``length`` (...) -> (n_search, ..., n).

    >>> import numpy as np
    >>> c = split_steps(np.array([2.0, 0.0]), np.array([0.0, -3.0]), np.array(0.5), 3)
    >>> np.round(c, 3).tolist()  # Newton, halfway, null space; each of norm 0.5
    [[0.5, 0.0], [0.354, -0.354], [0.0, -0.5]]
    """
    angles = np.linspace(0.0, np.pi / 2, n_search).reshape((-1,) + (1,) * dq1.ndim)
    u = np.cos(angles) * _unit(dq1, _norm(dq1)) + np.sin(angles) * _unit(dq2, _norm(dq2))
    return np.asarray(length)[..., None] * _unit(u, _norm(u))


def admissible(error_now, error_candidates, decrease):
    """Condition (17) for each candidate, with a sufficient-decrease factor c = ``decrease``.

    With c = 0 it is (17) as printed (open point 1): a candidate is admissible when it lowers
    the error, ‖k(q + Δq) − x_f‖ < ‖k(q) − x_f‖. With c > 0 the drop of the pure Newton step
    (candidate 0) is the yardstick: that step must lower the error, and another candidate must
    achieve more than the fraction c of its drop, e_k < e − c(e − e_0). The run moves when some
    candidate is admissible and shortens Δ when none is.
    ``error_now`` (...), ``error_candidates`` (K, ...) -> boolean (K, ...).

    >>> import numpy as np
    >>> admissible(np.array(1.0), np.array([0.8, 0.85, 0.95, 1.0]), 0.5).tolist()
    [True, True, False, False]
    >>> admissible(np.array(1.0), np.array([1.1, 0.95, 1.0]), 0.0).tolist()
    [False, True, False]
    """
    ok = error_candidates < error_now - decrease * (error_now - error_candidates[0])
    if decrease > 0:
        ok &= error_candidates[0] < error_now
    return ok


def newton_step(robot, q, goal, quality=None, delta=None, options: NewtonOptions = NewtonOptions()):
    """One iteration of eq. (6) for a single goal, written in the paper's order (a reference).

    1. Δq¹ = J#(x_f − k(q)), eq. (14);
    2. Δq² = −(I − J#J)∂f/∂q, eq. (15);
    3. candidates ξ₁Δq¹ + ξ₂Δq² of norm Δ, eq. (16) (Δ capped at ‖Δq¹‖ with ``full_step``);
    4. keep the candidates that satisfy (17), take the one with the least f.

    :func:`newton` does the same for a batch of goals; the tests check the two row by row.

    Returns
    -------
    (q_next, moved, length) : the new configuration, False when no candidate satisfies (17)
        (then the caller halves the step ``length`` Δ and repeats), and Δ.

    Examples
    --------
    >>> import numpy as np
    >>> from rik import PlanarPendulum
    >>> q1, moved, length = newton_step(PlanarPendulum(), np.deg2rad([10.0, 40.0, 60.0]), [0.5, 2.0])
    >>> moved, bool(np.isclose(np.linalg.norm(q1 - np.deg2rad([10.0, 40.0, 60.0])), length))
    (True, True)
    """
    opt = options
    q = np.asarray(q, dtype=float)
    delta = opt.step if delta is None else delta
    J = robot.jacobian(q)
    Jp, _ = pseudo_inverse(J, opt.singular_threshold, opt.damping)
    x = robot.fk(q)
    error = float(task_distance(robot, goal, x))
    dq1 = range_step(Jp, task_error(robot, goal, x))                       # eq. (14)
    length = min(delta, float(_norm(dq1))) if opt.full_step else delta
    if quality is None:
        candidates = (q + length * _unit(dq1, _norm(dq1)))[None]
    else:
        grad = quality.gradient(q[None], np.array([0]), q[None])[0]
        floor = gradient_floor(quality, q[None], np.array([0]), q[None])
        dq2 = null_space_step(J, Jp, grad, np.squeeze(floor))               # eq. (15)
        candidates = q + split_steps(dq1, dq2, length, opt.n_search)        # eq. (16)
    errors = task_distance(robot, goal, robot.fk(candidates))
    ok = admissible(error, errors, opt.decrease)                            # eq. (17)
    if not ok.any():
        return q, False, length
    if quality is None:
        return candidates[0], True, length
    f = np.where(ok, quality.value(candidates[:, None], np.array([0]), q[None])[:, 0], np.inf)
    return candidates[int(np.argmin(f))], True, length


def _finite_rows(a, what):
    bad = np.flatnonzero(~np.isfinite(a).all(-1))
    if bad.size:
        raise ValueError(f"newton: {what} of row {bad[0]} has a NaN or infinite value")


def newton(robot, q_start, goals, quality=None, options: NewtonOptions = NewtonOptions(),
           record=False) -> NewtonResult:
    """Solve k(q) = x_f for a batch of goals by the Newton algorithm, eq. (6).

    Each iteration computes the two components of eq. (6), Δq¹ (:func:`range_step`, eq. 14)
    and Δq² (:func:`null_space_step`, eq. 15), a set of candidate steps of norm Δ
    (:func:`split_steps`, eq. 16), keeps those that satisfy the convergence condition (17)
    (:func:`admissible`) and takes the one with the least f. Without a quality function
    (ξ₂ = 0) this is the plain, step-capped pseudo-inverse Newton method. The step norm Δ is
    ``options.step``, or the Newton step's own norm once that is shorter (``full_step``); when
    no candidate satisfies (17), Δ is halved and the iteration repeated.

    Parameters
    ----------
    robot : robot
        Any object with the interface of :class:`rik.core.robots.Robot`.
    q_start : ndarray (B, n) or (n,)
        Start configurations, radians.
    goals : ndarray (B, m) or (m,)
        Goal points x_f.
    quality : quality function, optional
        An object with ``value(q, rows, state)`` -> (K, b) and ``gradient(q, rows, state)``
        -> (b, n), see :mod:`rik.core.quality`. ``rows`` are the batch rows being evaluated and
        ``state`` the current (B, n) iterates of the whole batch, which lets a goal's f depend
        on other goals' iterates (Scheme 2, eq. 11).
    options : NewtonOptions
    record : bool
        Keep every iterate of the batch in ``result.path`` (for figures).

    Returns
    -------
    NewtonResult

    Raises
    ------
    NewtonError
        If a goal cannot be reached: the step stalls below ``min_step`` (a point out of reach,
        or a local minimum of the error), the error stops decreasing (even the pure Newton
        step gains less than STALL_GAIN of it over STALL_WINDOW moves in a row: how a goal
        out of reach usually ends), or ``max_iter`` iterations pass.
    ValueError
        If a start configuration or a goal has a NaN or infinite value, or shapes do not fit.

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
    q_first = q.copy()  # where each run started: a stall's J is compared with its J there
    goals = np.atleast_2d(np.asarray(goals, dtype=float))
    if goals.shape[0] == 1 and q.shape[0] > 1:
        goals = np.repeat(goals, q.shape[0], axis=0)
    width = getattr(robot, "point_dim", robot.task_dim)
    if q.shape[1] != robot.n_joints or goals.shape != (q.shape[0], width):
        raise ValueError(f"newton: q_start {q.shape} and goals {goals.shape} do not fit "
                         f"{robot.name} (n={robot.n_joints}, m={robot.task_dim})")
    _finite_rows(q, "the start configuration")
    _finite_rows(goals, "the goal")
    B = q.shape[0]
    x = robot.fk(q)
    err = task_distance(robot, goals, x)
    low_gain = np.zeros(B, dtype=int)  # consecutive moves with a negligible Newton gain
    iters = np.zeros(B, dtype=int)
    damped_count = np.zeros(B, dtype=int)
    delta = np.full(B, opt.step)
    fk_evals = B
    path = [q.copy()] if record else None

    active = np.flatnonzero(~(err < opt.tol))  # NaN counts as not converged
    while active.size:
        bad = active[~np.isfinite(err[active])]
        if bad.size:
            i = bad[0]
            raise NewtonError("the error is not finite (the kinematics overflowed)", i,
                              goals[i], float(err[i]), q[i])
        over = active[iters[active] >= opt.max_iter]
        if over.size:
            i = over[0]
            plural = "s" if opt.max_iter != 1 else ""
            raise NewtonError(f"no convergence in {opt.max_iter} iteration{plural}", i, goals[i],
                              err[i], q[i])
        erra = err[active]
        cand, length, damped = _candidates(robot, q, active, goals[active], x[active],
                                           delta[active], quality, opt)
        xc = robot.fk(cand)
        fk_evals += cand.shape[0] * cand.shape[1]
        errc = task_distance(robot, goals[active], xc)
        bad = active[~np.isfinite(errc[0])]
        if bad.size:  # not "out of reach": the step or the robot model gave NaN or inf
            i = bad[0]
            raise NewtonError("the Newton step led to a NaN or infinite point (a singular step, "
                              "or a robot model returning non-finite values)", i, goals[i],
                              float(err[i]), q[i])
        ok = admissible(erra, errc, opt.decrease)                           # eq. (17)
        moves = ok.any(axis=0)  # some candidate is admissible: move (else shorten Δ)
        gain_low = errc[0] > erra * (1.0 - STALL_GAIN)
        if quality is None:
            pick = np.zeros(active.size, dtype=int)
        else:
            f = np.where(ok, quality.value(cand, active, q), np.inf)
            pick = np.argmin(f, axis=0)
        _move(q, x, err, iters, active, moves, cand, xc, errc, pick)
        damped_count[active] += damped
        moved, stuck = active[moves], active[~moves]
        delta[moved] = opt.step
        delta[stuck] = 0.5 * length[~moves]
        low_gain[moved] = np.where(gain_low[moves], low_gain[moved] + 1, 0)
        floor = moved[low_gain[moved] >= STALL_WINDOW]
        if floor.size:
            i = floor[0]
            raise NewtonError(_stall_reason(
                f"the error stopped decreasing: even the pure Newton step gained less than "
                f"{STALL_GAIN:g} of it over {STALL_WINDOW} steps", err[i], goals[i], opt.tol,
                robot.jacobian(q[i]), robot.jacobian(q_first[i])), i, goals[i], err[i], q[i])
        for i in stuck[delta[stuck] < opt.min_step]:
            # an exactly singular start (a stretched arm) can sit on a saddle of the error
            # where J#e = 0: try one step along J's right singular vectors before giving up
            if _escape_saddle(robot, q, x, err, i, goals[i], opt.step):
                delta[i] = opt.step
                iters[i] += 1
                fk_evals += 2 * robot.n_joints
                continue
            raise NewtonError(_stall_reason("the error stopped decreasing", err[i], goals[i],
                                            opt.tol, robot.jacobian(q[i]),
                                            robot.jacobian(q_first[i])),
                              i, goals[i], err[i], q[i])
        if record:
            path.append(q.copy())
        active = active[~(err[active] < opt.tol)]

    result = NewtonResult(q=q, x=x, error=err, iterations=iters, fk_evals=fk_evals,
                          damped=damped_count, path=path)
    if single:
        result.q, result.x = q[0], x[0]
    return result


# a residual within this many rounding steps of the goal's largest coordinate is as close as
# double precision gets: no step of the joints moves the tool by less
ROUNDING_STEPS = 64


# a stall is named a near-singular posture where σ_min(J)/‖J‖ has fallen below this fraction
# of its value at the run's start: a ratio alone says little where the task's rows have
# different scales (a pose task's orientation rows, times ρ, are small at any posture)
NEAR_SINGULAR = 0.1


def _singular_ratio(J) -> float:
    sv = np.linalg.svd(J, compute_uv=False)
    return float(sv[-1] / max(np.sqrt((sv ** 2).sum()), np.finfo(float).tiny))


def _stall_reason(what, residual, goal, tol, J=None, J_start=None) -> str:
    """Why a run stopped short: a goal out of reach or a local minimum of the error, a posture
    near a singular one (σ_min(J)/‖J‖ at the stop, ``J``, below NEAR_SINGULAR times its value
    at the start, ``J_start``: steps of at most Δ along J#e then barely move the tool, though
    the goal may be reachable), or, with the residual at the rounding of the coordinates, a
    tolerance below what double precision reaches (a stall no other start or method would
    get past)."""
    floor = ROUNDING_STEPS * np.finfo(float).eps * max(1.0, float(np.abs(goal).max()))
    if residual <= floor:
        return (f"{what} at the rounding of the coordinates: the tolerance {tol:.3g} is below "
                f"what double precision reaches here; ask for {floor:.2g} or more")
    if J is not None and J_start is not None:
        ratio, first = _singular_ratio(J), _singular_ratio(J_start)
        if np.isfinite(ratio) and np.isfinite(first) and ratio < NEAR_SINGULAR * first:
            return (f"{what} at a posture near a singular one (σ_min(J)/‖J‖ fell from "
                    f"{first:.2g} at the start to {ratio:.2g}): the goal is out of reach, or "
                    f"steps of at most Δ barely move the tool here (another start may reach it)")
    return f"{what} (goal out of reach, or a local minimum of the error)"


def _escape_saddle(robot, q, x, err, i, goal, step):
    """Move row i by ``step`` along ± a right singular vector of J if that lowers the error.

    At an exactly singular J with the error orthogonal to J's range (the arm stretched, the goal
    on its line) the Newton direction J#e vanishes although a bent posture gets closer: the
    error has a saddle there. Returns whether row i moved.
    """
    _, _, vt = np.linalg.svd(robot.jacobian(q[i]))
    cand = q[i] + step * np.concatenate([vt, -vt])
    xc = robot.fk(cand)
    errc = task_distance(robot, goal, xc)
    k = int(np.argmin(errc))
    if not errc[k] < err[i]:
        return False
    q[i], x[i], err[i] = cand[k], xc[k], errc[k]
    return True


def _candidates(robot, q, active, goals, x, delta, quality, opt):
    """Candidate configurations (K, b, n) of the active rows, the step length Δ and damping.

    Without f there is one candidate, the capped Newton step along Δq¹ (eq. 14); with f the
    candidates of eq. (16) between Δq¹ and the descent direction Δq² of eq. (15).
    """
    qa = q[active]
    J = robot.jacobian(qa)
    Jp, damped = pseudo_inverse(J, opt.singular_threshold, opt.damping)
    dq1 = range_step(Jp, task_error(robot, goals, x))                       # eq. (14)
    n1 = _norm(dq1)
    length = np.minimum(delta, n1) if opt.full_step else delta
    if quality is None:
        return (qa + length[:, None] * _unit(dq1, n1))[None], length, damped
    floor = gradient_floor(quality, qa, active, q)
    dq2 = null_space_step(J, Jp, quality.gradient(qa, active, q), floor)    # eq. (15)
    return qa + split_steps(dq1, dq2, length, opt.n_search), length, damped  # eq. (16)


def _move(q, x, err, iters, active, ok, cand, xc, errc, pick):
    """Take the picked candidate in the rows where ``ok``."""
    cols = np.arange(active.size)
    moved = active[ok]
    q[moved] = cand[pick, cols][ok]
    x[moved] = xc[pick, cols][ok]
    err[moved] = errc[pick, cols][ok]
    iters[moved] += 1
