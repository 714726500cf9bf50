"""Dominated strategies, the social optimum and the agreement of two games' equilibria.

:func:`compare_games` is how the -EI game and the true-payoff game of one event log are
compared (same equilibria, same best replies); :func:`dominated_strategies` and
:func:`iterated_dominance` test strict dominance by pure and mixed strategies (one linear
program per strategy, SciPy's HiGHS); :func:`social_optimum` lists the cells with the
largest payoff sum and the equilibria that reach it.
"""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from lctgames.core.numeric import payoff_span
from lctgames.equilibria.nash import Equilibrium, nash_equilibria, unmatched
from lctgames.games.matrix import MatrixGame

__all__ = [
    "dominated_strategies",
    "iterated_dominance",
    "SocialOptimum",
    "social_optimum",
    "Agreement",
    "compare_games",
]


def dominated_strategies(
    game: MatrixGame,
    player: int = 0,
    *,
    mixed: bool = True,
    tol: float = 1e-9,
    deadline: float | None = None,
) -> dict[int, str]:
    """Strictly dominated strategies of one player.

    Parameters
    ----------
    game : MatrixGame
    player : {0, 1}
        0 for the row player, 1 for the column player.
    mixed : bool
        Also test domination by mixed strategies (a linear program per strategy).
    deadline : float, optional
        ``time.perf_counter()`` value after which no further linear program is solved
        (pure domination is still tested for every strategy): a time budget's share.

    Returns
    -------
    dict
        ``{index: description}`` naming a dominating strategy for each dominated one.
    """
    M = game.A if player == 0 else game.B.T
    labels = game.methods if player == 0 else game.col_methods
    eps = tol * payoff_span(game.A, game.B)
    out: dict[int, str] = {}
    k = M.shape[0]
    last_lp = 0.0
    for i in range(k):
        for j in range(k):
            if j != i and np.all(M[j] > M[i] + eps):
                out[i] = f"strictly dominated by {labels[j]}"
                break
        if i in out or not mixed or k < 3:
            continue
        if deadline is not None and time.perf_counter() + last_lp > deadline:
            continue  # the next program would end past the deadline (as the last took)
        # maximise e subject to sigma @ M >= M[i] + e, sigma in the simplex, sigma_i = 0.
        others = [j for j in range(k) if j != i]
        c = np.zeros(len(others) + 1)
        c[-1] = -1.0
        A_ub = np.hstack([-M[others].T, np.ones((M.shape[1], 1))])
        b_ub = -M[i]
        A_eq = np.append(np.ones(len(others)), 0.0)[None, :]
        from scipy.optimize import linprog  # about 0.3 s to import: only for mixed dominance

        started = time.perf_counter()
        res = linprog(
            c,
            A_ub=A_ub,
            b_ub=b_ub,
            A_eq=A_eq,
            b_eq=[1.0],
            bounds=[(0, None)] * len(others) + [(None, None)],
            method="highs",
        )
        last_lp = time.perf_counter() - started
        if res.status == 0 and -res.fun > eps:
            sigma = res.x[:-1]
            mix = ", ".join(
                f"{labels[j]}:{s:.3g}" for j, s in zip(others, sigma, strict=True) if s > 1e-9
            )
            out[i] = f"strictly dominated by the mix ({mix})"
    return out


