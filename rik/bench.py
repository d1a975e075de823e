"""``python -m rik bench``: the paper's methods (the tracker, Scheme 1, Scheme 2) in both
presets on its four set-ups, and the optimal loop (rik's repetitive-motion tracker ``rmp`` is
not timed).

Times are medians of ``repeat`` runs in one process after a warm-up, and each is also given
as a ratio to the pseudo-inverse tracker's median in the same run — the only comparison with
the paper's Mathematica timings that means anything (open point 10 of the book).

``python -m rik bench --sweep`` times instead the book's 15 × 15 placement map through the
sweep runner (a local Dask cluster) against a plain process pool (:func:`sweep_bench`).
"""
from __future__ import annotations

import os
import statistics
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

import numpy as np

from . import paper
from .core.options import VARIANTS
from .core.setups import paper_setups
from .core.solve import solve

# (method, batch): Scheme 2 runs vectorised and, for comparison, node by node
CELLS = [("pinv", True), ("scheme1", True), ("scheme2", True), ("scheme2", False)]

# speed targets (issue 3): ratio to the pseudo-inverse time, per preset and method
TARGETS = {("described", "scheme2"): 4.0, ("described", "scheme1"): 19.0}
# issue 3's target of 10x for batched Scheme 2 over node by node is dropped: as described, the
# first node's long run from q(0) is one that no batching shortens (the report chapter
# measures it), so the speed-up is reported without a verdict
# speed targets (issue 11): the optimal loop end to end (its warm start included) within the
# tracker's time; its SQP against IPOPT's solve call alone and against IPOPT's build + solve;
# the growth exponent of time against nodes of the scaling study
END_TO_END_TARGET = 1.0
OPTIMUM_SPEEDUP_TARGET = 10.0
OPTIMUM_SOLVE_SPEEDUP_TARGET = 2.0
SCALING_EXPONENT_TARGET = 1.1
SCALING_LEVELS = tuple(range(6, 14))        # 65 ... 8,193 node points
SCALING_SETUPS = (("pendulum", 1), ("puma", 1))


def _run(st, method, variant, batch):
    changes = {} if batch else {"batch": False}
    if st.tol is not None:  # the paper's tolerance in the robot's units (rik.core.setups)
        changes["tol"] = st.tol
    return solve(st.robot, st.path, st.q0, method, variant, **changes)


