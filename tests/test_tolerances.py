"""The tolerances of rik.tolerances against the numbers they are set from: each bound lies
between what is measured and what it is there to catch."""
import rik
from rik import paper
from rik.tolerances import TOLERANCES


def test_snapping_q0_moves_the_tracker_s_lengths_by_hundredths_of_a_degree():
    # the claim behind "snap_length_deg": the tracker's lengths move by hundredths of a degree
    # when the printed q(0) is snapped onto x(0); the tolerance states hundredths too
    from rik.report.tables import snapping_effects

    loops = {k: {("table", "pinv"): rik.paper_setup(*k).solve("pinv", "table")}
             for k in paper.SETUP_KEYS}
    change = snapping_effects(loops, methods=("pinv",))["length change [°]"].abs().max()
    assert 0.01 <= change < TOLERANCES["snap_length_deg"] < 0.1


def test_the_property_test_s_joint_step_bound_is_tighter_than_the_refusal_bound():
    # a sanity bound no tighter than what check_loop already refuses would check nothing
    from rik.tolerances import LOOP_BOUNDS

    assert TOLERANCES["loop_joint_step_deg"] < LOOP_BOUNDS["joint_step_deg"]


def test_the_sqp_iteration_bound_is_one_over_the_iterations_it_bounds():
    # "3 on the pendulum, 4 on the PUMA" (rik.tolerances): the bound one over the worst, so
    # that a line search cutting full steps short again (12 on the PUMA's Path 2) is caught
    from conftest import paper_loop
    from rik.beyond.optimal import optimal_loop

    iterations = {}
    for st in rik.paper_setups():
        best = optimal_loop(st.robot, st.path, st.q0, warm=paper_loop(st.key, "scheme2"))
        iterations[st.key] = best.info["sqp_iterations"]
    assert iterations == {("pendulum", 1): 3, ("pendulum", 2): 3, ("puma", 1): 4, ("puma", 2): 4}
    assert TOLERANCES["sqp_iterations_from_scheme2"] == max(iterations.values()) + 1


def test_the_property_test_s_sanity_bounds_lie_between_the_measured_and_the_unwinding():
    # rik.tolerances: measured on 240 loops, d/reach at most 2.3 % and joint steps at most 55°;
    # an unwinding segment jumps 140-360°. A bound over three times the worst measured d, or
    # at an unwinding jump, would let through what the property test is there to catch
    assert 0.023 < TOLERANCES["loop_mid_error_rel"] <= 3 * 0.023
    assert 55.0 < TOLERANCES["loop_joint_step_deg"] < 140.0
