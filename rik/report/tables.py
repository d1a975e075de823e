"""Tables that set our results beside the paper's (used by the book and the tests)."""
from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import paper
from ..tolerances import TOLERANCES
from ..core.band import NodeError
from ..core.paths import make_path
from ..core.options import NewtonOptions
from ..core.setups import TOL_SCALE, paper_setup, start_on_path
from ..core.solve import options_for, solve
from .cache import memo, stored
from ..beyond.sweep import SweepError, run_sweep

METHOD_NAMES = {"pinv": "pseudo-inverse", "scheme1": "Scheme 1", "scheme2": "Scheme 2"}
# how the book names the two presets of rik (ids 'described' and 'table') in tables and text
PRESET_LABELS = {"described": "as described", "table": "tables' reading"}


def solve_paper(st, method, variant="described", **changes):
    """:func:`rik.solve` on a paper set-up, with the set-up's tolerance (``Setup.tol``)."""
    return st.solve(method, variant, **changes)


SETUP_RUNS = (("table", "described"), ("pinv", "scheme1", "scheme2"))  # run_setup's defaults


def run_setup(key, variants=SETUP_RUNS[0], methods=SETUP_RUNS[1]):
    """Every (variant, method) loop of one of the paper's set-ups; pinv runs once.

    Within one book build the pages share these runs (:mod:`rik.report.cache`).
    """
    def compute():
        st = paper_setup(*key)
        loops = {}
        for m in methods:
            for v in (variants[:1] if m == "pinv" else variants):
                loops[(v, m)] = solve_paper(st, m, v)
        return loops

    return memo("run_setup", (tuple(key), tuple(variants), tuple(methods)), compute)


def setup_runs_if_computed(key):
    """:func:`run_setup` (default runs) of ``key`` if a page of this book build has computed
    it, else None: for a page that needs some of those loops but not their times."""
    return stored("run_setup", (tuple(key), *SETUP_RUNS))


def row_label(method, variant=None) -> str:
    """'pseudo-inverse', 'Scheme 1, as described', "Scheme 2, tables' reading", ..."""
    if method == "pinv" or variant is None:
        return METHOD_NAMES[method]
    return f"{METHOD_NAMES[method]}, {PRESET_LABELS[variant]}"


def table_comparison(key, loops) -> pd.DataFrame:
    """Table 1 or 2 for one path: the paper's row beside ours, per method and preset.

    The index names each row ('pinv', 'scheme1_table', 'scheme1_described', ...); columns are
    length_paper, length_ours (degrees), length_diff_pct, points_paper, points_ours,
    time_paper, time_ours (seconds) and ratio_paper, ratio_ours (time over the tracker's).
    """
    rows = paper.TABLES[key]
    pinv = next(loop for (v, m), loop in loops.items() if m == "pinv")
    out, index = [], []
    for (variant, method), loop in loops.items():
        printed = rows[method]
        index.append("pinv" if method == "pinv" else f"{method}_{variant}")
        out.append({
            "length_paper": printed.length_deg, "length_ours": loop.length_deg,
            "length_diff_pct": 100 * (loop.length_deg / printed.length_deg - 1),
            "points_paper": printed.n_points, "points_ours": loop.n_points,
            "time_paper": printed.seconds, "time_ours": loop.seconds,
            "ratio_paper": printed.seconds / rows["pinv"].seconds,
            "ratio_ours": loop.seconds / pinv.seconds,
        })
    return pd.DataFrame(out, index=index)


ROW_NAMES = {"pinv": row_label("pinv"),
             **{f"{m}_{v}": row_label(m, v) for m in ("scheme1", "scheme2")
                for v in ("table", "described")}}


@functools.cache
def _text_styler(cls):
    """``cls`` (pandas' Styler) whose text form is its table: IPython's plain-text display
    asks the class for ``_repr_pretty_``."""
    if "_repr_pretty_" in cls.__dict__:  # one of these already (stable_ids called twice)
        return cls

    def _repr_pretty_(self, printer, cycle):
        printer.text(self.data.to_string())

    return type("Table", (cls,), {"_repr_pretty_": _repr_pretty_, "__module__": __name__})


