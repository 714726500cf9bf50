"""Team games, the team optimum, prices of anarchy and stability, and aligned EI rewards.

Selfish EI gives robot ``i`` the reward ``−EI_i``: in a matrix game its own payoff ``A``.
The robots' team cares about the pair's total (docs/pipeline.md §6).  This package
builds, from any two-player game (the −EI game or the LCT payoff game of
:func:`lctgames.games.lct.lct_games`, or a textbook game):

**Team game.**  Both players receive the pair's total ``S = A + B``: on the −EI game
``S[a, b] = −(EI(a | b) + EI(b | a))``, on the payoff game the sum of both robots'
``K·(gain(I^p) − w·C)``, the team's true measure.  It is an identical-interest game
(a potential game with potential ``S``; Monderer & Shapley 1996).

**Team optimum** (:func:`team_optimum`), over two classes of profiles:

* *joint*: the best pure joint profile ``max S[a, b]``; no mixed, correlated or
  asymmetric profile does better (the team value ``p·S·q`` is bilinear).  Reaching it
  may need roles (one robot plays ``a``, the other ``b``).
* *symmetric*: the best symmetric mixed profile ``max_x x·S·x`` over the simplex, what
  a population of identical robots under random anonymous matching can reach: a
  population whose mix is ``x`` has expected pair total ``x·S·x`` per conflict.  It is
  a standard quadratic program; :func:`best_symmetric_mix` solves it exactly by
  enumerating supports (the maximiser is a stationary point on the face of its support).
  In a doubly symmetric game the maximiser is a symmetric Nash equilibrium of the team
  game, and an ESS when it is a strict local maximiser (the fundamental theorem of
  natural selection; Hofbauer & Sigmund 1998).

**Prices** (:func:`team_analysis`).  The equilibria of the game the robots play are
evaluated by the team measure (the same game's ``A + B``, or another game on the same
methods, e.g. the −EI game's equilibria measured in true team payoff).  Each class of
equilibria is compared with the optimum over the same class of profiles:

* ``"symmetric"``: symmetric Nash equilibria against the best symmetric mix (the
  headline numbers: what a homogeneous population reaches);
* ``"ess"``: the evolutionarily stable ones against the best symmetric mix;
* ``"nash"``: every Nash equilibrium (asymmetric ones included) against the joint optimum.

The price of anarchy uses the class's worst equilibrium, the price of stability its best
(Koutsoupias & Papadimitriou 1999; Anshelevich et al. 2004).  Convention, so that both
hold when payoffs are negative (:data:`PRICE_CONVENTION`, :func:`price_ratio`):

* ``gap = V* − V_e ≥ 0``: the team payoff lost at the equilibrium (always defined; on
  the −EI game it is the extra team EI per conflict);
* ``ratio ≥ 1``: for a cost game (``V* ≤ 0``, e.g. −EI) the ratio of team overheads
  ``(−V_e) / (−V*)`` — team EI at the equilibrium over team EI at the optimum; for a
  welfare game (``V_e > 0``) the classic ``V* / V_e``; undefined (None) when the two
  values have opposite signs, infinite when the denominator is zero and the numerator
  is not.  Ratios depend on where payoffs have their zero (they are invariant under
  scaling, not under shifts); gaps are invariant under shifts.

**Aligned (difference) rewards.**  For robot ``i`` in a conflict with ``j``:
``r_i = −(EI_i + EI_j) + b_i``, where ``b_i`` does not depend on ``i``'s own choice.
The public abstracts of Kaminka & Douchan (2025) and Douchan, Wolf & Kaminka (2019), who
derive an aligned EI by a marginal-contribution formulation, do not give their exact
formula; this module uses the standard difference reward of Wolpert & Tumer (2002):
``D_i = G(z) − G(z with i's action replaced)``, ``G`` the pair's total ``S``.  In matrix
form the aligned game is ``D[a, b] = S[a, b] − c[b]`` with the counterfactual ``c``:

* ``Baseline("default", method=d)``: ``i``'s method replaced by a fixed default ``d``,
  ``c[b] = S[d, b]`` (Wolpert & Tumer's *wonderful life utility*, clamping to ``d``);
* ``Baseline("mix", mix=x)``: replaced by a mixed strategy ``x`` (uniform by default),
  ``c[b] = Σ_k x_k S[k, b]`` (their *aristocrat utility*);
* ``Baseline("population")``: in a population simulation, replaced by the current mix
  of the other robots in conflict (``i``'s current mixed strategy as an anonymous
  member of an identical population); the baseline moves with the population, so there
  is no fixed matrix.

A baseline that depends on the opponent's action only shifts every entry of a column
by the same amount: ``D q = S q − (c·q) 1`` for every opponent mix ``q``, so the aligned
game has exactly the team game's best responses, Nash equilibria, ESS and replicator
dynamics (local shifts of payoffs, Weibull 1995; :func:`lctgames.extensive.symbolic.derive_aligned`
shows it with sympy).  Its equilibria therefore include the team optimum (the joint
optimum is a pure equilibrium of any identical-interest game; the best symmetric mix is
a symmetric one).  The baseline does not change the incentives; it removes from the
reward the part that ``i`` cannot influence (with ``G`` the mean over the whole
population's conflicts, ``D_i`` is the pair form divided by the number of pairs: the
other pairs cancel).

**Rewards in population learning** (:class:`RewardRule`, used by
:func:`lctgames.learning.matching.simulate`): ``local`` (``r_i`` from the game or event data),
``team`` (the pair's total ``r_i + r_j``; scope ``population``: the mean pair total of
all conflicts of the round, one number for everyone), ``aligned`` (the pair's total
minus the baseline, computed from the expected game, so that it adds no noise).

The package has one module per concern; it re-exports their public names, so
``from lctgames.team import RewardRule`` works: :mod:`~lctgames.team.optimum` (the team
game and the team optimum), :mod:`~lctgames.team.prices` (prices of anarchy and
stability) and :mod:`~lctgames.team.rewards` (aligned rewards and the reward rules of
population learning).  Whether a learning run reached the team optimum is judged with
the run: :func:`lctgames.learning.team_outcome.team_outcome`.

References
----------
Wolpert, D. H. & Tumer, K. (2002), "Optimal payoff functions for members of
collectives", Advances in Complex Systems 4:265-279 (difference rewards, wonderful
life and aristocrat utilities).
Kaminka, G. A. & Douchan, Y. (2025), "Heterogeneous foraging swarms can be better",
Frontiers in Robotics and AI 11:1426282.
Douchan, Y., Wolf, R. & Kaminka, G. A. (2019), "Swarms can be rational", AAMAS.
Koutsoupias, E. & Papadimitriou, C. (1999), "Worst-case equilibria", STACS.
Anshelevich, E. et al. (2004), "The price of stability for network design with fair
cost allocation", FOCS.
Roughgarden, T. & Tardos, É. (2002), "How bad is selfish routing?", J. ACM 49:236-259
(Pigou's example, price of anarchy 4/3).
Monderer, D. & Shapley, L. S. (1996), "Potential games", GEB 14:124-143.
Hofbauer, J. & Sigmund, K. (1998), *Evolutionary Games and Population Dynamics*.
Weibull, J. W. (1995), *Evolutionary Game Theory*.
Bomze, I. M. (1998), "On standard quadratic optimization problems", J. Global Optim.
13:369-387 (the Baum-Eagon ascent used for large games).
"""

