"""Options per method (each refuses what it does not read), presets as differences, the paper's
settings defined once, the package's layers, and the batched Newton against its reference."""
import ast
import json
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import rik
from rik import paper
from rik.core import options as opt
from rik.core.newton import newton_step
from rik.core.quality import AnchorDistance

ROOT = Path(rik.__file__).resolve().parent

# one option per method that it does not read, and one it does
FOREIGN = {"pinv": ("levels", {"grid": 100}), "rmp": ("schedule", {"gain": 3.0}),
           "scheme1": ("levels", {"grid": 50}), "scheme2": ("grid", {"levels": 4}),
           "optimal": ("terms", {"levels": 4})}


@pytest.mark.parametrize("method", sorted(FOREIGN))
def test_an_option_the_method_does_not_read_is_an_error_naming_both(setups, method):
    st = setups[("pendulum", 1)]
    foreign, own = FOREIGN[method]
    with pytest.raises(rik.OptionError, match=rf"method '{method}' does not read option "
                                              rf"'{foreign}'"):
        rik.solve(st.robot, st.path, st.q0, method, **{foreign: 3}, **own)
    # the issue's example: the tracker with Scheme 2's settings
    with pytest.raises(rik.OptionError, match="'pinv' does not read options 'levels', 'schedule'"):
        rik.solve(st.robot, st.path, st.q0, "pinv", levels=3, schedule="all")


@pytest.mark.parametrize("method", ["rmp", "optimal"])
def test_a_preset_without_a_reading_of_the_method_is_refused(setups, method):
    st = setups[("pendulum", 1)]
    with pytest.raises(rik.OptionError, match=f"no reading of method '{method}'"):
        rik.solve(st.robot, st.path, st.q0, method, "table")


def test_presets_are_differences_and_paper_settings_come_from_rik_paper():
    assert opt.PRESETS["table"]["scheme1"] == {"start": "q0", "optimise": False}
    assert opt.PRESETS["table"]["scheme2"] == {"start": "q0"}
    assert all(not d for d in opt.PRESETS["described"].values())
    newton = rik.NewtonOptions()
    assert newton.step == np.deg2rad(paper.NEWTON_STEP_DEG) and newton.tol == paper.NEWTON_TOL
    assert rik.TrackerOptions().grid * paper.PINV_DS == pytest.approx(1.0)
    assert rik.Scheme1Options().grid == rik.TrackerOptions().grid


def test_newton_settings_nest_once_and_may_be_named_directly():
    o = rik.options_for("scheme2", "table", decrease=0.25, levels=5)
    assert o.newton.decrease == 0.25 and o.levels == 5 and o.start == "q0"
    names = set(rik.Scheme2Options.names())
    assert {f.name for f in fields(rik.NewtonOptions)} <= names and "newton" not in names


@pytest.mark.parametrize("kwargs,match", [
    ({"schedule": "all", "batch": False}, "cannot run node by node"),
    ({"coupling": "printed"}, "a node's neighbours are finished nodes and it is pulled towards both"),
    ({"optimise": False, "terms": (rik.ObstacleTerm(rik.PlanarPendulum(),
                                                     [rik.Disc((1, 1), 0.1)]),)}, "optimise"),
    ({"levels": 2.0}, "levels must be an integer"),
    ({"delta": float("nan")}, "delta must be finite"),
])
def test_settings_that_cannot_apply_raise(kwargs, match):
    with pytest.raises(rik.OptionError, match=match):
        rik.Scheme2Options(**kwargs)


def test_gain_and_reference_of_the_repetitive_motion_tracker_are_checked():
    with pytest.raises(rik.OptionError, match="gain must be finite"):
        rik.RmpOptions(gain=float("inf"))
    with pytest.raises(rik.OptionError, match="q_ref"):
        rik.RmpOptions(q_ref=(0.0, float("nan"), 0.0))
    with pytest.raises(rik.OptionError, match="weights choose the interpolated start"):
        rik.Scheme1Options(start="q0", weights="printed")


