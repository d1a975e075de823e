"""Quality functions f(q) optimised in the null space of the Jacobian, eqs. (10)-(11).

A quality function is an object with two batched methods used by :func:`rik.core.newton.newton`:

``value(q, rows, state)``     q (K, b, n): K candidate configurations of b batch rows
                               -> f values (K, b);
``gradient(q, rows, state)``  q (b, n) -> ∂f/∂q (b, n);

and optionally a third:

``gradient_scale(q, rows, state)``  q (b, n) -> (b,): the size of the parts that ∂f/∂q sums
                               (its rounding is relative to them, not to the sum). Where the
                               parts cancel, Newton takes the null-space step as rounding
                               (:func:`rik.core.newton.gradient_floor`); without the method
                               only the rounding of the projection is caught.

``rows`` (b,) are the indices of those rows in the batch and ``state`` (B, n) holds the
current iterates of the whole batch (so f of one goal may depend on its neighbours' iterates).

A *term* is simpler: it depends on q alone, with batched ``value(q)`` (..., n) -> (...) and
``gradient(q)`` (..., n) -> (..., n). Terms (obstacles, joint limits) are added to f by
:class:`WithTerms`; the schemes take them as the option ``terms``.
"""
from __future__ import annotations

import numpy as np


def _distances(q, anchors):
    # q (..., b, n), anchors (b, A, n) -> (..., b, A)
    diff = q[..., None, :] - anchors
    return np.sqrt((diff * diff).sum(-1))


class AnchorDistance:
    """f(q) = Σ_a ‖q − q_a‖, the distance to fixed anchor configurations: eq. (10).

    With anchors q(s_i), q(s_{i+1}) this is eq. (10) of Scheme 1. Its first node, between q(0)
    and q(1), gets the same form with both ends as anchors: 2‖q − q(0)‖, the paper's first f
    ‖q − q(0)‖ with the same minimiser; on a path round the base, where q(1) = q(0) + 2πk, it
    weighs both ends. ``squared=True`` uses Σ‖q − q_a‖² instead (the
    smooth form that eq. (5) would suggest; open point 9).

    >>> import numpy as np
    >>> f = AnchorDistance(np.array([[[0.0, 0.0], [2.0, 0.0]]]))
    >>> float(f.value(np.array([[[1.0, 0.0]]]), np.array([0]), None)[0, 0])
    2.0
    """

    def __init__(self, anchors, squared=False):
        self.anchors = np.asarray(anchors, dtype=float)  # (B, A, n)
        self.squared = squared

    def _anchors(self, rows, state):
        return self.anchors[rows]

    def value(self, q, rows, state):
        d = _distances(q, self._anchors(rows, state))
        return (d * d if self.squared else d).sum(-1)

    def gradient(self, q, rows, state):
        a = self._anchors(rows, state)
        diff = q[:, None, :] - a
        if self.squared:
            return 2.0 * diff.sum(1)
        d = np.sqrt((diff * diff).sum(-1, keepdims=True))
        # the distance is not differentiable where q meets an anchor: use 0 there
        return np.where(d > 0, diff / np.where(d > 0, d, 1.0), 0.0).sum(1)

    def gradient_scale(self, q, rows, state):
        """The parts :meth:`gradient` sums: a unit vector per anchor away from q (their sum
        vanishes on the segment between two anchors), or 2‖q − q_a‖ each, squared."""
        d = _distances(q, self._anchors(rows, state))  # (b, A)
        return (2.0 * d).sum(-1) if self.squared else (d > 0).sum(-1).astype(float)


class NeighbourCoupling(AnchorDistance):
    """Eq. (11): f(q) = ‖q − q(s_{i−1})‖ + ‖q − q(s_{i+1})‖ with the neighbours' *current* iterates.

    ``left``/``right`` (B,) give each row's neighbour as a row of the same batch, or −1 for a
    fixed configuration taken from ``fixed_left``/``fixed_right`` (B, n) (a finished node or
    q(0)). ``own=True`` is eq. (11) as printed (open point 5): the node's own iterate
    q(s_i^j) replaces the left neighbour, a term whose gradient vanishes at the iterate, so only
    the right neighbour pulls.

    >>> import numpy as np
    >>> state = np.array([[0.0, 0.0], [1.0, 0.0]])  # two nodes coupled to each other
    >>> f = NeighbourCoupling([-1, 0], [1, -1], [[0.0, -1.0]] * 2, [[2.0, 0.0]] * 2)
    >>> f.value(state, np.array([0, 1]), state).tolist()  # ‖q − left‖ + ‖q − right‖
    [2.0, 2.0]
    """

    def __init__(self, left, right, fixed_left, fixed_right, squared=False, own=False):
        self.left, self.right = np.asarray(left), np.asarray(right)
        self.fixed_left = np.asarray(fixed_left, dtype=float)
        self.fixed_right = np.asarray(fixed_right, dtype=float)
        self.squared, self.own = squared, own

    def _anchors(self, rows, state):
        li, ri = self.left[rows], self.right[rows]
        if self.own:
            left = state[rows]
        else:
            left = np.where((li >= 0)[:, None], state[np.maximum(li, 0)], self.fixed_left[rows])
        right = np.where((ri >= 0)[:, None], state[np.maximum(ri, 0)], self.fixed_right[rows])
        return np.stack([left, right], axis=1)


class WithTerms:
    """f(q) + Σ_t t(q): a quality function with extra terms that depend on q alone.

    Parameters
    ----------
    base : quality function
        Eq. (10) or eq. (11).
    terms : sequence of terms
        Objects with batched ``value(q)`` and ``gradient(q)``, e.g. an obstacle penalty.
    """

    def __init__(self, base, terms):
        self.base, self.terms = base, tuple(terms)

    def value(self, q, rows, state):
        return self.base.value(q, rows, state) + sum(t.value(q) for t in self.terms)

    def gradient(self, q, rows, state):
        return self.base.gradient(q, rows, state) + sum(t.gradient(q) for t in self.terms)

    def gradient_scale(self, q, rows, state):
        """The base's parts (its own ``gradient_scale``, else its gradient's norm) and each
        term's gradient."""
        own = getattr(self.base, "gradient_scale", None)
        base = (own(q, rows, state) if own is not None
                else np.linalg.norm(self.base.gradient(q, rows, state), axis=-1))
        return base + sum(np.linalg.norm(t.gradient(q), axis=-1) for t in self.terms)
