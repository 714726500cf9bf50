"""Sweep tasks for the simulators and the population check (registered lazily).

Each task is ``task(params, seed) -> dict`` of JSON-ready results (see
:mod:`lctgames.sweep`).  Its attributes declare, once, what :func:`lctgames.sweep.register_task`
takes: ``sweep_params`` (the parameters, their defaults and rules: a config naming an
unknown parameter or a value the rule refuses is rejected when it loads),
``sweep_check`` (builds a run's configs and selector without running, so a bad
combination is refused before any run) and ``sweep_estimate`` (memory and time of a run,
for the limits of :mod:`lctgames.budget`).  The task and its check build the run with the
same setup function, so the two cannot disagree.
"""

from __future__ import annotations

import math

import numpy as np

import lctgames.sim.multiforage as mf
from lctgames.errors import LctInputError
from lctgames.sim.foraging.config import FUEL_MODELS, PRESETS
from lctgames.sweep import Param, flag, list_of, one_of, table, text
from lctgames.validation import COUNT, POSITIVE, PROBABILITY, WEIGHT, Rule

__all__ = ["forage_task", "check_task", "maze_task", "patrol_task", "multiforage_task"]


def _forage_setup(params: dict):
    """The foraging run's config and selector (an ACIM selector still without its table)."""
    from lctgames.sim.foraging import ForagingConfig
    from lctgames.sim.selectors import parse_selector

    fuel = params["fuel_limit"]
    cfg = ForagingConfig.preset(
        str(params["preset"]),
        n_agents=params["agents"],
        methods=params["methods"],
        minutes=float(params["minutes"]),
        fuel_limit=math.inf if fuel is None else float(fuel),
        fuel_model=params["fuel_model"],
    )
    return cfg, parse_selector(str(params["selector"]), "forage", methods=cfg.methods)


def forage_task(params: dict, seed: int) -> dict:
    """Foraging trials: the summary of :meth:`ForagingResult.summary` (thesis Figs 4.1-4.4).

    Parameters (see :class:`lctgames.sim.foraging.ForagingConfig`): ``agents``,
    ``selector`` (``rnd``, ``ei``, ``ei:W``, ``acim``, ``acim:WT,WF`` or a method; an
    ACIM table is trained first, with ``acim_trials`` RND trials per group size),
    ``methods``, ``minutes``, ``trials``, ``fuel_limit`` (null = unlimited),
    ``fuel_model`` (``motion``, ``coordinating``, ``distance``) and ``preset`` (the world:
    ``default``, ``classic``, ``slow``, ``aibo``; see
    :data:`lctgames.sim.foraging.PRESETS`).
    """
    from lctgames.sim.foraging import simulate, train_acim
    from lctgames.sim.selectors import AcimSelector

    cfg, sel = _forage_setup(params)
    rng = np.random.default_rng(seed)
    if isinstance(sel, AcimSelector):
        sel = sel.with_table(train_acim(cfg, trials=int(params["acim_trials"]), seed=rng))
    return simulate(cfg, sel, trials=int(params["trials"]), seed=rng).summary()


def _forage_estimate(params: dict):
    import inspect

    from lctgames import budget
    from lctgames.sim.foraging import train_acim
    from lctgames.sim.selectors import AcimSelector

    cfg, sel = _forage_setup(params)
    runs = [budget.foraging(cfg.n_agents, params["trials"], cfg.minutes, cfg.dt)]
    if isinstance(sel, AcimSelector):  # training: RND trials at each of its group sizes
        sizes = inspect.signature(train_acim).parameters["group_sizes"].default
        for g in sizes:
            runs.append(budget.foraging(g, params["acim_trials"], cfg.minutes, cfg.dt))
    return budget.total(runs, "one forage run")


