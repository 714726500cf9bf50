"""Maze experiments: goals against group size for several selectors (thesis Figures 6.4 and
6.5, :func:`goals_sweep`), and the ``maze`` sweep task (:func:`maze_task`).
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from lctgames.core import budget
from lctgames.core.progress import ProgressCallback
from lctgames.core.validation import COUNT, PROBABILITY, WEIGHT
from lctgames.errors import LctInputError
from lctgames.sim.contract import Selector
from lctgames.sim.maze import Maze, MazeConfig, simulate_maze
from lctgames.sim.selectors import parse_selector
from lctgames.sweep import Param, fingerprint, register_task, run_grid, text

__all__ = ["LEARNER_OPTIONS", "goals_sweep", "maze_task"]

#: Options of :func:`goals_sweep` (and the maze sweep task) that go to the selector.
LEARNER_OPTIONS = ("beta", "rho", "gamma", "weight")


def _goals_cell(params: dict, seed: int) -> dict:
    """One (group size, selector) cell of :func:`goals_sweep` (a :func:`run_grid` task)."""
    cfg = params["configs"][params["agents"]]
    sel = parse_selector(params["selector"], "maze", methods=cfg.labels, **params["learner"])
    return simulate_maze(cfg, sel, trials=params["trials"], seed=seed).summary()


def goals_sweep(
    maze: str | Maze,
    sizes: Iterable[int],
    selectors: Iterable[str],
    *,
    trials: int = 40,
    steps: int = 1000,
    seed: int = 0,
    progress: ProgressCallback | None = None,
    workers: int = 0,
    out: str | Path | None = None,
    **options: Any,
) -> dict[tuple[int, str], dict]:
    """Goals reached against group size for several selectors (thesis Figures 6.4, 6.5).

    The cells run through the sweep path (:func:`lctgames.sweep.run_grid`): each cell's
    seed is :func:`lctgames.sweep.run_seed` of ``seed`` and its content (size, selector,
    trials, steps and the fingerprint of the maze and options), never its position.

    Parameters
    ----------
    maze : str or Maze
    sizes : sequence of int
        Group sizes.
    selectors : sequence of str
        Selector names (``msl1``, ``ssl``, ``rnd``, a method label, ...).
    trials, steps, seed : int
        Independent trials per cell, steps per trial, base seed.
    progress : callable, optional
        ``progress(done, total)`` in cells.
    workers : int
        Worker processes (0: in this process).
    out : path, optional
        Keep the cells as sweep records in this JSON Lines file (a rerun resumes).
    **options
        Learner parameters of the selectors (``beta``, ``rho``, ``gamma``, ``weight``)
        and further :class:`MazeConfig` fields (``methods``, ``random_states`` ...).

    Returns
    -------
    dict
        ``{(n, selector): summary}``: the cell's :meth:`MazeResult.summary` (per trial
        ``goals`` and ``conflicts``; ``goals_mean``, ``goals_sem``, ``method_share``, ...),
        so a density fit (:func:`lctgames.experiments.density.fit_density`) can use every trial.
    """
    learner = {k: options.pop(k) for k in LEARNER_OPTIONS if k in options}
    sizes, selectors = list(dict.fromkeys(sizes)), list(dict.fromkeys(selectors))
    # every configuration and selector is built (and checked) before anything runs
    configs = {n: MazeConfig(maze, n, steps, **options) for n in sizes}
    for cfg in configs.values():
        for name in selectors:
            parse_selector(name, "maze", methods=cfg.labels, **learner)
    records = run_grid(
        _goals_cell,
        {"agents": [int(n) for n in sizes], "selector": [str(x) for x in selectors]},
        seed=seed,
        fixed={
            "trials": int(trials),
            "steps": int(steps),
            "world": fingerprint((maze, options, learner)),
        },  # fmt: skip
        context={"configs": configs, "learner": learner},
        workers=workers,
        out=out,
        progress=progress,
    )
    return {(r["params"]["agents"], r["params"]["selector"]): r["result"] for r in records}


# ---------------------------------------------------------------------------
# The sweep task


def _maze_setup(params: dict) -> tuple[MazeConfig, Selector]:
    """The maze run's config and selector."""
    cfg = MazeConfig(params["map"], params["agents"], params["steps"])
    sel = parse_selector(
        params["selector"],
        "maze",
        methods=cfg.labels,
        gamma=params["gamma"],
        weight=params["weight"],
    )
    return cfg, sel


def maze_task(params: dict, seed: int) -> dict:
    """Maze trials: the summary of :meth:`MazeResult.summary` (goals reached in ``steps``
    steps, thesis Figs 6.4-6.5).

    Parameters: ``map`` (``two`` or ``five``), ``agents``, ``steps``, ``selector``
    (``ssl``, ``msl1``, ``msl2``, ``rnd`` or a method), ``gamma``, ``weight``, ``trials``.
    """
    try:
        cfg, sel = _maze_setup(params)
    except (TypeError, ValueError) as exc:
        raise LctInputError(f"maze task: {exc}") from None
    return simulate_maze(cfg, sel, trials=int(params["trials"]), seed=seed).summary()


def _maze_estimate(params: dict) -> budget.Estimate:
    return budget.maze(params["agents"], params["trials"], params["steps"], False)


_MAZE_PARAMS = {
    "map": Param("two", text("a built-in map (two, five) or a map as text")),
    "agents": Param(10, COUNT),
    "steps": Param(1000, COUNT),
    "selector": Param("msl1", text("a selector name")),
    "gamma": Param(1.0, PROBABILITY),
    "weight": Param(1.0, WEIGHT),
    "trials": Param(1, COUNT),
}
register_task(
    "maze",
    params=_MAZE_PARAMS,
    check=_maze_setup,
    estimate=_maze_estimate,
    per_trial=("goals", "conflicts"),
)(maze_task)
