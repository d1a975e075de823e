"""Obstacles for the planar arm: discs, the arm's clearance, and a quality function that
keeps the elastic band away from them (the extension proposed in Section 4 of the paper)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Disc:
    """A disc obstacle in the plane of the arm: centre (x, y) and radius."""

    center: tuple[float, float]
    radius: float

    def __post_init__(self):
        if not self.radius > 0:
            raise ValueError(f"a disc needs a positive radius, got {self.radius}")


def clearance(robot, q, disc: Disc):
    """Distance from the disc to the arm's links (segments between link points), minus its radius.

    q (..., n) -> (...); negative where a link cuts the disc.
    """
    pts = robot.link_points(q)[..., :2]
    a, b = pts[..., :-1, :], pts[..., 1:, :]
    c = np.asarray(disc.center, dtype=float)
    ab = b - a
    t = np.clip(((c - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.linalg.norm(closest - c, axis=-1).min(-1) - disc.radius


class ObstaclePenalty:
    """f(q) + w Σ_discs max(0, margin − clearance(q))²: a quality function with obstacles.

    Wraps any quality function of rik (eqs. 10-11) and adds a penalty that grows as the arm
    comes within ``margin`` of a disc. Its gradient is the base gradient plus a central
    difference of the penalty (cheap: the penalty only needs the link points).
    """

    def __init__(self, base, discs, weight=100.0, margin=0.1, robot=None, h=1e-6):
        self.base, self.discs, self.weight, self.margin = base, tuple(discs), weight, margin
        self.robot, self.h = robot, h

    def penalty(self, q):
        total = 0.0
        for disc in self.discs:
            gap = np.maximum(self.margin - clearance(self.robot, q, disc), 0.0)
            total = total + gap * gap
        return self.weight * total

    def value(self, q, rows, state):
        return self.base.value(q, rows, state) + self.penalty(q)

    def gradient(self, q, rows, state):
        n = q.shape[-1]
        steps = self.h * np.eye(n)[:, None, :]
        dp = (self.penalty(q[None] + steps) - self.penalty(q[None] - steps)) / (2 * self.h)
        return self.base.gradient(q, rows, state) + dp.T


def loop_clearance(robot, loop, disc: Disc, samples=20):
    """Smallest clearance along the loop, sampled ``samples`` times per segment (linear in s)."""
    s = np.linspace(0.0, 1.0, samples * (loop.n_points - 1) + 1)
    return float(clearance(robot, loop.at(s), disc).min())
