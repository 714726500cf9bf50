"""Predicted rest points: 1-D theory for 2 x 2 games, laws, an independent QRE solver,
and populations landing where the predictions say."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import optimize, stats

from lctgames.core.numeric import tv_distance
from lctgames.equilibria import nash_equilibria
from lctgames.errors import LctInputError
from lctgames.games import MatrixGame
from lctgames.games.examples import coordination, hawk_dove, rock_paper_scissors
from lctgames.learning.dynamics import logit_rhs
from lctgames.learning.learners import ErevRoth, FictitiousPlay, QLearner, StochasticFictitiousPlay
from lctgames.learning.matching import simulate
from lctgames.learning.restpoints import (
    Prediction,
    frozen_mix_response,
    logit_qre,
    logit_qre_2x2,
    perturbed_br_2x2,
    perturbed_br_equilibria,
    predict,
    q_rest_points,
    replicator_rest_points,
    settling_rounds,
)

HD = hawk_dove(2.0, 3.0)  # A = [[-0.5, 2], [0, 1]]: mixed ESS at 2/3 hawks
# a 3 x 3 game with an interior ESS at (5/12, 1/4, 1/3) (A negative definite on the
# tangent space)
G3 = MatrixGame.symmetric([[-1.0, 3.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, -1.0]], ["a", "b", "c"])

payoff = st.floats(-3, 3, allow_nan=False).map(lambda v: round(v, 3))
games2 = st.lists(payoff, min_size=4, max_size=4).map(lambda v: np.array(v).reshape(2, 2))


def softmax(v, tau):
    e = np.exp((v - v.max()) / tau)
    return e / e.sum()


def hd_qre_share(tau: float) -> float:
    """The Hawk-Dove logit QRE by hand: p = 1 / (1 + exp(-(1 - 1.5 p) / tau)), whose
    right side falls with p, so it has one root (found by bisection)."""
    return optimize.brentq(lambda p: p - 1.0 / (1.0 + math.exp(-(1 - 1.5 * p) / tau)), 0, 1)


# ---------------------------------------------------------------------------
# Logit QRE


def test_hawk_dove_qre_matches_the_one_dimensional_root():
    for tau in (0.05, 0.1, 0.3, 1.0, 5.0):
        (p,) = logit_qre_2x2(HD.A, tau)
        assert p == pytest.approx(hd_qre_share(tau), abs=1e-12)
        (q,) = logit_qre(HD, tau)
        assert q.mix[0] == pytest.approx(p, abs=1e-10)
        assert q.stability == "stable" and q.note == "principal branch"
    # the QRE tends to the mixed equilibrium as tau -> 0 and to the centre as tau grows
    assert abs(logit_qre_2x2(HD.A, 0.01)[0] - 2 / 3) < 0.01
    assert abs(logit_qre_2x2(HD.A, 100.0)[0] - 0.5) < 0.01


@settings(max_examples=25, deadline=None)
@given(games2, st.sampled_from([0.05, 0.2, 0.5, 1.0, 3.0]))
def test_general_qre_solver_finds_exactly_the_2x2_roots(A, tau):
    theory = logit_qre_2x2(A, tau)
    found = logit_qre(A, tau)
    assert len(found) == len(theory)
    np.testing.assert_allclose(sorted(c.mix[0] for c in found), theory, atol=1e-8)
    a, b = A[0, 0] - A[1, 0], A[0, 1] - A[1, 1]
    for c in found:
        x = np.array(c.mix)
        np.testing.assert_allclose(x, softmax(A @ x, tau), atol=1e-10)  # the law
        # 1-D logit dynamics: stable iff the slope of softmax(Ax/tau)_0 - p is negative
        p = x[0]
        slope = p * (1 - p) * (a - b) / tau - 1
        if abs(slope) > 1e-6:
            assert c.stability == ("stable" if slope < 0 else "unstable")


def test_coordination_has_three_qre_at_low_temperature_and_one_at_high():
    A = coordination(2, [2.0, 1.0]).A
    cold = logit_qre(A, 0.3)
    assert [c.stability for c in cold] == ["stable", "stable", "unstable"]
    np.testing.assert_allclose(sorted(c.mix[0] for c in cold), logit_qre_2x2(A, 0.3), atol=1e-9)
    assert len(logit_qre(A, 2.0)) == 1


def test_three_method_qre_agrees_with_gambit_principal_branch():
    gbt = pytest.importorskip("pygambit")
    g = gbt.Game.from_arrays(G3.A, G3.A.T)
    for tau in (1.0, 0.3, 0.1):
        res = gbt.qre.logit_solve_lambda(g, lam=[1 / tau])[0]
        prof = getattr(res, "profile", res)
        player = next(iter(g.players))
        ref = np.array([float(prof[s]) for s in player.strategies])
        (qre,) = [c for c in logit_qre(G3, tau) if c.note == "principal branch"]
        np.testing.assert_allclose(qre.mix, ref, atol=1e-5)


def test_three_method_qre_complete_against_a_brute_force_search():
    # a 3-method coordination game has up to 7 QRE (3 near-pure, 3 on edges, 1 inside);
    # at this temperature some have merged; Newton from every point of a fine grid of
    # the simplex is a slow but independent search
    A = coordination(3, [3.0, 2.0, 1.0]).A
    tau = 0.25
    ref = []
    k = 30
    for i in range(1, k):
        for j in range(1, k - i):
            x = np.array([i, j, k - i - j]) / k
            sol = optimize.root(lambda y: softmax(A @ np.abs(y), tau) - np.abs(y), x, tol=1e-13)
            y = np.abs(sol.x)
            if sol.success and np.abs(softmax(A @ y, tau) - y).max() < 1e-10:
                if not any(np.abs(y - r).max() < 1e-6 for r in ref):
                    ref.append(y)
    found = logit_qre(A, tau)
    assert len(found) == len(ref) >= 5
    for r in ref:
        assert min(np.abs(np.array(c.mix) - r).max() for c in found) < 1e-7
    # stable ones: the three near-pure profiles (the logit dynamics' attractors)
    assert sum(c.stability == "stable" for c in found) == 3
    for c in found:
        J_ok = np.abs(logit_rhs(A, np.array(c.mix), tau)).max() < 1e-9
        assert J_ok


# ---------------------------------------------------------------------------
# Perturbed best-response equilibria and replicator rest points


@settings(max_examples=60, deadline=None)
@given(games2, st.sampled_from([0.0, 0.05, 0.2, 0.5]))
def test_perturbed_br_solver_matches_the_2x2_closed_form(A, beta):
    a, b = A[0, 0] - A[1, 0], A[0, 1] - A[1, 1]
    if abs(a) < 1e-6 or abs(b) < 1e-6 or abs(a - b) < 1e-6:
        return  # ties on a whole face or at a pure profile: degenerate
    found = perturbed_br_equilibria(A, beta)
    np.testing.assert_allclose(
        sorted(c.mix[0] for c in found), perturbed_br_2x2(A, beta), atol=1e-9
    )
    for c in found:
        x = np.array(c.mix)
        f = A @ x
        best = np.flatnonzero(f >= f.max() - 1e-9)
        y = (x - beta / 2) / (1 - beta)
        assert set(np.flatnonzero(y > 1e-9)) <= set(best)  # plays only best responses


@settings(max_examples=25, deadline=None)
@given(st.lists(payoff, min_size=9, max_size=9))
def test_perturbed_br_with_no_exploration_are_the_symmetric_nash_equilibria(v):
    g = MatrixGame.symmetric(np.array(v).reshape(3, 3))
    eqs = nash_equilibria(g)
    if eqs.degenerate:
        return
    ne = sorted(tuple(np.round(e.p, 7)) for e in eqs.symmetric_equilibria())
    pbr = sorted(tuple(np.round(c.mix, 7)) for c in perturbed_br_equilibria(g, 0.0))
    assert pbr == ne


def test_perturbed_br_stability_and_shift():
    hd = perturbed_br_equilibria(HD, 0.2)
    assert (
        len(hd) == 1 and hd[0].mix == pytest.approx((2 / 3, 1 / 3)) and hd[0].stability == "stable"
    )
    # the prisoner's dilemma's pure equilibrium moves by beta/2
    (pd,) = perturbed_br_equilibria([[3.0, 0.0], [5.0, 1.0]], 0.2)
    assert pd.mix == pytest.approx((0.1, 0.9))
    coord = perturbed_br_equilibria(coordination(2, [2.0, 1.0]), 0.1)
    assert [c.stability for c in coord] == ["stable", "stable", "unstable"]
    assert perturbed_br_equilibria(rock_paper_scissors(1, 2), 0.1)[0].stability == "unstable"
    assert perturbed_br_equilibria(rock_paper_scissors(2, 1), 0.1)[0].stability == "stable"
    # zero-sum: best-response dynamics converge to the centre
    assert perturbed_br_equilibria(rock_paper_scissors(1, 1), 0.0)[0].stability == "stable"
    flat = perturbed_br_equilibria([[1.0, 1.0], [1.0, 1.0]], 0.1)
    assert any("continuum" in c.note for c in flat)


def test_replicator_rest_points():
    pts = replicator_rest_points(HD)
    assert [c.stability for c in pts] == ["stable", "unstable", "unstable"]
    np.testing.assert_allclose([c.mix for c in pts], [[2 / 3, 1 / 3], [1, 0], [0, 1]], atol=1e-12)
    centre = [c for c in replicator_rest_points(rock_paper_scissors(1, 1)) if min(c.mix) > 0]
    assert centre[0].stability == "neutral"
    unstable = [c for c in replicator_rest_points(rock_paper_scissors(1, 2)) if min(c.mix) > 0]
    assert unstable[0].stability == "unstable"


# ---------------------------------------------------------------------------
# The frozen-mix response


def test_frozen_mix_response_of_greedy_q_against_pure_hawks_is_exact():
    # against hawks only, rewards are certain (hawk -0.5, dove 0): every estimate
    # converges and the learner plays dove except when exploring, F = (beta/2, 1-beta/2)
    L = QLearner(rho=0.5, beta=0.2)
    fr = frozen_mix_response(HD, L, [[1.0, 0.0]], learners=2000, batches=4, rounds=200, seed=1)
    se = math.sqrt(0.1 * 0.9 / (2000 * 4 * 200))
    assert fr.response[0, 0] == pytest.approx(0.1, abs=5 * se)


def test_frozen_mix_response_of_sfp_is_the_logit_response():
    # beliefs of a 1/t learner converge to the frozen mix: F(x) = softmax(A x / tau)
    L = StochasticFictitiousPlay(temperature=0.3)
    X = np.array([[0.2, 0.8], [0.5, 0.5], [0.9, 0.1]])
    fr = frozen_mix_response(HD, L, X, learners=500, batches=4, rounds=300, burn=1200, seed=2)
    expect = np.array([softmax(HD.A @ x, 0.3) for x in X])
    # sampling error plus the O(1/t) spread of the beliefs
    np.testing.assert_allclose(fr.response, expect, atol=5 * fr.se.max() + 0.005)


def test_frozen_mix_response_is_reproducible_and_validates():
    L = QLearner(rho=0.3, beta=0.1)
    a = frozen_mix_response(HD, L, [0.4, 0.6], learners=50, rounds=20, burn=10, seed=3)
    b = frozen_mix_response(HD, L, [0.4, 0.6], learners=50, rounds=20, burn=10, seed=3)
    np.testing.assert_array_equal(a.batch, b.batch)
    with pytest.raises(LctInputError):
        frozen_mix_response(HD, L, [0.4, 0.4], learners=5, rounds=2)
    with pytest.raises(LctInputError):
        predict(MatrixGame([[1, 0], [0, 1]], [[0, 1], [1, 0]]), L)


def test_settling_rounds():
    assert settling_rounds(QLearner(rho=0.1, beta=0.1), 2) == (10, 200)
    assert settling_rounds(QLearner(rho=0.1, beta=0.1, gamma=0.5), 2) == (20, 400)
    assert settling_rounds(ErevRoth(), 3) == (0, 0)


# ---------------------------------------------------------------------------
# Populations land on the predictions


def population_mix(game, learner, *, agents, rounds, replicates, seed, window, **kw):
    """Mean of the replicates' window-mean mixes and its 95% t half-width."""
    traj = simulate(
        game, learner, agents=agents, rounds=rounds, replicates=replicates, seed=seed, **kw
    )
    xk = traj.actions[-window:].mean(axis=0)
    half = stats.t.ppf(0.975, replicates - 1) * xk.std(axis=0, ddof=1) / math.sqrt(replicates)
    return xk.mean(axis=0), half


