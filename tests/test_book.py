"""The book: structure of the sources, and every chapter executed with nbclient.

Each chapter runs once in a fresh kernel (the venv's own python3); the tests read back the
values it glued and assert them against the paper's, with the tolerances of rik.tolerances, and
check that every regenerated figure of the paper was drawn. The executed chapters are marked
``slow``: ``make test-slow`` and CI run them.
"""
import ast
import functools
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

os.environ["JUPYTER_PREFER_ENV_PATH"] = "1"  # the venv's kernelspec, not a user-level one

import jupytext  # noqa: E402
import nbclient  # noqa: E402
import yaml  # noqa: E402

from rik import paper  # noqa: E402
from rik.tolerances import TOLERANCES  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
BOOK = ROOT / "book"
PAPER_FIGURES = {"fig-1", "fig-2", "fig-3", "fig-4", "fig-5", "fig-6", "fig-7", "fig-8",
                 "fig-9", "fig-10"}


# the top level the design fixes: nothing else is committed there (a scratch script was, once)
TOP_LEVEL = {"book", "rik", "tests", "_config.yml", "_toc.yml", "requirements.txt", "README.md",
             "Makefile", "pyproject.toml", ".ci", ".gitignore"}


def test_the_top_level_holds_what_the_design_fixes():
    if not (ROOT / ".git").exists() or shutil.which("git") is None:
        pytest.skip("not a git checkout")
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True,
                           check=True).stdout.split()
    extra = sorted({f.split("/")[0] for f in files} - TOP_LEVEL)
    assert not extra, f"committed at the top level beyond the design: {extra}"


def toc_files():
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [toc["root"]] + [c["file"] for c in toc.get("chapters", [])]
    return [ROOT / f"{f}.md" for f in files]


# the executable chapters: every page of the toc that is a notebook (not the front page or
# the references)
CHAPTERS = [p for p in toc_files() if "kernelspec:" in p.read_text()]


def test_every_chapter_is_in_the_toc():
    listed = set(toc_files())
    on_disk = {p for p in BOOK.glob("*.md")}
    assert on_disk - listed == set(), "chapters missing from _toc.yml"
    assert all(p.exists() for p in listed)


def test_no_committed_notebook_has_outputs():
    tracked = subprocess.run(["git", "ls-files", "*.ipynb"], cwd=ROOT, capture_output=True,
                             text=True).stdout.split()
    for name in tracked:
        nb = jupytext.read(ROOT / name)
        for cell in nb.cells:
            assert not cell.get("outputs") and not cell.get("execution_count"), name


# what only the library may do: solve kinematics, optimise, or name an algorithm of its own
ALGORITHM_CALLS = ("np.linalg.solve", "np.linalg.lstsq", "scipy.optimize",
                   "scipy.linalg", "solve_banded", "minimize(", "casadi")
ALGORITHM_NAMES = ("newton", "scheme", "sqp", "kkt", "jacobian", "pseudo_inverse", "track")


@pytest.mark.parametrize("chapter", CHAPTERS, ids=lambda p: p.stem)
def test_chapters_are_python3_notebooks_without_algorithm_code(chapter):
    nb = jupytext.read(chapter)
    assert nb.metadata["kernelspec"]["name"] == "python3"
    code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
    # chapters call rik and plot; algorithms live in the library (small presentation helpers
    # may be defined in the chapter that uses them)
    assert not [c for c in ALGORITHM_CALLS if c in code]
    tree = ast.parse(code)
    defined = [n.name.lower() for n in ast.walk(tree)
               if isinstance(n, (ast.FunctionDef, ast.ClassDef))]
    assert not [d for d in defined if any(a in d for a in ALGORITHM_NAMES)], defined


def test_the_kernel_is_this_environments_python():
    from jupyter_client.kernelspec import KernelSpecManager

    argv0 = KernelSpecManager().get_kernel_spec("python3").argv[0]
    exe = Path(sys.executable if argv0 in ("python", "python3") else argv0)
    assert Path(sys.prefix) in exe.resolve().parents or exe.resolve() == Path(sys.executable).resolve()


