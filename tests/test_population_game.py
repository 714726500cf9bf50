"""The population game of a world: lattice, polynomial fit and its equilibria."""

from math import comb

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.equilibria import nash_equilibria
from lctgames.errors import LctInputError
from lctgames.games import MatrixGame
from lctgames.learning.population_game import (
    PayoffObservations,
    fit_payoffs,
    population_equilibria,
    replicator_growth,
    simplex_lattice,
)


@pytest.mark.parametrize("m, step", [(1, 1.0), (2, 0.5), (3, 0.25), (3, 0.1), (4, 0.2)])
def test_lattice_has_every_mix_of_the_step(m, step):
    X = simplex_lattice(m, step)
    k = round(1 / step)
    assert X.shape == (comb(k + m - 1, m - 1), m)
    assert np.allclose(X.sum(axis=1), 1.0) and np.all(X >= 0)
    assert np.allclose(X * k, np.round(X * k))
    assert len({tuple(r) for r in np.round(X * k).astype(int)}) == len(X)
    assert all(np.any(np.all(X == e, axis=1)) for e in np.eye(m))  # endpoints included


@pytest.mark.parametrize("step", [0.3, 0.0, -0.5, 1.5, float("nan")])
def test_lattice_refuses_a_step_that_does_not_divide_one(step):
    with pytest.raises(LctInputError, match="step"):
        simplex_lattice(3, step)


def linear(A):
    A = np.asarray(A, dtype=float)
    return lambda X: np.asarray(X, dtype=float) @ A.T


def symmetric_equilibria(A):
    """The symmetric equilibria of the matrix game A, from the equilibrium engine."""
    eqs = nash_equilibria(MatrixGame.symmetric(np.asarray(A, dtype=float)))
    return [np.asarray(e.p) for e in eqs.equilibria if e.symmetric]


def same_sets(a, b, tol=1e-6):
    return len(a) == len(b) and all(any(np.abs(x - y).max() <= tol for y in b) for x in a)


def test_hawk_dove_population_has_the_mixed_equilibrium_at_v_over_c():
    V, C = 2.0, 3.0
    A = [[(V - C) / 2, V], [0.0, V / 2]]
    (eq,) = population_equilibria(linear(A), 2)
    assert eq.mix == pytest.approx((V / C, 1 - V / C))
    assert eq.stability == "stable" and eq.growth < 0


def test_coordination_has_two_stable_pures_and_an_unstable_mix():
    eqs = population_equilibria(linear([[2.0, 0.0], [0.0, 1.0]]), 2)
    kinds = sorted((e.support, e.stability) for e in eqs)
    assert kinds == [((0,), "stable"), ((0, 1), "unstable"), ((1,), "stable")]
    mixed = next(e for e in eqs if e.support == (0, 1))
    assert mixed.mix == pytest.approx((1 / 3, 2 / 3))


@pytest.mark.parametrize("win, loss, stability", [(2, 1, "stable"), (1, 2, "unstable")])
def test_rock_paper_scissors_centre_and_its_replicator_stability(win, loss, stability):
    R = np.array([[0, -loss, win], [win, 0, -loss], [-loss, win, 0]], dtype=float)
    (eq,) = population_equilibria(linear(R), 3)
    assert eq.mix == pytest.approx((1 / 3,) * 3)
    assert eq.stability == stability


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from([2, 3]))
def test_a_flat_world_has_the_matrix_games_symmetric_equilibria(seed, m):
    A = np.random.default_rng(seed).uniform(0, 1, (m, m))
    found = [np.array(e.mix) for e in population_equilibria(linear(A), m)]
    assert same_sets(found, symmetric_equilibria(A))


def test_an_equilibrium_a_share_of_1e_4_from_a_pure_one_is_found():
    # the edge's payoff difference changes sign between the vertex and the first point of
    # the scan (1/600); a clean-clone run's flat-world test failed on such a game, and this
    # one (seed 1376035302) is one of the 7 that a search of 5000 random flat worlds found
    A = [[0.06952692696739726, 0.8055786366766557], [0.9498748814394704, 0.8054212408180651]]
    (eq,) = population_equilibria(linear(A), 2)
    (p,) = symmetric_equilibria(A)
    assert 0 < eq.mix[0] < 1e-3 and np.allclose(eq.mix, p, atol=1e-12)


def test_congestion_game_equilibrium_is_where_payoffs_equalise():
    a, b = np.array([1.0, 0.8, 0.5]), np.array([1.0, 2.0, 0.5])
    eqs = population_equilibria(lambda X: a - b * np.asarray(X), 3)
    assert len(eqs) == 1
    c = (np.sum(a / b) - 1) / np.sum(1 / b)
    assert eqs[0].mix == pytest.approx(tuple((a - c) / b))
    assert eqs[0].stability == "stable"  # a strictly decreasing payoff: a stable game


def test_a_method_that_never_pays_is_left_out_of_the_support():
    a, b = np.array([1.0, 0.8, -5.0]), np.array([1.0, 2.0, 0.5])
    (eq,) = population_equilibria(lambda X: a - b * np.asarray(X), 3)
    assert eq.support == (0, 1) and eq.mix[2] == 0.0
    # on the edge 1 - x0 = 0.8 - 2 x1 with x1 = 1 - x0: x0 = 2.2 / 3
    assert eq.mix == pytest.approx((2.2 / 3, 0.8 / 3, 0.0))
    v = a - b * np.array(eq.mix)
    assert v[0] == pytest.approx(v[1]) and v[2] < v[0]


