"""The benchmark's records (speed itself is measured by `python -m rik bench`, not asserted)."""
import json
from types import SimpleNamespace

import numpy as np
import pytest

import rik
from rik import bench
from rik.bench import format_table, run_bench

from test_sweep import _sweep_record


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


def test_the_speed_targets_count_each_method_as_it_runs_by_default():
    from rik.bench import target_report

    def rec(method, batch, ratio, **more):
        return {"robot": "pendulum", "variant": "described", "method": method, "batch": batch,
                "ratio_to_pinv": ratio, **more}

    # Scheme 2 node by node is a comparison, no cell of the target; Scheme 1 is sequential
    # (batch False) as it runs by default, and its target is reported
    lines = target_report([rec("scheme2", True, 3.0), rec("scheme2", False, 40.0,
                                                          max_q_difference=0.0),
                           rec("scheme1", False, 2.5)])
    assert "described scheme2 / pinv <= 4: 1/1 set-ups (worst 3.00)" in lines
    assert "described scheme1 / pinv <= 19: 1/1 set-ups (worst 2.50)" in lines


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


# --- rik.bench: run_bench's records ----------------------------------------------------------

# the median time of each cell; its runs take 1x, 4x, 1x of it (median 1x, mean 2x)
BASE = {("table", "pinv", True): 0.2, ("table", "scheme1", True): 1.2,
        ("table", "scheme2", True): 0.6, ("table", "scheme2", False): 1.8,
        ("described", "pinv", True): 0.1, ("described", "scheme1", True): 0.5,
        ("described", "scheme2", True): 0.3, ("described", "scheme2", False): 1.5}


def _fake_bench(monkeypatch):
    calls, optimum = {}, []

    def fake_run(st, method, variant, batch):
        key = (variant, method, batch)
        k = calls[key] = calls.get(key, -1) + 1  # call 0 is the warm-up
        q = np.zeros((3, 2))
        if method == "scheme2" and not batch:
            q[1, 0] = 3e-3  # node by node: one joint of one node 3e-3 rad off
        options = {"batch": batch} if method == "scheme2" else {}
        return SimpleNamespace(seconds=BASE[key] * (1, 1, 4)[k % 3], options=options,
                               iterations=7, fk_evals=11, length_deg=250.0, n_points=5, q=q)

    def fake_optimum(st, warm, pinv_seconds, repeat):
        optimum.append((warm, pinv_seconds, repeat))
        return []

    monkeypatch.setattr(bench, "_run", fake_run)
    monkeypatch.setattr(bench, "_optimum_records", fake_optimum)
    return optimum


def test_run_bench_records_are_medians_over_the_same_preset_s_tracker(monkeypatch):
    optimum = _fake_bench(monkeypatch)
    records = bench.run_bench(repeat=3, setups=[rik.paper_setup("pendulum", 1)],
                              variants=("table", "described"))
    cells = [(v, m, b) for v in ("table", "described") for m, b in bench.CELLS]
    assert [(r["variant"], r["method"]) for r in records] == [(v, m) for v, m, _ in cells]
    # the batch field is the loop's option: the tracker and Scheme 1 ran without one here
    assert [r["batch"] for r in records] == [False, False, True, False] * 2
    got = dict(zip(cells, records))
    for (v, m, b), base in BASE.items():
        r = got[(v, m, b)]
        assert r["seconds"] == pytest.approx(base, rel=1e-12)  # the median, not the mean
        # over the tracker of the same preset: the table reading's is twice the described's
        assert r["ratio_to_pinv"] == pytest.approx(base / BASE[(v, "pinv", True)], rel=1e-12)
    for v in ("table", "described"):
        assert got[(v, "scheme2", True)]["speedup_vs_node_by_node"] == pytest.approx(
            {"table": 3.0, "described": 5.0}[v], rel=1e-12)
        assert got[(v, "scheme2", False)]["max_q_difference"] == pytest.approx(3e-3, rel=1e-12)
    # the optimal loop: warm-started from the batched described Scheme 2 loop, against the
    # described tracker, and timed at least OPTIMUM_MIN_REPEAT times
    ((warm, pinv_seconds, repeat),) = optimum
    assert pinv_seconds == pytest.approx(0.1) and repeat == bench.OPTIMUM_MIN_REPEAT == 9
    assert warm.options == {"batch": True}


