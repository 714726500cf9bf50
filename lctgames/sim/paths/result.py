"""The outcome of path-choice experiments (:class:`PathResult`), its summary and event log."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lctgames.events import EventLog
from lctgames.sim.paths.config import PathConfig

__all__ = ["PathResult"]


@dataclass(frozen=True)
class PathResult:
    """Outcome of ``trials`` independent experiments of ``runs`` runs each.

    Attributes
    ----------
    config : PathConfig
    selector : str
        Label of the selector.
    choices : ndarray, shape (trials, runs, K)
        Path of each agent in each run (0-based).
    times : ndarray, shape (trials, runs, K)
        Travel times.
    ei : ndarray, shape (trials, runs, K)
        EI of each agent's run (``(T - min L) / R``).
    q : ndarray or None, shape (trials, K, P)
        Final Q values (EI learners).
    opponents : ndarray, shape (trials, runs, K)
        The randomly matched other agent recorded as ``opponent`` in event logs.
    seed : object
    """

    config: PathConfig
    selector: str
    choices: np.ndarray
    times: np.ndarray
    ei: np.ndarray
    q: np.ndarray | None
    opponents: np.ndarray
    seed: object = None

    @property
    def trials(self) -> int:
        return self.choices.shape[0]

    def path_counts(self) -> np.ndarray:
        """Runs in which each agent chose each path, shape (trials, K, P) (Figure 6.7)."""
        P = self.config.n_paths
        return (self.choices[..., None] == np.arange(P)).sum(axis=1)

    def ranked_path_counts(self, path: int = 0) -> np.ndarray:
        """Runs on ``path`` per agent, sorted descending within each trial, shape
        (trials, K): rank 0 is the agent that chose it most (Figure 6.7, agents A-D)."""
        return np.sort(self.path_counts()[..., path], axis=1)[:, ::-1]

    def splits(self) -> np.ndarray:
        """Agents per path in each run, shape (trials, runs, P)."""
        P = self.config.n_paths
        return (self.choices[..., None] == np.arange(P)).sum(axis=2)

    def summary(self) -> dict:
        """JSON-ready summary: the runs on path 1 by agent rank (mean over trials), mean
        travel time and EI, per trial the mean travel time, and ``method_share`` (the
        realised fraction of choices per path)."""
        cfg = self.config
        P, n = cfg.n_paths, max(self.choices.size, 1)
        return {
            "simulator": "paths",
            "selector": self.selector,
            "methods": list(cfg.labels),
            "agents": cfg.n_agents,
            "trials": self.trials,
            "seed": self.seed,
            "lengths": list(cfg.lengths),
            "crowding": cfg.crowding,
            "runs": cfg.runs,
            "path1_runs_by_rank_mean": self.ranked_path_counts(0).mean(axis=0).tolist(),
            "trial_mean_time": self.times.mean(axis=(1, 2)).tolist(),
            "mean_time": float(self.times.mean()),
            "mean_ei": float(self.ei.mean()),
            "method_share": dict(
                zip(
                    cfg.labels,
                    (np.bincount(self.choices.ravel(), minlength=P) / n).tolist(),
                    strict=True,
                )
            ),
        }

    def event_log(self) -> EventLog:
        """The runs as an :class:`lctgames.events.EventLog`: one row per agent per run.

        ``trial`` = experiment, ``robot`` = agent, ``start = j R``, ``resolved = j R +
        I^a``, ``method`` = ``path<p>``, ``cost`` 0, ``opponent`` a uniformly random other
        agent and ``opponent_method`` its path in that run (random anonymous matching, so
        that the two-player −EI game of own path against another agent's path can be
        built), ``horizon = runs * R``, ``group_size = K``; no state.
        """
        cfg = self.config
        trials, J, K = self.choices.shape
        R = cfg.period
        labels = np.array(cfg.labels)
        rr, jj, kk = np.meshgrid(np.arange(trials), np.arange(J), np.arange(K), indexing="ij")
        active = self.ei * R
        opp = self.opponents
        opp_choice = np.take_along_axis(self.choices, opp, axis=2)
        n = rr.size
        return EventLog(
            trial=rr.ravel().astype(str),
            robot=kk.ravel().astype(str),
            start=(jj * R).ravel().astype(float),
            resolved=(jj * R + active).ravel(),
            method=labels[self.choices.ravel()],
            cost=np.zeros(n),
            opponent=opp.ravel().astype(str),
            opponent_method=labels[opp_choice.ravel()],
            horizon=np.full(n, J * R),
            group_size=np.full(n, K),
            source="paths",
        )
