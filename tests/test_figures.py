"""The book's figures and tables as a notebook shows them: read offline, and alike in two
builds."""
import json
import re

import matplotlib
import numpy as np
import pandas as pd
import pytest

import rik
from rik.report import figures, tables

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def animation():
    st = rik.paper_setup("pendulum", 1)
    loop = rik.solve(st.robot, st.path, st.q0, "pinv")
    return lambda: figures.animation_html(st.robot, [loop], st.path, frames=3)


def test_animation_buttons_draw_their_own_icons(animation):
    html = animation()
    buttons = re.findall(r"<button[^>]*>(.*?)</button>", html, re.S)
    assert len(buttons) == 9  # matplotlib's player: speed, frames, directions
    assert all("<svg" in b and "<i " not in b for b in buttons)
    assert "font-awesome" not in html and "https://" not in html


def test_two_alike_animations_have_distinct_ids(animation):
    ids = [set(re.findall(r"_anim_img([0-9a-f]{32})", animation())) for _ in range(2)]
    assert all(len(i) == 1 for i in ids) and ids[0] != ids[1]


def test_a_table_s_text_form_is_its_numbers_not_an_address():
    from IPython.core.formatters import DisplayFormatter

    df = pd.DataFrame({"length": [12.5, 7.25]}, index=["pinv", "scheme2"])
    shown, _ = DisplayFormatter().format(tables.stable_ids(df.style.format("{:.1f}")))
    assert shown["text/plain"] == df.to_string() and "0x" not in shown["text/plain"]
    assert 'id="T_' in shown["text/html"] and "12.5" in shown["text/html"]
    again = tables.stable_ids(tables.stable_ids(df.style))  # a table, not a table of a table
    assert type(again).__mro__[1] is type(df.style)


def test_a_placement_map_puts_each_row_at_its_own_y():
    # columns 0.5 apart, rows 0.2 apart: each cell is centred on its own (x, y)
    df = pd.DataFrame([{"x": x, "y": y, "length_deg": x + y, "status": "ok"}
                       for y in (0.6, 0.8, 1.0) for x in (0.0, 0.5, 1.0)])
    fig = figures.placement_map(df)
    assert fig.axes[0].images[0].get_extent() == pytest.approx([-0.25, 1.25, 0.5, 1.1])
    matplotlib.pyplot.close(fig)


def test_drawing_an_arm_without_link_points_says_so():
    class Bare:  # the robot interface: no link_points
        name, n_joints, task_dim = "bare", 3, 2

    fig, ax = matplotlib.pyplot.subplots()
    with pytest.raises(TypeError, match="'bare' has no link_points"):
        figures.draw_planar_arm(ax, Bare(), np.zeros(3))
    matplotlib.pyplot.close(fig)


def _legend_texts(fig):
    return [t.get_text() for leg in [*fig.legends, *(a.get_legend() for a in fig.axes)]
            if leg is not None for t in leg.get_texts()]


def test_node_phases_name_each_phase_once_in_a_legend():
    from types import SimpleNamespace

    st = rik.paper_setup("pendulum", 2)
    s = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    loop = SimpleNamespace(s=s, phase=np.array([0, 2, 1, 2, 0]), n_points=5, method="scheme1")
    fig = figures.node_phases([loop], st.path)
    assert _legend_texts(fig) == ["0: x(0) = k(q(0))", "1", "2"]  # x(1) = x(0) not again
    assert not fig.axes[0].texts  # no numbers beside the nodes, to run into each other
    matplotlib.pyplot.close(fig)


def test_drift_figure_shows_a_small_gap_apart_from_zero_and_names_the_gain():
    records = [{"method": m, "cycle": k, "gap_deg": g} for m, g in
               (("pinv", 150.0), ("rmp", 1.2), ("scheme2", 0.0)) for k in (1, 2)]
    fig = figures.drift_figure(records, gain=10.0)
    ax = fig.axes[0]
    assert ax.get_yscale() == "symlog"
    low, high = ax.transData.transform([[1, 0.0], [1, 1.2]])[:, 1]
    assert high - low > 0.2 * ax.bbox.height  # 1.2° is not drawn on top of 0
    assert "repetitive-motion tracker (κ = 10)" in _legend_texts(fig)
    matplotlib.pyplot.close(fig)


