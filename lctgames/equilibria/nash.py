"""Nash equilibria, ESS and stability of two-player matrix games.

:func:`nash_equilibria` lists every extreme Nash equilibrium, and the maximal Nash
subsets they form, by vertex enumeration of the two best-response polytopes (the
algorithm behind Gambit's ``enummixed``; :mod:`lctgames.equilibria.extreme`):

- a nondegenerate row polytope is enumerated by qhull (``scipy.spatial``) under a
  certificate of completeness, and each vertex's partner is found by one linear solve;
- anything degenerate (ties, which -EI matrices built from rounded data can have) goes
  through lexicographic pivoting (the rule of lrs), which visits every vertex of the
  perturbed polytope and so finds every extreme equilibrium; the result is flagged
  ``degenerate`` and ``components`` lists the maximal Nash subsets (every convex
  combination within one is an equilibrium too).

Measured in ``analysis/bench_equilibria.py`` (same games, one process), this is faster
than QuantEcon's ``vertex_enumeration`` (qhull on both polytopes) on random games up to
16 x 16 and complete on degenerate ones.  There is no size cut-off: the list is
incomplete (``complete=False``, with the reason) only when a budget the caller set
(``max_seconds``, ``max_vertices``) runs out; then the equilibria found so far are
listed, plus every pure equilibrium and those Lemke-Howson paths reach.  Equal-size
support enumeration and Lemke-Howson alone are available on request.  Every reported
profile is checked to have zero regret.

For symmetric games (``B = A.T``) both players' polytopes are one, enumerated once; a
symmetric equilibrium ``(p, p)`` is a vertex paired with itself, so symmetry is decided
exactly, not by comparing floats.  Each symmetric equilibrium also gets the ESS test
(Maynard Smith's conditions, decided exactly on the cone of alternative best replies)
and a stability class from the definiteness of ``A`` on the tangent space of its support
face (Hofbauer and Sigmund 1998; docs/pipeline.md).

References
----------
Avis, Rosenberg, Savani & von Stengel (2010), "Enumeration of Nash equilibria for
two-player games", Economic Theory 42:9-37.
Maynard Smith (1982), *Evolution and the Theory of Games*.
Kaplan (2000), "A test for copositive matrices", Linear Algebra Appl. 313:203-206.
Hopkins (1999), "Learning, matching, and aggregation", Games Econ. Behav. 26:79-110.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.numeric import payoff_span
from lctgames.equilibria.ess import is_ess, symmetric_stability
from lctgames.equilibria.extreme import extreme_equilibria, maximal_nash_subsets
from lctgames.equilibria.lemke_howson import lemke_howson_paths
from lctgames.equilibria.polytopes import Budget, StageProgress
from lctgames.games.matrix import MatrixGame

__all__ = [
    "Equilibrium",
    "EquilibriumSet",
    "nash_equilibria",
    "pure_equilibrium_cells",
    "unmatched",
    "regret",
    "dominated_strategies",
    "iterated_dominance",
    "SocialOptimum",
    "social_optimum",
    "Agreement",
    "compare_games",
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

    def to_dict(
        self, methods: Sequence[str] | None = None, col_methods: Sequence[str] | None = None
    ) -> dict:
        """Plain-JSON form; supports are given by label when labels are passed."""
        rows = methods or [str(i) for i in range(len(self.p))]
        cols = col_methods or rows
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
        other methods).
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
            "tol": self.tol,
            "notes": list(self.notes),
            "equilibria": [e.to_dict(g.methods, g.col_methods) for e in self.equilibria],
            "components": [list(c) for c in self.components],
        }


# ---------------------------------------------------------------------------------------
# Helpers


def _scale(game: MatrixGame) -> float:
    """The game's payoff scale (:func:`lctgames.core.numeric.payoff_span`): tolerances are
    relative to it, so that a game and its positive rescalings get one answer."""
    return payoff_span(game.A, game.B)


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
    eps = tol * _scale(game)
    rows = game.A >= game.A.max(axis=0, keepdims=True) - eps
    cols = game.B >= game.B.max(axis=1, keepdims=True) - eps
    return [(int(i), int(j)) for i, j in np.argwhere(rows & cols)]


def _pure_equilibria(game: MatrixGame, tol: float):
    """Every pure equilibrium as a pair of unit vectors."""
    m, n = game.shape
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


def _order(e: Equilibrium):
    return (not e.symmetric, not e.pure, tuple(-e.p), tuple(-e.q))


def nash_equilibria(
    game: MatrixGame,
    *,
    tol: float = 1e-9,
    method: str = "auto",
    max_seconds: float | None = None,
    max_vertices: int | None = None,
    engine: str = "auto",
    progress: StageProgress | None = None,
) -> EquilibriumSet:
    """All extreme Nash equilibria of a two-player matrix game, and its maximal Nash subsets.

    Parameters
    ----------
    game : MatrixGame
    tol : float
        Tolerance relative to the payoff range, used for labels, ties and the final
        zero-regret check.
    method : {"auto", "vertex", "support", "lemke-howson"}
        "auto" and "vertex": vertex enumeration (complete, degenerate games included,
        no size limit); "support": equal-size support enumeration (complete for
        nondegenerate games); "lemke-howson": all pure equilibria plus Lemke-Howson
        from every starting label (fast, incomplete).
    max_seconds : float, optional
        Stop the enumeration after about this many seconds (checked between blocks of
        pivots); the result is then flagged incomplete with the reason.
    max_vertices : int, optional
        Stop after visiting this many polytope bases (vertices, for nondegenerate games).
    engine : {"auto", "qhull", "pivot"}
        Vertex enumeration engine: "auto" uses the certified qhull fast path when it
        applies (never under a budget, as qhull cannot be interrupted), "pivot" always
        lexicographic pivoting.  The result is the same.
    progress : callable, optional
        ``progress(stage, bases)`` after each block of pivots (for progress displays).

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
    # Labels use a slightly looser tolerance than the regret check, so that vertices
    # computed with rounding error still match; the regret check rejects false pairs.
    label_tol = 10 * tol
    if method in ("auto", "vertex"):
        budget = Budget(max_seconds, max_vertices, progress)
        cand = _vertex_candidates(game, label_tol, budget, engine)
    else:
        cand = _path_candidates(game, method, label_tol)
    notes = cand.notes
    if cand.degenerate:
        notes.append(
            "degenerate game: equilibria may form continua; their extreme points are listed"
        )
    found, merged = _keep_equilibria(game, cand, tol, label_tol)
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
    if engine not in ("auto", "qhull", "pivot"):
        raise ValueError(f"engine must be 'auto', 'qhull' or 'pivot', got {engine!r}")
    if max_seconds is not None and not (max_seconds > 0 and math.isfinite(max_seconds)):
        raise ValueError(f"max_seconds must be a positive number of seconds, got {max_seconds!r}")
    if max_vertices is not None and (
        isinstance(max_vertices, bool) or int(max_vertices) != max_vertices or max_vertices < 1
    ):
        raise ValueError(f"max_vertices must be a positive integer, got {max_vertices!r}")


