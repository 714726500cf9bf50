"""The path-choice world: the travel time of every agent for a profile of path choices."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError
from lctgames.sim.paths.config import PathConfig

__all__ = ["travel_times"]


def travel_times(
    config: PathConfig, choices: ArrayLike, speed: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Travel time of every agent for path choices ``choices`` (``..., K``; 0-based).

    ``speed`` (same shape) are the speed factors (default 1: expected-free model).

    Returns
    -------
    T : ndarray, same shape as ``choices``
    counts : ndarray, shape ``(..., P)``
        Agents per path.
    """
    choices = np.asarray(choices, dtype=np.int64)
    P = config.n_paths
    if choices.shape[-1] != config.n_agents or np.any((choices < 0) | (choices >= P)):
        raise LctInputError(f"choices must have last axis {config.n_agents} and values 0..{P - 1}")
    counts = (choices[..., None] == np.arange(P)).sum(axis=-2)
    n_own = np.take_along_axis(counts, choices, axis=-1)
    T = np.asarray(config.lengths)[choices] + config.delay(n_own)
    if speed is not None:
        T = T / speed
    return T, counts
