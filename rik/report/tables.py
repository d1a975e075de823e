"""Tables that set our results beside the paper's (used by the book and the tests)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .. import paper
from ..tolerances import TOLERANCES
from ..core.band import NodeError
from ..core.paths import make_path
from ..core.setups import paper_setup, start_on_path
from ..core.solve import solve
from ..beyond.parallel import parallel_map

METHOD_NAMES = {"pinv": "pseudo-inverse", "scheme1": "Scheme 1", "scheme2": "Scheme 2"}


def run_setup(key, variants=("table", "described"), methods=("pinv", "scheme1", "scheme2")):
    """Every (variant, method) loop of one of the paper's set-ups; pinv runs once."""
    st = paper_setup(*key)
    loops = {}
    for m in methods:
        for v in (variants[:1] if m == "pinv" else variants):
            loops[(v, m)] = solve(st.robot, st.path, st.q0, m, v)
    return loops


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


ROW_NAMES = {"pinv": "pseudo-inverse", "scheme1_table": "Scheme 1 (table)",
             "scheme1_described": "Scheme 1 (described)", "scheme2_table": "Scheme 2 (table)",
             "scheme2_described": "Scheme 2 (described)"}


def styled_table(df):
    """:func:`table_comparison` laid out like the paper's tables, paper and ours side by side."""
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
    return shown.style.format(fmt)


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


def reproduction_checks(loops_by_key) -> pd.DataFrame:
    """Every number the paper prints against ours: value, difference, tolerance, verdict.

    ``loops_by_key`` maps each set-up key to the output of :func:`run_setup` (the 'table'
    preset is the one that claims the tables). Indexed by (set-up, quantity).
    """
    rows, index = [], []

    def add(setup, quantity, printed, ours, diff, tol, unit):
        index.append((setup, quantity))
        rows.append({"paper": printed, "ours": ours, "difference": diff, "tolerance": tol,
                     "unit": unit, "verdict": "reproduced" if abs(diff) <= tol else "differs"})

    for key, loops in loops_by_key.items():
        st = paper_setup(*key)
        name = f"{key[0]}, Path {key[1]}"
        miss = float(np.linalg.norm(st.robot.fk(st.q0) - st.path(0.0)))
        add(name, "q(0) on x(0): ‖k(q(0)) − x(0)‖", 0.0, miss, miss, TOLERANCES["q0_miss"],
            "task units")
        for method in ("pinv", "scheme1", "scheme2"):
            loop = loops[("table", method)]
            printed = paper.TABLES[key][method]
            label = METHOD_NAMES[method]
            if method == "pinv":
                add(name, f"{label} length", printed.length_deg, loop.length_deg,
                    loop.length_deg - printed.length_deg, TOLERANCES["pinv_length_deg"], "°")
            else:
                rel = loop.length_deg / printed.length_deg - 1
                add(name, f"{label} length", printed.length_deg, loop.length_deg, 100 * rel,
                    100 * TOLERANCES["scheme_length_rel"], "%")
            add(name, f"{label} points", printed.n_points, loop.n_points,
                loop.n_points - printed.n_points, 0, "points")
        q_end = loops[("table", "pinv")].q_deg[-1]
        for j, (p, o) in enumerate(zip(paper.PINV_FINAL_DEG[key], q_end)):
            add(name, f"pseudo-inverse q{j + 1}(1)", p, o, o - p, TOLERANCES["final_q_deg"], "°")
    return pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(index, names=["set-up", "quantity"]))


def styled_checks(df):
    """:func:`reproduction_checks` with the book's number formats."""
    return df.style.format({"paper": "{:.6g}", "ours": "{:.6g}", "difference": "{:+.2g}",
                            "tolerance": "{:g}"})


@dataclass(frozen=True)
class Reading:
    """One way to read an open point: the method and preset it changes, and the change."""

    point: str
    name: str
    method: str
    variant: str
    changes: dict = field(default_factory=dict)


READINGS = [
    Reading("1", "sufficient decrease c = 0.5 (default)", "scheme2", "table"),
    Reading("1", "c = 0.25", "scheme2", "table", {"decrease": 0.25}),
    Reading("1", "c = 0.75", "scheme2", "table", {"decrease": 0.75}),
    # a node needs about 250 iterations from q(0); four times that counts as a stall
    Reading("1", "c = 0, (17) as printed", "scheme2", "table", {"decrease": 0.0, "max_iter": 1000}),
    Reading("—", "1-D search over 8 splits", "scheme2", "table", {"n_search": 8}),
    Reading("—", "1-D search over 64 splits", "scheme2", "table", {"n_search": 64}),
    Reading("2", "full Newton step once shorter than Δ (default)", "pinv", "table"),
    Reading("2", "always a step of Δ", "pinv", "table", {"full_step": False}),
    Reading("4", "eq. (8) weights corrected (default)", "scheme1", "described"),
    Reading("4", "eq. (8) weights as printed", "scheme1", "described", {"weights": "printed"}),
    Reading("5", "eq. (11) neighbours i−1, i+1 (all at once)", "scheme2", "table", {"schedule": "all"}),
    Reading("5", "eq. (11) as printed: own iterate, i+1 (all at once)", "scheme2", "table",
            {"schedule": "all", "coupling": "printed"}),
    Reading("7", "Scheme 1: plain Newton from q(0) (table)", "scheme1", "table"),
    Reading("7", "Scheme 1: from the current loop, with eq. (10) (described)", "scheme1", "described"),
    Reading("8", "Scheme 2: level by level from q(0) (table)", "scheme2", "table"),
    Reading("8", "Scheme 2: all nodes at once from q(0)", "scheme2", "table", {"schedule": "all"}),
    Reading("8", "Scheme 2: level by level from the current loop (described)", "scheme2", "described"),
    Reading("9", "Scheme 2 with squared distances in f", "scheme2", "table", {"squared": True}),
    Reading("9", "Scheme 1 (described) with squared distances in f", "scheme1", "described",
            {"squared": True}),
]


