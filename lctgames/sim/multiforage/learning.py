"""Tabular Q-learning over (state, action) for many agents at once, counting policy changes.

One table per agent, stored flat as rows ``agent * n_states + state``; every call takes
arrays of distinct agent indices and acts on all of them in one NumPy pass.  The choice
and the initial tables are the shared helpers of :mod:`lctgames.learning.learners`
(:func:`~lctgames.learning.learners.epsilon_greedy`, :func:`~lctgames.learning.learners.init_q`:
uniform
random in [0, 1), i.e. a random initial policy).  The update is one-step Q-learning
(Watkins & Dayan 1992)::

    Q[s, a] <- Q[s, a] + alpha * (r + gamma * max_b Q[s', b] - Q[s, a])

A *policy change* (Balch 1999, §5) is an update after which the agent selects a
different action in the updated state (greedy action before != after; ties go to the
lowest index, as ``numpy.argmax``).

References
----------
Watkins, C. J. C. H. and Dayan, P. (1992), "Q-learning", Machine Learning 8:279-292.
Balch, "Reward and diversity in multirobot foraging" (Balch 1999) §5 (policy changes).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.validation import check_unit
from lctgames.errors import LctInputError
from lctgames.learning.learners import epsilon_greedy, init_q

__all__ = ["QTables"]


class QTables:
    """Q tables of ``n_agents`` agents over ``n_states`` states and ``n_actions`` actions.

    Parameters
    ----------
    n_agents, n_states, n_actions : int
    alpha, gamma : float in [0, 1]
        Learning rate and discount.
    rng : numpy.random.Generator
        Draws the random initial tables.
    q : array_like, shape (n_agents, n_states, n_actions), optional
        Start from these values instead (copied).

    Attributes
    ----------
    Q : ndarray, shape (n_agents, n_states, n_actions)
        A view of the tables (updated in place).
    """

    def __init__(
        self,
        n_agents: int,
        n_states: int,
        n_actions: int,
        *,
        alpha: float,
        gamma: float,
        rng: np.random.Generator,
        q: ArrayLike | None = None,
    ) -> None:
        self.n_agents, self.n_states, self.n_actions = int(n_agents), int(n_states), int(n_actions)
        if min(self.n_agents, self.n_states, self.n_actions) < 1:
            raise LctInputError("Q tables need at least one agent, state and action")
        self.alpha, self.gamma = check_unit("alpha", alpha), check_unit("gamma", gamma)
        shape = (self.n_agents, self.n_states, self.n_actions)
        if q is None:
            self._Qf = init_q(self.n_agents * self.n_states, self.n_actions, rng)
        else:
            q0 = np.array(q, dtype=float)
            if q0.shape != shape:
                raise LctInputError(f"initial Q must have shape {shape}, got {q0.shape}")
            if not np.all(np.isfinite(q0)):
                raise LctInputError("initial Q must be finite")
            self._Qf = q0.reshape(-1, self.n_actions)

    @property
    def Q(self) -> np.ndarray:
        return self._Qf.reshape(self.n_agents, self.n_states, self.n_actions)

    def policy(self) -> np.ndarray:
        """Greedy action of every agent in every state, shape (n_agents, n_states)."""
        return np.argmax(self.Q, axis=2)

    def choose(
        self, agents: ArrayLike, states: ArrayLike, epsilon: float, rng: np.random.Generator
    ) -> np.ndarray:
        """Epsilon-greedy action of each agent in its state."""
        rows = np.asarray(agents) * self.n_states + np.asarray(states)
        return epsilon_greedy(self._Qf[rows], epsilon, rng)

    def update(
        self,
        agents: ArrayLike,
        states: ArrayLike,
        actions: np.ndarray,
        rewards: np.ndarray,
        next_states: ArrayLike,
    ) -> np.ndarray:
        """One Q-learning step of each agent (each at most once).

        Returns
        -------
        ndarray of bool
            Where the update changed the agent's greedy action in ``states``.
        """
        base = np.asarray(agents) * self.n_states
        rows = base + np.asarray(states)
        nxt = self._Qf[base + np.asarray(next_states)].max(axis=1)
        before = np.argmax(self._Qf[rows], axis=1)
        q = self._Qf[rows, actions]
        self._Qf[rows, actions] = q + self.alpha * (rewards + self.gamma * nxt - q)
        return np.argmax(self._Qf[rows], axis=1) != before
