"""Seed 001's grid patrol: maps, hand-worked Q-learning steps, episodes, sharing, conflicts."""

from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.cli import main
from lctgames.errors import LctInputError
from lctgames.events import EventLog, read_events, write_events
from lctgames.events.ei import cell_stats
from lctgames.games.lct import lct_games
from lctgames.sim.patrol import (
    FIGURE_STATES,
    PatrolConfig,
    simulate_patrol,
)
from lctgames.sim.patrol.learning import (
    BASE_Q,
    greedy_actions,
    initial_q,
    q_update,
    shaped_reward,
)
from lctgames.sim.patrol.methods import parse_patrol_method
from lctgames.sim.patrol.result import division_of_labour
from lctgames.sim.patrol.world import (
    CELL_KINDS,
    LEGEND,
    load_patrol_map,
    parse_patrol_map,
    render_frame,
)
from lctgames.sweep import get_task, parse_config, run_sweep
from lctgames.testing import simulate_patrol_reference

CROSS = "#.#\n.H.\n#.#"
LINE = "#H..#"


def _segment(pm, cell, action):
    """Cells stepped through from ``cell`` along ``action`` until a cell that is not a
    plain corridor or L-turn (an independent walk over the grid characters)."""
    grid = pm.grid
    H, W = grid.shape
    step = {0: (-1, 0), 1: (0, -1), 2: (1, 0), 3: (0, 1)}
    free = lambda r, c: 0 <= r < H and 0 <= c < W and grid[r, c] != "#"  # noqa: E731
    r, c = pm.position(cell)
    pr, pc = r, c
    r, c = r + step[action][0], c + step[action][1]
    n = 1
    while True:
        nb = [(r + dr, c + dc) for dr, dc in step.values() if free(r + dr, c + dc)]
        if len(nb) != 2:
            return n
        (r2, c2) = next(x for x in nb if x != (pr, pc))
        pr, pc, r, c = r, c, r2, c2
        n += 1


# ---------------------------------------------------------------------------
# maps


def test_builtin_maps_have_the_seeds_t_junctions():
    a, b = load_patrol_map("A"), load_patrol_map("b")
    kinds = {CELL_KINDS[k] for k in a.kind}
    assert kinds == set(CELL_KINDS)  # corridors, L-turns, T-junctions, crossings, dead end
    # Map A, state 13 (free cell 12): a T-junction, 1 cell west (a stub), 22 east
    cell, ori = FIGURE_STATES["A"]
    assert cell == 12 and ori == 3 and CELL_KINDS[a.kind[cell]] == "T-junction"
    assert _segment(a, cell, 1) == 1 and _segment(a, cell, 3) == 22
    assert CELL_KINDS[a.kind[a.moves[cell, 1]]] == "dead-end"
    # Map B, state 34: a T-junction with 4 cells to the next junction both ways
    cell = FIGURE_STATES["B"][0]
    assert cell == 33 and CELL_KINDS[b.kind[cell]] == "T-junction"
    assert _segment(b, cell, 1) == 4 and _segment(b, cell, 3) == 4
    for pm in (a, b):
        assert pm.homes.size == 4 and pm.n_dots == pm.n_free - 4
        assert (pm.dot_value == -1).sum() >= 3  # some dots of variable value


def test_map_tables_agree_with_the_grid():
    pm = parse_patrol_map(CROSS, "cross")
    assert pm.n_free == 5 and pm.homes.tolist() == [2]
    assert [CELL_KINDS[k] for k in pm.kind] == ["dead-end"] * 2 + ["junction"] + ["dead-end"] * 2
    # moves N, W, S, E of the centre; nbr is the same in the maze's order N, S, W, E
    assert pm.moves[2].tolist() == [0, 1, 4, 3]
    assert pm.nbr[2].tolist() == [0, 4, 1, 3]
    assert pm.dist[0].tolist() == [0, 2, 1, 2, 2]
    pm = parse_patrol_map("#####\n#H..#\n#.#.#\n#...#\n#####")
    assert CELL_KINDS[pm.kind[pm.cell_at(1, 1)]] == "L-turn"
    assert CELL_KINDS[pm.kind[pm.cell_at(1, 2)]] == "corridor"
    assert CELL_KINDS[pm.kind[pm.cell_at(3, 2)]] == "corridor"
    # distances are shortest paths: symmetric, 1 exactly between neighbours
    d = pm.dist
    assert np.array_equal(d, d.T)
    nb = pm.moves >= 0
    src, k = np.nonzero(nb)
    assert np.all(d[src, pm.moves[src, k]] == 1)
    assert np.all(d[d > 1] <= d.max())


