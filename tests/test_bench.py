"""The benchmark's records (speed itself is measured by `python -m rik bench`, not asserted)."""
import json

import numpy as np
import pytest

import rik
from rik.bench import format_table, run_bench


def test_records_have_the_documented_fields():
    records = run_bench(repeat=1, setups=[rik.paper_setup("pendulum", 1)], variants=("described",),
                        optimum_repeat=1)
    assert [(r["method"], r["batch"]) for r in records] == [
        ("pinv", False), ("scheme1", False), ("scheme2", True), ("scheme2", False),
        ("optimal", True), ("ipopt", True)]
    for r in records:
        for key in ["robot", "path", "method", "variant", "batch", "seconds", "ratio_to_pinv",
                    "iterations", "fk_evals", "length_deg"]:
            assert key in r
    pinv = records[0]["seconds"]
    for r in records[:5]:  # every ratio is its own time over the tracker's, in the same run
        assert r["ratio_to_pinv"] == pytest.approx(r["seconds"] / pinv)
    assert records[3]["max_q_difference"] < 1e-9  # node by node is the same computation
    assert records[2]["speedup_vs_node_by_node"] == pytest.approx(
        records[3]["seconds"] / records[2]["seconds"])
    # the records carry the loops' numbers, not only times: the same as a fresh solve
    st = rik.paper_setup("pendulum", 1)
    for r in records[:3]:
        loop = rik.solve(st.robot, st.path, st.q0, r["method"])
        assert r["length_deg"] == loop.length_deg and r["n_points"] == loop.n_points
        assert r["iterations"] == loop.iterations
    printed = rik.paper.TABLES[("pendulum", 1)]
    assert records[1]["paper_ratio"] == printed["scheme1"].seconds / printed["pinv"].seconds
    opt, ipopt = records[4], records[5]
    assert abs(ipopt["length_diff_to_optimal_deg"]) < 0.01
    assert opt["speedup_vs_ipopt"] == pytest.approx(ipopt["seconds"] / opt["seconds"])
    # the SQP call alone (a part of the loop's time) against IPOPT's solve call alone
    assert 0 < opt["sqp_seconds"] < opt["seconds"] and opt["repeat"] == 1
    assert opt["speedup_vs_ipopt_solve"] == pytest.approx(
        ipopt["solve_seconds"] / opt["sqp_seconds"])
    assert ipopt["seconds"] == pytest.approx(ipopt["solve_seconds"] + ipopt["build_seconds"])
    # end to end with its own warm start: the same optimum as from the full Scheme 2 loop
    assert abs(opt["end_to_end_length_diff_deg"]) < 0.01
    assert opt["end_to_end_seconds"] >= opt["warm_seconds"] > 0
    json.dumps(records)
    text = format_table(records)
    assert "described scheme2 / pinv <= 4" in text
    assert "optimal end to end / pinv <= 1" in text and "IPOPT's solve call >= 2x" in text
    # issue 3's batched-versus-node-by-node target is dropped: the speed-up without a verdict
    assert "scheme2 batched vs node by node: " in text and "node by node >=" not in text


def test_scaling_records_and_their_growth_exponent():
    from rik.bench import growth_exponents, run_scaling, scaling_report

    records = run_scaling(levels=(4, 5), keys=(("pendulum", 1),), repeat=1)
    assert [(r["method"], r["n_points"]) for r in records] == [
        ("scheme2", 17), ("optimal", 17), ("ipopt", 17),
        ("scheme2", 33), ("optimal", 33), ("ipopt", 33)]
    # the optimal loop and IPOPT agree at every size
    for n in (17, 33):
        ours, theirs = (r["length_deg"] for r in records if r["n_points"] == n and r["method"] != "scheme2")
        assert abs(ours - theirs) < 0.01
    k = growth_exponents(records)
    by_hand = np.log(records[4]["seconds"] / records[1]["seconds"]) / np.log(33 / 17)
    assert abs(k[("pendulum", "path1", "optimal")] - by_hand) < 1e-9
    assert len(scaling_report(records)) == 3


def test_median_seconds_repeats_the_quick_runs_only():
    from rik.bench import median_seconds
    from rik.report.tables import run_setup

    loops = {("pendulum", 1): run_setup(("pendulum", 1), methods=("pinv", "scheme2"))}
    slow = loops[("pendulum", 1)][("table", "scheme2")]
    t = median_seconds(loops, repeat=3, single_above=slow.seconds - 1e-9)
    assert t[("pendulum", 1)][("table", "scheme2")] == slow.seconds  # timed once
    assert set(t[("pendulum", 1)]) == set(loops[("pendulum", 1)]) and all(
        v > 0 for v in t[("pendulum", 1)].values())


