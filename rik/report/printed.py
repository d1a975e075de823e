"""The paper's printed settings as texts the book's prose quotes, read from :mod:`rik.paper`.

A chapter calls :func:`glue_printed` once; its prose then writes ``{glue:text}`paper_radius```
instead of typing 0.9, so that every printed value the book states has one source.
"""
from __future__ import annotations

from .. import paper
from ..core.options import NewtonOptions, Scheme1Options, Scheme2Options
from ..core.setups import PATH_SCALE, TOL_SCALE


def _num(x) -> str:
    return f"{x:g}"


def _point(p) -> str:
    return "(" + ", ".join(_num(v) for v in p) + ")"


def printed_values() -> dict[str, str]:
    """Glue name -> text of each printed value the prose quotes (numbers as printed), of the
    PUMA's scaled values (``puma_*``), which follow from them under our reading, and of rik's
    defaults for settings the paper leaves open (``rik_*``)."""
    c, r = paper.PATH_CENTER, paper.PATH_RADIUS
    s = PATH_SCALE["puma"]
    links = set(paper.PENDULUM_LINKS)
    values = {
        "paper_step_deg": _num(paper.NEWTON_STEP_DEG),          # Δ of the Newton runs
        "paper_tol": _num(paper.NEWTON_TOL),                     # their admissible error
        "paper_radius": _num(r),
        "paper_center": _point(c),
        "paper_center_xy": _point(c[:2]),
        # x(0) of Path 1 (eq. 20 at s = 0): the centre moved by R along x
        "paper_path1_x0_xy": _point((c[0] + r, c[1])),
        # our reading, not printed: the PUMA's numbers in decimetres, so its runs use the
        # paths and the tolerance scaled into metres (rik.core.setups)
        "puma_scale": _num(s),
        "puma_center_m": _point(tuple(s * v for v in c)),
        "puma_radius_m": _num(s * r),
        "puma_tol_m": _num(TOL_SCALE["puma"] * paper.NEWTON_TOL),
        "paper_q6_deg": _num(paper.Q0_DEG[("puma", 1)][5]),     # the same in every run
        "paper_computer": paper.COMPUTER,
        "paper_printed_deg": _num(paper.PRINTED_DEG),           # two decimals of a degree
    }
    if len(links) == 1:  # "all link lengths a_i = 1"
        values["paper_pendulum_link"] = _num(links.pop())
    values.update({f"paper_puma_{k}": _num(v) for k, v in paper.PUMA_PARAMETERS.items()})
    for method in ("pinv", "scheme1", "scheme2"):  # the same in all four experiments
        counts = {rows[method].n_points for rows in paper.TABLES.values()}
        if len(counts) == 1:
            values[f"paper_points_{method}"] = _num(counts.pop())
    # not printed: rik's own defaults for what the paper leaves open, as the prose quotes them
    newton, band = NewtonOptions(), Scheme2Options()
    values.update(rik_decrease=_num(newton.decrease), rik_n_search=_num(newton.n_search),
                  rik_delta=_num(band.delta), rik_levels=_num(band.levels),
                  rik_grid=_num(Scheme1Options().grid))
    return values


def glue_printed() -> None:
    """Glue every :func:`printed_values` entry into the running notebook (myst-nb), unshown
    (it returns nothing, so that a cell ending with it shows nothing either)."""
    from myst_nb import glue

    for name, text in printed_values().items():
        glue(name, text, display=False)


_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
          "eleven", "twelve")
_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def in_words(n: int) -> str:
    """A small whole number as the prose writes it: 'ten', not '10' (13 and above as digits).

    >>> in_words(10), in_words(25)
    ('ten', '25')
    """
    return _WORDS[n] if 0 <= n < len(_WORDS) else f"{n:,}"


def power_of_ten(x: float) -> str:
    """A tolerance such as 1e-6 as the prose writes it, '10⁻⁶' (other numbers as %g).

    >>> power_of_ten(1e-6), power_of_ten(2e-3)
    ('10⁻⁶', '0.002')
    """
    exponent = round(float(f"{x:e}".split("e")[1]))
    return f"10{str(exponent).translate(_SUPERSCRIPT)}" if x == 10.0 ** exponent else f"{x:g}"


def in_series(items) -> str:
    """'a', 'a and b', 'a, b and c'."""
    items = [str(i) for i in items]
    return " and ".join(items) if len(items) < 3 else ", ".join(items[:-1]) + " and " + items[-1]