# options that a combination of the others leaves unread: (method, changes, the unread one)
UNREAD = [
    ("scheme1", {"optimise": False, "squared": True}, "squared"),
    ("scheme1", {"optimise": False, "n_search": 8}, "n_search"),
    ("scheme2", {"optimise": False, "decrease": 0.25}, "decrease"),
    ("scheme2", {"schedule": "all", "delta": 0.01}, "delta"),
    ("rmp", {"gain": 0.0, "q_ref": (0.0, 1.0, 1.0)}, "q_ref"),
    ("scheme2", {"schedule": "all", "optimise": False, "coupling": "printed"}, "coupling"),
    ("optimal", {"coarse_step": 0.005}, "coarse_step"),
]


@pytest.mark.parametrize("method,changes,unread", UNREAD)
def test_an_option_another_setting_leaves_unread_is_refused_by_name(setups, method, changes,
                                                                    unread):
    st = setups[("pendulum", 1)]
    with pytest.raises(rik.OptionError, match=f"'{method}' does not read '{unread}'"):
        rik.solve(st.robot, st.path, st.q0, method, **changes)
    # the same options made directly are refused too, not only through solve()
    cls = rik.options_for(method).__class__
    own = {k: v for k, v in changes.items() if k in {f.name for f in fields(cls)}}
    newton = {k: v for k, v in changes.items() if k not in own}
    with pytest.raises(rik.OptionError, match=f"does not read '{unread}'"):
        cls(**own, **({"newton": rik.NewtonOptions(**newton)} if newton else {}))


def test_the_tables_scheme1_reads_no_search_setting_but_its_scheme2_does(setups):
    # Scheme 1 of the 'table' preset is plain Newton (optimise=False): no f to search over
    st = setups[("pendulum", 1)]
    with pytest.raises(rik.OptionError, match="'scheme1' does not read 'decrease'"):
        rik.options_for("scheme1", "table", decrease=0.25)
    assert rik.options_for("scheme2", "table", decrease=0.25).newton.decrease == 0.25
    assert rik.options_for("rmp", gain=0.0).q_ref is None
    loop = rik.solve(st.robot, st.path, st.q0, "scheme1", optimise=False, grid=20)
    assert loop.closed


@pytest.mark.parametrize("method, changes, unread", [
    ("scheme1", {"optimise": False, "squared": False}, "squared"),  # squared's default
    ("pinv", {"decrease": 0.5}, "decrease"),  # the default, which pinv never reads
    ("pinv", {"newton": {"n_search": 16}}, "n_search"),
    ("scheme1", {"start": "q0", "weights": "corrected"}, "weights"),
])
def test_an_option_named_is_refused_where_it_is_not_read_even_at_its_default(method, changes,
                                                                              unread):
    # it was accepted whenever the value named was the default, and then had no effect
    with pytest.raises(rik.OptionError, match=f"does not read '{unread}'"):
        rik.options_for(method, **changes)
    # a loop's recorded options name every setting, read or not: they still run again
    assert rik.options_for(method, options=rik.options_for(method).as_dict()) == \
        rik.options_for(method)


def test_every_unread_option_is_named_and_a_preset_that_set_the_cause_is_named_too():
    with pytest.raises(rik.OptionError, match="'squared': f acts .*; nor 'n_search', 'decrease': with"):
        rik.Scheme1Options(optimise=False, squared=True,
                           newton=rik.NewtonOptions(decrease=0.25, n_search=8))
    with pytest.raises(rik.OptionError, match=r"the preset 'table' sets start='q0', "
                                              r"optimise=False\)$"):
        rik.options_for("scheme1", "table", squared=True)


def test_the_options_say_which_settings_they_read():
    table = rik.options_for("scheme1", "table")
    assert not table.reads("weights") and not table.reads("n_search") and table.reads("grid")
    assert rik.options_for("scheme1").reads("weights")
    assert not rik.options_for("pinv").reads("decrease")
    assert set(rik.options_for("scheme2").ignored()) == {"coupling"}
    assert not rik.options_for("scheme2").reads("grid")  # another method's option


