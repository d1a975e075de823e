"""Sloppy and hostile input to the Python API: a clear error naming the value, never a bare
numpy error, a hang or a silently different result (a review of the public functions)."""
import dataclasses
import functools
import json

import numpy as np
import pytest

import rik
from rik.beyond.sweep import SweepError, run_sweep
from rik.core.band import StartError
from rik.core.options import MAX_INTERVALS, MAX_SEARCH, OptionError

ST = rik.paper_setup("pendulum", 1)


def test_numpy_scalars_are_options_like_python_numbers():
    # 2**np.uint8(8) is 0: the value is made a Python int before anything computes with it
    loop = rik.solve(ST.robot, ST.path, ST.q0, "scheme2", levels=np.uint8(4), optimise=np.True_)
    assert loop.n_points == 17 and loop.options["levels"] == 4
    assert json.loads(loop.to_json())["n_points"] == 17  # numpy scalars would not serialise
    tracker = rik.solve(ST.robot, ST.path, ST.q0, "pinv", grid=np.uint8(255))
    assert tracker.n_points == 256


@pytest.mark.parametrize("method, options, words", [
    ("pinv", {"grid": MAX_INTERVALS + 1}, f"grid must be <= {MAX_INTERVALS}"),
    ("scheme1", {"grid": 10 ** 12}, "grid must be <="),
    ("optimal", {"intervals": 10 ** 7}, "intervals must be <="),
    ("scheme2", {"newton": rik.NewtonOptions(n_search=16)}, None),  # the preset's value is fine
    ("rmp", {"q_ref": (0.0, 0.0)}, "q_ref needs 3 joint angles for the pendulum, got 2"),
])
def test_sizes_have_bounds_and_q_ref_its_length(method, options, words):
    if words is None:
        assert rik.solve(ST.robot, ST.path, ST.q0, method, levels=3, **options).n_points == 9
        return
    with pytest.raises(OptionError, match=words):
        rik.solve(ST.robot, ST.path, ST.q0, method, **options)


def test_the_search_has_a_bound():
    with pytest.raises(OptionError, match=f"n_search must be <= {MAX_SEARCH}"):
        rik.NewtonOptions(n_search=10 ** 6)


@pytest.mark.parametrize("number", [1.5, True, "1", None])
def test_a_path_number_is_1_or_2_not_something_that_truncates_to_it(number):
    with pytest.raises(ValueError, match="unknown path"):
        rik.make_path(number)
    with pytest.raises(ValueError, match="no set-up"):
        rik.paper_setup("puma", number)


@pytest.mark.parametrize("kwargs, words", [
    ({"radius": "0.9"}, "radius must be a positive number"),
    ({"radius": np.array([0.9, 1.0])}, "radius must be a positive number"),
    ({"center": "110"}, "centre must be three finite numbers"),
    ({"center": (1.0, np.nan, 0.0)}, "centre must be three finite numbers"),
])
def test_a_paper_path_checks_its_centre_and_radius(kwargs, words):
    with pytest.raises(ValueError, match=words):
        rik.make_path(1, **kwargs)


@pytest.mark.parametrize("kwargs", [{"a2": -0.4318}, {"d6": float("nan")}, {"a2": "x"},
                                    {"d2": -0.1}])
def test_the_puma_checks_its_lengths(kwargs):
    # a negative a2 gave a reach of 0.09 m and a false "out of reach" later
    with pytest.raises(ValueError, match=f"the PUMA's {next(iter(kwargs))} must be"):
        rik.Puma(**kwargs)
    assert rik.Puma(d2=0.0).d2 == 0.0  # no shoulder offset is an arm too


def test_a_zero_jacobian_is_damped_not_nan():
    Jp, damped = rik.pseudo_inverse(np.zeros((2, 3)))
    assert bool(damped) and np.array_equal(Jp, np.zeros((3, 2)))


def test_q0_of_the_wrong_shape_says_so():
    with pytest.raises(StartError, match=r"got an array of shape \(1, 3\)"):
        rik.solve(ST.robot, ST.path, ST.q0[None], "pinv")
    with pytest.raises(StartError, match="got None"):
        rik.solve(ST.robot, ST.path, None, "pinv")


@pytest.mark.parametrize("q0", [ST.q0 + 0j, ["a", "b", "c"], [True, False, True], {"a": 1}])
def test_q0_that_is_not_real_numbers_is_refused_not_cast(q0):
    # numpy would drop a complex part with a warning and read True as 1 rad
    with pytest.raises(StartError, match="real numbers in radians"):
        rik.solve(ST.robot, ST.path, q0, "pinv")


