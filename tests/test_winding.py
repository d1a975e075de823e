"""Paths that go round the base: the loop returns to the same posture, q(0) + 2πk, and a loop
that would leave the path between nodes is an error naming the segment."""
import json

import numpy as np
import pytest

import rik
from rik import paper

T = np.linspace(0.0, 2 * np.pi, 25)[:-1]
CLOSED = ("scheme1", "scheme2", "optimal")


def around(robot):
    if robot.name == "pendulum":
        pts = np.c_[2.0 * np.cos(T), 2.0 * np.sin(T)]
    else:  # a horizontal circle round the PUMA's first axis, within its reach
        pts = np.c_[0.45 * np.cos(T), 0.45 * np.sin(T), np.full(len(T), 0.2)]
    path = rik.path_from_points(pts, close=True, name="around")
    st, _ = rik.core.setups.user_setup(robot, path)
    return st


@pytest.fixture(scope="module", params=["pendulum", "puma"])
def case(request):
    st = around(rik.make_robot(request.param))
    grids = {"scheme1": {"grid": 64}, "scheme2": {"levels": 6}, "optimal": {"levels": 6},
             "pinv": {"grid": 64}}
    return st, {m: rik.solve(st.robot, st.path, st.q0, m, **kw) for m, kw in grids.items()}


def test_the_path_demands_one_turn_of_joint_1(case):
    st, loops = case
    assert rik.path_winding(st.robot, st.path).tolist() == [1] + [0] * (st.robot.n_joints - 1)
    # the tracker, which nothing constrains, turns joint 1 once too
    assert loops["pinv"].winding[0] == 1


@pytest.mark.parametrize("method", CLOSED)
def test_closed_loops_return_to_the_posture_with_small_steps(case, method):
    st, loops = case
    loop = loops[method]
    assert loop.winding[0] == 1 and loop.closed and loop.closure_deg == 0.0
    assert np.isclose(loop.q[-1, 0] - loop.q[0, 0], 2 * np.pi)
    steps = np.rad2deg(np.abs(np.diff(loop.q, axis=0))).max()
    assert steps < 30.0  # 65 nodes round a full turn: a few degrees each, nothing like 180°
    # on the path between the nodes as on the paper's set-ups (tests/test_schemes.py): no
    # segment unwinds (one that did would leave the path by up to twice the reach)
    assert loop.max_node_error < paper.NEWTON_TOL and loop.max_mid_error < 3 * paper.NEWTON_TOL
    assert json.loads(loop.to_json())["winding"][0] == 1


def test_drift_of_a_winding_loop_is_zero_in_posture(case):
    st, _ = case
    recs = rik.repeat_path(st.robot, st.path, st.q0, "scheme2", cycles=2, levels=5)
    assert [r["gap_deg"] for r in recs] == pytest.approx([0.0, 0.0], abs=1e-9)


def test_a_loop_forced_back_to_q0_is_refused_naming_the_segment():
    # on a circle of radius 2 the pendulum cannot carry its tool round its base without
    # turning joint 1: the class without the turn leaves the path
    st = around(rik.PlanarPendulum())
    with pytest.raises(rik.LoopError, match=r"no valid loop: between s = [\d.]+ and [\d.]+"):
        rik.solve(st.robot, st.path, st.q0, "scheme2", levels=6, winding="none")


@pytest.mark.parametrize("method", CLOSED)
def test_best_keeps_the_class_that_follows_the_path(case, method):
    st, loops = case
    classes = {c["winding"]: c for c in loops[method].info["winding_classes"]}
    assert loops[method].options["winding"] == "best"
    if st.robot.name == "pendulum":  # radius 2: the class without the turn cannot follow it
        assert "no valid loop" in classes["none"]["error"]
    assert classes["path"]["k"][0] == 1 and loops[method].winding[0] == 1
    assert classes["path"]["energy"] == pytest.approx(loops[method].energy, rel=1e-12)


