"""The corridor maze as a PettingZoo ``ParallelEnv`` (:class:`MazeEnv`).

The environment *is* the simulator: :class:`~lctgames.sim.maze.engine.MazeEngine` (the
step loop of :func:`lctgames.sim.maze.simulate_maze`) stepped ``ticks_per_step`` maze
steps per :meth:`MazeEnv.step`, with a selector state that takes each conflict's method
from the agents' actions.  One episode is one trial of ``config.steps`` steps; agents,
goals, moves, methods and the conflict log are the simulator's own, so an agent that
always plays method ``m`` produces exactly the log of ``simulate_maze(config, m, seed=s)``
(``tests/test_envs.py``).

Agents
    ``robot_0 .. robot_{N-1}``, all present for the whole episode; the episode ends with
    every agent truncated at the horizon.
Actions
    ``Discrete(len(config.methods))``: the index of a method in ``config.labels``.  It
    counts only when a conflict of that agent *starts* during the step (a step of its own
    refused by another agent); at every other step it has no effect.  The state of the
    conflict (junction or corridor, the blocker's relation: what MSL learners see) is
    known only once it starts, so an agent here chooses without it.
Observations
    ``Box(4,)`` of float32, per agent: ``[in_conflict, neighbours, since, last_method]``
    — 1.0 while the agent coordinates, else 0.0; the agents on the passable cells next to
    its own (0 to 4); the steps since its last conflict ended (0 while in one; since the
    episode began before its first); the index of its latest conflict's method (-1 before
    its first).
Rewards
    As in :mod:`lctgames.envs.foraging`: at the step one of the agent's EI cycles
    finishes, ``-EI`` of it (``w`` = ``weight``, default 1: the maze's, whose cost is the
    cells moved while coordinating), or the team or aligned reward.
Infos
    ``{"events": [...], "cycles": [...]}`` per agent and step: its conflicts that ended in
    the step, each a dict ``trial`` (the episode), ``robot``, ``start``, ``resolved``,
    ``method``, ``cost``, ``opponent`` (the blocking agent's index), ``opponent_method``,
    ``state``, ``horizon``, ``group_size``; and its EI cycles that finished, each
    ``{"method": index, "start": step, "ei": EI}``.  :func:`maze_event_log` turns the
    infos of an episode (or of several) into the simulator's
    :class:`~lctgames.events.EventLog` (which names an opponent only where the log's
    rules allow, :func:`lctgames.sim.grid.conflict_event_log`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from lctgames.envs.base import ConflictEnv, CycleRewards, info_rows
from lctgames.events import EventLog
from lctgames.sim.grid import STATE_LABELS, conflict_event_log
from lctgames.sim.maze.config import MazeConfig
from lctgames.sim.maze.engine import MazeEngine
from lctgames.sim.maze.methods import method_key
from lctgames.sim.maze.world import Agents

__all__ = ["MazeEnv", "maze_event_log"]


class MazeEnv(ConflictEnv):
    """The maze simulator as a PettingZoo parallel environment (see the module notes).

    Parameters
    ----------
    config : MazeConfig, optional
        The maze and its agents (default :class:`~lctgames.sim.maze.MazeConfig`'s); one
        episode is one trial of ``config.steps`` steps.
    reward : {"ei", "team", "aligned"}
        Selfish ``-EI``, the pair's team ``-(EI_i + EI_j)`` or the aligned reward.
    weight : float
        EI cost weight ``w`` (default 1, the maze's).
    partner : {"oracle", "estimated"}, optional
        Team and aligned rewards: the opponent's actual EI (default) or the agent's
        estimate (:mod:`lctgames.sim.pair_rewards`).
    baseline : str, optional
        Aligned reward: the counterfactual (:meth:`lctgames.team.Baseline.parse`).
    ticks_per_step : int
        Maze steps per environment step (default 1).

    Examples
    --------
    >>> from lctgames.events.ei import event_ei
    >>> from lctgames.sim.maze import MazeConfig
    >>> env = MazeEnv(MazeConfig("two", n_agents=6, steps=300))
    >>> obs, infos = env.reset(seed=0)
    >>> steps, total = [], 0.0
    >>> while env.agents:  # agent i always answers a conflict with method i mod 4
    ...     obs, rewards, terms, truncs, infos = env.step(
    ...         {a: i % 4 for i, a in enumerate(env.agents)}
    ...     )
    ...     steps.append(infos)
    ...     total += sum(rewards.values())
    >>> log = maze_event_log(steps)
    >>> len(steps), len(log) > 0
    (300, True)
    >>> bool(abs(total + event_ei(log, 1.0).sum()) < 1e-9)  # the rewards are -EI
    True
    """

    metadata = {"name": "lctgames_maze_v0", "render_modes": [], "is_parallelizable": True}

    config_type = MazeConfig
    config: MazeConfig
    default_weight = 1.0
    method_key = staticmethod(method_key)
    engine: MazeEngine | None

    def _world(self, config: MazeConfig) -> tuple[tuple[str, ...], float, float]:
        self._chunks = 0
        return config.labels, min(4, config.n_agents - 1), float(config.steps)

    def _start(self, state: CycleRewards, rng: np.random.Generator) -> None:
        cfg = self.config
        agents = Agents(cfg.maze, 1, cfg.n_agents, len(cfg.methods), rng)
        self.engine = MazeEngine(cfg, agents, state, rng, record_events=True)
        self._chunks = 0

    def _finish(self) -> None:
        eng = self.engine
        assert eng is not None and self._state is not None
        still = np.flatnonzero(eng.a.coord)  # truncated at the horizon: their cycles' end
        self._state.resolved(still, self.config.steps, eng.a.moves[still])
        eng.finish()

    def _new_events(self) -> list[dict]:
        eng = self.engine
        assert eng is not None and eng.buf is not None
        chunks = eng.buf.chunks[self._chunks :]
        self._chunks = len(eng.buf.chunks)
        if not chunks:
            return []
        names = (*self.config.labels, "")
        cfg = self.config
        rows = []
        for agent, start, end, m, cost, opp, oppm, state in np.concatenate(chunks, axis=1).T:
            rows.append(
                {
                    "trial": self.episode,
                    "robot": int(agent),
                    "start": int(start),
                    "resolved": int(end),
                    "method": names[m],
                    "cost": int(cost),
                    "opponent": int(opp),
                    "opponent_method": names[oppm],
                    "state": STATE_LABELS[state],
                    "horizon": cfg.steps,
                    "group_size": cfg.n_agents,
                }
            )
        return rows

    def _observe(self) -> dict[str, np.ndarray]:
        eng = self.engine
        assert eng is not None
        a, maze = eng.a, self.config.maze
        nb = maze.nbr[a.pos_l]  # one trial: local cells are the global ones
        near = np.sum((nb >= 0) & (a.occ[np.maximum(nb, 0)] >= 0), axis=1)
        return self.observations(a.coord, near, float(eng.t))


def maze_event_log(steps: Iterable[Mapping[str, Mapping[str, Any]]]) -> EventLog:
    """The event log of :class:`MazeEnv` episodes, as the maze simulator writes it for them
    (:func:`lctgames.sim.grid.conflict_event_log`; the episodes are its trials).

    ``steps``: the ``infos`` of their steps and resets, in any order (an
    :class:`~lctgames.errors.LctInputError` when they hold no conflict).
    """
    rows = info_rows(steps)
    N, T = rows[0]["group_size"], rows[0]["horizon"]
    labels = sorted({r["method"] for r in rows} | {r["opponent_method"] for r in rows} - {""})
    code = {m: i for i, m in enumerate(labels)} | {"": -1}
    state = {s: i for i, s in enumerate(STATE_LABELS)}
    trial = np.array([r["trial"] for r in rows], dtype=np.int64)
    first = int(trial.min())
    flat = (trial - first) * N
    ev = {
        "agent": flat + np.array([r["robot"] for r in rows], dtype=np.int64),
        "start": np.array([r["start"] for r in rows], dtype=np.int64),
        "resolved": np.array([r["resolved"] for r in rows], dtype=np.int64),
        "method": np.array([code[r["method"]] for r in rows], dtype=np.int64),
        "cost": np.array([r["cost"] for r in rows], dtype=np.int64),
        "opponent": flat + np.array([r["opponent"] for r in rows], dtype=np.int64),
        "opponent_method": np.array([code[r["opponent_method"]] for r in rows], dtype=np.int64),
        "state": np.array([state[r["state"]] for r in rows], dtype=np.int64),
    }
    return conflict_event_log(ev, N, labels, T, "maze:env", trial_offset=first)