def run_bench(repeat=3, setups=None, variants=VARIANTS, progress=None, arms=None,
              optimum_repeat=None) -> list[dict]:
    """Time every (preset, method) on each set-up; returns one record per cell.

    The optimal loop and IPOPT, whose runs take milliseconds, are timed ``optimum_repeat``
    times (default: ``repeat``, at least :data:`OPTIMUM_MIN_REPEAT`).

    Record fields: robot, path, method, variant, batch, seconds (median), ratio_to_pinv,
    paper_ratio (the paper's time over its pseudo-inverse time, Tables 1-2), iterations,
    fk_evals, length_deg, n_points; batched Scheme 2 also has speedup_vs_node_by_node, and the
    node-by-node record max_q_difference (radians) to the batched loop.

    Per set-up then two records of the optimum (:func:`_optimum_records`), with ``repeat``
    (the runs timed): method 'optimal' adds kkt_residual, end_to_end_seconds and
    end_to_end_ratio_to_pinv (its own warm start included), warm_seconds,
    end_to_end_length_diff_deg (its length from that start minus its length from the full
    Scheme 2 start), and, with CasADi, speedup_vs_ipopt (IPOPT's build + solve over the whole
    optimal loop), sqp_seconds, speedup_vs_ipopt_solve (IPOPT's solve call over the SQP call)
    and loop_speedup_vs_ipopt_solve; method 'ipopt' has solve_seconds, build_seconds, status
    and length_diff_to_optimal_deg. With ``arms``, the Panda's records
    (:func:`rik.beyond.arm_bench.panda_records`): task and target_ratio per method, and one
    'fk+jacobian' record with batch_size, configs_per_second and target_configs_per_second.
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
                                    loops[("described", "pinv", True)][1],
                                    optimum_repeat or max(repeat, OPTIMUM_MIN_REPEAT))
    if arms:
        from .beyond.arm_bench import panda_records

        records += panda_records(repeat)
    return records


# the optimal loop's and IPOPT's runs take milliseconds, where this machine's timing noise is
# tens of per cent from one run to the next: their medians are taken over at least this many
OPTIMUM_MIN_REPEAT = 9


def optimum_runs(st, warm, repeat):
    """``repeat`` runs of rik's optimal loop and of IPOPT's (``ipopt_loop``: (q, info)) on the
    same problem, from the same warm start; IPOPT's runs are None without CasADi.

    The two run in turns (rik, IPOPT, rik, ...): this machine's speed drifts by tens of per
    cent within minutes, and a drift then falls on both sides of their ratio. IPOPT runs once
    more first, untimed: its first call in a process loads its libraries.
    """
    from .beyond.ipopt import ipopt_loop
    from .beyond.optimal import optimal_loop

    try:
        ipopt_loop(st.robot, st.path, st.q0, warm)  # warm-up: CasADi's first-call costs
        run_ipopt = lambda: ipopt_loop(st.robot, st.path, st.q0, warm)
    except ImportError:  # casadi is pinned in requirements.txt; without it there is no check
        run_ipopt = None
    runs, ipopt_runs = [], []
    for _ in range(repeat):
        runs.append(optimal_loop(st.robot, st.path, st.q0, warm=warm))
        if run_ipopt is not None:
            ipopt_runs.append(run_ipopt())
    return runs, (ipopt_runs if run_ipopt is not None else None)


def _optimum_records(st, warm, pinv_seconds, repeat):
    """rik's optimal loop and IPOPT's on the same problem, from the same Scheme 2 warm start
    (:func:`optimum_runs`)."""
    from .core.result import trajectory_length

    runs, ipopt_runs = optimum_runs(st, warm, repeat)
    ours = statistics.median(r.seconds for r in runs)
    opt = runs[0]
    base = {"robot": st.robot.name, "path": st.path.name, "variant": "described", "batch": True,
            "paper_ratio": None, "n_points": opt.n_points, "repeat": repeat}
    rec = {**base, "method": "optimal", "seconds": ours, "ratio_to_pinv": ours / pinv_seconds,
           "iterations": opt.iterations, "fk_evals": opt.fk_evals, "length_deg": opt.length_deg,
           "kkt_residual": opt.info["kkt_residual"],
           **_end_to_end_fields(st, opt, pinv_seconds, repeat)}
    if ipopt_runs is None:
        return [rec]
    total = statistics.median(i["seconds"] + i["build_seconds"] for _, i in ipopt_runs)
    solve_only = statistics.median(i["seconds"] for _, i in ipopt_runs)
    q, info = ipopt_runs[0]
    length = trajectory_length(q)
    # the SQP call against IPOPT's solve call (both from the same start, on a built problem);
    # the whole optimal_loop (grid set-up and the loop's checks included) against build + solve
    sqp_only = statistics.median(r.info["sqp_seconds"] for r in runs)
    rec.update(speedup_vs_ipopt=total / ours, sqp_seconds=sqp_only,
               speedup_vs_ipopt_solve=solve_only / sqp_only,
               loop_speedup_vs_ipopt_solve=solve_only / ours)
    ipopt = {**base, "method": "ipopt", "seconds": total, "ratio_to_pinv": total / pinv_seconds,
             "solve_seconds": solve_only, "build_seconds": total - solve_only,
             "iterations": info["iterations"], "fk_evals": 0, "length_deg": length,
             "length_diff_to_optimal_deg": length - opt.length_deg, "status": info["status"]}
    return [rec, ipopt]


def _end_to_end_fields(st, from_scheme2, pinv_seconds, repeat):
    """The optimal loop as ``rik.solve(..., "optimal")`` runs it: its own cheap warm start
    included in the time; its length against the optimum from the full Scheme 2 start."""
    from .beyond.optimal import optimal_loop

    runs = [optimal_loop(st.robot, st.path, st.q0) for _ in range(repeat)]
    seconds = statistics.median(r.seconds for r in runs)
    return {"end_to_end_seconds": seconds, "end_to_end_ratio_to_pinv": seconds / pinv_seconds,
            "warm_seconds": statistics.median(r.info["warm_seconds"] for r in runs),
            "end_to_end_length_diff_deg": runs[0].length_deg - from_scheme2.length_deg}


def median_seconds(loops_by_key, repeat=3, single_above=0.5) -> dict:
    """Median solve times of already computed paper loops: each loop's own run and repeat − 1
    more of the same set-up, method and preset (the report's one timing source).

    ``loops_by_key`` maps a set-up key to {(variant, method): Loop} (as rik.report.tables
    .run_setup makes them). A run slower than ``single_above`` seconds is timed once: its
    relative noise is small, and repeating it would lengthen the book's build.
    Returns {key: {(variant, method): seconds}}.
    """
    from .core.setups import paper_setup

    out = {}
    for key, loops in loops_by_key.items():
        st = paper_setup(*key)
        out[key] = {}
        for (variant, method), loop in loops.items():
            runs = [loop.seconds]
            if loop.seconds <= single_above:
                runs += [solve(st.robot, st.path, st.q0, method, variant).seconds
                         for _ in range(repeat - 1)]
            out[key][(variant, method)] = statistics.median(runs)
    return out


def run_scaling(levels=SCALING_LEVELS, keys=SCALING_SETUPS, repeat=3, ipopt=True,
                progress=None) -> list[dict]:
    """Time against the number of node points: Scheme 2, the optimal loop and IPOPT.

    For each set-up and each number of levels l (2**l + 1 node points): the described
    Scheme 2; the optimal loop end to end (its cheap warm start included); IPOPT's solve call
    from the Scheme 2 loop (its build time in ``build_seconds``). Records: study='scaling',
    robot, path, method, n_points, seconds (median of ``repeat``), length_deg, and for
    Scheme 2 variant (the preset its loop ran in).
    """
    from .core.result import trajectory_length
    from .core.setups import paper_setup

    records, done, total = [], 0, len(keys) * len(levels)
    for key in keys:
        st = paper_setup(*key)
        # warm-ups: a first run pays for loading and caching, and would tilt the slopes
        solve(st.robot, st.path, st.q0, "scheme2", levels=min(levels))
        solve(st.robot, st.path, st.q0, "optimal", levels=min(levels))
        for lv in levels:
            runs = [solve(st.robot, st.path, st.q0, "scheme2", levels=lv) for _ in range(repeat)]
            warm = runs[0]
            opt = [solve(st.robot, st.path, st.q0, "optimal", levels=lv) for _ in range(repeat)]
            base = {"study": "scaling", "robot": st.robot.name, "path": st.path.name,
                    "n_points": warm.n_points}
            records.append({**base, "method": "scheme2", "length_deg": warm.length_deg,
                            "seconds": statistics.median(r.seconds for r in runs),
                            "variant": warm.variant})
            records.append({**base, "method": "optimal", "length_deg": opt[0].length_deg,
                            "seconds": statistics.median(r.seconds for r in opt)})
            if ipopt:
                records += _ipopt_scaling(st, warm, base, repeat, trajectory_length)
            done += 1
            if progress:
                progress(done, total)
    return records


def _ipopt_scaling(st, warm, base, repeat, trajectory_length):
    try:
        from .beyond.ipopt import ipopt_loop

        runs = [ipopt_loop(st.robot, st.path, st.q0, warm) for _ in range(repeat)]
    except ImportError:
        return []
    return [{**base, "method": "ipopt", "length_deg": trajectory_length(runs[0][0]),
             "seconds": statistics.median(i["seconds"] for _, i in runs),
             "build_seconds": statistics.median(i["build_seconds"] for _, i in runs),
             "status": runs[0][1]["status"]}]


def growth_exponents(records) -> dict:
    """The slope of log(seconds) against log(n_points), least squares, per (robot, path, method)."""
    groups = {}
    for r in records:
        if r.get("study") == "scaling":
            groups.setdefault((r["robot"], r["path"], r["method"]), []).append(r)
    out = {}
    for key, rows in groups.items():
        if len(rows) >= 2:
            x = np.log([r["n_points"] for r in rows])
            y = np.log([r["seconds"] for r in rows])
            out[key] = float(np.polyfit(x, y, 1)[0])
    return out


def scaling_report(records) -> list[str]:
    """One line per scaling series: the fitted exponent against the target (rik's methods)."""
    lines = []
    for (robot, path, method), k in sorted(growth_exponents(records).items()):
        n = sorted(r["n_points"] for r in records if r.get("study") == "scaling"
                   and (r["robot"], r["path"], r["method"]) == (robot, path, method))
        verdict = ("" if method == "ipopt" else
                   f" (target <= {SCALING_EXPONENT_TARGET:g}: "
                   f"{'met' if k <= SCALING_EXPONENT_TARGET else 'NOT met'})")
        lines.append(f"scaling {robot} {path} {method}: time ~ N^{k:.2f} for N = {n[0]}..{n[-1]}"
                     f"{verdict}")
    return lines


def optimum_target_lines(records) -> list[str]:
    """The issue-11 lines: optimal end to end against the tracker, SQP against IPOPT."""
    opt = [r for r in records if "end_to_end_ratio_to_pinv" in r]
    lines = []
    if opt:
        met = sum(r["end_to_end_ratio_to_pinv"] <= END_TO_END_TARGET for r in opt)
        lines.append(f"optimal end to end / pinv <= {END_TO_END_TARGET:g}: {met}/{len(opt)} set-ups "
                     f"(worst {max(r['end_to_end_ratio_to_pinv'] for r in opt):.2f}; length vs "
                     f"the full Scheme 2 start within "
                     f"{max(abs(r['end_to_end_length_diff_deg']) for r in opt):.1e} deg)")
    solve_only = [r for r in records if "speedup_vs_ipopt_solve" in r]
    if solve_only:
        met = sum(r["speedup_vs_ipopt_solve"] >= OPTIMUM_SOLVE_SPEEDUP_TARGET for r in solve_only)
        lines.append(f"SQP vs IPOPT's solve call >= {OPTIMUM_SOLVE_SPEEDUP_TARGET:g}x: "
                     f"{met}/{len(solve_only)} set-ups (lowest "
                     f"{min(r['speedup_vs_ipopt_solve'] for r in solve_only):.2f}x; the whole "
                     f"optimal loop: lowest "
                     f"{min(r['loop_speedup_vs_ipopt_solve'] for r in solve_only):.2f}x)")
    return lines


def _paper_ratio(key, method):
    rows = paper.TABLES.get(key)
    return None if rows is None else rows[method].seconds / rows["pinv"].seconds


SWEEP_TARGET = 1.0  # issue 13: the runner no slower than the pool it replaced


def _pool_map(fn, items, workers):
    """[fn(item) for item in items] on a concurrent.futures process pool, results in order.

    The method of the pool the sweep runner replaced, kept here only as its comparator.
    """
    results = [None] * len(items)
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = {pool.submit(fn, item): k for k, item in enumerate(items)}
        for fut in as_completed(futures):
            results[futures[fut]] = fut.result()
    return results


def _cpu_seconds():
    """CPU time of this process and of its finished (joined) child processes."""
    import resource

    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def timed_loop_at(job) -> dict:
    """:func:`rik.beyond.placement.loop_at` and the CPU seconds its own thread spent on it.

    The sweep bench's task, for the pool and the runner alike: the sum over the cells is the
    work itself, so that wall time minus that sum over the workers is what each method adds.
    """
    from .beyond.placement import loop_at

    t0 = time.thread_time()
    out = loop_at(job)
    return {**out, "cell_cpu_seconds": time.thread_time() - t0}


def sweep_bench(n=None, workers=2, levels=None, repeat=1, progress=None) -> list[dict]:
    """The book's n × n placement map (pendulum, Path 1) through the runner and through a pool.

    By default the book's map itself: n = :data:`rik.beyond.placement.MAP_SIDE`, loops of
    2**levels + 1 nodes, levels = :data:`rik.beyond.placement.MAP_LEVELS`.

    Both on ``workers`` processes, including their start-up and shut-down; the pool first,
    then the runner, and with ``repeat`` > 1 in alternating order (pool, runner, runner,
    pool, ...) so that a drift in the machine's load falls on both; times are medians. Dask
    and pandas are imported before the timing starts, as the pool's ``concurrent.futures``
    is: a process imports them once, however many sweeps it runs (the import is reported,
    ``dask_import_seconds``).

    The record: cells, workers, pool_seconds, runner_seconds (of which runner_startup_seconds
    start the cluster), ratio (runner over pool) and paired_ratios (each run of the runner
    over the pool's run next to it), the CPU seconds each used (this process and its worker
    processes) and cpu_ratio; the cells' own CPU time (``*_cell_cpu_seconds``, summed over
    the cells, each timed in its own thread) and ``*_overhead_seconds``: wall time minus the
    cells' CPU time shared out over the workers, what each method adds to the work (start,
    messages, idle cores at the end). The machine's speed moves the cells' time from run to
    run, by more than the two methods differ; the overheads are measured against each run's
    own cells, and ``same_work_ratio`` is the ratio the two would have on the same work:
    (work + runner overhead) / (work + pool overhead), ``work_seconds`` the median cells' CPU
    time of all runs shared over the workers. Then same_map (identical outputs and statuses)
    and the load averages before and after.
    """
    import numpy as np

    from .beyond import placement
    from .beyond.sweep import SweepError, check_local_workers, local_cluster, run_sweep
    from .core.robots import PlanarPendulum

    check_local_workers(workers)  # before the pool's run, not after it
    t0 = time.perf_counter()
    try:
        import dask.distributed  # noqa: F401  (loaded before timing: see the docstring)
    except ImportError:
        raise SweepError("the sweep bench times the sweep runner on Dask, which is not "
                         "installed (pip install 'rik[sweep]')") from None
    import pandas  # noqa: F401
    dask_import = time.perf_counter() - t0
    n = placement.MAP_SIDE if n is None else n
    levels = placement.MAP_LEVELS if levels is None else levels
    arm = PlanarPendulum()
    grid = placement.centres(arm, n, paper.PATH_RADIUS)
    cells = placement.cells(arm, 1, grid, grid, radius=paper.PATH_RADIUS, levels=levels)
    outputs = (*placement.OUTPUTS, "cell_cpu_seconds")

    def pool():
        rows = _pool_map(timed_loop_at, cells, workers)
        return rows, None, sum(r["cell_cpu_seconds"] for r in rows)

    def runner():
        t0 = time.perf_counter()
        with local_cluster(workers) as client:
            client.wait_for_workers(workers)
            startup = time.perf_counter() - t0
            df = run_sweep(timed_loop_at, cells, outputs, scheduler=client)
        return df, startup, float(df["cell_cpu_seconds"].sum())

    load = os.getloadavg()
    runs = {"pool": [], "runner": []}
    results = {}
    for i in range(repeat):
        order = ("pool", "runner") if i % 2 == 0 else ("runner", "pool")
        for name in order:
            c0, t0 = _cpu_seconds(), time.perf_counter()
            results[name], startup, cell_cpu = (pool if name == "pool" else runner)()
            wall = time.perf_counter() - t0
            runs[name].append((wall, _cpu_seconds() - c0, startup, cell_cpu,
                               wall - cell_cpu / workers))
            if progress:
                progress(sum(map(len, runs.values())), 2 * repeat)
    df, rows = results["runner"], results["pool"]
    same = list(df["status"]) == [r["status"] for r in rows] and all(
        np.array_equal(df[c], [r[c] for r in rows], equal_nan=True) for c in placement.OUTPUTS)

    def median(name, k):
        return statistics.median(r[k] for r in runs[name])

    pool_s, runner_s = median("pool", 0), median("runner", 0)
    # the same work for both: the cells' CPU time (median over every run of either method)
    # shared over the workers, plus what each method adds to it
    work = statistics.median(r[3] for rs in runs.values() for r in rs) / workers
    same_work = (work + median("runner", 4)) / (work + median("pool", 4))
    return [{"part": "sweep", "cells": len(cells), "workers": workers, "levels": levels,
             "repeat": repeat, "pool_seconds": pool_s, "runner_seconds": runner_s,
             "runner_startup_seconds": median("runner", 2), "ratio": runner_s / pool_s,
             "paired_ratios": [r[0] / p[0] for p, r in zip(runs["pool"], runs["runner"])],
             "pool_cpu_seconds": median("pool", 1), "runner_cpu_seconds": median("runner", 1),
             "cpu_ratio": median("runner", 1) / median("pool", 1),
             "pool_cell_cpu_seconds": median("pool", 3),
             "runner_cell_cpu_seconds": median("runner", 3),
             "pool_overhead_seconds": median("pool", 4),
             "runner_overhead_seconds": median("runner", 4),
             "work_seconds": work, "same_work_ratio": same_work,
             "dask_import_seconds": dask_import, "same_map": bool(same),
             "load_before": list(load), "load_after": list(os.getloadavg())}]


def _ratio_text(ratio, target=SWEEP_TARGET) -> str:
    """A ratio to three decimals, or to as many more as it takes to tell it from the target
    (1.0004 is not met, and does not print as 1.000)."""
    for digits in range(3, 8):
        text = f"{ratio:.{digits}f}"
        if ratio == target or float(text) != target:
            return text
    return repr(ratio)


def format_sweep(records) -> str:
    """The sweep bench's records as text, with the target."""
    lines = []
    for r in records:
        side = round(r["cells"] ** 0.5)
        verdict = "met" if r["ratio"] <= SWEEP_TARGET else "not met"
        lines.append(f"placement map {side}x{side}, {r['workers']} workers: pool "
                     f"{r['pool_seconds']:.2f} s, runner {r['runner_seconds']:.2f} s (cluster "
                     f"start {r['runner_startup_seconds']:.2f} s), same map: "
                     f"{'yes' if r['same_map'] else 'NO'}")
        lines.append(f"CPU used: pool {r['pool_cpu_seconds']:.1f} s, runner "
                     f"{r['runner_cpu_seconds']:.1f} s (ratio {r['cpu_ratio']:.3f}); by the "
                     f"cells themselves: pool {r['pool_cell_cpu_seconds']:.1f} s, runner "
                     f"{r['runner_cell_cpu_seconds']:.1f} s")
        lines.append(f"added to the cells' CPU time over the workers: pool "
                     f"{r['pool_overhead_seconds']:.2f} s, runner "
                     f"{r['runner_overhead_seconds']:.2f} s (Dask imported before timing, in "
                     f"{r['dask_import_seconds']:.2f} s)")
        lines.append("runner / pool, run by run: "
                     + " ".join(f"{x:.3f}" for x in r["paired_ratios"]))
        lines.append(f"on the same work ({r['work_seconds']:.2f} s of cells per worker), "
                     f"runner / pool {_ratio_text(r['same_work_ratio'])}")
        noise = ""
        if (r["ratio"] <= SWEEP_TARGET) != (r["same_work_ratio"] <= SWEEP_TARGET):
            noise = (", but not on the same work" if verdict == "met" else
                     ", but met on the same work") + ": the cells' time moved between runs"
        lines.append(f"runner / pool <= {SWEEP_TARGET:g}: {verdict} ({_ratio_text(r['ratio'])}, "
                     f"median of {r['repeat']}{noise}; load average before {r['load_before'][0]:.2f}, "
                     f"after {r['load_after'][0]:.2f})")
    return "\n".join(lines)


def target_report(records) -> list[str]:
    """One line per speed target: how many cells meet it."""
    scaling = scaling_report(records)
    records = [r for r in records if r.get("study") != "scaling"]
    lines = []
    for (variant, method), limit in TARGETS.items():
        # the method as it runs by default: not Scheme 2's node-by-node run, kept for its
        # comparison (Scheme 1 runs sequentially, batch False, by default); the Panda has
        # its own targets
        cells = [r for r in records if r["variant"] == variant and r["method"] == method
                 and "max_q_difference" not in r and r["robot"] != "panda"]
        if cells:
            met = sum(r["ratio_to_pinv"] <= limit for r in cells)
            worst = max(r["ratio_to_pinv"] for r in cells)
            lines.append(f"{variant} {method} / pinv <= {limit:g}: {met}/{len(cells)} set-ups "
                         f"(worst {worst:.2f})")
    opt = [r for r in records if "speedup_vs_ipopt" in r]
    if opt:
        met = sum(r["speedup_vs_ipopt"] >= OPTIMUM_SPEEDUP_TARGET for r in opt)
        lowest = min(r["speedup_vs_ipopt"] for r in opt)
        lines.append(f"optimal vs IPOPT (build + solve) >= {OPTIMUM_SPEEDUP_TARGET:g}x: "
                     f"{met}/{len(opt)} set-ups (lowest {lowest:.1f}x)")
    # the end-to-end target is against the tracker: it stands without IPOPT (no CasADi) too
    lines += optimum_target_lines(records)
    if opt:
        agree = [abs(r["length_diff_to_optimal_deg"]) for r in records
                 if r["method"] == "ipopt" and "length_diff_to_optimal_deg" in r]
        lines.append(f"optimal vs IPOPT length: largest difference {max(agree):.2e} deg")
    if any(r["robot"] == "panda" for r in records):
        from .beyond.arm_bench import panda_target_report

        lines += panda_target_report(records)
    for variant in sorted({r["variant"] for r in records if r["variant"]}):
        cells = [r for r in records if r["variant"] == variant and "speedup_vs_node_by_node" in r]
        if cells:
            speed = [r["speedup_vs_node_by_node"] for r in cells]
            lines.append(f"{variant} scheme2 batched vs node by node: {min(speed):.1f}x to "
                         f"{max(speed):.1f}x over {len(cells)} set-ups (no target: issue 3's "
                         f"10x is dropped, see the reproduction report)")
    return lines + scaling



def format_table(records) -> str:
    """A plain-text table of the records and the target report."""
    head = (f"{'robot':9} {'path':6} {'variant':10} {'method':8} {'batch':5} {'seconds':>8} "
            f"{'x pinv':>7} {'paper':>6} {'iters':>7} {'FK evals':>9} {'length':>8}")
    lines = [head, "-" * len(head)]
    for r in records:
        if r.get("study") == "scaling" or "configs_per_second" in r:  # reported below
            continue
        paper_ratio = "" if r.get("paper_ratio") is None else f"{r['paper_ratio']:.1f}"
        lines.append(f"{r['robot']:9} {r['path']:6} {r['variant']:10} {r['method']:8} "
                     f"{'yes' if r['batch'] else 'no':5} {r['seconds']:8.3f} "
                     f"{r['ratio_to_pinv']:7.2f} {paper_ratio:>6} {r['iterations']:7d} "
                     f"{r['fk_evals']:9d} {r['length_deg']:8.2f}")
    return "\n".join(lines + [""] + target_report(records))
