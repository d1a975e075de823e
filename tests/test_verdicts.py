"""The reproduction verdicts on stand-in loops whose numbers are known: each check compares
the right printed row with the right tolerance, and says 'differs' when it should."""
from types import SimpleNamespace

import numpy as np
import pytest

from rik import paper
from rik.report import tables, verdicts
from rik.tolerances import TOLERANCES

P1 = ("pendulum", 1)
RUNS = [("table", "pinv"), ("table", "scheme1"), ("described", "scheme1"), ("table", "scheme2"),
        ("described", "scheme2")]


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