def test_q0_of_real_numbers_held_as_objects_is_read():
    from fractions import Fraction

    import pandas as pd

    want = rik.solve(ST.robot, ST.path, ST.q0, "pinv", grid=20).length_deg
    for q0 in (np.array(list(ST.q0), dtype=object), pd.Series(list(ST.q0), dtype=object),
               [Fraction(float(v)) for v in ST.q0]):
        assert rik.solve(ST.robot, ST.path, q0, "pinv", grid=20).length_deg == want
    ref = rik.RmpOptions(q_ref=np.array([0.1, 0.2, 0.3], dtype=object)).q_ref
    assert ref == (0.1, 0.2, 0.3)


def test_q0_with_rows_of_different_lengths_says_so():
    with pytest.raises(StartError, match="rows of different lengths"):
        rik.solve(ST.robot, ST.path, [[0.1, 0.2], [0.3]], "pinv")


def test_the_drift_and_the_start_search_check_q0_as_solve_does():
    from rik.beyond.drift import repeat_path
    from rik.beyond.start import optimise_start

    with pytest.raises(ValueError, match="real numbers in radians"):
        repeat_path(ST.robot, ST.path, ST.q0 + 0j, "pinv", cycles=1)
    with pytest.raises(ValueError, match=r"got 2"):
        optimise_start(ST.robot, ST.path, ST.q0[:2], "scheme2")
    with pytest.raises(ValueError, match="finite numbers"):
        optimise_start(ST.robot, ST.path, [np.nan, 0.0, 0.0], "scheme2", levels=3)
    # options that no start can fix are an error, not a loop of NaN length
    with pytest.raises(OptionError, match="does not read option 'bogus'"):
        optimise_start(ST.robot, ST.path, ST.q0, "scheme2", max_evals=2, bogus=1)


def test_a_user_setup_on_a_plain_function_has_a_label():
    def circle(s):  # a path is any callable x(s): it need not have a name
        return ST.path(s)

    st, _ = rik.user_setup(ST.robot, circle, ST.q0)
    assert st.label == "pendulum, path" == f"{st.robot.name}, {st.solve('pinv', grid=20).path}"


def test_terms_of_f_are_a_tuple():
    with pytest.raises(OptionError, match="terms is a tuple of terms of f, got None"):
        rik.Scheme1Options(terms=None)


def test_to_csv_into_a_missing_folder_names_the_file_asked_for(tmp_path):
    loop = rik.solve(ST.robot, ST.path, ST.q0, "pinv", grid=20)
    with pytest.raises(FileNotFoundError, match="nowhere/x.csv"):
        loop.to_csv(tmp_path / "nowhere" / "x.csv")


@dataclasses.dataclass(frozen=True)
class Cell:
    x: int


def times(cell, k=1):
    return {"y": cell.x * k}


CELLS = [Cell(1), Cell(2)]


@pytest.mark.parametrize("kwargs, error, words", [
    ({"workers": -1}, ValueError, "workers must be a whole number of processes, at least 1"),
    ({"workers": "2"}, ValueError, "workers must be"),
    ({"outputs": "label"}, TypeError, "outputs must be a sequence of column names"),
    ({"outputs": ["x"]}, ValueError, "output 'x' has the name of a cell input"),
    ({"outputs": ["status"]}, ValueError, "output 'status' has the name"),
    ({"outputs": ["y", "y"]}, ValueError, "names a column twice"),
    ({"text": "y"}, TypeError, "text must be a sequence"),
    ({"scheduler": 5}, TypeError, "scheduler must be None, an address"),
    ({"out": "."}, SweepError, "is a folder"),
    ({"out": ""}, SweepError, "name is empty"),
])
def test_run_sweep_refuses_its_arguments_by_name(kwargs, error, words):
    # workers=-1 used to start a cluster of no workers and wait for ever
    args = {"outputs": ["y"], "scheduler": "inline", **kwargs}
    with pytest.raises(error, match=words):
        run_sweep(times, CELLS, args.pop("outputs"), **args)


def test_run_sweep_cells_are_dataclasses_and_a_partial_is_a_task():
    with pytest.raises(TypeError, match="a sweep cell is a dataclass instance"):
        run_sweep(times, [1, 2], ["y"], scheduler="inline")
    with pytest.raises(TypeError, match="a sweep cell is a dataclass instance"):
        run_sweep(times, [Cell], ["y"], scheduler="inline")
    df = run_sweep(functools.partial(times, k=3), CELLS, ["y"], scheduler="inline")
    assert list(df["y"]) == [3.0, 6.0]