@pytest.mark.parametrize(
    "text, where",
    [
        ("#H.#\n#..\n####", "line 2: row has 3 columns"),
        ("#H.#\n#.x#", "line 2, column 3: unknown character 'x'"),
        ("\n\n#H.#\n#.#.\n", "line 4, column 4: free cell not connected"),
        ("#H_#", "no dots"),
        ("#..#", "no home dock"),
        ("\n  \n", "empty map"),
    ],
)
def test_bad_maps_name_line_and_column(text, where):
    with pytest.raises(LctInputError, match=where):
        parse_patrol_map(text, "m.txt")


def test_unknown_map_method_and_config_errors():
    with pytest.raises(LctInputError, match="built-in maps: A, B"):
        load_patrol_map("C")
    with pytest.raises(LctInputError, match="unknown patrol method"):
        parse_patrol_method("dance")
    with pytest.raises(LctInputError, match="1..50"):
        parse_patrol_method("wait:0")
    assert parse_patrol_method("swap").label == "swap:3"
    with pytest.raises(LctInputError, match="home docks"):
        PatrolConfig("B", n_agents=5)
    with pytest.raises(LctInputError, match="gamma"):
        PatrolConfig("B", gamma=1.5)
    with pytest.raises(LctInputError, match="multiplier"):
        PatrolConfig("B", multiplier=0)
    with pytest.raises(LctInputError, match="incremental"):
        PatrolConfig("B", incremental="sometimes")
    with pytest.raises(LctInputError, match="given twice"):
        PatrolConfig("B", methods="wait,wait:4")


def test_frame_shows_dots_agents_and_legend():
    pm = load_patrol_map("B")
    left = pm.dot_value != 0
    left[pm.moves[pm.homes[0], 3]] = False  # eaten next to dock 0
    text = render_frame(pm, [pm.homes[0], 33], left, busy=[False, True])
    rows = text.split("\n")
    assert rows[1][1] == "0" and rows[1][2] == " " and rows[5][5] == "*"
    assert len(rows) == pm.shape[0] and all(len(r) == pm.shape[1] for r in rows)
    assert "wall" in LEGEND and "variable" in LEGEND


# ---------------------------------------------------------------------------
# hand-worked learning steps


def test_initial_values_are_ordered_north_west_or_east_south():
    valid = np.array([[True, True, True, True], [False, True, True, True]])
    q = initial_q(2, valid, multiplier=10)
    assert q.shape == (2, 2, 4, 4)
    assert q[1, 0, 2].tolist() == (10 * BASE_Q).tolist()
    assert np.all(np.isneginf(q[:, 1, :, 0]))  # a wall is never chosen
    u = np.linspace(0, 0.999, 200)
    rows = q[0, 0, 0][None].repeat(200, axis=0)
    assert set(greedy_actions(rows, valid[[0] * 200], u).tolist()) == {0}  # north first
    rows[:, 0] = 5.0  # north tried: its value fell below west and east
    picks = greedy_actions(rows, valid[[0] * 200], u)
    assert set(picks.tolist()) == {1, 3}  # west or east, a coin toss between them
    assert 60 < (picks == 1).sum() < 140
    rows[:, [1, 3]] = 4.0
    assert set(greedy_actions(rows, valid[[0] * 200], u).tolist()) == {2}  # south last


def test_q_update_is_an_average_with_alpha_one_over_n():
    valid = np.ones((2, 4), dtype=bool)
    Q = initial_q(1, valid, multiplier=100)  # N 300, W 200, S 100, E 200
    N = np.zeros(Q.shape, dtype=np.int32)
    one = np.array([0])
    args = dict(agents=one, cells=one, oris=one, acts=np.array([3]), next_cells=np.array([1]))
    # first visit, alpha = 1: Q = r + 0.1 * max Q(s') = 1.5 + 0.1 * 300
    t, d = q_update(Q, N, rewards=np.array([1.5]), terminal=np.array([False]), gamma=0.1, **args)
    assert Q[0, 0, 0, 3] == pytest.approx(31.5) and t[0] == pytest.approx(31.5)
    assert d[0] == pytest.approx(30.0) and N[0, 0, 0, 3] == 1
    # second, alpha = 1/2: the mean of the two targets; a terminal step does not bootstrap
    q_update(Q, N, rewards=np.array([2.5]), terminal=np.array([True]), gamma=0.1, **args)
    assert Q[0, 0, 0, 3] == pytest.approx((31.5 + 2.5) / 2)
    # third, alpha = 1/3, next state (1, E) now holds max 300 still
    q_update(Q, N, rewards=np.array([0.0]), terminal=np.array([False]), gamma=0.1, **args)
    assert Q[0, 0, 0, 3] == pytest.approx((31.5 + 2.5 + 30.0) / 3)
    assert Q[0, 0, 0, :3].tolist() == [300.0, 200.0, 100.0]  # other actions untouched


