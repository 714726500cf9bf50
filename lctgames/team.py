"""Team games, the team optimum, prices of anarchy and stability, and aligned EI rewards.

Selfish EI gives robot ``i`` the reward ``−EI_i``: in a matrix game its own payoff ``A``.
The robots' team cares about the pair's total (docs/pipeline.md §6).  This module
builds, from any two-player game (the −EI game or the LCT payoff game of
:func:`lctgames.lct.lct_games`, or a textbook game):

**Team game.**  Both players receive the pair's total ``S = A + B``: on the −EI game
``S[a, b] = −(EI(a | b) + EI(b | a))``, on the payoff game the sum of both robots'
``K·(gain(I^p) − w·C)``, the team's true measure.  It is an identical-interest game
(a potential game with potential ``S``; Monderer & Shapley 1996).

**Team optimum** (:func:`team_optimum`), over two classes of profiles:

* *joint*: the best pure joint profile ``max S[a, b]``; no mixed, correlated or
  asymmetric profile does better (the team value ``p·S·q`` is bilinear).  Reaching it
  may need roles (one robot plays ``a``, the other ``b``).
* *symmetric*: the best symmetric mixed profile ``max_x x·S·x`` over the simplex, what
  a population of identical robots under random anonymous matching can reach: a
  population whose mix is ``x`` has expected pair total ``x·S·x`` per conflict.  It is
  a standard quadratic program; :func:`best_symmetric_mix` solves it exactly by
  enumerating supports (the maximiser is a stationary point on the face of its support).
  In a doubly symmetric game the maximiser is a symmetric Nash equilibrium of the team
  game, and an ESS when it is a strict local maximiser (the fundamental theorem of
  natural selection; Hofbauer & Sigmund 1998).

**Prices** (:func:`team_analysis`).  The equilibria of the game the robots play are
evaluated by the team measure (the same game's ``A + B``, or another game on the same
methods, e.g. the −EI game's equilibria measured in true team payoff).  Each class of
equilibria is compared with the optimum over the same class of profiles:

* ``"symmetric"``: symmetric Nash equilibria against the best symmetric mix (the
  headline numbers: what a homogeneous population reaches);
* ``"ess"``: the evolutionarily stable ones against the best symmetric mix;
* ``"nash"``: every Nash equilibrium (asymmetric ones included) against the joint optimum.

The price of anarchy uses the class's worst equilibrium, the price of stability its best
(Koutsoupias & Papadimitriou 1999; Anshelevich et al. 2004).  Convention, so that both
hold when payoffs are negative (:data:`PRICE_CONVENTION`, :func:`price_ratio`):

* ``gap = V* − V_e ≥ 0``: the team payoff lost at the equilibrium (always defined; on
  the −EI game it is the extra team EI per conflict);
* ``ratio ≥ 1``: for a cost game (``V* ≤ 0``, e.g. −EI) the ratio of team overheads
  ``(−V_e) / (−V*)`` — team EI at the equilibrium over team EI at the optimum; for a
  welfare game (``V_e > 0``) the classic ``V* / V_e``; undefined (None) when the two
  values have opposite signs, infinite when the denominator is zero and the numerator
  is not.  Ratios depend on where payoffs have their zero (they are invariant under
  scaling, not under shifts); gaps are invariant under shifts.

**Aligned (difference) rewards.**  For robot ``i`` in a conflict with ``j``:
``r_i = −(EI_i + EI_j) + b_i``, where ``b_i`` does not depend on ``i``'s own choice.
The public abstracts of Kaminka & Douchan (2025) and Douchan, Wolf & Kaminka (2019), who
derive an aligned EI by a marginal-contribution formulation, do not give their exact
formula; this module uses the standard difference reward of Wolpert & Tumer (2002):
``D_i = G(z) − G(z with i's action replaced)``, ``G`` the pair's total ``S``.  In matrix
form the aligned game is ``D[a, b] = S[a, b] − c[b]`` with the counterfactual ``c``:

* ``Baseline("default", method=d)``: ``i``'s method replaced by a fixed default ``d``,
  ``c[b] = S[d, b]`` (Wolpert & Tumer's *wonderful life utility*, clamping to ``d``);
* ``Baseline("mix", mix=x)``: replaced by a mixed strategy ``x`` (uniform by default),
  ``c[b] = Σ_k x_k S[k, b]`` (their *aristocrat utility*);
* ``Baseline("population")``: in a population simulation, replaced by the current mix
  of the other robots in conflict (``i``'s current mixed strategy as an anonymous
  member of an identical population); the baseline moves with the population, so there
  is no fixed matrix.

A baseline that depends on the opponent's action only shifts every entry of a column
by the same amount: ``D q = S q − (c·q) 1`` for every opponent mix ``q``, so the aligned
game has exactly the team game's best responses, Nash equilibria, ESS and replicator
dynamics (local shifts of payoffs, Weibull 1995; :func:`lctgames.symbolic.derive_aligned`
shows it with sympy).  Its equilibria therefore include the team optimum (the joint
optimum is a pure equilibrium of any identical-interest game; the best symmetric mix is
a symmetric one).  The baseline does not change the incentives; it removes from the
reward the part that ``i`` cannot influence (with ``G`` the mean over the whole
population's conflicts, ``D_i`` is the pair form divided by the number of pairs: the
other pairs cancel).

**Rewards in population learning** (:class:`RewardRule`, used by
:func:`lctgames.matching.simulate`): ``local`` (``r_i`` from the game or event data),
``team`` (the pair's total ``r_i + r_j``; scope ``population``: the mean pair total of
all conflicts of the round, one number for everyone), ``aligned`` (the pair's total
minus the baseline, computed from the expected game, so that it adds no noise).

References
----------
Wolpert, D. H. & Tumer, K. (2002), "Optimal payoff functions for members of
collectives", Advances in Complex Systems 4:265-279 (difference rewards, wonderful
life and aristocrat utilities).
Kaminka, G. A. & Douchan, Y. (2025), "Heterogeneous foraging swarms can be better",
Frontiers in Robotics and AI 11:1426282.
Douchan, Y., Wolf, R. & Kaminka, G. A. (2019), "Swarms can be rational", AAMAS.
Koutsoupias, E. & Papadimitriou, C. (1999), "Worst-case equilibria", STACS.
Anshelevich, E. et al. (2004), "The price of stability for network design with fair
cost allocation", FOCS.
Roughgarden, T. & Tardos, É. (2002), "How bad is selfish routing?", J. ACM 49:236-259
(Pigou's example, price of anarchy 4/3).
Monderer, D. & Shapley, L. S. (1996), "Potential games", GEB 14:124-143.
Hofbauer, J. & Sigmund, K. (1998), *Evolutionary Games and Population Dynamics*.
Weibull, J. W. (1995), *Evolutionary Game Theory*.
Bomze, I. M. (1998), "On standard quadratic optimization problems", J. Global Optim.
13:369-387 (the Baum-Eagon ascent used for large games).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError
from lctgames.games import MatrixGame

if TYPE_CHECKING:  # lctgames.equilibria is imported lazily (it imports this module's users)
    from lctgames.equilibria import Equilibrium, EquilibriumSet

__all__ = [
    "PRICE_CONVENTION",
    "REWARD_KINDS",
    "TEAM_SCOPES",
    "team_matrix",
    "team_game",
    "team_value",
    "SymmetricOptimum",
    "best_symmetric_mix",
    "TeamOptimum",
    "team_optimum",
    "price_ratio",
    "Price",
    "TeamAnalysis",
    "team_analysis",
    "Baseline",
    "aligned_game",
    "RewardRule",
    "BoundRewardRule",
    "team_outcome",
]

#: How :func:`price_ratio` and :class:`Price` define the prices (also in the README).
PRICE_CONVENTION = (
    "gap = team value at the optimum - team value at the equilibrium (>= 0); "
    "ratio (>= 1) = team overhead at the equilibrium / at the optimum when the optimum "
    "is <= 0 (costs, e.g. team EI), optimum / equilibrium value when that is > 0 "
    "(welfare), undefined when the signs differ"
)

REWARD_KINDS = ("local", "team", "aligned")
TEAM_SCOPES = ("pair", "population")

#: Up to this many methods the best symmetric mix is found exactly (2**m - 1 supports).
MAX_EXACT_METHODS = 16


# ---------------------------------------------------------------------------------------
# Team game and team values


def team_matrix(game: MatrixGame) -> np.ndarray:
    """The pair's total ``S = A + B`` (``S[a, b]``: row plays ``a``, column ``b``)."""
    return np.asarray(game.A, dtype=float) + np.asarray(game.B, dtype=float)