def stable_ids(styler):
    """``styler`` with its table's HTML id drawn from the table's content instead of at
    random (pandas' default), so that two builds of the book write the same page; and with
    the table's numbers as its text form (an executed notebook keeps it beside the HTML),
    not pandas' ``<Styler at 0x...>``, whose address differs from build to build."""
    styler.__class__ = _text_styler(type(styler))
    return styler.set_uuid(hashlib.sha1(styler.data.to_csv().encode()).hexdigest()[:10])


def styled_table(df, caption=None):
    """:func:`table_comparison` laid out like the paper's tables, paper and ours side by side,
    under ``caption`` (which table and path it is)."""
    cols = pd.MultiIndex.from_tuples([
        ("length [°]", "paper"), ("length [°]", "ours"), ("length [°]", "diff. [%]"),
        ("points", "paper"), ("points", "ours"), ("time [s]", "paper"), ("time [s]", "ours"),
        ("time / pinv", "paper"), ("time / pinv", "ours")])
    shown = pd.DataFrame(df[["length_paper", "length_ours", "length_diff_pct", "points_paper",
                             "points_ours", "time_paper", "time_ours", "ratio_paper",
                             "ratio_ours"]].to_numpy(), columns=cols,
                         index=[ROW_NAMES.get(i, i) for i in df.index])
    fmt = {c: "{:.2f}" for c in cols}
    fmt.update({("length [°]", "diff. [%]"): "{:+.2f}", ("points", "paper"): "{:.0f}",
                ("points", "ours"): "{:.0f}", ("time [s]", "ours"): "{:.3f}",
                ("time / pinv", "paper"): "{:.1f}", ("time / pinv", "ours"): "{:.1f}"})
    styler = stable_ids(shown.style.format(fmt))
    return styler.set_caption(caption) if caption else styler


def table_summary(tables) -> dict:
    """The numbers the text quotes about a set of :func:`table_comparison` tables (floats)."""
    frames = list(tables.values())

    def worst(col, rows, fn=abs):
        return float(max(fn(t.loc[r, col]) for t in frames for r in rows))

    lengths = {f"len_{k[0]}{k[1]}_{row}": float(v)
               for k, t in tables.items() for row, v in t["length_ours"].items()}
    return {
        **lengths,
        "pinv_worst_diff_deg": float(max(abs(t.loc["pinv", "length_ours"] - t.loc["pinv", "length_paper"])
                                         for t in frames)),
        "table_worst_diff_pct": worst("length_diff_pct", ["scheme1_table", "scheme2_table"]),
        "s1_table_worst_diff_deg": float(max(abs(t.loc["scheme1_table", "length_ours"]
                                                 - t.loc["scheme1_table", "length_paper"])
                                             for t in frames)),
        "s2_table_ratio_max": worst("ratio_ours", ["scheme2_table"], float),
        "s1_table_ratio_min": float(min(t.loc["scheme1_table", "ratio_ours"] for t in frames)),
        "described_ratio_max": worst("ratio_ours", ["scheme1_described", "scheme2_described"], float),
    }


def final_configurations(key, loop) -> pd.DataFrame:
    """The tracker's q(1) beside the one printed in Section 3, joint by joint."""
    printed = np.array(paper.PINV_FINAL_DEG[key])
    ours = loop.q_deg[-1]
    return pd.DataFrame({"joint": [f"q{j + 1}" for j in range(len(printed))],
                         "paper q(1) [°]": printed, "our q(1) [°]": ours,
                         "difference [°]": ours - printed})


# the classes of printed results, in the order the report summarises them
CHECK_CLASSES = ("tracker lengths", "tracker final configurations", "pendulum scheme lengths",
                 "PUMA scheme lengths", "point counts", "initial configurations")
SUBSTANTIVE, BY_CONSTRUCTION, INPUT = "substantive", "by construction", "input consistency"