forage_task.sweep_params = {
    "agents": Param(10, COUNT),
    "selector": Param("rnd", text("a selector name")),
    "methods": Param("noise,aggression,repel", text("comma-separated methods")),
    "minutes": Param(20.0, POSITIVE),
    "trials": Param(1, COUNT),
    "fuel_limit": Param(None, POSITIVE, nullable=True),
    "fuel_model": Param("motion", one_of(*FUEL_MODELS)),
    "preset": Param("default", one_of(*PRESETS)),
    "acim_trials": Param(2, COUNT),
}
forage_task.sweep_check = _forage_setup
forage_task.sweep_estimate = _forage_estimate
forage_task.sweep_preload = ("lctgames.sim.foraging",)
# Result lists with one value per trial (lctgames.sweep_summary pools them over trials).
forage_task.sweep_per_trial = (
    "delivered", "delivered_half", "dead", "conflicts", "trial_minutes",
    "pucks_per_minute", "mean_fuel",
)  # fmt: skip

_NAMED_GAMES = ("hawk-dove", "coordination", "rps", "prisoners-dilemma")


def _check_setup(params: dict):
    """The check run's game and learner."""
    from lctgames import examples
    from lctgames.games import load_game
    from lctgames.learners import make_learner

    named = {
        "hawk-dove": examples.hawk_dove,
        "coordination": examples.coordination,
        "rps": examples.rock_paper_scissors,
        "prisoners-dilemma": examples.prisoners_dilemma,
    }
    g = params["game"]
    game = named[g]() if g in named else load_game(g)
    learner = make_learner(params["learner"], **(params["learner_params"] or {}))
    return game, learner


def check_task(params: dict, seed: int) -> dict:
    """Population learning on an example game or a JSON game file, with its verdict.

    Parameters: ``game`` (``hawk-dove``, ``coordination``, ``rps``,
    ``prisoners-dilemma`` or a path to a JSON game file), ``learner`` (``q``,
    ``erev-roth``, ``fp``, ``sfp``), ``learner_params`` (dict), ``agents``, ``rounds``,
    ``replicates``.
    """
    from lctgames.convergence import check

    game, learner = _check_setup(params)
    res, _, _ = check(
        game,
        learner,
        agents=int(params["agents"]),
        rounds=int(params["rounds"]),
        replicates=int(params["replicates"]),
        seed=seed,
    )
    return {
        "verdict": res.verdict,
        "equilibrium": res.equilibrium,
        "final_mix": list(res.final_mix),
        "methods": list(res.methods),
        "regret": res.regret,
    }


def _check_estimate(params: dict):
    from lctgames import budget

    game, _ = _check_setup(params)
    m = game.A.shape[0]
    return budget.matching(params["agents"], params["rounds"], params["replicates"], m)


check_task.sweep_params = {
    "game": Param("hawk-dove", text(f"one of {', '.join(_NAMED_GAMES)} or a JSON game file")),
    "learner": Param("q", one_of("q", "erev-roth", "fp", "sfp")),
    "learner_params": Param(None, table, nullable=True),
    "agents": Param(1000, Rule(integer=True, low=2)),
    "rounds": Param(2000, COUNT),
    "replicates": Param(1, COUNT),
}
check_task.sweep_check = _check_setup
check_task.sweep_estimate = _check_estimate


def _maze_setup(params: dict):
    """The maze run's config and selector."""
    from lctgames.sim.maze import MazeConfig
    from lctgames.sim.selectors import parse_selector

    cfg = MazeConfig(params["map"], params["agents"], params["steps"])
    sel = parse_selector(
        params["selector"],
        "maze",
        methods=cfg.labels,
        gamma=params["gamma"],
        weight=params["weight"],
    )
    return cfg, sel


def maze_task(params: dict, seed: int) -> dict:
    """Maze trials: the summary of :meth:`MazeResult.summary` (goals reached in ``steps``
    steps, thesis Figs 6.4-6.5).

    Parameters: ``map`` (``two`` or ``five``), ``agents``, ``steps``, ``selector``
    (``ssl``, ``msl1``, ``msl2``, ``rnd`` or a method), ``gamma``, ``weight``, ``trials``.
    """
    from lctgames.sim.maze import simulate_maze

    try:
        cfg, sel = _maze_setup(params)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"maze task: {exc}") from None
    return simulate_maze(cfg, sel, trials=int(params["trials"]), seed=seed).summary()


