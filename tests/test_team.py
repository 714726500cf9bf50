"""Team games, prices of anarchy and stability, aligned (difference) rewards.

Known answers first (Prisoner's Dilemma, Pigou's two-route congestion game, Hawk-Dove),
then laws (hypothesis): prices are >= 1 and scale-invariant, the team optimum is a
symmetric equilibrium of the team game, the aligned game has the team game's best
responses and equilibria (also with sympy), the vectorized reward rules equal the
reference loop bit for bit, and learners with aligned rewards reach the team optimum
where selfish learners do not.
"""

from __future__ import annotations

import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.equilibria import nash_equilibria, regret
from lctgames.errors import LctInputError
from lctgames.extensive.symbolic import derive_aligned
from lctgames.games import MatrixGame, save_game
from lctgames.games.examples import coordination, hawk_dove, prisoners_dilemma
from lctgames.learning.convergence import check, default_tolerance, mix_regret
from lctgames.learning.learners import ErevRoth, FictitiousPlay, QLearner, StochasticFictitiousPlay
from lctgames.learning.matching import EmpiricalEIRewards, MatrixRewards, simulate
from lctgames.learning.team_outcome import team_outcome
from lctgames.team import (
    Baseline,
    RewardRule,
    aligned_game,
    best_symmetric_mix,
    price_ratio,
    team_analysis,
    team_game,
    team_matrix,
    team_optimum,
    team_value,
)
from lctgames.testing import simulate_reference

# A -EI dilemma: aggression lowers one's own EI by 0.1 against either method but raises
# the other robot's by 0.3 (EI(own | opponent); rows yield, aggress).
EI_DILEMMA = MatrixGame.symmetric(
    -np.array([[0.3, 0.6], [0.2, 0.5]]), ["yield", "aggress"], "-EI dilemma"
)


def pigou(d: float) -> MatrixGame:
    """Two robots, two routes: route A costs 1; route B costs (share of the pair on B)**d.

    Payoffs are minus costs.  Analytically: every profile with someone on B is at most
    as costly for that robot, so (B, B) is an equilibrium with pair cost 2; the best
    joint profile splits the pair (cost 1 + 2**-d), also an equilibrium; a symmetric
    population on B with share y costs 2[c y**2 - c y + 1] per pair, c = 1 - 2**-d,
    least at y = 1/2 (cost 2 - c/2), while its only symmetric equilibrium is y = 1.
    """
    half = 0.5**d
    cost = np.array([[1.0, 1.0], [half, 1.0]])  # own cost: rows own route, columns other's
    return MatrixGame.symmetric(-cost, ["A", "B"], f"Pigou d={d:g}")


def random_symmetric(seed: int, m: int = 3) -> MatrixGame:
    return MatrixGame.symmetric(np.random.default_rng(seed).normal(size=(m, m)))


# --- known prices ------------------------------------------------------------------------


def test_prisoners_dilemma_price_is_three():
    """R=3, P=1: the only equilibrium (defect, defect) has pair total 2, the optimum
    (cooperate, cooperate) 6, also the best symmetric mix: ratio 6/2, gap 4."""
    ta = team_analysis(prisoners_dilemma())
    assert ta.optimum.symmetric_value == 6.0 and ta.optimum.joint_value == 6.0
    np.testing.assert_allclose(ta.optimum.mix, [1, 0])
    for prices in (ta.anarchy, ta.stability):
        for over in ("symmetric", "ess", "nash"):
            assert prices[over].ratio == pytest.approx(3.0)
            assert prices[over].gap == pytest.approx(4.0)
    assert ta.complete and not ta.notes


def test_negative_ei_dilemma_price_is_a_ratio_of_overheads():
    """Team EI 0.6 at the optimum (both yield), 1.0 at the equilibrium (both aggress)."""
    ta = team_analysis(EI_DILEMMA)
    p = ta.anarchy["symmetric"]
    assert p.optimum == pytest.approx(-0.6) and p.value == pytest.approx(-1.0)
    assert p.ratio == pytest.approx(1.0 / 0.6) and p.gap == pytest.approx(0.4)
    assert ta.stability["ess"].ratio == pytest.approx(1.0 / 0.6)


