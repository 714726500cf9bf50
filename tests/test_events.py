"""Event-log reading, writing, intervals and every validation error (library and CLI)."""

import csv
import io

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from lctgames.errors import EventDataError
from lctgames.events import (
    EventLog,
    intervals,
    read_csv_reference,
    read_events,
    reciprocal_pairs,
    with_horizon,
    write_events,
)
from lctgames.events.ei import cell_stats
from lctgames.events.synth import synthesize
from lctgames.events.timeline import passive_times
from lctgames.games.lct import lct_games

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


# ---------------------------------------------------------------------------------------
# Consistency of the two rows of one conflict, group size, horizon (issue 10, item 3)

PAIR_HEADER = "trial,robot,start,resolved,method,cost,opponent,opponent_method,horizon,group_size\n"


def read_err(path) -> EventDataError:
    with pytest.raises(EventDataError) as info:
        read_events(path)
    return info.value


def test_both_rows_of_a_conflict_must_agree_on_the_methods(tmp_path):
    # a's row says b used repel; b's own row of that conflict says noise
    body = "1,a,0,2,noise,0,b,repel,10,2\n1,b,1,3,noise,0,a,noise,10,2\n"
    err = read_err(write(tmp_path, body, PAIR_HEADER))
    assert err.row == 2 and err.field == "opponent_method"
    assert "'repel' contradicts the opponent's own row" in str(err) and "(line 3)" in str(err)
    assert "robot 'b' used 'noise'" in str(err)


def test_rows_that_do_not_overlap_are_different_conflicts(tmp_path):
    # b's conflict with a starts when a's ends: two conflicts, no contradiction
    body = (
        "1,a,0,2,noise,0,b,repel,10,2\n1,b,2,3,noise,0,a,noise,10,2\n"
        "1,b,0,1.5,repel,0,a,noise,10,2\n"
    )
    log = read_events(write(tmp_path, body, PAIR_HEADER))
    assert len(log) == 3


def test_instantaneous_conflicts_pair_by_their_start(tmp_path):
    body = "1,a,4,4,noise,0,b,repel,10,\n1,b,4,4,noise,0,a,noise,10,\n"
    err = read_err(write(tmp_path, body, PAIR_HEADER))
    assert err.field == "opponent_method" and err.row == 2


def test_a_contradiction_is_found_wherever_the_rows_are(tmp_path):
    rng = np.random.default_rng(5)
    rows = [f"1,r{k % 3},{10 * (k // 3)},{10 * (k // 3) + 1},noise,0,,,100,3\n" for k in range(30)]
    rows.append("1,r0,200,205,noise,0,r1,aggr,300,3\n")
    rows.append("1,r1,204,206,aggr,0,r0,repel,300,3\n")  # r0 used noise
    rows = [r.replace(",100,3", ",300,3") for r in rows]
    order = rng.permutation(len(rows))
    text = "".join(rows[k] for k in order)
    err = read_err(write(tmp_path, text, PAIR_HEADER))
    assert err.field == "opponent_method"
    assert err.row == 2 + int(np.flatnonzero(order == len(rows) - 1)[0])


def test_group_size_is_at_least_the_robots_seen(tmp_path):
    body = "1,a,0,1,noise,0,b,noise,10,2\n1,b,0,1,noise,0,a,noise,10,2\n1,c,3,4,noise,0,,,10,2\n"
    err = read_err(write(tmp_path, body, PAIR_HEADER))
    assert err.field == "group_size" and err.row == 2
    assert "less than the 3 robots with rows in trial '1' ('a', 'b', 'c')" in str(err)
    # a robot without conflicts has no row: a larger group is fine
    log = read_events(write(tmp_path, body.replace(",2\n", ",5\n"), PAIR_HEADER))
    assert log.group_size.tolist() == [5, 5, 5]


