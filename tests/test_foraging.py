"""Tests of the foraging simulator (lctgames.sim.foraging and its selectors)."""

from __future__ import annotations

import hashlib
import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lctgames.cli import main
from lctgames.errors import LctInputError
from lctgames.events import EventLog, read_events, write_events
from lctgames.experiments.foraging import default_demo_events
from lctgames.learning.learners import ei_q_update, epsilon_greedy, init_q
from lctgames.sim.contract import ChoiceSpace
from lctgames.sim.foraging import (
    THESIS_FUEL_LIMIT,
    ForagingConfig,
    choice_space,
    simulate,
    train_acim,
)
from lctgames.sim.foraging.methods import parse_method, parse_methods
from lctgames.sim.foraging.world import Run, respawn_points
from lctgames.sim.selectors import (
    AcimSelector,
    AcimTable,
    EISelector,
    FixedSelector,
    parse_selector,
)
from lctgames.sweep import get_task

# A small, crowded world: many conflicts in few ticks.
SMALL = dict(arena=(6.0, 6.0), n_pucks=12, n_moving=6, minutes=1.0)


def small(**kw) -> ForagingConfig:
    args = dict(SMALL)
    args.update(kw)
    return ForagingConfig(**args)


@pytest.fixture(scope="module")
def runs():
    """A few runs shared by the invariant tests (different selectors, fuel and leaks)."""
    out = {}
    out["rnd"] = simulate(small(n_agents=12), "rnd", trials=3, seed=1, trace_every=1)
    out["ei"] = simulate(small(n_agents=12), "ei:0.3", trials=3, seed=2)
    out["leaky"] = simulate(
        small(n_agents=12, leaks={"noise": 0.5, "repel": 1.0}), "rnd", trials=3, seed=3
    )
    out["fuel"] = simulate(
        small(n_agents=12, minutes=2.0, fuel_limit=8.0, leaks={"aggression": 0.2}),
        "rnd",
        trials=3,
        seed=4,
    )
    out["taskfuel"] = simulate(
        small(n_agents=6, task_fuel=True, fuel_limit=20.0), "noise", trials=2, seed=5
    )
    # pucks that leave the game (the classic world) and the other fuel models
    out["classic"] = simulate(small(n_agents=10, respawn=False), "rnd", trials=2, seed=6)
    out["coordinating"] = simulate(
        small(n_agents=12, fuel_model="coordinating", leaks={"aggression": 0.4}),
        "rnd",
        trials=2,
        seed=7,
        trace_every=1,
    )
    out["distance"] = simulate(
        small(n_agents=12, fuel_model="distance", leaks={"noise": 0.3}),
        "rnd",
        trials=2,
        seed=8,
        trace_every=1,
    )
    out["distance_limit"] = simulate(
        small(n_agents=12, minutes=2.0, fuel_model="distance", fuel_limit=6.0),
        "rnd",
        trials=2,
        seed=9,
    )
    return out


def test_runs_have_conflicts(runs):
    for name, res in runs.items():
        assert len(res.columns["trial"]) > 20, name


def test_pucks_conserved(runs):
    for name, res in runs.items():
        cfg = res.config
        if cfg.respawn:  # every delivered puck comes back: all of them always in play
            assert np.all(res.in_play == cfg.n_pucks), name
        else:
            assert np.all(res.delivered + res.in_play == cfg.n_pucks), name
            assert np.all(res.delivered <= cfg.n_pucks), name
        curve = res.delivered_curve
        assert np.all(np.diff(curve, axis=1) >= 0), name
        assert np.all(curve[:, -1] <= res.delivered), name
    assert not runs["classic"].config.respawn


def test_respawn_keeps_the_supply_and_places_pucks_outside_the_goal():
    # three pucks, twelve robots: without respawning at most 3 could be delivered
    cfg = small(n_agents=12, n_pucks=3, n_moving=0, minutes=2.0)
    res = simulate(cfg, "rnd", trials=2, seed=0)
    assert res.delivered.min() > cfg.n_pucks
    assert np.all(np.isnan(res.finish_time))  # never "all pucks in"
    run = Run(cfg, 1)
    x, y = respawn_points(run, np.random.default_rng(0), 5000)
    gx, gy = cfg.goal_xy
    assert np.all(np.hypot(x - gx, y - gy) >= cfg.goal_radius + 0.3)
    assert x.min() >= 0.1 and x.max() <= cfg.arena[0] - 0.1
    assert y.min() >= 0.1 and y.max() <= cfg.arena[1] - 0.1
    # uniform over the allowed region: both halves of the arena get pucks
    assert 0.4 < np.mean(x < cfg.arena[0] / 2) < 0.6
    with pytest.raises(LctInputError, match="respawn and stop_when_done"):
        small(stop_when_done=True)


