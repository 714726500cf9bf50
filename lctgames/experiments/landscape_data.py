"""What one run of a world at a fixed mix measured: EI moments per trial, method and cell.

A landscape point (:mod:`lctgames.experiments.landscape`) runs a world whose robots draw
their coordination method from a fixed mix at every conflict and reduces its event log
to sums, per trial, of each event's two EI parts ``u = I^a / (I^a + I^p)`` and
``v = C / (I^a + I^p)`` (so that ``EI = u + w v`` for any cost weight ``w``), their
squares and products, and, per joint cell, the sums of active time, cost and cycle
length (the ratio estimator of ``lctgames build``).  Records hold no weight: the analysis
applies it, and the same runs serve every ``w`` (docs/ei-estimators.md explains the two
estimators).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lctgames.core.numeric import t_half_width
from lctgames.events import EventLog, intervals

__all__ = ["MOMENTS", "CELL_SUMS", "SAMPLES", "PointMoments", "point_moments"]

#: Per-event sums kept per trial and method (and per trial and cell).
MOMENTS = ("n", "u", "v", "uu", "vv", "uv")
#: Per-cell sums of the ratio estimator.
CELL_SUMS = ("active", "cost", "cycle")


@dataclass(frozen=True, eq=False)
class PointMoments:
    """EI moments of one fixed-mix run.

    Attributes
    ----------
    methods : tuple of str
    method : ndarray (T, M, 6)
        Per trial and method, the sums :data:`MOMENTS` over its uncensored events.
    cell : ndarray (T, M, M, 6)
        The same per joint cell (own method, opponent's method).
    cell_sums : ndarray (T, M, M, 3)
        Per trial and cell, the sums :data:`CELL_SUMS`.
    censored : int
        Events without a passive interval (kept out).
    samples : ndarray (M, K, 2)
        ``K`` of each method's events drawn with replacement, as their ``(u, v)`` (NaN
        where the method had no event): the shape of the reward distribution, for the
        learners' predicted landing.
    """

    methods: tuple[str, ...]
    method: np.ndarray
    cell: np.ndarray
    cell_sums: np.ndarray
    censored: int
    samples: np.ndarray

    def to_dict(self) -> dict:
        return {
            "methods": list(self.methods),
            "method": self.method.tolist(),
            "cell": self.cell.tolist(),
            "cell_sums": self.cell_sums.tolist(),
            "censored": self.censored,
            "samples": np.round(self.samples, 6).tolist(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> PointMoments:
        return cls(
            tuple(d["methods"]),
            np.asarray(d["method"], dtype=float),
            np.asarray(d["cell"], dtype=float),
            np.asarray(d["cell_sums"], dtype=float),
            int(d["censored"]),
            np.asarray(d["samples"], dtype=float),
        )

    # -- the statistics at a weight ------------------------------------------------------

    def method_means(self, weight: float) -> tuple[np.ndarray, np.ndarray]:
        """Per trial and method, the mean −EI of its events and their count (T, M); NaN
        where a method had no event."""
        return _neg_means(self.method, weight)

    def pooled(self, weight: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per method over all trials: mean −EI, the per-event standard deviation and the
        count (M,)."""
        return _pooled(self.method.sum(axis=0), weight)

    def cell_table(self, weight: float) -> dict[str, np.ndarray]:
        """Per joint cell over all trials: the per-event mean EI with its 95% t-interval,
        the ratio estimator ``(sum I^a + w sum C) / sum (I^a + I^p)`` (the −EI game of
        ``lctgames build`` is its negative) and the count; NaN where a cell is empty."""
        mean, sd, n = _pooled(self.cell.sum(axis=0), weight)
        half = t_half_width(sd, n)
        s = self.cell_sums.sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            ratio = np.where(s[..., 2] > 0, (s[..., 0] + weight * s[..., 1]) / s[..., 2], np.nan)
        ei = -mean
        return {
            "ei_mean": ei,
            "ei_ci_low": ei - half,
            "ei_ci_high": ei + half,
            "ei_ratio": ratio,
            "count": n,
        }

    def deviations(self, weight: float) -> np.ndarray:
        """Each sampled event's payoff −EI minus the samples' mean, shape (M, K) (NaN rows
        for methods without events): the shape of the reward distribution, centred so
        that its mean comes from the fit alone (a sample's own mean is off by its
        sampling error, and learners comparing close payoffs feel that)."""
        pay = -(self.samples[..., 0] + weight * self.samples[..., 1])
        with np.errstate(invalid="ignore"):
            return pay - np.mean(pay, axis=1, keepdims=True)

    def realised(self) -> np.ndarray:
        """The shares of the methods among the conflicts (uncensored events)."""
        n = self.method[..., 0].sum(axis=0)
        return n / n.sum() if n.sum() > 0 else np.full(len(self.methods), np.nan)


