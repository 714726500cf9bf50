"""Hostile input files (issues 24 and 28): nesting, huge integers, labels that are no text,
fields of any length, the locale, and where each error says it is.

Every case gets one line naming the file (and the line or field), never a traceback or a
crash, and the same answer whichever reader (fast or reference) runs.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.core.io import MAX_JSON_DEPTH, JSONTextError, json_too_deep, parse_json
from lctgames.core.validation import check_label
from lctgames.errors import GameFileError, LctInputError
from lctgames.extensive.cycle_model import load_model
from lctgames.games.matrix import load_game

# -- nesting: bounded before any parser sees it ----------------------------------------


def nested(depth: int, inner: str = "1") -> str:
    return "[" * depth + inner + "]" * depth


@given(st.integers(0, 3 * MAX_JSON_DEPTH), st.booleans())
def test_json_nesting_is_bounded_exactly_and_strings_do_not_count(depth, in_string):
    text = json.dumps({"x": "[" * depth}) if in_string else nested(depth)
    deep = json_too_deep(text)
    if in_string or depth <= MAX_JSON_DEPTH:
        assert deep is None
        assert parse_json(text) == json.loads(text)
    else:
        assert deep == (depth, 1)
        with pytest.raises(JSONTextError, match=f"nested {depth} levels deep"):
            parse_json(text)


def test_a_slow_reference_agrees_on_the_depth():
    rng = np.random.default_rng(3)
    for _ in range(200):
        parts, depth, deepest = [], 0, 0
        for _ in range(rng.integers(1, 400)):
            r = rng.random()
            if r < 0.45:
                parts.append("[")
                depth += 1
                deepest = max(deepest, depth)
            elif r < 0.8 and depth:
                parts.append("]")
                depth -= 1
            else:
                parts.append('"[\\"{"')  # brackets and an escaped quote inside a string
        text = "".join(parts)
        got = json_too_deep(text, limit=20)
        assert (got is None) == (deepest <= 20) and (got is None or got[0] == deepest)


DEEP = 100_000  # issue 24: a file of 10^5 brackets gave a RecursionError


@pytest.mark.parametrize("what", ["game", "model"])
def test_a_deeply_nested_file_is_one_clean_line(tmp_path, what):
    path = tmp_path / f"{what}.json"
    path.write_text('{"methods": ["a"], "A": ' + nested(DEEP) + "}")
    read = load_game if what == "game" else load_model
    with pytest.raises(LctInputError, match=rf"{what}.json, line 1: .*nested {DEEP + 1} levels"):
        read(path)


# -- numbers beyond what a float or Python's int conversion holds ---------------------


@pytest.mark.parametrize("digits", [400, 5000])
def test_an_integer_too_large_for_a_float_in_a_game_file(tmp_path, digits):
    path = tmp_path / "g.json"
    path.write_text('{"A": [[1' + "0" * digits + ", 1], [2, 3]]}")
    with pytest.raises(GameFileError, match="g.json") as info:
        load_game(path)
    assert "digits" in str(info.value) and "\n" not in str(info.value)


# -- labels: text only, printable --------------------------------------------------------


@pytest.mark.parametrize(
    ("methods", "message"),
    [
        ('"ab"', "field 'methods' must be a list of labels, got 'ab'"),
        ('["a", true]', r"field 'methods\[1\]' must be a string, got true"),
        ('["a", ["b"]]', r"field 'methods\[1\]' must be a string, got a list"),
        ('["a", null]', r"field 'methods\[1\]' must be a string, got null"),
        ('["a", {"b": 1}]', r"field 'methods\[1\]' must be a string, got an object"),
        ('["a", "b\\u0000"]', r"field 'methods\[1\]' must not hold control characters"),
        ('["a", "b\\nc"]', r"field 'methods\[1\]' must not hold control characters"),
        ('["a", "b", "c"]', "field 'methods' has 3 label.s. but field 'A' has 2 rows"),
    ],
)
def test_game_file_labels_are_text_and_errors_name_the_field(tmp_path, methods, message):
    path = tmp_path / "g.json"
    path.write_text('{"methods": ' + methods + ', "A": [[1, 2], [3, 4]]}')
    with pytest.raises(GameFileError, match=message) as info:
        load_game(path)
    assert str(info.value).startswith(f"{path}: ")


def test_model_file_labels_are_text(tmp_path):
    path = tmp_path / "m.json"
    tables = '"active": [[1, 1], [1, 1]], "passive": [[3, 3], [3, 3]], "cost": [[0, 0], [0, 0]]'
    path.write_text('{"methods": ["a", false], ' + tables + "}")
    with pytest.raises(LctInputError, match=r"m.json: field 'methods\[1\]' must be a string"):
        load_model(path)


def test_numbers_remain_labels_as_before():
    assert [check_label("x", v) for v in (7, 7.0, 1.5, np.int64(3), " a ")] == [
        "7",
        "7",
        "1.5",
        "3",
        " a ",
    ]


# -- the locale: every text file is UTF-8 -----------------------------------------------

ASCII_LOCALE = {"LC_ALL": "C", "LANG": "C", "PYTHONUTF8": "0", "PYTHONCOERCECLOCALE": "0"}


def test_files_are_read_as_utf8_whatever_the_locale(tmp_path, fresh_cli):
    """Issue 28: under ``LANG=C`` a valid UTF-8 ``.nfg`` was refused ("cannot decode as
    UTF-8"): read in the locale's encoding although written as UTF-8."""
    game = tmp_path / "u.json"
    game.write_text(
        json.dumps({"methods": ["ñoise", "répel"], "A": [[1, 2], [3, 0]]}), encoding="utf-8"
    )
    code, out, err = fresh_cli("export", game, "--nfg", tmp_path / "u.nfg", env=ASCII_LOCALE)
    assert code == 0, err
    for path in (game, tmp_path / "u.nfg"):
        code, out, err = fresh_cli("equilibria", path, "--json", env=ASCII_LOCALE)
        assert code == 0, err
        assert json.loads(out)["methods"] == ["ñoise", "répel"]
    model = tmp_path / "m.json"
    tables = '"active": [[1, 1], [1, 1]], "passive": [[3, 3], [3, 3]], "cost": [[0, 0], [0, 0]]'
    model.write_text('{"methods": ["ä", "ö"], "name": "modèle", ' + tables + "}", "utf-8")
    code, out, err = fresh_cli("tree", model, "--horizon", "8", "--json", env=ASCII_LOCALE)
    assert code == 0, err
    assert json.loads(out)["methods"] == ["ä", "ö"]


def test_the_locale_check_runs_in_an_ascii_locale():
    """The environment above really gives an ASCII locale (else the test would not test)."""
    p = subprocess.run(
        [sys.executable, "-c", "import locale; print(locale.getpreferredencoding(False))"],
        capture_output=True,
        text=True,
        env={**os.environ, **ASCII_LOCALE},
    )
    assert p.stdout.strip().upper() in ("ANSI_X3.4-1968", "ASCII", "US-ASCII")
