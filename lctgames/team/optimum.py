"""The team game, its values, and the team optimum (see :mod:`lctgames.team`).

The pair's total ``S = A + B`` as a game (:func:`team_game`), the best symmetric mix
``max x·S·x`` over the simplex (:func:`best_symmetric_mix`: support enumeration, or the
Baum–Eagon ascent for large games) and the joint and symmetric team optimum
(:func:`team_optimum`).

References
----------
Monderer, D. & Shapley, L. S. (1996), "Potential games", GEB 14:124-143.
Hofbauer, J. & Sigmund, K. (1998), *Evolutionary Games and Population Dynamics*.
Bomze, I. M. (1998), "On standard quadratic optimization problems", J. Global Optim.
13:369-387 (the Baum-Eagon ascent used for large games).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.numeric import payoff_span
from lctgames.equilibria.compare import social_optimum
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame

#: Up to this many methods the best symmetric mix is found exactly (2**m - 1 supports).
MAX_EXACT_METHODS = 16


# ---------------------------------------------------------------------------------------
# Team game and team values


def team_matrix(game: MatrixGame) -> np.ndarray:
    """The pair's total ``S = A + B`` (``S[a, b]``: row plays ``a``, column ``b``)."""
    return np.asarray(game.A, dtype=float) + np.asarray(game.B, dtype=float)


def team_game(game: MatrixGame) -> MatrixGame:
    """The team game: both players receive the pair's total ``A + B``.

    Symmetric when ``game`` is (``A + A.T`` is a symmetric matrix).  On the −EI game its
    entries are ``−(EI(a | b) + EI(b | a))``.
    """
    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    S = team_matrix(game)
    return MatrixGame(
        S,
        S,
        game.methods,
        game.col_methods,
        f"team game of {game.name or 'the game'}",
        {"team_of": game.name},
    )


def team_value(game: MatrixGame, p: ArrayLike, q: ArrayLike | None = None) -> float:
    """The team's expected total ``p·(A + B)·q`` (``q = p`` when omitted)."""
    x = np.asarray(p, dtype=float)
    y = x if q is None else np.asarray(q, dtype=float)
    return float(x @ team_matrix(game) @ y)


# ---------------------------------------------------------------------------------------
# The best symmetric mix: max x.S.x over the simplex (a standard quadratic program)


@dataclass(frozen=True, eq=False)
class SymmetricOptimum:
    """The maximum of ``x·S·x`` over the simplex and the mixes attaining it.

    Attributes
    ----------
    value : float
    mixes : tuple of ndarray
        The maximisers found (in a degenerate game, e.g. with a continuum of
        maximisers, the stationary points that attain the value).
    exact : bool
        True for the support enumeration (a guaranteed global maximum); False for
        the Baum-Eagon ascent used above :data:`MAX_EXACT_METHODS` methods (a local
        maximum, the best of several starts).
    """

    value: float
    mixes: tuple
    exact: bool


def _kkt_points(Q: np.ndarray, tol: float):
    """Stationary points of ``x·Q·x`` on the relative interior of every face.

    For each support ``I`` solve ``Q_II x_I = λ 1, Σ x_I = 1``; keep nonnegative
    solutions.  Supports whose system is singular are skipped: the maximiser's value is
    then attained on a smaller face too (the stationary set is an affine set on which
    the quadratic is constant; it meets the face's boundary).
    """
    m = Q.shape[0]
    out = []
    for k in range(1, m + 1):
        sup = np.array(list(itertools.combinations(range(m), k)), dtype=np.intp)
        for start in range(0, len(sup), 50_000):
            s = sup[start : start + 50_000]
            M = np.zeros((len(s), k + 1, k + 1))
            M[:, :k, :k] = Q[s[:, :, None], s[:, None, :]]
            M[:, :k, k] = -1.0
            M[:, k, :k] = 1.0
            # skip singular faces (see above); the matrices are well scaled (Q in [0, 1])
            ok = np.linalg.cond(M) < 1e12
            if not ok.any():
                continue
            s, M = s[ok], M[ok]
            rhs = np.zeros((len(s), k + 1, 1))
            rhs[:, k, 0] = 1.0
            sol = np.linalg.solve(M, rhs)[:, :k, 0]
            feasible = (sol >= -tol).all(axis=1)
            X = np.zeros((int(feasible.sum()), m))
            np.put_along_axis(X, s[feasible], np.clip(sol[feasible], 0.0, None), axis=1)
            out.append(X)
    X = np.concatenate(out) if out else np.zeros((0, m))
    return X / X.sum(axis=1, keepdims=True)


def _ascent(Q: np.ndarray, steps: int = 20_000):
    """Baum-Eagon ascent ``x <- x * (P x) / x·P·x`` with ``P = Q - min Q + 1 > 0``.

    The map never decreases ``x·P·x`` (hence ``x·Q·x``: they differ by a constant on
    the simplex; Bomze 1998); started from the centre and from near every vertex.
    """
    m = Q.shape[0]
    P = (Q - Q.min()) / payoff_span(Q) + 1.0
    X = np.vstack([np.full(m, 1.0 / m), 0.9 * np.eye(m) + 0.1 / m])  # one start per row
    for _ in range(steps):
        PX = X @ P  # P is symmetric
        nxt = X * PX / np.einsum("ki,ki->k", X, PX)[:, None]
        done = np.abs(nxt - X).max() < 1e-14
        X = nxt
        if done:
            break
    return X


