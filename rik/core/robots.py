"""Robot models: forward kinematics, analytic Jacobians and link points.

A *robot* in rik is any object with this small interface (see :class:`Robot`):

``name``           a short identifier,
``n_joints``       n, the dimension of the configuration space,
``task_dim``       m, the dimension of the task space (m < n for a redundant arm),
``fk(q)``          forward kinematics k(q), eq. (1): q of shape (..., n) -> x of shape (..., m),
``jacobian(q)``    J(q) = dk/dq: q of shape (..., n) -> J of shape (..., m, n),
``link_points(q)`` the points of the links for drawing: (..., p, 3); needed only by the
                   figures and :class:`rik.beyond.obstacles.ObstacleTerm`.

Optional: ``weighted_hessian(q, w)``, Σ_j w_j ∇²k_j(q) of shape (..., n, n) for weights w of
shape (..., m): the derivative of J(q)ᵀw, the second derivatives the optimal loop's SQP needs
(the Hessian of its Lagrangian). It must be the derivative of the robot's own ``jacobian``;
a robot without it gets it from finite differences of its Jacobian, and so does a subclass
that redefines ``jacobian`` below the class that defines ``weighted_hessian``.

Angles are in radians everywhere inside rik; degrees appear only at the edges (CLI, tables).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np

from .. import paper


@runtime_checkable
class Robot(Protocol):
    """The interface every robot model offers (a structural type: no subclassing needed):
    ``fk(q)`` is the kinematics k(q) of eq. (1), batched over leading axes, ``jacobian(q)``
    its Jacobian J(q) = ∂k/∂q, ``link_points(q)`` the joints' positions for drawing.
    """

    name: str
    n_joints: int
    task_dim: int

    def fk(self, q: np.ndarray) -> np.ndarray: ...

    def jacobian(self, q: np.ndarray) -> np.ndarray: ...

    def link_points(self, q: np.ndarray) -> np.ndarray: ...


# entry (k, l) of the pendulum's Hessians is indexed by the later joint, max(k, l)
_LATER = np.maximum.outer(np.arange(3), np.arange(3))
# the PUMA's Hessians are filled from the upper triangle of their rows and columns q1..q5
_PUMA_ROWS, _PUMA_COLS = np.triu_indices(5)


def _as_config(q, n: int) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (n,):
        raise ValueError(f"a configuration needs {n} joint angles, got shape {q.shape}")
    return q


def _as_weights(w, m: int, q) -> tuple[np.ndarray, tuple]:
    """w as floats, checked to have the task's m components, and the batch shape of (q, w)."""
    w = np.asarray(w, dtype=float)
    if w.shape[-1:] != (m,):
        raise ValueError(f"the weights of a Hessian need {m} task components, got shape {w.shape}")
    try:
        batch = np.broadcast_shapes(q.shape[:-1], w.shape[:-1])
    except ValueError:
        raise ValueError(f"configurations of shape {q.shape} and weights of shape {w.shape} "
                         "do not broadcast") from None
    return w, batch


