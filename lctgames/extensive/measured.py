"""The cycle model of a measured event log, held against the log's own game and its data.

An event log gives two K·u games, and they are not the same:

- the log's **payoff game** (:func:`lctgames.games.lct.lct_games`: ``lctgames build``,
  ``lctgames equilibria LOG --game payoff``) gives each robot its *own* mean cycle: robot
  ``r`` with the joint choice ``(α, β)`` earns ``T / L_r(α, β) · u_r(α, β)``;
- the **cycle model** (:func:`lctgames.extensive.cycle_model.model_from_cells`:
  ``lctgames tree LOG``) lets both robots of a joint choice share *one* cycle, as the
  tree needs (thesis §5.1: the two robots enter every conflict together), the mean of
  their two measured cycles, and each robot's passive time becomes that cycle minus its
  active time.

In a log of more than two robots the two robots of a conflict go on to different next
conflicts, so their cycles differ and the two games differ with them:
:func:`reconciliation_gap` says by how much.  :func:`equilibrium_uncertainty` measures how
far the equilibria of the model's K·u move when the log's events are resampled: the
yardstick :func:`lctgames.extensive.reduction.reduction_check` judges a shift of the
equilibria against.

References
----------
thesis §5.1–5.2; docs/tree-horizon.md (reading ``lctgames tree`` on a log).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lctgames.core.validation import generator
from lctgames.equilibria.nash import EquilibriumSet, nash_equilibria
from lctgames.errors import LctInputError
from lctgames.events import CellStats, EventLog
from lctgames.extensive.cycle_model import CycleModel, GainLike, joint_cells, model_from_cells
from lctgames.extensive.reduction import assumption1_game, equilibrium_shift
from lctgames.games.gains import Gain
from lctgames.games.lct import lct_games
from lctgames.games.matrix import MatrixGame

__all__ = [
    "ReconciliationGap",
    "reconciliation_gap",
    "EquilibriumUncertainty",
    "equilibrium_uncertainty",
]


@dataclass(frozen=True, eq=False)
class ReconciliationGap:
    """The log's payoff game against the K·u of its cycle model (:func:`reconciliation_gap`).

    Attributes
    ----------
    measured : MatrixGame
        The log's payoff game (each robot's own mean cycle).
    model_game : MatrixGame
        The cycle model's K·u (one shared cycle per joint choice).
    cycle_adjustment : float
        Largest change of a passive time made by sharing the cycle.
    max_abs_difference, relative_difference : float
        Largest ``|model − measured|`` over cells and robots, and that over the largest
        ``|payoff|`` of the measured game.
    """

    measured: MatrixGame
    model_game: MatrixGame
    cycle_adjustment: float
    max_abs_difference: float
    relative_difference: float

    @property
    def differs(self) -> bool:
        """Do the two games differ beyond rounding."""
        return self.relative_difference > 1e-9

    def symmetric_equilibria(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """The symmetric equilibrium strategies of the measured game and of the model's."""
        return tuple(  # type: ignore[return-value]
            [e.p for e in nash_equilibria(g).equilibria if e.symmetric]
            for g in (self.measured, self.model_game)
        )

    def to_dict(self) -> dict:
        """Plain-JSON form (without the games' equilibria)."""
        return {
            "cycle_adjustment": self.cycle_adjustment,
            "max_abs_difference": self.max_abs_difference,
            "relative_difference": self.relative_difference,
            "measured_A": self.measured.A.tolist(),
            "model_A": self.model_game.A.tolist(),
        }


