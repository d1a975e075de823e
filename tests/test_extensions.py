"""The extensions of Sections 3 and 4: obstacles, the choice of q(0), the placement of the path."""
from types import SimpleNamespace

import numpy as np
import pytest

import rik
from rik import paper
from rik.core.setups import robot_start
from rik.beyond.obstacles import Disc, ObstacleTerm, clearance, loop_clearance
from rik.beyond.placement import Placement, loop_at, summary, sweep
from rik.beyond.start import (loop_length_from, manifold_lengths, manifold_minimum,
                              null_space_basis, optimise_start, self_motion_curve, start_scan,
                              starts_along)
from rik.beyond.sweep import SweepError, path_digest


def test_clearance_of_a_link_through_a_disc():
    arm = rik.PlanarPendulum()
    q = np.zeros(3)  # stretched along x
    assert np.isclose(clearance(arm, q, Disc((1.5, 0.0), 0.2)), -0.2)
    assert np.isclose(clearance(arm, q, Disc((1.5, 1.0), 0.2)), 0.8)


def test_obstacle_penalty_gives_a_closed_loop_that_avoids_the_disc():
    st = rik.paper_setup("pendulum", 1)
    disc = Disc((0.45, -0.5), 0.12)
    free = rik.solve(st.robot, st.path, st.q0, "scheme2")
    avoid = rik.solve(st.robot, st.path, st.q0, "scheme2", terms=(ObstacleTerm(st.robot, [disc]),))
    assert loop_clearance(st.robot, free, disc) < 0  # the disc is in the way
    assert loop_clearance(st.robot, avoid, disc) > 0 and avoid.closed
    assert avoid.max_node_error < rik.paper.NEWTON_TOL and avoid.length_deg > free.length_deg


def test_obstacle_term_refuses_a_spatial_arm():
    # a disc is in the plane of a planar arm; the PUMA's links would be kept off a vertical
    # cylinder through it, silently
    with pytest.raises(ValueError, match="needs a planar arm.*3-D task"):
        ObstacleTerm(rik.Puma(), [Disc(center=(0.3, 0.1), radius=0.05)])
    ObstacleTerm(rik.PlanarPendulum(), [Disc(center=(0.3, 0.1), radius=0.05)])  # planar: fine


def test_self_motion_curve_stays_over_x0_and_closes():
    st = rik.paper_setup("pendulum", 1)
    curve = self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=10.0)
    # every traced point is projected onto x(0), the first too (the paper's q(0) is rounded)
    assert np.abs(st.robot.fk(curve) - st.path(0.0)).max() < 1e-8
    assert np.linalg.norm(curve[0] - st.q0) < 1e-3
    assert len(curve) > 10
    # closes: the last point is within one step of the first (angles wrapped), and the curve
    # goes round (its points are not all near the start)
    wrap = np.angle(np.exp(1j * (curve - curve[0])))
    gaps = np.linalg.norm(wrap, axis=1)
    assert gaps[-1] < np.deg2rad(10.0) * 1.5 and gaps.max() > np.deg2rad(90.0)
    with pytest.raises(RuntimeError, match="did not close"):
        self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=10.0, max_points=5)
    assert null_space_basis(st.robot, st.q0).shape == (3, 1)


def test_optimised_start_gains_on_path_2_and_stays_on_x0():
    st = rik.paper_setup("pendulum", 2)
    q0, best, first = optimise_start(st.robot, st.path, st.q0, levels=5, max_evals=20)
    # the book shows a shorter loop from a start near the paper's: a strict gain here
    assert best < first - 0.1 and np.linalg.norm(st.robot.fk(q0) - st.path(0.0)) < 1e-6
    assert np.isclose(rik.solve(st.robot, st.path, q0, "optimal", levels=5).length_deg, best)


def test_placement_sweep_marks_unreachable_placements():
    arm = rik.PlanarPendulum()
    df = sweep(arm, 1, [1.0, 2.5], [1.0], levels=4, scheduler="inline")
    assert list(df["status"]) == ["ok", "out of reach"]
    assert np.isfinite(df["length_deg"][0]) and np.isnan(df["length_deg"][1])
    info = summary(df, 0.9)
    assert info["n_ok"] == 1 and info["n_out"] == 1
    one = loop_at(Placement(arm, 1, (1.0, 1.0, 0.0), 0.9, 4))
    assert one["length_deg"] == df["length_deg"][0]  # the same cell, in or out of the runner
    assert one["max_mid_error"] == df["max_mid_error"][0] and np.isnan(df["max_mid_error"][1])


