"""Tables that set our results beside the paper's (used by the book and the tests)."""
from __future__ import annotations

import functools
import hashlib

import numpy as np
import pandas as pd

from .. import paper
from ..core.setups import paper_setup, start_on_path
from ..core.solve import solve
from .cache import memo, stored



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
    """The numbers the text quotes about a set of :func:`table_comparison` tables (floats),
    and ``table_ordering_words``: whether the paper's ordering in time (the tracker fastest,
    Scheme 2 much faster than Scheme 1: :data:`rik.report.verdicts.MUCH_FASTER`) holds in
    the tables' reading of these runs, as words."""
    from .verdicts import MUCH_FASTER  # (verdicts builds on this module)

    frames = list(tables.values())
    ordered = all(t.loc[f"{m}_table", "ratio_ours"] > 1 for t in frames
                  for m in ("scheme1", "scheme2")) and all(
        t.loc["scheme1_table", "time_ours"] >= MUCH_FASTER * t.loc["scheme2_table", "time_ours"]
        for t in frames)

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
        "table_ordering_words": "holds" if ordered else "does not hold in this run",
    }


def final_configurations(key, loop) -> pd.DataFrame:
    """The tracker's q(1) beside the one printed in Section 3, joint by joint."""
    printed = np.array(paper.PINV_FINAL_DEG[key])
    ours = loop.q_deg[-1]
    return pd.DataFrame({"joint": [f"q{j + 1}" for j in range(len(printed))],
                         "paper q(1) [°]": printed, "our q(1) [°]": ours,
                         "difference [°]": ours - printed})


def setup_name(key) -> str:
    """How the book names a paper set-up in its tables: 'pendulum, Path 1'."""
    return f"{key[0]}, Path {key[1]}"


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
