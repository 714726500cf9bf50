"""EI method selectors for discrete-state simulators: SSL, MSL1, MSL2, random and fixed.

Every selector here has the same two calls, vectorized over the agents of a batch of
trials (flat agent index ``trial * n_agents + agent``):

* ``conflict(agents, states, now, rng)`` when conflicts begin (``agents`` distinct flat
  indices, ``states`` the observed state of each, ``now`` the step) -> method index of each;
* ``resolved(agents, now, cost)`` when they end, with the resources spent (``cost``).

The learners implement the EI reinforcement rules of the thesis:

``SSL`` (single-state learning, thesis Algorithm 1)
    One ``Q[a]`` row per agent.  At each conflict after the first the previous cycle is
    closed: ``t_a = SolvingTime - BgnCycleTime``, ``t_p = now - SolvingTime``,
    ``EI = (t_a + w * Cost) / (t_a + t_p)`` and ``Q[a_prev] += rho * (-EI - gamma Q[a_prev])``;
    then a method is chosen ε-greedily with exploration ``beta``.
``MSL1`` (thesis Algorithm 2 with ``cci = s``)
    ``Q[s, a]``; **one cycle per state**.  A conflict that began in state ``s`` keeps
    measuring its passive interval until the agent is next in conflict *in state s*
    (conflicts in other states in between are tracked separately, and their time counts
    as passive time of the ``s`` cycle).  Closing it updates ``Q[s, a_s]``.
``MSL2`` (thesis Algorithm 2 with ``cci = null``)
    ``Q[s, a]``; **one cycle at a time**.  A cycle begun in state ``w`` ends at the next
    conflict wherever it happens (state ``s``); closing it updates ``Q[w, a_w]``; the new
    method is chosen from ``Q[s, :]``.

All three keep the bookkeeping of Algorithm 2 (``Count``, ``BgnCycleTime``,
``SolvingTime``, ``Cost``, ``SelectedMethod``, ``ConflictState``) in arrays of shape
``(agents, slots)`` — ``slots = n_states`` for MSL1, 1 otherwise — and apply the update and
the choice with the shared single-state rule of :mod:`lctgames.learners`
(:func:`~lctgames.learners.ei_q_update`, :func:`~lctgames.learners.epsilon_greedy`,
:func:`~lctgames.learners.init_q`) on the table flattened to ``(agents * states,
methods)``: row ``agent * n_states + state``.  SSL is that code with one state.

References
----------
Thesis Algorithm 1 (stateless EI Q-learning), Algorithm 2 and §6.2 (MSL1 and MSL2);
defaults beta = 0.2, rho = 0.8, gamma = 1.0 (thesis §6.2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lctgames.errors import LctInputError
from lctgames.learners import ei_q_update, epsilon_greedy, init_q

__all__ = [
    "VARIANTS",
    "EILearner",
    "RandomChooser",
    "FixedChooser",
    "PolicyChooser",
    "SelectorSpec",
    "parse_selector",
]

#: Learning variants: single-state, one cycle per state, one cycle at a time.
VARIANTS = ("ssl", "msl1", "msl2")


def _check_unit(name: str, value: float) -> float:
    value = float(value)
    if not (math.isfinite(value) and 0.0 <= value <= 1.0):
        raise LctInputError(f"{name} must be in [0, 1], got {value!r}")
    return value


class EILearner:
    """Mutable EI learning state of a batch of agents (SSL, MSL1 or MSL2).

    Parameters
    ----------
    variant : {"ssl", "msl1", "msl2"}
    n_agents, n_states, n_methods : int
        Flat number of agents (all trials), observed states, coordination methods.
        SSL ignores the states (its table has one row per agent).
    beta, rho, gamma : float in [0, 1]
        Exploration, learning rate and discount (thesis: 0.2, 0.8, 1.0).
    weight : float >= 0
        Cost weight ``w`` in ``EI = (t_a + w * Cost) / (t_a + t_p)``.
    rng : numpy.random.Generator
        Draws the initial Q values (uniform in [0, 1), thesis Algorithms 1 and 2).
    Q : ndarray, shape (n_agents, S, n_methods), optional
        Start from these Q values instead (copied), e.g. carried over from an earlier run.

    Attributes
    ----------
    Q : ndarray, shape (n_agents, S, n_methods)
        The learned values (``-EI`` estimates); ``S = 1`` for SSL.
    n_updates : ndarray, shape (n_agents, S, n_methods)
        How many times each entry was updated.

    References
    ----------
    Thesis Algorithm 1 and Algorithm 2 (§6.2).
    """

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
        weight: float = 1.0,
        rng: np.random.Generator,
        Q: np.ndarray | None = None,
    ):
        if variant not in VARIANTS:
            raise LctInputError(f"unknown EI variant {variant!r}; choose one of {VARIANTS}")
        if n_agents < 1 or n_states < 1 or n_methods < 1:
            raise LctInputError(
                f"need >= 1 agent, state and method, got {n_agents}, {n_states}, {n_methods}"
            )
        self.variant = variant
        self.beta = _check_unit("beta", beta)
        self.rho = _check_unit("rho", rho)
        self.gamma = _check_unit("gamma", gamma)
        w = float(weight)
        if not (math.isfinite(w) and w >= 0):
            raise LctInputError(f"cost weight must be a finite number >= 0, got {weight!r}")
        self.weight = w
        self.n_states = n_states
        S = 1 if variant == "ssl" else n_states
        self.S = S
        self.n_methods = n_methods
        if Q is None:
            self._Qf = init_q(n_agents * S, n_methods, rng)
        else:
            Q = np.array(Q, dtype=float)
            if Q.shape != (n_agents, S, n_methods):
                raise LctInputError(
                    f"initial Q must have shape {(n_agents, S, n_methods)}, got {Q.shape}"
                )
            self._Qf = Q.reshape(n_agents * S, n_methods)
        self.n_updates = np.zeros((n_agents, S, n_methods), dtype=np.int64)
        slots = n_states if variant == "msl1" else 1
        shape = (n_agents, slots)
        self.count = np.zeros(shape, dtype=np.int64)
        self.bgn = np.zeros(shape)
        self.solving = np.zeros(shape)
        self.cost = np.zeros(shape)
        self.method = np.zeros(shape, dtype=np.int64)
        self.cstate = np.zeros(shape, dtype=np.int64)
        # the slot of each agent's conflict in progress (set at conflict, used at resolved)
        self._open_slot = np.zeros(n_agents, dtype=np.int64)

    @property
    def Q(self) -> np.ndarray:
        return self._Qf.reshape(-1, self.S, self.n_methods)

    @property
    def name(self) -> str:
        return self.variant

    def _row(self, agents: np.ndarray, states: np.ndarray) -> np.ndarray:
        if self.S == 1:
            return agents
        return agents * self.S + states

    def conflict(self, agents, states, now, rng: np.random.Generator) -> np.ndarray:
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

        Returns
        -------
        ndarray of int, shape (k,)
            The chosen method of each agent.
        """
        agents = np.asarray(agents, dtype=np.int64)
        states = np.asarray(states, dtype=np.int64)
        if agents.size == 0:
            return np.zeros(0, dtype=np.int64)
        if np.any((states < 0) | (states >= self.n_states)):
            raise LctInputError(f"state out of range 0..{self.n_states - 1}")
        slot = states if self.variant == "msl1" else np.zeros_like(agents)
        now = np.broadcast_to(np.asarray(now, dtype=float), agents.shape)
        has = self.count[agents, slot] > 0
        a, sl = agents[has], slot[has]
        if a.size:
            ta = self.solving[a, sl] - self.bgn[a, sl]
            tp = now[has] - self.solving[a, sl]
            ei = (ta + self.weight * self.cost[a, sl]) / (ta + tp)
            w = self.cstate[a, sl]
            act = self.method[a, sl]
            ei_q_update(self._Qf, self._row(a, w), act, -ei, self.rho, self.gamma)
            self.n_updates[a, w if self.S > 1 else 0, act] += 1
        self.count[agents, slot] += 1
        self.bgn[agents, slot] = now
        self.cstate[agents, slot] = states
        choice = epsilon_greedy(self._Qf[self._row(agents, states)], self.beta, rng)
        self.method[agents, slot] = choice
        self._open_slot[agents] = slot
        return choice

    def resolved(self, agents, now, cost) -> None:
        """Record the solving time and the cost of each agent's conflict in progress."""
        agents = np.asarray(agents, dtype=np.int64)
        sl = self._open_slot[agents]
        self.solving[agents, sl] = now
        self.cost[agents, sl] = cost


