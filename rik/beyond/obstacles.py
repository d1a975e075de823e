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
        c = np.asarray(self.center, dtype=float) if np.ndim(self.center) == 1 else None
        if c is None or c.shape != (2,) or not np.isfinite(c).all():
            raise ValueError(f"a disc needs a centre of two finite numbers (x, y), got "
                             f"{self.center!r}")
        r = self.radius
        if isinstance(r, bool) or not isinstance(r, (int, float, np.integer, np.floating)) or not (
                np.isfinite(r) and r > 0):
            raise ValueError(f"a disc needs a positive finite radius, got {self.radius!r}")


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


class ObstacleTerm:
    """A term of f that keeps the arm away from discs: w Σ_discs max(0, μ − clearance(q))².

    Passed to the schemes as ``terms=(ObstacleTerm(robot, discs),)``, it is added to f of
    eqs. (10)-(11) (the extension proposed in Section 4): the penalty grows as the arm comes
    within the margin μ of a disc. Its gradient is a central difference (cheap: the penalty
    needs only the link points).

    Parameters
    ----------
    robot : a planar robot with ``link_points``.
    discs : sequence of :class:`Disc`.
    weight : float
        w, the penalty's weight.
    margin : float
        μ, the clearance below which the penalty acts.
    """

    def __init__(self, robot, discs, weight=100.0, margin=0.1, h=1e-6):
        self.robot, self.discs = robot, tuple(discs)
        self.weight, self.margin, self.h = float(weight), float(margin), h
        if not self.discs or not all(isinstance(d, Disc) for d in self.discs):
            raise ValueError(f"ObstacleTerm needs at least one Disc, got {discs!r}")
        if getattr(robot, "task_dim", None) != 2 or not hasattr(robot, "link_points"):
            # a disc is in the arm's plane: for a spatial arm its links' x, y alone would be
            # kept off it, as if the disc were an endless vertical cylinder
            raise ValueError(f"ObstacleTerm needs a planar arm (a task x, y and link_points); "
                             f"the {getattr(robot, 'name', robot)!r} has a "
                             f"{getattr(robot, 'task_dim', '?')}-D task")
        finite = np.isfinite([self.weight, self.margin, h]).all()
        if not (finite and self.weight > 0 and self.margin >= 0 and h > 0):
            raise ValueError(f"ObstacleTerm: the weight and the difference step h must be "
                             f"positive and the margin >= 0, all finite; got weight "
                             f"{weight!r}, margin {margin!r}, h {h!r}")

    def value(self, q):
        total = 0.0
        for disc in self.discs:
            gap = np.maximum(self.margin - clearance(self.robot, q, disc), 0.0)
            total = total + gap * gap
        return self.weight * total

    def gradient(self, q):
        n = q.shape[-1]
        steps = self.h * np.eye(n).reshape((n,) + (1,) * (q.ndim - 1) + (n,))
        dp = (self.value(q[None] + steps) - self.value(q[None] - steps)) / (2 * self.h)
        return np.moveaxis(dp, 0, -1)


def loop_clearance(robot, loop, disc: Disc, samples=20):
    """Smallest clearance along the loop, sampled ``samples`` times per segment (linear in s)."""
    s = np.linspace(0.0, 1.0, samples * (loop.n_points - 1) + 1)
    return float(clearance(robot, loop.at(s), disc).min())
