"""Random anonymous matching: known outcomes of population learning.

Every convergence test states the learner's parameters and derives its tolerance
from the population size and the step size / exploration (see DESIGN.md §4: with a
constant step, Q-learning settles off the mixed NE, approaching it only as rho -> 0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from lctgames.core.numeric import tv_distance
from lctgames.errors import LctInputError
from lctgames.games import MatrixGame
from lctgames.learning.learners import ErevRoth, FictitiousPlay, QLearner
from lctgames.learning.matching import EmpiricalEIRewards, MatrixRewards, random_pairing, simulate
from lctgames.testing import simulate_reference

V, C = 2.0, 3.0
HD = np.array([[(V - C) / 2, V], [0.0, V / 2]])  # hawk, dove
X_STAR = V / C  # mixed NE: 2/3 hawks
COORD = np.array([[2.0, 0.0], [0.0, 1.0]])  # mixed NE at 1/3; pure ESS e0 and e1
PD = np.array([[3.0, 0.0], [5.0, 1.0]])  # cooperate, defect


def sampling_band(x: float, n: int, z: float = 3.0) -> float:
    """z standard deviations of one round's realised share among n agents."""
    return z * math.sqrt(x * (1 - x) / n)


def hd_payoff_stats(x: float):
    """Mean and variance of the hawk and dove rewards against a population with x hawks."""
    p = np.array([x, 1 - x])
    mean = HD @ p
    var = (HD**2) @ p - mean**2
    return mean, var


def test_hawk_dove_q_learning_approaches_ne_as_rho_shrinks():
    """Thesis Algorithm 1 (gamma = 1, beta = 0.2) with a small step rho = 0.005.

    Tolerance: each Q value is an exponential moving average with stationary s.d.
    sqrt(rho / (2 - rho)) * sd(reward).  An interior rest point needs the greedy share
    strictly between 0 and 1, so the payoff advantage of hawk, -1.5 (x - 2/3), cannot
    exceed about 3 s.d. of the Q difference: |x - 2/3| <= 3 s / 1.5, plus the sampling
    band of N agents.  Exploration does not shift an interior NE here (2/3 >= beta/2,
    so agents' greedy share compensates), and the bound must shrink toward the NE as
    rho -> 0: the run with rho = 0.1 (DESIGN.md: about 0.47) must be farther off.
    """
    N, K = 1000, 2
    rho, beta = 0.005, 0.2
    _, var = hd_payoff_stats(X_STAR)
    s = math.sqrt(rho / (2 - rho)) * math.sqrt(var.sum())
    slope = abs((HD[0, 0] - HD[0, 1]) - (HD[1, 0] - HD[1, 1]))  # d(pi_H - pi_D)/dx = 1.5
    tol = 3 * s / slope + sampling_band(X_STAR, N)
    assert tol < 0.2  # the bound is informative at this rho

    small = simulate(
        HD, QLearner(rho=rho, gamma=1.0, beta=beta), agents=N, rounds=8000, replicates=K, seed=1
    )
    x_small = small.actions[-1000:, :, 0].mean(axis=0)  # per replicate, last window
    for x in x_small:
        assert abs(x - X_STAR) <= tol, (x, tol)

    big = simulate(
        HD, QLearner(rho=0.1, gamma=1.0, beta=beta), agents=N, rounds=2000, replicates=K, seed=1
    )
    x_big = big.actions[-500:, :, 0].mean()
    assert abs(x_big - X_STAR) > abs(x_small.mean() - X_STAR) + 0.05


