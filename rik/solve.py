"""One entry point for every method: :func:`solve`."""
from __future__ import annotations

from .options import BandOptions, preset
from .scheme1 import scheme1
from .scheme2 import scheme2
from .tracker import pinv_tracker

METHODS = {"pinv": pinv_tracker, "scheme1": scheme1, "scheme2": scheme2}


def solve(robot, path, q0, method="scheme2", variant="described", options: BandOptions | None = None,
          progress=None, **changes):
    """Run ``method`` ('pinv', 'scheme1', 'scheme2') on a robot, a closed path and q(0).

    ``variant`` picks the preset ('described' or 'table', see :mod:`rik.options`);
    ``options`` replaces the preset entirely, and keyword ``changes`` override single fields
    (BandOptions or NewtonOptions names, e.g. ``decrease=0.25``). ``progress(done, total)`` is
    called as the run advances. Returns a :class:`rik.result.Loop`.

    >>> from rik.setups import paper_setup
    >>> st = paper_setup("pendulum", 2)
    >>> loop = solve(st.robot, st.path, st.q0, "scheme2", levels=4)
    >>> loop.n_points, loop.closed, loop.max_node_error < 1e-3
    (17, True, True)
    """
    if method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    opts = options if options is not None else preset(variant, method)
    if changes:
        opts = opts.with_(**changes)
    loop = METHODS[method](robot, path, q0, opts, progress=progress)
    loop.variant = variant if options is None else "custom"
    return loop
