"""LCT extensive-form games for two robots, and the Assumption-1 reduction.

The subpackage has one module per concern, each importable on its own; this package
re-exports their public names, so ``from lctgames.extensive import build_tree`` works:

- :mod:`~lctgames.extensive.gametree`: any finite extensive-form game as flat arrays
  (:class:`GameTree`) and its evaluation: expected payoffs, best responses, regret.
  Nothing LCT-specific; :mod:`lctgames.gambit.efg` reads and writes it as .efg.
- :mod:`~lctgames.extensive.cycle_model`: the LCT cycle model (:class:`CycleModel`,
  intervals and costs per conflict index, robot and joint choice) and its constructors:
  arrays, the model JSON file (:func:`model_from_dict`, :func:`load_model`), per-cell
  means (:func:`model_from_cells`) and event logs (:func:`model_from_events`).
- :mod:`~lctgames.extensive.lct_tree`: the LCT game tree of a cycle model
  (:func:`build_tree`, :class:`LctTree`), its stationary-profile matrix
  (:func:`induced_matrix`) and the stationary paths without a tree
  (:func:`path_payoffs`).
- :mod:`~lctgames.extensive.reduction`: the Assumption-1 matrix game ``K·u``
  (:func:`assumption1_game`) and the check of the reduction (:func:`reduction_check`),
  which judges a shift of the equilibria (:func:`equilibrium_shift`) against a tolerance.
- :mod:`~lctgames.extensive.measured`: the cycle model of an event log against the log's
  own payoff game (:func:`reconciliation_gap`) and the sampling uncertainty of its
  equilibria (:func:`equilibrium_uncertainty`).

The information structures (``observed``) and the truncation of the last cycle are
described in :mod:`lctgames.extensive.lct_tree`, the model JSON file in
:mod:`lctgames.extensive.cycle_model`.  Slow pure-Python references of the builder and of
stationary payoffs (for tests and benchmarks) are in :mod:`lctgames.testing`.

References
----------
thesis §5.1–5.2, Figure 5.1, Assumption 1, Tables 5.1–5.3, eqs. 5.1–5.8.
"""

from __future__ import annotations

from lctgames.extensive.cycle_model import (
    CycleModel,
    load_model,
    model_from_cells,
    model_from_dict,
    model_from_events,
    reconcile_cycles,
)
from lctgames.extensive.gametree import (
    GameTree,
    TreeSummary,
    best_response,
    expected_payoffs,
    stationary_behaviour,
    stationary_payoffs,
    tree_regret,
)
from lctgames.extensive.lct_tree import (
    DEFAULT_MAX_NODES,
    LctTree,
    build_tree,
    induced_matrix,
    largest_horizon,
    path_payoffs,
)
from lctgames.extensive.measured import (
    EquilibriumUncertainty,
    ReconciliationGap,
    equilibrium_uncertainty,
    reconciliation_gap,
)
from lctgames.extensive.reduction import (
    ReductionReport,
    assumption1_game,
    equilibrium_shift,
    reduction_check,
)
from lctgames.games.gains import Gain

__all__ = [
    "Gain",
    "CycleModel",
    "GameTree",
    "LctTree",
    "TreeSummary",
    "ReductionReport",
    "build_tree",
    "expected_payoffs",
    "stationary_behaviour",
    "best_response",
    "tree_regret",
    "stationary_payoffs",
    "induced_matrix",
    "path_payoffs",
    "largest_horizon",
    "assumption1_game",
    "reduction_check",
    "equilibrium_shift",
    "ReconciliationGap",
    "reconciliation_gap",
    "EquilibriumUncertainty",
    "equilibrium_uncertainty",
    "reconcile_cycles",
    "model_from_dict",
    "load_model",
    "model_from_cells",
    "model_from_events",
    "DEFAULT_MAX_NODES",
]
