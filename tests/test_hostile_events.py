"""Hostile event logs (issues 24 and 28): nesting pyarrow would crash on, huge integers,
identifiers that are no text, and fields of any length.

Every case gets one line naming the file, the line and the field, never a traceback or a
crash, and the same answer whichever reader (pyarrow's fast path or the reference) runs.
"""

import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.errors import EventDataError
from lctgames.events import read_csv_reference, read_events, read_jsonl_reference, write_events
from lctgames.events.synth import synthesize


def nested(depth: int) -> str:
    return "[" * depth + "]" * depth


def test_a_deeply_nested_extra_field_never_reaches_pyarrow(tmp_path, fresh_cli):
    """Issue 28: pyarrow's JSON reader crashed the process (SIGSEGV) on a valid line whose
    extra field nests 30 000 levels; ``build`` then left a hidden temporary file."""
    log = synthesize(robots=4, trials=2, horizon=300, seed=1)
    good = tmp_path / "log.jsonl"
    write_events(log, good)
    lines = good.read_text().splitlines()
    lines[5] = lines[5][:-1] + ', "x": ' + nested(30_000) + "}"
    bad = tmp_path / "deep.jsonl"
    bad.write_text("\n".join(lines) + "\n")
    code, out, err = fresh_cli("build", bad, "--out", tmp_path / "x.json")
    assert code == 2 and "deep.jsonl, line 6: arrays or objects nested 30001" in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["deep.jsonl", "log.jsonl"]
    # within the bound, the extra field is ignored as documented, on both paths
    lines[5] = lines[5][: lines[5].index(', "x"')] + ', "x": ' + nested(200) + "}"
    ok = tmp_path / "ok.jsonl"
    ok.write_text("\n".join(lines) + "\n")
    assert read_events(ok).start.tolist() == read_events(good).start.tolist()
    ref = read_jsonl_reference(ok.read_bytes(), str(ok))
    assert ref.start.tolist() == read_events(good).start.tolist()


def test_an_integer_too_large_for_a_float_in_an_event_log(tmp_path):
    path = tmp_path / "e.jsonl"
    row = '{"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": "m", "cost": 1'
    path.write_text(row + "0" * 400 + "}\n")
    with pytest.raises(EventDataError, match=r"e.jsonl, line 1, field 'cost': must be at most"):
        read_events(path)


NOT_LABELS = [["a"], {"a": 1}, True, False, None]


@pytest.mark.parametrize("value", NOT_LABELS, ids=repr)
@pytest.mark.parametrize("column", ["trial", "robot", "method", "opponent", "state"])
def test_json_values_that_are_no_label_are_refused_on_both_paths(tmp_path, value, column):
    row = {"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": "m", "cost": 0}
    row[column] = value
    path = tmp_path / "e.jsonl"
    path.write_text(json.dumps(row) + "\n")
    if value is None and column in ("opponent", "state"):  # null: unknown, as documented
        assert len(read_events(path)) == 1
        return
    expect = "required value is empty" if value is None else "must be a string"
    for read in (lambda: read_events(path), lambda: read_jsonl_reference(path.read_bytes(), "e")):
        with pytest.raises(EventDataError, match=rf"field '{column}': {expect}"):
            read()


@given(st.sampled_from(["\x00", "\n", "\r", "\t", "\x1b", "\x7f", "\x85"]), st.booleans())
def test_control_characters_in_a_label_are_refused_on_both_paths(char, jsonl):

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / ("e.jsonl" if jsonl else "e.csv")
        label = f"re{char}pel"
        if jsonl:
            row = {"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": label, "cost": 0}
            path.write_text(json.dumps(row) + "\n")
            ref = read_jsonl_reference
        else:
            quoted = '"' + label + '"'
            path.write_text(f"trial,robot,start,resolved,method,cost\n1,a,0,1,{quoted},0\n")
            ref = read_csv_reference
        with pytest.raises(EventDataError, match="field 'method': must not hold control") as a:
            read_events(path)
        with pytest.raises(EventDataError, match="field 'method': must not hold control") as b:
            ref(path.read_bytes(), str(path))
        assert str(a.value) == str(b.value)


# -- CSV fields of any length: the same acceptance on both paths ------------------------


@given(st.sampled_from([100, 131_072, 131_073, 200_000]), st.sampled_from(["extra", "state"]))
def test_long_csv_fields_are_read_alike_by_both_readers(size, column):
    """Issue 28: the fast reader took a 200 000-character field the reference refused
    (the csv module's 131 072-character limit), and the line lookup of an error then
    raised ``_csv.Error`` as a traceback."""

    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "e.csv"
        head = "trial,robot,start,resolved,method,cost,opponent," + column
        rows = [f"1,a,{2 * k},{2 * k + 1},m,0,b," + ("x" * size if k == 1 else "y") for k in (0, 1)]
        rows += ["1,b,0,1,m,0,,z", "1,b,3,4,m,-1,,w"]  # the last: a negative cost
        path.write_text(head + "\n" + "\n".join(rows[:3]) + "\n")
        fast, ref = read_events(path), read_csv_reference(path.read_bytes(), str(path))
        assert fast.start.tolist() == ref.start.tolist()
        if column == "state":
            assert fast.state.tolist() == ref.state.tolist()
            assert len(fast.state[1]) == size
        # an error on such a file names its line, whichever reader finds it
        path.write_text(head + "\n" + "\n".join(rows) + "\n")
        with pytest.raises(EventDataError) as a:
            read_events(path)
        with pytest.raises(EventDataError) as b:
            read_csv_reference(path.read_bytes(), str(path))
        assert str(a.value) == str(b.value) and "line 5, field 'cost'" in str(a.value)