def test_group_size_known_in_some_trials_only(tmp_path):
    # trial 2 leaves group_size empty: unknown there, never too small (this raised an
    # IndexError when another trial gave the column)
    body = "1,a,0,1,noise,0,,,10,3\n2,a,0,1,noise,0,,,10,\n2,b,0,1,noise,0,,,10,\n"
    log = read_events(write(tmp_path, body, PAIR_HEADER))
    assert log.group_size.tolist() == [3, 0, 0]
    # and a known group_size that is too small is still reported, with its trial
    body = "1,a,0,1,noise,0,,,10,\n2,a,0,1,noise,0,,,10,1\n2,b,0,1,noise,0,,,10,1\n"
    err = read_err(write(tmp_path, body, PAIR_HEADER))
    assert err.field == "group_size" and err.row == 3
    assert "less than the 2 robots with rows in trial '2'" in str(err)


def test_horizon_acts_as_a_horizon_column(tmp_path):
    body = "1,a,0,1,noise,0.5,b,repel,,\n1,a,3,4,repel,0.1,b,noise,,\n1,b,0,2,repel,0.2,a,noise,,\n"
    bare = read_events(write(tmp_path, body, PAIR_HEADER))
    assert intervals(bare).n_censored == 2
    given = with_horizon(bare, 10)
    column = read_events(write(tmp_path, body.replace(",,\n", ",10,\n"), PAIR_HEADER, "h.csv"))
    for a, b in ((intervals(given), intervals(column)),):
        np.testing.assert_array_equal(a.passive, b.passive)
        assert a.n_censored == 0
    assert intervals(bare).n_censored == 2  # the original is unchanged
    for w in (1.0, 0.3):
        c1, c2 = cell_stats(given, w), cell_stats(column, w)
        assert c1.horizon == c2.horizon == 10
        for name in ("count", "censored", "mean_passive", "ei_ratio"):
            np.testing.assert_array_equal(getattr(c1, name), getattr(c2, name), err_msg=name)
    with pytest.raises(EventDataError) as info:
        with_horizon(bare, 3.5)
    err = info.value
    assert err.row == 3 and err.field == "resolved" and "--horizon 3.5" in str(err)


def test_reference_reader_and_fast_reader_agree_on_unusual_but_valid_files(tmp_path):
    body = (
        '1,"Robot ""Ä""",0,1,noise,0.5,b,repel,10,2,x\r\n'
        '1,b,0,2,repel,0.2,"Robot ""Ä""",noise,10,2,"extra, quoted\r\nwith a newline"\r\n'
        "\r\n"
        " 1 , b ,3, 4 ,noise, 0 ,,,10,2,\r\n"
    )
    path = tmp_path / "odd.csv"
    path.write_bytes(b"\xef\xbb\xbf" + (PAIR_HEADER.strip() + ",note\r\n" + body).encode())
    log = read_events(path)
    ref = read_csv_reference(path.read_bytes(), str(path))
    for name, col in ref.columns.items():
        np.testing.assert_array_equal(log.columns[name], col, err_msg=name)
    assert set(log.robot.tolist()) == {'Robot "Ä"', "b"}
    # line 6: the header, a row, a row whose quoted field spans two lines, a blank line
    with pytest.raises(EventDataError, match=r"line 6, field 'opponent'"):
        header = PAIR_HEADER.strip() + ",note\r\n"
        read_events(write(tmp_path, body.replace(",,,10", ",zz,,10"), header))