def test_some_pucks_are_delivered():
    res = simulate(small(n_agents=8, minutes=3.0), "repel", trials=2, seed=0)
    assert res.delivered.min() > 0


def test_no_overlap_and_inside_arena(runs):
    res = runs["rnd"]
    cfg = res.config
    r = cfg.robot_radius
    pos = res.trace  # (trials, snapshots, robots, 2)
    assert pos.shape[:3] == (3, cfg.n_ticks, cfg.n_agents)
    d = np.linalg.norm(pos[:, :, :, None, :] - pos[:, :, None, :, :], axis=-1)
    n = cfg.n_agents
    d[:, :, np.arange(n), np.arange(n)] = np.inf
    assert d.min() >= 2 * r * (1 - 1e-6)
    w, h = cfg.arena
    assert pos[..., 0].min() >= r - 1e-12 and pos[..., 0].max() <= w - r + 1e-12
    assert pos[..., 1].min() >= r - 1e-12 and pos[..., 1].max() <= h - r + 1e-12
    # robots do move (a frozen world would pass the overlap check trivially)
    step = np.linalg.norm(np.diff(pos, axis=1), axis=-1)
    assert step.max() <= cfg.speed * cfg.dt * (1 + 1e-9)
    assert np.mean(step > 0) > 0.5


def _per_robot_sum(res, values):
    c = res.columns
    out = np.zeros((res.trials, res.config.n_agents))
    np.add.at(out, (c["trial"], c["robot"]), values)
    return out


def test_fuel_accounting_exact(runs):
    for name, res in runs.items():
        cfg = res.config
        c = res.columns
        unit = cfg.fuel_rate * cfg.dt
        leak = np.array([cfg.leak_of(m) for m in cfg.methods])[c["method_index"]] * cfg.dt
        # tank = coordination spending (reported + leak) + task spending
        np.testing.assert_allclose(
            res.fuel, _per_robot_sum(res, c["true_cost"]) + res.task_fuel, rtol=0, atol=1e-9
        )
        np.testing.assert_allclose(
            res.fuel_reported,
            _per_robot_sum(res, c["cost"]) + res.task_fuel * (unit / unit if unit else 0),
            rtol=0,
            atol=1e-9,
        )
        if math.isinf(cfg.fuel_limit) and cfg.fuel_model != "distance":
            # every billed motion tick of a conflict costs exactly one unit, plus the leak
            np.testing.assert_allclose(c["cost"], unit * c["motion_ticks"], atol=1e-9)
            np.testing.assert_allclose(c["true_cost"], (unit + leak) * c["motion_ticks"], atol=1e-9)
        else:
            assert np.all(res.fuel <= cfg.fuel_limit + 1e-9), name
            assert np.all(c["cost"] <= unit * c["motion_ticks"] + 1e-9), name
            assert np.all(c["true_cost"] <= (unit + leak) * c["motion_ticks"] + 1e-9), name
        # leaks are never reported
        assert np.all(c["cost"] <= c["true_cost"] + 1e-12), name
        if cfg.leaks:
            assert np.any(c["true_cost"] > c["cost"] + 1e-9), name
        else:
            np.testing.assert_allclose(c["cost"], c["true_cost"])


def _billed_distance(res, start_xy=None):
    """Per conflict: the distance its robot travelled during the conflict's ticks, in
    full ticks of motion (from the position trace), and a mask of the conflicts it is
    known for (all of them when the start positions are given, else those from tick 1)."""
    cfg = res.config
    pos = res.trace  # positions after each tick
    if start_xy is not None:
        first = np.broadcast_to(np.stack(start_xy, axis=-1), (res.trials, cfg.n_agents, 2))
        pos = np.concatenate([first[:, None], pos], axis=1)
    steps = np.linalg.norm(np.diff(pos, axis=1), axis=-1) / (cfg.speed * cfg.dt)
    steps = np.minimum(steps, 1.0)
    shift = 0 if start_xy is not None else 1  # steps[k - shift] is the motion of tick k
    c = res.columns
    k0 = np.rint(c["start"] / cfg.dt).astype(int)
    k1 = np.rint(c["resolved"] / cfg.dt).astype(int)
    known = k0 >= shift
    billed = np.array(
        [
            steps[t, a - shift : b - shift, r].sum() if ok else np.nan
            for t, r, a, b, ok in zip(c["trial"], c["robot"], k0, k1, known, strict=True)
        ]
    )
    return billed, known