@pytest.mark.parametrize("d", [1.0, 2.0, 3.0])
def test_pigou_prices(d):
    """Joint: worst equilibrium (B, B) costs 2, optimum 1 + 2**-d: PoA 2 / (1 + 2**-d)
    (4/3 for linear cost), PoS 1 (the split is an equilibrium).  Symmetric population:
    PoA = PoS = 2 / (2 - c/2) = 4 / (3 + 2**-d) (8/7 for linear cost)."""
    ta = team_analysis(pigou(d))
    c = 1 - 0.5**d
    assert ta.anarchy["nash"].ratio == pytest.approx(2 / (1 + 0.5**d))
    assert ta.stability["nash"].ratio == pytest.approx(1.0)
    assert ta.anarchy["symmetric"].ratio == pytest.approx(4 / (3 + 0.5**d))
    assert ta.stability["symmetric"].ratio == pytest.approx(4 / (3 + 0.5**d))
    assert ta.optimum.symmetric_value == pytest.approx(-(2 - c / 2))
    np.testing.assert_allclose(ta.optimum.mix, [0.5, 0.5], atol=1e-12)
    assert sorted(ta.optimum.joint_cells) == [(0, 1), (1, 0)]
    if d == 1.0:
        assert ta.anarchy["nash"].ratio == pytest.approx(4 / 3)


@settings(max_examples=40, deadline=None)
@given(V=st.floats(0.1, 5.0), extra=st.floats(0.1, 5.0))
def test_hawk_dove_price_is_C_over_C_minus_V(V, extra):
    """The ESS plays hawk w.p. h = V/C; the pair total there is V - C h**2 = V - V**2/C;
    the best symmetric mix is all doves (V): welfare ratio C / (C - V)."""
    C = V + extra
    ta = team_analysis(hawk_dove(V, C))
    p = ta.anarchy["ess"]
    assert p.value == pytest.approx(V - V**2 / C, rel=1e-9, abs=1e-12)
    assert p.optimum == pytest.approx(V) and p.ratio == pytest.approx(C / (C - V), rel=1e-9)


def test_price_ratio_conventions():
    assert price_ratio(-0.6, -1.0) == pytest.approx(1 / 0.6)  # costs: overhead ratio
    assert price_ratio(6.0, 2.0) == 3.0  # welfare
    assert price_ratio(0.0, -1.0) == math.inf  # zero-overhead optimum
    assert price_ratio(2.0, 0.0) == math.inf
    assert price_ratio(1.0, -1.0) is None  # opposite signs: only the gap is meaningful
    assert price_ratio(-2.0, -2.0) == 1.0 and price_ratio(0.0, 0.0) == 1.0


def test_no_ess_means_no_ess_price():
    from lctgames.games.examples import rock_paper_scissors

    ta = team_analysis(rock_paper_scissors(1.0, 2.0))
    assert ta.anarchy["ess"] is None and ta.stability["ess"] is None
    assert ta.anarchy["symmetric"] is not None and any("no ESS" in n for n in ta.notes)


def test_measuring_one_game_in_another():
    """The -EI dilemma's equilibrium measured in a payoff game T(1 - EI): welfare
    ratio (2T - 0.6T) / (2T - T)."""
    T = 100.0
    pay = MatrixGame.symmetric(T * (1 + EI_DILEMMA.A), EI_DILEMMA.methods, "payoff")
    ta = team_analysis(EI_DILEMMA, measure=pay)
    assert ta.anarchy["symmetric"].ratio == pytest.approx(1.4 / 1.0)
    assert ta.anarchy["symmetric"].gap == pytest.approx(0.4 * T)
    bad = MatrixGame.symmetric(np.zeros((3, 3)))
    with pytest.raises(LctInputError, match="strategies"):
        team_analysis(EI_DILEMMA, measure=bad)


