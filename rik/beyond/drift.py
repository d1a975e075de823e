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
                **changes) -> list[dict]:
    """Run the path ``cycles`` times with ``method``; one record per cycle.

    An open method (the pseudo-inverse or repetitive-motion tracker) starts each cycle where
    the previous one ended; the repetitive-motion tracker keeps pulling towards the first
    q(0). A closed loop ends exactly where it starts, so it is computed once and replayed.
    Records: method, cycle, gap_deg (to the first q(0), angles wrapped), length_deg.
    """
    if int(cycles) != cycles or cycles < 1:
        raise ValueError(f"cycles must be a whole number >= 1, got {cycles}")
    q0 = np.asarray(q0, dtype=float)
    start, records, loop = q0, [], None
    for k in range(1, int(cycles) + 1):
        if loop is None or method in OPEN_METHODS:
            extra = {"q_ref": q0} if method == "rmp" else {}
            loop = solve(robot, path, start, method, variant, **changes, **extra)
        records.append({"method": method, "cycle": k, "gap_deg": wrapped_gap_deg(loop.q[-1], q0),
                        "length_deg": loop.length_deg, "variant": variant})
        start = loop.q[-1]
        if progress:
            progress(k, cycles)
    return records
