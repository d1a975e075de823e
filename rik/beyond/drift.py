"""Repeating the path: how far the configuration drifts from q(0), cycle after cycle."""
from __future__ import annotations

import numpy as np

from ..core.solve import solve

OPEN_METHODS = ("pinv", "rmp")      # re-track every cycle from where the last one ended
CLOSED_METHODS = ("scheme1", "scheme2", "optimal")  # one closed loop, replayed


def wrapped_gap_deg(q, q0) -> float:
    """‖q − q0‖ in degrees with each joint difference wrapped to (−180°, 180°]."""
    d = np.angle(np.exp(1j * (np.asarray(q) - np.asarray(q0))))
    return float(np.rad2deg(np.linalg.norm(d)))


def repeat_path(robot, path, q0, method, cycles=10, variant="described", progress=None,
                posture_cost=None, **changes) -> list[dict]:
    """Run the path ``cycles`` times with ``method``; one record per cycle.

    An open method (the pseudo-inverse or repetitive-motion tracker, or pink's differential IK,
    method 'pink', see :mod:`rik.beyond.pink_ik`) starts each cycle where the previous one
    ended; the repetitive-motion tracker and pink's posture task (``posture_cost``) keep
    pulling towards the first q(0). A closed loop ends exactly where it starts, so it is
    computed once and replayed. Records: method, cycle, gap_deg (to the first q(0), angles
    wrapped), length_deg, max_error (the largest task distance at the nodes and the segment
    midpoints, eq. 12), seconds (of that cycle's computation; 0 for a replayed loop), and
    posture_cost for pink.
    """
    if int(cycles) != cycles or cycles < 1:
        raise ValueError(f"cycles must be a whole number >= 1, got {cycles}")
    if posture_cost is not None and method != "pink":
        raise ValueError("posture_cost is an option of method 'pink' only")
    q0 = np.asarray(q0, dtype=float)
    start, records, loop = q0, [], None
    for k in range(1, int(cycles) + 1):
        fresh = loop is None or method in OPEN_METHODS + ("pink",)
        if method == "pink" and fresh:
            from .pink_ik import pink_loop

            loop = pink_loop(robot, path, start, posture_cost, q_ref=q0, **changes)
        elif fresh:
            extra = {"q_ref": q0} if method == "rmp" else {}
            loop = solve(robot, path, start, method, variant, **changes, **extra)
        rec = {"method": method, "cycle": k, "gap_deg": wrapped_gap_deg(loop.q[-1], q0),
               "length_deg": loop.length_deg, "variant": variant,
               "max_error": max(loop.max_node_error, loop.max_mid_error),
               # the optimal loop's own time plus its Scheme 2 warm start's
               "seconds": loop.seconds + loop.info.get("warm_seconds", 0.0) if fresh else 0.0}
        if method == "pink":
            rec["posture_cost"] = float(posture_cost or 0.0)
        records.append(rec)
        start = loop.q[-1]
        if progress:
            progress(k, cycles)
    return records
