"""What the book's figures plot and its tables hold, read off the matplotlib artists and the
frames made from stand-in loops and records (no full solve): which data on which axis, in
which units, under which heading."""
from types import SimpleNamespace

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

import rik
from rik.report import figures, tables

matplotlib.use("Agg")


def _stand_in_loop(q, method="scheme2", phase=None):
    q = np.asarray(q, dtype=float)
    s = np.linspace(0.0, 1.0, len(q))
    return SimpleNamespace(s=s, q=q, q_deg=np.rad2deg(q), method=method, n_points=len(q),
                           phase=phase if phase is not None else np.zeros(len(q), int),
                           closure_deg=float(np.rad2deg(np.abs(q[-1] - q[0]).max())))


@pytest.fixture(scope="module")
def pendulum():
    return rik.paper_setup("pendulum", 1)


def test_joint_trajectories_plot_degrees_against_s_and_mark_q_at_s_1():
    q = np.array([[0.1, 0.2, 0.3], [0.4, -0.5, 0.6], [0.7, 0.8, -0.9]])
    fig = figures.joint_trajectories([_stand_in_loop(q)])
    lines = fig.axes[0].lines
    for j in range(3):
        curve, end = lines[2 * j], lines[2 * j + 1]
        np.testing.assert_allclose(curve.get_xdata(), [0.0, 0.5, 1.0])
        np.testing.assert_allclose(curve.get_ydata(), np.rad2deg(q[:, j]))
        np.testing.assert_allclose(end.get_xdata(), [1.0])
        np.testing.assert_allclose(end.get_ydata(), [np.rad2deg(q[-1, j])])  # q(1), not q(0)
    plt.close(fig)


def test_newton_evolution_draws_the_compared_run_in_degrees_too(pendulum):
    run = np.array([[0.1, 0.2, 0.3], [0.2, 0.3, 0.4], [0.3, 0.4, 0.5]])
    other = np.array([[0.1, 0.2, 0.3], [0.5, 0.6, 0.7], [0.9, 1.0, 1.1]])
    fig = figures.newton_evolution(pendulum.robot, run, pendulum.path(0.0), compare=other)
    dashed = [ln for ln in fig.axes[1].lines if ln.get_linestyle() == "--" and len(ln.get_xdata())]
    solid = [ln for ln in fig.axes[1].lines if ln.get_linestyle() == "-" and len(ln.get_xdata())]
    assert len(dashed) == len(solid) == 3
    for j in range(3):
        np.testing.assert_allclose(solid[j].get_ydata(), np.rad2deg(run[:, j]))
        np.testing.assert_allclose(dashed[j].get_ydata(), np.rad2deg(other[:, j]))
    plt.close(fig)


def test_midpoint_error_figure_plots_d_against_the_node_count_with_a_slope_2_guide(pendulum):
    q = np.array([pendulum.q0 + 0.05 * k for k in (0, 2, 1, 2, 0)])
    loop = _stand_in_loop(q, phase=np.array([0, 2, 1, 2, 0]))
    counts, ds = tables.d_by_phase(loop, pendulum.robot, pendulum.path)
    fig = figures.midpoint_error_by_phase([loop], pendulum.robot, pendulum.path)
    ax = fig.axes[0]
    data, guide = ax.lines[0], ax.lines[1]
    np.testing.assert_allclose(data.get_xdata(), [3, 5])  # node counts on x
    np.testing.assert_allclose(data.get_xdata(), counts)
    np.testing.assert_allclose(data.get_ydata(), ds)
    (x0, x1), (y0, y1) = guide.get_xdata(), guide.get_ydata()
    assert np.log(y1 / y0) / np.log(x1 / x0) == pytest.approx(-2.0)
    assert ax.get_xscale() == ax.get_yscale() == "log"
    plt.close(fig)


def test_drift_figure_dodges_the_methods_symmetrically_about_their_cycle():
    records = [{"method": m, "cycle": k, "gap_deg": 0.0} for m in ("scheme1", "scheme2")
               for k in (1, 2, 3)]
    fig = figures.drift_figure(records)
    a, b = fig.axes[0].lines[:2]
    np.testing.assert_allclose(a.get_xdata(), [0.7, 1.7, 2.7])
    np.testing.assert_allclose(b.get_xdata(), [1.3, 2.3, 3.3])
    np.testing.assert_allclose(a.get_ydata(), [0.0, 0.0, 0.0])
    plt.close(fig)


