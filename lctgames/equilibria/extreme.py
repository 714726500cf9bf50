"""Extreme Nash equilibria of a bimatrix game and its maximal Nash subsets.

An extreme equilibrium is a pair of vertices ``x`` of ``P = {x >= 0 : B.T x <= 1}`` and
``y`` of ``Q = {y >= 0 : A y <= 1}`` whose labels together cover every pure strategy
(von Stengel 2002).  :func:`extreme_equilibria` finds all of them:

0. **Small games** (at most :data:`SMALL_BASES` bases): both polytopes basis by basis in
   one batch (:func:`lctgames.equilibria.bases.exhaustive_vertex_sets`), then pairs.
1. **Fast path** (nondegenerate ``P``, or else nondegenerate ``Q`` with the players'
   roles swapped): the vertices of ``P`` by qhull with a
   certificate (:func:`lctgames.equilibria.polytopes.qhull_vertices`), then each vertex's partner
   by one linear solve: a vertex with support ``S`` and best-reply columns ``C``
   (``|S| = |C|``) can only pair with the ``y`` on ``C`` that makes every row of ``S``
   a best reply.  Only one polytope is enumerated, and no pairs are compared; that is
   why this beats QuantEcon's ``vertex_enumeration``, which computes both hulls and
   hashes their labels (measured in ``analysis/bench_equilibria.py``).
2. **Exact path** (a degenerate polytope, a singular partner system, or a budget): both
   polytopes by lexicographic pivoting (:func:`lctgames.equilibria.polytopes.pivot_vertices`), or
   basis by basis when they are small (:func:`lctgames.equilibria.bases.exhaustive_vertices`);
   a symmetric game's two polytopes are one, then every pair whose labels cover all
   strategies: complementary label sets by a hash join, pairs involving a degenerate
   vertex (more labels than its dimension) by a vectorised superset test on bit words.

Degenerate equilibrium vertices are then re-solved from all their tight inequalities
(:func:`polish`), and each equilibrium carries its rounding band and label sets, from
which :mod:`lctgames.equilibria.exact` certifies it in rational arithmetic.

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

import time
from dataclasses import dataclass, field

import numpy as np

from lctgames.core.budget import equilibria as estimate_equilibria
from lctgames.equilibria.bases import (
    EXHAUSTIVE_BASES,
    basis_count,
    exhaustive_vertex_sets,
    exhaustive_vertices,
)
from lctgames.equilibria.polytopes import (
    KAPPA_SINGULAR,
    Budget,
    Vertices,
    label_keys,
    pack,
    pivot_vertices,
    qhull_vertices,
    rounding_band,
    row_keys,
)

__all__ = [
    "Extreme",
    "extreme_equilibria",
    "maximal_nash_subsets",
    "complementary_pairs",
    "positive_payoffs",
    "ENGINES",
    "SMALL_BASES",
]

#: The vertex-enumeration engines :func:`extreme_equilibria` accepts.
ENGINES = ("auto", "qhull", "pivot", "exhaustive")

_PAIR_BLOCK = 1 << 22  # pair tests per vectorised block in the superset join
_EPS = float(np.finfo(float).eps)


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
        Some extreme equilibrium is degenerate: its two label sets overlap (a player
        has more pure best replies than the other's support size).  Decided from the
        equilibria's labels, so every engine agrees.
    complete : bool
        Every extreme equilibrium is listed (False only when the budget ran out).
    engine : str
        How the vertices were found ("qhull+partner", "exhaustive" or "lex-pivoting").
    bases : int
        Bases visited over all polytopes.
    notes : tuple of str
    band : ndarray, shape (E,)
        Each equilibrium's rounding band (scaled payoffs): the larger of its two
        vertices' (:func:`lctgames.equilibria.polytopes.rounding_band`).
    LP, LQ : ndarray of bool, shape (E, m + n)
        The tight labels of each equilibrium's two vertices, in game order (rows,
        then columns): what exact certification re-solves.
    """

    X: np.ndarray
    Y: np.ndarray
    ids: np.ndarray
    degenerate: bool
    complete: bool
    engine: str
    bases: int
    notes: tuple[str, ...] = ()
    band: np.ndarray = field(default_factory=lambda: np.zeros(0))
    LP: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), bool))
    LQ: np.ndarray = field(default_factory=lambda: np.zeros((0, 0), bool))


