"""The claims of this reproduction: how close our numbers must be to the paper's.

The one source of tolerances: the unit tests, the book and its tests all read them here.
Each says why it is what it is.
"""

TOLERANCES = {
    # q(0) is printed to 0.01° and the tables to 0.01°: the tracker agrees to a few hundredths
    "pinv_length_deg": 0.1,
    # the final configurations are printed to 0.01°; rounding of q(0) moves them by ~0.02°
    "final_q_deg": 0.05,
    # the 1-D search of eqs. (16)-(17) is unspecified: reasonable settings move Scheme 2 by ~0.3 %
    "scheme_length_rel": 0.005,
    # 0.01° of rounding in q(0) moves the tool by up to ~3e-4 on these arms (NOTES §4)
    "q0_miss": 5e-4,
}

# What a loop must satisfy between its nodes to count as a result (rik.core.result.check_loop).
LOOP_BOUNDS = {
    # a step of more than half a turn in one joint between neighbouring nodes goes the long way
    # round: the posture is the same the short way, so the loop has unwound a turn in one segment
    "joint_step_deg": 180.0,
    # eq. (12) per segment against the path's length over the segment: a segment whose midpoint
    # lies further off the path than the tool travels along it has left the path (an unwinding
    # segment is ~50 times over); measured on the paper's set-ups from 3 to 257 points: < 0.5
    "mid_to_arc": 1.0,
    # ... plus this share of the whole path's length, so that tiny segments are not refused
    # for a midpoint error of the order of the Newton tolerance
    "mid_floor": 1e-3,
}
