"""Trajectories to conflict events (``lctgames detect``): the pose-table readers, the laws of
detection, agreement with a slow reference detector, and the command line."""

from __future__ import annotations

import json
import math
import re
from itertools import combinations
from pathlib import Path
from unittest import mock

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import given
from hypothesis import strategies as st

import lctgames.events.detect as detect_module
from lctgames.errors import LctInputError
from lctgames.events import read_events
from lctgames.events.detect import detect_conflicts, parse_cost
from lctgames.events.trajectories import TrajectoryError, pose_table, read_trajectories

COLS = ("trial", "robot", "t", "x", "y", "method", "energy")


def rows_of(trial, robot, ts, xs, ys=None, methods="m", energy=None):
    """Pose rows (dicts) of one robot."""
    n = len(ts)
    ys = [0.0] * n if ys is None else ys
    methods = [methods] * n if isinstance(methods, str) else methods
    energy = list(np.cumsum(np.ones(n))) if energy is None else energy
    return [
        dict(
            trial=trial, robot=robot, t=float(t), x=float(x), y=float(y), method=m, energy=float(e)
        )
        for t, x, y, m, e in zip(ts, xs, ys, methods, energy, strict=True)
    ]


def table(rows, **kw):
    return pose_table(
        trial=[r["trial"] for r in rows],
        robot=[r["robot"] for r in rows],
        t=[r["t"] for r in rows],
        x=[r["x"] for r in rows],
        y=[r["y"] for r in rows],
        method=[r["method"] for r in rows],
        energy=[r["energy"] for r in rows],
        **kw,
    )


def events(detection):
    """The log's rows as comparable tuples, sorted."""
    c = detection.log.columns
    keys = ("trial", "robot", "start", "resolved", "method", "opponent", "opponent_method")
    return sorted(
        tuple(str(c[k][i]) if k not in ("start", "resolved") else float(c[k][i]) for k in keys)
        + (round(float(c["cost"][i]), 9),)
        for i in range(len(detection.log))
    )


def write_table(path, rows, columns=COLS):
    """``rows`` as CSV, JSON Lines or Parquet (by the suffix), in the order given."""
    suffix = path.suffix
    if suffix == ".parquet":
        pq.write_table(pa.table({c: [r[c] for r in rows] for c in columns}), path)
    elif suffix == ".csv":
        cell = {None: ""}
        lines = [",".join(columns)]
        lines += [",".join(cell.get(r[c], str(r[c])) for c in columns) for r in rows]
        path.write_text("\n".join(lines) + "\n")
    else:
        path.write_text("".join(json.dumps({c: r[c] for c in columns}) + "\n" for r in rows))
    return path


# ---------------------------------------------------------------------------------------
# A slow reference detector: the rules of the module docstring, one step and pair at a time


def reference(rows, radius, exit_radius, min_duration=0.0, rule="start", cost="distance"):
    out, opened, short = [], 0, set()
    for trial in sorted({r["trial"] for r in rows}):
        poses: dict[str, list] = {}
        for r in rows:
            if r["trial"] == trial:
                poses.setdefault(r["robot"], []).append(r)
        got, n_open = reference_trial(
            str(trial), poses, radius, exit_radius, min_duration, rule, cost, short
        )
        out += got
        opened += n_open
    return sorted(out), opened, len(short)


