import json

import numpy as np
import pytest

from lctgames.errors import GameFileError, LctInputError
from lctgames.games import MatrixGame, game_from_dict, load_game, save_game


def test_symmetric_game_has_transposed_B_and_labels():
    g = MatrixGame.symmetric([[1, 2], [3, 4]], ["a", "b"])
    assert g.is_symmetric
    np.testing.assert_array_equal(g.B, [[1, 3], [2, 4]])
    assert g.methods == g.col_methods == ("a", "b")


def test_nashpy_conversion_is_not_zero_sum():
    g = MatrixGame.symmetric([[1, 2], [3, 4]])
    ng = g.to_nashpy()
    np.testing.assert_array_equal(ng.payoff_matrices[1], g.A.T)


@pytest.mark.parametrize(
    "A,B,msg",
    [
        ([[1, 2, 3]], None, "square"),
        ([[1, np.nan], [0, 1]], None, "finite"),
        ([[1, 2], [3, 4]], [[1, 2]], "same shape"),
        ([1, 2], None, "2-D"),
    ],
)
def test_bad_matrices_are_rejected(A, B, msg):
    with pytest.raises(LctInputError, match=msg):
        MatrixGame(A, B)


def test_labels_must_match_and_be_unique():
    with pytest.raises(LctInputError, match="2 labels"):
        MatrixGame.symmetric(np.eye(3), ["a", "b"])
    with pytest.raises(LctInputError, match="unique"):
        MatrixGame.symmetric(np.eye(2), ["a", "a"])
    with pytest.raises(LctInputError, match="permutation"):
        MatrixGame.symmetric(np.eye(2)).permuted([0, 0])


def test_json_round_trip_keeps_labels_and_asymmetry(tmp_path):
    g = MatrixGame([[1, 2], [3, 4]], [[0, 1], [1, 0]], ["x", "y"], name="g")
    path = tmp_path / "g.json"
    save_game(g, path)
    h = load_game(path)
    assert h.methods == ("x", "y") and not h.is_symmetric
    np.testing.assert_array_equal(h.B, g.B)
    sym = MatrixGame.symmetric([[1, 2], [3, 4]], ["x", "y"])
    assert "B" not in sym.to_dict()


def test_game_file_without_B_is_symmetric(tmp_path):
    path = tmp_path / "g.json"
    path.write_text(json.dumps({"methods": ["h", "d"], "A": [[-0.5, 2], [0, 1]]}))
    g = load_game(path)
    assert g.is_symmetric and g.methods == ("h", "d")


@pytest.mark.parametrize(
    "content,msg",
    [
        ("{not json", "line 1: not valid JSON"),
        ('{"methods": ["a"]}', "missing field 'A'"),
        ('{"A": [[1, "x"], [0, 1]]}', "field 'A' row 0 column 1"),
        ('{"A": [[1, 2], [0]]}', "row 1 has 1 entries"),
        ('{"A": [[1, 0], [0, 1]], "methods": ["a"]}', "field 'methods' has 1 label"),
        ("[1, 2]", "JSON object"),
    ],
)
def test_game_file_errors_name_file_and_field(tmp_path, content, msg):
    path = tmp_path / "bad.json"
    path.write_text(content)
    with pytest.raises(GameFileError, match=msg) as info:
        load_game(path)
    assert str(path) in str(info.value)


def test_permuted_reorders_both_players():
    g = MatrixGame.symmetric([[1, 2, 3], [4, 5, 6], [7, 8, 9]], ["a", "b", "c"])
    h = g.permuted([2, 0, 1])
    assert h.methods == ("c", "a", "b")
    assert h.A[0, 1] == g.A[2, 0]
    assert h.is_symmetric


def test_game_from_dict_keeps_extra_fields_in_meta():
    g = game_from_dict({"A": [[1]], "lct": {"horizon": 3}})
    assert g.meta["lct"]["horizon"] == 3
