"""Team and aligned EI selectors (ei-team, aei; lctgames.sim.pair_rewards).

Hand-built conflicts checked against rewards computed by hand; the estimated partner
term against the oracle on a stationary world; learners driven through the simulator
contract on a social dilemma (selfish EI lands on the equilibrium, the aligned and team
rewards on the team optimum of lctgames.team); the simulators' opponents and announced
methods against their event logs; parsing and labels.
"""

from __future__ import annotations

import numpy as np
import pytest

from lctgames.errors import LctInputError
from lctgames.experiments.team import SOCIAL_DILEMMA, pairwise_world
from lctgames.games import MatrixGame
from lctgames.sim.contract import ChoiceSpace, get_simulator
from lctgames.sim.ei_learner import EILearner
from lctgames.sim.pair_rewards import TeamReward
from lctgames.sim.selectors import EISelector, parse_selector
from lctgames.team import team_analysis, team_optimum

NONE = 2  # the "opponent not coordinating" column with two methods


def _learner(kind, partner="oracle", baseline=None, q=((0.9, 0.1), (0.1, 0.9)), **kw):
    reward = TeamReward(kind, partner, baseline, **kw)
    return EILearner(
        "ssl",
        2,
        1,
        2,
        beta=0.0,
        rho=1.0,  # Q[a] becomes the last reward: the rewards can be read off Q
        gamma=1.0,
        weight=1.0,
        rng=np.random.default_rng(0),
        q_init=np.array(q, dtype=float)[:, None, :],
        reward=reward,
        labels=("m0", "m1"),
    )


def _conflict(lr, agents, t, opponents):
    a = np.array(agents)
    rng = np.random.default_rng(0)  # beta = 0: no exploration drawn from it matters
    return lr.conflict(a, np.zeros_like(a), t, rng, opponents=np.array(opponents)).tolist()


def _resolve(lr, agent, t, cost):
    lr.resolved(np.array([agent]), t, np.array([float(cost)]))


def _script(lr):
    """Two robots: a mutual conflict at 0, one-sided ones at 10 and 15, a mutual one at
    20 (see the comments for the EI of each cycle)."""
    assert _conflict(lr, [0, 1], 0, [1, 0]) == [0, 1]
    _resolve(lr, 0, 2, 1)  # cycle 0 of robot 0: I^a 2, cost 1
    _resolve(lr, 1, 3, 0)  # cycle 0 of robot 1: I^a 3
    q_before = lr.q.copy()
    # robot 0 closes its cycle 0: EI = (2 + 1) / 10 = 0.3; robot 1's cycle 0 is open
    c10 = _conflict(lr, [0], 10, [1])
    np.testing.assert_array_equal(lr.q, q_before)  # the oracle waits for the partner
    _resolve(lr, 0, 11, 0)  # cycle 1 of robot 0: I^a 1
    # robot 1 closes its cycle 0: EI = 3 / 15 = 0.2; both cycle-0 updates are applied
    q10 = lr.q.copy()
    c15 = _conflict(lr, [1], 15, [0])
    q15 = lr.q.copy()
    _resolve(lr, 1, 16, 2)  # cycle 1 of robot 1: I^a 1, cost 2
    # mutual: robot 0 closes cycle 1 (EI 1/10 = 0.1), robot 1 cycle 1 (EI 3/5 = 0.6)
    c20 = _conflict(lr, [0, 1], 20, [1, 0])
    return c10, q10, c15, q15, c20, lr.q.copy()


def test_oracle_aligned_reward_equals_the_hand_computed_one():
    lr = _learner("aligned")
    c10, q10, c15, q15, c20, q20 = _script(lr)
    assert c10 == [0]  # robot 0's Q unchanged: still method 0
    # cycle 0 of both, announced methods m1 (for robot 0) and m0 (for robot 1):
    # pair total 0.3 + 0.2 = 0.5, no history -> baseline 0 -> reward -0.5
    assert q15[0, 0, 0] == pytest.approx(-0.5) and q15[1, 0, 1] == pytest.approx(-0.5)
    assert c15 == [0]  # robot 1: Q = [0.1, -0.5]
    # at 10 robot 1 was not coordinating (announced: none); at 15 robot 0 was not either.
    # cycle 1 of robot 0: method m0, total 0.1 + 0.2 (robot 1's cycle 0) = 0.3; column
    # "none" has no data, every cell takes the mean pair total 0.5: baseline 0.5
    assert q20[0, 0, 0] == pytest.approx(-0.3 + 0.5)
    # cycle 1 of robot 1: method m0, total 0.6 + 0.1 (robot 0's cycle 1) = 0.7
    assert q20[1, 0, 0] == pytest.approx(-0.7 + 0.5)
    assert c20 == [0, 0]
    st = lr.pairs.stats()
    assert st["rewards"] == 4 and st["waited"] == 1 and st["imputed"] == 0
    assert st["pending"] == 0 and st["compared"] == 4
    # the announced methods of the cycles begun at 20: both coordinating with m0
    np.testing.assert_array_equal(lr.pairs.opponent_methods(np.array([0, 1])), [0, 0])


