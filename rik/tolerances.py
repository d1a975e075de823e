"""The claims of this reproduction: how close our numbers must be to the paper's.

The one source of tolerances: the unit tests, the book and its tests all read them here.
Each says why it is what it is.
"""

TOLERANCES = {
    # q(0) is printed to 0.01° and the tables to 0.01°: the tracker agrees to a few hundredths
    "pinv_length_deg": 0.1,
    # the final configurations are printed to 0.01°; rounding of q(0) moves them by ~0.02°
    "final_q_deg": 0.05,
    # the 1-D search of eqs. (16)-(17) is unspecified: its settings, the rounding of q(0) and
    # the PUMA's tolerance move Scheme 2 (the book's report and open points 11-12 measure how
    # far); wide enough to hold them together, not derived from them
    "scheme_length_rel": 0.005,
    # snapping the printed q(0) onto x(0) (by up to 0.01°) moves the tracker's length by
    # hundredths of a degree: the claim the reproduction report makes
    "snap_length_deg": 0.05,
    # 0.01° of rounding in q(0) moves the tool by up to ~3e-4 on these arms
    "q0_miss": 5e-4,
    # --- what a loop on a user's path must satisfy (tests/test_robust.py, issue 9) ---
    # Sanity bounds at the property test's resolution (2**5 intervals, 64 tracker steps) on
    # smooth paths that do not wind round the base. Measured on 240 loops: d/reach at most
    # 0.9 % inside or near the reach, 2.3 % on flat ellipses passing over the base; joint steps
    # at most 22° and 55° (the PUMA near its base axis). A loop that unwinds a joint inside one
    # segment jumps 140-360° and leaves the path by up to twice the reach.
    # d of eq. (12) as a share of the arm's reach
    "loop_mid_error_rel": 0.05,
    # the largest joint change between neighbouring nodes, degrees
    "loop_joint_step_deg": 90.0,
    # SQP iterations of the optimal loop from the paper's Scheme 2 loops (257 points): 3 on the
    # pendulum, 4 on the PUMA since its line search corrects rejected full steps; the PUMA's
    # Path 2 took 12 when the merit function cut them short
    "sqp_iterations_from_scheme2": 5,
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
