"""Mean dynamics: agreement with nashpy, known rest points, and the simulated mix."""

from __future__ import annotations

import warnings

import nashpy as nash
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from lctgames.errors import LctInputError
from lctgames.learning.dynamics import (
    best_response,
    best_response_dynamics,
    erev_roth_mean_field,
    learner_dynamics,
    logit_dynamics,
    replicator,
    replicator_rhs,
    rest_point,
)
from lctgames.learning.learners import ErevRoth, FictitiousPlay, QLearner, StochasticFictitiousPlay
from lctgames.learning.matching import simulate

HD = np.array([[-0.5, 2.0], [0.0, 1.0]])
RPS_UNSTABLE = np.array([[0.0, -2.0, 1.0], [1.0, 0.0, -2.0], [-2.0, 1.0, 0.0]])  # win 1 < loss 2
RPS_ZERO = np.array([[0.0, -1.0, 1.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]])
PD = np.array([[3.0, 0.0], [5.0, 1.0]])


@pytest.mark.parametrize(
    "A,x0", [(RPS_UNSTABLE, [0.5, 0.3, 0.2]), (HD, [0.1, 0.9]), (RPS_ZERO, [0.6, 0.3, 0.1])]
)
def test_replicator_matches_nashpy(A, x0):
    t = np.linspace(0, 15, 151)
    ours = replicator(A, x0, t).x
    theirs = nash.Game(A, A.T).replicator_dynamics(y0=np.array(x0), timepoints=t)
    np.testing.assert_allclose(ours, theirs, atol=2e-6)


@given(
    arrays(float, (3, 3), elements=st.floats(-2, 2)),
    arrays(float, 3, elements=st.floats(0.05, 1)),
)
def test_replicator_stays_on_simplex_and_matches_nashpy(A, w):
    x0 = w / w.sum()
    t = np.linspace(0, 3, 31)
    ours = replicator(A, x0, t).x
    np.testing.assert_allclose(ours.sum(axis=1), 1.0, atol=1e-8)
    assert np.all(ours > -1e-9)
    theirs = nash.Game(A, A.T).replicator_dynamics(y0=x0, timepoints=t)
    np.testing.assert_allclose(ours, theirs, atol=1e-5)


def test_replicator_known_behaviour():
    t = np.linspace(0, 60, 61)
    # Hawk-Dove: interior ESS 2/3 attracts
    assert replicator(HD, [0.1, 0.9], t).x[-1, 0] == pytest.approx(2 / 3, abs=1e-6)
    # zero-sum RPS: x1 x2 x3 is a constant of motion (closed orbits, no convergence)
    x = replicator(RPS_ZERO, [0.5, 0.3, 0.2], t).x
    np.testing.assert_allclose(x.prod(axis=1), 0.03, rtol=1e-5)
    # unstable RPS: spirals out, the product shrinks toward the boundary
    y = replicator(RPS_UNSTABLE, [0.4, 0.3, 0.3], t).x
    assert y[-1].prod() < 0.2 * y[0].prod()
    np.testing.assert_allclose(replicator_rhs(HD, np.array([2 / 3, 1 / 3])), 0.0, atol=1e-12)


#: A -EI game of the demo log (3 methods, all payoffs negative): the solver's trial steps
#: left the simplex, where x * (Ax - x.Ax) overflowed and the "rest point" came out as
#: shares summing to 0.12 from 19 of these 31 starts.
NEG_EI = np.array(
    [[-0.54604924, -0.11495361, -0.06478431],
     [-0.28548659, -0.16299032, -0.1338588],
     [-0.30181519, -0.21076627, -0.19338834]]
)  # fmt: skip


