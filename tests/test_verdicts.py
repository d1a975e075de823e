"""The reproduction verdicts on stand-in loops whose numbers are known: each check compares
the right printed row with the right tolerance, and says 'differs' when it should."""
from types import SimpleNamespace

import numpy as np
import pytest

import rik
from rik import paper
from rik.report import tables, verdicts
from rik.tolerances import TOLERANCES

P1 = ("pendulum", 1)
RUNS = [("table", "pinv"), ("table", "scheme1"), ("described", "scheme1"), ("table", "scheme2"),
        ("described", "scheme2")]  # the tracker runs once (run_setup)


def stand_in_loops(scale=None, q_shift=None):
    """Loops with the printed lengths times scale[(key, preset, method)] (default 1), the
    tracker's q(1) the printed one plus q_shift[key] degrees, and the printed times."""
    scale, q_shift = scale or {}, q_shift or {}
    out = {}
    for key in paper.SETUP_KEYS:
        out[key] = {}
        for preset, m in RUNS:
            row = paper.TABLES[key][m]
            q_end = np.array(paper.PINV_FINAL_DEG[key]) + q_shift.get(key, 0.0)
            out[key][(preset, m)] = SimpleNamespace(
                length_deg=row.length_deg * scale.get((key, preset, m), 1.0),
                n_points=row.n_points, seconds=row.seconds,
                q_deg=np.vstack([paper.Q0_DEG[key], q_end]))
    return out


def test_the_tracker_s_final_configuration_is_checked_against_its_printed_row():
    checks = verdicts.reproduction_checks(stand_in_loops(q_shift={P1: 0.04}))
    q = checks.xs("pendulum, Path 1").filter(like="pseudo-inverse q", axis=0)
    assert q["paper"].tolist() == list(paper.PINV_FINAL_DEG[P1])
    assert q["difference"].to_numpy() == pytest.approx(0.04, abs=1e-9)
    assert (q["tolerance"] == TOLERANCES["final_q_deg"]).all()
    assert (q["verdict"] == "reproduced").all()
    beyond = verdicts.reproduction_checks(stand_in_loops(q_shift={P1: 0.06}))
    assert (beyond.xs("pendulum, Path 1").filter(like="pseudo-inverse q", axis=0)["verdict"]
            == "differs").all()


def test_only_the_puma_s_q6_is_by_construction():
    kinds = verdicts.reproduction_checks(stand_in_loops()).xs("puma, Path 1")["kind"]
    assert kinds["pseudo-inverse q6(1)"] == verdicts.BY_CONSTRUCTION  # eq. (19) has no q6
    assert (kinds[[f"pseudo-inverse q{j}(1)" for j in range(1, 6)]]
            == verdicts.SUBSTANTIVE).all()


@pytest.mark.parametrize("shift_deg", [-1.0, 1.0])
def test_a_tracker_length_a_degree_off_either_way_differs(shift_deg):
    length = paper.TABLES[P1]["pinv"].length_deg
    loops = stand_in_loops({(P1, "table", "pinv"): 1 + shift_deg / length})
    row = verdicts.reproduction_checks(loops).loc[("pendulum, Path 1", "pseudo-inverse length")]
    assert row["difference"] == pytest.approx(shift_deg, abs=1e-9)
    assert row["verdict"] == "differs"


def test_a_scheme_length_one_percent_long_is_plus_one_percent_and_differs():
    loops = stand_in_loops({(P1, "table", "scheme1"): 1.01})
    row = verdicts.reproduction_checks(loops).loc[("pendulum, Path 1", "Scheme 1 length")]
    assert row["difference"] == pytest.approx(1.0, abs=1e-9)
    assert row["verdict"] == "differs"  # the tolerance is 0.5 %
    t = tables.table_comparison(P1, loops[P1])
    assert t.loc["scheme1_table", "length_diff_pct"] == pytest.approx(1.0, abs=1e-9)


def test_the_paper_s_time_ratios_are_over_its_tracker():
    t = tables.table_comparison(P1, stand_in_loops()[P1])
    rows = paper.TABLES[P1]
    for m in ("scheme1", "scheme2"):
        assert t.loc[f"{m}_table", "ratio_paper"] == pytest.approx(
            rows[m].seconds / rows["pinv"].seconds, rel=1e-12)