# --- rik.bench: _optimum_records and _end_to_end_fields -----------------------------------------

def _loop(seconds, length_deg=240.0, **info):
    return SimpleNamespace(seconds=seconds, n_points=5, iterations=3, fk_evals=10,
                           length_deg=length_deg, info={"kkt_residual": 1e-9, **info})


def test_optimum_records_divide_the_right_times(monkeypatch):
    from rik.beyond import optimal

    runs = [_loop(0.01, sqp_seconds=0.004), _loop(0.03, sqp_seconds=0.009),
            _loop(0.02, sqp_seconds=0.006)]
    ipopt_q = np.deg2rad([[0.0], [240.5]])  # a loop 240.5° long
    ipopt_runs = [(ipopt_q, {"seconds": s, "build_seconds": 0.1, "iterations": 12,
                             "status": "Solve_Succeeded"}) for s in (0.05, 0.07, 0.06)]
    monkeypatch.setattr(bench, "optimum_runs", lambda st, warm, repeat: (runs, ipopt_runs))
    e2e = iter([_loop(0.05, 240.25, warm_seconds=0.01), _loop(0.01, 240.25, warm_seconds=0.02),
                _loop(0.03, 240.25, warm_seconds=0.03)])
    monkeypatch.setattr(optimal, "optimal_loop", lambda robot, path, q0, **kw: next(e2e))
    rec, ipopt = bench._optimum_records(rik.paper_setup("pendulum", 1), None, 0.04, 3)
    expected = {"seconds": 0.02, "ratio_to_pinv": 0.5, "sqp_seconds": 0.006,
                "speedup_vs_ipopt": 0.16 / 0.02, "speedup_vs_ipopt_solve": 0.06 / 0.006,
                "loop_speedup_vs_ipopt_solve": 0.06 / 0.02, "end_to_end_seconds": 0.03,
                "end_to_end_ratio_to_pinv": 0.75, "warm_seconds": 0.02,
                "end_to_end_length_diff_deg": 0.25}
    assert {k: rec[k] for k in expected} == pytest.approx(expected, rel=1e-9)
    expected = {"seconds": 0.16, "ratio_to_pinv": 4.0, "solve_seconds": 0.06,
                "build_seconds": 0.1, "length_deg": 240.5, "length_diff_to_optimal_deg": 0.5}
    assert {k: ipopt[k] for k in expected} == pytest.approx(expected, rel=1e-9)
    assert (ipopt["iterations"], ipopt["fk_evals"], ipopt["status"]) == (12, 0, "Solve_Succeeded")


# --- rik.bench: median_seconds and run_scaling ---------------------------------------------------

def test_median_seconds_repeats_a_run_of_exactly_single_above(monkeypatch):
    more = iter([0.1, 0.2, 0.3, 0.4])
    monkeypatch.setattr(bench, "solve", lambda *a, **kw: SimpleNamespace(seconds=next(more)))
    loops = {("pendulum", 1): {("table", "pinv"): SimpleNamespace(seconds=0.5)}}
    # the run itself and repeat - 1 = 2 more: the median of 0.5, 0.1, 0.2
    assert bench.median_seconds(loops, repeat=3, single_above=0.5) == {
        ("pendulum", 1): {("table", "pinv"): 0.2}}


