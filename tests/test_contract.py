"""Every registered simulator keeps the simulator contract (lctgames.sim.contract).

A new simulator adds a tiny world to ``TINY`` (its name -> config keywords and extra
``simulate`` keywords); the tests then check its registration, its result protocol, its
summary, its event log, its progress calls and its determinism.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from lctgames.core.validation import concrete_seed
from lctgames.errors import LctInputError
from lctgames.events import EventLog
from lctgames.sim.contract import (
    ChoiceSpace,
    ConflictResult,
    SimResult,
    SimulatorInfo,
    get_simulator,
    register_simulator,
    simulators,
)
from lctgames.sim.selectors import SELECTOR_SYNTAX, parse_selector

#: name -> (config keywords, simulate keywords) of a world that runs in well under a second
TINY = {
    "forage": (dict(n_agents=6, minutes=0.3, arena=(5.0, 5.0), n_pucks=6, n_moving=2), {}),
    "maze": (dict(maze="two", n_agents=6, steps=60), dict(record_events=True)),
    "paths": (dict(n_agents=4, runs=5), {}),
    "patrol": (dict(map="B", n_agents=4, episodes=1), dict(record_events=True)),
}

REQUIRED = {"simulator", "selector", "methods", "agents", "trials", "seed"}


def test_every_built_in_simulator_is_registered_and_tested_here():
    assert set(simulators()) >= set(TINY)
    assert set(TINY) >= {
        n for n, s in simulators().items() if s.simulate.__module__.startswith("lctgames.")
    }


@pytest.mark.parametrize("name", sorted(TINY))
def test_registration(name):
    info = get_simulator(name)
    assert isinstance(info, SimulatorInfo) and info.name == name
    assert set(info.selectors) <= set(SELECTOR_SYNTAX)
    # the default selector parses, and so does every kind the simulator lists
    parse_selector(info.default_selector, name)
    cfg = info.config(**TINY[name][0])
    space = info.choice_space(cfg)
    assert isinstance(space, ChoiceSpace) and space.n_methods >= 1
    first = space.labels[0]
    for kind in info.selectors:
        text = {"fixed": f"fixed:{first}", "policy": "policy:" + ";".join([first] * space.n_states)}
        spec = parse_selector(text.get(kind, kind), name, methods=space.labels)
        assert spec.label
    with pytest.raises(LctInputError, match=f"selectors of {name}"):
        parse_selector("no-such-selector", name, methods=space.labels)


@pytest.mark.parametrize("name", sorted(TINY))
def test_result_summary_log_progress_and_determinism(name):
    info = get_simulator(name)
    cfg_kw, sim_kw = TINY[name]
    cfg = info.config(**cfg_kw)
    calls = []
    res = info.simulate(
        cfg,
        info.default_selector,
        trials=2,
        seed=7,
        progress=lambda d, t: calls.append((d, t)),
        **sim_kw,
    )
    assert isinstance(res, SimResult) and isinstance(res, ConflictResult)
    assert res.trials == 2 and res.config is cfg and res.seed == 7
    # progress(done, total): from 0 to total, never backwards, one total
    assert calls[0][0] == 0 and calls[-1][0] == calls[-1][1]
    assert len({t for _, t in calls}) == 1
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:], strict=False))
    s = res.summary()
    assert REQUIRED <= set(s)
    assert s["simulator"] == name and s["trials"] == 2 and s["seed"] == 7
    assert s["selector"] == res.selector
    assert json.loads(json.dumps(s)) == s  # JSON-ready, no numpy scalars
    log = res.event_log()
    assert isinstance(log, EventLog) and len(log) > 0
    assert set(log.methods) <= set(s["methods"])
    again = info.simulate(cfg, info.default_selector, trials=2, seed=7, **sim_kw)
    assert again.summary() == s
    other = info.simulate(cfg, info.default_selector, trials=2, seed=8, **sim_kw)
    assert other.summary() != s


@pytest.mark.parametrize("name", sorted(TINY))
def test_q_tables_round_trip(name):
    """A learning selector's final tables are valid initial tables of the next run."""
    info = get_simulator(name)
    cfg_kw, sim_kw = TINY[name]
    cfg = info.config(**cfg_kw)
    learner = "msl1" if "msl1" in info.selectors else "ei"
    res = info.simulate(cfg, learner, trials=2, seed=1, **sim_kw)
    assert res.q is not None and np.all(np.isfinite(res.q))
    again = info.simulate(cfg, learner, trials=2, seed=2, q_init=res.q, **sim_kw)
    assert again.q.shape == res.q.shape
    with pytest.raises(LctInputError):
        info.simulate(cfg, "rnd", trials=2, seed=2, q_init=res.q, **sim_kw)


def test_registry_rules():
    with pytest.raises(LctInputError, match="unknown simulator"):
        get_simulator("teleport")
    info = get_simulator("maze")
    assert register_simulator(info) is info  # registering the same one again is harmless
    with pytest.raises(ValueError, match="already registered"):
        register_simulator(SimulatorInfo("maze", "", (), str, "rnd", print, dict, print))


def test_choice_space():
    space = ChoiceSpace(("wait:5", "back:3"), 6, lambda s: s if ":" in s else s + ":5")
    assert space.index("wait") == 0 and space.n_methods == 2
    with pytest.raises(LctInputError, match="not among the simulated methods wait:5, back:3"):
        space.index("aside")
    with pytest.raises(LctInputError):
        ChoiceSpace((), 1)


@pytest.mark.parametrize("name", sorted(TINY))
def test_a_generator_seed_is_recorded_as_the_integer_drawn_from_it(name):
    """Every simulator records a concrete integer seed (lctgames.core.validation.concrete_seed),
    and running that integer again gives the same result."""
    info = get_simulator(name)
    cfg = info.config(**TINY[name][0])
    summary = info.simulate(cfg, trials=1, seed=np.random.default_rng(7)).summary()
    seed = summary["seed"]
    assert isinstance(seed, int) and seed == concrete_seed(np.random.default_rng(7))
    assert info.simulate(cfg, trials=1, seed=seed).summary() == summary
    # a list of integers is recorded as given, and is the same stream as before
    listed = info.simulate(cfg, trials=1, seed=[3, 1]).summary()
    assert listed["seed"] == [3, 1]