@pytest.mark.parametrize("method", ["pinv", "rmp"])
@pytest.mark.parametrize("option", [{"n_search": 3}, {"decrease": 0.9}])
def test_a_tracker_refuses_the_search_settings_it_never_reads(method, option):
    # its Newton corrector has no f: the loop was the same with and without them
    with pytest.raises(OptionError, match=f"does not read '{next(iter(option))}'"):
        rik.solve(ST.robot, ST.path, ST.q0, method, **option)
    assert "n_search" not in rik.options_for(method).names()


@pytest.mark.parametrize("kwargs", [{"center": (np.nan, 1.0)}, {"center": (1.0, 1.0, 0.0)},
                                    {"center": "ab"}, {"radius": np.inf}, {"radius": "x"}])
def test_a_disc_checks_its_centre_and_radius(kwargs):
    from rik.beyond.obstacles import Disc

    with pytest.raises(ValueError, match="a disc needs"):
        Disc(**{"center": (1.0, 1.0), "radius": 0.2, **kwargs})


@pytest.mark.parametrize("kwargs", [{"margin": np.inf}, {"h": 0.0}, {"weight": -1.0},
                                    {"discs": [(1.0, 1.0)]}])
def test_an_obstacle_term_checks_its_settings(kwargs):
    # an infinite margin or h = 0 failed later as a NaN step blamed on the robot model
    from rik.beyond.obstacles import Disc, ObstacleTerm

    args = {"discs": [Disc((1.0, 1.0), 0.2)], **kwargs}
    with pytest.raises(ValueError, match="ObstacleTerm"):
        ObstacleTerm(ST.robot, args.pop("discs"), **args)


def test_a_path_that_is_nan_between_the_checked_samples_is_a_path_error():
    from rik.core.paths import PathError

    def holed(s):  # NaN only at s = 0.3125, which the check's samples j/200 miss
        x = np.array(ST.path(s), dtype=float)
        x[np.isclose(np.asarray(s), 0.3125)] = np.nan
        return x

    with pytest.raises(PathError, match="not finite at s = 0.3125"):
        rik.solve(ST.robot, holed, ST.q0, "scheme2", levels=4)


class FourLink:
    """A planar arm of four unit links: a user's robot, written from its definition."""

    name, n_joints, task_dim = "four-link", 4, 2

    def fk(self, q):
        a = np.cumsum(np.asarray(q, dtype=float), axis=-1)
        return np.stack([np.cos(a).sum(-1), np.sin(a).sum(-1)], -1)

    def jacobian(self, q):
        a = np.cumsum(np.asarray(q, dtype=float), axis=-1)
        # d x / d q_j sums the links from j on
        c, s = np.cos(a)[..., ::-1].cumsum(-1)[..., ::-1], np.sin(a)[..., ::-1].cumsum(-1)[..., ::-1]
        return np.stack([-s, c], -2)


def _broken(**methods):
    arm = FourLink()
    for name, fn in methods.items():
        setattr(arm, name, functools.partial(fn, arm))
    return arm


@pytest.mark.parametrize("arm, words", [
    (_broken(jacobian=lambda self, q: -FourLink.jacobian(self, q)),
     "jacobian(q) disagrees with differences of fk(q) by 5.69 at q = (0.3, 0.4, 0.5, 0.6): "
     "check its signs and layout"),
    (_broken(jacobian=lambda self, q: np.swapaxes(FourLink.jacobian(self, q), -1, -2)),
     "jacobian(q) for q of shape (4,) must return shape (2, 4), got (4, 2)"),
    (_broken(fk=lambda self, q: FourLink.fk(self, q).tolist()),
     "fk(q) for q of shape (4,) must return a numpy array of shape (2,), got list"),
    (_broken(fk=lambda self, q: np.atleast_2d(FourLink.fk(self, q))[..., 0]),
     "fk(q) for q of shape (4,) must return shape (2,), got (1,)"),
])
def test_a_users_robot_that_gets_fk_or_the_jacobian_wrong_is_named(arm, words):
    from rik.core.robots import check_robot

    with pytest.raises(TypeError, match=words.replace("(", r"\(").replace(")", r"\)")):
        check_robot(arm)


