"""A path checked against a URDF arm's reach before it is planned."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .robot import UrdfRobot

def check_arm_reach(robot: UrdfRobot, path, n=None) -> None:
    """Refuse a path whose position leaves the arm's reach (:attr:`UrdfRobot.reach_bound` from the
    first joint's origin), naming s and the nearest waypoint row: checked at s = j/n (n: by
    default ``PATH_SAMPLES``, as :func:`rik.core.setups.check_reach`) and, for a spline path, at
    its knots and wherever its distance from that origin peaks inside a piece
    (:func:`rik.core.setups.critical_points`)."""
    from ...core.setups import PATH_SAMPLES, REACH_REL, ReachError, critical_points, digits_apart

    n = PATH_SAMPLES if n is None else n
    dims = min(3, robot.task_dim)
    centre = robot.base_point()[:dims]
    s = np.concatenate([np.arange(n + 1) / n, getattr(path, "knots", []),
                        critical_points(path, centre, dims)])
    s = np.unique(np.clip(s, 0.0, 1.0))
    pts = path(s)[:, :dims]
    dist = np.linalg.norm(pts - centre, axis=1)
    out = np.flatnonzero(dist > robot.reach_bound * (1 + REACH_REL))  # beyond rounding
    if out.size:
        j = out[0]
        knots = getattr(path, "knots", None)
        near = "" if knots is None else (
            f", near row {int(np.argmin(np.abs(knots - s[j]))) % (len(knots) - 1) + 1}")
        point = ", ".join(f"{v:.4g}" for v in pts[j])
        d_txt, r_txt = digits_apart(dist[j], robot.reach_bound)
        raise ReachError(f"the path leaves the {robot.name}'s reach at s = {s[j]:.4g}{near}: "
                         f"({point}) is {d_txt} m from the first joint, the arm reaches at "
                         f"most {r_txt} m")
