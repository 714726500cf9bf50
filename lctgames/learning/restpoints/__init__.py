"""Where a population of learners lands: predicted rest points (docs/pipeline.md §5).

A large randomly matched population of identical learners, facing a population mix
``x``, plays in the long run a mix ``F(x)``; its rest points solve ``x = F(x)``.  This
package computes them for every population learner of :mod:`lctgames.learning.learners`, without
running the population simulation of :mod:`lctgames.learning.matching`:

* stochastic fictitious play (and the ρ → 0 limit of Boltzmann Q-learning):
  ``F(x) = softmax(A x / τ)``, the **logit quantal-response equilibria**
  (:func:`logit_qre`: continuation in ``λ = 1/τ`` from the uniform mix, following the
  branch through its turning points, plus Newton from many starts);
* fictitious play with exploration β (and the ρ → 0 limit of ε-greedy Q-learning):
  ``x ∈ (1 - β) BR(x) + β/M``, the **perturbed best-response equilibria**
  (:func:`perturbed_br_equilibria`, solved exactly on every best-response region, ties
  included);
* Erev–Roth: the rest points of its mean-field (replicator) dynamics
  (:func:`replicator_rest_points`);
* constant-step Q-learning (thesis Algorithm 1, ε-greedy or Boltzmann choice): ``F`` has
  no closed form, because only the chosen method's estimate is updated and estimates
  are noisy and stale; :func:`frozen_mix_response` estimates it by simulating many
  independent learners against a population frozen at ``x`` (with the learners' own
  ``choose`` / ``update``), and :func:`q_rest_points` solves ``x = F(x)`` along the
  simplex (piecewise-linear roots on a grid, then quasi-Newton steps, with common random
  numbers on a stencil for the slope) with a confidence interval from independent
  batches.

For 2 x 2 games :func:`logit_qre_2x2` and :func:`perturbed_br_2x2` give the same answers
by one-dimensional theory (a monotone-interval root search and a closed form), which the
tests compare against.  :func:`predict` picks the right computation for a learner and
returns a :class:`Prediction` that records how it was made.

Stability of each rest point is judged under the learner's mean dynamics
``dx/dt = F(x) - x`` (the logit, perturbed best-response or replicator dynamics of
:mod:`lctgames.learning.dynamics`, or the estimated ``F``): eigenvalues of its Jacobian on the
tangent space of the simplex.  The predicted landing point is a stable rest point, the
one the mean dynamics reaches from the starting mix.

The package has one module per concern; it re-exports their public names, so
``from lctgames.learning.restpoints import predict`` works:

- :mod:`~lctgames.learning.restpoints.common`: the results (:class:`RestPoint`,
  :class:`Prediction`) and the helpers every family shares (input checks, the Jacobian
  on the tangent space, the stability verdict, ordering and matching candidates);
- :mod:`~lctgames.learning.restpoints.logit`: logit QRE (:func:`logit_qre`, :func:`logit_qre_2x2`);
- :mod:`~lctgames.learning.restpoints.best_response`: perturbed best-response equilibria on every
  support face (:func:`perturbed_br_equilibria`, :func:`perturbed_br_2x2`);
- :mod:`~lctgames.learning.restpoints.replicator`: replicator (Erev–Roth mean-field) rest points;
- :mod:`~lctgames.learning.restpoints.frozen`: the frozen-mix response of constant-step learners
  (:func:`frozen_mix_response`, :func:`settling_rounds`, :func:`prediction_estimate`);
- :mod:`~lctgames.learning.restpoints.simplex`: grid, triangulation and piecewise-linear roots on
  the simplex, and the quasi-Newton pieces;
- :mod:`~lctgames.learning.restpoints.q_learning`: the fixed points of the frozen-mix response
  (:func:`q_rest_points`);
- :mod:`~lctgames.learning.restpoints.prediction`: :func:`predict`, the dispatch by learner.

References
----------
McKelvey, R. D. and Palfrey, T. R. (1995), "Quantal response equilibria for normal form
games", GEB 10:6-38; Turocy, T. L. (2005), "A dynamic homotopy interpretation of the
logistic quantal response equilibrium correspondence", GEB 51:243-263 (continuation in
λ).  Fudenberg and Levine (1998), *The Theory of Learning in Games*, ch. 4 (smooth and
perturbed best responses).  Hofbauer, J. and Sandholm, W. H. (2009), "Stable games and
their dynamics", JET 144:1665-1693.  Hopkins (1999), "Learning, matching, and
aggregation", GEB 26:79-110.  Thesis Algorithm 1.  Allgower, E. L. and Georg, K. (2003),
*Introduction to Numerical Continuation Methods*, SIAM (pseudo-arclength
predictor-corrector; Freudenthal triangulation and piecewise-linear roots).
"""

from __future__ import annotations

from lctgames.learning.restpoints.best_response import MAX_SUPPORT_METHODS as MAX_SUPPORT_METHODS
from lctgames.learning.restpoints.best_response import (
    perturbed_br_2x2,
    perturbed_br_equilibria,
)
from lctgames.learning.restpoints.common import Prediction, RestPoint
from lctgames.learning.restpoints.frozen import (
    FrozenResponse,
    frozen_mix_response,
    settling_rounds,
)
from lctgames.learning.restpoints.frozen import prediction_estimate as prediction_estimate
from lctgames.learning.restpoints.logit import logit_qre, logit_qre_2x2
from lctgames.learning.restpoints.prediction import predict
from lctgames.learning.restpoints.q_learning import q_rest_points
from lctgames.learning.restpoints.replicator import replicator_rest_points

__all__ = [
    "RestPoint",
    "Prediction",
    "FrozenResponse",
    "settling_rounds",
    "logit_qre",
    "logit_qre_2x2",
    "perturbed_br_equilibria",
    "perturbed_br_2x2",
    "replicator_rest_points",
    "frozen_mix_response",
    "q_rest_points",
    "predict",
]
