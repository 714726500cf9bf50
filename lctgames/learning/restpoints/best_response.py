"""Perturbed best-response equilibria: the rest points of fictitious play with exploration.

``x ∈ (1 - β) BR(x) + β/M``, also the ρ → 0 limit of ε-greedy Q-learning.  ``BR`` is
set-valued at ties, so :func:`perturbed_br_equilibria` solves the equation on every
best-response region (support face); :func:`perturbed_br_2x2` is the closed form of a
2 x 2 game.  The face solver :func:`face_points` also gives the replicator rest points
(:mod:`lctgames.learning.restpoints.replicator`).

References
----------
Fudenberg and Levine (1998), *The Theory of Learning in Games*, ch. 4; Hofbauer and
Sigmund (1998), §8; Hofbauer, J. and Sandholm, W. H. (2009), "Stable games and their
dynamics", JET 144:1665-1693.
"""

from __future__ import annotations

import itertools

import numpy as np

from lctgames.core.numeric import payoff_span, tangent_basis
from lctgames.equilibria.ess import tangent_definiteness
from lctgames.errors import LctInputError
from lctgames.learning.restpoints.common import (
    RestPoint,
    classify_growth,
    dedupe_points,
    order_points,
    payoff_matrix,
)

#: Largest number of methods whose best-response regions (2^M - 1 supports) are solved.
MAX_SUPPORT_METHODS = 14


def face_points(A, beta: float, supports, *, inequalities: bool, tol: float):
    """Points ``x = (1 - β) y + β/M`` with ``y`` on the face ``S`` and equal payoffs on
    ``S`` (and, with ``inequalities``, no better payoff off ``S``).

    Returns ``(x, y, S, degenerate)`` tuples; a singular face system with a consistent
    least-squares solution is a continuum (``degenerate``).
    """
    m = A.shape[0]
    span = payoff_span(A)
    c = (beta / m) * A.sum(axis=1)
    out = []
    for S in supports:
        k = len(S)
        S_ = list(S)
        lhs = np.zeros((k + 1, k + 1))
        lhs[:k, :k] = (1.0 - beta) * A[np.ix_(S_, S_)]
        lhs[:k, k] = -1.0
        lhs[k, :k] = 1.0
        rhs = np.append(-c[S_], 1.0)
        degenerate = False
        try:
            sol = np.linalg.solve(lhs, rhs)
            if not np.all(np.isfinite(sol)):
                raise np.linalg.LinAlgError
        except np.linalg.LinAlgError:
            sol = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
            if np.max(np.abs(lhs @ sol - rhs)) > tol * span:
                continue
            degenerate = True
        else:
            if np.linalg.cond(lhs) > 1e12:
                degenerate = True
        y_s = sol[:k]
        if np.any(y_s < -tol):
            continue
        y = np.zeros(m)
        y[S_] = np.clip(y_s, 0.0, None)
        if y.sum() <= 0:
            continue
        y /= y.sum()
        x = (1.0 - beta) * y + beta / m
        f = A @ x
        if inequalities and f.max() > f[S_].max() + tol * span:
            continue
        out.append((x, y, tuple(S), degenerate))
    return out


def support_faces(m: int):
    """Every support face of the ``m``-method simplex (nonempty index tuples, smallest
    first), for up to :data:`MAX_SUPPORT_METHODS` methods.

    >>> list(support_faces(2))
    [(0,), (1,), (0, 1)]

    Raises
    ------
    LctInputError
        For more than :data:`MAX_SUPPORT_METHODS` methods.
    """
    if m > MAX_SUPPORT_METHODS:
        raise LctInputError(
            f"{m} methods: solving all {2**m - 1} best-response regions is too much "
            f"(at most {MAX_SUPPORT_METHODS} methods)"
        )
    for k in range(1, m + 1):
        yield from itertools.combinations(range(m), k)