@pytest.mark.parametrize("method", CLOSED)
def test_near_the_base_the_class_without_a_turn_is_shorter_and_best_takes_it(method):
    # a circle of radius 0.5 round the pendulum's base: its links reach the base, so the
    # arm can carry the tool round it with joint 1 coming back; that loop is the shorter
    robot = rik.PlanarPendulum()
    path = rik.make_path(1, center=(0, 0, 0), radius=0.5, dim=2)
    st, _ = rik.user_setup(robot, path)
    assert rik.path_winding(robot, path).tolist() == [1, 0, 0]
    turned = rik.solve(robot, path, st.q0, method, winding="path")
    kept = rik.solve(robot, path, st.q0, method, winding="none")
    best = rik.solve(robot, path, st.q0, method)
    assert turned.winding == (1, 0, 0) and kept.winding == (0, 0, 0)
    assert kept.closed and kept.max_mid_error < 3 * paper.NEWTON_TOL
    assert kept.energy < turned.energy and kept.length_deg < 0.7 * turned.length_deg
    assert best.winding == (0, 0, 0) and np.array_equal(best.q, kept.q)
    assert [c["winding"] for c in best.info["winding_classes"]] == ["path", "none"]
    # its time is the search's: both classes were computed
    assert best.seconds >= sum(c["seconds"] for c in best.info["winding_classes"])


@pytest.mark.parametrize("method", ["pinv", "rmp"])
def test_the_trackers_do_not_read_winding(method):
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(rik.OptionError, match=f"'{method}' does not read option 'winding'"):
        rik.solve(st.robot, st.path, st.q0, method, winding="none")


def test_the_paper_paths_do_not_wind(setups):
    for st in setups.values():
        assert not rik.path_winding(st.robot, st.path).any()


class _NoAxis(rik.PlanarPendulum):
    """The pendulum as a user's robot that does not state its first joint's axis."""

    winding_axis = None


def test_a_robot_without_winding_axis_on_a_path_round_the_base_is_told_what_to_give():
    st = around(_NoAxis())
    with pytest.raises(rik.LoopError, match=r"jumps by \d+°.*a loop that turns joint 1 once can "
                       r"close without leaving it \(the option winding=\(1, 0, 0\), -1 for the "
                       r"other way round; or give the robot a winding_axis: "
                       r"rik.core.winding\)$") as err:
        rik.solve(st.robot, st.path, st.q0, "scheme2", levels=6)
    from rik.cli.arguments import _error_text  # the command line's spelling of the class

    text = _error_text(err.value)
    assert text.endswith("(--set winding=[1,0,0], -1 for the other way round)")
    assert "winding_axis" not in text
    loop = rik.solve(st.robot, st.path, st.q0, "scheme2", levels=6, winding=(1, 0, 0))
    assert loop.winding == (1, 0, 0) and loop.closure_deg < 1e-9  # the hint's class closes
    # the optimal loop jumps on another joint first: the class is the winding joint's all the
    # same, and it closes
    with pytest.raises(rik.LoopError, match=r"the option winding=\(1, 0, 0\)"):
        rik.solve(st.robot, st.path, st.q0, "optimal", levels=6)
    assert rik.solve(st.robot, st.path, st.q0, "optimal", levels=6,
                     winding=(1, 0, 0)).closure_deg < 1e-9


def test_the_one_turn_class_needs_a_winding_joint_that_can_turn_once_within_its_limits():
    from types import SimpleNamespace

    from rik.core.winding import one_turn_class

    arm = dict(n_joints=3, winding_axis=None, winding_joint=1, revolute=(False, True, True))
    band = {"winding": "best", "start": "trajectory"}
    assert one_turn_class(SimpleNamespace(**arm), band, (0, 0, 0)) == (0, 1, 0)
    limited = SimpleNamespace(**arm, lower=np.array([-1.0, -3.0, -3.0]),
                              upper=np.array([1.0, 3.0, 3.0]))  # ±3 rad: no whole turn
    assert one_turn_class(limited, band, (0, 0, 0)) is None
    free = SimpleNamespace(**arm, lower=np.array([-1.0, -np.inf, -3.0]),
                           upper=np.array([1.0, np.inf, 3.0]))  # a continuous joint turns
    assert one_turn_class(free, band, (0, 0, 0)) == (0, 1, 0)
    assert one_turn_class(SimpleNamespace(**arm), {**band, "start": "q0"}, (0, 0, 0)) is None
    assert one_turn_class(SimpleNamespace(**arm), {"tol": 1e-3}, (0, 0, 0)) is None  # pinv


