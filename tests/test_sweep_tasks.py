"""The simulator and population-check sweep tasks: registered, reproducible, validated."""

import pytest

from lctgames.sweep import get_task

TINY = {
    "forage": {"agents": 3, "minutes": 0.5, "trials": 2},
    "check": {"agents": 50, "rounds": 60, "learner": "fp"},
    "maze": {"agents": 4, "steps": 50, "trials": 2},
}


@pytest.mark.parametrize("name", sorted(TINY))
def test_task_runs_and_is_reproducible(name):
    task = get_task(name)
    params = {**task.defaults, **TINY[name]}
    a = task.func(params, 123)
    b = task.func(params, 123)
    assert a == b


def test_forage_task_counts_one_value_per_trial():
    task = get_task("forage")
    out = task.func({**task.defaults, **TINY["forage"], "fuel_limit": 5.0}, 1)
    assert len(out["delivered"]) == len(out["dead"]) == 2
    assert out["mean_delivered"] == pytest.approx(sum(out["delivered"]) / 2)
    assert out["simulator"] == "forage" and out["agents"] == 3 and out["fuel_limit"] == 5.0


def test_forage_world_parameters_at_their_defaults_change_no_run():
    """The world's fields the task gained (leaks, arena, dt, ...) build, at their defaults,
    the world each preset built before, and a run's seed and key derive from the parameters
    it was given only: the records of sweeps made before them stay valid and resume."""
    from lctgames.experiments.foraging import _FORAGE_WORLD, _forage_setup
    from lctgames.sim.foraging import PRESETS, ForagingConfig
    from lctgames.sweep import fingerprint, parse_config
    from lctgames.sweep.config import expand_runs

    task = get_task("forage")
    assert set(_FORAGE_WORLD) <= set(task.defaults)
    for preset in PRESETS:
        given = {"preset": preset, "agents": 3, "methods": "noise,repel", "fuel_limit": 5.0}
        cfg, _ = _forage_setup(task.full_params(given))
        old = ForagingConfig.preset(preset, n_agents=3, methods="noise,repel", minutes=20.0,
                                    fuel_limit=5.0, fuel_model="motion")  # fmt: skip
        assert fingerprint(cfg) == fingerprint(old), preset
    run = expand_runs(parse_config({"task": "forage", "seed": 42, "fixed": {"agents": 5}}))[0]
    assert run.params == {"agents": 5}
    assert run.seed == 5101411492672003041  # as recorded before the world's fields were added


def test_forage_task_takes_leaks_and_the_world_and_forage_config_checks_them():
    from lctgames.errors import LctInputError
    from lctgames.experiments.foraging import _forage_setup
    from lctgames.sweep import parse_config

    task = get_task("forage")
    cfg, _ = _forage_setup(task.full_params(
        {"leaks": {"Aggression": 0.5}, "arena": 10, "dt": 0.1, "n_moving": 0}
    ))  # fmt: skip
    assert cfg.leaks == (("aggression", 0.5),) and cfg.arena == (10.0, 10.0)
    assert (cfg.dt, cfg.n_moving) == (0.1, 0)
    assert _forage_setup(task.full_params({"arena": [10, 20]}))[0].arena == (10.0, 20.0)
    base = {"task": "forage", "fixed": {"agents": 3}}
    bad = [
        ({"leaks": {"noise": -1}}, r"leaks'.noise must be a number >= 0"),
        ({"leaks": {"swap": 0.5}}, "leak given for method 'swap'"),
        ({"arena": [10]}, "arena' must be a square's side"),
        ({"dt": 0.5}, "speed \\* dt"),
        ({"n_moving": 41}, "n_moving must be"),
        ({"aggression_push": 0.1, "dt": 0.2}, "aggression_push must be"),
    ]
    for extra, match in bad:
        with pytest.raises(LctInputError, match=match):
            parse_config({**base, "fixed": {**base["fixed"], **extra}})
    out = task.func({**task.defaults, **TINY["forage"], "fuel_limit": 5.0,
                     "leaks": {"noise": 1.0, "aggression": 1.0, "repel": 1.0}}, 1)  # fmt: skip
    free = task.func({**task.defaults, **TINY["forage"], "fuel_limit": 5.0}, 1)
    assert out["mean_fuel"] != free["mean_fuel"]  # the leaks are billed


def test_maze_task_is_the_maze_summary():
    task = get_task("maze")
    out = task.func({**task.defaults, **TINY["maze"], "selector": "ssl", "gamma": 0.2}, 1)
    assert out["simulator"] == "maze" and out["selector"] == "ssl" and len(out["goals"]) == 2
    assert out["goals_mean"] == pytest.approx(sum(out["goals"]) / 2)


def test_check_task_prisoners_dilemma_goes_to_defection():
    task = get_task("check")
    out = task.func(
        {
            **task.defaults,
            "game": "prisoners-dilemma",
            "agents": 100,
            "rounds": 300,
            "learner": "fp",
        },
        5,
    )
    assert out["verdict"] == "converged" and out["final_mix"][1] > 0.9
