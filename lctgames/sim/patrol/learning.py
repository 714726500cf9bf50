"""Q-learning of the patrol agents (Hernández et al. 2012, §3-4): initial values, choice,
update, reward.

The pieces are plain functions on arrays, vectorised over agents, so the simulator
(:mod:`lctgames.sim.patrol.engine`) and the tests use the same code:

* :func:`initial_q` — the paper's ordering of the initial Q values, ``north`` first, then
  ``west`` or ``east``, ``south`` last, scaled by a multiplier;
* :func:`greedy_actions` — the action of highest Q among the open sides (random among
  ties), optionally ε-greedy;
* :func:`q_update` — one Q-learning step with the paper's learning rate ``α = 1/N(s, a)``;
* :func:`shaped_reward` — the paper's reward ``dot(s) + incrementalDots + λ``.

Tables have shape ``(agents, cells, 4 orientations, 4 actions)``: the state is the free
cell *and* the orientation in which the agent entered it (paper §2: "according to the
orientation in which each agent reaches a state it has four possible actions"); actions
and orientations are ``N, W, S, E`` (:data:`lctgames.sim.patrol.world.ACTIONS`).

References
----------
Hernández et al. (2012) §3 (Q-learning: ``Q(s,a) <- Q(s,a) + α[r + γ max_a' Q(s',a') - Q(s,a)]``, an
episode ends when all dots are eaten), §4 (initial values in the order N, W/E, S with
multipliers 1x, 10x, 100x, 1000x; γ = 0.1; ``α = 1/N(s,a)``; the reward
``dot(s) + incrementalDots + λ``, λ the ratio of eaten dots to explored states).
Watkins & Dayan 1992 (Q-learning).
"""

from __future__ import annotations

import numpy as np

from lctgames.core.validation import check_positive
from lctgames.errors import LctInputError
from lctgames.sim.grid import pick_true

__all__ = [
    "BASE_Q",
    "INCREMENTAL",
    "initial_q",
    "greedy_actions",
    "q_update",
    "shaped_reward",
]

#: Initial Q value of each action ``N, W, S, E`` before the multiplier: north above
#: west and east (equal, so the first choice between them is a coin toss), south last.
#: The paper gives only the order; these magnitudes are this package's choice.
BASE_Q = np.array([3.0, 2.0, 1.0, 2.0])

#: Readings of the paper's "incrementalDots" (see :func:`shaped_reward`).
INCREMENTAL = ("streak", "episode", "none")


def initial_q(n_agents: int, valid: np.ndarray, multiplier: float = 100.0) -> np.ndarray:
    """Initial Q tables ordered so that north is tried first, then west or east, south last.

    ``Q[agent, cell, orientation, action] = multiplier * BASE_Q[action]`` on the open
    sides of each cell; walls hold ``-inf`` (never chosen, never the max).

    Parameters
    ----------
    n_agents : int
    valid : ndarray of bool, shape (F, 4)
        Open sides of each free cell (:attr:`PatrolMap.valid`).
    multiplier : float > 0
        The paper's multiplier (1, 10, 100 or 1000; it chose 100).

    Returns
    -------
    ndarray, shape (n_agents, F, 4, 4)

    Examples
    --------
    >>> q = initial_q(1, np.array([[True, True, True, True]]), 10)
    >>> q[0, 0, 0].tolist()
    [30.0, 20.0, 10.0, 20.0]
    """
    m = check_positive("multiplier", multiplier)
    row = np.where(valid, m * BASE_Q, -np.inf)  # (F, 4)
    return np.broadcast_to(row[None, :, None, :], (n_agents, *valid.shape[:1], 4, 4)).copy()


def greedy_actions(
    q: np.ndarray,
    valid: np.ndarray,
    u_tie: np.ndarray,
    epsilon: float = 0.0,
    u_explore: np.ndarray | None = None,
    u_action: np.ndarray | None = None,
) -> np.ndarray:
    """The action of highest Q of each agent, uniformly at random among ties.

    Parameters
    ----------
    q : ndarray, shape (k, 4)
        Q values of each agent's current state.
    valid : ndarray of bool, shape (k, 4)
        Open sides of each agent's cell (at least one per row).
    u_tie : ndarray, shape (k,)
        Uniforms in [0, 1) that break ties.
    epsilon : float in [0, 1]
        With this probability (``u_explore < epsilon``) a uniformly random open side
        instead (``u_action`` picks it).  The paper explores through its initial values
        only (``epsilon = 0``).
    u_explore, u_action : ndarray, shape (k,), optional
        Uniforms in [0, 1) for exploring; needed when ``epsilon > 0``.

    Returns
    -------
    ndarray of int, shape (k,)

    Raises
    ------
    TypeError
        ``epsilon > 0`` without ``u_explore`` and ``u_action``.
    """
    masked = np.where(valid, q, -np.inf)
    best = masked.max(axis=1, keepdims=True)
    act = pick_true(masked == best, u_tie)
    if epsilon > 0:
        if u_explore is None or u_action is None:
            raise TypeError("greedy_actions needs u_explore and u_action when epsilon > 0")
        explore = u_explore < epsilon
        act = np.where(explore, pick_true(valid, u_action), act)
    return act


