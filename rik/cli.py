"""Command line: ``python -m rik solve | drift | bench``.

Errors in what the user gave (files, numbers, options) end the program with status 2 and one
line on stderr; results go to stdout (``--json`` keeps stdout to one JSON document).
"""
from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from .core.band import StartError
from .core.newton import NewtonError
from .beyond.optimal import OptimalError
from .core.options import RmpOptions
from .core.options import VARIANTS
from .core.paths import PathError, read_path_csv
from .core.result import LoopError
from .progress import Progress
from .core.robots import ROBOTS, make_robot
from .core.setups import ReachError, paper_setup, user_setup
from .core.solve import METHODS, solve


class UsageError(Exception):
    """A problem with the user's input: reported in one line, exit status 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line instead of argparse's usage block
        raise UsageError(message)


def _parse_q0(text, n):
    try:
        values = [float(v) for v in text.replace(" ", "").split(",") if v != ""]
    except ValueError:
        raise UsageError(f"--q0 must be comma-separated degrees, got {text!r}") from None
    if len(values) != n:
        raise UsageError(f"--q0 needs {n} angles for this robot, got {len(values)}")
    if not np.all(np.isfinite(values)):
        raise UsageError(f"--q0 has a NaN or infinite angle: {text!r}")
    return np.deg2rad(values)


ARM_ROBOTS = ("panda",)  # shipped URDF models (rik/data)


def _arm_robot(args):
    """The URDF robot that --urdf/--tip or --robot panda asks for, or None for the paper's."""
    from .beyond.urdf import UrdfError, UrdfRobot, panda

    if args.urdf is None and args.robot not in ARM_ROBOTS:
        if args.robot is None:
            raise UsageError("give --robot or --urdf FILE --tip FRAME")
        if args.tip or args.task:
            raise UsageError("--tip and --task apply to robots from URDF (--urdf, --robot panda)")
        return None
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
    """The robot, path and q0 the arguments ask for, and a note when q0 was computed."""
    arm = _arm_robot(args)
    robot = arm if arm is not None else make_robot(args.robot)
    if args.path_file:
        if arm is not None:
            from .beyond.posepath import read_arm_path_csv
            from .beyond.urdf import check_arm_reach

            path = read_arm_path_csv(args.path_file, arm.task, close=args.close,
                                     length_scale=arm.length_scale)
            check_arm_reach(arm, path)
            if not args.q0:
                from .beyond.urdf import arm_start

                setup, _ = user_setup(robot, path, arm_start(arm, path))
                deg = ", ".join(f"{v:.2f}" for v in np.rad2deg(setup.q0))
                return setup, (f"rik: no --q0 given; q0 = ({deg})° found on x(0) by Newton from "
                               f"the {robot.name}'s neutral posture, kept off the joint limits")
        else:
            path = read_path_csv(args.path_file, dim=robot.task_dim, close=args.close)
        q0 = _parse_q0(args.q0, robot.n_joints) if args.q0 else None
        setup, found = user_setup(robot, path, q0)
        note = None
        if found:
            deg = ", ".join(f"{v:.2f}" for v in np.rad2deg(setup.q0))
            note = (f"rik: no --q0 given; q0 = ({deg})° found on x(0) by Newton from the "
                    f"{robot.name}'s neutral posture")
        return setup, note
    setup = paper_setup(args.robot, args.path)
    if args.q0:
        setup = type(setup)(setup.robot, setup.path, _parse_q0(args.q0, robot.n_joints), setup.key)
    return setup, None


