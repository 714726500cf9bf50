"""Real logs whose two robots disagree about a conflict (issue 24, "Real logs").

Robots that join conflicts asynchronously log one robot's conflict overlapping two of the
other's, so one row's ``opponent_method`` contradicts the opponent's own row.  The default
refuses such a log with a message naming ``--on-inconsistent``; the policies ``drop``,
``own`` and ``opponent`` read it, the same way in the library and on every command that
reads an event log, and the rows found are counted.
"""

import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.errors import EventDataError, LctInputError
from lctgames.events import EventLog, cell_stats, read_csv_reference, read_events, write_events
from lctgames.events.checks import INCONSISTENT_POLICIES

HEADER = "trial,robot,start,resolved,method,cost,opponent,opponent_method,horizon\n"
# a's conflicts [0, 5] (noise) and [5, 10] (repel) both overlap b's [3, 7]; b's row says a
# used noise: true of a's first row, false of its second (line 3), so b's row (line 4)
# contradicts; the last two rows are an ordinary conflict both robots agree on.
SPANNING = (
    "1,a,0,5,noise,1,b,repel,100\n"
    "1,a,5,10,repel,1,b,repel,100\n"
    "1,b,3,7,repel,1,a,noise,100\n"
    "1,a,20,25,noise,1,b,noise,100\n"
    "1,b,20,24,noise,1,a,noise,100\n"
)