def test_distance_model_bills_the_distance_travelled(runs):
    res = runs["distance"]
    cfg = res.config
    c = res.columns
    unit = cfg.fuel_rate * cfg.dt
    billed, known = _billed_distance(res)
    assert known.sum() > 50
    np.testing.assert_allclose(c["cost"][known], unit * billed[known], rtol=0, atol=1e-9)
    leak = np.array([cfg.leak_of(m) for m in cfg.methods])[c["method_index"]] * cfg.dt
    np.testing.assert_allclose(
        c["true_cost"][known], (unit + leak[known]) * billed[known], rtol=0, atol=1e-9
    )
    # a robot whose move was undone (blocked) pays less than a full tick of motion
    assert np.any(c["cost"] < unit * c["motion_ticks"] - 1e-9)


#: Two robots 1.5 m apart, facing each other, in an empty 10 m x 10 m arena.
HEAD_ON = ([4.0, 5.5], [5.0, 5.0], [0.0, math.pi])


def _head_on(method: str, model: str):
    """The encounter with one fixed method; returns the result and its conflicts that
    ended before the horizon (the last one of each robot is cut off)."""
    cfg = ForagingConfig.classic(
        n_agents=2,
        arena=(10.0, 10.0),
        n_pucks=0,
        n_moving=0,
        minutes=0.5,
        wander_turn=0.0,
        methods=method,
        fuel_model=model,
    )
    res = simulate(cfg, method, trials=1, seed=0, start=HEAD_ON, trace_every=1)
    c = res.columns
    done = c["resolved"] < c["horizon"]
    return res, {k: v[done] for k, v in c.items()}, done


@pytest.mark.parametrize("model", ["motion", "coordinating", "distance"])
def test_fuel_models_on_a_head_on_encounter(model):
    """Hand-built: each method's conflicts cost what that method physically does."""
    dt, r, v = 0.2, 0.247, 0.508
    unit = dt  # fuel_rate 1
    # repel:3 drives back 3 radii at full speed: ceil(3 r / (v dt)) = 8 full ticks
    _, c, _ = _head_on("repel", model)
    ticks = math.ceil(3 * r / (v * dt))
    assert ticks == 8 and len(c["cost"]) >= 10
    np.testing.assert_allclose(c["cost"], unit * ticks, rtol=0, atol=1e-9)
    # aggression that is always meek: a free 1 s stop, then 2 s backing off at full speed
    _, meek, _ = _head_on("aggression:1", model)
    np.testing.assert_allclose(meek["resolved"] - meek["start"], 3.0, atol=1e-9)
    np.testing.assert_allclose(meek["cost"], unit * 2.0 / dt, rtol=0, atol=1e-9)
    # aggression that always pushes: both drive on into each other and are soon blocked
    push, pc, done = _head_on("aggression:0", model)
    billed = _billed_distance(push, HEAD_ON[:2])[0][done]
    expected = {
        "motion": unit * 2.0 / dt,  # every commanded tick, blocked or not
        "coordinating": 0.0,  # the push is the task's own heading: not coordination
        "distance": unit * billed,  # only what the robot really travelled
    }[model]
    np.testing.assert_allclose(pc["cost"], expected, rtol=0, atol=1e-9)
    if model == "distance":
        assert pc["cost"].sum() < 0.2 * unit * 2.0 / dt * len(pc["cost"])


def test_fuel_model_validation_and_summary():
    with pytest.raises(LctInputError, match="fuel_model must be one of"):
        small(fuel_model="telepathy")
    assert small(fuel_model=" Distance ").fuel_model == "distance"
    s = simulate(small(n_agents=3, minutes=0.2), "rnd", trials=1, seed=0).summary()
    assert s["fuel_model"] == "motion" and s["respawn"] is True


def _digest(res) -> str:
    h = hashlib.sha256()
    for a in (res.delivered, res.fuel, res.fuel_reported, res.task_fuel, res.death_time):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    c = res.columns
    for k in ("trial", "robot", "start", "resolved", "cost", "true_cost", "motion_ticks"):
        h.update(np.ascontiguousarray(c[k], dtype=float).tobytes())
    h.update(np.ascontiguousarray(c["method_index"], dtype=float).tobytes())
    return h.hexdigest()[:20]


