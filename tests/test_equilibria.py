"""Equilibria, ESS and stability: laws first, then known answers, then agreement with nashpy."""

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from test_equilibria_corpus import exact_regret

from lctgames.core.numeric import payoff_span
from lctgames.equilibria import (
    compare_games,
    dominated_strategies,
    is_ess,
    iterated_dominance,
    nash_equilibria,
    regret,
    social_optimum,
    symmetric_stability,
    tangent_definiteness,
)
from lctgames.games import MatrixGame
from lctgames.games.examples import coordination, hawk_dove, prisoners_dilemma, rock_paper_scissors

EXAMPLES = [
    hawk_dove(2, 3),
    hawk_dove(1, 4),
    prisoners_dilemma(),
    coordination(3),
    rock_paper_scissors(1, 1),
    rock_paper_scissors(1, 2),
    rock_paper_scissors(2, 1),
]


def assert_all_equilibria(eqs):
    for e in eqs:
        scale = payoff_span(eqs.game.A, eqs.game.B)
        assert regret(eqs.game, e.p, e.q) <= 1e-7 * scale
        assert e.p.sum() == pytest.approx(1) and e.q.sum() == pytest.approx(1)
        assert np.all(e.p >= 0) and np.all(e.q >= 0)


@pytest.mark.parametrize("game", EXAMPLES, ids=lambda g: g.name)
def test_every_reported_profile_has_zero_regret(game):
    eqs = nash_equilibria(game)
    assert eqs.complete
    assert_all_equilibria(eqs)


@pytest.mark.parametrize("V,C", [(2, 3), (1, 4), (3, 5)])
def test_hawk_dove_mixed_equilibrium_at_V_over_C_is_the_ess(V, C):
    eqs = nash_equilibria(hawk_dove(V, C))
    sym = eqs.symmetric_equilibria()
    assert len(sym) == 1
    np.testing.assert_allclose(sym[0].p, [V / C, 1 - V / C])
    assert sym[0].ess and sym[0].stability == "stable"
    # The two asymmetric pure equilibria (hawk, dove) and (dove, hawk).
    assert sorted((tuple(e.p), tuple(e.q)) for e in eqs.pure_equilibria()) == [
        ((0, 1), (1, 0)),
        ((1, 0), (0, 1)),
    ]
    assert [e.ess for e in eqs.ess()] == [True]


def test_prisoners_dilemma_unique_pure_equilibrium_and_dominance():
    g = prisoners_dilemma()
    eqs = nash_equilibria(g)
    assert len(eqs) == 1
    e = eqs[0]
    assert e.pure and e.symmetric and e.ess
    np.testing.assert_array_equal(e.p, [0, 1])
    assert dominated_strategies(g) == {0: "strictly dominated by defect"}
    assert iterated_dominance(g) == ((1,), (1,))
    so = social_optimum(g, eqs)
    assert so.cells == ((0, 0),) and so.reached_by == ()


def test_three_by_three_coordination_has_seven_equilibria_three_ess():
    eqs = nash_equilibria(coordination(3))
    assert len(eqs) == 7 and all(e.symmetric for e in eqs)
    ess = eqs.ess()
    assert len(ess) == 3 and all(e.pure for e in ess)
    supports = sorted(e.support[0] for e in eqs)
    assert supports == sorted(s for k in (1, 2, 3) for s in itertools.combinations(range(3), k))
    for e in eqs:
        if not e.pure:
            assert e.stability == "unstable" and not e.ess


@pytest.mark.parametrize(
    "w,l,stability,ess",
    [(1, 1, "neutral", False), (1, 2, "unstable", False), (2, 1, "stable", True)],
)
def test_rock_paper_scissors(w, l, stability, ess):
    eqs = nash_equilibria(rock_paper_scissors(w, l))
    assert len(eqs) == 1
    e = eqs[0]
    np.testing.assert_allclose(e.p, [1 / 3] * 3)
    assert e.symmetric and not e.pure
    assert e.ess is ess and e.stability == stability


def test_rps_with_equal_win_and_loss_is_not_an_ess():
    assert not is_ess(rock_paper_scissors().A, [1 / 3] * 3)


def test_ess_needs_the_second_condition_against_alternative_best_replies():
    # Both strategies are best replies to (1, 0); u(e1, e2) = 0 < u(e2, e2) = 1, so the
    # mutant e2 invades: e1 is a Nash equilibrium but not an ESS.
    A = np.array([[1.0, 0.0], [1.0, 1.0]])
    assert not is_ess(A, [1, 0])
    # Same best-reply tie, but now the incumbent wins the second test.
    B = np.array([[1.0, 1.0], [1.0, 0.0]])
    assert is_ess(B, [1, 0])


