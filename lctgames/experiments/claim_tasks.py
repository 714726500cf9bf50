"""Sweep tasks for claims whose experiment no built-in task runs.

Each is a thin ``task(params, seed) -> dict`` over public study functions, registered with
its parameters (rules checked when a claim file loads) under its own reference
``lctgames.experiments.claim_tasks:<function>``, the name claim files use:

- :func:`paths_task`: thesis Figure 6.7 (:func:`lctgames.sim.paths.simulate_paths`);
- :func:`aibo_task`: thesis Figures 4.14–4.16
  (:func:`lctgames.experiments.foraging.aibo_experiment`), with the robots' size, speed and
  vision, which the thesis does not give, as parameters;
- :func:`identity_task`: thesis ch. 5, K·u = T(1 − EI) on synthetic logs and symbolically;
- :func:`reduction_task`: thesis ch. 5, the Assumption-1 reduction on random cycle models
  (:func:`lctgames.extensive.reduction_check`);
- :func:`patrol_junction_task`: Hernández et al. (2012) §4, the choices at the figure's
  T-junction under one multiplier (:func:`lctgames.experiments.patrol.multiplier_study`).
"""

from __future__ import annotations

import math

import numpy as np

from lctgames.core import budget
from lctgames.core.validation import COUNT, NON_NEGATIVE, POSITIVE, PROBABILITY, WEIGHT, Rule
from lctgames.errors import LctInputError
from lctgames.events.ei import cell_stats
from lctgames.events.synth import default_model, synthesize
from lctgames.experiments.foraging import aibo_experiment
from lctgames.experiments.patrol import multiplier_study
from lctgames.extensive import build_tree, model_from_dict, reduction_check
from lctgames.games.lct import lct_games
from lctgames.sim.foraging import ForagingConfig
from lctgames.sim.paths import PathConfig, congestion_equilibria, simulate_paths
from lctgames.sim.selectors import parse_selector
from lctgames.sweep import Param, flag, one_of, register_task, text

__all__ = [
    "paths_task",
    "aibo_task",
    "identity_task",
    "reduction_task",
    "patrol_junction_task",
]

_HERE = "lctgames.experiments.claim_tasks"


def _lengths(spec: str):
    try:
        return tuple(float(x) for x in spec.split(","))
    except ValueError:
        raise LctInputError(f"lengths must be comma-separated numbers, got {spec!r}") from None


_PATHS_PARAMS = {
    "agents": Param(4, Rule(integer=True, low=2, high=12)),
    "lengths": Param("10,11", text("comma-separated free-flow times", _lengths)),
    "crowding": Param(0.4, NON_NEGATIVE),
    "jitter": Param(0.05, NON_NEGATIVE),
    "runs": Param(21, COUNT),
    "selector": Param("ei", text("a selector name")),
    "trials": Param(100, COUNT),
}


def _paths_setup(params: dict):
    cfg = PathConfig(
        n_agents=int(params["agents"]),
        lengths=_lengths(params["lengths"]),
        crowding=float(params["crowding"]),
        jitter=float(params["jitter"]),
        runs=int(params["runs"]),
    )
    return cfg, parse_selector(str(params["selector"]), "paths")


def _paths_estimate(params: dict):
    cfg, _ = _paths_setup(params)
    return budget.paths(cfg.n_agents, params["trials"], cfg.runs, cfg.n_paths)