def test_a_placement_row_shows_how_far_a_coarse_loop_strays_from_its_path():
    # d of eq. (12) is each row's max_mid_error: the loop solve() gives there; 3 nodes stray
    # far from the circle between them (its radius is 0.9), 17 much less
    arm = rik.PlanarPendulum()
    df = sweep(arm, 1, [1.0], [1.0], levels=1, scheduler="inline")
    fine = sweep(arm, 1, [1.0], [1.0], levels=4, scheduler="inline")
    path = rik.make_path(1, center=(1.0, 1.0, 0.0), radius=paper.PATH_RADIUS, dim=2)
    loop = rik.solve(arm, path, robot_start(arm, path), "optimal", levels=1)
    assert df["max_mid_error"][0] == loop.max_mid_error > 0.5
    assert fine["max_mid_error"][0] < df["max_mid_error"][0] / 10


def test_start_scan_gives_the_loop_from_each_start():
    st = rik.paper_setup("pendulum", 1)
    curve = self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=15.0)
    starts = starts_along(curve, 3)
    assert np.array_equal(starts[0], curve[0]) and len(starts) == 3
    assert np.array_equal(starts[1], curve[len(curve) // 3])
    df = start_scan(st.robot, st.path, starts, levels=4, scheduler="inline")
    assert list(df["start"]) == [0, 1, 2] and set(df["status"]) == {"ok"}
    assert np.allclose(df[["q1_deg", "q2_deg", "q3_deg"]], np.rad2deg(starts))
    assert df["length_deg"][1] == loop_length_from(st.robot, st.path, starts[1], levels=4)
    loop = rik.solve(st.robot, st.path, starts[1], "optimal", levels=4)
    assert df["max_mid_error"][1] == loop.max_mid_error > 0
    lengths = manifold_lengths(st.robot, st.path, starts, levels=4, scheduler="inline")
    assert np.array_equal(lengths, df["length_deg"].to_numpy())


def test_start_scan_takes_a_path_that_is_a_plain_function():
    st = rik.paper_setup("pendulum", 1)

    def circle(s):  # a path is any callable x(s): it need not have a name
        return st.path(s)

    starts = starts_along(self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=15.0), 2)
    df = start_scan(st.robot, circle, starts, levels=3, scheduler="inline")
    assert list(df["path"]) == ["path", "path"] and set(df["status"]) == {"ok"}


def test_a_result_file_is_not_reused_for_another_robot_or_path_of_the_same_name(tmp_path):
    # two pendulums share the name 'pendulum', two Lissajous paths the name 'path2': a sweep
    # on the other one computes its own cells instead of taking the first one's rows
    out = tmp_path / "map.csv"
    first = sweep(rik.PlanarPendulum(), 1, [1.0], [1.0], radius=0.3, levels=4, out=out,
                  scheduler="inline")
    short = rik.PlanarPendulum(a=(0.6, 0.6, 0.6))
    other = sweep(short, 1, [1.0], [1.0], radius=0.3, levels=4, out=out, scheduler="inline")
    assert other.attrs == {"computed": 1, "reused": 0}
    assert other["length_deg"][0] == loop_at(Placement(short, 1, (1.0, 1.0, 0.0), 0.3, 4))[
        "length_deg"] != first["length_deg"][0]
    again = sweep(short, 1, [1.0], [1.0], radius=0.3, levels=4, out=out, scheduler="inline")
    assert again.attrs == {"computed": 0, "reused": 1}  # the same robot: its row, reused

    st = rik.paper_setup("pendulum", 2)
    starts = starts_along(self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=15.0), 1)
    scans = tmp_path / "starts.csv"
    start_scan(st.robot, st.path, starts, levels=3, out=scans, scheduler="inline")
    moved = type(st.path)(**{**vars(st.path), "center": (1.0, 1.01, 0.0)})
    assert moved.name == st.path.name
    df = start_scan(st.robot, moved, starts, levels=3, out=scans, scheduler="inline")
    assert df.attrs["computed"] == 1 and df["path_digest"][0] != path_digest(st.path)