def team_game(game: MatrixGame) -> MatrixGame:
    """The team game: both players receive the pair's total ``A + B``.

    Symmetric when ``game`` is (``A + A.T`` is a symmetric matrix).  On the −EI game its
    entries are ``−(EI(a | b) + EI(b | a))``.
    """
    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    S = team_matrix(game)
    return MatrixGame(
        S,
        S,
        game.methods,
        game.col_methods,
        f"team game of {game.name or 'the game'}",
        {"team_of": game.name},
    )


def team_value(game: MatrixGame, p: ArrayLike, q: ArrayLike | None = None) -> float:
    """The team's expected total ``p·(A + B)·q`` (``q = p`` when omitted)."""
    x = np.asarray(p, dtype=float)
    y = x if q is None else np.asarray(q, dtype=float)
    return float(x @ team_matrix(game) @ y)


def _span(M: np.ndarray) -> float:
    s = float(np.ptp(M))
    return s if s > 0 else 1.0


# ---------------------------------------------------------------------------------------
# The best symmetric mix: max x.S.x over the simplex (a standard quadratic program)


@dataclass(frozen=True, eq=False)
class SymmetricOptimum:
    """The maximum of ``x·S·x`` over the simplex and the mixes attaining it.

    Attributes
    ----------
    value : float
    mixes : tuple of ndarray
        The maximisers found (in a degenerate game, e.g. with a continuum of
        maximisers, the stationary points that attain the value).
    exact : bool
        True for the support enumeration (a guaranteed global maximum); False for
        the Baum-Eagon ascent used above :data:`MAX_EXACT_METHODS` methods (a local
        maximum, the best of several starts).
    """

    value: float
    mixes: tuple
    exact: bool


