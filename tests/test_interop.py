"""Gambit .nfg/.efg writers and readers (no pygambit needed)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.errors import GameFileError, LctInputError
from lctgames.extensive import CycleModel, build_tree, expected_payoffs
from lctgames.gambit import (
    efg_text,
    nfg_text,
    parse_efg,
    parse_nfg,
    read_efg,
    read_nfg,
    unique_labels,
    write_efg,
    write_nfg,
)
from lctgames.games import MatrixGame

# Gambit documentation examples ("The strategic game (.nfg) file format"): the same game
# in the payoff and in the outcome version.
E02_PAYOFF = """NFG 1 R "Selten (IJGT, 75), Figure 2, normal form"
{ "Player 1" "Player 2" } { 3 2 }

1 1 0 2 0 2 1 1 0 3 2 0
"""
E02_OUTCOME = """NFG 1 R "Selten (IJGT, 75), Figure 2, normal form" { "Player 1" "Player 2" }

{
{ "1" "2" "3" }
{ "1" "2" }
}

{
{ "" 1, 1 }
{ "" 0, 2 }
{ "" 0, 2 }
{ "" 1, 1 }
{ "" 0, 3 }
{ "" 2, 0 }
}
1 2 3 4 5 6
"""

# From "The extensive game (.efg) file format": chance moves, outcomes at leaves.
BAYES = """EFG 2 R "General Bayes game, one stage" { "Player 1" "Player 2" }
c "ROOT" 1 "(0,1)" { "1G" 0.500000 "1B" 0.500000 } 0
c "" 2 "(0,2)" { "2g" 0.500000 "2b" 0.500000 } 0
p "" 1 1 "(1,1)" { "H" "L" } 0
p "" 2 1 "(2,1)" { "h" "l" } 0
t "" 1 "Outcome 1" { 10.000000 2.000000 }
t "" 2 "Outcome 2" { 0.000000 10.000000 }
p "" 2 1 "(2,1)" { "h" "l" } 0
t "" 3 "Outcome 3" { 2.000000 4.000000 }
t "" 4 "Outcome 4" { 4.000000 0.000000 }
p "" 1 1 "(1,1)" { "H" "L" } 0
p "" 2 2 "(2,2)" { "h" "l" } 0
t "" 5 "Outcome 5" { 10.000000 2.000000 }
t "" 6 "Outcome 6" { 0.000000 10.000000 }
p "" 2 2 "(2,2)" { "h" "l" } 0
t "" 7 "Outcome 7" { 2.000000 4.000000 }
t "" 8 "Outcome 8" { 4.000000 0.000000 }
c "" 3 "(0,3)" { "2g" 0.500000 "2b" 0.500000 } 0
p "" 1 2 "(1,2)" { "H" "L" } 0
p "" 2 1 "(2,1)" { "h" "l" } 0
t "" 9 "Outcome 9" { 4.000000 2.000000 }
t "" 10 "Outcome 10" { 2.000000 10.000000 }
p "" 2 1 "(2,1)" { "h" "l" } 0
t "" 11 "Outcome 11" { 0.000000 4.000000 }
t "" 12 "Outcome 12" { 10.000000 2.000000 }
p "" 1 2 "(1,2)" { "H" "L" } 0
p "" 2 2 "(2,2)" { "h" "l" } 0
t "" 13 "Outcome 13" { 4.000000 2.000000 }
t "" 14 "Outcome 14" { 2.000000 10.000000 }
p "" 2 2 "(2,2)" { "h" "l" } 0
t "" 15 "Outcome 15" { 0.000000 4.000000 }
t "" 16 "Outcome 16" { 10.000000 0.000000 }
"""


def test_nfg_payoff_and_outcome_versions_agree():
    a = parse_nfg(E02_PAYOFF)
    b = parse_nfg(E02_OUTCOME)
    want_A = [[1, 1], [0, 0], [0, 2]]
    want_B = [[1, 1], [2, 3], [2, 0]]
    for g in (a, b):
        assert g.A.tolist() == want_A and g.B.tolist() == want_B
        assert g.name == "Selten (IJGT, 75), Figure 2, normal form"
    assert b.methods == ("1", "2", "3") and b.col_methods == ("1", "2")


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False)


@settings(max_examples=40, deadline=None)
@given(
    m=st.integers(1, 4),
    n=st.integers(1, 4),
    data=st.data(),
)
def test_nfg_round_trip_is_exact(tmp_path_factory, m, n, data):
    A = np.array(data.draw(st.lists(finite, min_size=m * n, max_size=m * n))).reshape(m, n)
    B = np.array(data.draw(st.lists(finite, min_size=m * n, max_size=m * n))).reshape(m, n)
    labels = [f'r "{i}" \\ x' for i in range(m)]
    game = MatrixGame(A, B, labels, [f"c{j}" for j in range(n)], name='title with "quotes"')
    path = tmp_path_factory.mktemp("nfg") / "g.nfg"
    write_nfg(game, path)
    back = read_nfg(path)
    np.testing.assert_array_equal(back.A, A)
    np.testing.assert_array_equal(back.B, B)
    assert back.methods == game.methods and back.col_methods == game.col_methods
    assert back.name == game.name


def test_nfg_label_ending_in_a_backslash_cannot_be_written():
    # Gambit reads \\" as a quote, so such a label would swallow its closing quote
    game = MatrixGame([[1.0]], [[2.0]], ["ends \\"], ["c"])
    with pytest.raises(LctInputError, match="backslash"):
        nfg_text(game)


LABELLED_PAYOFF = """NFG 1 R "payoff list after labels" { "P1" "P2" }
{ { "up" "down" } { "left" "right" "far" } }
"a comment over
two lines, with \\"quotes\\""