def test_oracle_team_reward_and_default_baseline():
    lr = _learner("team")
    *_, q15, _, q20 = _script(lr)
    assert q15[0, 0, 0] == pytest.approx(-0.5) and q15[1, 0, 1] == pytest.approx(-0.5)
    assert q20[0, 0, 0] == pytest.approx(-0.3) and q20[1, 0, 0] == pytest.approx(-0.7)
    # default:m1 baseline: T[m1, none] has no data -> the mean pair total
    lr = _learner("aligned", baseline="default:m1")
    *_, q20 = _script(lr)
    assert q20[0, 0, 0] == pytest.approx(-0.3 + 0.5)
    # population baseline: robot 0 saw one announced method (m1) -> weights (0, 1)
    lr = _learner("aligned", baseline="population")
    *_, q20 = _script(lr)
    assert q20[0, 0, 0] == pytest.approx(-0.3 + 0.5)


@pytest.mark.parametrize(
    "baseline, want0, want1",
    [("mix", 0.4, 0.55), ("population", 0.4, 0.6), ("default:m1", 0.4, 0.5)],
)
def test_baseline_uses_the_cells_when_they_have_data(baseline, want0, want1):
    """A second round in a seen column: the baseline is the mix of the cell means."""
    lr = _learner("aligned", baseline=baseline)
    _script(lr)
    _resolve(lr, 0, 21, 0)  # robot 0: cycle 2, m0 vs announced m0, I^a 1
    _resolve(lr, 1, 22, 0)  # robot 1: cycle 2, m0 vs m0, I^a 2
    # mutual at 30: robot 0 EI 1/10, robot 1 EI 2/10; both cycles known at once
    _conflict(lr, [0, 1], 30, [1, 0])
    # robot 0's tables: cells (m0, m1) total 0.5, (m0, none) total 0.3; column m0 has
    # no data: the mean pair total over its cells, 0.4, fills it -> baseline 0.4
    assert lr.q[0, 0, 0] == pytest.approx(-(0.1 + 0.2) + want0)
    # robot 1: cells (m1, m0) 0.5 and (m0, none) 0.7; column m0: T[m1, m0] = 0.5,
    # T[m0, m0] empty -> the mean 0.6.  Uniform mix: 0.55; population (robot 1 has seen
    # one announced method, m0): T[m0, m0] = 0.6; default m1: T[m1, m0] = 0.5
    assert lr.q[1, 0, 0] == pytest.approx(-(0.2 + 0.1) + want1)


def test_estimated_partner_term_by_hand():
    lr = _learner("team", "estimated")
    assert _conflict(lr, [0, 1], 0, [1, 0]) == [0, 1]
    _resolve(lr, 0, 2, 1)
    _resolve(lr, 1, 3, 0)
    # no waiting: robot 0 closes cycle 0 (EI 0.3, vs m1); no history -> the estimate of
    # the opponent's EI is its own EI: reward -0.6
    _conflict(lr, [0], 10, [1])
    assert lr.q[0, 0, 0] == pytest.approx(-0.6)
    _resolve(lr, 0, 11, 0)
    _conflict(lr, [1], 15, [0])  # robot 1: EI 0.2 -> -0.4
    assert lr.q[1, 0, 1] == pytest.approx(-0.4)
    _resolve(lr, 1, 16, 2)
    _conflict(lr, [0, 1], 20, [1, 0])
    # robot 0, cycle 1 (it chose m1 at 10: Q was [-0.6, 0.1]): EI 0.1 vs none -> its
    # mean EI so far (0.3) estimates the opponent's: -0.4
    assert lr.q[0, 0, 1] == pytest.approx(-0.4)
    # robot 1, cycle 1 (m0): EI 0.6 vs none -> its mean EI so far (0.2): -0.8
    assert lr.q[1, 0, 0] == pytest.approx(-0.8)
    assert lr.pairs.stats()["compared"] == 0


