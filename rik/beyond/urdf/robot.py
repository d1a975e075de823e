"""The robot of a URDF file's chain: :class:`UrdfRobot`, its kinematics in batched numpy."""
from __future__ import annotations

import os
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import UrdfError, _pinocchio
from .reading import _read_model
from .rotations import _rotation_onto_z, so3_log

TASKS = {"position": 3, "planar": 2, "pose": 6}
POINT_DIMS = {"position": 3, "planar": 2, "pose": 12}
REVOLUTE, PRISMATIC = "revolute", "prismatic"
CHUNK = 1024  # rows per numpy pass in fk and jacobian


# an excess smaller than this (radians, metres) is rounding at a limit, not a posture the arm
# cannot take: a joint's encoder resolves ~1e-5 rad
LIMIT_SLACK = 1e-6


# the URDF joint types Pinocchio reads as joints of more than one degree of freedom
URDF_TYPES = {"JointModelFreeFlyer": 'type="floating"', "JointModelPlanar": 'type="planar"'}
# how many names a "no frame" error lists
LISTED_NAMES = 40


def _tip_frame(pin, model, tip, source) -> int:
    """The index of the frame ``tip`` in a Pinocchio model; UrdfError when it has none.

    A name may be a link's and a joint's at once (a fixed joint named after its child link):
    the two frames lie at the same place, and the link's is taken.
    """
    found = [i for i, f in enumerate(model.frames) if f.name == tip]
    if len(found) > 1:
        found = [i for i in found if model.frames[i].type == pin.FrameType.BODY] or found
    if len(found) == 1:
        return found[0]
    if found:  # several frames of that name, none or several of them links
        kinds = ", ".join(str(model.frames[i].type).rsplit(".", 1)[-1] for i in found)
        raise UrdfError(f"{source}: {len(found)} frames are named {tip!r} ({kinds}); rik cannot "
                        "tell which is the tip: rename one in the file")
    raise UrdfError(f"{source}: no frame {tip!r}{_other_names(pin, model, tip)}")


def _tip_name_alone(pin, model, tip, source):
    """Rename, in the robot's model, the frames that share the tip's name but are not its
    frame (a fixed joint named after its link becomes 'name#FIXED_JOINT'), so that whatever
    looks the tip up by name (pink's FrameTask, Pinocchio's getFrameId) finds the one."""
    keep = _tip_frame(pin, model, tip, source)
    for i, frame in enumerate(model.frames):
        if frame.name == tip and i != keep:
            frame.name = f"{tip}#{str(frame.type).rsplit('.', 1)[-1]}"


def _other_names(pin, model, tip) -> str:
    """The end of a "no frame" error: the names nearest ``tip``, then the links (the frames a
    tip usually is), as many as LISTED_NAMES, and how many more there are."""
    import difflib

    names = sorted({f.name for f in model.frames if f.name != "universe"})
    near = difflib.get_close_matches(tip, names, n=3)
    links = sorted({f.name for f in model.frames
                    if f.type == pin.FrameType.BODY and f.name != "universe"})
    text = f" (nearest: {', '.join(map(repr, near))})" if near else ""
    more = len(links) - LISTED_NAMES
    text += (f"; its {_count(len(links), 'link')}: {', '.join(map(repr, links[:LISTED_NAMES]))}"
             + (f", and {more} more" if more > 0 else ""))
    others = len(names) - len(links)  # joints' frames (and others a tip may be too)
    return text + (f"; and {_count(others, 'other frame')}" if others > 0 else "")


def _count(n, noun) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def limit_excess(q, lower, upper) -> np.ndarray:
    """max(lower − q, q − upper, 0) per joint."""
    q = np.asarray(q, dtype=float)
    return np.maximum(np.maximum(lower - q, q - upper), 0.0)