def test_shaped_reward_terms():
    dot = np.array([1, 1, 0, 4])
    streak = np.array([0, 2, 5, 1])
    so_far = np.array([3, 3, 3, 7])
    eaten, explored = np.array([1, 9, 9, 8]), np.array([2, 12, 12, 16])
    lam = eaten / explored
    assert shaped_reward(dot, streak, so_far, eaten, explored).tolist() == pytest.approx(
        [1 + 0 + lam[0], 1 + 2 + lam[1], 0 + lam[2], 4 + 1 + lam[3]]
    )
    assert shaped_reward(dot, streak, so_far, eaten, explored, "episode").tolist() == (
        pytest.approx([1 + 3 + lam[0], 1 + 3 + lam[1], lam[2], 4 + 7 + lam[3]])
    )
    assert shaped_reward(dot, streak, so_far, eaten, explored, "none").tolist() == (
        pytest.approx(dot + lam)
    )
    assert shaped_reward([0], [0], [0], [0], [0]).tolist() == [0.0]  # nothing explored


def test_first_steps_in_the_simulator_by_hand():
    """A crossing: north first, back (the only way), north again from the new state
    (entered facing south), then west or east; rewards dot + streak + eaten/explored."""
    cfg = PatrolConfig(parse_patrol_map(CROSS), 1, episodes=1, multiplier=100, gamma=0.1)
    for seed in range(4):
        r = simulate_patrol(cfg, seed=seed, trace_steps=6, watch=2)
        pos = r.trace["position"][0, 0]
        assert pos[:4].tolist() == [0, 2, 0, 2]  # N, S (only move), N, S
        assert pos[4] in (1, 3)  # then west or east, before south
        # states explored: (2,N) at the start, (0,N), (2,S), then the new cell
        assert r.trace["reward"][0, 0, :5] == pytest.approx([1 + 1 / 2, 1 / 3, 1 / 3, 1 / 3, 1.5])
        # discounted part: 0.1 * max Q(s'); (0,N) has only S open, still at 100
        assert r.trace["discounted"][0, 0, 0] == pytest.approx(10.0)
        # Q(centre, N, N) after the first step: alpha = 1, so the first target
        assert r.trace["q"][0, 0, 0, 0, 0] == pytest.approx(11.5)
    line = simulate_patrol(PatrolConfig(parse_patrol_map(LINE), 1, 1), seed=0, trace_steps=2)
    # east, east: the second dot in a row earns the streak bonus and ends the episode
    assert line.trace["reward"][0, 0].tolist() == pytest.approx([1 + 1 / 2, 1 + 1 + 2 / 3])
    assert line.trace["discounted"][0, 0].tolist() == pytest.approx([20.0, 0.0])
    assert line.episode_steps.tolist() == [[2]] and line.complete.all()


# ---------------------------------------------------------------------------
# episodes, metrics


def test_episodes_end_when_all_dots_are_eaten():
    cfg = PatrolConfig("B", 2, episodes=3, methods="wait:2", epsilon=0.2)
    r = simulate_patrol(cfg, trials=2, seed=3)
    assert r.complete.all()
    for b in range(2):
        assert r.steps[b] == r.episode_steps[b].sum()
        for e in range(3):
            s, n = r.episode_start[b, e], r.episode_steps[b, e]
            cov = r.coverage[b, s : s + n]
            assert cov[-1] == 1.0 and np.all(cov[:-1] < 1.0)  # ends at the first full cover
            assert np.all(np.diff(cov) >= 0)
        assert np.all(np.isnan(r.coverage[b, r.steps[b] :]))
        assert r.coverage_curves(1).shape == (2, r.episode_steps[:, 1].max())


def test_idleness_by_hand():
    # one dot next to the dock: the agent oscillates dock, dot, dock, ...
    cfg = PatrolConfig(parse_patrol_map("#H.#"), 1, episodes=3)
    r = simulate_patrol(cfg, seed=0)
    assert r.episode_steps.tolist() == [[1, 1, 1]]  # each new dot takes one step
    assert r.idleness_mean[0] == pytest.approx(1 / 3)  # idleness 0, 1, 0
    assert r.idleness_worst[0] == 2  # visited at steps 1 and 3