# --- laws of prices and optima --------------------------------------------------------------


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 4), k=st.floats(0.1, 10.0))
def test_prices_are_ordered_and_scale_invariant(seed, m, k):
    g = random_symmetric(seed, m)
    A = g.A - g.A.max() - 0.1  # a cost game (all payoffs < 0)
    ta = team_analysis(MatrixGame.symmetric(A))
    tk = team_analysis(MatrixGame.symmetric(k * A))
    for over in ("symmetric", "nash"):
        pa, ps = ta.anarchy[over], ta.stability[over]
        assert pa.ratio >= ps.ratio - 1e-9 >= 1 - 2e-9
        assert pa.gap >= ps.gap - 1e-12 >= -2e-12
        assert tk.anarchy[over].ratio == pytest.approx(pa.ratio, rel=1e-6)
        assert tk.anarchy[over].gap == pytest.approx(k * pa.gap, rel=1e-6, abs=1e-9)
    assert ta.optimum.joint_value >= ta.optimum.symmetric_value - 1e-12
    # gaps do not change when a constant is added to every payoff
    shifted = team_analysis(MatrixGame.symmetric(A + 5.0))
    assert shifted.anarchy["nash"].gap == pytest.approx(ta.anarchy["nash"].gap, abs=1e-9)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_best_symmetric_mix_beats_a_fine_grid_and_is_a_team_equilibrium(seed):
    S = team_matrix(random_symmetric(seed, 3))
    opt = best_symmetric_mix(S)
    n = 120  # every mix with shares in steps of 1/n
    pts = np.array([(i, j, n - i - j) for i in range(n + 1) for j in range(n + 1 - i)]) / n
    grid = np.einsum("ki,ij,kj->k", pts, S, pts).max()
    assert opt.exact and opt.value >= grid - 1e-12
    for x in opt.mixes:
        assert x.min() >= 0 and x.sum() == pytest.approx(1.0)
        assert x @ S @ x == pytest.approx(opt.value, abs=1e-9)
        # KKT of max x.S.x is the symmetric-equilibrium condition of the team game
        assert mix_regret(S, x) <= 1e-9 * np.ptp(S)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), m=st.integers(2, 6))
def test_ascent_finds_a_local_optimum_no_better_than_the_exact_one(seed, m):
    S = team_matrix(random_symmetric(seed, m))
    exact = best_symmetric_mix(S, method="exact")
    asc = best_symmetric_mix(S, method="ascent")
    assert not asc.exact and asc.value <= exact.value + 1e-9
    for x in asc.mixes:
        assert mix_regret(S, x) <= 1e-5 * np.ptp(S)  # a rest point of the ascent


def test_team_optimum_of_coordination_lists_every_maximiser():
    opt = team_optimum(coordination(2))
    assert opt.symmetric_value == 2.0
    np.testing.assert_allclose(np.array(opt.symmetric_mixes), [[1, 0], [0, 1]])
    assert opt.to_dict()["joint_cells"] == [["c0", "c0"], ["c1", "c1"]]


def test_team_game_and_value():
    g = prisoners_dilemma()
    t = team_game(g)
    assert t.is_symmetric and np.array_equal(t.A, [[6.0, 5.0], [5.0, 2.0]])
    assert team_value(g, [0.5, 0.5]) == pytest.approx(4.5)
    assert team_value(g, [1, 0], [0, 1]) == 5.0
    with pytest.raises(LctInputError, match="square"):
        best_symmetric_mix(np.zeros((2, 3)))


def test_asymmetric_game_has_only_the_joint_optimum():
    g = MatrixGame([[3.0, 0.0, 1.0], [0.0, 2.0, 0.0]], [[1.0, 0.0, 0.0], [0.0, 3.0, 1.0]])
    ta = team_analysis(g)
    assert ta.optimum.symmetric_value is None and ta.anarchy["symmetric"] is None
    assert ta.optimum.joint_value == 5.0 and ta.optimum.joint_cells == ((1, 1),)
    # pure equilibria (0, 0) (pair total 4) and (1, 1) (5); the mixed one has the row
    # player indifferent at q = (2/5, 3/5, 0), the column player at p = (3/4, 1/4):
    # pair total 3/4 * 4 * 2/5 + 1/4 * 5 * 3/5 = 1.95
    assert ta.anarchy["nash"].ratio == pytest.approx(5.0 / 1.95)
    assert ta.stability["nash"].ratio == 1.0
    assert sorted(ta.values) == pytest.approx([1.95, 4.0, 5.0])


# --- aligned rewards: same best responses as the team game -------------------------------


@pytest.mark.parametrize("n", [2, 3])
@pytest.mark.parametrize("baseline", ["mix", "default"])
def test_sympy_aligned_game_has_the_team_best_responses(n, baseline):
    d = derive_aligned(n, baseline, default=n - 1)
    assert d.same_best_responses and d.advantage_gap.is_zero_matrix
    # the shift is minus the counterfactual against the opponent's mix
    q = d.opponent
    assert all((s + (d.counterfactual * q)[0]).expand() == 0 for s in d.shift)
    # the selfish game's advantages differ from the team's (the externality A^T q)
    assert not d.externality.is_zero_matrix
    AtQ = d.A.T * q
    for i, k in itertools.product(range(n), repeat=2):
        assert (d.externality[i, k] - (AtQ[i] - AtQ[k])).expand() == 0


