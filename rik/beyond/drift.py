"""Repeating the path: how far the configuration drifts from q(0), cycle after cycle."""
from __future__ import annotations

import numpy as np

from ..core.band import StartError, joint_angles
from ..core.newton import NewtonError
from ..core.options import OptionError
from ..core.result import LoopError
from ..core.robots import revolute_joints
from ..core.setups import ReachError
from ..core.solve import DEFAULT_VARIANT, options_for, solve
from .optimal import OptimalError

OPEN_METHODS = ("pinv", "rmp")      # trackers: nothing closes their loop
CLOSED_METHODS = ("scheme1", "scheme2", "optimal")  # closed by construction
# records are kept in memory and every cycle solves at most once: a bound, not a hang
MAX_CYCLES = 10_000
# how a cycle fails: rik's own errors, and a numerical failure (a singular matrix; a NaN or an
# overflow where warnings are errors, as on the command line)
CYCLE_FAILURES = (LoopError, NewtonError, OptimalError, StartError, ReachError,
                  np.linalg.LinAlgError, RuntimeWarning)


def wrapped_gap_deg(q, q0, revolute=None) -> float:
    """‖q − q0‖ over the revolute joints in degrees, each difference wrapped to (−180°, 180°].

    ``revolute`` is a mask of the joints that turn (default: all of them); a prismatic
    joint's metres are not angles and are left to :func:`slide_gap_m`.
    """
    d = np.asarray(q, dtype=float) - np.asarray(q0, dtype=float)
    if revolute is not None:
        d = d[np.asarray(revolute, dtype=bool)]
    return float(np.rad2deg(np.linalg.norm(np.angle(np.exp(1j * d)))))


def slide_gap_m(q, q0, revolute=None) -> float:
    """‖q − q0‖ over the prismatic joints (those not in the mask ``revolute``), in metres;
    0 when every joint turns (``revolute`` None, as for :func:`wrapped_gap_deg`)."""
    if revolute is None:
        return 0.0
    d = np.asarray(q, dtype=float) - np.asarray(q0, dtype=float)
    return float(np.linalg.norm(d[~np.asarray(revolute, dtype=bool)]))


