"""The path-choice game: the K-player congestion game of the travel times, its pure Nash
equilibria (:func:`congestion_equilibria`) and splits of agents over the paths in words."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from lctgames.sim.paths.config import PathConfig
from lctgames.sim.paths.world import travel_times

__all__ = ["CongestionEquilibria", "congestion_equilibria", "split_text"]


@dataclass(frozen=True)
class CongestionEquilibria:
    """Pure Nash equilibria of the K-player path congestion game.

    Attributes
    ----------
    profiles : ndarray, shape (E, K)
        Equilibrium path of each agent (0-based).
    splits : tuple of tuple
        Distinct agent counts per path among the equilibria, e.g. ``((3, 1),)``.
    costs : ndarray, shape (E, K)
        Expected travel time of each agent at each equilibrium.
    n_profiles : int
        ``P^K`` profiles enumerated.
    optimum_split : tuple
        Split with the least total travel time.
    """

    profiles: np.ndarray
    splits: tuple
    costs: np.ndarray
    n_profiles: int
    optimum_split: tuple


def congestion_equilibria(config: PathConfig, tol: float = 1e-12) -> CongestionEquilibria:
    """Enumerate all ``P^K`` pure profiles (vectorized) and keep the Nash equilibria.

    A profile is an equilibrium when no agent can lower its expected travel time
    ``L_p + c (n_p - 1)^e`` by moving alone to another path (where it would face
    ``L_q + c n_q^e``).

    References
    ----------
    Rosenthal (1973): congestion games always have a pure equilibrium.
    """
    K, P = config.n_agents, config.n_paths
    prof = np.indices((P,) * K).reshape(K, -1).T
    cost, counts = travel_times(config, prof)
    L = np.asarray(config.lengths)
    dev = L[None, :] + config.delay(counts + 1)  # (n, P): cost of joining path q
    # an agent already on q would face its own cost there; exclude own path
    own = prof[..., None] == np.arange(P)
    dev_k = np.where(own, np.inf, dev[:, None, :])  # (n, K, P)
    best_dev = dev_k.min(axis=-1)
    ne = np.all(cost <= best_dev + tol, axis=1)
    splits = tuple(sorted({tuple(int(x) for x in c) for c in counts[ne]}, reverse=True))
    total = cost.sum(axis=1)
    opt = tuple(int(x) for x in counts[np.argmin(total)])
    return CongestionEquilibria(prof[ne], splits, cost[ne], prof.shape[0], opt)


def split_text(split: Iterable[int]) -> str:
    """A split (agents per path, path 1 first) in words.

    Examples
    --------
    >>> split_text((3, 1))
    '3 agents on path 1, 1 on path 2'
    >>> split_text((1, 0, 2))
    '1 agent on path 1, none on path 2, 2 on path 3'
    >>> split_text((0, 4))
    'no agents on path 1, 4 on path 2'
    """
    counts = [int(n) for n in split]
    if not counts or any(n < 0 for n in counts):
        raise ValueError(f"a split is a non-empty sequence of counts >= 0, got {split!r}")
    words = [str(n) if n else "none" for n in counts]
    words[0] = {0: "no agents", 1: "1 agent"}.get(counts[0], f"{counts[0]} agents")
    return ", ".join(f"{w} on path {p + 1}" for p, w in enumerate(words))