@dataclass
class _Candidates:
    """Candidate profiles of one method, before the regret check, and how they were found."""

    pairs: list
    # vertex ids of each pair (vertex enumeration only; None for pairs found otherwise)
    edges: list[tuple[int, ...] | None] | None
    components: list[list[int]]  # maximal Nash subsets, as indices into pairs
    degenerate: bool
    complete: bool
    reason: str | None  # why the list may be incomplete
    name: str  # the method, as EquilibriumSet records it
    engine: str  # the vertex-enumeration engine used ("" for other methods)
    notes: list[str]


def _vertex_candidates(game: MatrixGame, label_tol: float, budget: Budget, engine: str):
    """Vertex enumeration (:func:`lctgames.equilibria.extreme.extreme_equilibria`); when
    the budget runs out, every pure equilibrium and the Lemke-Howson paths' are added."""
    ext = extreme_equilibria(
        game.A, game.B, symmetric=game.is_symmetric, tol=label_tol, budget=budget, engine=engine
    )
    notes = list(ext.notes)
    pairs = [(x / x.sum(), y / y.sum()) for x, y in zip(ext.X, ext.Y, strict=True)]
    edges: list[tuple[int, ...] | None] = [tuple(int(v) for v in e) for e in ext.ids]
    reason = None
    if not ext.complete:
        reason = budget.reason or "budget reached"
        extra = _pure_equilibria(game, label_tol) + lemke_howson_paths(game)
        notes.append(
            f"{len(pairs)} extreme equilibria found before the budget ran out; every pure "
            "equilibrium and those found by Lemke-Howson paths are added"
        )
        pairs += extra
        edges += [None] * len(extra)
    return _Candidates(
        pairs,
        edges,
        maximal_nash_subsets(ext.ids),
        ext.degenerate,
        ext.complete,
        reason,
        "vertex-enumeration",
        ext.engine,
        notes,
    )


