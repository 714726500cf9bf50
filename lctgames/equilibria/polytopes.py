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
- :func:`lctgames.equilibria.bases.exhaustive_vertices` (in its own module): every basis
  solved in one batch, for small polytopes.
- :func:`pivot_vertices`: breadth-first search over the feasible bases with the
  *lexicographic* ratio test, i.e. over the vertices of the symbolically perturbed
  polytope ``{M.T z <= 1 + eps^j}`` (the rule of lrs; Avis 2000), which is simple, so
  every basis has exactly ``d`` neighbours and the search visits each perturbed vertex
  once.  Degenerate polytopes are handled exactly in this sense: bases of one true
  vertex are merged by their tight-label sets.  Tableaux are updated by vectorised
  rank-one pivots layer by layer, in blocks sized by memory, and the search stops
  cleanly between blocks at a time, vertex or memory budget.

Every slack is compared with the rounding band of the basis it was computed from
(:func:`rounding_band`), never with a fixed tolerance.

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

import functools
import math
import threading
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
    "label_keys",
    "qhull_vertices",
    "pivot_vertices",
    "labels_of",
    "unique_rows",
    "distinct_vertices",
    "basis_inverses",
    "solve_bases",
    "rounding_band",
    "BAND_FACTOR",
    "KAPPA_SINGULAR",
    "RESOLUTION",
]

#: Tableau entries below this count as zero in ratio tests (payoffs scaled to [1/4, 5/4]).
PIVOT_EPS = 1e-9
#: A slack counts as zero when it is within ``BAND_FACTOR * d * kappa * eps`` of it
#: (``kappa``: the condition number of the basis it was computed from, ``eps``: the
#: float64 machine epsilon): the first-order forward error bound of a backward-stable
#: solve, with a small factor.  Exact ties (which degenerate integer games have
#: everywhere) fall inside the band; payoff differences larger than it, down to about
#: 1e-13 of the payoff range in well-conditioned games, are resolved.  The factor was
#: chosen on von Stengel's 6 x 6 game with 75 equilibria (condition numbers up to
#: 1e9): 4 to 16 give its 75 equilibria and, with a column duplicated, the 113 extreme
#: equilibria in 75 maximal Nash subsets, where 64 adds false ties; and on 300 integer
#: games with duplicated rows and columns, every factor from 1 to 16 agreed with
#: Gambit's rational enummixed.
BAND_FACTOR = 8.0
_EPS = float(np.finfo(float).eps)
#: A payoff difference below this share of the range is below float64's resolution in
#: the enumeration (:data:`lctgames.equilibria.polytopes.BAND_FACTOR` times rounding).
RESOLUTION = 1e-13
#: Bases with a larger condition number are singular as far as float64 can tell.
KAPPA_SINGULAR = 1e13
_CHUNK = 4096  # at most this many bases per vectorised block
_CHUNK_BYTES = 64 * 2**20  # and about this much working memory per block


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
    band : ndarray, shape (V,)
        The slack below which each vertex's inequalities were counted as tight (its
        rounding band, :func:`rounding_band`).
    """

    Z: np.ndarray
    labels: np.ndarray
    degenerate: bool
    complete: bool
    engine: str
    bases: int
    band: np.ndarray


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
        max_bytes: float | None = None,
    ) -> None:
        self.max_seconds = max_seconds
        self.max_vertices = max_vertices
        self.max_bytes = max_bytes
        self.progress = progress
        self.start = time.perf_counter()
        self.used = 0
        self.reason: str | None = None

    @property
    def limited(self) -> bool:
        """A time or vertex budget was set (a memory limit alone does not count)."""
        return self.max_seconds is not None or self.max_vertices is not None

    def elapsed(self) -> float:
        return time.perf_counter() - self.start

    def remaining(self) -> float:
        """Seconds left (inf without a time budget)."""
        if self.max_seconds is None:
            return math.inf
        return self.max_seconds - self.elapsed()

    def spend(self, bases: int, stage: str) -> bool:
        """Count ``bases`` more; return False (and record why) once the budget is used up."""
        self.used += bases
        if self.progress is not None:
            self.progress(stage, self.used)
        if self.reason is None:
            if self.max_vertices is not None and self.used >= self.max_vertices:
                self.reason = (
                    f"max_vertices={self.max_vertices} reached ({self.used} bases visited)"
                )
            elif self.max_seconds is not None and self.elapsed() >= self.max_seconds:
                self.reason = (
                    f"max_seconds={self.max_seconds:g} reached after {self.elapsed():.2f} s"
                )
        return self.reason is None

    def fits(self, nbytes: float, what: str) -> bool:
        """Whether ``nbytes`` more of working memory fit the memory limit; records why
        not (the search then stops with what it has, instead of being killed)."""
        if self.max_bytes is None or nbytes <= self.max_bytes:
            return True
        if self.reason is None:
            self.reason = (
                f"memory limit reached: {what} needs about {nbytes / 2**30:.3g} GiB, "
                f"over the {self.max_bytes / 2**30:.3g} GiB allowed"
            )
        return False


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


def rounding_band(kappa: ArrayLike, size: int | ArrayLike) -> np.ndarray:
    """The slack below which a computed slack is zero, for bases of condition number
    ``kappa`` and dimension ``size`` (see :data:`BAND_FACTOR`)."""
    return (BAND_FACTOR * _EPS) * np.asarray(size) * np.asarray(kappa)


def basis_inverses(GT: np.ndarray, ties: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Inverses of the matrices of ``GT``, and which are nonsingular (None: all).

    Without ``ties`` (no payoff repeats: the rule for random games) one batched inverse,
    unless some matrix is exactly singular; with them (or when that inverse fails) the
    exactly singular ones (LU meets a zero pivot: det is 0) are found first and replaced
    by the identity before inverting.  A failing batched inverse is not a cheap test:
    NumPy calls back into Python for every singular matrix, 0.8 ms on the 504 bases of
    a 5 x 5 game with payoffs 0..3.  Call under ``np.errstate(all="ignore")``.
    """
    if not ties:
        try:
            return np.linalg.inv(GT), None
        except np.linalg.LinAlgError:
            pass
    det = np.linalg.det(GT)
    ok = np.isfinite(det) & (det != 0.0)
    if ok.all():
        return np.linalg.inv(GT), None
    return np.linalg.inv(np.where(ok[:, None, None], GT, np.eye(GT.shape[1]))), ok


