"""Fixed policies over the nine-bit perceptual states: a hand-coded foraging strategy, and
any policy as a Q table (to evaluate it with :func:`~lctgames.sim.multiforage.run_teams`'s
``q_init``)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError
from lctgames.sim.multiforage.config import BEHAVIOURS, N_STATES
from lctgames.sim.multiforage.world import state_bits

__all__ = ["hand_coded_policy", "policy_q"]


def hand_coded_policy() -> np.ndarray:
    """A homogeneous hand-coded foraging strategy over the nine-bit states.

    Carrying: go to the bin of the carried colour and, once close enough to drop into it,
    switch to ``wander`` (which opens the gripper).  Empty-handed: acquire the visible
    colour (red first when both are visible), else ``wander``.  Balch 1999 §5 plots the best
    hand-coded (homogeneous) strategy of Balch 1999 for comparison; this is a strategy of
    that kind, not Balch's own code.

    Returns
    -------
    ndarray of int, shape (states,)
        Behaviour index per state.
    """
    b = state_bits(np.arange(N_STATES))
    pol = np.full(N_STATES, BEHAVIOURS.index("wander"))
    pol[b["blue_visible"]] = BEHAVIOURS.index("acquire_blue")
    pol[b["red_visible"]] = BEHAVIOURS.index("acquire_red")
    for colour in ("red", "blue"):
        holding = b[f"{colour}_in_gripper"]
        pol[holding] = BEHAVIOURS.index(f"deliver_{colour}")
        pol[holding & b[f"close_to_{colour}_bin"]] = BEHAVIOURS.index("wander")
    return pol


def policy_q(policy: ArrayLike) -> np.ndarray:
    """A Q table whose greedy behaviour in each state is ``policy[state]`` (1 vs 0)."""
    pol = np.asarray(policy, dtype=np.int64)
    if pol.shape != (N_STATES,) or pol.min() < 0 or pol.max() >= len(BEHAVIOURS):
        raise LctInputError(f"a policy needs one behaviour index per state ({N_STATES})")
    q = np.zeros((N_STATES, len(BEHAVIOURS)))
    q[np.arange(N_STATES), pol] = 1.0
    return q