def test_manifold_scan_places_the_starts_at_fractions_of_a_turn_without_the_repeat_of_0():
    lengths = np.array([10.0, 8.0, 9.0, 12.0])
    fig = figures.manifold_scan([lengths], ["Path 1"], [1])
    line, star = fig.axes[0].lines[:2]
    np.testing.assert_allclose(line.get_xdata(), [0.0, 0.25, 0.5, 0.75])  # 1 is 0 again
    np.testing.assert_allclose(line.get_ydata(), lengths)
    np.testing.assert_allclose(star.get_xdata(), 0.25)
    np.testing.assert_allclose(star.get_ydata(), 8.0)
    plt.close(fig)


def test_a_placement_map_draws_its_lowest_row_at_the_bottom():
    df = pd.DataFrame([{"x": x, "y": y, "length_deg": 10 * y + x, "status": "ok"}
                       for y in (0.0, 1.0, 2.0) for x in (0.0, 1.0)])
    fig = figures.placement_map(df)
    im = fig.axes[0].images[0]
    bottom, top = im.get_extent()[2:]
    assert bottom < top
    # row 0 of the array is y = 0; with origin 'lower' it is drawn at the bottom of the extent
    np.testing.assert_allclose(np.asarray(im.get_array())[0], [0.0, 1.0])
    assert im.origin == "lower"
    plt.close(fig)


def test_the_reproduction_figure_s_ratio_of_an_exact_check_is_zero():
    checks = pd.DataFrame({"tolerance": [0.0, 0.1, 0.2], "difference": [0.5, -0.05, 0.3]})
    np.testing.assert_allclose(figures._ratios(checks), [0.0, 0.5, 1.5])


def test_start_and_end_draws_q_1_as_the_thin_black_arm(pendulum):
    q = np.array([pendulum.q0, pendulum.q0 + 0.3, pendulum.q0 + 0.7])
    fig = figures.start_and_end(pendulum.robot, [_stand_in_loop(q)])
    thin = [ln for ln in fig.axes[0].lines if ln.get_color() == "k" and ln.get_linewidth() == 1.2
            and len(ln.get_xdata()) == 4]
    assert len(thin) == 1
    pts = pendulum.robot.link_points(q[-1])[:, :2]
    np.testing.assert_allclose(thin[0].get_xydata(), pts)
    plt.close(fig)


def test_node_phases_put_each_phase_s_marker_at_its_own_nodes(pendulum):
    s = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
    loop = SimpleNamespace(s=s, phase=np.array([0, 2, 1, 2, 0]), n_points=5, method="scheme1")
    fig = figures.node_phases([loop], pendulum.path)
    by_label = {c.get_label(): c.get_offsets() for c in fig.axes[0].collections}
    np.testing.assert_allclose(by_label["1"], pendulum.path(np.array([0.5]))[:, :2])
    np.testing.assert_allclose(by_label["2"], pendulum.path(np.array([0.25, 0.75]))[:, :2])
    np.testing.assert_allclose(by_label["0: x(0) = k(q(0))"], pendulum.path(np.array([0.0]))[:, :2])
    plt.close(fig)


def test_stroboscopic_draws_a_posture_every_1_over_frames_of_s_both_ends_included(pendulum):
    q = np.array([pendulum.q0 + 0.05 * k for k in range(9)])  # s = k/8
    fig = figures.stroboscopic(pendulum.robot, [_stand_in_loop(q)], frames=4)
    postures = [ln for ln in fig.axes[0].lines if ln.get_linewidth() == 1.2]
    drawn = [ln.get_xydata() for ln in postures]
    assert len(drawn) == 5
    for got, k in zip(drawn, (0, 2, 4, 6, 8)):
        np.testing.assert_allclose(got, pendulum.robot.link_points(q[k])[:, :2])
    plt.close(fig)


def test_pendulum_structure_s_joint_arcs_end_on_their_link(pendulum):
    q = np.array([0.4, 0.9, -0.7])
    fig = figures.pendulum_structure(pendulum.robot, q)
    pts = pendulum.robot.link_points(q)[:, :2]
    arcs = [ln for ln in fig.axes[0].lines if len(ln.get_xdata()) == 30]
    assert len(arcs) == 3
    for j, arc in enumerate(arcs):
        end = arc.get_xydata()[-1] - pts[j]
        link = pts[j + 1] - pts[j]
        assert end[0] * link[1] - end[1] * link[0] == pytest.approx(0.0, abs=1e-9)
        assert end @ link > 0
    plt.close(fig)


# --- the tables ----------------------------------------------------------------------

