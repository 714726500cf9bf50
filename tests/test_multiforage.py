"""Tests of Balch's multi-foraging domain (lctgames.sim.multiforage and its modules)."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lctgames.errors import LctInputError
from lctgames.events import read_events, write_events
from lctgames.events.ei import event_ei
from lctgames.experiments.multiforage import cell_stats, diversity_performance, findings, pool
from lctgames.sim.contract import ConflictResult, SimResult
from lctgames.sim.multiforage import (
    BEHAVIOURS,
    FEATURES,
    N_STATES,
    MultiForageConfig,
    engine,
    hand_coded_policy,
    make_environments,
    perceive,
    policy_q,
    run_teams,
    simulate,
    state_bits,
)
from lctgames.sim.multiforage.learning import QTables
from lctgames.sim.multiforage.rewards import (
    parse_reward,
    r_event,
    r_global,
    r_local,
    r_progress,
    r_shaped,
    step_rewards,
)
from lctgames.sim.multiforage.world import Setup, World, gripper, move
from lctgames.sweep import get_task

CFG = MultiForageConfig()
SHORT = MultiForageConfig(minutes=1.0)
B_ = {f: BEHAVIOURS.index(f) for f in BEHAVIOURS}


def bits_of(state) -> set[str]:
    return {f for f, on in state_bits(state).items() if bool(on)}


# --- rewards on hand-built situations ----------------------------------------------------


def test_local_and_global_rewards():
    delivered = np.array([[True, False, False], [False, False, False]])
    assert r_local(delivered).tolist() == [[1, -1, -1], [-1, -1, -1]]
    # global: every member of a team where anyone delivered
    assert r_global(delivered).tolist() == [[1, 1, 1], [-1, -1, -1]]
    # a padding slot's delivery (impossible in the simulator) does not count
    assert r_global(delivered, active=[[False, True, True]] * 2).tolist()[0] == [-1, -1, -1]


def test_event_reward_cases_in_order():
    d = np.array([1, 0, 0, 0, 1], dtype=bool)
    p = np.array([0, 1, 0, 0, 0], dtype=bool)
    x = np.array([0, 0, 1, 0, 0], dtype=bool)
    assert r_event(d, p, x).tolist() == [1, 1, -3, -1, 1]


def test_progress_reward():
    carrying = np.array([True, True, True, False, False])
    before = np.array([2.0, 2.0, 2.0, 2.0, 2.0])
    after = np.array([1.9, 2.1, 2.0, 1.0, 3.0])
    assert r_progress(carrying, before, after).tolist() == [0.5, -0.5, 0.0, 0.0, 0.0]


def test_shaped_is_event_plus_progress():
    # carried towards the bin and delivered there: 1 + 0.5; dropped moving away: -3 - 0.5;
    # picked up (not carrying during the step): 1; nothing, wandering: -1
    got = r_shaped(
        delivered=[True, False, False, False],
        picked=[False, False, True, False],
        dropped=[False, True, False, False],
        carrying=[True, True, False, False],
        dist_before=[1.0, 1.0, 0.0, 0.0],
        dist_after=[0.9, 1.1, 5.0, 5.0],
    )
    assert got.tolist() == [1.5, -3.5, 1.0, -1.0]


def test_step_rewards_per_team_and_ei_penalty():
    shape = (4, 2)
    z = np.zeros(shape, dtype=bool)
    delivered = z.copy()
    delivered[:, 0] = True
    ei = np.array([[np.nan, 0.25]] * 4)
    r = step_rewards(
        [0, 1, 2, 3],
        [0.0, 2.0, 0.0, 1.0],
        delivered=delivered,
        picked=z,
        dropped=z,
        carrying=z,
        dist_before=np.zeros(shape),
        dist_after=np.zeros(shape),
        closed_ei=ei,
    )
    assert r.tolist() == [[1, -1], [1, 1 - 2 * 0.25], [1, -1], [0, -0.25]]


def test_reward_names():
    assert parse_reward("local").name == "local"
    assert parse_reward(" Shaped+EI:0.5 ") == parse_reward("shaped+ei:0.5")
    assert parse_reward("global+ei").ei == 1.0
    assert parse_reward("ei:2").base == "none"
    for name in ("local", "global", "shaped", "ei", "ei:2", "local+ei", "shaped+ei:0.5"):
        assert parse_reward(parse_reward(name).name).name == parse_reward(name).name
    for bad in ("loca", "local+fuel", "ei:x", "ei:0", "local+ei:-1", ""):
        with pytest.raises(LctInputError):
            parse_reward(bad)


# --- perceptual state ----------------------------------------------------------------------


def _see(cfg, robots, attractors, *, carry=None, free=None, heading=None):
    x = np.array([[p[0] for p in robots]], dtype=float)
    y = np.array([[p[1] for p in robots]], dtype=float)
    ax = np.array([[p[0] for p in attractors]], dtype=float)
    ay = np.array([[p[1] for p in attractors]], dtype=float)
    cc = np.array([carry if carry is not None else [-1] * len(robots)])
    fr = np.array([free if free is not None else [True] * len(attractors)])
    hd = None if heading is None else np.array([heading], dtype=float)
    s, (nr, nb) = perceive(cfg, x, y, cc, ax, ay, fr, hd)
    return s[0], nr[0], nb[0]


def test_perceptual_bits_on_hand_built_situations():
    cfg = MultiForageConfig(n_red=2, n_blue=2, fov=360.0)
    # home (5, 5), home zone radius 3, vision 2; red bin [3.5, 4.5] x [4.5, 5.5]
    atts = [(5.0, 9.5), (1.0, 1.0), (5.0, 7.6), (9.0, 1.0)]  # red, red, blue, blue
    s, nr, nb = _see(cfg, [(5.0, 8.5), (4.0, 5.0), (9.5, 9.5)], atts, carry=[-1, 0, 1])
    # robot 0, outside the home zone: a red one outside it, a blue one inside it
    assert bits_of(s[0]) == {"red_visible", "red_visible_outside_homezone", "blue_visible"}
    assert (nr[0], nb[0]) == (0, 2)
    # robot 1 in the red bin holding red: nothing visible within 2 m
    assert bits_of(s[1]) == {"red_in_gripper", "close_to_homezone", "close_to_red_bin"}
    assert (nr[1], nb[1]) == (-1, -1)
    # robot 2 in a corner holding blue
    assert bits_of(s[2]) == {"blue_in_gripper"}
    # an attractor that is not free (carried, delivered) is not seen
    s, nr, nb = _see(cfg, [(5.0, 8.5)], atts, free=[False, True, True, True])
    assert bits_of(s[0]) == {"blue_visible"} and nr[0] == -1


def test_bin_reach_and_vision_edges():
    cfg = MultiForageConfig(n_red=1, n_blue=1, fov=360.0)
    reach = cfg.bin_reach  # robot radius + 0.1
    top = 5.5  # top edge of both bins
    s, _, _ = _see(cfg, [(4.0, top + reach - 1e-6), (4.0, top + reach + 1e-6)], [(9, 9), (9, 9)])
    assert "close_to_red_bin" in bits_of(s[0]) and "close_to_red_bin" not in bits_of(s[1])
    s, _, _ = _see(cfg, [(6.0, 5.0)], [(9, 9), (9, 9)])
    assert bits_of(s[0]) == {"close_to_homezone", "close_to_blue_bin"}
    s, _, _ = _see(cfg, [(1.0, 1.0), (1.0, 1.0)], [(1.0, 1.0 + 2.0 - 1e-9), (1.0, 3.0 + 1e-6)])
    assert bits_of(s[0]) == {"red_visible", "red_visible_outside_homezone"}


def test_field_of_view():
    cfg = MultiForageConfig(n_red=1, n_blue=1, fov=90.0)
    atts = [(3.0, 2.0), (1.0, 2.0)]  # red ahead (east), blue behind
    s, _, _ = _see(cfg, [(2.0, 2.0)], atts, heading=[0.0])
    assert {"red_visible", "blue_visible"} & bits_of(s[0]) == {"red_visible"}
    s, _, _ = _see(cfg, [(2.0, 2.0)], atts, heading=[math.pi])
    assert {"red_visible", "blue_visible"} & bits_of(s[0]) == {"blue_visible"}
    # 44 degrees off the heading is inside a 90-degree cone, 46 is not
    for deg, seen in ((44, True), (46, False)):
        a = math.radians(deg)
        s, _, _ = _see(cfg, [(2.0, 2.0)], [(2 + math.cos(a), 2 + math.sin(a)), (9, 9)], heading=[0])
        assert ("red_visible" in bits_of(s[0])) is seen
    with pytest.raises(LctInputError, match="heading"):
        _see(cfg, [(2.0, 2.0)], atts)


def test_state_bits_round_trip():
    s = np.arange(N_STATES)
    b = state_bits(s)
    assert sum(b[f].astype(int) << k for k, f in enumerate(FEATURES)).tolist() == s.tolist()


# --- Q tables and policy changes -------------------------------------------------------


def test_q_update_and_policy_change():
    q = np.zeros((2, 3, 2))
    q[0, 1] = [1.0, 0.9]
    q[1, 1] = [1.0, 0.0]
    qt = QTables(2, 3, 2, alpha=0.5, gamma=0.9, rng=None, q=q)
    # agent 0: Q[1,1] = 0.9 + 0.5 (2 + 0.9 * max Q[2] - 0.9) = 1.45 > 1.0: policy change
    # agent 1: Q[1,1] = 0 + 0.5 (1 + 0 - 0) = 0.5 < 1.0: no change
    changed = qt.update([0, 1], [1, 1], [1, 1], np.array([2.0, 1.0]), [2, 2])
    assert qt.Q[0, 1, 1] == pytest.approx(1.45) and qt.Q[1, 1, 1] == pytest.approx(0.5)
    assert changed.tolist() == [True, False]


@given(seed=st.integers(0, 10_000))
def test_policy_changes_agree_with_a_full_table_reference(seed):
    rng = np.random.default_rng(seed)
    n, S, A = 3, 4, 3
    qt = QTables(n, S, A, alpha=0.7, gamma=0.9, rng=rng)
    ref = qt.Q.copy()
    counted = np.zeros(n, dtype=int)
    expect = np.zeros(n, dtype=int)
    for _ in range(40):
        s, a, s2 = rng.integers(0, S, n), rng.integers(0, A, n), rng.integers(0, S, n)
        r = rng.normal(size=n)
        before = ref.argmax(axis=2)
        for i in range(n):  # one agent at a time, the textbook rule
            ref[i, s[i], a[i]] += 0.7 * (r[i] + 0.9 * ref[i, s2[i]].max() - ref[i, s[i], a[i]])
        expect += np.any(ref.argmax(axis=2) != before, axis=1)
        counted += qt.update(np.arange(n), s, a, r, s2)
        np.testing.assert_allclose(qt.Q, ref)
    assert counted.tolist() == expect.tolist()


# --- world mechanics on hand-built situations -------------------------------------------


def _setup(cfg, robots, attractors, obstacles=None):
    B, N = 1, len(robots)
    obst = np.zeros((1, 0, 2)) if obstacles is None else np.array([obstacles], dtype=float)
    su = Setup(
        cfg,
        np.zeros(B, dtype=np.int64),
        np.zeros(B),
        np.ones((B, N), dtype=bool),
        obst,
        np.array([attractors], dtype=float),
        np.array([robots], dtype=float),
    )
    w = World.fresh(su, np.random.default_rng(0))
    return su, w


def test_gripper_delivers_drops_and_picks_up():
    cfg = MultiForageConfig(n_red=3, n_blue=1, n_obstacles=0)
    robots = [(4.0, 5.0), (6.0, 5.0), (8.0, 8.0), (8.1, 8.0)]  # red bin, blue bin, field
    su, w = _setup(cfg, robots, [(0, 0), (0, 0), (8.2, 8.1), (2, 2)])
    w.carry[0] = [0, 1, -1, -1]
    w.astate[0, :2] = 1
    act = np.array([[B_["wander"], B_["stay_near_home"], B_["acquire_red"], B_["acquire_red"]]])
    near_r = np.array([[-1, -1, 2, 2]])  # both field robots reach for red attractor 2
    near_b = np.full((1, 4), -1)
    delivered, dropped, picked = gripper(su, w, act, w.carry_colour(su), near_r, near_b)
    assert delivered.tolist() == [[True, False, False, False]]
    assert dropped.tolist() == [[False, True, False, False]]  # red in the blue bin
    assert picked.tolist() == [[False, False, True, False]]  # the lower index wins
    assert w.astate.tolist() == [[2, 0, 1, 0]] and w.delivered.tolist() == [1]
    assert (w.ax[0, 1], w.ay[0, 1]) == (6.0, 5.0)  # dropped where the robot was
    assert w.carry.tolist() == [[-1, -1, 2, -1]]
    # deliver behaviours keep the gripper closed, even in the bin
    su, w = _setup(cfg, robots[:1], [(0, 0), (0, 0), (9, 9), (2, 2)])
    w.carry[0, 0] = 0
    out = gripper(
        su, w, np.array([[B_["deliver_red"]]]), w.carry_colour(su), near_b[:, :1], near_b[:, :1]
    )
    assert not any(a.any() for a in out) and w.carry[0, 0] == 0


def test_moves_into_robots_obstacles_and_walls_are_stopped():
    cfg = MultiForageConfig(n_red=1, n_blue=1)
    r = cfg.robot_radius
    step = cfg.speed * cfg.dt
    # two robots facing each other a little more than a diameter apart; a robot against
    # an obstacle; a robot at the wall
    gap = 2 * r + 0.5 * step
    robots = [(2.0, 2.0), (2.0 + gap, 2.0), (7.0, 2.0), (r + 0.01, 8.0)]
    obstacle = (7.0 + cfg.obstacle_radius + r + 0.5 * step, 2.0)
    su, w = _setup(cfg, robots, [(9, 9), (9, 9)], [obstacle])
    ux = np.array([[1.0, -1.0, 1.0, -1.0]])
    uy = np.zeros((1, 4))
    x0, y0 = w.x.copy(), w.y.copy()
    d2 = (x0[:, :, None] - x0[:, None, :]) ** 2 + (y0[:, :, None] - y0[:, None, :]) ** 2
    d2[:, range(4), range(4)] = np.inf
    move(su, w, ux, uy, d2)
    assert w.x[0, :3].tolist() == x0[0, :3].tolist()  # both undone, and the obstacle's
    assert w.x[0, 3] == pytest.approx(r)  # clipped at the wall
    # moving apart is fine
    su, w = _setup(cfg, robots[:2], [(9, 9), (9, 9)])
    move(su, w, -ux[:, :2], uy[:, :2], d2[:, :2, :2])
    assert w.x[0].tolist() == pytest.approx([2.0 - step, 2.0 + gap + step])


# --- environments ------------------------------------------------------------------------


def test_environments_follow_the_seed_layout():
    env = make_environments(CFG, 3, max_robots=8, seed=5)
    assert env.obstacles.shape == (3, 5, 2) and env.attractors.shape == (3, 40, 2)
    # five 1 m^2 obstacles: 5% of the 10 m x 10 m field
    assert 5 * math.pi * CFG.obstacle_radius**2 / 100.0 == pytest.approx(0.05)
    r, ro = CFG.robot_radius, CFG.obstacle_radius
    for e in range(3):
        d_ao = np.linalg.norm(env.attractors[e][:, None] - env.obstacles[e][None], axis=2)
        d_ro = np.linalg.norm(env.robots[e][:, None] - env.obstacles[e][None], axis=2)
        d_rr = np.linalg.norm(env.robots[e][:, None] - env.robots[e][None], axis=2)
        assert d_ao.min() > ro and d_ro.min() > ro + r
        assert d_rr[np.triu_indices(8, 1)].min() > 2 * r
    # environment e does not depend on how many there are, nor on the team size
    small = make_environments(CFG, 2, max_robots=3, seed=5)
    np.testing.assert_array_equal(small.obstacles, env.obstacles[:2])
    np.testing.assert_array_equal(small.attractors, env.attractors[:2])
    np.testing.assert_array_equal(small.robots, env.robots[:2, :3])


# --- whole runs --------------------------------------------------------------------------


@pytest.fixture(scope="module")
def run():
    return run_teams(
        SHORT, ["local", "shaped", "global+ei"], [1, 6], trials=2, train=3, evaluate=2, seed=7
    )


def test_same_seed_same_result_and_another_seed_differs(run):
    again = run_teams(
        SHORT, ["local", "shaped", "global+ei"], [1, 6], trials=2, train=3, evaluate=2, seed=7
    )
    for name in ("delivered", "delivered_train", "policy_changes", "q", "visits"):
        np.testing.assert_array_equal(getattr(run, name), getattr(again, name))
    for k, v in run.columns.items():
        np.testing.assert_array_equal(v, again.columns[k])
    other = run_teams(
        SHORT, ["local", "shaped", "global+ei"], [1, 6], trials=2, train=3, evaluate=2, seed=8
    )
    assert not np.array_equal(run.q, other.q)


def test_result_shapes_and_padding(run):
    assert run.teams == 3 * 2 * 2
    assert run.cells() == [(r, n) for r in ("local", "shaped", "global+ei") for n in (1, 6)]
    one = run.n_agents == 1
    # padding slots of the one-robot teams never act
    assert not run.policy_changes[one, 1:].any() and not run.visits[one, 1:].any()
    assert (run.visits[:, :1].sum(axis=2) == 2 * SHORT.n_steps).all()
    assert run.policy_changes[:, :1, 0].min() > 0  # random tables change at once
    assert set(run.columns["robot"][np.isin(run.columns["team"], np.flatnonzero(one))]) == set()


def test_event_log_validates_and_round_trips(run, tmp_path, cli):
    log = run.event_log()
    assert len(log) > 0
    assert set(log.methods) <= set(BEHAVIOURS)
    assert set(np.unique(log.group_size)) == {6}
    assert np.all(log.horizon == SHORT.horizon)
    assert {int(s) for s in log.state} <= set(range(N_STATES))
    path = tmp_path / "events.csv"
    write_events(log, path)
    back = read_events(path)
    assert len(back) == len(log) and back.methods == log.methods
    code, out, err = cli("build", path, "--out", tmp_path / "game.json")
    assert code == 0, err


def test_in_loop_ei_is_the_event_log_ei(monkeypatch):
    seen = []
    real = engine.step_rewards

    def spy(*args, **kw):
        seen.append(kw["closed_ei"].copy())
        return real(*args, **kw)

    monkeypatch.setattr(engine, "step_rewards", spy)
    res = run_teams(SHORT, ["ei"], [6], trials=2, train=1, evaluate=1, seed=3, log_events="all")
    n = SHORT.n_steps
    ei = event_ei(res.event_log(phase="all"))
    c = res.columns
    same = (np.diff(c["team"]) == 0) & (np.diff(c["robot"]) == 0)
    same &= (np.diff(c["trial"]) == 0) & (np.diff(c["phase"]) == 0)
    rows = np.flatnonzero(same)
    assert len(rows) > 10
    for i in rows:  # the cycle of event i closes when event i + 1 starts
        t = c["phase"][i + 1] * 1 + c["trial"][i + 1]  # train=1: eval trial 0 is trial 1
        step = int(round(c["start"][i + 1] / SHORT.dt))
        got = seen[t * n + step][c["team"][i + 1], c["robot"][i + 1]]
        assert got == pytest.approx(ei[i], abs=1e-12)
    assert sum(np.isfinite(a).sum() for a in seen) == len(rows)


def test_no_learning_no_policy_changes():
    frozen = replace(SHORT, alpha=0.0)
    res = run_teams(frozen, "local", 3, trials=1, train=2, evaluate=1, seed=1)
    assert not res.policy_changes.any()
    still = replace(SHORT, eval_learning=False)
    res = run_teams(still, "local", 3, trials=1, train=2, evaluate=2, seed=1)
    assert res.policy_changes[:, :, :2].any() and not res.policy_changes[:, :, 2:].any()


def test_hand_coded_policy_forages_and_random_policies_do_not():
    cfg = replace(CFG, eval_learning=False)
    hand = run_teams(
        cfg,
        "local",
        2,
        trials=1,
        train=0,
        evaluate=1,
        seed=2,
        q_init=policy_q(hand_coded_policy()),
    )
    rand = run_teams(cfg, "local", 2, trials=1, train=0, evaluate=1, seed=2)
    assert hand.delivered[0, 0] >= 15 > rand.delivered[0, 0]


def test_summary(run):
    s = run.summary()
    assert s["train"] == 3 and s["evaluate"] == 2 and s["trials"] == 2
    cell = {(c["reward"], c["n_agents"]): c for c in s["cells"]}
    assert cell[("local", 1)]["hierarchic_entropy"]["mean"] == 0.0
    six = cell[("shaped", 6)]
    assert 0.0 <= six["entropy"]["mean"] <= math.log2(6)
    assert six["delivered"]["count"] == 2 and len(six["policy_changes"]) == 5
    lo, hi = six["delivered"]["ci95"]
    assert lo <= six["delivered"]["mean"] <= hi


def test_simulate_is_one_cell_and_bad_input_is_refused():
    res = simulate(replace(SHORT, n_agents=2), "shaped", trials=1, train=1, evaluate=1, seed=0)
    assert res.cells() == [("shaped", 2)]
    for kw in (
        dict(rewards=["local", "local"]),
        dict(agents=[0]),
        dict(evaluate=0),
        dict(log_events="some"),
        dict(q_init=np.zeros((3, 3))),
    ):
        args = dict(rewards="local", agents=2, trials=1, train=0, evaluate=1)
        args.update(kw)
        with pytest.raises(LctInputError):
            run_teams(SHORT, **args)
    for bad in (dict(speed=1.0), dict(field=(2, 2)), dict(fov=0), dict(gamma=2)):
        with pytest.raises(LctInputError):
            MultiForageConfig(**bad)


# --- command line --------------------------------------------------------------------------


def test_cli_json_and_event_log(tmp_path, cli):
    out = tmp_path / "ev.csv"
    args = ["--agents", "1,3", "--reward", "local,shaped+ei", "--train", "1", "--evaluate", "1"]
    args += ["--trials", "2", "--minutes", "1", "--seed", "4", "--log", "all"]
    code, text, err = cli("multiforage", *args, "--out", out, "--json")
    assert code == 0, err
    doc = json.loads(text)
    assert doc["rewards"] == ["local", "shaped+ei"] and doc["trials"] == 2
    assert [(c["reward"], c["n_agents"]) for c in doc["cells"]] == [
        ("local", 1),
        ("local", 3),
        ("shaped+ei", 1),
        ("shaped+ei", 3),
    ]
    assert doc["events"] == len(read_events(out)) > 0
    code, text, err = cli("multiforage", *args)
    assert code == 0 and "hierarchic" in text, err


@pytest.mark.parametrize(
    "bad, message",
    [
        (["--agents", "a-b"], "--agents"),
        (["--agents", "0"], "team size"),
        (["--reward", "selfish"], "unknown reward"),
        (["--evaluate", "0"], "--evaluate"),
        (["--threshold", "2"], "--threshold"),
    ],
)
def test_cli_bad_options_exit_2(cli, bad, message):
    code, _, err = cli("multiforage", "--train", "0", "--evaluate", "1", "--minutes", "0.1", *bad)
    assert code == 2 and message in err and "Traceback" not in err


# --- the study: pooling runs and judging the paper's claims ------------------------------


def _record(perf, div, changes, teams=4, seed=0):
    """A multiforage record whose cells have the given means (small noise per team)."""
    rng = np.random.default_rng(seed)
    cells = []
    for (rw, n), p in perf.items():
        cells.append(
            {
                "reward": rw,
                "n_agents": n,
                "team_delivered": (p + rng.normal(0, 0.1, teams)).tolist(),
                "team_entropy": (div[(rw, n)] + rng.normal(0, 0.01, teams)).tolist(),
                "team_hierarchic_entropy": (div[(rw, n)] + rng.normal(0, 0.01, teams)).tolist(),
                "team_policy_changes": (changes[rw] + rng.normal(0, 0.1, (teams, 6))).tolist(),
                "team_delivered_train": np.zeros((teams, 5)).tolist(),
            }
        )
    return {"cells": cells}


def test_pool_and_the_seed_claims():
    sizes = (2, 4, 8)
    # the paper's picture: local = shaped > global; diversity global > local > shaped
    perf = {(r, n): {"local": 10, "shaped": 10, "global": 6}[r] + n for r in SEED3 for n in sizes}
    div = {
        (r, n): {"global": 0.9, "local": 0.5, "shaped": 0.2}[r] * n for r in SEED3 for n in sizes
    }
    changes = {"local": 50.0, "global": 60.0, "shaped": 20.0}
    pooled = pool([_record(perf, div, changes, seed=1), _record(perf, div, changes, seed=2)])
    assert len(pooled[("local", 4)]["delivered"]) == 8  # two runs of four teams
    rows = cell_stats(pooled)
    assert {(r["reward"], r["n_agents"]) for r in rows} == set(perf)
    found = findings(pooled)
    assert [f["holds"] for f in found[:3]] == [True, True, True], found
    # bigger teams deliver more and are more diverse: negative only within sizes
    dp = diversity_performance(pooled)
    assert dp["within_size"]["r"] < -0.8 and dp["cells"]["r"] > 0 and dp["cells"]["n"] == 9
    assert found[3]["holds"] == "partly"
    flat = pool(
        [
            _record(
                {k: v - k[1] for k, v in perf.items()},
                {k: v / k[1] for k, v in div.items()},
                changes,
            )
        ]
    )
    assert findings(flat)[3]["holds"] is True
    # the opposite picture is refused claim by claim
    flip = {k: 20 - v for k, v in perf.items()}
    pooled = pool([_record(flip, div, {"local": 5.0, "global": 1.0, "shaped": 9.0})])
    found = findings(pooled)
    assert found[0]["holds"] == "partly"  # local ≈ shaped still, but both below global
    assert found[1]["holds"] is False
    assert found[3]["holds"] is not True


SEED3 = ("local", "global", "shaped")


# --- the simulator contract and the sweep task ---------------------------------------------


def test_simulate_keeps_the_simulator_contract():
    cfg = replace(SHORT, n_agents=3)
    calls = []
    res = simulate(
        cfg,
        "shaped",
        trials=2,
        train=1,
        evaluate=1,
        seed=7,
        progress=lambda d, t: calls.append((d, t)),
    )
    assert isinstance(res, SimResult) and isinstance(res, ConflictResult)
    assert res.trials == 2 and res.config is cfg and res.seed == 7 and res.selector == "shaped"
    assert calls[0] == (0, 2) and calls[-1] == (2, 2)
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:], strict=False))
    s = res.summary()
    assert {"simulator", "selector", "methods", "agents", "trials", "seed"} <= set(s)
    assert s["simulator"] == "multiforage" and s["agents"] == 3 and s["trials"] == 2
    assert len(s["delivered"]) == 2 and s["methods"] == list(BEHAVIOURS)
    assert json.loads(json.dumps(s)) == s
    assert set(res.event_log().methods) <= set(s["methods"])
    again = simulate(cfg, "shaped", trials=2, train=1, evaluate=1, seed=7)
    assert again.summary() == s
    # the final tables are valid initial tables of the next run
    more = simulate(cfg, "shaped", trials=2, train=0, evaluate=1, seed=8, q_init=res.q)
    assert more.q.shape == res.q.shape
    with pytest.raises(LctInputError, match="q_init"):
        simulate(cfg, "shaped", trials=1, train=0, evaluate=1, seed=8, q_init=res.q)


def test_sweep_task_runs_pools_and_is_reproducible():
    task = get_task("multiforage")
    params = {**task.defaults, "rewards": ["local", "ei"], "agents": [2], "trials": 2}
    params.update(train=1, evaluate=1, minutes=0.5)
    a = task.func(params, 5)
    assert a == task.func(params, 5)
    pooled = pool([a, task.func(params, 6)])
    assert set(pooled) == {("local", 2), ("ei", 2), ("hand-coded", 2)}
    assert len(pooled[("ei", 2)]["delivered"]) == 4
    assert pooled[("local", 2)]["policy_changes"].shape == (4, 2)