def _kkt_points(Q: np.ndarray, tol: float):
    """Stationary points of ``x·Q·x`` on the relative interior of every face.

    For each support ``I`` solve ``Q_II x_I = λ 1, Σ x_I = 1``; keep nonnegative
    solutions.  Supports whose system is singular are skipped: the maximiser's value is
    then attained on a smaller face too (the stationary set is an affine set on which
    the quadratic is constant; it meets the face's boundary).
    """
    m = Q.shape[0]
    out = []
    for k in range(1, m + 1):
        sup = np.array(list(itertools.combinations(range(m), k)), dtype=np.intp)
        for start in range(0, len(sup), 50_000):
            s = sup[start : start + 50_000]
            M = np.zeros((len(s), k + 1, k + 1))
            M[:, :k, :k] = Q[s[:, :, None], s[:, None, :]]
            M[:, :k, k] = -1.0
            M[:, k, :k] = 1.0
            # skip singular faces (see above); the matrices are well scaled (Q in [0, 1])
            ok = np.linalg.cond(M) < 1e12
            if not ok.any():
                continue
            s, M = s[ok], M[ok]
            rhs = np.zeros((len(s), k + 1, 1))
            rhs[:, k, 0] = 1.0
            sol = np.linalg.solve(M, rhs)[:, :k, 0]
            feasible = (sol >= -tol).all(axis=1)
            X = np.zeros((int(feasible.sum()), m))
            np.put_along_axis(X, s[feasible], np.clip(sol[feasible], 0.0, None), axis=1)
            out.append(X)
    X = np.concatenate(out) if out else np.zeros((0, m))
    return X / X.sum(axis=1, keepdims=True)


def _ascent(Q: np.ndarray, steps: int = 20_000):
    """Baum-Eagon ascent ``x <- x * (P x) / x·P·x`` with ``P = Q - min Q + 1 > 0``.

    The map never decreases ``x·P·x`` (hence ``x·Q·x``: they differ by a constant on
    the simplex; Bomze 1998); started from the centre and from near every vertex.
    """
    m = Q.shape[0]
    P = (Q - Q.min()) / _span(Q) + 1.0
    X = np.vstack([np.full(m, 1.0 / m), 0.9 * np.eye(m) + 0.1 / m])  # one start per row
    for _ in range(steps):
        PX = X @ P  # P is symmetric
        nxt = X * PX / np.einsum("ki,ki->k", X, PX)[:, None]
        done = np.abs(nxt - X).max() < 1e-14
        X = nxt
        if done:
            break
    return X


