"""Command line: ``python -m rik solve | drift | sweep | bench``.

Errors in what the user gave (files, numbers, options) end the program with status 2 and one
line on stderr; results go to stdout (``--json`` keeps stdout to one JSON document).
"""
from __future__ import annotations

import argparse
import contextlib
import json
import logging
import math
import os
import sys
import warnings

import numpy as np

from .beyond.drift import MAX_CYCLES
from .core.band import StartError
from .core.newton import NewtonError, NewtonOptions
from .beyond.optimal import OptimalError
from .beyond.sweep import SweepError, SweepWarning
from .core.options import MAX_LEVELS, RmpOptions
from .core.options import VARIANTS
from .core.paths import PathError, parse_number, path_from_csv_rows, read_csv_rows
from .core.result import LoopError
from .progress import Progress
from .core.robots import ROBOTS, make_robot, revolute_joints
from .core.setups import ReachError, paper_setup, user_setup
from .core.solve import DEFAULT_VARIANT, METHODS, solve


class UsageError(Exception):
    """A problem with the user's input: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        # no abbreviations: '--q -20,...' would slip past the negative-angle handling of --q0
        super().__init__(*args, **{"allow_abbrev": False, **kwargs})

    def error(self, message):  # one line instead of argparse's usage block
        raise UsageError(message)


def _check_local_workers(n):
    """UsageError for a --workers that a local cluster on this machine does not start."""
    from .beyond.sweep import WORKERS_PER_CORE

    cores = os.cpu_count() or 1
    if n > WORKERS_PER_CORE * cores:
        raise UsageError(f"--workers {n}: a local cluster starts at most "
                         f"{WORKERS_PER_CORE * cores} processes on these {cores} cores "
                         f"({WORKERS_PER_CORE} per core); for more, start a Dask cluster and "
                         "give --scheduler its address")


def _shown(robot, q) -> np.ndarray:
    """Joint values as the command line reads and writes them: degrees for a revolute joint,
    metres (as they are) for a prismatic one."""
    return np.where(revolute_joints(robot), np.rad2deg(q), q)


def _format_q(robot, q) -> str:
    """'1.00, 2.00' (degrees), with ' m' after a prismatic joint's metres; a value that
    rounds to zero prints as 0.00, not -0.00."""
    return ", ".join(f"{round(v, 2) + 0.0:.2f}" if rev else f"{round(v, 4) + 0.0:.4f} m"
                     for v, rev in zip(_shown(robot, q), revolute_joints(robot)))


def _units(robot) -> str:
    return "deg" if revolute_joints(robot).all() else "deg, m"


def _parse_q0(text, robot):
    """--q0 as radians (and metres for a prismatic joint), read as degrees (and metres)."""
    n, turning = robot.n_joints, revolute_joints(robot).all()
    what, unit = (("angles", "degrees") if turning else
                  ("values", "numbers (degrees for revolute joints, metres for prismatic ones)"))
    fields = [f.strip() for f in text.split(",")]
    if "" in fields:
        raise UsageError(f"--q0 has an empty field: {text!r}; give {n} comma-separated {what}")
    try:  # not '1_0' (10 to float) nor '37.9 3': typos, not numbers
        values = np.array([parse_number(v) for v in fields])
    except ValueError:
        raise UsageError(f"--q0 must be comma-separated {unit}, got {text!r}") from None
    if len(values) != n:
        raise UsageError(f"--q0 needs {n} {what} for this robot, got {len(values)}")
    if not np.all(np.isfinite(values)):
        raise UsageError(f"--q0 has a NaN or infinite {what[:-1]}: {text!r}")
    return np.where(revolute_joints(robot), np.deg2rad(values), values)


def _finite(name, minimum=None):
    """An argparse type: a finite float (not NaN or inf), at least ``minimum``."""
    def parse(text):
        try:
            value = parse_number(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
        if minimum is not None and value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum:g}, got {text!r}")
        return value
    parse.__name__ = name
    return parse


def _check_args(args):
    """What argparse cannot say: empty values, options that would be silently ignored."""
    for name in ("q0", "out", "path_file", "methods"):
        if getattr(args, name, None) == "":
            raise UsageError(f"--{name.replace('_', '-')} needs a value, got an empty string")
    if args.command in ("solve", "drift") and args.path is None:
        args.path = 1  # not argparse's default: '--path 1 --path-file F' must be refused
    out = getattr(args, "out", None)
    if out:  # before the run, not after it
        why = ("is a folder" if os.path.isdir(out) else
               None if os.path.isdir(os.path.dirname(out) or ".") else "No such file or directory")
        if why:
            raise UsageError(f"--out {out}: cannot write the file ({why})")
        for name in ("path_file", "urdf"):  # the loop written over its own input
            given = getattr(args, name, None)
            if given and _same_regular_file(out, given):
                raise UsageError(f"--out {out} is the --{name.replace('_', '-')} it reads; "
                                 "write the loop to another file")
    if getattr(args, "close", False) and not args.path_file:
        raise UsageError("--close joins the ends of a --path-file; the paper's paths are closed")
    repeat = getattr(args, "repeat", None)
    if repeat is not None and not 1 <= repeat <= MAX_REPEAT:
        raise UsageError(f"--repeat must lie in 1..{MAX_REPEAT}, got {repeat}")
    if args.command == "bench" and args.workers is not None:
        if args.workers < 1:
            raise UsageError("--workers must be at least 1")
        _check_local_workers(args.workers)
    cycles = getattr(args, "cycles", 1)
    if cycles < 1 or cycles > MAX_CYCLES:
        raise UsageError(f"--cycles must lie in 1..{MAX_CYCLES}, got {cycles}")


def _same_regular_file(a, b) -> bool:
    """Whether a and b name one regular file (not a terminal both /dev/stdin and /dev/stdout
    may be)."""
    import stat

    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return False
    return stat.S_ISREG(sa.st_mode) and os.path.samestat(sa, sb)


# bench --repeat: a median of more runs moves by less than the machine's noise; a slip
# (1000 for 10) would run for hours
MAX_REPEAT = 100

ARM_ROBOTS = ("panda",)  # shipped URDF models (rik/data)


def _arm_robot(args):
    """The URDF robot that --urdf/--tip or --robot panda asks for, or None for the paper's."""
    if args.urdf is None and args.robot not in ARM_ROBOTS:
        if args.robot is None:
            raise UsageError("give --robot or --urdf FILE --tip FRAME")
        if args.tip or args.task:
            raise UsageError("--tip and --task apply to robots from URDF (--urdf, --robot panda)")
        return None
    from .beyond.urdf import UrdfError, UrdfRobot, panda  # Pinocchio only for arms from URDF
    if args.urdf is not None and args.robot is not None:
        raise UsageError("give either --robot or --urdf, not both")
    if args.urdf is not None and not args.tip:
        raise UsageError("--urdf needs --tip FRAME (the tool frame at the end of the chain)")
    if args.path_file is None:
        raise UsageError("a robot from URDF needs its path: --path-file FILE.csv")
    task = args.task or "position"
    try:
        if args.urdf is None:
            if args.tip:
                raise UsageError("--robot panda has its tip (panda_hand_tcp); use --urdf for another")
            return panda(task)
        return UrdfRobot.from_urdf(args.urdf, args.tip, task)
    except UrdfError as exc:
        raise UsageError(str(exc)) from None


