"""The built-in sweep tasks: the simulators, the population check and the game studies.

Each task is ``task(params, seed) -> dict`` of JSON-ready results (see
:mod:`lctgames.sweep`), registered with :func:`lctgames.sweep.register_task` together with
its parameters (defaults and rules: a config naming an unknown parameter or a value the
rule refuses is rejected when it loads), its check (builds a run's configs and selector
without running, so a bad combination is refused before any run) and its estimate
(memory and time of a run, for the limits of :mod:`lctgames.core.budget`).  The task and its
check build the run with the same setup function, so the two cannot disagree.
:data:`lctgames.sweep.BUILTIN_TASKS` names this module, which is imported when a sweep
first uses one of its tasks.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

import lctgames.sim.multiforage.simulation as mf
from lctgames.core.validation import COUNT, NON_NEGATIVE, POSITIVE, PROBABILITY, WEIGHT, Rule
from lctgames.errors import LctInputError
from lctgames.sim.foraging.config import FUEL_MODELS, PRESETS
from lctgames.sweep import Param, flag, list_of, one_of, predicate, register_task, table, text

__all__ = [
    "forage_task",
    "check_task",
    "maze_task",
    "patrol_task",
    "multiforage_task",
    "synth_game_task",
    "equilibria_random_task",
]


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

    from lctgames.core import budget
    from lctgames.sim.foraging import train_acim
    from lctgames.sim.selectors import AcimSelector

    cfg, sel = _forage_setup(params)
    runs = [budget.foraging(cfg.n_agents, params["trials"], cfg.minutes, cfg.dt)]
    if isinstance(sel, AcimSelector):  # training: RND trials at each of its group sizes
        sizes = inspect.signature(train_acim).parameters["group_sizes"].default
        for g in sizes:
            runs.append(budget.foraging(g, params["acim_trials"], cfg.minutes, cfg.dt))
    return budget.total(runs, "one forage run")


_FORAGE_PARAMS = {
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
# Result lists with one value per trial (lctgames.sweep.summary pools them over trials).
_FORAGE_PER_TRIAL = (
    "delivered", "delivered_half", "dead", "conflicts", "trial_minutes",
    "pucks_per_minute", "mean_fuel",
)  # fmt: skip
register_task(
    "forage",
    params=_FORAGE_PARAMS,
    check=_forage_setup,
    estimate=_forage_estimate,
    preload=("lctgames.sim.foraging",),
    per_trial=_FORAGE_PER_TRIAL,
)(forage_task)

_NAMED_GAMES = ("hawk-dove", "coordination", "rps", "prisoners-dilemma")


def _check_setup(params: dict):
    """The check run's game and learner."""
    from lctgames.games import examples
    from lctgames.games.matrix import load_game
    from lctgames.learning.learners import make_learner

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
    from lctgames.learning.convergence import check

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
    from lctgames.core import budget

    game, _ = _check_setup(params)
    m = game.A.shape[0]
    return budget.matching(params["agents"], params["rounds"], params["replicates"], m)


_CHECK_PARAMS = {
    "game": Param("hawk-dove", text(f"one of {', '.join(_NAMED_GAMES)} or a JSON game file")),
    "learner": Param("q", one_of("q", "erev-roth", "fp", "sfp")),
    "learner_params": Param(None, table, nullable=True),
    "agents": Param(1000, Rule(integer=True, low=2)),
    "rounds": Param(2000, COUNT),
    "replicates": Param(1, COUNT),
}
register_task("check", params=_CHECK_PARAMS, check=_check_setup, estimate=_check_estimate)(
    check_task
)


def _maze_setup(params: dict):
    """The maze run's config and selector."""
    from lctgames.sim.maze.engine import MazeConfig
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
    from lctgames.sim.maze.engine import simulate_maze

    try:
        cfg, sel = _maze_setup(params)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"maze task: {exc}") from None
    return simulate_maze(cfg, sel, trials=int(params["trials"]), seed=seed).summary()


def _maze_estimate(params: dict):
    from lctgames.core import budget

    return budget.maze(params["agents"], params["trials"], params["steps"], False)


