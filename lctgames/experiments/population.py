"""The ``check`` sweep task: population learning on a game, with its verdict
(:func:`lctgames.learning.convergence.check` on an example game or a JSON game file)."""

from __future__ import annotations

from collections.abc import Callable

from lctgames.core import budget
from lctgames.core.validation import COUNT, Rule
from lctgames.games import examples
from lctgames.games.matrix import MatrixGame, load_game
from lctgames.learning.convergence import check
from lctgames.learning.learners import make_learner
from lctgames.sweep import Param, one_of, register_task, table, text

__all__ = ["check_task"]

_NAMED_GAMES = ("hawk-dove", "coordination", "rps", "prisoners-dilemma")


def _check_setup(params: dict):
    """The check run's game and learner."""
    named: dict[str, Callable[[], MatrixGame]] = {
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


def _check_estimate(params: dict) -> budget.Estimate:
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