def _setup(args):
    """The robot, path and q0 the arguments ask for, and the notes for stderr (one per line:
    q0 was computed, a file's columns were left unread), or None."""
    arm = _arm_robot(args)
    robot = arm if arm is not None else make_robot(args.robot)
    if not args.path_file:
        setup = paper_setup(args.robot, args.path)
        if args.q0 is not None:
            setup = type(setup)(setup.robot, setup.path, _parse_q0(args.q0, robot),
                                setup.key, tol=setup.tol)
        return setup, None
    notes = []
    if arm is not None:
        path = _arm_path(args, arm, notes)
    else:
        rows = read_csv_rows(args.path_file)  # once: a pipe will do
        path = path_from_csv_rows(args.path_file, rows, dim=robot.task_dim, close=args.close)
        if robot.task_dim < len(rows[0]):
            notes.append(f"rik: {args.path_file} has a z column; the {robot.name} is planar and "
                         "follows x,y only")
    q0 = _parse_q0(args.q0, robot) if args.q0 is not None else None
    # a paper robot's name is a noun (the pendulum), an arm's from URDF a name (my_arm)
    origin = (f"the neutral posture of {robot.name}" if arm is not None
              else f"the {robot.name}'s neutral posture")
    if arm is not None and q0 is None:
        setup, _ = user_setup(robot, path)  # the arm's own start, off its limits if it can
        beyond = arm.joints_beyond_limits(setup.q0)
        # arm_start starts again from within the limits when the neutral posture leads beyond
        origin += " (or from inside the limits, should that start land beyond them)"
        how = (_within_limits(arm, setup.q0) if not beyond else
               f"; it is beyond the limits of {', '.join(beyond)}, and no start within them was "
               "found (give one with --q0)")
    else:
        setup, found = user_setup(robot, path, q0, tol=NewtonOptions().tol)
        how = "" if found else None
    if how is not None:
        q = _format_q(robot, setup.q0)
        unit = "°" if revolute_joints(robot).all() else " [deg, m]"
        notes.insert(0, f"rik: no --q0 given; q0 = ({q}){unit} "
                        f"found on x(0) by Newton from {origin}{how}")
    return setup, "\n".join(notes) or None