def reference_trial(trial, poses, radius, exit_radius, min_duration, rule, cost, short):
    """One trial of :func:`reference`: its rows and how many conflicts stayed open."""
    out, opened = [], 0
    names = sorted(poses)
    times = sorted({r["t"] for p in poses.values() for r in p})

    def state(name, t):
        p = poses[name]
        if t < p[0]["t"] or t > p[-1]["t"]:
            return None
        k = next(k for k in range(len(p)) if p[k]["t"] >= t)
        if p[k]["t"] == t:
            return p[k]["x"], p[k]["y"], p[k]["energy"]
        a, b = p[k - 1], p[k]
        w = (t - a["t"]) / (b["t"] - a["t"])
        return tuple(a[c] + w * (b[c] - a[c]) for c in ("x", "y", "energy"))

    def gap(a, b, s):
        pa_, pb_ = state(a, times[s]), state(b, times[s])
        if pa_ is None or pb_ is None:
            return None
        return math.hypot(pa_[0] - pb_[0], pa_[1] - pb_[1])

    def method(name, S, E):
        p = poses[name]
        if rule == "start":
            m = [r["method"] for r in p if r["t"] <= S][-1]
            later = [r["method"] for r in p if S < r["t"] < E and r["method"]]
            m = m or (later[0] if later else "")
        else:
            total, first = {}, {}
            for k, r in enumerate(p):
                lo = max(r["t"], S)
                hi = min(p[k + 1]["t"] if k + 1 < len(p) else math.inf, E)
                if hi > lo and r["method"]:
                    total[r["method"]] = total.get(r["method"], 0.0) + (hi - lo)
                    first.setdefault(r["method"], lo)
            m = min(total, key=lambda q: (-total[q], first[q]), default="")
        if not m:
            raise LctInputError(f"no method for {name}")
        return m

    def spent(name, s, e):
        if cost == "time":
            return times[e] - times[s]
        if cost == "energy":
            return abs(state(name, times[e])[2] - state(name, times[s])[2])
        pts = [state(name, times[k]) for k in range(s, e + 1)]
        return sum(math.hypot(q[0] - p[0], q[1] - p[1]) for p, q in zip(pts, pts[1:], strict=False))

    busy = dict.fromkeys(names, 0)
    for s in range(len(times)):
        near = []
        for a, b in combinations(names, 2):
            d = gap(a, b, s)
            if d is not None and d <= radius and busy[a] <= s and busy[b] <= s:
                near.append((d, a, b))
        for _, a, b in sorted(near):
            if busy[a] > s or busy[b] > s:
                continue
            e = s + 1
            while e < len(times) and (gap(a, b, e) or math.inf) <= exit_radius:
                e += 1
            if e == len(times) or gap(a, b, e) is None:
                busy[a] = busy[b] = e
                opened += 1
            elif times[e] - times[s] < min_duration:
                short.add((trial, a, b, e))
            else:
                busy[a] = busy[b] = e
                ma, mb = method(a, times[s], times[e]), method(b, times[s], times[e])
                for me, other, m, om in ((a, b, ma, mb), (b, a, mb, ma)):
                    row = (trial, me, times[s], times[e], m, other, om)
                    out.append(row + (round(spent(me, s, e), 9),))
    return out, opened