@dataclass(frozen=True)
class PlanarPendulum:
    """The 3-DOF planar pendulum of the paper, eq. (18).

    x = a1 c1 + a2 c12 + a3 c123,  y = a1 s1 + a2 s12 + a3 s123.

    >>> import numpy as np
    >>> PlanarPendulum().fk(np.zeros(3))
    array([3., 0.])
    """

    a: tuple[float, float, float] = paper.PENDULUM_LINKS
    name: ClassVar[str] = "pendulum"
    n_joints: ClassVar[int] = 3
    task_dim: ClassVar[int] = 2
    neutral: ClassVar[tuple] = (0.0, np.pi / 3, np.pi / 3)  # comfortable, non-singular
    winding_axis: ClassVar[tuple] = ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0))  # joint 1, at the base

    def __post_init__(self):
        if len(self.a) != 3 or not all(np.isfinite(self.a)) or min(self.a) <= 0:
            raise ValueError(f"the pendulum needs three positive link lengths, got {self.a}")

    @property
    def reach(self) -> float:
        """Largest distance from the base the end-effector can reach."""
        return float(sum(self.a))

    @property
    def inner_reach(self) -> float:
        """Smallest distance from the base the end-effector can reach: a link longer than the
        other two together cannot fold back to the base (0 for the paper's equal links)."""
        return float(max(0.0, 2 * max(self.a) - sum(self.a)))

    def _angles(self, q):
        q = _as_config(q, 3)
        return np.cumsum(q, axis=-1)  # q1, q1+q2, q1+q2+q3

    def fk(self, q):
        """Forward kinematics, eq. (18)."""
        phi = self._angles(q)
        a = np.asarray(self.a)
        x = np.empty(phi.shape[:-1] + (2,))
        x[..., 0] = (a * np.cos(phi)).sum(-1)
        x[..., 1] = (a * np.sin(phi)).sum(-1)
        return x

    def jacobian(self, q):
        """Analytic Jacobian of eq. (18): column j sums the links from j onwards."""
        phi = self._angles(q)
        a = np.asarray(self.a)
        J = np.empty(phi.shape[:-1] + (2, 3))
        # reverse cumulative sums: dx/dq_j = -sum_{k>=j} a_k sin(phi_k), dy/dq_j likewise with cos
        J[..., 0, :] = -np.cumsum((a * np.sin(phi))[..., ::-1], -1)[..., ::-1]
        J[..., 1, :] = np.cumsum((a * np.cos(phi))[..., ::-1], -1)[..., ::-1]
        return J

    def weighted_hessian(self, q, w):
        """Σ_j w_j ∇²k_j(q), the Hessian of w·k(q) with k of eq. (18): q (..., 3) and w (..., 2),
        broadcast against each other, -> (..., 3, 3).

        ∂²(a_i cos φ_i)/∂q_k∂q_l = −a_i cos φ_i for k, l ≤ i (and sin likewise), so entry
        (k, l) sums the links from max(k, l) onwards.

        >>> import numpy as np
        >>> PlanarPendulum().weighted_hessian(np.zeros(3), np.array([1.0, 0.0]))
        array([[-3., -2., -1.],
               [-2., -2., -1.],
               [-1., -1., -1.]])
        """
        phi = self._angles(q)
        w, _ = _as_weights(w, 2, phi)
        a = np.asarray(self.a)
        link = -a * (w[..., :1] * np.cos(phi) + w[..., 1:] * np.sin(phi))
        tail = np.cumsum(link[..., ::-1], -1)[..., ::-1]
        return tail[..., _LATER]

    def link_points(self, q):
        """Base, the two intermediate joints and the end-effector, in 3-D (z = 0)."""
        phi = self._angles(q)
        a = np.asarray(self.a)
        xy = np.cumsum(np.stack([a * np.cos(phi), a * np.sin(phi)], -1), axis=-2)
        pts = np.concatenate([np.zeros(xy.shape[:-2] + (1, 2)), xy], axis=-2)
        return np.concatenate([pts, np.zeros(pts.shape[:-1] + (1,))], axis=-1)