def documented_rerun_command():
    """The shell command that book/index.md gives for rerunning a chapter."""
    text = (BOOK / "index.md").read_text()
    block = re.search(r"```sh\n(.*?)\n```", text, re.S).group(1)
    return [line for line in block.splitlines() if "jupytext" in line][0]


@pytest.mark.slow
def test_the_documented_rerun_command_executes_a_chapter(tmp_path):
    """Runs the command of book/index.md as written, from a copy of the repository's layout.

    Only the location of the environment is adapted: `.venv/bin/` is this test's own
    environment when the repository has no `.venv` of its own (a worktree sharing a venv).
    """
    command = documented_rerun_command()
    env_words, words = [], shlex.split(command)
    while "=" in words[0]:
        env_words.append(words.pop(0))
    if (ROOT / ".venv").exists():  # the command runs from the repository's root
        words[0] = str(ROOT / words[0])
    else:
        words[0] = words[0].replace(".venv/bin", str(Path(sys.executable).parent))
    source = Path(words[-1])
    (tmp_path / source.parent).mkdir(parents=True)
    shutil.copy(ROOT / source, tmp_path / source)
    env = dict(os.environ, **dict(w.split("=", 1) for w in env_words))
    out = subprocess.run(words, cwd=tmp_path, env=env, capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    nb = jupytext.read(tmp_path / source.with_suffix(".ipynb"))
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(c.get("execution_count") for c in code)
    assert any(o.get("output_type") == "display_data" for c in code for o in c["outputs"])


@functools.lru_cache(maxsize=None)
def executed(name):
    nb = jupytext.read(BOOK / f"{name}.md")
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(BOOK)}})
    client.execute()
    glued, figures = {}, {}
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        for out in cell.get("outputs", []):
            meta = out.get("metadata", {})
            if "scrapbook" in meta:
                # during execution myst-nb prefixes the MIME types (application/papermill.record/)
                text = next(v for k, v in out["data"].items() if k.endswith("text/plain"))
                try:
                    glued[meta["scrapbook"]["name"]] = ast.literal_eval(text)
                except (ValueError, SyntaxError):
                    glued[meta["scrapbook"]["name"]] = text
        fig = cell.metadata.get("mystnb", {}).get("figure", {}).get("name")
        if fig:
            figures[fig] = any("image/png" in o.get("data", {}) for o in cell.get("outputs", []))
    return glued, figures


@pytest.mark.slow
@pytest.mark.parametrize("chapter", CHAPTERS, ids=lambda p: p.stem)
def test_chapter_executes_and_draws_its_figures(chapter):
    glued, figures = executed(chapter.stem)
    assert glued, "a chapter states computed numbers through glue"
    assert all(figures.values()), f"figures without an image: {[k for k, v in figures.items() if not v]}"


@pytest.mark.slow
def test_every_paper_figure_is_regenerated():
    names = set()
    for chapter in CHAPTERS:
        names |= set(executed(chapter.stem)[1])
    assert PAPER_FIGURES <= names


@pytest.mark.slow
def test_the_front_page_states_the_report_s_verdict():
    # the front page says first what was reproduced: the same counts as the report's
    front, report = executed("index")[0], executed("10-report")[0]
    assert (front["front_n"], front["front_ok"]) == (report["n_substantive"],
                                                     report["n_substantive_reproduced"])
    assert front["front_scheme_n"] == report["n_scheme_rows"]
    assert front["front_table_own"] == report["n_table_own"]
    assert front["front_table_ok"] == front["front_scheme_n"]  # every scheme row reproduced
    assert (front["front_desc_ok"], front["front_desc_own"]) == (report["n_described_ok"],
                                                                 report["n_described_own"])
    # "the tracker is reproduced": every one of its substantive checks
    assert front["front_tracker_ok"] == front["front_tracker_n"] > 0