@st.composite
def scenes(draw):
    """Random small multi-robot runs: synchronous ticks or each robot its own clock."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    sync = draw(st.booleans())
    rows = []
    for trial in range(draw(st.integers(1, 2))):
        ticks = np.arange(draw(st.integers(3, 16))) * 0.5
        for r in range(draw(st.integers(2, 5))):
            if sync:
                keep = rng.random(len(ticks)) < 0.8
                keep[[0, -1]] = True
                ts = ticks[keep]
            else:
                ts = rng.uniform(0, 2) + np.cumsum(rng.uniform(0.1, 1.0, rng.integers(2, 12)))
            n = len(ts)
            xs = rng.uniform(0, 2) + np.cumsum(rng.normal(0, 0.6, n))
            ys = rng.uniform(0, 2) + np.cumsum(rng.normal(0, 0.6, n))
            ms = rng.choice(["noise", "repel", "aggression", ""], n, p=[0.3, 0.3, 0.3, 0.1])
            en = (-1) ** r * np.cumsum(rng.uniform(0, 1, n))  # meters and levels
            rows += rows_of(f"T{trial}", f"r{r}", ts, xs, ys, ms.tolist(), en)
    radius = float(rng.uniform(0.3, 1.5))
    params = dict(
        radius=radius,
        exit_radius=radius * float(rng.uniform(1, 2)),
        min_duration=float(rng.choice([0.0, rng.uniform(0, 2)])),
        rule=draw(st.sampled_from(["start", "longest"])),
        cost=draw(st.sampled_from(["distance", "energy", "time"])),
    )
    return rows, params


def run_detect(rows, p):
    return detect_conflicts(
        table(rows),
        p["radius"],
        exit_radius=p["exit_radius"],
        min_duration=p["min_duration"],
        method_rule=p["rule"],
        cost=p["cost"],
    )


@given(scenes())
def test_detection_agrees_with_the_slow_reference(scene):
    rows, p = scene
    try:
        want, opened, short = reference(rows, **p)
    except LctInputError:
        with pytest.raises(LctInputError, match="no method recorded during its conflict"):
            run_detect(rows, p)
        return
    # both ways of finding the near pairs: every pair of a step, and the k-d tree
    for pairs_per_point in (math.inf, 0.0):
        with mock.patch.object(detect_module, "_PAIRS_PER_POINT", pairs_per_point):
            got = run_detect(rows, p)
        assert events(got) == want
        assert (got.open_at_end, got.too_short) == (opened, short)
        assert got.conflicts * 2 == len(got.log)


# ---------------------------------------------------------------------------------------
# Laws


def approach(exit_radius):
    """Robot a waits at x=0; b drives from x=10 through it at 1 m/s (t = 0..20)."""
    ts = np.arange(21.0)
    rows = rows_of(1, "a", ts, np.zeros(21), methods="noise")
    rows += rows_of(1, "b", ts, 10 - ts, methods="repel")
    return detect_conflicts(table(rows), 2.0, exit_radius=exit_radius)


def test_approach_and_separate_is_one_conflict_with_both_rows():
    d = approach(3.0)
    assert d.conflicts == 1 and len(d.log) == 2
    c = d.log.columns
    # within 2 m from t = 8; apart by more than 3 m first at t = 14 (d = 4)
    assert c["start"].tolist() == [8.0, 8.0] and c["resolved"].tolist() == [14.0, 14.0]
    assert c["robot"].tolist() == ["a", "b"] and c["opponent"].tolist() == ["b", "a"]
    assert c["method"].tolist() == ["noise", "repel"]
    assert c["opponent_method"].tolist() == ["repel", "noise"]
    assert c["cost"].tolist() == [0.0, 6.0]  # a did not move, b drove 6 m
    assert c["horizon"].tolist() == [20.0, 20.0] and c["group_size"].tolist() == [2, 2]
    # without hysteresis it ends at the first step beyond 2 m (t = 13, d = 3)
    assert approach(None).log.resolved.tolist() == [13.0, 13.0]


def test_hysteresis_keeps_one_conflict_through_jitter():
    gaps = [5, 1.9, 2.5, 1.9, 2.5, 1.9, 5]
    ts = np.arange(7.0)
    rows = rows_of(1, "a", ts, np.zeros(7)) + rows_of(1, "b", ts, gaps)
    one = detect_conflicts(table(rows), 2.0, exit_radius=3.0)
    assert list(zip(one.log.start, one.log.resolved, strict=True)) == [(1.0, 6.0)] * 2
    three = detect_conflicts(table(rows), 2.0)
    spans = sorted(set(zip(three.log.start.tolist(), three.log.resolved.tolist(), strict=True)))
    assert spans == [(1.0, 2.0), (3.0, 4.0), (5.0, 6.0)]


@given(scenes())
def test_both_rows_of_every_conflict_agree(scene):
    rows, p = scene
    p = dict(p, cost="time")
    try:
        d = run_detect(rows, p)
    except LctInputError:
        return
    c = d.log.columns
    key = {(c["trial"][i], c["robot"][i], c["start"][i]): i for i in range(len(d.log))}
    for i in range(len(d.log)):
        j = key[(c["trial"][i], c["opponent"][i], c["start"][i])]
        assert c["opponent"][j] == c["robot"][i] and c["resolved"][j] == c["resolved"][i]
        assert c["method"][j] == c["opponent_method"][i] and c["cost"][j] == c["cost"][i]


def keep_robot_order_shuffle(rows, rng):
    """Rows in a random order, each robot's own rows still in time order."""
    keys = rng.random(len(rows))
    by_robot: dict = {}
    for i, r in enumerate(rows):
        by_robot.setdefault((r["trial"], r["robot"]), []).append(i)
    for idx in by_robot.values():
        keys[idx] = np.sort(keys[idx])
    return [rows[i] for i in np.argsort(keys)]


@given(scenes(), st.integers(0, 2**32 - 1))
def test_invariant_to_relabelling_robots_and_to_row_order(scene, seed):
    rows, p = scene
    rng = np.random.default_rng(seed)
    names = sorted({r["robot"] for r in rows})
    new = dict(
        zip(names, rng.permutation([f"{w}{k}" for k, w in enumerate("zyxwv")]), strict=False)
    )
    relabelled = [dict(r, robot=str(new[r["robot"]])) for r in rows]
    relabelled = keep_robot_order_shuffle(relabelled, rng)
    try:
        d = run_detect(rows, p)
    except LctInputError:
        with pytest.raises(LctInputError):
            run_detect(relabelled, p)
        return
    mapped = sorted((e[0], str(new[e[1]]), *e[2:5], str(new[e[5]]), *e[6:]) for e in events(d))
    assert events(run_detect(relabelled, p)) == mapped