_MAZE_PARAMS = {
    "map": Param("two", text("a built-in map (two, five) or a map as text")),
    "agents": Param(10, COUNT),
    "steps": Param(1000, COUNT),
    "selector": Param("msl1", text("a selector name")),
    "gamma": Param(1.0, PROBABILITY),
    "weight": Param(1.0, WEIGHT),
    "trials": Param(1, COUNT),
}
register_task(
    "maze",
    params=_MAZE_PARAMS,
    check=_maze_setup,
    estimate=_maze_estimate,
    per_trial=("goals", "conflicts"),
)(maze_task)


def _patrol_setup(params: dict):
    """The patrol run's config and selector."""
    from lctgames.sim.patrol.simulation import PatrolConfig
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

    Parameters (see :class:`lctgames.sim.patrol.simulation.PatrolConfig`): ``map`` (``A``, ``B`` or
    map text), ``agents``, ``episodes``, ``multiplier``, ``gamma``, ``epsilon``,
    ``incremental``, ``share``, ``battery`` (null = unlimited), ``max_episode_steps``
    (null = the default cap), ``methods``, ``selector`` (``ei``, ``msl1``, ``msl2``,
    ``rnd`` or a method), ``weight`` (EI cost weight), ``trials``.
    """
    from lctgames.sim.patrol.simulation import simulate_patrol

    try:
        cfg, sel = _patrol_setup(params)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"patrol task: {exc}") from None
    return simulate_patrol(cfg, sel, trials=int(params["trials"]), seed=seed).summary()


def _patrol_estimate(params: dict):
    from lctgames.core import budget

    cfg, _ = _patrol_setup(params)
    return budget.patrol(cfg.n_agents, params["trials"], cfg.episodes, cfg.max_episode_steps, False)


_PATROL_PARAMS = {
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
_PATROL_PER_TRIAL = (
    "episode_steps", "complete", "idleness_mean", "idleness_worst", "overlap", "exclusive",
    "conflicts", "homing_trips", "stranded",
)  # fmt: skip
register_task(
    "patrol",
    params=_PATROL_PARAMS,
    check=_patrol_setup,
    estimate=_patrol_estimate,
    preload=("lctgames.sim.patrol.simulation",),
    per_trial=_PATROL_PER_TRIAL,
)(patrol_task)


def multiforage_task(params: dict, seed: int) -> dict:
    """Learning multi-foraging teams (Balch 1999 Figs 2-4): per (reward, size) cell.

    Parameters (see :func:`lctgames.sim.multiforage.simulation.run_teams`): ``rewards`` (list of
    reward names), ``agents`` (list of team sizes), ``trials`` (independent trials: one
    environment and one team each), ``train``, ``evaluate``, ``minutes``, ``threshold``
    (clustering distance of H) and ``hand_coded`` (also evaluate
    :func:`~lctgames.sim.multiforage.simulation.hand_coded_policy` in the same environments, as the
    reward ``"hand-coded"``).  Every team's values and curves are kept, so runs with other
    seeds (other environments) can be pooled (:func:`lctgames.experiments.multiforage.pool`).
    """
    from dataclasses import replace

    from lctgames.sim.multiforage.simulation import hand_coded_policy, policy_q, run_teams

    cfg, rewards, sizes = _multiforage_setup(params)
    common: dict[str, Any] = {
        "trials": int(params["trials"]),
        "evaluate": int(params["evaluate"]),
        "seed": seed,
        "log_events": "none",
    }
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
    from lctgames.sim.multiforage.rewards import parse_reward
    from lctgames.sim.multiforage.simulation import MultiForageConfig

    cfg = MultiForageConfig(minutes=float(params["minutes"]))
    rewards = [parse_reward(r).name for r in params["rewards"]]
    if len(set(rewards)) != len(rewards):
        raise LctInputError(f"rewards repeat: {', '.join(rewards)}")
    sizes = [int(n) for n in params["agents"]]
    if len(set(sizes)) != len(sizes):
        raise LctInputError(f"team sizes repeat: {sizes}")
    return cfg, rewards, sizes


def _multiforage_estimate(params: dict):
    from lctgames.core import budget

    cfg, rewards, sizes = _multiforage_setup(params)
    args = (params["trials"], params["train"], params["evaluate"], cfg.n_steps)
    run = budget.multiforage(len(rewards), sizes, *args)
    if not params["hand_coded"]:
        return run
    hand = budget.multiforage(1, sizes, params["trials"], 0, params["evaluate"], cfg.n_steps)
    return budget.total([run, hand], "one multiforage run")


def _reward(text: str):
    from lctgames.sim.multiforage.rewards import parse_reward

    return parse_reward(text)


_MULTIFORAGE_PARAMS = {
    "rewards": Param(["local", "global", "shaped"], list_of(text("a reward", _reward))),
    "agents": Param([1, 2, 3, 4, 5, 6, 7, 8], list_of(mf.TEAM_SIZE)),
    "trials": Param(5, mf.TRIALS),
    "train": Param(300, mf.TRAIN),
    "evaluate": Param(10, mf.EVALUATE),
    "minutes": Param(10.0, POSITIVE),
    "threshold": Param(0.25, PROBABILITY),
    "hand_coded": Param(True, flag),
}
register_task(
    "multiforage",
    params=_MULTIFORAGE_PARAMS,
    check=_multiforage_setup,
    estimate=_multiforage_estimate,
    preload=("lctgames.sim.multiforage.simulation",),
    per_trial=("delivered", "hierarchic_entropy"),
)(multiforage_task)
# one value per independent trial, at the top of a one-cell record (one reward, one size);
# records of several cells are pooled by lctgames.experiments.multiforage.pool


# ---------------------------------------------------------------------------
# Game studies


def _is_list(v) -> bool:
    return isinstance(v, list)


def _family(name: str):
    from lctgames.events.synth import Dist

    return Dist(name, 1.0, 0.0)


def _gain_spec(text: str):
    from lctgames.games.gains import Gain

    return Gain.from_spec(text)


#: Parameters of the synth-game task.
SYNTH_GAME_PARAMS = {
    "robots": Param(10, Rule(integer=True, low=2)),
    "trials": Param(1, COUNT),
    "minutes": Param(20.0, POSITIVE),
    "weight": Param(1.0, WEIGHT),
    "game": Param("neg-ei", one_of("neg-ei", "payoff")),
    "gain": Param("identity", text("a gain (identity, linear:K, power:E, ...)", _gain_spec)),
    "family": Param(
        None, text("a distribution family (lctgames.events.synth.Dist)", _family), True
    ),
    "cv": Param(None, NON_NEGATIVE, nullable=True),
    # a list of method probabilities, or one per robot: checked by _synth_setup
    "strategy": Param(None, predicate("a list of method probabilities", _is_list), True),
}
SYNTH_GAME_DEFAULTS = {k: par.default for k, par in SYNTH_GAME_PARAMS.items()}


def _synth_setup(params: dict):
    """The synth-game run's model and horizon (what the task and its check build)."""
    from dataclasses import replace

    from lctgames.events.synth import default_model, strategy_matrix

    model = default_model()
    if params["family"] is not None:
        model = replace(model, family=params["family"])
    if params["cv"] is not None:
        model = replace(model, cv=float(params["cv"]))
    if params["strategy"] is not None:
        strategy_matrix(params["strategy"], int(params["robots"]), len(model.methods))
    return model, 60.0 * float(params["minutes"])