def test_run_scaling_records_the_medians_of_each_method(monkeypatch):
    from rik.beyond import ipopt

    seconds = {("scheme2", 4): [100, 0.3, 0.1, 0.2], ("scheme2", 5): [0.6, 0.2, 0.4],
               ("optimal", 4): [100, 0.05, 0.01, 0.04], ("optimal", 5): [0.1, 0.02, 0.08]}

    def fake_solve(robot, path, q0, method, levels=None):
        return SimpleNamespace(seconds=seconds[(method, levels)].pop(0), n_points=2 ** levels + 1,
                               length_deg=(250.0 if method == "scheme2" else 240.0) + levels,
                               variant="described")

    ipopt_times = iter([(0.5, 0.9), (0.1, 0.7), (0.3, 0.8)] * 2)

    def fake_ipopt(robot, path, q0, warm):
        s, b = next(ipopt_times)
        levels = int(np.log2(warm.n_points - 1))
        return np.deg2rad([[0.0], [239.0 + levels]]), {"seconds": s, "build_seconds": b,
                                                       "status": "Solve_Succeeded"}

    monkeypatch.setattr(bench, "solve", fake_solve)
    monkeypatch.setattr(ipopt, "ipopt_loop", fake_ipopt)
    records = bench.run_scaling(levels=(4, 5), keys=(("pendulum", 1),), repeat=3)
    assert [(r["method"], r["n_points"]) for r in records] == [
        ("scheme2", 17), ("optimal", 17), ("ipopt", 17),
        ("scheme2", 33), ("optimal", 33), ("ipopt", 33)]
    assert [r["seconds"] for r in records] == pytest.approx([0.2, 0.04, 0.3, 0.4, 0.08, 0.3])
    assert [r["length_deg"] for r in records] == pytest.approx(
        [254.0, 244.0, 243.0, 255.0, 245.0, 244.0])
    assert [r.get("build_seconds", 0.0) for r in records] == pytest.approx(
        [0.0, 0.0, 0.8, 0.0, 0.0, 0.8])
    assert records[0]["variant"] == "described" and "variant" not in records[1]


# --- rik.bench: the report's lines ---------------------------------------------------------------

def test_the_scaling_verdict_at_the_target_is_met_and_names_the_largest_n(monkeypatch):
    records = [{"study": "scaling", "robot": "pendulum", "path": "path1", "method": "optimal",
                "n_points": n, "seconds": 1.0} for n in (65, 129, 257)]
    monkeypatch.setattr(bench, "growth_exponents",
                        lambda recs: {("pendulum", "path1", "optimal"): 1.1})
    assert bench.scaling_report(records) == [
        "scaling pendulum path1 optimal: time ~ N^1.10 for N = 65..257 (target <= 1.1: met)"]


def test_the_optimum_lines_at_their_targets():
    records = [{"end_to_end_ratio_to_pinv": 1.0, "end_to_end_length_diff_deg": -0.02},
               {"end_to_end_ratio_to_pinv": 0.5, "end_to_end_length_diff_deg": 0.01},
               {"speedup_vs_ipopt_solve": 2.0, "loop_speedup_vs_ipopt_solve": 1.5},
               {"speedup_vs_ipopt_solve": 1.5, "loop_speedup_vs_ipopt_solve": 1.0}]
    assert bench.optimum_target_lines(records) == [
        "optimal end to end / pinv <= 1: 2/2 set-ups (worst 1.00; length vs the full Scheme 2 "
        "start within 2.0e-02 deg)",
        "SQP vs IPOPT's solve call >= 2x: 1/2 set-ups (lowest 1.50x; the whole optimal loop: "
        "lowest 1.00x)"]


def test_a_ratio_a_ten_millionth_from_the_target_shows_seven_decimals():
    assert bench._ratio_text(1.00000012) == "1.0000001"


def test_the_sweep_text_on_a_different_map_and_a_same_work_ratio_at_the_target():
    lines = bench.format_sweep([{**_sweep_record(1.1, 1.0), "same_map": False}]).splitlines()
    assert lines[0] == ("placement map 15x15, 2 workers: pool 4.60 s, runner 5.06 s (cluster "
                        "start 0.06 s), same map: NO")
    assert lines[-1] == ("runner / pool <= 1: not met (1.100, median of 5, but met on the same "
                         "work: the cells' time moved between runs; load average before 0.50, "
                         "after 1.20)")


