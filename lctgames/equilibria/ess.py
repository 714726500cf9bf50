"""ESS and replicator stability of symmetric equilibria of symmetric matrix games.

:func:`is_ess` decides Maynard Smith's conditions exactly on the cone of alternative best
replies; :func:`symmetric_stability` classifies a symmetric equilibrium by the
definiteness of ``A`` on the tangent space of its support face (docs/pipeline.md §4), computed by
:func:`tangent_definiteness`.  :func:`lctgames.equilibria.nash.nash_equilibria` attaches both
to every symmetric equilibrium it reports.

References
----------
Maynard Smith (1982), *Evolution and the Theory of Games*.
Kaplan (2000), "A test for copositive matrices", Linear Algebra Appl. 313:203-206.
Hopkins (1999), "Learning, matching, and aggregation", Games Econ. Behav. 26:79-110.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.numeric import payoff_span, tangent_basis

__all__ = ["is_ess", "symmetric_stability", "tangent_definiteness"]


def tangent_definiteness(A: ArrayLike, support: ArrayLike | None = None, tol: float = 1e-9) -> str:
    """Definiteness of ``z.T A z`` on the tangent space of a support face.

    Parameters
    ----------
    A : array_like, shape (n, n)
        Payoff matrix of a symmetric game.
    support : sequence of int, optional
        The face; default: all strategies (the interior).
    tol : float
        Eigenvalues within ``tol * range(A)`` of zero count as zero.

    Returns
    -------
    str
        "negative", "negative-semidefinite", "positive", "positive-semidefinite",
        "zero" or "indefinite"; "zero" also for a single-strategy face.
    """
    A = np.asarray(A, dtype=float)
    n = A.shape[0]
    E = tangent_basis(
        n, None if support is None else np.asarray(support, dtype=int).ravel().tolist()
    )
    if E.shape[1] == 0:
        return "zero"
    S = E.T @ ((A + A.T) / 2) @ E
    lam = np.linalg.eigvalsh(S)
    eps = tol * payoff_span(A)
    neg, pos = (lam < -eps).sum(), (lam > eps).sum()
    if neg and pos:
        return "indefinite"
    if neg:
        return "negative" if neg == len(lam) else "negative-semidefinite"
    if pos:
        return "positive" if pos == len(lam) else "positive-semidefinite"
    return "zero"


def _strictly_copositive(C: np.ndarray, eps: float) -> bool:
    """Kaplan's test: ``v.T C v > 0`` for all ``v >= 0, v != 0``.

    Strict copositivity holds iff no principal submatrix has an eigenvector with
    positive entries and a non-positive eigenvalue.
    """
    k = C.shape[0]
    for size in range(1, k + 1):
        for idx in itertools.combinations(range(k), size):
            lam, vec = np.linalg.eigh(C[np.ix_(idx, idx)])
            for val, v in zip(lam, vec.T, strict=True):
                if val <= eps and ((v > eps).all() or (v < -eps).all()):
                    return False
    return True


def is_ess(A: ArrayLike, p: ArrayLike, tol: float = 1e-9) -> bool:
    """Whether ``p`` is an evolutionarily stable strategy of the symmetric game ``A``.

    Maynard Smith's conditions: for every ``q != p``, ``u(q, p) < u(p, p)``, or
    ``u(q, p) = u(p, p)`` and ``u(q, q) < u(p, q)``.  With ``T`` the pure best replies
    to ``p`` and ``S`` its support, this holds iff ``p`` is a symmetric equilibrium and
    ``z.T A z < 0`` for every nonzero ``z`` in the cone ``{sum z = 0, z = 0 off T,
    z >= 0 on T \\ S}``; the cone condition is decided exactly (negative definiteness
    on the free directions, then Kaplan's strict-copositivity test of the Schur
    complement on the others).

    Parameters
    ----------
    A : array_like, shape (n, n)
    p : array_like, shape (n,)
    tol : float
        Relative tolerance for payoff ties and eigenvalue signs.
    """
    A = np.asarray(A, dtype=float)
    p = np.asarray(p, dtype=float)
    eps = tol * payoff_span(A)
    Ap = A @ p
    best = Ap.max()
    if best - p @ Ap > eps * 10:
        return False  # not even a Nash equilibrium
    S = np.flatnonzero(p > tol)
    T = np.flatnonzero(Ap >= best - eps * 10)
    if len(T) == 1:
        return True  # strict pure equilibrium
    J = [j for j in T if j not in set(S)]
    s0 = S[0]
    free = [i for i in S if i != s0]
    cols = free + J
    E = np.zeros((A.shape[0], len(cols)))
    for c, i in enumerate(cols):
        E[i, c] = 1.0
        E[s0, c] = -1.0
    M = E.T @ ((A + A.T) / 2) @ E
    f = len(free)
    Muu, Muv, Mvv = M[:f, :f], M[:f, f:], M[f:, f:]
    if f:
        if np.linalg.eigvalsh(Muu).max() >= -eps:
            return False
        if not J:
            return True
        Sc = Mvv - Muv.T @ np.linalg.solve(Muu, Muv)
    else:
        Sc = Mvv
    return _strictly_copositive(-Sc, eps)


def symmetric_stability(A: ArrayLike, p: ArrayLike, tol: float = 1e-9) -> str:
    """Stability class of the symmetric equilibrium ``p`` of the symmetric game ``A``.

    Interior equilibria (docs/pipeline.md §4): "stable" when ``A`` is negative definite on the
    tangent space, "unstable" when positive definite, "neutral" when it is zero there
    (e.g. zero-sum rock-paper-scissors: closed orbits), "indefinite" otherwise (the test
    does not decide).  Boundary equilibria: "stable" when ``p`` is an ESS (an ESS is
    asymptotically stable under the replicator dynamics), "unstable" when the
    form is positive definite on its support face, "indefinite" otherwise.  Trivial
    games: a one-method game's only equilibrium is "stable"; in a game where every
    method earns the same against each opponent (every mix an equilibrium and a rest
    point) every equilibrium is "neutral".
    """
    A = np.asarray(A, dtype=float)
    p = np.asarray(p, dtype=float)
    if len(p) == 1:
        return "stable"  # the simplex is this one point: every path starts and stays there
    if np.ptp(A, axis=0).max() <= tol * payoff_span(A):
        return "neutral"  # each method earns the same against any opponent: all rest
    support = np.flatnonzero(p > tol)
    interior = len(support) == len(p)
    if not interior and is_ess(A, p, tol):
        return "stable"
    d = tangent_definiteness(A, support, tol)
    if interior:
        return {"negative": "stable", "positive": "unstable", "zero": "neutral"}.get(
            d, "indefinite"
        )
    return "unstable" if d == "positive" else "indefinite"