def test_a_short_brush_is_no_conflict_and_keeps_no_one_busy():
    ts = np.arange(0, 10.5, 0.5)
    near_c = (ts >= 2.5) & (ts < 8)
    a = rows_of(1, "a", ts, np.zeros(len(ts)))
    b = rows_of(1, "b", ts, np.where((ts >= 2) & (ts < 3), 0.5, 9.0))  # near a in [2, 3)
    c = rows_of(1, "c", ts, np.where(near_c, 1.5, 9.0), ys=np.where(near_c, 0, 9.0))
    rows = a + b + c

    def spans(d):
        return sorted(
            zip(d.log.robot.tolist(), d.log.start.tolist(), d.log.resolved.tolist(), strict=True)
        )

    # b meets a first and keeps it busy until t = 3; then c, in range since 2.5, pairs
    plain = detect_conflicts(table(rows), 2.0)
    assert spans(plain) == [
        ("a", 2.0, 3.0), ("a", 3.0, 8.0), ("b", 2.0, 3.0), ("c", 3.0, 8.0)
    ]  # fmt: skip
    # a brush shorter than --min-duration is dropped and blocks no one: c pairs from 2.5
    # (b's brushes with a at 2 and with c at 2.5, both over at 3, are the two short ones)
    filtered = detect_conflicts(table(rows), 2.0, min_duration=2.0)
    assert filtered.too_short == 2 and spans(filtered) == [("a", 2.5, 8.0), ("c", 2.5, 8.0)]
    assert detect_conflicts(table(rows), 2.0, min_duration=6.0).too_short == 3


def test_the_closest_pair_pairs_first_and_the_other_waits():
    ts = np.arange(0.0, 8.0)
    a = rows_of(1, "a", ts, np.zeros(8))
    b = rows_of(1, "b", ts, np.where(ts < 4, 1.0, 9.0))  # closest until it leaves at 4
    c = rows_of(1, "c", ts, np.full(8, -1.5))  # in range all along, b-c 2.5 apart
    d = detect_conflicts(table(a + b + c), 2.0)
    got = sorted(
        zip(d.log.robot.tolist(), d.log.opponent.tolist(), d.log.start.tolist(), strict=True)
    )
    assert got == [("a", "b", 0.0), ("b", "a", 0.0)]  # then a-c from 4, open at the end
    assert d.open_at_end == 1


def test_a_robot_that_drops_out_leaves_its_conflict_open():
    ts = np.arange(6.0)
    rows = rows_of(1, "a", ts, np.zeros(6)) + rows_of(1, "b", ts[:3], [5, 1, 1])
    d = detect_conflicts(table(rows), 2.0)
    assert d.conflicts == 0 and d.open_at_end == 1


def method_scene(methods_a):
    ts = np.arange(8.0)
    a = rows_of(1, "a", ts, np.zeros(8), methods=methods_a)
    b = rows_of(1, "b", ts, [9, 1, 1, 1, 1, 1, 9, 9], methods="repel")  # conflict [1, 6)
    return table(a + b)


def test_method_rules_start_and_longest():
    tr = method_scene(["x", "noise", "noise", "repel", "repel", "repel", "x", "x"])
    assert detect_conflicts(tr, 2.0).log.method.tolist() == ["noise", "repel"]
    longest = detect_conflicts(tr, 2.0, method_rule="longest")
    assert longest.log.method.tolist() == ["repel", "repel"]
    # no method in force at the start: the first one recorded during the conflict
    tr = method_scene(["x", "", "", "noise", "noise", "noise", "x", "x"])
    assert detect_conflicts(tr, 2.0).log.method.tolist() == ["noise", "repel"]
    # a tie in time goes to the method in force first
    tr = method_scene(["x", "aggression", "aggression", "noise", "noise", "", "x", "x"])
    assert detect_conflicts(tr, 2.0, method_rule="longest").log.method[0] == "aggression"
    tr = method_scene(["x", "", "", "", "", "", "noise", "x"])
    with pytest.raises(LctInputError, match=r"row 1: robot 'a' .* no method recorded") as err:
        detect_conflicts(tr, 2.0)
    assert "--method-column C" in str(err.value) and "--method NAME" in str(err.value)
    assert detect_conflicts(tr, 2.0, method="waiting").log.method.tolist() == ["waiting"] * 2


