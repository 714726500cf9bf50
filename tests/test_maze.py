"""Maze world: invariants, exact goal counting, move resolution, reference agreement, logs."""

import json
from collections import deque

import numpy as np
import pytest

from lctgames.cli import main
from lctgames.errors import LctInputError
from lctgames.events import intervals, read_events
from lctgames.events.ei import cell_stats
from lctgames.experiments.maze import goals_sweep
from lctgames.games.lct import lct_games
from lctgames.sim.grid import AGENT_SYMBOLS, resolve_moves
from lctgames.sim.maze import (
    MAPS,
    STATE_LABELS,
    MazeConfig,
    load_maze,
    parse_maze,
    parse_maze_method,
    simulate_maze,
)
from lctgames.sim.maze.world import LEGEND
from lctgames.sim.selectors import parse_selector
from lctgames.testing import maze_resolve_reference, simulate_maze_reference


def _bfs_python(free, start):
    H, W = free.shape
    dist = {start: 0}
    q = deque([start])
    while q:
        r, c = q.popleft()
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            n = (r + dr, c + dc)
            if free[n] and n not in dist:
                dist[n] = dist[(r, c)] + 1
                q.append(n)
    return dist


@pytest.mark.parametrize("name", sorted(MAPS))
def test_maps_and_distance_fields(name):
    m = load_maze(name)
    assert m.goals.size == {"two": 2, "five": 5}[name]
    H, W = m.shape
    for gi, g in enumerate(m.goals):
        ref = _bfs_python(m.free, (g // W, g % W))
        d = m.dist[gi]
        assert len(ref) == m.n_free
        for (r, c), v in ref.items():
            assert d[r * W + c] == v
        assert np.all(d[~m.free.ravel()] == -1)
    assert m.to_text().replace("\n", "") == MAPS[name].replace("\n", "")
    # narrow corridors and open cells both present
    deg = m.degree[m.free.ravel()]
    assert (deg <= 2).sum() > 0.5 * deg.size and (deg >= 3).sum() > 10


def test_parse_errors():
    with pytest.raises(LctInputError, match="border"):
        parse_maze("#G.G#\n#...#\n#####")
    with pytest.raises(LctInputError, match="goal"):
        parse_maze("#####\n#G..#\n#####")
    with pytest.raises(LctInputError, match="connected"):
        parse_maze("#######\n#G.#.G#\n#######")
    with pytest.raises(LctInputError, match="row 2"):
        parse_maze("#####\n#G.G\n#####")
    with pytest.raises(LctInputError, match="unknown maze"):
        load_maze("three")
    with pytest.raises(LctInputError, match="unknown maze method"):
        parse_maze_method("jump")
    with pytest.raises(LctInputError, match="1..50"):
        parse_maze_method("wait:0")
    with pytest.raises(LctInputError, match="n_agents"):
        MazeConfig("two", 21)
    with pytest.raises(LctInputError, match="not among"):
        simulate_maze(MazeConfig("two", 4), "wait:9")
    with pytest.raises(LctInputError, match="selectors of maze"):
        simulate_maze(MazeConfig("two", 4), "acim")
    assert parse_maze_method("back").label == "back:3"


def _gid(occ_cells, n_cells):
    occ = np.full(n_cells, -1)
    for a, c in enumerate(occ_cells):
        occ[c] = a
    return occ


def test_resolve_rules():
    # cells 0..9 in a line; agents at 1, 2, 3
    pos = np.array([1, 2, 3])
    occ = _gid(pos, 10)
    prio = np.array([0.5, 0.1, 0.9])
    # a queue advancing to the right: all move (chain)
    ok, opp, lost = resolve_moves(pos, np.array([2, 3, 4]), prio, occ)
    assert ok.tolist() == [True, True, True]
    # head-on swap of agents 0 and 1: both refused, each blocked by the other
    ok, opp, lost = resolve_moves(pos, np.array([2, 1, 3]), prio, occ)
    assert ok.tolist() == [False, False, False] and opp[:2].tolist() == [1, 0]
    assert not lost.any()
    # two agents claim the empty cell 4 (agents 2 at 3 and a 4th agent at 5)
    pos4 = np.array([1, 2, 3, 5])
    occ4 = _gid(pos4, 10)
    prio4 = np.array([0.5, 0.1, 0.9, 0.2])
    ok, opp, lost = resolve_moves(pos4, np.array([1, 2, 4, 4]), prio4, occ4)
    assert ok.tolist() == [False, False, False, True]  # lower priority value wins
    assert lost.tolist() == [False, False, True, False] and opp[2] == 3
    # the loser's follower is blocked by it (stationary)
    ok, opp, lost = resolve_moves(pos4, np.array([1, 3, 4, 4]), prio4, occ4)
    assert ok.tolist() == [False, False, False, True] and opp[1] == 2 and not lost[1]
    # a rotation of three is refused
    pos3 = np.array([0, 1, 2])
    ok, _, _ = resolve_moves(pos3, np.array([1, 2, 0]), np.array([0.1, 0.2, 0.3]), _gid(pos3, 5))
    assert not ok.any()
    for args in (
        (pos, np.array([2, 3, 4]), prio, occ),
        (pos, np.array([2, 1, 3]), prio, occ),
        (pos4, np.array([1, 2, 4, 4]), prio4, occ4),
        (pos4, np.array([1, 3, 4, 4]), prio4, occ4),
    ):
        for a, b in zip(resolve_moves(*args), maze_resolve_reference(*args), strict=True):
            np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize(
    "name,n,selector", [("two", 20, "msl1"), ("five", 12, "rnd"), ("two", 8, "random:2")]
)
def test_no_overlap_no_walls_goals_exact(name, n, selector):
    cfg = MazeConfig(name, n, 300)
    m = cfg.maze
    free = m.free.ravel()
    nbr = m.nbr
    seen = {"prev": None, "goals": np.zeros(3, dtype=int), "steps": 0}

    def obs(t, pos, goal):
        assert t == seen["steps"]
        seen["steps"] += 1
        assert np.all(free[pos])
        for b in range(pos.shape[0]):
            assert np.unique(pos[b]).size == n
        prev = seen["prev"]
        if prev is not None:
            p0, g0 = prev
            moved = pos != p0
            # one N/S/E/W step at most
            adj = (nbr[p0] == pos[..., None]).any(axis=-1)
            assert np.all(adj | ~moved)
            # a goal is counted exactly when an agent steps onto its current goal cell
            hit = moved & (pos == m.goals[g0])
            seen["goals"] += hit.sum(axis=1)
            assert np.all(goal[hit] != g0[hit]) and np.all(goal[~hit] == g0[~hit])
        seen["prev"] = (pos.copy(), goal.copy())

    # the first step is checked against the initial state recorded by a 0-step-free run
    res = simulate_maze(cfg, selector, trials=3, seed=11, observer=obs)
    first = simulate_maze(MazeConfig(name, n, 1), selector, trials=3, seed=11)
    assert seen["steps"] == 300
    assert np.all(res.goals >= seen["goals"])
    # the goals of step 0 are those of the one-step run (same seed, same first step)
    np.testing.assert_array_equal(res.goals, seen["goals"] + first.goals)
    assert np.all(res.goals == res.agent_goals.sum(axis=1))


def test_same_seed_same_result_and_reference():
    for sel in ("msl1", "msl2", "ssl", "rnd", "aside"):
        cfg = MazeConfig("two", 6, 120)
        a = simulate_maze(cfg, sel, trials=2, seed=5, record_events=True)
        b = simulate_maze(cfg, sel, trials=2, seed=5, record_events=True)
        ref = simulate_maze_reference(cfg, sel, trials=2, seed=5, record_events=True)
        assert a.selector == ref.selector == {"aside": "aside:2"}.get(sel, sel)
        for r in (b, ref):
            np.testing.assert_array_equal(a.goals, r.goals)
            np.testing.assert_array_equal(a.positions, r.positions)
            np.testing.assert_array_equal(a.method_counts, r.method_counts)
            for k in a.events:
                np.testing.assert_array_equal(a.events[k], r.events[k])
            if a.q is not None:
                np.testing.assert_array_equal(a.q, r.q)
    c = simulate_maze(MazeConfig("two", 6, 120), "rnd", trials=2, seed=6)
    assert not np.array_equal(c.positions, a.positions) or not np.array_equal(c.goals, a.goals)


def test_conflicts_states_and_head_on():
    # a one-cell corridor with two agents walking towards each other
    text = "#########\n#G.....G#\n#########"
    cfg = MazeConfig(text, 2, 40, methods="wait:3,back:3")
    res = simulate_maze(cfg, "wait:3", trials=1, seed=0, record_events=True)
    ev = res.events
    assert res.conflicts[0] > 0
    states = {STATE_LABELS[s] for s in ev["state"]}
    assert "corridor/head-on" in states
    # waiting forever in a corridor: never resolved -> no goal after the first meeting
    assert res.goals[0] <= 2


# the first two runs have such an opponent (their logs were refused before)
@pytest.mark.parametrize("maze,n,seed", [("five", 3, 0), ("five", 3, 3), ("two", 2, 1)])
def test_small_groups_log_opponents_without_rows_as_unknown(maze, n, seed):
    """An agent can block another without ever being blocked itself; the log (which knows
    only robots with rows in the trial) names no such opponent, and names every other."""
    res = simulate_maze(MazeConfig(maze, n, 150), "msl1", trials=2, seed=seed, record_events=True)
    log = res.event_log()  # validated: every named opponent has rows of its own
    ev = res.events
    order = np.lexsort((ev["start"], ev["agent"]))
    has_rows = np.isin(ev["opponent"][order], ev["agent"])
    named = log.opponent != ""
    assert not np.any(named & ~has_rows)
    assert np.all(log.opponent[named] == (ev["opponent"][order][named] % n).astype(str))


def test_events_validate_and_feed_the_analysis():
    cfg = MazeConfig("five", 10, 300)
    res = simulate_maze(cfg, "msl2", trials=2, seed=3, record_events=True)
    log = res.event_log()
    assert len(log) == res.conflicts.sum()
    assert set(log.state.tolist()) <= set(STATE_LABELS)
    assert np.all(log.horizon == 300) and np.all(log.group_size == 10)
    assert set(log.methods) == set(cfg.labels)
    iv = intervals(log)
    assert np.all(iv.active >= 1)
    # cost = cells moved while coordinating <= active steps
    assert np.all(log.cost <= iv.active)
    # waiting never moves
    assert np.all(log.cost[log.method == "wait:5"] == 0)
    cells = cell_stats(log, weight=1.0)
    games = lct_games(cells)
    assert games.neg_ei.shape == (4, 4)
    with pytest.raises(LctInputError, match="record_events"):
        simulate_maze(cfg, "msl2", trials=1, seed=1).event_log()


def test_summary_and_q_carry_over():
    cfg = MazeConfig("two", 5, 100)
    r1 = simulate_maze(cfg, "msl1", trials=2, seed=1)
    s = r1.summary()
    assert s["agents"] == 5 and s["trials"] == 2 and abs(sum(s["method_share"].values()) - 1) < 1e-9
    assert s["simulator"] == "maze" and s["selector"] == "msl1" and s["goals"] == r1.goals.tolist()
    json.dumps(s)
    assert r1.q.shape == (2, 5, len(STATE_LABELS), 4)
    r2 = simulate_maze(cfg, "msl1", trials=2, seed=2, q_init=r1.q)
    assert r2.q.shape == r1.q.shape
    # no learning in a 1-step run: the given tables come back unchanged
    r3 = simulate_maze(MazeConfig("two", 5, 1), "msl1", trials=2, seed=2, q_init=r1.q)
    np.testing.assert_array_equal(r3.q, r1.q)
    with pytest.raises(LctInputError, match="shape"):
        simulate_maze(cfg, "msl1", trials=2, seed=2, q_init=r1.q[:1])
    with pytest.raises(LctInputError, match="q_init"):
        simulate_maze(cfg, "msl1", trials=2, seed=2, q_init=r1.q[:1, :1])
    with pytest.raises(LctInputError, match="learning selector"):
        simulate_maze(cfg, "rnd", trials=2, seed=2, q_init=r1.q)


def test_cli_maze(tmp_path, capsys):
    out = tmp_path / "ev.csv"
    args = ["maze", "--agents", "6", "--steps", "150", "--trials", "2", "--selector", "msl2"]
    assert main(args + ["--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    log = read_events(out)
    assert len(log) == round(summary["conflicts_mean"] * 2)
    assert log.has("state") and log.has("opponent_method")
    assert main(["build", str(out), "-o", str(tmp_path / "g.json")]) == 0
    with pytest.raises(SystemExit) as exc:  # refused at the option (the shared --agents type)
        main(["maze", "--agents", "25"])
    assert exc.value.code == 2
    assert main(["maze", "--methods", "wait,fly"]) == 2
    assert "error" in capsys.readouterr().err
    assert main(["maze", "--selector", "fly", "--steps", "5"]) == 2
    assert "selectors of maze" in capsys.readouterr().err


def test_random_states_control():
    cfg = MazeConfig("two", 8, 200, random_states=True)
    a = simulate_maze(cfg, "msl1", trials=2, seed=4, record_events=True)
    b = simulate_maze(cfg, "msl1", trials=2, seed=4, record_events=True)
    np.testing.assert_array_equal(a.goals, b.goals)
    # observed states are still what the log records
    obs = simulate_maze(MazeConfig("two", 8, 200), "msl1", trials=2, seed=4, record_events=True)
    assert set(a.events["state"].tolist()) <= set(range(len(STATE_LABELS)))
    assert not np.array_equal(a.q, obs.q)


def test_goals_sweep_cells():
    calls = []
    cells = goals_sweep(
        "two",
        [3, 5],
        ["ssl", "rnd"],
        trials=2,
        steps=60,
        seed=1,
        gamma=0.2,
        progress=lambda d, t: calls.append((d, t)),
    )
    assert set(cells) == {(3, "ssl"), (3, "rnd"), (5, "ssl"), (5, "rnd")}
    assert calls == [(0, 4), (1, 4), (2, 4), (3, 4), (4, 4)]
    # each cell's seed is derived from its content, so it is a plain integer the cell
    # records, and the same cell comes out whatever the order of sizes and selectors
    seed = cells[5, "rnd"]["seed"]
    assert isinstance(seed, int)
    direct = simulate_maze(MazeConfig("two", 5, 60), "rnd", trials=2, seed=seed)
    assert cells[5, "rnd"]["goals"] == direct.goals.tolist()
    assert cells[5, "rnd"]["goals_mean"] == direct.goals.mean()
    assert cells[5, "rnd"] == direct.summary()
    reordered = goals_sweep("two", [5, 3], ["rnd", "ssl"], trials=2, steps=60, seed=1, gamma=0.2)
    assert reordered == cells
    assert len({c["seed"] for c in cells.values()}) == 4
    # learner options go to the selector: gamma 0.2 is not the default learner
    ssl02 = parse_selector("ssl", "maze", gamma=0.2)
    direct = simulate_maze(MazeConfig("two", 5, 60), ssl02, trials=2, seed=cells[5, "ssl"]["seed"])
    assert cells[5, "ssl"]["goals"] == direct.goals.tolist()


def test_policy_in_the_maze():
    pol = "policy:back;back;back;aside;aside;wait"
    res = simulate_maze(MazeConfig("two", 6, 150), pol, trials=2, seed=2, record_events=True)
    ev = res.events
    want = np.array([2, 2, 2, 1, 1, 0])  # indices into the default methods
    np.testing.assert_array_equal(ev["method"], want[ev["state"]])
    with pytest.raises(LctInputError, match="one method per state"):
        simulate_maze(MazeConfig("two", 6, 5), "policy:back;wait")


def test_cli_maze_show_draws_every_agent_once_under_a_legend(capsys):
    n = 12
    assert main(["maze", "--agents", str(n), "--steps", "40", "--trials", "1", "--show"]) == 0
    text = capsys.readouterr().out
    assert LEGEND in text and "G goal" in LEGEND and "0-9 a-j agent" in LEGEND
    frame = text.split("trial 0 after 40 steps:\n")[1].splitlines()
    ref = MAPS["two"].splitlines()
    assert [len(r) for r in frame] == [len(r) for r in ref]
    body = "".join(frame)
    for k in range(n):  # agents never share a cell, so each symbol shows once
        assert body.count(AGENT_SYMBOLS[k]) == 1
    for got, want in zip(body, "".join(ref), strict=True):
        assert (got == "#") == (want == "#")  # agents only on free cells