def _synth_estimate(params: dict):
    from lctgames.core import budget

    model, horizon = _synth_setup(params)
    cycle = float((model.active + model.passive).min())
    return budget.synthetic_log(params["robots"], params["trials"], horizon, cycle)


def _mix(p, methods) -> dict:
    return {m: float(x) for m, x in zip(methods, p, strict=True)}


_GAME_MODULES = (
    "lctgames.events.ei",
    "lctgames.equilibria.nash",
    "lctgames.games.lct",
    "lctgames.events.synth",
)


@register_task(
    "synth-game",
    params=SYNTH_GAME_PARAMS,
    preload=_GAME_MODULES,
    check=_synth_setup,
    estimate=_synth_estimate,
)
def synth_game_task(params: dict, seed: int) -> dict:
    """Synthetic events -> per-cell EI -> LCT game -> its equilibria and ESS.

    Draws an event log from :func:`lctgames.events.synth.default_model` (``family`` and ``cv``
    override the model's noise) for ``robots`` robots over ``trials`` trials of
    ``minutes`` minutes, builds the ``game`` ("neg-ei" or "payoff") with
    :func:`lctgames.games.lct.lct_games`, and finds its equilibria.  The ESS of the game built
    from the model's true means are recorded alongside, with ``ess_error``: the largest
    total-variation distance from a true ESS to the nearest estimated one (null when
    either set is empty).
    """
    from lctgames.equilibria.nash import nash_equilibria
    from lctgames.events.ei import cell_stats
    from lctgames.events.synth import synthesize
    from lctgames.games.lct import lct_games, reduced_payoff
    from lctgames.games.matrix import MatrixGame

    for key in ("game", "weight"):  # library callers skip parse_config
        SYNTH_GAME_PARAMS[key].check(f"parameter {key!r}", params[key])
    model, horizon = _synth_setup(params)
    weight = float(params["weight"])
    log = synthesize(
        model,
        robots=params["robots"],
        horizon=horizon,
        trials=params["trials"],
        strategy=params["strategy"],
        seed=seed,
    )
    cells = cell_stats(log, weight=weight, methods=model.methods)  # the model's order
    games = lct_games(cells, horizon=horizon, gain=params["gain"])
    game = games.neg_ei if params["game"] == "neg-ei" else games.payoff
    eqs = nash_equilibria(game)

    if params["game"] == "neg-ei":
        true_A = -model.true_ei(weight)
    else:
        cycle = model.active + model.passive
        true_A = reduced_payoff(
            horizon, cycle, model.passive, model.cost, gain=params["gain"], weight=weight
        )
    true_eqs = nash_equilibria(MatrixGame.symmetric(true_A, model.methods))
    ess = [e.p for e in eqs.ess()]
    true_ess = [e.p for e in true_eqs.ess()]
    error = None
    if ess and true_ess:
        error = max(min(0.5 * np.abs(t - e).sum() for e in ess) for t in true_ess)
    return {
        "events": len(log),
        "censored": int(cells.censored.sum()),
        "methods": list(model.methods),
        "n_equilibria": len(eqs),
        "n_symmetric": len(eqs.symmetric_equilibria()),
        "n_ess": len(ess),
        "ess": [_mix(p, model.methods) for p in ess],
        "complete": eqs.complete,
        "degenerate": eqs.degenerate,
        "true_ess": [_mix(p, model.methods) for p in true_ess],
        "ess_supports_match": sorted(tuple(np.flatnonzero(p)) for p in ess)
        == sorted(tuple(np.flatnonzero(p)) for p in true_ess),
        "ess_error": error,
    }