def iterated_dominance(
    game: MatrixGame, *, mixed: bool = True, tol: float = 1e-9
) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Iterated elimination of strictly dominated strategies.

    Returns
    -------
    (tuple of int, tuple of int)
        Surviving row and column strategy indices.
    """
    rows = list(range(game.shape[0]))
    cols = list(range(game.shape[1]))
    while True:
        sub = MatrixGame(
            game.A[np.ix_(rows, cols)],
            game.B[np.ix_(rows, cols)],
            [game.methods[i] for i in rows],
            [game.col_methods[j] for j in cols],
        )
        dr = dominated_strategies(sub, 0, mixed=mixed, tol=tol)
        dc = dominated_strategies(sub, 1, mixed=mixed, tol=tol)
        if not dr and not dc:
            return tuple(rows), tuple(cols)
        rows = [r for k, r in enumerate(rows) if k not in dr]
        cols = [c for k, c in enumerate(cols) if k not in dc]


@dataclass(frozen=True)
class SocialOptimum:
    """Cells maximising the sum of payoffs and the equilibria that reach that sum."""

    cells: tuple[tuple[int, int], ...]
    value: float
    reached_by: tuple[int, ...]


def social_optimum(
    game: MatrixGame, equilibria: Iterable[Equilibrium] | None = None, tol: float = 1e-9
) -> SocialOptimum:
    """The pure cells with the largest ``A + B`` and which equilibria attain it."""
    total = game.A + game.B
    best = float(total.max())
    eps = tol * payoff_span(game.A, game.B)
    cells = tuple((int(i), int(j)) for i, j in np.argwhere(total >= best - eps))
    eqs = equilibria if equilibria is not None else nash_equilibria(game, tol=tol)
    reached = tuple(k for k, e in enumerate(eqs) if sum(e.payoffs) >= best - 10 * eps)
    return SocialOptimum(cells, best, reached)


@dataclass(frozen=True)
class Agreement:
    """How two games on the same methods compare (e.g. the −EI game and the payoff game).

    Attributes
    ----------
    same_equilibria : bool
    only_first, only_second : tuple of (p, q)
        Equilibrium profiles found in one game only.
    same_best_responses : bool
    best_response_differences : tuple of str
        One line per pure opponent strategy whose best-reply sets differ.
    """

    same_equilibria: bool
    only_first: tuple
    only_second: tuple
    same_best_responses: bool
    best_response_differences: tuple[str, ...]

    @property
    def agree(self) -> bool:
        return self.same_equilibria and self.same_best_responses


def _best_replies(M: np.ndarray, eps: float) -> list[set[int]]:
    return [set(np.flatnonzero(M[:, j] >= M[:, j].max() - eps).tolist()) for j in range(M.shape[1])]


def compare_games(
    first: MatrixGame, second: MatrixGame, *, tol: float = 1e-9, **budget: Any
) -> Agreement:
    """Compare equilibria and best responses of two games on the same strategies.

    ``budget`` (``max_seconds``, ``max_vertices``, ``progress``, ``max_bytes``) is passed
    to both enumerations.

    Raises
    ------
    ValueError
        If the games have different shapes or labels.
    """
    if first.shape != second.shape or first.methods != second.methods:
        raise ValueError("games must have the same strategies to be compared")
    e1 = nash_equilibria(first, tol=tol, **budget)
    e2 = nash_equilibria(second, tol=tol, **budget)
    atol = max(tol * 1e4, 1e-6)

    def missing(a, b):
        return tuple((x.p, x.q) for x in unmatched(a, b, atol=atol))

    only1, only2 = missing(e1, e2), missing(e2, e1)
    diffs = []
    for player, (M1, M2, own, other) in enumerate(
        (
            (first.A, second.A, first.methods, first.col_methods),
            (first.B.T, second.B.T, first.col_methods, first.methods),
        )
    ):
        br1 = _best_replies(M1, tol * payoff_span(first.A, first.B))
        br2 = _best_replies(M2, tol * payoff_span(second.A, second.B))
        for j, (s1, s2) in enumerate(zip(br1, br2, strict=True)):
            if s1 != s2:
                who = "row" if player == 0 else "column"
                diffs.append(
                    f"{who} player's best reply to {other[j]}: "
                    f"{sorted(own[i] for i in s1)} vs {sorted(own[i] for i in s2)}"
                )
        if first.is_symmetric and second.is_symmetric:
            break  # the column player's best replies mirror the row player's
    return Agreement(not only1 and not only2, only1, only2, not diffs, tuple(diffs))