def reconciliation_gap(
    cells: CellStats,
    horizon: float,
    gain: Gain | dict | str | None = None,
    weight: float | None = None,
) -> ReconciliationGap:
    """How the K·u of the log's cycle model differs from the log's payoff game.

    Parameters
    ----------
    cells : CellStats
        Per-cell means of the log (:func:`lctgames.events.cell_stats`).
    horizon : float
        Task duration ``T`` of both games (the difference scales with it; the
        equilibria do not depend on it).
    gain : Gain, dict or str, optional
        Gain of passive time (default identity), for both games.
    weight : float, optional
        Cost weight ``w`` (default: the cells').

    Returns
    -------
    ReconciliationGap

    Examples
    --------
    Two robots whose passive times disagree in one joint choice: in trial 0, robot a
    (method x) waits 5 time units between its conflicts with b (method y), b only 4;
    trials 1 and 2 give the cells (x, x) and (y, y), where both robots agree:

    >>> from lctgames.events import EventLog, cell_stats
    >>> log = EventLog(trial=[0] * 4 + [1] * 4 + [2] * 4, robot=["a", "b"] * 6,
    ...                start=[0, 2, 6, 8] + [0, 0, 6, 6] * 2,
    ...                resolved=[1, 3, 7, 9] + [1, 1, 7, 7] * 2,
    ...                method=["x", "y"] * 2 + ["x"] * 4 + ["y"] * 4, cost=[0] * 12,
    ...                opponent=["b", "a"] * 6,
    ...                opponent_method=["y", "x"] * 2 + ["x"] * 4 + ["y"] * 4,
    ...                horizon=[12] * 12)
    >>> cells = cell_stats(log)
    >>> cells.mean_passive.tolist()
    [[5.0, 5.0], [4.0, 5.0]]
    >>> gap = reconciliation_gap(cells, 12.0)
    >>> gap.cycle_adjustment, round(gap.relative_difference, 3)
    (0.5, 0.022)
    """
    w = cells.weight if weight is None else weight
    measured = lct_games(cells, horizon=horizon, gain=gain, weight=w).payoff
    model = model_from_cells(cells, gain, w)
    game = assumption1_game(model, horizon)
    diff = max(float(np.abs(game.A - measured.A).max()), float(np.abs(game.B - measured.B).max()))
    scale = max(float(np.abs(measured.A).max()), float(np.abs(measured.B).max()))
    return ReconciliationGap(
        measured=measured,
        model_game=game,
        cycle_adjustment=model.cycle_adjustment,
        max_abs_difference=diff,
        relative_difference=diff / scale if scale > 0 else diff,
    )


@dataclass(frozen=True)
class EquilibriumUncertainty:
    """How far the equilibria of a log's K·u move under resampling of its events
    (:func:`equilibrium_uncertainty`).

    Attributes
    ----------
    shift : float
        The ``confidence`` quantile, over the resamples whose equilibria have the same
        supports, of the largest TV distance between an equilibrium of the full log and
        its pair in the resample (:func:`lctgames.extensive.reduction.equilibrium_shift`);
        NaN when no resample has the same supports.
    other_structure : float
        Share of the resamples whose equilibria have other supports.
    resamples : int
    confidence : float
    """

    shift: float
    other_structure: float
    resamples: int
    confidence: float

    def basis(self) -> str:
        """What the shift is, in words (for :func:`reduction_check`'s report)."""
        same = self.resamples - round(self.other_structure * self.resamples)
        text = (
            f"the {self.confidence:.0%} sampling uncertainty of K*u's equilibria (over the "
            f"{same} of {self.resamples} resamples of the log's events with the same supports"
        )
        if self.other_structure > 1 - self.confidence:
            text += (
                f"; {self.other_structure:.0%} have other supports, so the data do not pin "
                "the supports down"
            )
        return text + ")"

    def to_dict(self) -> dict:
        return {
            "shift": self.shift,
            "other_structure": self.other_structure,
            "resamples": self.resamples,
            "confidence": self.confidence,
        }


