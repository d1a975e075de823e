"""What the elastic-band schemes share: the current loop, node runs, the stop criterion.

The loop lives on a grid of candidate node parameters s_j; ``phase[j] >= 0`` marks the nodes
found so far (and the phase that added them). The loop is closed from the start (the trivial loop q(0) -> q(s_max) = q(0), Step 1)
and every node keeps it closed: the invariant of the algorithm.
"""
from __future__ import annotations

import numpy as np

from .newton import NewtonError, newton
from ..beyond.obstacles import ObstaclePenalty
from .quality import AnchorDistance
from .result import segment_midpoint_errors
from .robots import task_distance


class StartError(ValueError):
    """q(0) has the wrong length or does not lie on x(0)."""


def check_start(robot, path, q0, tol) -> np.ndarray:
    """q0 as a float array, after checking it has n angles and k(q0) = x(0) within ``tol``."""
    q0 = np.asarray(q0, dtype=float)
    if q0.shape != (robot.n_joints,):
        raise StartError(f"q0 needs {robot.n_joints} joint angles for the {robot.name}, "
                         f"got {q0.size}")
    if not np.isfinite(q0).all():
        raise StartError("q0 has a NaN or infinite angle")
    x0 = path(0.0)
    miss = float(task_distance(robot, x0, robot.fk(q0)))
    if miss >= tol:
        where = ", ".join(f"{v:.6g}" for v in x0)
        raise StartError(f"q0 is not on the start of the path: k(q0) misses x(0) = ({where}) "
                         f"by {miss:.3g} (tolerance {tol:g})")
    return q0


class NodeError(NewtonError):
    """A node point the Newton algorithm could not reach; ``s`` names it on the path."""

    def __init__(self, err: NewtonError, s: float):
        self.s = float(s)
        self.reason, self.index, self.goal, self.residual, self.q = (
            err.reason, err.index, err.goal, err.residual, err.q)
        RuntimeError.__init__(self, f"node point s = {self.s:.6g}: {err}")


class CurrentLoop:
    """Node configurations on a grid s_j = j/N, found so far (the current trajectory)."""

    def __init__(self, robot, path, q0, n_intervals):
        self.robot, self.path = robot, path
        self.s = np.arange(n_intervals + 1) / n_intervals
        self.q = np.full((n_intervals + 1, robot.n_joints), np.nan)
        self.q[0] = self.q[-1] = q0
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
        d = self.midpoint_distance(a, b)
        return [seg for seg, di in zip(segments, d) if di > delta]

    def midpoint_distance(self, a, b):
        """The terms of d in eq. (12) for the segments from node a to node b."""
        self.fk_evals += len(a)
        return segment_midpoint_errors(self.robot, self.path, self.s[a], self.s[b],
                                       self.q[a], self.q[b])

    def starts(self, j, a, b, options, q0):
        """Start configurations of new nodes j between nodes a and b: eqs. (8)-(9)."""
        if options.start == "q0":
            return np.repeat(q0[None], len(j), axis=0)
        lam = ((self.s[j] - self.s[a]) / (self.s[b] - self.s[a]))[:, None]  # eq. (9)
        if options.weights == "printed":  # eq. (8) as printed: swapped weights (open point 4)
            return lam * self.q[a] + (1 - lam) * self.q[b]
        return (1 - lam) * self.q[a] + lam * self.q[b]

    def quality(self, anchors, options):
        """f of eq. (10) for nodes with these anchors (b, 2, n), plus obstacles if any."""
        if not options.optimise:
            return None
        f = AnchorDistance(anchors, options.squared)
        if options.obstacles:
            f = ObstaclePenalty(f, options.obstacles, options.obstacle_weight,
                                options.obstacle_margin, self.robot)
        return f

    def solve_nodes(self, j, a, b, options, q0, phase, batch=True):
        """Run Newton for nodes j (towards x(s_j)) with f of eq. (10) anchored at nodes a, b."""
        anchors = np.stack([self.q[a], self.q[b]], axis=1)
        quality = self.quality(anchors, options)
        starts = self.starts(j, a, b, options, q0)
        goals = self.path(self.s[j])
        if batch:
            self._run(j, starts, goals, quality, options)
        else:
            for k in range(len(j)):
                one = self.quality(anchors[k:k + 1], options)
                self._run(j[k:k + 1], starts[k:k + 1], goals[k:k + 1], one, options)
        self.phase[j] = phase

    def _run(self, j, starts, goals, quality, options):
        try:
            r = newton(self.robot, starts, goals, quality, options.newton)
        except NewtonError as err:
            raise NodeError(err, self.s[j[err.index]]) from None
        self.q[j] = r.q
        self.iterations += int(r.iterations.sum())
        self.fk_evals += r.fk_evals

    def nodes(self):
        """(s, q, phase) of the nodes found, in order of s."""
        have = self.phase >= 0
        return self.s[have], self.q[have], self.phase[have]