@pytest.mark.parametrize("tau", [0.05, 0.3, 1.0])
def test_sfp_population_lands_on_the_hawk_dove_qre(tau):
    """Issue 13: SFP on Hawk-Dove (V=2, C=3) at tau in {0.05, 0.3, 1} ends within
    tolerance of the logit QRE computed by hand (1-D root).  Tolerance: the TV band of
    the verdict, max(0.02, 1/sqrt(N)) = 0.022 for 2000 agents."""
    p = hd_qre_share(tau)
    pred = predict(HD, StochasticFictitiousPlay(temperature=tau))
    assert pred.method == "logit-qre" and pred.mix[0] == pytest.approx(p, abs=1e-9)
    x, _ = population_mix(
        HD, StochasticFictitiousPlay(temperature=tau), agents=2000, rounds=1200,
        replicates=2, seed=11, window=300,
    )  # fmt: skip
    assert abs(x[0] - p) <= 0.022
    assert abs(x[0] - p) <= 0.005  # measured: within 0.002 at these sizes


def assert_population_within_prediction(pred: Prediction, x, half):
    """The population's mean mix and the prediction agree within the sum of their 95%
    half-widths (each share)."""
    hw = np.array(pred.halfwidth)
    gap = np.abs(np.array(pred.mix) - x)
    assert np.all(gap <= hw + half), (pred.mix, hw, x, half)