def _timed(length, points, seconds):
    return SimpleNamespace(length_deg=length, n_points=points, seconds=seconds)


def _stand_in_tables(scale=1.0):
    loops = {("table", "pinv"): _timed(100.0, 201, 0.5 * scale),
             ("table", "scheme1"): _timed(110.0, 201, 2.0 * scale),
             ("described", "scheme1"): _timed(111.0, 201, 4.0 * scale),
             ("table", "scheme2"): _timed(120.0, 257, 1.0 * scale),
             ("described", "scheme2"): _timed(121.0, 257, 3.0 * scale)}
    return loops


def test_table_comparison_divides_each_time_by_the_tracker_s_and_the_length_by_the_paper_s():
    key = ("pendulum", 1)
    printed = rik.paper.TABLES[key]
    df = tables.table_comparison(key, _stand_in_tables())
    assert df.loc["scheme1_described", "ratio_ours"] == pytest.approx(4.0 / 0.5)
    assert df.loc["pinv", "ratio_ours"] == pytest.approx(1.0)
    assert df.loc["scheme2_table", "length_diff_pct"] == pytest.approx(
        100 * (120.0 / printed["scheme2"].length_deg - 1))
    assert df.loc["scheme2_table", "ratio_paper"] == pytest.approx(
        printed["scheme2"].seconds / printed["pinv"].seconds)


def test_the_side_by_side_table_puts_each_number_under_its_own_heading():
    df = tables.table_comparison(("pendulum", 1), _stand_in_tables())
    shown = tables.styled_table(df).data
    pairs = {"length [°]": ("length_paper", "length_ours"), "points": ("points_paper", "points_ours"),
             "time [s]": ("time_paper", "time_ours"), "time / pinv": ("ratio_paper", "ratio_ours")}
    for head, (paper_col, ours_col) in pairs.items():
        np.testing.assert_allclose(shown[(head, "paper")].to_numpy(float), df[paper_col].to_numpy(float))
        np.testing.assert_allclose(shown[(head, "ours")].to_numpy(float), df[ours_col].to_numpy(float))
    np.testing.assert_allclose(shown[("length [°]", "diff. [%]")].to_numpy(float), df["length_diff_pct"])


def test_table_summary_takes_the_least_scheme_1_ratio_over_the_tables():
    tabs = {k: tables.table_comparison(k, _stand_in_tables(scale))
            for k, scale in ((("pendulum", 1), 1.0), (("pendulum", 2), 1.0))}
    tabs[("pendulum", 2)].loc["scheme1_table", "ratio_ours"] = 7.0
    out = tables.table_summary(tabs)
    assert out["s1_table_ratio_min"] == pytest.approx(4.0)  # 2.0 / 0.5 beats 7
    assert out["s2_table_ratio_max"] == pytest.approx(2.0)
    assert out["described_ratio_max"] == pytest.approx(8.0)


def test_table_summary_says_whether_the_paper_s_ordering_in_time_holds():
    tabs = {k: tables.table_comparison(k, _stand_in_tables()) for k in (("pendulum", 1),
                                                                        ("pendulum", 2))}
    assert tables.table_summary(tabs)["table_ordering_words"] == "holds"  # Scheme 1 2x Scheme 2
    t = tabs[("pendulum", 2)]
    t.loc["scheme1_table", "time_ours"] = 1.5 * t.loc["scheme2_table", "time_ours"]
    assert tables.table_summary(tabs)["table_ordering_words"] == "does not hold in this run"


def test_motion_split_projects_each_segment_at_its_midpoint(pendulum):
    robot = pendulum.robot
    q = np.array([[0.2, 0.9, 0.5], [0.9, 0.1, 1.3]])
    loop = SimpleNamespace(q=q)
    out = tables.motion_split(robot, loop)
    J = robot.jacobian(0.5 * (q[0] + q[1]))
    dq = q[1] - q[0]
    task = np.linalg.pinv(J) @ J @ dq
    assert out["total"] == pytest.approx(np.rad2deg(np.linalg.norm(dq)))
    assert out["task"] == pytest.approx(np.rad2deg(np.linalg.norm(task)), rel=1e-6)
    assert out["null"] == pytest.approx(np.rad2deg(np.linalg.norm(dq - task)), rel=1e-6)