def test_patience_zero_imputes_with_the_estimate():
    lr = _learner("team", patience=0)
    assert _conflict(lr, [0, 1], 0, [1, 0]) == [0, 1]
    _resolve(lr, 0, 2, 1)
    _resolve(lr, 1, 3, 0)
    _conflict(lr, [0], 10, [1])  # robot 1's cycle is open: the estimate (EI itself)
    assert lr.q[0, 0, 0] == pytest.approx(-0.6)
    assert lr.pairs.stats()["imputed"] == 1


def test_close_at_the_horizon_settles_the_waiting_updates():
    lr = _learner("team")
    assert _conflict(lr, [0, 1], 0, [1, 0]) == [0, 1]
    _resolve(lr, 0, 2, 1)
    _resolve(lr, 1, 3, 0)
    _conflict(lr, [0], 10, [1])  # robot 0's cycle 0 (EI 0.3) waits for robot 1's
    _resolve(lr, 0, 11, 0)
    # end of task at 15 for robot 0 only: its cycle 1 (EI 1/5) closes; robot 1's cycle 0
    # is still open, so both of robot 0's updates use the estimate (its own mean EI)
    lr.close(np.array([0]), 15)
    st = lr.pairs.stats()
    assert st["imputed"] == 2 and st["pending"] == 0 and st["rewards"] == 2
    # both in one call, with the estimates as of its start (no history: the EI itself):
    # cycle 0 -> -(0.3 + 0.3), then cycle 1 (m0 again) -> -(0.2 + 0.2), in that order
    assert lr.q[0, 0, 0] == pytest.approx(-0.4)
    assert lr.n_updates[0, 0, 0] == 2
    # robot 1 ends at 20: its cycle 0 (EI 3/20) was paired with robot 0's cycle 0 (0.3)
    lr.close(np.array([1]), 20)
    assert lr.q[1, 0, 1] == pytest.approx(-(3 / 20 + 0.3))


def test_updates_of_one_entry_in_one_call_are_applied_in_turn():
    lr = EILearner(
        "ssl", 2, 1, 2, rho=0.5, gamma=1.0, rng=np.random.default_rng(0), reward=TeamReward()
    )
    q0 = lr.q[0, 0, 1]
    lr._apply(np.array([0, 0, 1]), np.array([1, 1, 0]), np.array([-1.0, -3.0, -2.0]))
    q1 = q0 + 0.5 * (-1.0 - q0)
    assert lr.q[0, 0, 1] == pytest.approx(q1 + 0.5 * (-3.0 - q1))
    assert lr.n_updates[0, 0, 1] == 2 and lr.n_updates[1, 0, 0] == 1


def test_selfish_learning_ignores_opponents():
    def run(opps):
        lr = EILearner("msl1", 3, 2, 2, rng=np.random.default_rng(4))
        rng = np.random.default_rng(9)
        for k in range(30):
            a = np.array([k % 3, (k + 1) % 3])
            kw = {} if opps is None else {"opponents": a[::-1]}
            lr.conflict(a, np.array([k % 2, 0]), 3 * k, rng, **kw)
            lr.resolved(a, 3 * k + 1, np.ones(2))
        return lr.q

    np.testing.assert_array_equal(run(None), run(True))


# ---------------------------------------------------------------------------------------
# Through the contract on a stationary world: a social dilemma


DILEMMA = SOCIAL_DILEMMA  # yield / push: a Prisoner's Dilemma in -EI


def _drive(spec, *, rounds=300, seed=0, noise=0.0):
    """The stationary world of DILEMMA (lctgames.experiments.team.pairwise_world): the
    state's statistics and the method share over the last 50 rounds."""
    run = pairwise_world(spec, DILEMMA, ("yield", "push"), rounds=rounds, noise=noise, seed=seed)
    return run, run.shares[-50:].mean(axis=0)