def solve_bases(G, h, T, hT, norm, ties: bool, tol: float):
    """The basic solutions of the bases ``T`` of polytopes ``{z : G z <= h}``, each
    solved from scratch (one batched inverse and a step of iterative refinement).

    Parameters
    ----------
    G : ndarray, shape (P, N, d)
        The constraint matrices of ``P`` polytopes of one shape.
    h, T, hT : ndarray
        Right-hand side (N,), the bases (b, d) as rows of constraint indices, and
        ``h[T]`` once per polytope (P * b, d).
    norm : ndarray, shape (P, 1)
        Each polytope's ``||G||_inf``, for the bases' condition numbers.
    ties : bool
        Exactly singular bases are likely (see :func:`basis_inverses`).
    tol : float
        Smallest band.

    Returns
    -------
    Z, slack, band, feasible : ndarray
        Shapes (P * b, d), (P * b, N), (P * b,), (P * b,): the points, their slacks
        ``h - G z``, rounding bands, and whether each basis is a vertex: nonsingular
        (condition number below :data:`KAPPA_SINGULAR`) with no inequality violated
        beyond its band.
    """
    P, N, d = G.shape
    b = len(T)
    GT = G[:, T].reshape(P * b, d, d)
    inv, ok = basis_inverses(GT, ties)
    kappa = (norm * np.abs(inv).sum(axis=2).max(axis=1).reshape(P, b)).ravel()
    if ok is not None:
        kappa[~ok] = np.inf
    Z = (inv * hT[:, None, :]).sum(axis=2)  # G[T]^-1 h[T]
    # one step of iterative refinement: the residual's correction brings the vertex to
    # about the rounding of its coordinates (an inverse alone is a few ulp off)
    Z += np.einsum("bij,bj->bi", inv, hT - np.einsum("bij,bj->bi", GT, Z))
    slack = (h - Z.reshape(P, b, d) @ G.transpose(0, 2, 1)).reshape(P * b, N)
    band = rounding_band(kappa, d)
    if tol > 0:
        band = np.maximum(band, tol)
    # singular (kappa >= KAPPA_SINGULAR, nan, inf) or some inequality violated
    feasible = (kappa < KAPPA_SINGULAR) & (slack >= -band[:, None]).all(axis=1)
    return Z, slack, band, feasible