@dataclass(eq=False)
class UrdfRobot:
    """A serial chain read from a URDF file, with a position, planar or pose task.

    Besides the robot interface of ``rik.core.robots`` (``name``, ``n_joints``, ``task_dim``,
    ``fk``, ``jacobian``, ``link_points``, and ``weighted_hessian`` for the optimal loop) it
    has ``point_dim``, the numbers in one task point
    (12 for a pose: xyz and R row by row); ``joint_names`` and ``joint_kinds``, the
    configuration's joints from root to tip ('revolute' covers continuous joints, one angle
    each; 'prismatic' is in metres); ``lower`` and ``upper``, the joint limits (radians or
    metres; ±inf for a continuous joint); ``neutral``, the start posture used when none is
    given; ``tip``, the tip frame's name; ``length_scale``, ρ of a pose task (metres per
    radian); and ``revolute`` and ``winding_axis`` (the first joint's axis, when it turns) for
    paths round the base (:mod:`rik.core.winding`). Build it with :meth:`from_urdf`.
    """

    name: str
    task: str
    tip: str
    joint_names: tuple
    joint_kinds: tuple
    lower: np.ndarray
    upper: np.ndarray
    neutral: np.ndarray
    placements: np.ndarray      # (n, 4, 4) joint placement in its parent joint's frame
    axes: np.ndarray            # (n, 3) unit axis in the joint's own frame
    tip_placement: np.ndarray   # (4, 4) the tip frame in the last joint's frame
    length_scale: float = 0.1
    source: str = ""
    model: object = field(default=None, repr=False)   # the reduced Pinocchio model

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_urdf(cls, path, tip, task="position", *, length_scale=0.1, neutral=None,
                  name=None) -> UrdfRobot:
        """Build the robot of the chain root → ``tip`` (a link or frame name) of a URDF file.

        Joints on the chain become the configuration (revolute, continuous, prismatic); every
        other joint is locked at Pinocchio's neutral value. Raises ``UrdfError`` for a
        path, tip or task of the wrong type, a missing or unparsable file, an unknown frame, an
        unsupported joint on the chain, or a chain with fewer joints than the task has
        dimensions (or no redundancy).
        """
        if not isinstance(path, (str, os.PathLike)):
            raise UrdfError(f"the URDF file must be a path (a str or os.PathLike), got {path!r}")
        if not (isinstance(tip, str) and tip):
            raise UrdfError(f"the tip must be a frame name (a non-empty str), got {tip!r}")
        pin = _pinocchio()
        if not isinstance(task, str) or task not in TASKS:
            raise UrdfError(f"unknown task {task!r}; choose one of {', '.join(TASKS)}")
        if (isinstance(length_scale, bool) or not isinstance(length_scale, (int, float, np.number))
                or not (length_scale > 0 and np.isfinite(length_scale))):
            raise UrdfError(f"the length scale must be a positive number (metres), got "
                            f"{length_scale!r}")
        full, problems = _read_model(pin, path)
        chain = []
        j = full.frames[_tip_frame(pin, full, tip, path)].parentJoint
        while j > 0:
            chain.append(j)
            j = full.parents[j]
        bad = [full.names[j] for j in chain if full.names[j] in problems]
        if bad:
            raise UrdfError(f"{path}: joint {bad[-1]!r} on the chain to {tip!r} "
                            f"{problems[bad[-1]]}")
        lock = [j for j in range(1, full.njoints) if j not in chain]
        model = pin.buildReducedModel(full, lock, pin.neutral(full)) if lock else full
        _tip_name_alone(pin, model, tip, str(path))
        robot = cls._from_model(pin, model, tip, task, length_scale, str(path),
                                name or model.name or "urdf robot")
        if robot.n_joints <= TASKS[task]:
            planar = (task == "position" and robot.n_joints > TASKS["planar"]
                      and _moves_in_plane(robot))
            raise UrdfError(f"{path}: the chain to {tip!r} has {robot.n_joints} joints; a "
                            f"{task} task of dimension {TASKS[task]} needs more (a redundant arm)"
                            + ("; this arm moves its tip in the x-y plane only: for x, y, the "
                               "planar task (--task planar; task='planar')" if planar else ""))
        if task == "planar" and not _moves_in_plane(replace(robot, task="position")):
            # the planar task reads x, y only: a tip that also moves along z would wander in
            # z unseen, a loop on the path's x, y but not on the path
            raise UrdfError(f"{path}: the chain to {tip!r} also moves its tip along z; the "
                            f"planar task is for an arm that moves in the x-y plane (x, y; z "
                            f"would be left free): use the position task (x, y, z)")
        if neutral is not None:  # n finite numbers: the start of every search for q0
            from ...core.band import joint_angles

            robot.neutral = joint_angles(neutral, robot, UrdfError, name="neutral")
        return robot

    @classmethod
    def _from_model(cls, pin, model, tip, task, length_scale, source, name):
        data = model.createData()
        q_ref = pin.neutral(model)
        pin.computeJointJacobians(model, data, q_ref)
        kinds, axes, lower, upper, neutral, names = [], [], [], [], [], []
        for j in range(1, model.njoints):
            jm = model.joints[j]
            S = np.array(data.joints[j].S).ravel()  # motion subspace: (linear, angular)
            if jm.nv != 1 or not (np.allclose(S[:3], 0) or np.allclose(S[3:], 0)):
                kind = URDF_TYPES.get(jm.shortname(), jm.shortname())
                raise UrdfError(f"{source}: joint {model.names[j]!r} ({kind}) is not a revolute, "
                                f"continuous or prismatic joint"
                                + ("; rik plans arms on a fixed base: a joint that mounts the "
                                   'arm is type="fixed"' if kind in URDF_TYPES.values() else ""))
            revolute = np.allclose(S[:3], 0)
            kinds.append(REVOLUTE if revolute else PRISMATIC)
            axes.append(S[3:] if revolute else S[:3])
            names.append(model.names[j])
            iq = jm.idx_q
            if jm.nq == 2:  # continuous: Pinocchio stores (cos, sin); rik uses the angle
                lower.append(-np.inf), upper.append(np.inf), neutral.append(0.0)
            else:
                lo, up = model.lowerPositionLimit[iq], model.upperPositionLimit[iq]
                lower.append(lo if np.isfinite(lo) and abs(lo) < 1e10 else -np.inf)
                upper.append(up if np.isfinite(up) and abs(up) < 1e10 else np.inf)
                neutral.append(float(np.clip(q_ref[iq], lower[-1], upper[-1])))
        placements = np.array([model.jointPlacements[j].homogeneous for j in range(1, model.njoints)])
        frame = model.frames[_tip_frame(pin, model, tip, source)]
        if frame.parentJoint != model.njoints - 1:
            raise UrdfError(f"{source}: the chain to {tip!r} is not a serial chain")
        return cls(name=name, task=task, tip=tip, joint_names=tuple(names), joint_kinds=tuple(kinds),
                   lower=np.array(lower), upper=np.array(upper), neutral=np.array(neutral),
                   placements=placements, axes=np.array(axes),
                   tip_placement=frame.placement.homogeneous, length_scale=float(length_scale),
                   source=source, model=model)

    # ------------------------------------------------------------------ the robot interface
    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def task_dim(self) -> int:
        return TASKS[self.task]

    @property
    def point_dim(self) -> int:
        return POINT_DIMS[self.task]

    def __post_init__(self):
        # Turn every joint frame so that its axis is z: with C_k z = a_k, the chain
        # M_1 J(q_1) M_2 J(q_2) ... becomes M'_1 Jz(q_1) M'_2 Jz(q_2) ... where M'_k =
        # C_{k-1}ᵀ M_k C_k, and a revolute joint is then a plain Rz(q) (cheaper than Rodrigues).
        C = np.array([_rotation_onto_z(a) for a in self.axes])
        prev = np.eye(3)
        steps = []
        for k in range(self.n_joints):
            M = self.placements[k]
            steps.append(np.concatenate([prev.T @ M[:3, :3] @ C[k], (prev.T @ M[:3, 3])[:, None]], 1))
            prev = C[k]
        T = self.tip_placement
        self._steps = np.array(steps)                                   # (n, 3, 4): [R' | t']
        self._tip = np.concatenate([prev.T @ T[:3, :3], (prev.T @ T[:3, 3])[:, None]], 1)
        self._revolute = np.array([k == REVOLUTE for k in self.joint_kinds])

    def _frames(self, q):
        """Joint frames with z along each joint's axis: lists of (B, 3, 3) and (B, 3), tip last."""
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (self.n_joints,):
            raise ValueError(f"{self.name}: a configuration needs {self.n_joints} values, "
                             f"got shape {q.shape}")
        qf = q.reshape(-1, self.n_joints)
        B = qf.shape[0]
        c, s = np.cos(qf).T, np.sin(qf).T
        R = np.broadcast_to(np.eye(3), (B, 3, 3))
        p = np.zeros((B, 3))
        Rs, ps = [], []
        for k in range(self.n_joints):
            # one (3B × 3)·(3 × 4) product gives R·R'_k and R·t'_k
            A = (R.reshape(-1, 3) @ self._steps[k]).reshape(B, 3, 4)
            p = p + A[:, :, 3]
            if self._revolute[k]:
                R = np.empty((B, 3, 3))
                x, y = A[:, :, 0], A[:, :, 1]
                ck, sk = c[k][:, None], s[k][:, None]
                R[:, :, 0] = ck * x + sk * y
                R[:, :, 1] = ck * y - sk * x
                R[:, :, 2] = A[:, :, 2]
            else:
                R = np.ascontiguousarray(A[:, :, :3])
                p = p + qf[:, k, None] * R[:, :, 2]
            Rs.append(R)
            ps.append(p)
        A = (R.reshape(-1, 3) @ self._tip).reshape(B, 3, 4)
        Rs.append(A[:, :, :3])
        ps.append(p + A[:, :, 3])
        return Rs, ps, q.shape[:-1]

    def joint_frames(self, q):
        """World origin (..., n+1, 3) of each joint and of the tip, and the joints' world axes
        (..., n, 3).

        Frame k follows from frame k−1 by the joint's placement M_k and its motion: a rotation
        about the joint's axis, or a translation along it.
        """
        Rs, ps, batch = self._frames(q)
        axes = np.stack([R[:, :, 2] for R in Rs[:-1]], 1)
        return (np.stack(ps, 1).reshape(batch + (self.n_joints + 1, 3)),
                axes.reshape(batch + (self.n_joints, 3)))

    def tip_pose(self, q):
        """(R (..., 3, 3), p (..., 3)) of the tip frame in the base frame."""
        Rs, ps, batch = self._frames(q)
        return Rs[-1].reshape(batch + (3, 3)), ps[-1].reshape(batch + (3,))

    def fk(self, q):
        """The tip's task point: (x, y, z), (x, y) or (x, y, z, R row by row) by task."""
        return self._chunked(self._fk_rows, q, (self.point_dim,))

    def _fk_rows(self, q):
        Rs, ps, _ = self._frames(q)
        if self.task == "position":
            return ps[-1]
        if self.task == "planar":
            return ps[-1][:, :2]
        return np.concatenate([ps[-1], Rs[-1].reshape(-1, 9)], axis=-1)

    def _chunked(self, rows_fn, q, tail):
        """Apply rows_fn to (b, n) slices of q of at most CHUNK rows (arrays that stay in the
        cache and below the allocator's fresh-pages threshold: twice as fast on 10⁴ rows)."""
        q = np.asarray(q, dtype=float)
        if q.shape[-1:] != (self.n_joints,):
            raise ValueError(f"{self.name}: a configuration needs {self.n_joints} values, "
                             f"got shape {q.shape}")
        qf = q.reshape(-1, self.n_joints)
        if qf.shape[0] <= CHUNK:
            return rows_fn(qf).reshape(q.shape[:-1] + tail)
        out = np.empty((qf.shape[0],) + tail)
        for i in range(0, qf.shape[0], CHUNK):
            out[i:i + CHUNK] = rows_fn(qf[i:i + CHUNK])
        return out.reshape(q.shape[:-1] + tail)

    def jacobian(self, q):
        """The geometric Jacobian of the tip (Pinocchio's LOCAL_WORLD_ALIGNED), rows by task.

        A revolute joint with world axis w and origin o contributes w × (p_tip − o) to the
        linear rows and w to the angular rows; a prismatic joint w and 0. A pose task returns
        [J_v; ρ J_ω] (6 × n), the linearisation of :meth:`task_error`.
        """
        return self._chunked(self._jacobian_rows, q, (self.task_dim, self.n_joints))

    def _jacobian_rows(self, q):
        Rs, ps, _ = self._frames(q)
        B, n = ps[0].shape[0], self.n_joints
        rows = 6 if self.task == "pose" else 3
        J = np.zeros((B, rows, n))
        tip = ps[-1]
        for k in range(n):
            w = Rs[k][:, :, 2]
            if self._revolute[k]:
                d = tip - ps[k]
                J[:, 0, k] = w[:, 1] * d[:, 2] - w[:, 2] * d[:, 1]
                J[:, 1, k] = w[:, 2] * d[:, 0] - w[:, 0] * d[:, 2]
                J[:, 2, k] = w[:, 0] * d[:, 1] - w[:, 1] * d[:, 0]
                if rows == 6:
                    J[:, 3:, k] = self.length_scale * w
            else:
                J[:, :3, k] = w
        return J[:, :2] if self.task == "planar" else J

    def weighted_hessian(self, q, w):
        """Σ_j w_j ∂J_j/∂q (symmetrised): the curvature of w·k(q) for the optimal loop's SQP,
        the derivative of :meth:`jacobian`. q (..., n) and w (..., task_dim) broadcast against
        each other -> (..., n, n).

        With J_l = w_l × (p − o_l) (revolute) or w_l (prismatic), a revolute joint k turns
        every later axis and lever arm: ∂J_l/∂q_k = w_k × J_l for k ≤ l, and ∂J_k/∂q_l
        = ∂J_l/∂q_k by symmetry; a prismatic joint turns nothing. The angular rows ρ w_l of a
        pose task turn likewise (ρ w_k × w_l for k < l) but not symmetrically, as the
        linearised orientation error is no gradient: half goes to each side, as a
        symmetrised difference of the Jacobian gives.

        >>> import numpy as np
        >>> from rik.beyond.urdf import panda
        >>> r = panda()
        >>> H = r.weighted_hessian(r.neutral, np.array([0.0, 0.0, 1.0]))
        >>> H.shape, bool(np.allclose(H, H.T))
        ((7, 7), True)
        """
        from ...core.robots import _as_weights

        q = np.asarray(q, dtype=float)
        n = self.n_joints
        if q.shape[-1:] != (n,):
            raise ValueError(f"{self.name}: a configuration needs {n} values, got shape {q.shape}")
        w, batch = _as_weights(w, self.task_dim, q)
        qf = np.broadcast_to(q, batch + (n,)).reshape(-1, n)
        wf = np.broadcast_to(w, batch + (self.task_dim,)).reshape(-1, self.task_dim)
        out = np.empty((qf.shape[0], n, n))
        for i in range(0, qf.shape[0], CHUNK):
            out[i:i + CHUNK] = self._hessian_rows(qf[i:i + CHUNK], wf[i:i + CHUNK])
        return out.reshape(batch + (n, n))

    def _hessian_rows(self, q, w):
        Rs, ps, _ = self._frames(q)
        axes = np.stack([R[:, :, 2] for R in Rs[:-1]], 1)             # (B, n, 3)
        origins = np.stack(ps[:-1], 1)
        rev = self._revolute
        lin = np.where(rev[:, None], np.cross(axes, ps[-1][:, None] - origins), axes)
        w_lin = np.zeros((len(q), 3))
        w_lin[:, :min(3, self.task_dim)] = w[:, :3]
        # (w × w_k) · J_l = w · (w_k × J_l), kept where k ≤ l and joint k is revolute
        turn = np.cross(w_lin[:, None], axes)
        upper = np.triu(np.einsum("bki,bli->bkl", turn, lin)) * rev[:, None]
        if self.task == "pose":
            turn = np.cross(self.length_scale * w[:, None, 3:], axes)
            ang = np.triu(np.einsum("bki,bli->bkl", turn, axes), 1) * (rev[:, None] & rev)
            upper = upper + 0.5 * ang
        return upper + np.swapaxes(np.triu(upper, 1), 1, 2)

    def task_error(self, goal, x):
        """x_f ⊖ k(q): the position error and, for a pose, ρ·log(R_goal Rᵀ) (a 6-vector)."""
        goal = np.asarray(goal, dtype=float)
        if self.task != "pose":
            return goal - x
        goal, x = np.broadcast_arrays(goal, x)
        Rg = goal[..., 3:].reshape(goal.shape[:-1] + (3, 3))
        R = x[..., 3:].reshape(x.shape[:-1] + (3, 3))
        rot = so3_log(Rg @ np.swapaxes(R, -1, -2))
        return np.concatenate([goal[..., :3] - x[..., :3], self.length_scale * rot], axis=-1)

    def position_angle_errors(self, goal, x):
        """(‖Δp‖ in metres, ‖Δθ‖ in radians) between task points; Δθ = 0 for a point task."""
        e = self.task_error(goal, x)
        npos = min(3, self.task_dim)
        pos = np.linalg.norm(e[..., :npos], axis=-1)
        if self.task != "pose":
            return pos, np.zeros_like(pos)
        return pos, np.linalg.norm(e[..., 3:], axis=-1) / self.length_scale

    def link_points(self, q):
        """The base, every joint origin and the tip: (..., n + 2, 3)."""
        pw, _ = self.joint_frames(q)
        base = np.zeros(pw.shape[:-2] + (1, 3))
        return np.concatenate([base, pw], axis=-2)

    @property
    def reach_bound(self) -> float:
        """An upper bound of the tip's distance from the first joint's origin (metres).

        The sum of the distances between consecutive joint origins and the tip at neutral
        (exact for revolute chains: those distances do not change), plus the prismatic strokes.
        """
        pts = self.link_points(self.neutral)[1:]
        stroke = sum(max(abs(lo), abs(up)) for lo, up, k in zip(self.lower, self.upper, self.joint_kinds)
                     if k == PRISMATIC)
        return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum() + stroke)

    @property
    def revolute(self) -> np.ndarray:
        """(n,) bool: which joints turn (whole turns of these are the same posture)."""
        return self._revolute.copy()

    @property
    def winding_joint(self) -> int:
        """The joint a path round the base must turn: the first revolute (or continuous) one."""
        return int(np.argmax(self._revolute))

    @property
    def winding_axis(self):
        """(origin, direction) in the base frame of the axis a path round the base winds
        about, or None.

        That is the first revolute joint's axis (:attr:`winding_joint`; see
        :mod:`rik.core.winding`) when its line does not move with q: when it is the first
        joint (fixed joints before it are in its placement), or when the joints before it are
        slides along that same axis (a lift under a pan joint). Otherwise (no revolute joint,
        or a slide across the axis) no path demands a winding.
        """
        if not self._revolute.any():
            return None
        j = self.winding_joint
        origins, axes = self.joint_frames(np.zeros(self.n_joints))
        if any(np.linalg.norm(np.cross(axes[i], axes[j])) > 1e-9 for i in range(j)):
            return None  # a slide across the axis moves its line
        return tuple(map(float, origins[j])), tuple(map(float, axes[j]))

    def base_point(self) -> np.ndarray:
        """The first joint's origin in the base frame (it does not move)."""
        return self.link_points(self.neutral)[1]

    # ------------------------------------------------------------------ Pinocchio's view
    def pinocchio_q(self, q) -> np.ndarray:
        """rik's configuration (n,) as Pinocchio's q (nq,): (cos, sin) for continuous joints."""
        q = np.asarray(q, dtype=float)
        out = np.zeros(self.model.nq)
        for k in range(self.n_joints):
            jm = self.model.joints[k + 1]
            if jm.nq == 2:
                out[jm.idx_q], out[jm.idx_q + 1] = np.cos(q[k]), np.sin(q[k])
            else:
                out[jm.idx_q] = q[k]
        return out

    def from_pinocchio_q(self, qp) -> np.ndarray:
        """Pinocchio's q (nq,) as rik's configuration (n,)."""
        out = np.zeros(self.n_joints)
        for k in range(self.n_joints):
            jm = self.model.joints[k + 1]
            i = jm.idx_q
            out[k] = np.arctan2(qp[i + 1], qp[i]) if jm.nq == 2 else qp[i]
        return out

    def pinocchio_tip(self, q):
        """(R, p, J) of the tip by Pinocchio itself: framePlacement and the LOCAL_WORLD_ALIGNED
        frame Jacobian (6 × n, linear rows first). For checking the numpy kinematics."""
        pin = _pinocchio()
        data = self.model.createData()
        qp = self.pinocchio_q(q)
        fid = _tip_frame(pin, self.model, self.tip, self.source)
        pin.framesForwardKinematics(self.model, data, qp)
        M = pin.updateFramePlacement(self.model, data, fid)
        J = pin.computeFrameJacobian(self.model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)
        return np.array(M.rotation), np.array(M.translation), np.array(J)

    def _configurations(self, q, who) -> np.ndarray:
        """q as an array of configurations (..., n); ValueError naming ``who`` otherwise."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 0 or q.shape[-1] != self.n_joints:
            raise ValueError(f"{who}: configurations of {self.n_joints} joints (shape (..., "
                             f"{self.n_joints})), got shape {q.shape}")
        return q

    def limit_violation(self, q) -> dict:
        """Largest excursion beyond the joint limits over configurations q (..., n).

        Returns {'deg': revolute joints, degrees; 'm': prismatic joints, metres, or None when
        the chain has none}; 0 inside the limits, and for an excess within LIMIT_SLACK
        (rounding at a limit, as :meth:`joints_beyond_limits` reads it).
        """
        q = self._configurations(q, "limit_violation")
        over = limit_excess(q, self.lower, self.upper).reshape(-1, self.n_joints).max(0)
        over = np.where(over > LIMIT_SLACK, over, 0.0)
        rev = np.array([k == REVOLUTE for k in self.joint_kinds])
        return {"deg": float(np.rad2deg(over[rev].max())) if rev.any() else 0.0,
                "m": float(over[~rev].max()) if (~rev).any() else None}


    def start_on(self, path, tol=None) -> np.ndarray:
        """A start configuration on x(0) (to ``tol``) kept off the joint limits
        (:func:`arm_start`); what :func:`rik.core.setups.user_setup` uses when no q(0) is
        given."""
        from .start import arm_start

        return arm_start(self, path, tol=tol)

    def check_reach(self, path, n=None) -> None:
        """ReachError where the path leaves the arm's reach (:func:`check_arm_reach`, at
        s = j/n and where the path may bulge); what :func:`rik.core.setups.user_setup` checks
        a path with."""
        from .reach import check_arm_reach

        check_arm_reach(self, path, n)

    def joints_beyond_limits(self, q) -> tuple:
        """Names of the joints that configurations q (..., n) take beyond their limits by more
        than LIMIT_SLACK (radians or metres), in the chain's order."""
        q = self._configurations(q, "joints_beyond_limits")
        over = limit_excess(q, self.lower, self.upper).reshape(-1, self.n_joints).max(0)
        return tuple(name for name, x in zip(self.joint_names, over) if x > LIMIT_SLACK)


# a planar arm's URDF often writes its angles to a few digits (rpy="1.5708 0 0", "3.14159"):
# axes off z by ~4e-6 rad, a tip that moves along z by 4 µm per metre; a spatial arm's z row
# is of the order of its others
PLANE_TOL = 1e-4


def _moves_in_plane(robot, samples=8) -> bool:
    """Whether the arm's tip never moves along z (its Jacobian's z row is zero, to
    PLANE_TOL of the largest entry, at ``samples`` configurations drawn within the limits):
    an arm of the x-y plane."""
    rng = np.random.default_rng(0)
    lo = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    hi = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    J = robot.jacobian(rng.uniform(lo, hi, (samples, robot.n_joints)))
    return bool(np.abs(J[:, 2, :]).max() <= PLANE_TOL * max(np.abs(J).max(), 1e-300))