def reading_effects(readings=READINGS, keys=paper.SETUP_KEYS, known=None, workers=None) -> pd.DataFrame:
    """Length of the loop under each reading, per set-up (NaN where the run stalls).

    ``known`` maps set-up keys to :func:`run_setup` results; a reading that is just a preset
    (no changes) takes its loop from there instead of solving again. The other runs are
    independent and share the cores (``workers`` processes, default all; 1 runs them here):
    only their lengths are read, never their times.
    """
    lengths, jobs, cells = {}, [], []
    for i, r in enumerate(readings):
        for key in keys:
            loop = None if r.changes or known is None else known[key].get((r.variant, r.method))
            if loop is not None:
                lengths[(i, key)] = loop.length_deg
            else:
                jobs.append((r, key))
                cells.append((i, key))
    lengths.update(zip(cells, parallel_map(_reading_length, jobs, workers=workers)))
    rows = []
    for i, r in enumerate(readings):
        row = {"open point": r.point, "reading": r.name, "method": METHOD_NAMES[r.method]}
        row.update({f"{key[0]} P{key[1]}": lengths[(i, key)] for key in keys})
        rows.append(row)
    return pd.DataFrame(rows)


def _reading_length(job) -> float:
    """The loop length of one (reading, set-up key), NaN where a node cannot be reached."""
    r, key = job
    st = paper_setup(*key)
    try:
        return solve(st.robot, st.path, st.q0, r.method, r.variant, **r.changes).length_deg
    except NodeError:
        return np.nan


def styled(df, precision=2, small=()):
    """A pandas Styler with the book's number formats (no index column)."""
    fmt = {c: f"{{:.{precision}f}}" for c in df.select_dtypes("number").columns}
    fmt.update({c: "{:+.2f}" for c in df.columns if "difference" in c})
    fmt.update({c: "{:.1e}" for c in small})
    fmt.update({c: "{:d}" for c in df.select_dtypes("integer").columns})
    return df.style.format(fmt, na_rep="stalls").hide(axis="index")


def preset_comparison(loops_by_key) -> pd.DataFrame:
    """The 'described' against the 'table' preset: length, Newton iterations and d of eq. (12)."""
    rows, index = [], []
    for key, loops in loops_by_key.items():
        for method in ("scheme1", "scheme2"):
            t, d = loops[("table", method)], loops[("described", method)]
            index.append((f"{key[0]}, Path {key[1]}", METHOD_NAMES[method]))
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
    return df.style.format(fmt)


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
            row = {"set-up": f"{key[0]}, Path {key[1]}", "method": METHOD_NAMES[method],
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
    cols = [f"{k[0]} P{k[1]}" for k in paper.SETUP_KEYS]
    by = effects.set_index("reading")[cols]
    search = by.loc[["sufficient decrease c = 0.5 (default)", "c = 0.25", "c = 0.75",
                     "1-D search over 8 splits", "1-D search over 64 splits"]]
    printed = {c: paper.TABLES[k] for c, k in zip(cols, paper.SETUP_KEYS)}

    def excess(reading, method):
        return [100 * (by.loc[reading, c] / printed[c][method].length_deg - 1) for c in cols]

    all_at_once = excess("Scheme 2: all nodes at once from q(0)", "scheme2")
    levels = [abs(by.loc["Scheme 2: level by level from q(0) (table)", c]
                  - printed[c]["scheme2"].length_deg) for c in cols]
    return {
        "search_spread_pct": float(100 * (search.max() / search.min() - 1).max()),
        "c0_stalls": int(by.loc["c = 0, (17) as printed"].isna().sum()),
        "all_excess_min": float(min(all_at_once)), "all_excess_max": float(max(all_at_once)),
        "levels_dev_max": float(max(levels)),
        "s1_table_dev_max": float(max(abs(e) for e in excess(
            "Scheme 1: plain Newton from q(0) (table)", "scheme1"))),
    }


def snapping_effects(loops_by_key, methods=("pinv", "scheme2")) -> pd.DataFrame:
    """Lengths with q(0) snapped onto x(0) by Newton (to 1e-6) against q(0) as printed."""
    rows = []
    for key, loops in loops_by_key.items():
        st = paper_setup(*key)
        snapped = start_on_path(st.robot, st.path, guess=st.q0)
        for method in methods:
            printed_q0 = loops[("table", method)]
            moved = solve(st.robot, st.path, snapped, method, "table")
            rows.append({"set-up": f"{key[0]}, Path {key[1]}", "method": METHOD_NAMES[method],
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
        single = solve(st.robot, st.path, st.q0, "scheme2", variant, batch=False)
        rows.append({"set-up": f"{key[0]}, Path {key[1]}", "preset": variant,
                     "node by node [s]": single.seconds, "batched [s]": batched.seconds,
                     "speed-up": single.seconds / batched.seconds,
                     "same loop": bool(np.abs(single.q - batched.q).max() < 1e-9)})
    return pd.DataFrame(rows)
