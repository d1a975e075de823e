"""Tables for the chapter "Beyond the paper": the schemes against the optimal loop, IPOPT's
check of the optimum, and the repetitive-motion tracker's gain."""
from __future__ import annotations

import pandas as pd

from .. import paper
from ..beyond.drift import repeat_path
from ..beyond.optimal import OptimalOptions, optimal_loop
from .tables import METHOD_NAMES, PRESET_LABELS, setup_name, setup_runs_if_computed, solve_paper
from ..core.options import Scheme1Options, Scheme2Options
from ..core.result import trajectory_length
from ..core.setups import paper_setup

# the grids each scheme's loop is compared on: Scheme 1's candidate nodes, s = j/grid, and
# Scheme 2's nodes, s = i/2**levels (the printed 201 and 257 points)
COMPARISON_GRIDS = {"scheme1": Scheme1Options().grid, "scheme2": 2 ** Scheme2Options().levels}


def optimum_comparison(keys=paper.SETUP_KEYS, schemes=None):
    """Each scheme (both presets) against the optimal loop on the same grid of node points.

    Scheme 2 is compared with the optimum on its nodes s = i/2**levels, Scheme 1 with the
    optimum on its candidate grid s = j/grid (:data:`COMPARISON_GRIDS`, the printed 257 and
    201 points). Returns (table, optima) where optima maps (key, grid) to the optimal Loop.
    The scheme loops are those of :func:`rik.report.tables.run_setup` when a page of the
    same book build has computed them; else Scheme 1 runs phase by phase in batches here (the
    same loop as node by node, faster). A dict passed as ``schemes`` receives the scheme loops,
    keyed (key, method, preset), for the chapter's later cells to reuse.
    """
    rows, optima = [], {}
    schemes = {} if schemes is None else schemes
    for key in keys:
        st = paper_setup(*key)
        known = setup_runs_if_computed(key) or {}
        for method, grid in COMPARISON_GRIDS.items():
            loops = {v: known.get((v, method)) for v in ("table", "described")}
            loops = {v: solve_paper(st, method, v, batch=True) if loop is None else loop
                     for v, loop in loops.items()}
            schemes.update({(key, method, v): loop for v, loop in loops.items()})
            best = optimal_loop(st.robot, st.path, st.q0, OptimalOptions(intervals=grid),
                                warm=loops["described"])
            optima[(key, grid)] = best
            for variant, loop in loops.items():
                rows.append({"set-up": setup_name(key), "method": METHOD_NAMES[method],
                             "preset": PRESET_LABELS[variant], "points": loop.n_points,
                             "length [°]": loop.length_deg, "optimum length [°]": best.length_deg,
                             "above optimum, length [%]": 100 * (loop.length_deg / best.length_deg - 1),
                             "above optimum, energy [%]": 100 * (loop.energy / best.energy - 1)})
    return pd.DataFrame(rows), optima


def ipopt_check(keys=paper.SETUP_KEYS, schemes=None, repeat=3):
    """rik's optimal loops (257 points) against IPOPT's from the same warm start, with times.

    The warm start is the described Scheme 2 loop, taken from ``schemes`` (as filled by
    :func:`optimum_comparison`) when it holds one. The times are medians of ``repeat`` runs
    of each, in turns (:func:`rik.bench.optimum_runs`).
    """
    import importlib.util
    import statistics

    from ..bench import optimum_runs

    if importlib.util.find_spec("casadi") is None:  # before any run, not after them
        raise ModuleNotFoundError("the IPOPT check needs casadi (pinned in requirements.txt)")

    rows, schemes = [], schemes or {}
    for key in keys:
        st = paper_setup(*key)
        warm = schemes.get((key, "scheme2", "described"))
        if warm is None:
            warm = solve_paper(st, "scheme2")
        runs, solves = optimum_runs(st, warm, repeat)  # from the same start
        ours, ours_s = runs[0], statistics.median(r.seconds for r in runs)
        (q, info), median = solves[0], {k: statistics.median(i[k] for _, i in solves)
                                        for k in ("seconds", "build_seconds")}
        rows.append({"set-up": setup_name(key), "rik length [°]": ours.length_deg,
                     "IPOPT length [°]": trajectory_length(q),
                     "difference [°]": trajectory_length(q) - ours.length_deg,
                     "KKT residual": ours.info["kkt_residual"],
                     "rik iterations": ours.info["sqp_iterations"],
                     "IPOPT iterations": info["iterations"],
                     "rik [s]": ours_s, "IPOPT solve [s]": median["seconds"],
                     "IPOPT build + solve [s]": median["seconds"] + median["build_seconds"]})
    return pd.DataFrame(rows)


def rmp_gains(key, gains, cycles=6):
    """The repetitive-motion tracker's gap after ``cycles`` cycles and its length, per gain κ."""
    st = paper_setup(*key)
    rows = []
    for c in gains:
        rec = repeat_path(st.robot, st.path, st.q0, "rmp", cycles, gain=c, tol=st.tol)
        rows.append({"gain κ": c, "gap after 1 cycle [°]": rec[0]["gap_deg"],
                     f"gap after {cycles} cycles [°]": rec[-1]["gap_deg"],
                     "length of the last cycle [°]": rec[-1]["length_deg"]})
    return pd.DataFrame(rows)
