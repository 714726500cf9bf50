"""Learners: update rules, choice kernels, and step-for-step equality with the
per-agent reference loop."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lctgames.errors import LctInputError
from lctgames.learning.learners import (
    Context,
    ErevRoth,
    FictitiousPlay,
    QLearner,
    StochasticFictitiousPlay,
    argmax_last,
    ei_q_update,
    epsilon_greedy,
    epsilon_greedy_choice,
    init_q,
    make_learner,
    sample_categorical,
)
from lctgames.learning.matching import MatrixRewards, simulate
from lctgames.testing import simulate_reference

HD = np.array([[-0.5, 2.0], [0.0, 1.0]])
RPS3 = np.array([[0.0, -2.0, 1.0], [1.0, 0.0, -2.0], [-2.0, 1.0, 0.0]])

LEARNERS = [
    QLearner(rho=0.3, gamma=0.9, beta=0.2),
    QLearner(rho=0.5, choice="boltzmann", temperature=0.3),
    ErevRoth(s0=1, shift=0.2, phi=0.05),
    FictitiousPlay(w0=2.0, beta=0.1),
    StochasticFictitiousPlay(w0=1.0, temperature=0.2),
]


# --- the shared single-population helpers keep their behaviour --------------------


def test_shared_q_helpers_unchanged():
    rng = np.random.default_rng(0)
    Q = init_q(5, 3, rng)
    assert Q.shape == (5, 3) and np.all((Q >= 0) & (Q < 1))
    before = Q.copy()
    ei_q_update(Q, np.array([1, 3]), np.array([2, 0]), np.array([-0.4, -0.9]), 0.8, 1.0)
    assert Q[1, 2] == pytest.approx(before[1, 2] + 0.8 * (-0.4 - before[1, 2]))
    assert Q[3, 0] == pytest.approx(before[3, 0] + 0.8 * (-0.9 - before[3, 0]))
    changed = np.zeros_like(Q, bool)
    changed[1, 2] = changed[3, 0] = True
    assert np.array_equal(Q[~changed], before[~changed])
    a = epsilon_greedy(Q, 0.0, rng)
    assert np.array_equal(a, Q.argmax(axis=1))


# --- kernels ----------------------------------------------------------------------


@given(
    arrays(
        float,
        st.tuples(st.integers(1, 6), st.integers(1, 10)),
        elements=st.sampled_from([0.0, 0.5, 1.0, -1.0, 2.5]),
    )
)
def test_argmax_last_equals_numpy_with_ties(X):
    assert np.array_equal(argmax_last(X), np.argmax(X, axis=-1))


def test_argmax_last_many_methods():
    X = np.random.default_rng(1).random((4, 7, 12))
    assert np.array_equal(argmax_last(X), np.argmax(X, axis=-1))


def test_sample_categorical_is_inverse_cdf():
    w = np.array([0.2, 0.0, 0.5, 0.3])
    u = (np.arange(10_000) + 0.5) / 10_000
    a = sample_categorical(np.broadcast_to(w, (u.size, 4)), u)
    freq = np.bincount(a, minlength=4) / u.size
    np.testing.assert_allclose(freq, w / w.sum(), atol=1e-3)
    assert freq[1] == 0.0  # zero weight never drawn


def test_epsilon_greedy_choice_explores_uniformly():
    Q = np.tile([0.1, 0.9, 0.3], (20_000, 1))
    u = np.random.default_rng(2).random(20_000)
    act, greedy = epsilon_greedy_choice(Q, 0.3, u)
    assert np.all(greedy == 1)
    freq = np.bincount(act, minlength=3) / act.size
    np.testing.assert_allclose(freq, [0.1, 0.8, 0.1], atol=0.01)


# --- update rules -----------------------------------------------------------------


def test_q_update_is_thesis_rule():
    L = QLearner(rho=0.25, gamma=0.5, beta=0.0)
    ctx = Context(HD, HD.min())
    S = np.array([[[0.2, 0.6], [0.4, 0.1]]])
    L.update(ctx, S, None, np.array([1, 0]), np.array([-0.3, 2.0]), np.array([0, 0]))
    assert S[0, 0, 1] == pytest.approx(0.6 + 0.25 * (-0.3 - 0.5 * 0.6))
    assert S[0, 1, 0] == pytest.approx(0.4 + 0.25 * (2.0 - 0.5 * 0.4))
    assert S[0, 0, 0] == 0.2 and S[0, 1, 1] == 0.1


def test_erev_roth_update_is_shifted_cumulative():
    L = ErevRoth(s0=1.0, shift=0.1)
    ctx = Context(HD, HD.min())
    S = L.init_state(ctx, (1, 2), np.random.default_rng(0))
    assert S.dtype == float and np.all(S == 1.0)
    L.update(ctx, S, None, np.array([0, 1]), np.array([-0.5, 1.0]), np.array([0, 1]))
    # reinforcement r - min(A) + shift: 0.1 for the worst payoff, 1.6 for 1.0
    np.testing.assert_allclose(S[0], [[1.1, 1.0], [1.0, 2.6]])


def test_fictitious_play_counts_opponents_and_best_responds():
    L = FictitiousPlay(w0=1.0)
    ctx = Context(HD, HD.min())
    C = np.array([[[1.0, 0.0], [0.0, 1.0]]])  # beliefs: all hawks / all doves
    act, greedy = L.choose(ctx, C, np.full((1, 2), 0.5))
    assert greedy.tolist() == [[1, 0]]  # dove against hawks, hawk against doves
    L.update(ctx, C, None, act.ravel(), np.zeros(2), np.array([1, 1]))
    np.testing.assert_allclose(C[0], [[1.0, 1.0], [0.0, 2.0]])


def test_parameters_validated():
    with pytest.raises(LctInputError, match="rho"):
        QLearner(rho=0.0)
    with pytest.raises(LctInputError, match="beta"):
        QLearner(beta=1.5)
    with pytest.raises(LctInputError, match="choice"):
        QLearner(choice="softmax")
    with pytest.raises(LctInputError, match="shift"):
        ErevRoth(shift=-1)
    with pytest.raises(LctInputError, match="temperature"):
        StochasticFictitiousPlay(temperature=0)
    with pytest.raises(LctInputError, match="unknown learner"):
        make_learner("sarsa")
    with pytest.raises(LctInputError, match="takes no parameter"):
        make_learner("fp", rho=0.1)
    assert make_learner("q", rho=0.2, beta=None).rho == 0.2


# --- vectorized == per-agent reference, step for step -----------------------------


@pytest.mark.parametrize("learner", LEARNERS, ids=lambda L: f"{L.name}-{L.params}")
@pytest.mark.parametrize("fraction", [1.0, 0.6])
def test_vectorized_equals_reference_loop(learner, fraction):
    game = RPS3 if learner.name in ("fp", "sfp") else HD
    kw = dict(agents=31 if fraction < 1 else 30, rounds=25, replicates=3, seed=7)
    kw["conflict_fraction"] = fraction
    history, ref_state = simulate_reference(game, learner, **kw)
    traj, state = simulate(game, learner, return_state=True, **kw)
    np.testing.assert_array_equal(state, ref_state)
    m = game.shape[0]
    if fraction == 1.0:  # everyone plays: the realised mix is the mix of all actions
        for t, act in enumerate(history):
            mix = np.stack([(act == j).mean(axis=1) for j in range(m)], axis=1)
            np.testing.assert_allclose(traj.actions[t], mix, atol=1e-12)


def test_reference_equality_with_noisy_rewards():
    L = QLearner(rho=0.4, beta=0.1)
    rw = MatrixRewards(HD, noise_sd=0.3)
    kw = dict(agents=20, rounds=15, replicates=2, seed=3, rewards=rw)
    _, ref_state = simulate_reference(HD, L, **kw)
    _, state = simulate(HD, L, return_state=True, **kw)
    np.testing.assert_array_equal(state, ref_state)


def test_same_seed_same_result_other_seed_differs():
    L = ErevRoth()
    a = simulate(HD, L, agents=50, rounds=20, replicates=2, seed=11)
    b = simulate(HD, L, agents=50, rounds=20, replicates=2, seed=11)
    c = simulate(HD, L, agents=50, rounds=20, replicates=2, seed=12)
    np.testing.assert_array_equal(a.actions, b.actions)
    assert not np.array_equal(a.actions, c.actions)


def test_seed_zero_is_a_seed():
    L = QLearner()
    a = simulate(HD, L, agents=40, rounds=5, seed=0)
    b = simulate(HD, L, agents=40, rounds=5, seed=0)
    np.testing.assert_array_equal(a.actions, b.actions)


@pytest.mark.parametrize("pairing", ["sort", "shuffle"])
def test_reference_equality_for_both_pairings(pairing):
    L = FictitiousPlay(beta=0.2)
    kw = dict(agents=24, rounds=12, replicates=2, seed=5, pairing=pairing)
    _, ref = simulate_reference(RPS3, L, **kw)
    _, vec = simulate(RPS3, L, return_state=True, **kw)
    np.testing.assert_array_equal(vec, ref)


@pytest.mark.parametrize("learner", LEARNERS, ids=lambda L: L.name)
def test_method_major_and_c_ordered_states_update_alike(learner):
    """The learners store states method-major; a plain C-ordered array of the same
    values must choose and update identically."""
    game = RPS3
    ctx = Context(game, game.min())
    rng = np.random.default_rng(4)
    s1 = learner.init_state(ctx, (2, 9), rng)
    s2 = np.ascontiguousarray(s1)
    assert np.moveaxis(s1, -1, 0).flags.c_contiguous and s2.flags.c_contiguous
    u = rng.random((2, 9))
    a1, g1 = learner.choose(ctx, s1, u)
    a2, g2 = learner.choose(ctx, s2, u)
    np.testing.assert_array_equal(a1, a2)
    np.testing.assert_array_equal(g1, g2)
    agents = np.array([0, 3, 10, 17])
    acts = a1.reshape(-1)[agents]
    r = rng.random(4)
    opp = acts[::-1].copy()
    learner.update(ctx, s1, agents, acts, r, opp)
    learner.update(ctx, s2, agents, acts, r, opp)
    np.testing.assert_array_equal(s1, s2)


@settings(max_examples=25, deadline=None)
@given(
    A=arrays(float, (3, 3), elements=st.floats(-2, 2, allow_subnormal=False)),
    which=st.integers(0, len(LEARNERS) - 1),
    seed=st.integers(0, 2**32 - 1),
    agents=st.integers(2, 9),
    fraction=st.sampled_from([1.0, 0.5]),
)
def test_vectorized_equals_reference_on_arbitrary_games(A, which, seed, agents, fraction):
    learner = LEARNERS[which]
    if 2 * int(fraction * agents // 2) < 2:
        fraction = 1.0
    kw = dict(agents=agents, rounds=6, replicates=2, seed=seed, conflict_fraction=fraction)
    _, ref = simulate_reference(A, learner, **kw)
    _, vec = simulate(A, learner, return_state=True, **kw)
    np.testing.assert_array_equal(vec, ref)
