"""Cross-checks against pygambit 16.7: files, information sets, payoffs and equilibria."""

from __future__ import annotations

import io

import numpy as np
import pytest

gbt = pytest.importorskip("pygambit", reason="pygambit is needed for the Gambit cross-checks")

from lctgames.equilibria import nash_equilibria  # noqa: E402
from lctgames.extensive import (  # noqa: E402
    CycleModel,
    build_tree,
    expected_payoffs,
    induced_matrix,
    reduction_check,
)
from lctgames.gambit import (  # noqa: E402
    compare_with_gambit,
    efg_text,
    gambit_equilibria,
    nfg_text,
    parse_efg,
    parse_nfg,
    read_efg,
    to_pygambit,
    unique_labels,
    write_efg,
)
from lctgames.games import MatrixGame  # noqa: E402


def gambit_structure(g):
    """Per information set (player label, infoset label): the member paths; leaf payoffs."""
    sets: dict = {}
    leaves: dict = {}
    stack = [(g.root, ())]
    while stack:
        node, path = stack.pop()
        if node.is_terminal:
            leaves[path] = [float(node.outcome[p]) for p in g.players]
            continue
        key = (node.infoset.player.label, node.infoset.label)
        sets.setdefault(key, set()).add(path)
        for k, child in enumerate(node.children):
            stack.append((child, (*path, k)))
    return sets, leaves


def model(schedule=1, seed=0):
    rng = np.random.default_rng(seed)
    L = rng.uniform(1.0, 2.5, (schedule, 2, 2))
    act = rng.uniform(0.1, 0.9, (schedule, 2, 2, 2))
    return CycleModel(
        ["noise", "repel"],
        act,
        L[:, None] - act,
        rng.uniform(0, 0.5, (schedule, 2, 2, 2)),
        weight=0.5,
    )


@pytest.mark.parametrize("observed", [False, True])
@pytest.mark.parametrize("schedule,horizon", [(1, 4.0), (3, 5.5)])
def test_pygambit_reads_our_efg_with_same_infosets_and_payoffs(
    tmp_path, observed, schedule, horizon
):
    tree = build_tree(model(schedule), horizon, observed=observed)
    path = tmp_path / "lct.efg"
    write_efg(tree, path)
    g = gbt.read_efg(str(path))
    sets, leaves = gambit_structure(g)
    s = tree.summary()
    assert len(list(g.infosets)) == tree.n_infosets
    for player in g.players:
        assert len(player.infosets) == s.infosets_by_player[player.label]
    ours = {frozenset(tree.paths(m)) for m in tree.infoset_members()}
    assert {frozenset(v) for v in sets.values()} == ours
    assert len(leaves) == s.n_leaves
    for leaf, path_ in zip(tree.leaves, tree.paths(tree.leaves), strict=True):
        np.testing.assert_allclose(leaves[path_], tree.payoffs[leaf], rtol=1e-15)


def _local(iset) -> int:
    """Our per-player infoset index from the label written by efg_text ("... set K")."""
    return int(iset.label.rsplit(" ", 1)[1]) - 1


def _sigma_from_gambit(tree, g, eq):
    """Our behaviour-profile array from a pygambit behaviour profile."""
    sigma = np.zeros((tree.n_infosets, 2))
    for p_idx, player in enumerate(g.players):
        ids = np.flatnonzero(tree.infoset_player == p_idx)
        for iset in player.infosets:
            sigma[ids[_local(iset)]] = [float(eq[a]) for a in iset.actions]
    return sigma / sigma.sum(axis=1, keepdims=True)


def _sigma_to_gambit(tree, g, sigma):
    prof = g.mixed_behavior_profile(rational=False)
    for p_idx, player in enumerate(g.players):
        ids = np.flatnonzero(tree.infoset_player == p_idx)
        for iset in player.infosets:
            prof[iset] = [float(x) for x in sigma[ids[_local(iset)]]]
    return prof


