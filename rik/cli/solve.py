"""``python -m rik solve``: one method's loop on a set-up or on the user's own path and arm."""
from __future__ import annotations

import json
import re
import sys
from dataclasses import replace


from ..progress import Progress
from ..beyond.optimal import OptimalError
from ..core.newton import NewtonError, NewtonOptions
from ..core.result import LoopError
from ..core.robots import task_distance
from ..core.winding import one_turn_class, turn_words
from ..core.options import NEWTON_FIELDS
from ..core.setups import ReachError, start_on_path
from ..core.solve import options_for, solve
from .arguments import _format_q, _setup, _start_text, _units, UsageError


def cmd_solve(args):
    if args.gain is not None and args.method != "rmp":  # before the set-up's work
        raise UsageError("--gain is an option of the method rmp (--method rmp)")
    chosen = _settings(args.set)
    _refuse_terms(chosen, [options_for(args.method, args.variant)])
    if args.gain is not None:
        if "gain" in chosen:
            raise UsageError("give the gain once: --gain or --set gain=..., not both")
        chosen["gain"] = args.gain
    options_for(args.method, args.variant, **chosen)  # refused by name before the set-up's work
    setup, note = _setup_for(args, chosen)
    with Progress(f"{args.method} on {setup.label}") as progress:
        changes = dict(chosen)
        if getattr(setup, "tol", None) is not None and "tol" not in changes:
            changes["tol"] = setup.tol  # the paper's tolerance in the robot's units
        try:
            loop = solve(setup.robot, setup.path, setup.q0, args.method, args.variant,
                         progress=progress, **changes)
        except FROM_START as exc:
            _name_found_start(exc, args, setup)
            raise
    if hasattr(setup.robot, "joint_kinds"):  # a robot from URDF: task, tip, limits, errors
        from ..beyond.urdf import arm_report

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
        _warn_beyond_limits(setup.robot, "the loop", [loop.info], _turn_hint(setup.robot, loop))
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

def _refuse_terms(chosen, options):
    """UsageError for ``--set terms`` when one of the methods' ``options`` has terms of f:
    objects, not values (a method without terms refuses the name as one it does not read)."""
    if "terms" in chosen and any(hasattr(o, "terms") for o in options):
        raise UsageError("--set terms: the terms of f are Python objects (rik.core.quality), "
                         "which the command line cannot give; pass them as "
                         "rik.solve(..., terms=...)")


def _setup_for(args, chosen):
    """:func:`_setup`, with a start rik chose moved onto x(0) to a ``--set tol`` asked for."""
    setup, note = _setup(args)
    if "tol" in chosen and args.q0 is None:  # a start rik chose: on x(0) to the asked tol
        setup, moved = _onto_start(setup, chosen["tol"])
        if moved and not args.path_file:
            note = moved  # printed after the run, as the other notes: one line on failure
    return setup, note


def _onto_start(setup, tol):
    """(set-up, note): the set-up with its q(0) moved onto x(0) by Newton, from where it is,
    when it misses x(0) by more than a tolerance asked for (the paper's printed degrees are
    rounded; a start rik found is on x(0) to START_TOL only); the note says so for the paper's
    q(0), else it is None."""
    robot, path = setup.robot, setup.path
    miss = float(task_distance(robot, path(0.0), robot.fk(setup.q0)))
    if miss < tol:
        return setup, None
    try:
        q0 = start_on_path(robot, path, guess=setup.q0, options=NewtonOptions(tol=tol / 2))
    except ReachError as exc:  # not the reach: the tolerance asked for is below Newton's floor
        residual = re.search(r"residual (\S+?)\)?$", str(exc))
        whose = "the paper's q0" if setup.key is not None else "the start rik found"
        raise UsageError(f"--set tol={tol:g}: Newton cannot move {whose} onto x(0) within that "
                         "tolerance" + (f": it stops {residual.group(1)} away" if residual
                                        else "") + "; give a larger tol") from None
    return replace(setup, q0=q0), (
        f"rik: the paper's q0, printed rounded, misses x(0) by {miss:.3g}, beyond tol {tol:g}; "
        "it was moved onto x(0) by Newton from there")


