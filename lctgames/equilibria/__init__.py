"""Nash equilibria, ESS and stability of two-player matrix games.

:func:`nash_equilibria` lists every extreme Nash equilibrium, and the maximal Nash
subsets they form, by vertex enumeration of the two best-response polytopes (the
algorithm behind Gambit's ``enummixed``; :mod:`lctgames.extreme_equilibria`):

- a nondegenerate row polytope is enumerated by qhull (``scipy.spatial``) under a
  certificate of completeness, and each vertex's partner is found by one linear solve;
- anything degenerate (ties, which -EI matrices built from rounded data can have) goes
  through lexicographic pivoting (the rule of lrs), which visits every vertex of the
  perturbed polytope and so finds every extreme equilibrium; the result is flagged
  ``degenerate`` and ``components`` lists the maximal Nash subsets (every convex
  combination within one is an equilibrium too).

Measured in ``analysis/bench_equilibria.py`` (same games, one process), this is faster
than QuantEcon's ``vertex_enumeration`` (qhull on both polytopes) on random games up to
16 x 16 and complete on degenerate ones.  There is no size cut-off: the list is
incomplete (``complete=False``, with the reason) only when a budget the caller set
(``max_seconds``, ``max_vertices``) runs out; then the equilibria found so far are
listed, plus every pure equilibrium and those Lemke-Howson paths reach.  Equal-size
support enumeration and Lemke-Howson alone are available on request.  Every reported
profile is checked to have zero regret.

For symmetric games (``B = A.T``) both players' polytopes are one, enumerated once; a
symmetric equilibrium ``(p, p)`` is a vertex paired with itself, so symmetry is decided
exactly, not by comparing floats.  Each symmetric equilibrium also gets the ESS test
(Maynard Smith's conditions, decided exactly on the cone of alternative best replies)
and a stability class from the definiteness of ``A`` on the tangent space of its support
face (Hofbauer and Sigmund 1998; docs/pipeline.md).

References
----------
Avis, Rosenberg, Savani & von Stengel (2010), "Enumeration of Nash equilibria for
two-player games", Economic Theory 42:9-37.
Maynard Smith (1982), *Evolution and the Theory of Games*.
Kaplan (2000), "A test for copositive matrices", Linear Algebra Appl. 313:203-206.
Hopkins (1999), "Learning, matching, and aggregation", Games Econ. Behav. 26:79-110.
"""

from lctgames.equilibria.compare import (
    Agreement,
    SocialOptimum,
    compare_games,
    dominated_strategies,
    iterated_dominance,
    social_optimum,
)
from lctgames.equilibria.ess import is_ess, symmetric_stability, tangent_definiteness
from lctgames.equilibria.extreme import extreme_equilibria, maximal_nash_subsets
from lctgames.equilibria.lemke_howson import lemke_howson_paths
from lctgames.equilibria.nash import (
    Equilibrium,
    EquilibriumSet,
    nash_equilibria,
    pure_equilibrium_cells,
    regret,
    unmatched,
)
from lctgames.equilibria.polytopes import Budget

__all__ = [
    # enumeration and its results
    "nash_equilibria",
    "Equilibrium",
    "EquilibriumSet",
    "extreme_equilibria",
    "maximal_nash_subsets",
    "lemke_howson_paths",
    "Budget",
    "pure_equilibrium_cells",
    "regret",
    "unmatched",
    # evolutionary stability
    "is_ess",
    "symmetric_stability",
    "tangent_definiteness",
    # comparisons of strategies and games
    "compare_games",
    "Agreement",
    "social_optimum",
    "SocialOptimum",
    "iterated_dominance",
    "dominated_strategies",
]
