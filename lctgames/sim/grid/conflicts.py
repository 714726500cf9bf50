"""Conflicts of grid agents: the observed state, the rows kept, the event log.

An agent whose step is refused is in conflict with the agent that blocked it.  What it
observes (:func:`conflict_states`, labels :data:`STATE_LABELS`) is ``<place>/<relation>``:
``corridor`` or ``open`` cell (at most two passable neighbours, or more) and ``head-on``
(the opponent wants its cell), ``cross`` (it lost a claim on a free cell) or ``queue``
(the opponent stays).  The maze (:mod:`lctgames.sim.maze`) and the patrol
(:mod:`lctgames.sim.patrol`) keep one row per conflict in a :class:`ConflictRows` and turn
the rows into an :class:`lctgames.events.EventLog` with :func:`conflict_event_log`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError
from lctgames.events import EventLog, contradictions

__all__ = ["STATE_LABELS", "N_STATES", "conflict_states", "ConflictRows", "conflict_event_log"]

_PLACES = ("corridor", "open")
_RELATIONS = ("head-on", "cross", "queue")
#: State labels, index ``place * 3 + relation``.
STATE_LABELS = tuple(f"{p}/{r}" for p in _PLACES for r in _RELATIONS)
N_STATES = len(STATE_LABELS)


def conflict_states(open_cell: np.ndarray, headon: np.ndarray, lost: np.ndarray) -> np.ndarray:
    """Index into :data:`STATE_LABELS` of conflicts: the agent's cell is open (degree >= 3),
    the opponent moves into the agent's cell (head-on), or the agent lost a claim (cross);
    otherwise it queues."""
    place = open_cell.astype(np.int64)
    rel = np.where(headon, 0, np.where(lost, 1, 2))
    return place * 3 + rel


class ConflictRows:
    """One row per ended conflict, collected as array chunks (stacked once, at the end).

    Columns :attr:`NAMES`: the flat agent, start and resolved step, method index, cost,
    opponent (flat agent), the opponent's method index (-1: it was not coordinating) and
    the state index.
    """

    NAMES = ("agent", "start", "resolved", "method", "cost", "opponent", "opponent_method",
             "state")  # fmt: skip

    def __init__(self) -> None:
        self.chunks: list[np.ndarray] = []

    def add(
        self,
        agents: np.ndarray,
        end: ArrayLike,
        start: np.ndarray,
        method: np.ndarray,
        cost: np.ndarray,
        opponent: np.ndarray,
        opponent_method: np.ndarray,
        state: np.ndarray,
    ) -> None:
        """Rows of ``agents`` whose conflicts end at ``end`` (one step, or one per agent);
        the other arguments are per-agent arrays of the whole batch, read at ``agents``."""
        if len(agents):
            self.chunks.append(
                np.stack(
                    [
                        agents,
                        start[agents],
                        np.broadcast_to(np.asarray(end), agents.shape),
                        method[agents],
                        cost[agents],
                        opponent[agents],
                        opponent_method[agents],
                        state[agents],
                    ]
                ).astype(np.int64)
            )

    def columns(self) -> dict[str, np.ndarray]:
        """The rows as columns :attr:`NAMES`."""
        if not self.chunks:
            return {k: np.zeros(0, dtype=np.int64) for k in self.NAMES}
        a = np.concatenate(self.chunks, axis=1)
        return dict(zip(self.NAMES, a, strict=True))


def conflict_event_log(
    ev: dict[str, np.ndarray] | None,
    n_agents: int,
    labels: Sequence[str],
    horizon: ArrayLike,
    source: str,
    trial_offset: int = 0,
) -> EventLog:
    """The conflicts of grid agents (the maze's and the patrol's) as an
    :class:`lctgames.events.EventLog`.

    A row's opponent is written "" (unknown) where the opponent has no conflict of its own
    in that trial (the event schema knows only robots with rows), and where the row's
    ``opponent_method`` contradicts the opponent's own overlapping row naming this agent
    (:func:`lctgames.events.contradictions`).

    Parameters
    ----------
    ev : dict of ndarray or None
        Raw columns (:meth:`ConflictRows.columns`; None: the run kept none): ``agent``
        (flat ``trial * n_agents + agent``), ``start``, ``resolved``, ``method`` and
        ``opponent_method`` (indices into ``labels``; -1: unknown), ``cost``, ``opponent``
        (flat agent), ``state`` (index into :data:`STATE_LABELS`).
    n_agents : int
    labels : sequence of str
        Method labels.
    horizon : float or ndarray
        The horizon of every trial (one number) or of each trial (indexed by trial).
    source : str
        ``"<simulator>:<map>"``.
    trial_offset : int
        Added to the trial numbers.

    Raises
    ------
    LctInputError
        ``ev`` is None (the run was made without ``record_events=True``).
    """
    if ev is None:
        simulator = source.partition(":")[0]
        raise LctInputError(f"this {simulator} result has no events: run with record_events=True")
    N = n_agents
    names = np.array(tuple(labels) + ("",))
    order = np.lexsort((ev["start"], ev["agent"]))
    trial = ev["agent"][order] // N
    n = order.size
    h = np.asarray(horizon, dtype=float)
    # one agent's conflict may span two of its opponent's: those rows name no opponent,
    # so the log does not read them as one conflict
    opponent = (ev["opponent"][order] % N).astype(str)
    claim, _ = contradictions(
        trial, ev["agent"][order] % N, ev["opponent"][order] % N, ev["start"][order],
        ev["resolved"][order], ev["method"][order], ev["opponent_method"][order],
    )  # fmt: skip
    opponent[claim] = ""
    # the schema knows only robots with rows of their own in the trial: an opponent that
    # blocked without ever being blocked itself is unknown there (flat ids are per trial)
    opponent[~np.isin(ev["opponent"][order], ev["agent"])] = ""
    return EventLog(
        trial=(trial + trial_offset).astype(str),
        robot=(ev["agent"][order] % N).astype(str),
        start=ev["start"][order].astype(float),
        resolved=ev["resolved"][order].astype(float),
        method=names[ev["method"][order]],
        cost=ev["cost"][order].astype(float),
        opponent=opponent,
        opponent_method=names[ev["opponent_method"][order]],
        horizon=np.full(n, float(h)) if h.ndim == 0 else h[trial],
        state=np.array(STATE_LABELS)[ev["state"][order]],
        group_size=np.full(n, N),
        source=source,
    )
