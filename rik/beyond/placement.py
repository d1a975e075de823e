"""Where to put the path: the optimal loop's length over placements of its centre.

The paper notes that the PUMA's loops are much longer on one path than on the other and asks
path designers to place paths with care (end of Section 3). This module maps the length of
the best closed loop (rik.beyond.optimal) over a grid of centres.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .. import paper

from ..core.newton import NewtonError
from .optimal import OptimalError
from ..core.paths import make_path
from ..core.result import LoopError
from ..core.setups import ReachError, check_reach, robot_start
from ..core.solve import options_for, solve
from .sweep import robot_digest, run_sweep

if TYPE_CHECKING:  # the sweep imports pandas where it runs
    import pandas as pd


# the book's placement map (chapter 8), and the default of ``python -m rik sweep placement``
# and of ``python -m rik bench --sweep``: MAP_SIDE x MAP_SIDE centres, loops of
# 2**MAP_LEVELS + 1 nodes
MAP_SIDE, MAP_LEVELS = 15, 6
# each cell's outputs: the loop's length and its d of eq. (12), which shows a crude loop (few
# nodes, far off the path between them) that its length alone would not
OUTPUTS = ("length_deg", "max_mid_error")


def centres(robot, n, radius=paper.PATH_RADIUS) -> np.ndarray:
    """``n`` centres along one axis, evenly from −(reach − radius) to reach − radius, the span
    in which a circle of ``radius`` centred on that axis stays within the robot's reach (a
    grid of them reaches further out at its corners); a single centre is the middle, 0.

    >>> from rik import PlanarPendulum
    >>> centres(PlanarPendulum(), 3).round(6).tolist()
    [-2.1, 0.0, 2.1]
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"the number of centres must be a whole number >= 1, got {n!r}")
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.integer,
                                                          np.floating)) or not radius > 0:
        raise ValueError(f"the radius must be a positive number, got {radius!r}")
    span = robot.reach - radius
    if not span >= 0:
        raise ValueError(f"a circle of radius {radius!r} does not fit within the {robot.name}'s "
                         f"reach {robot.reach:g} wherever its centre is")
    if span == 0 and n > 1:  # the circle fits only at the base: one centre, not n copies
        raise ValueError(f"a circle of radius {radius!r} fits within the {robot.name}'s reach "
                         f"{robot.reach:g} only centred at the base: ask for 1 centre, not {n}")
    return np.linspace(-span, span, n) if n > 1 else np.zeros(1)


@dataclass(frozen=True)
class Placement:
    """One cell of the sweep: a robot, the paper's path number, a centre and the settings."""

    robot: object
    path_number: int
    center: tuple
    radius: float
    levels: int
    robot_digest: str = ""  # :func:`rik.beyond.sweep.robot_digest` (computed if left empty)

    def inputs(self) -> dict:
        # the digest, not the name alone, says which robot a row of the result file is for
        x, y, z = self.center
        return {"robot": self.robot.name, "robot_digest": self.robot_digest
                or robot_digest(self.robot), "path": self.path_number, "x": x, "y": y, "z": z,
                "radius": self.radius, "levels": self.levels}


def loop_at(job: Placement, method="optimal") -> dict:
    """The optimal loop's length and its d of eq. (12) (``max_mid_error``: how far the loop
    strays from the path between its nodes) for one placement, or NaN with the status and the
    reason: 'out of reach' (:func:`rik.core.setups.check_reach`) or 'no loop found' (the
    method found none from the start: no start on x(0) from the neutral posture, or its run
    failed, e.g. an SQP that does not converge where the circle touches the edge of the
    reach and the arm is stretched straight).

    ``method`` is another method that reads ``levels`` ('scheme2') for the same placement,
    start and node count: it tells whether a loop exists where the optimal one failed."""
    robot = job.robot
    path = make_path(job.path_number, center=job.center, radius=job.radius, dim=robot.task_dim)
    try:
        check_reach(robot, path)
    except ReachError as exc:
        return {"length_deg": np.nan, "max_mid_error": np.nan, "status": "out of reach",
                "reason": str(exc)}
    try:
        q0 = robot_start(robot, path)  # a URDF arm's start keeps off its limits
        loop = solve(robot, path, q0, method, levels=job.levels)
    except (ReachError, NewtonError, OptimalError, LoopError, np.linalg.LinAlgError) as exc:
        return {"length_deg": np.nan, "max_mid_error": np.nan, "status": "no loop found",
                "reason": f"{type(exc).__name__}: {exc}"}
    return {"length_deg": loop.length_deg, "max_mid_error": loop.max_mid_error, "status": "ok",
            "reason": ""}