def best_symmetric_mix(
    S: ArrayLike | MatrixGame, *, tol: float = 1e-9, method: str = "auto"
) -> SymmetricOptimum:
    """The mix ``x`` maximising the team value ``x·S·x`` of a symmetric population.

    Parameters
    ----------
    S : array_like, shape (m, m) or MatrixGame
        A team matrix (for a game, its ``A + B`` is used).
    tol : float
        Relative tolerance (to the range of ``S``) for feasibility and ties.
    method : {"auto", "exact", "ascent"}
        "exact": support enumeration (``2**m - 1`` small linear systems, batched);
        "ascent": Baum-Eagon ascent from ``m + 1`` starts (a local maximum);
        "auto": exact up to :data:`MAX_EXACT_METHODS` methods.

    Returns
    -------
    SymmetricOptimum

    Examples
    --------
    >>> best_symmetric_mix([[-1.0, 2.0], [2.0, 2.0]]).mixes[0].tolist()  # Hawk-Dove team
    [0.0, 1.0]
    """
    S = np.asarray(team_matrix(S) if isinstance(S, MatrixGame) else S, dtype=float)
    if S.ndim != 2 or S.shape[0] != S.shape[1] or S.shape[0] == 0:
        raise LctInputError(f"a team matrix must be square, got shape {S.shape}")
    if not np.all(np.isfinite(S)):
        raise LctInputError("a team matrix must be finite")
    if method not in ("auto", "exact", "ascent"):
        raise LctInputError(f"method must be 'auto', 'exact' or 'ascent', got {method!r}")
    m = S.shape[0]
    Q = (S + S.T) / 2.0  # x.S.x only sees the symmetric part
    exact = method == "exact" or (method == "auto" and m <= MAX_EXACT_METHODS)
    Qn = (Q - Q.min()) / _span(Q)  # same maximisers; well-scaled systems
    X = _kkt_points(Qn, 10 * tol) if exact else _ascent(Q)
    vals = np.einsum("ki,ij,kj->k", X, Q, X)
    best = float(vals.max())
    eps = 10 * tol * _span(Q)
    keep = X[vals >= best - eps]
    key = np.round(keep / max(tol, 1e-12) / 1e3).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    mixes = []
    for x in keep[np.sort(first)]:
        x = np.where(x > 10 * tol, x, 0.0)
        x = x / x.sum()
        x.setflags(write=False)
        mixes.append(x)
    mixes.sort(key=lambda v: tuple(-v))
    return SymmetricOptimum(best, tuple(mixes), exact)


# ---------------------------------------------------------------------------------------
# Team optimum


@dataclass(frozen=True, eq=False)
class TeamOptimum:
    """The team optimum of a game's team measure ``A + B``.

    Attributes
    ----------
    measure : str
        Name of the game whose pair total is the team measure.
    methods, col_methods : tuple of str
    joint_value : float
        Best pure joint profile's pair total (= the best over every mixed, asymmetric
        or correlated profile).
    joint_cells : tuple of (int, int)
        The joint profiles attaining it.
    symmetric_value : float or None
        Best team value ``x·S·x`` of a symmetric mixed profile (None when the two
        players do not have the same strategies).
    symmetric_mixes : tuple of ndarray
        The maximising mixes.
    exact : bool
        The symmetric optimum is guaranteed global (see :func:`best_symmetric_mix`).
    """

    measure: str
    methods: tuple
    col_methods: tuple
    joint_value: float
    joint_cells: tuple
    symmetric_value: float | None
    symmetric_mixes: tuple
    exact: bool

    @property
    def mix(self) -> np.ndarray | None:
        """The first best symmetric mix (None without one)."""
        return self.symmetric_mixes[0] if self.symmetric_mixes else None

    def to_dict(self) -> dict:
        """Plain-JSON form (``value``/``mix`` are the symmetric optimum, the one the
        symmetric prices use; ``joint_value``/``joint_cells`` the joint one)."""
        return {
            "measure": self.measure,
            "value": self.symmetric_value,
            "mix": None if self.mix is None else [float(v) for v in self.mix],
            "mixes": [[float(v) for v in x] for x in self.symmetric_mixes],
            "exact": self.exact,
            "joint_value": self.joint_value,
            "joint_cells": [[self.methods[i], self.col_methods[j]] for i, j in self.joint_cells],
        }


