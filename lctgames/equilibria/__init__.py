"""Nash equilibria, ESS and stability of two-player matrix games.

:func:`nash_equilibria` lists every extreme Nash equilibrium and the maximal Nash subsets
they form (the result of Gambit's ``enummixed``), complete at any size unless a budget
the caller set runs out, and exact in rational arithmetic on request (``exact=True``).

Modules, in import order:

- :mod:`~lctgames.equilibria.polytopes`: best-response polytopes, their labels, the
  budget, the qhull engine (certified) and lexicographic pivoting;
- :mod:`~lctgames.equilibria.bases`: every basis of a small polytope in one batch;
- :mod:`~lctgames.equilibria.extreme`: extreme equilibria from the vertices, engine
  choice, maximal Nash subsets;
- :mod:`~lctgames.equilibria.exact`: integer arithmetic that certifies or enumerates;
- :mod:`~lctgames.equilibria.lemke_howson`: complementary pivoting paths;
- :mod:`~lctgames.equilibria.ess`: ESS and replicator stability of symmetric equilibria;
- :mod:`~lctgames.equilibria.nash`: :func:`nash_equilibria` and its results;
- :mod:`~lctgames.equilibria.compare`: dominance, social optimum, agreement of two games.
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
