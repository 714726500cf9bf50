"""The Effectiveness Index (EI) per event, per method and per joint cell.

``EI = (I^a + w * C^c) / (I^a + I^p)`` (thesis ch. 3; docs/pipeline.md): the rate at which a
robot spends resources on coordination over one conflict cycle; lower is better and the
learning reward is ``-EI``.  Censored events (last conflicts with no known horizon) and
cycles of zero length have no EI; they are counted, never silently averaged.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.io import json_ready
from lctgames.core.numeric import t_half_width, t_interval
from lctgames.core.validation import MAX_MAGNITUDE, check_nonnegative
from lctgames.errors import EventDataError, LctInputError
from lctgames.events.log import EventLog, intervals

__all__ = [
    "event_ei",
    "Summary",
    "summarize",
    "MethodStats",
    "CellStats",
    "method_stats",
    "cell_stats",
]


def event_ei(log: EventLog, weight: float = 1.0) -> np.ndarray:
    """EI of every event, aligned with the log's rows.

    Parameters
    ----------
    log : EventLog
    weight : float
        Cost weight ``w`` (the thesis uses 0.3 for fuel).

    Returns
    -------
    ndarray
        ``(I^a + w C) / (I^a + I^p)``; NaN for censored events and zero-length cycles
        (they have no EI).
    """
    w = check_nonnegative("cost weight w", weight)
    iv = intervals(log)
    cycle = iv.active + iv.passive
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        ei = np.where(cycle > 0, (iv.active + w * log.cost) / cycle, np.nan)
    # a huge weighted cost over a tiny cycle: refuse it here, before means and variances
    # of such values overflow (EI <= MAX_MAGNITUDE keeps every statistic finite)
    big = np.flatnonzero(ei > MAX_MAGNITUDE)
    if big.size:
        i = int(big[0])
        raise EventDataError(
            f"EI = (active + w * cost) / cycle = {ei[i]:g} exceeds {MAX_MAGNITUDE:g} (cost "
            f"weight {w:g}, cost {log.cost[i]:g}, cycle {cycle[i]:g}); use other units or a "
            "smaller weight",
            log.source,
            log.line(i),
            "cost",
        )
    return ei


@dataclass(frozen=True)
class Summary:
    """Count, mean, standard deviation and 95% confidence interval of a sample.

    The interval is Student's t interval for the mean; with fewer than 2 values it is
    the whole real line (``-inf, inf``) and ``std`` is NaN, so no one reads a precision
    the data do not have.
    """

    count: int
    mean: float
    std: float
    ci_low: float
    ci_high: float

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON form (undefined values are None)."""
        return json_ready(
            {
                "count": self.count,
                "mean": self.mean,
                "std": self.std,
                "ci95": [self.ci_low, self.ci_high],
            }
        )


def summarize(
    values: ArrayLike,
    confidence: float = 0.95,
    bounds: tuple[float | None, float | None] = (None, None),
) -> Summary:
    """Summarise a sample (see :class:`Summary`); ``bounds`` are the quantity's known
    bounds, to which the interval is clipped (:func:`lctgames.core.numeric.t_interval`).

    Examples
    --------
    >>> s = summarize([0.2, 0.4, 0.6])
    >>> round(s.mean, 3), round(s.std, 3), s.count
    (0.4, 0.2, 3)
    >>> summarize([0.5]).to_dict()   # one value: no spread, no interval
    {'count': 1, 'mean': 0.5, 'std': None, 'ci95': [None, None]}
    >>> summarize([0, 0, 3], bounds=(0, None)).ci_low   # a count: not below 0
    0.0
    """
    x = np.asarray(values, dtype=float)
    n = x.size
    if n == 0:
        return Summary(0, np.nan, np.nan, -np.inf, np.inf)
    mean = float(x.mean())
    if n < 2:
        return Summary(1, mean, np.nan, -np.inf, np.inf)
    std = float(x.std(ddof=1))
    low, high = t_interval(mean, std, n, confidence, bounds)
    return Summary(n, mean, std, float(low), float(high))


@dataclass(frozen=True)
class MethodStats:
    """EI per method: ``summaries[k]`` for ``methods[k]``, and censored counts."""

    methods: tuple[str, ...]
    summaries: tuple[Summary, ...]
    censored: np.ndarray
    weight: float