@pytest.mark.parametrize(
    "kw, selector, digest",
    [
        (dict(n_agents=10, leaks={"noise": 0.3}), "rnd", "d2d04e42f17aae4b8272"),
        (
            dict(n_agents=12, fuel_limit=8.0, leaks={"aggression": 0.2}),
            "ei:0.3",
            "20850fbb8db480bdccd0",
        ),
        (dict(n_agents=6, task_fuel=True, fuel_limit=20.0), "noise", "76533485dfaf3a14ee28"),
    ],
)
def test_motion_model_is_bit_identical_to_the_earlier_simulator(kw, selector, digest):
    """The classic world with the "motion" fuel model reproduces, bit for bit, runs of the
    simulator before the fuel models existed (digests computed at commit 7bb1da4 with
    ``ForagingConfig(**SMALL, **kw)``, its defaults being today's classic preset)."""
    res = simulate(ForagingConfig.classic(**SMALL, **kw), selector, trials=2, seed=3)
    assert _digest(res) == digest


def test_fuel_limit_kills_and_dead_robots_stop(runs):
    res = runs["fuel"]
    cfg = res.config
    c = res.columns
    dead = ~np.isnan(res.death_time)
    assert dead.any()
    np.testing.assert_allclose(res.fuel[dead], cfg.fuel_limit, rtol=0, atol=1e-9)
    assert np.all(res.fuel[~dead] < cfg.fuel_limit)
    # a dead robot starts no conflict at or after its death
    death = res.death_time[c["trial"], c["robot"]]
    after = ~np.isnan(death) & (c["start"] >= death - 1e-9)
    assert not after.any()
    assert np.all(np.isnan(death) | (c["resolved"] <= death + 1e-9))
    assert np.array_equal(res.dead, dead.sum(axis=1))


def test_task_fuel_charged_outside_conflicts(runs):
    res = runs["taskfuel"]
    assert res.task_fuel.sum() > 0
    assert np.all(res.fuel <= res.config.fuel_limit + 1e-9)


def test_event_logs_validate_and_roundtrip(runs, tmp_path):
    for name, res in runs.items():
        log = res.event_log()
        assert isinstance(log, EventLog)
        assert len(log) == len(res.columns["trial"])
        path = tmp_path / f"{name}.csv"
        write_events(log, path)
        back = read_events(path)
        assert len(back) == len(log)
        assert set(back.methods) <= set(res.config.methods)
        c = res.columns
        assert np.all(c["horizon"] == res.config.horizon)
        assert np.all(c["group_size"] == res.config.n_agents)
        assert np.all(c["opponent"] != c["robot"])
        # conflicts of a robot follow each other without overlap
        same = (np.diff(c["trial"]) == 0) & (np.diff(c["robot"]) == 0)
        assert np.all(c["start"][1:][same] >= c["resolved"][:-1][same] - 1e-9)


def test_opponent_method_matches_opponent_row(runs):
    res = runs["rnd"]
    c = res.columns
    key = {}
    for i in range(len(c["trial"])):
        key.setdefault((c["trial"][i], c["robot"][i]), []).append(i)
    checked = 0
    for i in range(len(c["trial"])):
        om = c["opponent_method"][i]
        if not om:
            continue
        # the opponent was coordinating with that method when this conflict began
        rows = key[(c["trial"][i], c["opponent"][i])]
        s = c["start"][i]
        hit = [j for j in rows if c["start"][j] <= s + 1e-9 and c["resolved"][j] > s - 1e-9]
        assert any(c["method"][j] == om for j in hit)
        checked += 1
    assert checked > 10


def test_same_seed_same_result_and_seed_matters():
    cfg = small(n_agents=10, fuel_limit=10.0, leaks={"noise": 0.3})
    a = simulate(cfg, "ei", trials=2, seed=7)
    b = simulate(cfg, "ei", trials=2, seed=7)
    for k in a.columns:
        assert np.array_equal(a.columns[k], b.columns[k]), k
    assert np.array_equal(a.delivered_curve, b.delivered_curve)
    assert np.array_equal(a.fuel, b.fuel)
    assert np.array_equal(np.isnan(a.death_time), np.isnan(b.death_time))
    c = simulate(cfg, "ei", trials=2, seed=8)
    assert not (
        len(c.columns["start"]) == len(a.columns["start"])
        and np.array_equal(c.columns["start"], a.columns["start"])
    )


def test_seed_zero_is_a_seed():
    cfg = small(n_agents=5, minutes=0.5)
    a = simulate(cfg, "rnd", trials=1, seed=0)
    b = simulate(cfg, "rnd", trials=1, seed=0)
    assert np.array_equal(a.columns["start"], b.columns["start"])