from __future__ import annotations

from lctgames.team.optimum import MAX_EXACT_METHODS as MAX_EXACT_METHODS
from lctgames.team.optimum import (
    SymmetricOptimum,
    TeamOptimum,
    best_symmetric_mix,
    team_game,
    team_matrix,
    team_optimum,
    team_value,
)
from lctgames.team.prices import (
    PRICE_CONVENTION,
    Price,
    TeamAnalysis,
    price_ratio,
    team_analysis,
)
from lctgames.team.rewards import (
    REWARD_KINDS,
    TEAM_SCOPES,
    Baseline,
    BoundRewardRule,
    RewardRule,
    aligned_game,
)

__all__ = [
    "PRICE_CONVENTION",
    "REWARD_KINDS",
    "TEAM_SCOPES",
    "team_matrix",
    "team_game",
    "team_value",
    "SymmetricOptimum",
    "best_symmetric_mix",
    "TeamOptimum",
    "team_optimum",
    "price_ratio",
    "Price",
    "TeamAnalysis",
    "team_analysis",
    "Baseline",
    "aligned_game",
    "RewardRule",
    "BoundRewardRule",
]

#: ``doctest.testmod(lctgames.team)`` runs the examples of the public functions, which the
#: submodules define (doctest looks only at objects defined in the module it is given).
__test__ = {name: obj for name, obj in globals().items() if name in __all__ and callable(obj)}
