"""Where a learner's population lands: :func:`predict` picks the computation for a learner.

Exact methods (logit QRE, perturbed best-response equilibria, replicator rest points)
give the candidates; the learner's mean dynamics (:mod:`lctgames.learning.dynamics`) from the
starting mix picks the stable one it reaches.  Constant-step Q-learning goes through
:func:`lctgames.learning.restpoints.q_learning.q_rest_points`.
"""

from __future__ import annotations

from dataclasses import replace

from lctgames.core.numeric import payoff_span
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.learning.dynamics import rest_point
from lctgames.learning.restpoints.best_response import perturbed_br_equilibria
from lctgames.learning.restpoints.common import (
    Prediction,
    nearest_candidate,
    payoff_matrix,
    start_mix,
)
from lctgames.learning.restpoints.logit import logit_qre
from lctgames.learning.restpoints.q_learning import q_rest_points
from lctgames.learning.restpoints.replicator import replicator_rest_points
from lctgames.team import RewardRule


def _exact_prediction(A, learner, cands, x_start, settings, note) -> Prediction:
    """Landing point of an exact method: where the learner's mean dynamics (from
    :mod:`lctgames.learning.dynamics`) goes from ``x_start``, matched to a stable candidate."""
    name = getattr(learner, "name", "")
    if name == "sfp":
        end = rest_point(A, x_start, "logit", temperature=learner.temperature, horizon=400.0)
        tol = 1e-4
        method = "logit-qre"
    elif name == "fp":
        end = rest_point(A, x_start, "best-response", beta=learner.beta, horizon=200.0)
        tol = 0.02  # Euler steps of the discontinuous dynamics chatter around ties
        method = "perturbed-best-response"
    else:
        # the replicator from an interior start; a start on the boundary stays there.
        # Its speed is proportional to the payoffs: at least 2000 time units of the
        # game's own scale 1 / payoff_span, so that a game times 1e-6 gets there too
        horizon = 2000.0 * max(1.0, 1.0 / payoff_span(A))
        end = rest_point(A, x_start, "replicator", horizon=horizon)
        tol = 1e-3
        method = "replicator-rest-point"
    idx = nearest_candidate(cands, end, tol)
    mix = ci = None
    if idx is not None:
        mix = cands[idx].mix
        ci = tuple((v, v) for v in mix)
    settings = dict(settings, end=[float(v) for v in end], match_tol=tol)
    return Prediction(
        mix,
        method,
        ci,
        idx,
        tuple(cands),
        (),
        name,
        dict(getattr(learner, "params", {})),
        tuple(f"s{i}" for i in range(A.shape[0])),
        tuple(float(v) for v in x_start),
        None,
        settings,
        note,
    )


def predict(
    game,
    learner,
    *,
    rewards=None,
    init_mix=None,
    seed=None,
    reward_rule=None,
    progress=None,
    **q_kw,
) -> Prediction:
    """Where a randomly matched population of ``learner`` is predicted to land.

    * ``sfp``: the logit QRE at its temperature (:func:`logit_qre`);
    * ``fp``: the perturbed best-response equilibria at its exploration
      (:func:`perturbed_br_equilibria`);
    * ``erev-roth``: the rest points of its mean-field (replicator) dynamics
      (:func:`replicator_rest_points`; with forgetting φ > 0 the rest points of the mean
      field are the same, the noise around them is not modelled);
    * ``q``: the fixed points of its frozen-mix response (:func:`q_rest_points`), with the
      small-step limit points in ``limit``.

    The landing point (``mix``) is the stable rest point the learner's mean dynamics
    reaches from ``init_mix`` (default: the uniform mix, where the learners' random
    initial states start a population).

    Parameters
    ----------
    game : MatrixGame (symmetric) or array_like (M, M)
        The local game (the source of the rewards, as for
        :func:`lctgames.learning.matching.simulate`).
    learner : a learner of :mod:`lctgames.learning.learners`
    rewards : reward model, optional
        Used by Q-learning's frozen-mix estimate (reward noise and resampled EI
        change it); the other learners respond to expected payoffs.
    init_mix : array_like, optional
    seed : int, Generator or None
        For the Monte Carlo estimate (Q-learning) and the random QRE starts.
    reward_rule : RewardRule or {"local", "team", "aligned"}, optional
        The learning reward (:class:`lctgames.team.RewardRule`): the rest points are
        those of the learned game (team or aligned); Q-learning's frozen-mix learners
        get the transformed rewards (the frozen opponent's own reward drawn from the
        reward model).  A rule whose reward depends on the whole population (team
        scope ``population``, the ``population`` baseline) has no frozen-mix or
        mean-field prediction here: ``mix`` is None and ``note`` says why (fictitious
        play, which does not use rewards, is still predicted).
    progress : callable(done, total), optional
        :data:`lctgames.core.progress.ProgressCallback`, in steps of the computation.
    **q_kw
        Sizes for :func:`q_rest_points` (``learners``, ``batches``, ``grid_learners``,
        ``grid``).

    Returns
    -------
    Prediction
        With the game's method names.
    """
    local = game if isinstance(game, MatrixGame) else MatrixGame.symmetric(payoff_matrix(game))
    payoff_matrix(local)  # symmetric
    rule = RewardRule.coerce(reward_rule)
    learned = rule.learned_game(local)
    A = payoff_matrix(learned)
    m = A.shape[0]
    x_start = start_mix(init_mix, m)
    name = getattr(learner, "name", "")
    exact_progress = progress is not None and (name != "q" or not rule.static)
    if exact_progress:
        progress(0, 1)
    if name not in ("q", "sfp", "fp", "erev-roth"):
        raise LctInputError(f"no rest-point prediction for learner {name!r}")
    if not rule.static and name != "fp":
        pred = Prediction(
            None,
            "none",
            None,
            None,
            (),
            (),
            name,
            dict(getattr(learner, "params", {})),
            tuple(local.methods),
            tuple(float(v) for v in x_start),
            None,
            {"reward_rule": rule.to_dict()},
            f"no prediction for the {rule} reward: it depends on the whole population, "
            "not on a frozen mix",
        )
    elif name == "q":
        pred = q_rest_points(
            local, learner, rewards=rewards, start=x_start, seed=seed, reward_rule=rule,
            progress=progress, **q_kw,
        )  # fmt: skip
    elif name == "sfp":
        tau = learner.temperature
        cands = logit_qre(A, tau, seed=seed if seed is not None else 0)
        note = (
            "its logit choice noise shifts the logit QRE off the equilibrium, toward the "
            "uniform mix (the shift vanishes as τ → 0)"
        )
        pred = _exact_prediction(A, learner, cands, x_start, {"temperature": tau}, note)
    elif name == "fp":
        beta = learner.beta
        cands = perturbed_br_equilibria(A, beta)
        note = (
            "exploration with β mixes a uniform share β/M into its best responses (an "
            "interior equilibrium with every share >= β/M does not move)"
        )
        pred = _exact_prediction(A, learner, cands, x_start, {"beta": beta}, note)
    else:
        cands = replicator_rest_points(A)
        note = (
            "its mean field is the replicator dynamics slowed by the growing "
            "propensities: the population approaches the rest point ever more slowly"
        )
        pred = _exact_prediction(A, learner, cands, x_start, {}, note)
    if exact_progress:
        progress(1, 1)
    settings = dict(pred.settings, reward_rule=rule.to_dict())
    return replace(pred, methods=tuple(local.methods), settings=settings)