def repeat_path(robot, path, q0, method, cycles=10, variant=None, progress=None,
                posture_cost=None, **changes) -> list[dict]:
    """Run the path ``cycles`` times with ``method``; one record per cycle.

    Every cycle is solved again from where the previous one ended; the repetitive-motion
    tracker and pink's posture task (``posture_cost``; method 'pink' is pink's differential IK,
    see ``rik.beyond.pink_ik``) keep pulling towards the first q(0). A cycle that starts
    exactly where the previous one started (after a closed loop, unless it winds round the
    base and ends at q(0) + 2πk) would repeat the same computation, since every method is
    deterministic: it repeats the previous cycle's record instead, with its own cycle number.
    ``variant`` (by default 'described') is the preset the method runs with, as
    :func:`rik.core.solve.solve` takes it: a preset with no reading of the method is refused
    (pink has no variants).
    Records: method, cycle, gap_deg (to the first q(0), over the revolute joints, angles
    wrapped), length_deg, variant,
    max_error (the largest task distance at the nodes and the segment midpoints, eq. 12),
    seconds (the time that cycle's loop took to compute, the optimal loop's with its warm
    start; a repeated record carries the time of the cycle it repeats), and posture_cost and
    goals_missed (the goals x(s_i) it ended further from than its tolerance) for pink. For an
    arm from URDF, also how far its cycle goes beyond the joint limits, limit_violation_deg
    (and limit_violation_m when it has prismatic joints, with gap_m, their gap in metres) and
    joints_beyond_limits, the names of the joints it takes there: a loop round the base turns
    the winding joint once, so each cycle starts a turn further on, the same posture (the
    wrapped gap is 0); where that joint has limits, they show it (a continuous joint has none
    to exceed). length_deg counts a prismatic joint's metres as radians, as
    :attr:`rik.Loop.length_deg` does.

    A cycle that fails raises its error (one of :data:`CYCLE_FAILURES`: a LoopError,
    NewtonError, OptimalError, StartError or ReachError, or a numerical failure; after cycle 1
    its message begins "cycle k (from where cycle k-1 ended)"), and the error's ``records``
    holds the records of the cycles that finished before it.

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> [r["gap_deg"] for r in repeat_path(st.robot, st.path, st.q0, "scheme2", 2, levels=3)]
    [0.0, 0.0]
    >>> tracker = repeat_path(st.robot, st.path, st.q0, "pinv", 2, grid=50)
    >>> tracker[1]["gap_deg"] > tracker[0]["gap_deg"] > 1  # it drifts further each cycle
    True
    """
    if (isinstance(cycles, bool) or not isinstance(cycles, (int, float, np.integer, np.floating))
            or not (np.isfinite(cycles) and int(cycles) == cycles and 1 <= cycles <= MAX_CYCLES)):
        raise ValueError(f"cycles must be a whole number from 1 to {MAX_CYCLES}, got {cycles!r}")
    if posture_cost is not None and method != "pink":
        raise OptionError("posture_cost is an option of method 'pink' only")
    if method == "pink":
        from .pink_ik import PINK_OPTIONS, pink_cycle, pink_loop

        unread = sorted(set(changes) - PINK_OPTIONS)
        if unread:
            raise OptionError(f"method 'pink' does not read option{'s' * (len(unread) > 1)} "
                              f"{', '.join(unread)}; it reads {', '.join(sorted(PINK_OPTIONS))} "
                              "and posture_cost")
        if variant not in (None, DEFAULT_VARIANT):
            raise OptionError(f"method 'pink' has no variant {variant!r}: pink is pink")
    q0 = joint_angles(q0, robot)
    extra = {}
    if method == "rmp":  # it pulls every cycle towards the first q(0), unless told otherwise
        opts = options_for(method, variant, **changes)
        if opts.q_ref is None and opts.gain != 0:  # with gain 0 it reads no q_ref
            extra = {"q_ref": tuple(q0)}
    revolute = revolute_joints(robot)
    slides = not revolute.all()
    start, records = q0, []
    solved_from = None  # the start of the last cycle that was solved
    for k in range(1, int(cycles) + 1):
        if solved_from is not None and np.array_equal(start, solved_from):
            records.append({**records[-1], "cycle": k})
            if progress:
                progress(k, cycles)
            continue
        try:
            if method == "pink":  # the first cycle checks the path and q(0), as solve does
                follow = pink_loop if k == 1 else pink_cycle
                loop = follow(robot, path, start, posture_cost, q_ref=q0 if posture_cost else None,
                              **changes)
            else:
                loop = solve(robot, path, start, method, variant, **changes, **extra)
        except CYCLE_FAILURES as exc:
            exc.records = records  # the cycles that finished are not lost with this one
            if k == 1:
                raise
            # the cycle starts where the last one ended, not at the q(0) the caller gave; the
            # error keeps its type and attributes (a NodeError's s, a NewtonError's q)
            exc.args = (f"cycle {k} (from where cycle {k - 1} ended): {exc}",)
            raise
        rec = {"method": method, "cycle": k,
               "gap_deg": wrapped_gap_deg(loop.q[-1], q0, revolute),
               "length_deg": loop.length_deg, "variant": loop.variant or DEFAULT_VARIANT,
               "max_error": max(loop.max_node_error, loop.max_mid_error),
               "seconds": loop.seconds}
        if slides:
            rec["gap_m"] = slide_gap_m(loop.q[-1], q0, revolute)
        if hasattr(robot, "limit_violation"):
            over = robot.limit_violation(loop.q)
            rec["limit_violation_deg"] = over["deg"]
            if over["m"] is not None:
                rec["limit_violation_m"] = over["m"]
            rec["joints_beyond_limits"] = list(robot.joints_beyond_limits(loop.q))
        if method == "pink":
            rec["posture_cost"] = float(posture_cost or 0.0)
            rec["goals_missed"] = loop.info["goals_missed"]
        records.append(rec)
        solved_from, start = start, loop.q[-1]
        if progress:
            progress(k, cycles)
    return records