def test_ess_on_a_cone_needs_copositivity():
    # p = e0 has best replies {0, 1, 2}; directions z = (-(a+b), a, b), a, b >= 0.
    # z.T A z < 0 on the axes but positive on the diagonal a = b: not an ESS.
    A = np.array([[0.0, 0.0, 0.0], [0.0, -1.0, 3.0], [0.0, 3.0, -1.0]])
    assert nash_equilibria(MatrixGame.symmetric(A)).game is not None
    assert not is_ess(A, [1, 0, 0])
    A2 = A.copy()
    A2[1, 2] = A2[2, 1] = 0.5
    assert is_ess(A2, [1, 0, 0])


def test_tangent_definiteness_classes():
    assert tangent_definiteness(hawk_dove(2, 3).A) == "negative"
    assert tangent_definiteness(coordination(3).A) == "positive"
    assert tangent_definiteness(rock_paper_scissors().A) == "zero"
    assert tangent_definiteness(np.diag([1.0, 1.0, -5.0])) == "indefinite"
    assert symmetric_stability(np.diag([1.0, 1.0, -5.0]), [5 / 11, 5 / 11, 1 / 11]) == "indefinite"


def test_degenerate_game_is_flagged_and_its_extreme_equilibria_found():
    # Column player indifferent between two columns: a continuum of equilibria.
    g = MatrixGame([[1, 1, 0], [0, 0, 1]], [[0, 0, 1], [1, 1, 0]])
    eqs = nash_equilibria(g)
    assert eqs.degenerate and eqs.complete
    assert_all_equilibria(eqs)
    assert len(eqs) == 2


def test_constant_game_every_pure_profile():
    eqs = nash_equilibria(MatrixGame.symmetric(np.ones((2, 2))))
    assert eqs.degenerate
    assert len(eqs.pure_equilibria()) == 4


def test_support_enumeration_agrees_on_nondegenerate_games():
    rng = np.random.default_rng(5)
    for _ in range(10):
        g = MatrixGame.symmetric(rng.random((4, 4)))
        v = nash_equilibria(g, method="vertex")
        s = nash_equilibria(g, method="support")
        assert profiles(v) == profiles(s)


def profiles(eqs, digits=6):
    return sorted((tuple(np.round(e.p, digits)), tuple(np.round(e.q, digits))) for e in eqs)


def nashpy_profiles(game, digits=6):
    return sorted(
        (tuple(np.round(p, digits)), tuple(np.round(q, digits)))
        for p, q in game.to_nashpy().vertex_enumeration()
    )


@pytest.mark.parametrize("seed", range(25))
def test_agrees_with_nashpy_vertex_enumeration_on_random_games(seed):
    rng = np.random.default_rng(seed)
    m, n = rng.integers(2, 5, size=2)
    g = MatrixGame(rng.random((m, n)), rng.random((m, n)))
    assert profiles(nash_equilibria(g)) == nashpy_profiles(g)


@pytest.mark.parametrize("seed", range(10))
def test_agrees_with_nashpy_on_random_symmetric_games(seed):
    g = MatrixGame.symmetric(np.random.default_rng(100 + seed).normal(size=(4, 4)))
    assert profiles(nash_equilibria(g)) == nashpy_profiles(g)


matrices = st.integers(2, 4).flatmap(
    lambda n: arrays(float, (n, n), elements=st.floats(-10, 10, allow_nan=False, width=32))
)
# Payoffs on a grid of eighths: ties are exact and distinct payoffs differ by far more
# than the tolerance.  Tolerance-based enumeration can only be order-invariant away from
# the band where a difference is about as large as the tolerance (1e-7 next to 7, say).
grid_matrices = st.integers(2, 4).flatmap(
    lambda n: arrays(float, (n, n), elements=st.integers(-80, 80).map(lambda k: k / 8))
)


@given(matrices)
def test_every_symmetric_game_has_a_symmetric_equilibrium(A):
    game = MatrixGame.symmetric(A)
    eqs = nash_equilibria(game)
    if any("use exact=True" in note for note in eqs.notes):
        # float64 does not resolve this game's near ties, and says so: the exact set holds
        eqs = nash_equilibria(game, exact=True)
        assert eqs.symmetric_equilibria(), A
        for e in eqs:
            assert e.p_exact == e.q_exact or not e.symmetric
            assert exact_regret(game.A, game.B, e.p_exact, e.q_exact) == 0
        return
    assert eqs.symmetric_equilibria(), A
    assert_all_equilibria(eqs)