def test_panda_records():
    import pytest

    pytest.importorskip("pinocchio")
    from rik.beyond.arm_bench import panda_records

    records = panda_records(repeat=1, batch=2000)
    assert {(r["task"], r["method"]) for r in records} == {
        (t, m) for t in ("position", "pose") for m in ("pinv", "scheme2", "optimal")} | {
        ("position", "fk+jacobian")}
    assert all(r["robot"] == "panda" for r in records)
    fk = records[-1]
    assert fk["configs_per_second"] == fk["batch_size"] / fk["seconds"]
    text = format_table(records)
    assert "panda described scheme2 / pinv <= 2" in text and "configurations/s" in text
    json.dumps(records)


def test_panda_records_divide_each_method_s_seconds_by_the_tracker_s(monkeypatch):
    from types import SimpleNamespace

    from rik.beyond import arm_bench

    seconds = {"pinv": 0.5, "scheme2": 1.5, "optimal": 0.25}

    def fake_solve(robot, path, q0, method, *args, **kwargs):
        return SimpleNamespace(seconds=seconds[method], options={}, iterations=1, fk_evals=1,
                               length_deg=1.0, n_points=3)

    monkeypatch.setattr(arm_bench, "solve", fake_solve)
    records = arm_bench.panda_records(repeat=1, batch=10)
    ratios = {(r["task"], r["method"]): r["ratio_to_pinv"] for r in records if "task" in r
              and r["method"] in seconds}
    assert ratios == {(t, m): seconds[m] / 0.5 for t in ("position", "pose") for m in seconds}
    lines = arm_bench.panda_target_report(records)
    assert "panda described scheme2 / pinv <= 2: 0/2 tasks (worst 3.00)" in lines
    assert "panda described optimal / pinv <= 1: 2/2 tasks (worst 0.50)" in lines


def test_the_scaling_report_gives_rik_s_methods_a_verdict_and_ipopt_none():
    from rik.bench import scaling_report

    records = [{"study": "scaling", "robot": "pendulum", "path": "path1", "method": m,
                "n_points": n, "seconds": n ** k * 1e-4}
               for m, k in (("optimal", 1.0), ("ipopt", 1.5)) for n in (65, 129)]
    lines = scaling_report(records)
    ipopt = next(ln for ln in lines if " ipopt:" in ln)
    optimal = next(ln for ln in lines if " optimal:" in ln)
    assert "target" not in ipopt and optimal.endswith("(target <= 1.1: met)")


def test_the_optimum_lines_quote_the_whole_loop_s_lowest_speed_up():
    from rik.bench import optimum_target_lines

    records = [{"speedup_vs_ipopt_solve": 3.0, "loop_speedup_vs_ipopt_solve": 1.5},
               {"speedup_vs_ipopt_solve": 2.5, "loop_speedup_vs_ipopt_solve": 1.25}]
    (line,) = optimum_target_lines(records)
    assert "2/2 set-ups (lowest 2.50x; the whole optimal loop: lowest 1.25x)" in line


def test_the_speed_targets_count_the_batched_cells_only():
    from rik.bench import target_report

    def rec(batch, ratio):
        return {"robot": "pendulum", "variant": "described", "method": "scheme2", "batch": batch,
                "ratio_to_pinv": ratio}

    lines = target_report([rec(True, 3.0), rec(False, 40.0)])
    assert "described scheme2 / pinv <= 4: 1/1 set-ups (worst 3.00)" in lines


def test_the_sweep_verdict_is_on_the_measured_ratio():
    from rik.bench import format_sweep

    r = {"cells": 4, "workers": 2, "pool_seconds": 1.0, "runner_seconds": 1.1,
         "runner_startup_seconds": 0.1, "same_map": True, "pool_cpu_seconds": 1.0,
         "runner_cpu_seconds": 1.0, "cpu_ratio": 1.0, "pool_cell_cpu_seconds": 1.0,
         "runner_cell_cpu_seconds": 1.0, "pool_overhead_seconds": 0.1,
         "runner_overhead_seconds": 0.1, "dask_import_seconds": 0.1, "paired_ratios": [1.1],
         "work_seconds": 1.0, "same_work_ratio": 0.9, "ratio": 1.1, "repeat": 1,
         "load_before": [0.0], "load_after": [0.0]}
    last = format_sweep([r]).splitlines()[-1]
    assert last.startswith("runner / pool <= 1: not met (1.100, median of 1, but met on the same work")