class RandomChooser:
    """RND: a uniformly random method at every conflict (thesis baseline)."""

    name = "rnd"

    def __init__(self, n_methods: int):
        self.n_methods = n_methods

    def conflict(self, agents, states, now, rng):
        return rng.integers(0, self.n_methods, size=len(agents))

    def resolved(self, agents, now, cost):
        pass


class FixedChooser:
    """Always the same method (index ``index``)."""

    def __init__(self, index: int, label: str):
        self.index = index
        self.name = label

    def conflict(self, agents, states, now, rng):
        return np.full(len(agents), self.index, dtype=np.int64)

    def resolved(self, agents, now, cost):
        pass


class PolicyChooser:
    """A fixed per-state policy: method ``table[s]`` in state ``s`` (a baseline)."""

    def __init__(self, table, label: str):
        self.table = np.asarray(table, dtype=np.int64)
        self.name = label

    def conflict(self, agents, states, now, rng):
        return self.table[np.asarray(states, dtype=np.int64)]

    def resolved(self, agents, now, cost):
        pass


@dataclass(frozen=True)
class SelectorSpec:
    """What a user asks for: ``kind`` in ``ssl, msl1, msl2, rnd, fixed, policy``.

    ``method`` is the method label of ``fixed``, or for ``policy`` the method label of
    each state in order, separated by ``;``.
    """

    kind: str
    method: str = ""
    beta: float = 0.2
    rho: float = 0.8
    gamma: float = 1.0
    weight: float = 1.0

    def __post_init__(self):
        if self.kind not in VARIANTS + ("rnd", "fixed", "policy"):
            raise LctInputError(f"unknown selector kind {self.kind!r}")
        for n in ("beta", "rho", "gamma"):
            _check_unit(n, getattr(self, n))

    @property
    def label(self) -> str:
        if self.kind == "fixed":
            return self.method
        if self.kind == "policy":
            return f"policy:{self.method}"
        return self.kind

    def make(self, n_agents: int, n_states: int, labels, rng, Q=None):
        """The mutable selector for ``n_agents`` flat agents over methods ``labels``."""
        labels = tuple(labels)
        if self.kind in VARIANTS:
            return EILearner(
                self.kind,
                n_agents,
                n_states,
                len(labels),
                beta=self.beta,
                rho=self.rho,
                gamma=self.gamma,
                weight=self.weight,
                rng=rng,
                Q=Q,
            )
        if self.kind == "rnd":
            return RandomChooser(len(labels))
        if self.kind == "policy":
            names = self.method.split(";")
            if len(names) != n_states:
                raise LctInputError(
                    f"a policy needs one method per state ({n_states}), got {len(names)}"
                )
            bad = [m for m in names if m not in labels]
            if bad:
                raise LctInputError(
                    f"policy method {bad[0]!r} is not among the methods {', '.join(labels)}"
                )
            return PolicyChooser([labels.index(m) for m in names], self.label)
        if self.method not in labels:
            raise LctInputError(
                f"fixed method {self.method!r} is not among the methods {', '.join(labels)}"
            )
        return FixedChooser(labels.index(self.method), self.method)