def test_a_result_file_from_before_the_digests_is_refused_saying_so(tmp_path):
    # a placement map as rik wrote it without the robot_digest column: its rows do not say
    # which pendulum they are for, and the error says why the file is not this sweep's
    out = tmp_path / "map.csv"
    out.write_text("robot,path,x,y,z,radius,levels,length_deg,status,reason\n"
                   "pendulum,1,1.0,1.0,0.0,0.3,4,250.0,ok,\n")
    with pytest.raises(SweepError, match=r"has this sweep's columns but its robot_digest, "
                                         r"rik_version and max_mid_error \(a file that rik "
                                         "wrote before it added them"):
        sweep(rik.PlanarPendulum(), 1, [1.0], [1.0], radius=0.3, levels=4, out=out,
              scheduler="inline")


def test_the_obstacle_penalty_and_its_gradient_by_hand():
    # the stretched pendulum (q = 0) passes 0.03 from a disc at (1.5, 0.05) of radius 0.02:
    # with margin μ = 0.1 the value is w(μ − d)² = 100·0.07², and the gradient −2w(μ − d)·∂d/∂q
    # with ∂d/∂q = −(1.5, 0.5, 0): turning joint 1 (or 2) lifts the arm's point nearest the
    # disc, 1.5 from joint 1 (0.5 from joint 2), towards it
    from rik.beyond.obstacles import Disc, ObstacleTerm

    term = ObstacleTerm(rik.PlanarPendulum(), [Disc((1.5, 0.05), 0.02)], weight=100.0,
                        margin=0.1)
    assert float(term.value(np.zeros(3))) == pytest.approx(0.49, abs=1e-12)
    assert term.gradient(np.zeros(3)) == pytest.approx([21.0, 7.0, 0.0], abs=1e-5)


def test_the_placement_summary_by_hand():
    import pandas as pd

    from rik.beyond.placement import summary

    df = pd.DataFrame({"x": [0.0, 2.0, 0.0, 3.0], "y": [0.0, 0.0, 2.0, 3.0],
                       "status": ["ok", "ok", "ok", "out of reach"],
                       "length_deg": [300.0, 200.0, 250.0, np.nan]})
    assert summary(df, 0.9) == {"n": 4, "n_ok": 3, "n_out": 1, "n_failed": 0,
                                "enclosing_mean": 300.0, "other_mean": 225.0,
                                "best_length": 200.0, "best_x": 2.0, "best_y": 0.0,
                                "worst_length": 300.0}


def test_placement_cells_run_x_fastest():
    from rik.beyond.placement import cells

    got = [c.center for c in cells(rik.PlanarPendulum(), 1, [0.0, 1.0], [2.0, 3.0], levels=3)]
    assert got == [(0.0, 2.0, 0.0), (1.0, 2.0, 0.0), (0.0, 3.0, 0.0), (1.0, 3.0, 0.0)]


def test_the_minimum_on_the_self_motion_manifold_is_found_on_its_own_side():
    # f = q1 and f = −q1 decrease in opposite directions along the manifold: their minima
    # within ±3° of arc lie at its two ends
    from rik.beyond.start import manifold_minimum

    st = rik.paper_setup("pendulum", 1)
    *_, up = manifold_minimum(st.robot, st.path(0.0), st.q0, lambda q: q[0])
    *_, down = manifold_minimum(st.robot, st.path(0.0), st.q0, lambda q: -q[0])
    assert abs(up) == pytest.approx(3.0, abs=1e-9) and up == pytest.approx(-down, abs=1e-9)


def test_the_start_search_s_first_simplex_spans_spread_deg_in_radians(monkeypatch):
    import rik.beyond.start as start

    seen, minimize = {}, start.minimize

    def spy(fun, x0, **kw):
        seen["simplex"] = kw["options"]["initial_simplex"]
        return minimize(fun, x0, **{**kw, "options": {**kw["options"], "maxfev": 1}})

    monkeypatch.setattr(start, "minimize", spy)
    st = rik.paper_setup("pendulum", 2)
    start.optimise_start(st.robot, st.path, st.q0, levels=3, spread_deg=5.0, max_evals=1)
    assert np.asarray(seen["simplex"]).ravel() == pytest.approx([0.0, np.deg2rad(5.0)], abs=1e-15)