@pytest.mark.slow
def test_introduction_shows_the_open_and_the_closed_loop():
    g = executed("01-introduction")[0]
    assert g["intro_pinv_gap"] > 1.0 and g["intro_band_gap"] == 0.0
    assert g["intro_band_err"] < paper.NEWTON_TOL
    assert g["intro_band_len"] < g["intro_pinv_len"]  # "it is even shorter"
    assert g["intro_pinv_err"] < paper.NEWTON_TOL  # "to within the Newton tolerance"


@pytest.mark.slow
def test_one_node_s_run_and_the_damped_inverse():
    g = executed("02-newton")[0]
    # Fig. 2: both runs reach the goal; the optimised one ends nearer the minimiser of f and
    # nearer the least distance from q(0) than plain Newton, which is already close to it
    assert g["fig2_err"] < paper.NEWTON_TOL
    assert g["fig2_run_off"] < g["fig2_plain_off"] and g["fig2_dist"] < g["fig2_plain_dist"]
    assert 0 <= g["fig2_run_gap"] < g["fig2_plain_gap"]
    # the damped inverse bounds the step where the plain one grows as 1/ε, and the run from
    # the stretched arm uses it and still reaches its goal
    assert g["sing_damped_max"] * 1e3 < g["sing_plain_max"] and g["sing_damped_steps"] >= 1
    assert g["sing_err"] < paper.NEWTON_TOL


@pytest.mark.slow
def test_the_stop_criterion_and_the_full_grids():
    g = executed("03-elastic-band")[0]
    # eq. (13): with δ the refinement stops as soon as d <= δ, before the full grid
    assert g["fig1_s1_d"] <= g["fig1_delta"] and g["fig1_s2_d"] <= g["fig1_delta"]
    assert g["fig1_s1_points"] < g["full_s1_n"] and g["fig1_s2_points"] < g["full_s2_n"]
    # δ = 0: the full grids have the paper's point counts (pendulum, Path 2) ...
    printed = paper.TABLES[("pendulum", 2)]
    assert (g["full_s1_n"], g["full_s2_n"]) == (printed["scheme1"].n_points,
                                                printed["scheme2"].n_points)
    # ... and d ends of the order of the Newton tolerance (each node may miss by up to it),
    # falling with the number of nodes a little less steeply than the -2 of interpolation
    assert g["full_s1_d"] < 3 * paper.NEWTON_TOL and g["full_s2_d"] < 3 * paper.NEWTON_TOL
    # the error of eq. (7), an average along s, is smaller than d, the largest midpoint error
    assert 0 < g["full_s1_err"] < g["full_s1_d"] and 0 < g["full_s2_err"] < g["full_s2_d"]
    assert -2 < g["slope_s1"] < -1 and -2 < g["slope_s2"] < -1


@pytest.mark.slow
def test_initial_configurations_and_puma_scale():
    g = executed("04-models-paths")[0]
    assert g["pend_miss_max"] < TOLERANCES["q0_miss"]
    assert g["puma_miss_max"] < TOLERANCES["q0_miss"]  # on 0.1·x(0) ...
    assert g["puma_miss_full"] > 1.0  # ... and nowhere near the printed x(0)
    assert g["puma_x0_norm"] > g["puma_reach"]
    # the printed circle is partly within reach, the printed Path 2 nowhere ("none at all")
    assert 0 < g["puma_p1_within_pct"] < 50 and g["puma_p2_nearest"] > g["puma_reach"]
    assert g["puma_q6_col"] == 0.0