def cmd_solve(args):
    setup, note = _setup(args)
    with Progress(f"{args.method} on {setup.label}") as progress:
        changes = {} if args.gain is None else {"gain": args.gain}
        loop = solve(setup.robot, setup.path, setup.q0, args.method, args.variant,
                     progress=progress, **changes)
    if hasattr(setup.robot, "joint_kinds"):  # a robot from URDF: task, tip, limits, errors
        from .beyond.urdf import arm_report

        loop.info.update(arm_report(setup.robot, setup.path, loop))
    if note:  # after the solve, so that a failing run still prints one line only
        print(note, file=sys.stderr)
    if args.out:
        loop.to_csv(args.out)
    if args.json:
        print(loop.to_json())
    else:
        info = loop.summary()
        rows = [("robot", info["robot"]), ("path", info["path"]), ("method", info["method"]),
                ("variant", info["variant"]), ("points", info["n_points"]),
                ("length [deg]", f"{loop.length_deg:.2f}"),
                ("closure [deg]", f"{loop.closure_deg:.4g}"),
                ("q(0) [deg]", ", ".join(f"{v:.2f}" for v in info["q0_deg"])),
                ("q(1) [deg]", ", ".join(f"{v:.2f}" for v in info["q_end_deg"])),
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


def cmd_drift(args):
    from .beyond.drift import CLOSED_METHODS, OPEN_METHODS, repeat_path

    setup, note = _setup(args)
    records = []
    methods = args.methods.split(",") if args.methods else list(OPEN_METHODS + CLOSED_METHODS)
    unknown = [m for m in methods if m not in METHODS and m != "pink"]
    if unknown:
        raise UsageError(f"--methods: unknown method {unknown[0]!r}; choose from "
                         f"{', '.join(METHODS)}, pink")
    if args.posture_cost is not None and "pink" not in methods:
        raise UsageError("--posture-cost is an option of the method pink (--methods pink)")
    # one run per posture cost for pink ('0' is pink without a posture task)
    runs = [(m, c) for m in methods for c in (_posture_costs(args.posture_cost) if m == "pink"
                                               else [None])]
    with Progress(f"drift on {setup.label}") as progress:
        for k, (method, cost) in enumerate(runs):
            if method == "pink":
                changes = {"posture_cost": cost}
            else:
                changes = {"gain": args.gain} if method == "rmp" else {}
            records += repeat_path(setup.robot, setup.path, setup.q0, method, args.cycles,
                                   args.variant, **changes,
                                   progress=lambda d, t, k=k: progress(k * t + d, len(runs) * t))
    if note:
        print(note, file=sys.stderr)
    if args.json:
        print(json.dumps(records))
    else:
        print(f"{'method':8} {'posture':>7} {'cycle':>5} {'gap [deg]':>10} {'length [deg]':>13} "
              f"{'max error':>10} {'seconds':>8}")
        for r in records:
            cost = f"{r['posture_cost']:g}" if "posture_cost" in r else ""
            print(f"{r['method']:8} {cost:>7} {r['cycle']:5d} {r['gap_deg']:10.3f} "
                  f"{r['length_deg']:13.2f} {r['max_error']:10.3g} {r['seconds']:8.3f}")


def _posture_costs(text):
    if text is None:
        return [0.0]
    try:
        costs = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise UsageError(f"--posture-cost must be comma-separated numbers, got {text!r}") from None
    if not costs or not all(np.isfinite(c) and c >= 0 for c in costs):
        raise UsageError(f"--posture-cost must be numbers >= 0, got {text!r}")
    return costs


def cmd_bench(args):
    from .bench import run_bench, format_table

    with Progress("bench") as progress:
        records = run_bench(repeat=args.repeat, progress=progress)
    if args.scaling:
        from .bench import run_scaling

        with Progress("scaling") as progress:
            records += run_scaling(repeat=args.repeat, progress=progress)
    print(json.dumps(records, indent=1) if args.json else format_table(records))


def _robot_arguments(p):
    p.add_argument("--robot", choices=sorted(ROBOTS) + list(ARM_ROBOTS),
                   help="the paper's pendulum or PUMA, or the shipped Panda (rik/data/panda.urdf)")
    p.add_argument("--urdf", metavar="FILE.urdf", help="a robot from its URDF file (needs --tip)")
    p.add_argument("--tip", metavar="FRAME", help="the URDF frame the task is about")
    p.add_argument("--task", choices=("position", "pose"),
                   help="URDF robots: the tip's position (x,y,z) or pose (x,y,z,qx,qy,qz,qw)")


def build_parser():
    p = _Parser(prog="python -m rik", description="Repeatable inverse kinematics by the "
                "elastic band method (Duleba & Opałka, 2013).")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("solve", help="compute a loop for one robot and path")
    _robot_arguments(s)
    where = s.add_mutually_exclusive_group()
    where.add_argument("--path", type=int, choices=(1, 2), default=1,
                       help="the paper's Path 1 (circle) or Path 2 (Lissajous-like)")
    where.add_argument("--path-file", metavar="FILE.csv",
                       help="your closed path: CSV with header x,y[,z], rows in order")
    s.add_argument("--close", action="store_true",
                   help="accept an open path from --path-file by joining its ends")
    s.add_argument("--q0", metavar="DEG,DEG,...", help="start configuration in degrees")
    s.add_argument("--method", choices=sorted(METHODS), default="scheme2")
    s.add_argument("--variant", choices=VARIANTS, default="described")
    s.add_argument("--gain", type=float, help="gain c of the repetitive-motion tracker (rmp)")
    s.add_argument("--json", action="store_true", help="print one JSON object")
    s.add_argument("--out", metavar="FILE.csv", help="write s, joint angles [deg] and k(q)")
    s.set_defaults(func=cmd_solve)

    d = sub.add_parser("drift", help="repeat the path and watch the configuration drift")
    _robot_arguments(d)
    where = d.add_mutually_exclusive_group()
    where.add_argument("--path", type=int, choices=(1, 2), default=1)
    where.add_argument("--path-file", metavar="FILE.csv")
    d.add_argument("--close", action="store_true")
    d.add_argument("--q0", metavar="DEG,DEG,...")
    d.add_argument("--cycles", type=int, default=10, help="how many times to run the path")
    d.add_argument("--methods", metavar="M,M,...",
                   help="default: pinv,rmp,scheme1,scheme2,optimal; also pink (needs rik[urdf])")
    d.add_argument("--posture-cost", metavar="C,C,...",
                   help="pink: cost of its posture task towards q(0), per radian; 0 = none")
    d.add_argument("--variant", choices=VARIANTS, default="described")
    d.add_argument("--gain", type=float, default=RmpOptions().gain,
                   help="gain c of the repetitive-motion tracker (rmp)")
    d.add_argument("--json", action="store_true", help="print a list of JSON records")
    d.set_defaults(func=cmd_drift)

    b = sub.add_parser("bench", help="time every method and preset on the paper's set-ups")
    b.add_argument("--repeat", type=int, default=3, help="runs per cell (the median counts)")
    b.add_argument("--json", action="store_true", help="print a list of JSON records")
    b.add_argument("--scaling", action="store_true",
                   help="also time Scheme 2, the optimal loop and IPOPT from 65 to 8,193 node "
                        "points and fit the growth exponents")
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


def main(argv=None) -> int:
    try:
        args = build_parser().parse_args(_join_q0(argv))
        if getattr(args, "repeat", 1) < 1:
            raise UsageError("--repeat must be at least 1")
        if getattr(args, "cycles", 1) < 1:
            raise UsageError("--cycles must be at least 1")
        args.func(args)
    except (UsageError, PathError, StartError, ReachError, NewtonError, OptimalError, LoopError,
            ValueError) as exc:
        print(f"rik: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("rik: interrupted", file=sys.stderr)
        return 130
    return 0
