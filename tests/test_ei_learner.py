"""The simulators' EI learner and selectors: MSL1 / MSL2 / SSL bookkeeping on hand-made
conflict sequences (thesis Algorithms 1, 2), the selector states, and parse_selector."""

import numpy as np
import pytest

from lctgames.errors import LctInputError
from lctgames.learning.learners import ei_q_update
from lctgames.sim.contract import ChoiceSpace, SelectorState
from lctgames.sim.ei_learner import EILearner
from lctgames.sim.selectors import (
    AcimSelector,
    AcimTable,
    EISelector,
    FixedSelector,
    PolicySelector,
    RandomSelector,
    parse_selector,
)

# One agent, 2 states, 2 methods; greedy (beta = 0), rho = 0.5, gamma = 1, cost weight 1.
# Conflicts: (time, state, resolved at, cost)
SEQ = [(0, 0, 2, 1), (5, 1, 6, 0), (10, 0, 13, 2), (20, 1, 21, 0), (22, 0, 23, 0)]
Q_START = np.array([[[0.9, 0.1], [0.2, 0.8]]])


def _learner(variant, Q=Q_START):
    S = 1 if variant == "ssl" else 2
    return EILearner(
        variant,
        1,
        2,
        2,
        beta=0.0,
        rho=0.5,
        gamma=1.0,
        weight=1.0,
        rng=np.random.default_rng(0),
        q_init=Q[:, :S] if variant == "ssl" else Q,
    )


def _play(learner, seq=SEQ):
    rng = np.random.default_rng(0)
    chosen = []
    for t, s, end, cost in seq:
        chosen.append(int(learner.conflict(np.array([0]), np.array([s]), t, rng)[0]))
        learner.resolved(np.array([0]), end, cost)
    return chosen


def test_msl1_one_cycle_per_state():
    lr = _learner("msl1")
    chosen = _play(lr)
    # t=10, state 0 closes the state-0 cycle begun at 0: ta = 2, tp = 10 - 2, cost 1
    #   EI = 3/10, Q[0,0] = 0.9 + 0.5 (-0.3 - 0.9) = 0.3
    # t=20, state 1 closes the state-1 cycle begun at 5: ta = 1, tp = 20 - 6, cost 0
    #   EI = 1/15, Q[1,1] = 0.8 + 0.5 (-1/15 - 0.8) = 0.4 - 1/30
    # t=22, state 0 closes the cycle begun at 10: ta = 3, tp = 22 - 13, cost 2
    #   EI = 5/12, Q[0,0] = 0.3 + 0.5 (-5/12 - 0.3) = 0.15 - 5/24 (< 0.1: now method 1)
    expected = np.array([[0.15 - 5 / 24, 0.1], [0.2, 0.4 - 1 / 30]])
    np.testing.assert_allclose(lr.q[0], expected, rtol=0, atol=1e-12)
    assert chosen == [0, 1, 0, 1, 1]
    np.testing.assert_array_equal(lr.n_updates[0], [[2, 0], [0, 1]])


def test_msl2_one_cycle_at_a_time():
    lr = _learner("msl2")
    chosen = _play(lr)
    # t=5 (s1) closes the cycle begun at 0 in s0: ta 2, tp 3, cost 1: EI 3/5
    #   Q[0,0] = 0.9 + 0.5 (-0.6 - 0.9) = 0.15; choose in s1 -> method 1
    # t=10 (s0) closes the s1 cycle: ta 1, tp 4, cost 0: EI 1/5
    #   Q[1,1] = 0.8 + 0.5 (-0.2 - 0.8) = 0.3; choose in s0: [0.15, 0.1] -> 0
    # t=20 (s1) closes the s0 cycle begun at 10: ta 3, tp 7, cost 2: EI 1/2
    #   Q[0,0] = 0.15 + 0.5 (-0.5 - 0.15) = -0.175; choose in s1: [0.2, 0.3] -> 1
    # t=22 (s0) closes the s1 cycle begun at 20: ta 1, tp 1, cost 0: EI 1/2
    #   Q[1,1] = 0.3 + 0.5 (-0.5 - 0.3) = -0.1; choose in s0: [-0.175, 0.1] -> 1
    expected = np.array([[-0.175, 0.1], [0.2, -0.1]])
    np.testing.assert_allclose(lr.q[0], expected, rtol=0, atol=1e-12)
    assert chosen == [0, 1, 0, 1, 1]


