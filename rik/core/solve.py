"""One entry point for every method: :func:`solve`."""
from __future__ import annotations

from ..beyond.optimal import optimal_loop
from .options import BandOptions, preset
from .rmp import rmp_tracker
from .robots import check_robot
from .scheme1 import scheme1
from .scheme2 import scheme2
from .tracker import pinv_tracker


def optimal(robot, path, q0, options, progress=None):
    """The loop of least energy, eq. (5), warm-started from Scheme 2 (see rik.optimal)."""
    return optimal_loop(robot, path, q0, options, progress=progress)


METHODS = {"pinv": pinv_tracker, "scheme1": scheme1, "scheme2": scheme2, "optimal": optimal,
           "rmp": rmp_tracker}


def solve(robot, path, q0, method="scheme2", variant="described", options: BandOptions | None = None,
          progress=None, q_ref=None, **changes):
    """Run ``method`` on a robot, a closed path and q(0).

    Methods: 'pinv' (the tracker of Section 3), 'scheme1', 'scheme2' (the elastic band),
    'optimal' (least energy, eq. (5), beyond the paper) and 'rmp' (a repetitive-motion
    tracker, beyond the paper).

    ``variant`` picks the preset ('described' or 'table', see :mod:`rik.options`);
    ``options`` replaces the preset entirely, and keyword ``changes`` override single fields
    (BandOptions or NewtonOptions names, e.g. ``decrease=0.25``). ``progress(done, total)`` is
    called as the run advances. Returns a :class:`rik.result.Loop`.

    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 2)
    >>> loop = solve(st.robot, st.path, st.q0, "scheme2", levels=4)
    >>> loop.n_points, loop.closed, loop.max_node_error < 1e-3
    (17, True, True)
    """
    check_robot(robot)
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    opts = options if options is not None else preset(variant, method)
    if changes:
        opts = opts.with_(**changes)
    extra = {} if q_ref is None else {"q_ref": q_ref}  # the 'rmp' tracker's attracting posture
    loop = METHODS[method](robot, path, q0, opts, progress=progress, **extra)
    loop.variant = variant if options is None else "custom"
    return loop
