"""Joint limits as a quality-function term: a smooth penalty that grows near the limits.

A *term* adds to the quality function f of eqs. (10)-(11) (the null-space objective of eq. 15):
an object with batched ``value(q)`` (..., n) -> (...) and ``gradient(q)`` (..., n) -> (..., n).
"""
from __future__ import annotations

import numpy as np

DEFAULT_MARGIN = float(np.deg2rad(10.0))  # radians from a revolute joint's limit


class JointLimitTerm:
    """w Σ_j [max(0, l_j + μ_j − q_j)² + max(0, q_j − u_j + μ_j)²] / μ_j².

    Zero while every joint keeps a distance μ_j (``margin`` radians for a revolute joint,
    ``prismatic_margin`` metres for a prismatic one) from its limits l_j, u_j; it then grows
    quadratically, reaching w per joint at the limit itself. It is C¹ (its gradient is
    continuous), so the 1-D search of eqs. (16)-(17) sees a smooth f. Joints without limits
    (continuous joints) contribute nothing.

    >>> import numpy as np
    >>> class Arm:  # a stand-in robot with two joints limited to ±1
    ...     lower, upper, joint_kinds = np.array([-1.0, -1.0]), np.array([1.0, 1.0]), ("revolute",) * 2
    >>> term = JointLimitTerm(Arm(), margin=0.5, weight=2.0)
    >>> float(term.value(np.array([0.0, 1.0])))   # joint 2 at its limit: the full weight
    2.0
    """

    def __init__(self, robot, margin=DEFAULT_MARGIN, weight=1.0, prismatic_margin=0.01):
        if not (margin > 0 and prismatic_margin > 0):
            raise ValueError("the margins must be positive")
        if not weight >= 0:
            raise ValueError(f"the weight must be >= 0, got {weight}")
        lower, upper = np.asarray(robot.lower, float), np.asarray(robot.upper, float)
        stuck = np.flatnonzero(~(lower < upper))  # no range: the margin below would be 0
        if stuck.size:
            j = int(stuck[0])
            raise ValueError(f"joint {j} has no range (lower limit {lower[j]:g}, upper limit "
                             f"{upper[j]:g}); a joint-limit term needs lower < upper")
        prismatic = np.array([k == "prismatic" for k in robot.joint_kinds])
        self.margin = np.where(prismatic, prismatic_margin, margin)
        # a margin larger than half the range would overlap: cap it there
        half = np.where(np.isfinite(upper - lower), 0.5 * (upper - lower), np.inf)
        self.margin = np.minimum(self.margin, half)
        self.lower, self.upper, self.weight = lower, upper, float(weight)
        self.limited = np.isfinite(lower) | np.isfinite(upper)

    def _excess(self, q):
        q = np.asarray(q, dtype=float)
        below = np.where(self.limited, np.maximum(self.lower + self.margin - q, 0.0), 0.0)
        above = np.where(self.limited, np.maximum(q - self.upper + self.margin, 0.0), 0.0)
        return below, above

    def value(self, q):
        below, above = self._excess(q)
        return self.weight * ((below ** 2 + above ** 2) / self.margin ** 2).sum(-1)

    def gradient(self, q):
        below, above = self._excess(q)
        return self.weight * 2.0 * (above - below) / self.margin ** 2


class TermQuality:
    """A term seen as a quality function of :func:`rik.core.newton.newton` (value(q, rows, state),
    gradient(q, rows, state)), optionally added to another one: f = base + Σ terms."""

    def __init__(self, terms, base=None):
        self.terms, self.base = tuple(terms), base

    def value(self, q, rows, state):
        total = sum(t.value(q) for t in self.terms)
        return total if self.base is None else total + self.base.value(q, rows, state)

    def gradient(self, q, rows, state):
        total = sum(t.gradient(q) for t in self.terms)
        return total if self.base is None else total + self.base.gradient(q, rows, state)