1 2  3 4  5 6
7 8  9 10  11 12
"""


def test_nfg_payoff_list_after_strategy_labels():
    g = parse_nfg(LABELLED_PAYOFF)
    assert g.methods == ("up", "down") and g.col_methods == ("left", "right", "far")
    assert g.A.tolist() == [[1, 5, 9], [3, 7, 11]]
    assert g.B.tolist() == [[2, 6, 10], [4, 8, 12]]


def test_nfg_outcome_list_after_strategy_counts():
    text = 'NFG 1 R "t" { "a" "b" } { 2 1 }\n{ { "x" 1, 2 } { "y" 3 4 } }\n2 0\n'
    g = parse_nfg(text)
    assert g.A.tolist() == [[3], [0]] and g.B.tolist() == [[4], [0]]
    assert g.methods == ("s0", "s1")


def test_nfg_repeated_and_empty_labels_become_unique_as_in_gambit():
    text = (
        'NFG 1 R "dup" { "P1" "P2" } { { "a" "a" "" "a_1" } { "" "x" } } ""\n'
        "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16\n"
    )
    g = parse_nfg(text)
    # a_1 exists already, so the repeated "a" become a_2 and a_3
    assert g.methods == ("a_2", "a_3", "_1", "a_1") and g.col_methods == ("_1", "x")
    assert g.meta["nfg_strategy_labels"] == {"row": ["a", "a", "", "a_1"], "column": ["", "x"]}
    assert unique_labels(["a", "b"]) == ["a", "b"] and unique_labels([""]) == ["_1"]
    assert "nfg_strategy_labels" not in parse_nfg(LABELLED_PAYOFF).meta


def test_nfg_quoting_follows_gambit():
    text = 'NFG 1 R "t \\"q\\"" { "1" "2" } { { "a\\b" "c\\"d" } { "e" } } 1 2 3 4'
    g = parse_nfg(text)
    assert g.name == 't "q"'
    assert g.methods == ("a\\b", 'c"d')
    back = parse_nfg(nfg_text(g))
    assert back.methods == g.methods and back.name == g.name


def test_symmetric_game_round_trip_stays_symmetric(tmp_path):
    game = MatrixGame.symmetric([[0.5, 2.0], [0.0, 1.0]], ["hawk", "dove"])
    write_nfg(game, tmp_path / "hd.nfg")
    assert read_nfg(tmp_path / "hd.nfg").is_symmetric


@pytest.mark.parametrize(
    "text,match",
    [
        ("XFG 1 R", "line 1: not a Gambit NFG file"),
        ('NFG 2 R "t" { "a" "b" } { 1 1 } 0 0', "line 1: unsupported NFG version"),
        ('NFG 1 R "t" { "a" "b" "c" } { 1 1 1 } 0 0 0', "two-player games only"),
        ('NFG 1 R "t" { "a" "b" }\n{ 2 2 }\n1 2 3 4\n5 6 7', "line 4: unexpected end of file"),
        ('NFG 1 R "t" { "a" "b" }\n{ 1 1 }\n1 x', "line 3: payoff 2 of 2: not a number"),
        ('NFG 1 R "t" { "a" "b" }\n{ 1 1 }\n1 2 3', "line 3: unexpected '3' after the last"),
        (
            'NFG 1 R "t" { "a" "b" }\n{ { "x" } { "y" } }\n{ { "" 1, 2 } }\n2',
            "line 4: outcome index 2",
        ),
        (
            'NFG 1 R "t" { "a" "b" }\n{ { "x" } { "y" } }\n{ { "" 1 } }\n1',
            "line 3: expected payoff of player 2 in outcome 1",
        ),
        ('NFG 1 R "t { "a" "b" }', "line 1"),
    ],
)
def test_nfg_errors_name_file_line_and_problem(tmp_path, text, match):
    path = tmp_path / "bad.nfg"
    path.write_text(text)
    with pytest.raises(GameFileError, match=match) as info:
        read_nfg(path)
    assert str(path) in str(info.value)


def test_missing_file_is_a_game_file_error(tmp_path):
    with pytest.raises(GameFileError, match="absent.nfg: no such file"):
        read_nfg(tmp_path / "absent.nfg")


def lct_model(schedule=1):
    rng = np.random.default_rng(schedule)
    L = rng.uniform(1.0, 2.5, (schedule, 2, 2))
    act = rng.uniform(0.1, 0.9, (schedule, 2, 2, 2))
    return CycleModel(
        ["noise", "repel"],
        act,
        L[:, None] - act,
        rng.uniform(0, 0.5, (schedule, 2, 2, 2)),
        gain={"type": "power", "gamma": 0.8},
        weight=0.3,
    )


@pytest.mark.parametrize("observed", [False, True])
@pytest.mark.parametrize("schedule", [1, 3])
def test_efg_round_trip_gives_identical_arrays(tmp_path, observed, schedule):
    tree = build_tree(lct_model(schedule), 5.0, observed=observed)
    path = tmp_path / "t.efg"
    write_efg(tree, path)
    back = read_efg(path)
    for key in ("parent", "action", "player", "infoset", "infoset_player", "level_offsets"):
        np.testing.assert_array_equal(getattr(back, key), getattr(tree, key), err_msg=key)
    np.testing.assert_array_equal(back.payoffs[tree.leaves], tree.payoffs[tree.leaves])
    assert back.infoset_actions == tree.infoset_actions
    assert back.players == tree.players and back.title == tree.title
    sigma = np.random.default_rng(0).dirichlet([1, 1], size=tree.n_infosets)
    np.testing.assert_allclose(expected_payoffs(back, sigma), expected_payoffs(tree, sigma))


def test_efg_with_chance_nodes_reads_and_evaluates():
    tree = parse_efg(BAYES, "bayes.efg")
    s = tree.summary()
    assert s.n_leaves == 16 and s.depth == 4
    assert s.infosets_by_player == {"Player 1": 2, "Player 2": 2}
    assert tree.summary().max_infoset_size == 4
    # uniform play: every leaf has probability 1/16
    sigma = np.full((tree.n_infosets, 2), 0.5)
    leaves = tree.payoffs[tree.leaves]
    np.testing.assert_allclose(expected_payoffs(tree, sigma), leaves.mean(axis=0))
    # and written back, read again: same game
    again = parse_efg(efg_text(tree))
    np.testing.assert_array_equal(again.payoffs, tree.payoffs)
    np.testing.assert_array_equal(again.edge_prob, tree.edge_prob)


def test_efg_nonterminal_outcomes_add_up():
    text = """EFG 2 R "stages" { "A" "B" } ""
