"""Local trackers that follow the path goal by goal: the pseudo-inverse tracker of Section 3
(the paper's baseline) and the machinery the repetitive-motion tracker (rik.rmp) shares."""
from __future__ import annotations

import time

import numpy as np

from .band import NodeError, check_start
from .newton import NewtonError, newton
from .options import BandOptions
from .result import make_loop


def track(robot, path, q0, options, method, predictor=None, progress=None, extra_options=None):
    """Goals x(s_i), s_i = i/``options.grid``; plain Newton (eq. 6, ξ₂ = 0) to each from the last.

    ``predictor(q, i, s, goal)`` may first move the previous node configuration towards goal i
    (the repetitive-motion tracker's step); the Newton run then starts from its result.
    """
    t0 = time.perf_counter()
    q0 = check_start(robot, path, q0, options.newton.tol)
    n = options.grid
    s = np.arange(n + 1) / n
    goals = path(s)
    q = np.empty((n + 1, robot.n_joints))
    q[0] = q0
    iterations, fk_evals = 0, 0
    for i in range(1, n + 1):
        start = q[i - 1] if predictor is None else predictor(q[i - 1], i, s[i], goals[i])
        try:
            r = newton(robot, start, goals[i], None, options.newton)
        except NewtonError as err:
            raise NodeError(err, s[i]) from None
        q[i] = r.q
        iterations += int(r.iterations.sum())
        fk_evals += r.fk_evals
        if progress and (i % 10 == 0 or i == n):
            progress(i, n)
    return make_loop(robot, path, s, q, method=method, seconds=time.perf_counter() - t0,
                     iterations=iterations, fk_evals=fk_evals,
                     options={"grid": n, **(extra_options or {}),
                              "newton": options.as_dict()["newton"]})


def pinv_tracker(robot, path, q0, options: BandOptions = BandOptions(), progress=None):
    """Follow the path goal by goal with the plain pseudo-inverse Newton algorithm (eq. 6, ξ₂ = 0).

    Goals are x(iΔs), Δs = 1/``options.grid`` (paper: 0.005), i = 1, ..., grid; the node
    configuration of goal i−1 starts the Newton run for goal i. Nothing pulls the trajectory
    back to q(0), so q(1) differs from q(0) in general: the loop does not close.

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = pinv_tracker(st.robot, st.path, st.q0)
    >>> loop.n_points, loop.closed
    (201, False)
    """
    return track(robot, path, q0, options, "pinv", progress=progress)
