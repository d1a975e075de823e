"""Settings of the elastic band and the two presets, ``described`` and ``table``.

Every point the paper leaves open (NOTES.md, open points 1-9) that changes a result is a
named field here or in :class:`rik.newton.NewtonOptions`:

=====================  =====================================================================
field                  open point
=====================  =====================================================================
newton.decrease        1  sufficient-decrease factor of condition (17)
newton.full_step       2  the whole Newton step once it is shorter than Δ
weights                4  eq. (8) with the weights of eq. (9) ('corrected') or as printed
coupling               5  eq. (11) with neighbours i−1, i+1 ('neighbours') or as printed
delta, grid, levels    6  δ of (13) and the candidate grids (s = j/200; 2⁸ dyadic intervals)
start, optimise        7  Scheme 1 from the current loop with null-space optimisation, or
                          plain Newton from q(0)
start, schedule        8  Scheme 2 level by level, or all nodes at once
squared                9  f with squared distances (the integrand of eq. 5)
=====================  =====================================================================
(Open point 3, the sign of ξ₂, is a convention: rik always descends f. Open point 10 is about
timing and lives in the benchmark.)
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields, replace

from .newton import NewtonOptions

STARTS = ("trajectory", "q0")
WEIGHTS = ("corrected", "printed")
SCHEDULES = ("levels", "all")
COUPLINGS = ("neighbours", "printed")


@dataclass(frozen=True)
class BandOptions:
    """Settings of the pseudo-inverse tracker and both elastic-band schemes.

    start     where a node's Newton run starts: 'trajectory' — the current loop at s, i.e. the
              interpolation of eqs. (8)-(9) between the neighbouring nodes (q(0) on the first,
              trivial loop) — or 'q0', always q(0).
    weights   'corrected' (node near s_i starts near q(s_i)) or 'printed' (eq. 8 as printed).
    optimise  null-space optimisation of f, eqs. (10)-(11) (ξ₂ ≠ 0); False is plain Newton.
    squared   f sums squared distances instead of distances.
    delta     δ of the stop criterion (13); segments whose midpoint distance d exceeds δ are
              refined until the grid is used up, so 0 refines to the full grid.
    grid      candidate node points s = j/grid (Scheme 1; the tracker's goals, Δs = 1/grid).
    levels    Scheme 2 refines dyadically to 2**levels intervals.
    schedule  Scheme 2: 'levels' (each level's new midpoints run together, coupled to their
              finished neighbours) or 'all' (every node at once from q(0), coupled to its
              neighbours' current iterates: the literal reading, NOTES open point 8).
    coupling  'neighbours' (i−1, i+1) or 'printed' (own iterate and i+1) in eq. (11).
    batch     solve the nodes of one level (Scheme 2) or phase (Scheme 1) as one vectorised
              Newton call (True) or one by one (False); the loop is the same.
    gain      c of the repetitive-motion tracker (method 'rmp'), per unit of s.
    obstacles discs to keep the arm away from (:class:`rik.obstacles.Disc`); they add a penalty
              to f of eqs. (10)-(11), weighted by ``obstacle_weight`` and active within
              ``obstacle_margin`` of a disc.
    newton    :class:`rik.newton.NewtonOptions`.
    """

    start: str = "trajectory"
    weights: str = "corrected"
    optimise: bool = True
    squared: bool = False
    delta: float = 0.0
    grid: int = 200
    levels: int = 8
    schedule: str = "levels"
    coupling: str = "neighbours"
    batch: bool = True
    gain: float = 10.0
    obstacles: tuple = ()
    obstacle_weight: float = 100.0
    obstacle_margin: float = 0.1
    newton: NewtonOptions = field(default_factory=NewtonOptions)

    def __post_init__(self):
        for name, allowed in (("start", STARTS), ("weights", WEIGHTS),
                              ("schedule", SCHEDULES), ("coupling", COUPLINGS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} must be one of {', '.join(allowed)}, "
                                 f"got {getattr(self, name)!r}")
        if not self.delta >= 0:
            raise ValueError(f"delta must be >= 0, got {self.delta}")
        if int(self.grid) != self.grid or self.grid < 2:
            raise ValueError(f"grid must be an integer >= 2, got {self.grid}")
        if int(self.levels) != self.levels or not 1 <= self.levels <= 16:
            raise ValueError(f"levels must be an integer in 1..16, got {self.levels}")
        if not self.gain >= 0:
            raise ValueError(f"gain must be >= 0, got {self.gain}")

    def with_(self, **changes) -> "BandOptions":
        """A copy with some fields changed; NewtonOptions fields may be given directly too."""
        newton_names = {f.name for f in fields(NewtonOptions)}
        own = {k: v for k, v in changes.items() if k not in newton_names}
        nw = {k: v for k, v in changes.items() if k in newton_names}
        unknown = set(own) - {f.name for f in fields(BandOptions)}
        if unknown:
            raise TypeError(f"unknown option(s): {', '.join(sorted(unknown))}")
        return replace(self, **own, newton=self.newton.with_(**nw) if nw else self.newton)

    def as_dict(self) -> dict:
        return asdict(self)


# The two presets. 'described' follows Section 2 of the paper; 'table' holds the readings
# whose numbers match Tables 1 and 2 (NOTES open points 7 and 8). Scheme 1 runs node after
# node, the sequential scheme the paper times; Scheme 2 runs each level as one batch.
PRESETS = {
    "described": {
        "pinv": BandOptions(),
        "scheme1": BandOptions(start="trajectory", optimise=True, batch=False),
        "scheme2": BandOptions(start="trajectory", optimise=True, schedule="levels"),
    },
    "table": {
        "pinv": BandOptions(),
        "scheme1": BandOptions(start="q0", optimise=False, batch=False),
        "scheme2": BandOptions(start="q0", optimise=True, schedule="levels"),
    },
}
VARIANTS = tuple(PRESETS)


def preset(variant: str, method: str) -> BandOptions:
    """The options of ``method`` under the preset ``variant`` ('described' or 'table')."""
    if variant not in PRESETS:
        raise ValueError(f"unknown variant {variant!r}; choose one of {', '.join(PRESETS)}")
    methods = PRESETS[variant]
    return methods.get(method, BandOptions())
