"""Event-log reading, writing, intervals and every validation error (library and CLI)."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.errors import EventDataError
from lctgames.events import EventLog, intervals, read_events, write_events
from lctgames.synth import synthesize

HEADER = "trial,robot,start,resolved,method,cost,opponent,opponent_method,horizon\n"
GOOD = "1,a,0,1,noise,0.5,b,repel,10\n1,a,3,4,repel,0.1,b,noise,10\n1,b,0,2,repel,0.2,a,noise,10\n"


def write(tmp_path, body, header=HEADER, name="events.csv"):
    path = tmp_path / name
    path.write_text(header + body)
    return path


def test_intervals_and_horizon(tmp_path):
    log = read_events(write(tmp_path, GOOD))
    iv = intervals(log)
    np.testing.assert_allclose(iv.active, [1, 1, 2])
    # a: next start 3 - resolved 1 = 2; last conflict of a runs to the horizon: 10 - 4 = 6
    np.testing.assert_allclose(iv.passive, [2, 6, 8])
    assert iv.n_censored == 0


def test_last_event_is_censored_without_horizon(tmp_path):
    body = "1,a,0,1,noise,0.5,b,repel,\n1,a,3,4,repel,0.1,b,noise,\n1,b,0,2,repel,0.2,a,noise,\n"
    iv = intervals(read_events(write(tmp_path, body)))
    assert iv.censored.tolist() == [False, True, True]
    assert iv.passive[0] == 2


def test_unsorted_rows_get_the_right_next_start(tmp_path):
    body = (
        "1,a,3,4,repel,0.1,b,noise,10\n1,b,0,2,repel,0.2,a,noise,10\n1,a,0,1,noise,0.5,b,repel,10\n"
    )
    iv = intervals(read_events(write(tmp_path, body)))
    np.testing.assert_allclose(iv.passive, [6, 8, 2])


@pytest.mark.parametrize("suffix", [".csv", ".jsonl"])
def test_round_trip_is_exact(tmp_path, suffix):
    log = synthesize(robots=4, horizon=300, trials=2, seed=3)
    path = tmp_path / f"ev{suffix}"
    write_events(log, path)
    back = read_events(path)
    for name, col in log.columns.items():
        np.testing.assert_array_equal(back.columns[name], col, err_msg=name)


BAD_CASES = [
    # (header, body, expected fragment, line, field)
    (
        "trial,robot,start,method,cost\n",
        "1,a,0,noise,1\n",
        "missing required column(s) resolved",
        1,
        "resolved",
    ),
    (
        HEADER,
        "1,a,zero,1,noise,0.5,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "not a number: 'zero'",
        2,
        "start",
    ),
    (
        HEADER,
        "1,a,0,nan,noise,0.5,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "finite number",
        2,
        "resolved",
    ),
    (
        HEADER,
        "1,a,0,1,noise,inf,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "finite number",
        2,
        "cost",
    ),
    (
        HEADER,
        "1,a,0,1,noise,-2,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "negative cost",
        2,
        "cost",
    ),
    (
        HEADER,
        "1,a,-1,1,noise,2,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "negative time",
        2,
        "start",
    ),
    (
        HEADER,
        "1,a,5,4,noise,2,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "resolution before start",
        2,
        "resolved",
    ),
    (
        HEADER,
        "1,a,0,3,noise,2,b,repel,10\n1,a,2,4,noise,2,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "before the previous conflict",
        3,
        "start",
    ),
    (
        HEADER,
        "1,a,0,1,noise,2,b,repel,10\n1,a,0,1,noise,2,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "duplicate row",
        3,
        "start",
    ),
    (
        HEADER,
        "1,a,0,1,noise,2,c,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "opponent 'c' is not a robot of trial '1'",
        2,
        "opponent",
    ),
    (
        HEADER,
        "1,a,0,1,noise,2,b,repel,10\n1,b,0,2,repel,0.2,a,noise,20\n",
        "differs within trial",
        3,
        "horizon",
    ),
    (HEADER, "1,a,0,1,,2,b,repel,10\n", "required value is empty", 2, "method"),
    (HEADER, "1,a,0,1,noise\n", "row has 5 fields", 2, None),
    (
        HEADER,
        "1,a,0,12,noise,2,b,repel,10\n1,b,0,2,repel,0.2,a,noise,10\n",
        "resolved after the trial horizon",
        2,
        "horizon",
    ),
]


@pytest.mark.parametrize("header,body,fragment,line,field", BAD_CASES)
def test_validation_errors_name_file_line_and_field(tmp_path, header, body, fragment, line, field):
    path = write(tmp_path, body, header)
    with pytest.raises(EventDataError) as info:
        read_events(path)
    err = info.value
    assert fragment in str(err)
    assert str(path) in str(err) and err.source == str(path)
    assert err.row == line and err.field == field


@pytest.mark.parametrize("header,body,fragment,line,field", BAD_CASES)
def test_validation_errors_through_the_cli(tmp_path, cli, header, body, fragment, line, field):
    path = write(tmp_path, body, header)
    code, out, err = cli("equilibria", path)
    assert code == 2
    assert fragment in err and f"line {line}" in err
    assert "Traceback" not in err and err.count("\n") == 1


def test_jsonl_errors_name_the_line(tmp_path):
    path = tmp_path / "ev.jsonl"
    path.write_text(
        '{"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": "m", '
        '"cost": 0}\n{"trial": 1, "robot": "a", "start": "x", "resolved": 1, '
        '"method": "m", "cost": 0}\n'
    )
    with pytest.raises(EventDataError, match=r"line 2, field 'start': not a number"):
        read_events(path)
    path.write_text('{"trial": 1, "robot": "a"}\n')
    with pytest.raises(EventDataError, match="line 1, field 'start': missing required"):
        read_events(path)
    path.write_text("not json\n")
    with pytest.raises(EventDataError, match="line 1: not valid JSON"):
        read_events(path)


def test_in_memory_errors_name_the_row():
    with pytest.raises(EventDataError, match=r"<events>, row 1, field 'resolved'"):
        EventLog(
            trial=["1", "1"],
            robot=["a", "b"],
            start=[0, 5],
            resolved=[1, 4],
            method=["m", "m"],
            cost=[0, 0],
        )


def test_robot_cannot_be_its_own_opponent():
    with pytest.raises(EventDataError, match="its own opponent"):
        EventLog(
            trial=["1"],
            robot=["a"],
            start=[0],
            resolved=[1],
            method=["m"],
            cost=[0],
            opponent=["a"],
        )


@given(st.integers(2, 6), st.integers(1, 3), st.integers(0, 10_000))
def test_synthetic_logs_always_validate_and_round_trip(robots, trials, seed):
    log = synthesize(robots=robots, trials=trials, horizon=400, seed=seed)
    again = EventLog(**{k: v for k, v in log.columns.items()})
    assert len(again) == len(log)
    iv = intervals(log)
    assert np.all(iv.active >= 0) and np.all(iv.passive >= 0)
    assert iv.n_censored == 0  # the horizon is known