def perturbed_br_equilibria(A, beta: float, *, tol: float = 1e-9) -> tuple[RestPoint, ...]:
    """All perturbed best-response equilibria ``x ∈ (1 - β) BR(x) + β/M`` of the
    symmetric game ``A``: the rest points of fictitious play with exploration β and of
    ε-greedy choice on exact values.

    ``BR`` is set-valued at ties, so the equation is solved honestly on every
    best-response region: for each support ``S``, ``x = (1 - β) y + β/M`` with ``y`` a
    mix on ``S`` that equalises the payoffs ``(A x)_a`` over ``S`` (a linear system), kept
    if ``y >= 0`` and no method off ``S`` earns more.  With β = 0 these are the symmetric
    Nash equilibria.  Singular face systems (payoff ties on a whole face) are reported
    once, flagged as a continuum.

    Stability under the perturbed best-response dynamics: a strict best response
    (``|S| = 1``) is stable; on a larger face, stable when ``A`` is negative
    (semi)definite on its tangent space (a stable game: Hofbauer and Sandholm 2009,
    which includes zero-sum faces, where best-response dynamics converge), unstable when
    positive (semi)definite; otherwise decided by the eigenvalues of the smoothed
    response ``(diag y - y yᵀ) A`` on the face (the limit of a logit smoothing).

    Parameters
    ----------
    A : array_like (M, M) or symmetric MatrixGame
    beta : float in [0, 1]
        Exploration probability.
    tol : float
        Tolerance relative to the payoff range.

    Returns
    -------
    tuple of RestPoint
        ``kind="perturbed-br"``, stable ones first, each with its ``support``.

    References
    ----------
    Fudenberg and Levine (1998), ch. 4; Hofbauer and Sigmund (1998), §8; Hofbauer and
    Sandholm (2009).
    """
    A = payoff_matrix(A)
    beta = float(beta)
    if not 0.0 <= beta <= 1.0:
        raise LctInputError(f"beta must be in [0, 1], got {beta}")
    m = A.shape[0]
    span = payoff_span(A)
    points = []
    for x, y, S, degenerate in face_points(A, beta, support_faces(m), inequalities=True, tol=tol):
        if len(S) == 1 or beta == 1.0:
            stab, growth = "stable", None
        else:
            d = tangent_definiteness(A, S, tol)
            V = tangent_basis(m, S)
            P = np.diag(y) - np.outer(y, y)
            growth = float(np.max(np.real(np.linalg.eigvals(V.T @ P @ A @ V))))
            if d in ("negative", "negative-semidefinite", "zero"):
                stab = "stable"
            elif d in ("positive", "positive-semidefinite"):
                stab = "unstable"
            else:
                stab = classify_growth(growth, span, 1e-9)
                stab = "stable" if stab == "neutral" else stab
        f = A @ x
        br = np.flatnonzero(f >= f.max() - tol * span)
        res = 0.0 if set(br) >= set(S) else 1.0
        points.append(
            RestPoint(
                tuple(float(v) for v in x),
                "perturbed-br",
                stab,
                growth,
                res,
                support=S,
                note="degenerate: a continuum of rest points on this face" if degenerate else "",
            )
        )
    return order_points(dedupe_points(points, 1e-9))


def perturbed_br_2x2(A, beta: float) -> tuple[float, ...]:
    """Share of method 0 at every perturbed best-response equilibrium of a symmetric
    2 x 2 game, in closed form.

    With ``d(p) = p a + (1 - p) b`` (``a = A00 - A10``, ``b = A01 - A11``): ``1 - β/2``
    if ``d(1 - β/2) >= 0`` (method 0 a best response there), ``β/2`` if ``d(β/2) <= 0``,
    and the tie ``p* = b / (b - a)`` if ``a != b`` and ``β/2 <= p* <= 1 - β/2``.  (A game
    with ``a = b = 0`` ties everywhere: every share in ``[β/2, 1 - β/2]``; the two ends
    are returned.)
    """
    A = payoff_matrix(A)
    if A.shape != (2, 2):
        raise LctInputError(f"perturbed_br_2x2 needs a 2 x 2 game, got {A.shape}")
    a, b = A[0, 0] - A[1, 0], A[0, 1] - A[1, 1]
    lo, hi = beta / 2, 1 - beta / 2
    out = set()
    if hi * a + (1 - hi) * b >= 0:
        out.add(hi)
    if lo * a + (1 - lo) * b <= 0:
        out.add(lo)
    if a != b:
        p = b / (b - a)
        if lo <= p <= hi:
            out.add(p)
    return tuple(sorted(float(v) for v in out))