def test_a_loop_off_the_path_between_nodes_gets_the_class_too(monkeypatch):
    # not only a jump: a segment whose midpoint is off the path (eq. 12) on a path round the
    # base is mended by the same class
    import rik.core.result as result

    def off_the_path(*args, **kwargs):
        raise rik.LoopError("no valid loop: between s = 0.5 and 0.75 the interpolated arm is "
                            "0.6 off the path (eq. 12)")

    monkeypatch.setattr(result, "check_loop", off_the_path)
    st = around(_NoAxis())
    q = np.tile(st.q0, (3, 1))
    with pytest.raises(rik.LoopError, match=r"\(eq. 12\); if the path goes round the axis of "
                                            r"joint 1, .*winding=\(1, 0, 0\)"):
        rik.make_loop(st.robot, st.path, [0.0, 0.5, 1.0], q, method="scheme2",
                      options={"winding": "best", "start": "trajectory"})


def test_the_winding_hint_is_left_out_where_it_cannot_help():
    st = around(_NoAxis())
    # the tables' reading starts every node at q(0): a class alone does not help, and the
    # error names start='trajectory' instead, with no class
    with pytest.raises(rik.LoopError) as err:
        rik.solve(st.robot, st.path, st.q0, "scheme2", "table", levels=6, winding=(1, 0, 0))
    assert "start='trajectory'" in str(err.value) and "the option winding" not in str(err.value)
    from rik.cli.arguments import _error_text  # the command line's spelling of the remedy

    assert _error_text(err.value).endswith("on a path round the base use --set start=trajectory")
    # without a class the tables' reading gets no class named either: it would fail as above
    with pytest.raises(rik.LoopError) as err:
        rik.solve(st.robot, st.path, st.q0, "scheme2", "table", levels=6)
    assert "winding" not in str(err.value)
    # the trackers read no winding option: no class to name
    with pytest.raises(rik.LoopError) as err:
        rik.make_loop(st.robot, st.path, [0.0, 0.5, 1.0], np.deg2rad(
            [[0.0, 10, 10], [200.0, 10, 10], [0.0, 10, 10]]), method="pinv",
            options={"grid": 3})
    assert "jumps by" in str(err.value) and "winding" not in str(err.value)


def test_a_robot_with_winding_axis_gets_no_such_hint():
    st = around(rik.PlanarPendulum())
    with pytest.raises(rik.LoopError) as err:
        rik.solve(st.robot, st.path, st.q0, "scheme2", levels=6, winding="none")
    assert "winding_axis" not in str(err.value)


def _small_ring():
    robot = rik.PlanarPendulum()
    path = rik.make_path(1, center=(0, 0, 0), radius=0.5, dim=2)
    return robot, path, rik.user_setup(robot, path)[0].q0


def test_a_warm_loop_starts_only_the_class_it_is_in():
    from rik.beyond.optimal import OptimalOptions, optimal_loop

    robot, path, q0 = _small_ring()
    turned = rik.solve(robot, path, q0, "scheme2", winding="path", levels=6)
    best = optimal_loop(robot, path, q0, OptimalOptions(levels=6), warm=turned)
    # the class without the turn computes its own start, and wins as without warm=
    assert best.winding == (0, 0, 0)
    assert all("error" not in c for c in best.info["winding_classes"])
    with pytest.raises(ValueError, match=r"warm is a loop of winding \[1, 0, 0\]; this loop's "
                       r"class \(winding='none'\) is \[0, 0, 0\]"):
        optimal_loop(robot, path, q0, OptimalOptions(levels=6, winding="none"), warm=turned)


def test_an_option_error_of_one_class_does_not_end_the_search():
    # delta = 50 passes the first loop of the class without a turn (q(0) alone, refused as an
    # OptionError); the class with the turn fails as a LoopError, and that error is raised
    st = around(rik.PlanarPendulum())
    with pytest.raises(rik.LoopError, match="jumps by 360°"):
        rik.solve(st.robot, st.path, st.q0, "scheme2", delta=50.0)


def test_the_search_shows_its_progress_as_one_run():
    robot, path, q0 = _small_ring()
    seen = []
    rik.solve(robot, path, q0, "scheme2", levels=5, progress=lambda d, t: seen.append((d, t)))
    # the class with the turn fills the first half, the class without it the second
    assert len({t for _, t in seen}) == 1 and seen[-1][0] == seen[-1][1]
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


