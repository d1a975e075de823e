"""pink's differential inverse kinematics on rik's paths, for a side-by-side comparison.

pink (on Pinocchio) solves, at each step, the quadratic programme
min_v Σ_tasks ‖W (J v dt + α e)‖² + damping ‖v‖² subject to the joint limits, and integrates
q ← q ⊕ v dt. Here it follows rik's goals x(s_i), s_i = i/``grid``: at each goal it takes
steps (dt = 1, gain α = 1: a full Gauss-Newton step each) until rik's task distance falls below
``tol`` or the step is shorter than 1e-6 rad (with a posture task the QP settles on a
compromise between the tip and the posture, which may miss the goal), at most ``max_steps``
steps. The tasks are a
FrameTask on the tip (position cost 1 per metre; for a pose task, orientation cost ρ per
radian, the weighting of rik's pose distance) and, optionally, a PostureTask towards q(0) with
cost ``posture_cost`` per radian. The QP solver is daqp.
"""
from __future__ import annotations

import inspect

import numpy as np

from .. import paper
from ..core.band import joint_angles
from ..core.options import MAX_INTERVALS, PINV_GRID, OptionError, check_number
from ..core.result import LoopError, clock, make_loop
from ..core.robots import task_distance
from ..core.winding import joint_turns

from .urdf import LIMIT_SLACK

STALL = 1e-6  # rad: a QP step this short means pink has settled (on the goal or a compromise)


def as_urdf_robot(robot):
    """``robot`` itself if it comes from a URDF file, else the paper's robot from its URDF file.

    Only the paper's robots as printed have one: another arm (a pendulum with other links, a
    robot of one's own) is refused, since pink would follow the path with a different arm.
    """
    if hasattr(robot, "model") and hasattr(robot, "tip"):
        return robot
    from ..core.robots import PlanarPendulum, Puma
    from .sweep import robot_digest
    from .urdf import paper_urdf

    # the paper's robot is known by what it does (its links as a list, an array or a tuple
    # are the same arm), as a sweep's result file knows it
    if not any(type(robot) is cls and robot_digest(robot) == robot_digest(cls())
               for cls in (PlanarPendulum, Puma)):
        raise ValueError(f"pink needs an arm from a URDF file (rik.UrdfRobot); {robot!r} is "
                         "not one, nor the paper's pendulum or PUMA as printed")
    return paper_urdf(robot.name)


def _target(pin, robot, x):
    p = np.zeros(3)
    p[: min(3, len(x))] = x[:3]
    R = x[3:].reshape(3, 3) if robot.task == "pose" else np.eye(3)
    return pin.SE3(R, p)


def pink_loop(robot, path, q0, posture_cost=None, grid=PINV_GRID, tol=paper.NEWTON_TOL,
              max_steps=20, q_ref=None, progress=None):
    """Track the path with pink from q0; returns a :class:`rik.core.result.Loop` (method 'pink').

    ``posture_cost`` None (or 0) runs the FrameTask alone; a positive cost adds a PostureTask
    towards ``q_ref`` (q0 by default). The Loop's ``info`` records the posture cost, the QP
    steps taken and the goals left above ``tol``.

    The inputs are checked as :func:`rik.core.solve.solve` checks them: the path closed and
    finite (``PathError``), within the arm's reach (``ReachError``), q0 on x(0) within ``tol``
    (``StartError``); and q0 within the joint limits, since pink enforces them
    (:func:`pink_cycle`).

    On the paper's pendulum and Path 1, pink alone follows the path but does not come back
    to q(0); a posture task brings it back nearly, not exactly:

    >>> from rik import paper_setup
    >>> from rik.beyond.urdf import paper_urdf
    >>> st = paper_setup("pendulum", 1)
    >>> loop = pink_loop(paper_urdf("pendulum"), st.path, st.q0)
    >>> loop.closed, loop.closure_deg > 10, loop.max_node_error < st.tol
    (False, True, True)
    >>> loop = pink_loop(paper_urdf("pendulum"), st.path, st.q0, posture_cost=1e-2)
    >>> loop.closed, loop.closure_deg < 0.1, loop.info["goals_missed"]
    (False, True, 0)
    """
    from ..core.band import check_start
    from ..core.paths import FinitePath, check_path
    from ..core.setups import check_reach

    _check_settings(posture_cost, grid, tol, max_steps, q_ref)
    robot = as_urdf_robot(robot)
    check_path(robot, path, tol=tol)
    check_reach(robot, path)
    path = FinitePath(path)
    q0 = check_start(robot, path, q0, tol)
    return pink_cycle(robot, path, q0, posture_cost, grid, tol, max_steps, q_ref, progress)


def _check_settings(posture_cost, grid, tol, max_steps, q_ref=None):
    if posture_cost is not None:
        check_number("pink", "posture_cost", posture_cost, low=0)
    if q_ref is not None and not posture_cost:  # as rmp refuses a q_ref with gain 0
        raise OptionError(f"method 'pink' does not read 'q_ref': with posture_cost="
                          f"{posture_cost!r} there is no posture task to pull towards it")
    check_number("pink", "grid", grid, low=2, high=MAX_INTERVALS, integer=True)
    check_number("pink", "tol", tol, low=0, low_open=True)
    check_number("pink", "max_steps", max_steps, low=1, integer=True)