@pytest.mark.slow
@pytest.mark.parametrize("chapter,robot", [("05-pendulum", "pendulum"), ("06-puma", "puma")])
def test_tables_reproduced_in_the_book(chapter, robot):
    g = executed(chapter)[0]
    for p in (1, 2):
        rows = paper.TABLES[(robot, p)]
        assert abs(g[f"len_{robot}{p}_pinv"] - rows["pinv"].length_deg) < TOLERANCES["pinv_length_deg"]
        for method in ("scheme1", "scheme2"):
            ours = g[f"len_{robot}{p}_{method}_table"]
            assert abs(ours / rows[method].length_deg - 1) < TOLERANCES["scheme_length_rel"]
        assert g[f"qend_max_diff_{robot}{p}"] < TOLERANCES["final_q_deg"]
        # the tracker's gap, against the one the paper's printed q(0) and q(1) leave
        q0, q1 = paper.Q0_DEG[(robot, p)], paper.PINV_FINAL_DEG[(robot, p)]
        gap = sum((b - a) ** 2 for a, b in zip(q0, q1)) ** 0.5
        gap_key = f"p{p}_gap" if robot == "pendulum" else f"puma{p}_gap"
        assert abs(g[gap_key] - gap) < len(q0) ** 0.5 * TOLERANCES["final_q_deg"]
    if robot == "pendulum":
        # Path 1: the closed loops are shorter than the open one, as the paper remarks
        assert max(g["len_pendulum1_scheme1_table"], g["len_pendulum1_scheme2_table"]) < g[
            "len_pendulum1_pinv"]
        # Path 2: the three lengths lie close, as the paper's do (each within its tolerance)
        longest = max(r.length_deg for r in paper.TABLES[("pendulum", 2)].values())
        slack = TOLERANCES["pinv_length_deg"] + 2 * TOLERANCES["scheme_length_rel"] * longest
        assert abs(g["p2_spread"] - g["p2_spread_paper"]) < slack
    else:
        assert g["puma1_s1_described_gain"] > 0  # described Scheme 1 shorter than the table's
    # the chapter's opening verdict: every substantive number reproduced; as described, all
    # the pendulum's scheme lengths and, on the PUMA, Scheme 2's only
    assert g["brief_ok"] == g["brief_n"] > 0
    assert g["brief_scheme_n"] == 4
    assert g["brief_desc_ok"] == (4 if robot == "pendulum" else 2)
    # the tables' reading lies nearest its own printed row in every scheme row; the described
    # preset in fewer ("only", says the chapter: the paper's rows lie closer than the tolerance)
    assert g["brief_table_own"] == 4
    assert g["brief_desc_own"] < 4