def _best_replies(M, q, eps):
    v = M @ q
    return set(np.flatnonzero(v >= v.max() - eps).tolist())


@settings(max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    m=st.integers(2, 4),
    symmetric=st.booleans(),
    kind=st.sampled_from(["default", "mix", "uniform"]),
)
def test_aligned_game_has_the_team_games_best_responses_and_equilibria(seed, m, symmetric, kind):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, m))
    g = MatrixGame.symmetric(A) if symmetric else MatrixGame(A, rng.normal(size=(m, m)))
    base = {
        "default": f"default:{g.methods[int(rng.integers(m))]}",
        "mix": Baseline("mix", mix=tuple(rng.dirichlet(np.ones(m)))),
        "uniform": "mix",
    }[kind]
    team, al = team_game(g), aligned_game(g, base)
    assert al.is_symmetric == g.is_symmetric
    for q in [*np.eye(m), *rng.dirichlet(np.ones(m), size=5)]:
        # row player: the advantage of every method over every other is the same
        d = al.A @ q - team.A @ q
        assert np.ptp(d) <= 1e-12 * (1 + np.abs(d).max())
        assert _best_replies(al.A, q, 1e-12) == _best_replies(team.A, q, 1e-12)
        d = q @ al.B - q @ team.B  # column player
        assert np.ptp(d) <= 1e-12 * (1 + np.abs(d).max())
    e_team, e_al = nash_equilibria(team), nash_equilibria(al)
    assert len(e_team) == len(e_al)
    for e in e_team:
        same = [
            f for f in e_al if np.allclose(e.p, f.p, atol=1e-7) and np.allclose(e.q, f.q, atol=1e-7)
        ]
        assert len(same) == 1 and same[0].ess == e.ess
    # the team optimum is among the aligned game's equilibria
    opt = team_optimum(g)
    for i, j in opt.joint_cells:
        assert regret(al, np.eye(m)[i], np.eye(m)[j]) <= 1e-9
    if symmetric:
        for x in opt.symmetric_mixes:
            assert regret(al, x, x) <= 1e-8 * np.ptp(team.A)


def test_aligned_game_definitions():
    pd = prisoners_dilemma()  # team S = [[6, 5], [5, 2]]
    np.testing.assert_array_equal(aligned_game(pd, "default:cooperate").A, [[0, 0], [-1, -3]])
    np.testing.assert_array_equal(aligned_game(pd, "mix").A, [[0.5, 1.5], [-0.5, -1.5]])
    np.testing.assert_allclose(aligned_game(pd, "mix:1,3").A, [[0.75, 2.25], [-0.25, -0.75]])
    with pytest.raises(LctInputError, match="population"):
        aligned_game(pd, "population")
    with pytest.raises(LctInputError, match="not one of"):
        aligned_game(pd, "default:betray")
    with pytest.raises(LctInputError, match="3 shares"):
        aligned_game(pd, "mix:1,1,1")
    with pytest.raises(LctInputError, match="baseline must be"):
        Baseline.parse("zero")
    assert str(Baseline.parse("mix:1,3")) == "mix:0.25,0.75"


def test_reward_rule_validation_and_learned_games():
    g = EI_DILEMMA
    assert RewardRule().learned_game(g) is g
    assert np.array_equal(RewardRule("team").learned_game(g).A, team_matrix(g))
    assert np.array_equal(RewardRule("aligned").learned_game(g).A, aligned_game(g).A)
    assert np.array_equal(RewardRule("aligned", "population").learned_game(g).A, team_matrix(g))
    assert not RewardRule("team", scope="population").static
    for bad in (
        dict(kind="selfish"),
        dict(kind="team", baseline="mix"),
        dict(kind="aligned", scope="population"),
        dict(kind="team", scope="swarm"),
    ):
        with pytest.raises(LctInputError):
            RewardRule(**bad)


