"""Tables and figures for the chapter "A real arm": the Panda's loops, its joint limits and the
side-by-side of rik with pink's differential IK."""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.ticker import MaxNLocator

from ..beyond.drift import repeat_path
from .figures import METHOD_LABELS, PANEL, _equal_3d


def arm_setup(name, path_file=None, task="position"):
    """(robot, path, q0, label) of a side-by-side set-up: 'panda' on ``path_file`` (q0 found on
    x(0) from the ready posture, kept off the limits) or a paper set-up 'pendulum 1' ... 'puma 2'
    through its URDF file, with the paper's path and q(0)."""
    from ..beyond.posepath import read_arm_path_csv
    from ..beyond.urdf import arm_start, panda, paper_urdf
    from ..core.setups import paper_setup

    if name == "panda":
        robot = panda(task)
        path = read_arm_path_csv(path_file, task)
        return robot, path, arm_start(robot, path), name
    robot_name, number = name.split()
    st = paper_setup(robot_name, int(number))
    return paper_urdf(robot_name), st.path, st.q0, name


def _job(job):
    name, path_file, method, cost, cycles = job
    robot, path, q0, label = arm_setup(name, path_file)
    extra = {"posture_cost": cost} if method == "pink" else {}
    records = repeat_path(robot, path, q0, method, cycles, **extra)
    for r in records:
        r["setup"] = label
    return records


@dataclass(frozen=True)
class SideRun:
    """One run of the side-by-side: a method (pink at a posture cost) on one set-up."""

    name: str
    path_file: str | None
    method: str
    cost: float | None
    cycles: int

    def inputs(self) -> dict:
        return {"setup": self.name, "method": self.method, "cycles": self.cycles,
                "posture_cost": -1.0 if self.cost is None else self.cost}


def run_side(cell: SideRun) -> dict:
    """The drift records of one run, as JSON (a sweep cell's output is one value)."""
    job = (cell.name, cell.path_file, cell.method, cell.cost, cell.cycles)
    return {"records": json.dumps(_job(job))}


def side_by_side_parallel(plan, cycles=10, workers=None, scheduler=None) -> list[dict]:
    """The side-by-side for several set-ups, each run one cell of a sweep on all cores
    (:func:`rik.beyond.sweep.run_sweep`). ``plan`` lists (name, path_file, [(method,
    posture_cost or None), ...]); returns the records in plan order."""
    from ..beyond.sweep import run_sweep

    cells = [SideRun(name, None if f is None else str(Path(f).resolve()), m, c, cycles)
             for name, f, runs in plan for m, c in runs]
    # the slowest runs first, so the cores finish together
    order = sorted(range(len(cells)), key=lambda k: -_weight(cells[k]))
    df = run_sweep(run_side, [cells[k] for k in order], ("records",), text=("records",),
                   scheduler=scheduler, workers=workers)
    failed = df[df["status"] != "ok"]
    if len(failed):
        raise RuntimeError(f"side-by-side run {failed.iloc[0]['method']} on "
                           f"{failed.iloc[0]['setup']} failed: {failed.iloc[0]['reason']}")
    out = [None] * len(cells)
    for k, text in zip(order, df["records"]):
        out[k] = json.loads(text)
    return [r for recs in out for r in recs]


def _weight(cell):
    name, method, cost = cell.name, cell.method, cell.cost
    base = {"pinv": 3.0, "rmp": 2.0, "pink": 2.0}.get(method, 0.5)
    return base * (1 + 5 * (cost or 0)) * (2 if name == "panda" else 1)


def run_label(r) -> str:
    if r["method"] == "pink":
        c = r["posture_cost"]
        return "pink, no posture task" if c == 0 else f"pink, posture cost {c:g}"
    return METHOD_LABELS.get(r["method"], r["method"])


def side_by_side_table(records) -> pd.DataFrame:
    """One row per run: gap after the first and the last cycle, largest task error, mean length
    and seconds per cycle (the mean time to compute a cycle's loop: for a closed loop, the
    time of its first cycle, which the later ones repeat)."""
    rows = []
    frame = pd.DataFrame(records)
    frame["run"] = [run_label(r) for r in records]
    for (setup, run), g in frame.groupby(["setup", "run"], sort=False):
        rows.append({"set-up": setup, "method": run, "cycles": len(g),
                     "gap after cycle 1 [°]": g["gap_deg"].iloc[0],
                     "gap after the last [°]": g["gap_deg"].iloc[-1],
                     "largest task error": g["max_error"].max(),
                     "length per cycle [°]": g["length_deg"].mean(),
                     "seconds per cycle": g["seconds"].sum() / len(g)})
    return pd.DataFrame(rows)


def side_by_side_numbers(table, low, high) -> dict:
    """What chapter 9 states of :func:`side_by_side_table`'s ``table``, by glue name: pink's
    gaps to q(0) without a posture task (the smallest after one cycle, the largest after the
    last) and with posture cost ``low`` (range after the last), its largest task error, its
    length per cycle over the optimal loop's in % (range); on the Panda, its task errors and
    gaps at ``low`` and ``high``; and the largest gap Scheme 2 and the optimal loop leave (0
    for closed loops)."""
    t = table.set_index(["set-up", "method"])
    free = t.xs(run_label({"method": "pink", "posture_cost": 0}), level="method")
    held = t.xs(run_label({"method": "pink", "posture_cost": low}), level="method")
    best = t.xs(METHOD_LABELS["optimal"], level="method")
    over = 100 * (held["length per cycle [°]"] / best["length per cycle [°]"] - 1)
    panda = {cost: t.loc[("panda", run_label({"method": "pink", "posture_cost": cost}))]
             for cost in (low, high)}
    closed = table["method"].isin([METHOD_LABELS["scheme2"], METHOD_LABELS["optimal"]])
    return {"pink_free_first_min": float(free["gap after cycle 1 [°]"].min()),
            "pink_free_last_max": float(free["gap after the last [°]"].max()),
            "pink_held_gap_min": float(held["gap after the last [°]"].min()),
            "pink_held_gap_max": float(held["gap after the last [°]"].max()),
            "pink_held_err_max": float(held["largest task error"].max()),
            "pink_held_over_min": float(over.min()), "pink_held_over_max": float(over.max()),
            "pink_low_err": float(panda[low]["largest task error"]),
            "pink_high_err": float(panda[high]["largest task error"]),
            "pink_low_gap": float(panda[low]["gap after the last [°]"]),
            "pink_high_gap": float(panda[high]["gap after the last [°]"]),
            "rik_closed_gap_max": float(table[closed]["gap after the last [°]"].max())}


