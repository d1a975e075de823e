"""What a URDF arm's loop adds to a Loop: its limits and its errors in position and angle."""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .robot import UrdfRobot

def arm_report(robot: UrdfRobot, path, loop) -> dict:
    """What a real arm's result adds to a Loop: task, tip, the largest joint-limit violation
    (degrees; metres for prismatic joints), the joints that go beyond their limits and the
    largest position and angle errors over the nodes and the segment midpoints (the points of
    eq. 12)."""
    s_mid = 0.5 * (loop.s[:-1] + loop.s[1:])
    q_mid = 0.5 * (loop.q[:-1] + loop.q[1:])
    pos, ang = robot.position_angle_errors(np.vstack([loop.target, path(s_mid)]),
                                           robot.fk(np.vstack([loop.q, q_mid])))
    limits = robot.limit_violation(loop.q)
    report = {"task": robot.task, "tip": robot.tip, "limit_violation_deg": limits["deg"],
              "limit_violation_m": limits["m"],
              "joints_beyond_limits": list(robot.joints_beyond_limits(loop.q)),
              "max_position_error": float(pos.max())}
    if robot.task == "pose":
        report["max_angle_error_deg"] = float(np.rad2deg(ang.max()))
        report["length_scale"] = robot.length_scale
    return report
