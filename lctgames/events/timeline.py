"""Active and passive intervals of each event, censoring, and the task horizon.

:func:`intervals` derives ``I^a = resolved - start`` and ``I^p = next start - resolved``
per robot and trial (thesis ch. 3; docs/pipeline.md §1); :func:`with_horizon` applies a
horizon given from outside (the CLI's ``--horizon``) like a ``horizon`` column.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from lctgames.core.validation import POSITIVE
from lctgames.errors import EventDataError

if TYPE_CHECKING:
    from lctgames.events.log import EventLog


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


def intervals(log: EventLog) -> Intervals:
    """Derive active and passive intervals per robot and trial (docs/pipeline.md).

    Parameters
    ----------
    log : EventLog

    Returns
    -------
    Intervals
        Computed once per log and kept (a log is immutable).
    """
    if log._intervals is not None:
        return log._intervals  # computed while validating, or by an earlier call
    n = len(log)
    start, resolved, horizon = log.start, log.resolved, log.horizon
    passive = np.empty(n)
    if n:
        tc, tl = log.codes("trial")
        h_trial = np.full(len(tl), -np.inf)
        np.fmax.at(h_trial, tc, horizon)  # the trial's horizon, from any row giving it
        h_trial[~np.isfinite(h_trial)] = np.nan
        order = log._order  # sorted by (trial, robot, start) during validation
        rc = log._codes["robot"][order]
        t = tc[order]
        nxt = np.empty(n)
        nxt[:-1] = start[order][1:]
        last = np.ones(n, dtype=bool)
        last[:-1] = (t[1:] != t[:-1]) | (rc[1:] != rc[:-1])
        nxt[last] = h_trial[t[last]]
        passive[order] = nxt - resolved[order]
    log._intervals = _make_intervals(resolved - start, passive)
    return log._intervals


def _make_intervals(active: np.ndarray, passive: np.ndarray) -> Intervals:
    censored = np.isnan(passive)
    for arr in (active, passive, censored):
        arr.setflags(write=False)
    return Intervals(active, passive, censored)


def with_horizon(log: EventLog, horizon: float, option: str = "--horizon") -> EventLog:
    """The log with the task horizon ``T`` of every trial set to ``horizon``.

    It acts exactly like a ``horizon`` column holding ``horizon`` in every row (replacing
    the log's own): each robot's last passive interval runs to it (no event is censored),
    and it must not come before any conflict is resolved.

    Parameters
    ----------
    log : EventLog
    horizon : float
        Positive and finite.
    option : str
        How the user gave it, for messages.

    Raises
    ------
    LctInputError
        If ``horizon`` is not a positive finite number.
    EventDataError
        If a conflict is resolved after it (naming the first such row's line and the
        option).
    """
    T = POSITIVE.check(option, horizon)
    late = np.flatnonzero(log.resolved > T)
    if late.size:
        i = int(late[0])
        raise EventDataError(
            f"conflict resolved at {log.resolved[i]:g}, after the horizon {option} {T:g}",
            log.source,
            log._line(i) if (log._lines is not None or log._line_finder is not None) else i,
            "resolved",
        )
    return log._replace(horizon=np.full(len(log), T))