@pytest.mark.slow
def test_reproduction_report_verdicts():
    g = executed("10-report")[0]
    # every substantive check reproduced, and counted apart from the by-construction ones
    # every printed number of Tables 1-2 and Section 3: per set-up q(0) on x(0), three lengths,
    # three point counts (by construction) and the tracker's q(1), of which the PUMA's q6 is by
    # construction (eq. (19) has no q6)
    keys, finals = paper.SETUP_KEYS, sum(len(q) for q in paper.PINV_FINAL_DEG.values())
    substantive = 3 * len(keys) + finals - sum(k[0] == "puma" for k in keys)
    assert g["n_substantive_reproduced"] == g["n_substantive"] == substantive
    assert g["n_other_reproduced"] == g["n_other"]
    assert g["n_substantive"] + g["n_other"] == g["n_checks"] == g["n_reproduced"]
    assert g["n_checks"] == 7 * len(keys) + finals
    assert g["puma_s2_offset_max"] < 100 * TOLERANCES["scheme_length_rel"]
    assert g["described_pend_worst"] <= 0.0  # described never longer on the pendulum
    # snapping q(0) onto x(0) moves the tracker by hundredths of a degree; the schemes stay
    # within the tolerance of the tables
    assert g["snap_pinv_max"] < TOLERANCES["snap_length_deg"]
    assert g["snap_s2_max_pct"] < 100 * TOLERANCES["scheme_length_rel"]
    assert g["batch_same_loop"] is True
    # all but q(0) twice and the first node, s = 1/2, of the paper's 257-point Scheme 2 loop
    assert g["other_nodes"] == paper.TABLES[("pendulum", 1)]["scheme2"].n_points - 3
    assert g["n_claims_hold_table"] == g["n_claims"] == 5
    # as described the claims on lengths hold (those on times are the page's to say: the
    # described Scheme 1 is not much slower than Scheme 2)
    assert all(c not in g["claims_held_described"] for c in (
            "the closed loops are shorter than the tracker's", "barely depend on the path"))
    # the paper's own spreads between its paths (Tables 1 and 2), which set the reading of
    # "almost the same": 253.05 / 253.78, 241.41 / 254.48 and 344.26 / 237.84
    assert g["pend_spread_pinv_paper"] == pytest.approx(0.288, abs=1e-3)
    assert g["pend_spread_max_paper"] == pytest.approx(5.414, abs=1e-3)
    assert g["puma_spread_min_paper"] == pytest.approx(44.745, abs=1e-3)
    # the described preset misses only the PUMA's Scheme 1 rows (open point 7), and the
    # tables' reading is the closer on every scheme row
    assert g["n_scheme_rows"] == g["n_table_closer"] == 2 * len(keys)
    assert g["n_described_ok"] == g["n_scheme_rows"] - 2
    assert g["described_missed"].count("the PUMA's Scheme 1") == 2
    # what the text says of Figs. 6, 7, 9 and 10 (tracker open, schemes closed) holds
    assert g["n_figures_hold"] == g["n_figures_checked"] == len(keys)
    assert 0 < g["tracker_worst"] <= 1


@pytest.mark.slow
def test_open_points_page():
    g = executed("open-points")[0]
    assert g["c0_stalls"] >= 1  # condition (17) as printed stalls (open point 1)
    assert g["search_stalls"] == 0  # "between c = 0.25 and 0.75 every run converges"
    # open point 8: all nodes at once overshoots the table by far more than the tolerance on
    # every set-up, while level by level from q(0) matches it. (The bound was 10 times the
    # tolerance with the PUMA's tolerance in metres; in decimetres PUMA Path 2 overshoots by
    # 4.8 %, 9.6 times, so the bound is 5 times now: lowered with the reading, reported.)
    assert g["all_excess_min"] > 5 * 100 * TOLERANCES["scheme_length_rel"]
    shortest = min(paper.TABLES[k]["scheme2"].length_deg for k in paper.SETUP_KEYS)
    assert g["levels_dev_max"] < TOLERANCES["scheme_length_rel"] * shortest  # degrees
    # open point 11: with the tolerance in metres both PUMA Scheme 2 cells are high; in
    # decimetres both are within the tolerance of the tables and more lengths fit to 0.1 %
    assert g["screen_metres_p1"] > 0 and g["screen_metres_p2"] > 0
    assert max(abs(g["screen_preset_p1"]), abs(g["screen_preset_p2"])) < abs(
        g["screen_metres_p1"])
    assert g["screen_preset_within"] > g["screen_metres_within"]
    assert g["final_dm_max"] < TOLERANCES["final_q_deg"]
    # the report: the tolerance is wider than the 1-D search's settings move a length, but not
    # than reading the PUMA's tolerance in metres moves one (Path 2's Scheme 2, table reading)
    assert g["search_spread_pct"] < 100 * TOLERANCES["scheme_length_rel"]
    assert g["screen_metres_p2"] - g["screen_preset_p2"] > 100 * TOLERANCES["scheme_length_rel"]
    # open point 1: the c = 0 node creeps (a fifth of the way in twenty times the cap at most)
    assert g["c0_miss_long"] > 0.8 * g["c0_start_miss"]


def test_chapter_code_fits_the_page():
    for chapter in CHAPTERS:
        nb = jupytext.read(chapter)
        for cell in nb.cells:
            if cell.cell_type == "code":
                wide = [line for line in cell.source.splitlines() if len(line) > 88]
                assert not wide, f"{chapter.name}: {wide[0]}"