@dataclass(frozen=True)
class Puma:
    """Positional kinematics of the PUMA robot, eq. (19) (after Lee, 1982).

    x = c1 A - s1 (d2 + d6 s4 s5),  y = s1 A + c1 (d2 + d6 s4 s5),
    z = -a2 s2 + d4 c23 + d6 (c5 c23 - c4 s5 s23),
    A = a2 c2 + d4 s23 + d6 (c4 s5 c23 + c5 s23).

    Six joints, but q6 does not appear in eq. (19): its Jacobian column is zero.

    >>> import numpy as np
    >>> Puma().fk(np.zeros(6)).round(4)
    array([0.432 , 0.0745, 0.488 ])
    """

    a2: float = paper.PUMA_PARAMETERS["a2"]   # metres, as Section 3 prints them
    d2: float = paper.PUMA_PARAMETERS["d2"]
    d4: float = paper.PUMA_PARAMETERS["d4"]
    d6: float = paper.PUMA_PARAMETERS["d6"]
    name: ClassVar[str] = "puma"
    n_joints: ClassVar[int] = 6
    task_dim: ClassVar[int] = 3
    neutral: ClassVar[tuple] = (0.0, np.pi / 3, -np.pi / 3, np.pi / 4, np.pi / 4, np.pi / 4)
    winding_axis: ClassVar[tuple] = ((0.0, 0.0, 0.0), (0.0, 0.0, 1.0))  # joint 1, the z axis

    def __post_init__(self):
        # lengths, as eq. (19) and the reach bound read them: the arm and forearm positive,
        # the shoulder offset and the tool may be zero
        for name, low in (("a2", 0.0), ("d4", 0.0), ("d2", None), ("d6", None)):
            v = getattr(self, name)
            ok = (not isinstance(v, bool) and isinstance(v, (int, float, np.integer, np.floating))
                  and math.isfinite(v) and (v > low if low is not None else v >= 0))
            if not ok:
                raise ValueError(f"the PUMA's {name} must be a finite length "
                                 f"{'> 0' if low is not None else '>= 0'} (metres), got {v!r}")

    @property
    def reach(self) -> float:
        """The end-effector's largest distance from the base: the wrist centre's, at most
        hypot(d2, a2 + d4), plus d6 along the approach (triangle inequality; attained, with
        the approach along the wrist centre's direction)."""
        return float(np.hypot(self.d2, self.a2 + self.d4) + self.d6)

    @property
    def inner_reach(self) -> float:
        """The end-effector's smallest distance from the z axis (joint 1's): in eq. (19)
        x² + y² = A² + B² ≥ B² with B = d2 + d6 s4 s5 ≥ d2 − d6, attained where A = 0 and
        s4 s5 = −1 (0 when d6 ≥ d2)."""
        return float(max(0.0, self.d2 - self.d6))

    def _trig(self, q):
        # one cos and one sin call for all joints (numpy call overhead dominates small batches)
        q = _as_config(q, 6)
        c, s = np.cos(q[..., :5]), np.sin(q[..., :5])
        q23 = q[..., 1] + q[..., 2]
        return (c[..., 0], s[..., 0], c[..., 1], s[..., 1], np.cos(q23), np.sin(q23),
                c[..., 3], s[..., 3], c[..., 4], s[..., 4])

    def fk(self, q):
        """Forward kinematics, eq. (19)."""
        c1, s1, c2, s2, c23, s23, c4, s4, c5, s5 = self._trig(q)
        c4s5 = c4 * s5
        A = self.a2 * c2 + self.d4 * s23 + self.d6 * (c4s5 * c23 + c5 * s23)
        B = self.d2 + self.d6 * s4 * s5
        x = np.empty(np.shape(c1) + (3,))
        x[..., 0] = c1 * A - s1 * B
        x[..., 1] = s1 * A + c1 * B
        x[..., 2] = -self.a2 * s2 + self.d4 * c23 + self.d6 * (c5 * c23 - c4s5 * s23)
        return x

    def jacobian(self, q):
        """Analytic Jacobian of eq. (19); the sixth column is identically zero."""
        c1, s1, c2, s2, c23, s23, c4, s4, c5, s5 = self._trig(q)
        a2, d2, d4, d6 = self.a2, self.d2, self.d4, self.d6
        c4s5 = c4 * s5
        A = a2 * c2 + d4 * s23 + d6 * (c4s5 * c23 + c5 * s23)
        B = d2 + d6 * s4 * s5
        # A and B do not depend on q1; dA/dq3 is also the q3-part of dA/dq2
        A_3 = d4 * c23 + d6 * (c5 * c23 - c4s5 * s23)
        A_2 = A_3 - a2 * s2
        A_4 = -d6 * s4 * s5 * c23
        A_5 = d6 * (c4 * c5 * c23 - s5 * s23)
        B_4 = d6 * c4s5
        B_5 = d6 * s4 * c5
        z_3 = -d4 * s23 - d6 * (c5 * s23 + c4s5 * c23)  # dz/dq3
        J = np.zeros(np.shape(c1) + (3, 6))
        J[..., 0, 0] = -s1 * A - c1 * B
        J[..., 1, 0] = c1 * A - s1 * B
        J[..., 0, 1], J[..., 1, 1], J[..., 2, 1] = c1 * A_2, s1 * A_2, z_3 - a2 * c2
        J[..., 0, 2], J[..., 1, 2], J[..., 2, 2] = c1 * A_3, s1 * A_3, z_3
        J[..., 0, 3] = c1 * A_4 - s1 * B_4
        J[..., 1, 3] = s1 * A_4 + c1 * B_4
        J[..., 2, 3] = d6 * s4 * s5 * s23
        J[..., 0, 4] = c1 * A_5 - s1 * B_5
        J[..., 1, 4] = s1 * A_5 + c1 * B_5
        J[..., 2, 4] = -d6 * (s5 * c23 + c4 * c5 * s23)
        return J

    def weighted_hessian(self, q, w):
        """Σ_j w_j ∇²k_j(q), the Hessian of w·k(q) with k of eq. (19): q (..., 6) and w (..., 3),
        broadcast against each other, -> (..., 6, 6).

        w·k = α A + β B + w_z z with α = w_x c1 + w_y s1, β = w_y c1 − w_x s1, and
        ∂α/∂q1 = β, ∂β/∂q1 = −α; A, B and z do not depend on q1, and nothing on q6 (its row
        and column are zero).

        >>> import numpy as np
        >>> H = Puma().weighted_hessian(np.zeros(6), np.array([0.0, 0.0, 1.0]))
        >>> bool(np.allclose(H, H.T)), float(np.abs(H[5]).max())
        (True, 0.0)
        """
        q = _as_config(q, 6)
        w, batch = _as_weights(w, 3, q)
        c1, s1, c2, s2, c23, s23, c4, s4, c5, s5 = self._trig(q)
        a2, d2, d4, d6 = self.a2, self.d2, self.d4, self.d6
        wz = w[..., 2]
        alpha = w[..., 0] * c1 + w[..., 1] * s1
        beta = w[..., 1] * c1 - w[..., 0] * s1
        c4s5, s4s5, c4c5, s4c5 = c4 * s5, s4 * s5, c4 * c5, s4 * c5
        R = d4 * s23 + d6 * (c4s5 * c23 + c5 * s23)    # A − a2 c2 = −∂²A/∂q3² = −∂z/∂q3
        A = a2 * c2 + R
        B = d2 + d6 * s4s5
        A_3 = d4 * c23 + d6 * (c5 * c23 - c4s5 * s23)  # = z + a2 s2 = −∂²z/∂q3²
        A_2 = A_3 - a2 * s2
        p = alpha * s23 + wz * c23
        r = wz * s23 - alpha * c23
        wrist = d6 * (c4s5 * r - beta * s4s5)
        # q2 acts as q3 does, through q2 + q3, except in the a2 terms of A and z, which
        # ∂/∂q3 removes: from column q3 on, row q2 equals row q3
        h33, h34, h35 = -alpha * R - wz * A_3, d6 * s4s5 * p, d6 * (s5 * r - c4c5 * p)
        entries = (                                     # the upper triangle of rows q1..q5
            -alpha * A - beta * B,                                     # (1, 1)
            beta * A_2,                                                # (1, 2)
            beta * A_3,                                                # (1, 3)
            -d6 * (beta * s4s5 * c23 + alpha * c4s5),                  # (1, 4): β A_4 − α B_4
            d6 * (beta * (c4c5 * c23 - s5 * s23) - alpha * s4c5),     # (1, 5): β A_5 − α B_5
            -alpha * A - wz * A_2,                                     # (2, 2)
            h33, h34, h35,                                             # (2, 3..5)
            h33, h34, h35,                                             # (3, 3..5)
            wrist,                                                     # (4, 4)
            d6 * (s4c5 * r + beta * c4c5),                             # (4, 5)
            wrist - d6 * c5 * p,                                       # (5, 5)
        )
        H = np.zeros(batch + (6, 6))
        upper = np.stack(np.broadcast_arrays(*entries), -1)
        H[..., _PUMA_ROWS, _PUMA_COLS] = upper
        H[..., _PUMA_COLS, _PUMA_ROWS] = upper
        return H

    def link_points(self, q):
        """Base, shoulder offset, elbow, wrist centre and tool point (consistent with eq. 19)."""
        c1, s1, c2, s2, c23, s23, c4, s4, c5, s5 = self._trig(q)
        zero = np.zeros_like(c1)
        base = np.stack([zero, zero, zero], -1)
        shoulder = np.stack([-s1 * self.d2, c1 * self.d2, zero], -1)
        elbow = shoulder + self.a2 * np.stack([c1 * c2, s1 * c2, -s2], -1)
        wrist = elbow + self.d4 * np.stack([c1 * s23, s1 * s23, c23], -1)
        u = c4 * s5 * c23 + c5 * s23
        approach = np.stack([c1 * u - s1 * s4 * s5, s1 * u + c1 * s4 * s5,
                             c5 * c23 - c4 * s5 * s23], -1)
        tool = wrist + self.d6 * approach
        return np.stack([base, shoulder, elbow, wrist, tool], axis=-2)