def test_the_report_s_puma_scheme_2_offset_is_the_tables_reading_s():
    scale = {}
    for p in (1, 2):
        scale[(("puma", p), "table", "scheme2")] = 1.002
        scale[(("puma", p), "described", "scheme2")] = 1.004
    numbers = verdicts.report_numbers(stand_in_loops(scale))
    assert numbers["puma_s2_offset_max"] == pytest.approx(0.2, abs=1e-9)
    assert numbers["diff_puma1_scheme2_described"] == pytest.approx(0.4, abs=1e-9)


def test_the_described_rows_missed_are_counted_once_for_the_brief_and_the_report():
    # the tolerance is 0.5 %: 0.6 % off misses, 0.4 % off does not
    scale = {(P1, "described", "scheme1"): 1.006, (P1, "described", "scheme2"): 1.004,
             (("puma", 2), "described", "scheme2"): 0.994}
    loops = stand_in_loops(scale)
    assert verdicts.described_missed(loops) == [(P1, "scheme1"), (("puma", 2), "scheme2")]
    numbers = verdicts.report_numbers(loops)
    assert numbers["n_scheme_rows"] == 8
    assert numbers["n_described_ok"] == verdicts.in_brief(loops)["desc_ok"] == 6
    assert numbers["described_missed"] == ("the pendulum's Scheme 1 on Path 1 (+0.6 %); "
                                           "the PUMA's Scheme 2 on Path 2 (-0.6 %)")


def test_every_check_of_loops_with_the_printed_numbers_is_reproduced():
    checks = verdicts.reproduction_checks(stand_in_loops())
    assert (checks["verdict"] == "reproduced").all()  # the point counts too: 0 within 0
    q0 = checks.xs("q(0) on x(0): ‖k(q(0)) − x(0)‖", level="quantity")
    assert (q0["tolerance"] == TOLERANCES["q0_miss"]).all()


def test_a_scheme_length_within_the_tolerance_is_reproduced_in_percent():
    loops = stand_in_loops({(P1, "table", "scheme2"): 1.004})
    row = verdicts.reproduction_checks(loops).loc[("pendulum, Path 1", "Scheme 2 length")]
    assert row["difference"] == pytest.approx(0.4, abs=1e-9)
    assert row["tolerance"] == pytest.approx(0.5) and row["verdict"] == "reproduced"


def test_in_brief_counts_the_rows_nearest_their_own_printed_length():
    scale = {(P1, "described", "scheme1"): paper.TABLES[P1]["scheme2"].length_deg
             / paper.TABLES[P1]["scheme1"].length_deg,   # described Scheme 1 at Scheme 2's row
             # 1 % long: outside the tolerance, and nearest the tracker's printed row
             (("puma", 1), "described", "scheme2"): 1.01}
    brief = verdicts.in_brief(stand_in_loops(scale))
    assert brief == {"n": 28, "ok": 28, "scheme_n": 8, "table_ok": 8, "table_own": 8,
                     "desc_own": 6, "desc_ok": 7}
    # a table row 1 % long is no longer reproduced: the front page's count says so
    missed = verdicts.in_brief(stand_in_loops({(P1, "table", "scheme2"): 1.01}))
    assert (missed["table_ok"], missed["ok"]) == (7, 27)


def test_in_brief_counts_a_described_row_exactly_at_the_tolerance_as_within(monkeypatch):
    loops = stand_in_loops({(P1, "described", "scheme1"): 1.003})
    rel = loops[P1][("described", "scheme1")].length_deg / paper.TABLES[P1]["scheme1"].length_deg - 1
    monkeypatch.setitem(TOLERANCES, "scheme_length_rel", abs(rel))  # as the checks: |d| <= tol
    assert verdicts.in_brief(loops)["desc_ok"] == 8


def test_report_numbers_on_known_differences():
    scale = {(P1, "table", "scheme2"): 1.003, (("puma", 1), "table", "scheme2"): 1.002,
             (P1, "described", "scheme1"): 0.99}
    numbers = verdicts.report_numbers(stand_in_loops(scale, q_shift={P1: 0.06}))
    assert numbers["puma_s2_offset_max"] == pytest.approx(0.2, abs=1e-9)  # the PUMA's only
    assert numbers["described_s1_worst"] == pytest.approx(1.0, abs=1e-9)
    assert numbers["n_described_ok"] == 7
    assert numbers["described_missed"] == "the pendulum's Scheme 1 on Path 1 (-1.0 %)"
    assert numbers["tracker_worst"] == pytest.approx(0.06 / 0.05, abs=1e-9)  # the final q's
    assert (numbers["cls_tracker_final_configurations_n"],
            numbers["cls_tracker_final_configurations_ok"]) == (16, 13)
    # the paper's own lengths lie closest on Path 2: 254.48 / 253.78
    assert numbers["paper_spread_path"] == 2
    assert numbers["paper_spread_pct"] == pytest.approx(100 * (254.48 / 253.78 - 1))