@pytest.fixture
def spanning(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text(HEADER + SPANNING)
    return path


def test_the_default_refuses_and_says_how_to_read_the_log(spanning):
    with pytest.raises(EventDataError) as info:
        read_events(spanning)
    msg = str(info.value)
    assert "line 4, field 'opponent_method'" in msg and "(line 3)" in msg
    assert "1 row(s) of the log disagree so" in msg and "on_inconsistent=drop|own|opponent" in msg


def test_drop_forgets_the_contradicted_claims_only(spanning):
    log = read_events(spanning, on_inconsistent="drop")
    found = log.inconsistent
    assert found.policy == "drop" and found.rows.tolist() == [2] and found.changed == 1
    assert log.opponent.tolist() == ["b", "b", "", "b", "a"]
    assert log.opponent_method.tolist() == ["repel", "repel", "", "noise", "noise"]
    # the row stays: its own method, times and cost still count
    assert len(log) == 5 and log.method[2] == "repel" and log.cost[2] == 1.0
    assert cell_stats(log).n_uncelled == 1


def test_own_keeps_every_row_as_logged(spanning):
    log = read_events(spanning, on_inconsistent="own")
    assert log.inconsistent.rows.tolist() == [2] and log.inconsistent.changed == 0
    assert log.opponent_method.tolist() == ["repel", "repel", "noise", "noise", "noise"]


def test_opponent_believes_the_opponents_row_that_overlaps_longest(tmp_path, spanning):
    # b's [3, 7] overlaps a's rows for 2 each: a tie, the first row in file order wins,
    # and it agrees (noise): nothing changes
    log = read_events(spanning, on_inconsistent="opponent")
    assert log.inconsistent.rows.tolist() == [2] and log.inconsistent.changed == 0
    assert log.opponent_method[2] == "noise"
    # b's conflict now lies mostly in a's second (repel) conflict: the claim becomes repel
    path = tmp_path / "b.csv"
    path.write_text(HEADER + SPANNING.replace("1,b,3,7,", "1,b,4,9,"))
    log = read_events(path, on_inconsistent="opponent")
    assert log.inconsistent.changed == 1 and log.opponent_method[2] == "repel"
    assert "1 changed" in log.inconsistent.describe()


def test_an_unknown_policy_is_refused(spanning):
    with pytest.raises(LctInputError, match="on_inconsistent must be one of error, drop"):
        read_events(spanning, on_inconsistent="ignore")


def test_a_consistent_log_reads_alike_under_every_policy(tmp_path):
    path = tmp_path / "ok.csv"
    path.write_text(HEADER + SPANNING.replace("1,b,3,7,repel,1,a,noise", "1,b,3,4,repel,1,a,noise"))
    logs = [read_events(path, on_inconsistent=p) for p in INCONSISTENT_POLICIES]
    assert all(log.inconsistent is None for log in logs)
    assert len({json.dumps({k: v.tolist() for k, v in lg.columns.items()}) for lg in logs}) == 1


@st.composite
def asynchronous_logs(draw):
    """Two robots of one trial each logging back-to-back conflicts with the other, their
    boundaries drawn independently (so a conflict of one may overlap two of the other's)."""
    n = draw(st.integers(2, 6))
    cuts_a = sorted(draw(st.sets(st.integers(1, 59), min_size=n - 1, max_size=n - 1)))
    cuts_b = sorted(draw(st.sets(st.integers(1, 59), min_size=n - 1, max_size=n - 1)))
    methods = ("noise", "repel")
    rows = []
    for robot, other, cuts in (("a", "b", cuts_a), ("b", "a", cuts_b)):
        edges = [0, *cuts, 60]
        for k in range(n):
            m = draw(st.sampled_from(methods))
            claim = draw(st.sampled_from(methods))
            rows.append(f"1,{robot},{edges[k]},{edges[k + 1]},{m},0,{other},{claim},100\n")
    return rows


def believed(log, i):
    """Slow reference of the ``opponent`` policy: the method of the opponent's row of the
    same conflict that overlaps row ``i`` longest (the first in file order on a tie)."""
    best = None
    for j in range(len(log)):
        if (log.trial[j], log.robot[j], log.opponent[j]) != (
            log.trial[i],
            log.opponent[i],
            log.robot[i],
        ):
            continue
        s, e = max(log.start[i], log.start[j]), min(log.resolved[i], log.resolved[j])
        if s < e or log.start[i] == log.start[j]:
            if best is None or e - s > best[0]:
                best = (e - s, log.method[j])
    return best[1]


@given(asynchronous_logs(), st.sampled_from(["drop", "own", "opponent"]), st.randoms())
def test_both_readers_apply_a_policy_alike_and_the_result_is_valid(rows, policy, rnd):
    rnd.shuffle(rows)
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "log.csv"
        path.write_text(HEADER + "".join(rows))
        fast = read_events(path, on_inconsistent=policy)
        ref = read_csv_reference(path.read_bytes(), str(path), on_inconsistent=policy)
        assert fast.columns.keys() == ref.columns.keys()
        for name, col in fast.columns.items():
            np.testing.assert_array_equal(col, ref.columns[name])
        if policy == "drop":  # what is left is consistent
            cols = {k: v.tolist() for k, v in fast.columns.items() if k != "group_size"}
            again = EventLog(**cols)
            assert again.inconsistent is None
        if policy == "opponent" and fast.inconsistent is not None:
            raw = read_events(path, on_inconsistent="own")  # the claims as logged
            for i in fast.inconsistent.rows.tolist():
                assert fast.opponent_method[i] == believed(raw, i)
        # the log round-trips through a file under the same policy
        out = Path(d) / "again.csv"
        write_events(fast, out)
        back = read_events(out, on_inconsistent=policy)
        np.testing.assert_array_equal(back.opponent_method, fast.opponent_method)


# -- every command that reads an event log -----------------------------------------------

COMMANDS = [
    ["build", "{log}", "--out", "{tmp}/g.json"],
    ["equilibria", "{log}"],
    ["export", "{log}", "--nfg", "{tmp}/g.nfg"],
    ["tree", "{log}", "--max-nodes", "10"],
    ["check", "{log}", "--agents", "20", "--rounds", "20", "--replicates", "1"],
    ["map", "{log}", "--vary", "rho=0.1,0.2", "--agents", "20", "--rounds", "20"],
]


@pytest.mark.parametrize("argv", COMMANDS, ids=lambda a: a[0])
def test_every_command_takes_the_policy_and_counts_the_rows(tmp_path, cli, argv):
    log = tmp_path / "log.csv"
    log.write_text(HEADER + SPANNING)  # with 'own', every joint cell has a row
    args = [a.format(log=log, tmp=tmp_path) for a in argv]
    code, out, err = cli(*args)
    assert code == 2 and err.count("\n") == 1 and "--on-inconsistent drop|own|opponent" in err
    code, out, err = cli(*args, "--on-inconsistent", "own")
    assert code == 0, err
    assert "note: " in err and "1 row(s) contradict the opponent's own row" in err
    assert "--on-inconsistent own" in err


def test_the_option_is_refused_for_a_game_file(tmp_path, cli, files):
    code, _, err = cli("equilibria", files["game"], "--on-inconsistent", "drop")
    assert code == 2 and "--on-inconsistent applies to event logs" in err