def task_error(robot, goal, x):
    """x_f − k(q), the error the Newton algorithm drives to zero (eqs. 6, 14).

    A point task subtracts coordinates. A robot whose task space is not a vector space (a pose
    task: position and orientation) defines ``robot.task_error(goal, x)`` returning a tangent
    vector of length ``task_dim`` (e.g. the position error and the rotation vector of
    R_goal·Rᵀ); its ``jacobian`` must then be the Jacobian of that error's linearisation.
    """
    own = getattr(robot, "task_error", None)
    return np.asarray(goal) - x if own is None else own(goal, x)


def task_distance(robot, goal, x):
    """‖x_f − k(q)‖ with :func:`task_error`: the distance of eqs. (12), (13) and (17)."""
    e = task_error(robot, goal, x)
    return np.sqrt((e * e).sum(-1))


def revolute_joints(robot) -> np.ndarray:
    """(n,) bool: which joints turn (the rest slide). A robot without a ``revolute`` mask
    turns every joint, as the paper's arms do; a URDF arm has one (:class:`rik.UrdfRobot`)."""
    mask = getattr(robot, "revolute", None)
    return (np.ones(robot.n_joints, bool) if mask is None or not len(mask)
            else np.asarray(mask, bool))


ROBOTS = {"pendulum": PlanarPendulum, "puma": Puma}