@pytest.mark.parametrize("observed", [False, True])
def test_behaviour_payoffs_equal_gambit_profile_payoffs(observed):
    tree = build_tree(model(2, seed=4), 5.0, observed=observed)
    g = to_pygambit(tree)
    rng = np.random.default_rng(9)
    for _ in range(5):
        sigma = rng.dirichlet([1.0, 1.0], size=tree.n_infosets)
        prof = _sigma_to_gambit(tree, g, sigma)
        want = [prof.payoff(p) for p in g.players]
        np.testing.assert_allclose(expected_payoffs(tree, sigma), want, rtol=1e-10)


def test_gambit_tree_equilibrium_evaluated_by_lctgames():
    tree = build_tree(model(1, seed=2), 3.5)
    g = to_pygambit(tree)
    eq = gbt.nash.lcp_solve(g, rational=False).equilibria[0]
    sigma = _sigma_from_gambit(tree, g, eq)
    np.testing.assert_allclose(
        expected_payoffs(tree, sigma), [eq.payoff(p) for p in g.players], rtol=1e-9
    )


def test_gambit_efg_written_by_pygambit_reads_back(tmp_path):
    tree = build_tree(model(1, seed=3), 3.0)
    path = tmp_path / "regen.efg"
    path.write_text(to_pygambit(tree).to_efg())
    back = read_efg(path)
    np.testing.assert_array_equal(back.parent, tree.parent)
    np.testing.assert_array_equal(back.infoset, tree.infoset)
    np.testing.assert_allclose(back.payoffs[back.leaves], tree.payoffs[tree.leaves])


def test_nfg_both_ways_with_pygambit():
    rng = np.random.default_rng(0)
    game = MatrixGame(rng.normal(size=(3, 2)), rng.normal(size=(3, 2)), ["a", "b", "c"], ["x", "y"])
    g = gbt.read_nfg(io.StringIO(nfg_text(game)))
    players = list(g.players)
    assert [s.label for s in players[0].strategies] == ["a", "b", "c"]
    for i, s1 in enumerate(players[0].strategies):
        for j, s2 in enumerate(players[1].strategies):
            assert float(g[s1, s2][players[0]]) == game.A[i, j]
            assert float(g[s1, s2][players[1]]) == game.B[i, j]
    back = parse_nfg(g.to_nfg())
    np.testing.assert_array_equal(back.A, game.A)
    np.testing.assert_array_equal(back.B, game.B)


def random_games(count=200, seed=2024):
    """Small games: uniform payoffs (nondegenerate) and integer payoffs in a small
    range (ties, degenerate), bimatrix and symmetric."""
    rng = np.random.default_rng(seed)
    games = []
    for k in range(count):
        m, n = (int(v) for v in rng.integers(2, 6, 2))
        kind = k % 4
        if kind == 0:
            A, B = rng.uniform(size=(m, n)), rng.uniform(size=(m, n))
        elif kind == 1:
            A, B = rng.integers(0, 3, (m, n)), rng.integers(0, 3, (m, n))
        elif kind == 2:
            A = rng.integers(-2, 3, (m, m))
            B = A.T
        else:
            A, B = rng.integers(0, 2, (m, n)), rng.integers(0, 2, (m, n))
        games.append((kind, MatrixGame(np.asarray(A, float), np.asarray(B, float))))
    return games


def test_equilibria_equal_gambit_enummixed_on_random_games():
    degenerate = 0
    for kind, game in random_games():
        # integer payoffs: Gambit in exact rational arithmetic
        comp = compare_with_gambit(game, "enummixed", rational=kind != 0, tol=1e-6)
        assert comp.agree, (game.A.tolist(), game.B.tolist(), comp.summary())
        degenerate += nash_equilibria(game).degenerate
    assert degenerate >= 20  # the degenerate cases were really exercised


def test_lcp_and_logit_results_are_among_lctgames_equilibria():
    for kind, game in random_games(40, seed=7):
        if kind != 0:
            continue  # nondegenerate: equilibria are isolated, logit converges to one
        for method in ("lcp", "logit"):
            comp = compare_with_gambit(game, method)
            assert comp.agree, (game.A.tolist(), game.B.tolist(), comp.summary())