def _within_limits(arm, q0) -> str:
    """What the start note says of a start within an arm's limits: that it is (naming the
    joints that sit on one), or nothing for an arm without limits."""
    from .beyond.urdf import LIMIT_SLACK

    lower, upper = np.asarray(arm.lower), np.asarray(arm.upper)
    if not (np.isfinite(lower) | np.isfinite(upper)).any():
        return ""
    on = [name for name, q, lo, hi in zip(arm.joint_names, q0, lower, upper)
          if min(q - lo, hi - q) <= LIMIT_SLACK]
    return ", within the joint limits" + (f" ({', '.join(on)} on a limit)" if on else "")


def _arm_path(args, arm, notes):
    """The --path-file of a URDF arm (user_setup checks it against the arm's reach); a note
    when the file has columns the task leaves unread."""
    from .beyond.posepath import POSE_HEADER, read_arm_path

    path, header = read_arm_path(args.path_file, arm.task, close=args.close,
                                 length_scale=arm.length_scale)  # read once: a pipe will do
    if arm.task != "pose" and header == POSE_HEADER:
        notes.append(f"rik: {args.path_file} has quaternion columns; the {arm.task} task reads "
                     f"{'x,y' if arm.task == 'planar' else 'x,y,z'} only (--task pose follows "
                     "the orientation too)")
    elif arm.task == "planar" and "z" in header:
        notes.append(f"rik: {args.path_file} has a z column; the planar task follows x,y only")
    return path


def cmd_solve(args):
    if args.gain is not None and args.method != "rmp":  # before the set-up's work
        raise UsageError("--gain is an option of the method rmp (--method rmp)")
    setup, note = _setup(args)
    with Progress(f"{args.method} on {setup.label}") as progress:
        changes = {} if args.gain is None else {"gain": args.gain}
        if getattr(setup, "tol", None) is not None:  # the paper's tolerance, robot's units
            changes["tol"] = setup.tol
        loop = solve(setup.robot, setup.path, setup.q0, args.method, args.variant,
                     progress=progress, **changes)
    if hasattr(setup.robot, "joint_kinds"):  # a robot from URDF: task, tip, limits, errors
        from .beyond.urdf import arm_report

        loop.info.update(arm_report(setup.robot, setup.path, loop))
    document = loop.to_json() if args.json else None  # strict JSON: may refuse, as --out may
    if args.out:
        try:
            loop.to_csv(args.out)  # never half-written (a descriptor: written through)
        except BrokenPipeError:  # --out /dev/stdout into a closed pipe: main ends quietly
            raise
        except OSError as exc:
            raise UsageError(f"--out {args.out}: cannot write the file "
                             f"({exc.strerror or exc})") from None
    if note:  # after the solve and --out, so that a failing run still prints one line only
        print(note, file=sys.stderr)
    if loop.info.get("joints_beyond_limits"):
        _warn_beyond_limits(setup.robot, "the loop", [loop.info])
    if args.json:
        print(document)
    else:
        info = loop.summary()
        rows = [("robot", info["robot"]), ("path", info["path"]), ("method", info["method"]),
                ("variant", info["variant"]), ("points", info["n_points"]),
                ("length [deg]", f"{loop.length_deg:.2f}"),
                ("closure [deg]", f"{loop.closure_deg:.4g}"),
                (f"q(0) [{_units(setup.robot)}]", _format_q(setup.robot, loop.q[0])),
                (f"q(1) [{_units(setup.robot)}]", _format_q(setup.robot, loop.q[-1])),
                ("max node error", f"{loop.max_node_error:.3g}"),
                ("d, eq. (12)", f"{loop.max_mid_error:.3g}"),
                ("Newton iterations", loop.iterations), ("FK evaluations", loop.fk_evals),
                ("seconds", f"{loop.seconds:.3f}")]
        arm = loop.info
        if "task" in arm:
            rows[1:1] = [("task", arm["task"]), ("tip", arm["tip"])]
            rows += [("limit excess [deg]", f"{arm['limit_violation_deg']:.3g}"),
                     ("max position error", f"{arm['max_position_error']:.3g}")]
            if arm.get("limit_violation_m") is not None:
                rows.append(("limit excess [m]", f"{arm['limit_violation_m']:.3g}"))
            if "max_angle_error_deg" in arm:
                rows.append(("max angle err [deg]", f"{arm['max_angle_error_deg']:.3g}"))
        for k, v in rows:
            print(f"{k:>18}  {v}")
        if args.out:
            print(f"{'written':>18}  {args.out}")


