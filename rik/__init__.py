"""rik — repeatable inverse kinematics by the elastic band method (Duleba & Opałka, 2013).

The paper's algorithms live in :mod:`rik.core`, the extensions beyond it in :mod:`rik.beyond`,
the book's tables and figures in :mod:`rik.report` (not imported here).

>>> import rik
>>> st = rik.paper_setup("pendulum", 1)
>>> loop = rik.solve(st.robot, st.path, st.q0, method="scheme2")
>>> loop.closed, loop.n_points
(True, 257)
"""
from .core.band import NodeError, StartError
from .core.newton import NewtonError, NewtonResult, newton, newton_step, pseudo_inverse
from .core.options import (PRESETS, VARIANTS, NewtonOptions, OptionError, RmpOptions,
                           Scheme1Options, Scheme2Options, TrackerOptions, preset)
from .core.paths import (Circle, Lissajous, PathError, SplinePath, make_path, path_from_points,
                         read_path_csv)
from .core.quality import AnchorDistance, NeighbourCoupling
from .core.result import Loop, LoopError, energy, make_loop, trajectory_length
from .core.rmp import rmp_tracker
from .core.robots import PlanarPendulum, Puma, Robot, check_robot, make_robot
from .core.scheme1 import scheme1
from .core.scheme2 import scheme2
from .core.setups import ReachError, Setup, paper_setup, paper_setups, user_setup
from .core.solve import METHODS, options_for, register, solve
from .core.tracker import pinv_tracker
from .core.winding import path_winding
from .beyond.drift import repeat_path  # noqa: E402  (extensions register their methods)
from .beyond.obstacles import Disc, ObstacleTerm
from .beyond.optimal import OptimalError, OptimalOptions, optimal_loop
from .beyond.urdf import UrdfError, UrdfRobot  # Pinocchio only when a URDF file is read

__version__ = "0.4.0"