def test_a_joint_limited_on_one_side_only_is_penalised_at_that_limit():
    from rik.beyond.limits import JointLimitTerm

    arm = SimpleNamespace(lower=np.array([-1.0, -np.inf]), upper=np.array([np.inf, 1.0]),
                          joint_kinds=("revolute", "revolute"))
    term = JointLimitTerm(arm, margin=0.5, weight=2.0)
    assert float(term.value(np.array([-1.0, 0.0]))) == pytest.approx(2.0)
    assert float(term.value(np.array([0.0, 1.0]))) == pytest.approx(2.0)
    np.testing.assert_allclose(term.gradient(np.array([-1.0, 0.75])), [-8.0, 4.0])


def test_a_term_quality_s_gradient_is_the_difference_of_its_value():
    from rik.beyond.limits import JointLimitTerm, TermQuality

    arm = SimpleNamespace(lower=np.array([-1.0, -1.0, -1.0]), upper=np.array([1.0, 1.0, 1.0]),
                          joint_kinds=("revolute",) * 3)
    base = SimpleNamespace(value=lambda q, rows, state: (q ** 2).sum(-1) + q[..., 0] ** 3,
                           gradient=lambda q, rows, state: 2 * q + np.array([3 * q[0] ** 2, 0, 0]))
    f = TermQuality([JointLimitTerm(arm, margin=0.5)], base)
    q = np.array([0.7, -0.8, 0.1])
    h = 1e-6
    fd = [(f.value(q + h * e, None, None) - f.value(q - h * e, None, None)) / (2 * h)
          for e in np.eye(3)]
    np.testing.assert_allclose(f.gradient(q, None, None), fd, atol=1e-6)


def test_loop_clearance_samples_between_the_nodes():
    from rik.beyond.obstacles import Disc, clearance, loop_clearance
    from rik.beyond.optimal import interpolate

    arm = rik.PlanarPendulum()
    q = np.array([[0.0, 0.0, 0.0], [np.pi, 0.0, 0.0]])  # swings over (0, 3): nodes miss the disc
    s = np.array([0.0, 1.0])
    loop = SimpleNamespace(n_points=2, q=q, at=lambda t: interpolate(s, q, np.asarray(t)))
    disc = Disc((0.0, 2.0), 0.3)
    dense = min(float(clearance(arm, interpolate(s, q, np.array([t])), disc)[0])
                for t in np.linspace(0, 1, 21))
    assert loop_clearance(arm, loop, disc, samples=20) == pytest.approx(dense)
    assert dense < 0 < float(clearance(arm, q, disc).min())


def test_a_placement_file_from_before_the_d_column_is_refused_naming_it(tmp_path):
    # a 0.2.0 map: its rows have the digest but not the loop's d of eq. (12)
    from rik.beyond.sweep import robot_digest

    arm = rik.PlanarPendulum()
    out = tmp_path / "map.csv"
    out.write_text("robot,robot_digest,path,x,y,z,radius,levels,length_deg,status,reason\n"
                   f"pendulum,{robot_digest(arm)},1,1.0,1.0,0.0,0.3,4,250.0,ok,\n")
    with pytest.raises(SweepError, match=r"has this sweep's columns but its rik_version and "
                                         r"max_mid_error \(a file that rik wrote before it "
                                         "added them, or another"):
        sweep(arm, 1, [1.0], [1.0], radius=0.3, levels=4, out=out, scheduler="inline")
    assert out.read_text().count("\n") == 2  # left as it was


def test_a_placement_file_of_another_rik_is_not_reused(tmp_path):
    # a 0.3.0 map has every column but rik_version: its PUMA row at the origin said 'ok'
    # (515°) where 0.4.0 finds the path out of reach, and a rerun kept it
    from rik.beyond.sweep import robot_digest

    arm = rik.PlanarPendulum()
    out = tmp_path / "map.csv"
    cols = "robot,robot_digest,path,x,y,z,radius,levels,length_deg,max_mid_error,status,reason"
    out.write_text(f"{cols}\npendulum,{robot_digest(arm)},1,1.0,1.0,0.0,0.3,4,250.0,0.1,ok,\n")
    with pytest.raises(SweepError, match=r"has this sweep's columns but its rik_version \(a "
                                         "file that rik wrote before it added it, or another"):
        sweep(arm, 1, [1.0], [1.0], radius=0.3, levels=4, out=out, scheduler="inline")
    # a row of another version, in a file with the column: computed again, not reused
    out.unlink()
    first = sweep(arm, 1, [1.0], [1.0], radius=0.3, levels=4, out=out, scheduler="inline")
    assert list(first["rik_version"]) == [rik.__version__]
    text = out.read_text().replace(f",{rik.__version__},", ",0.3.9,")
    out.write_text(text.replace(repr(first["length_deg"][0]), "250.0"))
    again = sweep(arm, 1, [1.0], [1.0], radius=0.3, levels=4, out=out, scheduler="inline")
    assert again.attrs == {"computed": 1, "reused": 0}
    assert again["length_deg"][0] == first["length_deg"][0]
    assert out.read_text().count("\n") == 3  # the other version's row is kept, not read