def make_robot(name: str) -> Robot:
    """The paper's robot called ``name`` ('pendulum' or 'puma')."""
    try:
        return ROBOTS[name]()
    except KeyError:
        raise ValueError(f"unknown robot {name!r}; choose one of {', '.join(ROBOTS)}") from None


def check_robot(robot) -> None:
    """Raise TypeError naming what a user's robot object lacks or gets wrong, and ValueError
    unless it is redundant, n > m (eq. (2): more joints than task dimensions), or when its
    ``fk`` or ``jacobian`` gives NaN or infinite values at the probe.

    A probe at one configuration (the robot's ``neutral`` posture, else 0.3, 0.4, ... rad)
    checks the shapes of ``fk`` and ``jacobian``, one configuration and a batch, and the
    Jacobian against central differences of ``fk`` (through :func:`task_error`): a wrong sign
    or a transposed layout would otherwise surface as a Newton that never arrives.
    """
    missing = [a for a in ("name", "n_joints", "task_dim", "fk", "jacobian") if not hasattr(robot, a)]
    if missing:
        raise TypeError(f"a robot needs {', '.join(missing)} (see rik.Robot)")
    name = getattr(robot, "name", "the robot")
    for attr in ("n_joints", "task_dim"):
        value = getattr(robot, attr)
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise TypeError(f"{name}: {attr} must be a positive integer, got {value!r}")
    n, m = int(robot.n_joints), int(robot.task_dim)
    if not m < n:
        raise ValueError(f"{name}: repeatable inverse kinematics needs a redundant arm, "
                         f"with more joints ({n}) than task dimensions ({m})")
    _probe(robot, name, n, m)


PROBE_STEP = 1e-6  # central differences: truncation ~1e-12, rounding ~1e-10 of the scale
PROBE_TOL = 1e-4   # of the Jacobian's largest entry: far above both, far below a real bug


def _probe(robot, name, n, m):
    point = int(getattr(robot, "point_dim", m))
    neutral = getattr(robot, "neutral", None)
    q = (np.asarray(neutral, dtype=float) if neutral is not None
         else 0.3 + 0.1 * np.arange(n))
    q = q if q.shape == (n,) else 0.3 + 0.1 * np.arange(n)
    h = PROBE_STEP
    batch = q + h * np.vstack([np.eye(n), -np.eye(n)])
    shapes = (("fk", q, (point,)), ("fk", batch, (2 * n, point)),
              ("jacobian", q, (m, n)), ("jacobian", batch[:2], (2, m, n)))
    values = []
    for fn, arg, want in shapes:
        got = getattr(robot, fn)(arg)
        what = f"{fn}(q) for q of shape {arg.shape}"
        if not isinstance(got, np.ndarray):
            raise TypeError(f"{name}: {what} must return a numpy array of shape {want}, got "
                            f"{type(got).__name__}")
        if got.shape != want:
            raise TypeError(f"{name}: {what} must return shape {want}, got {got.shape}")
        values.append(got)
    X, J = values[1], values[2]
    where = f"at q = ({', '.join(f'{v:.3g}' for v in q)})"
    for fn, value in (("fk", values[0]), ("fk", X), ("jacobian", J), ("jacobian", values[3])):
        if not np.isfinite(value).all():  # a serial arm's kinematics are finite everywhere
            raise ValueError(f"{name}: {fn}(q) gives NaN or infinite values {where} (or "
                             f"{PROBE_STEP:g} rad from it)")
    fd = task_error(robot, X[:n], X[n:]) / (2 * h)  # row j: d k / d q_j
    gap = float(np.abs(fd.T - J).max())
    if gap > PROBE_TOL * max(1.0, float(np.abs(J).max())):
        raise TypeError(f"{name}: jacobian(q) disagrees with differences of fk(q) by {gap:.3g} "
                        f"{where}: check its signs and "
                        f"layout (rows: the {m} task coordinates, columns: the {n} joints)")
