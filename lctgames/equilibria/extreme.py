"""Extreme Nash equilibria of a bimatrix game and its maximal Nash subsets.

An extreme equilibrium is a pair of vertices ``x`` of ``P = {x >= 0 : B.T x <= 1}`` and
``y`` of ``Q = {y >= 0 : A y <= 1}`` whose labels together cover every pure strategy
(von Stengel 2002).  :func:`extreme_equilibria` finds all of them:

1. **Fast path** (nondegenerate ``P``): the vertices of ``P`` by qhull with a
   certificate (:func:`lctgames.equilibria.polytopes.qhull_vertices`), then each vertex's partner
   by one linear solve: a vertex with support ``S`` and best-reply columns ``C``
   (``|S| = |C|``) can only pair with the ``y`` on ``C`` that makes every row of ``S``
   a best reply.  Only one polytope is enumerated, and no pairs are compared; that is
   why this beats QuantEcon's ``vertex_enumeration``, which computes both hulls and
   hashes their labels (measured in ``analysis/bench_equilibria.py``).
2. **Exact path** (a degenerate polytope, a singular partner system, or a budget): both
   polytopes by lexicographic pivoting (:func:`lctgames.equilibria.polytopes.pivot_vertices`), or
   basis by basis when they are small (:func:`lctgames.equilibria.polytopes.exhaustive_vertices`);
   a symmetric game's two polytopes are one, then every pair whose labels cover all
   strategies: complementary label sets by a hash join, pairs involving a degenerate
   vertex (more labels than its dimension) by a vectorised superset test on bit words.

Maximal Nash subsets (:func:`maximal_nash_subsets`) are the maximal complete bipartite
subgraphs ``X x Y`` of the graph of extreme equilibria: every convex combination of
``conv(X) x conv(Y)`` is an equilibrium, and every equilibrium lies in such a set.  This
is what Gambit's enummixed reports as cliques (Avis et al. 2010, §5; Bron-Kerbosch in
von Stengel's bipartite form).  Here they come from closing the family of neighbourhood
sets under intersection, which is exact and fast for the small graphs games produce.

References
----------
von Stengel, B. (2002), "Computing equilibria for two-person games", Handbook of Game
Theory 3, ch. 45.
Avis, Rosenberg, Savani & von Stengel (2010), "Enumeration of Nash equilibria for
two-player games", Economic Theory 42:9-37.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lctgames.equilibria.polytopes import (
    EXHAUSTIVE_BASES,
    Budget,
    Vertices,
    exhaustive_vertices,
    pack,
    pivot_vertices,
    qhull_vertices,
    row_keys,
)

__all__ = [
    "Extreme",
    "extreme_equilibria",
    "maximal_nash_subsets",
    "complementary_pairs",
    "positive_payoffs",
]

_PAIR_BLOCK = 1 << 22  # pair tests per vectorised block in the superset join


@dataclass(frozen=True, eq=False)
class Extreme:
    """Extreme equilibria found, as unnormalised vertices and vertex ids.

    Attributes
    ----------
    X, Y : ndarray, shape (E, m) and (E, n)
        The vertices of P and Q of each equilibrium (normalise to get strategies).
    ids : ndarray of int, shape (E, 2)
        Vertex ids: equal ids mean equal vertices (row ids and column ids are separate,
        except in a symmetric game, where both index the one polytope).
    degenerate : bool
        A vertex with more labels than its dimension was met.
    complete : bool
        Every extreme equilibrium is listed (False only when the budget ran out).
    engine : str
        How the vertices were found ("qhull+partner", "exhaustive" or "lex-pivoting").
    bases : int
        Bases visited over all polytopes.
    notes : tuple of str
    """

    X: np.ndarray
    Y: np.ndarray
    ids: np.ndarray
    degenerate: bool
    complete: bool
    engine: str
    bases: int
    notes: tuple[str, ...] = ()


def positive_payoffs(M: np.ndarray) -> np.ndarray:
    """Positive affine image of ``M`` with entries in [1, 2] (equilibria unchanged)."""
    span = np.ptp(M)
    return 1.0 + (M - M.min()) / (span if span > 0 else 1.0)


def complementary_pairs(LP: np.ndarray, LQ: np.ndarray, m: int) -> np.ndarray:
    """Index pairs ``(a, b)`` with ``LP[a] | LQ[b]`` all true (label sets covering all).

    Parameters
    ----------
    LP, LQ : ndarray of bool, shape (VP, m + n) and (VQ, m + n)
        Label sets of the vertices of P and Q in the same (game) label order.
    m : int
        Dimension of P (every vertex of P has at least ``m`` labels, of Q ``n``).

    Returns
    -------
    ndarray of int, shape (E, 2)
    """
    N = LP.shape[1]
    n = N - m
    if not len(LP) or not len(LQ):
        return np.zeros((0, 2), dtype=np.intp)
    need = pack(~LP)  # labels the partner must have
    have = pack(LQ)
    cp, cq = LP.sum(axis=1), LQ.sum(axis=1)
    # Disjoint complementary sets (every pair of simple vertices): a hash join.
    kq = row_keys(have)
    order = np.argsort(kq, kind="stable")
    sk = kq[order]
    kp = row_keys(need)
    i = np.minimum(np.searchsorted(sk, kp), len(sk) - 1)
    hit = sk[i] == kp
    out = [np.column_stack([np.flatnonzero(hit), order[i[hit]]])]
    # Overlapping label sets need a degenerate vertex (more labels than its dimension):
    # degenerate rows against all columns, degenerate columns against simple rows.
    degP = np.flatnonzero(cp > m)
    degQ = np.flatnonzero(cq > n)
    simpleP = np.flatnonzero(cp == m)
    # (rows, their needed labels, columns, their labels, whether rows are Q's vertices)
    jobs: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, bool]] = [
        (degP, need, np.arange(len(LQ)), have, False)
    ]
    if len(degQ) and len(simpleP):
        jobs.append((degQ, pack(~LQ), simpleP, pack(LP), True))
    for rows, needs, cols, haves, swap in jobs:
        if not len(rows):
            continue
        hv = haves[cols]
        step = max(1, _PAIR_BLOCK // max(1, len(cols)))
        for s0 in range(0, len(rows), step):
            blk = needs[rows[s0 : s0 + step]]
            ok = ~((blk[:, None, :] & ~hv[None, :, :]).any(axis=2))
            a, b = np.nonzero(ok)
            a, b = rows[s0 + a], cols[b]
            out.append(np.column_stack([b, a]) if swap else np.column_stack([a, b]))
    pairs = np.concatenate(out).astype(np.intp)
    if len(pairs):
        pairs = np.unique(pairs, axis=0)
    return pairs


def _partners(
    VP: Vertices, A: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool] | None:
    """Partner ``y`` of each simple vertex of P by one solve, or None if some is singular.

    Returns ``(rows, Y, LQ, degenerate)``: the P vertices with a feasible partner, the
    partners (unnormalised, in Q), their label sets (game order) and whether some
    partner has more than ``n`` labels.
    """
    m, n = A.shape
    L = VP.labels
    S = ~L[:, :m]  # support of x
    C = L[:, m:]  # best-reply columns
    k = S.sum(axis=1)
    row_parts: list[np.ndarray] = []
    Ys: list[np.ndarray] = []
    for size in np.unique(k):
        if size == 0:
            continue  # the origin has no partner
        idx = np.flatnonzero(k == size)
        si = np.nonzero(S[idx])[1].reshape(len(idx), size)
        cj = np.nonzero(C[idx])[1].reshape(len(idx), size)
        sub = A[si[:, :, None], cj[:, None, :]]  # (V, k, k): A[S, C]
        try:
            yc = np.linalg.solve(sub, np.ones((len(idx), size, 1)))[:, :, 0]
        except np.linalg.LinAlgError:
            return None
        resid = np.abs(np.matmul(sub, yc[:, :, None])[:, :, 0] - 1.0).max(axis=1)
        if not np.isfinite(yc).all() or (resid > 1e-6).any():
            return None
        Y = np.zeros((len(idx), n))
        Y[np.arange(len(idx))[:, None], cj] = yc
        feas = (Y >= -tol).all(axis=1) & ((Y @ A.T) <= 1.0 + tol).all(axis=1)
        row_parts.append(idx[feas])
        Ys.append(np.clip(Y[feas], 0.0, None))
    if not row_parts:
        return np.zeros(0, np.intp), np.zeros((0, n)), np.zeros((0, m + n), bool), False
    rows = np.concatenate(row_parts)
    Y = np.concatenate(Ys)
    tight_rows = (1.0 - Y @ A.T) <= tol
    zero = Y <= tol
    LQ = np.concatenate([tight_rows, zero], axis=1)  # game order: rows, then columns
    degenerate = bool((LQ.sum(axis=1) > n).any())
    return rows, Y, LQ, degenerate


def _game_order_q(VQ: Vertices, m: int) -> np.ndarray:
    """Q's labels (``y_j = 0`` first, then row ``i`` tight) in game order (rows first)."""
    n = VQ.Z.shape[1]
    return np.concatenate([VQ.labels[:, n:], VQ.labels[:, :n]], axis=1)