def pink_cycle(robot, path, q0, posture_cost=None, grid=PINV_GRID, tol=paper.NEWTON_TOL,
               max_steps=20, q_ref=None, progress=None):
    """:func:`pink_loop` without its checks of the path and of q0 on x(0): one cycle of
    :func:`rik.beyond.drift.repeat_path` starts where the last one ended, which pink may have
    left off x(0). q0 must still lie within the joint limits (``StartError``): pink keeps the
    joints within them and cannot start beyond them.

    A second cycle, from where the first ended:

    >>> from rik import paper_setup
    >>> from rik.beyond.urdf import paper_urdf
    >>> st, arm = paper_setup("pendulum", 1), paper_urdf("pendulum")
    >>> first = pink_cycle(arm, st.path, st.q0, posture_cost=1e-2)
    >>> second = pink_cycle(arm, st.path, first.q[-1], posture_cost=1e-2, q_ref=st.q0)
    >>> bool(np.allclose(second.q[0], first.q[-1])), second.info["goals_missed"]
    (True, 0)
    """
    import pinocchio as pin
    from pink import Configuration, solve_ik
    from pink.exceptions import NoSolutionFound
    from pink.tasks import FrameTask, PostureTask

    from ..core.band import StartError

    _check_settings(posture_cost, grid, tol, max_steps, q_ref)
    t0 = clock()
    robot = as_urdf_robot(robot)
    model = robot.model
    data = model.createData()
    q0 = joint_angles(q0, robot, StartError)
    beyond = robot.joints_beyond_limits(q0)
    if beyond:
        raise StartError(f"pink keeps the joints within their limits and cannot start beyond "
                         f"them: q0 takes {', '.join(beyond)} beyond "
                         f"{'its' if len(beyond) == 1 else 'their'} limits")
    conf = Configuration(model, data, robot.pinocchio_q(q0))
    frame = FrameTask(robot.tip, position_cost=1.0,
                      orientation_cost=robot.length_scale if robot.task == "pose" else 0.0)
    tasks = [frame]
    if posture_cost:
        posture = PostureTask(cost=float(posture_cost))
        posture.set_target(robot.pinocchio_q(q0 if q_ref is None else q_ref))
        tasks.append(posture)
    s = np.arange(grid + 1) / grid
    goals = path(s)
    q = np.empty((grid + 1, robot.n_joints))
    q[0] = q0
    steps, missed = 0, 0
    for i in range(1, grid + 1):
        frame.set_target(_target(pin, robot, goals[i]))
        for _ in range(max_steps):
            try:
                v = solve_ik(conf, tasks, 1.0, solver="daqp", safety_break=False)
            except NoSolutionFound:  # its QP is infeasible there: no loop, and say where
                raise LoopError(f"pink's QP has no solution on the way to the goal at s = "
                                f"{s[i]:.3g}{_at_limits(robot, s[:i], q[:i])}") from None
            conf.integrate_inplace(v, 1.0)
            steps += 1
            qi = robot.from_pinocchio_q(conf.q)
            if task_distance(robot, goals[i], robot.fk(qi)) < tol or np.linalg.norm(v) < STALL:
                break
        q[i] = robot.from_pinocchio_q(conf.q)
        missed += bool(task_distance(robot, goals[i], robot.fk(q[i])) >= tol)
        if progress and (i % 10 == 0 or i == grid):
            progress(i, grid)
    # the angle of a continuous joint is read back in (−π, π]: unwrap to a continuous trajectory
    cont = ~np.isfinite(robot.lower)
    q[:, cont] = np.unwrap(q[:, cont], axis=0)
    # its closure counts whole turns as closed, as the trackers' does (a path round the base)
    try:
        loop = make_loop(robot, path, s, q, method="pink", seconds=clock() - t0,
                         iterations=steps, fk_evals=0, winding=joint_turns(robot, q[0], q[-1]),
                         options={"grid": grid, "tol": tol, "max_steps": max_steps,
                                  "posture_cost": posture_cost or 0.0, "solver": "daqp"})
    except LoopError as exc:
        err = LoopError(f"{exc}{_at_limits(robot, s, q)}")
        err.hint = getattr(exc, "hint", None)  # the command line's remedy, if it names one
        raise err from None
    loop.info = {"posture_cost": float(posture_cost or 0.0), "qp_steps": steps,
                 "goals_missed": missed}
    return loop



# the settings a caller may change (drift refuses the others by name): pink_loop's keyword
# options, less the posture task's own (drift passes posture_cost and q_ref itself)
PINK_OPTIONS = frozenset(inspect.signature(pink_loop).parameters) - {
    "robot", "path", "q0", "posture_cost", "q_ref", "progress"}

def _at_limits(robot, s, q, margin=LIMIT_SLACK) -> str:
    """'; pink keeps the joints within their limits; at a limit: j1 (upper, from s = 0.8),
    ...' for every joint that reached one, in the order they did; '' when none did."""
    hits = []  # (first node at the limit, joint name, which limit)
    for j, name in enumerate(getattr(robot, "joint_names", ())):
        for bound, side, hit in ((robot.lower[j], "lower", q[:, j] <= robot.lower[j] + margin),
                                 (robot.upper[j], "upper", q[:, j] >= robot.upper[j] - margin)):
            if np.isfinite(bound) and hit.any():
                hits.append((int(np.argmax(hit)), name, side))
    if not hits:
        return ""
    named = ", ".join(f"{name} ({side}, from s = {s[i]:.3g})" for i, name, side in sorted(hits))
    return f"; pink keeps the joints within their limits; at a limit: {named}"