def parse_selector(text: str, *, canonical=None, **params) -> SelectorSpec:
    """Parse ``ssl``, ``msl1``, ``msl2``, ``rnd``, ``fixed:<method>``, a bare method label,
    or ``policy:<method of state 0>;<method of state 1>;...`` (a fixed per-state policy).

    Parameters
    ----------
    text : str
    canonical : callable, optional
        Maps a method name to its canonical label (e.g. ``"wait"`` -> ``"wait:2"``).
    **params
        ``beta``, ``rho``, ``gamma``, ``weight`` for the learners.

    Raises
    ------
    LctInputError
        For an empty or unknown name.
    """
    s = str(text).strip().lower()
    if not s:
        raise LctInputError("empty selector name")
    if s in VARIANTS:
        return SelectorSpec(s, **params)
    if s in ("rnd", "random-selection"):
        return SelectorSpec("rnd", **params)
    head, sep, rest = s.partition(":")
    if head == "policy" and sep:
        names = [m.strip() for m in rest.split(";")]
        if canonical is not None:
            names = [canonical(m) for m in names]
        return SelectorSpec("policy", ";".join(names), **params)
    name = rest.strip() if head == "fixed" and sep else s
    if canonical is not None:
        name = canonical(name)
    return SelectorSpec("fixed", name, **params)