def test_replicator_rest_points_stay_on_the_simplex_without_warnings():
    starts = [np.ones(3) / 3, *np.random.default_rng(0).dirichlet(np.ones(3), 30)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ends = np.array([rest_point(NEG_EI, x0, horizon=200.0) for x0 in starts])
    np.testing.assert_allclose(ends.sum(axis=1), 1.0, atol=1e-12)
    assert (ends >= -1e-12).all()
    # every start heads to the game's symmetric equilibrium (nashpy's), the third method
    # dying out slowly (its payoff lag is small)
    (ne,) = [x for x, y in nash.Game(NEG_EI, NEG_EI.T).support_enumeration() if np.allclose(x, y)]
    assert 0.5 * np.abs(ends - ne).sum(axis=1).max() < 0.05
    assert np.abs([replicator_rhs(NEG_EI, x) for x in ends]).max() < 0.01


def test_logit_rest_point_is_a_quantal_response_equilibrium():
    T = 0.2
    x = rest_point(HD, [0.5, 0.5], "logit", temperature=T)
    f = HD @ x
    q = np.exp(f / T) / np.exp(f / T).sum()
    np.testing.assert_allclose(x, q, atol=1e-7)
    # small temperature -> close to the NE
    x_small = rest_point(HD, [0.5, 0.5], "logit", temperature=0.01, horizon=400)
    assert abs(x_small[0] - 2 / 3) < 0.01 < abs(x[0] - 2 / 3)
    traj = logit_dynamics(HD, [0.2, 0.8], np.linspace(0, 5, 6), 0.2)
    np.testing.assert_allclose(traj.x.sum(axis=1), 1.0)


def test_best_response_dynamics_rest_points():
    assert rest_point(HD, [0.1, 0.9], "best-response", horizon=40)[0] == pytest.approx(
        2 / 3, abs=0.01
    )
    # exploration beta: the pure NE shifts to the beta-mixed profile
    x = rest_point(PD, [0.5, 0.5], "best-response", beta=0.2, horizon=40)
    np.testing.assert_allclose(x, [0.1, 0.9], atol=1e-6)
    np.testing.assert_allclose(best_response(RPS_ZERO, np.full(3, 1 / 3)), np.full(3, 1 / 3))
    traj = best_response_dynamics(PD, [0.9, 0.1], np.linspace(0, 3, 4))
    assert np.all(np.diff(traj.x[:, 1]) > 0)


def test_erev_roth_mean_field_tracks_simulation():
    """Homogeneous mean field vs a simulated Erev-Roth population (large s0 keeps the
    agents nearly homogeneous): the simulated mix stays within the sampling band plus
    the heterogeneity slowdown of the mean field."""
    L = ErevRoth(s0=50.0, shift=0.1)
    traj = simulate(HD, L, agents=2000, rounds=1500, replicates=2, seed=3)
    mf = erev_roth_mean_field(HD, traj.rounds, s0=L.s0, shift=L.shift)
    x = traj.actions[:, :, 0].mean(axis=1)
    gap = np.abs(x - mf.x[:, 0])
    assert gap[150:].max() < 0.03
    assert mf.x[-1, 0] > x[150]  # both still climbing toward 2/3
    assert abs(mf.x[-1, 0] - 2 / 3) < abs(mf.x[150, 0] - 2 / 3)


def test_learner_dynamics_mapping():
    assert learner_dynamics(ErevRoth())[0] == "replicator"
    assert learner_dynamics(StochasticFictitiousPlay(temperature=0.3)) == (
        "logit",
        {"temperature": 0.3},
    )
    assert learner_dynamics(QLearner(choice="boltzmann", temperature=0.2))[0] == "logit"
    assert learner_dynamics(FictitiousPlay(beta=0.1)) == ("best-response", {"beta": 0.1})


def test_dynamics_bad_input():
    with pytest.raises(LctInputError, match="square"):
        replicator(np.ones((2, 3)), [0.5, 0.5], [0, 1])
    with pytest.raises(LctInputError, match="x0"):
        replicator(HD, [0.5, 0.6], [0, 1])
    with pytest.raises(LctInputError, match="temperature"):
        logit_dynamics(HD, [0.5, 0.5], [0, 1], 0.0)
    with pytest.raises(LctInputError, match="increasing"):
        replicator(HD, [0.5, 0.5], [1, 0])


def test_simulation_mean_field_only_for_erev_roth():
    from lctgames.learning.dynamics import simulation_mean_field

    L = ErevRoth(s0=30.0)
    traj = simulate(HD, L, agents=1000, rounds=300, replicates=2, seed=1, init_mix=[0.3, 0.7])
    mf, gap = simulation_mean_field(traj, HD, L)
    assert mf.x.shape == (300, 2) and gap < 0.05
    assert mf.x[0, 0] > 0.3  # starts from the run's initial mix, one round in
    assert simulation_mean_field(traj, HD, QLearner()) is None
    assert simulation_mean_field(traj, HD, ErevRoth(phi=0.1)) is None
