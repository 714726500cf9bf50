"""The Effectiveness Index (EI) per event, per method and per joint cell.

``EI = (I^a + w * C^c) / (I^a + I^p)`` (thesis ch. 3, DESIGN.md §2): the rate at which a
robot spends resources on coordination over one conflict cycle; lower is better and the
learning reward is ``-EI``.  Censored events (last conflicts with no known horizon) and
cycles of zero length have no EI; they are counted, never silently averaged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from lctgames.events import EventLog, intervals

__all__ = [
    "event_ei",
    "Summary",
    "summarize",
    "MethodStats",
    "CellStats",
    "method_stats",
    "cell_stats",
]


def _check_weight(weight: float) -> float:
    w = float(weight)
    if not np.isfinite(w) or w < 0:
        raise ValueError(f"cost weight w must be a finite number >= 0, got {weight!r}")
    return w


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
    w = _check_weight(weight)
    iv = intervals(log)
    cycle = iv.active + iv.passive
    with np.errstate(invalid="ignore", divide="ignore"):
        ei = np.where(cycle > 0, (iv.active + w * log.cost) / cycle, np.nan)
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

    def to_dict(self) -> dict:
        def num(x):
            return None if not np.isfinite(x) else float(x)

        return {
            "count": self.count,
            "mean": num(self.mean),
            "std": num(self.std),
            "ci95": [num(self.ci_low), num(self.ci_high)],
        }


def summarize(values, confidence: float = 0.95) -> Summary:
    """Summarise a sample (see :class:`Summary`)."""
    x = np.asarray(values, dtype=float)
    n = x.size
    if n == 0:
        return Summary(0, np.nan, np.nan, -np.inf, np.inf)
    mean = float(x.mean())
    if n < 2:
        return Summary(1, mean, np.nan, -np.inf, np.inf)
    std = float(x.std(ddof=1))
    half = float(stats.t.ppf(0.5 + confidence / 2, n - 1)) * std / np.sqrt(n)
    return Summary(n, mean, std, mean - half, mean + half)


@dataclass(frozen=True)
class MethodStats:
    """EI per method: ``summaries[k]`` for ``methods[k]``, and censored counts."""

    methods: tuple[str, ...]
    summaries: tuple[Summary, ...]
    censored: np.ndarray
    weight: float


def method_stats(log: EventLog, weight: float = 1.0, methods=None) -> MethodStats:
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

    def samples(self, i: int, j: int) -> np.ndarray:
        """Per-event EI values of cell ``(i, j)`` (for resampling rewards)."""
        return self._samples[(i, j)]

    def empty_cells(self) -> list[tuple[str, str]]:
        """Labels of the cells with no usable event."""
        return [(self.methods[i], self.methods[j]) for i, j in np.argwhere(self.count == 0)]

    def to_dict(self) -> dict:
        """Plain-JSON form: a list of cells with their statistics."""

        def num(x):
            return None if not np.isfinite(x) else float(x)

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
                        "mean_active": num(self.mean_active[i, j]),
                        "mean_passive": num(self.mean_passive[i, j]),
                        "mean_cost": num(self.mean_cost[i, j]),
                        "ei_mean": num(self.ei_mean[i, j]),
                        "ei_std": num(self.ei_std[i, j]),
                        "ei_ci95": [num(self.ei_ci_low[i, j]), num(self.ei_ci_high[i, j])],
                        "ei_ratio": num(self.ei_ratio[i, j]),
                        "ei_ratio_ci95": [
                            num(self.ei_ratio_ci_low[i, j]),
                            num(self.ei_ratio_ci_high[i, j]),
                        ],
                    }
                )
        return {
            "weight": self.weight,
            "horizon": num(self.horizon),
            "events_without_opponent_method": self.n_uncelled,
            "cells": cells,
        }


def _ratio_ci(a, p, c, w, confidence=0.95):
    """Delta-method interval for ``(mean a + w mean c) / (mean a + mean p)``."""
    n = a.size
    if n < 2:
        return -np.inf, np.inf
    num = a + w * c
    den = a + p
    r = num.mean() / den.mean()
    # Linearised residuals of the ratio estimator.
    resid = (num - r * den) / den.mean()
    se = resid.std(ddof=1) / np.sqrt(n)
    half = float(stats.t.ppf(0.5 + confidence / 2, n - 1)) * se
    return r - half, r + half


def cell_stats(log: EventLog, weight: float = 1.0, methods=None) -> CellStats:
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
    ValueError
        If the log has no ``opponent_method`` data, or ``methods`` misses a used method.
    """
    w = _check_weight(weight)
    if not log.has("opponent_method"):
        raise ValueError(
            f"{log.source}: joint-cell statistics need the 'opponent_method' column, "
            "which holds no data"
        )
    methods = tuple(methods) if methods is not None else log.methods
    unknown = sorted(set(log.methods) - set(methods))
    if unknown:
        raise ValueError(f"{log.source}: methods {unknown} occur in the data but not in {methods}")
    n = len(methods)
    index = {m: k for k, m in enumerate(methods)}
    iv = intervals(log)
    ei = event_ei(log, w)
    has_cell = log.opponent_method != ""
    own = np.array([index[m] for m in log.method.tolist()], dtype=int)
    opp = np.array([index.get(m, -1) for m in log.opponent_method.tolist()], dtype=int)
    usable = has_cell & ~np.isnan(ei)

    shape = (n, n)
    arrays = {
        k: np.full(shape, np.nan)
        for k in (
            "mean_active",
            "mean_passive",
            "mean_cost",
            "ei_mean",
            "ei_std",
            "ei_ci_low",
            "ei_ci_high",
            "ei_ratio",
            "ei_ratio_ci_low",
            "ei_ratio_ci_high",
        )
    }
    count = np.zeros(shape, dtype=int)
    censored = np.zeros(shape, dtype=int)
    samples = {}
    for i in range(n):
        for j in range(n):
            in_cell = has_cell & (own == i) & (opp == j)
            sel = in_cell & usable
            censored[i, j] = int(np.sum(in_cell & ~usable))
            a, p, c = iv.active[sel], iv.passive[sel], log.cost[sel]
            samples[(i, j)] = ei[sel].copy()
            s = summarize(ei[sel])
            count[i, j] = s.count
            if s.count == 0:
                continue
            arrays["mean_active"][i, j] = a.mean()
            arrays["mean_passive"][i, j] = p.mean()
            arrays["mean_cost"][i, j] = c.mean()
            arrays["ei_mean"][i, j] = s.mean
            arrays["ei_std"][i, j] = s.std
            arrays["ei_ci_low"][i, j] = s.ci_low
            arrays["ei_ci_high"][i, j] = s.ci_high
            arrays["ei_ratio"][i, j] = (a.mean() + w * c.mean()) / (a.mean() + p.mean())
            lo, hi = _ratio_ci(a, p, c, w)
            arrays["ei_ratio_ci_low"][i, j] = lo
            arrays["ei_ratio_ci_high"][i, j] = hi
    horizon = float(np.nanmean(log.horizon)) if log.has("horizon") else np.nan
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
        **arrays,
    )
