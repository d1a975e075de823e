"""Options per method, and the two presets as small sets of differences.

Each method reads its own frozen dataclass of options (as ``scipy.optimize.minimize`` reads
per-method ``options``); the Newton settings shared by every method are nested once, as
:class:`NewtonOptions`. Where the paper prints a setting (Δ = 0.5°, tolerance 0.001, Δs = 1/200)
the default is read from :mod:`rik.paper`, not typed again. An option the method does not
read is refused by name, and so is one that the other settings leave unread
(:meth:`MethodOptions.ignored`: e.g. ``squared`` with ``optimise=False``): named as a change
(:meth:`MethodOptions.with_`, the keywords of :func:`rik.core.solve.solve`, ``--set``), even at
its default value; in an options object or a dict (:meth:`MethodOptions.from_dict`, which reads
back a loop's recorded options, every setting named), when set to other than its default.

=====================  ==================================================================
method                 options class
=====================  ==================================================================
``pinv``               :class:`TrackerOptions`
``rmp``                :class:`RmpOptions`
``scheme1``            :class:`Scheme1Options`
``scheme2``            :class:`Scheme2Options`
``optimal``            :class:`rik.beyond.optimal.OptimalOptions` (an extension)
=====================  ==================================================================

Every point the paper leaves open that changes a result is a named option; the book's page
*Open points* lists them with the readings each option selects.
"""
from __future__ import annotations

import decimal
import math
import numbers
from collections.abc import Mapping
from dataclasses import MISSING, asdict, dataclass, field, fields, replace
from typing import ClassVar

import numpy as np

from .. import paper


class OptionError(ValueError):
    """An option the chosen method does not read, or a value it cannot take."""


# Upper bounds of the sizes a method accepts: beyond them a run would take hours or all memory
MAX_LEVELS = 16  # 2**16 + 1 = 65,537 node points: the finest dyadic grid a loop may ask for
MAX_INTERVALS = 2 ** MAX_LEVELS  # the same bound on a uniform grid (tracker, Scheme 1, optimal)
MAX_SEARCH = 1024  # splits of the 1-D search of eqs. (16)-(17); the presets use 16


def check_number(owner, name, value, *, low=None, high=None, integer=False, low_open=False):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise OptionError(f"{owner}: {name} must be a number, got {value!r}")
    if not isinstance(value, (int, np.integer)) and not math.isfinite(value):
        raise OptionError(f"{owner}: {name} must be finite, got {value!r}")
    if not integer:  # a whole number beyond any float (10**400) is not a finite setting
        try:
            float(value)
        except OverflowError:
            try:
                digits = f"{len(str(abs(int(value))))} digits"
            except ValueError:  # beyond Python's int-to-text limit (4300 digits by default)
                digits = "more digits than Python prints"
            raise OptionError(f"{owner}: {name} must be finite, got a whole number of "
                              f"{digits}") from None
    if integer and int(value) != value:
        raise OptionError(f"{owner}: {name} must be a whole number, got {value!r}")
    if integer and not isinstance(value, (int, np.integer)):
        raise OptionError(f"{owner}: {name} must be an integer, got {value!r}")
    if low is not None and (value <= low if low_open else value < low):
        raise OptionError(f"{owner}: {name} must be {'>' if low_open else '>='} {low}, "
                          f"got {value!r}")
    if high is not None and value > high:
        raise OptionError(f"{owner}: {name} must be <= {high}, got {value!r}")


def plain_numbers(options):
    """Numpy scalars among a frozen options object's fields become Python numbers: a uint8
    grid would overflow in 2**levels, and a loop's options must be written as JSON."""
    for f in fields(options):
        value = getattr(options, f.name)
        if isinstance(value, np.floating):  # .item() keeps a longdouble a longdouble
            object.__setattr__(options, f.name, float(value))
        elif isinstance(value, np.generic):
            object.__setattr__(options, f.name, value.item())