def test_population_baseline_leaves_the_agent_out():
    """Hand-computed: 4 agents in one replicate, actions (0, 0, 1, 0), pairs (0,1),(2,3)."""
    rule = RewardRule("aligned", "population").bind(EI_DILEMMA)
    S = rule.S
    own = np.array([[0, 0, 1, 0]])
    opp = np.array([[0, 0, 0, 1]])
    r = EI_DILEMMA.A[own, opp]
    rp = EI_DILEMMA.A[opp, own]
    out = rule.apply(r, rp, own, opp)
    for i in range(4):
        others = np.delete(own[0], i)
        x = np.bincount(others, minlength=2) / 3
        want = r[0, i] + rp[0, i] - x @ S[:, opp[0, i]]
        assert out[0, i] == pytest.approx(want)
    team_pop = RewardRule("team", scope="population").bind(EI_DILEMMA)
    t = team_pop.apply(r, rp, own, opp)
    assert np.all(t == (r + rp).mean())


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), which=st.integers(0, 6))
def test_shaped_rewards_respect_their_lower_bound(seed, which):
    rule = [
        RewardRule("local"),
        RewardRule("team"),
        RewardRule("team", scope="population"),
        RewardRule("aligned"),
        RewardRule("aligned", "default:s0"),
        RewardRule("aligned", "mix:1,2,3"),
        RewardRule("aligned", "population"),
    ][which]
    rng = np.random.default_rng(seed)
    g = random_symmetric(seed, 3)
    bound = rule.bind(g)
    own = rng.integers(0, 3, size=(2, 10))
    opp = own.reshape(2, 5, 2)[:, :, ::-1].reshape(2, 10)
    out = bound.apply(g.A[own, opp], g.A[opp, own], own, opp)
    assert out.min() >= bound.low(g.A.min()) - 1e-12


# --- population learning with shaped rewards ----------------------------------------------

RULES = [
    RewardRule("team"),
    RewardRule("team", scope="population"),
    RewardRule("aligned"),
    RewardRule("aligned", "default:s1"),
    RewardRule("aligned", "mix:0.2,0.3,0.5"),
    RewardRule("aligned", "population"),
]
LEARNERS = [QLearner(rho=0.3, beta=0.2), ErevRoth(), FictitiousPlay(beta=0.1)]


@pytest.mark.parametrize("rule", RULES, ids=str)
@pytest.mark.parametrize("fraction", [1.0, 0.6])
def test_vectorized_equals_reference_for_every_reward_rule(rule, fraction):
    game = random_symmetric(5, 3)
    for learner in [*LEARNERS, StochasticFictitiousPlay()]:
        for rewards in (None, MatrixRewards(game.A, noise_sd=0.3)):
            kw = dict(agents=31 if fraction < 1 else 30, rounds=8, replicates=2, seed=7)
            kw.update(conflict_fraction=fraction, rewards=rewards, reward_rule=rule)
            _, ref = simulate_reference(game, learner, **kw)
            traj, vec = simulate(game, learner, return_state=True, **kw)
            np.testing.assert_array_equal(vec, ref)
            assert traj.info["reward_rule"] == rule.to_dict()


class _Cells:
    methods = ("a", "b")

    def samples(self, i, j):
        return {(0, 0): [0.1, 0.3], (0, 1): [0.6, 0.7], (1, 0): [0.2], (1, 1): [0.4, 0.5, 0.6]}[
            (i, j)
        ]


@pytest.mark.parametrize("rule", [RULES[0], RULES[1], RULES[2], RULES[5]], ids=str)
def test_resampled_ei_rewards_are_shaped_too(rule):
    game = MatrixGame.symmetric(-np.array([[0.2, 0.65], [0.2, 0.5]]), ["a", "b"])
    rw = EmpiricalEIRewards.from_cell_stats(_Cells())
    kw = dict(agents=16, rounds=10, replicates=2, seed=2, rewards=rw, reward_rule=rule)
    _, ref = simulate_reference(game, QLearner(rho=0.5), **kw)
    _, vec = simulate(game, QLearner(rho=0.5), return_state=True, **kw)
    np.testing.assert_array_equal(vec, ref)


@settings(max_examples=20, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    which=st.integers(0, len(RULES) - 1),
    learner=st.integers(0, len(LEARNERS) - 1),
    agents=st.integers(2, 9),
)
def test_vectorized_equals_reference_on_arbitrary_games_and_rules(seed, which, learner, agents):
    game = random_symmetric(seed, 3)
    kw = dict(agents=agents, rounds=5, replicates=2, seed=seed, reward_rule=RULES[which])
    _, ref = simulate_reference(game, LEARNERS[learner], **kw)
    _, vec = simulate(game, LEARNERS[learner], return_state=True, **kw)
    np.testing.assert_array_equal(vec, ref)