def _maze_estimate(params: dict):
    from lctgames import budget

    return budget.maze(params["agents"], params["trials"], params["steps"], False)


maze_task.sweep_params = {
    "map": Param("two", text("a built-in map (two, five) or a map as text")),
    "agents": Param(10, COUNT),
    "steps": Param(1000, COUNT),
    "selector": Param("msl1", text("a selector name")),
    "gamma": Param(1.0, PROBABILITY),
    "weight": Param(1.0, WEIGHT),
    "trials": Param(1, COUNT),
}
maze_task.sweep_per_trial = ("goals", "conflicts")
maze_task.sweep_check = _maze_setup
maze_task.sweep_estimate = _maze_estimate


def _patrol_setup(params: dict):
    """The patrol run's config and selector."""
    from lctgames.sim.patrol import PatrolConfig
    from lctgames.sim.selectors import parse_selector

    cfg = PatrolConfig(
        params["map"],
        params["agents"],
        params["episodes"],
        methods=params["methods"],
        multiplier=params["multiplier"],
        gamma=params["gamma"],
        epsilon=params["epsilon"],
        incremental=params["incremental"],
        share=params["share"],
        battery=params["battery"],
        max_episode_steps=params["max_episode_steps"],
    )
    sel = parse_selector(params["selector"], "patrol", methods=cfg.labels, weight=params["weight"])
    return cfg, sel


def patrol_task(params: dict, seed: int) -> dict:
    """Grid patrol trials (Hernández et al. 2012): the summary of
    :meth:`PatrolResult.summary` (steps to eat all dots per episode, idleness, division of
    labour, conflicts).

    Parameters (see :class:`lctgames.sim.patrol.PatrolConfig`): ``map`` (``A``, ``B`` or
    map text), ``agents``, ``episodes``, ``multiplier``, ``gamma``, ``epsilon``,
    ``incremental``, ``share``, ``battery`` (null = unlimited), ``max_episode_steps``
    (null = the default cap), ``methods``, ``selector`` (``ei``, ``msl1``, ``msl2``,
    ``rnd`` or a method), ``weight`` (EI cost weight), ``trials``.
    """
    from lctgames.sim.patrol import simulate_patrol

    try:
        cfg, sel = _patrol_setup(params)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"patrol task: {exc}") from None
    return simulate_patrol(cfg, sel, trials=int(params["trials"]), seed=seed).summary()


def _patrol_estimate(params: dict):
    from lctgames import budget

    cfg, _ = _patrol_setup(params)
    return budget.patrol(cfg.n_agents, params["trials"], cfg.episodes, cfg.max_episode_steps, False)


patrol_task.sweep_params = {
    "map": Param("A", text("a built-in map (A, B) or a map as text")),
    "agents": Param(4, COUNT),
    "episodes": Param(5, COUNT),
    "multiplier": Param(100.0, POSITIVE),
    "gamma": Param(0.1, PROBABILITY),
    "epsilon": Param(0.0, PROBABILITY),
    "incremental": Param("streak", text("an incremental-reward rule (PatrolConfig)")),
    "share": Param(True, flag),
    "battery": Param(None, COUNT, nullable=True),
    "max_episode_steps": Param(None, COUNT, nullable=True),
    "methods": Param("wait:4,back:4,swap:3", text("comma-separated methods")),
    "selector": Param("ei", text("a selector name")),
    "weight": Param(1.0, WEIGHT),
    "trials": Param(1, COUNT),
}
patrol_task.sweep_check = _patrol_setup
patrol_task.sweep_estimate = _patrol_estimate
patrol_task.sweep_preload = ("lctgames.sim.patrol",)
patrol_task.sweep_per_trial = (
    "episode_steps", "complete", "idleness_mean", "idleness_worst", "overlap", "exclusive",
    "conflicts", "homing_trips", "stranded",
)  # fmt: skip