@given(grid_matrices, st.randoms(use_true_random=False))
def test_relabelling_methods_permutes_the_results_and_nothing_else(A, rnd):
    n = A.shape[0]
    labels = [f"m{i}" for i in range(n)]
    order = list(range(n))
    rnd.shuffle(order)
    g = MatrixGame.symmetric(A, labels)
    h = g.permuted(order)
    e1, e2 = nash_equilibria(g), nash_equilibria(h)
    assert len(e1) == len(e2)
    inv = np.argsort(order)

    def same(e, f) -> bool:  # f of the relabelled game, mapped back by ``inv``
        flags = (e.ess, e.stability, e.symmetric, e.pure)
        return flags == (f.ess, f.stability, f.symmetric, f.pure) and bool(
            np.allclose(e.p, f.p[inv], atol=1e-9) and np.allclose(e.q, f.q[inv], atol=1e-9)
        )

    # a one-to-one match with a tolerance (rounding to digits splits values at a tie)
    left = list(range(len(e2)))
    for e in e1:
        hit = next((j for j in left if same(e, e2[j])), None)
        assert hit is not None, f"no relabelled counterpart of {e.p}, {e.q}"
        left.remove(hit)
    assert h.methods == tuple(labels[i] for i in order)


@given(grid_matrices, st.floats(0.1, 10), st.floats(-5, 5))
def test_positive_affine_transform_keeps_equilibria(A, a, b):
    g = MatrixGame.symmetric(A)
    h = MatrixGame.symmetric(a * A + b)
    assert compare_games(g, h).agree


def test_mixed_dominance_by_lp():
    # Row 2 is beaten by the 50/50 mix of rows 0 and 1 but by neither alone.
    g = MatrixGame([[3, 0], [0, 3], [1, 1]], [[0, 0], [0, 0], [0, 0]])
    d = dominated_strategies(g, 0)
    assert list(d) == [2] and "mix" in d[2]
    assert dominated_strategies(g, 0, mixed=False) == {}


def test_social_optimum_reached_by_coordination_equilibrium():
    g = coordination(2, [2.0, 1.0])
    so = social_optimum(g)
    assert so.cells == ((0, 0),)
    eqs = nash_equilibria(g)
    assert [eqs[k].p.tolist() for k in so.reached_by] == [[1.0, 0.0]]


def test_bad_arguments():
    with pytest.raises(TypeError):
        nash_equilibria([[1, 2], [3, 4]])
    with pytest.raises(ValueError, match="tol"):
        nash_equilibria(hawk_dove(), tol=0)
    with pytest.raises(ValueError, match="method"):
        nash_equilibria(hawk_dove(), method="magic")


@pytest.mark.parametrize("seed", range(20))
def test_lemke_howson_finds_a_subset_of_the_complete_enumeration(seed):
    rng = np.random.default_rng(300 + seed)
    m, n = rng.integers(2, 6, size=2)
    g = MatrixGame(rng.random((m, n)), rng.random((m, n)))
    lh = nash_equilibria(g, method="lemke-howson")
    assert not lh.complete and len(lh) >= 1
    assert set(profiles(lh)) <= set(profiles(nash_equilibria(g)))


@given(matrices)
def test_lemke_howson_fallback_keeps_a_symmetric_equilibrium(A):
    eqs = nash_equilibria(MatrixGame.symmetric(A), method="lemke-howson")
    assert eqs.symmetric_equilibria()
    assert_all_equilibria(eqs)


def test_a_budget_stops_the_enumeration_and_says_why():
    g = MatrixGame.symmetric(np.random.default_rng(9).random((16, 16)))
    eqs = nash_equilibria(g, max_vertices=500)
    assert not eqs.complete and "max_vertices=500" in eqs.incomplete_reason
    assert any("stopped" in note for note in eqs.notes)
    # what was found is listed, and Lemke-Howson keeps a symmetric equilibrium
    assert eqs.symmetric_equilibria()
    assert_all_equilibria(eqs)
    timed = nash_equilibria(g, max_seconds=0.05)
    assert not timed.complete and "max_seconds" in timed.incomplete_reason


def test_no_size_cut_off_and_no_budget_means_complete():
    g = MatrixGame(*np.random.default_rng(4).random((2, 13, 13)))
    eqs = nash_equilibria(g)
    assert eqs.complete and eqs.incomplete_reason is None
    assert eqs.engine == "qhull+partner"