@pytest.mark.parametrize("arm, words", [
    (_broken(jacobian=lambda self, q: FourLink.jacobian(self, q) * np.nan),
     "jacobian(q) gives NaN or infinite values at q = (0.3, 0.4, 0.5, 0.6)"),
    (_broken(fk=lambda self, q: FourLink.fk(self, q) / 0.0),
     "fk(q) gives NaN or infinite values at q = (0.3, 0.4, 0.5, 0.6)"),
])
def test_a_users_robot_with_nan_kinematics_is_named_before_any_run(arm, words):
    from rik.core.robots import check_robot

    pattern = words.replace("(", r"\(").replace(")", r"\)")
    with np.errstate(divide="ignore", invalid="ignore"), pytest.raises(ValueError, match=pattern):
        check_robot(arm)
    st = rik.paper_setup("pendulum", 1)
    with np.errstate(divide="ignore", invalid="ignore"), pytest.raises(ValueError, match=pattern):
        rik.user_setup(arm, st.path)  # the robot's fault, before the path is checked against it


def test_user_setup_names_a_robot_whose_fk_disagrees_with_its_task_dim():
    arm = _broken(fk=lambda self, q: np.concatenate([FourLink.fk(self, q)] * 2, -1))
    with pytest.raises(TypeError, match=r"fk\(q\) for q of shape \(4,\) must return shape \(2,\)"):
        rik.user_setup(arm, rik.paper_setup("pendulum", 1).path)


@pytest.mark.parametrize("dtype", [complex, object, bool])
def test_a_path_of_other_than_real_numbers_is_refused(dtype):
    from rik.core.paths import PathError, check_path

    circle = rik.paper_setup("pendulum", 1).path
    with pytest.raises(PathError, match=f"must return real numbers, got an array of "
                                        f"{np.dtype(dtype)}"):
        check_path(rik.PlanarPendulum(), lambda s: circle(s).astype(dtype))


def test_a_loop_written_to_an_empty_file_name_is_refused_as_open_refuses_it():
    loop = rik.solve(rik.PlanarPendulum(), rik.paper_setup("pendulum", 1).path,
                     rik.paper_setup("pendulum", 1).q0, "pinv")
    with pytest.raises(FileNotFoundError, match="No such file or directory: ''"):
        loop.to_csv("")


@pytest.mark.parametrize("n", ["4", 4.0, True, 0])
def test_a_users_robot_counts_its_joints_in_whole_numbers(n):
    from rik.core.robots import check_robot

    arm = FourLink()
    arm.n_joints = n
    with pytest.raises(TypeError, match=f"n_joints must be a positive integer, got {n!r}"):
        check_robot(arm)


def test_a_users_four_link_arm_closes_its_loop():
    from rik.core.robots import check_robot

    arm = FourLink()
    check_robot(arm)  # its Jacobian agrees with its fk
    t = np.linspace(0, 2 * np.pi, 9)[:-1]
    path = rik.path_from_points(np.c_[2.5 + 0.3 * np.cos(t), 0.5 + 0.3 * np.sin(t)], close=True)
    st, _ = rik.user_setup(arm, path)
    loop = rik.solve(arm, path, st.q0, "scheme2", levels=5)
    assert loop.closed and loop.max_node_error < 1e-3


def test_a_setups_solve_keeps_the_tolerance_inside_options():
    # Setup.solve adds its own tol only when the caller gives no options of their own
    st = rik.paper_setup("pendulum", 1)
    mine = rik.Scheme2Options(levels=3, newton=rik.NewtonOptions(tol=2e-3))
    assert st.solve("scheme2", options=mine).options["newton"]["tol"] == 2e-3
    assert st.solve("scheme2", levels=3).options["newton"]["tol"] == st.tol


@pytest.mark.parametrize("q0, words", [
    (None, "q0 needs 3 joint angles for the pendulum, got None"),
    ("abc", "real numbers in radians, got 'abc'"),
    ([0.1, 0.2], r"q0 needs 3 joint angles for the pendulum \(a flat sequence\), got 2"),
])
def test_rmp_checks_q0_before_it_serves_as_q_ref(q0, words):
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(StartError, match=words):
        rik.solve(st.robot, st.path, q0, "rmp")


def test_a_singular_threshold_of_zero_is_refused():
    # at 0 a singular J would be inverted undamped: a NaN step at a stretched start
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(OptionError, match="singular_threshold must be > 0"):
        rik.solve(st.robot, st.path, st.q0, "rmp", singular_threshold=0)


@pytest.mark.parametrize("method, grid", [("pinv", {"grid": 300}), ("rmp", {"grid": 300}),
                                          ("scheme1", {"grid": 300}),
                                          ("optimal", {"intervals": 300})])
