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
    Budget,
    Vertices,
    distinct_vertices,
    solve_bases,
)

__all__ = ["exhaustive_vertices", "exhaustive_vertex_sets", "EXHAUSTIVE_BASES", "basis_count"]

#: Polytopes with at most this many bases (``C(d + k, d)``) are solved basis by basis on
#: the exact path (degenerate games): every shape with d + k <= 12.  Measured on 16-20
#: games per shape with payoffs 0..3 and 0..1, both engines in one process, median
#: per-game CPU-time ratio against lexicographic pivoting (since pivoting re-solves
#: every basis it finds): 0.30-0.34 at 5 x 5 (252 bases), 0.66-0.86 at 6 x 6 (924),
#: 0.61-0.82 at 5 x 7 and 7 x 5 (792), 0.73-0.87 at 4 x 9 and 9 x 4 (715); 0.94-1.12 at
#: 4 x 10 (1001) and 2.05-2.75 at 7 x 7 (3432).  (It was 500 when pivoting did not
#: re-solve: 1.04-1.14 at 6 x 6 then.)
EXHAUSTIVE_BASES = 924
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
    (a square game's two polytopes: half the NumPy calls, which is what small games cost).

    Arrays keep the shape ``(polytopes * bases, ...)`` (singular bases are masked, not
    dropped) and the index arrays of a size are cached, so that a small game costs a
    fixed few dozen NumPy calls: at 3 x 3 these calls are the whole cost."""
    d, k = Ms[0].shape
    N, P = d + k, len(Ms)
    S = np.stack(Ms)  # (P, d, k)
    # repeated payoffs make exactly singular bases likely (see basis_inverses)
    flat = np.sort(S.reshape(P, d * k), axis=1)
    ties = bool((flat[:, 1:] == flat[:, :-1]).any())
    G = np.empty((P, N, d))
    G[:, :d] = _constraint_bounds(d, k)[1]
    G[:, d:] = S.transpose(0, 2, 1)
    norm_G = np.maximum(S.sum(axis=1).max(axis=1), 1.0)[:, None]
    h = _constraint_bounds(d, k)[0]
    T_all, hT_all = _subsets(N, d)
    picked: list[tuple[np.ndarray, ...]] = []
    complete = True
    spent = 0
    with np.errstate(all="ignore"):
        for start in range(0, len(T_all), _BLOCK_BASES):
            T = T_all[start : start + _BLOCK_BASES]
            b = len(T)
            spent += b
            hT = _tiled(N, d, P, start, b)
            Z, slack, band, feasible = solve_bases(G, h, T, hT, norm_G, ties, tol)
            sel = np.flatnonzero(feasible)
            # polytope of each feasible basis, and its index in the polytope's order
            which, at = np.divmod(sel, b)
            picked.append((which, at + start, Z[sel], slack[sel], band[sel]))
            if budget is not None and not budget.spend(P * b, stage):
                complete = False
                break
    if len(picked) > 1:  # back to each polytope's basis order
        which, at, Z, slack, band = (np.concatenate(x) for x in zip(*picked, strict=True))
        order = np.lexsort((at, which))
        which, Z, slack, band = which[order], Z[order], slack[order], band[order]
    else:
        which, _, Z, slack, band = picked[0]
    tight = np.abs(slack) <= band[:, None]
    Z[tight[:, :d]] = 0.0  # exact zeros (and no negative rounding) where z_i >= 0 is tight
    cuts = np.searchsorted(which, np.arange(P + 1)).tolist()
    return [
        _vertices(Z[a:c], tight[a:c], slack[a:c], band[a:c], d, complete, spent)
        for a, c in zip(cuts[:-1], cuts[1:], strict=True)
    ]


@functools.lru_cache(maxsize=64)
def _constraint_bounds(d: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """``h`` of ``G z <= h`` (zeros for ``z >= 0``, ones for the columns) and the first
    block of ``G``, ``-I`` (cached: games of one size repeat)."""
    h = np.concatenate([np.zeros(d), np.ones(k)])
    neg = -np.eye(d)
    h.setflags(write=False)
    neg.setflags(write=False)
    return h, neg


@functools.lru_cache(maxsize=64)
def _tiled(N: int, d: int, P: int, start: int, b: int) -> np.ndarray:
    """``h[T]`` of the bases ``start .. start + b`` of :func:`_subsets`, once per polytope
    (cached for the single block of small games)."""
    hT = np.tile(_subsets(N, d)[1][start : start + b], (P, 1))
    hT.setflags(write=False)
    return hT


def _vertices(Z, tight, slack, band, d: int, complete: bool, spent: int) -> Vertices:
    """The feasible basic solutions of one polytope as :class:`Vertices`."""
    degenerate = bool((tight.sum(axis=1) > d).any())
    if degenerate:
        first = distinct_vertices(tight, slack, band)
        Z, tight, band = Z[first], tight[first], band[first]
        degenerate = bool((tight.sum(axis=1) > d).any())
    return Vertices(Z, tight, degenerate, complete, "exhaustive", spent, band)
