"""Scheme 1, Scheme 2 and the stop criterion against Tables 1-2 and the loop invariants."""
import numpy as np
import pytest
from conftest import paper_loop as loop

import rik
from rik import paper
from rik.tolerances import TOLERANCES
from rik.core.band import NodeError
from rik.core.robots import task_distance

KEYS = paper.SETUP_KEYS
SCHEMES = ["scheme1", "scheme2"]


@pytest.mark.parametrize("method", SCHEMES)
@pytest.mark.parametrize("key", KEYS)
def test_table_preset_reproduces_the_tables(key, method):
    got, printed = loop(key, method, "table"), paper.TABLES[key][method]
    # 0.5 %: the paper's q(0) is rounded to 0.01° and its 1-D search of eqs. (16)-(17) is
    # unspecified; across search settings our Scheme 2 lengths move by about 0.3 % (book ch. 7)
    assert abs(got.length_deg / printed.length_deg - 1) < TOLERANCES["scheme_length_rel"]
    assert got.n_points == printed.n_points


@pytest.mark.parametrize("variant", ["described", "table"])
@pytest.mark.parametrize("method", SCHEMES)
@pytest.mark.parametrize("key", KEYS)
def test_every_loop_is_closed_and_accurate(key, method, variant):
    got = loop(key, method, variant)
    tol = rik.paper_setup(*key).tol  # the printed 0.001 in the robot's units (open point 11)
    assert got.closed and got.closure_deg == 0.0
    assert got.max_node_error < tol  # each node within the Newton tolerance
    # with the grid used up, the chord between nodes stays close to the path: d of eq. (12)
    # is of the order of the Newton tolerance (the nodes themselves may each miss by up to tol)
    assert got.max_mid_error < 3 * tol
    assert np.all(np.diff(got.s) > 0) and got.s[0] == 0 and got.s[-1] == 1


@pytest.mark.parametrize("key", KEYS)
def test_the_path_error_of_eq_7_of_the_finished_loops(key):
    from rik.core.band import path_error

    st = rik.paper_setup(*key)
    fine = np.linspace(0.0, 1.0, 100_001)
    for method in ("pinv", *SCHEMES):
        got = loop(key, method, "table")
        err = path_error(st.robot, st.path, got.s, got.q)
        # an average of the error along s: below its largest midpoint value d, and above 0
        assert 0 < err < got.max_mid_error
        # against a fine trapezoid rule on the same piecewise-linear loop
        q = np.stack([np.interp(fine, got.s, got.q[:, j]) for j in range(got.q.shape[1])], -1)
        e = task_distance(st.robot, st.path(fine), st.robot.fk(q))
        reference = float(np.sum(0.5 * (e[1:] + e[:-1]) * np.diff(fine)))
        assert abs(err / reference - 1) < 0.01, method  # GAUSS_POINTS: within 1 %


@pytest.mark.parametrize("method", SCHEMES)
@pytest.mark.parametrize("key", [k for k in KEYS if k[0] == "pendulum"])
def test_described_loops_are_shorter_than_the_table_loops_by_more_than_the_print(key, method):
    # strictly, by more than the printed precision 0.01°: the readings differ (in Scheme 2 the
    # starts of eq. (8) against q(0)), and the smallest gap, Scheme 2 on Path 1, is 0.05°
    gap = loop(key, method, "table").length_deg - loop(key, method, "described").length_deg
    assert gap > paper.PRINTED_DEG