#: Parameters of the equilibria-random task.
EQUILIBRIA_RANDOM_PARAMS = {
    "n": Param(3, COUNT),
    "payoffs": Param("normal", one_of("normal", "uniform", "integers")),
}
EQUILIBRIA_RANDOM_DEFAULTS = {k: par.default for k, par in EQUILIBRIA_RANDOM_PARAMS.items()}


@register_task("equilibria-random", params=EQUILIBRIA_RANDOM_PARAMS, preload=_GAME_MODULES)
def equilibria_random_task(params: dict, seed: int) -> dict:
    """A random symmetric n x n game -> its numbers of equilibria and ESS.

    ``payoffs``: "normal" (standard normal entries), "uniform" (on [0, 1)) or
    "integers" (uniform on -5..5, often degenerate).
    """
    from lctgames.equilibria.nash import nash_equilibria
    from lctgames.games.matrix import MatrixGame

    for key, par in EQUILIBRIA_RANDOM_PARAMS.items():  # library callers skip parse_config
        par.check(f"parameter {key!r}", params[key])
    n = params["n"]
    rng = np.random.default_rng(seed)
    kind = params["payoffs"]
    if kind == "normal":
        A = rng.standard_normal((n, n))
    elif kind == "uniform":
        A = rng.random((n, n))
    else:
        A = rng.integers(-5, 6, (n, n)).astype(float)
    eqs = nash_equilibria(MatrixGame.symmetric(A))
    ess = eqs.ess()
    return {
        "n_equilibria": len(eqs),
        "n_symmetric": len(eqs.symmetric_equilibria()),
        "n_pure": len(eqs.pure_equilibria()),
        "n_ess": len(ess),
        "n_pure_ess": sum(1 for e in ess if e.pure),
        "complete": eqs.complete,
        "degenerate": eqs.degenerate,
    }
