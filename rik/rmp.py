"""A drift-free local tracker: the repetitive-motion scheme of Zhang et al.

It minimises ½‖q̇ + c(q − q(0))‖² subject to J q̇ = ẋ, whose closed form

    q̇ = J⁺ẋ − c (I − J⁺J)(q − q(0))

pulls the configuration back towards q(0) inside the null space while the tool follows the
path. It does not close the loop in one cycle, but the gap shrinks from cycle to cycle.
"""
from __future__ import annotations

import time

import numpy as np

from .band import NodeError, check_start
from .newton import NewtonError, newton, pseudo_inverse
from .options import BandOptions
from .result import make_loop


def rmp_tracker(robot, path, q0, options: BandOptions = BandOptions(), progress=None, q_ref=None):
    """Track x(s) with the repetitive-motion scheme; ``options.gain`` is c (per unit of s).

    Each goal x(s_i), s_i = i/``grid``, gets one Euler step of the closed form above with
    Δs = 1/grid (the predictor), after which plain Newton steps (eq. 6, ξ₂ = 0) bring the tool
    within the Newton tolerance (the corrector). ``q_ref`` is the configuration it is pulled
    towards, q(0) of the first cycle by default.

    >>> from rik.setups import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = rmp_tracker(st.robot, st.path, st.q0)
    >>> loop.n_points, loop.closure_deg < 34.0
    (201, True)
    """
    t0 = time.perf_counter()
    q0 = check_start(robot, path, q0, options.newton.tol)
    q_ref = q0 if q_ref is None else np.asarray(q_ref, dtype=float)
    n = options.grid
    ds = 1.0 / n
    s = np.arange(n + 1) / n
    goals = path(s)
    q = np.empty((n + 1, robot.n_joints))
    q[0] = q0
    iterations, fk_evals = 0, 0
    eye = np.eye(robot.n_joints)
    for i in range(1, n + 1):
        qi = q[i - 1]
        Jp, _ = pseudo_inverse(robot.jacobian(qi), options.newton.singular_threshold,
                               options.newton.damping)
        null = eye - Jp @ robot.jacobian(qi)
        predicted = qi + Jp @ (goals[i] - robot.fk(qi)) - options.gain * ds * null @ (qi - q_ref)
        try:
            r = newton(robot, predicted, goals[i], None, options.newton)
        except NewtonError as err:
            raise NodeError(err, s[i]) from None
        q[i] = r.q
        iterations += int(r.iterations.sum()) + 1
        fk_evals += r.fk_evals + 1
        if progress and (i % 10 == 0 or i == n):
            progress(i, n)
    loop = make_loop(robot, path, s, q, method="rmp", seconds=time.perf_counter() - t0,
                     iterations=iterations, fk_evals=fk_evals,
                     options={"grid": n, "gain": options.gain, "newton": options.as_dict()["newton"]})
    return loop