def reproduction_checks(loops_by_key) -> pd.DataFrame:
    """Every number the paper prints against ours: value, difference, tolerance, verdict.

    ``loops_by_key`` maps each set-up key to the output of :func:`run_setup` (the 'table'
    preset is the one that claims the tables). Indexed by (set-up, quantity); the columns
    ``class`` (one of :data:`CHECK_CLASSES`) and ``kind`` say what a check is worth:
    'substantive' (a run could miss it), 'by construction' (holds whatever the run does: the
    point counts of the grids, q6 of the PUMA, which eq. (19) does not contain) or 'input
    consistency' (the printed q(0) lies on x(0)).
    """
    rows, index = [], []

    def add(setup, quantity, printed, ours, diff, tol, unit, cls, kind=SUBSTANTIVE):
        index.append((setup, quantity))
        rows.append({"paper": printed, "ours": ours, "difference": diff, "tolerance": tol,
                     "unit": unit, "verdict": "reproduced" if abs(diff) <= tol else "differs",
                     "class": cls, "kind": kind})

    for key, loops in loops_by_key.items():
        st = paper_setup(*key)
        name = setup_name(key)
        miss = float(np.linalg.norm(st.robot.fk(st.q0) - st.path(0.0)))
        add(name, "q(0) on x(0): ‖k(q(0)) − x(0)‖", 0.0, miss, miss, TOLERANCES["q0_miss"],
            "task units", "initial configurations", INPUT)
        for method in ("pinv", "scheme1", "scheme2"):
            loop = loops[("table", method)]
            printed = paper.TABLES[key][method]
            label = METHOD_NAMES[method]
            if method == "pinv":
                add(name, f"{label} length", printed.length_deg, loop.length_deg,
                    loop.length_deg - printed.length_deg, TOLERANCES["pinv_length_deg"], "°",
                    "tracker lengths")
            else:
                rel = loop.length_deg / printed.length_deg - 1
                add(name, f"{label} length", printed.length_deg, loop.length_deg, 100 * rel,
                    100 * TOLERANCES["scheme_length_rel"], "%", f"{_robot_word(key)} scheme lengths")
            add(name, f"{label} points", printed.n_points, loop.n_points,
                loop.n_points - printed.n_points, 0, "points", "point counts", BY_CONSTRUCTION)
        q_end = loops[("table", "pinv")].q_deg[-1]
        for j, (p, o) in enumerate(zip(paper.PINV_FINAL_DEG[key], q_end)):
            fixed = key[0] == "puma" and j == 5  # q6 does not enter eq. (19)
            add(name, f"pseudo-inverse q{j + 1}(1)", p, o, o - p, TOLERANCES["final_q_deg"], "°",
                "tracker final configurations", BY_CONSTRUCTION if fixed else SUBSTANTIVE)
    return pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(index, names=["set-up", "quantity"]))


def setup_name(key) -> str:
    """How the book names a paper set-up in its tables: 'pendulum, Path 1'."""
    return f"{key[0]}, Path {key[1]}"


def _robot_word(key):
    return "pendulum" if key[0] == "pendulum" else "PUMA"


def check_summary(checks) -> pd.DataFrame:
    """:func:`reproduction_checks` by class: how many checks, how many reproduced, the worst
    |difference| as a fraction of its tolerance, and what kind of check they are."""
    rows = []
    for cls in CHECK_CLASSES:
        part = checks[checks["class"] == cls]
        for kind in (SUBSTANTIVE, BY_CONSTRUCTION, INPUT):
            sub = part[part["kind"] == kind]
            if sub.empty:
                continue
            ratio = (sub["difference"].abs() / sub["tolerance"].where(sub["tolerance"] > 0))
            rows.append({"class": cls, "kind": kind, "checks": len(sub),
                         "reproduced": int((sub["verdict"] == "reproduced").sum()),
                         "worst |ours − paper| / tolerance": float(ratio.max())
                         if ratio.notna().any() else 0.0})
    return pd.DataFrame(rows)