@register_task(
    f"{_HERE}:paths_task",
    params=_PATHS_PARAMS,
    check=_paths_setup,
    estimate=_paths_estimate,
    preload=("lctgames.sim.paths",),
)
def paths_task(params: dict, seed: int) -> dict:
    """Agents choosing between paths over ``runs`` runs with EI carried over (thesis Fig.
    6.7), ``trials`` independent experiments.

    Per trial: ``rank1`` ... ``rankN`` (runs on path 1 of the agent with the most, second
    most... such runs), ``settled`` (1 when all agents but the last take path 1 in at least
    70% of the runs and the last in 20–80%), ``late_at_equilibrium`` (share of the second
    half's runs whose split is a pure equilibrium split of the congestion game).
    """
    cfg, sel = _paths_setup(params)
    res = simulate_paths(cfg, sel, trials=int(params["trials"]), seed=seed)
    rc = res.ranked_path_counts()
    n = cfg.n_agents
    eq = congestion_equilibria(cfg)
    on1 = {s[0] for s in eq.splits}
    late = res.splits()[:, cfg.runs // 2 :, 0]
    settled = (rc[:, : n - 1] >= 0.7 * cfg.runs).all(axis=1)
    settled &= (rc[:, n - 1] >= 0.2 * cfg.runs) & (rc[:, n - 1] <= 0.8 * cfg.runs)
    out = {f"rank{k + 1}": rc[:, k].tolist() for k in range(n)}
    return {
        **out,
        "settled": settled.astype(float).tolist(),
        "late_at_equilibrium": np.isin(late, list(on1)).mean(axis=1).tolist(),
        "equilibrium_splits": [list(s) for s in eq.splits],
    }


_AIBO_PARAMS = {
    "trials": Param(10, COUNT),
    "prelim_minutes": Param(15.0, POSITIVE),
    "robot_radius": Param(0.15, Rule(low=0.05, high=0.4)),
    "speed": Param(0.1, Rule(low=0.02, high=1.0)),
    "vision": Param(1.0, Rule(low=0.1, high=3.0)),
    "conflict_distance": Param(2.0, NON_NEGATIVE),
}


def _aibo_setup(params: dict):
    return ForagingConfig.aibo(
        robot_radius=float(params["robot_radius"]),
        speed=float(params["speed"]),
        vision=float(params["vision"]),
        conflict_distance=float(params["conflict_distance"]),
    )


def _aibo_estimate(params: dict):
    cfg = _aibo_setup(params)
    prelim = budget.foraging(cfg.n_agents, 1, params["prelim_minutes"], cfg.dt)
    trials = budget.foraging(cfg.n_agents, params["trials"], cfg.minutes, cfg.dt)
    return budget.total([prelim, trials, trials, trials], "one AIBO experiment")


@register_task(
    f"{_HERE}:aibo_task",
    params=_AIBO_PARAMS,
    check=_aibo_setup,
    estimate=_aibo_estimate,
    preload=("lctgames.sim.foraging",),
)
def aibo_task(params: dict, seed: int) -> dict:
    """The AIBO experiment of thesis §4.3: EI from a preliminary run's Q, noise and repel.

    ``cells``: one per selector (``ei``, ``noise``, ``repel``) with per-trial
    ``pucks_per_minute``, ``delivered``, ``conflicts``; the EI cell also has
    ``prefers_repel`` per robot (1 when its final learned −EI of repel, averaged over the
    trials, is above that of noise).
    """
    cfg = _aibo_setup(params)
    res = aibo_experiment(
        cfg, trials=int(params["trials"]), prelim_minutes=float(params["prelim_minutes"]),
        seed=seed,
    )  # fmt: skip
    methods = list(res["methods"])
    cells = []
    for sel in ("ei", "noise", "repel"):
        s = res[sel]
        cell = {
            "selector": sel,
            "pucks_per_minute": list(s["pucks_per_minute"]),
            "delivered": list(s["delivered"]),
            "conflicts": list(s["conflicts"]),
        }
        if sel == "ei" and s["q"] is not None:
            q = np.asarray(s["q"], dtype=float).mean(axis=0)  # robots x methods
            cell["prefers_repel"] = (
                (q[:, methods.index("repel")] > q[:, methods.index("noise")]).astype(float).tolist()
            )
        cells.append(cell)
    return {"cells": cells, "methods": methods}


_IDENTITY_PARAMS = {
    "agents": Param(10, Rule(integer=True, low=2)),
    "trials": Param(2, COUNT),
    "minutes": Param(20.0, POSITIVE),
    "weight": Param(1.0, WEIGHT),
    "gain": Param("identity", text("a gain (identity, linear:K, power:E, ...)")),
    "symbolic": Param(True, flag),
}


def _identity_estimate(params: dict):
    model = default_model()
    cycle = float((model.active + model.passive).min())
    horizon = 60.0 * float(params["minutes"])
    return budget.synthetic_log(params["agents"], params["trials"], horizon, cycle)


@register_task(
    f"{_HERE}:identity_task",
    params=_IDENTITY_PARAMS,
    aliases={"robots": "agents"},  # deprecated: goes in the next release
    estimate=_identity_estimate,
    preload=("lctgames.games.lct",),
)
def identity_task(params: dict, seed: int) -> dict:
    """K·u against T(1 − EI) (thesis ch. 5) on a synthetic log's games.

    ``max_error``: the largest ``|payoff − T(1 + negEI)| / T`` over the cells of the games
    built from a log of :func:`lctgames.events.synth.synthesize` (0 up to rounding when the
    identity holds); ``symbolic``: whether sympy finds ``K·u − T(1 − EI)`` identically 0
    for the gain (:func:`lctgames.extensive.symbolic.derive_payoff`; null when not asked).
    """
    model = default_model()
    horizon = 60.0 * float(params["minutes"])
    log = synthesize(model, robots=int(params["agents"]), horizon=horizon,
                     trials=int(params["trials"]), seed=seed)  # fmt: skip
    cells = cell_stats(log, weight=float(params["weight"]), methods=model.methods)
    games = lct_games(cells, horizon=horizon, gain=params["gain"])
    err = np.abs(games.payoff.A - horizon * (1.0 + games.neg_ei.A)).max() / horizon
    symbolic = None
    if params["symbolic"]:
        from lctgames.extensive.symbolic import derive_payoff  # sympy: only when asked

        symbolic = bool(derive_payoff(params["gain"]).equals_T_one_minus_ei)
    return {"max_error": float(err), "symbolic": symbolic, "events": len(log)}


_REDUCTION_PARAMS = {
    "kind": Param("stationary", one_of("stationary", "schedule", "unequal")),
    "methods": Param(2, Rule(integer=True, low=2, high=3)),
    "cycles": Param(4.0, Rule(low=1.0, high=8.0)),
    "decay": Param(0.5, Rule(low=0.05, high=1.0)),
    "tree": Param(True, flag),
}


def _random_model(params: dict, rng: np.random.Generator):
    """A random cycle model of the kind asked, and a horizon of ``cycles`` cycles."""

    n = int(params["methods"])
    active = rng.uniform(0.5, 3.0, (n, n))
    active = (active + active.T) / 2  # a conflict's active interval is the pair's
    cost = rng.uniform(0.0, 1.0, (n, n))
    if params["kind"] == "unequal":
        passive = rng.uniform(3.0, 9.0, (n, n))  # cycles of 3.5-12 s
        passive = (passive + passive.T) / 2  # both robots' cycles end together
    else:
        passive = 10.0 - active  # every joint choice has a 10 s cycle
    data = {
        "methods": [f"m{k}" for k in range(n)],
        "active": active.tolist(),
        "passive": passive.tolist(),
        "cost": cost.tolist(),
    }
    if params["kind"] == "schedule":
        d = float(params["decay"])
        data["schedule"] = [{"gain_scale": d**j} for j in range(12)]
    cycle = float((active + passive).mean())
    return model_from_dict(data, f"random {params['kind']} model"), float(params["cycles"]) * cycle


def _reduction_estimate(params: dict):
    """The tree's nodes, at most (n²)^k per level k up to the horizon over the shortest
    cycle a random model can have (3.5 s with unequal cycles, 10 s otherwise)."""

    n = int(params["methods"])
    shortest = 3.5 if params["kind"] == "unequal" else 10.0
    mean = 7.75 if params["kind"] == "unequal" else 10.0
    levels = math.ceil(float(params["cycles"]) * mean / shortest)
    nodes = sum(float(n * n) ** k for k in range(levels + 1)) if params["tree"] else 0.0
    return budget.tree_nodes(nodes, "one reduction check")


@register_task(
    f"{_HERE}:reduction_task",
    params=_REDUCTION_PARAMS,
    estimate=_reduction_estimate,
    preload=("lctgames.extensive",),
)
def reduction_task(params: dict, seed: int) -> dict:
    """The Assumption-1 reduction on one random cycle model (thesis ch. 5).

    ``kind``: ``stationary`` (every joint choice a 10 s cycle), ``schedule`` (the same
    with the gain scaled by ``decay``^j at the j-th conflict) or ``unequal`` (cycle lengths
    differ by cell); the horizon is ``cycles`` mean cycles.  Results of
    :func:`lctgames.extensive.reduction_check`: ``relative_difference`` (max |tree − K·u|
    over the largest |K·u|), ``within_truncation``, ``equilibria_changed``, ``exact_cycles``
    (T a whole number of cycles in every cell) and, with ``tree``, ``max_regret``: the
    largest regret, in the tree, of stationary play of an equilibrium of K·u, over the
    largest |K·u| (0 when every K·u equilibrium is one of the tree).
    """
    model, horizon = _random_model(params, np.random.default_rng(seed))
    tree = build_tree(model, horizon) if params["tree"] else None
    rep = reduction_check(model, horizon, tree=tree)
    scale = float(np.abs(rep.reduced_game.A).max()) or 1.0
    regrets = [float(np.max(r)) for label, _, r in rep.extensive_regrets if label == "K*u"]
    return {
        "relative_difference": rep.relative_difference,
        "within_truncation": rep.within_truncation,
        "equilibria_changed": rep.equilibria_changed,
        "exact_cycles": bool(np.all(rep.exact_cycles)),
        "max_regret": max(regrets) / scale if regrets else None,
        "horizon": horizon,
    }


_JUNCTION_PARAMS = {
    "map": Param("A", one_of("A", "B")),
    "multiplier": Param(100.0, POSITIVE),
    "trials": Param(10, COUNT),
    "episodes": Param(8, COUNT),
    "max_episode_steps": Param(4000, COUNT),
    "gamma": Param(0.1, PROBABILITY),
    "incremental": Param("streak", one_of("streak", "episode", "none")),
    "battery": Param(None, COUNT, nullable=True),
}


@register_task(
    f"{_HERE}:patrol_junction_task", params=_JUNCTION_PARAMS, preload=("lctgames.sim.patrol",)
)
def patrol_junction_task(params: dict, seed: int) -> dict:
    """One patroller under one multiplier of the initial values, watching the map's
    T-junction (Hernández et al. 2012, §4 and Fig. 2).

    ``west_east``: share of the learning steps from the junction (entered facing east)
    that chose west or east; ``later_steps`` per trial: mean steps of the episodes after
    the first (capped episodes count at the cap); ``first_steps`` per trial.
    """
    m = float(params["multiplier"])
    study = multiplier_study(
        params["map"], [m], trials=int(params["trials"]), episodes=int(params["episodes"]),
        max_episode_steps=int(params["max_episode_steps"]), seed=seed,
        gamma=float(params["gamma"]), incremental=params["incremental"],
        battery=params["battery"],
    )  # fmt: skip
    cell = study[m]
    steps = np.asarray(cell["episode_steps"], dtype=float)
    later = steps[:, 1:].mean(axis=1) if steps.shape[1] > 1 else steps[:, 0]
    return {
        "west_east": cell["west_east"],
        "visits": int(np.sum(cell["choices"])),
        "first_steps": steps[:, 0].tolist(),
        "later_steps": later.tolist(),
        "complete": np.asarray(cell["complete"]).mean(axis=1).tolist(),
    }
