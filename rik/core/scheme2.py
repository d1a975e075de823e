"""Scheme 2, the parallel elastic band (Section 2, Fig. 1b)."""
from __future__ import annotations

import time

import numpy as np

from .band import CurrentLoop, NodeError, check_start
from .newton import NewtonError, newton
from .options import BandOptions
from .quality import NeighbourCoupling
from .result import make_loop


def scheme2(robot, path, q0, options: BandOptions = BandOptions(), progress=None):
    """Scheme 2: run Newton for a whole set of node points at once, eq. (11).

    ``schedule='levels'`` (default): dyadic refinement. Level l adds the midpoints
    s = (2k+1)/2^l of the segments that fail the stop criterion (13); the new nodes run as one
    vectorised Newton batch, each minimising f = ‖q − q(s_{i−1})‖ + ‖q − q(s_{i+1})‖ (eq. 11)
    with respect to its two neighbours, which are nodes of earlier levels and so already
    finished (frozen). Each run starts on the current loop (``start='trajectory'``: the
    midpoint of its neighbours; q(0) on the first level) or at q(0) (``start='q0'``).
    ``levels`` levels give 2**levels + 1 points.

    ``schedule='all'``: the literal reading — all 2**levels − 1 nodes start together from q(0),
    each coupled to the current iterates of its neighbours; a finished run is frozen.

    ``batch=False`` solves the nodes of a level one at a time (same result, for timing).

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = scheme2(st.robot, st.path, st.q0, BandOptions(levels=3))
    >>> loop.n_points, loop.closed
    (9, True)
    """
    t0 = time.perf_counter()
    q0 = check_start(robot, path, q0, options.newton.tol)
    loop = CurrentLoop(robot, path, q0, 2 ** options.levels)
    if options.schedule == "all":
        _all_at_once(loop, q0, options)
    else:
        _level_by_level(loop, q0, options, progress)
    s, q, phases = loop.nodes()
    return make_loop(robot, path, s, q, method="scheme2", phase=phases,
                     seconds=time.perf_counter() - t0, iterations=loop.iterations,
                     fk_evals=loop.fk_evals, options=options.as_dict())


def _level_by_level(loop, q0, options, progress):
    n = len(loop.s) - 1
    segments = [(0, n)]
    for level in range(1, options.levels + 1):
        failing = loop.failing(segments, options.delta)
        if not failing:
            break
        a, b = (np.array(v) for v in zip(*failing))
        loop.solve_nodes((a + b) // 2, a, b, options, q0, level, batch=options.batch)
        split = set(failing)
        segments = [part for lo, hi in segments
                    for part in (((lo, (lo + hi) // 2), ((lo + hi) // 2, hi))
                                 if (lo, hi) in split else ((lo, hi),))]
        if progress:
            progress(level, options.levels)


def _all_at_once(loop, q0, options):
    if not options.batch:
        raise ValueError("schedule='all' couples every node to its neighbours' iterates, "
                         "so it cannot run node by node (batch=False)")
    n = len(loop.s) - 1
    j = np.arange(1, n)
    rows = np.arange(len(j))
    # neighbours as rows of the batch; the two end nodes are coupled to the fixed q(0)
    left, right = np.where(j > 1, rows - 1, -1), np.where(j < n - 1, rows + 1, -1)
    fixed = np.repeat(q0[None], len(j), axis=0)
    quality = (NeighbourCoupling(left, right, fixed, fixed, options.squared,
                                 own=options.coupling == "printed") if options.optimise else None)
    try:
        r = newton(loop.robot, fixed.copy(), loop.path(loop.s[j]), quality, options.newton)
    except NewtonError as err:
        raise NodeError(err, loop.s[j[err.index]]) from None
    loop.q[j] = r.q
    loop.phase[j] = 1
    loop.iterations += int(r.iterations.sum())
    loop.fk_evals += r.fk_evals