def _neg_means(S: np.ndarray, weight: float) -> tuple[np.ndarray, np.ndarray]:
    n = S[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, -(S[..., 1] + weight * S[..., 2]) / n, np.nan)
    return mean, n


def _pooled(S: np.ndarray, weight: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    mean, n = _neg_means(S, weight)
    w = weight
    sq = S[..., 3] + 2 * w * S[..., 5] + w * w * S[..., 4]  # sum of EI^2
    with np.errstate(invalid="ignore", divide="ignore"):
        var = np.where(n > 1, (sq - n * mean**2) / (n - 1), np.nan)
    return mean, np.sqrt(np.maximum(var, 0.0)), n


#: Events kept per method as the shape of its reward distribution.
SAMPLES = 500


def point_moments(
    log: EventLog,
    methods: tuple[str, ...],
    trials: int,
    rng: np.random.Generator,
    samples: int = SAMPLES,
) -> PointMoments:
    """Reduce a fixed-mix run's event log to its EI moments.

    Parameters
    ----------
    log : EventLog
        The run's conflicts (with ``opponent_method``; rows without one count for their
        method but no cell).
    methods : tuple of str
        The methods, in the landscape's order.
    trials : int
        Trials of the run (its trial labels are ``0 .. trials - 1``; a trial without
        conflicts has zero sums).
    rng : Generator
        Draws the events kept as :attr:`PointMoments.samples`.
    samples : int
        How many per method.
    """
    m = len(methods)
    iv = intervals(log)
    cycle = iv.active + iv.passive
    ok = ~iv.censored & (cycle > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(ok, iv.active / cycle, 0.0)
        v = np.where(ok, log.cost / cycle, 0.0)
    trial = log.index("trial", [str(t) for t in range(trials)])
    own = log.index("method", methods)
    opp = (
        log.index("opponent_method", methods)
        if log.has("opponent_method")
        else np.full(len(log), -1)
    )
    parts = np.stack([ok.astype(float), u, v, u * u, v * v, u * v], axis=1)
    keep = ok & (trial >= 0) & (own >= 0)
    method = np.zeros((trials * m, len(MOMENTS)))
    np.add.at(method, trial[keep] * m + own[keep], parts[keep])
    celled = keep & (opp >= 0)
    idx = (trial * m + own) * m + opp
    cell = np.zeros((trials * m * m, len(MOMENTS)))
    np.add.at(cell, idx[celled], parts[celled])
    sums = np.stack([iv.active, log.cost, cycle], axis=1)
    cell_sums = np.zeros((trials * m * m, len(CELL_SUMS)))
    np.add.at(cell_sums, idx[celled], np.where(celled[:, None], sums, 0.0)[celled])
    kept = np.full((m, samples, 2), np.nan)
    for i in range(m):
        rows = np.flatnonzero(keep & (own == i))
        if rows.size:
            pick = rows[rng.integers(0, rows.size, size=samples)]
            kept[i] = np.stack([u[pick], v[pick]], axis=1)
    return PointMoments(
        tuple(methods),
        method.reshape(trials, m, len(MOMENTS)),
        cell.reshape(trials, m, m, len(MOMENTS)),
        cell_sums.reshape(trials, m, m, len(CELL_SUMS)),
        int(iv.censored.sum()),
        kept,
    )
