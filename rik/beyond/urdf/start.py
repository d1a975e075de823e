"""The start of a URDF arm's loop: a configuration on x(0) that keeps off the joint limits,
with room for the turns a path round the base makes."""
from __future__ import annotations

import contextlib
from dataclasses import replace

from typing import TYPE_CHECKING

import numpy as np

from .robot import limit_excess

if TYPE_CHECKING:
    from .robot import UrdfRobot

def arm_start(robot: UrdfRobot, path, guess=None, margin=None, tol=None) -> np.ndarray:
    """A configuration on x(0) (to ``tol``, by default :data:`rik.core.setups.START_TOL`) by
    Newton from ``guess`` (the robot's neutral posture by
    default), optimising a :class:`rik.beyond.limits.JointLimitTerm` (with ``margin``, by
    default the term's own) in the null space so that the start keeps off the joint limits
    where it can. Should it land beyond them, Newton
    starts again (up to START_RETRIES times) from that posture pulled 10 % of each range
    inside; from the neutral posture, it then tries the middle of every range too, and then
    START_SAMPLES postures drawn within the ranges (the same ones on every run), keeping the
    start least beyond them. A start that stays beyond them is returned all the same
    (:meth:`UrdfRobot.joints_beyond_limits` names the joints). On a path round the base, the
    joints the loop turns are moved by whole turns to leave the loop room for them; where no
    whole turn does for the class winding='path' names, the search runs again with its joints'
    limits narrowed by their turns (another posture on x(0)), and its start is kept if its loop
    goes less far beyond them.

    >>> import numpy as np
    >>> from rik import make_path
    >>> from rik.beyond.urdf import panda
    >>> arm = panda()
    >>> ring = make_path(1, center=(0.4, 0.0, 0.5), radius=0.1)
    >>> q0 = arm_start(arm, ring)
    >>> bool(np.linalg.norm(arm.fk(q0) - ring(0.0)) < 1e-6), arm.joints_beyond_limits(q0)
    (True, ())
    """
    from ...core.setups import START_TOL, ReachError

    tol = START_TOL if tol is None else tol
    q0 = _room_for_the_turns(robot, path, _start_on_x0(robot, path, guess, margin, tol))
    if guess is None and _turns_excess(robot, path, q0) > 0:
        # No whole turn of the winding joint makes room for the loop's turn from this start,
        # but another posture on x(0) may (the arm reaching over from the other side, say):
        # look for a start again with that joint's limits narrowed by the turn it makes.
        narrowed = _narrowed_for_the_turns(robot, path, q0)
        if narrowed is not None:
            with contextlib.suppress(ReachError):
                q = _room_for_the_turns(robot, path, _start_on_x0(narrowed, path, None, margin,
                                                                    tol))
                if (_worst_excess(robot, q) <= _worst_excess(robot, q0)
                        and _turns_excess(robot, path, q) < _turns_excess(robot, path, q0)):
                    q0 = q
    return q0


def _start_on_x0(robot, path, guess, margin, tol):
    """arm_start's search on x(0), before the room for the turns."""
    from ...core.newton import NewtonError, NewtonOptions, newton
    from ...core.setups import ReachError
    from ..limits import JointLimitTerm, TermQuality

    quality = TermQuality([JointLimitTerm(robot, **({} if margin is None else {"margin": margin}))])

    def start_from(q, step=None):
        options = NewtonOptions(tol=tol, **({} if step is None else {"step": step}))
        try:
            q = newton(robot, q, path(0.0), quality, options).q
        except NewtonError as err:
            raise ReachError(f"no start configuration found on x(0): {err}") from None
        # The null-space term pulls towards the limits' inside only as far as the task leaves
        # room near where Newton lands: from a posture at a limit (Pinocchio's zero, clipped)
        # it may land beyond them. Then start again from that posture pulled inside.
        for _ in range(START_RETRIES):
            if not robot.joints_beyond_limits(q):
                break
            try:
                again = newton(robot, np.clip(q, robot.lower + inside, robot.upper - inside),
                               path(0.0), quality, options).q
            except NewtonError:
                break
            if _worst_excess(robot, again) >= _worst_excess(robot, q):
                break
            q = again
        return q

    span = np.where(np.isfinite(robot.upper - robot.lower), robot.upper - robot.lower, 0.0)
    inside = 0.1 * span
    q0 = start_from(np.asarray(robot.neutral if guess is None else guess, dtype=float))
    if guess is None and robot.joints_beyond_limits(q0):
        # from the middle of every range, then from postures drawn within the ranges
        rng = np.random.default_rng(0)
        draws = [0.5 * np.ones(robot.n_joints)] + [0.1 + 0.8 * rng.random(robot.n_joints)
                                                   for _ in range(START_SAMPLES)]
        for k, fraction in enumerate(draws):
            with contextlib.suppress(ReachError):
                q = start_from(np.where(span > 0, robot.lower + fraction * span, robot.neutral),
                               step=None if k == 0 else SAMPLE_STEP)
                if _worst_excess(robot, q) < _worst_excess(robot, q0):
                    q0 = q
            if not robot.joints_beyond_limits(q0):
                break
    return q0


