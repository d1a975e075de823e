"""``python -m rik bench``: the timings, and the sweep runner against a plain pool."""
from __future__ import annotations

import json
import sys
from importlib.util import find_spec

from .. import __version__
from ..progress import Progress
from .arguments import UsageError


# bench --repeat: a median of more runs moves by less than the machine's noise; a slip
# (1000 for 10) would run for hours
MAX_REPEAT = 100
# the parts of the bench that need an optional package: without it they are left out
OPTIONAL_PARTS = (("IPOPT (the optimal loop's comparison)", "casadi", "check"),
                  ("the Panda from its URDF file", "pinocchio", "urdf"))

def _json(records) -> str:
    """The records as JSON, each naming the rik it timed."""
    return json.dumps([{**r, "rik_version": __version__} for r in records], indent=1)


def cmd_bench(args):
    from ..bench import format_sweep, format_table, run_bench, sweep_bench

    if args.sweep:
        if args.scaling:
            raise UsageError("--scaling times the methods; bench --sweep times the sweep runner "
                             "alone: run them one at a time")
        with Progress("bench --sweep") as progress:
            records = sweep_bench(workers=args.workers or 2, repeat=args.repeat or 1,
                                  progress=progress)
        print(_json(records) if args.json else format_sweep(records))
        return
    if args.workers is not None:
        raise UsageError("--workers applies to bench --sweep only")
    with Progress("bench") as progress:
        records = run_bench(repeat=args.repeat or 3, progress=progress)
    if args.scaling:
        from ..bench import run_scaling

        with Progress("scaling") as progress:
            records += run_scaling(repeat=args.repeat or 3, progress=progress)
    print(_json(records) if args.json else format_table(records))
    for part, module, extra in OPTIONAL_PARTS:
        if find_spec(module) is None:
            print(f"rik: note: {part} not timed: {module} is not installed "
                  f"(pip install 'rik[{extra}]')", file=sys.stderr)
