"""``python -m rik bench``: every method of both presets on the paper's four set-ups.

Times are medians of ``repeat`` runs in one process after a warm-up, and each is also given
as a ratio to the pseudo-inverse tracker's median in the same run — the only comparison with
the paper's Mathematica timings that means anything (NOTES open point 10).
"""
from __future__ import annotations

import statistics

import numpy as np

from . import paper
from .core.options import VARIANTS
from .core.setups import paper_setups
from .core.solve import solve

# (method, batch): Scheme 2 runs vectorised and, for comparison, node by node
CELLS = [("pinv", True), ("scheme1", True), ("scheme2", True), ("scheme2", False)]

# speed targets (issue 3): ratio to the pseudo-inverse time, per preset and method
TARGETS = {("described", "scheme2"): 4.0, ("described", "scheme1"): 19.0}
BATCH_SPEEDUP_TARGET = 10.0
OPTIMUM_SPEEDUP_TARGET = 3.0


def _run(st, method, variant, batch):
    changes = {} if batch else {"batch": False}
    return solve(st.robot, st.path, st.q0, method, variant, **changes)


def run_bench(repeat=3, setups=None, variants=VARIANTS, progress=None, arms=None) -> list[dict]:
    """Time every (preset, method) on each set-up; returns one record per cell.

    Record fields: robot, path, method, variant, batch, seconds (median), ratio_to_pinv,
    paper_ratio (the paper's time over its pseudo-inverse time, Tables 1-2), iterations,
    fk_evals, length_deg, n_points; batched Scheme 2 also has speedup_vs_node_by_node, and the
    node-by-node record max_q_difference (radians) to the batched loop.
    """
    if arms is None:  # the full bench (no set-ups chosen) also times the Panda from URDF
        arms = setups is None
    setups = setups if setups is not None else paper_setups()
    cells = [(v, m, b) for v in variants for m, b in CELLS]
    for v, m, b in cells:  # warm-up: imports, caches, first-call costs
        _run(setups[0], m, v, b)
    records, done, total = [], 0, len(setups) * len(cells)
    for st in setups:
        loops = {}
        for v, m, b in cells:
            runs = [_run(st, m, v, b) for _ in range(repeat)]
            loops[(v, m, b)] = runs[0], statistics.median(r.seconds for r in runs)
            done += 1
            if progress:
                progress(done, total)
        for v, m, b in cells:
            loop, seconds = loops[(v, m, b)]
            pinv_seconds = loops[(v, "pinv", True)][1]
            rec = {
                "robot": st.robot.name, "path": st.path.name, "method": m, "variant": v,
                # vectorised over nodes? (the tracker and the presets' Scheme 1 are sequential)
                "batch": bool(loop.options.get("batch", False)), "seconds": seconds,
                "ratio_to_pinv": seconds / pinv_seconds,
                "paper_ratio": _paper_ratio(st.key, m), "iterations": loop.iterations,
                "fk_evals": loop.fk_evals, "length_deg": loop.length_deg,
                "n_points": loop.n_points,
            }
            if m == "scheme2":
                other = loops[(v, m, not b)]
                if b:
                    rec["speedup_vs_node_by_node"] = other[1] / seconds
                else:
                    rec["max_q_difference"] = float(np.abs(loop.q - other[0].q).max())
            records.append(rec)
        records += _optimum_records(st, loops[("described", "scheme2", True)][0],
                                    loops[("described", "pinv", True)][1], repeat)
    if arms:
        from .beyond.arm_bench import panda_records

        records += panda_records(repeat)
    return records


