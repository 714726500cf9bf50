"""Did a population of learners reach the team optimum?

:func:`team_outcome` compares a learning run's final mix with the team optimum of
:mod:`lctgames.team` (the best symmetric mix of the pair total), allowing for the shift
the learner's exploration or logit choice imposes at the optimum
(:func:`lctgames.learning.convergence_evidence.expected_point`).  It judges a run, so it
lives with the learning code; :mod:`lctgames.team` knows nothing of learners.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from lctgames.core.numeric import payoff_span, tv_distance
from lctgames.errors import LctInputError
from lctgames.games.matrix import MatrixGame
from lctgames.learning.convergence_evidence import SAME_POINT, discrimination, expected_point
from lctgames.team.optimum import TeamOptimum, team_matrix, team_optimum
from lctgames.team.prices import json_ratio, price_ratio

__all__ = ["team_outcome"]


def team_outcome(
    final_mix: ArrayLike,
    game: MatrixGame,
    optimum: TeamOptimum | None = None,
    *,
    tol: float,
    learner=None,
    learned: MatrixGame | None = None,
    references=(),
) -> dict:
    """How a population's final mix compares with the team optimum.

    Parameters
    ----------
    final_mix : array_like, shape (m,)
        The population's realised mix (e.g. ``ConvergenceResult.final_mix``).
    game : MatrixGame
        The team measure's game (its ``A + B``; e.g. the −EI game).
    optimum : TeamOptimum, optional
        Default: :func:`lctgames.team.team_optimum` of ``game``.
    tol : float
        TV tolerance (as in the convergence verdict).
    learner : optional
        For the shift its exploration or logit choice imposes
        (:func:`lctgames.learning.convergence.expected_point`).
    learned : MatrixGame, optional
        The game the learners optimise, in which that shift is computed (logit
        choice depends on the payoff scale); default the team game.
    references : sequence of (label, mix, radius), optional
        The other points the run is judged against (the symmetric equilibria, the
        predicted landing point; as for
        :func:`lctgames.learning.convergence_evidence.discrimination`): ``reached`` cannot
        tell the optimum from one of them within ``tol`` of it.

    Returns
    -------
    dict
        ``team_value`` of the final mix (``x·S·x``), the optimum's ``optimum_value``
        and ``optimum_mix`` (the nearest maximiser), ``gap`` and ``ratio`` (as the
        prices; the ratio is None when undefined or infinite), ``distance`` (TV to
        the optimum mix), ``expected_point`` (where the
        learner would settle at the optimum) with its ``expected_value``, and
        ``reached``: within ``tol`` (TV) of the optimum mix or of that expected point,
        or with a pair total at least the expected point's (or the optimum's, if
        lower) minus ``tol`` times the scale of the pair totals
        (:func:`lctgames.core.numeric.payoff_span`; a mix within ``tol / 2`` (TV) of a
        point has a pair total within that of the point's).  ``power``: can ``tol`` tell
        the optimum from the ``references``
        (:func:`~lctgames.learning.convergence_evidence.discrimination`), and
        ``discriminates``, its verdict (docs/verdicts.md).

    Examples
    --------
    >>> from lctgames.games.examples import prisoners_dilemma
    >>> out = team_outcome([1.0, 0.0], prisoners_dilemma(), tol=0.02)
    >>> out["reached"], out["gap"]
    (True, 0.0)
    """
    opt = team_optimum(game) if optimum is None else optimum
    if opt.symmetric_value is None:
        raise LctInputError("the team optimum of a population needs a symmetric game")
    x = np.asarray(final_mix, dtype=float)
    S = team_matrix(game)
    span = payoff_span(S)
    mixes = np.array(opt.symmetric_mixes)
    d = tv_distance(x[None], mixes)
    j = int(np.argmin(d))
    star = mixes[j]
    L = S if learned is None else np.asarray(learned.A, dtype=float)
    exp = star if learner is None else expected_point(L, star, learner)
    value = float(x @ S @ x)
    eps = 1e-9 * span
    d_exp = float(tv_distance(x, exp))
    exp_value = float(exp @ S @ exp)
    power = discrimination(references, tol, against=("the team optimum", star, SAME_POINT))
    # a flat optimum (e.g. a continuum of maximisers) is reached by its value
    good_value = value >= min(exp_value, opt.symmetric_value) - tol * span
    return {
        "team_value": value,
        "optimum_value": opt.symmetric_value,
        "optimum_mix": [float(v) for v in star],
        "gap": opt.symmetric_value - value,
        "ratio": json_ratio(price_ratio(opt.symmetric_value, min(value, opt.symmetric_value), eps)),
        "distance": float(d[j]),
        "expected_point": [float(v) for v in exp],
        "expected_value": exp_value,
        "distance_expected": d_exp,
        "reached": bool(d[j] <= tol or d_exp <= tol or good_value),
        "tolerance": float(tol),
        "power": power,
        "discriminates": bool(power["discriminates"]),
    }
