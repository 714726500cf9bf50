"""Social entropy and hierarchic social entropy (lctgames.sim.multiforage.diversity)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.distance import squareform

from lctgames.errors import LctInputError
from lctgames.sim.multiforage.diversity import (
    LINKAGE_METHODS,
    cluster_groups,
    entropy_profile,
    hierarchic_social_entropy,
    policy_distances,
    social_entropy,
    social_entropy_at,
)


def test_one_group_has_zero_entropy():
    assert social_entropy(["a"] * 7) == 0.0
    assert social_entropy([]) == 0.0


@given(k=st.integers(1, 12), size=st.integers(1, 6))
def test_k_equal_groups_give_log2_k(k, size):
    labels = np.repeat(np.arange(k), size)
    np.random.default_rng(k).shuffle(labels)
    assert social_entropy(labels) == pytest.approx(math.log2(k))


@given(st.lists(st.integers(0, 5), min_size=1, max_size=30))
def test_entropy_formula_and_bounds(labels):
    _, counts = np.unique(labels, return_counts=True)
    p = counts / counts.sum()
    h = social_entropy(labels)
    assert h == pytest.approx(float(-(p * np.log2(p)).sum()))
    assert 0.0 <= h <= math.log2(len(counts)) + 1e-12
    # relabelling the groups changes nothing
    assert social_entropy([f"g{x * 7 + 1}" for x in labels]) == pytest.approx(h)


def test_unequal_groups_known_value():
    # p = (3/4, 1/4): H = -(0.75 log2 0.75 + 0.25 log2 0.25) = 0.8113
    assert social_entropy([0, 0, 0, 1]) == pytest.approx(0.811278, abs=1e-6)


@given(
    pol=st.lists(st.lists(st.integers(0, 2), min_size=5, max_size=5), min_size=2, max_size=6),
    w=st.lists(st.floats(0, 3), min_size=5, max_size=5),
)
def test_policy_distance_is_the_weighted_share_of_disagreeing_states(pol, w):
    pol = np.array(pol)
    w = np.array(w)
    if w.sum() <= 0:
        with pytest.raises(LctInputError):
            policy_distances(pol, w)
        return
    d = squareform(policy_distances(pol, w))
    for i in range(len(pol)):
        for j in range(len(pol)):
            expect = float(np.sum(w * (pol[i] != pol[j])) / w.sum())
            assert d[i, j] == pytest.approx(expect, abs=1e-12)


def test_zero_weight_states_do_not_count():
    pol = np.array([[0, 1, 2], [0, 2, 0]])
    assert policy_distances(pol, [1, 0, 0]) == pytest.approx([0.0])
    assert policy_distances(pol) == pytest.approx([2 / 3])


def _blocks(sizes, gap):
    """Distances of groups of identical agents, every two groups ``gap`` apart."""
    lab = np.repeat(np.arange(len(sizes)), sizes)
    return np.where(lab[:, None] == lab[None, :], 0.0, gap), lab


@pytest.mark.parametrize("method", LINKAGE_METHODS)
@pytest.mark.parametrize("k", [1, 2, 3, 5])
def test_hierarchic_entropy_of_k_equal_groups_at_distance_d(method, k):
    d, lab = _blocks([3] * k, 0.4)
    assert hierarchic_social_entropy(d, method) == pytest.approx(0.4 * math.log2(k))
    # cut below the gap: the k groups; above: one group
    assert social_entropy_at(d, 0.2, method) == pytest.approx(math.log2(k))
    assert social_entropy_at(d, 0.5, method) == 0.0
    groups = cluster_groups(d, 0.2, method)
    assert len(set(groups)) == k
    assert all(len(set(groups[lab == g])) == 1 for g in range(k))


def test_identical_agents_have_zero_hierarchic_entropy():
    assert hierarchic_social_entropy(np.zeros((4, 4))) == 0.0
    assert hierarchic_social_entropy(np.zeros((1, 1))) == 0.0


@pytest.mark.parametrize("method", LINKAGE_METHODS)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 7))
def test_hierarchic_entropy_is_the_integral_of_h_over_the_cut(method, seed, n):
    rng = np.random.default_rng(seed)
    d = rng.random(n * (n - 1) // 2)
    heights, ent = entropy_profile(d, method)
    s = hierarchic_social_entropy(d, method)
    # midpoint rule on every step of H(h), H from an independent fcluster cut
    total = 0.0
    for lo, hi in zip(heights[:-1], heights[1:], strict=True):
        if hi > lo:
            total += (hi - lo) * social_entropy_at(d, (lo + hi) / 2, method)
    assert s == pytest.approx(total, abs=1e-12)
    assert ent[0] == pytest.approx(math.log2(n)) and ent[-1] == 0.0
    assert 0.0 <= s <= math.log2(n) * d.max() + 1e-12


def test_bad_input_is_an_input_error():
    with pytest.raises(LctInputError, match="square"):
        hierarchic_social_entropy(np.zeros((2, 3)))
    with pytest.raises(LctInputError, match="linkage method"):
        hierarchic_social_entropy([0.1], method="centroid")
    with pytest.raises(LctInputError, match=">= 0"):
        cluster_groups([-0.1], 0.1)
    with pytest.raises(LctInputError, match="condensed"):
        hierarchic_social_entropy([0.1, 0.2])
    with pytest.raises(LctInputError, match="one value per state"):
        policy_distances([[0, 1], [1, 0]], [1.0])