@pytest.mark.parametrize(
    "game", [EI_DILEMMA, prisoners_dilemma()], ids=["neg-ei-dilemma", "prisoners-dilemma"]
)
@pytest.mark.parametrize(
    "learner",
    [QLearner(rho=0.1, beta=0.1), FictitiousPlay(w0=1.0, beta=0.1)],
    ids=lambda L: L.name,
)
def test_aligned_learners_reach_the_team_optimum_where_selfish_ones_do_not(game, learner):
    """Both games are dilemmas: the second method is dominant for oneself, the first is
    the team optimum (and dominant in the team and aligned games).

    With exploration beta over M = 2 methods a population whose greedy choice is one
    method plays it with probability 1 - beta/2; over the judged window (W rounds, N
    agents, K replicates, independent exploration draws) the realised share has
    standard deviation sqrt(p (1 - p) / (N W K)), so it must lie within 5 of them of
    1 - beta/2.  The verdict's tolerance is default_tolerance(N)."""
    N, R, K = 200, 1500, 2
    W = R // 5
    p = 1 - learner.beta / 2
    band = 5 * math.sqrt(p * (1 - p) / (N * W * K))
    opt = team_optimum(game)
    np.testing.assert_allclose(opt.mix, [1, 0])
    shares = {}
    for rule in (RewardRule("local"), RewardRule("aligned"), RewardRule("aligned", "population")):
        res, traj, eqs = check(
            game, learner, agents=N, rounds=R, replicates=K, seed=3, reward_rule=rule
        )
        out = team_outcome(
            res.final_mix,
            game,
            opt,
            tol=res.tolerance,
            learner=learner,
            learned=rule.learned_game(game),
        )
        assert res.tolerance == default_tolerance(N)
        assert res.verdict in ("converged", "converged-elsewhere")
        assert res.final_greedy[0 if rule.kind != "local" else 1] == pytest.approx(1.0, abs=0.01)
        shares[str(rule)] = res.final_mix[0]
        if rule.kind == "local":
            assert res.final_mix[1] == pytest.approx(p, abs=band)
            assert not out["reached"] and out["gap"] > 0.3 * abs(opt.symmetric_value)
        else:
            # judged against the aligned/team game, whose only equilibrium is the optimum
            assert len(eqs) == 1 and eqs[0].p[0] == 1.0
            assert res.final_mix[0] == pytest.approx(p, abs=band)
            assert out["reached"] and out["distance_expected"] <= band
    assert shares["aligned (mix)"] > shares["local"] + 0.8


def test_team_reward_fictitious_play_best_responds_in_the_team_game():
    """Fictitious play does not use rewards: with a team rule it plays the team game."""
    res, _, eqs = check(
        prisoners_dilemma(),
        FictitiousPlay(),
        agents=100,
        rounds=200,
        replicates=1,
        seed=1,
        reward_rule="team",
    )
    assert res.verdict == "converged" and eqs[res.equilibrium].p[0] == 1.0


# --- CLI ------------------------------------------------------------------------------------


@pytest.fixture
def dilemma(tmp_path):
    path = tmp_path / "dilemma.json"
    save_game(EI_DILEMMA, path)
    return path


def test_equilibria_json_has_team_fields(cli, dilemma):
    code, out, err = cli("equilibria", dilemma, "--json")
    assert code == 0, err
    d = json.loads(out)
    assert d["team_optimum"]["value"] == pytest.approx(-0.6)
    assert d["team_optimum"]["mix"] == [1.0, 0.0]
    assert d["team_optimum"]["joint_cells"] == [["yield", "yield"]]
    for key in ("price_of_anarchy", "price_of_stability"):
        assert d[key]["symmetric"]["ratio"] == pytest.approx(1 / 0.6)
        assert d[key]["ess"]["gap"] == pytest.approx(0.4)
        assert d[key]["nash"]["reference"] == "joint"
    code, text, _ = cli("equilibria", dilemma)
    assert "price of" in text and "team optimum of a symmetric population: yield:1.000" in text


