"""Stateless learners, vectorized over a population (arrays of agents x methods).

This module holds the shared implementation of the EI stateless Q-learning rule of
thesis Algorithm 1, used both by the population-learning simulations and by the
selectors of the built-in simulators.

References
----------
Thesis Algorithm 1 (EI stateless Q-learning): ``Q[a] <- Q[a] + rho * (R - gamma * Q[a])``
with reward ``R = -EI``, constant exploration ``beta``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["init_q", "ei_q_update", "epsilon_greedy"]


def init_q(n_agents: int, n_methods: int, rng: np.random.Generator) -> np.ndarray:
    """Initial Q table, uniform in [0, 1), shape ``(n_agents, n_methods)`` (thesis Alg. 1)."""
    return rng.random((n_agents, n_methods))


def ei_q_update(
    Q: np.ndarray,
    agents: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    rho: float,
    gamma: float,
) -> None:
    """Apply ``Q[i, a] <- Q[i, a] + rho * (r - gamma * Q[i, a])`` in place.

    Parameters
    ----------
    Q : ndarray, shape (n_agents, n_methods)
        The Q tables, updated in place.
    agents, actions, rewards : ndarray, shape (k,)
        Agent indices (each at most once), the method each used, and the reward
        (``-EI``) each received.
    rho, gamma : float
        Learning rate and discount of thesis Algorithm 1.
    """
    q = Q[agents, actions]
    Q[agents, actions] = q + rho * (rewards - gamma * q)


def epsilon_greedy(Q: np.ndarray, beta: float, rng: np.random.Generator) -> np.ndarray:
    """Choose one method per row of ``Q``: uniform with probability ``beta``, else argmax.

    Ties in the argmax go to the lowest index (as ``numpy.argmax``).
    """
    n, m = Q.shape
    greedy = np.argmax(Q, axis=1)
    explore = rng.random(n) < beta
    random_pick = rng.integers(0, m, size=n)
    return np.where(explore, random_pick, greedy)