def multiforage_task(params: dict, seed: int) -> dict:
    """Learning multi-foraging teams (Balch 1999 Figs 2-4): per (reward, size) cell.

    Parameters (see :func:`lctgames.sim.multiforage.run_teams`): ``rewards`` (list of
    reward names), ``agents`` (list of team sizes), ``trials`` (independent trials: one
    environment and one team each), ``train``, ``evaluate``, ``minutes``, ``threshold``
    (clustering distance of H) and ``hand_coded`` (also evaluate
    :func:`~lctgames.sim.multiforage.hand_coded_policy` in the same environments, as the
    reward ``"hand-coded"``).  Every team's values and curves are kept, so runs with other
    seeds (other environments) can be pooled (:func:`lctgames.sim.multiforage_study.pool`).
    """
    from dataclasses import replace

    from lctgames.sim.multiforage import hand_coded_policy, policy_q, run_teams

    cfg, rewards, sizes = _multiforage_setup(params)
    common = dict(trials=int(params["trials"]), evaluate=int(params["evaluate"]))
    common.update(seed=seed, log_events="none")
    res = run_teams(cfg, rewards, sizes, train=int(params["train"]), **common)
    threshold = float(params["threshold"])
    out = res.summary(threshold=threshold, team_curves=True)
    if params["hand_coded"]:
        hand = run_teams(
            replace(cfg, eval_learning=False),
            "local",
            sizes,
            train=0,
            q_init=policy_q(hand_coded_policy()),
            **common,
        )
        for cell in hand.summary(threshold=threshold)["cells"]:
            out["cells"].append({**cell, "reward": "hand-coded"})
    return out


def _multiforage_setup(params: dict):
    """The multi-foraging run's config, rewards and team sizes, checked as run_teams
    checks them."""
    from lctgames.sim.multiforage import MultiForageConfig
    from lctgames.sim.multiforage_rewards import parse_reward

    cfg = MultiForageConfig(minutes=float(params["minutes"]))
    rewards = [parse_reward(r).name for r in params["rewards"]]
    if len(set(rewards)) != len(rewards):
        raise LctInputError(f"rewards repeat: {', '.join(rewards)}")
    sizes = [int(n) for n in params["agents"]]
    if len(set(sizes)) != len(sizes):
        raise LctInputError(f"team sizes repeat: {sizes}")
    return cfg, rewards, sizes


def _multiforage_estimate(params: dict):
    from lctgames import budget

    cfg, rewards, sizes = _multiforage_setup(params)
    args = (params["trials"], params["train"], params["evaluate"], cfg.n_steps)
    run = budget.multiforage(len(rewards), sizes, *args)
    if not params["hand_coded"]:
        return run
    hand = budget.multiforage(1, sizes, params["trials"], 0, params["evaluate"], cfg.n_steps)
    return budget.total([run, hand], "one multiforage run")


def _reward(text: str):
    from lctgames.sim.multiforage_rewards import parse_reward

    return parse_reward(text)


multiforage_task.sweep_params = {
    "rewards": Param(["local", "global", "shaped"], list_of(text("a reward", _reward))),
    "agents": Param([1, 2, 3, 4, 5, 6, 7, 8], list_of(mf.TEAM_SIZE)),
    "trials": Param(5, mf.TRIALS),
    "train": Param(300, mf.TRAIN),
    "evaluate": Param(10, mf.EVALUATE),
    "minutes": Param(10.0, POSITIVE),
    "threshold": Param(0.25, PROBABILITY),
    "hand_coded": Param(True, flag),
}
multiforage_task.sweep_check = _multiforage_setup
multiforage_task.sweep_estimate = _multiforage_estimate
multiforage_task.sweep_preload = ("lctgames.sim.multiforage",)
# one value per independent trial, at the top of a one-cell record (one reward, one size);
# records of several cells are pooled by lctgames.sim.multiforage_study.pool
multiforage_task.sweep_per_trial = ("delivered", "hierarchic_entropy")