#: Smallest entry of the positive payoffs: :func:`positive_payoffs` maps to [c, 1 + c].
#: A smaller offset keeps the bases better conditioned (the all-ones part of ``M`` that
#: the offset adds makes them nearly rank one); on von Stengel's 6 x 6 game with 75
#: equilibria the largest condition numbers fall about tenfold from c = 1 to c = 1/4.
PAYOFF_OFFSET = 0.25


def positive_payoffs(M: np.ndarray) -> np.ndarray:
    """Positive affine image of ``M`` with entries in ``[c, 1 + c]`` (``c`` =
    :data:`PAYOFF_OFFSET`); equilibria are unchanged."""
    lo = M.min()
    span = M.max() - lo
    return PAYOFF_OFFSET + (M - lo) / (span if span > 0 else 1.0)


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
    if len(LP) * len(LQ) * N <= _PAIR_BLOCK:  # small: test every pair at once
        return np.argwhere((LP[:, None, :] | LQ[None, :, :]).all(axis=2)).astype(np.intp)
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
    X: np.ndarray, L: np.ndarray, A: np.ndarray, tol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Partner ``y`` of each simple vertex of P (points ``X``, labels ``L``) by one solve,
    or None if some system is singular.

    Returns ``(rows, Y, LQ, band)``: the P vertices with a feasible partner, the partners
    (unnormalised, in Q), their label sets (game order) and their rounding bands.
    """
    m, n = A.shape
    S = ~L[:, :m]  # support of x
    size = S.sum(axis=1)
    idx = np.flatnonzero(size > 0)  # the origin has no partner
    if not len(idx):
        return np.zeros(0, np.intp), np.zeros((0, n)), np.zeros((0, m + n), bool), np.zeros(0)
    idx = idx[np.argsort(size[idx], kind="stable")]
    k = size[idx]
    # Few vertices: one batch, every system padded to the largest size (one solve for
    # all sizes); many: one batch per support size (padding would double the work),
    # of at most _PARTNER_BLOCK matrix entries.  Measured on 10 random games per size
    # (payoffs 0..999), padded vs per size: 0.47 vs 1.3 ms at 7 x 7 (109 vertices), 3.1
    # vs 3.5 at 10 x 10 (970), 18 vs 8.3 at 12 x 12 (3480).
    if len(idx) <= _PAD_VERTICES:
        blocks = [np.arange(len(idx))]
    else:
        blocks = []
        for run in np.split(np.arange(len(idx)), np.flatnonzero(np.diff(k)) + 1):
            step = max(1, _PARTNER_BLOCK // int(k[run[0]]) ** 2)
            blocks += [run[i : i + step] for i in range(0, len(run), step)]
    parts = []
    for b in blocks:
        if not len(b):
            continue
        part = _partner_block(idx[b], S[idx[b]], L[idx[b], m:], k[b], A, tol)
        if part is None:
            return None
        parts.append(part)
    if len(parts) == 1:
        return parts[0]
    rows, Y, LQ, band = (np.concatenate(x) for x in zip(*parts, strict=True))
    return rows, Y, LQ, band


_PARTNER_BLOCK = 1 << 22  # matrix entries per batched partner solve
_PAD_VERTICES = 512  # vertices up to which all support sizes share one padded solve


def _partner_block(idx, S, C, k, A, tol):
    """:func:`_partners` of the vertices ``idx`` (supports ``S``, best-reply columns
    ``C``, support sizes ``k``): every size in one batched inverse, each ``k x k`` system
    ``A[S, C]`` padded to ``D x D`` with the identity (right-hand side 0), which leaves
    its solution as it is."""
    m, n = A.shape
    D = int(k.max())
    real = np.arange(D) < k[:, None]  # (V, D): the system's own coordinates
    # the rows of S, then of C, in order; padded positions point at index 0 (masked)
    si = _first_indices(S, D)
    cj = _first_indices(C, D)
    sub = A[si[:, :, None], cj[:, None, :]]
    padded = int(k[0]) < D  # k is sorted: some systems are smaller than D
    if padded:
        sub = np.where(real[:, :, None] & real[:, None, :], sub, 0.0)
        sub[:, np.arange(D), np.arange(D)] += ~real
    # The exact condition number of every system, from its inverse: a bound from the
    # solution alone (||A_SC^-1 1||) misses singular systems that 1 happens to be in the
    # range of (a face of equilibria: LU meets a pivot of 1e-17, not 0, and returns some
    # point of the solution line, often infeasible), which would drop an equilibrium; a
    # singular system sends the game to the other engines.
    try:
        with np.errstate(all="ignore"):
            inv = np.linalg.inv(sub)
    except np.linalg.LinAlgError:  # an exactly singular system
        return None
    yc = inv.sum(axis=2)  # A_SC^-1 1 (padded rows: the identity's 1, masked below)
    if not np.isfinite(yc).all():
        return None
    rowsum = np.abs(inv).sum(axis=2)
    if padded:
        yc = np.where(real, yc, 0.0)
        rowsum = np.where(real, rowsum, 0.0)
    norm_A = float(A.sum(axis=1).max())
    kappa = norm_A * rowsum.max(axis=1)
    if not (kappa < KAPPA_SINGULAR).all():
        return None
    V = len(idx)
    if padded:
        Y = np.zeros((V, n + 1))  # padded coordinates go to the scratch column n
        Y[np.arange(V)[:, None], np.where(real, cj, n)] = yc
        Y = Y[:, :n]
    else:
        Y = np.zeros((V, n))
        Y[np.arange(V)[:, None], cj] = yc
    slack = 1.0 - Y @ A.T
    band = np.maximum(tol, rounding_band(kappa, k))
    feas = (Y >= -band[:, None]).all(axis=1) & (slack >= -band[:, None]).all(axis=1)
    rows, Y, band = idx[feas], np.clip(Y[feas], 0.0, None), band[feas]
    tight_rows = np.abs(1.0 - Y @ A.T) <= band[:, None]
    zero = Y <= band[:, None]
    Y[zero] = 0.0
    LQ = np.concatenate([tight_rows, zero], axis=1)  # game order: rows, then columns
    return rows, Y, LQ, band


def _first_indices(mask: np.ndarray, D: int) -> np.ndarray:
    """The indices of each row's true entries in order, padded with 0 to ``D`` columns."""
    count = mask.sum(axis=1)
    if (count == D).all():  # no padding (one support size): the cheaper gather
        return np.nonzero(mask)[1].reshape(len(mask), D)
    order = np.argsort(~mask, axis=1, kind="stable")[:, :D]
    return np.where(np.arange(D) < count[:, None], order, 0)


