"""The paper's four experimental set-ups: robot, path, q(0) (Section 3).

The PUMA cannot reach the printed circle (centre (1, 1, 0), R = 0.9): the paper's own initial
configurations map, through eq. (19), onto 0.1·x(0), so the PUMA runs use the path scaled by
0.1 (NOTES §1; the book checks this in code).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import paper
from .paths import make_path
from .robots import PlanarPendulum, Puma

PATH_SCALE = {"pendulum": 1.0, "puma": 0.1}


@dataclass(frozen=True)
class Setup:
    """A robot, a closed path and a start configuration q0 (radians) on x(0)."""

    robot: object
    path: object
    q0: np.ndarray
    key: tuple | None = None

    @property
    def label(self) -> str:
        return f"{self.robot.name}, {self.path.name}"


def paper_setup(robot: str, path: int) -> Setup:
    """The set-up of Section 3 for robot 'pendulum' or 'puma' and path 1 or 2, q(0) as printed."""
    key = (robot, int(path))
    if key not in paper.Q0_DEG:
        raise ValueError(f"the paper has no set-up {key}; robots pendulum, puma and paths 1, 2")
    model = PlanarPendulum(paper.PENDULUM_LINKS) if robot == "pendulum" else Puma(**paper.PUMA_PARAMETERS)
    scale = PATH_SCALE[robot]
    curve = make_path(path, center=tuple(scale * c for c in paper.PATH_CENTER),
                      radius=scale * paper.PATH_RADIUS, dim=model.task_dim)
    return Setup(model, curve, np.deg2rad(paper.Q0_DEG[key]), key)


def paper_setups() -> list[Setup]:
    """All four set-ups, in the paper's order."""
    return [paper_setup(*k) for k in paper.SETUP_KEYS]


class ReachError(ValueError):
    """A path point the robot cannot reach."""


def check_reach(robot, path, n=200):
    """Refuse a path that leaves the robot's reach (when the robot states one) at s = j/n."""
    reach = getattr(robot, "reach", None)
    if reach is None:
        return
    s = np.arange(n + 1) / n
    dist = np.linalg.norm(path(s), axis=1)
    out = np.flatnonzero(dist > reach)
    if out.size:
        j = out[0]
        near = ""
        knots = getattr(path, "knots", None)
        if knots is not None:
            near = f", near row {int(np.argmin(np.abs(knots - s[j]))) % (len(knots) - 1) + 1}"
        point = ", ".join(f"{v:.4g}" for v in path(s[j]))
        raise ReachError(f"the path leaves the {robot.name}'s reach at s = {s[j]:.4g}{near}: "
                         f"({point}) is {dist[j]:.4g} from the base, the arm reaches {reach:.4g}")


def start_on_path(robot, path, guess=None, options=None):
    """A configuration on x(0) (to 1e-6), by Newton from ``guess`` or the robot's neutral posture.

    With the paper's rounded q(0) as the guess this *snaps* it onto x(0) (NOTES §4).
    """
    from .newton import NewtonError, NewtonOptions, newton

    if guess is None:
        guess = getattr(robot, "neutral", np.zeros(robot.n_joints))
    guess = np.asarray(guess, dtype=float)
    opts = (options or NewtonOptions()).with_(tol=min((options or NewtonOptions()).tol, 1e-6))
    try:
        return newton(robot, guess, path(0.0), None, opts).q
    except NewtonError as err:
        raise ReachError(f"no start configuration found on x(0): {err}") from None


def user_setup(robot, path, q0=None) -> tuple[Setup, bool]:
    """A set-up for a user's path; q0 (radians) is found on x(0) when not given.

    Returns (setup, found) where found says whether q0 was computed here.
    """
    point_dim = getattr(robot, "point_dim", robot.task_dim)  # a pose point has more numbers than m
    if path.dim != point_dim:
        raise ValueError(f"the path is {path.dim}-D but the {robot.name}'s task points have "
                         f"{point_dim} numbers")
    check_reach(robot, path)
    found = q0 is None
    if found:
        q0 = start_on_path(robot, path)
    return Setup(robot, path, np.asarray(q0, dtype=float)), found
