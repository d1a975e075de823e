"""Repeating the path: the tracker drifts, the loops do not, the repetitive-motion tracker settles."""
import json

import numpy as np
import pytest

import rik
from rik.beyond.drift import repeat_path, wrapped_gap_deg
from rik.tolerances import TOLERANCES


@pytest.fixture(scope="module")
def records():
    st = rik.paper_setup("pendulum", 1)
    return {m: repeat_path(st.robot, st.path, st.q0, m, cycles=6)
            for m in ("pinv", "rmp", "scheme2", "optimal")}


def test_pseudo_inverse_gap_grows(records):
    gaps = [r["gap_deg"] for r in records["pinv"]]
    # after one cycle the gap the paper's printed q(0) and q(1) leave (34°), then far more
    q0, q1 = (rik.paper.Q0_DEG[("pendulum", 1)], rik.paper.PINV_FINAL_DEG[("pendulum", 1)])
    printed = float(np.linalg.norm(np.subtract(q1, q0)))
    assert abs(gaps[0] - printed) < np.sqrt(len(q0)) * TOLERANCES["final_q_deg"]
    assert max(gaps[1:]) > 3 * gaps[0]


@pytest.mark.parametrize("method", ["scheme2", "optimal"])
def test_closed_loops_do_not_drift(records, method):
    # a loop that did not close would start its next cycle elsewhere and show a gap here
    assert all(r["gap_deg"] == 0.0 for r in records[method])
    assert len({r["length_deg"] for r in records[method]}) == 1


@pytest.mark.parametrize("method", ["scheme1", "scheme2", "optimal"])
def test_a_cycle_from_the_same_start_repeats_the_record_without_solving(monkeypatch, method):
    import rik.beyond.drift as drift

    st = rik.paper_setup("pendulum", 1)
    calls, solve = [], drift.solve
    monkeypatch.setattr(drift, "solve", lambda *a, **k: calls.append(a[3]) or solve(*a, **k))
    recs = repeat_path(st.robot, st.path, st.q0, method, cycles=4)
    assert calls == [method]  # the loop ends on q(0) exactly: cycles 2-4 start where 1 did
    assert [r["cycle"] for r in recs] == [1, 2, 3, 4]
    assert all({**r, "cycle": 1} == recs[0] for r in recs[1:])
    # what the reuse relies on: a second solve from the same start gives the same loop
    a, b = (solve(st.robot, st.path, st.q0, method) for _ in range(2))
    assert np.array_equal(a.q, b.q) and a.length_deg == b.length_deg


def test_an_open_tracker_solves_every_cycle(monkeypatch):
    import rik.beyond.drift as drift

    st = rik.paper_setup("pendulum", 1)
    calls, solve = [], drift.solve
    monkeypatch.setattr(drift, "solve", lambda *a, **k: calls.append(a[3]) or solve(*a, **k))
    repeat_path(st.robot, st.path, st.q0, "pinv", cycles=3)
    assert calls == ["pinv"] * 3


def test_repetitive_motion_tracker_settles_near_q0(records):
    gaps = [r["gap_deg"] for r in records["rmp"]]
    assert gaps[-1] < 2.0 and abs(gaps[-1] - gaps[-2]) < 1e-3  # a limit cycle about 1° away
    assert gaps[-1] > 0  # but it never closes exactly


def test_wrapped_gap():
    assert np.isclose(wrapped_gap_deg(np.deg2rad([350.0, 0]), [0.0, 0.0]), 10.0)


def test_cycles_must_be_positive():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(ValueError, match="cycles"):
        repeat_path(st.robot, st.path, st.q0, "pinv", cycles=0)
    for bad in (True, float("nan"), "3", 2.5):  # True was one cycle; NaN a numpy message
        with pytest.raises(ValueError, match="cycles must be a whole number from 1 to"):
            repeat_path(st.robot, st.path, st.q0, "pinv", cycles=bad)


def test_cli_drift_json(run_cli):
    import json

    res = run_cli("drift", "--robot", "pendulum", "--path", "1", "--cycles", "3",
                  "--methods", "pinv,scheme2", "--json")
    assert res.returncode == 0, res.stderr
    recs = json.loads(res.stdout)
    assert {"method", "cycle", "gap_deg", "length_deg"} <= set(recs[0])
    assert [r["cycle"] for r in recs if r["method"] == "scheme2"] == [1, 2, 3]
    assert {r["rik_version"] for r in recs} == {rik.__version__}  # as a loop's JSON names it
    bad = run_cli("drift", "--robot", "pendulum", "--methods", "magic")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1


def test_wrapped_gap_leaves_a_prismatic_joints_metres_out():
    from rik.beyond.drift import slide_gap_m

    q0, q = np.array([0.0, 0.10, 0.0]), np.array([np.deg2rad(370.0), 0.13, np.deg2rad(-4.0)])
    rev = np.array([True, False, True])
    # 370° wraps to 10°, -4° stays; the slide's 0.03 m is not read as 1.7°
    assert np.isclose(wrapped_gap_deg(q, q0, rev), np.hypot(10.0, 4.0))
    assert np.isclose(slide_gap_m(q, q0, rev), 0.03)
    assert wrapped_gap_deg(q, q0) > wrapped_gap_deg(q, q0, rev)  # without the mask it is
    assert slide_gap_m(q, q0) == 0.0  # no mask: every joint turns, as for wrapped_gap_deg


