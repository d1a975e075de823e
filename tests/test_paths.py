"""Paths: the paper's two curves and users' CSV paths with their errors."""
import numpy as np
import pytest

import rik
from rik.core.paths import PathError


@pytest.mark.parametrize("number", [1, 2])
def test_paper_paths_are_closed(number):
    p = rik.make_path(number)
    assert np.allclose(p(0.0), p(1.0), atol=1e-12)
    assert p(np.linspace(0, 1, 7)).shape == (7, 3)
    assert rik.make_path(number, dim=2)(0.3).shape == (2,)


def test_path_equations():
    s = 0.3
    c, si = np.cos(2 * np.pi * s), np.sin(2 * np.pi * s)
    assert np.allclose(rik.make_path(1)(s), [1 + 0.9 * c, 1 + 0.9 * si, 0.9 * c])  # eq. (20)
    y2 = 1 + 0.9 * np.sin(np.pi * s) - 0.225 * np.cos(8 * np.pi * s)
    assert np.allclose(rik.make_path(2)(s), [1 + 0.9 * si, y2, 0.9 * c])  # eq. (21)


def write(tmp_path, text, name="p.csv"):
    f = tmp_path / name
    f.write_text(text)
    return f


def square(close=True):
    rows = ["x,y", "2,0", "0,2", "-2,0", "0,-2"] + (["2,0"] if close else [])
    return "\n".join(rows) + "\n"


def test_csv_path_is_periodic_and_passes_waypoints(tmp_path):
    p = rik.read_path_csv(write(tmp_path, square()))
    assert p.dim == 2 and np.allclose(p(0.0), [2, 0]) and np.allclose(p(1.0), [2, 0])
    assert np.allclose(p(p.knots[:-1]), p.points)
    h = 1e-6  # periodic spline: the tangent at the seam is continuous
    assert np.allclose((p(h) - p(0)) / h, (p(1) - p(1 - h)) / h, atol=1e-3)


def test_csv_with_z_for_a_planar_arm_drops_z(tmp_path):
    p = rik.read_path_csv(write(tmp_path, "x,y,z\n1,0,5\n0,1,5\n-1,0,5\n1,0,5\n"), dim=2)
    assert p.dim == 2


@pytest.mark.parametrize("text,message", [
    ("", "empty"),
    ("a,b\n1,2\n", "header"),
    ("x,y\n", "no waypoints"),
    ("x,y\n1,0\n0,one\n1,0\n", "row 2: not a number"),
    # float() reads '1_5' as 15 and refuses nothing around a space inside: typos, refused
    ("x,y\n1,0\n0,1_5\n-1,0\n1,0\n", "row 2: not a number in '0,1_5'"),
    ("x,y\n1,0\n0,1 5\n-1,0\n1,0\n", "row 2: not a number"),
    ("x,y\n1,0\n0,nan\n-1,0\n1,0\n", "row 2: y is nan"),
    ("x,y\n1,0\ninf,1\n-1,0\n1,0\n", "row 2: x is inf"),
    ("x,y\n1,0\n0,1\n1,0\n", "at least 3 distinct waypoints, got 2$"),
    ("x,y\n1,0\n", "at least 3 distinct waypoints, got 1 row$"),  # not "got 0"
    ("x,y\n1,0\n0,1,2\n", "row 2: expected 2 values"),
    ("x,y\n1,0\n0,1\n0,1\n-1,0\n1,0\n", "rows 2 and 3 repeat"),
    ("x,y\n1,0\n0,1\n-1,0\n0,-1\n", "open"),
])
def test_bad_csv_is_refused_with_where(tmp_path, text, message):
    with pytest.raises(PathError, match=message):
        rik.read_path_csv(write(tmp_path, text))


def test_open_path_is_accepted_when_asked_to_close(tmp_path):
    p = rik.read_path_csv(write(tmp_path, square(close=False)), close=True)
    assert len(p.points) == 4 and np.allclose(p(1.0), p(0.0))


def test_missing_file_and_3d_task_without_z(tmp_path):
    with pytest.raises(PathError, match="cannot read"):
        rik.read_path_csv(tmp_path / "nope.csv")
    with pytest.raises(PathError, match="needs columns x, y, z"):
        rik.read_path_csv(write(tmp_path, square()), dim=3)


@pytest.mark.parametrize("tol", [-1.0, 0.0, float("nan"), "x", True])
def test_the_tolerance_of_a_path_is_a_positive_number(tol):
    pts = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(ValueError, match="tol must be a positive number or None"):
        rik.path_from_points(pts, tol=tol)


def test_repeats_closer_than_a_given_tol_name_it():
    pts = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(PathError, match=r"repeat the same point \(closer than 1e\+09, tol\)"):
        rik.path_from_points(pts, tol=1e9)



def test_a_repeat_names_the_size_of_the_path_as_it_was_given():
    # the closing row lies just outside the other rows' box: the tolerance is still a part of
    # the size of the rows as given (the box's diagonal, sqrt(2) here), not the rounding
    pts = [[0, 0], [1, 0], [1, 1], [0.5, 0.5], [0.5, 0.5], [-1e-7, 0]]
    with pytest.raises(PathError, match=r"rows 4 and 5 repeat the same point \(closer than "
                                        r"1\.41e-06, a 1e-06 part of the path's size\)"):
        rik.path_from_points(pts)

def test_a_path_callable_must_give_arrays_of_points():
    st = rik.paper_setup("pendulum", 1)
    with pytest.raises(PathError, match="the path must return a numpy array for an array of s, "
                                        "got list"):
        rik.solve(st.robot, lambda s: st.path(s).tolist(), st.q0, "pinv")
    with pytest.raises(PathError, match=r"the path gives shape \(1, 2\) for one s"):
        rik.solve(st.robot, lambda s: np.atleast_2d(st.path(s)) if np.ndim(s) == 0
                  else st.path(s), st.q0, "pinv")


@pytest.mark.parametrize("dim", [4, 1, "2", True])
def test_a_dimension_other_than_2_or_3_is_refused_by_name(tmp_path, dim):
    with pytest.raises(PathError, match=r"dim must be 2 \(x, y\) or 3 \(x, y, z\), got "):
        rik.read_path_csv(write(tmp_path, square()), dim=dim)


def test_a_path_open_by_a_hundred_thousandth_is_refused():
    # x(1) − x(0) = 1e-5 (1, 1): far above the bound, 1e-9 of the path's size (1.8)
    from rik.core.paths import Circle, check_path

    with pytest.raises(PathError, match=r"the path is open: x\(1\) is 1.41e-05 from x\(0\)"):
        check_path(rik.PlanarPendulum(), lambda s: Circle(dim=2)(s) + 1e-5 * np.asarray(s)[..., None])


def test_a_last_waypoint_repeating_the_first_names_the_rows():
    with pytest.raises(PathError, match="rows 4 and 1 repeat"):
        rik.path_from_points(np.array([[0.0, 0], [1, 0], [0, 1], [0, 0], [0, 0]]))