def test_preset_comparison_gives_described_over_table():
    def loop(length):
        return SimpleNamespace(length_deg=length, iterations=10, max_mid_error=1e-3)

    loops = {("table", "scheme1"): loop(200.0), ("described", "scheme1"): loop(210.0),
             ("table", "scheme2"): loop(100.0), ("described", "scheme2"): loop(99.0)}
    df = tables.preset_comparison({("pendulum", 1): loops})
    np.testing.assert_allclose(df[("length [°]", "diff. [%]")].to_numpy(), [5.0, -1.0])


def test_d_by_phase_keeps_the_nodes_of_phases_0_to_p(pendulum):
    q = np.array([pendulum.q0 + 0.05 * k for k in (0, 3, 2, 3, 1, 3, 0)])
    loop = _stand_in_loop(q, phase=np.array([0, 3, 2, 3, 1, 3, 0]))
    counts, _ = tables.d_by_phase(loop, pendulum.robot, pendulum.path)
    assert counts.tolist() == [3, 4, 7]


def test_the_midpoint_error_slope_includes_a_phase_of_exactly_min_points(monkeypatch):
    monkeypatch.setattr(tables, "d_by_phase", lambda loop, robot, path: (
        np.array([4, 8, 16, 32]), np.array([9.0, 1.0, 0.25, 1 / 64])))
    # log2 points (3, 0), (4, -2), (5, -6): slope -3 (without 8 it would be -4)
    assert tables.midpoint_error_slope(None, None, None, min_points=8) == pytest.approx(-3.0)


def test_timing_ratios_divide_by_the_tracker_s_time():
    seconds = {("pendulum", 1): {(v, m): s.seconds for (v, m), s in _stand_in_tables().items()}}
    df = tables.timing_ratios({("pendulum", 1): None}, seconds)
    assert df["ours, table"].tolist() == pytest.approx([4.0, 2.0])
    assert df["ours, described"].tolist() == pytest.approx([8.0, 6.0])


# --- the printed values and the beyond chapter's tables ---------------------------------

def test_the_printed_path_1_start_and_the_puma_s_radius_are_those_of_the_set_ups():
    from rik.report.printed import printed_values

    values = printed_values()
    x0 = rik.paper_setup("pendulum", 1).path(0.0)
    assert values["paper_path1_x0_xy"] == f"({x0[0]:g}, {x0[1]:g})"
    # eq. (20): y = yc + R sin 2πs, so the PUMA's y runs R either side of its centre
    top, bottom = rik.paper_setup("puma", 1).path(np.array([0.25, 0.75]))[:, 1]
    assert float(values["puma_radius_m"]) == pytest.approx((top - bottom) / 2, rel=1e-9)


def test_in_series_puts_commas_before_the_last_and_of_three():
    from rik.report.printed import in_series

    assert in_series(["a", "b", "c"]) == "a, b and c"
    assert in_series(["a", "b"]) == "a and b"


def test_the_schemes_are_compared_with_the_optimum_on_their_printed_node_counts():
    from rik.report.beyond import COMPARISON_GRIDS

    printed = rik.paper.TABLES[("pendulum", 1)]
    assert COMPARISON_GRIDS["scheme2"] + 1 == printed["scheme2"].n_points  # 256 intervals
    assert COMPARISON_GRIDS["scheme1"] + 1 == printed["scheme1"].n_points


def test_rmp_gains_reads_the_first_and_the_last_cycle(monkeypatch):
    from rik.report import beyond

    def fake(robot, path, q0, method, cycles, gain, tol):
        return [{"gap_deg": 10.0 * gain + k, "length_deg": 100.0 + k} for k in range(cycles)]

    monkeypatch.setattr(beyond, "repeat_path", fake)
    df = beyond.rmp_gains(("pendulum", 1), [1.0, 2.0], cycles=4)
    assert df["gap after 1 cycle [°]"].tolist() == [10.0, 20.0]
    assert df["gap after 4 cycles [°]"].tolist() == [13.0, 23.0]
    assert df["length of the last cycle [°]"].tolist() == [103.0, 103.0]


def test_the_scaling_figure_draws_each_set_up_s_own_methods():
    # two set-ups of one robot with different methods: each panel draws the methods it has
    records = [{"robot": "pendulum", "path": p, "method": m, "n_points": n, "seconds": 1e-4 * n}
               for p, methods in (("path1", ("scheme2", "optimal")), ("path2", ("scheme2",)))
               for m in methods for n in (65, 129)]
    exponents = {(r["robot"], r["path"], r["method"]): 1.0 for r in records}
    fig = figures.scaling_figure(records, exponents)
    assert [len(ax.lines) for ax in fig.axes] == [2, 1]
    plt.close(fig)