def extreme_equilibria(
    A: np.ndarray,
    B: np.ndarray,
    *,
    symmetric: bool,
    tol: float,
    budget: Budget | None = None,
    engine: str = "auto",
) -> Extreme:
    """All extreme equilibria of the bimatrix game ``(A, B)``.

    Parameters
    ----------
    A, B : ndarray, shape (m, n)
        Payoff matrices (any sign; made positive internally).
    symmetric : bool
        ``B == A.T``: both players' polytopes are one, enumerated once; a symmetric
        equilibrium is a pair of one vertex with itself.
    tol : float
        Slack below which a label counts as tight (payoffs scaled to [1, 2]).
    budget : Budget, optional
        When set, the interruptible pivoting engine is used throughout.
    engine : {"auto", "qhull", "pivot"}
        "auto": the qhull fast path when it certifies, else the exact path (basis by
        basis for small polytopes, pivoting otherwise); "pivot": always pivoting (for
        tests and benchmarks).

    Returns
    -------
    Extreme
    """
    if engine not in ("auto", "qhull", "pivot"):
        raise ValueError(f"engine must be 'auto', 'qhull' or 'pivot', got {engine!r}")
    m, n = A.shape
    Ap, Bp = positive_payoffs(A), positive_payoffs(B)
    notes: list[str] = []
    limited = budget is not None and budget.limited
    if engine != "pivot" and not limited:
        fast = _fast_path(Ap, Bp, symmetric, tol)
        if fast is not None:
            return fast
        if engine == "qhull":
            notes.append("qhull could not certify a nondegenerate polytope: used pivoting")
    budget = budget or Budget()
    small = engine == "auto" and math.comb(m + n, m) <= EXHAUSTIVE_BASES

    def vertices(M, stage):
        return exhaustive_vertices(M, tol) if small else pivot_vertices(M, tol, budget, stage)

    VP = vertices(Bp, "P")
    bases = VP.bases
    if symmetric:
        VQ = VP
    elif VP.complete:
        VQ = vertices(Ap.T, "Q")
        bases += VQ.bases
    else:
        VQ = None
    if VQ is not None:
        LQ = _game_order_q(VQ, m) if not symmetric else _swap_halves(VP.labels, m)
        pairs = complementary_pairs(VP.labels, LQ, m)
        # the origins of P and Q form the artificial pair (0, 0)
        pairs = pairs[VP.Z[pairs[:, 0]].any(axis=1) & VQ.Z[pairs[:, 1]].any(axis=1)]
        X, Y = VP.Z[pairs[:, 0]], VQ.Z[pairs[:, 1]]
        ids = pairs
        degenerate = VP.degenerate or VQ.degenerate
        complete = VP.complete and VQ.complete
    else:
        # P was cut short: pair its simple vertices by partner solves (nothing else is
        # possible without Q); singular systems are skipped.
        X, Y, ids, degenerate = _partial_partners(VP, Ap, tol)
        complete = False
        notes.append("Q was not enumerated: equilibria come from partner solves of P's vertices")
    if not complete and budget.reason:
        notes.insert(0, f"stopped: {budget.reason}")
    return Extreme(X, Y, ids, degenerate, complete, VP.engine, bases, tuple(notes))