def team_optimum(game: MatrixGame, *, tol: float = 1e-9) -> TeamOptimum:
    """The team optimum over joint profiles and over symmetric mixed profiles.

    Parameters
    ----------
    game : MatrixGame
        Its pair total ``A + B`` is the team measure (for the −EI game: minus the
        pair's total EI; for the LCT payoff game: the pair's total true payoff).
    tol : float
        Relative tolerance for ties.

    Returns
    -------
    TeamOptimum

    Examples
    --------
    >>> from lctgames.examples import prisoners_dilemma
    >>> opt = team_optimum(prisoners_dilemma())
    >>> opt.symmetric_value, opt.mix.tolist(), opt.joint_value
    (6.0, [1.0, 0.0], 6.0)
    """
    from lctgames.equilibria import social_optimum

    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    # social_optimum finds the best joint cells; no equilibria needed for that
    so = social_optimum(game, (), tol=tol)
    m, n = game.shape
    sym_value, mixes, exact = None, (), True
    if m == n and game.methods == game.col_methods:
        sym = best_symmetric_mix(team_matrix(game), tol=tol)
        sym_value, mixes, exact = sym.value, sym.mixes, sym.exact
    return TeamOptimum(
        game.name or "game",
        game.methods,
        game.col_methods,
        float(so.value),
        so.cells,
        sym_value,
        mixes,
        exact,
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
            "ratio": _json_ratio(self.ratio),
            "gap": self.gap,
            "value": self.value,
            "optimum": self.optimum,
            "equilibrium": self.equilibrium,
        }


_CLASSES = ("symmetric", "ess", "nash")


