"""Behavioural diversity of a robot team: social entropy and hierarchic social entropy.

Balch measures how diverse a team is by grouping its agents by behaviour and taking the
Shannon entropy of the group sizes (Balch 1998, thesis ch. 4; Balch 1999 eq. 1)::

    H = -sum_i p_i log2 p_i         p_i = share of the agents in group i

One group gives ``H = 0``; ``k`` groups of equal size give ``log2 k`` (the largest value
for ``k`` groups).  Which agents form a group depends on how different two policies may be
and still count as "the same behaviour".  Hierarchical clustering makes that a parameter:
cut the dendrogram at distance ``h`` and ``H(h)`` is the social entropy of the clusters.
Balch's *hierarchic social entropy* removes the parameter by integrating over it
(Balch 2000, "Hierarchic social entropy", Autonomous Robots 8:209-237, §4)::

    S = integral_0^inf H(h) dh

so it is large when there are many groups *and* they are far apart: ``k`` equal groups of
identical agents at mutual distance ``D`` give ``S = D log2 k``.  ``S`` has the units of the
distance (here: a share of states or of time, so ``0 <= S <= log2 N``).

Policies are compared by :func:`policy_distances`: the (weighted) share of perceptual
states in which two agents select different actions, computed with SciPy's weighted
Hamming distance.  The weights say which states matter; the multi-foraging simulator
(:meth:`lctgames.sim.multiforage.MultiForageResult.diversity`) weights each state by the
share of time the team spent in it, so states nobody visits (whose actions are still the
random initial ones) do not count as differences.  Clustering is
:func:`scipy.cluster.hierarchy.linkage`; its ``complete`` method (the default) makes every
group's diameter at most the cut distance.

References
----------
Balch, T. (1998), *Behavioral Diversity in Learning Robot Teams*, PhD thesis, Georgia
Institute of Technology (social entropy, ch. 4).  Balch, T. (2000), "Hierarchic social
entropy: an information theoretic measure of robot group diversity", Autonomous Robots
8(3):209-237.  Shannon, C. E. (1948), "A mathematical theory of communication".
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from lctgames.errors import LctInputError

__all__ = [
    "LINKAGE_METHODS",
    "social_entropy",
    "policy_distances",
    "cluster_groups",
    "social_entropy_at",
    "hierarchic_social_entropy",
    "entropy_profile",
]

#: Linkage methods whose merge heights never decrease (so H(h) is a step function in h).
LINKAGE_METHODS = ("complete", "average", "single", "weighted")


def social_entropy(labels: ArrayLike) -> float:
    """Social entropy ``H = -sum p_i log2 p_i`` of a grouping (Balch 1999 eq. 1).

    Parameters
    ----------
    labels : array_like, shape (n_agents,)
        Group label of each agent (any hashable values).

    Returns
    -------
    float
        ``H`` in bits; 0 for one group (or no agents), ``log2 k`` for ``k`` equal groups.

    Examples
    --------
    >>> social_entropy(["a", "a", "b", "b"])
    1.0
    >>> social_entropy([3, 3, 3])
    0.0
    """
    lab = np.asarray(labels)
    if lab.ndim != 1:
        raise LctInputError(f"labels must be one label per agent, got shape {lab.shape}")
    if lab.size == 0:
        return 0.0
    _, counts = np.unique(lab, return_counts=True)
    p = counts / lab.size
    return float(max(0.0, -np.sum(p * np.log2(p))))


def policy_distances(policies: ArrayLike, weights: ArrayLike | None = None) -> np.ndarray:
    """Pairwise distances between policies: the weighted share of states where they differ.

    Parameters
    ----------
    policies : array_like of int, shape (n_agents, n_states)
        The action each agent selects in each state (e.g. its greedy action).
    weights : array_like, shape (n_states,), optional
        Non-negative importance of each state (e.g. time spent in it); default uniform.
        States of weight 0 never count.

    Returns
    -------
    ndarray, shape (n_agents * (n_agents - 1) / 2,)
        Condensed distance matrix (SciPy's order), each value in [0, 1].

    Raises
    ------
    LctInputError
        For a wrong shape or weights that are negative, not finite or all zero.
    """
    pol = np.asarray(policies)
    if pol.ndim != 2 or pol.shape[1] == 0:
        raise LctInputError(f"policies must be (agents, states), got shape {pol.shape}")
    if pol.shape[0] < 2:
        return np.zeros(0)
    w = None
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        if w.shape != (pol.shape[1],):
            raise LctInputError(
                f"weights must have one value per state ({pol.shape[1]}), got shape {w.shape}"
            )
        if not np.all(np.isfinite(w)) or np.any(w < 0):
            raise LctInputError("state weights must be finite and >= 0")
        if w.sum() <= 0:
            raise LctInputError("state weights are all zero: no state to compare policies on")
        keep = w > 0  # SciPy wants positive weights; zero-weight states add nothing
        pol, w = pol[:, keep], w[keep]
    # scipy.spatial and scipy.cluster take about a second to import: only where used
    from scipy.spatial.distance import pdist

    return pdist(pol, metric="hamming", w=w)


def _condensed(distances: ArrayLike) -> np.ndarray:
    d = np.asarray(distances, dtype=float)
    if d.ndim == 2:
        if d.shape[0] != d.shape[1]:
            raise LctInputError(f"a distance matrix must be square, got shape {d.shape}")
        if d.shape[0] < 2:
            return np.zeros(0)
        # scipy.spatial and scipy.cluster take about a second to import: only where used
        from scipy.spatial.distance import squareform

        d = squareform(d, checks=False)
    elif d.ndim != 1:
        raise LctInputError(f"distances must be condensed or square, got shape {d.shape}")
    if not np.all(np.isfinite(d)) or np.any(d < 0):
        raise LctInputError("distances must be finite and >= 0")
    return d


def _n_agents(d: np.ndarray) -> int:
    n = int(round((1 + math.sqrt(1 + 8 * d.size)) / 2))
    if n * (n - 1) // 2 != d.size:
        raise LctInputError(f"{d.size} is not the length of a condensed distance matrix")
    return n


def _linkage(d: np.ndarray, method: str) -> np.ndarray:
    if method not in LINKAGE_METHODS:
        raise LctInputError(
            f"linkage method {method!r} is not supported; choose {', '.join(LINKAGE_METHODS)}"
        )
    # scipy.spatial and scipy.cluster take about a second to import: only where used
    from scipy.cluster.hierarchy import linkage

    return linkage(d, method=method)


def cluster_groups(distances: ArrayLike, threshold: float, method: str = "complete") -> np.ndarray:
    """Group agents by hierarchical clustering, cutting the dendrogram at ``threshold``.

    Parameters
    ----------
    distances : array_like
        Condensed (as from :func:`policy_distances`) or square distance matrix.
    threshold : float
        Agents whose clusters merge at a distance <= ``threshold`` share a group
        (:func:`scipy.cluster.hierarchy.fcluster`, criterion ``"distance"``).
    method : str
        Linkage method (:data:`LINKAGE_METHODS`).

    Returns
    -------
    ndarray of int, shape (n_agents,)
        Group label of each agent (1-based, as SciPy numbers them).
    """
    d = _condensed(distances)
    t = float(threshold)
    if not math.isfinite(t) or t < 0:
        raise LctInputError(f"threshold must be a finite number >= 0, got {threshold!r}")
    if d.size == 0:
        n = 1 if np.asarray(distances).ndim == 1 else max(1, np.asarray(distances).shape[0])
        return np.ones(n, dtype=np.int64)
    _n_agents(d)
    # scipy.spatial and scipy.cluster take about a second to import: only where used
    from scipy.cluster.hierarchy import fcluster

    return fcluster(_linkage(d, method), t, criterion="distance").astype(np.int64)


def social_entropy_at(distances: ArrayLike, threshold: float, method: str = "complete") -> float:
    """Social entropy ``H(h)`` of the groups found at clustering distance ``h = threshold``."""
    return social_entropy(cluster_groups(distances, threshold, method))


def entropy_profile(
    distances: ArrayLike, method: str = "complete"
) -> tuple[np.ndarray, np.ndarray]:
    """The step function ``H(h)``: merge heights and the entropy on each step.

    Returns
    -------
    heights : ndarray, shape (n_agents,)
        ``0`` followed by the dendrogram's merge heights (non-decreasing).
    entropy : ndarray, shape (n_agents,)
        ``entropy[k]`` is ``H(h)`` for ``heights[k] <= h < heights[k + 1]`` (after the
        first ``k`` merges); the last value, one group, is 0.
    """
    d = _condensed(distances)
    if d.size == 0:
        return np.zeros(1), np.zeros(1)
    n = _n_agents(d)
    Z = _linkage(d, method)
    sizes = {i: 1 for i in range(n)}
    heights = np.zeros(n)
    ent = np.zeros(n)
    ent[0] = math.log2(n)
    for k, (a, b, height, size) in enumerate(Z):
        sizes.pop(int(a))
        sizes.pop(int(b))
        sizes[n + k] = int(size)
        heights[k + 1] = height
        p = np.array(list(sizes.values()), dtype=float) / n
        ent[k + 1] = max(0.0, float(-np.sum(p * np.log2(p))))
    return heights, ent


def hierarchic_social_entropy(distances: ArrayLike, method: str = "complete") -> float:
    """Balch's hierarchic social entropy ``S = integral_0^inf H(h) dh``.

    ``H(h)`` is the social entropy of the clusters at distance ``h`` (see
    :func:`social_entropy_at`); it is a step function that reaches 0 at the last merge,
    so the integral is the sum of each step's entropy times its width.

    Parameters
    ----------
    distances : array_like
        Condensed or square distance matrix between agents.
    method : str
        Linkage method (:data:`LINKAGE_METHODS`).

    Returns
    -------
    float
        ``S`` in bits times the distance unit; 0 when all agents are identical.

    References
    ----------
    Balch 2000, Autonomous Robots 8:209-237, §4 (hierarchic social entropy).

    Examples
    --------
    Two pairs of identical agents, the pairs 0.5 apart: ``S = 0.5 * log2 2``.

    >>> d = [[0, 0, .5, .5], [0, 0, .5, .5], [.5, .5, 0, 0], [.5, .5, 0, 0]]
    >>> hierarchic_social_entropy(d)
    0.5
    """
    heights, ent = entropy_profile(distances, method)
    return float(np.sum(ent[:-1] * np.diff(heights)))
