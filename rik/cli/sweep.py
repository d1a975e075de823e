"""``python -m rik sweep placement | start | readings``: the sweeps, on Dask or inline."""
from __future__ import annotations

import contextlib
import logging
import math
import os
import sys
import warnings

from ..beyond.sweep import SweepWarning
from ..core.options import MAX_LEVELS
from ..beyond.placement import MAP_LEVELS, MAP_SIDE
from ..progress import Progress
from ..core.robots import make_robot
from .arguments import _check_local_workers, UsageError


SWEEPS = {  # kind -> (default --grid, default --levels); placement's is the book's map
    "placement": ("{0}x{0}".format(MAP_SIDE), MAP_LEVELS), "start": ("36", 5),
    "readings": (None, None)}

MAX_SWEEP_CELLS = 1_000_000  # a cell list beyond this would take gigabytes before any cell runs

def _sweep_grid(kind, text):
    """--grid as (columns, rows) for placement, (starts,) for start."""
    import re

    pattern, shape = (r"(\d+)x(\d+)", "NxM, e.g. 15x15") if kind == "placement" else (r"(\d+)", "N")
    match = re.fullmatch(pattern, text.strip().lower())
    if not match or min(int(g) for g in match.groups()) < 1:
        raise UsageError(f"--grid for sweep {kind} must be {shape} (positive), got {text!r}")
    return tuple(int(g) for g in match.groups())

def _check_sweep_args(args):
    """Refuse what a sweep kind does not read, before any cluster or file is touched."""

    grid, levels = SWEEPS[args.kind]
    if args.kind == "readings":
        for name in ("grid", "levels"):
            if getattr(args, name) is not None:
                raise UsageError(f"sweep readings runs the paper's set-ups; --{name} does not "
                                 "apply")
    elif args.robot is None:
        raise UsageError(f"sweep {args.kind} needs --robot")
    if args.kind == "start":
        robot = make_robot(args.robot)
        if robot.n_joints - robot.task_dim != 1:
            raise UsageError(f"sweep start follows the self-motion manifold of x(0), a curve only "
                             f"for one degree of redundancy; the {robot.name} has "
                             f"{robot.n_joints - robot.task_dim}")
    if args.levels is not None and not 1 <= args.levels <= MAX_LEVELS:
        raise UsageError(f"--levels must be between 1 and {MAX_LEVELS}, got {args.levels}")
    if args.scheduler is not None and not args.scheduler.strip():
        raise UsageError("--scheduler needs an address (host:port, tcp://host:port) or 'inline'")
    if args.workers is not None:
        if args.workers < 1:
            raise UsageError("--workers must be at least 1")
        if args.scheduler == "inline":
            raise UsageError("--workers sizes the local cluster; --scheduler inline runs the "
                             "cells here, one after another")
        if args.scheduler is not None:
            raise UsageError("--workers sizes the local cluster; a cluster at --scheduler has "
                             "its own workers")
        _check_local_workers(args.workers)
    args.grid = _sweep_grid(args.kind, grid if args.grid is None else args.grid) if grid else None
    args.levels = args.levels or levels
    if args.grid and math.prod(args.grid) > MAX_SWEEP_CELLS:
        raise UsageError(f"--grid {'x'.join(map(str, args.grid))} makes "
                         f"{math.prod(args.grid):,} cells, more than one sweep takes "
                         f"({MAX_SWEEP_CELLS:,}); split the grid into several sweeps")

def _run_placement(args, run):
    from .. import paper
    from ..beyond import placement
    from ..core.setups import PATH_SCALE

    robot = make_robot(args.robot)
    scale = PATH_SCALE.get(robot.name, 1.0)
    radius = scale * paper.PATH_RADIUS
    xs, ys = (placement.centres(robot, n, radius) for n in args.grid)
    return placement.sweep(robot, args.path or 1, xs, ys, radius=radius,
                           z=scale * paper.PATH_CENTER[2], levels=args.levels, **run)

def _run_start(args, run):
    from ..beyond.start import self_motion_curve, start_scan, starts_along
    from ..core.setups import paper_setup as setup_of

    st = setup_of(args.robot, args.path or 1)
    curve = self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=2.0)
    if args.grid[0] > len(curve):  # more would repeat starts, each computed again
        raise UsageError(f"--grid {args.grid[0]}: the self-motion curve of x(0), traced in "
                         f"steps of 2°, has {len(curve)} points; ask for at most that many")
    return start_scan(st.robot, st.path, starts_along(curve, args.grid[0]), args.levels, **run)