# a cell that calls none of these only derives values from earlier results for the prose
COMPUTES = ("rik.", "report.", "plots.", "beyond.", "placement.", "import ", "solve",
            "newton(", "manifold_minimum", "repeat_path", "optimise_start", "loop_clearance",
            "self_motion", "manifold_lengths", "pseudo_inverse", "_figure(", "pinocchio_tip",
            "panda(")


def test_glue_only_cells_are_hidden():
    for chapter in CHAPTERS:
        nb = jupytext.read(chapter)
        for cell in nb.cells:
            if cell.cell_type == "code" and "glue(" in cell.source and not any(
                    k in cell.source for k in COMPUTES):
                tags = cell.metadata.get("tags", [])
                assert "remove-input" in tags or "hide-input" in tags, (
                    f"{chapter.name}: {cell.source.splitlines()[0]}")


def test_open_points_are_linked_not_cited_from_outside():
    for chapter in CHAPTERS:
        text = chapter.read_text()
        # no pointer to a document outside the repository (a notes file, the shared folder)
        assert not re.search(r"\b[N]OTES\b|reproduction notes|\.\./shared", text)
        # every "open point N" in prose is the text of a link to its entry
        unlinked = re.sub(r"\{ref\}`[^`]*`", "", text)
        bare = re.findall(r"[Oo]pen points? \d+", unlinked)
        if chapter.stem != "open-points":  # whose headings are the entries themselves
            assert not bare, f"{chapter.name}: {bare}"


# a reference in the API page's table: {py:func}`module.name`, with the number of the
# equation it implements when that is not the row's own ({ref}`20 <eq-20>` beside Circle)
API_ENTRY = re.compile(r"\{py:\w+\}`([^`]+)`(?:\s*\(\{ref\}`(\d+) <eq-\d+>`\))?")


def test_every_function_the_api_page_names_for_an_equation_names_it():
    import importlib
    import inspect

    import rik  # noqa: F401  (imports rik.beyond, whose optimal_loop the page names)

    rows = [line for line in (BOOK / "api.md").read_text().splitlines()
            if line.startswith("| ") and not line.startswith("| eq.")]
    assert len(rows) >= 18  # eqs. (1)-(19), (8) and (9) in one row
    for row in rows:
        number, _, where = [c.strip() for c in row.strip().strip("|").split("|")]
        numbers = re.findall(r"\((\d+)\)", number)
        for name, own in API_ENTRY.findall(where):
            module, _, attr = name.rpartition(".")
            try:
                obj = getattr(importlib.import_module(module), attr)
            except ImportError:  # a method or property: module.Class.attr
                module, _, cls = module.rpartition(".")
                obj = getattr(getattr(importlib.import_module(module), cls), attr)
            doc = inspect.getdoc(obj) or ""
            for n in [own] if own else numbers:
                assert re.search(rf"\({n}\)|[Ee]qs?\. {n}\b", doc), (
                    f"api.md maps eq. ({n}) to {name}, whose docstring does not name it")


@pytest.mark.slow
def test_the_optimal_loop_and_repeated_cycles():
    g = executed("07-optimal")[0]
    assert g["opt_energy_min"] >= 0.0  # no loop has less energy than the optimum
    assert g["ipopt_diff_max"] < 0.01 and g["ipopt_kkt_max"] < 1e-9
    # the scaling section: every growth exponent glued, and the same optimum at every size
    assert {f"growth_{r}_{m}" for r in ("pendulum", "puma")
            for m in ("scheme2", "optimal", "ipopt")} <= set(g)
    assert g["scaling_same_optimum"] < 0.01
    assert g["drift_pinv_max"] > 3 * g["drift_pinv_first"] > 0 and g["drift_loops_max"] == 0.0
    assert 0 < g["drift_rmp_last"] < 2.0