def test_aligned_learners_reach_the_team_optimum_where_selfish_ones_do_not():
    game = MatrixGame(-DILEMMA, methods=("yield", "push"))
    opt = team_optimum(game)
    assert opt.mix.tolist() == [1.0, 0.0]  # everyone yields (the matrix is known: by hand)
    ta = team_analysis(game)
    assert ta.anarchy["symmetric"].ratio == pytest.approx(1.4 / 0.6)  # all push
    for name, want in (
        ("ei", 1),
        ("ei-team", 0),
        ("aei", 0),
        ("ei-team:est", 0),
        ("aei:est", 0),
    ):
        spec = EISelector(
            "ssl",
            0.0,
            beta=0.1,
            rho=0.2,
            reward=None if name == "ei" else parse_selector(name, "maze").reward,
        )
        for seed in (0, 1):
            _, share = _drive(spec, seed=seed)
            # exploration keeps beta / 2 = 5% on the other method
            assert share[want] > 0.85, (name, seed, share)


def test_estimate_converges_to_the_oracle_on_a_stationary_world():
    spec = EISelector("ssl", 0.0, beta=1.0, reward=TeamReward("team", "oracle"))
    run, _ = _drive(spec, rounds=60)
    early = run.pair_stats
    assert early["imputed"] == 0 and early["compared"] > 1000
    run2, _ = _drive(spec, rounds=400)  # the same world and draws, longer
    late = run2.pair_stats
    # without noise a cell's EI is exact: the estimate is wrong only before i saw the
    # cell, so all of the error is in the first rounds
    assert early["mean_abs_diff"] > 0.01
    abs_early = early["mean_abs_diff"] * early["compared"]
    assert late["mean_abs_diff"] * late["compared"] == pytest.approx(abs_early)
    assert late["correlation"] > 0.95
    # with noise the estimate is the cell mean: unbiased, its error the noise's spread
    run3, _ = _drive(spec, rounds=400, noise=2.0)
    s3 = run3.pair_stats
    assert s3["estimate_mean"] == pytest.approx(s3["oracle_mean"], abs=0.01)
    assert 0.02 < s3["mean_abs_diff"] < 0.08  # mean |U - mean| of 0.2 * uniform noise: 0.05


# ---------------------------------------------------------------------------------------
# The simulators pass opponents; the learner's announced methods match their logs


class _Spy:
    """Wraps a selector; records the opponents and the learner's announced methods."""

    def __init__(self, inner):
        self.inner, self.label, self.learns = inner, inner.label, inner.learns
        self.rows = []

    def make_state(self, space, n, rng, *, q_init=None):
        st = self.inner.make_state(space, n, rng, q_init=q_init)
        spy = self

        class State:
            q = property(lambda s: st.q)

            def conflict(s, agents, states, now, rng, opponents=None):
                m = st.conflict(agents, states, now, rng, opponents=opponents)
                pm = st.pairs.opponent_methods(agents)  # SSL: the cell is the agent
                spy.rows.append((np.asarray(agents), np.full(len(agents), now), opponents, pm))
                return m

            def __getattr__(s, name):
                return getattr(st, name)

        return State()