def _spans(numbers) -> str:
    """'1, 3-5, 9' for [1, 3, 4, 5, 9] (increasing whole numbers): a warning stays one line."""
    spans = []
    for n in numbers:
        if spans and n == spans[-1][1] + 1:
            spans[-1][1] = n
        else:
            spans.append([n, n])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in spans)


def _warn_beyond_limits(robot, what, records):
    """One stderr line when ``records`` (arm reports or drift cycles) take joints beyond their
    limits: the table says so in numbers, but a result the arm cannot follow deserves a word."""
    joints = [j for j in robot.joint_names
              if any(j in r.get("joints_beyond_limits", ()) for r in records)]
    if not joints:
        return
    excess = [f"{worst:.3g}{unit}" for key, unit in
              (("limit_violation_deg", "°"), ("limit_violation_m", " m"))
              if (worst := max((r.get(key) or 0.0) for r in records)) > 0]
    print(f"rik: warning: {what} takes {', '.join(joints)} beyond "
          f"{'its' if len(joints) == 1 else 'their'} limits, by up to {' and '.join(excess)}: "
          f"the {robot.name} cannot follow it", file=sys.stderr)


DRIFT_EXTRA = (("gap_m", "gap [m]"), ("limit_violation_deg", "limit excess [deg]"),
               ("limit_violation_m", "limit excess [m]"))  # the names solve's table uses