def test_equilibria_of_events_reports_true_payoff_prices(cli, tmp_path):
    from lctgames.events import write_events
    from lctgames.events.synth import synthesize

    path = tmp_path / "events.csv"
    write_events(synthesize(robots=8, trials=4, horizon=1500, seed=2), path)
    code, out, err = cli("equilibria", path, "--json")
    assert code == 0, err
    d = json.loads(out)
    true = d["team_true_payoff"]
    assert true["team_optimum"]["measure"] == "LCT payoff game"
    for prices in (d["price_of_anarchy"], true["price_of_anarchy"]):
        assert prices["nash"]["ratio"] >= 1.0 and prices["nash"]["gap"] >= 0.0
    code, out, _ = cli("equilibria", path, "--game", "payoff", "--json")
    assert "team_neg_ei" in json.loads(out)


def test_check_reward_option(cli, dilemma):
    args = ["check", dilemma, "--agents", 200, "--rounds", 800, "--replicates", 1, "--json"]
    code, out, err = cli(*args)
    assert code == 0, err
    local = json.loads(out)
    assert local["reward"]["kind"] == "local" and not local["team_optimum"]["reached"]
    code, out, err = cli(*args, "--reward", "aligned", "--baseline", "default:aggress")
    assert code == 0, err
    al = json.loads(out)
    assert al["reward"] == {"kind": "aligned", "baseline": "default:aggress", "scope": "pair"}
    assert al["team_optimum"]["reached"] and al["equilibria"][0]["p"] == [1.0, 0.0]
    assert al["learned_game"].startswith("aligned game")
    code, text, err = cli(*args[:-1], "--reward", "team")
    assert code == 0 and "reward: team" in text and "team optimum" in text


@pytest.mark.parametrize(
    "extra, fragment",
    [
        (["--baseline", "mix"], "--baseline needs --reward aligned"),
        (["--reward", "aligned", "--team-scope", "population"], "--team-scope needs"),
        (["--reward", "aligned", "--baseline", "default:x"], "not one of"),
        (["--reward", "aligned", "--baseline", "mix:1,a"], "comma-separated"),
    ],
)
def test_check_reward_mistakes_exit_2(cli, dilemma, extra, fragment):
    code, out, err = cli("check", dilemma, "--rounds", 5, *extra)
    assert code == 2 and fragment in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def test_docstring_examples():
    import doctest

    import lctgames.learning.team_outcome
    import lctgames.team

    failures, tried = doctest.testmod(lctgames.team)
    assert tried >= 6 and failures == 0
    failures, tried = doctest.testmod(lctgames.learning.team_outcome)
    assert tried >= 2 and failures == 0
    from lctgames.extensive import symbolic

    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner()
    for t in finder.find(symbolic.derive_aligned, "derive_aligned", globs=vars(symbolic)):
        runner.run(t)
    assert runner.summarize(verbose=False).failed == 0


def test_zero_overhead_optimum_gives_an_infinite_ratio_and_json_null(cli, tmp_path):
    """Zero team EI when both stay calm (an equilibrium), 0.6 when both push (also one:
    push is weakly dominant): the price of anarchy is infinite, of stability 1."""
    g = MatrixGame.symmetric(-np.array([[0.0, 0.5], [0.0, 0.3]]), ["calm", "push"], "zero")
    ta = team_analysis(g)
    assert ta.anarchy["symmetric"].ratio == math.inf and ta.anarchy["symmetric"].gap == 0.6
    assert ta.to_dict()["price_of_anarchy"]["symmetric"]["ratio"] is None
    assert ta.stability["symmetric"].ratio == 1.0
    path = tmp_path / "zero.json"
    save_game(g, path)
    out = tmp_path / "traj.json"
    code, text, err = cli("check", path, "--agents", 50, "--rounds", 300, "--json", "--out", out)
    assert code == 0, err
    assert json.loads(out.read_text())["result"]["team_optimum"]["ratio"] is None


def test_team_outcome_judges_a_flat_optimum_by_its_value():
    """Every mix is optimal in a constant game: the uniform mix reached it although it is
    far from the listed maximisers (the vertices); in the dilemma a mix of both methods
    did not."""
    flat = MatrixGame.symmetric(-np.ones((3, 3)))
    out = team_outcome([1 / 3, 1 / 3, 1 / 3], flat, tol=0.02)
    assert out["distance"] > 0.5 and out["reached"] and out["gap"] == pytest.approx(0.0)
    out = team_outcome([0.5, 0.5], EI_DILEMMA, tol=0.02)
    assert not out["reached"] and out["gap"] == pytest.approx(0.2)
