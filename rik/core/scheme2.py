"""Scheme 2, the parallel elastic band (Section 2, Fig. 1b)."""
from __future__ import annotations


import numpy as np

from .band import CurrentLoop, check_start, coupled_quality
from .options import Scheme2Options, method_options
from .result import clock, make_loop
from .winding import least_energy_class, loop_winding, winding_offset


def scheme2(robot, path, q0, options: Scheme2Options = Scheme2Options(), progress=None):
    """Scheme 2: run Newton for a whole set of node points at once, eq. (11).

    ``schedule='levels'`` (default): dyadic refinement. Level l adds the midpoints
    s = (2k+1)/2^l of the segments that fail the stop criterion (13); the new nodes run as one
    vectorised Newton batch, each minimising f = ‖q − q(s_{i−1})‖ + ‖q − q(s_{i+1})‖ (eq. 11)
    with respect to its two neighbours, which are nodes of earlier levels and so already
    finished (frozen): eq. (11) is then eq. (10). Each run starts on the current loop
    (``start='trajectory'``: the midpoint of its neighbours; q(0) on the first level) or at
    q(0) (``start='q0'``). ``levels`` levels give 2**levels + 1 points.

    ``schedule='all'``: the literal reading — all 2**levels − 1 nodes start together from q(0)
    (the trivial loop), each coupled to the current iterates of its neighbours; a finished run
    is frozen.

    ``batch=False`` solves the nodes of a level one at a time (the same loop, for timing).

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = scheme2(st.robot, st.path, st.q0, Scheme2Options(levels=3))
    >>> loop.n_points, loop.closed
    (9, True)
    """
    options = method_options(Scheme2Options, options)
    if options.winding == "best":  # the class of lowest energy, on a path round the base
        return least_energy_class(lambda o, p: scheme2(robot, path, q0, o, p), robot, path, q0,
                                  options, progress=progress)
    t0 = clock()
    q0 = check_start(robot, path, q0, options.newton.tol)
    k = loop_winding(robot, path, q0, options.winding)
    loop = CurrentLoop(robot, path, q0, 2 ** options.levels, q_end=q0 + winding_offset(k))
    if options.schedule == "all":
        _all_at_once(loop, q0, options)
        if progress:  # one batch: its one step
            progress(1, 1)
    else:
        _level_by_level(loop, q0, options, progress)
    s, q, phases = loop.nodes()
    return make_loop(robot, path, s, q, method="scheme2", phase=phases,
                     seconds=clock() - t0, iterations=loop.iterations,
                     fk_evals=loop.fk_evals, options=options.as_dict(), winding=k)


def _level_by_level(loop, q0, options, progress):
    n = len(loop.s) - 1
    segments = [(0, n)]
    for level in range(1, options.levels + 1):
        failing = loop.failing(segments, options.delta)
        if not failing:
            if level == 1:
                loop.refuse_a_band_left_at_start("scheme2", options.delta)
            break
        a, b = (np.array(v) for v in zip(*failing))
        j = (a + b) // 2
        starts = (np.repeat(q0[None], len(j), axis=0) if options.start == "q0"
                  else loop.interpolated_starts(j, a, b))
        # both neighbours are finished nodes: eq. (11) with fixed neighbours
        none = np.full(len(j), -1)
        quality = coupled_quality(none, none, loop.q[a], loop.q[b], options)
        loop.solve(j, starts, quality, options, level, batch=options.batch)
        split = set(failing)
        segments = [part for lo, hi in segments
                    for part in (((lo, (lo + hi) // 2), ((lo + hi) // 2, hi))
                                 if (lo, hi) in split else ((lo, hi),))]
        if progress:
            progress(level, options.levels)


def _all_at_once(loop, q0, options):
    n = len(loop.s) - 1
    j = np.arange(1, n)
    rows = np.arange(len(j))
    # neighbours as rows of the batch; the two end nodes are coupled to the fixed ends
    left, right = np.where(j > 1, rows - 1, -1), np.where(j < n - 1, rows + 1, -1)
    fixed_left = np.repeat(loop.q[:1], len(j), axis=0)
    fixed_right = np.repeat(loop.q[-1:], len(j), axis=0)
    quality = coupled_quality(left, right, fixed_left, fixed_right, options,
                              own=options.coupling == "printed")
    starts = loop.interpolated_starts(j, np.zeros_like(j), np.full_like(j, n))
    if options.start == "q0" or not np.any(loop.q[-1] != loop.q[0]):
        starts = np.repeat(q0[None], len(j), axis=0)  # the trivial loop is q(0) everywhere
    loop.solve(j, starts, quality, options, 1)
