"""A local tracker that pulls back towards q(0): the repetitive-motion scheme of Zhang et al.

It minimises ½‖q̇ + κ(q − q(0))‖² subject to J q̇ = ẋ, whose closed form

    q̇ = J#ẋ − κ (I − J#J)(q − q(0))

pulls the configuration back towards q(0) inside the null space while the tool follows the
path. It does not close the loop: a strong enough gain κ holds the gap to q(0) at a small
constant cycle after cycle, where the pseudo-inverse tracker drifts; a weak one lets the
posture slide away along the self-motion manifold (the book's chapter 7 measures both).
"""
from __future__ import annotations

import numpy as np

from .band import check_start
from .newton import null_space_step, pseudo_inverse, range_step
from .robots import task_error
from .options import OptionError, RmpOptions, method_options
from .tracker import track


def rmp_tracker(robot, path, q0, options: RmpOptions = RmpOptions(), progress=None):
    """Track x(s) with the repetitive-motion scheme; ``options.gain`` is κ (per unit of s).

    Each goal x(s_i), s_i = i/``grid``, gets one Euler step of the closed form above with
    Δs = 1/grid (the predictor), after which plain Newton steps (eq. 6, ξ₂ = 0) bring the tool
    within the Newton tolerance (the corrector). ``options.q_ref`` is the configuration it is
    pulled towards, q(0) of the first cycle by default.

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 1)
    >>> loop = rmp_tracker(st.robot, st.path, st.q0)
    >>> loop.n_points, loop.closure_deg < 34.0
    (201, True)
    """
    options = method_options(RmpOptions, options)
    # q(0) is checked before it serves as q_ref (track checks it again, at no cost that counts)
    q0 = check_start(robot, path, q0, options.newton.tol)
    q_ref = np.asarray(q0 if options.q_ref is None else options.q_ref, dtype=float)
    if q_ref.shape != (robot.n_joints,):
        raise OptionError(f"rmp: q_ref needs {robot.n_joints} joint angles for the "
                          f"{robot.name}, got {len(q_ref)}")
    ds = 1.0 / options.grid
    nw = options.newton

    def predictor(q, i, s, goal):
        # the closed form above: eq. (14)'s step to the goal, and eq. (15)'s null-space step
        # for f = ½‖q − q_ref‖² (∂f/∂q = q − q_ref) scaled by κΔs
        J = robot.jacobian(q)
        Jp, _ = pseudo_inverse(J, nw.singular_threshold, nw.damping)
        to_goal = range_step(Jp, task_error(robot, goal, robot.fk(q)))
        return q + to_goal + options.gain * ds * null_space_step(J, Jp, q - q_ref)

    return track(robot, path, q0, options, "rmp", predictor, progress)