@pytest.mark.parametrize(
    "rho,rounds,window", [(0.8, 600, 300), (0.1, 1500, 800)], ids=["rho0.8", "rho0.1"]
)
def test_q_population_lands_within_the_prediction_on_hawk_dove(rho, rounds, window):
    L = QLearner(rho=rho, beta=0.1)
    pred = predict(HD, L, seed=5)
    assert (
        pred.method == "frozen-mix-fixed-point"
        and pred.candidates[pred.index].stability == "stable"
    )
    # far from the equilibrium (the stale-estimate effect), and the prediction is tight
    assert pred.mix[0] < 0.6 and max(pred.halfwidth) < 0.01
    x, half = population_mix(HD, L, agents=1500, rounds=rounds, replicates=4, seed=6, window=window)
    assert_population_within_prediction(pred, x, half)
    # the small-step limit (perturbed best-response equilibrium) is the equilibrium here
    assert pred.limit[0].mix == pytest.approx((2 / 3, 1 / 3))


def test_q_population_lands_within_the_prediction_at_small_step():
    # rho = 0.01: a settling run of M / (rho beta) = 2000 rounds; analysis/
    # restpoints_q_table.py runs the heavy version (more agents, rounds, rho values)
    L = QLearner(rho=0.01, beta=0.1)
    pred = predict(HD, L, seed=7)
    x, half = population_mix(HD, L, agents=600, rounds=5000, replicates=3, seed=8, window=2500)
    assert 0.55 < pred.mix[0] < 0.62
    assert_population_within_prediction(pred, x, half)