def _optimum_records(st, warm, pinv_seconds, repeat):
    """rik's optimal loop and IPOPT's on the same problem, from the same Scheme 2 warm start."""
    from .beyond.ipopt import ipopt_loop
    from .beyond.optimal import optimal_loop
    from .core.result import trajectory_length

    runs = [optimal_loop(st.robot, st.path, st.q0, warm=warm) for _ in range(repeat)]
    ours = statistics.median(r.seconds for r in runs)
    opt = runs[0]
    base = {"robot": st.robot.name, "path": st.path.name, "variant": "described", "batch": True,
            "paper_ratio": None, "n_points": opt.n_points}
    rec = {**base, "method": "optimal", "seconds": ours, "ratio_to_pinv": ours / pinv_seconds,
           "iterations": opt.iterations, "fk_evals": opt.fk_evals, "length_deg": opt.length_deg,
           "kkt_residual": opt.info["kkt_residual"]}
    try:
        ipopt_runs = [ipopt_loop(st.robot, st.path, st.q0, warm) for _ in range(repeat)]
    except ImportError:  # casadi is pinned in requirements.txt; without it there is no check
        return [rec]
    total = statistics.median(i["seconds"] + i["build_seconds"] for _, i in ipopt_runs)
    solve_only = statistics.median(i["seconds"] for _, i in ipopt_runs)
    q, info = ipopt_runs[0]
    length = trajectory_length(q)
    rec.update(speedup_vs_ipopt=total / ours, speedup_vs_ipopt_solve=solve_only / ours)
    ipopt = {**base, "method": "ipopt", "seconds": total, "ratio_to_pinv": total / pinv_seconds,
             "solve_seconds": solve_only, "build_seconds": total - solve_only,
             "iterations": info["iterations"], "fk_evals": 0, "length_deg": length,
             "length_diff_to_optimal_deg": length - opt.length_deg, "status": info["status"]}
    return [rec, ipopt]


def _paper_ratio(key, method):
    rows = paper.TABLES.get(key)
    return None if rows is None else rows[method].seconds / rows["pinv"].seconds


def target_report(records) -> list[str]:
    """One line per speed target: how many cells meet it."""
    lines = []
    for (variant, method), limit in TARGETS.items():
        cells = [r for r in records if r["variant"] == variant and r["method"] == method
                 and r["batch"] and r["robot"] != "panda"]  # the Panda has its own targets
        if cells:
            met = sum(r["ratio_to_pinv"] <= limit for r in cells)
            worst = max(r["ratio_to_pinv"] for r in cells)
            lines.append(f"{variant} {method} / pinv <= {limit:g}: {met}/{len(cells)} set-ups "
                         f"(worst {worst:.2f})")
    opt = [r for r in records if "speedup_vs_ipopt" in r]
    if opt:
        met = sum(r["speedup_vs_ipopt"] >= OPTIMUM_SPEEDUP_TARGET for r in opt)
        lines.append(f"optimal vs IPOPT (build + solve) >= {OPTIMUM_SPEEDUP_TARGET:g}x: "
                     f"{met}/{len(opt)} set-ups (lowest {min(r['speedup_vs_ipopt'] for r in opt):.1f}x;"
                     f" against IPOPT's solve call alone: lowest "
                     f"{min(r['speedup_vs_ipopt_solve'] for r in opt):.2f}x)")
        agree = [abs(r["length_diff_to_optimal_deg"]) for r in records if r["method"] == "ipopt"]
        lines.append(f"optimal vs IPOPT length: largest difference {max(agree):.2e} deg")
    if any(r["robot"] == "panda" for r in records):
        from .beyond.arm_bench import panda_target_report

        lines += panda_target_report(records)
    for variant in sorted({r["variant"] for r in records if r["variant"]}):
        cells = [r for r in records if r["variant"] == variant and "speedup_vs_node_by_node" in r]
        if cells:
            met = sum(r["speedup_vs_node_by_node"] >= BATCH_SPEEDUP_TARGET for r in cells)
            low = min(r["speedup_vs_node_by_node"] for r in cells)
            lines.append(f"{variant} scheme2 batched vs node by node >= {BATCH_SPEEDUP_TARGET:g}x: "
                         f"{met}/{len(cells)} set-ups (lowest {low:.1f}x)")
    return lines


def format_table(records) -> str:
    """A plain-text table of the records and the target report."""
    head = (f"{'robot':9} {'path':6} {'variant':10} {'method':8} {'batch':5} {'seconds':>8} "
            f"{'x pinv':>7} {'paper':>6} {'iters':>7} {'FK evals':>9} {'length':>8}")
    lines = [head, "-" * len(head)]
    for r in records:
        if "configs_per_second" in r:  # a throughput record: reported below the table
            continue
        paper_ratio = "" if r.get("paper_ratio") is None else f"{r['paper_ratio']:.1f}"
        lines.append(f"{r['robot']:9} {r['path']:6} {r['variant']:10} {r['method']:8} "
                     f"{'yes' if r['batch'] else 'no':5} {r['seconds']:8.3f} "
                     f"{r['ratio_to_pinv']:7.2f} {paper_ratio:>6} {r['iterations']:7d} "
                     f"{r['fk_evals']:9d} {r['length_deg']:8.2f}")
    return "\n".join(lines + [""] + target_report(records))
