"""The arms shipped in rik/data as URDF files: the Panda and the paper's two robots."""
from __future__ import annotations

import numpy as np

from ...core.robots import PlanarPendulum, Puma
from .reading import data_file
from .robot import UrdfRobot

PANDA_READY = (0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4)


def panda(task="position", length_scale=0.1) -> UrdfRobot:
    """The Franka Emika Panda shipped in rik/data/panda.urdf, tip at the hand's TCP, starting
    from its usual 'ready' posture."""
    return UrdfRobot.from_urdf(data_file("panda.urdf"), "panda_hand_tcp", task,
                               length_scale=length_scale, neutral=PANDA_READY, name="panda")


def paper_urdf(robot: str) -> UrdfRobot:
    """The paper's pendulum (planar task, tip) or PUMA (position task, tool point) from their
    URDF files in rik/data."""
    if robot == "pendulum":
        return UrdfRobot.from_urdf(data_file("pendulum.urdf"), "tip", "planar", name="pendulum-urdf",
                                   neutral=PlanarPendulum().neutral)
    if robot == "puma":
        return UrdfRobot.from_urdf(data_file("puma.urdf"), "tool", "position", name="puma-urdf",
                                   neutral=Puma().neutral)
    raise ValueError(f"no URDF file for {robot!r}; the paper's robots are pendulum and puma")