def test_the_book_s_preset_table_dashes_what_a_method_leaves_unread():
    from rik.report import readings, tables

    m = readings.preset_matrix(names=("weights", "coupling", "squared", "decrease", "n_search"),
                             methods=("pinv", "scheme1", "scheme2"))
    by = {(r["method"], r["id"]): r for _, r in m.iterrows()}
    name = tables.METHOD_NAMES
    assert (by[(name["pinv"], "described")][["decrease", "n_search"]] == "—").all()
    assert (by[(name["scheme1"], "table")][["weights", "squared", "decrease", "n_search"]]
            == "—").all()
    assert by[(name["scheme1"], "described")]["weights"] == "corrected"
    assert by[(name["scheme2"], "described")]["coupling"] == "—"
    assert by[(name["scheme2"], "table")]["n_search"] == "16"


def test_a_tracker_built_directly_refuses_the_search_settings_too():
    with pytest.raises(rik.OptionError, match="'pinv' does not read 'n_search'"):
        rik.TrackerOptions(newton=rik.NewtonOptions(n_search=8))


def test_a_variant_with_options_is_refused_and_options_alone_are_custom(setups):
    st = setups[("pendulum", 1)]
    own = rik.Scheme2Options(levels=3)
    with pytest.raises(rik.OptionError, match="variant='table' would not be read"):
        rik.solve(st.robot, st.path, st.q0, "scheme2", "table", options=own)
    loop = rik.solve(st.robot, st.path, st.q0, "scheme2", options=own)
    assert loop.variant == "custom" and loop.n_points == 9
    assert rik.solve(st.robot, st.path, st.q0, "scheme2", levels=3).variant == "described"


@pytest.mark.parametrize("variant, method", [(v, m) for v in opt.PRESETS for m in opt.PRESETS[v]])
def test_a_loop_s_options_read_back_through_json_give_the_same_options(variant, method):
    made = rik.options_for(method, variant, levels=3) if method in ("scheme2", "optimal") \
        else rik.options_for(method, variant, tol=2e-3)
    back = json.loads(json.dumps(made.as_dict()))
    assert rik.options_for(method, options=back) == made
    assert type(made).from_dict(back) == made


def test_options_as_a_dict_run_as_the_options_object_does_and_are_custom(setups):
    st = setups[("pendulum", 1)]
    as_dict = {"levels": 3, "newton": {"decrease": 0.25}}
    loop = rik.solve(st.robot, st.path, st.q0, "scheme2", options=as_dict)
    same = rik.solve(st.robot, st.path, st.q0, "scheme2", levels=3, decrease=0.25)
    assert loop.variant == "custom" and loop.n_points == 9
    assert np.array_equal(loop.q, same.q) and loop.options == same.options
    again = rik.solve(st.robot, st.path, st.q0, "scheme2", options=loop.options)
    assert np.array_equal(again.q, loop.q)
    # a dict applies to the defaults, not to a preset: the table's start is not taken
    assert rik.options_for("scheme2", options={"levels": 3}).start == "trajectory"
    # single changes still go on top of it
    assert rik.options_for("scheme2", options={"levels": 3}, tol=1e-4).newton.tol == 1e-4


@pytest.mark.parametrize("method, changes", [
    ("rmp", {"grid": 20, "q_ref": (0.1, 0.2, 0.3), "gain": 3.0}),
    ("optimal", {"intervals": 12, "coarse_levels": 2}),
    ("scheme1", {"grid": 20, "start": "q0", "optimise": False}),
    ("pinv", {"grid": 20, "tol": 5e-4}),
])
def test_a_real_loop_s_json_options_run_it_again(setups, method, changes):
    st = setups[("pendulum", 1)]
    loop = rik.solve(st.robot, st.path, st.q0, method, **changes)
    back = json.loads(loop.to_json())["options"]
    again = rik.solve(st.robot, st.path, st.q0, method, options=back)
    assert np.array_equal(again.q, loop.q) and again.options == loop.options


def test_a_loop_with_terms_runs_again_once_its_term_objects_are_put_back(setups):
    from rik.beyond.obstacles import Disc, ObstacleTerm

    st = setups[("pendulum", 1)]
    term = ObstacleTerm(st.robot, [Disc((0.5, 1.5), 0.2)])
    loop = rik.solve(st.robot, st.path, st.q0, "scheme2", levels=3, terms=(term,))
    assert loop.options["terms"] == ["ObstacleTerm"]
    with pytest.raises(rik.OptionError, match="'ObstacleTerm' are names"):
        rik.solve(st.robot, st.path, st.q0, "scheme2", options=loop.options)
    again = rik.solve(st.robot, st.path, st.q0, "scheme2",
                      options={**loop.options, "terms": (term,)})
    assert np.array_equal(again.q, loop.q)