@pytest.mark.slow
def test_the_extensions_of_section_4():
    g = executed("08-extensions")[0]
    assert g["obst_free_clear"] < 0 < g["obst_avoid_clear"] and g["obst_closed"] is True
    assert g["place_n"] >= 225 and g["place_n_ok"] > 100
    assert g["q0_scan_best_2"] < g["q0_scan_paper_2"]
    # the paper's placement against the best on the grid (it is not on the grid's centres)
    assert g["place_paper_vs_best"].endswith("% more than") and 0 < g["place_n_shorter"] < g[
        "place_n_ok"]
    assert g["q0_scan_best_1"] <= g["q0_scan_paper_1"] and g["q0_scan_gain_1"] >= 0
    # "circles that enclose the base are the expensive ones", even with the class without a
    # turn of joint 1 computed for them (winding='best')
    assert g["place_enclosing_mean"] > g["place_other_mean"]


@pytest.mark.slow
def test_a_real_arm():
    pytest.importorskip("pink")
    g = executed("09-real-arm")[0]
    assert g["arm_pin_gap"] < 1e-10 and g["arm_paper_gap"] < 1e-12
    assert g["arm_pos_closed"] is True and g["arm_pose_closed"] is True
    assert g["arm_pos_scheme2_err"] < 1e-3
    assert g["arm_pos_optimal_len"] <= g["arm_pos_scheme2_len"]
    assert g["arm_pose_optimal_len"] <= g["arm_pose_scheme2_len"]
    assert g["arm_pos_scheme2_len"] < 1.01 * g["arm_pos_optimal_len"]   # "hard to tell apart"
    assert g["arm_pose_optimal_len"] > g["arm_pos_optimal_len"]         # one redundant DOF left
    assert g["arm_pos_limit"] == 0.0 and g["arm_pose_limit"] == 0.0 and g["arm_limit_margin"] > 0
    # the angle error obeys the weighted tolerance (nodes exactly, midpoints nearly)
    assert g["arm_pose_scheme2_ang"] < 1.1 * g["arm_tol_angle"]
    assert g["arm_pose_optimal_pos"] < 1e-3
    # the joint-limit term through the schemes' option terms: more clearance, still closed
    assert g["lim_kept_closed"] is True and g["lim_kept_err"] < 1e-3
    assert g["lim_kept_clear"] > g["lim_plain_clear"] and g["lim_kept_len"] > g["arm_pos_scheme2_len"]
    # pink: drifts without a posture task; nearly, not exactly, closed with one; rik closes
    assert g["pink_free_first_min"] > 1.0 and g["pink_free_last_max"] > g["pink_free_first_min"]
    assert 0 < g["pink_held_gap_min"] <= g["pink_held_gap_max"] < 0.1
    assert g["pink_held_err_max"] < 1e-3 and g["pink_held_over_min"] > 0
    assert g["pink_high_err"] > g["pink_low_err"]  # a larger posture cost, a larger task error
    assert g["rik_closed_gap_max"] == 0.0
    # the pendulum through its URDF file: the same kinematics to rounding, and a Scheme 2 loop
    # that differs from the closed form's only as much as the tolerance lets the nodes move
    assert g["urdf_fk_gap"] < 1e-12
    assert g["urdf_s2_len_pct"] < 100 * TOLERANCES["scheme_length_rel"]
    # the table's drift run (its cycle 1) is the same solve as the chapter's own
    assert 100 * abs(g["urdf_s2_len"] / g["closed_s2_len"] - 1) == pytest.approx(
        g["urdf_s2_len_pct"], rel=1e-9)
    assert 0 < g["urdf_s2_node_gap"] < 1.0
    # the recipe for one's own arm, from the file by its name: the same loop, node for node
    assert g["recipe_gap"] == 0.0 and g["recipe_beyond"] == "no joint leaves its limits"
    assert g["choose_opt_shorter"] > 0 and g["choose_pink_gap"] > 1.0
