"""EI per event/method/cell, recovery from synthetic logs, and the reduced LCT games."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats

from lctgames.equilibria import compare_games, nash_equilibria
from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.events.ei import cell_stats, event_ei, method_stats, summarize
from lctgames.events.synth import SynthModel, default_model, synthesize
from lctgames.games.gains import Gain
from lctgames.games.lct import lct_games


def tiny_log(scale=1.0, cost_scale=None):
    cs = scale if cost_scale is None else cost_scale
    return EventLog(
        trial=["1"] * 3,
        robot=["a", "a", "b"],
        start=np.array([0, 3, 0]) * scale,
        resolved=np.array([1, 4, 2]) * scale,
        method=["noise", "repel", "repel"],
        cost=np.array([0.5, 0.1, 0.2]) * cs,
        opponent=["b", "b", "a"],
        opponent_method=["repel", "noise", "noise"],
        horizon=np.array([10, 10, 10]) * scale,
    )


def test_event_ei_by_hand():
    ei = event_ei(tiny_log(), weight=1.0)
    # (Ia + C) / (Ia + Ip): (1 + .5)/3, (1 + .1)/7, (2 + .2)/10
    np.testing.assert_allclose(ei, [1.5 / 3, 1.1 / 7, 2.2 / 10])
    np.testing.assert_allclose(event_ei(tiny_log(), weight=0.3), [1.15 / 3, 1.03 / 7, 2.06 / 10])


def test_negative_weight_is_rejected():
    for bad in (-1, float("nan"), float("inf")):
        with pytest.raises(LctInputError, match="cost weight w must be a (finite )?number"):
            event_ei(tiny_log(), weight=bad)
        with pytest.raises(LctInputError, match="cost weight"):
            cell_stats(tiny_log(), weight=bad)


@given(st.floats(0.01, 1000), st.floats(0, 5))
def test_ei_is_unchanged_when_times_and_costs_scale_together(scale, w):
    base = event_ei(tiny_log(), weight=w)
    scaled = event_ei(tiny_log(scale), weight=w)
    np.testing.assert_allclose(scaled, base, rtol=1e-9)


def test_summary_confidence_interval_is_students_t():
    s = summarize([1.0, 2.0, 3.0, 4.0])
    assert s.count == 4 and s.mean == 2.5
    half = 3.182446305284263 * np.std([1, 2, 3, 4], ddof=1) / 2
    assert s.ci_low == pytest.approx(2.5 - half) and s.ci_high == pytest.approx(2.5 + half)
    assert summarize([1.0]).ci_low == -np.inf


def test_censored_events_are_counted_not_averaged():
    log = EventLog(
        trial=["1"] * 2,
        robot=["a", "a"],
        start=[0, 3],
        resolved=[1, 4],
        method=["m", "m"],
        cost=[0, 0],
        opponent_method=["m", "m"],
    )
    ms = method_stats(log)
    assert ms.summaries[0].count == 1 and ms.censored[0] == 1
    cs = cell_stats(log)
    assert cs.count[0, 0] == 1 and cs.censored[0, 0] == 1


@pytest.fixture(scope="module")
def long_log():
    # A long horizon keeps the last-cycle truncation bias (O(1/events per robot)) small
    # against the sampling error, so the CIs must cover the model's values.
    return synthesize(robots=10, horizon=20_000.0, trials=6, seed=11)


def test_ei_and_game_recovered_within_confidence_intervals(long_log):
    model = default_model()
    cs = cell_stats(long_log, methods=model.methods)
    truth = model.true_ei()
    inside = (cs.ei_ratio_ci_low <= truth) & (truth <= cs.ei_ratio_ci_high)
    # 95% intervals over 9 cells: allow two misses, but no cell far outside.
    half = (cs.ei_ratio_ci_high - cs.ei_ratio_ci_low) / 2
    assert inside.sum() >= 7, (truth, cs.ei_ratio)
    assert np.all(np.abs(cs.ei_ratio - truth) <= 1.5 * half)
    games = lct_games(cs)
    np.testing.assert_allclose(games.neg_ei.A, -cs.ei_ratio)
    true_game = lct_games_from_model(model, games.horizon)
    ag = compare_games(games.neg_ei, true_game)
    assert ag.same_best_responses


def lct_games_from_model(model, horizon):
    from lctgames.games import MatrixGame

    return MatrixGame.symmetric(-model.true_ei(), model.methods)


def test_per_event_ei_mean_has_a_valid_interval(long_log):
    cs = cell_stats(long_log)
    assert np.all(cs.ei_ci_low < cs.ei_mean) and np.all(cs.ei_mean < cs.ei_ci_high)
    assert cs.count.sum() + cs.censored.sum() == len(long_log)


@pytest.mark.parametrize("w", [0.0, 0.3, 1.0, 2.5])
def test_identity_gain_payoff_is_T_times_one_minus_ei(long_log, w):
    g = lct_games(cell_stats(long_log, weight=w))
    np.testing.assert_allclose(g.payoff.A, g.horizon * (1 + g.neg_ei.A), rtol=1e-12)
    assert compare_games(g.payoff, g.neg_ei).agree


def test_a_concave_gain_can_change_the_game():
    # Against a: (Ia, Ip) = (10, 90) for a, (1, 8) for b.  Identity gain ranks by
    # Ip / (Ia + Ip): 0.9 > 0.889, so a; sqrt gain by sqrt(Ip) / (Ia + Ip): 0.095 < 0.314,
    # so b.  Against b, a is better under both.  So -EI has a dominant, sqrt a mixed NE.
    model = SynthModel(
        ("a", "b"),
        active=[[10, 1], [1, 2]],
        passive=[[90, 12], [8, 12]],
        cost=[[0, 0], [0, 0]],
        family="fixed",
    )
    cs = cell_stats(synthesize(model, robots=4, horizon=5000, seed=0))
    lin, sq = lct_games(cs), lct_games(cs, gain="sqrt")
    assert [e.pure for e in nash_equilibria(lin.neg_ei)] == [True]
    assert any(not e.pure and e.symmetric for e in nash_equilibria(sq.payoff))
    ag = compare_games(lin.neg_ei, sq.payoff)
    assert not ag.same_equilibria and not ag.same_best_responses
    assert any("best reply to a" in d for d in ag.best_response_differences)


def test_games_need_every_cell_and_a_horizon():
    log = tiny_log()
    with pytest.raises(LctInputError, match=f"^{log.source}: no usable events in 2 joint cell"):
        lct_games(cell_stats(log))
    log2 = EventLog(
        trial=["1"] * 2,
        robot=["a", "b"],
        start=[0, 0],
        resolved=[1, 1],
        method=["m", "m"],
        cost=[0, 0],
        opponent=["b", "a"],
        opponent_method=["m", "m"],
        horizon=[5, 5],
    )
    cs = cell_stats(log2)
    assert lct_games(cs).horizon == 5
    with pytest.raises(LctInputError, match="horizon"):
        lct_games(cs, horizon=-1)
    with pytest.raises(LctInputError, match="cost weight"):
        lct_games(cs, weight=-0.5)
    # the payoff game is the reduced formula K (gain(I^p) - w C) on the cell means
    from lctgames.games.lct import reduced_payoff

    g = lct_games(cs, gain="sqrt", weight=0.5)
    cyc = cs.mean_active + cs.mean_passive
    want = reduced_payoff(5.0, cyc, cs.mean_passive, cs.mean_cost, gain=np.sqrt, weight=0.5)
    np.testing.assert_array_equal(g.payoff.A, want)


def test_gain_parsing():
    assert Gain.from_spec("linear:2")(3.0) == 6.0
    assert Gain.from_spec("affine:2,1")(3.0) == 7.0
    assert Gain.from_spec("power:0.5")(4.0) == 2.0
    assert Gain.from_spec("sqrt")(4.0) == 2.0 and Gain.from_spec("identity").is_identity
    with pytest.raises(ValueError, match="gain type must be one of"):
        Gain.from_spec("cubic")


def test_mixed_equilibrium_of_default_model_is_found_in_data(long_log):
    model = default_model()
    cs = cell_stats(long_log, methods=model.methods)
    est = nash_equilibria(lct_games(cs).neg_ei).ess()
    true = nash_equilibria(lct_games_from_model(model, 1.0)).ess()
    assert len(est) == len(true) == 1
    np.testing.assert_allclose(est[0].p, true[0].p, atol=0.08)


def test_vectorized_cell_stats_equal_a_per_cell_reference_loop():
    from lctgames.events import intervals

    log = synthesize(robots=5, horizon=900, trials=3, seed=4)
    cs = cell_stats(log, weight=0.3)
    iv = intervals(log)
    ei = event_ei(log, 0.3)
    for i, a in enumerate(cs.methods):
        for j, b in enumerate(cs.methods):
            sel = (log.method == a) & (log.opponent_method == b)
            s = summarize(ei[sel])
            assert cs.count[i, j] == s.count
            assert cs.ei_mean[i, j] == pytest.approx(s.mean)
            assert cs.ei_std[i, j] == pytest.approx(s.std)
            assert cs.ei_ci_low[i, j] == pytest.approx(s.ci_low)
            np.testing.assert_allclose(np.sort(cs.samples(i, j)), np.sort(ei[sel]))
            ia, ip, c = iv.active[sel], iv.passive[sel], log.cost[sel]
            r = (ia.mean() + 0.3 * c.mean()) / (ia.mean() + ip.mean())
            assert cs.ei_ratio[i, j] == pytest.approx(r)
            # delta-method standard error of the ratio estimator
            resid = (ia + 0.3 * c - r * (ia + ip)) / (ia + ip).mean()
            half = stats.t.ppf(0.975, s.count - 1) * resid.std(ddof=1) / np.sqrt(s.count)
            assert cs.ei_ratio_ci_high[i, j] == pytest.approx(r + half)