def cmd_drift(args):
    from .beyond.drift import CLOSED_METHODS, CYCLE_FAILURES, OPEN_METHODS, repeat_path

    setup, note = _setup(args)
    records = []
    methods = ([m.strip() for m in args.methods.split(",")] if args.methods is not None
               else list(OPEN_METHODS + CLOSED_METHODS))
    if not all(methods):
        raise UsageError(f"--methods has an empty value: {args.methods!r}")
    unknown = [m for m in methods if m not in METHODS and m != "pink"]
    if unknown:
        raise UsageError(f"--methods: unknown method {unknown[0]!r}; choose from "
                         f"{', '.join(METHODS)}, pink")
    twice = sorted({m for m in methods if methods.count(m) > 1})
    if twice:
        raise UsageError(f"--methods names {', '.join(twice)} twice")
    if args.methods is not None and args.variant != DEFAULT_VARIANT:
        # named on purpose: a preset that has no reading of the method is refused, as solve
        # refuses it (with the default methods it applies where it has one)
        from .core.options import PRESETS

        uncovered = [m for m in methods if m not in PRESETS[args.variant]]
        if uncovered:
            raise UsageError(f"--variant {args.variant}: the preset has no reading of method"
                             f"{'s' * (len(uncovered) > 1)} {', '.join(uncovered)}")
    if args.posture_cost is not None and "pink" not in methods:
        raise UsageError("--posture-cost is an option of the method pink (--methods pink)")
    if args.gain is not None and "rmp" not in methods:
        raise UsageError("--gain is an option of the method rmp (--methods rmp)")
    # one run per posture cost for pink ('0' is pink without a posture task)
    runs = [(m, c) for m in methods for c in (_posture_costs(args.posture_cost) if m == "pink"
                                               else [None])]
    failed = []  # (label, error, cycles finished): a run that fails keeps those; the rest run
    # the paper's tolerance in the robot's units (1e-4 for the PUMA), as solve runs with it
    tol = {} if getattr(setup, "tol", None) is None else {"tol": setup.tol}
    with Progress(f"drift on {setup.label}") as progress:
        for k, (method, cost) in enumerate(runs):
            if method == "pink":
                changes = {"posture_cost": cost, **tol}
            else:
                changes = {"gain": args.gain} if method == "rmp" and args.gain is not None else {}
                changes.update(tol)
            try:
                records += repeat_path(setup.robot, setup.path, setup.q0, method, args.cycles,
                                       args.variant, **changes,
                                       progress=lambda d, t, k=k: progress(k * t + d,
                                                                           len(runs) * t))
            except CYCLE_FAILURES as exc:
                finished = getattr(exc, "records", [])
                records += finished
                label = method if cost is None else f"{method} at posture cost {cost:g}"
                failed.append((label, exc, len(finished)))
    if not records and len({_error_text(exc) for _, exc, _ in failed}) == 1:
        # one run, or every run failed alike before a cycle finished (a --q0 off the path):
        # the error alone, once
        raise failed[0][1]
    if note:
        print(note, file=sys.stderr)
    for method, cost in dict.fromkeys((r["method"], r.get("posture_cost")) for r in records):
        run = [r for r in records if (r["method"], r.get("posture_cost")) == (method, cost)]
        label = method if cost is None else f"{method} at posture cost {cost:g}"

        def cycles(rows):
            return f"cycle{'s' * (len(rows) > 1)} {_spans([r['cycle'] for r in rows])}"

        beyond = [r for r in run if r.get("joints_beyond_limits")]
        if beyond:
            _warn_beyond_limits(setup.robot, f"{label} ({cycles(beyond)})", beyond)
        missed = [r for r in run if r.get("goals_missed")]
        if missed:  # pink settles where its tasks balance, which may be off the path
            print(f"rik: warning: {label} misses goals of the path by more than the tolerance "
                  f"({cycles(missed)}; up to {max(r['goals_missed'] for r in missed)} of them, "
                  f"max error {max(r['max_error'] for r in missed):.3g})", file=sys.stderr)
    if args.json:
        print(json.dumps(records, allow_nan=False))
    elif records:
        # an arm from URDF adds its prismatic joints' gap and how far beyond its limits it goes
        extra = [(key, head) for key, head in DRIFT_EXTRA if any(key in r for r in records)]
        print(f"{'method':8} {'posture':>7} {'cycle':>5} {'gap [deg]':>10} "
              + "".join(f"{head:>18} " for _, head in extra)
              + f"{'length [deg]':>13} {'max error':>10} {'seconds':>8}")
        for r in records:
            cost = f"{r['posture_cost']:g}" if "posture_cost" in r else ""
            print(f"{r['method']:8} {cost:>7} {r['cycle']:5d} {r['gap_deg']:10.3f} "
                  + "".join(f"{r.get(key, float('nan')):18.4g} " for key, _ in extra)
                  + f"{r['length_deg']:13.2f} {r['max_error']:10.3g} {r['seconds']:8.3f}")
    for label, exc, done in failed:
        shown = (f"its {done} finished cycle{'s' * (done > 1)} {'are' if done > 1 else 'is'} "
                 "shown" if done else "no cycle of it finished")
        why = (f"numerical failure ({exc})" if isinstance(exc, RuntimeWarning) else
               _error_text(exc))
        print(f"rik: error: {label}: {why} ({shown})", file=sys.stderr)
    return 2 if failed else 0