def styled_checks(df):
    """:func:`reproduction_checks` laid out to fit the page: the unit joins the difference and
    the tolerance, and the index keeps set-up and quantity."""
    def with_unit(value, unit, fmt):
        unit = {"task units": "", "points": "", "°": "°", "%": " %"}.get(unit, f" {unit}")
        return f"{value:{fmt}}{unit}"

    shown = pd.DataFrame({
        "paper": df["paper"].map(lambda v: f"{v:.6g}"),
        "ours": df["ours"].map(lambda v: f"{v:.6g}"),
        "difference": [with_unit(d, u, "+.2g") for d, u in zip(df["difference"], df["unit"])],
        "tolerance": [with_unit(t, u, "g") for t, u in zip(df["tolerance"], df["unit"])],
        "verdict": df["verdict"],
        "kind": df["kind"].replace({INPUT: "input check"})}, index=df.index)
    shown.index = shown.index.set_levels(
        [lvl.str.replace(": ‖k(q(0)) − x(0)‖", "", regex=False) for lvl in shown.index.levels])
    return stable_ids(shown.style.set_table_attributes('class="rik-checks"'))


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

    ``known`` maps set-up keys to results of ``run_setup`` (in this module); a reading that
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


def motion_split(robot, loop) -> dict:
    """Split a loop's length into motion the task forces and motion in the null space.

    Each segment dq is projected at its midpoint onto the row space of J (J#J dq, the part
    that moves the tool) and onto the null space ((I − J#J) dq, self-motion). Returns the
    sums of the segment norms in degrees: 'total' (the length), 'task' and 'null'.
    """
    from ..core.newton import pseudo_inverse

    dq = np.diff(loop.q, axis=0)
    J = robot.jacobian(0.5 * (loop.q[1:] + loop.q[:-1]))
    Jp, _ = pseudo_inverse(J)  # the J# of eq. (6), damped near a singular configuration
    task = np.einsum("bij,bjk,bk->bi", Jp, J, dq)
    return {name: float(np.rad2deg(np.linalg.norm(part, axis=1).sum()))
            for name, part in (("total", dq), ("task", task), ("null", dq - task))}


def styled(df, precision=2, small=(), missing=None):
    """A pandas Styler with the book's number formats (no index column).

    A missing number reads "stalls" (a Newton run that did not reach its point), except in
    the columns of ``missing`` ({column: what a missing value there means}).
    """
    fmt = {c: f"{{:.{precision}f}}" for c in df.select_dtypes("number").columns}
    fmt.update({c: "{:+.2f}" for c in df.columns if "difference" in c})
    fmt.update({c: "{:.1e}" for c in small})
    fmt.update({c: "{:d}" for c in df.select_dtypes("integer").columns})
    styler = stable_ids(df.style.format(fmt, na_rep="stalls"))
    for column, text in (missing or {}).items():
        styler = styler.format(fmt.get(column), subset=[column], na_rep=text)
    return styler.hide(axis="index")


def preset_comparison(loops_by_key) -> pd.DataFrame:
    """The 'described' against the 'table' preset: length, Newton iterations and d of eq. (12)."""
    rows, index = [], []
    for key, loops in loops_by_key.items():
        for method in ("scheme1", "scheme2"):
            t, d = loops[("table", method)], loops[("described", method)]
            index.append((setup_name(key), METHOD_NAMES[method]))
            rows.append([t.length_deg, d.length_deg, 100 * (d.length_deg / t.length_deg - 1),
                         t.iterations, d.iterations, t.max_mid_error, d.max_mid_error])
    cols = pd.MultiIndex.from_tuples([
        ("length [°]", "table"), ("length [°]", "described"), ("length [°]", "diff. [%]"),
        ("Newton iterations", "table"), ("Newton iterations", "described"),
        ("d, eq. (12)", "table"), ("d, eq. (12)", "described")])
    return pd.DataFrame(rows, columns=cols,
                        index=pd.MultiIndex.from_tuples(index, names=["set-up", "method"]))


def styled_presets(df):
    fmt = {c: "{:.2f}" for c in df.columns}
    fmt.update({("length [°]", "diff. [%]"): "{:+.2f}",
                ("Newton iterations", "table"): "{:.0f}", ("Newton iterations", "described"): "{:.0f}",
                ("d, eq. (12)", "table"): "{:.1e}", ("d, eq. (12)", "described"): "{:.1e}"})
    return stable_ids(df.style.format(fmt))