def labels_of(Z: np.ndarray, M: np.ndarray, band: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Slacks (``z`` and ``1 - M.T z``) and tight-label bits of the points ``Z``; ``band``
    is a scalar or one value per point."""
    slack = np.concatenate([Z, 1.0 - Z @ M], axis=1)
    b = np.asarray(band, dtype=float)
    return slack, np.abs(slack) <= (b[:, None] if b.ndim else b)


# ---------------------------------------------------------------------------------------
# qhull


#: qhull runs in a worker thread (it releases the GIL) for polytopes of this dimension and
#: more, so that Ctrl-C and a deadline act within a tenth of a second while it works;
#: below it a call takes milliseconds and a thread would cost more than it saves.
QHULL_THREAD_DIM = 12


def _hull(G: np.ndarray, deadline: float | None):
    """``scipy.spatial.ConvexHull(G)``, None if qhull fails or the deadline passes."""
    from scipy.spatial import ConvexHull, QhullError  # imported where a hull is built

    def build():
        try:
            return ConvexHull(G)
        except (QhullError, ValueError):
            return None

    if G.shape[1] < QHULL_THREAD_DIM:
        return build()
    box: list = []
    worker = threading.Thread(target=lambda: box.append(build()), daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.1)  # a KeyboardInterrupt is raised here, in the main thread
        if deadline is not None and time.perf_counter() > deadline:
            return None  # the daemon thread is abandoned; it ends with qhull or the process
    return box[0] if box else None


def qhull_vertices(M: np.ndarray, tol: float, deadline: float | None = None) -> Vertices | None:
    """Vertices of a *simple* polytope by qhull, or None when that cannot be certified.

    Parameters
    ----------
    M : ndarray, shape (d, k)
        Positive matrix.
    tol : float
        Slack below which an inequality counts as tight.
    deadline : float, optional
        ``time.perf_counter()`` value after which qhull's result is not waited for.

    Returns
    -------
    Vertices or None
        None when the polytope looks degenerate or qhull's output fails the
        certificate (see the module docstring), or qhull raises, or the deadline passed.
    """
    d, k = M.shape
    if d == 1:
        return None  # qhull needs dimension >= 2; the pivoting engine is instant here
    # Translate by an interior point c*1 so that the polytope is {w : g_l . w <= 1} and its
    # polar is the convex hull of the points g_l (Ziegler 1995, Lecture 2).
    colsum = M.sum(axis=0)
    c = 0.5 / colsum.max()
    rhs = 1.0 - c * colsum  # > 0.5
    G = np.vstack([-np.eye(d) / c, (M / rhs).T])
    hull = _hull(G, deadline)
    if hull is None:
        return None
    eq = hull.equations  # facets n . g + off = 0, off < 0 for a hull around the origin
    if not (eq[:, -1] < 0).all():
        return None
    Z = -eq[:, :-1] / eq[:, -1:] + c
    slack, tight = labels_of(Z, M, tol)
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
    nb = hull.neighbors
    if d + k <= 62:  # one integer per label set (label_keys)
        keys = label_keys(tight)
        shared = np.bitwise_count(keys[nb] & keys[:, None])
    else:
        words = pack(tight)
        shared = np.bitwise_count(words[nb] & words[:, None, :]).sum(axis=2)
        keys = row_keys(words)
    if not (shared == d - 1).all():
        return None
    if len(np.unique(keys)) != V:
        return None
    Z = np.clip(Z, 0.0, None)
    Z[tight[:, :d]] = 0.0
    return Vertices(Z, tight, False, True, "qhull", V, np.full(V, tol))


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
        e = eps[live][:, None]
        keep = val <= vmin + e * np.maximum(1.0, np.abs(vmin))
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


def _chunk_size(N: int, d: int, budget: Budget | None) -> int:
    """Bases per vectorised block: about 8 arrays of ``N * d`` floats per basis, within
    ``_CHUNK_BYTES`` (or a tenth of the budget's memory limit), so that one block takes a
    fraction of a second and Ctrl-C or a time budget acts between blocks."""
    per = 8.0 * N * d * (8 + 2 * d)  # the block's arrays and up to d children per basis
    cap = float(_CHUNK_BYTES)
    if budget is not None and budget.max_bytes is not None:
        cap = min(cap, budget.max_bytes / 10)
    return int(max(1, min(_CHUNK, cap // per)))


def _inverse_norms(nW: np.ndarray, d: int) -> np.ndarray:
    """``||M_b^-1||_inf`` of each basis from its tableau: the rows of ``z_i >= 0`` hold
    the rows of the inverse basis matrix."""
    return np.abs(nW[:, :d, :]).sum(axis=2).max(axis=1)


def pivot_vertices(
    M: np.ndarray, tol: float, budget: Budget | None = None, stage: str = "P"
) -> Vertices:
    """All vertices of ``{z >= 0 : M.T z <= 1}`` by lexicographic pivoting.

    Parameters
    ----------
    M : ndarray, shape (d, k)
        Positive matrix.
    tol : float
        Smallest slack band (scaled payoffs); each basis's own rounding band
        (:func:`rounding_band` of its condition number) is used where larger.
    budget : Budget, optional
        Checked after each block of bases (time, vertices, memory); when it runs out
        the vertices found so far are returned with ``complete=False``.
    stage : str
        Name passed to the budget's progress callback.

    Returns
    -------
    Vertices
        Distinct true vertices (bases of one degenerate vertex merged).
    """
    G, h = _constraints(M)
    N, d = G.shape
    norm_M = max(1.0, float(M.sum(axis=0).max()))  # ||M_b||_inf bound: rows of G
    chunk = _chunk_size(N, d, budget)
    T = np.arange(d)[None, :]
    nW = np.zeros((1, N, d))
    nW[0, d:] = M.T  # W = G(-I)^-1 = -G: basic rows -M.T, so -W = M.T
    nW[0, :d] = -np.eye(d)
    s = h[None, :].copy()
    words_T = pack(np.eye(N, dtype=bool)[:d].any(axis=0, keepdims=True))
    # Every basis seen so far: in exact arithmetic a layer's neighbours lie in the layers
    # next to it, but rounding on nearly degenerate data can break that symmetry.
    seen = _sorted_rows(words_T)
    band = np.maximum(tol, rounding_band(norm_M * _inverse_norms(nW, d), d))
    out_T = [T]  # every basis found, in the order found
    bases = 1
    complete = True
    degenerate = False
    eye_bits = pack(np.eye(N, dtype=bool))  # (N, w) one word row per label
    layer = 0
    while len(T) and complete:
        layer += 1
        new_T: list[np.ndarray] = []
        new_nW: list[np.ndarray] = []
        new_s: list[np.ndarray] = []
        new_band: list[np.ndarray] = []
        new_keys: list[np.ndarray] = []
        for c0 in range(0, len(T), chunk):
            Tc, nWc, sc = T[c0 : c0 + chunk], nW[c0 : c0 + chunk], s[c0 : c0 + chunk]
            bc = band[c0 : c0 + chunk]
            F = len(Tc)
            pos = nWc > PIVOT_EPS
            with np.errstate(divide="ignore", invalid="ignore"):
                r = np.where(pos, sc[:, :, None] / nWc, np.inf)  # (F, N, d)
            l = np.argmin(r, axis=1)  # (F, d)
            rmin = np.take_along_axis(r, l[:, None, :], axis=1)
            # a tie: the row's slack after the pivot is zero within the basis's band
            with np.errstate(invalid="ignore"):
                tie = pos & (sc[:, :, None] - rmin * nWc <= bc[:, None, None])
            tied = np.argwhere(tie.sum(axis=1) > 1)
            if len(tied):
                f, kk = tied[:, 0], tied[:, 1]
                l[f, kk] = _lex_break(nWc, Tc, f, kk, tie[f, :, kk], bc[f])
            # child keys: the parent's label words with T[k] removed and l added
            keyT = pack(_basis_bits(Tc, N))  # (F, w)
            child = (keyT[:, None, :] ^ eye_bits[Tc]) | eye_bits[l]  # (F, d, w)
            flat = child.reshape(F * d, -1)
            uk, idx = unique_rows(flat)
            fresh = ~_isin_rows(uk, seen)  # (duplicates across blocks go at the layer's end)
            uk, idx = uk[fresh], idx[fresh]
            # a direction with no positive entry (unbounded: only rounding makes one)
            ok = np.take_along_axis(pos, l[:, None, :], axis=1)[:, 0, :].ravel()[idx]
            uk, idx = uk[ok], idx[ok]
            if len(uk):
                Tn, Wn, sn = _pivot_block(Tc, nWc, sc, idx // d, idx % d, l)
                if layer % 8 == 0:
                    Wn, sn = _refresh(G, h, Tn, Wn, sn)
                new_T.append(Tn)
                new_nW.append(Wn)
                new_s.append(sn)
                new_band.append(np.maximum(tol, rounding_band(norm_M * _inverse_norms(Wn, d), d)))
                new_keys.append(uk)
            if budget is not None:
                grown = sum(len(t) for t in new_T)
                if not budget.fits(8.0 * N * d * (grown + len(T)) * 2, "the pivoting tableaux"):
                    complete = False
                elif not budget.spend(len(uk), stage):
                    complete = False
                if not complete:
                    break
        if not new_keys:
            break
        s = np.concatenate(new_s)
        band = np.concatenate(new_band)
        out_T.append(np.concatenate(new_T))
        bases += len(s)
        if not complete:
            break  # stopped: the next layer's tableaux are not needed
        # a child reached from two blocks of this layer: keep its first tableau
        keys = row_keys(np.vstack(new_keys))
        _, first = np.unique(keys, return_index=True)
        first = np.sort(first)
        T = np.concatenate(new_T)[first]
        nW = np.concatenate(new_nW)[first]
        del new_nW  # the layer's tableaux are held once
        s, band = s[first], band[first]
        out_T[-1] = T
        bases += len(s) - len(keys)
        seen = _merge_sorted(seen, keys[first])
    # Every basis found is solved afresh, as the exhaustive engine solves it: a pivoted
    # tableau carries the rounding of the whole path to it, which can exceed the basis's
    # own band (near ties of 1e-8 in 6 x 6 games with payoffs 0..1 gave bases
    # infeasible by 1e-8 and label sets of no vertex, so false equilibria; re-solving
    # only the bases that looked inconsistent, or refreshing every layer, left 31 and
    # 11 of 44 such games wrong).  Singular and infeasible bases are dropped.
    T = np.concatenate(out_T)
    late = None
    if budget is not None and budget.max_seconds is not None:
        late = budget.start + 1.25 * budget.max_seconds
    Z, slack, B, ok = _solved(G, h, T, norm_M, tol, chunk, late)
    if len(Z) < len(T):  # out of time: the rest is not certified
        complete = False
        if budget is not None and budget.reason is None:
            budget.reason = f"max_seconds={budget.max_seconds:g} reached solving the bases found"
    Z, slack, B = np.clip(Z[ok], 0.0, None), slack[ok], B[ok]
    tight = np.abs(slack) <= B[:, None]
    first = distinct_vertices(tight, slack, B)
    Z, tight, B = Z[first], tight[first], B[first]
    Z[tight[:, :d]] = 0.0
    degenerate = degenerate or bool((tight.sum(axis=1) > d).any())
    return Vertices(Z, tight, degenerate, complete, "lex-pivoting", bases, B)


def distinct_vertices(tight: np.ndarray, slack: np.ndarray, band: np.ndarray) -> np.ndarray:
    """Indices (in order) of the feasible bases that are the polytope's vertices, one each.

    A degenerate vertex solves several bases: it is kept once per label set, from that
    set's best-conditioned basis.  And a point solved by an ill-conditioned basis can show
    a near tie as a label that a better-conditioned basis of the same point resolves: its
    label set is then a strict superset of that basis's, which in exact arithmetic only
    the same point can have (the smaller set holds a nonsingular basis, whose solution
    the point is), so the wider set is dropped.  Without this, a 3 x 3 game with a payoff
    difference of 1.2e-7 listed an equilibrium of regret 1.2e-7 (a basis with band 3e-7
    read it as a tie; the point's other bases have bands of 6e-14).

    Parameters
    ----------
    tight, slack : ndarray, shape (F, N)
        Each basis's tight-label bits and slacks.
    band : ndarray, shape (F,)
        Each basis's rounding band.
    """
    order = np.argsort(band, kind="stable")
    _, first = np.unique(label_keys(tight[order]), return_index=True)
    first = np.sort(order[first])
    tight, slack, band = tight[first], slack[first], band[first]
    # only a label within this basis's band but above the best band here and above
    # float64's resolution can be a near tie read as a tie (exact ties, which degenerate
    # integer games have, are below; a difference float64 cannot resolve may be another
    # vertex as near, which is kept: A = [[0, 0], [1e-13, -5]] has its symmetric
    # equilibrium 2e-14 from a pure one)
    soft = (tight & (np.abs(slack) > max(float(band.min()), RESOLUTION))).any(axis=1)
    suspects = np.flatnonzero(soft)
    if not len(suspects):
        return first
    words = pack(tight)
    drop = np.zeros(len(first), dtype=bool)
    step = max(1, _SUBSET_BLOCK // (len(words) * words.shape[1]))
    for s0 in range(0, len(suspects), step):
        u = suspects[s0 : s0 + step]
        # rows w whose label set lies within u's, as well conditioned, and not u itself
        within = ~(words[None, :, :] & ~words[u][:, None, :]).any(axis=2)
        within &= band[None, :] <= band[u][:, None]
        within[np.arange(len(u)), u] = False
        drop[u] = within.any(axis=1)
    return first[~drop]


_SUBSET_BLOCK = 1 << 22  # words compared per vectorised block in distinct_vertices


def _solved(G, h, T, norm: float, tol: float, chunk: int, late: float | None):
    """``(Z, slack, band, ok)`` of the bases ``T``, each solved from scratch
    (:func:`solve_bases`) in blocks of ``chunk``, until ``time.perf_counter()`` passes
    ``late`` (then fewer rows than ``T``); ``ok``: nonsingular and feasible."""
    Gs, norms = G[None], np.array([[norm]])
    out = []
    with np.errstate(all="ignore"):
        for c0 in range(0, len(T), chunk):
            if late is not None and c0 and time.perf_counter() > late:
                break
            Tc = T[c0 : c0 + chunk]
            out.append(solve_bases(Gs, h, Tc, h[Tc], norms, True, tol))
    Z, slack, band, ok = (np.concatenate(x) for x in zip(*out, strict=True))
    return Z, slack, band, ok


def _pivot_block(Tc, nWc, sc, f, kk, l):
    """Tableaux after basis ``f[i]`` swaps position ``kk[i]`` for row ``l[f, kk]``."""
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
    return Tn, Wn, sn


def _basis_bits(T: np.ndarray, N: int) -> np.ndarray:
    bits = np.zeros((len(T), N), dtype=bool)
    bits[np.arange(len(T))[:, None], T] = True
    return bits


def _sorted_rows(words: np.ndarray) -> np.ndarray:
    """Rows of ``words`` as a sorted 1-D array of void scalars (for membership tests)."""
    return np.sort(row_keys(words))


def _merge_sorted(sorted_keys: np.ndarray, new: np.ndarray) -> np.ndarray:
    """``sorted_keys`` with ``new`` inserted in order. Sorting the concatenation again each
    layer cost O(n log n) void comparisons in one uninterruptible call: 10 s of a 25 s
    budget on a random 50 x 50 game, where this insert costs a copy."""
    new = np.sort(new)
    return np.insert(sorted_keys, np.searchsorted(sorted_keys, new), new)


def row_keys(words: np.ndarray) -> np.ndarray:
    """One comparable scalar per row: the word itself for one word, else a void view."""
    words = np.ascontiguousarray(words)
    if words.shape[1] == 1:
        return words[:, 0]
    return words.view(np.dtype((np.void, words.dtype.itemsize * words.shape[1]))).ravel()


def label_keys(bits: np.ndarray) -> np.ndarray:
    """One comparable scalar per row of a boolean matrix, equal for equal rows: the row
    as an integer when it has at most 62 bits (one NumPy call, which is what small games
    need), else the packed words' :func:`row_keys`."""
    N = bits.shape[1]
    if N <= 62:
        return bits @ _bit_weights(N)
    return row_keys(pack(bits))


@functools.lru_cache(maxsize=64)
def _bit_weights(N: int) -> np.ndarray:
    w = np.left_shift(np.int64(1), np.arange(N, dtype=np.int64))
    w.setflags(write=False)
    return w


def unique_rows(words: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