def test_the_drift_table_of_a_paper_robot_has_no_urdf_columns(run_cli):
    res = run_cli("drift", "--robot", "pendulum", "--path", "1", "--cycles", "2",
                  "--methods", "pinv")
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert lines[0].split() == ["method", "posture", "cycle", "gap", "[deg]", "length",
                                "[deg]", "max", "error", "seconds"]
    assert len(lines) == 3 and len({len(line) for line in lines}) == 1


def _failing_from_cycle(monkeypatch, k):
    """drift's solve fails from its k-th call on (as a cycle that ends at a singularity)."""
    import rik.beyond.drift as drift

    calls, solve = [0], drift.solve

    def failing(*args, **kwargs):
        calls[0] += 1
        if calls[0] >= k:
            raise rik.LoopError("no valid loop: made up for the test")
        return solve(*args, **kwargs)

    monkeypatch.setattr(drift, "solve", failing)


def test_a_failed_cycle_keeps_the_records_of_those_before_it(monkeypatch):
    st = rik.paper_setup("pendulum", 1)
    whole = repeat_path(st.robot, st.path, st.q0, "pinv", cycles=2)
    _failing_from_cycle(monkeypatch, 3)
    with pytest.raises(rik.LoopError, match=r"^cycle 3 \(from where cycle 2 ended\)") as err:
        repeat_path(st.robot, st.path, st.q0, "pinv", cycles=4)
    kept = err.value.records
    assert [r["cycle"] for r in kept] == [1, 2]
    assert [r["gap_deg"] for r in kept] == [r["gap_deg"] for r in whole]


def test_drift_command_shows_the_finished_cycles_and_the_other_runs(monkeypatch, capsys):
    import json

    from rik import cli

    _failing_from_cycle(monkeypatch, 3)  # pinv: cycles 1-2 finish, 3 fails; rmp fails at once
    code = cli.main(["drift", "--robot", "pendulum", "--methods", "pinv,rmp", "--cycles", "3",
                     "--json"])
    out, err = capsys.readouterr()
    assert code == 2
    assert [(r["method"], r["cycle"]) for r in json.loads(out)] == [("pinv", 1), ("pinv", 2)]
    errors = [line for line in err.splitlines() if line.startswith("rik: error:")]
    assert errors == [
        "rik: error: pinv: cycle 3 (from where cycle 2 ended): no valid loop: made up for the "
        "test (its 2 finished cycles are shown)",
        "rik: error: rmp: no valid loop: made up for the test (no cycle of it finished)"]


def test_a_numerical_failure_of_a_cycle_keeps_the_cycles_before_it(monkeypatch):
    import rik.beyond.drift as drift

    st = rik.paper_setup("pendulum", 1)
    real, calls = drift.solve, []

    def fails_second(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise np.linalg.LinAlgError("Singular matrix")
        return real(*args, **kwargs)

    monkeypatch.setattr(drift, "solve", fails_second)
    with pytest.raises(np.linalg.LinAlgError, match="cycle 2 .*Singular matrix") as err:
        drift.repeat_path(st.robot, st.path, st.q0, "pinv", 3)
    assert [r["cycle"] for r in err.value.records] == [1]


@pytest.mark.parametrize("method", ["pinv", "scheme2"])
def test_drift_puma_uses_the_setup_tolerance(run_cli, method):
    solve = run_cli("solve", "--robot", "puma", "--path", "1", "--method", method, "--json")
    drift = run_cli("drift", "--robot", "puma", "--path", "1", "--methods", method,
                    "--cycles", "1", "--json")
    assert solve.returncode == 0 and drift.returncode == 0, solve.stderr + drift.stderr
    loop, (cycle,) = json.loads(solve.stdout), json.loads(drift.stdout)
    # the loop solve gives, at the PUMA set-up's tolerance st.tol = 1e-4 (not rik's 1e-3)
    assert cycle["max_error"] == max(loop["max_node_error"], loop["max_mid_error"])
    assert cycle["length_deg"] == pytest.approx(loop["length_deg"], abs=1e-9)


def test_q0_off_the_path_is_one_line(run_cli):
    res = run_cli("drift", "--robot", "pendulum", "--path", "1", "--q0", "0,0,0", "--cycles", "2")
    assert res.returncode == 2 and res.stdout == ""
    assert res.stderr.count("\n") == 1, res.stderr
    assert res.stderr.startswith("rik: error: q0 is not on the start of the path")


def test_different_failures_keep_their_lines(run_cli):
    # --gain 1e308 fails rmp alone: pinv's cycles are shown, and rmp's error on its own line
    res = run_cli("drift", "--robot", "pendulum", "--path", "1", "--methods", "pinv,rmp",
                  "--gain", "1e308", "--cycles", "1")
    assert res.returncode == 2 and "pinv" in res.stdout
    assert res.stderr.count("\n") == 1 and res.stderr.startswith("rik: error: rmp: ")


@pytest.mark.parametrize("method", ["rmp", "optimal"])
def test_a_preset_without_a_reading_of_the_method_is_refused_as_solve_refuses_it(method):
    # it ran as described, and said so only in its records' variant
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(rik.OptionError, match=f"the preset 'table' has no reading of method "
                                              f"'{method}'"):
        repeat_path(st.robot, st.path, st.q0, method, 2, variant="table")


def test_drift_with_every_method_applies_a_preset_where_it_has_a_reading(capsys):
    from rik import cli

    assert cli.main(["drift", "--robot", "pendulum", "--path", "1", "--cycles", "1",
                     "--variant", "table", "--json"]) == 0
    ran = {r["method"]: r["variant"] for r in json.loads(capsys.readouterr().out)}
    assert ran == {"pinv": "table", "rmp": "described", "scheme1": "table",
                   "scheme2": "table", "optimal": "described"}