def _swap_halves(L: np.ndarray, m: int) -> np.ndarray:
    """A symmetric game's labels of one polytope read as the other player's (game order).

    As a row strategy a vertex ``z`` has label ``i`` for ``z_i = 0`` and ``m + j`` for
    column ``j`` a best reply, ``(A z)_j = 1``; as a column strategy it has label ``m + j``
    for ``z_j = 0`` and ``i`` for row ``i`` a best reply: the two halves swap.
    """
    return np.concatenate([L[:, m:], L[:, :m]], axis=1)


def _fast_path(Ap, Bp, symmetric, tol) -> Extreme | None:
    m, n = Ap.shape
    # Tied pure best replies make P degenerate at a pure strategy: skip qhull then.
    top = Bp.max(axis=1, keepdims=True)
    if ((Bp >= top - tol).sum(axis=1) > 1).any():
        return None
    VP = qhull_vertices(Bp, tol)
    if VP is None:
        return None
    part = _partners(VP, Ap, tol)
    if part is None:
        return None
    rows, Y, LQ, degenerate = part
    keep = (VP.labels[rows] | LQ).all(axis=1)
    rows, Y, LQ = rows[keep], Y[keep], LQ[keep]
    if symmetric:
        # the partner is a vertex of the same polytope: identify it by its label set
        key = _label_ids(np.vstack([VP.labels, _swap_halves(LQ, m)]))
        ids = np.column_stack([key[rows], key[len(VP.labels) :]])
    else:
        ids = np.column_stack([rows, _label_ids(LQ)])
    return Extreme(VP.Z[rows], Y, ids, degenerate, True, "qhull+partner", VP.bases)