def _json_ratio(r: float | None) -> float | None:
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
        Default: :func:`lctgames.equilibria.nash_equilibria` of ``game``.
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
    >>> from lctgames.examples import prisoners_dilemma
    >>> ta = team_analysis(prisoners_dilemma())
    >>> ta.anarchy["symmetric"].ratio, ta.anarchy["symmetric"].gap
    (3.0, 4.0)
    """
    from lctgames.equilibria import nash_equilibria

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
    eps = 100 * tol * _span(S)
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


# ---------------------------------------------------------------------------------------
# Aligned (difference) rewards


@dataclass(frozen=True)
class Baseline:
    """The counterfactual of a difference reward: what replaces robot ``i``'s method.

    Parameters
    ----------
    kind : {"mix", "default", "population"}
        "default": a fixed default method (wonderful life utility); "mix": a fixed
        mixed strategy (aristocrat utility); "population": the current mix of the other
        robots in conflict (population simulations only).
    method : str, optional
        The default method's label ("default").
    mix : tuple of float, optional
        The mixed strategy ("mix"; None means uniform).
    """

    kind: str = "mix"
    method: str | None = None
    mix: tuple | None = None

    def __post_init__(self):
        if self.kind not in ("mix", "default", "population"):
            raise LctInputError(
                f"baseline must be 'mix', 'mix:P1,P2,...', 'default:METHOD' or 'population', "
                f"got {self.kind!r}"
            )
        if self.kind == "default" and not self.method:
            raise LctInputError("the default baseline needs a method: 'default:METHOD'")
        if self.mix is not None:
            p = tuple(float(v) for v in self.mix)
            if not p or any(not math.isfinite(v) or v < 0 for v in p) or sum(p) <= 0:
                raise LctInputError(f"a baseline mix needs nonnegative shares, got {list(p)}")
            s = sum(p)
            object.__setattr__(self, "mix", tuple(v / s for v in p))

    @classmethod
    def parse(cls, text: str | Baseline | None) -> Baseline:
        """From ``"mix"``, ``"mix:0.2,0.8"``, ``"default:METHOD"`` or ``"population"``."""
        if isinstance(text, Baseline):
            return text
        if text is None:
            return cls()
        kind, _, rest = str(text).partition(":")
        kind = kind.strip()
        if kind == "default":
            return cls("default", method=rest.strip())
        if kind == "mix" and rest.strip():
            try:
                vals = tuple(float(v) for v in rest.split(","))
            except ValueError:
                raise LctInputError(
                    f"baseline mix must be comma-separated numbers, got {rest!r}"
                ) from None
            return cls("mix", mix=vals)
        if rest.strip():
            raise LctInputError(f"baseline {kind!r} takes no argument, got {text!r}")
        return cls(kind)

    def __str__(self) -> str:
        if self.kind == "default":
            return f"default:{self.method}"
        if self.kind == "mix" and self.mix is not None:
            return "mix:" + ",".join(f"{v:g}" for v in self.mix)
        return self.kind

    @property
    def static(self) -> bool:
        """True when the baseline is a fixed vector (not the moving population mix)."""
        return self.kind != "population"

    def weights(self, labels: Sequence[str]) -> np.ndarray:
        """The counterfactual as weights over ``labels`` (a unit vector for a default)."""
        n = len(labels)
        if self.kind == "population":
            raise LctInputError(
                "the population baseline moves with the population mix and has no fixed "
                "matrix; use Baseline('mix', mix=...) for a given mix"
            )
        if self.kind == "default":
            if self.method is None or self.method not in labels:
                raise LctInputError(
                    f"default baseline method {self.method!r} is not one of {', '.join(labels)}"
                )
            return np.eye(n)[list(labels).index(self.method)]
        if self.mix is None:
            return np.full(n, 1.0 / n)
        if len(self.mix) != n:
            raise LctInputError(
                f"baseline mix has {len(self.mix)} shares but the game has {n} methods"
            )
        return np.array(self.mix)


def aligned_game(game: MatrixGame, baseline: str | Baseline = "mix") -> MatrixGame:
    """The aligned (difference-reward) game of ``game`` for a baseline.

    Row player: ``D_A[a, b] = S[a, b] − c[b]`` with ``c = w·S`` (``w`` the baseline's
    weights over the row strategies: ``S[d, b]`` for a default ``d``); column player:
    ``D_B[a, b] = S[a, b] − (S·w')[a]``.  For a symmetric game ``D_B = D_A.T``.

    The baseline depends only on the other player's action, so the aligned game has
    the team game's best responses (to every mixed strategy), Nash equilibria and ESS.

    Parameters
    ----------
    game : MatrixGame
    baseline : str or Baseline
        ``"mix"`` (uniform), ``"mix:P1,..."``, ``"default:METHOD"``.

    Raises
    ------
    LctInputError
        For the population baseline (no fixed matrix) or a bad method or mix.

    Examples
    --------
    >>> from lctgames.examples import prisoners_dilemma
    >>> aligned_game(prisoners_dilemma(), "default:defect").A.tolist()
    [[1.0, 3.0], [0.0, 0.0]]
    """
    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    b = Baseline.parse(baseline)
    S = team_matrix(game)
    c_row = b.weights(game.methods) @ S  # per column strategy of the opponent
    c_col = S @ b.weights(game.col_methods)  # per row strategy of the opponent
    DA = S - c_row[None, :]
    DB = S - c_col[:, None]
    if game.is_symmetric:
        DB = DA.T  # exactly, not just up to rounding
    return MatrixGame(
        DA,
        DB,
        game.methods,
        game.col_methods,
        f"aligned game ({b}) of {game.name or 'the game'}",
        {"aligned_of": game.name, "baseline": str(b)},
    )


# ---------------------------------------------------------------------------------------
# Reward rules for population learning


@dataclass(frozen=True)
class RewardRule:
    """Which reward a learner gets in a conflict (for :func:`lctgames.matching.simulate`).

    Parameters
    ----------
    kind : {"local", "team", "aligned"}
        "local": its own reward ``r_i`` (−EI_i, the game's ``A``); "team": the pair's
        total ``r_i + r_j``; "aligned": ``r_i + r_j − c_i`` with the baseline ``c_i``.
    baseline : Baseline or str, optional
        For "aligned" (default: the uniform mix).
    scope : {"pair", "population"}
        For "team": the pair's total, or the mean pair total over all conflicts of the
        round in the replicate population (one team signal for everyone, as a swarm's
        mean EI; each robot's own effect on it is one pair's worth).

    Notes
    -----
    ``r_i`` and ``r_j`` are whatever the reward model produced (matrix entry, with
    noise, or −EI resampled from the cell's events): the transformation applies to
    every reward source.  The aligned baseline is computed from the expected game,
    so it adds no noise; it never depends on ``i``'s own action.
    """

    kind: str = "local"
    baseline: Baseline | str | None = None
    scope: str = "pair"

    def __post_init__(self):
        if self.kind not in REWARD_KINDS:
            raise LctInputError(
                f"reward must be one of {', '.join(REWARD_KINDS)}, got {self.kind!r}"
            )
        if self.scope not in TEAM_SCOPES:
            raise LctInputError(
                f"team scope must be one of {', '.join(TEAM_SCOPES)}, got {self.scope!r}"
            )
        if self.kind != "aligned" and self.baseline is not None:
            raise LctInputError(f"a baseline only applies to the aligned reward, not {self.kind}")
        if self.kind != "team" and self.scope != "pair":
            raise LctInputError("the population scope only applies to the team reward")
        if self.kind == "aligned":
            object.__setattr__(self, "baseline", Baseline.parse(self.baseline))

    @classmethod
    def coerce(cls, rule: RewardRule | str | None) -> RewardRule:
        """A rule from a rule, a kind name or None (local)."""
        if rule is None:
            return cls()
        if isinstance(rule, RewardRule):
            return rule
        if isinstance(rule, str):
            return cls(rule)
        raise TypeError(f"reward rule must be a RewardRule or a kind name, got {rule!r}")

    def _aligned_baseline(self) -> Baseline | None:
        """The parsed baseline: a Baseline for the aligned kind (``__post_init__`` parses
        it), None for the others."""
        return self.baseline if isinstance(self.baseline, Baseline) else None

    @property
    def static(self) -> bool:
        """True when the learners' game is a fixed matrix (see :meth:`learned_game`)."""
        b = self._aligned_baseline()
        return not (b is not None and not b.static) and not (
            self.kind == "team" and self.scope == "population"
        )

    def learned_game(self, game: MatrixGame) -> MatrixGame:
        """The game whose best responses the learners follow: the game itself (local),
        the team game (team; also for the population scope, whose expected reward is
        the team game scaled by the number of pairs plus terms the robot cannot
        change), or the aligned game (aligned; the team game for the population
        baseline, which has the same best responses)."""
        if self.kind == "local":
            return game
        b = self._aligned_baseline()
        if b is not None and b.static:
            return aligned_game(game, b)
        return team_game(game)

    def bind(self, game: MatrixGame) -> BoundRewardRule:
        """The rule with the matrices it needs for ``game`` (the local game)."""
        A = np.asarray(game.A, dtype=float)
        S = team_matrix(game)
        c = None
        b = self._aligned_baseline()
        if b is not None and b.static:
            c = b.weights(game.methods) @ S
            c.setflags(write=False)
        learned = self.learned_game(game)
        S.setflags(write=False)
        return BoundRewardRule(self, A, S, c, np.asarray(learned.A))

    def to_dict(self) -> dict:
        return {
            "kind": self.kind,
            "baseline": None if self.baseline is None else str(self.baseline),
            "scope": self.scope,
        }

    def __str__(self) -> str:
        if self.kind == "aligned":
            return f"aligned ({self.baseline})"
        if self.kind == "team" and self.scope == "population":
            return "team (population mean)"
        return self.kind


@dataclass(frozen=True, eq=False)
class BoundRewardRule:
    """A :class:`RewardRule` with the matrices of one game (see :meth:`RewardRule.bind`).

    Attributes
    ----------
    rule : RewardRule
    A : ndarray
        The local game (expected own rewards).
    S : ndarray
        Its team matrix ``A + A.T``.
    c : ndarray or None
        The static baseline per opponent action (aligned with a fixed baseline).
    matrix : ndarray
        The learned game's matrix (what model-based learners such as fictitious play
        best-respond in).
    """

    rule: RewardRule
    A: np.ndarray
    S: np.ndarray
    c: np.ndarray | None
    matrix: np.ndarray

    @property
    def kind(self) -> str:
        return self.rule.kind

    def low(self, raw_low: float) -> float:
        """A lower bound of the transformed rewards given one of the local rewards."""
        if self.kind == "local":
            return float(raw_low)
        if self.kind == "team":
            return 2.0 * float(raw_low)
        top = float(self.c.max()) if self.c is not None else float(self.S.max())
        return 2.0 * float(raw_low) - top

    def apply(
        self, r: np.ndarray, r_partner: np.ndarray, own: np.ndarray, opp: np.ndarray
    ) -> np.ndarray:
        """The learning rewards from the local ones, shape (K, n): row ``k`` holds the
        agents in conflict in replicate ``k`` (``r_partner`` aligned with ``r``).

        Sums are taken in a fixed order (the reference loop of
        :func:`lctgames.testing.simulate_reference` follows it, so both agree bit for
        bit): the mean pair total along each row, the population counts method by method.
        """
        if self.kind == "local":
            return r
        total = r + r_partner
        if self.kind == "team":
            if self.rule.scope == "pair":
                return total
            mean = total.mean(axis=1, keepdims=True)
            return np.broadcast_to(mean, total.shape).copy()
        if self.c is not None:
            return total - self.c[opp]
        # population baseline: the mix of the other agents in conflict (leave-one-out)
        n = r.shape[1]
        m = self.S.shape[0]
        counts = [np.count_nonzero(own == a, axis=1)[:, None] for a in range(m)]
        cs = counts[0] * self.S[0][None, :]
        for a in range(1, m):
            cs = cs + counts[a] * self.S[a][None, :]
        rows = np.arange(r.shape[0])[:, None]
        c = (cs[rows, opp] - self.S[own, opp]) / (n - 1)
        return total - c


# ---------------------------------------------------------------------------------------
# Did learners reach the team optimum?


def team_outcome(
    final_mix: ArrayLike,
    game: MatrixGame,
    optimum: TeamOptimum | None = None,
    *,
    tol: float,
    learner=None,
    learned: MatrixGame | None = None,
) -> dict:
    """How a population's final mix compares with the team optimum.

    Parameters
    ----------
    final_mix : array_like, shape (m,)
        The population's realised mix (e.g. ``ConvergenceResult.final_mix``).
    game : MatrixGame
        The team measure's game (its ``A + B``; e.g. the −EI game).
    optimum : TeamOptimum, optional
        Default: :func:`team_optimum` of ``game``.
    tol : float
        TV tolerance (as in the convergence verdict).
    learner : optional
        For the shift its exploration or logit choice imposes
        (:func:`lctgames.convergence.expected_point`).
    learned : MatrixGame, optional
        The game the learners optimise, in which that shift is computed (logit
        choice depends on the payoff scale); default the team game.

    Returns
    -------
    dict
        ``team_value`` of the final mix (``x·S·x``), the optimum's ``optimum_value``
        and ``optimum_mix`` (the nearest maximiser), ``gap`` and ``ratio`` (as the
        prices; the ratio is None when undefined or infinite), ``distance`` (TV to
        the optimum mix), ``expected_point`` (where the
        learner would settle at the optimum) with its ``expected_value``, and
        ``reached``: within ``tol`` (TV) of the optimum mix or of that expected point,
        or with a pair total at least the expected point's (or the optimum's, if
        lower) minus ``tol`` times the range of the pair totals.
    """
    from lctgames.convergence import expected_point
    from lctgames.matching import tv_distance

    opt = team_optimum(game) if optimum is None else optimum
    if opt.symmetric_value is None:
        raise LctInputError("the team optimum of a population needs a symmetric game")
    x = np.asarray(final_mix, dtype=float)
    S = team_matrix(game)
    mixes = np.array(opt.symmetric_mixes)
    d = tv_distance(x[None], mixes)
    j = int(np.argmin(d))
    star = mixes[j]
    L = S if learned is None else np.asarray(learned.A, dtype=float)
    exp = star if learner is None else expected_point(L, star, learner)
    value = float(x @ S @ x)
    eps = 1e-9 * _span(S)
    d_exp = float(tv_distance(x, exp))
    exp_value = float(exp @ S @ exp)
    # a flat optimum (e.g. a continuum of maximisers) is reached by its value
    good_value = value >= min(exp_value, opt.symmetric_value) - tol * _span(S)
    return {
        "team_value": value,
        "optimum_value": opt.symmetric_value,
        "optimum_mix": [float(v) for v in star],
        "gap": opt.symmetric_value - value,
        "ratio": _json_ratio(
            price_ratio(opt.symmetric_value, min(value, opt.symmetric_value), eps)
        ),
        "distance": float(d[j]),
        "expected_point": [float(v) for v in exp],
        "expected_value": exp_value,
        "distance_expected": d_exp,
        "reached": bool(d[j] <= tol or d_exp <= tol or good_value),
        "tolerance": float(tol),
    }
