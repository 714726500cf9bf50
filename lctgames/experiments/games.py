"""Game studies as sweep tasks: synthetic events -> LCT game -> equilibria and ESS
(``synth-game``, :func:`synth_game_task`), and the equilibria of random symmetric games
(``equilibria-random``, :func:`equilibria_random_task`)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from lctgames.core import budget
from lctgames.core.numeric import tv_distance
from lctgames.core.validation import COUNT, NON_NEGATIVE, POSITIVE, WEIGHT, Rule
from lctgames.equilibria.nash import nash_equilibria
from lctgames.events.ei import cell_stats
from lctgames.events.synth import Dist, SynthModel, default_model, strategy_matrix, synthesize
from lctgames.games.gains import Gain
from lctgames.games.lct import lct_games, reduced_payoff
from lctgames.games.matrix import MatrixGame
from lctgames.sweep import Param, one_of, predicate, register_task, text

__all__ = [
    "SYNTH_GAME_PARAMS",
    "SYNTH_GAME_DEFAULTS",
    "synth_game_task",
    "EQUILIBRIA_RANDOM_PARAMS",
    "EQUILIBRIA_RANDOM_DEFAULTS",
    "equilibria_random_task",
]


def _is_list(v) -> bool:
    return isinstance(v, list)


def _family(name: str) -> Dist:
    return Dist(name, 1.0, 0.0)


def _gain_spec(text: str) -> Gain:
    return Gain.from_spec(text)


#: Parameters of the synth-game task.
SYNTH_GAME_PARAMS = {
    "agents": Param(10, Rule(integer=True, low=2)),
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


def _synth_setup(params: dict) -> tuple[SynthModel, float]:
    """The synth-game run's model and horizon (what the task and its check build)."""
    model = default_model()
    if params["family"] is not None:
        model = replace(model, family=params["family"])
    if params["cv"] is not None:
        model = replace(model, cv=float(params["cv"]))
    if params["strategy"] is not None:
        strategy_matrix(params["strategy"], int(params["agents"]), len(model.methods))
    return model, 60.0 * float(params["minutes"])


def _synth_estimate(params: dict) -> budget.Estimate:
    model, horizon = _synth_setup(params)
    cycle = float((model.active + model.passive).min())
    return budget.synthetic_log(params["agents"], params["trials"], horizon, cycle)


def _mix(p, methods) -> dict:
    return {m: float(x) for m, x in zip(methods, p, strict=True)}


@register_task(
    "synth-game",
    params=SYNTH_GAME_PARAMS,
    aliases={"robots": "agents"},  # deprecated: goes in the next release
    check=_synth_setup,
    estimate=_synth_estimate,
)
def synth_game_task(params: dict, seed: int) -> dict:
    """Synthetic events -> per-cell EI -> LCT game -> its equilibria and ESS.

    Draws an event log from :func:`lctgames.events.synth.default_model` (``family`` and ``cv``
    override the model's noise) for ``agents`` robots over ``trials`` trials of
    ``minutes`` minutes, builds the ``game`` ("neg-ei" or "payoff") with
    :func:`lctgames.games.lct.lct_games`, and finds its equilibria.  The ESS of the game built
    from the model's true means are recorded alongside, with ``ess_error``: the largest
    total-variation distance from a true ESS to the nearest estimated one (null when
    either set is empty).
    """
    for key in ("game", "weight"):  # library callers skip parse_config
        SYNTH_GAME_PARAMS[key].check(f"parameter {key!r}", params[key])
    model, horizon = _synth_setup(params)
    weight = float(params["weight"])
    log = synthesize(
        model,
        robots=params["agents"],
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
        error = max(min(tv_distance(t, e) for e in ess) for t in true_ess)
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


def _equilibria_random_estimate(params: dict) -> budget.Estimate:
    n = int(params["n"])
    return budget.equilibria(n, n, symmetric=True, what=f"equilibria-random n = {n}")


@register_task(
    "equilibria-random", params=EQUILIBRIA_RANDOM_PARAMS, estimate=_equilibria_random_estimate
)
def equilibria_random_task(params: dict, seed: int) -> dict:
    """A random symmetric n x n game -> its numbers of equilibria and ESS.

    ``payoffs``: "normal" (standard normal entries), "uniform" (on [0, 1)) or
    "integers" (uniform on -5..5, often degenerate).
    """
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