def q_update(
    Q: np.ndarray,
    N: np.ndarray,
    agents: np.ndarray,
    cells: np.ndarray,
    oris: np.ndarray,
    acts: np.ndarray,
    rewards: np.ndarray,
    next_cells: np.ndarray,
    terminal: np.ndarray,
    gamma: float,
) -> tuple[np.ndarray, np.ndarray]:
    """One Q-learning step of each agent, in place, with ``α = 1/N(s, a)``.

    For agent ``i`` in state ``s = (cells[i], oris[i])`` that took action ``a = acts[i]``,
    got ``r = rewards[i]`` and reached ``s' = (next_cells[i], a)`` (it entered the next
    cell moving in direction ``a``)::

        N(s, a) += 1
        Q(s, a) += (r + γ max_a' Q(s', a') - Q(s, a)) / N(s, a)

    with ``max_a' Q(s', a') = 0`` when ``terminal[i]`` (the step ate the last dot).
    With ``α = 1`` at the first visit the initial value is replaced by the first target.

    Parameters
    ----------
    Q, N : ndarray, shape (A, F, 4, 4)
        Tables of all agents (changed in place); walls of ``Q`` hold ``-inf``.
    agents : ndarray of int, shape (k,)
        Distinct agents that made a move of their own choice.
    cells, oris, acts, rewards, next_cells, terminal : ndarray, shape (k,)
    gamma : float in [0, 1]

    Returns
    -------
    target, discounted : ndarray, shape (k,)
        ``r + γ max Q(s')`` and the ``γ max Q(s')`` part (0 when terminal).

    References
    ----------
    Hernández et al. (2012) §3 (the update rule) and §4 (``α(Q(s,a)) = 1/N(s,a)``, ``N(s,a)`` the
    number of times action ``a`` was selected in state ``s``).
    """
    nxt = Q[agents, next_cells, acts].max(axis=1)
    discounted = np.where(terminal, 0.0, gamma * nxt)
    target = rewards + discounted
    N[agents, cells, oris, acts] += 1
    n = N[agents, cells, oris, acts]
    old = Q[agents, cells, oris, acts]
    Q[agents, cells, oris, acts] = old + (target - old) / n
    return target, discounted


def shaped_reward(
    dot: np.ndarray,
    streak: np.ndarray,
    eaten_so_far: np.ndarray,
    eaten: np.ndarray,
    explored: np.ndarray,
    incremental: str = "streak",
) -> np.ndarray:
    """The paper's shaped reward ``dot(s) + incrementalDots + λ`` of each agent.

    Parameters
    ----------
    dot : ndarray, shape (k,)
        Value of the dot the agent ate on entering its cell (0: none there, or already
        eaten as far as the agent knows).
    streak : ndarray of int, shape (k,)
        Dots the agent ate on consecutive steps *before* this one.
    eaten_so_far : ndarray of int, shape (k,)
        Dots the agent ate earlier in this episode.
    eaten, explored : ndarray, shape (k,)
        Dots eaten and states explored (after this step) as the agent knows them: the
        team's counts when the agents share what they explored, its own otherwise.
    incremental : {"streak", "episode", "none"}
        The reading of "incrementalDots", paid only on a step that eats a dot:

        ``streak`` (default)
            the dots eaten on the consecutive steps just before (``dot(s)`` of a lone
            dot gets nothing extra; the third dot in a row gets 2): a bonus for
            following an uneaten path;
        ``episode``
            the dots the agent ate earlier in the episode (grows through the episode);
        ``none``
            nothing (``dot(s) + λ``).

    Returns
    -------
    ndarray, shape (k,)
        ``dot + incremental + λ`` with ``λ = eaten / explored`` (0 while nothing is
        explored).

    Notes
    -----
    The paper (§4) writes "the value of the shaped reinforcement signal used in our
    approach is the result of the expression ``dot(s) + incrementalDots + λ``, where λ is
    the ratio between the number of eaten dots and the number of explored states", and
    does not define ``incrementalDots``; the three readings above are this package's.

    Examples
    --------
    Third dot in a row, 9 dots eaten of 12 states explored:

    >>> shaped_reward(np.array([1]), np.array([2]), np.array([8]), np.array([9]),
    ...               np.array([12])).tolist()
    [3.75]
    """
    dot = np.asarray(dot, dtype=float)
    ate = dot > 0
    if incremental == "streak":
        extra = np.where(ate, streak, 0)
    elif incremental == "episode":
        extra = np.where(ate, eaten_so_far, 0)
    elif incremental == "none":
        extra = np.zeros_like(dot)
    else:
        raise LctInputError(
            f"unknown incremental-dots rule {incremental!r}; choose one of {INCREMENTAL}"
        )
    explored = np.asarray(explored, dtype=float)
    lam = np.divide(eaten, explored, out=np.zeros_like(explored), where=explored > 0)
    return dot + extra + lam