def _game_order_q(VQ: Vertices, m: int) -> np.ndarray:
    """Q's labels (``y_j = 0`` first, then row ``i`` tight) in game order (rows first)."""
    n = VQ.Z.shape[1]
    return np.concatenate([VQ.labels[:, n:], VQ.labels[:, :n]], axis=1)


#: Largest number of bases (``C(m + n, m)``) for which both polytopes are solved basis by
#: basis rather than by qhull.  Measured on 30 random square games (payoffs 0..999) per
#: size, both engines in one process, median of the per-game CPU-time ratios (best of 5
#: runs): the batched solves take 0.74-0.82 of the qhull path's time at n = 4 (70 bases),
#: 1.1-1.6 at n = 5 (252 bases; 504 5 x 5 inverses cost about 0.4 ms in LAPACK calls
#: alone) and 5.9 at n = 6; and a game this small imports no SciPy.
SMALL_BASES = 126


def _engine_for(engine: str, m: int, n: int, budget: Budget | None) -> str:
    """The engine ``"auto"`` stands for, given the size and the budget: qhull cannot be
    stopped between blocks, so under a time budget it is used only when its expected
    time (:func:`lctgames.core.budget.equilibria`) is a fifth of the time left, and
    never under a vertex budget."""
    if engine != "auto":
        return engine
    if basis_count(m, n) <= SMALL_BASES:
        return "exhaustive"
    if budget is not None and budget.limited:
        expected = estimate_equilibria(m, n).seconds
        if budget.max_vertices is not None or expected > 0.2 * budget.remaining():
            return "exact"
    return "qhull"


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
        Smallest slack band (payoffs scaled to [1/4, 5/4]); each basis's rounding band is
        used where larger.
    budget : Budget, optional
        Time, vertex and memory budget, checked inside the engines' loops.
    engine : {"auto", "qhull", "pivot", "exhaustive"}
        "auto": every basis solved in batches for small games (``C(m + n, m) <=
        SMALL_BASES``), else the qhull fast path when it certifies (and, under a
        budget, when it is expected to finish well within it), else the exact path;
        the others force one engine (for tests and benchmarks).  The equilibria found
        are the same.

    Returns
    -------
    Extreme
    """
    if engine not in ENGINES:
        raise ValueError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    m, n = A.shape
    Ap, Bp = positive_payoffs(A), positive_payoffs(B)
    notes: list[str] = []
    budget = budget or Budget()
    chosen = _engine_for(engine, m, n, budget)
    if chosen == "qhull":
        deadline = None if budget.max_seconds is None else budget.start + budget.max_seconds
        fast = _fast_path(Ap, Bp, symmetric, tol, deadline)
        if fast is None and not symmetric:
            # P has ties (integer payoffs often do); Q may not: enumerate Q instead
            fast = _swapped(_fast_path(Bp.T, Ap.T, False, tol, deadline), m, n)
        if fast is not None:
            return fast
        if engine == "qhull":
            notes.append("qhull could not certify a nondegenerate polytope: used pivoting")
    exhaustive = chosen == "exhaustive" or (
        chosen in ("qhull", "exact") and basis_count(m, n) <= EXHAUSTIVE_BASES
    )
    if exhaustive:

        def vertices(M, stage):
            return exhaustive_vertices(M, tol, budget, stage)
    else:

        def vertices(M, stage):
            return pivot_vertices(M, tol, budget, stage)

    VQ: Vertices | None
    # both polytopes of a square game in one batch (half the NumPy calls); under a
    # budget only when the caller asked for this engine, as P is otherwise enumerated
    # first and Q only if P was finished
    if exhaustive and not symmetric and m == n and (chosen == "exhaustive" or not budget.limited):
        VP, VQ = exhaustive_vertex_sets([Bp, Ap.T], tol, budget, "P+Q")
    else:
        VP = vertices(Bp, "P")
        VQ = VP if symmetric else vertices(Ap.T, "Q") if VP.complete else None
    bases = VP.bases
    if VQ is not None:
        bases += VQ.bases if VQ is not VP else 0
        LQ = _game_order_q(VQ, m) if not symmetric else _swap_halves(VP.labels, m)
        pairs = complementary_pairs(VP.labels, LQ, m)
        # the origins of P and Q form the artificial pair (0, 0)
        pairs = pairs[VP.Z[pairs[:, 0]].any(axis=1) & VQ.Z[pairs[:, 1]].any(axis=1)]
        X, Y = VP.Z[pairs[:, 0]], VQ.Z[pairs[:, 1]]
        ids = pairs
        band = np.maximum(VP.band[pairs[:, 0]], VQ.band[pairs[:, 1]])
        LPe, LQe = VP.labels[pairs[:, 0]], LQ[pairs[:, 1]]
        degenerate = _overlap(LPe, LQe)
        complete = VP.complete and VQ.complete
    else:
        # P was cut short: pair its simple vertices by partner solves (nothing else is
        # possible without Q); singular systems are skipped.
        late = None if budget.max_seconds is None else budget.start + 1.2 * budget.max_seconds
        X, Y, ids, band, LPe, LQe = _partial_partners(VP, Ap, tol, late)
        degenerate = _overlap(LPe, LQe)
        complete = False
        notes.append("Q was not enumerated: equilibria come from partner solves of P's vertices")
    if not complete and budget.reason:
        notes.insert(0, f"stopped: {budget.reason}")
    X, Y = polish(X, LPe, Bp), polish(Y, _q_from_game(LQe, m), Ap.T)
    return Extreme(X, Y, ids, degenerate, complete, VP.engine, bases, tuple(notes), band, LPe, LQe)


def _q_from_game(LQ: np.ndarray, m: int) -> np.ndarray:
    """Q's labels in Q's own order (``y_j = 0`` first, then row ``i`` tight)."""
    return np.concatenate([LQ[:, m:], LQ[:, :m]], axis=1)


def polish(Z: np.ndarray, L: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Degenerate vertices re-solved from all their tight inequalities at once.

    A degenerate vertex (more labels than its dimension) was computed from one of its
    bases, which can be far worse conditioned than the whole (consistent) system of its
    tight inequalities; the least-squares solution of that system on the vertex's
    support recovers the digits the basis lost (a 1e-8 near tie: 2e-9 off, then 1e-16).
    ``L`` holds the labels in the polytope's own order (``z_i = 0``, then columns).
    """
    d, k = M.shape
    if not len(L):
        return Z
    rows = np.flatnonzero(L.sum(axis=1) > d)
    if not len(rows):
        return Z
    S, C = ~L[rows, :d], L[rows, d:]
    ns, nc = S.sum(axis=1), C.sum(axis=1)
    fit = (ns > 0) & (nc >= ns)
    rows, S, C, ns, nc = rows[fit], S[fit], C[fit], ns[fit], nc[fit]
    if not len(rows):
        return Z
    # All systems in one batched SVD: each is M.T with the rows off C and the columns off
    # S zeroed (a zero row with right-hand side 0 and a zero column change neither the
    # singular values nor the minimum-norm solution), solved as lstsq does: singular
    # values below eps * max(|C|, |S|) of the largest are dropped.
    system = M.T[None] * (C[:, :, None] & S[:, None, :])  # (g, k, d)
    U, sv, Vt = np.linalg.svd(system, full_matrices=False)
    cut = sv[:, :1] * (_EPS * np.maximum(nc, ns))[:, None]
    with np.errstate(divide="ignore"):
        inv_sv = np.where(sv > cut, 1.0 / sv, 0.0)
    coef = inv_sv * np.einsum("gki,gk->gi", U, C.astype(float))
    sol = np.einsum("gid,gi->gd", Vt, coef)
    old = Z[rows]
    # np.isclose(sol, old, rtol=1e-6, atol=1e-9) written out (isclose costs 30 NumPy calls)
    close = np.abs(sol - old) <= 1e-9 + 1e-6 * np.abs(old)
    good = np.where(S, (sol >= 0) & close, True).all(axis=1)
    if good.any():
        Z = Z.copy()
        Z[rows[good]] = np.where(S[good], sol[good], old[good])
    return Z


