"""Nash equilibria of two-player matrix games: every extreme one and the maximal Nash subsets.

:func:`nash_equilibria` enumerates the vertices of the two best-response polytopes (the
algorithm behind Gambit's ``enummixed``; :mod:`lctgames.equilibria.extreme`), by
whichever engine is fastest for the size, with the same result from each:

- small games (``C(m + n, m) <= 126`` bases): every basis of both polytopes solved in one
  batched inverse (:mod:`lctgames.equilibria.bases`; no SciPy import);
- larger nondegenerate ones: qhull on one polytope under a certificate of completeness,
  and each vertex's partner by one linear solve;
- anything degenerate (ties, which -EI matrices built from rounded data can have):
  every basis solved in batches up to m + n = 12 (6 x 6, 5 x 7, ...), lexicographic
  pivoting (the rule of lrs) beyond, which visits every vertex of the perturbed polytope
  and so finds every extreme equilibrium.

Every tie is decided against the rounding error of the basis it comes from, not against
a tolerance: exact ties are ties, and payoff differences down to about 1e-13 of the range
(in well-conditioned games) are differences, so epsilon-equilibria are not reported;
payoffs float64 cannot resolve get a note, and so do payoff differences below the
rounding of a nearly singular basis that an equilibrium comes from (near ties of 1e-10
between nearly equal rows: the float set may then hold points that are no extreme
equilibria), and near ties below :data:`NEAR_TIE` of the range, which a mixed equilibrium
can weigh by probabilities as small; ``exact=True`` computes the set in rational arithmetic
(:mod:`lctgames.equilibria.exact`).  ``degenerate`` means that some
extreme equilibrium is degenerate (a player has more pure best replies than the other's
support size); then equilibria may form continua, and ``components`` lists the maximal
Nash subsets (every convex combination within one is an equilibrium too).

The list is incomplete (``complete=False``, with the reason) only when a budget the
caller set (``max_seconds``, ``max_vertices``, ``max_bytes``) runs out; then the
equilibria found so far are listed, plus every pure equilibrium and those Lemke-Howson
paths reach.  Equal-size support enumeration and Lemke-Howson alone are available on
request.  Speed against QuantEcon, lrsnash and pygambit is measured in
``analysis/bench_equilibria.py``.

For symmetric games (``B = A.T``) both players' polytopes are one, enumerated once; a
symmetric equilibrium ``(p, p)`` is a vertex paired with itself, so symmetry is decided
exactly, not by comparing floats.  Each symmetric equilibrium also gets the ESS test
and a stability class (:mod:`lctgames.equilibria.ess`; docs/pipeline.md).

References
----------
Avis, Rosenberg, Savani & von Stengel (2010), "Enumeration of Nash equilibria for
two-player games", Economic Theory 42:9-37.
von Stengel (2002), "Computing equilibria for two-person games", Handbook of Game
Theory 3, ch. 45.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.numeric import payoff_span
from lctgames.equilibria.ess import is_ess, symmetric_stability
from lctgames.equilibria.exact import exact_equilibria, fraction_text
from lctgames.equilibria.extreme import ENGINES, extreme_equilibria, maximal_nash_subsets
from lctgames.equilibria.lemke_howson import lemke_howson_paths
from lctgames.equilibria.polytopes import RESOLUTION, Budget, StageProgress, rounding_band
from lctgames.games.matrix import MatrixGame

__all__ = [
    "Equilibrium",
    "EquilibriumSet",
    "nash_equilibria",
    "pure_equilibrium_cells",
    "unmatched",
    "regret",
    "regrets",
    "degenerate_profiles",
    "resolution_notes",
    "RESOLUTION",
    "NEAR_TIE",
]

#: A strategy profile ``(p, q)``: the row and the column player's mixed strategies.
Profile = tuple[np.ndarray, np.ndarray]

# ---------------------------------------------------------------------------------------
# Results


@dataclass(frozen=True, eq=False)
class Equilibrium:
    """One Nash equilibrium ``(p, q)``.

    Attributes
    ----------
    p, q : ndarray
        Row and column mixed strategies.
    payoffs : (float, float)
        Expected payoffs of the row and column player.
    support : (tuple of int, tuple of int)
        Strategies played with positive probability.
    symmetric : bool
        ``p == q`` (within tolerance) in a symmetric game.
    pure : bool
        Both strategies are pure.
    ess : bool or None
        Evolutionarily stable (symmetric equilibria of symmetric games only).
    stability : str or None
        For symmetric equilibria: "stable", "unstable", "neutral" or "indefinite"
        (see :func:`symmetric_stability`).
    regret : float
        The largest gain either player could get by deviating (zero up to rounding).
    p_exact, q_exact, payoffs_exact : tuple of Fraction, optional
        The same in rational arithmetic (``nash_equilibria(..., exact=True)``).
    """

    p: np.ndarray
    q: np.ndarray
    payoffs: tuple[float, float]
    support: tuple[tuple[int, ...], tuple[int, ...]]
    symmetric: bool
    pure: bool
    ess: bool | None
    stability: str | None
    regret: float
    p_exact: tuple[Fraction, ...] | None = None
    q_exact: tuple[Fraction, ...] | None = None
    payoffs_exact: tuple[Fraction, Fraction] | None = None

    def to_dict(
        self, methods: Sequence[str] | None = None, col_methods: Sequence[str] | None = None
    ) -> dict:
        """Plain-JSON form; supports are given by label when labels are passed, and exact
        values as strings ("2/3") beside the floats."""
        rows = methods or [str(i) for i in range(len(self.p))]
        cols = col_methods or rows
        exact = {}
        if self.p_exact is not None and self.q_exact is not None:
            exact = {
                "p_exact": [fraction_text(x) for x in self.p_exact],
                "q_exact": [fraction_text(x) for x in self.q_exact],
                "payoffs_exact": [fraction_text(x) for x in self.payoffs_exact or ()],
            }
        return {
            "p": [float(x) for x in self.p],
            "q": [float(x) for x in self.q],
            "payoffs": [float(x) for x in self.payoffs],
            "support": [[rows[i] for i in self.support[0]], [cols[j] for j in self.support[1]]],
            "symmetric": self.symmetric,
            "pure": self.pure,
            "ess": self.ess,
            "stability": self.stability,
            "regret": float(self.regret),
            **exact,
        }


@dataclass(frozen=True, eq=False)
class EquilibriumSet:
    """All Nash equilibria found for a game, with how they were found.

    Attributes
    ----------
    game : MatrixGame
    equilibria : tuple of Equilibrium
        Sorted: symmetric first, then pure, then by row strategy.
    method : str
        "vertex-enumeration", "support-enumeration" or "pure+lemke-howson".
    complete : bool
        True when every extreme equilibrium is guaranteed to be listed; False only for
        the incomplete methods or when a budget ran out (see ``incomplete_reason``).
    degenerate : bool
        True when the enumeration met a vertex with more labels than its dimension
        (a mixed strategy with more pure best replies than its support size);
        equilibria may then form continua, described by ``components``.
    tol : float
        Tolerance used (relative to the payoff range).
    notes : tuple of str
        Human-readable remarks (budgets, degeneracy, continua).
    components : tuple of tuple of int
        Maximal Nash subsets (as Gambit's enummixed reports them): indices into
        ``equilibria`` of sets ``X x Y`` of extreme equilibria whose every convex
        combination ``(conv X) x (conv Y)`` is an equilibrium.  An isolated
        equilibrium forms its own subset.  Empty for the methods that do not compute
        them (support enumeration, Lemke-Howson).
    incomplete_reason : str or None
        Why the list may be incomplete (the budget that ran out, or the method).
    engine : str
        How the vertices were found: "qhull+partner", "exhaustive" or "lex-pivoting" ("" for the
        other methods), with "+exact" when certified in rational arithmetic or
        "exact-bases" when every basis was solved in integers.
    exact : bool
        The equilibria are exact (``exact=True``): each has ``p_exact``, ``q_exact``.
    """

    game: MatrixGame
    equilibria: tuple[Equilibrium, ...]
    method: str
    complete: bool
    degenerate: bool
    tol: float
    notes: tuple[str, ...] = field(default=())
    components: tuple[tuple[int, ...], ...] = field(default=())
    incomplete_reason: str | None = None
    engine: str = ""
    exact: bool = False

    def __len__(self) -> int:
        return len(self.equilibria)

    def __iter__(self) -> Iterator[Equilibrium]:
        return iter(self.equilibria)

    def __getitem__(self, k: int) -> Equilibrium:
        return self.equilibria[k]

    def symmetric_equilibria(self) -> list[Equilibrium]:
        """The symmetric equilibria ``(p, p)``."""
        return [e for e in self.equilibria if e.symmetric]

    def pure_equilibria(self) -> list[Equilibrium]:
        """The pure-strategy equilibria."""
        return [e for e in self.equilibria if e.pure]

    def ess(self) -> list[Equilibrium]:
        """The evolutionarily stable strategies (as symmetric equilibria)."""
        return [e for e in self.equilibria if e.ess]

    def to_dict(self) -> dict:
        """Plain-JSON form (``methods``, ``equilibria`` and how they were found)."""
        g = self.game
        return {
            "methods": list(g.methods),
            **({"col_methods": list(g.col_methods)} if g.col_methods != g.methods else {}),
            "symmetric_game": g.is_symmetric,
            "method": self.method,
            "complete": self.complete,
            "degenerate": self.degenerate,
            "incomplete_reason": self.incomplete_reason,
            "engine": self.engine,
            "exact": self.exact,
            "tol": self.tol,
            "notes": list(self.notes),
            "equilibria": [e.to_dict(g.methods, g.col_methods) for e in self.equilibria],
            "components": [list(c) for c in self.components],
        }


# ---------------------------------------------------------------------------------------
# Helpers


def regret(game: MatrixGame, p: ArrayLike, q: ArrayLike) -> float:
    """Largest gain from a unilateral deviation from ``(p, q)``: zero at an equilibrium."""
    x = np.asarray(p, dtype=float)
    y = np.asarray(q, dtype=float)
    Aq = game.A @ y
    pB = x @ game.B
    return float(max(Aq.max() - x @ Aq, pB.max() - pB @ y, 0.0))


def _support_enumeration(game: MatrixGame, tol: float):
    """Equal-size support enumeration (complete for nondegenerate games only)."""
    m, n = game.shape
    A, B = game.A, game.B
    pairs = []
    for k in range(1, min(m, n) + 1):
        for I in itertools.combinations(range(m), k):
            for J in itertools.combinations(range(n), k):
                q = _indifference(A[np.ix_(I, J)], tol)
                p = _indifference(B[np.ix_(I, J)].T, tol)
                if p is None or q is None:
                    continue
                pp = np.zeros(m)
                qq = np.zeros(n)
                pp[list(I)] = p
                qq[list(J)] = q
                pairs.append((pp, qq))
    return pairs


def pure_equilibrium_cells(game: MatrixGame, tol: float = 1e-9) -> list[tuple[int, int]]:
    """Cells ``(i, j)`` where each player's strategy is a best reply to the other's.

    ``tol`` is relative to the game's payoff range, as in :func:`nash_equilibria`.

    Examples
    --------
    >>> from lctgames.games.examples import prisoners_dilemma
    >>> pure_equilibrium_cells(prisoners_dilemma())
    [(1, 1)]
    """
    eps = tol * payoff_span(game.A, game.B)
    rows = game.A >= game.A.max(axis=0, keepdims=True) - eps
    cols = game.B >= game.B.max(axis=1, keepdims=True) - eps
    return [(int(i), int(j)) for i, j in np.argwhere(rows & cols)]


def _pure_equilibria(game: MatrixGame) -> list[Profile]:
    """Every pure equilibrium as a pair of unit vectors (ties decided to rounding)."""
    m, n = game.shape
    tol = float(rounding_band(_PATH_KAPPA, m + n))
    return [(np.eye(m)[i], np.eye(n)[j]) for i, j in pure_equilibrium_cells(game, tol)]


def unmatched(
    first: Iterable[Equilibrium | Profile], second: Iterable[Equilibrium | Profile], *, atol: float
) -> list:
    """The profiles of ``first`` with no equal profile (within ``atol``) in ``second``.

    Both are sequences of :class:`Equilibrium` or of ``(p, q)`` pairs; the items of
    ``first`` are returned as given.  This is the one matching rule used to compare
    equilibrium sets (games, reductions, Gambit cross-checks).
    """

    def pq(x: Equilibrium | Profile) -> Profile:
        return (x.p, x.q) if isinstance(x, Equilibrium) else x

    others = [pq(y) for y in second]
    out = []
    for x in first:
        p, q = pq(x)
        if not any(
            np.allclose(p, a, atol=atol) and np.allclose(q, b, atol=atol) for a, b in others
        ):
            out.append(x)
    return out


def _indifference(M: np.ndarray, tol: float):
    """Mixed strategy ``y`` on the columns of ``M`` making all rows of ``M y`` equal."""
    k = M.shape[0]
    lhs = np.vstack([np.hstack([M, -np.ones((k, 1))]), np.append(np.ones(k), 0.0)])
    rhs = np.append(np.zeros(k), 1.0)
    try:
        sol = np.linalg.solve(lhs, rhs)
    except np.linalg.LinAlgError:
        return None
    y = sol[:k]
    if (y < -tol).any():
        return None
    return np.clip(y, 0.0, None) / np.clip(y, 0.0, None).sum()


# ---------------------------------------------------------------------------------------
# Enumeration


def _sorted(found: list[tuple[Equilibrium, int | None]]) -> list:
    """``(Equilibrium, index)`` pairs sorted: symmetric first, then pure, then by the
    strategies, rounded so that probabilities equal up to rounding sort by the next key,
    whichever engine computed them."""
    if len(found) < 2:
        return found
    P = -np.round(np.array([e.p for e, _ in found]), 12)
    Q = -np.round(np.array([e.q for e, _ in found]), 12)
    keys = [
        (not e.symmetric, not e.pure, tuple(p), tuple(q))
        for (e, _), p, q in zip(found, P.tolist(), Q.tolist(), strict=True)
    ]
    return [found[i] for i in sorted(range(len(found)), key=keys.__getitem__)]


_DEGENERATE_NOTE = "degenerate game: equilibria may form continua; their extreme points are listed"


def nash_equilibria(
    game: MatrixGame,
    *,
    tol: float = 1e-9,
    method: str = "auto",
    max_seconds: float | None = None,
    max_vertices: int | None = None,
    engine: str = "auto",
    progress: StageProgress | None = None,
    max_bytes: float | None = None,
    exact: bool = False,
    payoffs: tuple[ArrayLike, ArrayLike] | None = None,
) -> EquilibriumSet:
    """All extreme Nash equilibria of a two-player matrix game, and its maximal Nash subsets.

    Parameters
    ----------
    game : MatrixGame
    tol : float
        Tolerance relative to the payoff range for the tests made on the equilibria
        found (ESS, stability).  The enumeration itself decides every tie against the
        rounding error of the basis it comes from (exact ties are ties, payoff
        differences down to about 1e-13 of the range in well-conditioned games are
        differences), so which equilibria are found does not depend on ``tol``, on the
        engine or on a budget that did not run out.
    method : {"auto", "vertex", "support", "lemke-howson"}
        "auto" and "vertex": vertex enumeration (complete, degenerate games included,
        no size limit); "support": equal-size support enumeration (complete for
        nondegenerate games); "lemke-howson": all pure equilibria plus Lemke-Howson
        from every starting label (fast, incomplete).
    max_seconds : float, optional
        Stop the enumeration after about this many seconds (checked inside the
        engines' loops, between blocks of a fraction of a second); the result is then
        flagged incomplete with the reason, and what was found is listed with the
        pure equilibria and those Lemke-Howson paths reach within a quarter as long again.
    max_vertices : int, optional
        Stop after visiting this many polytope bases (vertices, for nondegenerate games).
    engine : {"auto", "qhull", "pivot", "exhaustive"}
        Vertex enumeration engine (:func:`lctgames.equilibria.extreme.extreme_equilibria`):
        "auto" solves every basis of a small game in batches, uses the certified qhull
        fast path for larger ones (under a time budget only where it is expected to
        finish well within it: qhull cannot be interrupted) and, for degenerate games,
        every basis up to m + n = 12 and lexicographic pivoting beyond.  The
        result is the same.
    progress : callable, optional
        ``progress(stage, bases)`` after each block of work (for progress displays).
    max_bytes : float, optional
        Working memory the enumeration may hold; when the next layer of the pivoting
        search would need more it stops, flagged incomplete (the CLI passes the limit of
        :func:`lctgames.core.budget.memory_limit`).
    exact : bool
        Certify the equilibria in rational arithmetic and attach them as fractions
        (``p_exact``, ``q_exact``, ``payoffs_exact``; :mod:`lctgames.equilibria.exact`):
        small games, and games whose float payoffs float64 cannot resolve, are solved
        basis by basis in integers; larger ones take the float enumeration's vertices
        and re-solve each one exactly from its labels (any mismatch sends the game
        basis by basis).  Vertex enumeration only.
    payoffs : (array_like, array_like), optional
        The exact payoffs ``(A, B)`` for ``exact=True``: integers, fractions or strings
        such as ``"2/3"`` (default: the game's floats at their exact binary values, so
        0.1 is 3602879701896397/36028797018963968).  Their floats must be the game's
        up to float64 rounding; integers beyond 2**53 (which float64 rounds) are
        where exact payoffs matter.

    Returns
    -------
    EquilibriumSet

    Raises
    ------
    TypeError
        If ``game`` is not a MatrixGame.
    ValueError
        For a bad ``tol``, ``method``, ``engine`` or budget.

    Examples
    --------
    >>> from lctgames.games.matrix import MatrixGame
    >>> hd = MatrixGame.symmetric([[-0.5, 2.0], [0.0, 1.0]], ["hawk", "dove"])
    >>> [e.p.round(3).tolist() for e in nash_equilibria(hd).symmetric_equilibria()]
    [[0.667, 0.333]]
    """
    _check_arguments(game, tol, method, engine, max_seconds, max_vertices)
    if exact and method not in ("auto", "vertex"):
        raise ValueError("exact=True needs vertex enumeration (method 'auto' or 'vertex')")
    symmetric = game.is_symmetric
    if method in ("auto", "vertex"):
        budget = Budget(max_seconds, max_vertices, progress, max_bytes)
        cand = _vertex_candidates(game, budget, engine, symmetric)
    else:
        cand = _path_candidates(game, method)
    scales = _scales(game)
    if exact:  # its own notes on ties and degeneracy, from the exact result
        return _exact_set(game, cand, tol, payoffs, scales)
    found, merged, accepted = _keep_equilibria(game, cand, tol, symmetric, scales)
    notes = cand.notes + resolution_notes(game, scales, accepted)
    if cand.degenerate:
        notes.append(_DEGENERATE_NOTE)
    comps = _nash_subsets(found, merged, cand.components, notes)
    return EquilibriumSet(
        game,
        tuple(e for e, _ in found),
        cand.name,
        cand.complete,
        cand.degenerate,
        tol,
        tuple(notes),
        tuple(comps),
        cand.reason,
        cand.engine,
    )


#: Games with at most this many bases per polytope are solved basis by basis in
#: integers in exact mode (2 x 2, where both ways took the same time, and 1 x n up to
#: n = 5); larger ones certify the float vertices. Measured on 40 games per shape, CPU
#: ms per game, basis by basis -> certifying, the same sets, subsets and flags:
#: 2 x 2 0.75 -> 0.70 (payoffs 0..999), 1.20 -> 1.22 (0..1); 3 x 4 1.80 -> 1.16,
#: 2.59 -> 2.11; 4 x 4 2.70 -> 1.23, 3.48 -> 2.30. (It was 70, up to 4 x 4, when an
#: earlier engine measured certifying as the slower way: 11.5 against 8.8 ms on
#: degenerate 4 x 4 games.)
EXACT_SMALL_BASES = 6


def _exact_set(game: MatrixGame, cand: _Candidates, tol, payoffs, scales) -> EquilibriumSet:
    """The exact counterpart of the float candidates (``nash_equilibria(exact=True)``)."""
    m, n = game.shape
    ties = _unresolved_ties(game, scales)
    brute = math.comb(m + n, m) <= EXACT_SMALL_BASES or ties is not None
    xs = exact_equilibria(
        game,
        payoffs,
        cand.LP,
        cand.LQ,
        complete=cand.complete,
        engine=cand.engine,
        brute=brute,
    )
    symmetric = game.is_symmetric
    found: list[tuple[Equilibrium, int | None]] = []
    for k, ((p, q), pay) in enumerate(zip(xs.strategies, xs.payoffs, strict=True)):
        pf = np.array([float(x) for x in p])
        qf = np.array([float(x) for x in q])
        sym = symmetric and xs.ids[k, 0] == xs.ids[k, 1]
        ess = is_ess(game.A, pf, tol) if sym else None
        stab = symmetric_stability(game.A, pf, tol) if sym else None
        supp = (tuple(i for i, x in enumerate(p) if x), tuple(j for j, x in enumerate(q) if x))
        pf.flags.writeable = qf.flags.writeable = False
        pure = len(supp[0]) == 1 and len(supp[1]) == 1
        pays = (float(pay[0]), float(pay[1]))
        eq = Equilibrium(pf, qf, pays, supp, bool(sym), pure, ess, stab, 0.0, p, q, pay)
        found.append((eq, k))
    found = _sorted(found)
    notes = cand.notes + xs.notes
    if ties is not None and xs.engine == "exact-bases":
        notes.append(f"{ties}: the float vertices were not used (every basis was solved exactly)")
    degenerate = any(xs.overlap)
    if degenerate:
        notes.append(_DEGENERATE_NOTE)
    comps = _nash_subsets(found, {}, maximal_nash_subsets(xs.ids), notes)
    reason = None if xs.complete else (cand.reason or "exact certification incomplete")
    return EquilibriumSet(
        game,
        tuple(e for e, _ in found),
        cand.name,
        xs.complete,
        degenerate,
        tol,
        tuple(notes),
        tuple(comps),
        reason,
        xs.engine,
        exact=True,
    )


def _scales(game: MatrixGame) -> tuple[float, float]:
    """The payoff span (:func:`lctgames.core.numeric.payoff_span`) and the largest
    payoff magnitude."""
    A, B = game.A, game.B
    amin, amax, bmin, bmax = A.min(), A.max(), B.min(), B.max()
    big = float(max(-amin, amax, -bmin, bmax))  # the largest |payoff|
    span = float(max(amax - amin, bmax - bmin))
    return (span if span > 0 else big if big > 0 else 1.0), big


#: Payoffs closer than this share of the range are second-order near ties: a mixed
#: equilibrium's probabilities are ratios of payoff differences, so they can be as
#: small as the differences, and its best-reply comparisons then weigh one near tie by
#: another; float64 resolves such products only above :data:`RESOLUTION` (with the
#: rounding of the sums: the factor 64).  Measured on 286 near-tie games (3 x 3 .. 7 x 7,
#: payoffs 0..3 or 0..1, two cells of each matrix moved by 1e-6, 1e-8 or 1e-10), against
#: the exact sets of their decimal payoffs, 17 float sets differed; 6 had a note before
#: this one, and the other 11 had ties 3.3e-7 .. 1e-10 of the range apart (a probability
#: of 2.2e-7 against a tie of 3.3e-7, one of 1e-10 against 1e-10), so all 17 get a note
#: now; it never fired on 1120 random games 2 x 2 .. 8 x 8 (integer 0..3 and 0..999,
#: normal, uniform; their closest payoffs 3.7e-6 of the range apart).
NEAR_TIE = math.sqrt(64 * RESOLUTION)


def resolution_notes(
    game: MatrixGame, scales: tuple[float, float] | None = None, accepted: float = 0.0
) -> list[str]:
    """A note when some payoffs one player compares differ by less than float64 resolves
    (:data:`RESOLUTION` of the range, or 64 units in the last place of the largest
    payoff), than the regret ``accepted`` for an equilibrium listed (the rounding of
    the nearly singular basis it comes from), or than :data:`NEAR_TIE` of the range
    (second-order ties): the float result may then treat them as ties; ``exact=True``
    decides them.

    >>> from lctgames.games.matrix import MatrixGame
    >>> g = MatrixGame([[1.0, 0.0], [1.0 - 1e-15, 0.0]], [[1.0, 0.0], [0.0, 1.0]])
    >>> resolution_notes(g)[0][:24]
    'payoffs 1e-15 apart (1e-'
    """
    found = _unresolved_ties(game, scales, accepted)
    if found is None:
        return []
    return [
        f"{found}; ties may be assumed where there are none: use exact=True (equilibria "
        "--exact) for the exact set"
    ]


def _unresolved_ties(
    game: MatrixGame, scales: tuple[float, float] | None = None, accepted: float = 0.0
) -> str | None:
    """What :func:`resolution_notes` finds ("payoffs X apart ... are below ..."), or None."""
    span, big = scales or _scales(game)
    floor = max(RESOLUTION * span, 64 * float(np.spacing(big)))
    # each player compares payoffs down a column of A (the row player), along a row of B
    sA, sB = np.sort(game.A, axis=0), np.sort(game.B, axis=1)
    gaps = np.concatenate(((sA[1:] - sA[:-1]).ravel(), (sB[:, 1:] - sB[:, :-1]).ravel()))
    gaps = gaps[gaps > 0]
    smallest = float(gaps.min()) if gaps.size else math.inf
    if smallest < floor:
        where = "float64's resolution for this game"
    elif smallest <= accepted:
        where = (
            f"the regret accepted for some equilibria ({accepted / span:.2g} of the range: "
            "the rounding of the nearly singular bases they come from)"
        )
    elif smallest < NEAR_TIE * span:
        where = (
            f"{NEAR_TIE:.2g} of the range: a mixed equilibrium can weigh such differences "
            f"by probabilities as small, and float64 does not resolve the products "
            f"({(smallest / span) ** 2:.2g} of the range)"
        )
    else:
        return None
    return f"payoffs {smallest:.2g} apart ({smallest / span:.2g} of the range) are below {where}"


def _check_arguments(game, tol, method, engine, max_seconds, max_vertices) -> None:
    """The argument checks of :func:`nash_equilibria` (TypeError, ValueError)."""
    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    if not (tol > 0 and math.isfinite(tol)):
        raise ValueError(f"tol must be a small positive number, got {tol!r}")
    if method not in ("auto", "vertex", "support", "lemke-howson"):
        raise ValueError(
            f"method must be 'auto', 'vertex', 'support' or 'lemke-howson', got {method!r}"
        )
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(map(repr, ENGINES))}, got {engine!r}")
    if max_seconds is not None and not (max_seconds > 0 and math.isfinite(max_seconds)):
        raise ValueError(f"max_seconds must be a positive number of seconds, got {max_seconds!r}")
    if max_vertices is not None and (
        isinstance(max_vertices, bool) or int(max_vertices) != max_vertices or max_vertices < 1
    ):
        raise ValueError(f"max_vertices must be a positive integer, got {max_vertices!r}")


@dataclass
class _Candidates:
    """Candidate profiles of one method, before the regret check, and how they were found."""

    P: np.ndarray  # (E, m) row strategies
    Q: np.ndarray  # (E, n) column strategies
    # vertex ids of each pair (vertex enumeration only; -1 for pairs found otherwise)
    edges: np.ndarray
    band: np.ndarray  # each pair's rounding band (scaled payoffs); nan when unknown
    LP: np.ndarray  # labels (game order) of the enumerated pairs' P vertices
    LQ: np.ndarray  # and Q vertices
    components: list[list[int]]  # maximal Nash subsets, as indices into the pairs
    degenerate: bool
    complete: bool
    reason: str | None  # why the list may be incomplete
    name: str  # the method, as EquilibriumSet records it
    engine: str  # the vertex-enumeration engine used ("" for other methods)
    notes: list[str]


#: Band of candidates that no enumeration certified (Lemke-Howson, support enumeration):
#: the rounding of a basis of condition number up to 1e4.
_PATH_KAPPA = 1e4


def _vertex_candidates(
    game: MatrixGame, budget: Budget, engine: str, symmetric: bool
) -> _Candidates:
    """Vertex enumeration (:func:`lctgames.equilibria.extreme.extreme_equilibria`); when
    the budget runs out, every pure equilibrium and the Lemke-Howson paths' are added."""
    ext = extreme_equilibria(
        game.A, game.B, symmetric=symmetric, tol=0.0, budget=budget, engine=engine
    )
    notes = list(ext.notes)
    P = ext.X / ext.X.sum(axis=1, keepdims=True)
    Q = ext.Y / ext.Y.sum(axis=1, keepdims=True)
    edges, band = ext.ids.astype(np.intp), ext.band
    reason = None
    if not ext.complete:
        reason = budget.reason or "budget reached"
        extra = _pure_equilibria(game) + lemke_howson_paths(game, **_path_budget(budget))
        notes.append(
            f"{len(P)} extreme equilibria found before the budget ran out; every pure "
            "equilibrium and those found by Lemke-Howson paths are added"
        )
        if extra:
            P = np.vstack([P, [p for p, _ in extra]])
            Q = np.vstack([Q, [q for _, q in extra]])
            edges = np.vstack([edges, np.full((len(extra), 2), -1)])
            band = np.concatenate([band, np.full(len(extra), np.nan)])
    return _Candidates(
        P,
        Q,
        edges,
        band,
        ext.LP,
        ext.LQ,
        maximal_nash_subsets(ext.ids),
        ext.degenerate,
        ext.complete,
        reason,
        "vertex-enumeration",
        ext.engine,
        notes,
    )


def _path_budget(budget: Budget) -> dict:
    """Lemke-Howson's share after a budget ran out: a quarter of the time budget again,
    and as many pivots as the vertex budget (a path costs about one basis per pivot)."""
    out: dict = {}
    if budget.max_seconds is not None:
        out["deadline"] = budget.start + 1.25 * budget.max_seconds
    if budget.max_vertices is not None:
        out["max_pivots"] = max(int(budget.max_vertices), 100)
    return out


def _path_candidates(game: MatrixGame, method: str) -> _Candidates:
    """Equal-size support enumeration (``method="support"``), or every pure equilibrium
    and the Lemke-Howson paths' (``"lemke-howson"``); both may miss equilibria."""
    m, n = game.shape
    if method == "support":
        pairs = _support_enumeration(game, 1e-9)
    else:
        pairs = _pure_equilibria(game) + lemke_howson_paths(game)
    P = np.array([p for p, _ in pairs]).reshape(-1, m)
    Q = np.array([q for _, q in pairs]).reshape(-1, n)
    edges = np.full((len(P), 2), -1)
    band = np.full(len(P), np.nan)
    L = np.zeros((0, m + n), dtype=bool)
    degenerate = degenerate_profiles(game, P, Q)
    if method == "support":
        reason = (
            "support enumeration may miss equilibria of degenerate games" if degenerate else None
        )
        notes = [reason] if reason else []
        name = "support-enumeration"
        return _Candidates(
            P, Q, edges, band, L, L, [], degenerate, not degenerate, reason, name, "", notes
        )
    reason = "Lemke-Howson paths need not reach every equilibrium"
    name = "pure+lemke-howson"
    return _Candidates(P, Q, edges, band, L, L, [], degenerate, False, reason, name, "", [])


def degenerate_profiles(game: MatrixGame, P: np.ndarray, Q: np.ndarray) -> bool:
    """Whether some profile ``(P[k], Q[k])`` has a player with more pure best replies
    (within rounding) than the other's support size: a degenerate equilibrium."""
    if not len(P):
        return False
    scale = payoff_span(game.A, game.B)
    eps = float(rounding_band(_PATH_KAPPA, sum(game.shape))) * scale
    AQ = Q @ game.A.T  # (E, m)
    PB = P @ game.B  # (E, n)
    br_rows = (AQ >= AQ.max(axis=1, keepdims=True) - eps).sum(axis=1)
    br_cols = (PB >= PB.max(axis=1, keepdims=True) - eps).sum(axis=1)
    more = (br_rows > (Q > 1e-12).sum(axis=1)) | (br_cols > (P > 1e-12).sum(axis=1))
    return bool(more.any())


def regrets(game: MatrixGame, P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """:func:`regret` of each profile ``(P[k], Q[k])``, vectorised."""
    AQ = Q @ game.A.T
    PB = P @ game.B
    r1 = AQ.max(axis=1, initial=-np.inf) - (P * AQ).sum(axis=1)
    r2 = PB.max(axis=1, initial=-np.inf) - (PB * Q).sum(axis=1)
    return np.maximum(np.maximum(r1, r2), 0.0)


def _keep_equilibria(game: MatrixGame, cand: _Candidates, tol: float, symmetric: bool, scales):
    """The candidates that are equilibria, duplicates merged: ``(found, merged,
    accepted)`` with ``found`` sorted ``(Equilibrium, pair index or None)``, ``merged``
    mapping a dropped duplicate's pair index to the one it duplicates, and ``accepted``
    the largest regret the kept ones were allowed (0 if none).

    A candidate is kept when its regret is within its rounding band (scaled back to
    payoff units, plus the rounding of the regret's own sums): what the enumeration
    certified is then an equilibrium up to rounding, and an epsilon-equilibrium whose
    epsilon float64 resolves is not.  The kept ones are built as arrays, not one by one
    (a small game's cost is its count of NumPy calls).
    """
    scale, big = scales
    m, n = game.shape
    band = np.where(np.isnan(cand.band), rounding_band(_PATH_KAPPA, m + n), cand.band)
    limit = 4 * band * scale + 8 * (m + n) * float(np.spacing(big))
    r = regrets(game, cand.P, cand.Q)
    kept = np.flatnonzero(r <= limit)
    enumerated = cand.edges[kept, 0] >= 0
    merged: dict[int, int] = {}  # pair index -> pair index it duplicates
    if not enumerated.all():
        kept, merged = _merge_paths(cand, kept.tolist(), enumerated.tolist())
        enumerated = cand.edges[kept, 0] >= 0
    P, Q = cand.P[kept], cand.Q[kept]
    paths = ~enumerated
    if paths.any():  # supports cleaned (vertex coordinates are exact zeros already)
        for X in (P, Q):
            Xc = np.where(X[paths] > 1e-12, X[paths], 0.0)
            X[paths] = Xc / Xc.sum(axis=1, keepdims=True)
    if symmetric:
        # an enumerated pair is symmetric when it is one vertex of the one polytope
        # paired with itself; a path's end point when p and q agree
        edges = cand.edges[kept]
        sym = np.where(
            enumerated, edges[:, 0] == edges[:, 1], np.isclose(P, Q, atol=1e-9).all(axis=1)
        )
        Q[sym] = P[sym]
    else:
        sym = np.zeros(len(kept), dtype=bool)
    pay_p = ((P @ game.A) * Q).sum(axis=1).tolist()
    pay_q = ((P @ game.B) * Q).sum(axis=1).tolist()
    P.flags.writeable = Q.flags.writeable = False
    found = []
    rows = zip(
        kept.tolist(), enumerated.tolist(), sym.tolist(), pay_p, pay_q, r[kept].tolist(),
        (P != 0).tolist(), (Q != 0).tolist(), strict=True,
    )  # fmt: skip
    for i, (k, enum, s, a, b, rk, nz_p, nz_q) in enumerate(rows):
        p = P[i]
        q = p if s else Q[i]
        ess = is_ess(game.A, p, tol) if s else None
        stab = symmetric_stability(game.A, p, tol) if s else None
        supp = _support(nz_p), _support(nz_p if s else nz_q)
        pure = len(supp[0]) == 1 and len(supp[1]) == 1
        found.append((Equilibrium(p, q, (a, b), supp, s, pure, ess, stab, rk), k if enum else None))
    accepted = float(limit[kept].max()) if len(kept) else 0.0
    return _sorted(found), merged, accepted


def _support(nonzero: list[bool]) -> tuple[int, ...]:
    return tuple(j for j, x in enumerate(nonzero) if x)


def _merge_paths(cand: _Candidates, ok: list[int], enumerated: list[bool]):
    """``(kept, merged)``: a path's end point that the enumeration (or another path)
    already has is merged into it (``merged[k]`` = the pair index it duplicates)."""
    kept: list[int] = []
    merged: dict[int, int] = {}
    for k, enum in zip(ok, enumerated, strict=True):
        if not enum and kept:
            same = (np.abs(cand.P[kept] - cand.P[k]).max(axis=1) <= 1e-9) & (
                np.abs(cand.Q[kept] - cand.Q[k]).max(axis=1) <= 1e-9
            )
            if same.any():
                merged[k] = kept[int(np.argmax(same))]
                continue
        kept.append(k)
    return np.array(kept, dtype=np.intp), merged


def _nash_subsets(found, merged: dict[int, int], components, notes: list[str]) -> list:
    """The maximal Nash subsets as indices into the sorted equilibria (a merged duplicate
    counts as the equilibrium it duplicates); a note lists those of several."""
    where = {k: i for i, (_, k) in enumerate(found) if k is not None}
    where.update({k: where[j] for k, j in merged.items() if j in where})
    comps = sorted(
        {
            tuple(sorted({where[e] for e in comp if e in where}))
            for comp in components
            if any(e in where for e in comp)
        }
    )
    big = [c for c in comps if len(c) > 1]
    if big:
        shown = ", ".join("{" + ", ".join(map(str, c)) + "}" for c in big[:6])
        more = f" and {len(big) - 6} more" if len(big) > 6 else ""
        notes.append(
            f"maximal Nash subsets of several extreme equilibria: {shown}{more}; every "
            "convex combination within one subset (conv X x conv Y) is an equilibrium"
        )
    return comps
