"""LCT extensive-form trees, their evaluation and the Assumption-1 reduction."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.errors import LctInputError, TreeTooLargeError
from lctgames.extensive import (
    CycleModel,
    Gain,
    assumption1_game,
    build_tree,
    expected_payoffs,
    induced_matrix,
    load_model,
    model_from_dict,
    path_payoffs,
    reduction_check,
    stationary_payoffs,
)
from lctgames.testing import reference_stationary_payoffs, reference_tree


def random_model(rng, n, schedule=1, symmetric=True, gain=None, weight=1.0):
    """A model with consistent joint cycles: L(a, b) shared by both robots."""
    L = rng.uniform(2.0, 5.0, (schedule, n, n))
    if symmetric:
        L = (L + np.swapaxes(L, 1, 2)) / 2
        act = rng.uniform(0.1, 1.5, (schedule, n, n))
        cost = rng.uniform(0.0, 1.0, (schedule, n, n))
        return CycleModel.symmetric(
            [f"m{i}" for i in range(n)], act, L - act, cost, gain=gain, weight=weight
        )
    act = rng.uniform(0.1, 1.5, (schedule, 2, n, n))
    cost = rng.uniform(0.0, 1.0, (schedule, 2, n, n))
    return CycleModel(
        [f"m{i}" for i in range(n)],
        act,
        L[:, None] - act,
        cost,
        gain=gain,
        weight=weight,
        gain_scale=rng.uniform(0.5, 1.0, schedule),
    )


def unit_model(n, k_act=0.25):
    """Every joint choice has cycle length 1: horizon k gives exactly k conflicts."""
    act = np.full((n, n), k_act) + 0.01 * np.arange(n)[:, None]
    return CycleModel.symmetric([f"m{i}" for i in range(n)], act, 1.0 - act, np.zeros((n, n)))


# ----------------------------------------------------------------------------- structure


@pytest.mark.parametrize("n,k", [(2, 1), (2, 3), (3, 2), (3, 3), (4, 2)])
@pytest.mark.parametrize("observed", [False, True])
def test_leaf_count_is_M_to_the_2k(n, k, observed):
    tree = build_tree(unit_model(n), k, observed=observed)
    s = tree.summary()
    assert s.n_leaves == n ** (2 * k)
    assert s.depth == 2 * k
    assert s.leaves_by_depth == {2 * k: n ** (2 * k)}
    assert s.n_nodes == sum(n**d for d in range(2 * k + 1))
    assert s.n_conflicts == (k, k)


@pytest.mark.parametrize("n,k", [(2, 3), (3, 2)])
def test_infosets_unobserved_counts_and_sizes(n, k):
    tree = build_tree(unit_model(n), k)
    members = tree.infoset_members()
    # robot 1 at conflict j: n**j own histories, each with n**j opponent histories;
    # robot 2 at conflict j: n**j own histories, each with n**(j+1) nodes
    want1 = sorted(n**j for j in range(k) for _ in range(n**j))
    want2 = sorted(n ** (j + 1) for j in range(k) for _ in range(n**j))
    got1 = sorted(len(m) for i, m in enumerate(members) if tree.infoset_player[i] == 0)
    got2 = sorted(len(m) for i, m in enumerate(members) if tree.infoset_player[i] == 1)
    assert got1 == want1 and got2 == want2


@pytest.mark.parametrize("n,k", [(2, 3), (3, 2)])
def test_infosets_observed_counts_and_sizes(n, k):
    tree = build_tree(unit_model(n), k, observed=True)
    members = tree.infoset_members()
    sizes1 = [len(m) for i, m in enumerate(members) if tree.infoset_player[i] == 0]
    sizes2 = [len(m) for i, m in enumerate(members) if tree.infoset_player[i] == 1]
    assert set(sizes1) == {1} and len(sizes1) == sum(n ** (2 * j) for j in range(k))
    assert set(sizes2) == {n} and len(sizes2) == len(sizes1)
    # robot 2's nodes in one infoset share their parent (simultaneous move)
    for i, m in enumerate(members):
        if tree.infoset_player[i] == 1:
            assert len(set(tree.parent[m].tolist())) == 1


@pytest.mark.parametrize("observed", [False, True])
def test_perfect_recall_and_reference_partition(observed):
    rng = np.random.default_rng(3)
    model = random_model(rng, 2, schedule=2, symmetric=False)
    tree = build_tree(model, 9.0, observed=observed)
    ref = reference_tree(model, 9.0, observed=observed)
    assert len(ref) == tree.n_nodes
    assert [d["path"] for d in ref] == tree.paths(np.arange(tree.n_nodes))
    assert [d["player"] for d in ref] == tree.player.tolist()
    np.testing.assert_allclose([d["payoffs"] for d in ref], tree.payoffs, atol=1e-12)
    # same information-set partition as the reference's keys
    keys = {}
    for node, d in enumerate(ref):
        if d["key"] is not None:
            keys.setdefault(d["key"], set()).add(node)
    ours = {frozenset(m.tolist()) for m in tree.infoset_members()}
    assert ours == {frozenset(v) for v in keys.values()}
    # perfect recall: members of an infoset share the owner's own past actions
    paths = tree.paths(np.arange(tree.n_nodes))
    for i, m in enumerate(tree.infoset_members()):
        own = {paths[v][int(tree.infoset_player[i]) :: 2] for v in m}
        assert len(own) == 1


def test_variable_depth_leaves_and_truncation():
    # method 1 has a cycle of 3, method 0 of 1: paths differ in length (Figure 5.1)
    act = np.array([[0.5, 1.0], [1.0, 1.0]])
    L = np.array([[1.0, 3.0], [3.0, 3.0]])
    model = CycleModel.symmetric(["short", "long"], act, L - act, np.full((2, 2), 0.1))
    tree = build_tree(model, 4.0)
    s = tree.summary()
    assert len(s.leaves_by_depth) > 1
    lo, hi = s.n_conflicts
    assert lo == 2 and hi == 4
    pay, count = path_payoffs(model, 4.0)
    assert count.tolist() == [[4, 2], [2, 2]]
    # (long, long): one full cycle (passive 2) then a cycle cut at T=4: active 1, passive 0
    assert pay[0, 1, 1] == pytest.approx(2.0 - 0.1 + 0.0 - 0.1)


# ----------------------------------------------------------------------------- evaluation


def brute_force_stationary(model, T, p, q):
    """Expected payoff by enumerating every path of the reference tree."""
    return reference_stationary_payoffs(reference_tree(model, T), p, q)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10**6), n=st.integers(2, 3), T=st.floats(2.0, 11.0))
def test_stationary_mixed_payoffs_match_enumeration(seed, n, T):
    rng = np.random.default_rng(seed)
    model = random_model(rng, n, schedule=2, symmetric=False)
    tree = build_tree(model, T)
    p, q = rng.dirichlet(np.ones(n)), rng.dirichlet(np.ones(n))
    np.testing.assert_allclose(
        stationary_payoffs(tree, p, q), brute_force_stationary(model, T, p, q), rtol=1e-10
    )


def test_behaviour_profile_probabilities_sum_to_one_and_match_loop():
    rng = np.random.default_rng(5)
    model = random_model(rng, 3)
    tree = build_tree(model, 8.0)
    sigma = rng.dirichlet(np.ones(3), size=tree.n_infosets)
    # slow loop over leaves: product of sigma along the path
    total = np.zeros(2)
    mass = 0.0
    for leaf in tree.leaves:
        prob, node = 1.0, int(leaf)
        while node > 0:
            par = int(tree.parent[node])
            prob *= sigma[tree.infoset[par], tree.action[node]]
            node = par
        total += prob * tree.payoffs[leaf]
        mass += prob
    assert mass == pytest.approx(1.0)
    np.testing.assert_allclose(expected_payoffs(tree, sigma), total, rtol=1e-12)
    with pytest.raises(LctInputError, match="sums to"):
        expected_payoffs(tree, np.full((tree.n_infosets, 3), 0.5))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10**6), S=st.integers(1, 4), T=st.floats(1.0, 14.0))
def test_induced_matrix_equals_path_simulation_and_pure_profiles(seed, S, T):
    rng = np.random.default_rng(seed)
    model = random_model(rng, 3, schedule=S, symmetric=False, gain=Gain("power", {"gamma": 0.7}))
    tree = build_tree(model, T)
    G = induced_matrix(tree)
    pay, _ = path_payoffs(model, T)
    np.testing.assert_allclose(G.A, pay[0], atol=1e-12)
    np.testing.assert_allclose(G.B, pay[1], atol=1e-12)
    eye = np.eye(3)
    for a, b in [(0, 0), (1, 2), (2, 1)]:
        np.testing.assert_allclose(
            stationary_payoffs(tree, eye[a], eye[b]), [G.A[a, b], G.B[a, b]], atol=1e-12
        )


# ----------------------------------------------------------------------------- reduction


def test_reduction_exact_for_stationary_model_with_whole_cycles():
    # cycle lengths 1, 2 and 4 divide T = 8: K is an integer everywhere, no truncation
    L = np.array([[1.0, 2.0, 4.0], [2.0, 2.0, 1.0], [4.0, 1.0, 4.0]])
    act = np.array([[0.2, 0.5, 1.0], [0.3, 0.6, 0.1], [0.9, 0.4, 1.5]])
    cost = np.array([[0.1, 0.0, 0.3], [0.2, 0.1, 0.0], [0.05, 0.2, 0.4]])
    model = CycleModel.symmetric(["a", "b", "c"], act, L - act, cost, weight=0.3)
    tree = build_tree(model, 8.0)
    rep = reduction_check(model, 8.0, tree=tree)
    assert rep.stationary and rep.exact_cycles.all()
    assert rep.max_abs_difference < 1e-12
    assert not rep.equilibria_changed
    assert "equilibria unchanged" in rep.summary()
    # K*u with gain(x) = x is T*(1 - EI) (thesis eq. 5.7)
    ei = (act + 0.3 * cost) / L
    np.testing.assert_allclose(rep.reduced_game.A, 8.0 * (1 - ei), atol=1e-12)


def test_reduced_game_agrees_with_foundation_lct_games():
    lct = pytest.importorskip("lctgames.games.lct")
    from types import SimpleNamespace

    rng = np.random.default_rng(11)
    model = random_model(rng, 3)
    T = 37.5
    cells = SimpleNamespace(
        methods=model.methods,
        mean_active=model.active[0, 0],
        mean_passive=model.passive[0, 0],
        mean_cost=model.cost[0, 0],
        weight=1.0,
        horizon=T,
        empty_cells=lambda: [],
    )
    ours = assumption1_game(model, T)
    theirs = lct.lct_games(cells, T).payoff
    np.testing.assert_allclose(ours.A, theirs.A, rtol=1e-12)
    np.testing.assert_allclose(ours.B, theirs.B, rtol=1e-12)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 10**6), T=st.floats(1.0, 60.0))
def test_stationary_difference_within_one_cycle(seed, T):
    rng = np.random.default_rng(seed)
    model = random_model(rng, 3, weight=0.5)
    rep = reduction_check(model, T, equilibria=False)
    assert rep.within_truncation


def pucks_run_out(rate, n_schedule=10):
    """Gains fall by ``rate`` per conflict; 'fast' has short cycles, 'slow' long ones."""
    act = np.array([[1.0, 1.0], [0.2, 0.2]])  # [own, opponent]: slow 1.0, fast 0.2
    L = np.array([[5.0, 5.0], [5.0, 2.0]])  # the slower robot sets the joint cycle
    return CycleModel.symmetric(
        ["slow", "fast"],
        act,
        L - act,
        np.zeros((2, 2)),
        gain_scale=rate ** np.arange(n_schedule),
    )


def test_non_stationary_schedule_changes_equilibria_and_report_says_so():
    model = pucks_run_out(0.5)
    assert not model.is_stationary
    tree = build_tree(model, 10.0)
    rep = reduction_check(model, 10.0, tree=tree)
    # independent check with best replies on both matrices
    G, R = rep.tree_game, rep.reduced_game
    assert np.argmax(R.A[:, 1]) == 1 and np.argmax(R.A[:, 0]) == 1  # K*u: fast dominates
    assert np.argmax(G.A[:, 0]) == 1 and np.argmax(G.A[:, 1]) == 0  # tree: anti-coordination
    assert rep.pure_reduced == [(1, 1)]
    assert sorted(rep.pure_tree) == [(0, 1), (1, 0)]
    assert rep.equilibria_changed
    assert "EQUILIBRIA CHANGE" in rep.summary()
    assert not rep.within_truncation


def test_difference_grows_with_non_stationarity():
    diffs = [
        reduction_check(pucks_run_out(r), 10.0, equilibria=False).relative_difference
        for r in (1.0, 0.9, 0.7, 0.5)
    ]
    assert diffs[0] < 1e-12
    assert all(a < b for a, b in itertools.pairwise(diffs))


# ----------------------------------------------------------------------------- model files


def test_model_file_round_trip_and_schedule(tmp_path):
    rng = np.random.default_rng(2)
    model = random_model(rng, 2, schedule=3, symmetric=False, gain=Gain("log", {"k": 2, "s": 3}))
    path = tmp_path / "m.json"
    path.write_text(json.dumps({**model.to_dict(), "horizon": 12}))
    back, horizon = load_model(path)
    assert horizon == 12.0
    for key in ("active", "passive", "cost", "gain_scale"):
        np.testing.assert_array_equal(getattr(back, key), getattr(model, key))
    assert back.gain == model.gain


def test_model_symmetric_file_with_partial_schedule():
    data = {
        "methods": ["x", "y"],
        "active": [[1, 2], [1, 1]],
        "passive": [[4, 3], [4, 4]],
        "cost": [[0, 0], [0, 0]],
        "schedule": [{}, {"passive": [[2, 1], [2, 2]], "gain_scale": 0.5}],
    }
    model = model_from_dict(data)
    assert model.n_schedule == 2 and not model.is_stationary
    # robot 2 uses the transposed table
    assert model.active[0, 1].tolist() == [[1, 1], [2, 1]]
    assert model.passive[1, 0, 0, 1] == 1 and model.gain_scale.tolist() == [1.0, 0.5]


@pytest.mark.parametrize(
    "patch,match",
    [
        ({"methods": []}, "methods"),
        ({"active": [[1, 2], [1]]}, "'active' row 1"),
        ({"cost": [[0, -1], [0, 0]]}, "'cost' row 0 column 1"),
        ({"passive": [[4, 4], [4, 4]]}, "cycles I\\^a \\+ I\\^p differ"),
        ({"gain": {"type": "cubic"}}, "gain type"),
        ({"gain": {"type": "power", "gamma": -1}}, "gamma"),
        ({"bogus": 1}, "unknown field"),
        ({"schedule": [{"passive": "x"}]}, "schedule\\[0\\]"),
    ],
)
def test_model_errors_name_the_field(patch, match):
    data = {
        "methods": ["x", "y"],
        "active": [[1, 2], [1, 1]],
        "passive": [[4, 3], [4, 4]],
        "cost": [[0, 0], [0, 0]],
        **patch,
    }
    with pytest.raises(LctInputError, match=match):
        model_from_dict(data, "m.json")


def test_cycle_mean_reconciles_and_reports_adjustment():
    act = np.array([[1.0, 2.0], [1.0, 1.0]])
    pas = np.array([[4.0, 3.0], [5.0, 4.0]])  # (x, y): 5 vs 6 for the two robots
    model = CycleModel.symmetric(["x", "y"], act, pas, np.zeros((2, 2)), cycle="mean")
    assert model.cycle_length[0, 0, 1] == pytest.approx(5.5)
    assert model.cycle_adjustment == pytest.approx(0.5)
    np.testing.assert_allclose(
        model.active + model.passive, model.cycle_length[:, None] + 0 * model.active
    )


def test_max_nodes_guard_and_bad_horizon():
    with pytest.raises(TreeTooLargeError, match="exceed 1000 nodes") as info:
        build_tree(unit_model(3), 5, max_nodes=1000)
    # a user's mistake like any other (the CLI exits 2), with the limit and the conflict
    assert isinstance(info.value, LctInputError)
    assert info.value.max_nodes == 1000 and info.value.conflict >= 1
    # the conflict whose level crosses the limit: 1 root, then 3 + 9 nodes per live node
    first = next(j for j in range(1, 10) if 1 + sum(12 * 9**i for i in range(j)) > 1000)
    assert info.value.conflict == first
    for bad in (0, -1, float("nan"), float("inf")):
        with pytest.raises(LctInputError, match="horizon"):
            build_tree(unit_model(2), bad)


def test_gain_families():
    x = np.array([0.0, 1.0, 4.0])
    assert Gain().is_identity
    np.testing.assert_allclose(Gain("affine", {"k": 2, "c": 1})(x), [1, 3, 9])
    np.testing.assert_allclose(Gain("power", {"k": 1, "gamma": 0.5})(x), [0, 1, 2])
    np.testing.assert_allclose(Gain("log", {"s": 1})(x), np.log1p(x))
    np.testing.assert_allclose(Gain("saturating", {"s": 2})(x), 1 - np.exp(-x / 2))
    assert Gain.from_spec("power:k=2,gamma=0.25") == Gain("power", {"k": 2, "gamma": 0.25})
    with pytest.raises(LctInputError):
        Gain.from_spec("power:k")


# ----------------------------------------------------------------------------- from events


def test_model_from_events_schedule_matches_loop():
    from lctgames.events import intervals
    from lctgames.events.synth import synthesize
    from lctgames.extensive import model_from_events

    log = synthesize(robots=6, trials=3, horizon=400, seed=4)
    S = 3
    model = model_from_events(log, schedule=S, weight=0.5)
    stationary = model_from_events(log, weight=0.5)
    assert stationary.n_schedule == 1 and model.n_schedule == S
    iv = intervals(log)
    methods = list(model.methods)
    # slow reference: conflict index by sorting each robot's events by start
    groups: dict = {}
    for i in range(len(log)):
        groups.setdefault((log.trial[i], log.robot[i]), []).append(i)
    sums: dict = {}
    for rows in groups.values():
        for rank, i in enumerate(sorted(rows, key=lambda i: log.start[i])):
            if iv.censored[i]:
                continue
            key = (
                min(rank, S - 1),
                methods.index(log.method[i]),
                methods.index(log.opponent_method[i]),
            )
            acc = sums.setdefault(key, [0, 0.0, 0.0])
            acc[0] += 1
            acc[1] += iv.active[i]
            acc[2] += log.cost[i]
    for (j, a, b), (cnt, act, cst) in sums.items():
        assert model.active[j, 0, a, b] == pytest.approx(act / cnt)
        assert model.cost[j, 0, a, b] == pytest.approx(cst / cnt)
        assert model.active[j, 1, b, a] == pytest.approx(act / cnt)  # robot 2: transposed
    rep = reduction_check(model, 60.0, basis=stationary, equilibria=False)
    assert rep.basis == stationary.name or rep.basis == "given stationary model"
    with pytest.raises(LctInputError, match="schedule"):
        model_from_events(log, schedule=0)


# ----------------------------------------------------------------------------- regret


def test_best_response_beats_every_pure_deviation_and_regret_nonnegative():
    from lctgames.extensive import best_response, tree_regret

    rng = np.random.default_rng(8)
    model = random_model(rng, 2, schedule=2, symmetric=False)
    tree = build_tree(model, 6.0)
    sigma = rng.dirichlet([1, 1], size=tree.n_infosets)
    for player in (0, 1):
        value, br = best_response(tree, sigma, player)
        assert value == pytest.approx(expected_payoffs(tree, br)[player])
        # no pure strategy of this player does better (enumerate all of them)
        rows = np.flatnonzero(tree.infoset_player == player)
        for choice in itertools.product(range(2), repeat=rows.size):
            s = sigma.copy()
            s[rows] = np.eye(2)[list(choice)]
            assert expected_payoffs(tree, s)[player] <= value + 1e-12
    assert np.all(tree_regret(tree, sigma) >= -1e-12)


def test_equal_cycle_lengths_make_stationary_payoffs_bilinear():
    # K is the same in every cell: E[payoff] = p^T (K u) q
    rng = np.random.default_rng(6)
    act = rng.uniform(0.1, 0.9, (3, 3))
    model = CycleModel.symmetric("abc", act, 1.0 - act, rng.uniform(0, 0.2, (3, 3)))
    tree = build_tree(model, 3.0)
    G = induced_matrix(tree)
    p, q = rng.dirichlet(np.ones(3)), rng.dirichlet(np.ones(3))
    np.testing.assert_allclose(stationary_payoffs(tree, p, q), G.payoffs(p, q), rtol=1e-12)


def test_unequal_cycles_break_bilinearity_and_mixed_reduced_equilibrium():
    # exact reduction (T a multiple of every cycle), yet the mixed equilibrium of K*u is
    # not an equilibrium of the tree: mixing makes the number of conflicts random
    L = np.array([[1.0, 2.0], [2.0, 1.0]])
    act = np.array([[0.8, 0.2], [0.2, 0.7]])  # anti-coordination: a mixed equilibrium
    model = CycleModel.symmetric(["x", "y"], act, L - act, np.zeros((2, 2)))
    tree = build_tree(model, 4.0)
    rep = reduction_check(model, 4.0, tree=tree)
    assert rep.max_abs_difference < 1e-12
    mixed = [r for lab, e, r in rep.extensive_regrets if lab == "K*u" and not e.pure]
    pure = [r for lab, e, r in rep.extensive_regrets if lab == "K*u" and e.pure]
    assert mixed and max(r.max() for r in mixed) > 1e-3
    assert pure and max(r.max() for r in pure) < 1e-12
    assert "NOT an equilibrium of the tree" in rep.summary()


# ----------------------------------------------------------------------------- boundaries


def _pennies(**patch):
    from lctgames.extensive import GameTree

    args = dict(
        players=("r1", "r2"),
        parent=[-1, 0, 0, 1, 1, 2, 2],
        action=[-1, 0, 1, 0, 1, 0, 1],
        player=[0, 1, 1, -1, -1, -1, -1],
        infoset=[0, 1, 1, -1, -1, -1, -1],
        payoffs=[[0, 0], [0, 0], [0, 0], [1, -1], [-1, 1], [-1, 1], [1, -1]],
        edge_prob=np.ones(7),
        infoset_player=[0, 1],
        infoset_actions=(("H", "T"), ("H", "T")),
    )
    return GameTree(**{**args, **patch})


@pytest.mark.parametrize(
    "patch,match",
    [
        ({"parent": [-1, 0, 0, 1, 1, 2, 0]}, "breadth-first"),
        ({"parent": [0, 0, 0, 1, 1, 2, 2]}, "parent must start with -1"),
        ({"player": [0, 1, 1, -1, -1, -1, 0]}, "terminal nodes"),
        ({"payoffs": [[0, 0]] * 3 + [[np.nan, 0]] + [[0, 0]] * 3}, "payoffs must be finite"),
        ({"edge_prob": [1, 1, 1, 1.5, 1, 1, 1]}, r"edge_prob must be in \[0, 1\]"),
        ({"infoset_player": [0, 0]}, "must own its information set"),
        ({"infoset_actions": (("H", "T"), ("H",))}, "one child per action"),
    ],
)
def test_game_tree_rejects_bad_arrays_as_input_errors(patch, match):
    assert _pennies().n_nodes == 7
    with pytest.raises(LctInputError, match=match):
        _pennies(**patch)


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(1.0, 500.0),
    st.floats(0.0, 2.0),
)
def test_reduced_payoff_is_T_times_one_minus_EI_for_the_identity_gain(seed, T, w):
    """Thesis eqs. 5.3-5.8: K·(I^p − w·C) = T·(1 − EI) with EI = (I^a + w·C)/(I^a + I^p)."""
    from lctgames.games.lct import reduced_payoff

    rng = np.random.default_rng(seed)
    act, pas, cost = rng.uniform(0.1, 5.0, (3, 3, 3))
    got = reduced_payoff(T, act + pas, pas, cost, weight=w)
    ei = (act + w * cost) / (act + pas)
    np.testing.assert_allclose(got, T * (1 - ei), rtol=1e-12, atol=1e-12 * T)
    # the gain scale multiplies the gain only; a callable gain is used as it is
    half = reduced_payoff(T, act + pas, pas, cost, weight=w, gain_scale=0.5)
    np.testing.assert_allclose(half, T / (act + pas) * (0.5 * pas - w * cost), rtol=1e-12)
    sq = reduced_payoff(T, act + pas, pas, cost, gain=np.sqrt, weight=w)
    np.testing.assert_allclose(sq, T / (act + pas) * (np.sqrt(pas) - w * cost), rtol=1e-12)
