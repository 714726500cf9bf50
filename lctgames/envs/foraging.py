"""The foraging world as a PettingZoo ``ParallelEnv`` (:class:`ForagingEnv`).

The environment *is* the simulator: :class:`~lctgames.sim.foraging.engine.Engine` (the
tick loop of :func:`lctgames.sim.foraging.simulate`) stepped ``ticks_per_step`` ticks per
:meth:`ForagingEnv.step`, with a selector state that takes each conflict's method from the
agents' actions.  One episode is one trial of ``config.minutes``; robots, pucks, sensing,
motion, methods, fuel and the conflict log are the simulator's own, so an agent that
always plays method ``m`` produces exactly the log of ``simulate(config, m, seed=s)``
(``tests/test_envs.py``).

Agents
    ``robot_0 .. robot_{N-1}``, all present for the whole episode (a robot out of fuel
    stays: it stands still and its actions have no effect); the episode ends with every
    agent truncated at the horizon.
Actions
    ``Discrete(len(config.methods))``: the index of a coordination method in
    ``config.methods``.  An action counts only when a conflict of that robot *starts*
    during the step (its method is the robot's latest action); at every other step it has
    no effect (a conflict in progress keeps its method).
Observations
    ``Box(4,)`` of float32, per robot: ``[in_conflict, neighbours, since, last_method]``
    — 1.0 while the robot is in a conflict, else 0.0; the number of other robots within
    ``config.density_radius`` (the local density, ACIM's state); the seconds since its
    last conflict ended (0 while in one; since the start of the episode before its
    first); the index of the method of its latest conflict (-1 before its first).
Rewards
    Sparse, at the step an EI cycle finishes: the cycle of a conflict runs from its start
    to the robot's next conflict (at the horizon for its last one), so it finishes when
    the next conflict starts.  ``reward="ei"`` (default): ``-EI = -(I^a + w C) / (I^a +
    I^p)`` of that cycle (thesis Algorithm 1's reward, ``w`` the ``weight``); ``"team"``:
    the pair's ``-(EI_i + EI_j)``; ``"aligned"``: ``-(EI_i + EI_j) + b_i`` with a
    counterfactual baseline (the rewards of ``ei-team`` and ``aei``,
    :mod:`lctgames.sim.pair_rewards`; with the ``"oracle"`` partner a reward may arrive
    some cycles later, once the opponent's cycle has finished too).  Over an episode the
    ``"ei"`` rewards of a robot sum to minus the EI of its events in the episode's log.
Infos
    ``{"events": [...], "cycles": [...]}`` per robot and step: the robot's conflicts that
    ended in the step, each a dict of the event-log columns (``trial`` is the episode
    number of this environment, ``robot`` and ``opponent`` robot indices), and its EI
    cycles that finished in the step, each ``{"method": index, "start": time, "ei": EI}``
    (what a learner needs to credit the action that began the cycle: the conflict at
    ``start`` began in the step ``start / (dt * ticks_per_step)``, rounded down).
    :func:`event_log` turns the infos of an episode (or of several) into an
    :class:`~lctgames.events.EventLog`, which ``build``, ``equilibria`` and ``check`` read
    as they read the simulator's.

Worlds that end early (``stop_when_done``) are not offered: their event log's horizon is
known only at the end, after the rows have been handed out.  With methods that carry their
own conflict distance (``repel@8``, thesis §6.1) a robot watches at the distance of the
combination it holds; before its first conflict that one is drawn uniformly (no action is
known before the first step).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv

from lctgames.core.validation import COUNT, check_nonnegative, generator
from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.sim.foraging.config import ForagingConfig
from lctgames.sim.foraging.engine import Engine
from lctgames.sim.foraging.methods import method_key
from lctgames.sim.foraging.result import conflict_log
from lctgames.sim.foraging.world import Run
from lctgames.sim.pair_rewards import PairRewards, TeamReward

__all__ = ["REWARDS", "ForagingEnv", "event_log"]

#: The rewards an environment can give: selfish -EI, the pair's team EI, aligned EI.
REWARDS = ("ei", "team", "aligned")
#: The event-log columns of an info row, in order.
EVENT_FIELDS = (
    "trial",
    "robot",
    "start",
    "resolved",
    "method",
    "cost",
    "opponent",
    "opponent_method",
    "horizon",
    "group_size",
)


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
    """

    q = None

    def __init__(self, n_agents: int, labels, weight: float, reward: TeamReward | None):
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
            self.pairs = PairRewards(reward, n, n, self.m, reward.weights(labels, method_key))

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