def test_replicator_growth_at_a_vertex_includes_the_invasion_rate():
    A = np.array([[3.0, 1.0], [0.0, 2.0]])  # strict: pure 0 stable, invader earns 0 < 3
    eig = replicator_growth(linear(A), np.array([1.0, 0.0]))
    assert eig.real.max() == pytest.approx(0.0 - 3.0)


def observations(f, m=3, step=0.25, trials=6, noise=0.05, seed=0):
    rng = np.random.default_rng(seed)
    X = simplex_lattice(m, step)
    vals = np.full((len(X), trials, m), np.nan)
    cnt = np.zeros((len(X), trials, m))
    for p, x in enumerate(X):
        for t in range(trials):
            for i in np.flatnonzero(x > 0):
                n = int(rng.integers(20, 60))
                cnt[p, t, i] = n
                vals[p, t, i] = f(x)[i] + rng.normal(0, noise / np.sqrt(n))
    return PayoffObservations(tuple("abcdef"[:m]), X, vals, cnt)


def test_fit_recovers_a_quadratic_game_and_its_equilibrium():
    # f_i(x) = a_i - b_i x_i^2: the equilibrium equalises a_i - b_i x_i^2 on the support
    a, b = np.array([1.0, 0.9, 0.7]), np.array([2.0, 1.0, 0.5])

    def f(X):
        return a - b * np.asarray(X) ** 2

    truth = population_equilibria(f, 3)
    fit = fit_payoffs(observations(f, step=0.125, noise=0.02), bootstrap=60, seed=3)
    assert all(d >= 2 for d in fit.degrees) and np.all(fit.r2 > 0.99)
    eqs = population_equilibria(fit)
    assert len(eqs) == len(truth) == 1
    x, true = np.array(eqs[0].mix), np.array(truth[0].mix)
    assert np.abs(x - true).max() < 0.02
    lo, hi = np.array(eqs[0].ci).T
    assert np.all(lo <= true + 0.01) and np.all(true - 0.01 <= hi)
    assert eqs[0].stability == truth[0].stability == "stable"


def test_a_flat_world_fits_flat_within_its_bands():
    obs = observations(lambda X: np.array([-0.3, -0.5, -0.4]), noise=0.2, seed=5)
    fit = fit_payoffs(obs, bootstrap=100, seed=1)
    assert fit.degrees == (0, 0, 0)  # the one-SE rule: no slope the data can tell
    lo, hi = fit.band(simplex_lattice(3, 0.25))
    assert np.all(lo <= np.array([-0.3, -0.5, -0.4]) + 1e-9)
    assert np.all(np.array([-0.3, -0.5, -0.4]) <= hi + 1e-9)
    (eq,) = population_equilibria(fit)  # the best constant method, everywhere
    assert eq.support == (0,)


def test_same_seed_same_bootstrap():
    obs = observations(lambda X: -np.asarray(X), seed=2)
    a, b = fit_payoffs(obs, bootstrap=20, seed=9), fit_payoffs(obs, bootstrap=20, seed=9)
    x = simplex_lattice(3, 0.5)
    assert np.array_equal(a.band(x)[0], b.band(x)[0])


def test_observations_are_checked_when_built():
    X = simplex_lattice(2, 0.5)
    ok = np.ones((3, 2, 2))
    with pytest.raises(LctInputError, match="finite exactly where"):
        PayoffObservations(("a", "b"), X, ok, np.zeros((3, 2, 2)))
    with pytest.raises(LctInputError, match="summing to 1"):
        PayoffObservations(("a", "b"), X * 2, ok, ok)
    with pytest.raises(LctInputError, match="shape"):
        PayoffObservations(("a", "b"), X, ok[:, :, :1], ok[:, :, :1])


def test_a_method_never_used_cannot_be_fitted():
    obs = observations(lambda X: -np.asarray(X), m=2, step=0.5)
    vals, cnt = obs.values.copy(), obs.counts.copy()
    vals[:, :, 1], cnt[:, :, 1] = np.nan, 0
    with pytest.raises(LctInputError, match="not used at any mix"):
        fit_payoffs(PayoffObservations(obs.methods, obs.mixes, vals, cnt), bootstrap=0)


def test_learners_on_a_flat_population_game_land_where_they_do_on_the_matrix_game():
    # Hawk-Dove with noise: the rewards of a method at x are A[i, j] + noise with j ~ x;
    # as deviations from f_i(x) = (A x)_i they give the same learners the same landing.
    from lctgames.learning.learners import QLearner
    from lctgames.learning.matching import MatrixRewards
    from lctgames.learning.population_game import PopulationRewards, predict_landing
    from lctgames.learning.restpoints import predict

    A = np.array([[-0.5, 2.0], [0.0, 1.0]])
    rng = np.random.default_rng(0)
    X = simplex_lattice(2, 0.05)
    K = 4000
    dev = np.full((len(X), 2, K), np.nan)
    for p, x in enumerate(X):
        for i in range(2):
            if x[i] > 0:
                j = rng.choice(2, size=K, p=x)
                dev[p, i] = A[i, j] + rng.normal(0, 0.3, K) - (A @ x)[i]
    obs = observations(linear(A), m=2, step=0.05, noise=1e-3)
    fit = fit_payoffs(obs, bootstrap=0)
    learner = QLearner(rho=0.1, beta=0.1)
    got = predict_landing(fit, learner, PopulationRewards(fit, X, dev), seed=1)
    ref = predict(MatrixGame.symmetric(A), learner, rewards=MatrixRewards(A, noise_sd=0.3), seed=1)
    assert got.mix[0] == pytest.approx(ref.mix[0], abs=0.01)
