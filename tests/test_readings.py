"""The reproduction report's readings of the open points: which cells each reading moves, how
the screens and summaries read the lengths (made-up lengths; no solve)."""
import numpy as np
import pandas as pd
import pytest

from rik import paper


def test_a_reading_in_metres_is_a_change_on_the_puma_but_not_on_the_pendulum():
    # the pendulum's own tolerance is 0.001 already; the PUMA's is 1e-4, so 0.001 changes it
    from rik.report.readings import _reading_changes

    assert _reading_changes(("pendulum", 1), {"tol": 1e-3}) == {}
    assert _reading_changes(("puma", 1), {"tol": 1e-3}) == {"tol": 1e-3}
    assert _reading_changes(("puma", 2), {"tol": 1e-3, "decrease": 0.25}) == {
        "tol": 1e-3, "decrease": 0.25}


def test_a_stalled_reading_is_a_nan_length_not_a_fault(monkeypatch):
    from rik.beyond.sweep import SweepError
    from rik.report import readings

    cells = [readings.ReadingRun(readings.READINGS[3], ("pendulum", 1)),
             readings.ReadingRun(readings.READINGS[1], ("pendulum", 2))]

    def fake_sweep(status):
        return lambda run, cells, outputs, **kw: pd.DataFrame(
            {"status": status, "length_deg": [np.nan, 242.5], "reading": ["a", "b"],
             "setup": ["x", "y"], "reason": ["stalled", ""]})

    monkeypatch.setattr(readings, "_LENGTHS", {})
    monkeypatch.setattr(readings, "run_sweep", fake_sweep(["stalls", "ok"]))
    lengths = readings._sweep_lengths(cells)
    assert np.isnan(lengths[0]) and lengths[1] == 242.5
    monkeypatch.setattr(readings, "run_sweep", fake_sweep(["error", "ok"]))
    with pytest.raises(SweepError, match="stalled"):
        readings._sweep_lengths(cells)


def test_only_the_tolerance_moves_the_tracker_s_and_scheme_1_s_cells():
    from rik.report.readings import _screen_cells

    for changes, moved in (({"tol": 1e-3}, {"pinv", "scheme1", "scheme2"}),
                           ({"decrease": 0.25}, {"scheme2"})):
        cells = list(_screen_cells(changes))
        assert len(cells) == 12
        assert {m for _, m, _, _, moves in cells if moves} == moved
        for _, method, _, extra, _moves in cells:
            assert extra == (changes if method in moved else {})


def test_the_puma_screen_gives_each_cell_s_difference_from_the_printed_length(monkeypatch):
    from rik.report import readings

    def fake_length(key, method, variant, changes=None, known=None):
        printed = paper.TABLES[key][method].length_deg
        return printed * (1.02 if key[0] == "puma" and method == "scheme2" and changes else 1.0)

    monkeypatch.setattr(readings, "reading_length", fake_length)
    monkeypatch.setattr(readings, "_sweep_lengths", lambda cells, **kw: [])
    df = readings.puma_screen({})
    row = df.set_index("setting").loc["c = 0.25"]
    assert row["puma, Path 1, Scheme 2 [%]"] == pytest.approx(2.0)  # 2 % longer than printed
    assert row["puma, Path 2, Scheme 2 [%]"] == pytest.approx(2.0)
    assert row["of 12 lengths within 0.1 %"] == 10
    assert df.set_index("setting").loc[readings.SCREEN_PRESET, "of 12 lengths within 0.1 %"] == 12


def _effects():
    from rik.report.readings import READINGS
    from rik.report.tables import setup_name

    rows = []
    for r in READINGS:
        row = {"open point": r.point, "reading": r.name}
        for key in paper.SETUP_KEYS:
            row[setup_name(key)] = paper.TABLES[key][r.method].length_deg
        rows.append(row)
    return pd.DataFrame(rows)


def test_the_full_step_reading_s_effect_is_its_largest_difference_either_way():
    from rik.report.readings import FULL_STEP, reading_summary

    effects = _effects()
    always = effects["reading"] == "always a step of Δ"
    effects.loc[always, "pendulum, Path 1"] -= 2.0  # shorter by 2 degrees on one set-up
    effects.loc[always, "puma, Path 2"] += 1.0      # longer by 1 on another
    assert FULL_STEP in set(effects["reading"])
    assert reading_summary(effects)["full_step_off_max_deg"] == pytest.approx(2.0)


def test_the_screen_summary_reads_each_path_s_own_column():
    from rik.report.readings import SCREEN, SCREEN_PRESET, screen_summary

    cells = ["puma, Path 1, Scheme 2 [%]", "puma, Path 2, Scheme 2 [%]"]
    count = "of 12 lengths within 0.1 %"
    rows = [{"factor": f, "setting": s, cells[0]: 0.5 + k, cells[1]: -1.0 - k, count: k}
            for k, (f, s, _) in enumerate(SCREEN)]
    summary = screen_summary(pd.DataFrame(rows))
    metres = 1  # the second row of SCREEN: the tolerance in metres
    assert SCREEN[metres][0] == "tolerance" and SCREEN[0][1] == SCREEN_PRESET
    assert (summary["screen_metres_p1"], summary["screen_metres_p2"]) == (1.5, -2.0)
    assert (summary["screen_preset_p1"], summary["screen_preset_p2"]) == (0.5, -1.0)
    assert summary["screen_best_within"] == len(SCREEN) - 1


def test_c0_creep_s_pace_is_per_iteration_between_the_two_caps(monkeypatch):
    from types import SimpleNamespace

    from rik.core.band import NodeError
    from rik.report import readings

    def stall(residual):
        err = NodeError.__new__(NodeError)
        err.s, err.residual, err.goal = 0.25, residual, np.array([1.0, 0.0])
        return err

    def fake_solve(robot, path, q0, method, variant, **kw):
        if "max_iter" in kw:
            raise stall(0.30 if kw["max_iter"] == readings.MAX_ITER_C0 else 0.29)
        return SimpleNamespace(iterations=90, n_points=11)

    monkeypatch.setattr(readings, "solve", fake_solve)
    creep = readings.c0_creep(("pendulum", 1))
    # 0.01 gained over 19 000 iterations: 0.29 more would take 0.29 / 0.01 * 19 000
    assert creep["c0_more_iterations"] == pytest.approx(0.29 / 0.01 * 19 * readings.MAX_ITER_C0)
    assert creep["preset_iterations_per_node"] == 10.0
    assert (creep["c0_miss_cap"], creep["c0_miss_long"]) == (0.30, 0.29)
