"""Rotations of a URDF arm: the log map on SO(3) and a frame whose z is a given axis."""
from __future__ import annotations

import numpy as np


def so3_log(R) -> np.ndarray:
    """The rotation vector of R (..., 3, 3): the log map on SO(3), angle in [0, π].

    θ = atan2(‖v‖, (tr R − 1)/2) with v the axial vector of (R − Rᵀ)/2 = sin θ · axis, and the
    rotation vector θ v/‖v‖ (v itself as θ → 0). Within 0.1 rad of θ = π, where v vanishes,
    scipy's quaternion route takes over.
    """
    R = np.asarray(R, dtype=float)
    v = 0.5 * np.stack([R[..., 2, 1] - R[..., 1, 2], R[..., 0, 2] - R[..., 2, 0],
                        R[..., 1, 0] - R[..., 0, 1]], axis=-1)
    c = 0.5 * (R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2] - 1.0)
    sn = np.sqrt((v * v).sum(-1))
    theta = np.arctan2(sn, c)
    scale = np.where(sn > 1e-300, theta / np.where(sn > 1e-300, sn, 1.0), 1.0)
    out = scale[..., None] * v
    near_pi = theta > np.pi - 0.1
    if np.any(near_pi):
        from scipy.spatial.transform import Rotation

        out[near_pi] = Rotation.from_matrix(R[near_pi]).as_rotvec()
    return out


def _rotation_onto_z(a) -> np.ndarray:
    """A rotation C with C·z = a (a unit vector)."""
    a = np.asarray(a, dtype=float) / np.linalg.norm(a)
    z = np.array([0.0, 0.0, 1.0])
    if a @ z > 1 - 1e-15:
        return np.eye(3)
    if a @ z < -1 + 1e-15:
        return np.diag([1.0, -1.0, -1.0])
    v = np.cross(z, a)
    from scipy.spatial.transform import Rotation

    return Rotation.from_rotvec(v / np.linalg.norm(v) * np.arccos(np.clip(a @ z, -1, 1))).as_matrix()