def stroboscopic_3d(robot, loops, path, frames=12, titles=None):
    """The arm's links (base, joint origins, tip) at ``frames`` instants of each loop, in 3-D,
    over the path (dashed); q(0) red, the end of the loop black."""
    fig = plt.figure(figsize=(3.6 * len(loops), 3.6))
    xs = path(np.linspace(0, 1, 300))[:, :3]
    for k, loop in enumerate(loops):
        ax = fig.add_subplot(1, len(loops), k + 1, projection="3d")
        pick = np.unique(np.searchsorted(loop.s, np.linspace(0, 1, frames + 1)).clip(0, len(loop.s) - 1))
        pts = robot.link_points(loop.q)
        for i, c in zip(pick, plt.cm.viridis(np.linspace(0, 0.9, len(pick)))):
            ax.plot(*pts[i].T, color=c, lw=1.0, alpha=0.8)
        ax.plot(*pts[0].T, "o-", color="C3", lw=1.8, ms=2.5)
        ax.plot(*pts[-1].T, color="k", lw=0.8)
        ax.plot(*xs.T, "k--", lw=0.8)
        _equal_3d(ax, np.vstack([pts.reshape(-1, 3), xs]))
        ax.set_title(f"{PANEL[k]}) {titles[k] if titles else METHOD_LABELS.get(loop.method, loop.method)}")
        # few ticks, and the labels set off from them: at the page's size a 3-D panel's
        # default ticks run into each other and into the axis labels
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        ax.tick_params(labelsize=7, pad=1)
        ax.set_xlabel("x [m]", labelpad=6)
        ax.set_ylabel("y [m]", labelpad=6)
        ax.set_zlabel("z [m]", labelpad=4)
        ax.set_box_aspect(None, zoom=0.85)  # room in the panel for the z label
    return fig


def joint_limits_figure(robot, loops, titles=None):
    """Each joint's angle along the loops, scaled to its range: 0 at the lower and 1 at the
    upper limit (shaded outside)."""
    fig, ax = plt.subplots(figsize=(6.4, 3.0))
    span = robot.upper - robot.lower
    for k, loop in enumerate(loops):
        u = (loop.q - robot.lower) / span
        for j in range(robot.n_joints):
            ax.plot(loop.s, u[:, j], color=f"C{j}", lw=1.4, ls=("-", "--", ":")[k % 3],
                    label=f"q{j + 1}" if k == 0 else None)
    ax.axhspan(-0.2, 0, color="C3", alpha=0.12)
    ax.axhspan(1, 1.2, color="C3", alpha=0.12)
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("s")
    ax.set_ylabel("(q − lower) / (upper − lower)")
    if titles:
        ax.set_title("; ".join(f"{('solid', 'dashed', 'dotted')[k % 3]}: {t}" for k, t in enumerate(titles)))
    ax.legend(ncol=robot.n_joints, fontsize=7, loc="upper center")
    return fig


def side_by_side_figure(records):
    """Per set-up: the gap to q(0) after each cycle (top) for pink at each posture cost and
    rik's methods, on a log scale (a closed loop's zero gap drawn at the bottom)."""
    setups = list(dict.fromkeys(r["setup"] for r in records))
    # at most three panels a row: five in one row were too small to read on the page
    cols = min(3, len(setups))
    rows_n = -(-len(setups) // cols)
    fig, axes = plt.subplots(rows_n, cols, figsize=(3.4 * cols, 3.0 * rows_n + 0.6),
                             sharey=True, squeeze=False, layout="constrained")
    for ax in axes.flat[len(setups):]:  # a last row that is not full
        ax.set_visible(False)
    runs = list(dict.fromkeys(run_label(r) for r in records))
    floor = 1e-4
    # runs that coincide (every closed loop at the floor) stay visible: each has a marker of
    # its own, drawn a little beside the cycle it belongs to, run by run
    markers, dodge = "os^Dv<>ph", 0.8 / max(len(runs) - 1, 1)
    for ax, tag, setup in zip(axes.flat, PANEL, setups):
        for k, run in enumerate(runs):
            rows = [r for r in records if r["setup"] == setup and run_label(r) == run]
            shift = (k - (len(runs) - 1) / 2) * dodge
            ax.plot([r["cycle"] + shift for r in rows], [max(r["gap_deg"], floor) for r in rows],
                    marker=markers[k % len(markers)], ms=4, lw=1.0, color=f"C{k}", label=run)
        ax.set_yscale("log")
        ax.set_title(f"{tag}) {setup}")
        ax.set_xlabel("cycle")
    for ax in axes[:, 0]:
        ax.set_ylabel(f"gap to q(0) [°] (closed: {floor:g})")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncol=4, fontsize=7)
    return fig