def _posture_costs(text):
    if text is None:
        return [0.0]
    if not all(v.strip() for v in text.split(",")):
        raise UsageError(f"--posture-cost has an empty value: {text!r}")
    try:
        costs = [parse_number(v) for v in text.split(",")]
    except ValueError:
        raise UsageError(f"--posture-cost must be comma-separated numbers, got {text!r}") from None
    if not costs or not all(np.isfinite(c) and c >= 0 for c in costs):
        raise UsageError(f"--posture-cost must be numbers >= 0, got {text!r}")
    if len(set(costs)) < len(costs):
        raise UsageError(f"--posture-cost names a cost twice: {text!r}")
    return costs


SWEEPS = {  # kind -> (default --grid, default --levels)
    "placement": ("15x15", 6), "start": ("36", 5), "readings": (None, None)}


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
    from . import paper
    from .beyond import placement
    from .core.setups import PATH_SCALE

    robot = make_robot(args.robot)
    scale = PATH_SCALE.get(robot.name, 1.0)
    radius = scale * paper.PATH_RADIUS
    span = robot.reach - radius  # centres whose circle can stay within reach
    nx, ny = args.grid
    # a single point along an axis is the middle of the span, not its edge
    xs, ys = (np.linspace(-span, span, n) if n > 1 else np.zeros(1) for n in (nx, ny))
    return placement.sweep(robot, args.path or 1, xs, ys, radius=radius,
                           z=scale * paper.PATH_CENTER[2], levels=args.levels, **run)


def _run_start(args, run):
    from .beyond.start import self_motion_curve, start_scan, starts_along
    from .core.setups import paper_setup as setup_of

    st = setup_of(args.robot, args.path or 1)
    curve = self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=2.0)
    if args.grid[0] > len(curve):  # more would repeat starts, each computed again
        raise UsageError(f"--grid {args.grid[0]}: the self-motion curve of x(0), traced in "
                         f"steps of 2°, has {len(curve)} points; ask for at most that many")
    return start_scan(st.robot, st.path, starts_along(curve, args.grid[0]), args.levels, **run)


def _run_readings(args, run):
    from . import paper
    from .report.readings import reading_effects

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
        for k, v in info:
            print(f"{k:>18}  {v}")
    print(f"{'written':>18}  {args.out}")


def cmd_bench(args):
    from .bench import format_sweep, format_table, run_bench, sweep_bench

    if args.sweep:
        if args.scaling:
            raise UsageError("--scaling times the methods; bench --sweep times the sweep runner "
                             "alone: run them one at a time")
        with Progress("bench --sweep") as progress:
            records = sweep_bench(workers=args.workers or 2, repeat=args.repeat or 1,
                                  progress=progress)
        print(json.dumps(records, indent=1) if args.json else format_sweep(records))
        return
    if args.workers is not None:
        raise UsageError("--workers applies to bench --sweep only")
    with Progress("bench") as progress:
        records = run_bench(repeat=args.repeat or 3, progress=progress)
    if args.scaling:
        from .bench import run_scaling

        with Progress("scaling") as progress:
            records += run_scaling(repeat=args.repeat or 3, progress=progress)
    print(json.dumps(records, indent=1) if args.json else format_table(records))


def _robot_arguments(p):
    p.add_argument("--robot", choices=sorted(ROBOTS) + list(ARM_ROBOTS),
                   help="the paper's pendulum or PUMA, or the shipped Panda (rik/data/panda.urdf)")
    p.add_argument("--urdf", metavar="FILE.urdf", help="a robot from its URDF file (needs --tip)")
    p.add_argument("--tip", metavar="FRAME", help="the URDF frame the task is about")
    p.add_argument("--task", choices=("position", "pose", "planar"),
                   help="URDF robots: the tip's position (x,y,z), pose (x,y,z,qx,qy,qz,qw), or "
                        "(x,y) for an arm that moves in the x-y plane")


PATH_FILE_HELP = ("your closed path: CSV with header x,y[,z] (a pose task: x,y,z,qx,qy,qz,qw), "
                  "rows in order, the last repeating the first (or --close)")
VARIANT_HELP = ("described: the algorithms as Section 2 describes them (default); table: the "
                "readings that reproduce Tables 1-2 (pinv, scheme1, scheme2)")