def test_division_of_labour():
    v = np.zeros((3, 2, 6), dtype=bool)
    v[0, :, :4] = True  # the same cells
    v[1, 0, :3] = v[1, 1, 3:] = True  # disjoint halves
    v[2, 0, :4] = v[2, 1, 2:] = True  # two shared of six
    ov, ex = division_of_labour(v)
    assert ov.tolist() == pytest.approx([1.0, 0.0, 2 / 6])
    assert ex.tolist() == pytest.approx([0.0, 1.0, 4 / 6])
    assert np.isnan(division_of_labour(v[:, :1])[0]).all()


def test_shared_explored_set():
    """Sharing: every dot rewards the team once; alone, each agent is rewarded for every
    dot cell it enters first in the episode, also those others ate (fixed dots only, no
    coordination moves, so every dot is eaten by a learning move, and no streak bonus, so
    the reward's integer part is the dot)."""
    text = load_patrol_map("B").to_text().replace("o", ".")
    for share in (True, False):
        cfg = PatrolConfig(
            parse_patrol_map(text), 3, 1, methods="wait:2", share=share, epsilon=0.2,
            incremental="none",
        )  # fmt: skip
        r = simulate_patrol(cfg, trials=2, seed=11, trace_steps=3000)
        assert r.complete.all() and r.steps.max() <= 3000
        dots = np.nan_to_num(np.floor(r.trace["reward"]))  # λ < 1, dots are worth 1
        per_agent = dots.sum(axis=2)
        entered = (r.visits > 0) & (cfg.map.dot_value != 0)
        if share:
            assert np.all(per_agent.sum(axis=1) == cfg.map.n_dots)
        else:
            assert np.array_equal(per_agent, entered.sum(axis=2))
            assert np.all(per_agent.sum(axis=1) > cfg.map.n_dots)
    assert np.all(np.isfinite(r.overlap)) and np.all((r.overlap >= 0) & (r.overlap <= 1))


def test_homing_recharges():
    cfg = PatrolConfig("B", 2, episodes=1, battery=120, reserve=10, charge_steps=5)
    homes = cfg.map.homes[:2]
    seen = []
    r = simulate_patrol(
        cfg,
        seed=2,
        observer=lambda t, f: seen.append((f["positions"][0].copy(), f["homing"][0].copy())),
    )
    assert r.homing_trips[0] > 0 and r.stranded[0] == 0 and r.complete.all()
    at_home = [(p == homes) & h for p, h in seen]
    assert any(a.any() for a in at_home)  # charging on the dock


# ---------------------------------------------------------------------------
# conflicts and events


def test_swap_exchanges_two_patrollers():
    # the first episode ends with the two face to face (3 dots each), the next starts so
    cfg = PatrolConfig(parse_patrol_map("#H......H#"), 2, 2, methods="swap:3,wait:2")
    r = simulate_patrol(cfg, "swap", seed=0, record_events=True)
    log = r.event_log()
    assert len(log) >= 2
    first = np.argsort(log.start, kind="stable")[:2]
    assert set(log.method[first]) == {"swap:3"}
    assert np.all(log.resolved[first] - log.start[first] == 1)
    assert np.all(log.cost[first] == 2)  # the step aside and the step past
    assert set(log.opponent_method[first]) == {"swap:3"}
    assert set(log.state[first]) == {"corridor/head-on"}


def test_event_log_validates_and_feeds_the_game(tmp_path):
    cfg = PatrolConfig("B", 4, episodes=2)
    r = simulate_patrol(cfg, "rnd", trials=3, seed=4, record_events=True)
    log = r.event_log()
    assert isinstance(log, EventLog) and len(log) == r.conflicts.sum()
    assert set(log.methods) <= set(cfg.labels)
    assert np.all(log.cost >= 0)
    path = tmp_path / "patrol.csv"
    write_events(log, path)
    back = read_events(path)
    assert len(back) == len(log)
    games = lct_games(cell_stats(back, weight=1.0))
    assert games.neg_ei.A.shape == (3, 3)