def test_fixed_selector_uses_only_its_method():
    cfg = small(n_agents=10, methods="noise,aggression,repel:5")
    res = simulate(cfg, "repel:5", trials=1, seed=0)
    assert set(res.columns["method"]) == {"repel:5"}
    res = simulate(cfg, FixedSelector("aggression"), trials=1, seed=0)
    assert set(res.columns["method"]) == {"aggression"}
    with pytest.raises(LctInputError):
        simulate(cfg, "repel:7", trials=1, seed=0)


def test_method_timing():
    # repel(d) backs away d radii: ceil(d r / (v dt)) ticks; aggression stop+phase
    cfg = small(n_agents=10, methods="repel:5,aggression")
    res = simulate(cfg, "repel:5", trials=2, seed=3)
    c = res.columns
    full = c["resolved"] < c["horizon"]
    ticks = math.ceil(5 * cfg.robot_radius / (cfg.speed * cfg.dt))
    act = (c["resolved"] - c["start"])[full]
    assert np.all(np.isclose(act, ticks * cfg.dt) | (act < ticks * cfg.dt))  # death/cut-off
    assert np.mean(np.isclose(act, ticks * cfg.dt)) > 0.9
    res = simulate(cfg, "aggression", trials=2, seed=3)
    c = res.columns
    full = c["resolved"] < c["horizon"]
    act = (c["resolved"] - c["start"])[full]
    np.testing.assert_allclose(act, cfg.aggression_stop + cfg.aggression_meek)
    # stopping costs nothing: fuel only for the moving phase
    np.testing.assert_allclose(c["cost"][full], cfg.aggression_meek * cfg.fuel_rate, atol=1e-9)


def test_noise_resolves_when_clear():
    # with conflicts all around (not only ahead) a resolved noise conflict leaves no robot
    # within the conflict distance
    cfg = small(n_agents=10, methods="noise", conflict_ahead=False)
    res = simulate(cfg, "noise", trials=1, seed=2, trace_every=1)
    c = res.columns
    thr = (2 + cfg.conflict_distance) * cfg.robot_radius
    pos = res.trace[0]
    done = (c["resolved"] < c["horizon"]) & (c["resolved"] - c["start"] < cfg.max_conflict - 1e-6)
    assert done.sum() > 20
    for i in np.nonzero(done)[0]:
        k = int(round(c["resolved"][i] / cfg.dt))  # resolved at the start of tick k
        p = pos[k - 1]  # positions at the start of tick k
        d = np.linalg.norm(p - p[c["robot"][i]], axis=1)
        d[c["robot"][i]] = np.inf
        assert d.min() >= thr - 1e-9


def test_ei_selector_matches_algorithm_1():
    """The selector's learning equals a hand-run of thesis Algorithm 1 on the shared rule."""
    spec = EISelector(weight=0.3, beta=0.2, rho=0.8, gamma=1.0)
    specs = parse_methods("noise,aggression,repel")
    st = spec.make_state(ChoiceSpace(tuple(m.label for m in specs)), 2, np.random.default_rng(5))
    rng = np.random.default_rng(9)
    ref_q = init_q(2, 3, np.random.default_rng(5))
    ref_rng = np.random.default_rng(9)
    events = [  # (agent, start, end, cost)
        (0, 1.0, 2.0, 1.0),
        (1, 1.5, 4.0, 0.0),
        (0, 5.0, 5.5, 0.5),
        (0, 9.0, 10.0, 0.2),
        (1, 10.0, 11.0, 1.0),
    ]
    prev = {}
    for agent, s, e, cost in events:
        a = np.array([agent])
        got = st.conflict(a, np.array([0]), s, rng)
        if agent in prev:
            ps, pe, pc, pm = prev[agent]
            ei = (pe - ps + 0.3 * pc) / (s - ps)
            ei_q_update(ref_q, a, np.array([pm]), np.array([-ei]), 0.8, 1.0)
        want = epsilon_greedy(ref_q[a], 0.2, ref_rng)
        assert got[0] == want[0]
        np.testing.assert_allclose(st.q[:, 0], ref_q)
        st.resolved(a, e, np.array([cost]))
        prev[agent] = (s, e, cost, int(got[0]))


def test_ei_learns_to_avoid_a_costly_method():
    # with a high fuel weight, EI should prefer aggression's cheap stop over leaky noise
    cfg = small(n_agents=12, minutes=3.0, methods="noise,aggression", leaks={})
    res = simulate(cfg, EISelector(weight=5.0, beta=0.1), trials=2, seed=0)
    c = res.columns
    late = c["start"] > 60
    share_noise = np.mean(c["method"][late] == "noise")
    assert share_noise < 0.5