def check_choice(owner, name, value, allowed):
    if value not in allowed:
        raise OptionError(f"{owner}: {name} must be one of {', '.join(allowed)}, got {value!r}")


# whole turns of a named winding class at most: a joint's turns as a 32-bit integer (numpy's
# default on some platforms; a larger one would be an overflow, not a loop)
MAX_TURNS = 2**31 - 1


def check_winding(owner, value):
    """A winding class as the options hold it: 'best', 'path' or 'none' (``WINDINGS``),
    or the class itself, a tuple of whole turns per joint (:mod:`rik.core.winding`)."""
    if isinstance(value, str) and value in WINDINGS:
        return value
    if (isinstance(value, (tuple, list, np.ndarray)) and np.ndim(value) == 1 and len(value)
            and all(isinstance(t, (int, np.integer)) and not isinstance(t, (bool, np.bool_))
                    and abs(int(t)) <= MAX_TURNS for t in value)):
        return tuple(int(t) for t in value)
    raise OptionError(f"{owner}: winding must be one of {', '.join(WINDINGS)} or whole turns "
                      f"per joint, such as (1, 0, -1); got {value!r}")


def check_flag(owner, name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise OptionError(f"{owner}: {name} must be True or False, got {value!r}")


@dataclass(frozen=True)
class NewtonOptions:
    """Settings of the Newton algorithm, eq. (6) with eqs. (14)-(17); shared by every method.

    Attributes
    ----------
    step : float
        Δ of eq. (16), the largest norm of one configuration change, radians
        (the paper's 0.5°, :data:`rik.paper.NEWTON_STEP_DEG`).
    tol : float
        Stop when ‖x_f − k(q)‖ < tol, task units (the paper's 0.001, :data:`rik.paper.NEWTON_TOL`).
    full_step : bool
        Take the whole Newton step once it is shorter than Δ (open point 2).
    decrease : float
        Sufficient-decrease factor c of condition (17): a step that also moves in the null space
        must achieve the fraction c of the error drop of the pure Newton step of the same
        length; c = 0 is (17) as printed, which can stall (open point 1).
    n_search : int
        Number of candidate splits of the 1-D search of eqs. (16)-(17).
    singular_threshold : float
        Where the smallest singular value of J is below this fraction of ‖J‖ (its Frobenius
        norm) the damped pseudo-inverse Jᵀ(JJᵀ + γ‖J‖²I)⁻¹ replaces J#
        (:func:`rik.core.newton.pseudo_inverse`); in (0, 1): at 0 a singular J would be
        inverted undamped, and as σ_min(J) ≤ ‖J‖/√m, a threshold of 1/√m or more damps
        every J of an m-dimensional task.
    damping : float
        γ of the damped pseudo-inverse, relative to ‖J‖² (so that neither depends on the
        task's unit of length).
    max_iter : int
        Iteration cap per goal; reaching it raises :class:`rik.core.newton.NewtonError`.
    min_step : float
        Δ is halved when no admissible step exists; below this the run has stalled.
    """

    step: float = float(np.deg2rad(paper.NEWTON_STEP_DEG))
    tol: float = paper.NEWTON_TOL
    full_step: bool = True
    decrease: float = 0.5
    n_search: int = 16
    singular_threshold: float = 1e-3
    damping: float = 1e-4
    max_iter: int = 20000
    min_step: float = 1e-12

    def __post_init__(self):
        plain_numbers(self)
        who = "NewtonOptions"
        check_number(who, "step", self.step, low=0, low_open=True)
        check_number(who, "tol", self.tol, low=0, low_open=True)
        check_flag(who, "full_step", self.full_step)
        check_number(who, "decrease", self.decrease, low=0)
        if not self.decrease < 1:
            raise OptionError(f"{who}: decrease must lie in [0, 1), got {self.decrease!r}")
        check_number(who, "n_search", self.n_search, low=2, high=MAX_SEARCH, integer=True)
        check_number(who, "singular_threshold", self.singular_threshold, low=0, low_open=True)
        if not self.singular_threshold < 1:
            raise OptionError(f"{who}: singular_threshold is a fraction of ‖J‖ and must lie in "
                              f"(0, 1), got {self.singular_threshold!r}")
        check_number(who, "damping", self.damping, low=0, low_open=True)
        check_number(who, "max_iter", self.max_iter, low=1, integer=True)
        check_number(who, "min_step", self.min_step, low=0, low_open=True)
        if not self.min_step < self.step:
            raise OptionError(f"{who}: min_step must be smaller than step")

    def with_(self, **changes) -> "NewtonOptions":
        """A copy with some fields changed."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise OptionError(f"NewtonOptions has no option {', '.join(sorted(unknown))}")
        return replace(self, **changes)


NEWTON_FIELDS = tuple(f.name for f in fields(NewtonOptions))
# why the search settings go unread where a Newton run has no quality function f
NO_SEARCH = ("its Newton runs have no quality function f, so the search of eqs. (16)-(17) "
             "never runs")


def changed(options, name) -> bool:
    """True when the field ``name`` of a dataclass instance differs from its default."""
    f = next(f for f in fields(options) if f.name == name)
    default = f.default_factory() if f.default_factory is not MISSING else f.default
    return getattr(options, name) != default


def _named(owner, what, values) -> dict:
    """``values`` as a dict of option names, or an error that says what it is instead."""
    if not isinstance(values, Mapping):
        raise OptionError(f"{owner}: {what} are a dict of option names, got "
                          f"{type(values).__name__}")
    odd = [k for k in values if not isinstance(k, str)]
    if odd:
        raise OptionError(f"{owner}: option names are text, got {odd!r}"[:300])
    return dict(values)


def real_numbers(values, what, error=OptionError) -> np.ndarray:
    """``values`` as a float array, or ``error`` saying ``what`` when they are not finite real
    numbers (text, complex numbers, booleans, rows of different lengths, NaN); numbers held as
    Python objects (an object array, Fractions, Decimals) are real numbers too."""
    try:
        a = np.asarray(values)
    except ValueError:  # rows of different lengths
        raise error(f"{what} (a flat sequence), got rows of different lengths") from None
    if a.dtype.kind == "O" and all(isinstance(v, (numbers.Real, decimal.Decimal))
                                   and not isinstance(v, (bool, np.bool_)) for v in a.flat):
        a = a.astype(float)
    if a.dtype.kind not in "iuf":
        raise error(f"{what}: real numbers in radians, got {values!r}"[:300])
    a = a.astype(float)
    if not np.isfinite(a).all():
        raise error(f"{what}: finite numbers, got a NaN or infinite value")
    return a


@dataclass(frozen=True)
class MethodOptions:
    """What every method's options share: the nested Newton settings and a checked update."""

    method = "method"  # the name of the method these options belong to (class constant)
    # Newton settings this method's runs never read (class constant)
    newton_unread: ClassVar[tuple] = ()
    newton: NewtonOptions = field(default_factory=NewtonOptions)

    def __post_init__(self):
        plain_numbers(self)
        self.check()
        self._refuse(self.unread())

    def _refuse(self, unread):
        """OptionError naming the options of ``unread`` ({name: why}), grouped by reason."""
        by_reason = {}
        for name, why in unread.items():
            by_reason.setdefault(why, []).append(repr(name))
        if by_reason:
            raise OptionError(f"method {self.method!r} does not read " + "; nor ".join(
                f"{', '.join(names)}: {why}" for why, names in by_reason.items()))

    def check(self):
        """Check each option's value; a subclass checks its own after ``super().check()``."""
        if not isinstance(self.newton, NewtonOptions):
            raise OptionError(f"{self.method}: newton must be NewtonOptions, got {self.newton!r}")

    def ignored(self) -> dict:
        """{name: why} of the options (own or Newton settings) that the other settings of these
        options leave unread, whatever their values. A subclass adds its own combinations to
        ``super().ignored()``."""
        return {n: NO_SEARCH for n in self.newton_unread}

    def unread(self) -> dict:
        """The :meth:`ignored` options set to other than their default: the options are
        refused with them, by name."""
        own = {f.name for f in fields(self)}
        return {n: why for n, why in self.ignored().items()
                if changed(self if n in own else self.newton, n)}

    def reads(self, name) -> bool:
        """True when a run with these options reads the option ``name``."""
        return name in self.names() and name not in self.ignored()

    @classmethod
    def names(cls) -> tuple:
        """The option names this method reads (its own, then the Newton settings)."""
        return tuple(f.name for f in fields(cls) if f.name != "newton") + tuple(
            n for n in NEWTON_FIELDS if n not in cls.newton_unread)

    def with_(self, **changes) -> "MethodOptions":
        """A copy with options changed; Newton settings may be named directly (``tol=1e-4``).

        An option the method does not read is an error that names the option and the method,
        and so is one that the other settings leave unread (:meth:`ignored`), even at its
        default value: it was named, so it was meant to act.
        """
        new = self._changed(changes)
        nested = changes.get("newton")
        named = [k for k in changes if k != "newton"] + (
            list(nested) if isinstance(nested, Mapping) else [])
        ignored = new.ignored()
        new._refuse({k: ignored[k] for k in named if k in ignored})
        return new

    def _changed(self, changes) -> "MethodOptions":
        """:meth:`with_` without its refusal of named options left unread at their defaults
        (those :meth:`as_dict` writes, which :meth:`from_dict` reads back)."""
        own_names = {f.name for f in fields(self)}
        unknown = [k for k in changes if k not in own_names and k not in NEWTON_FIELDS]
        if unknown:
            raise OptionError(
                f"method {self.method!r} does not read option{'s' if len(unknown) > 1 else ''} "
                f"{', '.join(repr(k) for k in unknown)}; it reads "
                f"{', '.join(n for n in self.names() if n not in NEWTON_FIELDS and self.reads(n))}"
                " and the Newton "
                f"settings {', '.join(n for n in NEWTON_FIELDS if self.reads(n))}")
        own = {k: v for k, v in changes.items() if k in own_names}
        if isinstance(own.get("newton"), Mapping):  # newton={"tol": 1e-4}: on top of these
            own["newton"] = self.newton.with_(**_named(self.method, "newton", own["newton"]))
        newton = {k: v for k, v in changes.items() if k in NEWTON_FIELDS and k not in own_names}
        if newton and "newton" in own:  # which tol would it be: newton's or the one named?
            raise OptionError(f"give the Newton settings as newton=NewtonOptions(...) or one by "
                              f"one ({', '.join(f'{k}=' for k in newton)}), not both")
        if newton:
            own["newton"] = own.get("newton", self.newton).with_(**newton)
        return replace(self, **own)

    @classmethod
    def from_dict(cls, values) -> "MethodOptions":
        """The options a mapping names, on top of the defaults, as ``scipy.optimize.minimize``
        takes ``options=`` as a dict. Newton settings may be named one by one or nested as
        ``newton`` (a mapping or :class:`NewtonOptions`), as :meth:`as_dict` writes them, so
        ``loop.options`` (also read back from a loop's JSON export) gives the options that
        made the loop. Terms of f must be the term objects: a loop's options only name them.

        >>> Scheme2Options.from_dict({"levels": 4, "newton": {"tol": 1e-4}}).newton.tol
        0.0001
        """
        changes = _named(cls.method, "options", values)
        terms = changes.get("terms")
        named = []
        if "terms" in {f.name for f in fields(cls)}:  # else refused below as an unread option
            named = [terms] if isinstance(terms, str) else [
                t for t in terms or () if isinstance(t, str)]
        if named:
            raise OptionError(f"{cls.method}: terms {', '.join(map(repr, named))} are names (as "
                              "a loop's options record them); give the term objects themselves")
        return cls()._changed(changes)

    def as_dict(self) -> dict:
        """The options as a JSON-ready dict (terms by their names); :meth:`from_dict` reads
        it back."""
        out = asdict(self)
        if "terms" in out:
            out["terms"] = [type(t).__name__ for t in self.terms]
        if out.get("q_ref") is not None:
            out["q_ref"] = list(out["q_ref"])
        return out


PINV_GRID = round(1 / paper.PINV_DS)  # the tracker's goals x(iΔs), Δs = 0.005: 200 intervals


@dataclass(frozen=True)
class TrackerOptions(MethodOptions):
    """Options of the pseudo-inverse tracker of Section 3 (``method='pinv'``).

    Attributes
    ----------
    grid : int
        Goals x(iΔs), Δs = 1/grid (the paper's Δs = 0.005, :data:`rik.paper.PINV_DS`).
    newton : NewtonOptions
    """

    method = "pinv"
    newton_unread: ClassVar[tuple] = ("n_search", "decrease")  # its Newton has no f
    grid: int = PINV_GRID

    def check(self):
        super().check()
        check_number(self.method, "grid", self.grid, low=2, high=MAX_INTERVALS, integer=True)


@dataclass(frozen=True)
class RmpOptions(TrackerOptions):
    """Options of the repetitive-motion tracker (``method='rmp'``, beyond the paper).

    Its other fields, ``grid`` and ``newton``, are those of :class:`TrackerOptions`.

    Attributes
    ----------
    gain : float
        κ, the pull towards ``q_ref`` per unit of s.
    q_ref : tuple or None
        The configuration the tracker is pulled towards (radians); q(0) when None.
    """

    method = "rmp"
    gain: float = 10.0
    q_ref: tuple | None = None

    def check(self):
        super().check()
        check_number(self.method, "gain", self.gain, low=0)
        if self.q_ref is not None:
            q = real_numbers(self.q_ref, "rmp: q_ref is a configuration")
            if q.ndim != 1:
                raise OptionError(f"rmp: q_ref is a configuration (a flat sequence), got an "
                                  f"array of shape {q.shape}")
            object.__setattr__(self, "q_ref", tuple(float(v) for v in q))

    def ignored(self) -> dict:
        ignored = super().ignored()
        if self.gain == 0:
            ignored["q_ref"] = "with gain=0 nothing pulls the tracker towards q_ref"
        return ignored


STARTS = ("trajectory", "q0")
# the winding class of a closed loop on a path round the base (rik.core.winding): 'path',
# the one the path's winding suggests; 'none'; or 'best', chosen among the candidates as
# BandOptions' docstring says
WINDINGS = ("best", "path", "none")
WEIGHTS = ("corrected", "printed")
SCHEDULES = ("levels", "all")
COUPLINGS = ("neighbours", "printed")


@dataclass(frozen=True)
class BandOptions(MethodOptions):
    """What both elastic-band schemes read.

    Attributes
    ----------
    start : {'trajectory', 'q0'}
        Where a node's Newton run starts: on the current loop at s (the interpolation of
        eqs. (8)-(9) between its neighbours; q(0) on the first, trivial loop) or always at q(0).
    optimise : bool
        Null-space optimisation of f, eqs. (10)-(11) (ξ₂ ≠ 0); False is plain Newton.
    squared : bool
        f sums squared distances instead of distances (open point 9).
    delta : float
        δ of the stop criterion (13); 0 refines to the full grid (open point 6).
    batch : bool
        Solve the nodes that do not depend on one another as one vectorised Newton call
        (True) or one by one (False); the loop is the same.
    terms : tuple
        Extra terms of the quality function f (objects with batched ``value(q)`` and
        ``gradient(q)``), e.g. :class:`rik.beyond.obstacles.ObstacleTerm`.
    winding : {'best', 'path', 'none'} or tuple of int
        On a path round the base, the loop's winding class (:mod:`rik.core.winding`): 'path'
        turns the winding joint as often as the path goes round its axis (for a pose task,
        with the joint nearest the tool turning back), 'none' turns no joint, 'best' computes
        each class it may take and keeps the one of lowest energy, eq. (5), within the joint
        limits first (:func:`rik.core.winding.least_energy_class`); or the class
        itself, whole turns per joint (the loop ends at q(0) + 2πk). The paper's paths do not
        go round the base: there the three names give the same loop.
    newton : NewtonOptions
    """

    start: str = "trajectory"
    optimise: bool = True
    squared: bool = False
    delta: float = 0.0
    batch: bool = True
    terms: tuple = ()
    winding: str | tuple = "best"

    def check(self):
        super().check()
        check_choice(self.method, "start", self.start, STARTS)
        object.__setattr__(self, "winding", check_winding(self.method, self.winding))
        check_flag(self.method, "optimise", self.optimise)
        check_flag(self.method, "squared", self.squared)
        check_flag(self.method, "batch", self.batch)
        check_number(self.method, "delta", self.delta, low=0)
        if not isinstance(self.terms, (tuple, list)):
            raise OptionError(f"{self.method}: terms is a tuple of terms of f, got {self.terms!r}")
        terms = tuple(self.terms)
        for t in terms:
            if not (callable(getattr(t, "value", None)) and callable(getattr(t, "gradient", None))):
                raise OptionError(f"{self.method}: a term of f needs value(q) and gradient(q), "
                                  f"got {t!r}")
        object.__setattr__(self, "terms", terms)

    def ignored(self) -> dict:
        ignored = super().ignored()
        if not self.optimise:  # plain Newton: no f, so neither its terms nor the search
            why = "f acts only through the null-space optimisation, which optimise=False turns off"
            ignored.update(dict.fromkeys(("terms", "squared"), why))
            ignored.update(dict.fromkeys(("n_search", "decrease"), f"with optimise=False {NO_SEARCH}"))
        return ignored


@dataclass(frozen=True)
class Scheme1Options(BandOptions):
    """Options of Scheme 1, the sequential elastic band (``method='scheme1'``).

    Its other fields (``start``, ``optimise``, ``squared``, ``delta``, ``terms``,
    ``winding``, ``newton``) are those of :class:`BandOptions`.

    Attributes
    ----------
    weights : {'corrected', 'printed'}
        Eq. (8) with λ and 1 − λ swapped, so that a node near s_i starts near q(s_i), or as
        printed (open point 4).
    grid : int
        Candidate node points s = j/grid (open point 6).
    batch : bool
        False (default) solves node after node, as the paper describes; True solves the nodes of
        one phase as one batch (the same loop: they depend only on nodes of earlier phases).
    """

    method = "scheme1"
    weights: str = "corrected"
    grid: int = PINV_GRID
    batch: bool = False

    def check(self):
        super().check()
        check_choice(self.method, "weights", self.weights, WEIGHTS)
        check_number(self.method, "grid", self.grid, low=2, high=MAX_INTERVALS, integer=True)

    def ignored(self) -> dict:
        ignored = super().ignored()
        if self.start == "q0":
            ignored["weights"] = ("weights choose the interpolated start of eq. (8); with "
                                  "start='q0' there is none")
        return ignored


@dataclass(frozen=True)
class Scheme2Options(BandOptions):
    """Options of Scheme 2, the parallel elastic band (``method='scheme2'``).

    Its other fields (``start``, ``optimise``, ``squared``, ``delta``, ``batch``, ``terms``,
    ``winding``, ``newton``) are those of :class:`BandOptions`.

    Attributes
    ----------
    levels : int
        Dyadic refinement to 2**levels intervals (2**levels + 1 points; open point 6).
    schedule : {'levels', 'all'}
        'levels': each level's new midpoints run together, each coupled to its two finished
        neighbours (then eq. (11) reduces to eq. (10)); 'all': every node at once from q(0),
        coupled to its neighbours' current iterates (open point 8).
    coupling : {'neighbours', 'printed'}
        Eq. (11) with the neighbours i−1, i+1, or as printed: the node's own iterate and i+1
        (open point 5). Only the 'all' schedule has iterates to couple to.
    """

    method = "scheme2"
    levels: int = 8
    schedule: str = "levels"
    coupling: str = "neighbours"

    def check(self):
        super().check()
        check_number(self.method, "levels", self.levels, low=1, high=MAX_LEVELS, integer=True)
        check_choice(self.method, "schedule", self.schedule, SCHEDULES)
        check_choice(self.method, "coupling", self.coupling, COUPLINGS)
        if self.schedule == "all" and not self.batch:
            raise OptionError("scheme2: schedule='all' couples every node to its neighbours' "
                              "iterates, so it cannot run node by node (batch=False)")

    def ignored(self) -> dict:
        ignored = super().ignored()
        if self.schedule == "all":
            ignored["delta"] = ("schedule='all' solves every node at once, so the stop criterion "
                                "(13) has no segments to skip")
        if self.schedule == "levels":
            ignored["coupling"] = ("coupling chooses which iterates eq. (11) uses for nodes run "
                                   "at once; with schedule='levels' a node's neighbours are "
                                   "finished nodes and it is pulled towards both, as in eq. (10)")
        elif not self.optimise:
            ignored["coupling"] = ("coupling chooses which iterates eq. (11) uses, and "
                                   "optimise=False turns f off")
        return ignored


# The options class of each method of the core; extensions add theirs (rik.core.solve.register).
OPTIONS = {"pinv": TrackerOptions, "rmp": RmpOptions, "scheme1": Scheme1Options,
           "scheme2": Scheme2Options}

# A preset is a small set of differences from the defaults, per method it covers.
# 'described' follows Section 2 of the paper; 'table' holds the readings whose numbers match
# Tables 1 and 2 (open points 7 and 8): plain Newton from q(0) for Scheme 1, and every node of
# Scheme 2 started at q(0).
PRESETS = {
    "described": {"pinv": {}, "rmp": {}, "scheme1": {}, "scheme2": {}, "optimal": {}},
    "table": {"pinv": {}, "scheme1": {"start": "q0", "optimise": False},
              "scheme2": {"start": "q0"}},
}
VARIANTS = tuple(PRESETS)


def method_options(cls, options) -> MethodOptions:
    """``options`` as a method's options class ``cls``: None gives its defaults, a dict its
    options on top of them (as ``scipy.optimize.minimize`` takes ``options=``), an instance
    of ``cls`` itself is taken as it is; anything else (another method's options, even a
    subclass's, whose fields this method would not read) is an OptionError naming the method.

    >>> method_options(Scheme2Options, {"levels": 4}).levels
    4
    """
    if options is None:
        return cls()
    if type(options) is cls:
        return options
    if isinstance(options, Mapping):
        return cls.from_dict(options)
    raise OptionError(f"method {cls.method!r} reads {cls.__name__} or a dict of its options, "
                      f"got {type(options).__name__}")


def preset(variant: str, method: str, options_class=None) -> MethodOptions:
    """The options of ``method`` under the preset ``variant`` ('described' or 'table').

    >>> preset("table", "scheme1").start
    'q0'
    """
    if not isinstance(variant, str) or variant not in PRESETS:
        raise OptionError(f"unknown variant {variant!r}; choose one of {', '.join(PRESETS)}")
    if method not in PRESETS[variant]:
        covered = ", ".join(PRESETS[variant])
        raise OptionError(f"the preset {variant!r} has no reading of method {method!r} "
                          f"(it covers {covered})")
    cls = options_class or OPTIONS[method]
    return cls().with_(**PRESETS[variant][method])