def _settings(pairs) -> dict:
    """{name: value} of ``--set NAME=VALUE`` arguments; a value is JSON where it parses as JSON
    (5, 0.25, true, "q0", [1, 0, 0]) and text otherwise (q0)."""
    out = {}
    for pair in pairs:
        name, eq, text = pair.partition("=")
        name = name.strip()
        if eq and name.startswith("newton."):
            rest = name[len("newton."):]
            raise UsageError(f"--set {pair}: name a Newton setting directly, e.g. --set "
                             f"{rest}={text}" if rest in NEWTON_FIELDS else
                             f"--set {pair}: {rest!r} is not a Newton setting; they are "
                             f"{', '.join(NEWTON_FIELDS)}")
        if not eq or not name.isidentifier():
            raise UsageError(f"--set {pair}: give NAME=VALUE, e.g. --set levels=5")
        if name in out:
            raise UsageError(f"--set {name} is given twice")
        try:
            value = json.loads(text)
        except ValueError:
            value = text.strip()
            value = {"True": True, "False": False}.get(value, value)  # Python's spelling too
        numbers = isinstance(value, list) and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        if not numbers and (isinstance(value, (list, dict)) or value is None):
            raise UsageError(f"--set {pair}: a value is a number, true, false, text or a list "
                             "of numbers (such as winding=[1,0,0])")
        out[name] = value
    return out


def _spans(numbers) -> str:
    """'1, 3-5, 9' for [1, 3, 4, 5, 9] (increasing whole numbers): a warning stays one line."""
    spans = []
    for n in numbers:
        if spans and n == spans[-1][1] + 1:
            spans[-1][1] = n
        else:
            spans.append([n, n])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in spans)

# the failures of a run that another start may not meet
FROM_START = (NewtonError, LoopError, OptimalError)


def _name_found_start(exc, args, setup):
    """Add to a failure from a start rik found (a path file, no --q0) which start it was: the
    note that says so is held back, so that a failure is one line."""
    if isinstance(exc, FROM_START) and args.path_file and args.q0 is None:
        exc.add_note(f"from q0 = {_start_text(setup.robot, setup.q0)}, the start rik found "
                     "(give another with --q0)")


def _turn_hint(robot, loop) -> str:
    """For a loop beyond the limits of an arm that rik plans without whole turns (a slide
    across its first revolute joint's axis: no ``winding_axis``), the class to try instead
    (:func:`rik.core.winding.one_turn_class`)."""
    turn = one_turn_class(robot, loop.options, loop.winding)
    if turn is None:
        return ""
    joint, cli = turn_words(robot, turn)
    return (f"; if the path goes round the axis of {joint}, a loop that turns {joint} once may "
            f"keep within them ({cli}; -1 for the other way round)")


def _warn_beyond_limits(robot, what, records, hint=""):
    """One stderr line when ``records`` (arm reports or drift cycles) take joints beyond their
    limits: the table says so in numbers, but a result the arm cannot follow deserves a word;
    ``hint``, what may help, ends it."""
    joints = [j for j in robot.joint_names
              if any(j in r.get("joints_beyond_limits", ()) for r in records)]
    if not joints:
        return
    excess = [f"{worst:.3g}{unit}" for key, unit in
              (("limit_violation_deg", "°"), ("limit_violation_m", " m"))
              if (worst := max((r.get(key) or 0.0) for r in records)) > 0]
    print(f"rik: warning: {what} takes {', '.join(joints)} beyond "
          f"{'its' if len(joints) == 1 else 'their'} limits, by up to {' and '.join(excess)}: "
          f"the {robot.name} cannot follow it{hint}", file=sys.stderr)
