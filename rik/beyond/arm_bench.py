"""The Panda's part of ``python -m rik bench``: rik's methods on a real arm, and the throughput
of its batched forward kinematics and Jacobian (records with ``robot: panda``)."""
from __future__ import annotations

import statistics
import time

import numpy as np

from ..core.solve import solve
from .urdf import data_file

# targets (issue 12): Scheme 2 within 2x of the tracker, the optimal loop within 1x, and the
# fk + Jacobian throughput
ARM_TARGETS = {"scheme2": 2.0, "optimal": 1.0}
THROUGHPUT_TARGET = 500_000
PATHS = {"position": "panda_loop.csv", "pose": "panda_loop_pose.csv"}


def panda_records(repeat=3, batch=10_000) -> list[dict]:
    """Median seconds of the tracker, described Scheme 2 and the optimal loop (its warm start
    included) on the shipped Panda path, for the position and the pose task; then the
    fk + Jacobian throughput on ``batch`` random configurations. Empty without Pinocchio."""
    from importlib.util import find_spec

    if find_spec("pinocchio") is None:  # (rik.beyond.urdf itself imports without it)
        return []
    from .posepath import read_arm_path_csv
    from .urdf import arm_start, panda
    records = []
    for task, name in PATHS.items():
        robot = panda(task)
        path = read_arm_path_csv(data_file(name), task)
        q0 = arm_start(robot, path)
        solve(robot, path, q0, "pinv")  # warm-up
        times, loops = {}, {}
        for method in ("pinv", "scheme2", "optimal"):
            runs = [solve(robot, path, q0, method) for _ in range(repeat)]
            times[method] = statistics.median(r.seconds for r in runs)  # the optimal loop's
            # seconds include its warm start
            loops[method] = runs[0]
        for method, loop in loops.items():
            records.append({
                "robot": "panda", "path": path.name, "task": task, "method": method,
                "variant": "described", "batch": bool(loop.options.get("batch", False)),
                "seconds": times[method], "ratio_to_pinv": times[method] / times["pinv"],
                "paper_ratio": None, "iterations": loop.iterations, "fk_evals": loop.fk_evals,
                "length_deg": loop.length_deg, "n_points": loop.n_points,
                "target_ratio": ARM_TARGETS.get(method)})
    records.append(throughput_record(batch, repeat))
    return records


def throughput_record(batch=10_000, repeat=3) -> dict:
    """Configurations per second of ``fk`` followed by ``jacobian`` on one batch (position task)."""
    from .urdf import panda

    robot = panda()
    q = np.random.default_rng(0).uniform(robot.lower, robot.upper, (batch, robot.n_joints))
    robot.fk(q), robot.jacobian(q)
    runs = []
    for _ in range(max(repeat, 5)):
        t0 = time.perf_counter()
        robot.fk(q)
        robot.jacobian(q)
        runs.append(time.perf_counter() - t0)
    seconds = statistics.median(runs)
    return {"robot": "panda", "path": None, "task": "position", "method": "fk+jacobian",
            "variant": None, "batch": True, "seconds": seconds, "batch_size": batch,
            "configs_per_second": batch / seconds, "target_configs_per_second": THROUGHPUT_TARGET}


def panda_target_report(records) -> list[str]:
    lines = []
    for method, limit in ARM_TARGETS.items():
        cells = [r for r in records if r["robot"] == "panda" and r["method"] == method]
        if cells:
            met = sum(r["ratio_to_pinv"] <= limit for r in cells)
            worst = max(r["ratio_to_pinv"] for r in cells)
            lines.append(f"panda described {method} / pinv <= {limit:g}: {met}/{len(cells)} tasks "
                         f"(worst {worst:.2f})")
    for r in records:
        if r["robot"] == "panda" and "configs_per_second" in r:
            lines.append(f"panda fk + Jacobian: {r['configs_per_second']:,.0f} configurations/s "
                         f"(batches of {r['batch_size']}; target >= {r['target_configs_per_second']:,})")
    return lines
