"""The one result type every method returns: :class:`Loop`."""
from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np

from .robots import task_distance


def trajectory_length(q) -> float:
    """Σ_k ‖q(s_{k+1}) − q(s_k)‖ in degrees, the length that Tables 1-2 report."""
    return float(np.rad2deg(np.linalg.norm(np.diff(q, axis=0), axis=1).sum()))


def segment_midpoint_errors(robot, path, s_a, s_b, q_a, q_b) -> np.ndarray:
    """‖k((q_a + q_b)/2) − x((s_a + s_b)/2)‖ for segments from (s_a, q_a) to (s_b, q_b): eq. (12)."""
    return task_distance(robot, path(0.5 * (s_a + s_b)), robot.fk(0.5 * (q_a + q_b)))


def midpoint_distance(robot, path, s, q) -> np.ndarray:
    """The terms of d in eq. (12) for consecutive nodes; their maximum is d."""
    return segment_midpoint_errors(robot, path, s[:-1], s[1:], q[:-1], q[1:])


@dataclass
class Loop:
    """A joint trajectory q(s) through node configurations (linearly interpolated between them).

    Like scipy's OptimizeResult, all fields are attributes. Angles are radians in ``q``; the
    ``*_deg`` fields and the exports are degrees.

    method, variant   which algorithm made it ('pinv', 'scheme1', 'scheme2', ...) and preset
    robot, path       names of the robot and the path
    s (N,), q (N, n)  node parameters and node configurations, s increasing from 0 to 1
    x (N, m)          k(q) at the nodes;  target (N, m): x(s) at the nodes
    phase (N,)        the phase (Scheme 1) or level (Scheme 2) that added each node; 0 = q(0)
    length_deg        Σ‖q_{k+1} − q_k‖, degrees
    closure_deg       ‖q(1) − q(0)‖, degrees (0 for a closed loop)
    max_node_error    max_i ‖k(q_i) − x(s_i)‖
    max_mid_error     d of eq. (12): the largest midpoint distance between consecutive nodes
    n_points          N
    seconds           wall time of the solve
    iterations        Newton iterations summed over all nodes
    fk_evals          forward-kinematics evaluations (1-D search candidates included)
    options           the settings that made the loop
    info              method-specific diagnostics (e.g. the optimal loop's KKT residual)
    """

    method: str
    robot: str
    path: str
    s: np.ndarray
    q: np.ndarray
    x: np.ndarray
    target: np.ndarray
    phase: np.ndarray
    length_deg: float
    closure_deg: float
    max_node_error: float
    max_mid_error: float
    seconds: float
    iterations: int
    fk_evals: int
    variant: str | None = None
    options: dict = field(default_factory=dict)
    info: dict = field(default_factory=dict)

    @property
    def n_points(self) -> int:
        return len(self.s)

    @property
    def closed(self) -> bool:
        return bool(np.array_equal(self.q[0], self.q[-1]))

    @property
    def q_deg(self) -> np.ndarray:
        return np.rad2deg(self.q)

    @property
    def energy(self) -> float:
        """Σ_k ‖q_{k+1} − q_k‖² / (s_{k+1} − s_k), rad²: the integral of eq. (5) for this loop."""
        return float(((np.diff(self.q, axis=0) ** 2).sum(1) / np.diff(self.s)).sum())

    def at(self, s) -> np.ndarray:
        """q(s) of the loop, radians: linear interpolation between the node configurations."""
        s = np.asarray(s, dtype=float)
        return np.stack([np.interp(s, self.s, self.q[:, j]) for j in range(self.q.shape[1])], -1)

    def summary(self) -> dict:
        """The scalar results (no arrays), JSON-ready."""
        return {
            "robot": self.robot, "path": self.path, "method": self.method,
            "variant": self.variant, "n_points": self.n_points,
            "length_deg": self.length_deg, "closure_deg": self.closure_deg,
            "q0_deg": self.q_deg[0].tolist(), "q_end_deg": self.q_deg[-1].tolist(),
            "max_node_error": self.max_node_error, "max_mid_error": self.max_mid_error,
            "seconds": self.seconds, "iterations": self.iterations, "fk_evals": self.fk_evals,
        }

    def to_dict(self) -> dict:
        """Summary plus the trajectory (s, q in degrees), JSON-ready."""
        return {**self.summary(), "energy": self.energy, "info": self.info,
                "options": self.options, "s": self.s.tolist(), "q_deg": self.q_deg.tolist()}

    def to_json(self, **kw) -> str:
        return json.dumps(self.to_dict(), **kw)

    def to_frame(self):
        """A pandas DataFrame: s, joint angles q1..qn (degrees), k(q) coordinates, phase."""
        import pandas as pd

        n, m = self.q.shape[1], self.x.shape[1]
        cols = {"s": self.s}
        cols.update({f"q{j + 1}_deg": self.q_deg[:, j] for j in range(n)})
        # x, y, z; beyond three numbers (a pose point: xyz and R row by row) x4, x5, ...
        cols.update({("xyz"[j] if j < 3 else f"x{j + 1}"): self.x[:, j] for j in range(m)})
        cols["phase"] = self.phase
        return pd.DataFrame(cols)

    def to_csv(self, filename) -> None:
        """Write :meth:`to_frame` as CSV through a temporary file and a rename (never half-written)."""
        write_atomic(filename, self.to_frame().to_csv(index=False))


def write_atomic(filename, text: str) -> None:
    """Write text to filename via a temporary file in the same folder and os.replace."""
    folder = os.path.dirname(os.path.abspath(filename))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=".rik-", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="") as fh:
            fh.write(text)
        os.replace(tmp, filename)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def make_loop(robot, path, s, q, *, method, phase=None, seconds=0.0, iterations=0, fk_evals=0,
              variant=None, options=None) -> Loop:
    """Assemble a :class:`Loop` and compute its measures from the nodes."""
    s, q = np.asarray(s, dtype=float), np.asarray(q, dtype=float)
    x = robot.fk(q)
    target = path(s)
    return Loop(
        method=method, robot=robot.name, path=getattr(path, "name", "path"), s=s, q=q, x=x,
        target=target, phase=np.zeros(len(s), int) if phase is None else np.asarray(phase),
        length_deg=trajectory_length(q),
        closure_deg=float(np.rad2deg(np.linalg.norm(q[-1] - q[0]))),
        max_node_error=float(task_distance(robot, target, x).max()),
        max_mid_error=float(midpoint_distance(robot, path, s, q).max()),
        seconds=float(seconds), iterations=int(iterations), fk_evals=int(fk_evals),
        variant=variant, options=dict(options or {}),
    )
