"""The outcome of a batch of maze trials (:class:`MazeResult`), its summary and event log."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lctgames.events import EventLog
from lctgames.sim.grid import conflict_event_log
from lctgames.sim.maze.config import MazeConfig
from lctgames.sim.poses import PoseTable

__all__ = ["MazeResult"]


@dataclass(frozen=True)
class MazeResult:
    """Outcome of a batch of maze trials.

    Attributes
    ----------
    config : MazeConfig
    selector : str
        Label of the selector.
    goals : ndarray, shape (trials,)
        Goals reached by the whole group in each trial.
    agent_goals : ndarray, shape (trials, agents)
    conflicts : ndarray, shape (trials,)
        Conflicts started.
    method_counts : ndarray, shape (trials, methods)
        Conflicts per chosen method.
    state_counts : ndarray, shape (trials, states)
    positions : ndarray, shape (trials, agents)
        Final flat cell of each agent.
    q : ndarray or None
        Final Q values of the learners, shape (trials, agents, S, methods).
    events : dict of ndarray or None
        Raw event columns (see :meth:`event_log`), when recorded.
    seed : object
    poses : PoseTable or None
        With ``record_poses``: every agent's cell (``x`` column, ``y`` row), method and
        coordination moves (column ``moves``) at every step (:mod:`lctgames.sim.poses`).
    """

    config: MazeConfig
    selector: str
    goals: np.ndarray
    agent_goals: np.ndarray
    conflicts: np.ndarray
    method_counts: np.ndarray
    state_counts: np.ndarray
    positions: np.ndarray
    q: np.ndarray | None
    events: dict | None
    seed: object = None
    poses: PoseTable | None = None

    @property
    def trials(self) -> int:
        return len(self.goals)

    def summary(self) -> dict:
        """JSON-ready summary: per-trial ``goals`` and ``conflicts``, their means (and the
        standard error of the goals), and ``method_share`` (fraction of conflicts per
        method)."""
        g = self.goals.astype(float)
        n = g.size
        cfg = self.config
        return {
            "simulator": "maze",
            "selector": self.selector,
            "methods": list(cfg.labels),
            "agents": cfg.n_agents,
            "trials": n,
            "seed": self.seed,
            "maze": cfg.maze.name,
            "steps": cfg.steps,
            "goals": self.goals.tolist(),
            "conflicts": self.conflicts.tolist(),
            "goals_mean": float(g.mean()),
            "goals_sem": float(g.std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
            "conflicts_mean": float(self.conflicts.mean()),
            "method_share": dict(
                zip(
                    cfg.labels,
                    (self.method_counts.sum(0) / max(self.method_counts.sum(), 1)).tolist(),
                    strict=True,
                )
            ),
        }

    def event_log(self, trial_offset: int = 0) -> EventLog:
        """The recorded conflicts as an :class:`lctgames.events.EventLog`.

        One row per conflict: trial (plus ``trial_offset``), robot (agent index), start
        and resolved step, method label, cost (cells moved while coordinating), opponent
        (the blocking agent), opponent_method (its method if it was coordinating, else
        ""), horizon (steps), state (:data:`~lctgames.sim.grid.STATE_LABELS`) and group
        size.  Conflicts still open at the horizon are truncated there.  A row whose
        opponent_method differs from the method of the opponent's own overlapping row
        naming this agent (one agent's conflict spanning two of the other's) gets no
        opponent name, so the log does not read them as one conflict.

        Raises
        ------
        LctInputError
            If the result was run without ``record_events=True``.
        """
        cfg = self.config
        return conflict_event_log(
            self.events, cfg.n_agents, cfg.labels, cfg.steps, f"maze:{cfg.maze.name}", trial_offset
        )