p "" 1 1 "" { "x" "y" } 1 "stage" { 1, 2 }
t "" 2 "end" { 10, 20 }
p "" 2 1 "" { "u" "v" } 0
t "" 2
t "" 0
"""
    tree = parse_efg(text)
    leaves = tree.payoffs[tree.leaves].tolist()
    assert leaves == [[11.0, 22.0], [11.0, 22.0], [1.0, 2.0]]


@pytest.mark.parametrize(
    "text,match",
    [
        (
            'EFG 2 R "t" { "A" }\np "" 1 1 "" { "x" "y" } 0\nt "" 0\n',
            "line 3: unexpected end of file",
        ),
        ('EFG 2 R "t" { "A" }\nq "" 1 1', "line 2: expected a node type"),
        ('EFG 2 R "t" { "A" }\np "" 2 1 "" { "x" } 0\nt "" 0', "line 2: player 2 does not exist"),
        ('EFG 2 R "t" { "A" }\np "" 1 1 0\n', "line 2: information set 1 of player 1 first"),
        ('EFG 2 R "t" { "A" "B" }\nt "" 1 "o" { 1 2 3 }', "line 2: outcome 1 has 3 payoffs"),
        ('EFG 2 R "t" { "A" }\nt "" 3\n', "line 2: outcome 3 is used before"),
        ('EFG 2 R "t" { "A" }\nc "" 1 "" { "a" 0.5 "b" 0.2 } 0\nt "" 0\nt "" 0', "sum to 1"),
        ('EFG 2 R "t" { "A" }\nt "" 0\nt "" 0', "line 3: unexpected 't' after the last node"),
        (
            'EFG 2 R "t" { "A" }\np "" 1 1 "" { "x" "y" } 0\np "" 1 1 "" { "x" "z" } 0\n',
            "line 3: information set 1 of player 1 is redefined",
        ),
        ('EFG 3 R "t" { "A" }', "unsupported EFG version"),
    ],
)
def test_efg_errors_name_file_line_and_problem(tmp_path, text, match):
    path = tmp_path / "bad.efg"
    path.write_text(text)
    with pytest.raises(GameFileError, match=match) as info:
        read_efg(path)
    assert str(path) in str(info.value)


def test_writers_are_atomic(tmp_path):
    path = tmp_path / "g.nfg"
    path.write_text("old")
    with pytest.raises(AttributeError):
        write_nfg(object(), path)  # fails while formatting: the old file stays
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["g.nfg"]


def test_nfg_text_lists_player1_fastest():
    game = MatrixGame([[1, 2], [3, 4]], [[5, 6], [7, 8]], ["a", "b"])
    body = nfg_text(game).split("{\n", 1)[1]
    assert body.index('"" 1, 5') < body.index('"" 3, 7') < body.index('"" 2, 6')


def test_the_gambit_face_exports_each_module_s_names():
    import lctgames.gambit as face
    from lctgames.gambit import bridge, efg, nfg

    modules = (nfg, efg, bridge)
    assert sorted(face.__all__) == sorted(n for m in modules for n in m.__all__)
    for m in modules:
        for name in m.__all__:
            assert getattr(face, name) is getattr(m, name), name
    # one home per name: the .efg functions are not aliased in the .nfg module any more
    assert not hasattr(nfg, "read_efg") and not hasattr(nfg, "to_pygambit")


def test_efg_fast_line_path_equals_token_parser():
    from lctgames.gambit import efg

    tree = build_tree(lct_model(2), 5.0)
    text = efg_text(tree)
    fast = efg._parse_efg_lines(text)
    assert fast is not None
    # whitespace is not significant: one node split over two lines takes the token parser
    lines = text.splitlines()
    lines[3] = lines[3].replace(" {", "\n{", 1)
    split = "\n".join(lines)
    assert efg._parse_efg_lines(split) is None
    slow = parse_efg(split)
    for key in ("parent", "action", "player", "infoset", "infoset_player", "payoffs"):
        np.testing.assert_array_equal(getattr(fast, key), getattr(slow, key), err_msg=key)
    assert fast.infoset_actions == slow.infoset_actions and fast.title == slow.title


def test_a_tree_without_decisions_reads_and_round_trips():
    # chance and terminal nodes only: no information set (this raised IndexError before)
    text = """EFG 2 R "lottery" { "1" "2" }
c "" 1 "" { "a" 1/4 "b" 3/4 } 1 "entry" { 1, -1 }
t "" 2 "" { 2, 0 }
t "" 3 "" { 0, 4 }
"""
    tree = parse_efg(text)
    assert tree.n_infosets == 0 and tree.infoset.tolist() == [-1, -1, -1]
    np.testing.assert_allclose(tree.edge_prob[1:], [0.25, 0.75])
    np.testing.assert_allclose(tree.payoffs[tree.leaves], [[3, -1], [1, 3]])  # entry + leaf
    again = parse_efg(efg_text(tree))  # the leaves carry the final payoffs
    np.testing.assert_array_equal(again.payoffs[again.leaves], tree.payoffs[tree.leaves])
    np.testing.assert_array_equal(again.infoset, tree.infoset)
