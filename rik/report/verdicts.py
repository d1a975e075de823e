"""Verdicts on what the paper claims and prints: the reproduction checks of each printed
number, the claims of Section 3 and the statements on Figs. 1-10."""
from __future__ import annotations


import numpy as np
import pandas as pd

from .. import paper
from ..tolerances import TOLERANCES
from ..core.paths import make_path
from ..core.setups import PATH_SCALE, paper_setup
from .tables import METHOD_NAMES, setup_name, stable_ids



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

    def add(setup, quantity, printed, ours, diff, tol, unit, cls, kind=SUBSTANTIVE, nearest=""):
        index.append((setup, quantity))
        rows.append({"paper": printed, "ours": ours, "difference": diff, "tolerance": tol,
                     "unit": unit, "verdict": "reproduced" if abs(diff) <= tol else "differs",
                     "class": cls, "kind": kind, "nearest": nearest})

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
            nearest = METHOD_NAMES[nearest_printed(key, loop.length_deg)]
            if method == "pinv":
                add(name, f"{label} length", printed.length_deg, loop.length_deg,
                    loop.length_deg - printed.length_deg, TOLERANCES["pinv_length_deg"], "°",
                    "tracker lengths", nearest=nearest)
            else:
                rel = loop.length_deg / printed.length_deg - 1
                add(name, f"{label} length", printed.length_deg, loop.length_deg, 100 * rel,
                    100 * TOLERANCES["scheme_length_rel"], "%", f"{_robot_word(key)} scheme lengths",
                    nearest=nearest)
            add(name, f"{label} points", printed.n_points, loop.n_points,
                loop.n_points - printed.n_points, 0, "points", "point counts", BY_CONSTRUCTION)
        q_end = loops[("table", "pinv")].q_deg[-1]
        for j, (p, o) in enumerate(zip(paper.PINV_FINAL_DEG[key], q_end)):
            fixed = key[0] == "puma" and j == 5  # q6 does not enter eq. (19)
            add(name, f"pseudo-inverse q{j + 1}(1)", p, o, o - p, TOLERANCES["final_q_deg"], "°",
                "tracker final configurations", BY_CONSTRUCTION if fixed else SUBSTANTIVE)
    return pd.DataFrame(rows, index=pd.MultiIndex.from_tuples(index, names=["set-up", "quantity"]))


def nearest_printed(key, length_deg) -> str:
    """The method ('pinv', 'scheme1' or 'scheme2') whose length the paper prints for set-up
    ``key`` nearest to ``length_deg``: where it is another method than the one that made the
    length, a match within the tolerance does not tell the methods apart.

    >>> nearest_printed(("pendulum", 1), 241.40)
    'scheme1'
    """
    rows = paper.TABLES[key]
    return min(("pinv", "scheme1", "scheme2"),
               key=lambda m: abs(rows[m].length_deg - length_deg))


def in_brief(loops_by_key) -> dict:
    """The counts a chapter's "In brief" states, for the set-ups of ``loops_by_key`` (as
    :func:`reproduction_checks` takes them): ``n`` substantive checks, ``ok`` of them
    reproduced; ``scheme_n`` scheme lengths, of which the tables' reading brings ``table_ok``
    within the tolerance of their printed row and puts ``table_own`` nearest their own row
    (:func:`nearest_printed`), of all the path's printed rows; the preset as described comes
    within the tolerance of ``desc_ok`` of them, ``desc_own`` of its lengths nearest their own
    row."""
    checks = reproduction_checks(loops_by_key)
    substantive = checks[checks["kind"] == SUBSTANTIVE]
    rows = [(k, m) for k in loops_by_key for m in ("scheme1", "scheme2")]

    def own(preset):
        return sum(nearest_printed(k, loops_by_key[k][(preset, m)].length_deg) == m
                   for k, m in rows)

    schemes = checks[checks["class"].str.endswith("scheme lengths")]
    return {"n": len(substantive), "ok": int((substantive["verdict"] == "reproduced").sum()),
            "scheme_n": len(rows), "table_ok": int((schemes["verdict"] == "reproduced").sum()),
            "table_own": own("table"), "desc_own": own("described"),
            "desc_ok": len(rows) - len(described_missed(loops_by_key))}


def described_missed(loops_by_key) -> list:
    """The scheme rows, as (set-up, method), whose length the preset as described does not
    bring within the tolerance of the printed one (the scheme-length check's)."""
    tol = TOLERANCES["scheme_length_rel"]
    return [(k, m) for k in loops_by_key for m in ("scheme1", "scheme2")
            if abs(loops_by_key[k][("described", m)].length_deg
                   / paper.TABLES[k][m].length_deg - 1) > tol]


