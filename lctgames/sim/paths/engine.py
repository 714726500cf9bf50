"""The path-choice runs: :func:`simulate_paths` (each run one conflict cycle of every agent)."""

from __future__ import annotations

import numpy as np

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import SeedLike, concrete_seed, generator
from lctgames.sim.contract import Selector, check_trials, flat_q_init
from lctgames.sim.paths.config import PathConfig, choice_space
from lctgames.sim.paths.result import PathResult
from lctgames.sim.paths.world import travel_times
from lctgames.sim.selectors import as_selector

__all__ = ["simulate_paths"]


def simulate_paths(
    config: PathConfig,
    selector: str | Selector = "ei",
    *,
    trials: int = 1,
    seed: SeedLike = None,
    progress: ProgressCallback | None = None,
    q_init: np.ndarray | None = None,
) -> PathResult:
    """Run ``trials`` independent path-choice experiments at once.

    Parameters
    ----------
    config : PathConfig
    selector : str or Selector
        ``ei`` (thesis Algorithm 1; ``parse_selector("ei", "paths", beta=...)`` for other
        learner parameters), ``rnd``, or ``fixed:<path number>`` (1-based).
    trials : int
        Independent experiments (each of ``config.runs`` runs, with its own learners).
    seed : int, Generator or None
    progress : callable, optional
        ``progress(done, total)`` in runs.
    q_init : ndarray, shape (trials, K, P), optional
        Initial Q values (default uniform in [0, 1), thesis Algorithm 1).

    Returns
    -------
    PathResult

    References
    ----------
    Thesis §6.3; thesis Algorithm 1 for the EI learner.
    """
    trials = check_trials(trials)
    budget.paths(config.n_agents, trials, config.runs, config.n_paths).require()
    sel = as_selector(selector, "paths", config.labels)
    seed = concrete_seed(seed)  # what the result records (a Generator: one integer drawn)
    rng = generator(seed)
    K, P, J = config.n_agents, config.n_paths, config.runs
    A = trials * K
    state = sel.make_state(choice_space(config), A, rng, q_init=flat_q_init(q_init, A, P))
    agents = np.arange(A)
    no_state = np.zeros(A, dtype=np.int64)
    Lmin = min(config.lengths)
    R = config.period
    choices = np.empty((trials, J, K), dtype=np.int64)
    times = np.empty((trials, J, K))
    eis = np.empty((trials, J, K))
    opps = np.empty((trials, J, K), dtype=np.int64)
    if progress is not None:
        progress(0, J)
    for j in range(J):
        # each run is one conflict cycle of length R: choose at j R, resolve at j R + I^a
        c = np.asarray(state.conflict(agents, no_state, j * R, rng), dtype=np.int64)
        c = c.reshape(trials, K)
        speed = 1.0 - config.jitter * rng.random((trials, K))
        T, _ = travel_times(config, c, speed)
        ei = (T - Lmin) / R
        state.resolved(agents, j * R + (T - Lmin).ravel(), np.zeros(A))
        # a uniformly random other agent as the "opponent" of the cycle
        o = rng.integers(0, K - 1, size=(trials, K))
        opps[:, j] = o + (o >= np.arange(K))
        choices[:, j], times[:, j], eis[:, j] = c, T, ei
        if progress is not None:
            progress(j + 1, J)
    state.close(agents, J * R)  # the last run's cycle ends at the horizon
    q = getattr(state, "q", None)
    return PathResult(
        config,
        sel.label,
        choices,
        times,
        eis,
        None if q is None else q.reshape(trials, K, P).copy(),
        opps,
        seed,
    )