@pytest.mark.parametrize("sim", ["maze", "forage"])
def test_opponents_and_announced_methods_match_the_event_log(sim):
    info = get_simulator(sim)
    if sim == "maze":
        cfg = info.config(maze="two", n_agents=8, steps=150)
        kw = dict(record_events=True)
    else:
        cfg = info.config(n_agents=8, minutes=1.0, arena=(5.0, 5.0), n_pucks=6, n_moving=2)
        kw = {}
    spy = _Spy(parse_selector("aei", sim, methods=info.choice_space(cfg).labels))
    res = info.simulate(cfg, spy, trials=2, seed=3, **kw)
    log = res.event_log()
    a, t, o, pm = (np.concatenate(x) for x in zip(*spy.rows, strict=True))
    N = cfg.n_agents
    labels = np.array(list(info.choice_space(cfg).labels) + [""])
    got = sorted(
        zip(
            (a // N).tolist(),
            (a % N).tolist(),
            np.round(t, 9).tolist(),  # the log rounds times to 9 decimals
            (o % N).astype(str).tolist(),
            labels[pm].tolist(),
            strict=True,
        )
    )
    want = sorted(
        zip(
            log.trial.astype(int).tolist(),
            log.robot.astype(int).tolist(),
            log.start.tolist(),
            log.opponent.tolist(),
            log.opponent_method.tolist(),
            strict=True,
        )
    )
    assert len(got) > 50 and len(got) == len(want)
    named = 0
    for g, w in zip(got, want, strict=True):
        # the log drops the opponent's name where the two rows would contradict
        assert g[:3] + g[4:] == w[:3] + w[4:] and w[3] in (g[3], "")
        named += w[3] != ""
    assert named > 0.8 * len(got)
    assert np.all(o // N == a // N)  # opponents are in the agent's own trial


@pytest.mark.parametrize("sim", ["maze", "forage"])
def test_team_selectors_are_deterministic_and_learn(sim):
    info = get_simulator(sim)
    if sim == "maze":
        cfg = info.config(maze="two", n_agents=8, steps=200)
    else:
        cfg = info.config(n_agents=6, minutes=1.0, arena=(5.0, 5.0), n_pucks=6, n_moving=2)
    for name in ("ei-team", "aei:est"):
        r1 = info.simulate(cfg, name, trials=2, seed=5)
        r2 = info.simulate(cfg, name, trials=2, seed=5)
        assert r1.selector == name
        np.testing.assert_array_equal(r1.q, r2.q)
        assert r1.summary() == r2.summary()


# ---------------------------------------------------------------------------------------
# Names


def test_parse_team_selectors():
    s = parse_selector("aei", "maze")
    assert s.reward.kind == "aligned" and s.reward.partner == "oracle" and s.weight == 1.0
    assert s.label == "aei"
    s = parse_selector("msl1-aei:est,0.5", "maze", baseline="default:back")
    assert (s.variant, s.weight, s.reward.partner) == ("msl1", 0.5, "estimated")
    assert str(s.reward.baseline) == "default:back" and s.label == "msl1-aei:est,0.5[default:back]"
    s = parse_selector("ssl-team:0.3", "forage")
    assert (s.variant, s.reward.kind, s.weight, s.label) == ("ssl", "team", 0.3, "ssl-team:0.3")
    assert EISelector("msl2", 1.0, reward=TeamReward("team", "estimated")).label == (
        "msl2-team:est,1"
    )
    assert EISelector(reward=TeamReward()).label == "aei"
    # a default baseline is found by the domain's method key ("back" is "back:3")
    st = parse_selector("aei", "maze", baseline="default:back").make_state(
        ChoiceSpace(("wait:5", "back:3"), key=lambda m: m.split(":")[0]),
        2,
        np.random.default_rng(0),
    )
    np.testing.assert_array_equal(st.pairs.w, [0.0, 1.0])


@pytest.mark.parametrize(
    "text, sim, kw, match",
    [
        ("msl1-aei", "forage", {}, "forage has no selector"),
        ("aei", "paths", {}, "paths has no selector"),
        ("ei-team", "paths", {}, "paths has no selector"),
        ("ei", "maze", {"baseline": "mix"}, "only applies to the aligned"),
        ("ei-team", "maze", {"baseline": "mix"}, "only applies to the aligned"),
        ("aei:est,oracle", "maze", {}, "at most one of est/oracle"),
        ("aei:0.1,0.2", "maze", {}, "at most one of est/oracle"),
        ("aei:heavy", "maze", {}, "is not a number"),
        ("aei", "maze", {"baseline": "median"}, "baseline must be"),
    ],
)
def test_bad_team_selector_names(text, sim, kw, match):
    with pytest.raises(LctInputError, match=match):
        parse_selector(text, sim, **kw)


def test_bad_team_reward_specs_and_opponents():
    with pytest.raises(LctInputError, match="team reward must be"):
        TeamReward("local")
    with pytest.raises(LctInputError, match="partner term"):
        TeamReward("team", "guess")
    with pytest.raises(LctInputError, match="patience"):
        TeamReward(patience=-1)
    with pytest.raises(LctInputError, match="only applies to the aligned"):
        TeamReward("team", baseline="mix")
    lr = _learner("team")
    with pytest.raises(ValueError, match="own opponent"):
        _conflict(lr, [0, 1], 0, [0, 1])
    with pytest.raises(ValueError, match="flat agent indices"):
        _conflict(_learner("team"), [0, 1], 0, [5, 0])


@pytest.mark.parametrize(
    "argv",
    [
        ("forage", "--selector", "aei", "--baseline", "mix:nan,1,1"),
        ("maze", "--selector", "aei", "--baseline", "median"),
        ("check", "GAME", "--reward", "aligned", "--baseline", "mix:-1,2"),
    ],
    ids=["forage", "maze", "check"],
)
def test_a_bad_baseline_is_one_line_naming_the_option(argv, cli, tmp_path):
    game = tmp_path / "g.json"
    game.write_text('{"A": [[0, 3], [1, 2]], "methods": ["h", "d"]}')
    code, out, err = cli(*[str(game) if a == "GAME" else a for a in argv])
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "--baseline:" in err, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.json"]