def test_costs_distance_energy_and_time():
    ts = np.arange(21.0)
    rows = rows_of(1, "a", ts, np.zeros(21), energy=100 - 0.5 * ts)  # a battery level
    rows += rows_of(1, "b", ts, 10 - ts, energy=ts**2)  # energy used so far
    tr = table(rows)
    assert detect_conflicts(tr, 2.0, exit_radius=3.0, cost="time").log.cost.tolist() == [6.0] * 2
    energy = detect_conflicts(tr, 2.0, exit_radius=3.0, cost="energy").log.cost
    assert energy.tolist() == [3.0, 14.0**2 - 8.0**2]
    # between poses a robot moves in a straight line: the path of a zig-zag is its length
    zig = rows_of(1, "a", [0, 1, 2, 3], [0, 0, 0, 0], ys=[0, 0, 0, 0])
    zig += rows_of(1, "b", [0, 0.5, 1, 1.5, 2, 3], [5, 1, 0, 1, 0, 5], ys=[0, 1, 0, 1, 0, 0])
    d = detect_conflicts(table(zig), 2.0)
    # b: in range from t = 0.5 at (1, 1), then (0, 0), (1, 1), (0, 0) and out at (5, 0)
    assert d.log.cost[d.log.robot == "b"][0] == pytest.approx(3 * math.sqrt(2) + 5)


def test_horizon_group_size_and_an_event_log_that_builds_a_game(tmp_path):
    d = approach(3.0)
    assert detect_conflicts(approach_table(), 2.0, horizon=25).log.horizon.tolist() == [25.0] * 2
    with pytest.raises(LctInputError, match=r"horizon 19.0 is before the last pose of trial '1'"):
        detect_conflicts(approach_table(), 2.0, horizon=19)
    from lctgames.events import write_events
    from lctgames.events.ei import cell_stats

    write_events(d.log, tmp_path / "e.csv")
    back = read_events(tmp_path / "e.csv")
    assert back.columns["opponent_method"].tolist() == d.log.opponent_method.tolist()
    assert cell_stats(back, weight=1.0).methods == ("noise", "repel")


def approach_table():
    ts = np.arange(21.0)
    return table(rows_of(1, "a", ts, np.zeros(21)) + rows_of(1, "b", ts, 10 - ts))


@pytest.mark.parametrize(
    "kw, message",
    [
        (dict(radius=0), "radius must be a number > 0"),
        (dict(radius=2, exit_radius=1), "exit radius must be >= radius"),
        (dict(radius=2, min_duration=-1), "min duration must be a number >= 0"),
        (dict(radius=2, method_rule="last"), "method rule must be one of start, longest"),
        (dict(radius=2, cost="fuel"), "cost must be one of"),
        (dict(radius=2, method=" "), "method must be a non-empty name"),
    ],
)
def test_bad_parameters(kw, message):
    with pytest.raises(LctInputError, match=message):
        detect_conflicts(approach_table(), **kw)


def test_parse_cost():
    assert parse_cost("distance") == ("distance", None)
    assert parse_cost("energy-column: fuel") == ("energy", "fuel")
    for bad in ("energy-column:", "fuel", ""):
        with pytest.raises(LctInputError, match="expected distance, time or energy-column"):
            parse_cost(bad)


# ---------------------------------------------------------------------------------------
# Readers: every format reads the same table; bad input is one line naming where


def good_rows():
    ts = [0.0, 1.0, 2.0, 3.0]
    rows = rows_of("1", "a", ts, [0, 1, 2, 3], methods=["noise", "noise", "", "repel"])
    return rows + rows_of("1", "b", ts, [4, 3, 2, 1], methods="repel", energy=[9, 8, 8, 6])


FORMATS = (".csv", ".jsonl", ".parquet")


@pytest.mark.parametrize("suffix", FORMATS)
def test_every_format_reads_the_same_table(tmp_path, suffix):
    rows = good_rows()
    rows = [rows[i] for i in (0, 4, 1, 5, 2, 6, 3, 7)]  # one block per time step
    path = write_table(tmp_path / f"p{suffix}", rows)
    got = read_trajectories(path, method_column="method", energy_column="energy")
    want = table(good_rows())
    for name in ("trial", "robot", "t", "x", "y", "method", "energy"):
        assert getattr(got, name).tolist() == getattr(want, name).tolist(), name
    assert got.method_labels.tolist() == ["noise", "repel"]
    assert got.robot_labels.tolist() == ["a", "b"] and got.energy_column == "energy"
    assert events(detect_conflicts(got, 2.5)) == events(detect_conflicts(want, 2.5))