def _label_ids(L: np.ndarray) -> np.ndarray:
    """An integer id per row, equal for equal label sets."""
    _, inv = np.unique(row_keys(pack(L)), return_inverse=True)
    return inv.ravel()


def _partial_partners(
    VP: Vertices, Ap: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    m, n = Ap.shape
    L = VP.labels
    simple = L.sum(axis=1) == m
    sub = Vertices(VP.Z[simple], L[simple], False, False, VP.engine, VP.bases)
    X: list[np.ndarray] = []
    Y: list[np.ndarray] = []
    id_parts: list[np.ndarray] = []
    rows_all = np.flatnonzero(simple)
    # solve block by block so that one singular system does not drop the rest
    for blk in np.array_split(np.arange(len(sub.Z)), max(1, len(sub.Z) // 256)):
        part = _partners(Vertices(sub.Z[blk], sub.labels[blk], False, False, "", 0), Ap, tol)
        if part is None:
            continue
        rows, Yb, LQ, _ = part
        keep = (sub.labels[blk][rows] | LQ).all(axis=1)
        X.append(sub.Z[blk][rows[keep]])
        Y.append(Yb[keep])
        id_parts.append(np.column_stack([rows_all[blk][rows[keep]], np.arange(keep.sum())]))
    if not X:
        return np.zeros((0, m)), np.zeros((0, n)), np.zeros((0, 2), np.intp), VP.degenerate
    ids = np.concatenate(id_parts)
    ids[:, 1] = np.arange(len(ids))  # partners are distinct points per P vertex
    return np.concatenate(X), np.concatenate(Y), ids, VP.degenerate


def maximal_nash_subsets(ids: np.ndarray) -> list[list[int]]:
    """Maximal Nash subsets: maximal bicliques of the graph of extreme equilibria.

    Parameters
    ----------
    ids : ndarray of int, shape (E, 2)
        Row-vertex and column-vertex id of each extreme equilibrium (an edge).

    Returns
    -------
    list of list of int
        Each subset as the sorted indices of its equilibria (edges), sorted by first
        index.  An isolated equilibrium is a subset of its own.
    """
    ids = np.asarray(ids)
    E = len(ids)
    if not E:
        return []
    edge = {(int(a), int(b)): e for e, (a, b) in enumerate(ids)}
    nbr: dict[int, int] = {}  # row vertex -> bitmask over column vertices
    cols = {int(b): i for i, b in enumerate(np.unique(ids[:, 1]))}
    col_of = {i: b for b, i in cols.items()}
    for a, b in edge:
        nbr[a] = nbr.get(a, 0) | (1 << cols[b])
    # Closed column sets: all intersections of neighbourhoods.
    closed = set(nbr.values())
    frontier = set(closed)
    base = set(nbr.values())
    while frontier:
        new = set()
        for s in frontier:
            for t in base:
                u = s & t
                if u and u not in closed:
                    new.add(u)
        closed |= new
        frontier = new
    out = []
    for Ymask in closed:
        Xs = [a for a, t in nbr.items() if Ymask & t == Ymask]
        Ys = [col_of[i] for i in range(Ymask.bit_length()) if Ymask >> i & 1]
        out.append(sorted(edge[(a, b)] for a in Xs for b in Ys))
    return sorted(out)
