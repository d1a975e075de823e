"""Scheme 1, the sequential elastic band (Section 2, Fig. 1a)."""
from __future__ import annotations


import numpy as np

from .band import CurrentLoop, check_start, segment_quality
from .options import Scheme1Options, method_options
from .result import clock, make_loop
from .winding import least_energy_class, loop_winding, winding_offset


def chord_distance(points, a, b):
    """Distance of each point from the line through a and b (from a itself when a = b)."""
    chord = b - a
    length = np.linalg.norm(chord)
    rel = points - a
    if length < 1e-12:
        return np.linalg.norm(rel, axis=-1)
    u = chord / length
    return np.linalg.norm(rel - np.outer(rel @ u, u), axis=-1)


# grid nodes whose distances from the chord differ by less than this part of the points'
# coordinates are equally far (their difference is rounding): a path symmetric about the chord's
# bisector has two such nodes in a segment of an odd number of grid steps, and Path 2 two
# furthest from x(0)
TIE_RTOL = 1e-14  # some 45 rounding steps of the largest coordinate


def furthest_node(loop: CurrentLoop, targets, a, b) -> int:
    """The grid node j in (a, b) whose point x(s_j) is furthest from the chord x(s_a)x(s_b);
    of nodes equally far (to ``TIE_RTOL`` of the coordinates), the first: a rule for ties the
    paper leaves open, so that rounding does not choose."""
    inner = np.arange(a + 1, b)
    d = chord_distance(targets[inner], targets[a], targets[b])
    scale = np.abs(targets[a:b + 1]).max()  # d rounds with the chord's ends too
    return int(inner[np.argmax(d >= d.max() - TIE_RTOL * scale)])


def scheme1(robot, path, q0, options: Scheme1Options = Scheme1Options(), progress=None):
    """Scheme 1: add node configurations one at a time where the loop is furthest off the path.

    The first node is the point x(s*) furthest from x(0), reached by Newton from q(0) with
    f = ‖q − q(0)‖. Then, phase by phase, every segment [s_i, s_{i+1}] of the loop that fails
    the stop criterion (13) receives the candidate node furthest from the chord
    x(s_i)x(s_{i+1}); its Newton run starts at the interpolation of eqs. (8)-(9) and minimises
    f = ‖q − q(s_i)‖ + ‖q − q(s_{i+1})‖, eq. (10), in the null space of J (eqs. 14-17).
    Candidates lie on the grid s = j/``options.grid``; with δ = 0 the grid is used up.
    The loop is closed at every stage (on a path round the base, modulo the winding of
    :func:`rik.core.winding.loop_winding`). With ``batch=False`` (the default) each node is
    solved on its own, sequentially; ``batch=True`` solves the nodes of one phase as one
    vectorised batch, which gives the same loop, since they depend only on the nodes of
    earlier phases.

    Returns a :class:`rik.core.result.Loop` whose ``phase`` labels the phase that added each node.

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = scheme1(st.robot, st.path, st.q0, Scheme1Options(grid=8))
    >>> loop.n_points, loop.closed
    (9, True)
    """
    options = method_options(Scheme1Options, options)
    if options.winding == "best":  # the class of lowest energy, on a path round the base
        return least_energy_class(lambda o, p: scheme1(robot, path, q0, o, p), robot, path, q0,
                                  options, progress=progress)
    t0 = clock()
    q0 = check_start(robot, path, q0, options.newton.tol)
    n = options.grid
    k = loop_winding(robot, path, q0, options.winding)
    loop = CurrentLoop(robot, path, q0, n, q_end=q0 + winding_offset(k))
    targets = path(loop.s)
    segments, phase, done = [(0, n)], 0, 0
    while True:
        failing = set(loop.failing(segments, options.delta))
        if not failing:
            if not phase:
                loop.refuse_a_band_left_at_start("scheme1", options.delta)
            break
        phase += 1
        picks = [(a, furthest_node(loop, targets, a, b), b) for a, b in segments
                 if (a, b) in failing]
        a, j, b = (np.array(v) for v in zip(*picks))
        # a phase's nodes depend only on older nodes: as one batch or one after another (in
        # order of s, as the paper describes), the loop is the same
        groups = [np.arange(len(j))] if options.batch else [np.array([i]) for i in range(len(j))]
        for rows in groups:
            starts = (np.repeat(q0[None], len(rows), axis=0) if options.start == "q0"
                      else loop.interpolated_starts(j[rows], a[rows], b[rows], options.weights))
            loop.solve(j[rows], starts, segment_quality(loop, a[rows], b[rows], options),
                       options, phase)
            done += len(rows)
            if progress:
                progress(done, n - 1)
        new_nodes = dict(zip(a.tolist(), j.tolist()))
        segments = [part for seg in segments
                    for part in (((seg[0], new_nodes[seg[0]]), (new_nodes[seg[0]], seg[1]))
                                 if seg in failing else (seg,))]
    s, q, phases = loop.nodes()
    return make_loop(robot, path, s, q, method="scheme1", phase=phases,
                     seconds=clock() - t0, iterations=loop.iterations,
                     fk_evals=loop.fk_evals, options=options.as_dict(), winding=k)