def test_not_utf8_names_the_line(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_bytes((HEADER + GOOD).encode() + b"1,\xff,0,1,noise,0,,,10\n")
    err = read_err(path)
    assert err.row == 5 and "not UTF-8" in str(err)
    path.write_bytes((HEADER.rstrip("\n") + ",x\n").encode() + b"1,a,0,1,noise,0,,,10,\xfe\n")
    assert read_err(path).row == 2


@pytest.mark.parametrize(
    "text,fragment",
    [
        (
            '{"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": "m", "cost": 0}'
            '{"trial": 1, "robot": "b", "start": 0, "resolved": 1, "method": "m", "cost": 0}\n',
            "line 1: not valid JSON",
        ),
        (
            '{"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": "m", "cost": NaN}\n',
            "line 1, field 'cost': must be a finite number",
        ),
        (
            '{"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": "m", "cost": true}\n',
            "line 1, field 'cost': not a number",
        ),
    ],
)
def test_jsonl_fast_path_never_accepts_what_the_reference_rejects(tmp_path, text, fragment):
    path = tmp_path / "ev.jsonl"
    path.write_text(text)
    assert fragment in str(read_err(path))


def test_jsonl_unusual_but_valid(tmp_path):
    rows = [
        {"trial": 1, "robot": "a\u2028b", "start": 0, "resolved": 1.5, "method": "m", "cost": 0},
        {
            "trial": 1.0,
            "robot": "c",
            "start": "2",
            "resolved": 3,
            "method": "m",
            "cost": 0,
            "opponent": None,
            "extra": {"nested": [1]},
        },
    ]
    import json

    path = tmp_path / "ev.jsonl"
    path.write_bytes(b"\xef\xbb\xbf" + "\r\n\n".join(json.dumps(r) for r in rows).encode())
    log = read_events(path)
    assert log.trial.tolist() == ["1", "1"] and log.robot.tolist() == ["a\u2028b", "c"]
    assert log.start.tolist() == [0.0, 2.0]


# -- random logs: both rows of every conflict, in any order and dialect -----------------

METHODS = ("noise", "repel", "aggr")


@st.composite
def paired_logs(draw):
    """Rows (dicts) of a valid log: conflicts of random pairs, both rows or one."""
    rows = []
    for t in range(draw(st.integers(1, 2))):
        n_rob = draw(st.integers(2, 4))
        k_max = draw(st.integers(1, 6))
        horizon = 10.0 * k_max + draw(st.floats(0, 5))
        for k in range(k_max):
            a, b = draw(st.permutations(range(n_rob)))[:2]
            start = 10.0 * k + draw(st.floats(0, 4))
            ma, mb = draw(st.sampled_from(METHODS)), draw(st.sampled_from(METHODS))
            both = draw(st.booleans())
            for r, o, m, om in ((a, b, ma, mb), (b, a, mb, ma))[: 2 if both else 1]:
                rows.append(
                    {
                        "trial": f"t{t}",
                        "robot": f"r{r}",
                        "start": start,
                        "resolved": start + draw(st.floats(0, 5)),
                        "method": m,
                        "cost": draw(st.floats(0, 3)),
                        "opponent": f"r{o}" if both else "",
                        "opponent_method": om,
                        "horizon": horizon,
                        "group_size": n_rob,
                    }
                )
    return rows


def csv_text(rows, crlf=False, quote=False):
    buf = io.StringIO()
    quoting = csv.QUOTE_ALL if quote else csv.QUOTE_MINIMAL
    w = csv.writer(buf, lineterminator="\r\n" if crlf else "\n", quoting=quoting)
    cols = PAIR_HEADER.strip().split(",")
    w.writerow(cols)
    for r in rows:
        w.writerow([repr(r[c]) if isinstance(r[c], float) else r[c] for c in cols])
    return buf.getvalue()


def game_of(log):
    cells = cell_stats(log, weight=0.3)
    return cells.count, lct_games(cells).payoff.A if not cells.empty_cells() else None


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    paired_logs(), st.randoms(use_true_random=False), st.booleans(), st.booleans(), st.booleans()
)
def test_any_row_order_and_dialect_builds_the_same_game(tmp_path, rows, rnd, crlf, bom, quote):
    base = tmp_path / "base.csv"
    base.write_text(csv_text(rows))
    shuffled = list(rows)
    rnd.shuffle(shuffled)
    other = tmp_path / "other.csv"
    other.write_bytes((b"\xef\xbb\xbf" if bom else b"") + csv_text(shuffled, crlf, quote).encode())
    a, b = read_events(base), read_events(other)
    count_a, game_a = game_of(a)
    count_b, game_b = game_of(b)
    np.testing.assert_array_equal(count_a, count_b)
    if game_a is not None:
        np.testing.assert_allclose(game_a, game_b, rtol=1e-12)
    np.testing.assert_array_equal(intervals(a).passive[a.order], intervals(b).passive[b.order])
    # the fast reader and the reference reader give the same log
    ref = read_csv_reference(other.read_bytes(), str(other))
    for name, col in ref.columns.items():
        np.testing.assert_array_equal(b.columns[name], col, err_msg=name)


