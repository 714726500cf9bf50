"""Vertices of best-response polytopes ``{z >= 0 : M.T z <= 1}`` and their labels.

A two-player game's best-response polytope of the row player is
``P = {x >= 0 : B.T x <= 1}`` (``B`` made positive), and that of the column player is
``Q = {y >= 0 : A y <= 1}``; both have the form handled here, with ``d`` coordinates and
``d + k`` inequalities.  Inequality ``i < d`` is ``z_i >= 0``, inequality ``d + j`` is
``(M.T z)_j <= 1``; a vertex's *labels* are the inequalities tight at it.  Two engines,
chosen by measurement (``analysis/bench_equilibria.py``):

- :func:`qhull_vertices`: the vertices are the facets of the polar polytope, which
  ``scipy.spatial.ConvexHull`` (qhull) computes in C.  Measured on random n x n games
  (same polytopes, one process), the pivoting engine below without its lexicographic
  tie-breaking needed 3.8, 3.3, 2.4 and 1.6 times qhull's time at n = 10, 12, 14, 16,
  so qhull serves nondegenerate polytopes.  qhull triangulates or merges facets when
  the polytope is degenerate, so its output is only used with a certificate: every
  facet must be a feasible point with exactly ``d`` inequalities tight within the
  tolerance (a merged or triangulated facet gives a point with more, or two facets with
  one point), and every facet's neighbour across each ridge must share the ``d - 1``
  labels of that ridge.  Then the set is closed under the pivots of a simple
  polytope, and as the vertex graph is connected it holds every vertex.  Anything else
  returns ``None`` and the caller uses the exact engine.
- :func:`exhaustive_vertices`: every basis solved in vectorised batches, for small
  polytopes (at most ``EXHAUSTIVE_BASES`` bases: up to 7 x 7 games).  Degenerate or
  nearly degenerate (within the tolerance) small games get a result that does not
  depend on the order of the strategies, which a pivoting path cannot promise when
  rounding decides ties.  Measured on {0, 1, 2} payoffs it is also faster than
  pivoting there (0.8 against 1.7 ms at 6 x 6, even at 7 x 7, three times slower at
  8 x 8, hence the bound).
- :func:`pivot_vertices`: breadth-first search over the feasible bases with the
  *lexicographic* ratio test, i.e. over the vertices of the symbolically perturbed
  polytope ``{M.T z <= 1 + eps^j}`` (the rule of lrs; Avis 2000), which is simple, so
  every basis has exactly ``d`` neighbours and the search visits each perturbed vertex
  once.  Degenerate polytopes are handled exactly in this sense: bases of one true
  vertex are merged by their tight-label sets.  Tableaux are updated by vectorised
  rank-one pivots layer by layer, and the search stops cleanly at a time or vertex
  budget.

Label sets are bit matrices (one row per vertex); :func:`pack` turns them into rows of
``uint64`` words for set operations.

References
----------
Avis, D. (2000), "lrs: A revised implementation of the reverse search vertex
enumeration algorithm", in *Polytopes - Combinatorics and Computation*, 177-198.
Avis, Rosenberg, Savani & von Stengel (2010), "Enumeration of Nash equilibria for
two-player games", Economic Theory 42:9-37.
Barber, Dobkin & Huhdanpaa (1996), "The Quickhull algorithm for convex hulls",
ACM Trans. Math. Softw. 22:469-483.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

__all__ = [
    "Vertices",
    "Budget",
    "pack",
    "row_keys",
    "qhull_vertices",
    "pivot_vertices",
    "exhaustive_vertices",
    "EXHAUSTIVE_BASES",
]

#: Tableau entries below this count as zero in ratio tests (payoffs scaled to [1, 2]).
PIVOT_EPS = 1e-9
#: Polytopes with at most this many bases (``C(d + k, d)``) are solved basis by basis.
EXHAUSTIVE_BASES = 3_500
_CHUNK = 4096  # bases per vectorised block (bounds memory at about d * N * 8 * _CHUNK bytes)


@dataclass(frozen=True, eq=False)
class Vertices:
    """Vertices of one polytope ``{z >= 0 : M.T z <= 1}``.

    Attributes
    ----------
    Z : ndarray, shape (V, d)
        The vertices (the origin included).
    labels : ndarray of bool, shape (V, d + k)
        Tight inequalities of each vertex (bit ``i < d``: ``z_i = 0``; bit ``d + j``:
        ``(M.T z)_j = 1``).
    degenerate : bool
        Some vertex has more than ``d`` labels.
    complete : bool
        Every vertex is listed (False only when a budget stopped the search).
    engine : str
        "qhull", "exhaustive" or "lex-pivoting".
    bases : int
        Bases visited (equals ``V`` for qhull and for simple polytopes).
    """

    Z: np.ndarray
    labels: np.ndarray
    degenerate: bool
    complete: bool
    engine: str
    bases: int


#: ``progress(stage, bases_so_far)``: bases visited so far while enumerating ``stage``.
StageProgress = Callable[[str, int], None]


class Budget:
    """A time and vertex budget shared by the stages of one enumeration.

    Parameters
    ----------
    max_seconds : float, optional
        Wall-clock seconds from the budget's creation.
    max_vertices : int, optional
        Bases visited, summed over all polytopes enumerated.
    progress : callable, optional
        Called as ``progress(stage, bases_so_far)`` after each block of work.
    """

    def __init__(
        self,
        max_seconds: float | None = None,
        max_vertices: int | None = None,
        progress: StageProgress | None = None,
    ) -> None:
        self.max_seconds = max_seconds
        self.max_vertices = max_vertices
        self.progress = progress
        self.start = time.perf_counter()
        self.used = 0
        self.reason: str | None = None

    @property
    def limited(self) -> bool:
        return self.max_seconds is not None or self.max_vertices is not None

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def spend(self, bases: int, stage: str) -> bool:
        """Count ``bases`` more; return False (and record why) once the budget is used up."""
        self.used += bases
        if self.progress is not None:
            self.progress(stage, self.used)
        if self.max_vertices is not None and self.used >= self.max_vertices:
            self.reason = f"max_vertices={self.max_vertices} reached ({self.used} bases visited)"
        elif self.max_seconds is not None and self.elapsed() >= self.max_seconds:
            self.reason = f"max_seconds={self.max_seconds:g} reached after {self.elapsed():.2f} s"
        return self.reason is None


def pack(bits: ArrayLike) -> np.ndarray:
    """Rows of a boolean matrix as rows of little-endian ``uint64`` words, shape (V, w)."""
    bits = np.asarray(bits, dtype=bool)
    V, N = bits.shape
    w = max(1, -(-N // 64))
    padded = np.zeros((V, 64 * w), dtype=bool)
    padded[:, :N] = bits
    return np.packbits(padded, axis=1, bitorder="little").view(np.uint64).reshape(V, w)


def _constraints(M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(G, h)`` with ``P = {z : G z <= h}``: rows ``-e_i`` (h = 0), then ``M[:, j]`` (h = 1)."""
    d, k = M.shape
    return np.vstack([-np.eye(d), M.T]), np.concatenate([np.zeros(d), np.ones(k)])