def _path_candidates(game: MatrixGame, method: str, label_tol: float) -> _Candidates:
    """Equal-size support enumeration (``method="support"``), or every pure equilibrium
    and the Lemke-Howson paths' (``"lemke-howson"``); both may miss equilibria."""
    if method == "support":
        pairs = _support_enumeration(game, label_tol)
        degenerate = _looks_degenerate(game, pairs, label_tol)
        reason = None
        if degenerate:
            reason = "support enumeration may miss equilibria of degenerate games"
        notes = [reason] if reason else []
        name = "support-enumeration"
        return _Candidates(pairs, None, [], degenerate, not degenerate, reason, name, "", notes)
    pairs = _pure_equilibria(game, label_tol) + lemke_howson_paths(game)
    degenerate = _looks_degenerate(game, pairs, label_tol)
    reason = "Lemke-Howson paths need not reach every equilibrium"
    return _Candidates(pairs, None, [], degenerate, False, reason, "pure+lemke-howson", "", [])


def _keep_equilibria(game: MatrixGame, cand: _Candidates, tol: float, label_tol: float):
    """The candidates that are equilibria (zero regret up to ``100 tol`` of the payoff
    range), duplicates within ``label_tol`` merged: ``(found, merged)`` with ``found``
    sorted ``(Equilibrium, pair index or None)`` and ``merged`` mapping a dropped
    duplicate's pair index to the one it duplicates."""
    scale = _scale(game)
    pairs, edges = cand.pairs, cand.edges
    found: list[tuple[Equilibrium, int | None]] = []
    m, n = game.shape
    kept_p, kept_q = np.zeros((len(pairs), m)), np.zeros((len(pairs), n))
    merged: dict[int, int] = {}  # pair index -> pair index it duplicates (within tol)
    first_of: dict[int, int] = {}  # kept slot -> pair index
    for k, (p, q) in enumerate(pairs):
        edge = edges[k] if edges is not None else None
        nk = len(first_of)
        if nk and (cand.degenerate or edge is None):
            # nearly degenerate data can give vertices closer than tol: one equilibrium
            same = (np.abs(kept_p[:nk] - p).max(axis=1) <= label_tol) & (
                np.abs(kept_q[:nk] - q).max(axis=1) <= label_tol
            )
            if same.any():
                merged[k] = first_of[int(np.argmax(same))]
                continue
        r = regret(game, p, q)
        if r > 10 * label_tol * scale:  # = 100 tol, relative to the payoff range
            continue
        kept_p[nk], kept_q[nk] = p, q
        first_of[nk] = k
        eq = _equilibrium(game, p, q, edge, r, tol, label_tol)
        found.append((eq, k if edge is not None else None))
    found.sort(key=lambda t: _order(t[0]))
    return found, merged