def cells(robot, path_number, xs, ys, radius=paper.PATH_RADIUS, z=0.0,
          levels=MAP_LEVELS) -> list[Placement]:
    """The sweep's cells: x varies fastest, then y.

    A bad ``levels``, path number, radius or centre (not finite) is refused here, before any
    cell runs, and so is an empty grid and a ``z`` other than 0 for an arm whose task is the
    plane (its paths have no z, and every row would say the same)."""
    options_for("optimal", levels=levels)
    if robot.task_dim == 2 and z != 0:
        raise ValueError(f"z={z!r}: the {robot.name}'s task is the plane, its paths have no z")
    xs, ys = np.atleast_1d(xs), np.atleast_1d(ys)
    if xs.ndim != 1 or ys.ndim != 1:
        raise ValueError(f"xs and ys are flat sequences of centres, got shapes {xs.shape} and "
                         f"{ys.shape}")
    if not (xs.size and ys.size):
        raise ValueError(f"the grid has no cells: {xs.size} x and {ys.size} y values")
    centres = [(x, y, z) for y in ys for x in xs]
    for c in centres:  # the path's own checks: its number, radius and centre
        make_path(path_number, center=c, radius=radius, dim=robot.task_dim)
    digest = robot_digest(robot)
    return [Placement(robot, path_number, tuple(map(float, c)), float(radius), levels, digest)
            for c in centres]


def sweep(robot, path_number, xs, ys, radius=paper.PATH_RADIUS, z=0.0, levels=MAP_LEVELS,
          out=None, scheduler=None, workers=None, progress=None) -> pd.DataFrame:
    """Optimal-loop length for the path centred at every (x, y) of the grid xs × ys.

    Each start configuration on x(0) is the robot's :func:`rik.core.setups.robot_start` (an
    arm from URDF keeps it off its joint limits; other robots start Newton from their
    neutral posture); the loop has 2**levels + 1 nodes. The cells run through
    :func:`rik.beyond.sweep.run_sweep` (``out``, ``scheduler``, ``workers`` and ``progress``
    are its options: by default a local Dask cluster on all cores). Returns columns robot,
    robot_digest (which tells robots of one name apart in a result file), path, x, y, z,
    radius, levels, rik_version (of the rik that computed the row), length_deg (NaN where
    there is none), max_mid_error (the loop's d of eq.
    (12), in the task's units: a coarse grid's loop strays from the path between its nodes),
    status ('ok', 'out of reach', 'no loop found') and reason.

    >>> from rik import PlanarPendulum
    >>> df = sweep(PlanarPendulum(), 1, [0.0, 2.5], [0.0], levels=3, scheduler="inline")
    >>> df[["x", "status"]].values.tolist()
    [[0.0, 'ok'], [2.5, 'out of reach']]
    """
    return run_sweep(loop_at, cells(robot, path_number, xs, ys, radius, z, levels),
                     OUTPUTS, out=out, scheduler=scheduler, workers=workers,
                     progress=progress)


def summary(df, radius) -> dict:
    """Mean lengths of placements whose circle encloses the base and of the others, and the
    best (NaN where no placement gave a loop)."""
    ok = df[df["status"] == "ok"]
    encloses = np.hypot(ok["x"], ok["y"]) < radius
    best = ok.loc[ok["length_deg"].idxmin()] if len(ok) else dict.fromkeys(
        ("length_deg", "x", "y"), np.nan)
    return {"n": int(len(df)), "n_ok": int(len(ok)),
            "n_out": int((df["status"] == "out of reach").sum()),
            "n_failed": int((df["status"] == "no loop found").sum()),
            "enclosing_mean": float(ok[encloses]["length_deg"].mean()),
            "other_mean": float(ok[~encloses]["length_deg"].mean()),
            "best_length": float(best["length_deg"]), "best_x": float(best["x"]),
            "best_y": float(best["y"]), "worst_length": float(ok["length_deg"].max())}