def where(path, i):
    """How messages name input row ``i`` (0-based) of ``path``."""
    if path.suffix == ".parquet":
        return f"{path}, row {i + 1}"
    return f"{path}, line {i + (2 if path.suffix == '.csv' else 1)}"


def changed(i, **values):
    rows = good_rows()
    rows[i] = dict(rows[i], **values)
    return rows


BAD = {
    "unsorted time": (changed(2, t=0.5), 2, "t", "time goes back for robot 'a' of trial '1'"),
    "duplicate pose": (changed(2, t=1.0), 2, "t", "duplicate pose: robot 'a' of trial '1' has"),
    "NaN position": (changed(1, x=math.nan), 1, "x", "must be a finite number, got nan"),
    "infinite position": (changed(5, y=math.inf), 5, "y", "must be a finite number, got inf"),
    "negative time": (changed(0, t=-1.0), 0, "t", "negative time: t must be >= 0"),
    "one pose": (good_rows() + rows_of("1", "c", [1.0], [0]), 8, "robot", "robot 'c' of trial"),
    "energy up and down": (changed(6, energy=8.5), 6, "energy", "energy rises after it fell"),
}


@pytest.mark.parametrize("suffix", FORMATS)
@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_poses_are_one_line_naming_the_row_and_nothing_is_written(tmp_path, cli, suffix, case):
    rows, i, field, message = BAD[case]
    path = write_table(tmp_path / f"p{suffix}", rows)
    with pytest.raises(TrajectoryError) as exc:
        read_trajectories(path, method_column="method", energy_column="energy")
    assert str(exc.value).startswith(f"{where(path, i)}, field '{field}': {message}")
    out = tmp_path / "ev.csv"
    out.write_text("old\n")
    code, stdout, err = cli(
        "detect", path, "--radius", "2.5", "--cost", "energy-column:energy", "--out", out
    )
    assert code == 2 and stdout == "" and err.count("\n") == 1
    assert err.startswith(f"lctgames detect: error: {where(path, i)}, field '{field}': ")
    assert out.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == [
        "ev.csv",
        path.name,
    ]


@pytest.mark.parametrize("suffix", FORMATS)
def test_missing_columns_and_empty_values(tmp_path, suffix):
    path = write_table(tmp_path / f"p{suffix}", good_rows(), ("trial", "robot", "t", "x"))
    with pytest.raises(TrajectoryError, match=r"field 'y': missing column\(s\) y \("):
        read_trajectories(path)
    first = {".csv": f"{path}, line 1", ".jsonl": f"{path}, line 1", ".parquet": str(path)}
    with pytest.raises(TrajectoryError) as exc:
        read_trajectories(path)
    assert str(exc.value).startswith(first[suffix] + ", field 'y'")
    path = write_table(tmp_path / f"q{suffix}", changed(3, x=None))
    with pytest.raises(TrajectoryError) as exc:
        read_trajectories(path)
    assert str(exc.value) == f"{where(path, 3)}, field 'x': required value is empty"
    path = write_table(tmp_path / f"r{suffix}", changed(3, robot=None))
    with pytest.raises(TrajectoryError, match="field 'robot': required value is empty"):
        read_trajectories(path)


@pytest.mark.parametrize("suffix", (".csv", ".jsonl"))
def test_text_that_is_no_number(tmp_path, suffix):
    path = write_table(tmp_path / f"p{suffix}", changed(4, x="abc"))
    with pytest.raises(TrajectoryError) as exc:
        read_trajectories(path)
    assert str(exc.value) == f"{where(path, 4)}, field 'x': not a number: 'abc'"


def test_parquet_column_of_the_wrong_type(tmp_path):
    path = tmp_path / "p.parquet"
    cols = {c: [str(r[c]) for r in good_rows()] for c in COLS}
    pq.write_table(pa.table(cols), path)
    with pytest.raises(TrajectoryError, match=r"p.parquet, field 't': column holds string, "):
        read_trajectories(path)