def test_determinism_and_the_per_agent_reference():
    cfg = PatrolConfig("B", 3, 1, epsilon=0.05, battery=100, max_episode_steps=250)
    a = simulate_patrol(cfg, "ei", trials=2, seed=9, record_events=True)
    assert a.conflicts.min() > 0 and a.homing_trips.min() > 0  # every phase exercised
    b = simulate_patrol(cfg, "ei", trials=2, seed=9, record_events=True)
    assert a.summary() == b.summary() and np.array_equal(a.patrol_q, b.patrol_q)
    c = simulate_patrol(cfg, "ei", trials=2, seed=10)
    assert c.summary() != a.summary()
    ref = simulate_patrol_reference(cfg, "ei", trials=2, seed=9, record_events=True)
    assert ref.summary() == a.summary()
    assert np.array_equal(ref.patrol_q, a.patrol_q) and np.array_equal(ref.q, a.q)
    for k in a.events:
        assert np.array_equal(ref.events[k], a.events[k])


@settings(max_examples=15, deadline=None)
@given(
    q=st.lists(st.integers(0, 3), min_size=4, max_size=4),
    mask=st.lists(st.booleans(), min_size=4, max_size=4).filter(any),
    u=st.floats(0, 0.999),
)
def test_greedy_picks_a_best_open_side(q, mask, u):
    q = np.array([q], dtype=float)
    valid = np.array([mask])
    a = greedy_actions(q, valid, np.array([u]))[0]
    assert valid[0, a] and q[0, a] == q[0][valid[0]].max()


# ---------------------------------------------------------------------------
# command line


def test_cli_runs_writes_events_and_shows_frames(tmp_path, capsys):
    out = tmp_path / "ev.jsonl"
    argv = ["patrol", "--map", "B", "--agents", "3", "--episodes", "2", "--trials", "2"]
    assert main(argv + ["--seed", "1", "--out", str(out), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["simulator"] == "patrol" and s["agents"] == 3 and len(s["episode_steps"]) == 2
    assert len(read_events(out)) == sum(s["conflicts"])
    assert main(argv + ["--show", "--show-every", "50", "--battery", "200"]) == 0
    text = capsys.readouterr().out
    assert "legend:" in text and "step 0: start" in text and "episode ends" in text
    assert "step 50, episode 1" in text and "trips home" in text
    mapfile = tmp_path / "m.txt"
    mapfile.write_text("#H..#\n#.#x#\n")
    for bad, msg in (
        (["--map", str(mapfile)], "line 2, column 4"),
        (["--map", "Z"], "neither a built-in map"),
        (["--out", str(tmp_path / "x.txt")], "unknown file type"),
        (["--agents", "9"], "home docks"),
        (["--selector", "dance"], "selectors of patrol"),
    ):
        assert main(["patrol", "--episodes", "1", *bad]) == 2
        assert msg in capsys.readouterr().err
    assert not (tmp_path / "x.txt").exists()


def test_sweep_task_runs_through_the_sweep(tmp_path):
    task = get_task("patrol")
    params = {**task.defaults, "map": "B", "agents": 2, "episodes": 1, "trials": 2}
    a = task.func(params, 5)
    assert a == task.func(params, 5)
    assert a["simulator"] == "patrol" and len(a["episode_steps"]) == 2
    cfg = parse_config(
        {
            "task": "patrol",
            "out": str(tmp_path / "p.jsonl"),
            "seed": 1,
            "fixed": {"map": "B", "agents": 2, "episodes": 1, "max_episode_steps": 400},
            "grid": {"multiplier": [10.0, 100.0]},
        }
    )
    res = run_sweep(cfg, workers=0, log=lambda m: None)
    assert res.ran == 2 and not res.failed
    rows = [json.loads(x) for x in (tmp_path / "p.jsonl").read_text().splitlines()]
    assert sorted(r["result"]["multiplier"] for r in rows) == [10.0, 100.0]
    with pytest.raises(LctInputError, match="patrol task"):
        task.func({**params, "agents": 9}, 1)


@pytest.mark.parametrize("selector,seed", [("ei", 5), ("msl1", 0)])
def test_an_opponent_without_rows_of_its_own_is_unknown_in_the_log(selector, seed):
    """Two patrollers with short episodes: one blocks the other and never is blocked; its
    name is left out of the other's rows (the schema knows robots with rows only)."""
    cfg = PatrolConfig("A", 2, 3, max_episode_steps=80, incremental="none")
    res = simulate_patrol(cfg, selector, trials=2, seed=seed, record_events=True)
    log = res.event_log()  # validated
    ev = res.events
    order = np.lexsort((ev["start"], ev["agent"]))
    has_rows = np.isin(ev["opponent"][order], ev["agent"])
    assert not has_rows.all()  # the case at hand
    assert np.all((log.opponent == "") == ~has_rows)
