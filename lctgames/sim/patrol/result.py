"""The outcome of a batch of patrol trials (:class:`PatrolResult`): its metrics, summary
and event log, and the division of labour between patrollers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.sim.grid import conflict_event_log
from lctgames.sim.patrol.config import PatrolConfig

__all__ = ["PatrolResult", "division_of_labour"]


@dataclass(frozen=True)
class PatrolResult:
    """Outcome of a batch of patrol trials.

    Attributes
    ----------
    config : PatrolConfig
    selector : str
        Label of the conflict selector.
    episode_steps : ndarray of int, shape (trials, episodes)
        Steps each episode took (to eat all dots, or the cap); 0 for episodes never
        begun because every agent of the trial was stranded.
    complete : ndarray of bool, shape (trials, episodes)
        Whether the episode ate all dots (False: stopped at ``max_episode_steps``).
    episode_start : ndarray of int, shape (trials, episodes)
        Step at which each episode began.
    steps : ndarray of int, shape (trials,)
        Steps each trial ran (the horizon of its event log).
    coverage : ndarray of float32, shape (trials, steps)
        Fraction of the dots eaten in the current episode after each step (1 on the step
        an episode ends; NaN once the trial has ended).
    idleness_mean, idleness_worst : ndarray, shape (trials,)
        Average and worst idleness of the dot cells over the trial.
    overlap, exclusive : ndarray, shape (trials, episodes)
        Division of labour per episode (:func:`division_of_labour`).
    visits : ndarray of int, shape (trials, agents, cells)
        Times each agent entered each cell.
    conflicts : ndarray, shape (trials,)
    method_counts : ndarray, shape (trials, methods)
    state_counts : ndarray, shape (trials, states)
    homing_trips, stranded : ndarray, shape (trials,)
        Trips home to recharge; agents whose battery ran out away from home.
    patrol_q, visits_count : ndarray, shape (trials, agents, cells, 4, 4)
        Final patrol Q tables and ``N(s, a)`` counts (``[cell, orientation, action]``).
    q : ndarray or None
        Final Q values of the conflict selector, shape (trials, agents, S, methods).
    trace : dict or None
        With ``trace_steps``: per step of the first ones, ``reward`` and ``discounted``
        (``γ max Q(s')``) of each agent's learning step (NaN where it made none) and
        ``position``, shape (trials, agents, steps), and with ``watch`` the Q values
        ``q`` of the watched cell, shape (trials, agents, steps, orientation, action).
        With ``watch``: ``visits``, one row per learning step taken *from* the watched
        cell (the paper's "steps in state 34"): columns ``step``, ``trial``, ``agent``,
        ``orientation``, ``action``, ``reward``, ``discounted`` and ``q`` (the four Q
        values of that state after the update, shape (rows, 4)), in time order.
    events : dict or None
        Raw event columns (:meth:`event_log`).
    seed : object
    """

    config: PatrolConfig
    selector: str
    episode_steps: np.ndarray
    complete: np.ndarray
    episode_start: np.ndarray
    steps: np.ndarray
    coverage: np.ndarray
    idleness_mean: np.ndarray
    idleness_worst: np.ndarray
    overlap: np.ndarray
    exclusive: np.ndarray
    visits: np.ndarray
    conflicts: np.ndarray
    method_counts: np.ndarray
    state_counts: np.ndarray
    homing_trips: np.ndarray
    stranded: np.ndarray
    patrol_q: np.ndarray
    visits_count: np.ndarray
    q: np.ndarray | None
    trace: dict | None
    events: dict | None
    seed: object = None

    @property
    def trials(self) -> int:
        return len(self.steps)

    def coverage_curves(self, episode: int) -> np.ndarray:
        """Coverage against the step within ``episode``, shape (trials, longest episode);
        after an episode ends its curve stays at its final coverage."""
        e = int(episode)
        if not 0 <= e < self.config.episodes:
            raise LctInputError(f"episode must be in 0..{self.config.episodes - 1}, got {e}")
        L = int(self.episode_steps[:, e].max())
        out = np.empty((self.trials, L))
        for b in range(self.trials):
            s, n = int(self.episode_start[b, e]), int(self.episode_steps[b, e])
            out[b, :n] = self.coverage[b, s : s + n]
            out[b, n:] = out[b, n - 1]
        return out

    def territories(self) -> np.ndarray:
        """The agent that entered each cell most often in each trial, shape (trials,
        cells) (-1 for cells nobody entered)."""
        best = self.visits.argmax(axis=1)
        return np.where(self.visits.sum(axis=1) > 0, best, -1)

    def summary(self) -> dict:
        """JSON-ready summary: per-trial metrics (lists) and their means.

        ``episode_steps`` is a list per trial; ``steps_mean`` the mean over trials per
        episode, ``trial_steps_mean`` each trial's mean steps per episode; ``overlap`` and
        ``exclusive`` are each trial's mean over its episodes.
        """
        cfg = self.config
        steps = self.episode_steps.astype(float)
        with np.errstate(invalid="ignore"):
            ov = _nanmean_rows(self.overlap)
            ex = _nanmean_rows(self.exclusive)
        total = max(int(self.method_counts.sum()), 1)
        return {
            "simulator": "patrol",
            "selector": self.selector,
            "methods": list(cfg.labels),
            "agents": cfg.n_agents,
            "trials": self.trials,
            "seed": self.seed,
            "map": cfg.map.name,
            "episodes": cfg.episodes,
            "multiplier": cfg.multiplier,
            "gamma": cfg.gamma,
            "incremental": cfg.incremental,
            "share": cfg.share,
            "battery": cfg.battery,
            "episode_steps": self.episode_steps.tolist(),
            "complete": self.complete.tolist(),
            "steps_mean": steps.mean(axis=0).tolist(),
            "trial_steps_mean": steps.mean(axis=1).tolist(),
            "first_episode_steps_mean": float(steps[:, 0].mean()),
            "last_episode_steps_mean": float(steps[:, -1].mean()),
            "complete_share": float(self.complete.mean()),
            "idleness_mean": self.idleness_mean.tolist(),
            "idleness_worst": self.idleness_worst.tolist(),
            "idleness_mean_mean": float(self.idleness_mean.mean()),
            "idleness_worst_mean": float(self.idleness_worst.mean()),
            "overlap": ov.tolist(),
            "exclusive": ex.tolist(),
            "overlap_mean": _nanmean(ov),
            "exclusive_mean": _nanmean(ex),
            "conflicts": self.conflicts.tolist(),
            "conflicts_mean": float(self.conflicts.mean()),
            "method_share": dict(
                zip(cfg.labels, (self.method_counts.sum(0) / total).tolist(), strict=True)
            ),
            "homing_trips": self.homing_trips.tolist(),
            "stranded": self.stranded.tolist(),
        }

    def event_log(self, trial_offset: int = 0) -> EventLog:
        """The recorded conflicts as an :class:`lctgames.events.EventLog`.

        One row per conflict: trial (plus ``trial_offset``), robot (agent index), start
        and resolved step, method label, cost (cells moved while coordinating, +1 for a
        swap), opponent (the blocking agent), opponent_method (its method if it was
        coordinating, else ""), horizon (the trial's steps), state
        (:data:`~lctgames.sim.grid.STATE_LABELS`) and group size.  Conflicts still open
        when a trial ended are truncated there.

        Raises
        ------
        LctInputError
            If the result was run without ``record_events=True``.
        """
        cfg = self.config
        return conflict_event_log(
            self.events, cfg.n_agents, cfg.labels, self.steps, f"patrol:{cfg.map.name}",
            trial_offset,
        )  # fmt: skip


def _nanmean_rows(x: np.ndarray) -> np.ndarray:
    ok = np.isfinite(x)
    n = ok.sum(axis=1)
    s = np.where(ok, x, 0.0).sum(axis=1)
    return np.divide(s, n, out=np.full(x.shape[0], np.nan), where=n > 0)


def _nanmean(x: np.ndarray):
    x = x[np.isfinite(x)]
    return float(x.mean()) if x.size else None


def division_of_labour(visited: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Overlap of the agents' visited cells in each trial.

    Parameters
    ----------
    visited : ndarray of bool, shape (trials, agents, cells)

    Returns
    -------
    overlap : ndarray, shape (trials,)
        Mean over pairs of agents of the Jaccard index ``|V_i ∩ V_j| / |V_i ∪ V_j|``
        (1: every agent covered the same cells; 0: disjoint territories; NaN for one
        agent).
    exclusive : ndarray, shape (trials,)
        Share of the cells visited by anyone that exactly one agent visited.

    Examples
    --------
    >>> v = np.array([[[1, 1, 0, 0], [0, 1, 1, 0]]], dtype=bool)
    >>> [x.round(3).tolist() for x in division_of_labour(v)]
    [[0.333], [0.667]]
    """
    V = np.asarray(visited, dtype=bool)
    n = V.shape[1]
    Vi = V.astype(np.int64)
    inter = np.einsum("bif,bjf->bij", Vi, Vi)
    size = Vi.sum(axis=2)
    union = size[:, :, None] + size[:, None, :] - inter
    iu = np.triu_indices(n, 1)
    if n < 2:
        overlap = np.full(V.shape[0], np.nan)
    else:
        j = np.divide(inter, union, out=np.zeros(inter.shape), where=union > 0)
        overlap = j[:, iu[0], iu[1]].mean(axis=1)
    by = Vi.sum(axis=1)
    covered = (by > 0).sum(axis=1)
    exclusive = np.divide((by == 1).sum(axis=1), covered, out=np.full(V.shape[0], np.nan),
                          where=covered > 0)  # fmt: skip
    return overlap, exclusive
