"""Lemke-Howson complementary pivoting for two-player matrix games.

The fast, incomplete method behind ``nash_equilibria(method="lemke-howson")``, and the
fallback that :func:`lctgames.equilibria.nash.nash_equilibria` adds when a vertex-enumeration
budget runs out: from every initial dropped label, complementary pivoting on the tableaux
of the two best-response polytopes (and, for a symmetric game, on its one polytope, which
guarantees a symmetric equilibrium).

References
----------
Lemke & Howson (1964), "Equilibrium points of bimatrix games", J. SIAM 12:413-423.
von Stengel (2002), "Computing equilibria for two-person games", Handbook of Game Theory
3, §3.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from functools import partial

import numpy as np

from lctgames.equilibria.extreme import positive_payoffs
from lctgames.games.matrix import MatrixGame

__all__ = ["lemke_howson_paths"]

Profile = tuple[np.ndarray, np.ndarray]


def _pivot(T: np.ndarray, basis: list, col: int, eps: float) -> int | None:
    """Ratio test and pivot on column ``col``; returns the leaving variable (or None)."""
    rows = np.flatnonzero(T[:, col] > eps)
    if rows.size == 0:
        return None
    ratios = T[rows, -1] / T[rows, col]
    row = int(rows[np.argmin(ratios)])
    T[row] /= T[row, col]
    others = np.arange(T.shape[0]) != row
    T[others] -= np.outer(T[others, col], T[row])
    leaving, basis[row] = basis[row], col
    return leaving


def _lemke_howson(A: np.ndarray, B: np.ndarray, label: int, max_pivots: int, clock: _Clock):
    """One Lemke-Howson path dropping ``label`` (A, B positive), or None if it fails.

    Tableaux ``B.T x + r = 1`` and ``A y + s = 1``; in both, variable index = label
    (x_i and s_i carry label i, r_j and y_j label m + j).  Complementary pivoting
    alternates between them until the dropped label is picked up again.
    """
    m, n = A.shape
    eps = 1e-12
    tabs = [
        np.hstack([B.T, np.eye(n), np.ones((n, 1))]),
        np.hstack([np.eye(m), A, np.ones((m, 1))]),
    ]
    bases = [list(range(m, m + n)), list(range(m))]
    side = 0 if label < m else 1
    entering = label
    for _ in range(max_pivots):
        if not clock.tick():
            return None
        leaving = _pivot(tabs[side], bases[side], entering, eps)
        if leaving is None:
            return None
        if leaving == label:
            break
        entering, side = leaving, 1 - side
    else:
        return None
    x, y = np.zeros(m), np.zeros(n)
    for row, var in enumerate(bases[0]):
        if var < m:
            x[var] = tabs[0][row, -1]
    for row, var in enumerate(bases[1]):
        if var >= m:
            y[var - m] = tabs[1][row, -1]
    if x.sum() <= 0 or y.sum() <= 0:
        return None
    return x / x.sum(), y / y.sum()


def _symmetric_lemke(A: np.ndarray, label: int, max_pivots: int, clock: _Clock):
    """A symmetric equilibrium ``(x, x)`` of the symmetric game ``A`` (A positive).

    Complementary pivoting on the single polytope ``A x + s = 1``: ``x_i`` and ``s_i``
    both carry label ``i``; after the dropped label's ``x`` enters, the complement of
    each leaving variable enters next, until label ``label`` is picked up again.
    """
    m = A.shape[0]
    T = np.hstack([A, np.eye(m), np.ones((m, 1))])
    basis = list(range(m, 2 * m))
    entering = label
    for _ in range(max_pivots):
        if not clock.tick():
            return None
        leaving = _pivot(T, basis, entering, 1e-12)
        if leaving is None:
            return None
        if leaving % m == label:
            break
        entering = (leaving + m) % (2 * m)
    else:
        return None
    x = np.zeros(m)
    for row, var in enumerate(basis):
        if var < m:
            x[var] = T[row, -1]
    return None if x.sum() <= 0 else (x / x.sum(), x / x.sum())


def lemke_howson_paths(
    game: MatrixGame,
    *,
    deadline: float | None = None,
    max_pivots: int | None = None,
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Lemke-Howson from every initial dropped label; paths that fail are skipped.

    Finds at least one equilibrium of a nondegenerate game, usually several, but never
    guarantees all of them (Lemke & Howson 1964; von Stengel 2002, §3).

    Parameters
    ----------
    game : MatrixGame
    deadline : float, optional
        ``time.perf_counter()`` value after which no further pivot is made (the paths
        finished by then are returned): the share of a time budget the caller allows.
    max_pivots : int, optional
        Pivots over all paths together (each pivot costs about one tableau update, as
        a basis of the vertex enumeration does).

    Returns
    -------
    list of (p, q)
        The mixed-strategy pairs the paths end at (not checked for regret or
        duplicates: :func:`lctgames.equilibria.nash.nash_equilibria` does that), one path per
        dropped label, plus the symmetric paths of a symmetric game.

    References
    ----------
    Lemke & Howson (1964), "Equilibrium points of bimatrix games", J. SIAM 12:413-423;
    von Stengel (2002), "Computing equilibria for two-person games", Handbook of Game
    Theory 3, §3.
    """
    A, B = positive_payoffs(game.A), positive_payoffs(game.B)
    m, n = game.shape
    clock = _Clock(deadline, max_pivots)
    # symmetric paths first: they guarantee a symmetric equilibrium
    jobs: list[Callable[[], Profile | None]] = []
    if game.is_symmetric:
        jobs += [partial(_symmetric_lemke, A, k, 100 * m, clock) for k in range(m)]
    jobs += [partial(_lemke_howson, A, B, k, 50 * (m + n), clock) for k in range(m + n)]
    out = []
    for job in jobs:
        if clock.out():
            break
        pq = job()
        if pq is not None:
            out.append(pq)
    return out


class _Clock:
    """Pivots and time left for the paths (both unlimited by default)."""

    def __init__(self, deadline: float | None, max_pivots: int | None) -> None:
        self.deadline = deadline
        self.left = max_pivots

    def out(self) -> bool:
        if self.left is not None and self.left <= 0:
            return True
        return self.deadline is not None and time.perf_counter() >= self.deadline

    def tick(self) -> bool:
        """Count one pivot; False once pivots or time are used up."""
        if self.left is not None:
            self.left -= 1
        return not self.out()
