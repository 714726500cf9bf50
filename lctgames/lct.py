"""The reduced LCT matrix game from per-cell mean intervals and costs.

Under Assumption 1 (stationarity), a path repeating the joint choice ``(a, b)`` has
``K(a, b) = T / (I^a(a, b) + I^p(a, b))`` conflict cycles and the extensive-form game
collapses to a matrix game with individual payoffs (thesis eqs. 5.2-5.8, DESIGN.md §4)::

    payoff(a, b) = K(a, b) * (gain(I^p(a, b)) - w * C(a, b))

With ``gain(x) = x`` this equals ``T * (1 - EI(a, b))``, an affine transform of ``-EI``,
so the ``-EI`` game has the same equilibria.  Both games are symmetric: robot payoffs
depend on (own method, opponent method) only, ``B = A.T``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lctgames.ei import CellStats
from lctgames.gains import Gain
from lctgames.games import MatrixGame

__all__ = ["LCTGames", "lct_games"]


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
    cells: CellStats, horizon: float | None = None, gain=None, weight: float | None = None
) -> LCTGames:
    """Build the reduced LCT games from per-cell mean intervals and costs.

    Parameters
    ----------
    cells : CellStats
        Per-cell means (``lctgames.ei.cell_stats``).
    horizon : float, optional
        Task duration ``T``; default: the mean horizon recorded in the log.
    gain : str, dict or Gain, optional
        Gain of the passive interval (see :meth:`lctgames.gains.Gain.from_spec`);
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
    ValueError
        If a cell has no data, the horizon is unknown or not positive, or a cycle has
        zero length.
    """
    empty = cells.empty_cells()
    if empty:
        shown = ", ".join(f"({a}, {b})" for a, b in empty[:6])
        raise ValueError(
            f"no usable events in {len(empty)} joint cell(s): {shown}; a game needs data "
            "for every (method, opponent method) pair"
        )
    T = cells.horizon if horizon is None else float(horizon)
    if not np.isfinite(T) or T <= 0:
        raise ValueError(
            "the horizon T must be a positive number: the log has no 'horizon' column, "
            f"so pass one (got {T})"
        )
    w = cells.weight if weight is None else float(weight)
    g = Gain.from_spec(gain)
    cycle = cells.mean_active + cells.mean_passive
    if np.any(cycle <= 0):
        raise ValueError("a joint cell has a mean cycle of zero length")
    K = T / cycle
    payoff = K * (g(cells.mean_passive) - w * cells.mean_cost)
    neg_ei = -(cells.mean_active + w * cells.mean_cost) / cycle
    meta = {"horizon": T, "gain": str(g), "weight": w}
    return LCTGames(
        payoff=MatrixGame.symmetric(payoff, cells.methods, "LCT payoff game", meta),
        neg_ei=MatrixGame.symmetric(neg_ei, cells.methods, "-EI game", meta),
        K=K,
        horizon=T,
        gain=str(g),
        weight=w,
    )