def test_ssl_is_algorithm_1():
    lr = _learner("ssl")
    chosen = _play(lr)
    # same cycles as MSL2, one row [0.9, 0.1]:
    # t=5: cycle 0..2..5 on m0, EI 3/5: Q0 = 0.15 -> choose m0 again
    # t=10: cycle 5..6..10 on m0: ta 1, tp 4 -> EI 1/5:
    #   Q0 = 0.15 + 0.5(-0.2 - 0.15) = -0.025 -> choose m1 (0.1)
    # t=20: cycle 10..13..20 on m1: ta 3, tp 7, cost 2 -> EI 1/2: Q1 = 0.1 + 0.5(-0.6) = -0.2
    #   choose m0 (-0.025); t=22: cycle 20..21..22 on m0: EI 1/2:
    #   Q0 = -0.025 + 0.5(-0.5 + 0.025) = -0.2625
    np.testing.assert_allclose(lr.q[0, 0], [-0.2625, -0.2], atol=1e-12)
    assert chosen == [0, 0, 1, 0, 1]
    # agrees with the shared rule applied by hand
    Q = np.array([[0.9, 0.1]])
    for a, ei in ((0, 0.6), (0, 0.2), (1, 0.5), (0, 0.5)):
        ei_q_update(Q, np.array([0]), np.array([a]), np.array([-ei]), 0.5, 1.0)
    np.testing.assert_allclose(lr.q[0, 0], Q[0], atol=1e-12)


def test_vectorized_agents_match_one_at_a_time():
    """Many agents in one call = each agent played alone (same greedy choices)."""
    rng = np.random.default_rng(5)
    n, S, M = 6, 3, 4
    Q0 = rng.random((n, S, M))
    for variant in ("ssl", "msl1", "msl2"):
        Qv = Q0[:, :1] if variant == "ssl" else Q0
        kw = dict(beta=0.0, rho=0.8, gamma=0.7, weight=0.5, rng=rng)
        vec = EILearner(variant, n, S, M, q_init=Qv, **kw)
        solo = [EILearner(variant, 1, S, M, q_init=Qv[i : i + 1], **kw) for i in range(n)]
        t = 0.0
        for _ in range(30):
            states = rng.integers(0, S, n)
            active = np.flatnonzero(rng.random(n) < 0.6)
            got = vec.conflict(active, states[active], t, rng)
            for k, i in enumerate(active):
                want = solo[i].conflict(np.array([0]), states[i : i + 1], t, rng)[0]
                assert got[k] == want
            end = t + rng.integers(1, 4, active.size)
            cost = rng.random(active.size)
            vec.resolved(active, end, cost)
            for k, i in enumerate(active):
                solo[i].resolved(np.array([0]), end[k], cost[k])
            t = float(end.max()) + 1 + rng.integers(0, 5)
        np.testing.assert_allclose(vec.q, np.concatenate([s.q for s in solo]), atol=1e-12)


def test_exploration_and_choosers():
    rng = np.random.default_rng(1)
    lr = EILearner("msl1", 500, 2, 4, beta=1.0, rng=rng)
    picks = lr.conflict(np.arange(500), np.zeros(500, int), 0, rng)
    assert set(np.unique(picks)) == {0, 1, 2, 3}
    space = ChoiceSpace(("a", "b", "c"))
    r = (
        RandomSelector()
        .make_state(space, 300, rng)
        .conflict(np.arange(300), np.zeros(300, int), 0, rng)
    )
    assert set(np.unique(r)) == {0, 1, 2}
    f = (
        FixedSelector("C")
        .make_state(space, 5, rng)
        .conflict(np.arange(5), np.zeros(5, int), 0, rng)
    )
    assert np.all(f == 2)


def test_bad_input():
    rng = np.random.default_rng(0)
    with pytest.raises(LctInputError, match="variant"):
        EILearner("msl3", 1, 1, 1, rng=rng)
    with pytest.raises(LctInputError, match="beta"):
        EILearner("ssl", 1, 1, 2, beta=1.5, rng=rng)
    lr = EILearner("msl1", 2, 3, 2, rng=rng)
    with pytest.raises(LctInputError, match="state out of range"):
        lr.conflict(np.array([0]), np.array([3]), 0, rng)
    with pytest.raises(LctInputError, match="shape"):
        EILearner("msl1", 2, 3, 2, rng=rng, q_init=np.zeros((2, 1, 2)))
    with pytest.raises(LctInputError, match="finite"):
        EILearner("ssl", 2, 1, 2, rng=rng, q_init=np.full((2, 2), np.nan))
    assert parse_selector("MSL2", "maze").variant == "msl2"
    assert parse_selector("fixed:wait", "maze").method == "wait"
    assert parse_selector("wait", "maze", methods=("wait:5", "back:3")).method == "wait:5"
    assert isinstance(parse_selector("rnd", "maze"), RandomSelector)


