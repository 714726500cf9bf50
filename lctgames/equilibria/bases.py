"""Vertices of small best-response polytopes, every basis solved in vectorised batches.

A vertex of ``{z >= 0 : M.T z <= 1}`` (``M`` positive, shape ``(d, k)``) with support
``S`` and tight columns ``C`` (``|S| = |C| = s``) solves ``M[S, C].T z_S = 1``.  For small
polytopes it is fastest to solve all ``sum_s C(d, s) C(k, s) = C(d + k, d) - 1`` such
systems at once with NumPy's batched inverse than to pivot or call qhull: the result
does not depend on the order of the strategies, and no SciPy module is imported, which
is what a 2 x 2 game from the command line pays for most (measured in
``analysis/bench_equilibria.py``).

Every decision is taken against the basis's own rounding band
(:func:`lctgames.equilibria.polytopes.rounding_band` of its condition number), not a
fixed tolerance: a basis is singular when its condition number exceeds
:data:`~lctgames.equilibria.polytopes.KAPPA_SINGULAR` (not when ``|det|`` is small: a
6 x 6 basis of a degenerate game can have det 4e-15 and condition number 2e7, and is
solvable), a slack is zero when it lies within the band, and so exact ties count as
ties while payoff differences of 1e-12 of the range are seen as differences.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from lctgames.equilibria.polytopes import (
    KAPPA_SINGULAR,
    Budget,
    Vertices,
    labels_of,
    pack,
    rounding_band,
    unique_rows,
)

__all__ = ["exhaustive_vertices", "EXHAUSTIVE_BASES", "basis_count"]

#: Polytopes with at most this many bases (``C(d + k, d)``) may be solved basis by basis.
EXHAUSTIVE_BASES = 3_500
_BLOCK_FLOATS = 2_000_000  # matrix entries per batch (about 16 MB per array)


def basis_count(d: int, k: int) -> int:
    """Number of candidate bases of a ``(d, k)`` polytope (the origin included)."""
    return math.comb(d + k, d)


def _combinations(n: int, s: int) -> np.ndarray:
    return np.array(list(itertools.combinations(range(n), s)), dtype=np.intp).reshape(-1, s)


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
    d, k = M.shape
    norm_M = float(M.sum(axis=0).max())  # ||M[S, C].T||_inf <= the largest column sum
    Zs = [np.zeros((1, d))]  # the origin
    bands = [np.array([tol])]
    complete = True
    spent = 1
    for size in range(1, min(d, k) + 1):
        rows, cols = _combinations(d, size), _combinations(k, size)
        total = len(rows) * len(cols)
        step = max(1, _BLOCK_FLOATS // (size * size))
        for start in range(0, total, step):
            pick = np.arange(start, min(total, start + step))
            r, c = rows[pick // len(cols)], cols[pick % len(cols)]
            sub = M[r[:, :, None], c[:, None, :]].transpose(0, 2, 1)  # (b, s, s)
            Z, band = _solve_block(sub, r, d, norm_M, size, tol)
            if len(Z):
                feasible = (Z >= -band[:, None]).all(axis=1) & (
                    (1.0 - Z @ M) >= -band[:, None]
                ).all(axis=1)
                Zs.append(np.clip(Z[feasible], 0.0, None))
                bands.append(band[feasible])
            spent += len(pick)
            if budget is not None and not budget.spend(len(pick), stage):
                complete = False
                break
        if not complete:
            break
    Z, band = np.concatenate(Zs), np.concatenate(bands)
    _, tight = labels_of(Z, M, band)
    order = np.argsort(band, kind="stable")
    _, first = unique_rows(pack(tight[order]))
    first = np.sort(order[first])
    Z, tight, band = Z[first], tight[first], band[first]
    Z[tight[:, :d]] = 0.0
    degenerate = bool((tight.sum(axis=1) > d).any())
    return Vertices(Z, tight, degenerate, complete, "exhaustive", spent, band)


def _solve_block(sub, r, d, norm_M, size, tol):
    """Solutions ``z`` (on rows ``r``) of the nonsingular systems ``sub z = 1``, with
    their rounding bands; singular ones (condition number over KAPPA_SINGULAR) dropped."""
    with np.errstate(all="ignore"):
        det = np.linalg.det(sub)
    ok = np.isfinite(det) & (det != 0.0)  # LU met no exact zero pivot: inv cannot fail
    if not ok.all():
        sub, r = sub[ok], r[ok]
    if not len(sub):
        return np.zeros((0, d)), np.zeros(0)
    with np.errstate(all="ignore"):
        inv = np.linalg.inv(sub)
    kappa = norm_M * np.abs(inv).sum(axis=2).max(axis=1)
    good = np.isfinite(kappa) & (kappa < KAPPA_SINGULAR)
    inv, r, kappa = inv[good], r[good], kappa[good]
    zs = inv.sum(axis=2)  # inv @ 1
    Z = np.zeros((len(zs), d))
    np.put_along_axis(Z, r, zs, axis=1)
    return Z, np.maximum(tol, rounding_band(kappa, size))
