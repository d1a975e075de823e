"""The command line's parser: its commands, their options and help, and the checks of
what argparse cannot check."""
from __future__ import annotations

import argparse
import math
import os
import sys


from ..beyond.drift import MAX_CYCLES
from ..core.options import RmpOptions
from ..core.options import VARIANTS
from ..core.paths import parse_number
from ..core.robots import ROBOTS
from ..core.solve import METHODS
from .arguments import _check_local_workers, _same_regular_file, ARM_ROBOTS, UsageError
from .bench import cmd_bench, MAX_REPEAT
from .drift import cmd_drift
from .solve import cmd_solve
from .sweep import cmd_sweep, SWEEPS


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):
        # no abbreviations: '--q -20,...' would slip past the negative-angle handling of --q0
        super().__init__(*args, **{"allow_abbrev": False, **kwargs})

    def error(self, message):  # one line instead of argparse's usage block
        raise UsageError(message)

    def parse_known_args(self, args=None, namespace=None):
        self._refuse_repeated(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)

    def _refuse_repeated(self, args):
        """An option with a value given twice (``--out a --out b``) would keep the last one
        silently: refuse it by name, as ``--set`` refuses a name given twice. Each command's
        parser checks its own options (argparse hands it its part of the line)."""
        seen = set()
        for arg in args:
            if arg == "--":
                break
            action = self._option_string_actions.get(str(arg).split("=", 1)[0])
            if action is None or action.nargs == 0 or isinstance(action, argparse._AppendAction):
                continue
            if action.dest in seen:
                raise UsageError(f"{action.option_strings[0]} is given twice; give it once")
            seen.add(action.dest)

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

def _program() -> str:
    """How the user started rik: the ``rik`` script that pip installs, or ``python -m rik``."""
    return "rik" if os.path.basename(sys.argv[0] or "") == "rik" else "python -m rik"


def build_parser():
    from .. import __version__

    p = _Parser(prog=_program(), description="Repeatable inverse kinematics by the "
                "elastic band method (Duleba & Opałka, 2013).")
    p.add_argument("--version", action="version", version=f"rik {__version__}")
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
    s.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                   help="one option of the method, e.g. --set levels=5 --set decrease=0.25 "
                        "(repeatable; a value is read as JSON: a number, true, false, a "
                        "\"text\" or a list of numbers such as winding=[1,0,0]; text without "
                        "quotes is text too); an option the method "
                        "does not read is an error that names it")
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
    d.add_argument("--set", metavar="NAME=VALUE", action="append", default=[],
                   help="one option of every method run, as for solve (e.g. --methods "
                        "scheme1,scheme2 --set tol=1e-5); a method that does not read it is "
                        "an error that names it")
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

    b = sub.add_parser("bench", help="time the paper's methods in both presets, and the optimal loop, on the "
                         "paper's set-ups")
    b.add_argument("--repeat", type=int, help="runs per cell (default 3, the median counts; "
                   "the optimal loop and IPOPT of each set-up at least 9); with --sweep: runs of each, in "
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
