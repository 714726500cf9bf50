"""The reduced LCT matrix game from per-cell mean intervals and costs.

Under Assumption 1 (stationarity), a path repeating the joint choice ``(a, b)`` has
``K(a, b) = T / (I^a(a, b) + I^p(a, b))`` conflict cycles and the extensive-form game
collapses to a matrix game with individual payoffs (thesis eqs. 5.2-5.8; docs/pipeline.md)::

    payoff(a, b) = K(a, b) * (gain(I^p(a, b)) - w * C(a, b))

With ``gain(x) = x`` this equals ``T * (1 - EI(a, b))``, an affine transform of ``-EI``,
so the ``-EI`` game has the same equilibria.  Both games are symmetric: robot payoffs
depend on (own method, opponent method) only, ``B = A.T``.

:func:`reduced_payoff` is that formula, the one place it is written: the games of
measured cells here, the Assumption-1 game of a cycle model
(:func:`lctgames.extensive.reduction.assumption1_game`), the symbolic tables and the
sweep tasks all call it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import MAX_MAGNITUDE, check_nonnegative, check_positive
from lctgames.errors import LctInputError
from lctgames.events.ei import CellStats
from lctgames.games.gains import Gain
from lctgames.games.matrix import MatrixGame

__all__ = ["LCTGames", "lct_games", "reduced_payoff"]


def reduced_payoff(
    horizon: float,
    cycle: ArrayLike,
    passive: ArrayLike,
    cost: ArrayLike,
    *,
    gain: Gain | dict | str | Callable[[np.ndarray], np.ndarray] | None = None,
    weight: float = 1.0,
    gain_scale: ArrayLike = 1.0,
) -> np.ndarray:
    """The Assumption-1 payoff ``K · (s · gain(I^p) − w · C)`` with ``K = T / L``.

    Parameters
    ----------
    horizon : float
        Task duration ``T``.
    cycle : array_like
        Cycle length ``L = I^a + I^p`` of each cell (> 0).
    passive, cost : array_like
        Passive time ``I^p`` and non-time cost ``C`` of each cell; everything broadcasts.
    gain : Gain, dict, str or callable, optional
        Gain of passive time (default ``gain(x) = x``); a callable must be vectorized.
    weight : float
        Cost weight ``w``.
    gain_scale : array_like
        Multiplier ``s`` of the gain (a cycle model's per-conflict scale; default 1).

    Returns
    -------
    ndarray
        ``K · u`` per cell; with ``T = 1`` it is the payoff rate ``u / L``.

    Examples
    --------
    >>> reduced_payoff(60.0, [[10.0, 12.0]], [[8.0, 9.0]], [[1.0, 0.0]]).tolist()
    [[42.0, 45.0]]

    References
    ----------
    thesis §5.2, eqs. 5.2–5.8.
    """
    g = gain if callable(gain) else Gain.from_spec(gain)
    u = np.asarray(gain_scale, dtype=float) * np.asarray(g(np.asarray(passive, dtype=float)))
    return horizon / np.asarray(cycle, dtype=float) * (u - weight * np.asarray(cost, dtype=float))


@dataclass(frozen=True)
class LCTGames:
    """The true-payoff game, the −EI game and the cycle counts of one data set."""

    payoff: MatrixGame
    neg_ei: MatrixGame
    K: np.ndarray
    horizon: float
    gain: str
    weight: float


def lct_games(
    cells: CellStats,
    horizon: float | None = None,
    gain: Gain | dict[str, Any] | str | None = None,
    weight: float | None = None,
) -> LCTGames:
    """Build the reduced LCT games from per-cell mean intervals and costs.

    Parameters
    ----------
    cells : CellStats
        Per-cell means (``lctgames.events.ei.cell_stats``).
    horizon : float, optional
        Task duration ``T``; default: the mean horizon recorded in the log.
    gain : str, dict or Gain, optional
        Gain of the passive interval (see :meth:`lctgames.games.gains.Gain.from_spec`);
        identity by default.
    weight : float, optional
        Cost weight ``w``; default: the weight the cells were computed with.

    Returns
    -------
    LCTGames
        ``payoff`` with ``A = K * (gain(I^p) - w C)``, ``neg_ei`` with
        ``A = -(I^a + w C) / (I^a + I^p)`` from the cell means, both symmetric.

    Raises
    ------
    LctInputError
        If a cell has no data, the horizon is unknown or not positive, or a cycle has
        zero length; the message names the cells' source (the event log).
    """
    src = getattr(cells, "source", "<cells>")
    empty = cells.empty_cells()
    if empty:
        shown = ", ".join(f"({a}, {b})" for a, b in empty[:6])
        raise LctInputError(
            f"{src}: no usable events in {len(empty)} joint cell(s): {shown}; a game needs "
            "data for every (method, opponent method) pair"
        )
    if horizon is None:
        if not (np.isfinite(cells.horizon) and cells.horizon > 0):
            raise LctInputError(
                f"{src}: the horizon T must be a positive number: the log has no 'horizon' "
                f"column, so pass one (got {cells.horizon})"
            )
        T = float(cells.horizon)
    else:
        T = check_positive("the horizon T", horizon)
    w = cells.weight if weight is None else check_nonnegative("cost weight w", weight)
    g = Gain.from_spec(gain)
    cycle = cells.mean_active + cells.mean_passive
    if np.any(cycle <= 0):
        a, b = (cells.methods[int(i)] for i in np.argwhere(cycle <= 0)[0])
        raise LctInputError(f"{src}: joint cell ({a}, {b}) has a mean cycle of zero length")
    with np.errstate(over="ignore", invalid="ignore"):  # checked just below
        K = T / cycle
        payoff = reduced_payoff(T, cycle, cells.mean_passive, cells.mean_cost, gain=g, weight=w)
        neg_ei = -(cells.mean_active + w * cells.mean_cost) / cycle
    for what, values in (("cycle count K = T / cycle", K), ("payoff K * (gain - w C)", payoff)):
        bad = ~(np.abs(values) <= MAX_MAGNITUDE)
        if bad.any():
            a, b = (cells.methods[int(i)] for i in np.argwhere(bad)[0])
            raise LctInputError(
                f"{src}: joint cell ({a}, {b}): the {what} exceeds {MAX_MAGNITUDE:g} (horizon "
                f"{T:g}, mean cycle {cycle[np.argwhere(bad)[0][0], np.argwhere(bad)[0][1]]:g}); "
                "the log's times or costs span too many orders of magnitude"
            )
    meta = {"horizon": T, "gain": str(g), "weight": w}
    return LCTGames(
        payoff=MatrixGame.symmetric(payoff, cells.methods, "LCT payoff game", meta),
        neg_ei=MatrixGame.symmetric(neg_ei, cells.methods, "-EI game", meta),
        K=K,
        horizon=T,
        gain=str(g),
        weight=w,
    )