def test_newton_evolution_draws_the_trace_as_dots_and_names_plain_newton():
    st = rik.paper_setup("pendulum", 1)
    run = rik.newton(st.robot, st.q0, st.path(0.5), record=True)
    iterates = np.array(run.path)[:, 0]
    fig = figures.newton_evolution(st.robot, iterates, st.path(0.5), st.path, compare=iterates)
    trace = [ln for ln in fig.axes[0].lines if ln.get_label().startswith("$k(q_j)$")][0]
    assert trace.get_linestyle() == "None" and trace.get_marker() == "o"
    assert fig.axes[0].lines.index(trace) < 2  # drawn before, so under, the arm
    assert "plain Newton ($\\xi_2 = 0$)" in _legend_texts(fig)
    matplotlib.pyplot.close(fig)


def test_chapter_9_numbers_come_from_the_rows_of_its_table():
    from rik.report import arm

    def rec(setup, method, cost, gaps, error, length):
        return [{"setup": setup, "method": method, "posture_cost": cost, "gap_deg": g,
                 "max_error": error, "length_deg": length, "seconds": 0.1} for g in gaps]

    records = (rec("panda", "pink", 0.0, [2.0, 9.0], 1e-4, 120.0)
               + rec("panda", "pink", 1e-3, [0.01, 0.02], 2e-4, 110.0)
               + rec("panda", "pink", 1e-2, [0.03, 0.05], 8e-4, 105.0)
               + rec("panda", "optimal", None, [0.0, 0.0], 1e-4, 100.0)
               + rec("panda", "scheme2", None, [0.0, 0.0], 1e-4, 104.0)
               + rec("puma 1", "pink", 0.0, [1.5, 4.0], 1e-4, 60.0)
               + rec("puma 1", "pink", 1e-3, [0.004, 0.006], 3e-4, 60.0)
               + rec("puma 1", "optimal", None, [0.0, 0.0], 1e-4, 50.0))
    g = arm.side_by_side_numbers(arm.side_by_side_table(records), 1e-3, 1e-2)
    assert (g["pink_free_first_min"], g["pink_free_last_max"]) == (1.5, 9.0)
    assert (g["pink_held_gap_min"], g["pink_held_gap_max"]) == (0.006, 0.02)
    assert g["pink_held_err_max"] == 3e-4
    # 110/100 on the Panda, 60/50 on the PUMA
    assert (g["pink_held_over_min"], g["pink_held_over_max"]) == pytest.approx((10.0, 20.0))
    assert (g["pink_low_err"], g["pink_high_err"], g["pink_high_gap"]) == (2e-4, 8e-4, 0.05)
    assert g["rik_closed_gap_max"] == 0.0


def test_the_side_by_side_table_takes_the_first_cycle_s_gap_and_the_largest_error():
    from rik.report import arm

    gaps, errors = [3.0, 1.0, 2.0], [5e-4, 9e-4, 2e-4]  # neither sorted
    records = [{"setup": "panda", "method": "pinv", "cycle": k + 1, "gap_deg": g,
                "max_error": e, "length_deg": 100.0 + k, "seconds": 0.2}
               for k, (g, e) in enumerate(zip(gaps, errors))]
    (row,) = arm.side_by_side_table(records).to_dict("records")
    assert row["gap after cycle 1 [°]"] == 3.0 and row["gap after the last [°]"] == 2.0
    assert row["largest task error"] == 9e-4
    assert row["length per cycle [°]"] == pytest.approx(101.0)
    assert row["cycles"] == 3


def test_side_by_side_parallel_gives_the_records_in_plan_order(monkeypatch):
    from rik.beyond import sweep
    from rik.report import arm

    def fake_sweep(run, cells, outputs, **kw):  # each cell's records name its run
        return pd.DataFrame({"status": "ok", "records": [
            json.dumps([{"setup": c.name, "method": c.method, "cost": c.cost}]) for c in cells]})

    monkeypatch.setattr(sweep, "run_sweep", fake_sweep)
    plan = [("pendulum 1", None, [("pinv", None), ("pink", 0.0), ("pink", 0.1)]),
            ("panda", None, [("optimal", None), ("pink", 1e-3)])]
    got = [(r["setup"], r["method"], r["cost"]) for r in arm.side_by_side_parallel(plan)]
    assert got == [(name, m, c) for name, _, runs in plan for m, c in runs]