def timing_ratios(loops_by_key, seconds=None) -> pd.DataFrame:
    """Each scheme's time over the tracker's time in the same process, beside the paper's ratio.

    ``seconds`` ({key: {(variant, method): s}}, e.g. rik.bench.median_seconds) replaces the
    loops' single-run times.
    """
    rows = []
    for key, loops in loops_by_key.items():
        t = {cell: loop.seconds for cell, loop in loops.items()} if seconds is None else seconds[key]
        pinv = t[("table", "pinv")]
        printed = paper.TABLES[key]
        for method in ("scheme1", "scheme2"):
            row = {"set-up": setup_name(key), "method": METHOD_NAMES[method],
                   "paper ratio": printed[method].seconds / printed["pinv"].seconds}
            for variant in ("table", "described"):
                row[f"ours, {variant}"] = t[(variant, method)] / pinv
            rows.append(row)
    return pd.DataFrame(rows)


def initial_configuration_checks() -> pd.DataFrame:
    """How far k(q(0)) of each printed q(0) is from x(0) of the printed path and of 0.1 of it."""
    rows = []
    for key in paper.SETUP_KEYS:
        st = paper_setup(*key)
        tool = st.robot.fk(st.q0)
        printed = make_path(key[1], center=paper.PATH_CENTER, radius=paper.PATH_RADIUS,
                            dim=st.robot.task_dim)(0.0)
        rows.append({"robot": key[0], "path": key[1],
                     "k(q(0))": ", ".join(f"{v:.4f}" for v in tool),
                     "miss of x(0)": float(np.linalg.norm(tool - printed)),
                     "miss of 0.1·x(0)": float(np.linalg.norm(tool - 0.1 * printed))})
    return pd.DataFrame(rows)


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


def snapping_effects(loops_by_key, methods=("pinv", "scheme2")) -> pd.DataFrame:
    """Lengths with q(0) snapped onto x(0) by Newton (to ``START_TOL``) against q(0) as
    printed."""
    rows = []
    for key, loops in loops_by_key.items():
        st = paper_setup(*key)
        snapped = start_on_path(st.robot, st.path, guess=st.q0)
        for method in methods:
            printed_q0 = loops[("table", method)]
            moved = solve(st.robot, st.path, snapped, method, "table", tol=st.tol)
            rows.append({"set-up": setup_name(key), "method": METHOD_NAMES[method],
                         "q(0) moved [°]": float(np.rad2deg(np.abs(snapped - st.q0).max())),
                         "length change [°]": moved.length_deg - printed_q0.length_deg,
                         "length change [%]": 100 * (moved.length_deg / printed_q0.length_deg - 1)})
    return pd.DataFrame(rows)


def batching_speedups(loops_by_key, cases) -> pd.DataFrame:
    """Scheme 2 solved node by node against the batched loop in ``loops_by_key``, per (key, preset)."""
    rows = []
    for key, variant in cases:
        st = paper_setup(*key)
        batched = loops_by_key[key][(variant, "scheme2")]
        single = solve_paper(st, "scheme2", variant, batch=False)
        rows.append({"set-up": setup_name(key), "preset": variant,
                     "node by node [s]": single.seconds, "batched [s]": batched.seconds,
                     "speed-up": single.seconds / batched.seconds,
                     "same loop": bool(np.abs(single.q - batched.q).max() < 1e-9)})
    return pd.DataFrame(rows)


# what "about the same length" and "much faster" mean in the verdicts on Section 3's claims
SAME_LENGTH_REL = 0.005   # as long as the scheme tolerance of the tables
MUCH_FASTER = 2.0         # at least twice as fast
# "almost the same" and "significantly different" lengths on the two paths: a spread under and
# over this, for every method (the paper calls its own pendulum spreads of up to 5.4 % with the
# schemes almost the same, against at least 44.7 % for the PUMA)
SIGNIFICANTLY_PCT = 10.0
SPREAD_METHODS = ("pinv", "scheme1", "scheme2")


def path_spreads(length=None) -> dict:
    """{robot: {method: how much longer one path's loop is than the other's [%]}}, for the
    tracker and both schemes, from ``length(key, method)`` (default: the paper's printed
    lengths of Tables 1 and 2)."""
    if length is None:
        def length(key, method):
            return paper.TABLES[key][method].length_deg
    out = {}
    for robot in ("pendulum", "puma"):
        out[robot] = {}
        for m in SPREAD_METHODS:
            a, b = length((robot, 1), m), length((robot, 2), m)
            out[robot][m] = 100 * (max(a, b) / min(a, b) - 1)
    return out


