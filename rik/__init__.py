"""rik — repeatable inverse kinematics by the elastic band method (Duleba & Opałka, 2013).

>>> import rik
>>> st = rik.paper_setup("pendulum", 1)
>>> loop = rik.solve(st.robot, st.path, st.q0, method="scheme2")
>>> loop.closed, loop.n_points
(True, 257)
"""
from .core.newton import NewtonError, NewtonOptions, NewtonResult, newton, pseudo_inverse
from .core.options import BandOptions, PRESETS, VARIANTS, preset
from .core.paths import Circle, Lissajous, PathError, SplinePath, make_path, path_from_points, read_path_csv
from .core.quality import AnchorDistance, NeighbourCoupling
from .core.result import Loop, make_loop, trajectory_length
from .core.robots import PlanarPendulum, Puma, Robot, make_robot
from .core.scheme1 import scheme1
from .core.scheme2 import scheme2
from .core.setups import Setup, paper_setup, paper_setups
from .core.solve import METHODS, solve
from .core.tracker import pinv_tracker
from .core.band import NodeError, StartError
from .core.rmp import rmp_tracker
from .beyond.drift import repeat_path
from .beyond.obstacles import Disc
from .beyond.optimal import OptimalError, optimal_loop

__version__ = "0.1.0"
