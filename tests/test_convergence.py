"""Convergence verdicts: known outcomes, and never "converged" on rock-paper-scissors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from lctgames.games import MatrixGame
from lctgames.learning.convergence import (
    VERDICTS,
    ConvergenceResult,
    check,
    convergence_verdict,
    default_tolerance,
    expected_point,
    mix_regret,
    settling_rounds,
)
from lctgames.learning.learners import ErevRoth, FictitiousPlay, QLearner, StochasticFictitiousPlay

HD = MatrixGame.symmetric([[-0.5, 2.0], [0.0, 1.0]], ["hawk", "dove"], name="hawk-dove")
COORD = MatrixGame.symmetric([[2.0, 0.0], [0.0, 1.0]], ["a", "b"])
PD = MatrixGame.symmetric([[3.0, 0.0], [5.0, 1.0]], ["C", "D"])
RPS_UNSTABLE = MatrixGame.symmetric([[0, -2, 1], [1, 0, -2], [-2, 1, 0.0]], ["R", "P", "S"])
RPS_ZERO = MatrixGame.symmetric([[0, -1, 1], [1, 0, -1], [-1, 1, 0.0]], ["R", "P", "S"])


def eq_index(eqs, p):
    for i, e in enumerate(eqs.equilibria):
        if e.symmetric and np.allclose(e.p, p, atol=1e-9):
            return i
    raise AssertionError(f"no symmetric equilibrium {p}")


@pytest.mark.parametrize(
    "learner,rounds,init",
    [
        (FictitiousPlay(), 2000, None),
        (ErevRoth(), 2000, [0.5, 0.3, 0.2]),
        (ErevRoth(), 2000, None),  # starts at the unstable NE and slowly leaves it
        (QLearner(rho=0.1, beta=0.1), 1500, None),
        (StochasticFictitiousPlay(temperature=0.1), 1500, None),
    ],
    ids=["fp", "erev-roth", "erev-roth-centre", "q", "sfp"],
)
def test_unstable_rps_is_not_converged(learner, rounds, init):
    res, _, eqs = check(
        RPS_UNSTABLE, learner, agents=600, rounds=rounds, replicates=2, seed=1, init_mix=init
    )
    assert res.verdict == "not-converged", res.summary()
    assert res.equilibrium is None
    assert eqs[res.nearest_equilibrium].stability == "unstable"
    assert res.consistent  # no stable equilibrium: non-convergence is what theory says


def test_hawk_dove_erev_roth_still_approaching_is_not_called_elsewhere():
    # cumulative steps: flat late windows off the NE are not rest points
    res, _, eqs = check(HD, ErevRoth(), agents=1000, rounds=1000, replicates=2, seed=3)
    assert res.verdict in ("converged", "not-converged")
    if res.verdict == "not-converged":
        assert res.nearest_equilibrium == eq_index(eqs, [2 / 3, 1 / 3])


def test_zero_sum_rps_replicator_like_learner_not_converged():
    res, _, _ = check(
        RPS_ZERO,
        ErevRoth(),
        agents=600,
        rounds=2000,
        replicates=2,
        seed=2,
        init_mix=[0.5, 0.3, 0.2],
    )
    assert res.verdict == "not-converged"


def test_flat_fictitious_play_phase_is_not_convergence():
    """DESIGN.md §4: FP on the unstable RPS sits on one pure profile for hundreds of
    rounds.  Flat, yet its beliefs lag the realised mix: not converged."""
    res, traj, _ = check(
        RPS_UNSTABLE, FictitiousPlay(), agents=2000, rounds=4000, seed=0, window=400
    )
    assert res.window_range == 0.0 and res.drift == 0.0  # perfectly flat window
    assert max(res.final_mix) == 1.0  # on a pure profile
    assert res.regret == pytest.approx(1.0)  # the winning reply earns 1 more
    assert res.verdict == "not-converged"
    assert res.velocity > res.tolerance
    assert any("velocity" in e for e in res.evidence)


def test_hawk_dove_fictitious_play_converges_to_the_mixed_ess():
    res, traj, eqs = check(HD, FictitiousPlay(), agents=1000, rounds=1500, replicates=3, seed=3)
    k = eq_index(eqs, [2 / 3, 1 / 3])
    assert res.verdict == "converged" and res.equilibrium == k
    assert res.stability == "stable" and res.consistent
    assert res.replicate_equilibria == (k, k, k)
    assert res.final_mix_ci_low[0] <= res.final_mix[0] <= res.final_mix_ci_high[0]
    assert abs(res.final_mix[0] - 2 / 3) <= res.tolerance
    assert res.entered_round is not None and 0 < res.entered_round < 1500
    lo, hi = res.entered_round_range
    assert lo <= res.entered_round <= hi
    assert res.regret < 0.05


def test_constant_step_q_learning_settles_off_the_ne():
    """DESIGN.md §4: rho = 0.8 (the thesis's maze setting) sits near 0.2 hawks: a stable
    point that exploration does not explain."""
    res, _, eqs = check(
        HD, QLearner(rho=0.8, gamma=1.0, beta=0.2), agents=1000, rounds=1500, replicates=2, seed=4
    )
    assert res.verdict == "converged-elsewhere"
    assert res.final_mix[0] < 0.35
    assert res.nearest_equilibrium == eq_index(eqs, [2 / 3, 1 / 3])
    assert res.within_expected_shift is False
    assert not res.consistent  # a stable equilibrium exists and was not reached
    assert res.regret > 0.3
    # ... but it is where the learner's own rest point is predicted (issue 13)
    pred = res.predicted
    assert pred["method"] == "frozen-mix-fixed-point" and len(pred["ci"]) == 2
    assert res.tv_to_predicted == pytest.approx(
        0.5 * np.abs(np.array(res.final_mix) - pred["mix"]).sum()
    )
    assert res.at_predicted is True and res.tv_to_predicted <= res.tolerance
    text = res.evidence[0]
    assert text.startswith("constant-step Q (ε-greedy, ρ = 0.8, β = 0.2) settles at 0.")
    assert "predicted 0." in text and "equilibrium 0.667 hawk" in text and "stale" in text
    assert not any("not explained by exploration" in e for e in res.evidence)
    assert "predicted" in res.summary()


def test_prisoners_dilemma_q_learning_within_exploration_shift():
    beta = 0.1
    res, _, eqs = check(
        PD, QLearner(rho=0.1, beta=beta), agents=2000, rounds=400, replicates=2, seed=5
    )
    k = eq_index(eqs, [0.0, 1.0])
    assert res.verdict == "converged-elsewhere" and res.nearest_equilibrium == k
    row = [i for i, e in enumerate(eqs.equilibria) if e.symmetric].index(k)
    np.testing.assert_allclose(res.expected_points[row], [beta / 2, 1 - beta / 2])
    assert res.expected_shifts[row] == pytest.approx(beta / 2)
    assert res.within_expected_shift is True and res.consistent


def test_prisoners_dilemma_fp_converges_to_defection():
    res, _, eqs = check(PD, FictitiousPlay(), agents=500, rounds=300, replicates=2, seed=6)
    assert res.verdict == "converged" and res.equilibrium == eq_index(eqs, [0.0, 1.0])


def test_coordination_verdict_depends_on_the_start():
    out = {}
    for start in ([0.7, 0.3], [0.1, 0.9]):
        res, _, eqs = check(
            COORD, ErevRoth(), agents=500, rounds=600, replicates=2, seed=7, init_mix=start
        )
        assert res.verdict == "converged"
        out[tuple(start)] = res.equilibrium
    assert out[(0.7, 0.3)] == eq_index(eqs, [1.0, 0.0])
    assert out[(0.1, 0.9)] == eq_index(eqs, [0.0, 1.0])


def test_sfp_settles_at_the_logit_qre():
    L = StochasticFictitiousPlay(temperature=0.2)
    res, _, eqs = check(HD, L, agents=2000, rounds=1500, replicates=2, seed=8)
    row = [i for i, e in enumerate(eqs.equilibria) if e.symmetric].index(
        eq_index(eqs, [2 / 3, 1 / 3])
    )
    qre = np.array(res.expected_points[row])
    f = HD.A @ qre
    np.testing.assert_allclose(qre, np.exp(f / 0.2) / np.exp(f / 0.2).sum(), atol=1e-6)
    assert np.abs(np.array(res.final_mix) - qre).sum() / 2 <= res.tolerance
    np.testing.assert_allclose(res.predicted["mix"], qre, atol=1e-6)
    assert res.predicted["method"] == "logit-qre" and res.at_predicted
    assert res.verdict in ("converged-elsewhere", "converged")
    if res.verdict == "converged-elsewhere":
        assert res.within_expected_shift


def test_verdict_without_and_with_a_given_prediction():
    from lctgames.learning.restpoints import predict

    res, traj, eqs = check(
        HD, ErevRoth(), agents=200, rounds=100, replicates=2, seed=9, predict_rest_point=False
    )
    assert res.predicted is None and res.tv_to_predicted is None and res.at_predicted is None
    pred = predict(HD, ErevRoth())
    again = convergence_verdict(traj, HD, eqs, prediction=pred)
    assert again.verdict == res.verdict and again.predicted == pred.to_dict()
    assert again.predicted["method"] == "replicator-rest-point"
    assert again.tv_to_predicted == pytest.approx(
        0.5 * np.abs(np.array(again.final_mix) - pred.mix).sum()
    )


def test_no_landing_point_predicted_on_the_unstable_rps():
    res, _, _ = check(RPS_UNSTABLE, FictitiousPlay(), agents=300, rounds=300, seed=2)
    assert res.predicted["mix"] is None and res.tv_to_predicted is None
    assert "no landing point predicted" in res.evidence[0] and res.verdict == "not-converged"


def test_settling_rounds_scale_with_the_conflict_fraction():
    # with 20% of the agents in a conflict each round, an agent updates 5 times slower:
    # 200 settling rounds of updates need 1000 rounds
    L = QLearner(rho=0.1, beta=0.1)
    res, _, _ = check(
        HD, L, agents=2000, rounds=600, seed=1, conflict_fraction=0.2, predict_rest_point=False
    )
    assert res.verdict == "not-converged" and any("1000 rounds" in e for e in res.evidence)


def test_result_records_its_provenance_and_serializes():
    res, traj, _ = check(HD, ErevRoth(s0=2.0), agents=200, rounds=100, replicates=2, seed=9)
    assert isinstance(res, ConvergenceResult) and res.verdict in VERDICTS
    assert res.learner == "erev-roth" and res.params["s0"] == 2.0
    assert res.seed == 9 and res.agents == 200 and res.rounds == 100 and res.replicates == 2
    assert res.game["name"] == "hawk-dove" and res.methods == ("hawk", "dove")
    with pytest.raises(AttributeError):
        res.verdict = "converged"  # frozen
    d = json.loads(json.dumps(res.to_dict()))
    assert d["verdict"] == res.verdict and len(d["final_mix"]) == 2
    assert "verdict:" in res.summary()
    # the verdict can be recomputed from the trajectory alone
    again = convergence_verdict(traj, HD)
    assert again.verdict == res.verdict and again.final_mix == res.final_mix


def test_helpers():
    assert default_tolerance(10_000) == 0.02
    assert default_tolerance(100) == pytest.approx(0.1)
    assert mix_regret(HD.A, np.array([2 / 3, 1 / 3])) == pytest.approx(0.0, abs=1e-12)
    assert mix_regret(PD.A, np.array([1.0, 0.0])) == pytest.approx(2.0)
    # interior equilibria are not shifted by epsilon-greedy exploration; pure ones are
    q = QLearner(beta=0.3)
    np.testing.assert_allclose(expected_point(HD.A, [2 / 3, 1 / 3], q), [2 / 3, 1 / 3])
    np.testing.assert_allclose(expected_point(PD.A, [0, 1], q), [0.15, 0.85])
    np.testing.assert_allclose(expected_point(PD.A, [0, 1], ErevRoth()), [0, 1])


def test_too_short_a_run_is_not_judged_stationary():
    # Q-learning with rho = 0.1, beta = 0.1 needs M/(rho beta) = 200 rounds before a
    # rarely explored estimate has refreshed; 30 rounds cannot show a rest point.
    assert settling_rounds(QLearner(rho=0.1, beta=0.1), 2) == (10, 200)
    res, _, _ = check(
        HD, QLearner(rho=0.1, beta=0.1), agents=20_000, rounds=30, seed=1, predict_rest_point=False
    )
    assert res.verdict == "not-converged"
    assert any("too short" in e for e in res.evidence)
    assert settling_rounds(ErevRoth(), 2) == (0, 0)
    assert settling_rounds(ErevRoth(phi=0.01), 2) == (100, 100)


def test_degenerate_continuum_point_flagged_as_approximate_equilibrium():
    # Every profile is an equilibrium of a constant game; the population stays where
    # it starts, off the listed extreme points, and the evidence says so.
    flat = MatrixGame.symmetric([[1.0, 1.0], [1.0, 1.0]])
    res, _, eqs = check(
        flat, ErevRoth(), agents=2000, rounds=200, replicates=2, seed=1, init_mix=[0.5, 0.5]
    )
    assert res.regret == pytest.approx(0.0, abs=1e-12)
    if res.verdict == "converged-elsewhere":
        assert any("approximate equilibrium" in e for e in res.evidence)
    else:
        assert res.verdict == "converged"


@pytest.mark.parametrize("learner", ["erev-roth", "sfp", "fp", "q"])
@pytest.mark.parametrize("win,loss", [(1, 1), (1, 2)])
def test_rock_paper_scissors_is_never_called_converged(learner, win, loss):
    # Zero-sum RPS (neutral: closed replicator orbits) and the unstable RPS: a population
    # that starts at, or hovers near, the centre must not be called converged.
    from lctgames.games.examples import rock_paper_scissors
    from lctgames.learning.learners import make_learner

    game = rock_paper_scissors(win, loss)
    res, _, eqs = check(
        game, make_learner(learner), agents=400, rounds=800, replicates=2, seed=win * 10 + loss
    )
    assert eqs[0].stability in ("neutral", "unstable")
    assert res.verdict != "converged"


def _scaled(game: MatrixGame, c: float) -> MatrixGame:
    return MatrixGame.symmetric(c * np.asarray(game.A), game.methods, f"{game.name} x {c:g}")


@pytest.mark.parametrize("c", [1e-6, 1e6])
def test_verdict_prediction_and_team_outcome_are_invariant_under_scaling_the_game(c):
    """Tolerances are relative to core.numeric.payoff_span, which has no floor: a game and
    the game times 1e-6 or 1e6 get the same verdict, the same predicted landing point
    and rest-point stabilities, and the same team outcome (regrets and values scale by
    c).  With a span floored at 1 the Erev-Roth rest points of Hawk-Dove x 1e-6 were all
    "neutral" (growth rates of order 1e-6 under an absolute 1e-6 band), so no landing
    point was predicted."""
    from lctgames.learning.restpoints import predict
    from lctgames.learning.team_outcome import team_outcome

    cases = [
        (HD, ErevRoth(), {}),
        (HD, FictitiousPlay(beta=0.1), {}),
        (RPS_UNSTABLE, ErevRoth(), {}),
        (COORD, StochasticFictitiousPlay(temperature=0.2), {"temperature": 0.2}),
    ]
    for game, learner, scaled_params in cases:
        big = _scaled(game, c)
        scaled_learner = learner
        if scaled_params:  # a logit temperature is in payoff units
            scaled_learner = type(learner)(**{k: v * c for k, v in scaled_params.items()})
        p1, pc = predict(game, learner, seed=3), predict(big, scaled_learner, seed=3)
        assert (p1.mix is None) == (pc.mix is None), (game.name, learner)
        if p1.mix is not None:
            np.testing.assert_allclose(pc.mix, p1.mix, atol=1e-7)
        assert [r.stability for r in pc.candidates] == [r.stability for r in p1.candidates]
        for r1, rc in zip(p1.candidates, pc.candidates, strict=True):
            np.testing.assert_allclose(rc.mix, r1.mix, atol=1e-7)

        # one run judged against the game and against its rescaling
        res, traj, _ = check(game, learner, agents=200, rounds=400, replicates=2, seed=4)
        again = convergence_verdict(traj, big, learner=learner, prediction=pc)
        assert (again.verdict, again.equilibrium) == (res.verdict, res.equilibrium)
        assert again.final_mix == res.final_mix
        # the equilibria of a game and of its rescaling agree to rounding (1-2 ulp)
        a, b = again.distances, res.distances
        assert [x is None for x in a] == [x is None for x in b]
        x = [u for u in a if u is not None]
        y = [v for v in b if v is not None]
        np.testing.assert_allclose(x, y, rtol=1e-12, atol=1e-15)
        assert again.regret == pytest.approx(c * res.regret, rel=1e-9, abs=1e-300)
        assert again.at_predicted == res.at_predicted

        t1 = team_outcome(res.final_mix, game, tol=res.tolerance, learner=learner)
        tc = team_outcome(res.final_mix, big, tol=res.tolerance, learner=learner)
        assert tc["reached"] == t1["reached"]
        assert tc["gap"] == pytest.approx(c * t1["gap"], rel=1e-9, abs=1e-12 * c)
