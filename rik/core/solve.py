"""One entry point for every method: :func:`solve`, and the registry of methods."""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from .options import OPTIONS, MethodOptions, OptionError, PRESETS, method_options, preset
from .paths import FinitePath, check_path
from .rmp import rmp_tracker
from .robots import check_robot
from .scheme1 import scheme1
from .scheme2 import scheme2
from .setups import check_reach
from .tracker import pinv_tracker


@dataclass(frozen=True)
class Method:
    """A method of :func:`solve`: the function that runs it and the options class it reads."""

    run: object
    options: type


METHODS = {}
DEFAULT_VARIANT = "described"  # the preset of a run that names none


def register(name, run, options_class):
    """Make ``run(robot, path, q0, options, progress=None)`` available as ``solve(..., name)``.

    The core registers the paper's methods; extensions (e.g. :mod:`rik.beyond.optimal`) register
    theirs when imported, so the core never imports them.
    """
    METHODS[name] = Method(run, options_class)


for _name, _run in (("pinv", pinv_tracker), ("rmp", rmp_tracker), ("scheme1", scheme1),
                    ("scheme2", scheme2)):
    register(_name, _run, OPTIONS[_name])


def options_for(method, variant=None, options: MethodOptions | Mapping | None = None,
                **changes):
    """The options ``method`` runs with: ``options`` (the method's options class, or a dict of
    its options on top of the defaults) or the preset ``variant`` (by default 'described'),
    then ``changes``.

    An option the method does not read is an error that names the option and the method, and
    so is a ``variant`` together with ``options`` (which replace the preset).

    >>> options_for("scheme2", "table", levels=4).start, options_for("scheme2").levels
    ('q0', 8)
    """
    if not isinstance(method, str) or method not in METHODS:
        # pink is a tracker of another library, run by its own functions, not a method here
        hint = ("; pink runs through rik.beyond.pink_ik.pink_loop or rik.beyond.drift.repeat_path"
                if method == "pink" else "")
        raise OptionError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}{hint}")
    cls = METHODS[method].options
    if options is None:
        opts = preset(DEFAULT_VARIANT if variant is None else variant, method, cls)
    elif variant is not None:
        raise OptionError(f"options= replaces the preset, so variant={variant!r} would not be "
                          "read; give one of the two")
    else:
        opts = method_options(cls, options)
    if not changes:
        return opts
    try:
        return opts.with_(**changes)
    except OptionError as exc:
        sets = PRESETS.get(variant, {}).get(method) if options is None else None
        if not sets or not _accepted(cls, changes):
            raise  # not a consequence of what the preset sets
        told = ", ".join(f"{k}={v!r}" for k, v in sets.items())
        raise OptionError(f"{exc} (the preset {variant!r} sets {told})") from None


def _accepted(cls, changes) -> bool:
    """True when the method's default options take ``changes``."""
    try:
        cls().with_(**changes)
    except OptionError:
        return False
    return True


def solve(robot, path, q0, method="scheme2", variant=None, options=None, progress=None,
          **changes):
    """Run ``method`` on a robot, a closed path and q(0).

    Parameters
    ----------
    robot : Robot
        The arm (:class:`rik.core.robots.Robot`: a paper's robot, a URDF arm or one's own).
    path : callable
        A closed path x(s), s ∈ [0, 1].
    q0 : array (n,)
        The start configuration on x(0), radians.
    method : str
        'pinv' (the tracker of Section 3), 'scheme1', 'scheme2' (the elastic band), 'rmp' (a
        repetitive-motion tracker) and, with :mod:`rik.beyond` imported (``import rik`` does),
        'optimal' (least energy, eq. (5)).
    variant : str, optional
        The preset ('described', the default, or 'table', see :data:`rik.core.options.PRESETS`).
    options : MethodOptions or dict, optional
        Replaces the preset entirely; not with ``variant``. Either the method's own options
        class, or a dict of its options (as ``scipy.optimize.minimize`` takes them), applied
        to the defaults: ``loop.options`` of an earlier run gives that run's options back.
    progress : callable, optional
        ``progress(done, total)``, called as the run advances.
    **changes
        Single options of the method, e.g. ``levels=4`` or a Newton setting ``decrease=0.25``,
        applied on top of the preset or of ``options``; one the method does not read raises
        :class:`rik.core.options.OptionError`, as does a Newton setting named beside
        ``newton=``.

    Returns
    -------
    Loop

    Examples
    --------
    >>> from rik import paper_setup
    >>> st = paper_setup("pendulum", 2)
    >>> loop = solve(st.robot, st.path, st.q0, "scheme2", levels=4)
    >>> loop.n_points, loop.closed, loop.max_node_error < 1e-3
    (17, True, True)
    """
    check_robot(robot)
    opts = options_for(method, variant, options, **changes)
    check_path(robot, path, tol=opts.newton.tol)
    check_reach(robot, path)
    path = FinitePath(path)  # a NaN at a node check_path did not sample names its s
    loop = METHODS[method].run(robot, path, q0, opts, progress=progress)
    loop.variant = "custom" if options is not None else variant or DEFAULT_VARIANT
    return loop


__all__ = ["METHODS", "Method", "PRESETS", "options_for", "register", "solve"]