@pytest.mark.parametrize("rho,rounds", [(0.8, 600), (0.1, 1800)], ids=["rho0.8", "rho0.1"])
def test_q_population_lands_within_the_prediction_on_a_3x3_game(rho, rounds):
    L = QLearner(rho=rho, beta=0.1)
    pred = predict(G3, L, seed=9)
    assert pred.methods == ("a", "b", "c")
    x, half = population_mix(
        G3, L, agents=1500, rounds=rounds, replicates=4, seed=10, window=rounds // 2
    )
    assert_population_within_prediction(pred, x, half)
    ess = np.array([5 / 12, 1 / 4, 1 / 3])
    assert tv_distance(np.array(pred.mix), ess) > 0.05  # lands off the interior ESS


def test_conflict_fraction_does_not_move_the_rest_point():
    # agents out of a conflict neither play nor update: the same F, the same rest point
    L = QLearner(rho=0.8, beta=0.1)
    pred = predict(HD, L, seed=12)
    x, half = population_mix(
        HD, L, agents=3000, rounds=1500, replicates=4, seed=13, window=700,
        conflict_fraction=0.4,
    )  # fmt: skip
    assert_population_within_prediction(pred, x, half)


def test_boltzmann_q_prediction_and_its_qre_limit():
    L = QLearner(rho=0.1, choice="boltzmann", temperature=0.3)
    pred = predict(HD, L, seed=14)
    (lim,) = pred.limit
    assert lim.kind == "logit-qre" and lim.mix[0] == pytest.approx(hd_qre_share(0.3), abs=1e-9)
    x, half = population_mix(HD, L, agents=1500, rounds=800, replicates=4, seed=15, window=400)
    assert_population_within_prediction(pred, x, half)
    assert lim.mix[0] - pred.mix[0] > 0.02  # constant steps move it off the QRE


