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
    # 0.01° of rounding in q(0) moves the tool by up to ~3e-4 on these arms
    "q0_miss": 5e-4,
}
