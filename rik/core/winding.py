"""Paths that go round the base: the winding classes of a closed joint loop.

A revolute joint that turns once returns the arm to the same posture: a closed loop of such an
arm may end at q(0) + 2πk, k an integer per joint. When the path winds w times round the axis
of the first joint (fixed in the base), the loop the path suggests turns that joint w times;
where the arm cannot carry its tool round the axis otherwise, a loop forced back to q(0)
exactly would put the whole turn into one segment. The paper's paths do not go round the base,
so it never meets this (k = 0).

That turn is forced only when the arm cannot carry its tool round the axis otherwise. An arm
that can bring its tool onto the axis (the planar pendulum, whose links reach its base) may
also follow a path near the base with no joint turning, and that loop may be the shorter one:
on a circle of radius 0.5 round the pendulum's base the optimal loop is 360° long with the turn
and 214.6° without it. The closed methods therefore take ``winding`` ('best' by default:
:func:`least_energy_class` computes the classes of :func:`winding_classes`, the one the path
suggests, the one without the turn and, for a pose task where another joint's axis is more
nearly parallel to the winding axis than the last joint's, the one turning that joint back,
and keeps the lowest energy, eq. (5), within the joint limits first; 'path' the turn the
path suggests; 'none' no turn; or the class itself, whole turns per
joint). Other classes (two turns, a turn of yet another joint) are not searched, but may be
named.

A robot states the axis of its first joint as ``winding_axis = (origin, direction)``: a point
and a unit vector in the task frame (3-D), such that increasing q1 turns the tool positively
about ``direction``. Robots without it are treated as never winding. A robot whose winding
joint is not joint 1 (a URDF arm with a lift under its pan joint) names it,
``winding_joint``. For a pose task the tool's orientation must come back too, so a later joint
turns back as the arm goes round (:func:`loop_winding`, :func:`turning_back_joints`).
"""
from __future__ import annotations


import numpy as np

from .paths import PathError
from .robots import revolute_joints