def _labels_of(Z: np.ndarray, M: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """Slacks (``z`` and ``1 - M.T z``) and tight-label bits of the points ``Z``."""
    slack = np.concatenate([Z, 1.0 - Z @ M], axis=1)
    return slack, slack <= tol


# ---------------------------------------------------------------------------------------
# qhull


def qhull_vertices(M: np.ndarray, tol: float) -> Vertices | None:
    """Vertices of a *simple* polytope by qhull, or None when that cannot be certified.

    Parameters
    ----------
    M : ndarray, shape (d, k)
        Positive matrix.
    tol : float
        Slack below which an inequality counts as tight.

    Returns
    -------
    Vertices or None
        None when the polytope looks degenerate or qhull's output fails the
        certificate (see the module docstring), or qhull raises.
    """
    from scipy.spatial import ConvexHull, QhullError

    d, k = M.shape
    if d == 1:
        return None  # qhull needs dimension >= 2; the pivoting engine is instant here
    # Translate by an interior point c*1 so that the polytope is {w : g_l . w <= 1} and its
    # polar is the convex hull of the points g_l (Ziegler 1995, Lecture 2).
    colsum = M.sum(axis=0)
    c = 0.5 / colsum.max()
    rhs = 1.0 - c * colsum  # > 0.5
    G = np.vstack([-np.eye(d) / c, (M / rhs).T])
    try:
        hull = ConvexHull(G)
    except (QhullError, ValueError):
        return None
    eq = hull.equations  # facets n . g + off = 0, off < 0 for a hull around the origin
    if not (eq[:, -1] < 0).all():
        return None
    Z = -eq[:, :-1] / eq[:, -1:] + c
    slack, tight = _labels_of(Z, M, tol)
    simp = hull.simplices
    V = len(Z)
    # Certificate 1: feasible, exactly d tight labels, the others clearly slack, and the
    # tight ones are the facet's points.
    if (slack < -tol).any() or not (tight.sum(axis=1) == d).all():
        return None
    if not tight[np.arange(V)[:, None], simp].all():
        return None
    # Certificate 2: each ridge is shared with the neighbour across it (closed complex),
    # and no vertex repeats.
    words = pack(tight)
    nb = hull.neighbors
    shared = np.bitwise_count(words[nb] & words[:, None, :]).sum(axis=2)
    if not (shared == d - 1).all():
        return None
    if len(_unique_rows(words)[1]) != V:
        return None
    Z = np.clip(Z, 0.0, None)
    Z[tight[:, :d]] = 0.0
    return Vertices(Z, tight, False, True, "qhull", V)


# ---------------------------------------------------------------------------------------
# Lexicographic pivoting


def _lex_break(nW, T, f, k, cand, eps):
    """Lexicographic ratio test among tied candidate rows.

    ``nW`` (F, N, d) and ``T`` (F, d) are a block's tableaux and bases; instance ``i`` is
    basis ``f[i]`` leaving position ``k[i]``, with ``cand[i]`` the rows tied at the
    minimum ratio.  The perturbed slack of basic row ``l`` has coefficient 1 on
    ``eps_l`` and ``nW[l, p]`` on ``eps_{T[p]}``; the lexicographically smallest ratio
    vector wins (it is unique because the basis matrix is invertible).
    """
    K = len(f)
    N, d = nW.shape[1:]
    piv = nW[f, :, k]  # (K, N), > 0 on candidates
    pos = np.full((K, N), -1)
    pos[np.arange(K)[:, None], T[f]] = np.arange(d)
    cand = cand.copy()
    live = np.flatnonzero(cand.sum(axis=1) > 1)
    for j in range(N):
        if not len(live):
            break
        p = pos[live, j]
        inT = p >= 0
        c = cand[live]
        val = np.zeros((len(live), N))
        if inT.any():
            val[inT] = nW[f[live[inT]], :, p[inT]]
        val[~inT, j] = 1.0
        with np.errstate(divide="ignore", invalid="ignore"):
            val = np.where(c, val / piv[live], np.inf)
        vmin = val.min(axis=1, keepdims=True)
        keep = val <= vmin + eps * np.maximum(1.0, np.abs(vmin))
        c &= keep | ~keep.any(axis=1, keepdims=True)  # never drop every candidate
        cand[live] = c
        live = live[c.sum(axis=1) > 1]
    return np.argmax(cand, axis=1)


def _refresh(G, h, T, nW, s):
    """Tableaux ``(nW, s)`` of the bases ``T`` computed from scratch (limits drift).

    The pivoted tableaux ``(nW, s)`` are kept if some basis matrix is singular (a
    pivot on a rounding-level element of nearly degenerate data).
    """
    Mt = G[T]  # (F, d, d)
    try:
        inv = np.linalg.inv(Mt)
    except np.linalg.LinAlgError:
        return nW, s
    z = np.einsum("fij,fj->fi", inv, h[T])
    s = h[None, :] - z @ G.T
    nW = -np.einsum("nd,fde->fne", G, inv)  # W = G M^-1; store -W
    F = len(T)
    ar = np.arange(F)[:, None]
    s[ar, T] = 0.0
    nW[ar, T, :] = 0.0
    nW[ar, T, np.arange(T.shape[1])[None, :]] = -1.0
    return nW, s


def pivot_vertices(
    M: np.ndarray, tol: float, budget: Budget | None = None, stage: str = "P"
) -> Vertices:
    """All vertices of ``{z >= 0 : M.T z <= 1}`` by lexicographic pivoting.

    Parameters
    ----------
    M : ndarray, shape (d, k)
        Positive matrix.
    tol : float
        Slack below which an inequality counts as tight.
    budget : Budget, optional
        Checked after each block of bases; when it runs out the vertices found so far
        are returned with ``complete=False``.
    stage : str
        Name passed to the budget's progress callback.

    Returns
    -------
    Vertices
        Distinct true vertices (bases of one degenerate vertex merged).
    """
    G, h = _constraints(M)
    N, d = G.shape
    T = np.arange(d)[None, :]
    nW = np.zeros((1, N, d))
    nW[0, d:] = M.T  # W = G(-I)^-1 = -G: basic rows -M.T, so -W = M.T
    nW[0, :d] = -np.eye(d)
    s = h[None, :].copy()
    words_T = pack(np.eye(N, dtype=bool)[:d].any(axis=0, keepdims=True))
    # Every basis seen so far: in exact arithmetic a layer's neighbours lie in the layers
    # next to it, but rounding on nearly degenerate data can break that symmetry.
    seen = _sorted_rows(words_T)
    out_s, out_T = [s], [T]
    bases = 1
    complete = True
    degenerate = False
    eye_bits = pack(np.eye(N, dtype=bool))  # (N, w) one word row per label
    layer = 0
    while len(T):
        layer += 1
        new_T: list[np.ndarray] = []
        new_nW: list[np.ndarray] = []
        new_s: list[np.ndarray] = []
        new_keys: list[np.ndarray] = []
        for c0 in range(0, len(T), _CHUNK):
            Tc, nWc, sc = T[c0 : c0 + _CHUNK], nW[c0 : c0 + _CHUNK], s[c0 : c0 + _CHUNK]
            F = len(Tc)
            with np.errstate(divide="ignore", invalid="ignore"):
                r = np.where(nWc > PIVOT_EPS, sc[:, :, None] / nWc, np.inf)  # (F, N, d)
            l = np.argmin(r, axis=1)  # (F, d)
            rmin = np.take_along_axis(r, l[:, None, :], axis=1)
            tie = r <= rmin + tol * np.maximum(1.0, rmin)  # ties as the labels see them
            ntie = tie.sum(axis=1)  # (F, d)
            tied = np.argwhere(ntie > 1)
            if len(tied):
                degenerate = True
                f, kk = tied[:, 0], tied[:, 1]
                l[f, kk] = _lex_break(nWc, Tc, f, kk, tie[f, :, kk], tol)
            # child keys: the parent's label words with T[k] removed and l added
            keyT = pack(_basis_bits(Tc, N))  # (F, w)
            child = (keyT[:, None, :] ^ eye_bits[Tc]) | eye_bits[l]  # (F, d, w)
            flat = child.reshape(F * d, -1)
            uk, idx = _unique_rows(flat)
            fresh = ~_isin_rows(uk, seen)
            if new_keys:
                fresh &= ~_isin_rows(uk, _sorted_rows(np.vstack(new_keys)))
            uk, idx = uk[fresh], idx[fresh]
            if not len(uk):
                continue
            f, kk = idx // d, idx % d
            ll = l[f, kk]
            C = len(f)
            a = np.arange(C)
            Wp, sp = nWc[f], sc[f]
            col = Wp[a, :, kk]  # (C, N)
            rowl = Wp[a, ll, :]  # (C, d)
            piv = rowl[a, kk]
            Wn = Wp - col[:, :, None] * (rowl / piv[:, None])[:, None, :]
            Wn[a, :, kk] = -col / piv[:, None]
            Wn[a, ll, :] = 0.0  # keep the entering row exact: later pivots rely on it
            Wn[a, ll, kk] = -1.0
            sn = sp - col * (sp[a, ll] / piv)[:, None]
            sn[a, ll] = 0.0
            Tn = Tc[f]
            Tn[a, kk] = ll
            new_T.append(Tn)
            new_nW.append(Wn)
            new_s.append(sn)
            new_keys.append(uk)
        if not new_keys:
            break
        T = np.concatenate(new_T)
        nW = np.concatenate(new_nW)
        s = np.concatenate(new_s)
        if layer % 8 == 0:
            nW, s = _refresh(G, h, T, nW, s)
        seen = np.sort(np.concatenate([seen, row_keys(np.vstack(new_keys))]))
        out_s.append(s)
        out_T.append(T)
        bases += len(T)
        if budget is not None and not budget.spend(len(T), stage):
            complete = False
            break
    S = np.concatenate(out_s)
    Z = np.clip(S[:, :d], 0.0, None)
    slack, tight = _labels_of(Z, M, tol)
    words = pack(tight)
    _, first = _unique_rows(words)
    first = np.sort(first)
    Z, tight = Z[first], tight[first]
    Z[tight[:, :d]] = 0.0
    degenerate = degenerate or bool((tight.sum(axis=1) > d).any())
    return Vertices(Z, tight, degenerate, complete, "lex-pivoting", bases)


def _basis_bits(T: np.ndarray, N: int) -> np.ndarray:
    bits = np.zeros((len(T), N), dtype=bool)
    bits[np.arange(len(T))[:, None], T] = True
    return bits


def _sorted_rows(words: np.ndarray) -> np.ndarray:
    """Rows of ``words`` as a sorted 1-D array of void scalars (for membership tests)."""
    return np.sort(row_keys(words))


def row_keys(words: np.ndarray) -> np.ndarray:
    """One comparable scalar per row: the word itself for one word, else a void view."""
    words = np.ascontiguousarray(words)
    if words.shape[1] == 1:
        return words[:, 0]
    return words.view(np.dtype((np.void, words.dtype.itemsize * words.shape[1]))).ravel()


def _unique_rows(words: np.ndarray):
    """Distinct rows of ``words`` and the index of each one's first occurrence."""
    v = row_keys(words)
    _, idx = np.unique(v, return_index=True)
    return words[idx], idx


def _isin_rows(words: np.ndarray, sorted_void: np.ndarray) -> np.ndarray:
    """Which rows of ``words`` occur in ``sorted_void`` (from :func:`_sorted_rows`)."""
    if not len(sorted_void):
        return np.zeros(len(words), dtype=bool)
    v = row_keys(words)
    i = np.searchsorted(sorted_void, v)
    i = np.minimum(i, len(sorted_void) - 1)
    return sorted_void[i] == v


def exhaustive_vertices(M: np.ndarray, tol: float) -> Vertices:
    """All vertices of ``{z >= 0 : M.T z <= 1}`` by solving every basis (small polytopes).

    For each support size ``s`` and each pair (support rows, tight columns) of that
    size, solve ``M[rows, cols].T z = 1`` in vectorised batches and keep the feasible
    solutions; points within ``tol`` of each other are one vertex.

    Parameters
    ----------
    M : ndarray, shape (d, k)
        Positive matrix.
    tol : float
        Feasibility and tight-label tolerance.

    Returns
    -------
    Vertices
    """
    d, k = M.shape
    found = [np.zeros((1, d))]  # the origin
    for size in range(1, min(d, k) + 1):
        rows = np.array(list(itertools.combinations(range(d), size)), dtype=np.intp)
        cols = np.array(list(itertools.combinations(range(k), size)), dtype=np.intp)
        R = np.repeat(rows, len(cols), axis=0)
        C = np.tile(cols, (len(rows), 1))
        for start in range(0, len(R), 200_000):
            r, c = R[start : start + 200_000], C[start : start + 200_000]
            sub = M[r[:, :, None], c[:, None, :]].transpose(0, 2, 1)  # (b, s, s)
            ok = np.abs(np.linalg.det(sub)) > 1e-12
            if not ok.any():
                continue
            sub, r = sub[ok], r[ok]
            zs = np.linalg.solve(sub, np.ones((len(sub), size, 1)))[:, :, 0]
            Z = np.zeros((len(zs), d))
            np.put_along_axis(Z, r, zs, axis=1)
            feasible = (Z >= -tol).all(axis=1) & ((Z @ M) <= 1 + tol).all(axis=1)
            found.append(np.clip(Z[feasible], 0.0, None))
    Z = np.concatenate(found)
    # a degenerate vertex is reached from several bases: one vertex per tight-label set
    _, tight = _labels_of(Z, M, tol)
    _, first = _unique_rows(pack(tight))
    first = np.sort(first)
    Z, tight = Z[first], tight[first]
    Z[tight[:, :d]] = 0.0
    degenerate = bool((tight.sum(axis=1) > d).any())
    return Vertices(Z, tight, degenerate, True, "exhaustive", math.comb(d + k, d))