def test_self_motion_curve_from_a_start_off_x0_is_traced_on_x0_and_closes():
    # the trace used to start at q itself: 0.06 off x(0), the scan's first start failed, and
    # 0.2 rad off the closure test compared against a point off the curve and never held
    st = rik.paper_setup("pendulum", 1)
    x0 = st.path(0.0)
    on = self_motion_curve(st.robot, x0, st.q0, step_deg=10.0)
    for shift in (0.05, 0.2):
        curve = self_motion_curve(st.robot, x0, st.q0 + shift, step_deg=10.0)
        assert np.abs(st.robot.fk(curve) - x0).max() < 1e-8
        gap = np.linalg.norm(np.angle(np.exp(1j * (curve[-1] - curve[0]))))
        assert gap < 2 * np.deg2rad(10.0) and abs(len(curve) - len(on)) <= 1


def test_self_motion_curve_and_manifold_minimum_refuse_what_they_cannot_trace():
    st, puma = rik.paper_setup("pendulum", 1), rik.paper_setup("puma", 1)
    x0 = st.path(0.0)
    for bad in (0, -2.0, 200.0, float("nan"), True):
        with pytest.raises(ValueError, match="step_deg must be a number of degrees in"):
            self_motion_curve(st.robot, x0, st.q0, step_deg=bad)
        with pytest.raises(ValueError, match="step_deg must be a number of degrees in"):
            manifold_minimum(st.robot, x0, st.q0, lambda q: q[0], step_deg=bad)
    with pytest.raises(ValueError, match="max_points must be a whole number >= 4"):
        self_motion_curve(st.robot, x0, st.q0, max_points=3)
    with pytest.raises(ValueError, match=r"span_deg \(3\) must be at least one step \(10\)"):
        manifold_minimum(st.robot, x0, st.q0, lambda q: q[0], span_deg=3.0, step_deg=10.0)
    # n = m = 2 stretched out (singular) has a 1-D null space, but no self-motion curve

    class TwoLinks:
        name, n_joints, task_dim = "two-link arm", 2, 2

        def fk(self, q):
            c = np.cumsum(q, axis=-1)
            return np.stack([np.cos(c).sum(-1), np.sin(c).sum(-1)], axis=-1)

        def jacobian(self, q):
            c = np.cumsum(q, axis=-1)
            s, k = np.sin(c), np.cos(c)
            return np.stack([-np.cumsum(s[..., ::-1], -1)[..., ::-1],
                             np.cumsum(k[..., ::-1], -1)[..., ::-1]], axis=-2)

    assert null_space_basis(TwoLinks(), np.zeros(2)).shape == (2, 1)
    with pytest.raises(ValueError, match="n − m = 2 − 2 = 0"):
        self_motion_curve(TwoLinks(), np.array([2.0, 0.0]), np.zeros(2))
    # the PUMA has three degrees of redundancy: it used to follow one null vector silently
    with pytest.raises(ValueError, match="n − m = 6 − 3 = 3"):
        manifold_minimum(puma.robot, puma.path(0.0), puma.q0, lambda q: q[0])
    with pytest.raises(ValueError, match="n − m = 6 − 3 = 3"):
        self_motion_curve(puma.robot, puma.path(0.0), puma.q0)
    # stretched out straight, J has rank 1 and a 2-D null space: named as a singularity
    with pytest.raises(ValueError, match=r"J is singular at q = \[0.0, 0.0, 0.0\]° \(rank 1"):
        self_motion_curve(st.robot, np.array([3.0, 0.0]), np.zeros(3))


