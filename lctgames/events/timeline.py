"""Active and passive intervals of each event, and censoring, from the column arrays.

``I^a = resolved - start`` and ``I^p = next start - resolved`` per robot and trial
(thesis ch. 3; docs/pipeline.md §1).  :class:`Intervals` holds them; :func:`passive_times`
derives the passive intervals from the rows sorted by (trial, robot, start).  The
validation (:mod:`lctgames.events.checks`) derives them on the way from its own sorted
arrays; :func:`lctgames.events.intervals` returns them for a log (and computes them here
for a log whose horizon was set from outside by :func:`lctgames.events.with_horizon`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Intervals"]


@dataclass(frozen=True)
class Intervals:
    """Active and passive intervals of each event (aligned with the log's rows).

    Attributes
    ----------
    active : ndarray
        ``I^a = resolved - start``.
    passive : ndarray
        ``I^p = next start - resolved``; for a robot's last conflict, ``horizon - resolved``
        when the trial's horizon is known (from any of its rows), else NaN (and
        ``censored`` is true).
    censored : ndarray of bool
        Last conflicts with no known horizon: kept out of EI.
    """

    active: np.ndarray
    passive: np.ndarray
    censored: np.ndarray

    @property
    def n_censored(self) -> int:
        """Number of censored events."""
        return int(self.censored.sum())


def make_intervals(active: np.ndarray, passive: np.ndarray) -> Intervals:
    """Read-only :class:`Intervals` of these arrays; censored where ``passive`` is NaN."""
    censored = np.isnan(passive)
    for arr in (active, passive, censored):
        arr.setflags(write=False)
    return Intervals(active, passive, censored)


def passive_times(
    trial: np.ndarray,
    robot: np.ndarray,
    order: np.ndarray,
    start: np.ndarray,
    resolved: np.ndarray,
    horizon: np.ndarray,
) -> np.ndarray:
    """Passive interval of every row: the robot's next start, or for its last conflict
    the trial's horizon (from any row giving it; NaN when none does), minus ``resolved``.

    Parameters
    ----------
    trial, robot : ndarray of int
        Codes of each row's trial and robot (``trial`` codes index ``0 .. max``).
    order : ndarray of int
        Row indices sorted by (trial, robot, start), as a valid log's
        :attr:`~lctgames.events.EventLog.order`.
    start, resolved, horizon : ndarray of float
        ``horizon`` is NaN where unknown.

    Returns
    -------
    ndarray
        Aligned with the rows.
    """
    n = len(start)
    passive = np.empty(n)
    if n:
        h_trial = np.full(int(trial.max()) + 1, -np.inf)
        np.fmax.at(h_trial, trial, horizon)  # the trial's horizon, from any row giving it
        h_trial[~np.isfinite(h_trial)] = np.nan
        rc = robot[order]
        t = trial[order]
        nxt = np.empty(n)
        nxt[:-1] = start[order][1:]
        last = np.ones(n, dtype=bool)
        last[:-1] = (t[1:] != t[:-1]) | (rc[1:] != rc[:-1])
        nxt[last] = h_trial[t[last]]
        passive[order] = nxt - resolved[order]
    return passive