def build_parser():
    p = _Parser(prog="python -m rik", description="Repeatable inverse kinematics by the "
                "elastic band method (Duleba & Opałka, 2013).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("solve", help="compute a loop for one robot and path")
    _robot_arguments(s)
    where = s.add_mutually_exclusive_group()
    where.add_argument("--path", type=int, choices=(1, 2),
                       help="the paper's Path 1 (circle, the default) or Path 2 (Lissajous-like)")
    where.add_argument("--path-file", metavar="FILE.csv", help=PATH_FILE_HELP)
    s.add_argument("--close", action="store_true",
                   help="accept an open path from --path-file by joining its ends")
    s.add_argument("--q0", metavar="DEG,DEG,...", help="start configuration: degrees for "
                   "revolute joints, metres for prismatic ones")
    s.add_argument("--method", choices=sorted(METHODS), default="scheme2",
                   help="pinv: the paper's pseudo-inverse tracker (open); scheme1, scheme2: the "
                        "elastic band (closed); optimal: the closed loop of least energy, eq. "
                        "(5); rmp: a repetitive-motion tracker (default: scheme2)")
    s.add_argument("--variant", choices=VARIANTS, default="described", help=VARIANT_HELP)
    s.add_argument("--gain", type=_finite("gain", 0.0),
                   help="gain c of the repetitive-motion tracker (rmp), finite and >= 0")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--out", metavar="FILE.csv", help="write the nodes: s, joint angles [deg] (a "
                   "prismatic joint's column q<j>_m in metres), k(q) (x,y[,z]; a pose adds the "
                   "rotation r11..r33) and phase (the Scheme 1 phase or Scheme 2 level that "
                   "added the node; 0 for q(0) and for the methods without phases)")
    s.set_defaults(func=cmd_solve)

    d = sub.add_parser("drift", help="repeat the path and watch the configuration drift")
    _robot_arguments(d)
    where = d.add_mutually_exclusive_group()
    where.add_argument("--path", type=int, choices=(1, 2), help="the paper's path (default 1)")
    where.add_argument("--path-file", metavar="FILE.csv", help=PATH_FILE_HELP)
    d.add_argument("--close", action="store_true",
                   help="accept an open path from --path-file by joining its ends")
    d.add_argument("--q0", metavar="DEG,DEG,...", help="start configuration: degrees for "
                   "revolute joints, metres for prismatic ones")
    d.add_argument("--cycles", type=int, default=10,
                   help=f"how many times to run the path (at most {MAX_CYCLES})")
    d.add_argument("--methods", metavar="M,M,...",
                   help="default: pinv,rmp,scheme1,scheme2,optimal; also pink (needs rik[urdf])")
    d.add_argument("--posture-cost", metavar="C,C,...",
                   help="pink: cost of its posture task towards q(0), per radian; 0 = none")
    d.add_argument("--variant", choices=VARIANTS, default="described", help=VARIANT_HELP)
    d.add_argument("--gain", type=_finite("gain", 0.0),
                   help=f"gain c of the repetitive-motion tracker (rmp; default "
                        f"{RmpOptions().gain:g})")
    d.add_argument("--json", action="store_true", help="print a list of JSON records")
    d.set_defaults(func=cmd_drift)

    w = sub.add_parser("sweep", help="map the optimal loop over placements or starts, or screen "
                       "the readings of the open points; on Dask, resumable from --out")
    w.add_argument("kind", choices=sorted(SWEEPS),
                   help="placement: loop length over a grid of path centres; start: over starts "
                   "on the self-motion manifold of x(0); readings: every reading on each set-up")
    w.add_argument("--robot", choices=sorted(ROBOTS), help="required for placement and start; "
                   "readings: default both robots")
    w.add_argument("--path", type=int, choices=(1, 2), help="the paper's path (default 1; "
                   "readings: both)")
    w.add_argument("--grid", metavar="NxM|N", help="placement: NxM centres (default 15x15); "
                   "start: N starts (default 36)")
    w.add_argument("--levels", type=int, help="the optimal loop has 2**levels + 1 nodes "
                   "(default 6 for placement, 5 for start)")
    w.add_argument("--out", metavar="FILE.csv", help="result file, one row per finished cell; "
                   "rerunning with it computes only the missing cells (default: no file; the cells' "
                   "rows as CSV on stdout, for readings the table of lengths, a stall empty)")
    w.add_argument("--scheduler", metavar="ADDRESS", help="a running Dask scheduler, e.g. "
                   "tcp://10.0.0.5:8786; 'inline' runs here without Dask; default: a local "
                   "cluster")
    w.add_argument("--workers", type=int, help="processes of the local cluster (default: cores)")
    w.set_defaults(func=cmd_sweep)

    b = sub.add_parser("bench", help="time every method and preset on the paper's set-ups")
    b.add_argument("--repeat", type=int, help="runs per cell (default 3, the median counts; "
                   "the optimal loop and IPOPT at least 9); with --sweep: runs of each, in "
                   "alternating order (default 1)")
    b.add_argument("--json", action="store_true", help="print a list of JSON records")
    b.add_argument("--scaling", action="store_true",
                   help="also time Scheme 2, the optimal loop and IPOPT from 65 to 8,193 node "
                        "points and fit the growth exponents")
    b.add_argument("--sweep", action="store_true", help="instead: the 15x15 placement map "
                   "through the sweep runner against a plain process pool")
    b.add_argument("--workers", type=int, help="processes for --sweep (default 2)")
    b.set_defaults(func=cmd_bench)
    return p


def _join_q0(argv):
    """'--q0 -20,40,70' -> '--q0=-20,40,70': argparse would read a leading '-' as an option."""
    argv = list(sys.argv[1:] if argv is None else argv)
    out = []
    for arg in argv:
        if out and out[-1] == "--q0":
            out[-1] = f"--q0={arg}"
        else:
            out.append(arg)
    return out


def _error_text(exc) -> str:
    """An error's message, with the command line's remedy where it names a Python one."""
    text, hint = str(exc), getattr(exc, "hint", None)
    if hint:  # a q0 off the path
        text = text.replace(hint, "without --q0 a start on x(0) is found")
    return text


class _Stdout:
    """sys.stdout while :func:`main` runs: the stream itself, noting a write to it that fails
    (a file on a full disk), so that only that failure is reported as the output's."""

    def __init__(self, stream):
        self.stream, self.failure = stream, None

    def _call(self, name, *args):
        try:
            return getattr(self.stream, name)(*args)
        except BrokenPipeError:  # the reader left: main's own handler ends quietly
            raise
        except OSError as exc:
            self.failure = exc
            raise

    def write(self, text):
        return self._call("write", text)

    def flush(self):
        return self._call("flush")

    def __getattr__(self, name):
        return getattr(self.stream, name)


def main(argv=None) -> int:
    if sys.stdout is None:  # started with its standard output closed (>&-)
        print("rik: error: the standard output is closed; give the command somewhere to print",
              file=sys.stderr)
        return 2
    stdout = sys.stdout = _Stdout(sys.stdout)
    try:
        return _main(argv, stdout)
    finally:
        if sys.stdout is stdout:
            sys.stdout = stdout.stream


def _main(argv, stdout) -> int:
    try:
        with warnings.catch_warnings():
            # a numerical warning means a NaN or an overflow somewhere: an error, not a note
            warnings.simplefilter("error", RuntimeWarning)
            args = build_parser().parse_args(_join_q0(argv))
            _check_args(args)
            status = args.func(args) or 0  # 2: a part of the result failed, and said so
            sys.stdout.flush()  # a closed pipe shows here, inside the handler below
    except (UsageError, PathError, StartError, ReachError, NewtonError, OptimalError,
            LoopError, SweepError, ValueError) as exc:
        print(f"rik: error: {_error_text(exc)}", file=sys.stderr)
        return 2
    except RuntimeWarning as exc:
        print(f"rik: error: numerical failure ({exc}); no result is given", file=sys.stderr)
        return 2
    except SweepWarning as exc:  # raised, not shown, under python -W error: it stops the sweep
        print(f"rik: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # the reader left (``| head``): stop quietly, and keep Python's exit flush from failing
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except KeyboardInterrupt:
        print("rik: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:
        if exc is not stdout.failure:
            raise
        # stdout is a file on a full disk (``> loop.json``), over its quota, ...: one line,
        # and keep Python's exit flush from failing (and printing) once more
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        print(f"rik: error: cannot write the standard output ({exc.strerror or exc}); what "
              "it holds is incomplete", file=sys.stderr)
        return 2
    return status
