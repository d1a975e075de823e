"""What a command's arguments give: the robot, the path and q(0), and joint values as the
command line reads and writes them (degrees; metres for a prismatic joint)."""
from __future__ import annotations

import os

import numpy as np

from ..core.newton import NewtonOptions
from ..core.paths import parse_number, path_from_csv_rows, read_csv_rows
from ..core.robots import make_robot, revolute_joints
from ..core.setups import paper_setup, user_setup



class UsageError(Exception):
    """A problem with the user's input: reported in one line, exit status 2."""

def _check_local_workers(n):
    """UsageError for a --workers that a local cluster on this machine does not start."""
    from ..beyond.sweep import WORKERS_PER_CORE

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

def _same_regular_file(a, b) -> bool:
    """Whether a and b name one regular file (not a terminal both /dev/stdin and /dev/stdout
    may be)."""
    import stat

    try:
        sa, sb = os.stat(a), os.stat(b)
    except OSError:
        return False
    return stat.S_ISREG(sa.st_mode) and os.path.samestat(sa, sb)

ARM_ROBOTS = ("panda",)  # shipped URDF models (rik/data)

def _arm_robot(args):
    """The URDF robot that --urdf/--tip or --robot panda asks for, or None for the paper's."""
    if args.urdf is None and args.robot not in ARM_ROBOTS:
        if args.robot is None:
            raise UsageError("give --robot or --urdf FILE --tip FRAME")
        if args.tip or args.task:
            raise UsageError("--tip and --task apply to robots from URDF (--urdf, --robot panda)")
        return None
    from ..beyond.urdf import UrdfError, UrdfRobot, panda  # Pinocchio only for arms from URDF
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
        notes.insert(0, f"rik: no --q0 given; q0 = {_start_text(robot, setup.q0)} "
                        f"found on x(0) by Newton from {origin}{how}")
    return setup, "\n".join(notes) or None

def _start_text(robot, q) -> str:
    """A configuration as the start's notes give it: (a, b, c)°, or (a, b, c) [deg, m] for an
    arm with slides."""
    unit = "°" if revolute_joints(robot).all() else " [deg, m]"
    return f"({_format_q(robot, q)}){unit}"


def _within_limits(arm, q0) -> str:
    """What the start note says of a start within an arm's limits: that it is (naming the
    joints that sit on one), or nothing for an arm without limits."""
    from ..beyond.urdf import LIMIT_SLACK

    lower, upper = np.asarray(arm.lower), np.asarray(arm.upper)
    if not (np.isfinite(lower) | np.isfinite(upper)).any():
        return ""
    on = [name for name, q, lo, hi in zip(arm.joint_names, q0, lower, upper)
          if min(q - lo, hi - q) <= LIMIT_SLACK]
    return ", within the joint limits" + (f" ({', '.join(on)} on a limit)" if on else "")

def _arm_path(args, arm, notes):
    """The --path-file of a URDF arm (user_setup checks it against the arm's reach); a note
    when the file has columns the task leaves unread."""
    from ..beyond.posepath import POSE_HEADER, read_arm_path

    path, header = read_arm_path(args.path_file, arm.task, close=args.close,
                                 length_scale=arm.length_scale)  # read once: a pipe will do
    if arm.task != "pose" and header == POSE_HEADER:
        notes.append(f"rik: {args.path_file} has quaternion columns; the {arm.task} task reads "
                     f"{'x,y' if arm.task == 'planar' else 'x,y,z'} only (--task pose follows "
                     "the orientation too)")
    elif arm.task == "planar" and "z" in header:
        notes.append(f"rik: {args.path_file} has a z column; the planar task follows x,y only")
    return path

def _error_text(exc) -> str:
    """An error's message, with the command line's remedy where it names a Python one."""
    text, hint = str(exc), getattr(exc, "hint", None)
    if hint:  # (the Python remedy the message names, the command line's)
        text = text.replace(*hint)
    for note in getattr(exc, "__notes__", ()):  # what the command line knows of the failure
        text += f"; {note}"
    return text