def test_lct_games_solved_by_gambit_agree():
    m = CycleModel.symmetric(
        ["slow", "fast"],
        [[1.0, 1.0], [0.2, 0.2]],
        [[4.0, 4.0], [4.8, 1.8]],
        np.zeros((2, 2)),
        gain_scale=0.5 ** np.arange(10),
    )
    tree = build_tree(m, 10.0)
    rep = reduction_check(m, 10.0, tree=tree)
    for game in (induced_matrix(tree), rep.reduced_game):
        assert compare_with_gambit(game, "enummixed").agree
    # the tree's game is Hawk-Dove-like: Gambit also finds three equilibria
    assert len(gambit_equilibria(rep.tree_game)) == 3


@pytest.mark.parametrize("observed,horizon", [(False, 5.0), (True, 2.8)])
def test_tree_regret_equals_gambit_max_regret(observed, horizon):
    from lctgames.extensive import tree_regret

    tree = build_tree(model(1, seed=3), horizon, observed=observed)
    g = to_pygambit(tree)
    rng = np.random.default_rng(1)
    for _ in range(3):
        sigma = rng.dirichlet([1.0, 1.0], size=tree.n_infosets)
        prof = _sigma_to_gambit(tree, g, sigma)
        assert tree_regret(tree, sigma).max() == pytest.approx(prof.max_regret(), rel=1e-9)
    # Gambit's own equilibrium of the tree has zero regret by our computation
    eq = gbt.nash.lcp_solve(g, rational=False).equilibria[0]
    sigma = _sigma_from_gambit(tree, g, eq)
    assert tree_regret(tree, sigma).max() < 1e-9


def test_chance_tree_round_trip_through_pygambit():
    from test_interop import BAYES

    tree = parse_efg(BAYES, "bayes.efg")
    g = gbt.read_efg(io.StringIO(efg_text(tree)))
    g0 = gbt.read_efg(io.StringIO(BAYES))
    rng = np.random.default_rng(2)
    sigma = rng.dirichlet([1.0, 1.0], size=tree.n_infosets)
    for game in (g, g0):
        prof = game.mixed_behavior_profile(rational=False)
        for p_idx, player in enumerate(game.players):
            ids = np.flatnonzero(tree.infoset_player == p_idx)
            for k, iset in enumerate(player.infosets):
                prof[iset] = [float(x) for x in sigma[ids[k]]]
        want = [prof.payoff(p) for p in game.players]
        np.testing.assert_allclose(expected_payoffs(tree, sigma), want, rtol=1e-12)


def payoff_list_text(game):
    """A game in the .nfg payoff version with strategy labels (as a user or tool writes it)."""
    m, n = game.shape
    rows = " ".join(f'"{s}"' for s in game.methods)
    cols = " ".join(f'"{s}"' for s in game.col_methods)
    pay = " ".join(f"{game.A[i, j]:g} {game.B[i, j]:g}" for j in range(n) for i in range(m))
    return f'NFG 1 R "{game.name}" {{ "1" "2" }}\n{{ {{ {rows} }} {{ {cols} }} }}\n""\n{pay}\n'


def gambit_arrays(g):
    players = list(g.players)
    rows, cols = list(players[0].strategies), list(players[1].strategies)
    A = np.array([[float(g[r, c][players[0]]) for c in cols] for r in rows])
    B = np.array([[float(g[r, c][players[1]]) for c in cols] for r in rows])
    return A, B, [s.label for s in rows], [s.label for s in cols]


