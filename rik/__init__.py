"""rik — repeatable inverse kinematics by the elastic band method (Duleba & Opałka, 2013).

>>> import rik
>>> st = rik.paper_setup("pendulum", 1)
>>> loop = rik.solve(st.robot, st.path, st.q0, method="scheme2")
>>> loop.closed, loop.n_points
(True, 257)
"""
from .newton import NewtonError, NewtonOptions, NewtonResult, newton, pseudo_inverse
from .options import BandOptions, PRESETS, VARIANTS, preset
from .paths import Circle, Lissajous, PathError, SplinePath, make_path, path_from_points, read_path_csv
from .quality import AnchorDistance, NeighbourCoupling
from .result import Loop, make_loop, trajectory_length
from .robots import PlanarPendulum, Puma, Robot, make_robot
from .scheme1 import scheme1
from .scheme2 import scheme2
from .setups import Setup, paper_setup, paper_setups
from .solve import METHODS, solve
from .tracker import pinv_tracker
from .band import NodeError, StartError
from .drift import repeat_path
from .obstacles import Disc
from .optimal import OptimalError, optimal_loop
from .rmp import rmp_tracker

__version__ = "0.1.0"