def test_bad_budgets():
    for kw in ({"max_seconds": 0}, {"max_seconds": float("nan")}, {"max_vertices": 0}):
        with pytest.raises(ValueError, match=next(iter(kw))):
            nash_equilibria(hawk_dove(), **kw)
    with pytest.raises(ValueError, match="engine"):
        nash_equilibria(hawk_dove(), engine="magic")


def edge_set(eqs):
    return {(tuple(np.round(e.p, 7)), tuple(np.round(e.q, 7))) for e in eqs}


@pytest.mark.parametrize("seed", range(12))
def test_qhull_path_pivoting_and_bases_find_the_same_equilibria(seed):
    rng = np.random.default_rng(500 + seed)
    m, n = (int(v) for v in rng.integers(2, 9, 2))
    if seed % 3 == 0:
        g = MatrixGame.symmetric(rng.random((m, m)))
    else:
        g = MatrixGame(rng.random((m, n)), rng.random((m, n)))
    fast, exact = nash_equilibria(g, engine="qhull"), nash_equilibria(g, engine="pivot")
    bases = nash_equilibria(g, engine="exhaustive")
    assert fast.engine == "qhull+partner" and exact.engine == "lex-pivoting"
    assert bases.engine == "exhaustive"
    assert edge_set(fast) == edge_set(exact) == edge_set(bases)
    assert [e.symmetric for e in fast] == [e.symmetric for e in exact]
    assert fast.components == exact.components == tuple((k,) for k in range(len(fast)))
    assert fast.degenerate == exact.degenerate == bases.degenerate is False


@pytest.mark.parametrize("shape", [(6, 6), (5, 7), (7, 6), (4, 10)])
def test_degenerate_games_up_to_twelve_strategies_solve_every_basis(shape):
    # the rule the docs state (EXHAUSTIVE_BASES, measured there): every basis while
    # m + n <= 12, lexicographic pivoting beyond; both give the same set
    rng = np.random.default_rng(sum(shape))
    g = MatrixGame(rng.integers(0, 3, shape), rng.integers(0, 3, shape))
    auto = nash_equilibria(g)
    assert auto.degenerate
    assert auto.engine == ("exhaustive" if sum(shape) <= 12 else "lex-pivoting")
    other = nash_equilibria(g, engine="pivot" if sum(shape) <= 12 else "exhaustive")
    assert edge_set(auto) == edge_set(other) and auto.components == other.components


def test_a_singular_partner_system_is_not_taken_for_its_solution():
    # P is nondegenerate, but the partner system of its vertex (3/5, 0, 1/4, 3/20) is
    # singular (A[{0,2,3}, {1,2,3}] has det 0) with 1 in its range: LU returns a point of
    # the solution line, infeasible, and the equilibrium with y = e_2 was dropped.
    # lrsnash lists 7 extreme equilibria.
    A = [[9, 3, 1, 4], [6, 0, 0, 5], [5, 0, 1, 1], [1, 2, 1, 3]]
    B = [[6, 9, 6, 7], [3, 6, 4, 7], [7, 0, 9, 3], [2, 6, 3, 9]]
    g = MatrixGame(np.array(A, float), np.array(B, float))
    sets = [nash_equilibria(g, engine=e) for e in ("auto", "qhull", "pivot", "exhaustive")]
    assert all(s.complete and len(s) == 7 for s in sets)
    assert len({frozenset(edge_set(s)) for s in sets}) == 1
    assert ((0.6, 0.0, 0.25, 0.15), (0.0, 0.0, 1.0, 0.0)) in edge_set(sets[1])


def brute_force_nash_subsets(eqs, tol=1e-7):
    """Maximal sets X x Y of listed extreme equilibria with every (x, y) listed (slow)."""
    xs = sorted({tuple(np.round(e.p, 7)) for e in eqs})
    ys = sorted({tuple(np.round(e.q, 7)) for e in eqs})
    index = {(tuple(np.round(e.p, 7)), tuple(np.round(e.q, 7))): k for k, e in enumerate(eqs)}
    found = set()
    for r in range(1, len(xs) + 1):
        for X in itertools.combinations(xs, r):
            Y = [y for y in ys if all((x, y) in index for x in X)]
            if not Y:
                continue
            Xfull = [x for x in xs if all((x, y) in index for y in Y)]
            found.add(tuple(sorted(index[(x, y)] for x in Xfull for y in Y)))
    return sorted(found)


