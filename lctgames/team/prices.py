"""Prices of anarchy and stability of a game's equilibria (see :mod:`lctgames.team` for
the convention).  Whether learners reached the team optimum is judged with the learning
run, in :mod:`lctgames.learning.team_outcome`.

References
----------
Koutsoupias, E. & Papadimitriou, C. (1999), "Worst-case equilibria", STACS.
Anshelevich, E. et al. (2004), "The price of stability for network design with fair
cost allocation", FOCS.
Roughgarden, T. & Tardos, É. (2002), "How bad is selfish routing?", J. ACM 49:236-259
(Pigou's example, price of anarchy 4/3).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

from lctgames.core.numeric import payoff_span
from lctgames.equilibria.nash import Equilibrium, EquilibriumSet, nash_equilibria
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.team.optimum import TeamOptimum, team_matrix, team_optimum

#: How :func:`price_ratio` and :class:`Price` define the prices (also in the README).
PRICE_CONVENTION = (
    "gap = team value at the optimum - team value at the equilibrium (>= 0); "
    "ratio (>= 1) = team overhead at the equilibrium / at the optimum when the optimum "
    "is <= 0 (costs, e.g. team EI), optimum / equilibrium value when that is > 0 "
    "(welfare), undefined when the signs differ"
)


# ---------------------------------------------------------------------------------------
# Prices of anarchy and stability


def price_ratio(optimum: float, value: float, eps: float = 0.0) -> float | None:
    """The ratio form of a price (see :data:`PRICE_CONVENTION`).

    Parameters
    ----------
    optimum : float
        Team value ``V*`` of the optimum.
    value : float
        Team value ``V_e <= V*`` of an equilibrium.
    eps : float
        Values within ``eps`` of zero (or of each other) count as equal.

    Returns
    -------
    float or None
        ``(−V_e) / (−V*)`` when ``V* <= 0`` (ratio of overheads: costs such as team
        EI); ``V* / V_e`` when ``V_e > 0`` (welfare); ``inf`` when the denominator is
        zero and the numerator is not; 1 when they are equal; None when ``V* > 0 > V_e``
        (no meaningful ratio: use the gap).

    Examples
    --------
    >>> price_ratio(-0.6, -1.0)  # team EI 1.0 at the equilibrium, 0.6 at the optimum
    1.6666666666666667
    >>> price_ratio(6.0, 2.0)  # Prisoner's Dilemma: welfare 6 vs 2
    3.0
    """
    if abs(optimum - value) <= eps:
        return 1.0
    if optimum <= eps:
        if abs(optimum) <= eps:
            return math.inf
        return (-value) / (-optimum)
    if value > eps:
        return optimum / value
    if abs(value) <= eps:
        return math.inf
    return None


@dataclass(frozen=True)
class Price:
    """A price of anarchy or stability for one class of equilibria.

    Attributes
    ----------
    kind : {"anarchy", "stability"}
    over : {"symmetric", "ess", "nash"}
        The class of equilibria: symmetric Nash equilibria, ESS, or all equilibria.
    reference : {"symmetric", "joint"}
        The optimum compared with: the best symmetric mix (for "symmetric" and
        "ess") or the best joint profile (for "nash").
    optimum : float
        Team value of that optimum.
    value : float
        Team value of the class's worst (anarchy) or best (stability) equilibrium.
    equilibrium : int
        That equilibrium's index in the equilibrium list.
    ratio : float or None
        See :func:`price_ratio`.
    gap : float
        ``optimum − value`` (>= 0): team payoff lost.
    """

    kind: str
    over: str
    reference: str
    optimum: float
    value: float
    equilibrium: int
    ratio: float | None
    gap: float

    def to_dict(self) -> dict:
        """Plain-JSON form; ``ratio`` is null when undefined or infinite (then the gap
        says how much was lost)."""
        return {
            "over": self.over,
            "reference": self.reference,
            "ratio": json_ratio(self.ratio),
            "gap": self.gap,
            "value": self.value,
            "optimum": self.optimum,
            "equilibrium": self.equilibrium,
        }


_CLASSES = ("symmetric", "ess", "nash")


def json_ratio(r: float | None) -> float | None:
    """A ratio as JSON shows it: None when undefined or infinite (then the gap says how
    much was lost), else a float.

    >>> json_ratio(1.5), json_ratio(math.inf), json_ratio(None)
    (1.5, None, None)
    """
    return None if r is None or not math.isfinite(r) else float(r)


@dataclass(frozen=True, eq=False)
class TeamAnalysis:
    """Team optimum and prices of one game's equilibria under a team measure.

    Attributes
    ----------
    game : str
        Name of the game whose equilibria are evaluated.
    optimum : TeamOptimum
        Of the team measure.
    values : tuple of float
        Team value (in the measure) of every equilibrium, in the list's order.
    anarchy, stability : dict
        ``{"symmetric": Price | None, "ess": Price | None, "nash": Price | None}``;
        None when the class is empty (no ESS, or no symmetric strategies).
    complete : bool
        The equilibrium list is complete and the symmetric optimum exact (otherwise
        the worst equilibrium may be missing or the optimum a local one).
    convention : str
        :data:`PRICE_CONVENTION`.
    """

    game: str
    optimum: TeamOptimum
    values: tuple
    anarchy: dict
    stability: dict
    complete: bool
    convention: str = PRICE_CONVENTION
    notes: tuple = field(default=())

    def to_dict(self) -> dict:
        """``team_optimum``, ``price_of_anarchy`` and ``price_of_stability`` (each by
        class: ``symmetric``, ``ess``, ``nash``), ``team_values`` per equilibrium."""

        def prices(d):
            return {k: (None if v is None else v.to_dict()) for k, v in d.items()}

        return {
            "team_optimum": self.optimum.to_dict(),
            "price_of_anarchy": prices(self.anarchy),
            "price_of_stability": prices(self.stability),
            "team_values": [float(v) for v in self.values],
            "team_game": self.game,
            "team_complete": self.complete,
            "price_convention": self.convention,
            "team_notes": list(self.notes),
        }


def team_analysis(
    game: MatrixGame,
    equilibria: EquilibriumSet | Sequence[Equilibrium] | None = None,
    *,
    measure: MatrixGame | None = None,
    tol: float = 1e-9,
) -> TeamAnalysis:
    """Team optimum, and prices of anarchy and stability of ``game``'s equilibria.

    Parameters
    ----------
    game : MatrixGame
        The game the robots play (e.g. the −EI game); its equilibria are evaluated.
    equilibria : EquilibriumSet, optional
        Default: :func:`lctgames.equilibria.nash.nash_equilibria` of ``game``.
    measure : MatrixGame, optional
        The game whose pair total ``A + B`` is the team measure (same strategies as
        ``game``), e.g. the LCT payoff game to measure the −EI game's equilibria in
        true payoff; default ``game`` itself.
    tol : float
        Relative tolerance.

    Returns
    -------
    TeamAnalysis

    Notes
    -----
    The team value is bilinear in ``(p, q)``, so over every equilibrium of a
    component (a product of polytopes) it is extreme at extreme equilibria: with a
    complete list, the worst and best listed equilibria are the worst and best of all.
    Along a segment of symmetric equilibria ``x·A·x`` equals the common best-reply
    payoff, which is linear, so the same holds for symmetric equilibria.

    Examples
    --------
    >>> from lctgames.games.examples import prisoners_dilemma
    >>> ta = team_analysis(prisoners_dilemma())
    >>> ta.anarchy["symmetric"].ratio, ta.anarchy["symmetric"].gap
    (3.0, 4.0)
    """
    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    measure = game if measure is None else measure
    if not isinstance(measure, MatrixGame):
        raise TypeError(f"measure must be a MatrixGame, got {type(measure).__name__}")
    if measure.shape != game.shape or measure.methods != game.methods:
        raise LctInputError(
            f"the team measure {measure.name!r} must have the strategies of {game.name!r}: "
            f"{list(measure.methods)} vs {list(game.methods)}"
        )
    eqs = nash_equilibria(game, tol=tol) if equilibria is None else equilibria
    opt = team_optimum(measure, tol=tol)
    S = team_matrix(measure)
    eps = 100 * tol * payoff_span(S)
    values = tuple(float(e.p @ S @ e.q) for e in eqs)
    members = {
        "symmetric": [k for k, e in enumerate(eqs) if e.symmetric],
        "ess": [k for k, e in enumerate(eqs) if e.ess],
        "nash": list(range(len(values))),
    }
    anarchy: dict[str, Price | None] = {}
    stability: dict[str, Price | None] = {}
    notes: list[str] = []
    sym_best = opt.symmetric_value
    if sym_best is not None and not opt.exact and members["symmetric"]:
        # a local optimum from the ascent can be beaten by a symmetric equilibrium
        top = max(values[k] for k in members["symmetric"])
        if top > sym_best:
            notes.append("a symmetric equilibrium beats the ascent's optimum: used instead")
            sym_best = top
    for over in _CLASSES:
        ref = "joint" if over == "nash" else "symmetric"
        best = opt.joint_value if ref == "joint" else sym_best
        idx = members[over]
        if best is None or not idx:
            anarchy[over] = stability[over] = None
            continue
        for kind, pick, out in (("anarchy", min, anarchy), ("stability", max, stability)):
            k = pick(idx, key=lambda i: values[i])
            v = min(values[k], best) if values[k] - best <= eps else values[k]
            out[over] = Price(kind, over, ref, best, v, k, price_ratio(best, v, eps), best - v)
    if not members["ess"] and members["symmetric"]:
        notes.append("the game has no ESS: no ESS prices")
    if not getattr(eqs, "complete", True):
        notes.append("the equilibrium list may be incomplete: the worst equilibrium may be missing")
    if not opt.exact:
        notes.append("the best symmetric mix is a local optimum (large game)")
    complete = bool(getattr(eqs, "complete", True)) and opt.exact
    return TeamAnalysis(
        game.name or "game", opt, values, anarchy, stability, complete, notes=tuple(notes)
    )