def test_a_set_up_keeps_its_tolerance_unless_the_options_name_one():
    st = rik.paper_setup("puma", 1)  # its tolerance: the paper's 0.001 read in decimetres

    def tol(**changes):
        return st.solve("scheme2", **changes).options["newton"]["tol"]

    assert tol(levels=2) == st.tol
    assert tol(options={"levels": 2}) == st.tol
    assert tol(options={"levels": 2, "newton": {"decrease": 0.25}}) == st.tol
    assert tol(options={"levels": 2, "tol": 5e-4}) == 5e-4
    assert tol(options={"levels": 2, "newton": {"tol": 5e-4}}) == 5e-4
    assert tol(options=rik.Scheme2Options(levels=2)) == rik.NewtonOptions().tol  # the caller's
    assert tol(levels=2, newton={"decrease": 0.25}) == st.tol
    assert tol(levels=2, newton={"tol": 3e-4}) == 3e-4
    assert tol(levels=2, newton=rik.NewtonOptions()) == rik.NewtonOptions().tol  # the caller's


@pytest.mark.parametrize("bad, match", [
    ({"terms": "ObstacleTerm"}, "terms 'ObstacleTerm' are names"),
    ({"levels": 3, "grid": 20}, "'scheme2' does not read option 'grid'"),
    ({"newton": {"tolerance": 1e-4}}, "NewtonOptions has no option tolerance"),
    ({3: 4}, "option names are text, got \\[3\\]"),
    ({"newton": {None: 1}}, "option names are text, got \\[None\\]"),
    ({"newton": {"tol": 1e-4}, "tol": 1e-3}, "not both"),
    ({"terms": ["ObstacleTerm"]}, "'ObstacleTerm' are names .* give the term objects"),
    ({"levels": "four"}, "levels must be a number"),
    ([("levels", 3)], "reads Scheme2Options or a dict of its options, got list"),
])
def test_options_as_a_dict_are_refused_by_name_where_wrong(bad, match):
    with pytest.raises(rik.OptionError, match=match):
        rik.options_for("scheme2", options=bad)


@pytest.mark.parametrize("method", ["pinv", "rmp", "optimal"])
@pytest.mark.parametrize("terms", [["JointLimitTerm"], "JointLimitTerm"])
def test_terms_named_for_a_method_without_terms_are_refused_as_unread(method, terms):
    with pytest.raises(rik.OptionError, match=f"'{method}' does not read option 'terms'"):
        rik.options_for(method, options={"terms": terms})


def test_newton_may_be_a_dict_beside_the_options_too():
    opts = rik.options_for("pinv", newton={"tol": 1e-4, "max_iter": 50})
    assert opts.newton == rik.NewtonOptions(tol=1e-4, max_iter=50)
    # on top of the Newton settings already chosen, as single changes are
    opts = rik.options_for("scheme2", options={"newton": {"tol": 5e-4, "step": 0.005}},
                           newton={"decrease": 0.25})
    assert opts.newton == rik.NewtonOptions(tol=5e-4, step=0.005, decrease=0.25)


def test_drift_keeps_a_reference_it_is_given_and_refuses_what_solve_refuses(setups):
    from rik.beyond.drift import repeat_path

    st = setups[("pendulum", 1)]
    ref = (0.1, 0.2, 0.3)
    by_keyword = repeat_path(st.robot, st.path, st.q0, "rmp", cycles=1, grid=20, q_ref=ref)
    by_options = repeat_path(st.robot, st.path, st.q0, "rmp", cycles=1,
                             options=rik.RmpOptions(grid=20, q_ref=ref))
    alone = rik.solve(st.robot, st.path, st.q0, "rmp", grid=20, q_ref=ref)
    assert by_keyword[0]["length_deg"] == by_options[0]["length_deg"] == alone.length_deg
    assert by_options[0]["variant"] == "custom"
    with pytest.raises(rik.OptionError, match="variant='table' would not be read"):
        repeat_path(st.robot, st.path, st.q0, "rmp", cycles=1, variant="table",
                    options=rik.RmpOptions(grid=20))
    with pytest.raises(rik.OptionError, match="unknown variant"):
        repeat_path(st.robot, st.path, st.q0, "pinv", cycles=1, variant=["table"])