def test_continuum_of_equilibria_is_one_maximal_nash_subset():
    # Strategies 0 and 1 are copies of each other for both players: against each other
    # any mix of them is a best reply, a square of equilibria with four extreme points
    # (rows {0, 1} x columns {0, 1}), one maximal Nash subset; so is the square of mixed
    # equilibria that also use strategy 2.  (2, 2) is isolated.
    A = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])
    eqs = nash_equilibria(MatrixGame(A, A.copy()))
    assert eqs.degenerate and eqs.complete
    assert sorted(len(c) for c in eqs.components) == [1, 4, 4]
    pure_square = [c for c in eqs.components if all(eqs[k].pure for k in c) and len(c) == 4]
    assert len(pure_square) == 1
    assert {tuple(eqs[k].p) for k in pure_square[0]} == {(1.0, 0.0, 0.0), (0.0, 1.0, 0.0)}
    # every convex combination inside a subset is an equilibrium
    rng = np.random.default_rng(0)
    for comp in eqs.components:
        for _ in range(5):
            w = rng.dirichlet(np.ones(len(comp)))
            p = sum(wk * eqs[k].p for wk, k in zip(w, comp, strict=True))
            q = sum(wk * eqs[k].q for wk, k in zip(w, comp, strict=True))
            assert regret(eqs.game, p, q) < 1e-12
    assert any("maximal Nash subsets of several" in note for note in eqs.notes)


@pytest.mark.parametrize("seed", range(30))
def test_components_equal_a_brute_force_search_on_degenerate_games(seed):
    rng = np.random.default_rng(900 + seed)
    m, n = (int(v) for v in rng.integers(2, 5, 2))
    g = MatrixGame(rng.integers(0, 2, (m, n)), rng.integers(0, 2, (m, n)))
    eqs = nash_equilibria(g)
    assert [list(c) for c in eqs.components] == [list(c) for c in brute_force_nash_subsets(eqs)]
    assert set(itertools.chain(*eqs.components)) == set(range(len(eqs)))
    for comp in eqs.components:  # the midpoint of a subset is an equilibrium
        p = np.mean([eqs[k].p for k in comp], axis=0)
        q = np.mean([eqs[k].q for k in comp], axis=0)
        assert regret(g, p, q) <= 1e-9


def test_symmetric_equilibria_are_decided_by_the_vertex_not_by_rounding():
    # Two symmetric equilibria closer than the old allclose tolerance would merge; the
    # pairing of a vertex with itself keeps them apart and symmetric.
    g = coordination(4, [1.0, 1.0 + 1e-7, 2.0, 3.0])
    eqs = nash_equilibria(g)
    assert len(eqs.symmetric_equilibria()) == 15
    assert all(e.symmetric for e in eqs) and eqs.complete


def quantecon_profiles(game, digits=6):
    qe = pytest.importorskip(
        "quantecon.game_theory", reason="quantecon (the 'bench' extra) gives the cross-check"
    )
    g = qe.NormalFormGame((qe.Player(np.array(game.A)), qe.Player(np.array(game.B.T))))
    return sorted(
        (tuple(np.round(p, digits)), tuple(np.round(q, digits)))
        for p, q in qe.vertex_enumeration(g)
    )


@pytest.mark.parametrize("n", [4, 6, 8, 10, 12, 14])
def test_agrees_with_quantecon_on_nondegenerate_random_games(n):
    rng = np.random.default_rng(n)
    for _ in range(2 if n < 14 else 1):
        g = MatrixGame(rng.random((n, n)), rng.random((n, n)))
        assert profiles(nash_equilibria(g)) == quantecon_profiles(g)


def test_cli_json_has_components_and_budget_reason(tmp_path, cli):
    import json

    from lctgames.gambit import write_nfg

    A = np.array([[1.0, 1.0, 0.0], [1.0, 1.0, 0.0], [0.0, 0.0, 2.0]])
    path = tmp_path / "square.nfg"
    write_nfg(MatrixGame(A, A.copy()), path)
    code, out, _ = cli("equilibria", path, "--json")
    data = json.loads(out)
    assert code == 0 and data["complete"] and data["incomplete_reason"] is None
    assert sorted(len(c) for c in data["components"]) == [1, 4, 4]
    assert sorted(k for c in data["components"] for k in c) == list(range(9))
    big = MatrixGame(*np.random.default_rng(1).random((2, 9, 9)))
    write_nfg(big, tmp_path / "big.nfg")
    code, out, _ = cli("equilibria", tmp_path / "big.nfg", "--max-vertices", "40", "--json")
    data = json.loads(out)
    assert code == 0 and data["complete"] is False
    assert "max_vertices=40" in data["incomplete_reason"]
    code, _, err = cli("equilibria", path, "--max-seconds", "0")
    assert code == 2 and "--max-seconds" in err