def test_starts_along_gives_no_start_twice():
    st = rik.paper_setup("pendulum", 1)
    curve = self_motion_curve(st.robot, st.path(0.0), st.q0, step_deg=30.0)
    assert len(np.unique(starts_along(curve, len(curve)), axis=0)) == len(curve)
    with pytest.raises(ValueError, match=f"the curve has {len(curve)} points"):
        starts_along(curve, len(curve) + 1)
    with pytest.raises(ValueError, match="whole number of starts"):
        starts_along(curve, 2.0)


def test_a_path_within_the_inner_reach_is_out_of_reach_not_a_failed_loop():
    # a link longer than the other two together keeps the tool 0.4 from the base: a circle
    # inside that hole was 'no loop found', one partly inside it too
    arm = rik.PlanarPendulum(a=(1.0, 0.3, 0.3))
    df = sweep(arm, 1, [0.0, 1.0], [0.0], radius=0.2, levels=3, scheduler="inline")
    assert list(df["status"]) == ["out of reach", "ok"]
    assert "too near the base for the pendulum" in df["reason"][0]
    assert "keeps at least 0.4 away" in df["reason"][0]


def test_a_puma_path_near_its_z_axis_is_out_of_reach():
    # Path 2 at the origin (R = 0.09) comes 0.018 m from the z axis, which the tool cannot
    # come nearer than d2 − d6 = 0.0185 m: it was an 'ok' row of 515° with d = 0.09 m
    puma = rik.Puma()
    row = loop_at(Placement(puma, 2, (0.0, 0.0, 0.0), 0.09, 3))
    assert row["status"] == "out of reach" and "too near the z axis for the puma" in row["reason"]
    assert "keeps at least 0.0185 away" in row["reason"]


def test_an_optimal_failure_at_the_edge_of_the_reach_is_no_placement_without_a_loop():
    # the book's map: the circle centred (0, -2.1) touches the reach 3, where the arm is
    # stretched straight; the optimal method's SQP stalls there, Scheme 2 closes a loop
    arm = rik.PlanarPendulum()
    job = Placement(arm, 1, (0.0, -2.1, 0.0), 0.9, 6)
    failed = loop_at(job)
    assert failed["status"] == "no loop found" and "OptimalError: SQP stopped" in failed["reason"]
    closed = loop_at(job, method="scheme2")
    assert closed["status"] == "ok" and np.isfinite(closed["length_deg"])
    path = rik.make_path(1, center=job.center, radius=0.9, dim=2)
    assert closed["length_deg"] == rik.solve(arm, path, robot_start(arm, path), "scheme2",
                                             levels=6).length_deg


def test_placement_grids_are_checked_before_any_cell_runs():
    from rik.beyond.placement import cells, centres

    arm = rik.PlanarPendulum()
    for n in (0, -1, True, 2.0):
        with pytest.raises(ValueError, match="number of centres must be a whole number"):
            centres(arm, n)
    with pytest.raises(ValueError, match="does not fit within the pendulum's reach 3"):
        centres(arm, 3, radius=3.5)
    for radius in (-1.0, 0.0, float("nan"), "1"):
        with pytest.raises(ValueError, match="the radius must be a positive number"):
            centres(arm, 3, radius=radius)
    for xs, ys, radius, match in (([], [0.0], 0.9, "the grid has no cells"),
                                  ([np.nan], [0.0], 0.9, "three finite numbers"),
                                  ([0.0], [np.inf], 0.9, "three finite numbers"),
                                  ([0.0], [0.0], -1.0, "radius must be a positive number"),
                                  ([[0.0]], [0.0], 0.9, "flat sequences of centres")):
        with pytest.raises(ValueError, match=match):
            cells(arm, 1, xs, ys, radius=radius)
    with pytest.raises(ValueError, match="unknown path 3"):
        cells(arm, 3, [0.0], [0.0])


def test_placement_summary_of_a_map_without_loops():
    info = summary(sweep(rik.PlanarPendulum(), 1, [2.5], [0.0], levels=3, scheduler="inline"),
                   0.9)
    assert (info["n"], info["n_ok"], info["n_out"]) == (1, 0, 1)
    assert np.isnan(info["best_length"]) and np.isnan(info["best_x"])
