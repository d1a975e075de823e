"""What the elastic-band schemes share: the current loop, node solving and the stop criterion.

The loop lives on a grid of candidate node parameters s_j; ``phase[j] >= 0`` marks the nodes
found so far (and the phase that added them). The loop is closed from the start (the trivial
loop q(0) -> q(s_max) = q(0), Step 1 of the algorithm) and every node keeps it closed: the
invariant of the algorithm. On a path that winds round the first joint's axis, q(s_max) is
q(0) + 2πk, the same posture (see :mod:`rik.core.winding`).

One mechanism solves nodes for every scheme and schedule: :meth:`CurrentLoop.solve`, which runs
:func:`solve_node_points` (Newton, errors named by s) and records the nodes.
"""
from __future__ import annotations

import numpy as np

from .newton import NewtonError, newton
from .options import OptionError, real_numbers
from .quality import AnchorDistance, NeighbourCoupling, WithTerms
from .robots import task_distance


class StartError(ValueError):
    """q(0) has the wrong length or does not lie on x(0)."""


def joint_angles(q, robot, error=ValueError, name="q0") -> np.ndarray:
    """``q`` as a float array of the robot's n joint angles, or ``error`` naming ``name`` when
    it is not n finite real numbers (text, complex numbers, booleans, NaN, rows, another
    length)."""
    what = f"{name} needs {robot.n_joints} joint angles for the {robot.name}"
    if q is None:
        raise error(f"{what}, got None")
    a = real_numbers(q, what, error)
    if a.shape != (robot.n_joints,):
        got = f"{a.size}" if a.ndim == 1 else f"an array of shape {a.shape}"
        raise error(f"{what} (a flat sequence), got {got}")
    return a


def check_start(robot, path, q0, tol) -> np.ndarray:
    """q0 as a float array, after checking it has n angles and k(q0) = x(0) within ``tol``:
    the start of eq. (4), q(0) = q₀ on x(0).

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> check_start(st.robot, st.path, st.q0, 1e-3).round(4).tolist()
    [-0.3309, 0.662, 1.2312]
    """
    q0 = joint_angles(q0, robot, StartError)
    x0 = path(0.0)
    if not np.isfinite(x0).all():
        raise StartError("the path's start x(0) has a NaN or infinite coordinate")
    miss = float(task_distance(robot, x0, robot.fk(q0)))
    if not miss < tol:
        where = ", ".join(f"{v:.6g}" for v in np.ravel(x0))
        err = StartError(f"q0 is not on the start of the path: k(q0) misses x(0) = ({where}) "
                         f"by {miss:.3g} (tolerance {tol:g}); {START_HINT}")
        # the command line names its own remedy instead
        err.hint = (START_HINT, "without --q0 a start on x(0) is found")
        raise err
    return q0


START_HINT = "rik.core.setups.start_on_path moves a start onto x(0) by Newton"


class NodeError(NewtonError):
    """A node point the Newton algorithm could not reach; ``s`` names it on the path."""

    def __init__(self, err: NewtonError, s: float):
        self.s = float(s)
        self.reason, self.index, self.goal, self.residual, self.q = (
            err.reason, err.index, err.goal, err.residual, err.q)
        RuntimeError.__init__(self, f"node point s = {self.s:.6g}: {err}")


def solve_node_points(robot, starts, goals, s, quality, options):
    """Newton (eq. 6) from ``starts`` to the node points ``goals`` = x(s); errors name s.

    The one place where a Newton failure becomes a :class:`NodeError` (every method's nodes,
    the trackers' goals included, go through it).

    >>> from rik import NewtonOptions, paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> r = solve_node_points(st.robot, st.q0, st.path(0.25), 0.25, None, NewtonOptions())
    >>> bool(r.error.max() < 1e-3), r.q.shape
    (True, (3,))
    """
    try:
        return newton(robot, starts, goals, quality, options)
    except NewtonError as err:
        raise NodeError(err, np.atleast_1d(s)[err.index]) from None