def _equilibrium(game: MatrixGame, p, q, edge, r: float, tol: float, label_tol: float):
    """One :class:`Equilibrium`: support cleaned to ``label_tol``, symmetry decided (by
    the vertex ids when there are any), ESS and stability of a symmetric one."""
    symmetric_game = game.is_symmetric
    p = np.where(p > label_tol, p, 0.0)
    q = np.where(q > label_tol, q, 0.0)
    p, q = p / p.sum(), q / q.sum()
    if symmetric_game and edge is not None:
        sym = edge[0] == edge[1]  # one vertex of the one polytope, paired with itself
    else:
        sym = symmetric_game and bool(np.allclose(p, q, atol=label_tol))
    if sym:
        q = p
    supp = (tuple(np.flatnonzero(p).tolist()), tuple(np.flatnonzero(q).tolist()))
    ess = stab = None
    if sym:
        ess = is_ess(game.A, p, tol)
        stab = symmetric_stability(game.A, p, tol)
    for arr in (p, q):
        arr.setflags(write=False)
    return Equilibrium(
        p,
        q,
        game.payoffs(p, q),
        supp,
        sym,
        len(supp[0]) == 1 and len(supp[1]) == 1,
        ess,
        stab,
        r,
    )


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


def _looks_degenerate(game: MatrixGame, pairs, tol: float) -> bool:
    """A profile with more pure best replies than its support size signals degeneracy."""
    scale = _scale(game)
    for p, q in pairs:
        br_rows = np.sum(game.A @ q >= (game.A @ q).max() - tol * scale)
        br_cols = np.sum(p @ game.B >= (p @ game.B).max() - tol * scale)
        if br_rows > np.sum(q > tol) or br_cols > np.sum(p > tol):
            return True
    # Ties between pure strategies against a pure opponent are the common source.
    for M in (game.A, game.B.T):
        for j in range(M.shape[1]):
            col = np.sort(M[:, j])[::-1]
            if len(col) > 1 and col[0] - col[1] <= tol * scale:
                return True
    return False


# ---------------------------------------------------------------------------------------
# Dominance, social optimum, agreement


def dominated_strategies(
    game: MatrixGame, player: int = 0, *, mixed: bool = True, tol: float = 1e-9
) -> dict[int, str]:
    """Strictly dominated strategies of one player.

    Parameters
    ----------
    game : MatrixGame
    player : {0, 1}
        0 for the row player, 1 for the column player.
    mixed : bool
        Also test domination by mixed strategies (a linear program per strategy).

    Returns
    -------
    dict
        ``{index: description}`` naming a dominating strategy for each dominated one.
    """
    M = game.A if player == 0 else game.B.T
    labels = game.methods if player == 0 else game.col_methods
    eps = tol * _scale(game)
    out: dict[int, str] = {}
    k = M.shape[0]
    for i in range(k):
        for j in range(k):
            if j != i and np.all(M[j] > M[i] + eps):
                out[i] = f"strictly dominated by {labels[j]}"
                break
        if i in out or not mixed or k < 3:
            continue
        # maximise e subject to sigma @ M >= M[i] + e, sigma in the simplex, sigma_i = 0.
        others = [j for j in range(k) if j != i]
        c = np.zeros(len(others) + 1)
        c[-1] = -1.0
        A_ub = np.hstack([-M[others].T, np.ones((M.shape[1], 1))])
        b_ub = -M[i]
        A_eq = np.append(np.ones(len(others)), 0.0)[None, :]
        from scipy.optimize import linprog  # about 0.3 s to import: only for mixed dominance

        res = linprog(
            c,
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=A_eq,
            b_eq=[1.0],
            bounds=[(0, None)] * len(others) + [(None, None)],
            method="highs",
        )
        if res.status == 0 and -res.fun > eps:
            sigma = res.x[:-1]
            mix = ", ".join(
                f"{labels[j]}:{s:.3g}" for j, s in zip(others, sigma, strict=True) if s > 1e-9
            )
            out[i] = f"strictly dominated by the mix ({mix})"
    return out