def test_a_nan_at_a_node_no_check_sampled_is_a_path_error_naming_s(method, grid):
    from rik.core.paths import PathError

    def holed(s):  # NaN only at s = 1/300: a node of these grids, no sample of the checks
        x = np.array(ST.path(s), dtype=float)
        x[np.isclose(np.asarray(s), 1 / 300, rtol=0, atol=1e-13)] = np.nan
        return x

    with pytest.raises(PathError, match=r"not finite at s = 0.00333333 \(\[nan, nan\]\)"):
        rik.solve(ST.robot, holed, ST.q0, method, **grid)


def test_a_path_with_a_gap_is_refused_naming_where():
    from rik.core.paths import PathError

    def gapped(s):  # Path 1 with its second half moved 0.3 along x: no closed tool path
        s = np.asarray(s, dtype=float)
        return ST.path(s) + np.where(((s >= 0.5) & (s < 1))[..., None], [0.3, 0.0], 0.0)

    with pytest.raises(PathError, match=r"the path jumps at s = (0.5|1), by 0.3 however close"):
        rik.solve(ST.robot, gapped, ST.q0, "scheme2")
    # a steep but continuous path is no jump: Path 1 run through s -> s**8 passes the check
    loop = rik.solve(ST.robot, lambda s: ST.path(np.asarray(s, dtype=float) ** 8), ST.q0,
                     "pinv", grid=50)
    assert loop.max_node_error < 1e-3


def test_points_for_a_path_say_how_to_make_one():
    from rik.core.paths import PathError

    points = ST.path(np.linspace(0, 1, 20))
    with pytest.raises(PathError, match=r"callable x\(s\), got ndarray; for waypoints use "
                       r"rik.path_from_points"):
        rik.solve(ST.robot, points, ST.q0, "scheme2")


def test_a_start_off_the_path_names_the_function_that_moves_it_there():
    # the paper's q(0) is printed to 0.01°: at a tighter tolerance it misses x(0)
    with pytest.raises(StartError, match="start_on_path moves a start onto x"):
        rik.solve(ST.robot, ST.path, ST.q0, "scheme2", tol=1e-6)
    st = rik.core.setups.start_on_path(ST.robot, ST.path, ST.q0)
    assert rik.solve(ST.robot, ST.path, st, "scheme2", tol=1e-6, levels=3).closed


def test_a_checked_path_pickles_copies_and_names_s_on_a_grid_of_s():
    import copy
    import pickle

    from rik.core.paths import Circle, FinitePath, PathError

    checked = FinitePath(Circle(dim=2))
    for twin in (pickle.loads(pickle.dumps(checked)), copy.copy(checked), copy.deepcopy(checked)):
        assert np.array_equal(twin(0.3), checked(0.3)) and twin.name == checked.name
    holed = FinitePath(lambda s: np.where(np.isclose(s, 0.25)[..., None], np.nan, ST.path(s)))
    with pytest.raises(PathError, match=r"not finite at s = 0.25 "):
        holed(np.linspace(0, 1, 9).reshape(3, 3))  # a grid of s, as the segments' samples


@pytest.mark.parametrize("name, reparametrise", [
    ("steep at s = 0", lambda s: s ** 0.25),
    ("rounded to float32", None),
])
def test_continuous_paths_that_are_not_smooth_are_no_gap(name, reparametrise):
    from rik.core.paths import check_path

    if reparametrise is not None:
        path = lambda s: ST.path(reparametrise(np.asarray(s, dtype=float)))  # noqa: E731
    else:  # far from the origin, float32 steps are rounding: no gap of the path
        path = lambda s: (ST.path(s) + 100).astype(np.float32).astype(float) - 100  # noqa: E731
    check_path(ST.robot, path, tol=1e-3)


def test_a_gap_in_a_slow_stretch_of_the_path_is_found():
    from rik.core.paths import PathError, check_path

    st2 = rik.paper_setup("pendulum", 2)

    def gapped(s):  # 0.03 (30 tolerances) from s = 0.2375 on, where the path moves slowly
        s = np.asarray(s, dtype=float)
        return st2.path(s) + np.where(((s >= 0.2375) & (s < 1))[..., None], [0.03, 0.0], 0.0)

    with pytest.raises(PathError, match=r"jumps at s = (0.2375|1), by 0.03"):
        check_path(st2.robot, gapped, tol=1e-3)