CORRUPTIONS = {
    "trial": lambda r, rnd: "",
    "robot": lambda r, rnd: "",
    "start": lambda r, rnd: rnd.choice(["abc", "nan", "-1", "1e999", ""]),
    "resolved": lambda r, rnd: rnd.choice(["x1", "inf", ""]),
    "method": lambda r, rnd: " ",
    "cost": lambda r, rnd: rnd.choice(["-0.5", "NaN", "cheap"]),
    "opponent": lambda r, rnd: "nobody",
    "opponent_method": lambda r, rnd: next(m for m in METHODS if m != r["opponent_method"]),
    # 1e-3 is a corruption only for a row resolved after it (a lone row resolved at 0
    # may have that horizon: hypothesis found one)
    "horizon": lambda r, rnd: rnd.choice(["0", "-3", "zz"] + ["1e-3"] * (r["resolved"] > 1e-3)),
    "group_size": lambda r, rnd: rnd.choice(["2.5", "1", "-1", "many"]),
}


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    paired_logs(),
    st.sampled_from(sorted(CORRUPTIONS)),
    st.randoms(use_true_random=False),
    st.booleans(),
)
def test_a_single_corrupted_field_is_rejected_with_that_field_named(
    tmp_path, rows, field, rnd, jsonl
):
    k = rnd.randrange(len(rows))
    row = rows[k]
    if field in ("opponent", "opponent_method"):
        assume(row["opponent"] != "")  # a row naming its opponent, whose row exists
    if field == "group_size":
        assume(row["group_size"] > 1)
    bad = dict(row, **{field: CORRUPTIONS[field](row, rnd)})
    if field == "group_size" and bad[field] == "1":
        robots = {r["robot"] for r in rows if r["trial"] == row["trial"]}
        assume(len(robots) > 1)
        for r in rows:  # the whole trial says 1 (constant), fewer than its robots
            if r["trial"] == row["trial"]:
                r["group_size"] = 1
        bad["group_size"] = 1
    rows = rows[:k] + [bad] + rows[k + 1 :]
    if jsonl:
        import json

        def value(r, c):
            v = r[c]
            if isinstance(v, str) and c in ("start", "resolved", "cost", "horizon", "group_size"):
                try:
                    return float(v) if v.strip() and abs(float(v)) != float("inf") else v
                except ValueError:
                    return v
            return v

        path = tmp_path / "bad.jsonl"
        path.write_text("".join(json.dumps({c: value(r, c) for c in r}) + "\n" for r in rows))
        line = k + 1
    else:
        path = tmp_path / "bad.csv"
        path.write_text(csv_text(rows))
        line = k + 2
    before = path.read_bytes()
    err = read_err(path)
    assert err.field == field, str(err)
    assert path.read_bytes() == before
    if field not in ("horizon", "group_size"):  # a per-trial value may be reported elsewhere
        assert err.row == line, str(err)


@given(paired_logs(), st.randoms(use_true_random=False))
def test_reciprocal_pairs_match_a_slow_reference(rows, rnd):
    rnd.shuffle(rows)
    names = sorted({r["robot"] for r in rows} | {r["opponent"] for r in rows} - {""})
    trials = sorted({r["trial"] for r in rows})
    tc = np.array([trials.index(r["trial"]) for r in rows])
    rc = np.array([names.index(r["robot"]) for r in rows])
    oc = np.array([names.index(r["opponent"]) if r["opponent"] else -1 for r in rows])
    s = np.array([r["start"] for r in rows])
    e = np.array([r["resolved"] for r in rows])
    i, j = reciprocal_pairs(tc, rc, oc, s, e)
    fast = {frozenset(p) for p in zip(i.tolist(), j.tolist(), strict=True)}
    slow = set()
    for a in range(len(rows)):
        for b in range(a + 1, len(rows)):
            if tc[a] == tc[b] and oc[a] == rc[b] and oc[b] == rc[a] and oc[a] >= 0:
                if (s[b] < e[a] and s[a] < e[b]) or s[a] == s[b]:
                    slow.add(frozenset((a, b)))
    assert fast == slow