class ForagingEnv(ParallelEnv):
    """The foraging simulator as a PettingZoo parallel environment (see the module notes).

    Parameters
    ----------
    config : ForagingConfig, optional
        The world (default: :class:`~lctgames.sim.foraging.ForagingConfig`'s defaults);
        one episode is one trial of ``config.minutes``.
    reward : {"ei", "team", "aligned"}
        Selfish ``-EI``, the pair's team ``-(EI_i + EI_j)`` or the aligned reward.
    weight : float
        EI cost weight ``w`` (default 0, the foraging simulator's).
    partner : {"oracle", "estimated"}, optional
        Team and aligned rewards: the opponent's actual EI (default) or the robot's
        estimate (:mod:`lctgames.sim.pair_rewards`).
    baseline : str, optional
        Aligned reward: the counterfactual (:meth:`lctgames.team.Baseline.parse`; default
        the uniform mix).
    ticks_per_step : int
        Simulator ticks (``config.dt`` seconds each) per step (default 1).

    Raises
    ------
    LctInputError
        A world with ``stop_when_done``, an unknown reward, a bad weight or step length.

    Examples
    --------
    >>> from lctgames.events.ei import event_ei
    >>> from lctgames.sim.foraging import ForagingConfig
    >>> world = ForagingConfig(n_agents=4, arena=(4, 4), n_pucks=6, n_moving=0, minutes=0.5)
    >>> env = ForagingEnv(world)
    >>> obs, infos = env.reset(seed=0)
    >>> env.agents, obs["robot_0"].shape
    (['robot_0', 'robot_1', 'robot_2', 'robot_3'], (4,))
    >>> steps, total = [], 0.0
    >>> while env.agents:  # robot i always answers a conflict with method i mod 3
    ...     actions = {a: i % 3 for i, a in enumerate(env.agents)}
    ...     obs, rewards, terms, truncs, infos = env.step(actions)
    ...     steps.append(infos)
    ...     total += sum(rewards.values())
    >>> log = event_log(steps)
    >>> len(steps), len(log), log.methods
    (150, 40, ('aggression', 'noise', 'repel'))
    >>> bool(abs(total + event_ei(log, 0.0).sum()) < 1e-9)  # the rewards are -EI
    True
    """

    metadata = {"name": "lctgames_foraging_v0", "render_modes": [], "is_parallelizable": True}

    def __init__(
        self,
        config: ForagingConfig | None = None,
        *,
        reward: str = "ei",
        weight: float = 0.0,
        partner: str | None = None,
        baseline: str | None = None,
        ticks_per_step: int = 1,
    ):
        config = ForagingConfig() if config is None else config
        if not isinstance(config, ForagingConfig):
            raise LctInputError(f"config must be a ForagingConfig, got {type(config).__name__}")
        if config.stop_when_done:
            raise LctInputError(
                "the foraging environment runs every episode to its horizon: a world with "
                "stop_when_done (the aibo preset) is not supported; use respawn or a longer trial"
            )
        if reward not in REWARDS:
            raise LctInputError(f"reward must be one of {', '.join(REWARDS)}, got {reward!r}")
        if reward == "ei" and (partner is not None or baseline is not None):
            raise LctInputError("partner and baseline are for the team and aligned rewards")
        self.config = config
        self.weight = check_nonnegative("weight", weight)
        self.team = None
        if reward != "ei":
            self.team = TeamReward(reward, partner or "oracle", baseline)
        self.reward = reward
        self.render_mode = None
        self.ticks_per_step = COUNT.check("ticks_per_step", ticks_per_step)
        N, M = config.n_agents, len(config.methods)
        self.possible_agents = [f"robot_{i}" for i in range(N)]
        self.agents: list[str] = []
        low = np.array([0.0, 0.0, 0.0, -1.0], dtype=np.float32)
        high = np.array([1.0, N - 1, config.horizon, M - 1], dtype=np.float32)
        self._obs_spaces = {
            a: spaces.Box(low, high, dtype=np.float32) for a in self.possible_agents
        }
        self._act_spaces = {a: spaces.Discrete(M) for a in self.possible_agents}
        self._rng: np.random.Generator | None = None
        self.episode = -1
        self.engine: Engine | None = None
        self._state: CycleRewards | None = None
        self._parts = 0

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
        cfg = self.config
        self._state = CycleRewards(cfg.n_agents, cfg.methods, self.weight, self.team)
        self.engine = Engine(Run(cfg, 1), self._state, self._rng)
        self._parts = 0
        self.agents = list(self.possible_agents)
        return self._observe(), {a: {"events": [], "cycles": []} for a in self.agents}

    def step(self, actions: Mapping[str, int]):
        """Run ``ticks_per_step`` ticks with these methods for the conflicts that start."""
        eng, st = self.engine, self._state
        if eng is None or st is None or not self.agents:
            raise LctInputError("step() before reset() or after the episode ended")
        M = len(self.config.methods)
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
            if eng.over:
                break
            eng.tick()
        done = eng.over
        if done:
            eng.finish()
            st.close(np.arange(self.config.n_agents), self.config.horizon)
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

    def _new_events(self) -> list[dict]:
        """The conflicts recorded since the last call, as event-log rows."""
        eng = self.engine
        assert eng is not None
        c = eng.conflicts
        if c.n_parts == self._parts:
            return []
        cols = c.columns(eng.world.finish, first=self._parts)
        self._parts = c.n_parts
        cols["trial"] = np.full(len(cols["trial"]), self.episode, dtype=np.int64)
        values = [cols[k].tolist() for k in EVENT_FIELDS]
        return [dict(zip(EVENT_FIELDS, row, strict=True)) for row in zip(*values, strict=True)]

    def _observe(self) -> dict[str, np.ndarray]:
        eng, st = self.engine, self._state
        assert eng is not None and st is not None
        w, c = eng.world, eng.conflicts
        x, y = w.x[0], w.y[0]
        d2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
        near = np.sum(d2 < self.config.density_radius**2, axis=1) - 1  # not itself
        incf = c.cf[0] >= 0
        since = np.where(incf, 0.0, eng.now - st.solving)
        obs = np.stack([incf, near, since, st.method], axis=1).astype(np.float32)
        return {a: obs[i] for i, a in enumerate(self.possible_agents)}

    def render(self) -> None:
        """No rendering (``metadata["render_modes"]`` is empty)."""
        return None

    def close(self) -> None:
        self.engine = None


def event_log(steps: Iterable[Mapping[str, Mapping[str, Any]]]) -> EventLog:
    """The conflicts of an environment's episodes as an event log.

    Parameters
    ----------
    steps : iterable of dict
        The ``infos`` of every step (and reset) of one or more episodes of one
        :class:`ForagingEnv` (episodes are the log's trials), in any order.

    Returns
    -------
    EventLog
        The simulator's log of those episodes (:func:`lctgames.sim.foraging.result.conflict_log`).

    Raises
    ------
    LctInputError
        When the infos hold no conflict.
    """
    rows = [row for infos in steps for info in infos.values() for row in info.get("events", ())]
    if not rows:
        raise LctInputError("no conflict events in these infos")
    cols = {k: np.array([r[k] for r in rows]) for k in EVENT_FIELDS}
    for k in ("method", "opponent_method"):
        cols[k] = cols[k].astype(str)
    order = np.lexsort((cols["start"], cols["robot"], cols["trial"]))
    cols = {k: v[order] for k, v in cols.items()}
    return conflict_log(cols, int(np.max(cols["group_size"])))