def report_numbers(loops_by_key, checks=None) -> dict:
    """The numbers the reproduction report's summary states, by the name it glues each under.

    ``loops_by_key`` as :func:`reproduction_checks` takes it (the paper's four set-ups);
    ``checks`` its output, when already computed. The counts of checks (``n_checks``,
    ``n_substantive``, ... and per class ``cls_<class>_n``, ``_ok``, ``_worst``: the worst
    |difference| over its tolerance), each scheme row's difference from the printed length in
    % (``diff_<set-up>_<row>``), how many scheme rows the described preset reproduces too
    (``n_described_ok``, and the rows it misses in words, ``described_missed``), and how
    close the paper's own three lengths of one pendulum path lie (``paper_spread_pct``).
    """
    from .tables import table_comparison

    checks = reproduction_checks(loops_by_key) if checks is None else checks
    substantive = checks["kind"] == SUBSTANTIVE
    reproduced = checks["verdict"] == "reproduced"
    out = {"n_checks": len(checks), "n_reproduced": int(reproduced.sum()),
           "n_substantive": int(substantive.sum()),
           "n_substantive_reproduced": int((substantive & reproduced).sum()),
           "n_other": int((~substantive).sum()),
           "n_other_reproduced": int((~substantive & reproduced).sum())}
    summary = check_summary(checks)
    worst = summary.columns[-1]
    for row in summary.to_dict("records"):
        tag = row["class"].replace(" ", "_") + ("" if row["kind"] == SUBSTANTIVE else "_other")
        out.update({f"cls_{tag}_n": int(row["checks"]), f"cls_{tag}_ok": int(row["reproduced"]),
                    f"cls_{tag}_worst": float(row[worst])})
    tracker = summary[(summary["kind"] == SUBSTANTIVE)
                      & summary["class"].isin(CHECK_CLASSES[:2])][worst]
    out["tracker_worst"] = float(tracker.max())

    table = {key: table_comparison(key, loops) for key, loops in loops_by_key.items()}

    def diff(key, row):
        return float(table[key].loc[row, "length_diff_pct"])

    for key in table:
        for row in ("scheme1_table", "scheme1_described", "scheme2_table", "scheme2_described"):
            out[f"diff_{key[0]}{key[1]}_{row}"] = diff(key, row)
    puma = [k for k in table if k[0] == "puma"]
    out["described_s1_worst"] = max(abs(diff(k, "scheme1_described")) for k in table)
    out["puma_s2_offset_max"] = max(abs(diff(k, "scheme2_table")) for k in puma)
    # which scheme rows the described preset reproduces too, at the same tolerance
    tol_pct = 100 * TOLERANCES["scheme_length_rel"]
    rows = [(k, m) for k in table for m in ("scheme1", "scheme2")]
    missed = described_missed(loops_by_key)
    robot_of = {"puma": "the PUMA", "pendulum": "the pendulum"}
    brief = in_brief(loops_by_key)
    out.update({
        "scheme_tol_pct": tol_pct, "n_scheme_rows": len(rows),
        "n_described_ok": len(rows) - len(missed),
        "described_missed": "; ".join(
            f"{robot_of[k[0]]}'s {METHOD_NAMES[m]} on Path {k[1]} "
            f"({diff(k, m + '_described'):+.1f} %)" for k, m in missed) or "none",
        "n_table_closer": sum(abs(diff(k, f"{m}_table")) < abs(diff(k, f"{m}_described"))
                              for k, m in rows),
        # whose printed length each of ours lies nearest (the report's "nearest" column)
        "n_table_own": brief["table_own"], "n_described_own": brief["desc_own"]})
    # how far the tables' reading comes, and how close the paper's own methods lie: a match
    # within the tolerance cannot tell two methods apart where they differ by less than it
    for robot, tag in (("pendulum", "pend"), ("puma", "puma")):
        out[f"table_worst_{tag}"] = max(abs(diff(k, f"{m}_table")) for k in table
                                        if k[0] == robot for m in ("scheme1", "scheme2"))
    spread = {}
    for k in (k for k in table if k[0] == "pendulum"):
        lengths = [paper.TABLES[k][m].length_deg for m in SPREAD_METHODS]
        spread[k[1]] = 100 * (max(lengths) / min(lengths) - 1)
    out["paper_spread_path"] = min(spread, key=spread.get)
    out["paper_spread_pct"] = spread[out["paper_spread_path"]]
    return out


def _robot_word(key):
    return "pendulum" if key[0] == "pendulum" else "PUMA"


def check_summary(checks) -> pd.DataFrame:
    """:func:`reproduction_checks` by class: how many checks, how many reproduced, the worst
    |difference| as a fraction of its tolerance (an exact check, of tolerance 0, counts 0 when
    it holds and inf when it does not; a NaN difference counts inf), and what kind of check
    they are."""
    rows = []
    for cls in CHECK_CLASSES:
        part = checks[checks["class"] == cls]
        for kind in (SUBSTANTIVE, BY_CONSTRUCTION, INPUT):
            sub = part[part["kind"] == kind]
            if sub.empty:
                continue
            diff, tol = sub["difference"].abs().to_numpy(), sub["tolerance"].to_numpy()
            with np.errstate(divide="ignore", invalid="ignore"):
                ratio = np.where(tol > 0, diff / tol, np.where(diff == 0, 0.0, np.inf))
            # a difference that could not be computed (a NaN length) is no match either
            ratio = np.where(np.isnan(diff), np.inf, ratio)
            rows.append({"class": cls, "kind": kind, "checks": len(sub),
                         "reproduced": int((sub["verdict"] == "reproduced").sum()),
                         "worst |ours − paper| / tolerance": float(ratio.max())})
    return pd.DataFrame(rows)