@pytest.mark.parametrize("method", CLOSED)
def test_a_class_named_by_its_turns_is_the_class_of_that_name(method):
    robot, path, q0 = _small_ring()
    size = {"grid": 32} if method == "scheme1" else {"levels": 5}
    for name, k in (("path", (1, 0, 0)), ("none", (0, 0, 0))):
        named = rik.solve(robot, path, q0, method, winding=name, **size)
        turns = rik.solve(robot, path, q0, method, winding=list(k), **size)
        assert turns.winding == k and np.array_equal(turns.q, named.q), (method, name)
        # the loop's options, read back from its JSON export, name the class again
        options = json.loads(turns.to_json())["options"]
        assert options["winding"] == list(k)
        again = rik.solve(robot, path, q0, method, options=options)
        assert np.array_equal(again.q, turns.q)


def test_the_classes_best_computes():
    from rik.core.winding import winding_classes

    robot, path, q0 = _small_ring()  # a position task round the base: with and without
    assert [c.tolist() for c in winding_classes(robot, path, q0)] == [[1, 0, 0], [0, 0, 0]]
    st = rik.paper_setup("pendulum", 1)  # the paper's path does not go round the base
    assert [c.tolist() for c in winding_classes(st.robot, st.path, st.q0)] == [[0, 0, 0]]


def test_a_named_class_holds_at_most_max_turns_per_joint():
    from rik.core.options import MAX_TURNS, OptionError, Scheme2Options

    assert Scheme2Options(winding=(MAX_TURNS, 0, -MAX_TURNS)).winding == (MAX_TURNS, 0, -MAX_TURNS)
    with pytest.raises(OptionError, match="winding must be one of best, path, none or whole"):
        Scheme2Options(winding=(MAX_TURNS + 1, 0, 0))


def test_best_weighs_a_slide_beyond_its_limits_too():
    from types import SimpleNamespace

    from rik.core.winding import _beyond_limits

    loop = SimpleNamespace(q=np.zeros((2, 2)))
    for excess, beyond in (({"deg": 0.0, "m": None}, False), ({"deg": 0.0, "m": 0.01}, True),
                           ({"deg": 1.0, "m": None}, True), ({"deg": 0.0, "m": 0.0}, False)):
        robot = SimpleNamespace(limit_violation=lambda q, e=excess: e)
        assert _beyond_limits(robot, loop) is beyond
    assert _beyond_limits(rik.PlanarPendulum(), loop) is False  # no limits: never beyond


def test_the_cheap_warm_start_called_alone_keeps_the_class_of_its_end():
    from rik.beyond.optimal import OptimalOptions, cascade_warm_start

    robot, path, q0 = _small_ring()
    for k in ((1, 0, 0), (0, 0, 0)):  # winding='best': the class q_end is in
        q_end = q0 + 2 * np.pi * np.array(k)
        (s, q), _ = cascade_warm_start(robot, path, q0, 64, OptimalOptions(levels=6), q_end)
        assert np.array_equal(q[0], q0) and np.array_equal(q[-1], q_end) and s[-1] == 1.0
        assert np.rad2deg(np.abs(np.diff(q, axis=0))).max() < 30.0  # no turn in one step


def test_a_small_circle_round_the_base_winds_once_exactly():
    # the base lies inside the circle (0.2 from its centre, radius 0.3): one whole turn, which
    # the sampled angle gives as 1 − 1e-16, so it must be rounded, not truncated
    from rik.core.winding import path_winding

    ring = rik.make_path(1, center=(-0.2, 0.0, 0.0), radius=0.3, dim=2)
    assert path_winding(rik.PlanarPendulum(), ring).tolist() == [1, 0, 0]


@pytest.mark.parametrize("method", ["scheme1", "scheme2"])
def test_start_q0_round_the_base_is_refused_naming_the_start(method):
    # every node's run starts at q(0): the nodes near s = 1 cannot turn on to q(0) + 2π; the
    # refusal used to say only that a joint jumps by 360°
    arm = rik.PlanarPendulum()
    path = rik.make_path(1, center=(0.0, 0.0, 0.0), radius=2.0, dim=2)
    q0 = rik.core.setups.robot_start(arm, path)
    with pytest.raises(rik.LoopError, match=r"a joint jumps by .*; with start='q0' every node's "
                                            r"Newton run starts at q\(0\), .* q\(0\) \+ "
                                            r"2π·\(1, 0, 0\): on a path round the base use "
                                            r"start='trajectory'"):
        rik.solve(arm, path, q0, method, "table")
    assert rik.solve(arm, path, q0, method).closed
