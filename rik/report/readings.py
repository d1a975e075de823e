"""The readings of the paper's open points: each reading's effect on the printed lengths,
the screen of the PUMA's settings, and the matrix of the presets' options."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import paper
from ..core.band import NodeError
from ..core.options import NewtonOptions
from ..core.setups import TOL_SCALE, paper_setup
from ..core.robots import task_distance
from ..core.solve import options_for, solve
from ..beyond.sweep import SweepError, run_sweep
from .tables import METHOD_NAMES, PRESET_LABELS, setup_name, solve_paper



@dataclass(frozen=True)
class Reading:
    """One way to read an open point: the method and preset it changes, and the change."""

    point: str
    name: str
    method: str
    variant: str
    changes: dict = field(default_factory=dict)


# the iteration cap of the c = 0 reading; reaching it counts as a stall
MAX_ITER_C0 = 1000


_NEWTON = NewtonOptions()  # the presets' Newton settings, which the labels quote


# a reading that is both presets' setting runs in one of them, which its label names
TABLE_RUN, DESCRIBED_RUN = "both presets; run in the tables' reading", "both presets; run as described"


PRESET_DECREASE = f"sufficient decrease c = {_NEWTON.decrease:g} ({TABLE_RUN})"


FULL_STEP = f"full Newton step once shorter than Δ ({TABLE_RUN})"


WEIGHTS_CORRECTED = f"eq. (8) weights corrected ({DESCRIBED_RUN})"


OTHER_DECREASES = (0.25, 0.75)  # the factors c that open point 1 tries besides the presets'


READINGS = [
    Reading("1", PRESET_DECREASE, "scheme2", "table"),
    *(Reading("1", f"c = {c:g}", "scheme2", "table", {"decrease": c}) for c in OTHER_DECREASES),
    Reading("1", "c = 0, (17) as printed", "scheme2", "table",
            {"decrease": 0.0, "max_iter": MAX_ITER_C0}),
    Reading("2", FULL_STEP, "pinv", "table"),
    Reading("2", "always a step of Δ", "pinv", "table", {"full_step": False}),
    Reading("4", WEIGHTS_CORRECTED, "scheme1", "described"),
    Reading("4", "eq. (8) weights as printed", "scheme1", "described", {"weights": "printed"}),
    Reading("5", "eq. (11) neighbours i−1, i+1 (all at once)", "scheme2", "table", {"schedule": "all"}),
    Reading("5", "eq. (11) as printed: own iterate, i+1 (all at once)", "scheme2", "table",
            {"schedule": "all", "coupling": "printed"}),
    Reading("7", "Scheme 1: plain Newton from q(0) (tables' reading)", "scheme1", "table"),
    Reading("7", "Scheme 1: from the current loop, with eq. (10) (as described)", "scheme1",
            "described"),
    Reading("8", "Scheme 2: level by level from q(0) (tables' reading)", "scheme2", "table"),
    Reading("8", "Scheme 2: all nodes at once from q(0)", "scheme2", "table", {"schedule": "all"}),
    Reading("8", "Scheme 2: level by level from the current loop (as described)", "scheme2",
            "described"),
    Reading("9", "Scheme 2 with squared distances in f", "scheme2", "table", {"squared": True}),
    Reading("9", "Scheme 1 (as described) with squared distances in f", "scheme1", "described",
            {"squared": True}),
    Reading("11", f"tracker, tolerance {paper.NEWTON_TOL:g} in metres", "pinv", "table",
            {"tol": paper.NEWTON_TOL}),
    Reading("11", f"Scheme 1, tolerance {paper.NEWTON_TOL:g} in metres", "scheme1", "table",
            {"tol": paper.NEWTON_TOL}),
    Reading("11", f"Scheme 2, tolerance {paper.NEWTON_TOL:g} in metres", "scheme2", "table",
            {"tol": paper.NEWTON_TOL}),
    Reading("12", "1-D search over 8 splits", "scheme2", "table", {"n_search": 8}),
    Reading("12", f"1-D search over {_NEWTON.n_search} splits ({TABLE_RUN})", "scheme2",
            "table"),
    Reading("12", "1-D search over 64 splits", "scheme2", "table", {"n_search": 64}),
]


_RUNS: dict = {}      # (key, method, variant, changes) -> Loop or None (a stall)


_LENGTHS: dict = {}   # the same tags -> length in degrees (NaN: a stall), from the sweep too


def _reading_changes(key, changes):
    """Changes that differ from the set-up's own settings (the pendulum's tolerance is 0.001 in
    both readings of open point 11, so that change is dropped)."""
    st = paper_setup(*key)
    return {k: v for k, v in (changes or {}).items() if not (k == "tol" and v == st.tol)}


def _tag(key, method, variant, changes):
    return (tuple(key), method, variant, tuple(sorted(changes.items())))


def reading_loop(key, method, variant, changes=None, known=None):
    """The loop of one reading on one set-up (None if a node's run stalls), each run once.

    A reading that is just a preset takes its loop from ``known`` (a :func:`run_setup`
    result) when given.
    """
    changes = _reading_changes(key, changes)
    if not changes and known is not None and (variant, method) in known:
        return known[(variant, method)]
    tag = _tag(key, method, variant, changes)
    if tag not in _RUNS:
        try:
            _RUNS[tag] = solve_paper(paper_setup(*key), method, variant, **changes)
        except NodeError:
            _RUNS[tag] = None
    return _RUNS[tag]


def reading_length(key, method, variant, changes=None, known=None) -> float:
    """The length of :func:`reading_loop` (NaN for a stall), from the readings sweep if it ran."""
    tag = _tag(key, method, variant, _reading_changes(key, changes))
    if tag in _LENGTHS:
        return _LENGTHS[tag]
    loop = reading_loop(key, method, variant, changes, known)
    return np.nan if loop is None else loop.length_deg


@dataclass(frozen=True)
class ReadingRun:
    """One cell of the readings screen: a reading on one of the paper's set-ups."""

    reading: Reading
    key: tuple

    def inputs(self) -> dict:
        r = self.reading
        return {"setup": f"{self.key[0]} P{self.key[1]}", "open point": r.point, "reading": r.name,
                "method": r.method, "variant": r.variant,
                "changes": ", ".join(f"{k}={v!r}" for k, v in sorted(r.changes.items()))}


def run_reading(cell: ReadingRun) -> dict:
    """The loop length under one reading on one set-up; 'stalls' when a node's Newton run stalls.

    With the set-up's own tolerance (``Setup.tol``) unless the reading changes it. Scheme 1
    solves the nodes of each phase as one batch: the same loop as node by node (only its
    length is kept here), an order of magnitude sooner under the tables' reading.
    """
    r = cell.reading
    changes = _reading_changes(cell.key, r.changes)
    if r.method == "scheme1":
        changes = {**changes, "batch": True}
    try:
        loop = solve_paper(paper_setup(*cell.key), r.method, r.variant, **changes)
    except NodeError as exc:
        return {"length_deg": np.nan, "status": "stalls", "reason": str(exc)}
    return {"length_deg": loop.length_deg}


def _sweep_lengths(cells, **sweep_options) -> list[float]:
    """The loop lengths of ReadingRun cells through the sweep runner, in order (NaN: a stall);
    kept for :func:`reading_length` (the PUMA screen and the chapters reuse them)."""
    runs = run_sweep(run_reading, cells, ("length_deg",), **sweep_options)
    failed = runs[~runs["status"].isin(["ok", "stalls"])]
    if len(failed):  # only a stall is a reading's result; anything else is a fault to see
        row = failed.iloc[0]
        raise SweepError(f"reading {row['reading']!r} on {row['setup']}: {row['reason']}")
    lengths = [float(v) for v in runs["length_deg"]]
    for cell, value in zip(cells, lengths):
        r = cell.reading
        _LENGTHS[_tag(cell.key, r.method, r.variant, _reading_changes(cell.key, r.changes))] = value
    return lengths


def reading_effects(readings=READINGS, keys=paper.SETUP_KEYS, known=None, out=None,
                    scheduler=None, workers=None, progress=None) -> pd.DataFrame:
    """Length of the loop under each reading, per set-up (NaN where the run stalls).

    ``known`` maps set-up keys to results of ``rik.report.tables.run_setup``; a reading that
    is just a preset (no changes) takes its loop from there instead of solving again. The
    other (reading, set-up) pairs are the cells of one sweep
    (:func:`rik.beyond.sweep.run_sweep`; ``out``, ``scheduler``, ``workers``, ``progress``
    are its options).
    """
    def given(r, key):
        if _reading_changes(key, r.changes) or known is None:
            return None
        return known[key].get((r.variant, r.method))

    todo = [(i, key) for i, r in enumerate(readings) for key in keys if given(r, key) is None]
    cells = [ReadingRun(readings[i], key) for i, key in todo]
    length = dict(zip(todo, _sweep_lengths(cells, out=out, scheduler=scheduler,
                                           workers=workers, progress=progress)))
    rows = []
    for i, r in enumerate(readings):
        row = {"open point": r.point, "reading": r.name, "method": METHOD_NAMES[r.method]}
        for key in keys:
            loop = given(r, key)
            value = loop.length_deg if loop is not None else length[(i, key)]
            row[setup_name(key)] = value
        rows.append(row)
    return pd.DataFrame(rows)


def effects_of(effects, point) -> pd.DataFrame:
    """The rows of :func:`reading_effects` for one open point."""
    return effects[effects["open point"] == str(point)].drop(columns="open point")


# The screen of the PUMA's Scheme 2 cells: one factor changed at a time from the tables'
# reading. Factors that only act on the null-space search leave the tracker and the tables'
# Scheme 1 (plain Newton) untouched; the step Δ is printed (0.5°), so its rows are a
# sensitivity of Scheme 2 only.
_PUMA_TOL = f"{TOL_SCALE['puma'] * paper.NEWTON_TOL:.0e}".replace("e-0", "e-")  # 1e-4


SCREEN_PRESET = (f"tolerance {_PUMA_TOL} m, c = {_NEWTON.decrease:g}, {_NEWTON.n_search} splits, "
                 f"Δ = {paper.NEWTON_STEP_DEG:g}°")


SCREEN = [
    ("tables' reading", SCREEN_PRESET, {}),
    ("tolerance", f"{paper.NEWTON_TOL:g} m (the printed number in metres)",
     {"tol": paper.NEWTON_TOL}),
    ("sufficient decrease", "c = 0.25", {"decrease": 0.25}),
    ("sufficient decrease", "c = 0.75", {"decrease": 0.75}),
    ("1-D search splits", "8", {"n_search": 8}),
    ("1-D search splits", "64", {"n_search": 64}),
    ("step cap Δ", "0.25°", {"step": float(np.deg2rad(0.25))}),
    ("step cap Δ", "1°", {"step": float(np.deg2rad(1.0))}),
    ("distances in f", "squared", {"squared": True}),
    ("start", "the current loop (as described)", {"start": "trajectory"}),
]


SCREEN_ALL_CELLS = ("tol",)  # factors that also move the tracker's and Scheme 1's cells


def _screen_cells(changes):
    """(key, method, variant, changes, moves) of the 12 printed cells under one factor of
    :data:`SCREEN`; ``moves``: the factor acts on the cell (else it keeps the tables' run)."""
    for key in paper.SETUP_KEYS:
        for method in ("pinv", "scheme1", "scheme2"):
            moves = method == "scheme2" or any(k in changes for k in SCREEN_ALL_CELLS)
            variant, extra = "table", dict(changes)
            if extra.get("start") == "trajectory":
                variant, extra = "described", {}
            yield (key, method, variant if method == "scheme2" else "table",
                   extra if moves else {}, moves)


SCREEN_WITHIN = 0.001  # a printed length counts as matched within this relative difference


SCREEN_LENGTHS = sum(len(paper.TABLES[key]) for key in paper.SETUP_KEYS)  # the printed lengths


def puma_screen(known, within=SCREEN_WITHIN, scheduler=None, workers=None) -> pd.DataFrame:
    """Each factor of :data:`SCREEN` against the PUMA's Scheme 2 cells (difference in %), and
    how many of all 12 printed lengths fall within ``within`` (relative) under it.

    ``known`` maps every set-up key to its :func:`run_setup` result. The runs that neither it
    nor the readings screen (:func:`reading_effects`) holds are the cells of one sweep
    (``scheduler`` and ``workers`` are :func:`rik.beyond.sweep.run_sweep`'s options).
    """
    todo = {}
    for factor, setting, changes in SCREEN:
        for key, method, variant, extra, _ in _screen_cells(changes):
            own = _reading_changes(key, extra)
            tag = _tag(key, method, variant, own)
            if tag not in _LENGTHS and (own or (variant, method) not in known.get(key, {})):
                name = f"screen: {factor}, {setting}"  # what an error names
                todo.setdefault(tag, ReadingRun(Reading("screen", name, method, variant, extra),
                                                key))
    if todo:
        _sweep_lengths(list(todo.values()), scheduler=scheduler, workers=workers)
    rows = []
    for factor, setting, changes in SCREEN:
        row = {"factor": factor, "setting": setting}
        cells, counted = 0, True
        for key, method, variant, extra, moves in _screen_cells(changes):
            if method != "scheme2" and not moves and changes and "step" in changes:
                counted = False  # Δ would move these too; not run
            length = reading_length(key, method, variant, extra, known.get(key))
            printed = paper.TABLES[key][method].length_deg
            rel = length / printed - 1  # NaN for a stall
            cells += bool(abs(rel) <= within)
            if key[0] == "puma" and method == "scheme2":
                row[f"{setup_name(key)}, Scheme 2 [%]"] = 100 * rel
        row[f"of {SCREEN_LENGTHS} lengths within {100 * within:g} %"] = cells if counted else pd.NA
        rows.append(row)
    df = pd.DataFrame(rows)
    count = df.columns[-1]
    df[count] = df[count].astype("Int64")  # a count; missing where the cells were not run
    return df


MATRIX_OPTIONS = ("start", "optimise", "schedule", "weights", "coupling")


def preset_matrix(key=("pendulum", 1), names=MATRIX_OPTIONS,
                  methods=("scheme1", "scheme2")) -> pd.DataFrame:
    """What each preset sets for each method (start, optimisation, schedule, weights, ...).

    Read from the options the loops record, of short runs (grid = 8, levels = 3) on one
    set-up; '—' where a method does not read the option.
    """
    st = paper_setup(*key)
    rows = []
    for variant in ("described", "table"):
        for method in methods:
            if method == "pinv" and variant != "described":
                continue  # the tracker is the same in both presets
            short = {"levels": 3} if method == "scheme2" else {"grid": 8}
            opts = solve_paper(st, method, variant, **short).options
            reads = options_for(method, variant).reads
            row = {"preset": "both" if method == "pinv" else PRESET_LABELS[variant],
                   "id": variant, "method": METHOD_NAMES[method]}
            for n in names:
                # a loop records its method's options; its other settings may leave some unread
                value = _option(opts, n) if reads(n) else "—"
                if n == "step" and value != "—":
                    value = f"{np.rad2deg(value):g}°"
                if isinstance(value, bool):
                    value = "yes" if value else "no"
                row[n] = value if isinstance(value, str) else f"{value:g}"
            rows.append(row)
    return pd.DataFrame(rows)


def _option(opts, name):
    if name in opts:
        return opts[name]
    for value in opts.values():
        if isinstance(value, dict) and name in value:
            return value[name]
    return "—"


CREEP_FACTOR = 20  # how many times the c = 0 cap the creep check runs a stalled node


def c0_creep(key=("pendulum", 1)) -> dict:
    """How a Scheme 2 run of condition (17) as printed (c = 0, the tables' reading) stalls on
    set-up ``key``: the first node that does not converge (``c0_node_s``), its distance from
    its goal at q(0) (``c0_start_miss``), after :data:`MAX_ITER_C0` iterations
    (``c0_miss_cap``) and after ``CREEP_FACTOR`` times as many (``c0_miss_long``,
    ``c0_long_cap``; NaN if it converges there); the iterations it would still need at the pace
    of those between the two (``c0_more_iterations``); and the mean Newton iterations per node
    of the preset's run (``preset_iterations_per_node``), for comparison."""
    st = paper_setup(*key)

    def stalled(cap):
        try:
            solve(st.robot, st.path, st.q0, "scheme2", "table", decrease=0.0, max_iter=cap)
        except NodeError as exc:
            return exc
        return None

    at_cap, long = stalled(MAX_ITER_C0), stalled(CREEP_FACTOR * MAX_ITER_C0)
    if at_cap is None:
        raise ValueError(f"with c = 0 the run on {key} converges within {MAX_ITER_C0} "
                         "iterations per node: there is no stall to show")
    preset = solve(st.robot, st.path, st.q0, "scheme2", "table")
    same = long is not None and getattr(long, "s", None) == at_cap.s
    miss_long = float(long.residual) if same else float("nan")
    pace = (float(at_cap.residual) - miss_long) / ((CREEP_FACTOR - 1) * MAX_ITER_C0)
    return {"c0_node_s": float(at_cap.s),
            "c0_start_miss": float(task_distance(st.robot, at_cap.goal, st.robot.fk(st.q0))),
            "c0_miss_cap": float(at_cap.residual),
            "c0_miss_long": miss_long,
            "c0_long_cap": CREEP_FACTOR * MAX_ITER_C0,
            "c0_more_iterations": miss_long / pace if pace > 0 else float("inf"),
            "preset_iterations_per_node": preset.iterations / (preset.n_points - 2)}


def reading_summary(effects) -> dict:
    """The numbers the report quotes about :func:`reading_effects` (floats and ints)."""
    cols = [setup_name(k) for k in paper.SETUP_KEYS]
    by = effects.set_index("reading")[cols]
    search = by.loc[[PRESET_DECREASE, *(f"c = {c:g}" for c in OTHER_DECREASES),
                     "1-D search over 8 splits", "1-D search over 64 splits"]]
    printed = {c: paper.TABLES[k] for c, k in zip(cols, paper.SETUP_KEYS)}

    def excess(reading, method):
        return [100 * (by.loc[reading, c] / printed[c][method].length_deg - 1) for c in cols]

    all_at_once = excess("Scheme 2: all nodes at once from q(0)", "scheme2")
    levels = [abs(by.loc["Scheme 2: level by level from q(0) (tables' reading)", c]
                  - printed[c]["scheme2"].length_deg) for c in cols]
    return {
        "search_spread_pct": float(100 * (search.max() / search.min() - 1).max()),
        "c0_stalls": int(by.loc["c = 0, (17) as printed"].isna().sum()),
        "c0_runs": len(cols),
        "c_low": min(OTHER_DECREASES), "c_high": max(OTHER_DECREASES),
        # runs of the other search settings that stalled (a NaN length; the spread skips them)
        "search_stalls": int(search.isna().to_numpy().sum()),
        "all_excess_min": float(min(all_at_once)), "all_excess_max": float(max(all_at_once)),
        "levels_dev_max": float(max(levels)),
        "s1_table_dev_max": float(max(abs(e) for e in excess(
            "Scheme 1: plain Newton from q(0) (tables' reading)", "scheme1"))),
        "c0_max_iter": MAX_ITER_C0,
        "full_step_off_max_deg": float((by.loc["always a step of Δ"]
                                        - by.loc[FULL_STEP]).abs().max()),
        "weights_printed_max_pct": float(100 * (by.loc["eq. (8) weights as printed"]
                                                / by.loc[WEIGHTS_CORRECTED] - 1).abs().max()),
        "coupling_printed_min_pct": float(100 * (
            by.loc["eq. (11) as printed: own iterate, i+1 (all at once)"]
            / by.loc["eq. (11) neighbours i−1, i+1 (all at once)"] - 1).min()),
        "squared_max_pct": float(100 * (by.loc["Scheme 2 with squared distances in f"]
                                        / by.loc["Scheme 2: level by level from q(0) "
                                                 "(tables' reading)"] - 1).abs().max()),
    }


def screen_summary(screen) -> dict:
    """The numbers the book quotes about :func:`puma_screen`."""
    cells = [c for c in screen.columns if c.endswith(", Scheme 2 [%]")]
    count = [c for c in screen.columns if c.startswith("of ")][0]
    by = screen.set_index("setting")
    preset = by.loc[SCREEN_PRESET]
    metres = by.loc[f"{paper.NEWTON_TOL:g} m (the printed number in metres)"]
    others = screen[screen["factor"] != "tolerance"]
    return {
        "screen_metres_p1": float(metres[cells[0]]), "screen_metres_p2": float(metres[cells[1]]),
        "screen_preset_p1": float(preset[cells[0]]), "screen_preset_p2": float(preset[cells[1]]),
        "screen_metres_within": int(metres[count]), "screen_preset_within": int(preset[count]),
        "screen_best_within": int(screen[count].max()),
        "screen_best_setting": str(screen.loc[screen[count].idxmax(), "setting"]),
        "screen_best_factor": str(screen.loc[screen[count].idxmax(), "factor"]),
        "screen_rows": int(len(screen)),
        "screen_lengths": SCREEN_LENGTHS,
        "screen_within_pct": float(count.split("within ")[1].split(" %")[0]),
        # with the tolerance in metres, does any other factor bring a PUMA Scheme 2 cell below
        # the printed value? (the metres row itself is the tables' reading of before)
        "screen_metres_same_side": bool((metres[cells] > 0).all()),
        "screen_other_min_p2": float(others[cells[1]].min()),
        "screen_other_max_p2": float(others[cells[1]].max()),
    }
