"""The sweep task ``convergence-map``: one point of a convergence map.

:func:`map_task` runs the randomly matched population of
:func:`lctgames.learning.convergence.check` and the learner's predicted rest point
(:func:`lctgames.learning.restpoints.predict`) with the parameters of one grid point, and
returns where the population landed, the prediction with its 95% interval, the distances
to the Nash equilibria and the verdict.  Importing this module registers the task
(:func:`lctgames.sweep.register_task`).
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Protocol, cast

from lctgames.core import budget
from lctgames.core.validation import COUNT, NON_NEGATIVE, SHARE, Rule
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame, game_from_dict, load_game
from lctgames.learning.convergence import check
from lctgames.learning.learners import LEARNERS, PARAMETER_RULES, make_learner
from lctgames.learning.matching import MatrixRewards
from lctgames.learning.restpoints import predict, prediction_estimate, settling_rounds
from lctgames.sweep import Param, list_of, one_of, register_task

__all__ = ["MAP_TASK", "LEARNER_FIELDS", "auto_rounds", "map_task"]

#: Name of the sweep task that runs one point of a map.
MAP_TASK = "convergence-map"

#: Every learner parameter a map point takes (null: the learner's default).
LEARNER_FIELDS = tuple(sorted({f.name for cls in LEARNERS.values() for f in fields(cls)}))


def auto_rounds(learner, methods: int, conflict_fraction: float = 1.0) -> int:
    """Rounds a point runs with ``rounds="auto"``: ``max(2000, 5 run)``, ``run`` the
    rounds a constant-step learner needs for its rarely exploited estimates to refresh
    (:func:`lctgames.learning.restpoints.settling_rounds`, divided by the conflict fraction), so
    that the verdict's last-fifth window spans a settling run."""
    run = settling_rounds(learner, methods)[1]
    return int(max(2000, 5 * math.ceil(run / conflict_fraction)))


def _task_game(spec):
    game = load_game(spec) if isinstance(spec, str) else game_from_dict(spec, "parameter 'game'")
    if not game.is_symmetric:
        raise LctInputError("parameter 'game': population matching needs a symmetric game")
    return MatrixGame.symmetric(game.A, game.methods, game.name)


def map_task(params: dict, seed: int) -> dict:
    """One point of a convergence map: the population's landing point, the predicted rest
    point and the verdict (:func:`lctgames.learning.convergence.check`).

    Parameters: ``game`` (a game as a dict ``{"methods", "A", "name"}`` or a JSON game
    file), ``learner`` and its parameters (``rho``, ``gamma``, ``beta``, ``choice``,
    ``temperature``, ``s0``, ``shift``, ``phi``, ``w0``; null: the learner's default),
    ``agents``, ``rounds`` (an integer or ``"auto"``: :func:`auto_rounds`),
    ``replicates``, ``conflict_fraction``, ``noise`` (reward noise s.d.),
    ``init_mix`` (null: the learner's random start), ``tol`` (null: the verdict's
    default).  The population and the prediction use the run's seed.
    """
    game, learner, rounds = _map_setup(params)
    frac = float(params["conflict_fraction"])
    rewards = MatrixRewards(game.A, noise_sd=float(params["noise"]))
    init = params["init_mix"]
    pred = predict(game, learner, rewards=rewards, init_mix=init, seed=seed)
    res, _, eqs = check(
        game, learner, agents=int(params["agents"]), rounds=rounds,
        replicates=int(params["replicates"]), seed=seed, tol=params["tol"],
        conflict_fraction=frac, rewards=rewards, init_mix=init, prediction=pred,
    )  # fmt: skip
    sym = [d for d in res.distances if d is not None]
    ess = [d for d, e in zip(res.distances, eqs, strict=True) if e.ess and d is not None]
    return {
        "learner_params": learner.params,
        "rounds": rounds,
        "window": res.window,
        "tolerance": res.tolerance,
        "verdict": res.verdict,
        "equilibrium": res.equilibrium,
        "nearest_equilibrium": res.nearest_equilibrium,
        "final_mix": list(res.final_mix),
        "final_mix_ci_low": list(res.final_mix_ci_low),
        "final_mix_ci_high": list(res.final_mix_ci_high),
        "distances": list(res.distances),
        "tv_to_nearest": min(sym) if sym else None,
        "tv_to_ess": min(ess) if ess else None,
        "predicted": res.predicted,
        "tv_to_predicted": res.tv_to_predicted,
        "at_predicted": res.at_predicted,
        "power": res.power,
        "discriminates": res.discriminates,
        "evidence": list(res.evidence),
    }


def _map_setup(params: dict):
    """A point's game, learner and rounds (what the task and its check build)."""
    game = _task_game(params["game"])
    learner = make_learner(params["learner"], **{k: params[k] for k in LEARNER_FIELDS})
    rounds = params["rounds"]
    if rounds == "auto":
        rounds = auto_rounds(learner, game.shape[0], float(params["conflict_fraction"]))
    return game, learner, int(rounds)


def _map_estimate(params: dict):
    game, learner, rounds = _map_setup(params)
    m = game.shape[0]
    run = budget.matching(params["agents"], rounds, params["replicates"], m)
    return budget.total([run, prediction_estimate(learner, m)], "one map point")


class _Described(Protocol):
    """A :class:`~lctgames.sweep.Param` rule function with the words it is listed by."""

    what: str

    def __call__(self, name: str, value: object) -> None: ...


def _game_spec(name: str, value: object) -> None:
    if not isinstance(value, str | dict):
        raise LctInputError(f"{name} must be a JSON game file or a game table, got {value!r:.60}")


def _rounds_spec(name: str, value: object) -> None:
    if value != "auto":
        COUNT.check(name, value)


# A function takes attributes at run time; the casts only let mypy see the protocol.
cast(_Described, _game_spec).what = "a JSON game file or a game table"
cast(_Described, _rounds_spec).what = "an integer >= 1 or 'auto'"
_CHOICE = one_of("epsilon", "boltzmann")
_CONVERGENCE_MAP_PARAMS = {
    "game": Param(None, _game_spec),
    "learner": Param("q", one_of(*LEARNERS)),
    **{
        k: Param(None, _CHOICE if k == "choice" else PARAMETER_RULES[k], nullable=True)
        for k in LEARNER_FIELDS
    },
    "agents": Param(1000, Rule(integer=True, low=2)),
    "rounds": Param("auto", _rounds_spec),
    "replicates": Param(4, COUNT),
    "conflict_fraction": Param(1.0, SHARE),
    "noise": Param(0.0, NON_NEGATIVE),
    "init_mix": Param(None, list_of(NON_NEGATIVE), nullable=True),
    "tol": Param(None, Rule(low=0.0, high=1.0, low_open=True, high_open=True), nullable=True),
}
register_task(
    MAP_TASK,
    params=_CONVERGENCE_MAP_PARAMS,
    check=_map_setup,
    estimate=_map_estimate,
)(map_task)