def best_symmetric_mix(
    S: ArrayLike | MatrixGame, *, tol: float = 1e-9, method: str = "auto"
) -> SymmetricOptimum:
    """The mix ``x`` maximising the team value ``x·S·x`` of a symmetric population.

    Parameters
    ----------
    S : array_like, shape (m, m) or MatrixGame
        A team matrix (for a game, its ``A + B`` is used).
    tol : float
        Relative tolerance (to the range of ``S``) for feasibility and ties.
    method : {"auto", "exact", "ascent"}
        "exact": support enumeration (``2**m - 1`` small linear systems, batched);
        "ascent": Baum-Eagon ascent from ``m + 1`` starts (a local maximum);
        "auto": exact up to :data:`MAX_EXACT_METHODS` methods.

    Returns
    -------
    SymmetricOptimum

    Examples
    --------
    >>> best_symmetric_mix([[-1.0, 2.0], [2.0, 2.0]]).mixes[0].tolist()  # Hawk-Dove team
    [0.0, 1.0]
    """
    S = np.asarray(team_matrix(S) if isinstance(S, MatrixGame) else S, dtype=float)
    if S.ndim != 2 or S.shape[0] != S.shape[1] or S.shape[0] == 0:
        raise LctInputError(f"a team matrix must be square, got shape {S.shape}")
    if not np.all(np.isfinite(S)):
        raise LctInputError("a team matrix must be finite")
    if method not in ("auto", "exact", "ascent"):
        raise LctInputError(f"method must be 'auto', 'exact' or 'ascent', got {method!r}")
    m = S.shape[0]
    Q = (S + S.T) / 2.0  # x.S.x only sees the symmetric part
    exact = method == "exact" or (method == "auto" and m <= MAX_EXACT_METHODS)
    Qn = (Q - Q.min()) / payoff_span(Q)  # same maximisers; well-scaled systems
    X = _kkt_points(Qn, 10 * tol) if exact else _ascent(Q)
    vals = np.einsum("ki,ij,kj->k", X, Q, X)
    best = float(vals.max())
    eps = 10 * tol * payoff_span(Q)
    keep = X[vals >= best - eps]
    key = np.round(keep / max(tol, 1e-12) / 1e3).astype(np.int64)
    _, first = np.unique(key, axis=0, return_index=True)
    mixes = []
    for x in keep[np.sort(first)]:
        x = np.where(x > 10 * tol, x, 0.0)
        x = x / x.sum()
        x.setflags(write=False)
        mixes.append(x)
    mixes.sort(key=lambda v: tuple(-v))
    return SymmetricOptimum(best, tuple(mixes), exact)


# ---------------------------------------------------------------------------------------
# Team optimum


@dataclass(frozen=True, eq=False)
class TeamOptimum:
    """The team optimum of a game's team measure ``A + B``.

    Attributes
    ----------
    measure : str
        Name of the game whose pair total is the team measure.
    methods, col_methods : tuple of str
    joint_value : float
        Best pure joint profile's pair total (= the best over every mixed, asymmetric
        or correlated profile).
    joint_cells : tuple of (int, int)
        The joint profiles attaining it.
    symmetric_value : float or None
        Best team value ``x·S·x`` of a symmetric mixed profile (None when the two
        players do not have the same strategies).
    symmetric_mixes : tuple of ndarray
        The maximising mixes.
    exact : bool
        The symmetric optimum is guaranteed global (see :func:`best_symmetric_mix`).
    """

    measure: str
    methods: tuple
    col_methods: tuple
    joint_value: float
    joint_cells: tuple
    symmetric_value: float | None
    symmetric_mixes: tuple
    exact: bool

    @property
    def mix(self) -> np.ndarray | None:
        """The first best symmetric mix (None without one)."""
        return self.symmetric_mixes[0] if self.symmetric_mixes else None

    def to_dict(self) -> dict:
        """Plain-JSON form (``value``/``mix`` are the symmetric optimum, the one the
        symmetric prices use; ``joint_value``/``joint_cells`` the joint one)."""
        return {
            "measure": self.measure,
            "value": self.symmetric_value,
            "mix": None if self.mix is None else [float(v) for v in self.mix],
            "mixes": [[float(v) for v in x] for x in self.symmetric_mixes],
            "exact": self.exact,
            "joint_value": self.joint_value,
            "joint_cells": [[self.methods[i], self.col_methods[j]] for i, j in self.joint_cells],
        }


def team_optimum(game: MatrixGame, *, tol: float = 1e-9) -> TeamOptimum:
    """The team optimum over joint profiles and over symmetric mixed profiles.

    Parameters
    ----------
    game : MatrixGame
        Its pair total ``A + B`` is the team measure (for the −EI game: minus the
        pair's total EI; for the LCT payoff game: the pair's total true payoff).
    tol : float
        Relative tolerance for ties.

    Returns
    -------
    TeamOptimum

    Examples
    --------
    >>> from lctgames.games.examples import prisoners_dilemma
    >>> opt = team_optimum(prisoners_dilemma())
    >>> opt.symmetric_value, opt.mix.tolist(), opt.joint_value
    (6.0, [1.0, 0.0], 6.0)
    """
    if not isinstance(game, MatrixGame):
        raise TypeError(f"game must be a MatrixGame, got {type(game).__name__}")
    # social_optimum finds the best joint cells; no equilibria needed for that
    so = social_optimum(game, (), tol=tol)
    m, n = game.shape
    sym_value, mixes, exact = None, (), True
    if m == n and game.methods == game.col_methods:
        sym = best_symmetric_mix(team_matrix(game), tol=tol)
        sym_value, mixes, exact = sym.value, sym.mixes, sym.exact
    return TeamOptimum(
        game.name or "game",
        game.methods,
        game.col_methods,
        float(so.value),
        so.cells,
        sym_value,
        mixes,
        exact,
    )
