"""File helpers: input-file checks, JSON reading and JSON-ready data (lctgames.core.io)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.core.io import json_ready, read_json_file, require_file
from lctgames.errors import GameFileError, LctInputError


def test_require_file_names_the_path_and_the_problem(tmp_path):
    f = tmp_path / "m.json"
    f.write_text("{}")
    assert require_file(str(f)) == f
    with pytest.raises(LctInputError, match=r"nope\.json: no such file"):
        require_file(tmp_path / "nope.json")
    with pytest.raises(LctInputError, match="is a directory, expected a model file"):
        require_file(tmp_path, "model file")
    with pytest.raises(GameFileError, match="no such file"):
        require_file(tmp_path / "x.json", "game file", GameFileError)


def test_read_json_file_uses_the_same_checks(tmp_path):
    with pytest.raises(LctInputError, match="is a directory, expected a sweep config"):
        read_json_file(tmp_path, "sweep config")
    bad = tmp_path / "bad.json"
    bad.write_text('{"a": 1,\n "b": }')
    with pytest.raises(LctInputError, match=r"bad\.json, line 2: not valid JSON"):
        read_json_file(bad)


JSONISH = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**40), 2**40)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=5),
    lambda inner: (
        st.lists(inner, max_size=4)
        | st.tuples(inner, inner)
        | st.dictionaries(st.text(max_size=3), inner, max_size=3)
    ),
    max_leaves=12,
)


@given(JSONISH)
def test_json_ready_is_strict_json_with_nan_and_infinities_as_null(x):
    out = json_ready(x)
    text = json.dumps(out, allow_nan=False)  # raises on any NaN or infinity left
    assert json.loads(text) == out

    def same(a, b):  # finite numbers and structure are kept
        if isinstance(a, float) and not math.isfinite(a):
            return b is None
        if isinstance(a, list | tuple):
            return isinstance(b, list) and all(same(u, v) for u, v in zip(a, b, strict=True))
        if isinstance(a, dict):
            return set(b) == {str(k) for k in a} and all(same(v, b[str(k)]) for k, v in a.items())
        return a == b and type(a) is type(b)

    assert same(x, out)


def test_json_ready_converts_numpy_and_names_what_is_not_json():
    out = json_ready({"a": np.array([[1.5, np.nan]]), "n": np.int32(3), "b": np.bool_(True)})
    assert out == {"a": [[1.5, None]], "n": 3, "b": True}
    assert type(out["n"]) is int and type(out["b"]) is bool
    with pytest.raises(TypeError, match=r"result\.cells\[1\]: object is not JSON data"):
        json_ready({"cells": [1, object()]}, "result")