def iterated_dominance(
    game: MatrixGame, *, mixed: bool = True, tol: float = 1e-9
) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Iterated elimination of strictly dominated strategies.

    Returns
    -------
    (tuple of int, tuple of int)
        Surviving row and column strategy indices.
    """
    rows = list(range(game.shape[0]))
    cols = list(range(game.shape[1]))
    while True:
        sub = MatrixGame(
            game.A[np.ix_(rows, cols)],
            game.B[np.ix_(rows, cols)],
            [game.methods[i] for i in rows],
            [game.col_methods[j] for j in cols],
        )
        dr = dominated_strategies(sub, 0, mixed=mixed, tol=tol)
        dc = dominated_strategies(sub, 1, mixed=mixed, tol=tol)
        if not dr and not dc:
            return tuple(rows), tuple(cols)
        rows = [r for k, r in enumerate(rows) if k not in dr]
        cols = [c for k, c in enumerate(cols) if k not in dc]


@dataclass(frozen=True)
class SocialOptimum:
    """Cells maximising the sum of payoffs and the equilibria that reach that sum."""

    cells: tuple[tuple[int, int], ...]
    value: float
    reached_by: tuple[int, ...]


def social_optimum(
    game: MatrixGame, equilibria: Iterable[Equilibrium] | None = None, tol: float = 1e-9
) -> SocialOptimum:
    """The pure cells with the largest ``A + B`` and which equilibria attain it."""
    total = game.A + game.B
    best = float(total.max())
    eps = tol * _scale(game)
    cells = tuple((int(i), int(j)) for i, j in np.argwhere(total >= best - eps))
    eqs = equilibria if equilibria is not None else nash_equilibria(game, tol=tol)
    reached = tuple(k for k, e in enumerate(eqs) if sum(e.payoffs) >= best - 10 * eps)
    return SocialOptimum(cells, best, reached)


@dataclass(frozen=True)
class Agreement:
    """How two games on the same methods compare (e.g. the −EI game and the payoff game).

    Attributes
    ----------
    same_equilibria : bool
    only_first, only_second : tuple of (p, q)
        Equilibrium profiles found in one game only.
    same_best_responses : bool
    best_response_differences : tuple of str
        One line per pure opponent strategy whose best-reply sets differ.
    """

    same_equilibria: bool
    only_first: tuple
    only_second: tuple
    same_best_responses: bool
    best_response_differences: tuple[str, ...]

    @property
    def agree(self) -> bool:
        return self.same_equilibria and self.same_best_responses


def _best_replies(M: np.ndarray, eps: float) -> list[set[int]]:
    return [set(np.flatnonzero(M[:, j] >= M[:, j].max() - eps).tolist()) for j in range(M.shape[1])]


def compare_games(first: MatrixGame, second: MatrixGame, *, tol: float = 1e-9) -> Agreement:
    """Compare equilibria and best responses of two games on the same strategies.

    Raises
    ------
    ValueError
        If the games have different shapes or labels.
    """
    if first.shape != second.shape or first.methods != second.methods:
        raise ValueError("games must have the same strategies to be compared")
    e1 = nash_equilibria(first, tol=tol)
    e2 = nash_equilibria(second, tol=tol)
    atol = max(tol * 1e4, 1e-6)

    def missing(a, b):
        return tuple((x.p, x.q) for x in unmatched(a, b, atol=atol))

    only1, only2 = missing(e1, e2), missing(e2, e1)
    diffs = []
    for player, (M1, M2, own, other) in enumerate(
        (
            (first.A, second.A, first.methods, first.col_methods),
            (first.B.T, second.B.T, first.col_methods, first.methods),
        )
    ):
        br1 = _best_replies(M1, tol * _scale(first))
        br2 = _best_replies(M2, tol * _scale(second))
        for j, (s1, s2) in enumerate(zip(br1, br2, strict=True)):
            if s1 != s2:
                who = "row" if player == 0 else "column"
                diffs.append(
                    f"{who} player's best reply to {other[j]}: "
                    f"{sorted(own[i] for i in s1)} vs {sorted(own[i] for i in s2)}"
                )
        if first.is_symmetric and second.is_symmetric:
            break  # the column player's best replies mirror the row player's
    return Agreement(not only1 and not only2, only1, only2, not diffs, tuple(diffs))