def midpoint_distance(robot, path, s_a, s_b, q_a, q_b) -> np.ndarray:
    """The terms of d in eq. (12): ‖k((q_a + q_b)/2) − x((s_a + s_b)/2)‖ per segment.

    d itself is their maximum over consecutive nodes (:attr:`rik.core.result.Loop.max_mid_error`).

    >>> import numpy as np
    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)  # the trivial loop q(s) = q(0): off the path at s = 1/2
    >>> d = midpoint_distance(st.robot, st.path, np.array([0.0]), np.array([1.0]),
    ...                       st.q0[None], st.q0[None])
    >>> bool(np.isclose(d[0], np.linalg.norm(st.path(0.5) - st.path(0.0))))
    True
    """
    return task_distance(robot, path(0.5 * (s_a + s_b)), robot.fk(0.5 * (q_a + q_b)))


# Gauss-Legendre points per segment of eq. (7): the error between two nodes is one bump, and 3
# points come within 1 % of a fine quadrature on the paper's loops (the middle one is the
# midpoint of eq. (12))
GAUSS_POINTS = 3


def path_error(robot, path, s, q, points=GAUSS_POINTS) -> float:
    """err(q(·)) of eq. (7), ∫₀¹ ‖x(s) − k(q(s))‖ ds, for the loop that is linear in s between
    its nodes (s (N,), q (N, n)): Gauss–Legendre quadrature with ``points`` nodes per segment.

    The schemes steer by the local errors of eq. (12) instead, as the paper allows; this is the
    measure of Step 3 for a finished loop. Between two nodes the error peaks near the midpoint,
    so on [0, 1] err lies below d of eq. (12).

    >>> from rik import paper_setup, solve
    >>> st = paper_setup("pendulum", 2)
    >>> loop = solve(st.robot, st.path, st.q0, "scheme2", levels=5)
    >>> bool(path_error(st.robot, st.path, loop.s, loop.q) < loop.max_mid_error)
    True
    """
    s, q = np.asarray(s, dtype=float), np.asarray(q, dtype=float)
    t, w = np.polynomial.legendre.leggauss(points)
    t, w = 0.5 * (t + 1.0), 0.5 * w                          # on [0, 1], weights summing to 1
    h = np.diff(s)
    at = s[:-1, None] + h[:, None] * t                        # (K, points)
    qs = q[:-1, None] + (q[1:] - q[:-1])[:, None] * t[:, None]  # (K, points, n)
    err = task_distance(robot, path(at.ravel()), robot.fk(qs.reshape(-1, q.shape[1])))
    return float(h @ (err.reshape(at.shape) @ w))


def stop_criterion(d, delta):
    """Condition (13), d ≤ δ, per segment: True where the segment needs no new node.

    >>> stop_criterion([0.001, 0.03, 0.02], 0.02).tolist()
    [True, False, True]
    """
    return np.asarray(d) <= delta