def section3_claims(loops_by_key) -> pd.DataFrame:
    """The paper's qualitative claims of Section 3, each with our measure and a verdict.

    Uses the tables' reading (the preset that reproduces the tables) and the times of the runs
    in ``loops_by_key`` (single runs: the orderings, not the seconds, are compared).
    """
    def length(key, m):
        return loops_by_key[key][("table", m)].length_deg

    def seconds(key, m):
        return loops_by_key[key][("table", m)].seconds

    pend = [k for k in loops_by_key if k[0] == "pendulum"]
    puma = [k for k in loops_by_key if k[0] == "puma"]
    schemes = ("scheme1", "scheme2")
    excess = max(length(k, m) / length(k, "pinv") - 1 for k in pend for m in schemes)
    paper_excess = max(paper.TABLES[k][m].length_deg / paper.TABLES[k]["pinv"].length_deg - 1
                       for k in pend for m in schemes)
    fastest = min(min(seconds(k, m) for m in schemes) / seconds(k, "pinv") for k in loops_by_key)
    s2_gain = min(seconds(k, "scheme1") / seconds(k, "scheme2") for k in loops_by_key)
    paper_s2_gain = min(paper.TABLES[k]["scheme1"].seconds / paper.TABLES[k]["scheme2"].seconds
                        for k in loops_by_key)
    order_puma = all(seconds(k, "pinv") < seconds(k, "scheme2") < seconds(k, "scheme1")
                     for k in puma)

    ours, printed = path_spreads(length), path_spreads()
    pend_ours, puma_ours = ours["pendulum"].values(), ours["puma"].values()
    pend_paper, puma_paper = printed["pendulum"].values(), printed["puma"].values()

    rows = [
        ("pendulum: the closed loops are shorter than the tracker's, or about as long",
         "longest scheme over the tracker [%]", 100 * excess, 100 * paper_excess,
         excess <= SAME_LENGTH_REL),
        ("the tracker is the fastest method",
         "fastest scheme over the tracker [time ratio]", fastest, min(
             min(paper.TABLES[k][m].seconds for m in schemes) / paper.TABLES[k]["pinv"].seconds
             for k in loops_by_key), fastest > 1),
        ("Scheme 2 is much faster than Scheme 1",
         "Scheme 1 time over Scheme 2 time, least", s2_gain, paper_s2_gain,
         s2_gain >= MUCH_FASTER),
        ("the PUMA keeps the ordering tracker < Scheme 2 < Scheme 1 in time",
         "ordering holds on both paths", "yes" if order_puma else "no", "yes", order_puma),
        ("the pendulum's lengths barely depend on the path, the PUMA's do",
         "spread between the paths [%]: the pendulum's largest / the PUMA's least (tracker, "
         "Scheme 1, Scheme 2)",
         f"{max(pend_ours):.1f} / {min(puma_ours):.1f}",
         f"{max(pend_paper):.1f} / {min(puma_paper):.1f}",
         max(pend_ours) < SIGNIFICANTLY_PCT < min(puma_ours)),
    ]

    def text(v):
        return f"{v:.2f}" if isinstance(v, float) else v

    return pd.DataFrame([{"claim": c, "measure": m, "ours": text(o), "paper": text(p),
                          "verdict": "holds" if ok else "does not hold"}
                         for c, m, o, p, ok in rows])


