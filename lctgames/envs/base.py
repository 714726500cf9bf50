"""What the environments share: the selector state that turns actions into conflict
methods and finished EI cycles into rewards (:class:`CycleRewards`), and the PettingZoo
loop around a simulator's stepped engine (:class:`ConflictEnv`).

A subclass says how to start an engine, advance it one simulator step (a tick of the
foraging world, a step of the maze), finish it, read the conflicts that ended and the
observations; the actions, rewards, infos, episode bookkeeping and the API checks are here.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from lctgames.core.validation import COUNT, check_nonnegative, generator
from lctgames.errors import LctInputError
from lctgames.sim.pair_rewards import PairRewards, TeamReward

__all__ = ["REWARDS", "ConflictEnv", "CycleRewards", "info_rows"]

#: The rewards an environment can give: selfish -EI, the pair's team EI, aligned EI.
REWARDS = ("ei", "team", "aligned")


class CycleRewards:
    """The selector state of an environment (:class:`~lctgames.sim.contract.SelectorState`):
    each conflict's method is its robot's latest action, and each finished EI cycle becomes
    a reward in :attr:`gained` (summed over a step) and, in :attr:`finished`, its method
    index, start and EI.

    Parameters
    ----------
    n_agents : int
    labels : sequence of str
        The methods.
    weight : float
        EI cost weight ``w``.
    reward : TeamReward or None
        The team or aligned reward (None: ``-EI``).
    key : callable
        The domain's method key (matches a baseline's default method with a label).
    """

    q = None

    def __init__(
        self,
        n_agents: int,
        labels: Sequence[str],
        weight: float,
        reward: TeamReward | None,
        key: Callable[[str], Hashable],
    ):
        n = n_agents
        self.m = len(labels)
        self.weight = weight
        self.actions = np.zeros(n, dtype=np.int64)
        self.bgn = np.full(n, np.nan)  # start of each robot's open cycle (NaN: none yet)
        self.solving = np.zeros(n)  # when its latest conflict ended
        self.cost = np.zeros(n)
        self.method = np.full(n, -1, dtype=np.int64)
        self.gained = np.zeros(n)
        self.finished: list[list[dict]] = [[] for _ in range(n)]
        self.pairs = None
        if reward is not None:
            self.pairs = PairRewards(reward, n, n, self.m, reward.weights(labels, key))

    def _finish(self, agents: np.ndarray, now: float) -> None:
        """Close the open cycles of ``agents`` at ``now``: their EI and rewards."""
        ta = self.solving[agents] - self.bgn[agents]
        ei = (ta + self.weight * self.cost[agents]) / (now - self.bgn[agents])
        for a, m, t, e in zip(
            agents.tolist(),
            self.method[agents].tolist(),
            self.bgn[agents].tolist(),
            ei.tolist(),
            strict=True,
        ):
            self.finished[a].append({"method": m, "start": t, "ei": e})
        if self.pairs is None:
            np.add.at(self.gained, agents, -ei)
        else:
            rows, _, r = self.pairs.closed(agents, agents, agents, self.method[agents], ei)
            np.add.at(self.gained, rows, r)

    def conflict(self, agents, states, now, rng, opponents=None) -> np.ndarray:
        agents = np.asarray(agents, dtype=np.int64)
        if self.pairs is not None:
            self.pairs.check(agents, opponents)
        has = ~np.isnan(self.bgn[agents])
        if has.any():
            self._finish(agents[has], float(now))
        choice = self.actions[agents].copy()
        self.bgn[agents] = now
        self.method[agents] = choice
        if self.pairs is not None:
            self.pairs.begin(agents, agents, choice, opponents)
        return choice

    def resolved(self, agents, now, cost) -> None:
        self.solving[agents] = now
        self.cost[agents] = cost
        if self.pairs is not None:
            self.pairs.end(agents)

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        # the combination held before the first conflict (methods with their own
        # conflict distances, thesis 6.1): drawn uniformly, as RND's (no action is known
        # before the episode's first step)
        return rng.integers(0, self.m, size=n)

    def close(self, agents, now) -> None:
        agents = np.asarray(agents, dtype=np.int64)
        open_ = agents[~np.isnan(self.bgn[agents])]
        if open_.size:
            self._finish(open_, float(now))
            self.bgn[open_] = np.nan
        if self.pairs is not None:
            rows, _, r = self.pairs.flush(agents)
            np.add.at(self.gained, rows, r)


class ConflictEnv(ParallelEnv, ABC):
    """A simulator's stepped engine as a PettingZoo parallel environment: the agents'
    actions are the methods of the conflicts that start, the rewards the finished EI
    cycles (see :mod:`lctgames.envs.foraging` and :mod:`lctgames.envs.maze`).

    Subclasses name their :attr:`config_type`, :attr:`default_weight` and
    :meth:`method_key`, and define :meth:`_world`, :meth:`_start`, :meth:`_new_events`
    and :meth:`_observe`; the engine (:attr:`engine`) has ``over``, ``tick()`` (one
    simulator step) and ``finish()`` (after the last one).
    """

    metadata: dict[str, Any] = {"render_modes": [], "is_parallelizable": True}
    #: Seconds (or steps) of one simulator step, and the trial's horizon in those units.
    dt: float = 1.0
    horizon: float = 0.0

    #: The simulator's config class, its default EI weight and its method key (matches a
    #: baseline's default method with a label).
    config_type: type = object
    default_weight: float = 0.0
    config: Any
    method_key: Callable[[str], Hashable]

    def __init__(
        self,
        config: Any = None,
        *,
        reward: str = "ei",
        weight: float | None = None,
        partner: str | None = None,
        baseline: str | None = None,
        ticks_per_step: int = 1,
    ):
        config = self.config_type() if config is None else config
        if not isinstance(config, self.config_type):
            raise LctInputError(
                f"config must be a {self.config_type.__name__}, got {type(config).__name__}"
            )
        if reward not in REWARDS:
            raise LctInputError(f"reward must be one of {', '.join(REWARDS)}, got {reward!r}")
        if reward == "ei" and (partner is not None or baseline is not None):
            raise LctInputError("partner and baseline are for the team and aligned rewards")
        self.config = config
        self.labels, neighbours, self.horizon = self._world(config)
        self.weight = check_nonnegative("weight", self.default_weight if weight is None else weight)
        self.team = None
        if reward != "ei":
            self.team = TeamReward(reward, partner or "oracle", baseline)
        self.reward = reward
        self.render_mode = None
        self.ticks_per_step = COUNT.check("ticks_per_step", ticks_per_step)
        N, M = self.config.n_agents, len(self.labels)
        self.possible_agents = [f"robot_{i}" for i in range(N)]
        self.agents: list[str] = []
        low = np.array([0.0, 0.0, 0.0, -1.0], dtype=np.float32)
        high = np.array([1.0, neighbours, self.horizon, M - 1], dtype=np.float32)
        self._obs_spaces = {
            a: spaces.Box(low, high, dtype=np.float32) for a in self.possible_agents
        }
        self._act_spaces = {a: spaces.Discrete(M) for a in self.possible_agents}
        self._rng: np.random.Generator | None = None
        self.episode = -1
        self._state: CycleRewards | None = None
        self.engine: Any = None

    def observation_space(self, agent: str) -> spaces.Box:
        return self._obs_spaces[agent]

    def action_space(self, agent: str) -> spaces.Discrete:
        return self._act_spaces[agent]

    def reset(
        self, seed: int | None = None, options: Mapping[str, Any] | None = None
    ) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Start an episode (a new trial); ``seed`` reseeds the environment's generator
        (without one, the next episode continues its random stream)."""
        if seed is not None or self._rng is None:
            self._rng = generator(seed)
        self.episode += 1
        n = len(self.possible_agents)
        self._state = CycleRewards(n, self.labels, self.weight, self.team, self.method_key)
        self._start(self._state, self._rng)
        self.agents = list(self.possible_agents)
        return self._observe(), {a: {"events": [], "cycles": []} for a in self.agents}

    def step(self, actions: Mapping[str, int]):
        """Run ``ticks_per_step`` simulator steps with these methods for the conflicts
        that start."""
        st = self._state
        if self.engine is None or st is None or not self.agents:
            raise LctInputError("step() before reset() or after the episode ended")
        M = len(self.labels)
        for agent, action in actions.items():
            if agent not in self._act_spaces:
                raise LctInputError(f"unknown agent {agent!r}; agents: {', '.join(self.agents)}")
            try:
                a = int(action)
            except (TypeError, ValueError):
                a = -1
            if a != action or not 0 <= a < M:
                raise LctInputError(
                    f"action of {agent} must be a method index 0..{M - 1}, got {action!r}"
                )
            st.actions[int(agent.rsplit("_", 1)[1])] = a
        st.gained[:] = 0.0
        for f in st.finished:
            f.clear()
        for _ in range(self.ticks_per_step):
            if self._over():
                break
            self._advance()
        done = self._over()
        if done:
            self._finish()
            st.close(np.arange(len(self.possible_agents)), self.horizon)
        infos = {
            a: {"events": [], "cycles": list(st.finished[i])} for i, a in enumerate(self.agents)
        }
        for row in self._new_events():
            infos[self.possible_agents[row["robot"]]]["events"].append(row)
        obs = self._observe()
        rewards = {a: float(st.gained[i]) for i, a in enumerate(self.agents)}
        terminations = {a: False for a in self.agents}
        truncations = {a: done for a in self.agents}
        if done:
            self.agents = []
        return obs, rewards, terminations, truncations, infos

    def observations(self, in_conflict, neighbours, now: float) -> dict[str, np.ndarray]:
        """The agents' observation vectors from their conflict flags and neighbour counts
        (the time since the last conflict and the last method are the state's)."""
        st = self._state
        assert st is not None
        since = np.where(in_conflict, 0.0, now - st.solving)
        obs = np.stack([in_conflict, neighbours, since, st.method], axis=1).astype(np.float32)
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def render(self) -> None:
        """No rendering (``metadata["render_modes"]`` is empty)."""
        return None

    def close(self) -> None:
        self.engine = None

    def _over(self) -> bool:
        """Every step of the trial has run."""
        return bool(self.engine.over)

    def _advance(self) -> None:
        """One simulator step."""
        self.engine.tick()

    def _finish(self) -> None:
        """After the last step: the engine closes the open conflicts."""
        self.engine.finish()

    # what a simulator defines
    @abstractmethod
    def _world(self, config) -> tuple[tuple[str, ...], float, float]:
        """Check ``config``; its method labels, the largest neighbour count and the
        horizon (in the simulator's time unit)."""

    @abstractmethod
    def _start(self, state: CycleRewards, rng: np.random.Generator) -> None:
        """A new engine (:attr:`engine`) for one trial, ``state`` its selector state."""

    @abstractmethod
    def _new_events(self) -> list[dict]:
        """The conflicts recorded since the last call, as rows of the infos."""

    @abstractmethod
    def _observe(self) -> dict[str, np.ndarray]:
        """Every agent's observation."""


def info_rows(steps: Iterable[Mapping[str, Mapping[str, Any]]]) -> list[dict]:
    """The conflict rows (``info[agent]["events"]``) of the ``infos`` of an environment's
    steps (and resets), in the order given.

    Raises
    ------
    LctInputError
        When the infos hold no conflict.
    """
    rows = [row for infos in steps for info in infos.values() for row in info.get("events", ())]
    if not rows:
        raise LctInputError("no conflict events in these infos")
    return rows
