"""The EI learner of the simulators: thesis Algorithms 1 (SSL) and 2 (MSL1, MSL2).

This is the one implementation of EI reinforcement learning over conflicts used by every
simulator (foraging, maze, paths).  It is vectorised over the flat agents of a batch of
trials (``trial * n_agents + agent``) and satisfies
:class:`lctgames.sim.contract.SelectorState`:

* ``conflict(agents, states, now, rng)`` when conflicts begin: close each agent's tracked
  cycle and update Q with its EI, then choose a method ε-greedily;
* ``resolved(agents, now, cost)`` when they end, with the resources spent;
* ``initial(n, rng)``: the method held before the first conflict (ε-greedy on the initial Q);
* ``close(agents, now)``: close the open cycles at the end of the task.

Variants
--------
``ssl`` (single-state learning, thesis Algorithm 1)
    One ``Q[a]`` row per agent.  At each conflict after the first the previous cycle is
    closed: ``t_a = SolvingTime - BgnCycleTime``, ``t_p = now - SolvingTime``,
    ``EI = (t_a + w * Cost) / (t_a + t_p)`` and ``Q[a_prev] += rho * (-EI - gamma Q[a_prev])``;
    then a method is chosen ε-greedily with exploration ``beta``.  The observed states are
    ignored.
``msl1`` (thesis Algorithm 2 with ``cci = s``)
    ``Q[s, a]``; **one cycle per state**.  A conflict that began in state ``s`` keeps
    measuring its passive interval until the agent is next in conflict *in state s*
    (conflicts in other states in between are tracked separately, and their time counts
    as passive time of the ``s`` cycle).  Closing it updates ``Q[s, a_s]``.
``msl2`` (thesis Algorithm 2 with ``cci = null``)
    ``Q[s, a]``; **one cycle at a time**.  A cycle begun in state ``w`` ends at the next
    conflict wherever it happens (state ``s``); closing it updates ``Q[w, a_w]``; the new
    method is chosen from ``Q[s, :]``.

All three keep the bookkeeping of Algorithm 2 (``Count``, ``BgnCycleTime``,
``SolvingTime``, ``Cost``, ``SelectedMethod``, ``ConflictState``) in arrays of shape
``(agents, slots)`` — ``slots = n_states`` for MSL1, 1 otherwise — and apply the update and
the choice with the shared rule of :mod:`lctgames.learning.learners`
(:func:`~lctgames.learning.learners.ei_q_update`,
:func:`~lctgames.learning.learners.epsilon_greedy`,
:func:`~lctgames.learning.learners.init_q`) on the table flattened to ``(agents * S, methods)``:
row ``agent * S + state``.

Rewards
-------
By default each closed cycle updates Q with ``-EI`` (selfish EI).  With a
:class:`~lctgames.sim.pair_rewards.TeamReward` the learner pairs each cycle with the
opponent's cycle of the same conflict (the simulator passes the opponents to
``conflict``) and learns from the pair's team reward ``-(EI_i + EI_j)`` or the aligned
reward ``-(EI_i + EI_j) + b_i`` (:mod:`lctgames.sim.pair_rewards`); an oracle update may
wait for the opponent's cycle to close, so updates can arrive after the agent's next
choice.  The random stream is the same for every reward.

Two choices where the simulators' earlier, separate learners differed: the initial Q
values are always drawn (uniform in [0, 1), Algorithm 1), also when ``q_init`` replaces
them, so the random stream — and with it the simulated world — does not depend on
whether tables are given; and a cycle of zero length (a new conflict at the instant the
previous one began) is a simulator error, not a silently huge or NaN EI.

References
----------
Thesis Algorithm 1 (stateless EI Q-learning), Algorithm 2 and §6.2 (MSL1 and MSL2);
defaults beta = 0.2, rho = 0.8, gamma = 1.0 (thesis §4.2, §6.2).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import LEARNING_RATE, PROBABILITY, WEIGHT
from lctgames.errors import LctInputError
from lctgames.learning.learners import ei_q_update, epsilon_greedy, init_q
from lctgames.sim.pair_rewards import PairRewards, TeamReward

__all__ = ["VARIANTS", "EILearner", "check_learner_params"]

#: Learning variants: single-state, one cycle per state, one cycle at a time.
VARIANTS = ("ssl", "msl1", "msl2")


def check_learner_params(
    beta: float, rho: float, gamma: float, weight: float
) -> tuple[float, float, float, float]:
    """Validate EI learner parameters with the shared rules of :mod:`lctgames.core.validation`:
    ``beta`` and ``gamma`` in [0, 1], the learning rate ``rho`` in (0, 1] (``rho = 0``
    would never learn), the cost ``weight`` >= 0.

    Returns them as floats.

    Raises
    ------
    LctInputError
        A value that is not a number or out of range (the message names it).
    """
    return (
        PROBABILITY.check("beta", beta),
        LEARNING_RATE.check("rho", rho),
        PROBABILITY.check("gamma", gamma),
        WEIGHT.check("EI cost weight", weight),
    )


class EILearner:
    """Mutable EI learning state of a batch of agents (SSL, MSL1 or MSL2).

    Parameters
    ----------
    variant : {"ssl", "msl1", "msl2"}
    n_agents, n_states, n_methods : int
        Flat number of agents (all trials), observed states, coordination methods.
        SSL ignores the states (its table has one row per agent).
    beta, rho, gamma : float
        Exploration in [0, 1], learning rate in (0, 1] and discount in [0, 1] (thesis:
        0.2, 0.8, 1.0).
    weight : float >= 0
        Cost weight ``w`` in ``EI = (t_a + w * Cost) / (t_a + t_p)``.
    rng : numpy.random.Generator
        Draws the initial Q values (uniform in [0, 1), thesis Algorithms 1 and 2).
    q_init : ndarray, shape (n_agents, S, n_methods), optional
        Start from these Q values instead (copied), e.g. carried over from an earlier run;
        for SSL also shape ``(n_agents, n_methods)``.  The random initial values are still
        drawn (see the module notes).
    reward : TeamReward, optional
        Learn from the team or aligned reward of each cycle instead of ``-EI``
        (:mod:`lctgames.sim.pair_rewards`; the simulator must name the opponents).
    labels, key : optional
        The method labels and the domain's method key, to find a default-method
        baseline of ``reward``.

    Attributes
    ----------
    q : ndarray, shape (n_agents, S, n_methods)
        The learned values (``-EI`` estimates); ``S = 1`` for SSL.  A view: the learner
        updates it in place.
    n_updates : ndarray, shape (n_agents, S, n_methods)
        How many times each entry was updated.

    References
    ----------
    Thesis Algorithm 1 and Algorithm 2 (§6.2).
    """

    learns = True

    def __init__(
        self,
        variant: str,
        n_agents: int,
        n_states: int,
        n_methods: int,
        *,
        beta: float = 0.2,
        rho: float = 0.8,
        gamma: float = 1.0,
        weight: float = 0.0,
        rng: np.random.Generator,
        q_init: np.ndarray | None = None,
        reward: TeamReward | None = None,
        labels: Sequence[str] | None = None,
        key: Callable[[str], Hashable] | None = None,
    ) -> None:
        if variant not in VARIANTS:
            raise LctInputError(f"unknown EI variant {variant!r}; choose one of {VARIANTS}")
        if n_agents < 1 or n_states < 1 or n_methods < 1:
            raise LctInputError(
                f"need >= 1 agent, state and method, got {n_agents}, {n_states}, {n_methods}"
            )
        self.variant = variant
        self.beta, self.rho, self.gamma, self.weight = check_learner_params(
            beta, rho, gamma, weight
        )
        self.n_states = n_states
        S = 1 if variant == "ssl" else n_states
        self.S = S
        self.n_methods = n_methods
        self._Qf = init_q(n_agents * S, n_methods, rng)
        if q_init is not None:
            self._Qf[...] = self._check_q(q_init, n_agents).reshape(n_agents * S, n_methods)
        self.n_updates = np.zeros((n_agents, S, n_methods), dtype=np.int64)
        slots = n_states if variant == "msl1" else 1
        self.slots = slots
        shape = (n_agents, slots)
        self.count = np.zeros(shape, dtype=np.int64)
        self.bgn = np.zeros(shape)
        self.solving = np.zeros(shape)
        self.cost = np.zeros(shape)
        self.method = np.zeros(shape, dtype=np.int64)
        self.cstate = np.zeros(shape, dtype=np.int64)
        # flat views, indexed by cell = agent * slots + slot (1-D gathers are faster)
        self._count, self._bgn, self._solving, self._cost, self._method, self._cstate = (
            x.reshape(-1)
            for x in (self.count, self.bgn, self.solving, self.cost, self.method, self.cstate)
        )
        self._updates = self.n_updates.reshape(-1)
        # the cell of each agent's conflict in progress (set at conflict, used at resolved)
        self._open_cell = np.zeros(n_agents, dtype=np.int64)
        self.reward = reward
        self.pairs = None
        if reward is not None:
            labels = tuple(labels) if labels is not None else tuple(map(str, range(n_methods)))
            if len(labels) != n_methods:
                raise LctInputError(f"need {n_methods} method labels, got {len(labels)}")
            self.pairs = PairRewards(
                reward, n_agents, n_agents * slots, n_methods, reward.weights(labels, key)
            )

    def _check_q(self, q_init, n_agents: int) -> np.ndarray:
        want = (n_agents, self.S, self.n_methods)
        try:
            q = np.array(q_init, dtype=float)
        except (TypeError, ValueError):
            raise LctInputError("initial Q tables must be an array of numbers") from None
        if self.S == 1 and q.shape == (n_agents, self.n_methods):
            q = q[:, None, :]
        if q.shape != want:
            raise LctInputError(f"initial Q tables must have shape {want}, got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise LctInputError("initial Q tables must be finite")
        return q

    @property
    def q(self) -> np.ndarray:
        return self._Qf.reshape(-1, self.S, self.n_methods)

    def _row(self, agents: np.ndarray, states: np.ndarray) -> np.ndarray:
        if self.S == 1:
            return agents
        return agents * self.S + states

    def _learn(self, cell: np.ndarray, now: np.ndarray) -> None:
        """Close the cycles of the bookkeeping cells ``cell`` at ``now`` and update Q."""
        bgn, solving = self._bgn[cell], self._solving[cell]
        ta = solving - bgn
        if np.any(now <= bgn):
            bad = (cell // self.slots)[now <= bgn]
            raise ValueError(
                f"EI cycle of zero length for agents {bad[:5].tolist()}: a conflict must "
                "begin strictly after the agent's previous conflict began"
            )
        tp = now - solving
        ei = (ta + self.weight * self._cost[cell]) / (ta + tp)
        a = cell // self.slots
        row = self._row(a, self._cstate[cell])
        act = self._method[cell]
        if self.pairs is None:
            ei_q_update(self._Qf, row, act, -ei, self.rho, self.gamma)
            self._updates[row * self.n_methods + act] += 1
        else:
            self._apply(*self.pairs.closed(cell, a, row, act, ei))

    def _apply(self, rows, acts, rewards) -> None:
        """Q updates in the order given; one entry updated twice gets both, in turn."""
        flat = rows * self.n_methods + acts
        while flat.size:
            _, first = np.unique(flat, return_index=True)
            ei_q_update(self._Qf, rows[first], acts[first], rewards[first], self.rho, self.gamma)
            np.add.at(self._updates, flat[first], 1)
            rest = np.ones(flat.size, dtype=bool)
            rest[first] = False
            flat, rows, acts, rewards = flat[rest], rows[rest], acts[rest], rewards[rest]

    def conflict(
        self,
        agents: np.ndarray,
        states: np.ndarray,
        now: ArrayLike,
        rng: np.random.Generator,
        opponents: np.ndarray | None = None,
    ) -> np.ndarray:
        """Close the tracked cycle of each agent (if any), then choose its method.

        Parameters
        ----------
        agents : ndarray of int, shape (k,)
            Distinct flat agent indices.
        states : ndarray of int, shape (k,)
            Observed state of each at this conflict.
        now : float or ndarray
            Time of the conflict (``EndCycleTime`` of the closed cycle).
        rng : numpy.random.Generator
            For the ε-greedy choice.
        opponents : ndarray of int, shape (k,), optional
            Flat index of each agent's opponent (-1: none); used by a team reward
            (:mod:`lctgames.sim.pair_rewards`), ignored by selfish learning.

        Returns
        -------
        ndarray of int, shape (k,)
            The chosen method of each agent.
        """
        agents = np.asarray(agents, dtype=np.int64)
        states = np.asarray(states, dtype=np.int64)
        if agents.size == 0:
            return np.zeros(0, dtype=np.int64)
        if self.S > 1 and np.any((states < 0) | (states >= self.n_states)):
            raise LctInputError(f"state out of range 0..{self.n_states - 1}")
        if self.pairs is not None:
            self.pairs.check(agents, opponents)
        cell = agents * self.slots + states if self.slots > 1 else agents
        now = np.broadcast_to(np.asarray(now, dtype=float), agents.shape)
        has = self._count[cell] > 0
        if has.any():
            self._learn(cell[has], now[has])
        self._count[cell] += 1
        self._bgn[cell] = now
        self._cstate[cell] = states
        choice = epsilon_greedy(self._Qf[self._row(agents, states)], self.beta, rng)
        self._method[cell] = choice
        self._open_cell[agents] = cell
        if self.pairs is not None:
            self.pairs.begin(agents, cell, choice, opponents)
        return choice

    def resolved(self, agents: np.ndarray, now: ArrayLike, cost: ArrayLike) -> None:
        """Record the solving time and the cost of each agent's conflict in progress."""
        agents = np.asarray(agents, dtype=np.int64)
        cell = self._open_cell[agents]
        self._solving[cell] = now
        self._cost[cell] = cost
        if self.pairs is not None:
            self.pairs.end(agents)

    def initial(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """ε-greedy choice on the initial Q (state 0) of agents ``0..n-1``."""
        agents = np.arange(n)
        return epsilon_greedy(self._Qf[self._row(agents, np.zeros_like(agents))], self.beta, rng)

    def close(self, agents: np.ndarray, now: ArrayLike) -> None:
        """Close every open cycle of ``agents`` at ``now`` (end of task) and update Q."""
        agents = np.asarray(agents, dtype=np.int64)
        a, sl = np.nonzero(self.count[agents] > 0)
        if a.size:
            cell = agents[a] * self.slots + sl
            self._learn(cell, np.broadcast_to(np.asarray(now, dtype=float), cell.shape))
            self._count[cell] = 0
        if self.pairs is not None:
            self._apply(*self.pairs.flush(agents))