def _overlap(LP: np.ndarray, LQ: np.ndarray) -> bool:
    """Some pair's label sets overlap: a player has more pure best replies than the
    other's support size (a degenerate equilibrium)."""
    return bool(len(LP)) and bool((LP & LQ).any())


def _swap_halves(L: np.ndarray, m: int) -> np.ndarray:
    """A symmetric game's labels of one polytope read as the other player's (game order).

    As a row strategy a vertex ``z`` has label ``i`` for ``z_i = 0`` and ``m + j`` for
    column ``j`` a best reply, ``(A z)_j = 1``; as a column strategy it has label ``m + j``
    for ``z_j = 0`` and ``i`` for row ``i`` a best reply: the two halves swap.
    """
    return np.concatenate([L[:, m:], L[:, :m]], axis=1)


#: Slack band of qhull's certificate (scaled payoffs): a facet's d labels must be within
#: it and every other inequality clearly outside; nearly tied data fail and go exact.
QHULL_BAND = 1e-10


def _fast_path(Ap, Bp, symmetric, tol, deadline=None) -> Extreme | None:
    m, n = Ap.shape
    # Tied pure best replies make P degenerate at a pure strategy: skip qhull then.
    top = Bp.max(axis=1, keepdims=True)
    if ((Bp >= top - QHULL_BAND).sum(axis=1) > 1).any():
        return None
    VP = qhull_vertices(Bp, max(tol, QHULL_BAND), deadline)
    if VP is None:
        return None
    part = _partners(VP.Z, VP.labels, Ap, tol)
    if part is None:
        return None
    rows, Y, LQ, band = part
    keep = (VP.labels[rows] | LQ).all(axis=1)
    rows, Y, LQ, band = rows[keep], Y[keep], LQ[keep], band[keep]
    if symmetric:
        # the partner is a vertex of the same polytope: identify it by its label set
        key = _label_ids(np.vstack([VP.labels, _swap_halves(LQ, m)]))
        ids = np.column_stack([key[rows], key[len(VP.labels) :]])
    else:
        ids = np.column_stack([rows, _label_ids(LQ)])
    LP = VP.labels[rows]
    band = np.maximum(band, VP.band[rows])
    Y = polish(Y, _q_from_game(LQ, m), Ap.T)
    return Extreme(
        VP.Z[rows], Y, ids, _overlap(LP, LQ), True, "qhull+partner", VP.bases, (), band, LP, LQ
    )


