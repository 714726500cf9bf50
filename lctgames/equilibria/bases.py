"""Vertices of small best-response polytopes, every basis solved in one vectorised batch.

A vertex of ``{z >= 0 : M.T z <= 1}`` (``M`` positive, shape ``(d, k)``) is where ``d``
of its ``N = d + k`` inequalities are tight: writing them ``G z <= h`` (rows ``-e_i``
with ``h = 0``, then the columns of ``M`` with ``h = 1``), each ``d``-subset ``T`` of rows
gives the candidate ``z = G[T]^-1 h[T]``.  For small polytopes it is fastest to solve
all ``C(N, d)`` candidates with one batched inverse than to pivot or call qhull (a
dozen NumPy calls in all, whatever the size): the result does not depend on the order of
the strategies, and no SciPy module is imported, which is what a 2 x 2 game from the
command line pays for most (measured in ``analysis/bench_equilibria.py``).

Every decision is taken against the basis's own rounding band
(:func:`lctgames.equilibria.polytopes.rounding_band` of its condition number), not a
fixed tolerance: a basis is singular when its condition number exceeds
:data:`~lctgames.equilibria.polytopes.KAPPA_SINGULAR` (not when ``|det|`` is small: a
6 x 6 basis of a degenerate game can have det 4e-15 and condition number 2e7, and is
solvable), a slack is zero when it lies within the band, and so exact ties count as
ties while payoff differences of 1e-12 of the range are seen as differences.
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from lctgames.equilibria.polytopes import (
    KAPPA_SINGULAR,
    Budget,
    Vertices,
    pack,
    rounding_band,
    unique_rows,
)

__all__ = ["exhaustive_vertices", "exhaustive_vertex_sets", "EXHAUSTIVE_BASES", "basis_count"]

#: Polytopes with at most this many bases (``C(d + k, d)``) are solved basis by basis on
#: the exact path (degenerate games): measured on payoffs 0..3, CPU time per game against
#: lexicographic pivoting 2.5 vs 5.9 ms at 4 x 4, 5.3 vs 8.4 at 5 x 5 (252 bases), 12.5
#: vs 9.5 at 6 x 6 (924 bases) and 41 vs 12 at 7 x 7.
EXHAUSTIVE_BASES = 500
_BLOCK_BASES = 4_096  # bases per batch: the budget is checked between batches


def basis_count(d: int, k: int) -> int:
    """Number of candidate bases of a ``(d, k)`` polytope (the origin included)."""
    return math.comb(d + k, d)


@functools.lru_cache(maxsize=64)
def _subsets(N: int, d: int) -> tuple[np.ndarray, np.ndarray]:
    """All ``d``-subsets ``T`` of ``range(N)`` as rows, and ``h[T]`` (1 where the row is
    a column inequality); cached, as games of one size repeat."""
    T = np.array(list(itertools.combinations(range(N), d)), dtype=np.intp).reshape(-1, d)
    hT = (T >= d).astype(float)
    T.setflags(write=False)
    hT.setflags(write=False)
    return T, hT


def exhaustive_vertices(
    M: np.ndarray, tol: float, budget: Budget | None = None, stage: str = "P"
) -> Vertices:
    """All vertices of ``{z >= 0 : M.T z <= 1}`` by solving every basis.

    Parameters
    ----------
    M : ndarray, shape (d, k)
        Positive matrix (payoffs scaled to [1/4, 5/4]).
    tol : float
        Smallest slack band; each basis's rounding band is used where larger.
    budget : Budget, optional
        Checked after each batch (time, vertices); when it runs out the vertices found
        so far are returned with ``complete=False``.
    stage : str
        Name passed to the budget's progress callback.

    Returns
    -------
    Vertices
        One vertex per tight-label set (a degenerate vertex solves several bases); its
        band is that of its best-conditioned basis.
    """
    return exhaustive_vertex_sets([M], tol, budget, stage)[0]


def exhaustive_vertex_sets(
    Ms: list[np.ndarray], tol: float, budget: Budget | None = None, stage: str = "P"
) -> list[Vertices]:
    """:func:`exhaustive_vertices` of several polytopes of one shape, solved together
    (a square game's two polytopes: half the NumPy calls, which is what small games cost)."""
    d, k = Ms[0].shape
    N, P = d + k, len(Ms)
    G = np.stack([np.vstack([-np.eye(d), M.T]) for M in Ms])  # (P, N, d)
    h = np.concatenate([np.zeros(d), np.ones(k)])
    norm_G = np.array([max(1.0, float(M.sum(axis=0).max())) for M in Ms])
    T_all, hT_all = _subsets(N, d)
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = []
    complete = True
    spent = 0
    for start in range(0, len(T_all), _BLOCK_BASES):
        T, hT = T_all[start : start + _BLOCK_BASES], hT_all[start : start + _BLOCK_BASES]
        b = len(T)
        spent += b
        which = np.repeat(np.arange(P), b)
        GT = G[:, T].reshape(P * b, d, d)
        inv, keep = _inverses(GT)
        GT, which, hT = GT[keep], which[keep], np.tile(hT, (P, 1))[keep]
        kappa = norm_G[which] * np.abs(inv).sum(axis=2).max(axis=1)
        good = kappa < KAPPA_SINGULAR  # False for nan and inf too
        if not good.all():
            inv, GT, which, hT, kappa = inv[good], GT[good], which[good], hT[good], kappa[good]
        Z = (inv * hT[:, None, :]).sum(axis=2)  # G[T]^-1 h[T]
        # one step of iterative refinement: the residual's correction brings the vertex to
        # about the rounding of its coordinates (an explicit inverse alone is a few ulp off)
        Z += np.einsum("bij,bj->bi", inv, hT - np.einsum("bij,bj->bi", GT, Z))
        slack = h - np.einsum("bi,bni->bn", Z, G[which])
        band = rounding_band(kappa, d)
        if tol > 0:
            band = np.maximum(band, tol)
        feasible = (slack >= -band[:, None]).all(axis=1)
        parts.append((which[feasible], Z[feasible], slack[feasible], band[feasible]))
        if budget is not None and not budget.spend(P * b, stage):
            complete = False
            break
    which, Z, slack, band = (np.concatenate(x) for x in zip(*parts, strict=True))
    return [
        _vertices(Z[which == i], slack[which == i], band[which == i], d, complete, spent)
        for i in range(P)
    ]


def _vertices(Z, slack, band, d: int, complete: bool, spent: int) -> Vertices:
    """The feasible basic solutions of one polytope as :class:`Vertices`."""
    tight = np.abs(slack) <= band[:, None]
    degenerate = bool((tight.sum(axis=1) > d).any())
    if degenerate:
        # a degenerate vertex solves several bases: one per label set, its best basis
        order = np.argsort(band, kind="stable")
        _, first = unique_rows(pack(tight[order]))
        first = np.sort(order[first])
        Z, tight, band = Z[first], tight[first], band[first]
    Z[tight[:, :d]] = 0.0  # exact zeros (and no negative rounding) where z_i >= 0 is tight
    return Vertices(Z, tight, degenerate, complete, "exhaustive", spent, band)


def _inverses(GT: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverses of the nonsingular matrices of ``GT``, and which those are.

    One batched inverse when none is exactly singular (the rule for random games); else
    the exactly singular ones (LU meets a zero pivot: det is 0) are dropped first.
    """
    try:
        with np.errstate(all="ignore"):
            return np.linalg.inv(GT), np.ones(len(GT), dtype=bool)
    except np.linalg.LinAlgError:
        pass
    with np.errstate(all="ignore"):
        det = np.linalg.det(GT)
        ok = np.isfinite(det) & (det != 0.0)
        return np.linalg.inv(GT[ok]), ok