def test_user_setup_keeps_its_tolerance_and_refuses_a_bad_one():
    path = rik.make_path(1, dim=2)
    st, found = rik.user_setup(rik.PlanarPendulum(), path, tol=1e-4)
    assert found and st.tol == 1e-4  # it was used for the path check only, then dropped
    loop = st.solve("scheme2")
    assert loop.options["newton"]["tol"] == 1e-4 and loop.max_node_error <= 1e-4
    for bad, why in ((-1, "must be > 0"), ("a", "must be a number"), (np.nan, "must be finite")):
        with pytest.raises(OptionError, match=f"user_setup: tol {why}"):
            rik.user_setup(rik.PlanarPendulum(), path, tol=bad)


@pytest.mark.parametrize("change, words", [
    ({"tol": 10 ** 400}, "tol must be finite, got a whole number of 401 digits"),
    ({"tol": 10 ** 5000}, "tol must be finite, got a whole number of more digits than"),
    ({"singular_threshold": 1e300}, r"singular_threshold is a fraction of ‖J‖ and must lie in"),
])
def test_settings_beyond_a_float_are_refused_by_name(change, words):
    with pytest.raises(OptionError, match=words):
        rik.solve(ST.robot, ST.path, ST.q0, "pinv", **change)


def test_a_method_that_is_not_a_name_is_refused_as_unknown():
    with pytest.raises(OptionError, match=r"unknown method \['pinv'\]; choose one of pinv"):
        rik.solve(ST.robot, ST.path, ST.q0, ["pinv"])


@pytest.mark.parametrize("q0, words", [([np.nan] * 3, "finite numbers"),
                                       ("abc", "real numbers in radians"),
                                       ([0.1, 0.2], "got 2")])
def test_a_user_setup_checks_the_q0_it_is_given(q0, words):
    with pytest.raises(StartError, match=words):
        rik.user_setup(ST.robot, ST.path, q0=q0)


def test_pink_is_pointed_to_its_own_functions_and_its_option_refused_by_name():
    with pytest.raises(OptionError, match="pink runs through rik.beyond.pink_ik.pink_loop"):
        rik.solve(ST.robot, ST.path, ST.q0, "pink")
    from rik.beyond.drift import repeat_path

    with pytest.raises(OptionError, match="posture_cost is an option of method 'pink' only"):
        repeat_path(ST.robot, ST.path, ST.q0, "pinv", cycles=1, posture_cost=1.0)


@pytest.mark.parametrize("tol", [1e-7, 1e-9])
def test_user_setup_finds_a_start_its_own_tolerance_accepts(tol):
    # the start was found to START_TOL = 1e-6 whatever the tolerance: a tighter one refused it
    path = rik.make_path(1, dim=2)
    st, found = rik.user_setup(rik.PlanarPendulum(), path, tol=tol)
    assert found and np.linalg.norm(st.robot.fk(st.q0) - path(0.0)) < 0.1 * tol
    assert st.solve("scheme2", levels=3).max_node_error < tol
    loose, _ = rik.user_setup(rik.PlanarPendulum(), path, tol=1e-3)  # START_TOL, as before
    assert np.array_equal(loose.q0, rik.core.setups.start_on_path(loose.robot, path))


def test_a_robot_s_own_start_is_given_the_tolerance_where_it_takes_it():
    from rik.core.setups import robot_start

    seen = []

    class Own(rik.PlanarPendulum):
        def start_on(self, path, tol=None):
            seen.append(tol)
            return rik.core.setups.start_on_path(self, path)

    class PathOnly(rik.PlanarPendulum):
        def start_on(self, path):
            seen.append("path only")
            return rik.core.setups.start_on_path(self, path)

    path = rik.make_path(1, dim=2)
    robot_start(Own(), path, tol=1e-8)
    robot_start(Own(), path)
    robot_start(PathOnly(), path, tol=1e-8)
    assert seen == [1e-9, 1e-6, "path only"]


def test_a_start_for_a_tolerance_near_the_rounding_is_not_asked_for_below_it():
    # links of hundreds of units: x(0)'s rounding is 2.7e-12; a tenth of tol = 3e-13 is below
    # it, and the start search failed naming a tolerance the user never gave
    big = rik.PlanarPendulum(a=(300.0, 200.0, 100.0))
    path = rik.make_path(1, center=(100.0, 100.0, 0.0), radius=90.0, dim=2)
    st, _ = rik.user_setup(big, path, tol=3e-13)
    assert np.linalg.norm(big.fk(st.q0) - path(0.0)) < 3e-13
    assert st.solve("pinv", grid=20).max_node_error < 3e-13