def test_hawk_dove_erev_roth_goes_to_two_thirds():
    """Erev–Roth, s0 = 10, shift = 0.1, phi = 0 (cumulative): the mean dynamics is the
    replicator dynamics slowed by the total propensity S(t) <= S0 + pi_max t.

    With c = mean_i x_i (1 - x_i) >= 2/9 - Var_i(x_i) on the path from 1/2 to 2/3,
    d|x - x*|/dt <= -1.5 c |x - x*| / S(t), so
    |x(T) - x*| <= |x0 - x*| (1 + pi_max T / S0) ** (-1.5 c / pi_max), with the
    individual heterogeneity Var_i(x_i) measured on the final state; plus the sampling
    band of N agents.
    """
    N, K, T = 1000, 2, 4000
    L = ErevRoth(s0=10.0, shift=0.1, phi=0.0)
    traj, state = simulate(HD, L, agents=N, rounds=T, replicates=K, seed=5, return_state=True)
    low = HD.min()
    shifted = lambda x: np.array([x, 1 - x]) @ HD @ np.array([x, 1 - x]) - low + L.shift  # noqa: E731
    pi_max = max(shifted(x) for x in np.linspace(0.5, X_STAR, 50))
    probs = state[..., 0] / state.sum(axis=-1)
    het = probs.var(axis=1).max()
    c = 2 / 9 - het
    assert c > 0.15  # heterogeneity small enough for the bound to bite
    S0 = L.s0 * 2
    d0 = abs(0.5 - X_STAR)
    tol = d0 * (1 + pi_max * T / S0) ** (-1.5 * c / pi_max) + sampling_band(X_STAR, N)
    x_end = traj.actions[-T // 10 :, :, 0].mean(axis=0)
    x_early = traj.actions[T // 20 : T // 10, :, 0].mean(axis=0)
    for xe, x0 in zip(x_end, x_early, strict=True):
        assert abs(xe - X_STAR) <= tol, (xe, tol)
        assert abs(xe - X_STAR) < abs(x0 - X_STAR)  # still approaching


@pytest.mark.parametrize(
    "learner,share",
    [
        (QLearner(rho=0.1, gamma=1.0, beta=0.1), 1 - 0.1 / 2),  # beta-mixed pure ESS
        (ErevRoth(), 1.0),
        (FictitiousPlay(), 1.0),
    ],
    ids=["q", "erev-roth", "fp"],
)
def test_coordination_goes_to_the_ess_of_the_starting_basin(learner, share):
    """2x2 coordination game: mixed NE at 1/3; from 0.7 the population goes to e0,
    from 0.1 to e1 (the beta-mixed profile for epsilon-greedy Q-learning)."""
    N, K, R = 500, 3, 600
    band = sampling_band(share if share < 1 else 0.99, N) + 0.02
    for mix, target in (([0.7, 0.3], share), ([0.1, 0.9], 1 - share)):
        traj = simulate(COORD, learner, agents=N, rounds=R, replicates=K, seed=2, init_mix=mix)
        x = traj.actions[-100:, :, 0].mean(axis=0)
        np.testing.assert_allclose(x, target, atol=band)


@pytest.mark.parametrize(
    "learner,defect",
    [
        (QLearner(rho=0.1, gamma=1.0, beta=0.1), 1 - 0.1 / 2),
        (FictitiousPlay(), 1.0),
    ],
    ids=["q", "fp"],
)
def test_prisoners_dilemma_goes_to_defection(learner, defect):
    N = 500
    traj = simulate(PD, learner, agents=N, rounds=400, replicates=3, seed=4)
    x = traj.actions[-100:, :, 1].mean(axis=0)
    np.testing.assert_allclose(x, defect, atol=sampling_band(0.95, N) + 0.01)
    assert np.all(traj.greedy[-1, :, 1] == 1.0)  # every agent intends to defect


def test_prisoners_dilemma_erev_roth_defection_grows():
    # Cumulative reinforcement: the dominated action dies out slowly (power law).
    traj = simulate(PD, ErevRoth(), agents=500, rounds=800, replicates=2, seed=4)
    d = traj.actions[:, :, 1].mean(axis=1)
    assert d[-100:].mean() > 0.9
    assert d[-100:].mean() > d[100:200].mean() > d[:20].mean()


# --- pairing ----------------------------------------------------------------------


def test_random_pairing_is_a_permutation_and_uniform():
    rng = np.random.default_rng(0)
    perms = random_pairing(rng, 4000, 6)
    assert np.all(np.sort(perms, axis=1) == np.arange(6))
    # partner of agent 0 is uniform over the other 5 agents
    pos = np.argmax(perms == 0, axis=1)
    partner = perms[np.arange(len(perms)), pos ^ 1]
    counts = np.bincount(partner, minlength=6)
    assert counts[0] == 0
    assert stats.chisquare(counts[1:]).pvalue > 1e-3


def test_conflict_fraction_only_pairs_play():
    # 0.5 of 41 agents -> 20 in conflict; FP beliefs grow by exactly one per conflict
    L = FictitiousPlay(w0=1.0)
    traj, state = simulate(
        HD, L, agents=41, rounds=30, replicates=2, seed=1, conflict_fraction=0.5, return_state=True
    )
    extra = state.sum(axis=-1) - 1.0
    np.testing.assert_allclose(extra.sum(axis=1), 20 * 30)
    assert np.all(extra.max(axis=1) < 30)
    np.testing.assert_allclose(traj.actions.sum(axis=-1), 1.0)
    np.testing.assert_allclose(traj.greedy.sum(axis=-1), 1.0)


def test_mean_payoff_and_distances_recorded():
    eq = np.array([[X_STAR, 1 - X_STAR], [1.0, 0.0]])
    traj = simulate(
        HD, FictitiousPlay(), agents=200, rounds=50, replicates=2, seed=3, equilibria=eq
    )
    x = traj.actions
    np.testing.assert_allclose(traj.distances, tv_distance(x[:, :, None, :], eq[None, None]))
    np.testing.assert_allclose(traj.distances[:, :, 0], np.abs(x[:, :, 0] - X_STAR))
    # mean payoff of random pairs is close to x·A x of the realised mix
    expected = np.einsum("tki,ij,tkj->tk", x, HD, x)
    assert np.abs(traj.payoff - expected).mean() < 0.1
    rows = traj.rows()
    assert len(rows) == 50 * 2 and {"mix_s0", "greedy_s1", "mean_payoff", "dist_eq1"} <= set(
        rows[0]
    )


# --- rewards ----------------------------------------------------------------------


class FakeCells:
    methods = ("a", "b")

    def __init__(self, samples):
        self._s = samples

    def samples(self, i, j):
        return self._s[(i, j)]


def test_ei_resampling_draws_the_cell_distribution():
    cells = FakeCells(
        {
            (0, 0): np.array([0.1, 0.3]),
            (0, 1): np.array([0.2]),
            (1, 0): np.array([0.5, 0.6, 0.7]),
            (1, 1): np.array([np.nan, 0.4]),
        }
    )
    rw = EmpiricalEIRewards.from_cell_stats(cells)
    rng = np.random.default_rng(0)
    own = np.full(30_000, 1)
    opp = np.zeros(30_000, dtype=int)
    r = rw.values(own, opp, rw.noise(own.shape, rng))
    vals, counts = np.unique(r, return_counts=True)
    np.testing.assert_allclose(vals, [-0.7, -0.6, -0.5])
    assert stats.chisquare(counts).pvalue > 1e-3
    np.testing.assert_array_equal(
        rw.values(np.array([1]), np.array([1]), np.array([0.99])), [-0.4]
    )  # NaN dropped
    assert rw.low == pytest.approx(-0.7)
    # the simulation with resampled EI equals the reference loop step for step
    kw = dict(agents=16, rounds=10, replicates=2, seed=2, rewards=rw)
    g = -np.array([[0.2, 0.2], [0.6, 0.4]])
    _, ref = simulate_reference(g, QLearner(rho=0.5), **kw)
    _, vec = simulate(g, QLearner(rho=0.5), return_state=True, **kw)
    np.testing.assert_array_equal(vec, ref)


def test_ei_resampling_empty_cell_needs_fallback():
    cells = FakeCells(
        {
            (0, 0): np.array([0.1]),
            (0, 1): np.array([]),
            (1, 0): np.array([0.5]),
            (1, 1): np.array([0.4]),
        }
    )
    with pytest.raises(LctInputError, match=r"\(a, b\)"):
        EmpiricalEIRewards.from_cell_stats(cells)
    rw = EmpiricalEIRewards.from_cell_stats(cells, fallback=[[0, -9.0], [0, 0]])
    assert rw.values(np.array([0]), np.array([1]), np.array([0.3]))[0] == -9.0
    assert rw.low == -9.0


def test_noise_model_adds_gaussian_noise():
    rw = MatrixRewards(HD, noise_sd=0.5)
    rng = np.random.default_rng(0)
    own, opp = np.zeros(20_000, int), np.ones(20_000, int)
    r = rw.values(own, opp, rw.noise(own.shape, rng))
    assert r.mean() == pytest.approx(2.0, abs=0.02) and r.std() == pytest.approx(0.5, abs=0.02)


# --- input errors -----------------------------------------------------------------


def test_bad_inputs_raise_lct_input_error():
    L = QLearner()
    with pytest.raises(LctInputError, match="symmetric"):
        simulate(MatrixGame(HD, HD), L, agents=10, rounds=1)
    with pytest.raises(LctInputError, match="agents"):
        simulate(HD, L, agents=1, rounds=1)
    with pytest.raises(LctInputError, match="rounds"):
        simulate(HD, L, agents=10, rounds=0)
    with pytest.raises(LctInputError, match="conflict_fraction"):
        simulate(HD, L, agents=10, rounds=1, conflict_fraction=0)
    with pytest.raises(LctInputError, match="no pair"):
        simulate(HD, L, agents=10, rounds=1, conflict_fraction=0.1)
    with pytest.raises(LctInputError, match="init_mix"):
        simulate(HD, L, agents=10, rounds=1, init_mix=[0.5, 0.6])
    with pytest.raises(LctInputError, match="noise_sd"):
        MatrixRewards(HD, noise_sd=-1)


def test_a_generator_seed_is_recorded_as_the_integer_that_repeats_the_run():
    from lctgames.learning.matching import pairing_method

    a = simulate(HD, QLearner(), agents=20, rounds=15, replicates=2, seed=np.random.default_rng(4))
    seed = a.info["seed"]
    assert isinstance(seed, int) and seed >= 0
    again = simulate(HD, QLearner(), agents=20, rounds=15, replicates=2, seed=seed)
    np.testing.assert_array_equal(a.actions, again.actions)
    np.testing.assert_array_equal(a.payoff, again.payoff)
    # the reference loop resolves the seed the same way, so it still agrees step for step
    hist, _ = simulate_reference(
        HD, QLearner(), agents=20, rounds=15, replicates=2, seed=np.random.default_rng(4)
    )
    for t, act in enumerate(hist):
        np.testing.assert_array_equal(
            np.stack([np.bincount(row, minlength=2) for row in act]) / 20, a.actions[t]
        )
    assert simulate(HD, QLearner(), agents=4, rounds=1).info["seed"] is None
    with pytest.raises(LctInputError, match="seed"):
        simulate(HD, QLearner(), agents=4, rounds=1, seed=-3)
    assert pairing_method("auto") == "shuffle" and pairing_method("sort") == "sort"
    with pytest.raises(LctInputError, match="pairing"):
        pairing_method("random")


def test_large_population_runs_threaded_and_reproducibly():
    # above the worker-thread threshold: same seed, same pairing stream
    a = simulate(HD, QLearner(), agents=60_000, rounds=3, seed=9)
    b = simulate(HD, QLearner(), agents=60_000, rounds=3, seed=9)
    np.testing.assert_array_equal(a.actions, b.actions)
    np.testing.assert_array_equal(a.greedy, b.greedy)


def test_hawk_dove_boltzmann_q_approaches_the_logit_qre_as_rho_shrinks():
    """Boltzmann Q-learning (temperature T = 0.1): every method keeps being played, so as
    rho -> 0 each Q value tracks its expected payoff and the rest point is the logit QRE
    at T (which itself tends to the NE as T -> 0, see test_dynamics).  Finite rho adds
    noise whose bias shrinks with rho."""
    from lctgames.learning.dynamics import rest_point

    T = 0.1
    qre = rest_point(HD, [X_STAR, 1 - X_STAR], "logit", temperature=T)[0]
    assert 0.6 < qre < X_STAR
    err = {}
    for rho, rounds in ((0.02, 2500), (0.005, 6000)):
        L = QLearner(rho=rho, choice="boltzmann", temperature=T)
        traj = simulate(HD, L, agents=1000, rounds=rounds, replicates=2, seed=6)
        err[rho] = abs(traj.actions[-rounds // 5 :, :, 0].mean() - qre)
    assert err[0.005] < 0.5 * err[0.02]
    assert err[0.005] < sampling_band(qre, 1000)