def test_policy_selector():
    spec = PolicySelector(("a", "b", "a"))
    assert spec.label == "policy:a;b;a"
    ch = spec.make_state(ChoiceSpace(("a", "b"), 3), 4, np.random.default_rng(0))
    assert isinstance(ch, SelectorState) and ch.q is None
    np.testing.assert_array_equal(
        ch.conflict(np.arange(4), np.array([0, 1, 2, 1]), 0, None), [0, 1, 0, 1]
    )
    np.testing.assert_array_equal(ch.initial(3, None), [0, 0, 0])
    with pytest.raises(LctInputError, match="one method per state"):
        spec.make_state(ChoiceSpace(("a", "b"), 2), 4, None)
    with pytest.raises(LctInputError, match="not among"):
        PolicySelector(("a", "c", "a")).make_state(ChoiceSpace(("a", "b"), 3), 4, None)
    p = parse_selector("policy:wait;back;wait;back;wait;back", "maze")
    assert p.methods == ("wait", "back", "wait", "back", "wait", "back")


def test_close_learns_the_last_cycle_at_the_horizon():
    """close(): the passive interval of the last conflict runs to the end of the task."""
    for variant in ("ssl", "msl1", "msl2"):
        lr = _learner(variant)
        _play(lr)  # last conflict at 22 in state 0, resolved at 23, cost 0
        before = lr.q[0].copy()
        a = int(lr.method[0, 0])
        lr.close(np.array([0]), 30.0)  # ta = 1, tp = 7: EI = 1/8
        want = before.copy()
        if variant == "msl1":
            # both state cycles close: state 0 (22..23..30) and state 1 (20..21..30)
            want[0, a] += 0.5 * (-1 / 8 - want[0, a])
            b = int(lr.method[0, 1])
            want[1, b] += 0.5 * (-1 / 10 - want[1, b])
        else:
            want[0, a] += 0.5 * (-1 / 8 - want[0, a])
        np.testing.assert_allclose(lr.q[0], want, atol=1e-12)
        lr.close(np.array([0]), 40.0)  # nothing open any more
        np.testing.assert_allclose(lr.q[0], want, atol=1e-12)


def test_zero_length_cycle_is_an_error():
    lr = _learner("ssl")
    rng = np.random.default_rng(0)
    lr.conflict(np.array([0]), np.array([0]), 3.0, rng)
    lr.resolved(np.array([0]), 3.0, 0.0)
    with pytest.raises(ValueError, match="zero length"):
        lr.conflict(np.array([0]), np.array([0]), 3.0, rng)


def test_initial_q_is_drawn_even_when_given():
    """The random stream does not depend on whether initial tables are given."""
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    EILearner("ssl", 4, 1, 3, rng=a)
    EILearner("ssl", 4, 1, 3, rng=b, q_init=np.zeros((4, 3)))
    assert a.random() == b.random()


def test_initial_choice_is_epsilon_greedy_on_the_initial_q():
    q = np.array([[0.1, 0.9], [0.8, 0.2], [0.3, 0.4]])
    lr = EILearner("ssl", 3, 1, 2, beta=0.0, rng=np.random.default_rng(0), q_init=q)
    np.testing.assert_array_equal(lr.initial(3, np.random.default_rng(1)), [1, 0, 1])


def test_every_selector_state_has_the_protocol():
    space = ChoiceSpace(("noise", "repel"), 3)
    rng = np.random.default_rng(0)

    table = AcimTable(("noise", "repel"), np.ones((2, 3)), np.ones((2, 3)), np.ones((2, 3)))
    for spec in (
        FixedSelector("repel"),
        RandomSelector(),
        EISelector(),
        EISelector("msl2"),
        PolicySelector(("noise", "repel", "noise")),
        AcimSelector(table),
    ):
        st = spec.make_state(space, 4, rng)
        assert isinstance(st, SelectorState), spec
        got = st.conflict(np.arange(4), np.array([0, 1, 2, 0]), 1.0, rng)
        assert got.shape == (4,) and np.all((got >= 0) & (got < 2))
        st.resolved(np.arange(4), 2.0, np.zeros(4))
        st.close(np.arange(4), 5.0)
        assert st.initial(4, rng).shape == (4,)
        assert (st.q is not None) == spec.learns
        if not spec.learns:
            with pytest.raises(LctInputError, match="learning selector"):
                spec.make_state(space, 4, rng, q_init=np.zeros((4, 2)))