def test_acim_training_and_choice():
    cfg = small(n_agents=8)
    table = train_acim(cfg, group_sizes=(6, 12), trials=1, minutes=1.0, n_bins=5, seed=0)
    assert table.methods == cfg.methods
    assert table.time.shape == (3, 5) and np.all(table.time > 0)
    assert table.count.sum() > 0
    sel = AcimSelector(table, wt=1.0, wf=0.0)
    st = sel.make_state(choice_space(cfg), 4, np.random.default_rng(0))
    dens = np.array([0, 1, 4, 9])
    got = st.conflict(np.arange(4), dens, 0.0, None)
    want = np.argmin(table.time, axis=0)[np.minimum(dens, 4)]
    assert np.array_equal(got, want)
    # the fuel-aware variant minimizes .7 time + .3 fuel
    st = AcimSelector(table, wt=0.7, wf=0.3).make_state(choice_space(cfg), 4, None)
    want = np.argmin(0.7 * table.time + 0.3 * table.fuel, axis=0)[np.minimum(dens, 4)]
    assert np.array_equal(st.conflict(np.arange(4), dens, 0.0, None), want)
    res = simulate(cfg, sel, trials=1, seed=1)
    res.event_log()
    with pytest.raises(LctInputError, match="trained for methods"):
        AcimSelector(table).make_state(ChoiceSpace(("noise", "repel")), 1, None)
    with pytest.raises(LctInputError, match="table trained off-line"):
        simulate(cfg, "acim", trials=1, seed=1)


def test_acim_table_validation():
    with pytest.raises(LctInputError):
        AcimTable(
            methods=("a", "b"), time=np.ones((3, 2)), fuel=np.ones((2, 2)), count=np.ones((2, 2))
        )
    with pytest.raises(LctInputError):
        AcimTable(methods=("a",), time=[[np.nan]], fuel=[[1.0]], count=[[1.0]])


def test_parse_methods_and_selectors():
    assert parse_method("Repel:5").label == "repel:5"
    assert parse_method("repel").param == 3.0
    assert [s.label for s in parse_methods("noise, aggression,repel:10")] == [
        "noise",
        "aggression",
        "repel:10",
    ]
    for bad in ("foo", "repel:x", "repel:0", "aggression:2", "noise:-1", "repel:nan"):
        with pytest.raises(LctInputError):
            parse_method(bad)
    with pytest.raises(LctInputError):
        parse_methods("repel,repel:3")
    with pytest.raises(LctInputError):
        parse_methods("")
    assert parse_selector("ei:0.3", "forage").weight == 0.3
    assert parse_selector("ei:0.3", "forage").label == "ei:0.3"
    assert parse_selector("rnd", "forage").label == "rnd"
    assert parse_selector("noise", "forage").method == "noise"
    # a fixed method is matched by its identity: repel:3 is the simulated "repel"
    assert parse_selector("repel:3", "forage", methods=("noise", "repel")).label == "repel"
    assert parse_selector("acim:0.7,0.3", "forage").table is None  # trained later
    for bad in ("ei:x", "acim:1", "fixed:", "msl1", "policy:noise", ""):
        with pytest.raises(LctInputError):
            parse_selector(bad, "forage")
    with pytest.raises(LctInputError):
        EISelector(beta=1.5)


def test_unknown_selector_lists_the_selectors_not_the_methods():
    with pytest.raises(LctInputError) as exc:
        parse_selector("foo", "forage", methods=("noise", "repel"))
    msg = str(exc.value)
    assert "selectors of forage" in msg and "rnd" in msg and "acim" in msg and "ei:W" in msg
    assert "(methods: noise, repel)" in msg
    with pytest.raises(LctInputError, match="not among the simulated methods"):
        parse_selector("repel:7", "forage", methods=("noise", "repel"))


@pytest.mark.parametrize(
    "kw",
    [
        dict(n_agents=0),
        dict(n_agents=51),
        dict(n_agents=2.5),
        dict(dt=0),
        dict(dt=0.9),  # a tick would move more than a radius
        dict(minutes=-1),
        dict(arena=(5.0,)),
        dict(arena=(1.0, 1.0)),
        dict(n_moving=50),
        dict(fuel_limit=0),
        dict(fuel_limit=float("nan")),
        dict(leaks={"noise": -1}),
        dict(leaks={"telepathy": 1}),
        dict(methods="noise,foo"),
        dict(n_agents=50, arena=(4.0, 4.0)),
    ],
)
def test_config_rejects_bad_values(kw):
    args = dict(SMALL)
    args.update(kw)
    with pytest.raises(LctInputError):
        ForagingConfig(**args)


