"""Convergence maps: where a population of learners lands across a grid of parameters.

For every point of a grid over learner parameters (ρ, β, τ, ...) and run parameters
(agents, conflict fraction, reward noise, rounds), a convergence map runs the randomly
matched population of :func:`lctgames.learning.convergence.check` and the learner's predicted
rest point (:func:`lctgames.learning.restpoints.predict`), and records where the population
landed, the prediction with its 95% interval, the distances to the Nash equilibria and
the verdict.  The points run as a sweep (:mod:`lctgames.sweep`, task
``convergence-map``), so they run on local processes or a Dask cluster, one JSON Lines
record per point, and a rerun with the same output file continues where it stopped.

The map makes the learning artefacts of docs/pipeline.md §5 visible at a glance: constant-step
ε-greedy Q-learning on Hawk–Dove lands far below the mixed ESS for large ρ and
approaches it only as ρ → 0 (its stale estimates of the method it rarely exploits),
while its predicted rest point (the fixed point of the frozen-mix response) follows the
population at every ρ; stochastic fictitious play lands on the logit QRE of its
temperature, not on the equilibrium.

Axes are written ``PARAM=a:b[:n][:log]`` (``n`` points from ``a`` to ``b``, evenly or
log-spaced; 5 by default) or ``PARAM=v1,v2,...`` (:func:`parse_axis`).

The package has one module per concern and re-exports their public names, so
``from lctgames.learning.convergence_map import run_map`` works:
:mod:`~lctgames.learning.convergence_map.axes` (parsing and checking the axes),
:mod:`~lctgames.learning.convergence_map.task` (the sweep task of one point; importing
the package registers it), :mod:`~lctgames.learning.convergence_map.model` (the finished
map, its points and its table) and :mod:`~lctgames.learning.convergence_map.runner`
(:func:`run_map`).  The plots are :mod:`lctgames.figures.map_plots`.

Examples
--------
>>> parse_axis("rho=0.01:1:3:log").values
(0.01, 0.1, 1.0)
>>> parse_axis("agents=100,1000").values
(100.0, 1000.0)
"""

from __future__ import annotations

from lctgames.learning.convergence_map.axes import (
    ALIASES,
    RUN_PARAMETERS,
    Axis,
    check_run_value,
    parse_axis,
    validate_axes,
    vary_parameters,
)
from lctgames.learning.convergence_map.model import ConvergenceMap, MapPoint, default_method
from lctgames.learning.convergence_map.runner import run_map
from lctgames.learning.convergence_map.task import LEARNER_FIELDS, MAP_TASK, auto_rounds, map_task

__all__ = [
    "MAP_TASK",
    "LEARNER_FIELDS",
    "RUN_PARAMETERS",
    "ALIASES",
    "Axis",
    "parse_axis",
    "vary_parameters",
    "check_run_value",
    "validate_axes",
    "auto_rounds",
    "map_task",
    "MapPoint",
    "ConvergenceMap",
    "run_map",
    "default_method",
]