def test_scheme2_starts_each_new_node_at_its_neighbours_midpoint(monkeypatch):
    # eq. (8) with λ = 1/2 of eq. (9): a node of level l starts halfway between its two
    # neighbours of earlier levels (finished, so the final loop still holds them)
    from rik.core.band import CurrentLoop

    seen, solve = [], CurrentLoop.solve

    def recording(self, j, starts, *args, **kw):
        seen.append((np.array(j), np.array(starts)))
        return solve(self, j, starts, *args, **kw)

    monkeypatch.setattr(CurrentLoop, "solve", recording)
    st = rik.paper_setup("pendulum", 1)
    levels = 5
    got = st.solve("scheme2", "described", levels=levels)
    assert got.n_points == 2 ** levels + 1 and len(seen) == levels  # one batch per level
    for level, (j, starts) in enumerate(seen, 1):
        half = 2 ** (levels - level)  # the grid's spacing to the neighbours at this level
        assert np.array_equal(j, np.arange(half, 2 ** levels, 2 * half))
        # (1 − λ)q_a + λq_b against (q_a + q_b)/2: equal but for rounding
        assert np.allclose(starts, 0.5 * (got.q[j - half] + got.q[j + half]), rtol=0, atol=1e-12)
    # and the starts leave q(0) from the second level on (the table reading starts there)
    assert np.abs(seen[1][1] - st.q0).max() > 0.1


def test_scheme1_quality_is_the_sum_of_distances_to_the_segment_ends():
    # eq. (10), f(q) = ‖q − q(s_a)‖ + ‖q − q(s_b)‖, by hand on two segments of a small grid:
    # ends 0 and (6, 0, 8), 10 apart; at (3, 0, 4) f = 5 + 5, at (9, 0, 12) f = 5 + 15
    from rik.core.band import CurrentLoop, segment_quality

    st = rik.paper_setup("pendulum", 1)
    band = CurrentLoop(st.robot, st.path, np.zeros(3), 4)
    band.q[2] = [6.0, 0.0, 8.0]
    a, b = np.array([0, 2]), np.array([2, 4])
    q = np.array([[[3.0, 0.0, 4.0], [9.0, 0.0, 12.0]]])  # (K = 1, two nodes, n)
    rows = np.arange(2)
    f = segment_quality(band, a, b, rik.Scheme1Options())(rows)
    assert f.value(q, rows, None).tolist() == [[10.0, 20.0]]
    # the squared form of open point 9 only when asked: 25 + 25 and 25 + 225
    f = segment_quality(band, a, b, rik.Scheme1Options(squared=True))(rows)
    assert f.value(q, rows, None).tolist() == [[50.0, 250.0]]


@pytest.mark.parametrize("variant", ["described", pytest.param("table", marks=pytest.mark.slow)])
@pytest.mark.parametrize("key", KEYS)
def test_scheme2_node_by_node_gives_the_same_loop(key, variant):
    batched = loop(key, "scheme2", variant)
    single = loop(key, "scheme2", variant, batch=False)
    assert np.abs(batched.q - single.q).max() < 1e-9
    assert batched.iterations == single.iterations


@pytest.mark.parametrize("variant", ["described", "table"])
@pytest.mark.parametrize("key", KEYS)
def test_scheme1_in_batches_gives_the_node_by_node_loop_exactly(key, variant):
    # what the readings screen relies on when it solves Scheme 1 in batches (a coarser grid
    # of candidates than the paper's, so that the node-by-node run stays quick)
    st = rik.paper_setup(*key)
    single = st.solve("scheme1", variant, grid=40)
    batched = st.solve("scheme1", variant, grid=40, batch=True)
    assert np.array_equal(single.q, batched.q) and np.array_equal(single.s, batched.s)
    assert single.n_points == batched.n_points > 10


def test_scheme1_adds_the_furthest_point_first():
    got = loop(("pendulum", 2), "scheme1", "described")
    first = got.s[got.phase == 1]
    st = rik.paper_setup("pendulum", 2)
    grid = np.arange(201) / 200
    dist = np.linalg.norm(st.path(grid) - st.path(0.0), axis=1)
    # Path 2 is symmetric about the vertical through x(0): two points are furthest from it, to
    # rounding, and the tie goes to the first, not to the rounding
    far = np.flatnonzero(dist >= dist.max() - 1e-12)
    assert grid[far].tolist() == [0.37, 0.63] and dist.max() > 1.2
    assert list(first) == [0.37]
    assert sorted(set(got.phase)) == list(range(got.phase.max() + 1))  # phases 0, 1, 2, ...