# the paper's figures: what each shows (in our words), the chapter that draws it again, what
# that drawing is made from and, for the joint trajectories of Section 3, the set-up whose
# loops it plots
PAPER_FIGURES = {
    1: ("the order in which Scheme 1 (a) and Scheme 2 (b) add node points", "03-elastic-band",
        "our Scheme 1 and Scheme 2 runs", None),
    2: ("one node's configuration moving from its start to its goal", "02-newton",
        "our Newton runs", None),
    3: ("the kinematic structure of the planar pendulum", "04-models-paths", "eq. (18)", None),
    4: ("the kinematic structure of the PUMA", "04-models-paths", "eq. (19)", None),
    5: ("Path 1 (a circle) and Path 2 (a Lissajous-like curve)", "04-models-paths",
        "eqs. (20) and (21)", None),
    6: ("the pendulum's joint trajectories on Path 1: tracker, Scheme 1, Scheme 2",
        "05-pendulum", "our loops", ("pendulum", 1)),
    7: ("the pendulum's joint trajectories on Path 2: tracker, Scheme 1, Scheme 2",
        "05-pendulum", "our loops", ("pendulum", 2)),
    8: ("postures of the pendulum along Path 2, for the three methods", "05-pendulum",
        "our loops", None),
    9: ("the PUMA's joint trajectories on Path 1: tracker, Scheme 1, Scheme 2", "06-puma",
        "our loops", ("puma", 1)),
    10: ("the PUMA's joint trajectories on Path 2: tracker, Scheme 1, Scheme 2", "06-puma",
         "our loops", ("puma", 2)),
}
# what Section 3 says of the joint trajectories, per robot: of the pendulum only that the
# tracker does not guarantee repeatability (its printed q(1) is not q(0)); of the PUMA that
# the tracker's loop does not close while both schemes' loops stay cyclic
FIGURE_TEXT = {
    "pendulum": "the tracker does not guarantee a closed loop (its printed q(1) is not q(0))",
    "puma": "the tracker's loop does not close; both schemes' loops stay cyclic",
}


def figure_checks(loops_by_key) -> pd.DataFrame:
    """Each of the paper's Figs. 1-10: what it shows, where the book draws it again and from
    what, what the paper's text says of it that a run can check, and our verdict.

    The printed images are not available, so no figure is compared image to image. For the
    joint trajectories (Figs. 6, 7, 9, 10) the text's statements (:data:`FIGURE_TEXT`) are
    checked on the loops of the tables' reading, which the figures plot: the tracker's gap
    ‖q(1) − q(0)‖ against the tolerance of the final configurations, and the schemes' loops
    closed (which the elastic band guarantees, and the pendulum's text takes for granted).
    """
    rows = []
    for number, (shows, chapter, source, key) in PAPER_FIGURES.items():
        ours = f"drawn from {source}"
        if key is None:
            said, verdict = "nothing beyond the caption", "drawn; nothing to check"
        else:
            loops = loops_by_key[key]
            gap = loops[("table", "pinv")].closure_deg
            closed = all(loops[("table", m)].closed for m in ("scheme1", "scheme2"))
            said = FIGURE_TEXT[key[0]]
            ours += (f": the tracker's gap {gap:.2f}°; Schemes 1 and 2 "
                     f"{'closed exactly' if closed else 'not closed'}")
            holds = closed and gap > TOLERANCES["final_q_deg"]
            verdict = "what the text says holds" if holds else "does not hold"
        rows.append({"paper's figure": f"Fig. {number}", "shows": shows, "drawn in": chapter,
                     "the text says": said, "ours": ours, "verdict": verdict})
    return pd.DataFrame(rows)


def d_by_phase(loop, robot, path) -> tuple[np.ndarray, np.ndarray]:
    """(node counts, d of eq. (12)) of the loops made of the nodes of phases 0..p of a run,
    one entry per phase p = 1, 2, ..."""
    from ..core.band import midpoint_distance

    counts, ds = [], []
    for p in range(1, int(loop.phase.max()) + 1):
        keep = loop.phase <= p
        s, q = loop.s[keep], loop.q[keep]
        counts.append(int(keep.sum()))
        ds.append(float(midpoint_distance(robot, path, s[:-1], s[1:], q[:-1], q[1:]).max()))
    return np.array(counts), np.array(ds)


def midpoint_error_slope(loop, robot, path, min_points=8) -> float:
    """Slope of log d (eq. 12) against log(number of nodes) over a run's phases.

    d is taken for the loop made of the nodes of phases 0..p (:func:`d_by_phase`), for every
    phase p with at least ``min_points`` nodes; a least-squares line through (log count, log d)
    gives the slope (−2 for an error that falls as the square of the node spacing).
    """
    counts, ds = d_by_phase(loop, robot, path)
    keep = counts >= min_points
    return float(np.polyfit(np.log(counts[keep]), np.log(ds[keep]), 1)[0])