def test_thesis_fuel_limit_constant():
    # 500 TeamBots cycles of 0.1 s of motion
    assert THESIS_FUEL_LIMIT == 500 * 0.1


def test_default_demo_events_fills_every_cell():
    log = default_demo_events(seed=0)
    assert isinstance(log, EventLog)
    c = log.columns
    methods = ("aggression", "noise", "repel")
    assert log.methods == methods
    for a in methods:
        for b in methods:
            n = np.sum((c["method"] == a) & (c["opponent_method"] == b))
            assert n >= 100, (a, b, n)
    log2 = default_demo_events(seed=0)
    assert np.array_equal(log2.columns["start"], c["start"])


def test_cli_forage(tmp_path, capsys):
    out = tmp_path / "events.csv"
    rc = main(
        [
            "forage",
            "--agents",
            "8",
            "--selector",
            "ei",
            "--minutes",
            "0.5",
            "--trials",
            "2",
            "--seed",
            "1",
            "--arena",
            "6,6",
            "--out",
            str(out),
            "--json",
        ]
    )
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert data["trials"] == 2 and data["agents"] == 8 and data["simulator"] == "forage"
    assert len(data["delivered"]) == len(data["dead"]) == len(data["conflicts"]) == 2
    assert len(read_events(out)) == data["events"] == sum(data["conflicts"])
    rc = main(
        [
            "forage",
            "--agents",
            "5",
            "--minutes",
            "0.3",
            "--trials",
            "1",
            "--arena",
            "6,6",
            "--selector",
            "acim:0.7,0.3",
            "--fuel-limit",
            "5",
            "--leak",
            "noise=0.5",
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert "delivered" in text and "acim" in text


def test_cli_forage_world_options(capsys):
    def run(*argv):
        assert main(["forage", "--minutes", "0.2", "--trials", "1", "--json", *argv]) == 0
        return json.loads(capsys.readouterr().out)

    d = run()  # the default world: 15 robots, respawning pucks, motion fuel model
    assert d["agents"] == 15 and d["respawn"] is True and d["arena"] == [15.0, 15.0]
    assert d["fuel_model"] == "motion"
    d = run("--preset", "classic")
    assert d["agents"] == 15 and d["respawn"] is False and d["arena"] == [25.0, 25.0]
    d = run("--preset", "slow", "--respawn", "--fuel-model", "coordinating", "--pucks", "9")
    assert d["respawn"] is True and d["fuel_model"] == "coordinating" and d["pucks"] == 9
    d = run("--preset", "aibo", "--minutes", "0.2")
    assert d["agents"] == 3 and d["respawn"] is False
    d = run("--no-respawn", "--agents", "120")
    assert d["respawn"] is False and d["agents"] == 120
    d = run("--pucks", "9")  # half of them move, as in the default world
    assert d["pucks"] == 9
    with pytest.raises(SystemExit) as e:  # argparse refuses an unknown preset
        main(["forage", "--preset", "nowhere"])
    assert e.value.code == 2


@pytest.mark.parametrize(
    "argv",
    [
        ["--agents", "0"],
        ["--methods", "noise,warp"],
        ["--selector", "bogus"],
        ["--trials", "0"],
        ["--leak", "noise"],
        ["--leak", "noise=x"],
        ["--arena", "5"],
        ["--fuel-limit", "-1"],
        ["--speed", "0"],
        ["--goal-radius", "-1"],
        ["--fuel-model", "telepathy"],
        ["--pucks", "-1"],
        ["--agents", "201"],
    ],
)
def test_cli_forage_bad_options_exit_2(argv, cli):
    code, _, err = cli("forage", "--minutes", "0.1", "--trials", "1", *argv)
    assert code == 2
    assert "error" in err and "Traceback" not in err and err.count("\n") == 1


def test_conflicts_start_with_the_opponent_within_the_conflict_distance(runs):
    res = runs["rnd"]
    cfg = res.config
    c = res.columns
    thr = (2 + cfg.conflict_distance) * cfg.robot_radius
    k = np.rint(c["start"] / cfg.dt).astype(int)
    ok = k >= 1
    pos = res.trace[c["trial"][ok], k[ok] - 1]  # positions at the start of tick k
    me = pos[np.arange(ok.sum()), c["robot"][ok]]
    opp = pos[np.arange(ok.sum()), c["opponent"][ok]]
    dist = np.linalg.norm(me - opp, axis=1)
    assert ok.sum() > 20
    assert np.all(dist < thr + 1e-9)


def test_edge_cases_one_robot_and_no_pucks():
    res = simulate(small(n_agents=1, minutes=0.5), "ei", trials=2, seed=0)
    assert len(res.columns["trial"]) == 0  # nobody to meet
    assert len(res.event_log()) == 0
    res = simulate(small(n_agents=6, n_pucks=0, n_moving=0, minutes=0.5), "rnd", trials=1, seed=0)
    assert res.delivered.tolist() == [0] and res.in_play.tolist() == [0]
    res.event_log()


@settings(max_examples=8, deadline=None)
@given(
    n_agents=st.integers(2, 14),
    selector=st.sampled_from(["rnd", "ei", "ei:1", "noise", "aggression", "repel:2"]),
    fuel_limit=st.sampled_from([math.inf, 3.0, 10.0]),
    leak=st.sampled_from([0.0, 0.2, 1.0]),
    respawn=st.booleans(),
    fuel_model=st.sampled_from(["motion", "coordinating", "distance"]),
    seed=st.integers(0, 2**16),
)
def test_invariants_on_random_worlds(
    n_agents, selector, fuel_limit, leak, respawn, fuel_model, seed
):
    cfg = small(
        n_agents=n_agents,
        minutes=0.4,
        methods="noise,aggression,repel:2",
        fuel_limit=fuel_limit,
        leaks={"aggression": leak, "noise": leak / 2},
        respawn=respawn,
        fuel_model=fuel_model,
    )
    res = simulate(cfg, selector, trials=2, seed=seed)
    c = res.columns
    assert np.all(res.in_play + (0 if respawn else res.delivered) == cfg.n_pucks)
    unit = cfg.fuel_rate * cfg.dt
    assert np.all(c["cost"] <= unit * c["motion_ticks"] + 1e-9)
    np.testing.assert_allclose(res.fuel, _per_robot_sum(res, c["true_cost"]), atol=1e-9)
    np.testing.assert_allclose(res.fuel_reported, _per_robot_sum(res, c["cost"]), atol=1e-9)
    assert np.all(res.fuel <= fuel_limit + 1e-9)
    res.event_log()  # validates


def test_opponent_without_rows_of_its_own_is_unknown_in_the_log():
    """Robot 1 of trial 1 is hit but never declares a conflict itself (hypothesis found it,
    with pucks that leave the game)."""
    cfg = small(n_agents=2, minutes=0.4, methods="noise,aggression,repel:2", respawn=False)
    res = simulate(cfg, "rnd", trials=2, seed=1)
    c = res.columns
    log = res.event_log()  # validates
    pairs = set(zip(c["trial"].tolist(), c["robot"].tolist(), strict=True))
    for i in range(len(c["trial"])):
        known = (int(c["trial"][i]), int(c["opponent"][i])) in pairs
        assert log.columns["opponent"][i] == (str(c["opponent"][i]) if known else "")
    assert "" in set(log.columns["opponent"].tolist())  # the case is really exercised


def test_finish_time_is_each_trials_own_last_delivery():
    # Regression: a delivery in one trial used to overwrite the finish time of every
    # trial that had already delivered all its pucks (stop_when_done off; pucks that
    # leave the game, so a trial can finish).
    cfg = small(n_pucks=3, n_moving=0, minutes=4.0, n_agents=8, record_every=0.2, respawn=False)
    res = simulate(cfg, "rnd", trials=4, seed=3)
    done = res.delivered == 3
    assert done.sum() >= 2
    curve = res.delivered_curve
    for t in np.flatnonzero(done):
        first_full = res.times[np.argmax(curve[t] >= 3)]
        # the finish time lies in the sampling interval where the curve reaches 3
        assert first_full - 0.2 - 1e-9 <= res.finish_time[t] <= first_full + 1e-9


def test_sweep_task_takes_the_world_and_the_fuel_model():
    task = get_task("forage")
    params = {**task.defaults, "agents": 3, "minutes": 0.2, "trials": 1}
    out = task.func({**params, "preset": "classic", "fuel_model": "distance"}, 1)
    assert out["respawn"] is False and out["fuel_model"] == "distance"
    assert out["arena"] == [25.0, 25.0]
    assert task.func(params, 1)["respawn"] is True  # the default world
    with pytest.raises(LctInputError, match="unknown foraging preset"):
        task.func({**params, "preset": "mars"}, 1)
