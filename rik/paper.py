"""Every number the paper prints, labelled as the paper's (Duleba & Opałka, JAMRIS 2013).

Nothing in this module is computed: it is the paper's text turned into data, so that the
book and the tests can set our results beside the printed ones. Angles are degrees, as printed.
"""
from __future__ import annotations

from dataclasses import dataclass

# Section 3: the settings of every run
NEWTON_TOL = 0.001          # admissible error to reach a goal point
NEWTON_STEP_DEG = 0.5       # Δ, the largest change of configuration in one iteration
PINV_DS = 0.005             # Δs between consecutive goals of the pseudo-inverse tracker
PENDULUM_LINKS = (1.0, 1.0, 1.0)
PUMA_PARAMETERS = dict(a2=0.432, d2=0.0745, d4=0.432, d6=0.056)   # metres, eq. (19)
PATH_CENTER = (1.0, 1.0, 0.0)   # printed for both robots (the PUMA runs use 0.1 of it)
PATH_RADIUS = 0.9
COMPUTER = "2×3.3 GHz"   # what Tables 1-2 were timed on, in Mathematica (Section 3)

# the precision of the printed angles: q(0) of Section 3, the final configurations and the
# lengths of Tables 1-2 have two decimals
PRINTED_DEG = 0.01

# Section 3: initial configurations q(0), as printed (rounded to PRINTED_DEG)
Q0_DEG = {
    ("pendulum", 1): (-18.96, 37.93, 70.54),
    ("pendulum", 2): (-26.05, 58.80, 104.92),
    ("puma", 1): (-0.84, 62.40, -67.05, 46.58, 44.06, 45.0),
    ("puma", 2): (-11.25, 57.87, -78.52, 41.93, 34.17, 45.0),
}

# Section 3: final configurations q(1) of the pseudo-inverse tracker
PINV_FINAL_DEG = {
    ("pendulum", 1): (-6.03, 12.30, 88.81),
    ("pendulum", 2): (-24.32, 56.56, 106.96),
    ("puma", 1): (9.29, 66.17, -64.37, -24.97, 15.93, 45.0),
    ("puma", 2): (-6.67, 61.80, -77.17, 43.16, 21.58, 45.0),
}


@dataclass(frozen=True)
class TableRow:
    """One row of Table 1 or 2: loop length [°], number of points, time [s] (Mathematica)."""

    length_deg: float
    n_points: int
    seconds: float


# Table 1 (3-DOF pendulum) and Table 2 (PUMA)
TABLES = {
    ("pendulum", 1): {"pinv": TableRow(253.05, 201, 0.10), "scheme1": TableRow(241.41, 201, 2.10),
                      "scheme2": TableRow(241.08, 257, 0.50)},
    ("pendulum", 2): {"pinv": TableRow(253.78, 201, 0.11), "scheme1": TableRow(254.48, 201, 2.30),
                      "scheme2": TableRow(254.04, 257, 0.59)},
    ("puma", 1): {"pinv": TableRow(347.59, 201, 0.39), "scheme1": TableRow(384.79, 201, 9.06),
                  "scheme2": TableRow(344.26, 257, 1.62)},
    ("puma", 2): {"pinv": TableRow(236.62, 201, 0.37), "scheme1": TableRow(249.12, 201, 7.14),
                  "scheme2": TableRow(237.84, 257, 1.47)},
}
SETUP_KEYS = tuple(Q0_DEG)
