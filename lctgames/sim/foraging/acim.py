"""ACIM's off-line table (Rosenfeld et al. 2008), trained with RND in the foraging world.

The ``acim`` selectors of :mod:`lctgames.sim.selectors` look a method's cost up in this
table; :func:`train_acim` measures it.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from lctgames.core.progress import ProgressCallback, part
from lctgames.core.validation import Rule
from lctgames.errors import LctInputError
from lctgames.sim.foraging.config import ForagingConfig
from lctgames.sim.foraging.engine import simulate
from lctgames.sim.selectors import AcimTable, RandomSelector

__all__ = ["train_acim"]


def train_acim(
    config: ForagingConfig,
    *,
    group_sizes=(3, 5, 15, 25, 35, 45),
    trials: int = 4,
    minutes: float | None = None,
    n_bins: int = 12,
    seed=None,
    progress: ProgressCallback | None = None,
) -> AcimTable:
    """Estimate ACIM's table off-line: mean active time and fuel per method and density.

    Runs RND-selection trials at each group size (so every method is tried at every
    density) with ``config``'s world, methods and fuel settings but unlimited fuel, and
    averages, per method and per local-density bin (other robots within
    ``config.density_radius`` at the conflict's start), the active interval and the
    *reported* fuel of the resolved conflicts (those cut off by the horizon are left out).

    Parameters
    ----------
    config : ForagingConfig
        World and methods; ``n_agents`` and ``fuel_limit`` are overridden.
    group_sizes : sequence of int
        Group sizes to train on.
    trials : int
        Trials per group size.
    minutes : float, optional
        Length of a training trial (default ``config.minutes``).
    n_bins : int
        Density bins ``0, 1, ..., n_bins - 1`` (the last collects the rest).
    seed : int, Generator or None
        Seeds the training runs.

    Returns
    -------
    AcimTable

    References
    ----------
    Rosenfeld et al. 2008 (ACIM, CCC estimated off-line against robot density);
    thesis §4.2 (the ACIM t:1,f:0 and t:.7,f:.3 baselines).
    """
    n_bins = Rule(integer=True, low=1, high=1000).check("n_bins", n_bins)
    rng = np.random.default_rng(seed)
    M = len(config.methods)
    tsum = np.zeros((M, n_bins))
    fsum = np.zeros((M, n_bins))
    cnt = np.zeros((M, n_bins))
    sizes = [int(g) for g in group_sizes]
    if not sizes:
        raise LctInputError("train_acim needs at least one group size")
    for i, g in enumerate(sizes):
        cfg = replace(
            config,
            n_agents=g,
            fuel_limit=math.inf,
            methods=config.methods,
            minutes=config.minutes if minutes is None else minutes,
        )
        res = simulate(
            cfg, RandomSelector(), trials=trials, seed=rng, progress=part(progress, i, len(sizes))
        )
        c = res.columns
        keep = c["resolved"] < c["horizon"]
        m = c["method_index"][keep]
        b = np.minimum(c["density"][keep], n_bins - 1)
        np.add.at(tsum, (m, b), (c["resolved"] - c["start"])[keep])
        np.add.at(fsum, (m, b), c["cost"][keep])
        np.add.at(cnt, (m, b), 1)
    if np.any(cnt.sum(axis=1) == 0):
        missing = [config.methods[j] for j in np.nonzero(cnt.sum(axis=1) == 0)[0]]
        raise LctInputError(
            f"ACIM training produced no conflicts for {', '.join(missing)}; "
            "use more robots, trials or minutes"
        )
    with np.errstate(invalid="ignore", divide="ignore"):
        tm = tsum / cnt
        fm = fsum / cnt
    # empty bins take the nearest bin with data of the same method
    bins = np.arange(n_bins)
    for j in range(M):
        have = np.nonzero(cnt[j] > 0)[0]
        near = have[np.argmin(np.abs(bins[:, None] - have[None, :]), axis=1)]
        tm[j] = tm[j, near]
        fm[j] = fm[j, near]
    return AcimTable(
        methods=tuple(config.methods),
        time=tm,
        fuel=fm,
        count=cnt,
        meta={"group_sizes": sizes, "trials": trials, "density_radius": config.density_radius},
    )
