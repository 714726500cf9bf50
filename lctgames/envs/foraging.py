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

from lctgames.envs.base import REWARDS, ConflictEnv, CycleRewards, info_rows
from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.sim.foraging.config import ForagingConfig
from lctgames.sim.foraging.engine import Engine
from lctgames.sim.foraging.methods import method_key
from lctgames.sim.foraging.result import conflict_log
from lctgames.sim.foraging.world import Run

__all__ = ["REWARDS", "ForagingEnv", "event_log"]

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


class ForagingEnv(ConflictEnv):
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

    config_type = ForagingConfig
    config: ForagingConfig
    default_weight = 0.0
    method_key = staticmethod(method_key)
    engine: Engine | None

    def _world(self, config: ForagingConfig) -> tuple[tuple[str, ...], float, float]:
        if config.stop_when_done:
            raise LctInputError(
                "the foraging environment runs every episode to its horizon: a world with "
                "stop_when_done (the aibo preset) is not supported; use respawn or a longer trial"
            )
        self._parts = 0
        return config.methods, config.n_agents - 1, config.horizon

    def _start(self, state: CycleRewards, rng: np.random.Generator) -> None:
        self.engine = Engine(Run(self.config, 1), state, rng)
        self._parts = 0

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
        eng = self.engine
        assert eng is not None
        w, c = eng.world, eng.conflicts
        x, y = w.x[0], w.y[0]
        d2 = (x[:, None] - x[None, :]) ** 2 + (y[:, None] - y[None, :]) ** 2
        near = np.sum(d2 < self.config.density_radius**2, axis=1) - 1  # not itself
        return self.observations(c.cf[0] >= 0, near, eng.now)


def event_log(steps: Iterable[Mapping[str, Mapping[str, Any]]]) -> EventLog:
    """The event log of :class:`ForagingEnv` episodes: what the simulator writes for them
    (:func:`lctgames.sim.foraging.result.conflict_log`; episodes are its trials).

    ``steps`` are the ``infos`` of the episodes' steps (and resets), in any order;
    :class:`~lctgames.errors.LctInputError` when they hold no conflict.
    """
    rows = info_rows(steps)
    cols = {k: np.array([r[k] for r in rows]) for k in EVENT_FIELDS}
    for k in ("method", "opponent_method"):
        cols[k] = cols[k].astype(str)
    order = np.lexsort((cols["start"], cols["robot"], cols["trial"]))
    cols = {k: v[order] for k, v in cols.items()}
    return conflict_log(cols, int(np.max(cols["group_size"])))