class CurrentLoop:
    """Node configurations on a grid s_j = j/N found so far: the current trajectory.

    ``q_end`` is q(s_max): q(0), or q(0) + 2πk on a path that winds (the same posture).
    """

    def __init__(self, robot, path, q0, n_intervals, q_end=None):
        self.robot, self.path = robot, path
        self.s = np.arange(n_intervals + 1) / n_intervals
        self.q = np.full((n_intervals + 1, robot.n_joints), np.nan)
        self.q[0] = q0
        self.q[-1] = q0 if q_end is None else q_end
        self.phase = np.full(n_intervals + 1, -1)
        self.phase[0] = self.phase[-1] = 0
        self.iterations = 0
        self.fk_evals = 0

    def failing(self, segments, delta):
        """Segments (a, b) that eq. (13) rejects (d > δ) and that the grid can still split."""
        segments = [(a, b) for a, b in segments if b - a >= 2]
        if not segments:
            return []
        a, b = np.array(segments).T
        self.fk_evals += len(a)
        d = midpoint_distance(self.robot, self.path, self.s[a], self.s[b], self.q[a], self.q[b])
        return [seg for seg, ok in zip(segments, stop_criterion(d, delta)) if not ok]

    def refuse_a_band_left_at_start(self, method, delta):
        """OptionError when δ lets the first loop q(0) -> q(0) pass the stop criterion (13).

        Then no node is added and the loop stays at x(0), a "closed loop" of two nodes that
        meets the criterion the caller set and follows nothing. (On a path round the base the
        first loop turns joint 1 once, q(0) -> q(0) + 2πk: that one may follow the path.)
        """
        if not np.array_equal(self.q[0], self.q[-1]):
            return
        n = len(self.s) - 1
        d = midpoint_distance(self.robot, self.path, self.s[:1], self.s[n:], self.q[:1],
                              self.q[n:])[0]
        raise OptionError(f"{method}: delta = {delta:g} is not below the distance d = {d:.3g} "
                          "of eq. (12) of the first loop, q(0) alone: the band would never "
                          f"leave x(0); choose delta below {d:.3g}")

    def interpolated_starts(self, j, a, b, weights="corrected"):
        """q_ini of eq. (8) for new nodes j between nodes a and b, with λ of eq. (9).

        ``weights='printed'`` is eq. (8) as printed, which swaps the weights (open point 4).

        >>> import numpy as np
        >>> from rik import paper_setup
        >>> st = paper_setup("pendulum", 1)
        >>> band = CurrentLoop(st.robot, st.path, np.zeros(3), 4)  # s = 0, 1/4, ..., 1
        >>> band.q[2] = [1.0, 2.0, 3.0]  # a node at s = 1/2
        >>> band.interpolated_starts(np.array([1]), 0, 2).tolist()  # s = 1/4: halfway
        [[0.5, 1.0, 1.5]]
        >>> band.interpolated_starts(np.array([1]), 0, 4).tolist()  # between q(0) and q(1)
        [[0.0, 0.0, 0.0]]
        """
        lam = ((self.s[j] - self.s[a]) / (self.s[b] - self.s[a]))[:, None]  # eq. (9)
        if weights == "printed":
            return lam * self.q[a] + (1 - lam) * self.q[b]
        return (1 - lam) * self.q[a] + lam * self.q[b]

    def solve(self, j, starts, quality, options, phase, batch=True):
        """Solve the nodes j from ``starts`` with the quality function ``quality(rows)``.

        ``quality`` maps an index array into j to the quality function of those nodes (None
        for plain Newton). With ``batch`` the nodes run as one vectorised Newton call, else
        one after another (the same loop when the nodes do not depend on one another).
        """
        j = np.asarray(j)
        groups = [np.arange(len(j))] if batch else [np.array([k]) for k in range(len(j))]
        for rows in groups:
            r = solve_node_points(self.robot, starts[rows], self.path(self.s[j[rows]]),
                                  self.s[j[rows]], quality(rows), options.newton)
            self.q[j[rows]] = r.q
            self.iterations += int(r.iterations.sum())
            self.fk_evals += r.fk_evals
        self.phase[j] = phase

    def nodes(self):
        """(s, q, phase) of the nodes found, in order of s."""
        have = self.phase >= 0
        return self.s[have], self.q[have], self.phase[have]


def with_terms(f, options):
    """f of eqs. (10)-(11) with the option ``terms`` added, or None without optimisation."""
    if not options.optimise:
        return None
    return WithTerms(f, options.terms) if options.terms else f


def segment_quality(loop, a, b, options):
    """``quality(rows)`` for nodes between fixed nodes a and b: f of eq. (10)."""
    anchors = np.stack([loop.q[a], loop.q[b]], axis=1)
    return lambda rows: with_terms(AnchorDistance(anchors[rows], options.squared), options)


def coupled_quality(left, right, fixed_left, fixed_right, options, own=False):
    """``quality(rows)`` of eq. (11): each node coupled to its neighbours' current iterates.

    ``left``/``right`` (B,) give each node's neighbour as a row of the batch, or −1 for a fixed
    configuration (a finished node, or q(0)) taken from ``fixed_left``/``fixed_right`` (B, n).
    With every neighbour fixed (Scheme 2 level by level) eq. (11) is eq. (10) and the nodes may
    run in any grouping; nodes coupled to each other's iterates must run as one batch.
    """
    left, right = np.asarray(left), np.asarray(right)
    coupled = bool((left >= 0).any() or (right >= 0).any())

    def quality(rows):
        if coupled and len(rows) != len(left):
            raise ValueError("eq. (11) couples these nodes to each other's iterates: they "
                             "run as one batch")
        f = NeighbourCoupling(left[rows], right[rows], fixed_left[rows], fixed_right[rows],
                              options.squared, own=own)
        return with_terms(f, options)
    return quality
