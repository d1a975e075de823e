"""Robots from URDF files: any serial chain, through Pinocchio (the optional extra ``rik[urdf]``).

:meth:`UrdfRobot.from_urdf` reads a URDF file with Pinocchio, keeps the joints on the chain
from the root to a tip frame as the configuration and locks every other joint (fingers, other
branches) at its neutral value (``pinocchio.buildReducedModel``). The kinematics are then
evaluated by rik's own batched numpy code — a product of per-joint homogeneous transforms
taken from the model's joint placements and axes — because Pinocchio works one configuration at
a time; the tests check both against Pinocchio's ``framePlacement`` and ``computeFrameJacobian``.

Task kinds (``task=``):

``position``  m = 3, the tip point; a point is (x, y, z).
``planar``    m = 2, the tip's (x, y) (the paper's pendulum).
``pose``      m = 6, position and orientation. A point has ``point_dim`` = 12 numbers:
              (x, y, z) and the rotation matrix R flattened row by row. The task error is
              [p_goal − p, ρ·log(R_goal Rᵀ)] (log: the rotation vector, the log map on SO(3)),
              so the task distance of eqs. (12)-(13) and the Newton tolerance are
              √(‖Δp‖² + (ρ‖Δθ‖)²): an angle error Δθ counts as the displacement ρΔθ of a point at
              the length scale ρ from the rotation axis (``length_scale``, default 0.1 m).

The package: :mod:`.robot` (the robot and its kinematics), :mod:`.reading` (the file, checked
before Pinocchio reads it), :mod:`.rotations`, :mod:`.arms` (the arms shipped in rik/data),
:mod:`.start` (a start on x(0) within the limits), :mod:`.reach` and :mod:`.report`.
"""
from .arms import PANDA_READY, panda, paper_urdf
from .errors import UrdfError
from .reach import check_arm_reach
from .reading import data_file, urdfdom_error
from .report import arm_report
from .robot import LIMIT_SLACK, PLANE_TOL, POINT_DIMS, TASKS, UrdfRobot, limit_excess
from .rotations import so3_log
from .start import arm_start

__all__ = ["LIMIT_SLACK", "PANDA_READY", "PLANE_TOL", "POINT_DIMS", "TASKS", "UrdfError",
           "UrdfRobot", "arm_report", "arm_start", "check_arm_reach", "data_file", "limit_excess",
           "panda", "paper_urdf", "so3_log", "urdfdom_error"]