def method_stats(
    log: EventLog, weight: float = 1.0, methods: Sequence[str] | None = None
) -> MethodStats:
    """Summarise EI per own method (count, mean, std, 95% CI; censored counted apart)."""
    methods = tuple(methods) if methods is not None else log.methods
    ei = event_ei(log, weight)
    ok = ~np.isnan(ei)
    summaries, censored = [], []
    for m in methods:
        sel = log.method == m
        summaries.append(summarize(ei[sel & ok]))
        censored.append(int(np.sum(sel & ~ok)))
    return MethodStats(methods, tuple(summaries), np.array(censored), float(weight))


@dataclass(frozen=True)
class CellStats:
    """Per joint cell (own method ``i`` x opponent method ``j``) statistics.

    Every array has shape ``(n, n)``, indexed ``[own, opponent]``.

    Attributes
    ----------
    methods : tuple of str
    count : number of usable (uncensored) events in the cell
    censored : number of censored events in the cell
    mean_active, mean_passive, mean_cost : means of ``I^a``, ``I^p`` and ``C`` over usable events
    ei_mean, ei_std, ei_ci_low, ei_ci_high : per-event EI summary (mean of ratios)
    ei_ratio : EI of the cell means, ``(mean I^a + w mean C) / (mean I^a + mean I^p)`` —
        the value the reduced matrix game uses
    ei_ratio_ci_low, ei_ratio_ci_high : 95% delta-method interval for ``ei_ratio``
    weight : cost weight ``w``
    horizon : mean trial horizon of the log (NaN when unknown)
    n_uncelled : events with no ``opponent_method`` (not in any cell)
    source : the event log's source (file name), for error messages about the cells
    """

    methods: tuple[str, ...]
    count: np.ndarray
    censored: np.ndarray
    mean_active: np.ndarray
    mean_passive: np.ndarray
    mean_cost: np.ndarray
    ei_mean: np.ndarray
    ei_std: np.ndarray
    ei_ci_low: np.ndarray
    ei_ci_high: np.ndarray
    ei_ratio: np.ndarray
    ei_ratio_ci_low: np.ndarray
    ei_ratio_ci_high: np.ndarray
    weight: float
    horizon: float
    n_uncelled: int
    _samples: dict
    source: str = "<events>"

    def samples(self, i: int, j: int) -> np.ndarray:
        """Per-event EI values of cell ``(i, j)`` (for resampling rewards)."""
        return self._samples[(i, j)]

    def empty_cells(self) -> list[tuple[str, str]]:
        """Labels of the cells with no usable event."""
        return [(self.methods[i], self.methods[j]) for i, j in np.argwhere(self.count == 0)]

    def to_dict(self) -> dict[str, Any]:
        """Plain-JSON form: a list of cells with their statistics (undefined values None)."""
        cells = []
        n = len(self.methods)
        for i in range(n):
            for j in range(n):
                cells.append(
                    {
                        "method": self.methods[i],
                        "opponent_method": self.methods[j],
                        "count": int(self.count[i, j]),
                        "censored": int(self.censored[i, j]),
                        "mean_active": self.mean_active[i, j],
                        "mean_passive": self.mean_passive[i, j],
                        "mean_cost": self.mean_cost[i, j],
                        "ei_mean": self.ei_mean[i, j],
                        "ei_std": self.ei_std[i, j],
                        "ei_ci95": [self.ei_ci_low[i, j], self.ei_ci_high[i, j]],
                        "ei_ratio": self.ei_ratio[i, j],
                        "ei_ratio_ci95": [self.ei_ratio_ci_low[i, j], self.ei_ratio_ci_high[i, j]],
                    }
                )
        return json_ready(
            {
                "weight": self.weight,
                "horizon": self.horizon,
                "events_without_opponent_method": self.n_uncelled,
                "cells": cells,
            }
        )