def test_csv_lines_count_blank_lines_quoted_newlines_bom_and_crlf(tmp_path):
    path = tmp_path / "p.csv"
    body = [
        "trial,robot,t,x,y,note",
        '1,a,0,0,0,"two',
        'lines"',
        "",
        "1,a,1,1,0,",
        "1,a,2,nan,0,",
    ]
    path.write_bytes(b"\xef\xbb\xbf" + "\r\n".join(body).encode() + b"\r\n")
    with pytest.raises(TrajectoryError) as exc:
        read_trajectories(path)
    assert str(exc.value) == f"{path}, line 6, field 'x': must be a finite number, got nan"
    path.write_text(path.read_text(encoding="utf-8-sig").replace("nan", "2"))
    assert read_trajectories(path).x.tolist() == [0.0, 1.0, 2.0]


def test_jsonl_ids_as_numbers_and_other_oddities(tmp_path):
    path = tmp_path / "p.jsonl"
    lines = [
        {"trial": 1, "robot": 7, "t": 0, "x": 0, "y": 0},
        {"trial": 1.0, "robot": "7", "t": 1, "x": "1.5", "y": 0},
    ]
    path.write_text("\n".join(json.dumps(r) for r in lines) + "\n\n")
    tr = read_trajectories(path)
    assert tr.robot_labels.tolist() == ["7"] and tr.x.tolist() == [0.0, 1.5]
    path.write_text('{"trial": 1, "robot": "a", "t": 0, "x": 0, "y": 0}\n[1, 2]\n')
    with pytest.raises(TrajectoryError, match=r"p.jsonl, line 2: each line must be a JSON object"):
        read_trajectories(path)


def test_unknown_file_type_and_bad_column_choices(tmp_path):
    with pytest.raises(TrajectoryError, match=r"unknown pose table type '.txt'"):
        read_trajectories(tmp_path / "p.txt")
    path = write_table(tmp_path / "p.csv", good_rows())
    with pytest.raises(LctInputError, match="'x' is a pose column"):
        read_trajectories(path, method_column="x")
    with pytest.raises(LctInputError, match="cannot be both the method and the energy"):
        read_trajectories(path, method_column="method", energy_column="method")
    with pytest.raises(TrajectoryError, match=r"field 'fuel': missing column\(s\) fuel"):
        read_trajectories(path, energy_column="fuel")
    with pytest.raises(FileNotFoundError):
        read_trajectories(tmp_path / "none.csv")
    path.write_text("trial,robot,t,x,x,y\n1,a,0,0,0,0\n1,a,1,1,1,0\n")
    with pytest.raises(TrajectoryError, match=r"line 1, field 'x': appears twice in the header"):
        read_trajectories(path)


# ---------------------------------------------------------------------------------------
# The command


def approach_file(tmp_path, columns=COLS):
    """Three trials of b driving past a at 1 m distance, one per joint cell of two methods."""
    ts = np.arange(21.0)
    rows = []
    for trial, (ma, mb) in enumerate([("noise", "repel"), ("noise", "noise"), ("repel", "repel")]):
        rows += rows_of(trial, "a", ts, np.zeros(21), methods=ma)
        rows += rows_of(trial, "b", ts, 10 - ts, ys=np.ones(21), methods=mb)
    return write_table(tmp_path / "traj.csv", rows, columns)


def test_cli_writes_a_log_that_build_reads(tmp_path, cli):
    traj, out = approach_file(tmp_path), tmp_path / "ev.csv"
    code, stdout, err = cli("detect", traj, "--radius", "2", "--exit-radius", "3", "--out", out)
    assert code == 0, err
    lines = stdout.splitlines()
    assert lines[0].startswith(f"3 conflicts (6 events) in 3 of 3 trials from {traj}: radius 2, ")
    assert lines[1] == "events per method: noise 3, repel 3" and lines[-1] == f"wrote {out}"
    # within 2 m once |10 - t| <= 3**0.5 (t = 9), beyond 3 m once |10 - t| > 8**0.5 (t = 13)
    log = read_events(out)
    assert set(log.start) == {9.0} and set(log.resolved) == {13.0}
    assert sorted(set(log.cost)) == [0.0, 4.0]
    code, _, err = cli("build", out, "--out", tmp_path / "g.json")
    assert code == 0, err
    code, _, _ = cli(
        "detect", traj, "--radius", "2", "--cost", "time", "--method-rule", "longest",
        "--horizon", "30", "--out", out,
    )  # fmt: skip
    assert code == 0 and set(read_events(out).cost) == {3.0}  # out beyond 2 m at t = 12
    assert set(read_events(out).horizon) == {30.0}