def _rec(method, **fields):
    return {"robot": "pendulum", "path": "path1", "variant": "described", "method": method,
            "batch": True, **fields}


def test_the_target_report_counts_and_quotes_the_extremes():
    records = [_rec("scheme2", ratio_to_pinv=4.0, speedup_vs_node_by_node=2.5),
               _rec("scheme2", ratio_to_pinv=2.0, speedup_vs_node_by_node=6.0),
               _rec("optimal", speedup_vs_ipopt=10.0), _rec("optimal", speedup_vs_ipopt=20.0),
               _rec("ipopt", length_diff_to_optimal_deg=-0.03),
               _rec("ipopt", length_diff_to_optimal_deg=0.01),
               {**_rec("scheme2", ratio_to_pinv=9.0), "robot": "panda"}]
    assert bench.target_report(records) == [
        "described scheme2 / pinv <= 4: 2/2 set-ups (worst 4.00)",
        "optimal vs IPOPT (build + solve) >= 10x: 2/2 set-ups (lowest 10.0x)",
        "optimal vs IPOPT length: largest difference 3.00e-02 deg",
        "panda described scheme2 / pinv <= 2: 0/1 tasks (worst 9.00)",
        "described scheme2 batched vs node by node: 2.5x to 6.0x over 2 set-ups (no target: "
        "issue 3's 10x is dropped, see the reproduction report)"]


def test_the_table_says_which_rows_are_batched():
    row = dict(seconds=0.1, ratio_to_pinv=1.0, paper_ratio=None, iterations=10, fk_evals=20,
               length_deg=253.0)
    text = bench.format_table([{**_rec("pinv", **row), "batch": False}, _rec("scheme2", **row)])
    lines = text.splitlines()
    assert [ln.split()[:5] for ln in lines[2:4]] == [
        ["pendulum", "path1", "described", "pinv", "no"],
        ["pendulum", "path1", "described", "scheme2", "yes"]]


# --- rik.cli.bench --------------------------------------------------------------------------------

def test_bench_sweep_defaults_to_two_workers_and_one_run(monkeypatch, capsys):
    from rik.cli import main

    seen = []

    def fake_sweep(**kwargs):
        seen.append(kwargs)
        return [_sweep_record(0.9, 0.9)]

    monkeypatch.setattr(bench, "sweep_bench", fake_sweep)
    assert main(["bench", "--sweep"]) == 0
    assert seen[0]["workers"] == 2 and seen[0]["repeat"] == 1
    assert capsys.readouterr().out == bench.format_sweep([_sweep_record(0.9, 0.9)]) + "\n"


def test_bench_defaults_to_three_runs_and_prints_json_when_asked(monkeypatch, capsys):
    from rik.cli import main

    seen = []
    records = [_rec("scheme2", seconds=0.1, ratio_to_pinv=2.0, paper_ratio=None, iterations=1,
                    fk_evals=2, length_deg=3.0)]

    def fake_bench(repeat, progress):
        seen.append(repeat)
        return [dict(r) for r in records]

    monkeypatch.setattr(bench, "run_bench", fake_bench)
    assert main(["bench", "--json"]) == 0
    assert seen == [3]
    # each record names the rik it timed
    stamped = [{**r, "rik_version": rik.__version__} for r in records]
    assert capsys.readouterr().out == json.dumps(stamped, indent=1) + "\n"


def test_the_end_to_end_target_is_reported_without_ipopt_too():
    # no CasADi: no IPOPT records, but the end-to-end target is against the tracker
    rec = _rec("optimal", ratio_to_pinv=2.0, end_to_end_ratio_to_pinv=0.5,
               end_to_end_length_diff_deg=0.0)
    assert bench.target_report([rec]) == bench.optimum_target_lines([rec]) == [
        "optimal end to end / pinv <= 1: 1/1 set-ups (worst 0.50; length vs the full Scheme 2 "
        "start within 0.0e+00 deg)"]