def path_winding(robot, path, samples=4096) -> np.ndarray:
    """k (n,) integers: the turns of each joint that the closed path x(s) demands.

    The winding number w of the path about the first joint's axis (its projection on the
    plane normal to the axis, sampled at ``samples`` points) goes to joint 1; the others
    need none.

    Examples
    --------
    >>> import numpy as np
    >>> from rik import PlanarPendulum, path_from_points
    >>> t = np.linspace(0, 2 * np.pi, 13)[:-1]
    >>> around = path_from_points(np.c_[2 * np.cos(t), 2 * np.sin(t)], close=True)
    >>> path_winding(PlanarPendulum(), around).tolist()
    [1, 0, 0]
    """
    k = np.zeros(robot.n_joints, dtype=int)
    axis = getattr(robot, "winding_axis", None)
    if axis is None:
        return k
    origin, direction = (np.asarray(v, dtype=float) for v in axis)
    direction = direction / np.linalg.norm(direction)
    s = np.linspace(0.0, 1.0, samples + 1)
    pts = np.asarray(path(s), dtype=float)[:, :3]
    bad = np.flatnonzero(~np.isfinite(pts).all(axis=1))
    if bad.size:  # between the points the path's own check samples
        raise PathError(f"the path is not finite at s = {s[bad[0]]:.6g} ({pts[bad[0]].tolist()})")
    if pts.shape[1] == 2:
        pts = np.c_[pts, np.zeros(len(pts))]
    rel = pts - origin
    u = np.cross(direction, [1.0, 0.0, 0.0])
    if np.linalg.norm(u) < 1e-6:
        u = np.cross(direction, [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(direction, u)
    angle = np.unwrap(np.arctan2(rel @ v, rel @ u))
    k[getattr(robot, "winding_joint", 0)] = int(np.rint((angle[-1] - angle[0]) / (2 * np.pi)))
    return k


def loop_winding(robot, path, q0, winding="path") -> np.ndarray:
    """k (n,) integers: the turns of each joint of a closed loop from ``q0`` along ``path``,
    in the class ``winding`` names: zeros for 'none'; the class itself for a sequence of
    whole turns per joint (:func:`check_class`); for 'path' (and 'best', which
    :func:`least_energy_class` resolves before) as follows.

    For a position task, :func:`path_winding`'s. A pose task also fixes the tool's
    orientation, and a pose path's orientation does not wind (its waypoints stay within
    :data:`rik.beyond.posepath.CHART_LIMIT` of their mean orientation): when the winding
    joint turns w times, carrying the tool w times about its axis, the tool must turn back w
    times about that axis, relative to the arm. 'path' gives that turn to the last revolute
    joint, the one nearest the tool: it turns −w times, or +w times where its axis at ``q0``
    points against the winding axis.
    (Any single whole turn brings a tool's orientation back the same way, but the joint
    nearest the tool moves the tool's point the least as it turns.) Which joint can turn
    back depends on the arm and the tool's orientation; 'best' also tries another joint
    (:func:`turning_back_joints`). A loop in a class need not exist on every arm and path:
    a loop that cannot follow it is refused (:class:`rik.LoopError`), never returned.

    Examples
    --------
    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop_winding(st.robot, st.path, st.q0).tolist()
    [0, 0, 0]
    """
    if not isinstance(winding, str):
        return check_class(robot, winding)
    if winding == "none":
        return np.zeros(robot.n_joints, dtype=int)
    k = path_winding(robot, path)
    if getattr(robot, "task", None) != "pose" or not k.any():
        return k
    back = turning_back_joints(robot, q0)
    return _turned_back(robot, k, *back[0]) if back else k


def _turned_back(robot, k, joint, sign) -> np.ndarray:
    """k with ``joint`` turning back the winding joint's turns (sign: its axis along the
    winding axis, +1, or against it, −1)."""
    k = k.copy()
    k[joint] = -sign * k[getattr(robot, "winding_joint", 0)]
    return k


def check_class(robot, k) -> np.ndarray:
    """k as an integer array: one whole number of turns per joint, none on a sliding joint;
    :class:`rik.core.options.OptionError` otherwise.

    >>> from rik import PlanarPendulum
    >>> check_class(PlanarPendulum(), (1, 0, 0)).tolist()
    [1, 0, 0]
    """
    from .options import OptionError

    k = np.asarray(k)
    if k.shape != (robot.n_joints,):
        raise OptionError(f"winding {k.tolist()} gives {k.size} turns; the {robot.name} has "
                          f"{robot.n_joints} joints")
    slides = [i for i, turns in enumerate(revolute_joints(robot)) if not turns and k[i]]
    if slides:
        names = getattr(robot, "joint_names", None)
        joint = names[slides[0]] if names else f"joint {slides[0] + 1}"
        raise OptionError(f"winding {k.tolist()} turns {joint}, which slides")
    return k.astype(int)


# two joints whose axes' cosines with the winding axis differ this little in size are equally
# parallel to it
PARALLEL_TIE = 1e-6


def turning_back_joints(robot, q0) -> list:
    """[(j, sign)]: the revolute joints after the winding joint that :func:`loop_winding`'s
    classes turn back for a pose task, sign +1 or −1 as the joint's axis at ``q0`` points
    with or against the winding axis (a square axis by its rounding); empty when no revolute
    joint follows the winding joint.

    First the joint nearest the tool, the class 'path' names. Then, when it is another
    joint, the one whose axis is the most nearly parallel to the winding axis (the cosine of
    the angle between them the largest in size; the one nearest the tool among cosines
    within PARALLEL_TIE), which 'best' tries too: a joint about the winding axis turns the
    tool about it directly. Neither is right on every arm. On a UR5-like arm on a vertical
    rail, tool pointing exactly down, the last wrist joint's axis is horizontal and no loop
    turns it back, while the wrist joint before it, about the vertical, does; with the tool
    tilted a little off the vertical it can be the other way round.

    Examples
    --------
    >>> from rik.beyond.urdf import PANDA_READY, UrdfRobot, data_file
    >>> panda = UrdfRobot.from_urdf(data_file("panda.urdf"), "panda_hand_tcp", "pose")
    >>> turning_back_joints(panda, PANDA_READY)  # the flange's joint, its axis pointing down
    [(6, -1)]
    """
    j = getattr(robot, "winding_joint", 0)
    turning = revolute_joints(robot)
    after = [i for i in range(j + 1, robot.n_joints) if turning[i]]
    if not after or getattr(robot, "winding_axis", None) is None:
        return []
    direction = np.asarray(robot.winding_axis[1], dtype=float)
    direction = direction / np.linalg.norm(direction)
    along = robot.joint_frames(np.asarray(q0, dtype=float))[1][after] @ direction
    sign = [-1 if a < 0 else 1 for a in along]
    most = np.abs(along).max()
    i = max(i for i in range(len(after)) if abs(along[i]) >= most - PARALLEL_TIE)
    joints = [(after[-1], sign[-1])]
    if i != len(after) - 1:
        joints.append((after[i], sign[i]))
    return joints


def winding_classes(robot, path, q0) -> list:
    """[k]: the classes ``winding='best'`` computes on a path round the base, in order: the
    class 'path' names (:func:`loop_winding`); for a pose task, the class turning back the
    other joint of :func:`turning_back_joints`, when there is one; and no turn (zeros). On a
    path that does not go round the base, [zeros]. :func:`rik.beyond.urdf.arm_start` moves
    each joint these classes turn by whole turns, where one does, to leave its turn room
    within the joint limits.

    >>> from rik import PlanarPendulum, make_path
    >>> from rik.core.setups import start_on_path
    >>> ring = make_path(1, center=(0.0, 0.0, 0.0), radius=1.5, dim=2)  # round the base
    >>> arm = PlanarPendulum()
    >>> [k.tolist() for k in winding_classes(arm, ring, start_on_path(arm, ring))]
    [[1, 0, 0], [0, 0, 0]]
    """
    k = path_winding(robot, path)
    none = np.zeros(robot.n_joints, dtype=int)
    if not k.any():
        return [none]
    classes = [loop_winding(robot, path, q0, "path")]
    if getattr(robot, "task", None) == "pose":
        classes += [_turned_back(robot, k, *joint) for joint in turning_back_joints(robot, q0)[1:]]
    return classes + [none]


def least_energy_class(run, robot, path, q0, options, fails=(), progress=None):
    """``run(options, progress)`` in the winding class ``options.winding`` names; for 'best'
    on a path round the base, in each class of :func:`winding_classes`, keeping the loop of
    lowest energy, eq. (5), among those within the joint limits where there are any.
    ``progress(done, total)`` sees the runs as one, each its share in turn, and ends at
    total.

    ``run`` is a closed method on the robot, path and q(0) = ``q0`` (Scheme 1, Scheme 2, the
    optimal loop). A class whose loop fails (a LoopError, NewtonError or OptionError, or one of
    ``fails``: it cannot follow the path in that class) is left out;
    when all fail, the error of the 'path' class is raised. On an arm with joint limits, a
    loop within them is kept before one beyond them (which the arm cannot follow), whatever
    their energies. The loop keeps ``winding='best'`` in its options, its ``seconds`` are
    those of the whole search, and ``info['winding_classes']`` records each class tried: its
    k, energy, whether it goes beyond the limits and seconds, or why it failed. Only the
    joints' energy and limits decide: terms of f (an obstacle penalty, say) are not weighed,
    so a class that keeps clear of an obstacle may lose to a shorter one that does not; pass
    ``winding='path'``, ``'none'`` or the class itself to choose.

    On a ring round the base, the pendulum's loop that turns its first joint once (energy
    (2π)²: that joint alone moves, at a constant rate) is kept; the loop without a turn fails:

    >>> from rik import PlanarPendulum, make_path
    >>> from rik.core.options import Scheme2Options
    >>> from rik.core.scheme2 import scheme2
    >>> from rik.core.setups import start_on_path
    >>> ring = make_path(1, center=(0.0, 0.0, 0.0), radius=1.5, dim=2)
    >>> arm = PlanarPendulum()
    >>> q0 = start_on_path(arm, ring)
    >>> run = lambda options, progress: scheme2(arm, ring, q0, options, progress)
    >>> loop = least_energy_class(run, arm, ring, q0, Scheme2Options(levels=4, winding="best"))
    >>> loop.winding, round(loop.energy / (2 * np.pi) ** 2, 6)
    ((1, 0, 0), 1.0)
    >>> [("error" in c) for c in loop.info["winding_classes"]]
    [False, True]
    """
    from .newton import NewtonError
    from .options import OptionError
    from .result import LoopError, clock

    if options.winding != "best":
        return run(options, progress)
    k = path_winding(robot, path)
    if not k.any():  # the paper's paths: one class, k = 0
        loop = run(options.with_(winding="path"), progress)
        loop.options["winding"] = "best"
        return loop
    if getattr(robot, "task", None) == "pose":  # q0 checked first, as the runs check it
        from .band import check_start

        q0 = check_start(robot, path, q0, options.newton.tol)
    classes = ["path"] + [tuple(c.tolist()) for c in winding_classes(robot, path, q0)[1:-1]]
    classes.append("none")
    loops, tried, first_error = [], [], None
    t0 = clock()
    total_seen = [0]  # a run's total, for the search's last report
    for i, winding in enumerate(classes):
        t = clock()

        def part(done, total, i=i):  # each run's progress, shown as its share of the search's
            total_seen[0] = total
            progress(i * total + done, len(classes) * total)

        try:
            loop = run(options.with_(winding=winding), part if progress else None)
        # a NodeError is a NewtonError; an OptionError may hold for one class only (a delta
        # that the first loop of the class without a turn, q(0) alone, already meets)
        except (LoopError, NewtonError, OptionError, *fails) as exc:
            first_error = first_error or exc
            tried.append({"winding": _label(winding), "error": str(exc),
                          "seconds": clock() - t})
            continue
        loops.append((_beyond_limits(robot, loop), loop.energy, len(loops), loop))
        tried.append({"winding": _label(winding), "k": list(loop.winding),
                      "energy": loop.energy, "beyond_limits": loops[-1][0],
                      "seconds": loop.seconds})
    if not loops:
        raise first_error
    if progress and total_seen[0]:  # a class that failed left its share short: the search is done
        progress(len(classes) * total_seen[0], len(classes) * total_seen[0])
    # a loop the arm can follow, within its joint limits, before one it cannot
    best = min(loops)[-1]
    best.options["winding"] = "best"
    best.info = {**best.info, "winding_classes": tried}
    best.seconds = clock() - t0  # the search's: all classes were computed
    return best


def _beyond_limits(robot, loop) -> bool:
    """Whether the loop takes a joint beyond its limits (robots without limits: never)."""
    if not callable(getattr(robot, "limit_violation", None)):
        return False
    excess = robot.limit_violation(loop.q)
    return bool(excess["deg"] > 0 or (excess.get("m") or 0.0) > 0)


def _label(winding):
    return winding if isinstance(winding, str) else list(winding)


def winding_offset(k) -> np.ndarray:
    """2πk, the joint offset between q(s_max) and q(0) of a closed loop (radians)."""
    return 2 * np.pi * np.asarray(k, dtype=float)


def joint_turns(robot, q_start, q_end) -> np.ndarray:
    """The whole turns k between two configurations of the same posture (revolute joints)."""
    turns = np.rint((np.asarray(q_end) - np.asarray(q_start)) / (2 * np.pi)).astype(int)
    return np.where(revolute_joints(robot), turns, 0)


def one_turn_class(robot, options, winding) -> tuple | None:
    """The winding class that turns the winding joint once (a tuple of turns per joint), to
    name where a loop planned without whole turns fails or leaves the joint limits; None
    where no such class applies.

    It applies to a robot that states no ``winding_axis`` (a slide across its first revolute
    joint's axis, say: rik then plans its loops without whole turns), a method that reads the
    option ``winding`` (its recorded ``options`` hold it) and does not start every node at
    q(0) (``start='q0'``: the nodes near s = 1 cannot turn on), a loop of the class none, a
    position task (a pose loop that turns the joint must turn the tool back too) and a
    winding joint that turns (an arm of slides has none) through a whole turn within its
    limits (``lower``, ``upper``, where the robot has them).

    >>> from rik import PlanarPendulum
    >>> class NoAxis(PlanarPendulum):
    ...     winding_axis = None
    >>> one_turn_class(NoAxis(), {"winding": "best"}, (0, 0, 0))
    (1, 0, 0)
    >>> one_turn_class(PlanarPendulum(), {"winding": "best"}, (0, 0, 0)) is None
    True
    """
    j = getattr(robot, "winding_joint", 0)
    if ("winding" not in options or options.get("start") == "q0"
            or getattr(robot, "winding_axis", None) is not None
            or any(winding) or getattr(robot, "task", None) == "pose"
            or not revolute_joints(robot)[j]):
        return None
    lower, upper = getattr(robot, "lower", None), getattr(robot, "upper", None)
    if lower is not None and upper is not None and not upper[j] - lower[j] >= 2 * np.pi:
        return None  # (an infinite range, a continuous joint's, turns)
    turns = [0] * robot.n_joints
    turns[j] = 1
    return tuple(turns)


def turn_words(robot, turns) -> tuple[str, str]:
    """(the name of the joint a class of :func:`one_turn_class` turns, the class on the
    command line: ``--set winding=[...]``)."""
    import json

    j = next(i for i, t in enumerate(turns) if t)
    names = getattr(robot, "joint_names", None)
    return (names[j] if names else f"joint {j + 1}",
            f"--set winding={json.dumps(list(turns), separators=(',', ':'))}")