EXTRA = HEADER.replace("\n", ",note\n") + GOOD.replace("\n", ",\u00e9t\u00e9\n")
ONE_JSON = '{"trial": 1, "robot": "a", "start": 0, "resolved": 1, "method": "m", "cost": 0}\n'


@pytest.mark.parametrize(
    "name,data",
    [
        ("plain.csv", (HEADER + GOOD).encode()),
        ("bom-crlf.csv", b"\xef\xbb\xbf" + (HEADER + GOOD).replace("\n", "\r\n").encode()),
        ("quoted.csv", (HEADER + GOOD.replace("noise", '"noise"')).encode()),
        ("extra.csv", EXTRA.encode()),
        ("plain.jsonl", ONE_JSON.encode()),
    ],
)
def test_ordinary_files_take_the_fast_path(tmp_path, monkeypatch, name, data):
    import lctgames.events.readers as ev

    def refuse(*args):
        raise AssertionError("the reference reader was used")

    monkeypatch.setattr(ev, "read_csv_reference", refuse)
    monkeypatch.setattr(ev, "read_jsonl_reference", refuse)
    path = tmp_path / name
    path.write_bytes(data)
    assert len(read_events(path)) >= 1


@pytest.mark.parametrize("name", ["empty.csv", "empty.jsonl"])
def test_a_file_with_no_rows_is_an_empty_log(tmp_path, name):
    # the header alone (CSV) or blank lines (JSON Lines): no rows, every accessor works
    path = write(tmp_path, "", HEADER if name.endswith(".csv") else "\n\n", name)
    log = read_events(path)
    assert len(log) == 0 and log.trials == () and log.methods == ()
    assert log.lines.tolist() == [] and log.order.tolist() == []
    assert intervals(with_horizon(log, 5.0)).passive.tolist() == []
    assert len(log.select(np.zeros(0, dtype=bool))) == 0


def test_select_keeps_only_the_labels_its_rows_use(tmp_path):
    log = read_events(write(tmp_path, GOOD))
    sub = log.select(log.method == "repel")
    assert sub.methods == ("noise", "repel")  # own repel, opponents noise
    assert sub.codes("method")[1].tolist() == ["repel"]
    assert sub.lines.tolist() == [3, 4]
    assert not log.select(np.zeros(3, dtype=bool)).has("opponent")


@given(paired_logs(), st.randoms(use_true_random=False), st.booleans())
def test_intervals_match_a_slow_reference(rows, rnd, horizon_known):
    rnd.shuffle(rows)
    for r in rows:
        r["opponent"] = ""
        if not horizon_known:
            r["horizon"] = float("nan")
    cols = {c: [r[c] for r in rows] for c in rows[0]}
    log = EventLog(**cols)
    fast = intervals(log)
    # the general path (used after with_horizon) must agree with the validation's
    trial, robot = log.codes("trial")[0], log.codes("robot")[0]
    again = passive_times(trial, robot, log.order, log.start, log.resolved, log.horizon)
    np.testing.assert_array_equal(fast.passive, again)
    for i, r in enumerate(rows):
        mine = [q for q in rows if (q["trial"], q["robot"]) == (r["trial"], r["robot"])]
        later = [q["start"] for q in mine if q["start"] > r["start"]]
        expected = (min(later) if later else r["horizon"]) - r["resolved"]
        np.testing.assert_equal(fast.passive[i], expected)
        assert fast.active[i] == r["resolved"] - r["start"]
