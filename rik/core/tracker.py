"""Local trackers that follow the path goal by goal: the pseudo-inverse tracker of Section 3
(the paper's baseline) and the machinery the repetitive-motion tracker (rik.core.rmp) shares."""
from __future__ import annotations


import numpy as np

from .band import check_start, solve_node_points
from .options import TrackerOptions, method_options
from .result import clock, make_loop
from .winding import joint_turns


def track(robot, path, q0, options, method, predictor=None, progress=None):
    """Goals x(s_i), s_i = i/``options.grid``; plain Newton (eq. 6, ξ₂ = 0) to each from the last.

    ``predictor(q, i, s, goal)`` may first move the previous node configuration towards goal i
    (the repetitive-motion tracker's step); the Newton run then starts from its result. The
    loop is open: its ``winding`` is the whole turns between q(0) and q(1), if any.
    """
    t0 = clock()
    q0 = check_start(robot, path, q0, options.newton.tol)
    n = options.grid
    s = np.arange(n + 1) / n
    goals = path(s)
    q = np.empty((n + 1, robot.n_joints))
    q[0] = q0
    iterations, fk_evals = 0, 0
    for i in range(1, n + 1):
        start = q[i - 1] if predictor is None else predictor(q[i - 1], i, s[i], goals[i])
        r = solve_node_points(robot, start, goals[i], s[i:i + 1], None, options.newton)
        q[i] = r.q
        iterations += int(r.iterations.sum())
        fk_evals += r.fk_evals
        if progress and (i % 10 == 0 or i == n):
            progress(i, n)
    return make_loop(robot, path, s, q, method=method, seconds=clock() - t0,
                     iterations=iterations, fk_evals=fk_evals, options=options.as_dict(),
                     winding=joint_turns(robot, q[0], q[-1]))


def pinv_tracker(robot, path, q0, options: TrackerOptions = TrackerOptions(), progress=None):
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
    options = method_options(TrackerOptions, options)
    return track(robot, path, q0, options, "pinv", progress=progress)