def equilibrium_uncertainty(
    log: EventLog,
    equilibria: EquilibriumSet,
    *,
    horizon: float,
    gain: GainLike = None,
    weight: float = 1.0,
    resamples: int = 200,
    confidence: float = 0.95,
    seed=0,
) -> EquilibriumUncertainty:
    """How far the equilibria of the log's K·u move under resampling of its events.

    Each resample draws, within every joint cell, as many usable events as the cell has
    (with replacement), builds the cycle model of their means
    (:func:`~lctgames.extensive.cycle_model.model_from_cells`' rule) and its K·u, and
    compares its equilibria with ``equilibria`` (those of the full log's K·u) by
    :func:`~lctgames.extensive.reduction.equilibrium_shift`.  A shift of the equilibria
    smaller than the ``confidence`` quantile of those shifts is within what the data can
    tell.  The quantile is taken over the resamples whose equilibria have the same
    supports as ``equilibria`` (the only ones a shift of the same supports is compared
    with): a resample with other supports measures how far apart two different sets are,
    up to a TV distance of 1, which would make the tolerance vacuous.  Their share is
    :attr:`EquilibriumUncertainty.other_structure`; with none of the same supports there
    is no tolerance (``shift`` NaN).

    Parameters
    ----------
    log : EventLog
        With ``opponent_method`` (joint cells), every cell with usable events.
    equilibria : EquilibriumSet
        The equilibria of the K·u of the full log's cycle model.
    horizon : float
        ``T`` of K·u (the equilibria do not depend on it).
    gain, weight
        As for the model.
    resamples : int
        Bootstrap resamples (default 200).
    confidence : float
        Quantile reported (default 0.95).
    seed : int or Generator
        For the resampling.

    Returns
    -------
    EquilibriumUncertainty
    """
    base = _cell_events(log)
    rng = generator(seed)
    shifts = np.zeros(resamples)
    other_mask = np.zeros(resamples, dtype=bool)
    for b, (act, pas, cst) in enumerate(_resampled_means(base, resamples, rng)):
        model = CycleModel.symmetric(
            base.methods, act, pas, cst, gain=gain, weight=weight, cycle="mean"
        )
        kept, shifts[b] = equilibrium_shift(
            equilibria, nash_equilibria(assumption1_game(model, horizon))
        )
        other_mask[b] = not kept
    other = int(other_mask.sum())
    same = shifts[~other_mask]  # the resamples whose equilibria keep their supports
    shift = float(np.quantile(same, confidence)) if same.size else float("nan")
    return EquilibriumUncertainty(shift, other / resamples, resamples, confidence)


@dataclass(frozen=True)
class _CellEvents:
    """The usable events of each joint cell: ``values[k]`` holds the active, passive and
    cost of cell ``cells[k]`` (shape (3, count))."""

    methods: tuple[str, ...]
    cells: list[tuple[int, int]]
    values: list[np.ndarray]


def _cell_events(log: EventLog) -> _CellEvents:
    """The active and passive times and costs of the usable (uncensored, celled) events
    of every joint cell, in the order :func:`lctgames.events.cell_stats` tabulates."""
    methods = log.methods
    n = len(methods)
    own, opp, iv, usable = joint_cells(log, methods)
    data = np.vstack([np.asarray(v, dtype=float) for v in (iv.active, iv.passive, log.cost)])
    cells, values = [], []
    for i in range(n):
        for j in range(n):
            rows = np.flatnonzero(usable & (own == i) & (opp == j))
            if rows.size == 0:
                raise LctInputError(
                    f"{log.source}: cell ({methods[i]}, {methods[j]}) has no usable events "
                    "to resample"
                )
            cells.append((i, j))
            values.append(data[:, rows])
    return _CellEvents(methods, cells, values)


#: Resampled events drawn at a time (per cell and block of resamples), to bound memory.
_BLOCK = 2_000_000


def _resampled_means(base: _CellEvents, resamples: int, rng):
    """Yield ``resamples`` triples of (n, n) tables (active, passive, cost means), each
    from one bootstrap resample of every cell's events."""
    n = len(base.methods)
    out = np.empty((resamples, 3, n, n))
    for (i, j), vals in zip(base.cells, base.values, strict=True):
        c = vals.shape[1]
        block = max(1, _BLOCK // max(c, 1))
        for lo in range(0, resamples, block):
            hi = min(resamples, lo + block)
            idx = rng.integers(0, c, size=(hi - lo, c))
            out[lo:hi, :, i, j] = vals[:, idx].mean(axis=2).T
    for b in range(resamples):
        yield out[b, 0], out[b, 1], out[b, 2]