def styled_checks(df):
    """:func:`reproduction_checks` laid out to fit the page: the unit joins the difference and
    the tolerance, and the index keeps set-up and quantity."""
    def with_unit(value, unit, fmt):
        unit = {"task units": "", "points": "", "°": "°", "%": " %"}.get(unit, f" {unit}")
        return f"{value:{fmt}}{unit}"

    def number(v):  # a small miss in two significant digits, not 0.000129191
        return f"{v:.2g}" if 0 < abs(v) < 0.01 else f"{v:.6g}"

    # the paper prints no value for q(0) on x(0): the 0 there is what the check requires
    required = [q.startswith("q(0) on x(0)") for q in df.index.get_level_values(-1)]
    shown = pd.DataFrame({
        "paper": ["0 (required)" if r else number(v) for r, v in zip(required, df["paper"])],
        "ours": df["ours"].map(number),
        "difference": [with_unit(d, u, "+.2g") for d, u in zip(df["difference"], df["unit"])],
        "tolerance": [with_unit(t, u, "g") for t, u in zip(df["tolerance"], df["unit"])],
        "verdict": df["verdict"],
        "nearest printed": df["nearest"],
        "kind": df["kind"].replace({INPUT: "input check"})}, index=df.index)
    shown.index = shown.index.set_levels(
        [lvl.str.replace(": ‖k(q(0)) − x(0)‖", "", regex=False) for lvl in shown.index.levels])
    return stable_ids(shown.style.set_table_attributes('class="rik-checks"'))


# the column of the miss from x(0) scaled as rik runs the PUMA's paths
SCALED_MISS = f"miss of {PATH_SCALE['puma']:g}·x(0)"


def initial_configuration_checks() -> pd.DataFrame:
    """How far k(q(0)) of each printed q(0) is from x(0) of the printed path and from x(0)
    scaled as rik runs the PUMA's paths (``PATH_SCALE``, column :data:`SCALED_MISS`)."""
    rows = []
    for key in paper.SETUP_KEYS:
        st = paper_setup(*key)
        tool = st.robot.fk(st.q0)
        printed = make_path(key[1], center=paper.PATH_CENTER, radius=paper.PATH_RADIUS,
                            dim=st.robot.task_dim)(0.0)
        rows.append({"robot": key[0], "path": key[1],
                     "k(q(0))": ", ".join(f"{v:.4f}" for v in tool),
                     "miss of x(0)": float(np.linalg.norm(tool - printed)),
                     SCALED_MISS: float(np.linalg.norm(tool - PATH_SCALE["puma"] * printed))})
    return pd.DataFrame(rows)


# what "about the same length" and "much faster" mean in the verdicts on Section 3's claims
SAME_LENGTH_REL = TOLERANCES["scheme_length_rel"]  # as long as the scheme tolerance of the tables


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


# the readings the claims of Section 3 are judged under: the preset that reproduces the
# tables, and the schemes as the text describes them (the two differ most in time)
CLAIM_READINGS = {"table": "the tables' reading", "described": "as described"}


def section3_claims(loops_by_key) -> pd.DataFrame:
    """The paper's qualitative claims of Section 3, each with our measure and a verdict, under
    each reading of :data:`CLAIM_READINGS` (column ``reading``; claims in the same order in
    each).

    Uses the schemes' runs of both presets in ``loops_by_key`` and the tracker's of the
    tables' reading, and their times (single runs: the orderings, not the seconds, are
    compared).
    """
    rows = []
    for preset, reading in CLAIM_READINGS.items():
        rows += [{"reading": reading, **row} for row in _claims(loops_by_key, preset)]
    return pd.DataFrame(rows)


def _claims(loops_by_key, preset) -> list[dict]:
    """:func:`section3_claims`'s rows for the runs of one preset; the tracker runs once
    (:func:`rik.report.tables.run_setup`), and its run serves both readings."""
    def run(key, m):
        return loops_by_key[key][("table" if m == "pinv" else preset, m)]

    def length(key, m):
        return run(key, m).length_deg

    def seconds(key, m):
        return run(key, m).seconds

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

    return [{"claim": c, "measure": m, "ours": text(o), "paper": text(p),
             "verdict": "holds" if ok else "does not hold"} for c, m, o, p, ok in rows]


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
                     f"{'closed exactly (as the band makes them)' if closed else 'not closed'}")
            holds = closed and gap > TOLERANCES["final_q_deg"]
            verdict = "what the text says holds" if holds else "does not hold"
        rows.append({"paper's figure": f"Fig. {number}", "shows": shows, "drawn in": chapter,
                     "the text says": said, "ours": ours, "verdict": verdict})
    return pd.DataFrame(rows)