def test_cli_names_a_missing_input(tmp_path, cli):
    for name in ("none.csv", "no_bag"):
        code, _, err = cli("detect", tmp_path / name, "--radius", "1", "--out", tmp_path / "e.csv")
        assert code == 2 and err == f"lctgames detect: error: {tmp_path / name}: no such file\n"


def test_cli_method_options(tmp_path, cli):
    traj = approach_file(tmp_path, ("trial", "robot", "t", "x", "y"))
    out = tmp_path / "ev.jsonl"
    code, _, err = cli("detect", traj, "--radius", "2", "--out", out)
    assert code == 2 and "field 'method': missing column(s) method" in err
    assert "--method-column C or give --method NAME" in err and not out.exists()
    code, _, err = cli("detect", traj, "--radius", "2", "--method", "wait", "--out", out)
    assert code == 0, err
    assert set(read_events(out).method) == {"wait"}
    code, _, err = cli(
        "detect", traj, "--radius", "2", "--method", "w", "--method-column", "m", "--out", out
    )
    assert code == 2 and err.count("\n") == 1 and "not allowed with argument" in err


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--cost", "fuel"], "--cost: expected distance, time or energy-column:NAME"),
        (["--exit-radius", "1"], "--exit-radius: must be >= --radius 2 (hysteresis), got 1"),
        (["--radius", "0"], "--radius: expected a number > 0, got '0'"),
        (["--ros-pose-topic", "/{robot}/pose"], "--ros-pose-topic: applies to ROS 2 bags"),
        (["--horizon", "10"], "horizon 10.0 is before the last pose of trial '0'"),
        (["--radius", "0.5"], "no conflicts: no two free robots came within --radius 0.5"),
        (["--cost", "energy-column:fuel"], "field 'fuel': missing column(s) fuel"),
    ],
)
def test_cli_mistakes_are_one_line_and_write_nothing(tmp_path, cli, extra, message):
    traj, out = approach_file(tmp_path), tmp_path / "ev.csv"
    code, stdout, err = cli("detect", traj, "--radius", "2", *extra, "--out", out)
    assert code == 2 and stdout == "" and err.count("\n") == 1
    assert message in err, err
    assert not out.exists()


DOC = Path(__file__).parent.parent / "docs" / "bring-your-own-data.md"


def test_the_error_quoted_in_the_docs(tmp_path, monkeypatch, cli):
    quoted = re.search(r"^lctgames detect: error: run.csv, .*$", DOC.read_text(), re.M).group(0)
    monkeypatch.chdir(tmp_path)
    poses = ["1,r1,0,0,0", "1,r2,4,5,0", "1,r2,5,5,1", "1,r1,1,0,1", "1,r1,2,0,2", "1,r2,3,5,2"]
    Path("run.csv").write_text("trial,robot,t,x,y\n" + "\n".join(poses) + "\n")
    code, _, err = cli("detect", "run.csv", "--radius", "1", "--method", "m", "--out", "e.csv")
    assert code == 2 and err == quoted + "\n"


def test_the_radius_example_of_the_docs(tmp_path, monkeypatch, cli):
    text = DOC.read_text()
    part = text.split("## How the radius changes the result")[1]
    monkeypatch.chdir(tmp_path)
    exec(re.search(r"```python\n(.*?)```", part, re.S).group(1), {})
    rows = re.findall(r"^\| `(--radius [^`]+)` \|(.*)\|$", part, re.M)
    assert len(rows) == 5
    for options, cells in rows:
        cells = [c.strip() for c in cells.split("|")]
        code, _, err = cli("detect", "pass.csv", *options.split(), "--out", "ev.csv")
        if cells[0] == "no conflict":
            assert code == 2 and "no conflicts" in err
            continue
        assert code == 0, err
        log = read_events("ev.csv")
        b = log.robot == "b"
        start, resolved, active, cost = (float(c) for c in cells)
        assert (log.start[b][0], log.resolved[b][0]) == (start, resolved), options
        assert log.resolved[b][0] - log.start[b][0] == active
        assert log.cost[b][0] == pytest.approx(cost)