def test_path_spreads_are_the_longer_path_over_the_shorter():
    spreads = verdicts.path_spreads()
    assert spreads["pendulum"]["pinv"] == pytest.approx(100 * (253.78 / 253.05 - 1))
    assert spreads["puma"]["pinv"] == pytest.approx(100 * (347.59 / 236.62 - 1))


def test_section3_claims_on_the_printed_times():
    claims = verdicts.section3_claims(stand_in_loops())
    assert claims["reading"].tolist() == ["the tables' reading"] * 5 + ["as described"] * 5
    assert claims["ours"].tolist() == claims["paper"].tolist()
    assert claims.loc[2, "ours"] == f"{2.30 / 0.59:.2f}" == "3.90"  # Path 2's is the least
    assert claims.loc[3, "ours"] == "yes"
    assert claims["verdict"].tolist() == ["holds"] * 10


def test_each_reading_s_claims_are_judged_on_its_own_runs():
    # the described Scheme 1 only 1.5 times Scheme 2's time: "much faster" fails there alone
    loops = stand_in_loops()
    for key in loops:
        loops[key][("described", "scheme1")].seconds = 1.5 * loops[key][("described",
                                                                        "scheme2")].seconds
    claims = verdicts.section3_claims(loops).set_index(["reading", "claim"])["verdict"]
    faster = "Scheme 2 is much faster than Scheme 1"
    assert claims[("as described", faster)] == "does not hold"
    assert claims[("the tables' reading", faster)] == "holds"
    assert (claims.drop(("as described", faster)) == "holds").all()


def test_a_figure_whose_schemes_do_not_close_does_not_hold():
    loops = stand_in_loops()
    for key in loops:
        loops[key][("table", "pinv")].closure_deg = 30.0
        for m in ("scheme1", "scheme2"):
            loops[key][("table", m)].closed = key != P1
    verdict = verdicts.figure_checks(loops).set_index("paper's figure")["verdict"]
    assert verdict["Fig. 6"] == "does not hold"
    assert verdict["Fig. 7"] == verdict["Fig. 9"] == "what the text says holds"


def test_styled_checks_give_numbers_over_a_hundredth_six_digits():
    df = verdicts.reproduction_checks(stand_in_loops())
    df.iloc[0, df.columns.get_loc("ours")] = 0.0537
    df.iloc[1, df.columns.get_loc("ours")] = 0.00537
    shown = verdicts.styled_checks(df).data["ours"]
    assert shown.iloc[0] == "0.0537" and shown.iloc[1] == "0.0054"


def test_the_puma_s_scaled_miss_is_the_miss_from_its_run_path():
    table = verdicts.initial_configuration_checks()
    for row in table.to_dict("records"):
        st = rik.paper_setup(row["robot"], row["path"])
        miss = float(np.linalg.norm(st.robot.fk(st.q0) - st.path(0.0)))
        column = verdicts.SCALED_MISS if row["robot"] == "puma" else "miss of x(0)"
        assert row[column] == pytest.approx(miss, rel=1e-9, abs=1e-15)


def test_an_exact_check_that_fails_is_the_worst_of_its_class_not_zero():
    loops = stand_in_loops()
    loops[P1][("table", "scheme2")].n_points = 129  # a point count of tolerance 0, missed
    summary = verdicts.check_summary(verdicts.reproduction_checks(loops))
    row = summary[summary["class"] == "point counts"].iloc[0]
    assert (row["checks"], row["reproduced"]) == (12, 11)
    assert row["worst |ours − paper| / tolerance"] == np.inf
    held = verdicts.check_summary(verdicts.reproduction_checks(stand_in_loops()))
    assert held[held["class"] == "point counts"].iloc[0]["worst |ours − paper| / tolerance"] == 0


def test_a_check_that_could_not_be_computed_is_the_worst_of_its_class():
    loops = stand_in_loops()
    loops[P1][("table", "scheme2")].length_deg = float("nan")  # a loop without a length
    summary = verdicts.check_summary(verdicts.reproduction_checks(loops))
    row = summary[(summary["class"] == "pendulum scheme lengths")
                  & (summary["kind"] == verdicts.SUBSTANTIVE)].iloc[0]
    assert (row["checks"], row["reproduced"]) == (4, 3)
    assert row["worst |ours − paper| / tolerance"] == np.inf