def _run_readings(args, run):
    from .. import paper
    from ..report.readings import reading_effects

    keys = [k for k in paper.SETUP_KEYS
            if args.robot in (None, k[0]) and args.path in (None, k[1])]
    if not keys:
        raise UsageError(f"the paper has no set-up {args.robot}, path {args.path}")
    return reading_effects(keys=keys, **run)

@contextlib.contextmanager
def _quiet_dask():
    """Dask's client logs tracebacks while it retries an external scheduler lost mid-sweep;
    the sweep's own error says in one line what was lost and what is in the file."""
    # importing distributed configures its loggers, some (distributed.client) with levels
    # of their own: import it first, then quieten them all
    with contextlib.suppress(ImportError):  # without Dask the sweep itself says why
        import distributed  # noqa: F401
    names = ["distributed"] + [n for n in logging.root.manager.loggerDict
                               if n.startswith("distributed.")]
    levels = {n: logging.getLogger(n).level for n in names}
    for n in names:
        logging.getLogger(n).setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        for n, level in levels.items():
            logging.getLogger(n).setLevel(level)

@contextlib.contextmanager
def _sweep_warnings_on_one_line(progress):
    """While the block runs, a SweepWarning prints as one line, ``rik: warning: ...``, on
    a line of its own (the progress line is cleared first; its clock draws it again)."""
    with warnings.catch_warnings():
        shown = warnings.showwarning

        def show(message, category, filename, lineno, file=None, line=None):
            if not issubclass(category, SweepWarning):
                return shown(message, category, filename, lineno, file, line)
            progress.clear()
            print(f"rik: warning: {message}", file=sys.stderr, flush=True)

        warnings.showwarning = show
        yield

def cmd_sweep(args):
    _check_sweep_args(args)
    runner = {"placement": _run_placement, "start": _run_start, "readings": _run_readings}
    # a local cluster is quiet already (rik.beyond.sweep.local_cluster); inline has no Dask
    external = args.scheduler not in (None, "inline")
    with _quiet_dask() if external else contextlib.nullcontext(), \
            Progress(f"sweep {args.kind}") as progress, _sweep_warnings_on_one_line(progress):
        run = {"out": args.out, "scheduler": args.scheduler, "workers": args.workers,
               "progress": progress}
        before = _file_state(args.out)
        try:
            df = runner[args.kind](args, run)
        except KeyboardInterrupt:
            progress.close()  # the line off the terminal, its clock stopped, before the words
            if args.out and os.path.exists(args.out):
                print(f"rik: the finished cells are in {args.out}; run the same command again "
                      "to compute the rest", file=sys.stderr)
            raise
    if not args.out:
        print(df.to_csv(index=False), end="")
        return
    if args.kind == "readings":  # the table of lengths (degrees), from the cells' file
        print(df.to_string(index=False, na_rep="stalls", float_format="{:.2f}".format))
    else:
        info = [("cells", len(df)), ("computed now", df.attrs["computed"]),
                ("taken from file", df.attrs["reused"])]
        info += [(status, n) for status, n in df["status"].value_counts(sort=False).items()]
        ok = df[df["status"] == "ok"]
        if len(ok):
            best = ok.loc[ok["length_deg"].idxmin()]
            where = (f"x = {best['x']:.3g}, y = {best['y']:.3g}" if args.kind == "placement"
                     else f"start {int(best['start'])}")
            info.append(("shortest [deg]", f"{best['length_deg']:.2f} at {where}"))
            # how far the loops stray from the path between nodes: large on a coarse grid
            info.append(("largest d, eq. (12)", f"{ok['max_mid_error'].max():.3g}"))
        for k, v in info:
            print(f"{k:>19}  {v}")
    # a file that held every cell already is only read (it may be one that cannot be written)
    done = "written" if _file_state(args.out) != before else "read, unchanged"
    print(f"{done:>19}  {args.out}")


def _file_state(name):
    """What tells whether a sweep changed its result file: (size, modification time), or
    None where there is no such file (yet)."""
    try:
        info = os.stat(name) if name else None
    except OSError:
        return None
    return info and (info.st_size, info.st_mtime_ns)