def test_drift_of_the_tracker_without_pull_needs_no_reference(setups):
    from rik.beyond.drift import repeat_path

    st = setups[("pendulum", 1)]
    records = repeat_path(st.robot, st.path, st.q0, "rmp", cycles=1, gain=0.0, grid=20)
    alone = rik.solve(st.robot, st.path, st.q0, "rmp", gain=0.0, grid=20)
    assert records[0]["length_deg"] == pytest.approx(alone.length_deg, rel=1e-12)
    assert records[0]["variant"] == "described"


def test_results_record_the_options_the_method_read(setups):
    st = setups[("pendulum", 1)]
    loop = rik.solve(st.robot, st.path, st.q0, "pinv", grid=20)
    assert set(loop.options) == {"grid", "newton"} and loop.options["grid"] == 20


def test_import_rik_loads_neither_matplotlib_nor_casadi():
    code = ("import rik, sys; bad = [m for m in ('matplotlib', 'casadi') if m in sys.modules]; "
            "assert not bad, bad")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_a_paper_solve_on_the_command_line_loads_no_scipy_pandas_or_pinocchio():
    # each of them costs a command-line call tenths of a second; the paper's paths need none
    code = "\n".join([
        "import runpy, sys",
        "sys.argv = ['rik', 'solve', '--robot', 'puma', '--path', '2', '--method', 'scheme2']",
        "try:",
        "    runpy.run_module('rik', run_name='__main__')",
        "except SystemExit as exc:",
        "    assert exc.code in (0, None), exc.code",
        "heavy = {'scipy', 'pandas', 'pinocchio', 'matplotlib', 'dask'}",
        "bad = sorted({m.split('.')[0] for m in sys.modules} & heavy)",
        "assert not bad, bad",
    ])
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)


def imported_modules(path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            yield "." * node.level + (node.module or "")
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)


@pytest.mark.parametrize("module", sorted(p.name for p in (ROOT / "core").glob("*.py")))
def test_the_core_imports_no_extension_and_no_book_helper(module):
    for name in imported_modules(ROOT / "core" / module):
        assert "beyond" not in name and "report" not in name, f"{module} imports {name}"
        assert "matplotlib" not in name and "casadi" not in name


# the paper's settings, and steps always of length Δ, which overshoot near the goal: there
# condition (17) fails and Δ is halved, so the comparison covers that branch too
@pytest.mark.parametrize("changes,min_halvings", [({}, 0), ({"full_step": False}, 1)])
def test_batched_newton_agrees_with_the_single_goal_step_row_by_row(changes, min_halvings):
    robot = rik.PlanarPendulum()
    rng = np.random.default_rng(7)
    qs = rng.uniform(-1, 1, (5, 3)) + np.deg2rad([0, 60, 60])
    goals = np.array([[0.5, 2.0], [1.0, 1.0], [2.0, 0.5], [-1.0, 1.5], [1.5, 1.5]])
    anchors = np.stack([qs + 0.2, qs - 0.4], axis=1)
    f = AnchorDistance(anchors)
    o = rik.NewtonOptions(**changes)
    batch = rik.newton(robot, qs, goals, quality=f, record=True, options=o)
    halvings = 0
    for i in range(len(qs)):
        one = AnchorDistance(anchors[i:i + 1])
        q, delta, moves = qs[i].copy(), o.step, 0
        for t in range(1, len(batch.path)):  # one entry per iteration of the batch
            if np.linalg.norm(goals[i] - robot.fk(q)) < o.tol:
                break  # this row has converged; the batch leaves it alone
            q, moved, length = newton_step(robot, q, goals[i], one, delta, o)
            delta = o.step if moved else 0.5 * length  # Δ halved when (17) fails
            moves, halvings = moves + moved, halvings + (not moved)
            assert np.allclose(q, batch.path[t][i], atol=1e-12), (i, t)
        assert moves == batch.iterations[i] and np.allclose(q, batch.q[i], atol=1e-12)
    assert batch.iterations.min() > 10  # enough steps for the comparison to mean something
    assert halvings >= min_halvings


