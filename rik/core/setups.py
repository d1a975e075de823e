"""The paper's four experimental set-ups: robot, path, q(0) (Section 3).

The PUMA cannot reach the printed circle (centre (1, 1, 0), R = 0.9): the paper's own initial
configurations map, through eq. (19), onto 0.1·x(0), so the PUMA runs use the path scaled by
0.1 (the book checks this in code). A scale of 0.1 between the printed numbers and metres also
suggests that the paper's PUMA lengths were in decimetres; its Newton tolerance 0.001 is then
1e-4 m, and that is the tolerance each set-up carries (``Setup.tol``, in the robot's units).
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from .. import paper

from .paths import check_path, make_path, path_number
from .robots import PlanarPendulum, Puma, check_robot

PATH_SCALE = {"pendulum": 1.0, "puma": 0.1}
# the printed tolerance 0.001, in the units of the printed numbers, expressed in the robot's
# units: the pendulum's lengths are unitless, the PUMA's numbers are decimetres (0.1 m)
TOL_SCALE = {"pendulum": 1.0, "puma": 0.1}


@dataclass(frozen=True)
class Setup:
    """A robot, a closed path and a start configuration q0 (radians) on x(0).

    ``tol`` is the Newton tolerance of the set-up in the robot's units; :meth:`solve` passes it
    on (``rik.solve(..., tol=st.tol)``); None leaves rik's default.
    """

    robot: object
    path: object
    q0: np.ndarray
    key: tuple | None = None
    tol: float | None = None

    @property
    def label(self) -> str:
        return f"{self.robot.name}, {getattr(self.path, 'name', 'path')}"

    def solve(self, method="scheme2", variant=None, **changes):
        """:func:`rik.solve` on this set-up, with its tolerance ``tol`` unless the caller gives
        one: as ``tol=``, as ``newton=NewtonOptions(...)`` or an options object (whose
        tolerance is the caller's), or in a dict of options or of Newton settings."""
        from .solve import solve  # solve imports the methods, which import nothing from here

        newton = changes.get("newton")
        if self.tol is not None and "tol" not in changes and not _names_tol(
                changes.get("options")):
            if isinstance(newton, Mapping) and "tol" not in newton:
                changes = {**changes, "newton": {**newton, "tol": self.tol}}
            elif newton is None:
                changes = {"tol": self.tol, **changes}
        return solve(self.robot, self.path, self.q0, method, variant, **changes)


def _names_tol(options) -> bool:
    """Whether ``options`` (None, an options object or a dict of options) sets the Newton
    tolerance: an object always does; a dict where it names ``tol`` or gives ``newton``."""
    if options is None:
        return False
    if not isinstance(options, Mapping):
        return True
    newton = options.get("newton")
    return "tol" in options or not (newton is None or isinstance(newton, Mapping)) or (
        isinstance(newton, Mapping) and "tol" in newton)


def paper_setup(robot: str, path: int) -> Setup:
    """The set-up of Section 3 for robot 'pendulum' or 'puma' and path 1 or 2, q(0) as printed."""
    key = (robot, path_number(path))
    if key not in paper.Q0_DEG:
        raise ValueError(f"the paper has no set-up ({robot!r}, {path!r}); robots pendulum, puma "
                         "and paths 1, 2")
    model = PlanarPendulum(paper.PENDULUM_LINKS) if robot == "pendulum" else Puma(**paper.PUMA_PARAMETERS)
    scale = PATH_SCALE[robot]
    curve = make_path(path, center=tuple(scale * c for c in paper.PATH_CENTER),
                      radius=scale * paper.PATH_RADIUS, dim=model.task_dim)
    return Setup(model, curve, np.deg2rad(paper.Q0_DEG[key]), key,
                 tol=TOL_SCALE[robot] * paper.NEWTON_TOL)


def paper_setups() -> list[Setup]:
    """All four set-ups, in the paper's order."""
    return [paper_setup(*k) for k in paper.SETUP_KEYS]


class ReachError(ValueError):
    """A path point the robot cannot reach."""


# a point this little beyond the reach is rounding (e.g. (2.1213…, 2.1213…) for reach 3), not
# a point out of reach: the stretched arm meets it within the Newton tolerance
REACH_REL = 1e-9
# samples of a path for the reach, besides a spline's knots and extremes
PATH_SAMPLES = 1000


def critical_points(path, centre=None, dims=None):
    """s where ‖x(s) − centre‖ may have a local maximum inside a spline piece (the roots of
    (x − centre)·x′), over the first ``dims`` coordinates (all by default); none for a path
    that is not a spline."""
    # a spline through waypoints; a pose path's spline of its positions
    spline = getattr(path, "_spline", None) or getattr(path, "_pos", None)
    if spline is None:
        return np.empty(0)
    c = np.array(spline.c[..., :dims])  # (4, pieces, dim), highest power first
    if centre is not None:
        c[3] -= np.asarray(centre, dtype=float)[: c.shape[-1]]  # each piece's constant term
    dc = c[:-1] * np.arange(3, 0, -1)[:, None, None]  # x′, degree 2
    prod = np.zeros((6,) + c.shape[1:2])
    for i in range(4):  # the coefficients of x·x′, degree 5
        for j in range(3):
            prod[5 - (3 - i) - (2 - j)] += (c[i] * dc[j]).sum(-1)
    from scipy.interpolate import PPoly

    roots = PPoly(prod, spline.x).roots(extrapolate=False)
    return roots[np.isfinite(roots)]


def digits_apart(a, b):
    """Format a and b with just enough digits to tell them apart."""
    for k in range(4, 18):
        ta, tb = f"{a:.{k}g}", f"{b:.{k}g}"
        if ta != tb:
            return ta, tb
    return ta, tb


def check_reach(robot, path, n=PATH_SAMPLES):
    """Refuse a path that leaves the robot's reach (when the robot states one).

    ‖x(s)‖ is checked at s = j/n and, for a spline path, at every knot and every critical
    point of ‖x(s)‖² inside its pieces (where the spline may bulge out between samples).
    A point up to ``REACH_REL`` of the reach beyond it counts as rounding. A robot that
    states an ``inner_reach`` (the smallest distance from joint 1's axis, the z axis, that its
    tool can have: a planar arm's from its base) has the path's distance from that axis
    checked the same way, from below. A robot with a
    ``check_reach(path)`` method of its own (an arm from URDF, whose reach is measured from
    its first joint) is checked by it instead, given ``n`` too where it takes it
    (``check_reach(path, n=...)``).

    >>> from rik import PlanarPendulum, make_path
    >>> try:
    ...     check_reach(PlanarPendulum(), make_path(1, center=(3.0, 0.0, 0.0), dim=2))
    ... except ReachError as exc:
    ...     print(exc)
    the path leaves the pendulum's reach at s = 0: (3.9, 0) is 3.9 from the base, the arm reaches 3
    """
    own = getattr(robot, "check_reach", None)
    if own is not None:
        import inspect

        try:  # a check of one's own may take the path only (or have no signature to read)
            inspect.signature(own).bind(path, n=n)
        except (TypeError, ValueError):
            own(path)
        else:
            own(path, n=n)
        return
    reach = getattr(robot, "reach", None)
    inner = getattr(robot, "inner_reach", 0.0)
    if reach is None and not inner:
        return
    knots = getattr(path, "knots", None)
    s = np.concatenate([np.arange(n + 1) / n, knots if knots is not None else [],
                        critical_points(path), critical_points(path, dims=2) if inner else []])
    s = np.unique(np.clip(s, 0.0, 1.0))
    x = path(s)

    def where(j):
        near = ""
        if knots is not None:
            near = f", near row {int(np.argmin(np.abs(knots - s[j]))) % (len(knots) - 1) + 1}"
        return f"s = {s[j]:.4g}{near}: ({', '.join(f'{v:.4g}' for v in x[j])})"

    if reach is not None:
        dist = np.linalg.norm(x, axis=1)
        out = np.flatnonzero(dist > reach * (1 + REACH_REL))
        if out.size:
            j = out[0]
            d_txt, r_txt = digits_apart(dist[j], reach)
            raise ReachError(f"the path leaves the {robot.name}'s reach at {where(j)} is {d_txt} "
                             f"from the base, the arm reaches {r_txt}")
    if inner:  # the hole round joint 1's axis (the base of a planar arm) the tool cannot enter
        axis = np.linalg.norm(x[:, :2], axis=1)
        out = np.flatnonzero(axis < inner * (1 - REACH_REL))
        if out.size:
            j = out[0]
            d_txt, r_txt = digits_apart(axis[j], inner)
            what = "the base" if x.shape[1] == 2 else "the z axis"
            raise ReachError(f"the path comes too near {what} for the {robot.name} at {where(j)} "
                             f"is {d_txt} from {what}, the arm keeps at least {r_txt} away")


START_TOL = 1e-6  # how close to x(0) a start rik finds lies (robot_start: or 0.1 of a smaller tol)


def start_on_path(robot, path, guess=None, options=None):
    """A configuration on x(0) (to START_TOL), by Newton from ``guess`` or the robot's neutral
    posture.

    With the paper's rounded q(0) as the guess this *snaps* it onto x(0).

    >>> st = paper_setup("pendulum", 1)
    >>> q = start_on_path(st.robot, st.path, guess=st.q0)
    >>> bool(np.linalg.norm(st.robot.fk(q) - st.path(0.0)) < START_TOL)
    True
    """
    from .newton import NewtonError, NewtonOptions, newton

    if guess is None:
        guess = getattr(robot, "neutral", np.zeros(robot.n_joints))
    guess = np.asarray(guess, dtype=float)
    opts = (options or NewtonOptions()).with_(tol=min((options or NewtonOptions()).tol, START_TOL))
    try:
        return newton(robot, guess, path(0.0), None, opts).q
    except NewtonError as err:
        raise ReachError(f"no start configuration found on x(0): {err}") from None


def robot_start(robot, path, tol=None) -> np.ndarray:
    """A start on x(0) for ``robot``: its own ``start_on(path)`` where it has one (an arm from
    URDF keeps it off its joint limits), else :func:`start_on_path` from its neutral posture.

    The start lies within START_TOL of x(0), or within a tenth of the Newton tolerance ``tol``
    a run will use where that is smaller (so that the run accepts it), but not nearer than
    twice the rounding of x(0)'s coordinates where ``tol`` leaves room for that (a tenth of a
    tolerance near the rounding is below what double precision reaches); a robot's own
    ``start_on`` is given it as ``start_on(path, tol=...)`` where it takes it."""
    from .newton import ROUNDING_STEPS, NewtonOptions

    near = START_TOL
    if tol is not None:
        rounding = ROUNDING_STEPS * np.finfo(float).eps * max(1.0, float(np.abs(path(0.0)).max()))
        near = min(START_TOL, max(0.1 * tol, min(2 * rounding, 0.5 * tol)))
    start_on = getattr(robot, "start_on", None)
    if start_on is None:
        return start_on_path(robot, path, options=NewtonOptions(tol=near))
    import inspect

    try:  # a start of one's own may take the path only (or have no signature to read)
        inspect.signature(start_on).bind(path, tol=near)
    except (TypeError, ValueError):
        return start_on(path)
    return start_on(path, tol=near)


def user_setup(robot, path, q0=None, tol=None) -> tuple[Setup, bool]:
    """A set-up for a user's path; q0 (radians) is found on x(0) when not given.

    The robot is checked first (:func:`rik.core.robots.check_robot`), then the path
    (:func:`rik.core.paths.check_path`, with the Newton tolerance ``tol`` if given, and
    :func:`check_reach`). Returns (setup, found) where found says whether
    q0 was computed here: by the robot's own ``start_on(path)`` where it has one (an arm from
    URDF keeps it off its joint limits), else by :func:`start_on_path`. The set-up keeps
    ``tol`` (``setup.tol``), and its ``solve`` runs with it.
    """
    if tol is not None:
        from .options import check_number

        check_number("user_setup", "tol", tol, low=0, low_open=True)
        tol = float(tol)
    check_robot(robot)  # a robot's own fault is named as its own, not as the path's
    check_path(robot, path, tol=tol)
    check_reach(robot, path)
    found = q0 is None
    if found:
        q0 = robot_start(robot, path, tol)
    else:  # n finite angles, as solve will want them (whether on x(0) is solve's to say)
        from .band import StartError, joint_angles

        q0 = joint_angles(q0, robot, StartError)
    return Setup(robot, path, np.asarray(q0, dtype=float), tol=tol), found