@pytest.mark.parametrize("form", ["outcome", "payoff"])
def test_nfg_both_forms_round_trip_through_pygambit(form):
    rng = np.random.default_rng(11)
    for k in range(15):
        m, n = (int(v) for v in rng.integers(1, 5, 2))
        labels = [["a", "b", "a", "", "c"][i] if k % 2 else f"r{i}" for i in range(m)]
        game = MatrixGame(
            rng.integers(-9, 10, (m, n)).astype(float),
            rng.integers(-9, 10, (m, n)).astype(float),
            unique_labels(labels),
            [f"c{j}" for j in range(n)],
            name=f"game {k}",
        )
        text = nfg_text(game) if form == "outcome" else payoff_list_text(game)
        A, B, rows, cols = gambit_arrays(gbt.read_nfg(io.StringIO(text)))
        ours = parse_nfg(text)
        np.testing.assert_array_equal(ours.A, A)
        np.testing.assert_array_equal(ours.B, B)
        assert list(ours.methods) == rows and list(ours.col_methods) == cols
        back = parse_nfg(gbt.read_nfg(io.StringIO(text)).to_nfg())  # and Gambit's own text
        np.testing.assert_array_equal(back.A, A)
        assert list(back.methods) == rows


def test_repeated_and_empty_labels_get_gambits_names():
    text = (
        'NFG 1 R "dup" { "P1" "P2" }\n{ { "a" "a" "" "a_1" } { "" "x" "x" } }\n""\n'
        + " ".join(str(v) for v in range(24))
        + "\n"
    )
    _, _, rows, cols = gambit_arrays(gbt.read_nfg(io.StringIO(text)))
    g = parse_nfg(text)
    assert list(g.methods) == rows and list(g.col_methods) == cols


def classic_games():
    """Small games of the kinds in Gambit's contrib/games, built from their definitions."""
    return {
        "coordination 2": MatrixGame(np.eye(2), np.eye(2)),
        "coordination 3": MatrixGame(np.eye(3), np.eye(3)),
        "coordination 4": MatrixGame(np.eye(4), np.eye(4)),
        "prisoner's dilemma": MatrixGame([[3, 0], [5, 1]], [[3, 5], [0, 1]]),
        "matching pennies (constant sum)": MatrixGame([[1, -1], [-1, 1]], [[-1, 1], [1, -1]]),
        # Shapley (1964): fictitious play cycles; the unique equilibrium is uniform
        "Shapley 3x3": MatrixGame(np.eye(3), np.roll(np.eye(3), 1, axis=1)),
        # every profile is an equilibrium: one maximal Nash subset of all pure pairs
        "zero game": MatrixGame(np.zeros((2, 3)), np.zeros((2, 3))),
        # weakly dominated strategy with ties: a segment of equilibria
        "degenerate 2x3": MatrixGame([[1, 1, 0], [0, 0, 1]], [[0, 0, 1], [1, 1, 0]]),
    }


@pytest.mark.parametrize("name", list(classic_games()))
def test_classic_games_agree_with_gambit_rational_enummixed(name):
    game = classic_games()[name]
    comp = compare_with_gambit(game, "enummixed", rational=True, tol=1e-9)
    assert comp.agree, comp.summary()
    eqs = nash_equilibria(game)
    assert eqs.complete
    if name == "zero game":
        assert [len(c) for c in eqs.components] == [6]
    if name == "Shapley 3x3":
        np.testing.assert_allclose(eqs[0].p, [1 / 3] * 3)


def test_equilibria_with_the_exact_engine_equal_gambit_on_larger_degenerate_games():
    rng = np.random.default_rng(77)
    for _ in range(6):
        m, n = (int(v) for v in rng.integers(5, 8, 2))
        game = MatrixGame(rng.integers(0, 3, (m, n)), rng.integers(0, 3, (m, n)))
        assert nash_equilibria(game).engine in ("exhaustive", "lex-pivoting")  # the exact path
        comp = compare_with_gambit(game, "enummixed", rational=True, tol=1e-6)
        assert comp.agree, comp.summary()
        ours = {tuple(np.round(e.p, 6)) + tuple(np.round(e.q, 6)) for e in nash_equilibria(game)}
        for engine in ("pivot", "exhaustive"):
            other = nash_equilibria(game, engine=engine)
            assert {tuple(np.round(e.p, 6)) + tuple(np.round(e.q, 6)) for e in other} == ours
