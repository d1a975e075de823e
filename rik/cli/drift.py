"""``python -m rik drift``: the methods' loops over repeated cycles of the path."""
from __future__ import annotations

import json
import sys

import numpy as np

from .. import __version__
from ..core.options import PRESETS, OptionError
from ..core.paths import parse_number
from ..progress import Progress
from ..core.solve import DEFAULT_VARIANT, METHODS
from .arguments import _error_text, UsageError
from .solve import (_name_found_start, _refuse_terms, _settings, _setup_for, _spans,
                    _warn_beyond_limits)


DRIFT_EXTRA = (("gap_m", "gap [m]"), ("limit_violation_deg", "limit excess [deg]"),
               ("limit_violation_m", "limit excess [m]"))  # the names solve's table uses

def cmd_drift(args):
    from ..beyond.drift import CLOSED_METHODS, CYCLE_FAILURES, OPEN_METHODS, repeat_path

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
        uncovered = [m for m in methods if m not in PRESETS[args.variant]]
        if uncovered:
            raise UsageError(f"--variant {args.variant}: the preset has no reading of method"
                             f"{'s' * (len(uncovered) > 1)} {', '.join(uncovered)}")
    if args.posture_cost is not None and "pink" not in methods:
        raise UsageError("--posture-cost is an option of the method pink (--methods pink)")
    if args.gain is not None and "rmp" not in methods:
        raise UsageError("--gain is an option of the method rmp (--methods rmp)")
    # the preset where it has a reading of the method (with the default methods: the others
    # run as described; named in --methods, they were refused above)
    variants = {m: args.variant if m in PRESETS[args.variant] else None for m in methods}
    chosen = _chosen(args, variants)  # refused by name before the set-up's work
    setup, note = _setup_for(args, chosen)
    # one run per posture cost for pink ('0' is pink without a posture task)
    runs = [(m, c) for m in methods for c in (_posture_costs(args.posture_cost) if m == "pink"
                                               else [None])]
    failed = []  # (label, error, cycles finished): a run that fails keeps those; the rest run
    # the paper's tolerance in the robot's units (1e-4 for the PUMA), as solve runs with it
    tol = {} if getattr(setup, "tol", None) is None else {"tol": setup.tol}
    with Progress(f"drift on {setup.label}") as progress:
        for k, (method, cost) in enumerate(runs):
            changes = {**tol, **chosen}
            if method == "pink":
                changes["posture_cost"] = cost
            elif method == "rmp" and args.gain is not None:
                changes["gain"] = args.gain
            try:
                records += repeat_path(setup.robot, setup.path, setup.q0, method, args.cycles,
                                       variants[method], **changes,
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
        _name_found_start(failed[0][1], args, setup)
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
    if args.json:  # each record names the rik that computed it, as a loop's JSON does
        print(json.dumps([{**r, "rik_version": __version__} for r in records], allow_nan=False))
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

def _chosen(args, variants) -> dict:
    """The ``--set`` options: every method of the run (``variants``: method -> the preset it
    runs with) reads each of them, or the one that does not is named (as ``solve`` names it),
    before any cycle runs."""
    from ..beyond.pink_ik import PINK_OPTIONS
    from ..core.solve import options_for

    chosen = _settings(args.set)
    if "posture_cost" in chosen:
        raise UsageError("--set posture_cost: give pink's costs as --posture-cost C,C,... "
                         "(one run per cost)")
    if "gain" in chosen and args.gain is not None:
        raise UsageError("give the gain once: --gain or --set gain=..., not both")
    if not chosen:
        return chosen
    _refuse_terms(chosen, [options_for(m, v) for m, v in variants.items() if m != "pink"])
    hint = ("; --set goes to every method of the run: name with --methods only those that "
            "read it")
    for method, variant in variants.items():
        if method == "pink":
            unread = sorted(set(chosen) - PINK_OPTIONS)
            if unread:
                raise UsageError(f"--set: method 'pink' does not read option {unread[0]!r}; "
                                 f"it reads {', '.join(sorted(PINK_OPTIONS))}{hint}")
            continue
        try:
            options_for(method, variant, **chosen)
        except OptionError as exc:  # the hint for an option it does not read, not a bad value
            unread = any(n not in METHODS[method].options.names() for n in chosen)
            raise UsageError(f"--set: {exc}{hint if unread else ''}") from None
    return chosen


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