START_RETRIES = 3  # arm_start's new starts from inside the limits (one sufficed on the Panda)
START_SAMPLES = 16  # arm_start's starts drawn within the limits, when the others stay beyond
# Newton's largest step from a drawn start: such a start is far from x(0), and the paper's
# 0.5° would take hundreds of steps to get there
SAMPLE_STEP = float(np.deg2rad(5.0))


def _worst_excess(robot, q) -> float:
    return float(limit_excess(q, robot.lower, robot.upper).max())


def _turns(robot, path, q0, every=True) -> np.ndarray:
    """Whole turns per joint that a loop from q0 may make: each joint's turn in any class that
    winding='best' computes (:func:`rik.core.winding.winding_classes`; the classes turn back
    different joints, and share the winding joint's turn), or (``every=False``) in the class
    'path' names."""
    from ...core.winding import loop_winding, winding_classes

    k = np.zeros(robot.n_joints, dtype=int)
    if not robot.winding_axis:
        return k
    if not every:
        return loop_winding(robot, path, q0)
    for c in winding_classes(robot, path, q0):
        k = np.where(k == 0, c, k)
    return k


def _turn_spans(robot, path, q0):
    """(j, lowest, highest) per joint j that the loop from q0 turns in the class 'path' names:
    the values it covers. The second search of :func:`arm_start` is for that class: narrowed
    for every class's turns, it found starts whose loops went further beyond the limits (a
    7-joint arm with narrow limits on its flange's joint); the others get whole turns of
    room only."""
    k = _turns(robot, path, q0, every=False)
    return [(j, q0[j] + min(0.0, 2 * np.pi * k[j]), q0[j] + max(0.0, 2 * np.pi * k[j]))
            for j in np.flatnonzero(k)]


def _turns_excess(robot, path, q0) -> float:
    """How far the turns of the loop from q0 go beyond their joints' limits (0: within)."""
    return max([max(robot.lower[j] - low, high - robot.upper[j], 0.0)
                for j, low, high in _turn_spans(robot, path, q0)], default=0.0)


def _narrowed_for_the_turns(robot, path, q0):
    """The robot with each turning joint's limits narrowed by its turn, so that a start within
    them leaves the loop room for the turn; None when some range cannot hold its turn. Its
    neutral posture, where the search starts, is brought within the narrowed limits (as
    from_urdf clips it to the limits): from outside them, the limit term's steep pull made
    Newton fail, and the search with it."""
    lower, upper = robot.lower.copy(), robot.upper.copy()
    for j, low, high in _turn_spans(robot, path, q0):
        lower[j] += q0[j] - low
        upper[j] -= high - q0[j]
        if not lower[j] < upper[j]:
            return None
    return replace(robot, lower=lower, upper=upper, neutral=np.clip(robot.neutral, lower, upper))


def _room_for_the_turns(robot, path, q0):
    """q0 with each joint that the loop turns moved by whole turns (the same posture) so that
    the loop, from q0 to q0 + 2πk, stays within that joint's limits, if some whole turn
    allows it (the turns of every class winding='best' computes: the winding joint, and for a
    pose task the joints that may turn back)."""
    k = _turns(robot, path, q0)
    q, turn = q0.copy(), 2 * np.pi
    for j in np.flatnonzero(k):
        low, high = robot.lower[j], robot.upper[j]
        if not (np.isfinite(low) and np.isfinite(high)):
            continue
        span = sorted((0.0, turn * k[j]))  # the loop covers q0[j] + [span]
        # whole turns m with low <= q0 + m·2π + span[0] and q0 + m·2π + span[1] <= high
        fits = [m for m in range(int(np.floor((low - q0[j] - span[0]) / turn)) - 1,
                                 int(np.ceil((high - q0[j] - span[1]) / turn)) + 2)
                if low <= q0[j] + m * turn + span[0] and q0[j] + m * turn + span[1] <= high]
        if fits:  # otherwise no whole turn makes room: the loop's limit excess will say so
            q[j] += turn * min(fits, key=abs)
    return q