def _swapped(ext: Extreme | None, m: int, n: int) -> Extreme | None:
    """The extreme equilibria of the transposed game ``(B.T, A.T)`` (players swapped) read
    as those of ``(A, B)``, which is ``m x n``."""
    if ext is None:
        return None

    def back(L):  # game order of the transposed game (n rows, then m) -> of (A, B)
        return np.concatenate([L[:, n:], L[:, :n]], axis=1)

    return Extreme(
        ext.Y, ext.X, ext.ids[:, ::-1].copy(), ext.degenerate, ext.complete, ext.engine,
        ext.bases, ext.notes, ext.band, back(ext.LQ), back(ext.LP),
    )  # fmt: skip


def _label_ids(L: np.ndarray) -> np.ndarray:
    """An integer id per row, equal for equal label sets."""
    _, inv = np.unique(label_keys(L), return_inverse=True)
    return inv.ravel()


def _partial_partners(VP: Vertices, Ap: np.ndarray, tol: float, deadline: float | None):
    """``(X, Y, ids, band, LP, LQ)`` of the equilibria that partner solves of P's simple
    vertices give (a budget stopped P's enumeration), until ``deadline``
    (``time.perf_counter()``) if there is one."""
    m, n = Ap.shape
    L = VP.labels
    simple = np.flatnonzero(L.sum(axis=1) == m)
    X: list[np.ndarray] = []
    Y: list[np.ndarray] = []
    bands: list[np.ndarray] = []
    LPs: list[np.ndarray] = []
    LQs: list[np.ndarray] = []
    # solve block by block so that one singular system does not drop the rest
    for blk in np.array_split(simple, max(1, len(simple) // 256)):
        if deadline is not None and time.perf_counter() > deadline:
            break
        part = _partners(VP.Z[blk], L[blk], Ap, tol)
        if part is None:
            continue
        rows, Yb, LQ, band = part
        keep = (L[blk][rows] | LQ).all(axis=1)
        X.append(VP.Z[blk][rows[keep]])
        Y.append(Yb[keep])
        bands.append(band[keep])
        LPs.append(L[blk][rows[keep]])
        LQs.append(LQ[keep])
    if not X:
        none = np.zeros((0, m + n), bool)
        return (
            np.zeros((0, m)),
            np.zeros((0, n)),
            np.zeros((0, 2), np.intp),
            np.zeros(0),
            none,
            none,
        )
    E = sum(len(x) for x in X)
    ids = np.column_stack([np.arange(E), np.arange(E)])  # distinct points per P vertex
    cat = np.concatenate
    return cat(X), cat(Y), ids, cat(bands), cat(LPs), cat(LQs)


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
    pairs = [(a, b) for a, b in np.asarray(ids).tolist()]
    E = len(pairs)
    if not E:
        return []
    if len({a for a, _ in pairs}) == E and len({b for _, b in pairs}) == E:
        return [[e] for e in range(E)]  # no vertex in two equilibria: all isolated
    edge = {ab: e for e, ab in enumerate(pairs)}
    nbr: dict[int, int] = {}  # row vertex -> bitmask over column vertices
    cols = {b: i for i, b in enumerate(sorted({b for _, b in pairs}))}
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
