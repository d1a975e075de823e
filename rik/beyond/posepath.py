"""Closed paths of poses for real arms: position and orientation, read from CSV.

A pose waypoint is a row ``x,y,z,qx,qy,qz,qw``: the tip position in the robot's base frame and
a unit quaternion, scalar last (as in ROS and scipy). :class:`PosePath` interpolates the
positions by a periodic cubic spline (as :class:`rik.core.paths.SplinePath` does) and the
orientations by a periodic cubic spline of rotation vectors in a chart centred at the waypoints'
mean orientation R̄: R(s) = R̄ exp([r(s)]×). The chart is smooth while every waypoint lies less
than 0.9π from R̄ (checked), so R(s) is a smooth closed curve on SO(3). A point x(s) has 12
numbers: (x, y, z) and R(s) row by row, the point format of :class:`rik.beyond.urdf.UrdfRobot`'s
pose task.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path as FilePath
from typing import ClassVar

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

from ..core.paths import (MAX_COORDINATE, ROUNDING, SAME_POINT_REL, PathError, numeric_rows,
                          path_from_csv_rows, path_size, read_csv_rows)

POSE_HEADER = ["x", "y", "z", "qx", "qy", "qz", "qw"]
UNIT_TOL = 1e-4      # a quaternion whose norm differs from 1 by more is refused (then normalised)
CHART_LIMIT = 0.9 * np.pi


@dataclass(frozen=True, eq=False)
class PosePath:
    """A closed path of poses through waypoints (positions (N, 3), unit quaternions (N, 4) xyzw).

    s is the cumulative length of the waypoint steps √(‖Δp‖² + (ρ Δθ)²) scaled to [0, 1]
    (ρ = ``length_scale``, metres per radian, as in the pose task's distance), so a step that
    only turns the tool still advances s. x(0) = x(1) = the first waypoint.
    """

    continuous: ClassVar[bool] = True  # interpolated waypoints: check_path looks for no gap
    positions: np.ndarray
    quaternions: np.ndarray
    name: str = "pose path"
    source: str = ""
    length_scale: float = 0.1
    knots: np.ndarray = field(init=False, repr=False)
    mean: np.ndarray = field(init=False, repr=False)
    _pos: CubicSpline = field(init=False, repr=False)
    _rot: CubicSpline = field(init=False, repr=False)

    def __post_init__(self):
        where = f"{self.source}: " if self.source else ""
        p = np.asarray(self.positions, dtype=float)
        rot = Rotation.from_quat(np.asarray(self.quaternions, dtype=float))
        mean = rot.mean()
        r = (mean.inv() * rot).as_rotvec()
        far = np.linalg.norm(r, axis=1)
        if far.max() >= CHART_LIMIT:
            i = int(np.argmax(far))
            raise PathError(f"{where}row {i + 1}: the orientation is {np.rad2deg(far[i]):.1f}° from "
                            f"the mean orientation; rik interpolates orientations within "
                            f"{np.rad2deg(CHART_LIMIT):.0f}° of it")
        rc = np.vstack([r, r[:1]])
        pc = np.vstack([p, p[:1]])
        turn = (rot[np.r_[1:len(p), 0]] * rot.inv()).magnitude()
        steps = np.sqrt((np.diff(pc, axis=0) ** 2).sum(1) + (self.length_scale * turn) ** 2)
        knots = np.concatenate([[0.0], np.cumsum(steps)]) / steps.sum()
        object.__setattr__(self, "positions", p)
        object.__setattr__(self, "knots", knots)
        object.__setattr__(self, "mean", mean.as_matrix())
        object.__setattr__(self, "_pos", CubicSpline(knots, pc, bc_type="periodic"))
        object.__setattr__(self, "_rot", CubicSpline(knots, rc, bc_type="periodic"))

    dim = 12

    def rotation(self, s) -> np.ndarray:
        """R(s) (..., 3, 3) = R̄ exp([r(s)]×)."""
        s = np.mod(np.asarray(s, dtype=float), 1.0)
        r = self._rot(s)
        R = Rotation.from_rotvec(r.reshape(-1, 3)).as_matrix().reshape(r.shape[:-1] + (3, 3))
        return self.mean @ R

    def position(self, s) -> np.ndarray:
        return self._pos(np.mod(np.asarray(s, dtype=float), 1.0))

    def __call__(self, s):
        p = self.position(s)
        R = self.rotation(s)
        return np.concatenate([p, R.reshape(R.shape[:-2] + (9,))], axis=-1)


def pose_path_from_rows(rows, *, name="pose path", close=False, tol=None, source="",
                        length_scale=0.1) -> PosePath:
    """A closed :class:`PosePath` from waypoint rows (x, y, z, qx, qy, qz, qw), checked row by row.

    Refused, with the row named: a NaN or infinite number, a zero quaternion or one whose norm
    differs from 1 by more than 1e-4. The first and last rows must be the same pose (within
    ``tol`` in position and in angle, radians) unless ``close=True``; ``tol=None`` is, as for
    a position path (:func:`rik.core.paths.path_from_points`), ``SAME_POINT_REL`` times the
    size of the waypoints' positions in position (at least a few roundings of their
    coordinates), and ``SAME_POINT_REL`` radians in angle.
    """
    where = f"{source}: " if source else ""
    data = np.asarray(rows, dtype=float)
    if data.ndim != 2 or data.shape[1] != 7:
        raise PathError(f"{where}pose waypoints need 7 columns (x,y,z,qx,qy,qz,qw), got shape "
                        f"{data.shape}")
    for i, row in enumerate(data, start=1):
        bad = np.flatnonzero(~np.isfinite(row))
        if bad.size:
            raise PathError(f"{where}row {i}: {POSE_HEADER[bad[0]]} is {row[bad[0]]} (NaN or infinite)")
        huge = np.flatnonzero(np.abs(row[:3]) > MAX_COORDINATE)
        if huge.size:  # as for a position path: squares of such numbers overflow
            raise PathError(f"{where}row {i}: {POSE_HEADER[huge[0]]} is {row[huge[0]]:g}, beyond "
                            f"the {MAX_COORDINATE:g} that rik accepts for a coordinate")
        norm = float(np.linalg.norm(row[3:]))
        if norm == 0.0:
            raise PathError(f"{where}row {i}: the quaternion is zero")
        if abs(norm - 1.0) > UNIT_TOL:
            raise PathError(f"{where}row {i}: the quaternion has norm {norm:.6g}; give a unit "
                            f"quaternion (qx,qy,qz,qw, scalar last)")
    p, quat = data[:, :3], data[:, 3:] / np.linalg.norm(data[:, 3:], axis=1, keepdims=True)
    rot = Rotation.from_quat(quat)
    # relative to the path's size, but not below the rounding of its coordinates (a pose path
    # may keep its point still while the tool turns)
    tol_p = (max(SAME_POINT_REL * path_size(p), ROUNDING * float(np.abs(p).max()))
             if tol is None else tol)
    tol_r = SAME_POINT_REL if tol is None else tol
    gap_p = float(np.linalg.norm(p[-1] - p[0]))
    gap_r = float((rot[-1] * rot[0].inv()).magnitude())
    if gap_p <= tol_p and gap_r <= tol_r:
        p, quat = p[:-1], quat[:-1]
    elif not close:
        raise PathError(f"{where}the path is open: the last row is {gap_p:.4g} m and "
                        f"{np.rad2deg(gap_r):.4g}° from the first (tolerance {tol_p:g} m and "
                        f"{np.rad2deg(tol_r):.3g}°); close it "
                        f"or pass close=True (--close)")
    if len(p) < 3:
        raise PathError(f"{where}a closed path needs at least 3 distinct waypoints, got {len(p)}")
    nxt = np.r_[1:len(p), 0]
    same = (np.linalg.norm(p[nxt] - p, axis=1) <= tol_p) & (
        (Rotation.from_quat(quat[nxt]) * Rotation.from_quat(quat).inv()).magnitude() <= tol_r)
    if same.any():
        r = int(np.argmax(same))
        raise PathError(f"{where}rows {r + 1} and {r + 2} repeat the same pose")
    return PosePath(p, quat, name=name, source=source, length_scale=length_scale)


def read_arm_path_csv(filename, task="position", *, close=False, tol=None, length_scale=0.1):
    """A closed path for a real arm from CSV: header ``x,y,z`` or ``x,y,z,qx,qy,qz,qw``.

    A position task reads x, y, z (a pose file's quaternions are ignored); a planar task x, y;
    a pose task needs the quaternion columns. Errors name the file and the data row. The file
    is read once, so a pipe (/dev/stdin) will do. ``tol``, how close the last row must come
    to the first, and two rows to count as one, is by default relative to the path's size, as
    for :func:`rik.core.paths.read_path_csv` (a pose: :func:`pose_path_from_rows`).
    """
    return read_arm_path(filename, task, close=close, tol=tol, length_scale=length_scale)[0]


def read_arm_path(filename, task="position", *, close=False, tol=None, length_scale=0.1):
    """:func:`read_arm_path_csv` and the file's header (lower case): (path, header)."""
    name = str(filename)
    rows = _read(filename)  # once: a pipe such as /dev/stdin cannot be read a second time
    header = [h.strip().lower() for h in rows[0]]
    if task == "pose":
        if header != POSE_HEADER:
            raise PathError(f"{name}: a pose task needs the header {','.join(POSE_HEADER)!r}, got "
                            f"{','.join(header)!r}")
        path = pose_path_from_rows(numeric_rows(name, rows, len(POSE_HEADER)),
                                   name=FilePath(name).stem, close=close, tol=tol, source=name,
                                   length_scale=length_scale)
        return path, header
    dim = 2 if task == "planar" else 3
    if header == POSE_HEADER:
        from ..core.paths import path_from_points

        data = np.array(numeric_rows(name, rows, 7))
        bad = np.argwhere(~np.isfinite(data[:, :dim]))
        if len(bad):
            raise PathError(f"{name}: row {bad[0][0] + 1}: {'xyz'[bad[0][1]]} is NaN or infinite")
        return path_from_points(data[:, :dim], name=FilePath(name).stem, close=close, tol=tol,
                                source=name), header
    return path_from_csv_rows(name, rows, dim=dim, close=close, tol=tol), header


def _read(name):
    return read_csv_rows(name)  # bounded, BOM-tolerant, CSV errors named (rik.core.paths)