def test_of_two_points_equally_far_from_a_chord_scheme1_takes_the_first():
    from rik.core.scheme1 import furthest_node

    # a circle's points at s = 1/8 and 2/8 of a segment from s = 0 to 3/8 are equally far
    # from its chord; rounding makes one of them further by about 1e-16, either way
    s = np.arange(4) / 8
    for centre in ((0.0, 0.0), (0.3, -0.7), (1e3, 2e3), (-5.0, 9.0)):
        targets = np.c_[np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)] + centre
        chord, rel = targets[3] - targets[0], targets[[1, 2]] - targets[0]
        d = np.abs(chord[0] * rel[:, 1] - chord[1] * rel[:, 0])
        assert d[0] == pytest.approx(d[1], rel=1e-9)
        assert furthest_node(None, targets, 0, 3) == 1
    targets[2] += 1e-6 * (targets[2] - targets[0])  # a real difference is not a tie
    assert furthest_node(None, targets, 0, 3) == 2
    # the chord's ends round the distances too: ends (-1, 1) and (1, 1), two points beside the
    # bisector 1e-5 from it, turned through 400 angles
    for angle in np.linspace(0.0, 2 * np.pi, 400):
        c, s_ = np.cos(angle), np.sin(angle)
        pts = np.array([[-1.0, 1.0], [-1e-5, 0.0], [1e-5, 0.0], [1.0, 1.0]]) @ [[c, s_], [-s_, c]]
        assert furthest_node(None, pts, 0, 3) == 1
    # far from the origin the tie is still a few dozen rounding steps wide, no more: a circle
    # of radius 1 at (1e6, 1e6) whose second point is 4e-7 further off the chord
    targets = np.c_[np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)] + (1e6, 1e6)
    targets[2] += 4e-7 * np.array([np.cos(np.pi / 2), np.sin(np.pi / 2)])
    assert furthest_node(None, targets, 0, 3) == 2


def test_scheme2_levels_are_dyadic():
    got = loop(("pendulum", 1), "scheme2", "described")
    for level in range(1, 9):
        s = got.s[got.phase == level]
        assert np.allclose(s, (2 * np.arange(2 ** (level - 1)) + 1) / 2 ** level)


@pytest.mark.parametrize("method", SCHEMES)
def test_stop_criterion_stops_refining_segments_that_pass(method):
    delta = 0.02
    got = loop(("pendulum", 1), method, "described", delta=delta)
    full = loop(("pendulum", 1), method, "described")
    assert got.closed and got.n_points < full.n_points
    assert got.max_mid_error <= delta  # eq. (13) holds everywhere when refinement stops


@pytest.mark.parametrize("method", SCHEMES)
def test_a_delta_that_passes_the_first_loop_is_refused_naming_its_d(method):
    # the first loop is q(0) alone; a δ above its d (eq. 12: x(0) against x(1/2), 1.8 on
    # Path 1 of the pendulum) would return it as a closed loop of two nodes
    st = rik.paper_setup("pendulum", 1)
    d = float(np.linalg.norm(st.path(0.5) - st.path(0.0)))
    with pytest.raises(rik.OptionError, match=rf"{method}: delta = 100 is not below the distance "
                       rf"d = {d:.3g} of eq. \(12\).*choose delta below {d:.3g}"):
        rik.solve(st.robot, st.path, st.q0, method, delta=100.0)
    # just below it the band leaves x(0): one node, at the middle or the furthest point
    got = rik.solve(st.robot, st.path, st.q0, method, delta=0.99 * d)
    assert got.closed and got.n_points >= 3


def test_literal_scheme2_all_at_once_is_longer_than_the_table():
    # open point 8 (book/open-points.md): every node at once from q(0) overshoots Table 1
    # by 6-11 %
    got = loop(("pendulum", 1), "scheme2", "table", schedule="all")
    assert got.closed and got.n_points == 257
    ratio = got.length_deg / paper.TABLES[("pendulum", 1)]["scheme2"].length_deg
    assert 1.06 < ratio < 1.11


def test_condition_17_as_printed_stalls():
    # open point 1 (book/open-points.md): with c = 0, steps that barely reduce the error are
    # admissible and the first node wanders along its self-motion manifold instead of converging
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(NodeError, match="no convergence in 3000 iterations") as exc:
        rik.solve(st.robot, st.path, st.q0, "scheme2", decrease=0.0, max_iter=3000)
    assert exc.value.s == 0.5 and exc.value.residual > 0.5