def test_single_goal_step_without_f_is_the_capped_newton_step():
    robot = rik.PlanarPendulum()
    q = np.deg2rad([10.0, 40.0, 60.0])
    q1, moved, _ = newton_step(robot, q, [0.5, 2.0])
    assert moved and np.isclose(np.linalg.norm(q1 - q), np.deg2rad(paper.NEWTON_STEP_DEG))


def test_no_method_option_shadows_a_newton_setting():
    for name, method in rik.METHODS.items():
        own = {f.name for f in fields(method.options)} - {"newton"}
        assert not own & set(opt.NEWTON_FIELDS), name


def test_options_of_a_subclass_are_refused_not_half_read():
    # RmpOptions is a TrackerOptions with gain and q_ref, which pinv does not read
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(rik.OptionError, match="method 'pinv' reads TrackerOptions or a dict "
                                              "of its options, got RmpOptions"):
        rik.solve(st.robot, st.path, st.q0, "pinv", options=rik.RmpOptions(grid=20, gain=500.0))


def test_huge_integers_and_long_doubles_are_read_as_numbers():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(rik.OptionError, match="pinv: grid must be <= 65536"):
        rik.solve(st.robot, st.path, st.q0, "pinv", grid=10**400)  # no OverflowError
    loop = rik.solve(st.robot, st.path, st.q0, "scheme2", levels=3, delta=np.longdouble(0.5))
    assert type(loop.options["delta"]) is float
    assert json.loads(loop.to_json())["options"]["delta"] == 0.5


def test_newton_options_and_a_newton_setting_beside_them_are_refused():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(opt.OptionError, match=r"newton=NewtonOptions\(...\) or one by one \(tol=\), "
                                          r"not both"):
        st.solve("scheme2", tol=0.01, newton=rik.NewtonOptions(tol=0.002))
    loop = st.solve("scheme2", newton=rik.NewtonOptions(tol=0.002))
    assert loop.options["newton"]["tol"] == 0.002


@pytest.mark.parametrize("name", ["pinv", "rmp", "scheme1", "scheme2", "optimal"])
def test_each_method_function_takes_its_own_options_or_a_dict_and_refuses_others(name):
    # called directly, not through solve: RmpOptions(gain=50) given to the pseudo-inverse
    # tracker ran, ignoring the gain, and recorded it in the loop's options
    method = rik.METHODS[name]
    other = rik.RmpOptions(gain=50) if name != "rmp" else rik.TrackerOptions()
    st = rik.paper_setup("pendulum", 2)
    with pytest.raises(rik.OptionError, match=f"method '{name}' reads "
                                              f"{method.options.__name__} or a dict"):
        method.run(st.robot, st.path, st.q0, other)
    with pytest.raises(rik.OptionError, match="does not read option 'bogus'"):
        method.run(st.robot, st.path, st.q0, {"bogus": 1})
    grid = {"pinv": "grid", "rmp": "grid", "scheme1": "grid"}.get(name, "levels")
    small = {"grid": 16, "levels": 4}[grid]
    loop = method.run(st.robot, st.path, st.q0, {grid: small})
    assert loop.options[grid] == small  # read: the dict's value made the loop's grid
    assert loop.n_points == (small + 1 if grid == "grid" else 2 ** small + 1)


def test_condition_17_as_printed_creeps_far_too_slowly_to_converge():
    # open point 1 says that with c = 0 Scheme 2 stalls: twenty times the cap barely moves the
    # node, which at that pace would need a thousand times the preset's iterations per node
    from rik.report.readings import MAX_ITER_C0, c0_creep

    creep = c0_creep(("pendulum", 1))
    gained = creep["c0_start_miss"] - creep["c0_miss_long"]
    assert creep["c0_long_cap"] == 20 * MAX_ITER_C0
    assert 0 <= gained < 0.2 * creep["c0_start_miss"]  # not even a fifth of the way there
    assert creep["preset_iterations_per_node"] < MAX_ITER_C0 / 5
    assert creep["c0_more_iterations"] > 1000 * creep["preset_iterations_per_node"]