def test_coordination_q_has_two_stable_rest_points_and_picks_the_basin_of_the_start():
    g = coordination(2, [2.0, 1.0])
    L = QLearner(rho=0.3, beta=0.1)
    pred = q_rest_points(g, L, seed=16)
    stab = sorted((round(c.mix[0], 1), c.stability) for c in pred.candidates)
    assert [s for _, s in stab] == ["stable", "unstable", "stable"]
    lo, mid, hi = (c.mix[0] for c in sorted(pred.candidates, key=lambda c: c.mix[0]))
    assert lo < 0.1 and hi > 0.9 and 0.2 < mid < 0.5
    assert predict(g, L, init_mix=[0.8, 0.2], seed=16).mix[0] > 0.9
    assert predict(g, L, init_mix=[0.1, 0.9], seed=16).mix[0] < 0.1


def test_exact_predictions_and_their_landing_points():
    sfp = predict(HD, StochasticFictitiousPlay(temperature=0.2))
    assert sfp.ci == tuple((v, v) for v in sfp.mix) and sfp.halfwidth == (0.0, 0.0)
    fp = predict(HD, FictitiousPlay(beta=0.2))
    assert fp.method == "perturbed-best-response" and fp.mix == pytest.approx((2 / 3, 1 / 3))
    er = predict(HD, ErevRoth())
    assert er.method == "replicator-rest-point" and er.mix == pytest.approx((2 / 3, 1 / 3))
    # no stable rest point on the unstable rock-paper-scissors: no landing point
    for learner in (ErevRoth(), FictitiousPlay(), StochasticFictitiousPlay(temperature=0.1)):
        assert predict(rock_paper_scissors(1, 2), learner).mix is None
    d = json.loads(json.dumps(fp.to_dict()))
    assert d["method"] == "perturbed-best-response" and d["methods"] == ["hawk", "dove"]
    assert d["candidates"][0]["support"] == [0, 1]


def test_team_and_aligned_rewards_predict_in_the_learned_game():
    from lctgames.team import RewardRule

    # with the pair's total as reward, Hawk-Dove's learned game makes dove dominant:
    # Q-learners settle at the exploration floor, beta / 2 hawks, as a population does
    L = QLearner(rho=0.3, beta=0.1)
    pred = predict(HD, L, reward_rule="team", seed=17)
    assert pred.mix[0] == pytest.approx(0.05, abs=0.01)
    assert pred.settings["reward_rule"]["kind"] == "team"
    x, half = population_mix(
        HD, L, agents=1000, rounds=400, replicates=3, seed=18, window=200, reward_rule="team"
    )
    assert_population_within_prediction(pred, x, half)
    # aligned with hawk as the counterfactual: hawk always earns 0, dove 3 against a
    # hawk; the same floor (a population approaches it slowly: the signal is weak)
    aligned = predict(HD, L, reward_rule=RewardRule("aligned", "default:hawk"), seed=17)
    assert aligned.mix[0] == pytest.approx(0.05, abs=0.01)
    # fictitious play best-responds in the learned game whatever the rewards
    assert predict(HD, FictitiousPlay(beta=0.2), reward_rule="team").mix[0] == pytest.approx(0.1)
    # a reward set by the whole population has no frozen-mix prediction
    pop = RewardRule("team", scope="population")
    none = predict(HD, L, reward_rule=pop)
    assert none.mix is None and "whole population" in none.note
    with pytest.raises(LctInputError, match="whole population"):
        frozen_mix_response(HD, L, [0.5, 0.5], learners=5, rounds=2, reward_rule=pop)


def test_progress_reports_steps_to_the_end():
    calls = []
    predict(HD, QLearner(rho=0.8), seed=1, progress=lambda d, t: calls.append((d, t)))
    assert calls[0][0] == 0 and calls[-1][0] == calls[-1][1]
    assert len({t for _, t in calls}) == 1 and [d for d, _ in calls] == sorted(d for d, _ in calls)
    calls.clear()
    predict(HD, FictitiousPlay(), progress=lambda d, t: calls.append((d, t)))
    assert calls == [(0, 1), (1, 1)]


def test_q_prediction_survives_a_secant_of_noise():
    """Issue 24 (map at rho = 0.0213 predicted `none`): the first quasi-Newton step of this
    seed was so short that its change of G was noise, and the secant update flipped the
    slope's sign, after which the steps ran to the boundary (hawk 1.0, residual 0.95).
    The slope is now updated only from a change of G that stands out of the noise."""
    pred = predict(HD, QLearner(rho=0.02132), seed=880760444536571800)
    assert pred.mix is not None
    assert pred.mix[0] == pytest.approx(0.558, abs=0.01)
    assert all(c.stability == "stable" for c in pred.candidates)