def test_printed_interpolation_weights_change_scheme1():
    # open point 4 (book/open-points.md): eq. (8) as printed starts a node near the far
    # neighbour
    printed = loop(("pendulum", 1), "scheme1", "described", weights="printed")
    corrected = loop(("pendulum", 1), "scheme1", "described")
    assert printed.closed and printed.max_node_error < paper.NEWTON_TOL
    assert printed.iterations > corrected.iterations


def test_schemes_on_a_users_path(tmp_path):
    f = tmp_path / "ellipse.csv"
    s = np.linspace(0, 1, 13)
    pts = np.c_[1.2 + 0.5 * np.cos(2 * np.pi * s), 1.0 + 0.3 * np.sin(2 * np.pi * s)]
    f.write_text("x,y\n" + "\n".join(f"{x:.6f},{y:.6f}" for x, y in pts) + "\n")
    path = rik.read_path_csv(f)
    st, found = rik.core.setups.user_setup(rik.PlanarPendulum(), path)
    assert found
    for method in SCHEMES:
        got = rik.solve(st.robot, path, st.q0, method)
        assert got.closed and got.max_node_error < paper.NEWTON_TOL


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="start must be one of"):
        rik.Scheme2Options(start="middle")
    with pytest.raises(rik.OptionError, match="'scheme1' does not read option 'speed'"):
        rik.Scheme1Options().with_(speed=3)
    with pytest.raises(ValueError, match="unknown variant"):
        rik.preset("fast", "scheme1")


def test_the_stop_criterion_measures_a_segment_at_its_own_midpoint():
    # a straight line through k(0) = (3, 0) at s = 1/2: the trivial loop q = 0 meets it there,
    # d = 0 on the segment (0, 4) of a 4-interval grid; its sub-segment (0, 2) is measured at
    # s = 1/4, 0.25 off the line
    from rik.core.band import CurrentLoop

    line = lambda s: np.stack([3.0 + (np.asarray(s) - 0.5), 0.0 * np.asarray(s)], -1)
    band = CurrentLoop(rik.PlanarPendulum(), line, np.zeros(3), 4)
    assert band.failing([(0, 4)], 0.1) == []
    band.q[2] = 0.0
    assert band.failing([(0, 2), (2, 4)], 0.2) == [(0, 2), (2, 4)]
    assert band.failing([(0, 2), (2, 4)], 0.25) == []


def test_scheme2_all_at_once_couples_its_last_node_to_the_loop_s_end_q0_plus_2pik(monkeypatch):
    # schedule 'all' on a path round the base (k = (1, 0, 0)): the end node's right
    # neighbour is q(1) = q(0) + 2πk, not q(0); at the loop's nodes f of eq. (11) is
    # ‖q_i − q_{i−1}‖ + ‖q_i − q_{i+1}‖ of the loop itself
    from rik.core import band

    seen = {}
    solve = band.CurrentLoop.solve

    def spy(self, j, starts, quality, options, phase, **kw):
        seen["quality"], seen["j"] = quality, j
        return solve(self, j, starts, quality, options, phase, **kw)

    monkeypatch.setattr(band.CurrentLoop, "solve", spy)
    arm = rik.PlanarPendulum()
    ring = rik.make_path(1, center=(0.3, 0.2, 0.0), radius=1.8, dim=2)
    st, _ = rik.user_setup(arm, ring)
    loop = rik.solve(arm, ring, st.q0, "scheme2", schedule="all", levels=3, winding="path")
    assert loop.winding == (1, 0, 0) and loop.closed
    q, rows = loop.q, np.arange(len(seen["j"]))
    inner = q[1:-1]
    f = seen["quality"](rows)
    by_hand = np.linalg.norm(inner - q[:-2], axis=1) + np.linalg.norm(inner - q[2:], axis=1)
    assert f.value(inner, rows, inner) == pytest.approx(by_hand, abs=1e-12)