def cell_stats(
    log: EventLog, weight: float = 1.0, methods: Sequence[str] | None = None
) -> CellStats:
    """Aggregate intervals, costs and EI per joint cell (own method x opponent method).

    Parameters
    ----------
    log : EventLog
        Needs the ``opponent_method`` column; rows without it belong to no cell and are
        counted in ``n_uncelled``.
    weight : float
        Cost weight ``w``.
    methods : sequence of str, optional
        The methods (and their order) to tabulate; default ``log.methods``.

    Returns
    -------
    CellStats

    Raises
    ------
    LctInputError
        If the log has no ``opponent_method`` data, ``methods`` misses a used method or
        the weight is not a finite number >= 0.
    """
    w = check_nonnegative("cost weight w", weight)
    if not log.has("opponent_method"):
        raise LctInputError(
            f"{log.source}: joint-cell statistics need the 'opponent_method' column, "
            "which holds no data"
        )
    methods = tuple(methods) if methods is not None else log.methods
    unknown = sorted(set(log.methods) - set(methods))
    if unknown:
        raise LctInputError(
            f"{log.source}: methods {unknown} occur in the data but not in {methods}"
        )
    n = len(methods)
    iv = intervals(log)
    ei = event_ei(log, w)
    own = log.index("method", methods)
    opp = log.index("opponent_method", methods)  # -1 where unknown
    has_cell = opp >= 0
    usable = has_cell & ~np.isnan(ei)
    cell = own * n + opp
    ncell = n * n

    def per_cell(values, rows):
        return np.bincount(cell[rows], weights=values[rows], minlength=ncell)

    censored = np.bincount(cell[has_cell & ~usable], minlength=ncell).reshape(n, n)
    cnt = np.bincount(cell[usable], minlength=ncell).astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_a = per_cell(iv.active, usable) / cnt
        mean_p = per_cell(iv.passive, usable) / cnt
        mean_c = per_cell(log.cost, usable) / cnt
        ei_mean = per_cell(ei, usable) / cnt
        dev = np.zeros(len(log))
        dev[usable] = ei[usable] - ei_mean[cell[usable]]
        ei_std = np.sqrt(per_cell(dev**2, usable) / (cnt - 1))
        ratio = (mean_a + w * mean_c) / (mean_a + mean_p)
        # Delta method for the ratio of means: residuals (num - r den) / mean den.
        resid = np.zeros(len(log))
        u = usable
        resid[u] = (
            iv.active[u] + w * log.cost[u] - ratio[cell[u]] * (iv.active[u] + iv.passive[u])
        ) / (mean_a + mean_p)[cell[u]]
        ratio_sd = np.sqrt(per_cell(resid**2, usable) / (cnt - 1))
        ei_half = t_half_width(ei_std, cnt)
        ratio_half = t_half_width(ratio_sd, cnt)
    few = cnt < 2  # no interval from fewer than two values
    ei_half[few] = np.inf
    ratio_half[few] = np.inf
    ei_std[few] = np.nan
    empty = cnt == 0
    arrays = {
        "mean_active": mean_a,
        "mean_passive": mean_p,
        "mean_cost": mean_c,
        "ei_mean": ei_mean,
        "ei_std": ei_std,
        "ei_ci_low": ei_mean - ei_half,
        "ei_ci_high": ei_mean + ei_half,
        "ei_ratio": ratio,
        "ei_ratio_ci_low": ratio - ratio_half,
        "ei_ratio_ci_high": ratio + ratio_half,
    }
    for k, v in arrays.items():
        v = np.where(empty, np.nan, v).reshape(n, n)
        arrays[k] = v
    count = cnt.astype(int).reshape(n, n)
    rows = np.flatnonzero(usable)
    key = cell[rows].astype(np.uint16) if ncell < 2**16 else cell[rows]  # radix sort
    rows = rows[np.argsort(key, kind="stable")]
    bounds = np.searchsorted(cell[rows], np.arange(ncell + 1))
    samples = {(c // n, c % n): ei[rows[bounds[c] : bounds[c + 1]]] for c in range(ncell)}
    horizon = np.nan
    if log.has("horizon"):
        h = log.horizon[np.isfinite(log.horizon)]
        # one horizon for all trials is kept exactly (a mean may round it up)
        horizon = float(h[0]) if np.all(h == h[0]) else float(np.mean(h))
    for arr in (*arrays.values(), count, censored):
        arr.setflags(write=False)
    return CellStats(
        methods=methods,
        count=count,
        censored=censored,
        weight=w,
        horizon=horizon,
        n_uncelled=int(np.sum(~has_cell)),
        _samples=samples,
        source=log.source,
        **arrays,
    )
